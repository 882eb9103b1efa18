"""Bus-level tests of the whole ESC stack: the five nodes and the recorder as real
processes on real DDS, each test in its own ROS_DOMAIN_ID."""
import math
import time

import numpy as np
import pytest
import yaml

from esc_bringup.bus_testing import isolated_domain, realtime_stack, start_node
from esc_bringup.process_supervisor import ProcessSupervisor
from esc_bringup.run_stack import run_once
from esc_common import topics
from esc_common.metrics import spun_out
from esc_pipeline.closed_loop import run_closed_loop
from esc_ros.bag_analysis import bag_series
from esc_ros.bag_io import read_messages

pytestmark = pytest.mark.bus
HIGH = 'paper_high_mu_turn_brake'
STACK = (topics.SENSORS, topics.PLANT_TRUTH, topics.VEHICLE_STATE, topics.TIRE_PARAMETERS,
         topics.YAW_MOMENT, topics.SUPERVISOR_DEBUG, topics.BRAKE_COMMAND)


@pytest.fixture(scope='module')
def lockstep_runs(tmp_path_factory):
    """The high-mu scenario with the proposed ESC, twice, in lockstep."""
    runs = []
    for i in range(2):
        bag = tmp_path_factory.mktemp('lockstep') / f'run{i}'
        with isolated_domain() as domain:
            code, summary = run_once(HIGH, 'proposed', 'lockstep', bag, domain, {})
        assert code == 0, summary
        runs.append((bag, summary))
    return runs


def payloads(bag, topic):
    """Serialized messages of a topic in order, the stamp-free solve time zeroed."""
    out = []
    for _, _, msg in read_messages(bag, [topics.absolute(topic)]):
        if topic == topics.SUPERVISOR_DEBUG:
            msg.solve_time = 0.0
        out.append(repr(msg))
    return out


def test_every_stack_topic_has_one_message_per_step(lockstep_runs):
    bag, summary = lockstep_runs[0]
    assert summary['lockstep_timeouts'] == 0
    n = summary['truth_messages']
    assert n == 401
    for topic in STACK:
        series = bag_series(bag, topic, ())
        assert np.array_equal(series['step'], np.arange(n)), topic
        assert np.all(np.diff(series['stamp']) == 20_000_000), topic
    assert not np.any(bag_series(bag, topics.BRAKE_COMMAND, ('safe_state',))['safe_state'])


def test_bag_holds_every_message_each_publisher_sent(lockstep_runs):
    for _, summary in lockstep_runs:
        assert summary['lost_messages'] == {}
        for topic, n in summary['published'].items():
            assert summary['recorded'][topic] == n, topic


def test_every_stamp_lies_within_the_run(lockstep_runs):
    """Log time and header stamp of every message (diagnostics of start-up, heartbeats
    and shutdown included) lie within [first step, last step] +- 1 s: no wall time."""
    for bag, _ in lockstep_runs:
        clock = [stamp for _, stamp, _ in read_messages(bag, [topics.CLOCK])]
        low, high = clock[0] - 1_000_000_000, clock[-1] + 1_000_000_000
        for topic, stamp, msg in read_messages(bag):
            header = msg.header.stamp if hasattr(msg, 'header') else msg.clock
            assert low <= stamp <= high, (topic, stamp)
            assert low <= header.sec * 1_000_000_000 + header.nanosec <= high, topic


def test_lockstep_is_reproducible(lockstep_runs):
    (a, sa), (b, sb) = lockstep_runs
    assert sa['lockstep_timeouts'] == sb['lockstep_timeouts'] == 0
    for topic in STACK:
        assert payloads(a, topic) == payloads(b, topic), topic


def test_bus_equals_offline_and_stabilises(lockstep_runs):
    bag, summary = lockstep_runs[0]
    assert not summary['spin_out']
    offline = run_closed_loop(HIGH, 'proposed')
    truth = bag_series(bag, topics.PLANT_TRUTH, ('vx', 'vy', 'yaw_rate', 'beta', 'x', 'y',
                                                 'brake_pressure'))
    for name in ('vx', 'vy', 'yaw_rate', 'beta', 'x', 'y', 'brake_pressure'):
        assert np.max(np.abs(truth[name] - offline.recording.truth[name])) <= 1e-9, name
    n = len(offline.outputs)            # the bus also answers the final sample; offline stops
    cmd = bag_series(bag, topics.YAW_MOMENT, ('mz',))
    assert np.max(np.abs(cmd['mz'][:n] - offline.series(lambda o: o.command.mz))) <= 1e-9
    brakes = bag_series(bag, topics.BRAKE_COMMAND, ('pressure',))
    assert np.max(np.abs(brakes['pressure'][:n]
                         - offline.series(lambda o: o.brakes.pressure))) <= 1e-9


def test_a_second_vehicle_is_one_parameter_for_the_whole_stack(tmp_path):
    """--vehicle reaches the plant and every ESC node; the bus equals the offline run."""
    bag = tmp_path / 'suv'
    with isolated_domain() as domain:
        code, summary = run_once(HIGH, 'proposed', 'lockstep', bag, domain, {},
                                 vehicle='mid_size_suv')
    assert code == 0 and not summary['spin_out']
    nodes = yaml.safe_load((bag / 'run_parameters.yaml').read_text())['nodes']
    assert {name: p.get('vehicle') for name, p in nodes.items() if name != 'recorder'} == {
        name: 'mid_size_suv' for name in nodes if name != 'recorder'}
    offline = run_closed_loop(HIGH, 'proposed', 'mid_size_suv')
    truth = bag_series(bag, topics.PLANT_TRUTH, ('vx', 'yaw_rate', 'beta'))
    for name in ('vx', 'yaw_rate', 'beta'):
        assert np.max(np.abs(truth[name] - offline.recording.truth[name])) <= 1e-9, name


def _diagnostics(bag, name):
    out = []
    for _, _, msg in read_messages(bag, [topics.DIAGNOSTICS]):
        for status in msg.status:
            if status.name == name:
                values = {kv.key: kv.value for kv in status.values}
                out.append((int.from_bytes(status.level, 'little') if isinstance(status.level, bytes)
                            else int(status.level), status.message, values))
    return out


def test_killed_and_restarted_supervisor(tmp_path):
    """Real time at half speed (so a slow restart costs little sim time). Kill the
    supervisor while the ESC brakes in the turn: the coordinator falls back to the
    driver's pressure (safe_state) with a diagnostic; restart it: the ESC comes back."""
    time_scale = 0.5
    with isolated_domain() as domain, ProcessSupervisor(tmp_path / 'logs') as sup:
        bag = realtime_stack(tmp_path, sup, domain, HIGH, time_scale)
        time.sleep(2.2 / time_scale)                  # sim 2.2 s: the ESC acts from 1.4 s on
        sup.processes['supervisor'].required = False
        sup.processes['supervisor'].process.kill()
        time.sleep(1.0)
        start_node(sup, 'esc_supervisor', 'supervisor', domain,
                   {'variant': 'proposed', 'use_sim_time': True}, 'supervisor.yaml',
                   name='supervisor_again')
        assert sup.wait_for('plant_sim', 120) == 0
    brakes = bag_series(bag, topics.BRAKE_COMMAND,
                        ('pressure', 'esc_pressure', 'driver_pressure', 'safe_state'))
    safe = brakes['safe_state'].astype(bool)
    steps = brakes['step']
    assert np.array_equal(steps, np.arange(len(steps)))         # a command for every step
    assert np.all(brakes['esc_pressure'][safe] == 0.0)
    assert np.all(brakes['pressure'][safe] == brakes['driver_pressure'][safe][:, None])
    # the outage: the longest run of steps the supervisor did not command, after the ESC had
    # begun to brake (the kill's sim time depends on when the plant started). Judged in
    # steps, not wall time: the plant's real-time loop may stall while DDS drops and
    # rediscovers a node, so 1 s of wall time is not always 25 steps
    commanded = set(bag_series(bag, topics.YAW_MOMENT, ('mz',))['step'].tolist())
    silent = np.array([step not in commanded for step in steps])
    edges = np.flatnonzero(np.diff(np.r_[0, silent.astype(int), 0]))
    first, end = max(zip(edges[::2], edges[1::2], strict=True), key=lambda run: run[1] - run[0])
    assert end > first and np.any(brakes['esc_pressure'][:first] > 0.0)
    # from the coordinator's input timeout (0.1 s wall, at most 3 steps at half speed) on,
    # every silent step is the safe state: the driver's pressure, no ESC pressure
    timeout_steps = math.ceil(0.1 * time_scale / 0.02) + 1
    assert np.all(safe[first + timeout_steps:end]), (first, end, np.flatnonzero(~safe[first:end]))
    coordinator = _diagnostics(bag, 'esc_coordinator: coordinator')
    assert any(level == 2 and 'no yaw-moment command' in message for level, message, _ in coordinator)
    # the supervisor is back: once the safe state that began with the outage ends (the
    # restarted supervisor's first commands may still find the coordinator waiting for a
    # consistent step), the coordinator has its commands again (a loaded machine may still
    # miss the 0.1 s timeout now and then), and the ESC acts and holds the car
    back = end
    while back < len(safe) and safe[back]:
        back += 1
    later = steps >= back
    assert later.sum() > 50 and np.mean(safe[later]) <= 0.05
    assert np.any(brakes['esc_pressure'][later] > 0.0)
    truth = bag_series(bag, topics.PLANT_TRUTH, ('beta', 'vx', 'vy'))
    assert not spun_out(truth['beta'], truth['vx'], truth['vy'])
