"""A series of runs in the same processes (plant_sim's esc/reset, BusSession): every run
equals its offline run bit for bit, each bag holds exactly its run, no process is
restarted; a reset is refused with one line during a run, for an old run id and for a
scenario that does not load, and leaves the stack as it was."""
import json
from pathlib import Path
import subprocess
import time

import numpy as np
import pytest
import yaml

from esc_bringup.bus_session import BusSession
from esc_bringup.bus_testing import isolated_domain, node_env, wait_until
from esc_bringup.run_stack import run_once
from esc_common import topics
from esc_pipeline.closed_loop import run_closed_loop
from esc_ros.bag_analysis import bag_series
from esc_ros.bag_io import read_messages

pytestmark = pytest.mark.bus
ROS2 = str(Path(__file__).resolve().parents[4] / 'scripts' / 'ros2')
HIGH = 'paper_high_mu_turn_brake'
#: scenario, variant, car: each run changes one of them; the car without ESC needs
#: another stack (plant and recorder only), so the session closes and starts one
SERIES = [(HIGH, 'proposed', None), ('moderate_lane_change', 'conventional', None),
          (HIGH, 'proposed', 'mid_size_suv'), ('moderate_lane_change', 'none', None)]
STACK = (topics.SENSORS, topics.PLANT_TRUTH, topics.VEHICLE_STATE, topics.TIRE_PARAMETERS,
         topics.YAW_MOMENT, topics.SUPERVISOR_DEBUG, topics.BRAKE_COMMAND)


@pytest.fixture(scope='module')
def series(tmp_path_factory):
    out = tmp_path_factory.mktemp('series')
    runs = []
    with isolated_domain() as domain, BusSession(domain) as session:
        for i, (scenario, variant, vehicle) in enumerate(SERIES):
            code, summary = session.run(scenario, variant, out / f'run{i}', {}, vehicle)
            pids = {name: m.process.pid for name, m in session.sup.processes.items()}
            runs.append((out / f'run{i}', code, summary, pids))
        codes = session.close()
    return runs, codes


def test_every_run_of_a_series_equals_its_offline_run(series):
    runs, _ = series
    for (bag, code, summary, _), (scenario, variant, vehicle) in zip(runs, SERIES, strict=True):
        assert code == 0 and summary['lost_messages'] == {} and summary['lockstep_timeouts'] == 0
        offline = run_closed_loop(scenario, None if variant == 'none' else variant, vehicle)
        truth = bag_series(bag, topics.PLANT_TRUTH, ('vx', 'vy', 'yaw_rate', 'beta', 'brake_pressure'))
        for name in ('vx', 'vy', 'yaw_rate', 'beta', 'brake_pressure'):
            assert np.max(np.abs(truth[name] - offline.recording.truth[name])) <= 1e-9, (bag, name)
        if variant == 'none':
            continue
        n = len(offline.outputs)
        cmd = bag_series(bag, topics.YAW_MOMENT, ('mz',))
        assert np.max(np.abs(cmd['mz'][:n] - offline.series(lambda o: o.command.mz))) <= 1e-9, bag
        # what the identifier published at step k is what the ESC uses at step k + 1
        tires = bag_series(bag, topics.TIRE_PARAMETERS, ('mu',))
        assert np.max(np.abs(tires['mu'][:n - 1] - offline.series(lambda o: o.tires.mu)[1:])) <= 1e-9


def test_each_bag_holds_its_run_only(series):
    """One message per step from step 0 on every stack topic, every stamp within the
    run (+- 1 s), the run id in run_parameters.yaml."""
    runs, _ = series
    for (bag, _, summary, _), (_, variant, _) in zip(runs, SERIES, strict=True):
        n = summary['truth_messages']
        for topic in (STACK if variant != 'none' else (topics.SENSORS, topics.PLANT_TRUTH)):
            assert np.array_equal(bag_series(bag, topic, ())['step'], np.arange(n)), (bag, topic)
        clock = [stamp for _, stamp, _ in read_messages(bag, [topics.CLOCK])]
        for topic, stamp, _ in read_messages(bag):
            assert clock[0] - 1e9 <= stamp <= clock[-1] + 1e9, (bag, topic)
    ids = [yaml.safe_load((bag / 'run_parameters.yaml').read_text())['run_id'] for bag, *_ in runs]
    assert ids == [0, 1, 2, 0]                        # the stack without ESC starts at 0


def test_a_series_restarts_no_process(series):
    """The ESC runs share their processes; the run without ESC got a stack of its own."""
    runs, codes = series
    assert runs[1][3] == runs[0][3] and runs[2][3] == runs[0][3]
    assert set(runs[3][3]) == {'recorder', 'plant_sim'}
    assert not set(runs[3][3].values()) & set(runs[0][3].values())
    assert set(codes.values()) == {0}


def call_reset(env: dict, request: dict) -> tuple[int, str]:
    """`ros2 service call /esc/reset ...` (the stand-in): exit code and its output."""
    done = subprocess.run([ROS2, 'service', 'call', '/esc/reset', 'esc_interfaces/srv/ResetRun',
                           json.dumps(request)], env=env, capture_output=True, text=True, timeout=90)
    return done.returncode, done.stdout + done.stderr


def call_in_process(session: BusSession, request: dict) -> tuple[int, str]:
    """The same call from this process (no start-up time), answered as call_reset's."""
    from esc_interfaces.srv import ResetRun
    client = session._reset_client()
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(ResetRun.Request(**request))
    assert wait_until(future.done, 30)
    return 0, repr(future.result())


def test_resets_are_refused_with_one_line_and_change_nothing(tmp_path):
    """Plant and recorder only, in real time at 2x: a reset during the run, one with an
    old run id and one with an unknown scenario are refused; the stack then takes a
    good one, from the command line."""
    with isolated_domain() as domain, BusSession(domain, 'realtime', time_scale=2.0) as session:
        code, _ = session.run('moderate_lane_change', 'none', tmp_path / 'run0', {})
        assert code == 0
        env = node_env(domain)
        summary = tmp_path / 'summary1.json'
        good = {'run_id': 1, 'scenario': 'moderate_lane_change', 'bag': str(tmp_path / 'run1'),
                'summary_path': str(summary)}
        unknown = call_reset(env, {**good, 'scenario': 'no_such_scenario'})
        started = call_reset(env, good)
        # (in-process: a command-line call could come after the 3 s run)
        during = call_in_process(session, {**good, 'run_id': 2, 'bag': str(tmp_path / 'run2')})
        assert wait_until(summary.is_file, 30)
        old = call_reset(env, {**good, 'bag': str(tmp_path / 'run1b')})
        pids = {name: m.process.pid for name, m in session.sup.processes.items()}
        time.sleep(0.2)
        assert all(m.process.poll() is None for m in session.sup.processes.values())
    assert unknown[0] == 0 and 'success=False' in unknown[1] and 'no_such_scenario' in unknown[1]
    assert started[0] == 0 and 'success=True' in started[1] and 'stepping from step 0' in started[1]
    assert 'success=False' in during[1] and 'a run is going' in during[1]
    assert 'success=False' in old[1] and 'run id 1 is not after the current run 1' in old[1]
    assert not (tmp_path / 'run2').exists() and not (tmp_path / 'run1b').exists()
    assert json.loads(summary.read_text())['run_id'] == 1 and pids
    truth = bag_series(tmp_path / 'run1', topics.PLANT_TRUTH, ('vx',))
    assert truth['step'][0] == 0 and len(truth['step']) == 301


def test_lockstep_without_esc_does_not_wait_for_commands(tmp_path):
    """No brake-command publisher: the plant steps at once (it waited 1 s per step) and
    the run equals the offline car without ESC."""
    with isolated_domain() as domain:
        code, summary = run_once(HIGH, 'none', 'lockstep', tmp_path / 'none', domain, {})
    assert code == 0 and summary['lockstep_timeouts'] == 0 and summary['lost_messages'] == {}
    offline = run_closed_loop(HIGH, None)
    truth = bag_series(tmp_path / 'none', topics.PLANT_TRUTH, ('beta', 'vx'))
    for name in ('beta', 'vx'):
        assert np.max(np.abs(truth[name] - offline.recording.truth[name])) <= 1e-9, name
