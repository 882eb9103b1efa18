"""Every node starts on its own through `ros2 run` (the stand-in here), honours a
namespace remap and use_sim_time, and exits cleanly on SIGINT and on SIGTERM."""
from pathlib import Path
import signal
import subprocess

import pytest

from esc_bringup.bus_testing import isolated_domain, node_env, wait_for_graph

pytestmark = pytest.mark.bus
ROS2 = str(Path(__file__).resolve().parents[4] / 'scripts' / 'ros2')
NODES = [('esc_estimators', 'estimator', '/car1/esc/vehicle_state'),
         ('esc_estimators', 'tire_identifier', '/car1/esc/tire_parameters'),
         ('esc_supervisor', 'supervisor', '/car1/esc/yaw_moment_command'),
         ('esc_coordinator', 'coordinator', '/car1/esc/brake_command'),
         ('esc_ros', 'recorder', None)]


@pytest.mark.parametrize('stop', [signal.SIGINT, signal.SIGTERM])
def test_nodes_run_on_their_own_in_a_namespace(tmp_path, stop):
    with isolated_domain() as domain:
        env = node_env(domain)
        procs = []
        try:
            for package, exe, _ in NODES:
                args = ['-r', '__ns:=/car1', '-p', 'use_sim_time:=true']
                if exe == 'recorder':
                    args += ['-p', f'output:={tmp_path / "bag"}']
                procs.append(subprocess.Popen([ROS2, 'run', package, exe, '--ros-args', *args],
                                              env=env, stdout=subprocess.PIPE,
                                              stderr=subprocess.STDOUT, text=True))
            assert wait_for_graph(domain, {topic: (1, 0) for _, _, topic in NODES if topic},
                                  timeout=60.0)
            for p in procs:
                assert p.poll() is None, p.stdout.read()
                p.send_signal(stop)
            for p in procs:
                assert p.wait(20) == 0, p.stdout.read()
        finally:
            for p in procs:
                if p.poll() is None:
                    p.kill()
    assert (tmp_path / 'bag' / 'metadata.yaml').is_file()


def test_stand_in_reports_unknown_packages_and_executables():
    out = subprocess.run([ROS2, 'run', 'no_such_package', 'x'], capture_output=True, text=True)
    assert out.returncode == 1 and 'Package not found' in out.stderr
    out = subprocess.run([ROS2, 'run', 'esc_supervisor', 'nope'], capture_output=True, text=True)
    assert out.returncode == 1 and "has: supervisor" in out.stderr
