"""Bus-level tests of the plant and the recorder: real node processes, real DDS, an
isolated ROS_DOMAIN_ID per test."""
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

from esc_bringup.bus_testing import InProcessNode, isolated_domain, start_node, wait_until
from esc_bringup.process_supervisor import ProcessSupervisor
from esc_common import topics
from esc_plant_sim.offline import make_plant, run
from esc_ros.bag_analysis import bag_series
from esc_ros.bag_io import topic_counts

pytestmark = pytest.mark.bus
SCENARIO = 'paper_high_mu_turn_brake'
TRUTH_FIELDS = ('vx', 'vy', 'yaw_rate', 'beta', 'x', 'y', 'fz', 'brake_pressure', 'wheel_speed')
BAR = 1e5


def extra_pressure(step: int) -> np.ndarray:
    """The test controller's ESC share: 20 bar on FL during steps 150-199."""
    out = np.zeros(4)
    if 150 <= step < 200:
        out[0] = 20 * BAR
    return out


def test_run_stack_records_everything_and_matches_offline(tmp_path):
    with isolated_domain() as domain:
        result = subprocess.run(
            [sys.executable, '-m', 'esc_bringup.run_stack', '--scenario', SCENARIO,
             '--variant', 'none', '--mode', 'realtime', '--bags', str(tmp_path), '--name', 'run',
             '--domain-id', str(domain), '--time-scale', '10'],
            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    summary = json.loads(result.stdout[result.stdout.index('{'):])
    assert summary['lost_messages'] == {}
    bag = tmp_path / 'run'
    params = yaml.safe_load((bag / 'run_parameters.yaml').read_text())
    published = params['plant_summary']['published']
    counts = topic_counts(bag)
    for topic, n in published.items():
        assert counts[topics.absolute(topic)] == n
    assert summary['spin_out'] is True
    bus = bag_series(bag, topics.PLANT_TRUTH, TRUTH_FIELDS)
    offline = run(make_plant(SCENARIO)).truth
    assert list(bus['step']) == list(range(len(offline['vx'])))
    for name in TRUTH_FIELDS:
        assert np.max(np.abs(bus[name] - offline[name])) <= 1e-9, name


def test_lockstep_closed_loop_has_no_gaps_and_equals_offline(tmp_path):
    from esc_interfaces.msg import BrakeCommand, SensorData
    from esc_ros.ros_node import publisher_qos, stack_qos
    bag = tmp_path / 'lockstep'
    sent = []
    with isolated_domain() as domain, ProcessSupervisor(tmp_path / 'logs') as sup, \
            InProcessNode('test_controller', domain) as ctl:
        pub = ctl.node.create_publisher(BrakeCommand, topics.BRAKE_COMMAND, publisher_qos())

        def on_sensor(msg: SensorData) -> None:
            cmd = BrakeCommand(version=BrakeCommand.VERSION, step=msg.step)
            cmd.header.stamp = msg.header.stamp
            cmd.driver_pressure = msg.master_cylinder_pressure
            cmd.pressure = msg.master_cylinder_pressure + extra_pressure(msg.step)
            pub.publish(cmd)
            sent.append(msg.step)
        ctl.node.create_subscription(SensorData, topics.SENSORS, on_sensor, stack_qos())
        start_node(sup, 'esc_ros', 'recorder', domain, {'output': str(bag)})
        # the recorder must hear this controller from its first command (the plant only
        # waits for the recorder on its own topics)
        assert wait_until(lambda: pub.get_subscription_count() >= 1, 30)
        # (the controller answers from this test's own process, which a loaded machine can
        # stall for a second: a longer wait keeps this a test of gaps and equality)
        start_node(sup, 'esc_plant_sim', 'plant_sim', domain,
                   {'scenario': SCENARIO, 'mode': 'lockstep', 'command_timeout_s': 5.0,
                    'summary_path': str(tmp_path / 'plant.json')}, 'plant_sim.yaml')
        assert sup.wait_for('plant_sim', 120) == 0
        assert sup.stop('recorder') == 0
    summary = json.loads((tmp_path / 'plant.json').read_text())
    assert summary['lockstep_timeouts'] == 0
    counts = topic_counts(bag)
    for topic, n in summary['published'].items():
        assert counts[topics.absolute(topic)] == n
    assert counts[topics.absolute(topics.BRAKE_COMMAND)] == len(sent)

    truth = bag_series(bag, topics.PLANT_TRUTH, TRUTH_FIELDS)
    steps = truth['step']
    assert np.array_equal(steps, np.arange(len(steps)))              # one per step, no gaps
    assert np.all(np.diff(truth['stamp']) == 20_000_000)              # 20 ms of sim time
    sensors = bag_series(bag, topics.SENSORS, ('yaw_rate',))
    assert np.array_equal(sensors['step'], steps)

    def controller(sample):
        return sample.master_cylinder_pressure + extra_pressure(sample.step)
    offline = run(make_plant(SCENARIO), controller).truth
    for name in TRUTH_FIELDS:
        assert np.max(np.abs(truth[name] - offline[name])) <= 1e-9, name
    assert truth['brake_pressure'][199, 0] > 15 * BAR                # the command acted


def test_plant_applies_driver_pressure_when_commands_stop(tmp_path):
    from esc_interfaces.msg import BrakeCommand, SensorData
    from esc_ros.ros_node import publisher_qos, stack_qos
    with isolated_domain() as domain, ProcessSupervisor(tmp_path / 'logs') as sup, \
            InProcessNode('dying_controller', domain) as ctl:
        pub = ctl.node.create_publisher(BrakeCommand, topics.BRAKE_COMMAND, publisher_qos())

        def on_sensor(msg: SensorData) -> None:
            if msg.step < 100:                     # the controller "dies" after step 99
                cmd = BrakeCommand(version=BrakeCommand.VERSION, step=msg.step)
                cmd.pressure = [30 * BAR] * 4
                pub.publish(cmd)
        ctl.node.create_subscription(SensorData, topics.SENSORS, on_sensor, stack_qos())
        start_node(sup, 'esc_plant_sim', 'plant_sim', domain,
                   {'scenario': 'moderate_lane_change', 'mode': 'lockstep',
                    'command_timeout_s': 0.01, 'wait_for_recorder': False,
                    'summary_path': str(tmp_path / 'plant.json')}, 'plant_sim.yaml')
        assert sup.wait_for('plant_sim', 120) == 0
    summary = json.loads((tmp_path / 'plant.json').read_text())
    steps = summary['steps'] - 1
    assert summary['lockstep_timeouts'] == steps - 100
    assert summary['stale_fallbacks'] == steps - 100


def test_recorder_closes_the_bag_on_sigterm(tmp_path):
    bag = tmp_path / 'cut'
    with isolated_domain() as domain, ProcessSupervisor(tmp_path / 'logs') as sup:
        start_node(sup, 'esc_ros', 'recorder', domain, {'output': str(bag)})
        start_node(sup, 'esc_plant_sim', 'plant_sim', domain,
                   {'scenario': 'steady_state_circle', 'mode': 'realtime', 'time_scale': 1.0},
                   'plant_sim.yaml')
        log = tmp_path / 'logs' / 'plant_sim.log'
        assert wait_until(lambda: (bag / 'cut.mcap').exists(), 30)
        # the cut comes 2 s into the run (discovery may take a while on a busy machine)
        assert wait_until(lambda: 'stepping' in log.read_text(), 30)
        time.sleep(2.0)
        sup.processes['recorder'].process.send_signal(signal.SIGTERM)
        assert sup.processes['recorder'].process.wait(20) == 0
    counts = topic_counts(bag)
    truth = bag_series(bag, topics.PLANT_TRUTH, ('vx',))
    assert counts[topics.absolute(topics.PLANT_TRUTH)] == len(truth['step']) > 50
    assert np.array_equal(truth['step'], np.arange(len(truth['step'])))
