"""`ros2 param list/get/set/describe` of the stand-in, through the parameter services of
a running supervisor (the README's ESC-off switch), and one line, exit 1, for a node
that is not there."""
from pathlib import Path
import subprocess

import pytest

from esc_bringup.bus_testing import isolated_domain, node_env, wait_for_graph

pytestmark = pytest.mark.bus
ROS2 = str(Path(__file__).resolve().parents[4] / 'scripts' / 'ros2')


def ros2(env: dict, *commands: list[str]) -> list[tuple[int, str, str]]:
    """(exit code, stdout, stderr) of each `ros2 <command>`, run at the same time."""
    procs = [subprocess.Popen([ROS2, *c], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for c in commands]
    outputs = [p.communicate(timeout=60) for p in procs]
    return [(p.returncode, out, err) for p, (out, err) in zip(procs, outputs, strict=True)]


def test_param_verbs_reach_a_running_node_and_name_a_missing_one():
    with isolated_domain() as domain:
        env = node_env(domain)
        node = subprocess.Popen([ROS2, 'run', 'esc_supervisor', 'supervisor'], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            assert wait_for_graph(domain, {'/esc/yaw_moment_command': (1, 0)}, timeout=30.0)
            switched, described, listed, read_only, missing = ros2(
                env, ['param', 'set', '/supervisor', 'variant', 'off'],
                ['param', 'describe', '/supervisor', 'horizon'], ['param', 'list', '/supervisor'],
                ['param', 'set', '/supervisor', 'horizon', '4'],
                ['param', 'get', '/nobody', 'variant', '--timeout', '1'])
            (got,) = ros2(env, ['param', 'get', 'supervisor', 'variant'])
        finally:
            node.terminate()
            node.wait(20)
    assert switched[:2] == (0, 'Set parameter successful\n') and got[:2] == (0, 'String value is: off\n')
    assert described[0] == 0 and 'Description: prediction steps N' in described[1]
    assert '    Min value: 1' in described[1] and 'Read only: true' in described[1]
    assert {'  horizon', '  strict_parameters'} <= set(listed[1].splitlines())
    assert read_only[0] == 1 and read_only[2].count('\n') == 1 and 'read-only' in read_only[2]
    assert missing[0] == 1 and missing[2].strip() == (
        'ros2 param: node /nobody not found (no /nobody/get_parameters service within 1 s); '
        'check the node name and ROS_DOMAIN_ID')
