"""Bus tests of the plant_sim node alone: real processes, real DDS, an isolated
ROS_DOMAIN_ID per test (self-contained: this package's tests do not import esc_bringup)."""
from collections.abc import Iterator
import contextlib
import json
import os
from pathlib import Path
import signal
import subprocess
import time

from ament_index_python.packages import get_package_prefix, get_package_share_directory
import domain_coordinator
import numpy as np
import pytest

from esc_common import topics
from esc_plant_sim.faults import faults_from_text
from esc_plant_sim.offline import make_plant, run

pytestmark = pytest.mark.bus
PLANT_CONFIG = str(Path(get_package_share_directory('esc_plant_sim')) / 'config' / 'plant_sim.yaml')


def _argv(exe: str, params: dict) -> list[str]:
    argv = [str(Path(get_package_prefix('esc_plant_sim')) / 'lib' / 'esc_plant_sim' / exe),
            '--ros-args', '--params-file', PLANT_CONFIG]
    for key, value in params.items():
        text = "'" + value.replace("'", "''") + "'" if isinstance(value, str) else json.dumps(value)
        argv += ['-p', f'{key}:={text}']
    return argv


@contextlib.contextmanager
def nodes(tmp_path: Path) -> Iterator:
    """``start(name, exe, params)`` -> Popen in a fresh domain (``start.domain``); every
    process group is killed on exit, also when the test fails."""
    started: list[subprocess.Popen] = []
    with domain_coordinator.domain_id() as domain:
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED='1')

        def start(name: str, exe: str, params: dict) -> subprocess.Popen:
            log = (tmp_path / f'{name}.log').open('w')
            process = subprocess.Popen(_argv(exe, params), env=env, stdout=log,
                                       stderr=subprocess.STDOUT, start_new_session=True)
            started.append(process)
            return process
        start.domain = domain
        try:
            yield start
        finally:
            for process in started:
                if process.poll() is None:
                    os.killpg(process.pid, signal.SIGKILL)
                    process.wait(5)


@contextlib.contextmanager
def peer(domain: int) -> Iterator:
    """An rclpy node in this process on its own Context in ``domain``, spun by a thread."""
    import threading

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node('test_peer', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    done = threading.Event()
    thread = threading.Thread(target=lambda: [executor.spin_once(0.05) for _ in iter(done.is_set, True)],
                              daemon=True)
    thread.start()
    try:
        yield node
    finally:
        done.set()
        thread.join(5)
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


def _wait_for_text(path: Path, text: str, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text():
            return True
        time.sleep(0.05)
    return False


def test_plant_exits_soon_after_the_scenario_with_a_killed_recorder(tmp_path):
    """The recorder (the only reader) is SIGKILLed mid-run: its acknowledgements never
    come, yet the plant exits within 2 s of its last step."""
    timing = tmp_path / 'timing.csv'
    with nodes(tmp_path) as start:
        recorder = start('recorder', 'recorder', {'output': str(tmp_path / 'bag')})
        plant = start('plant_sim', 'plant_sim', {
            'scenario': 'moderate_lane_change', 'scenario_overrides': '{duration: 2.0}',
            'mode': 'realtime', 'time_scale': 1.0, 'wait_for_controller': False,
            'timing_log': str(timing), 'summary_path': str(tmp_path / 'plant.json')})
        assert _wait_for_text(tmp_path / 'plant_sim.log', 'stepping', 60)
        time.sleep(0.5)
        os.killpg(recorder.pid, signal.SIGKILL)
        assert plant.wait(60) == 0
        exited = time.time()
    last_step = float(timing.read_text().splitlines()[-1].split(',')[1])
    summary = json.loads((tmp_path / 'plant.json').read_text())
    print(f'plant exit {exited - last_step:.2f} s after its last step')
    assert exited - last_step <= 2.0
    assert summary['unacknowledged_topics']            # and it says which it gave up on


FAULTS = ('[{channel: step, kind: duplicate, start_s: 0.2, end_s: 0.3},'      # steps 10-14 twice
          ' {channel: step, kind: drop, start_s: 0.4, end_s: 0.44},'          # 20, 21 not sent
          ' {channel: step, kind: ahead, magnitude: 5, start_s: 0.5, end_s: 0.52},'   # 25 as 30
          ' {channel: step, kind: reorder, start_s: 0.8, end_s: 0.84}]')      # 39 after 40, 40 after 41
SAFE = range(30, 40)                        # the controller's commands are in the safe state
BAR = 1e5


def controller_pressure(step: int, master: float) -> np.ndarray:
    """10 bar on FL above the driver's: visible in the truth if applied."""
    return master + np.array([10 * BAR, 0.0, 0.0, 0.0])


def test_plant_node_publishes_deliveries_applies_safe_state_and_says_what_it_waits_for(tmp_path):
    """The controller answers the first sample of each counter only (as a node's step
    gate): steps 20, 21 (dropped), 25 (sent as 30) and 30 (its counter was answered
    already, at step 25) time out; safe-state commands (100 bar) give the driver's
    pressure. Bus truth = offline run with the same faults and the same rule."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped
    from rosgraph_msgs.msg import Clock

    from esc_interfaces.msg import BrakeCommand, PlantTruth, SensorData
    from esc_ros.ros_node import publisher_qos, stack_qos
    sensor_steps, truth, waiting = [], {}, []
    with nodes(tmp_path) as start, peer(start.domain) as node:
        qos = stack_qos()
        answered: set[int] = set()
        pub = []

        def on_sensors(msg: SensorData) -> None:
            sensor_steps.append(msg.step)
            if msg.step in answered:
                return
            answered.add(msg.step)
            cmd = BrakeCommand(version=BrakeCommand.VERSION, step=msg.step, safe_state=msg.step in SAFE)
            cmd.header.stamp = msg.header.stamp
            cmd.pressure = [100 * BAR] * 4 if cmd.safe_state else \
                controller_pressure(msg.step, msg.master_cylinder_pressure)
            pub[0].publish(cmd)

        def on_diagnostics(msg: DiagnosticArray) -> None:
            status = msg.status[0]
            if status.message.startswith('waiting for peers') and not waiting:
                pub.append(node.create_publisher(BrakeCommand, topics.BRAKE_COMMAND, publisher_qos()))
            waiting.append((msg.header.stamp.sec, msg.header.stamp.nanosec, status.level, status.message))

        node.create_subscription(SensorData, topics.SENSORS, on_sensors, qos)
        node.create_subscription(PlantTruth, topics.PLANT_TRUTH,
                                 lambda m: truth.setdefault(m.step, np.array(m.brake_pressure)), qos)
        node.create_subscription(Clock, topics.CLOCK, lambda m: None, qos)
        node.create_subscription(PoseStamped, topics.PLANT_POSE, lambda m: None, qos)
        node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, on_diagnostics, qos)
        plant = start('plant_sim', 'plant_sim', {
            'scenario': 'moderate_lane_change', 'scenario_overrides': '{duration: 1.0}',
            'mode': 'lockstep', 'command_timeout_s': 0.1, 'faults': FAULTS,
            'summary_path': str(tmp_path / 'plant.json')})
        assert plant.wait(60) == 0, (tmp_path / 'plant_sim.log').read_text()[-2000:]
    summary = json.loads((tmp_path / 'plant.json').read_text())
    sec, nanosec, level, message = waiting[0]                  # stamped sim time 0, WARN
    assert (sec, nanosec, level) == (0, 0, b'\x01') and message.startswith('waiting for peers: ')
    assert 'esc/brake_command 0/1 publishers' in message
    assert sensor_steps == [*range(10), *[k for k in range(10, 15) for _ in (0, 1)], *range(15, 20),
                            22, 23, 24, 30, *range(26, 41), 39, 41, 40, *range(42, 51)]
    assert summary['published'][topics.SENSORS] == len(sensor_steps) == 56
    assert summary['lockstep_timeouts'] == 4 and summary['safe_state_steps'] == 9
    assert summary['faults'].startswith('step duplicate @ 0.2-0.3 s; step drop @ 0.4-0.44 s')

    answered_offline: set[int] = set()

    def offline_controller(sample):
        if sample.step in answered_offline:
            return None
        answered_offline.add(sample.step)
        return None if sample.step in SAFE else controller_pressure(sample.step,
                                                                   sample.master_cylinder_pressure)
    offline = run(make_plant('moderate_lane_change', overrides={'duration': 1.0},
                             faults=faults_from_text(FAULTS, 'faults')), offline_controller)
    assert list(offline.delivered['step']) == sensor_steps
    bus = np.array([truth[k] for k in range(51)])
    assert np.max(np.abs(bus - offline.truth['brake_pressure'])) <= 1e-9
    # safe state: the driver's 0 bar, not the commands' 100: FL releases, the others stay at 0
    assert bus[29, 0] > 5 * BAR and np.all(np.diff(bus[30:41, 0]) <= 0) and bus[30:41, 1:].max() < 1.0
