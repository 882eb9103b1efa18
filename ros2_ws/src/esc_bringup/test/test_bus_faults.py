"""Faults on the bus: a sensor fault and a corrupt step counter (lockstep, equal to the
offline pipeline), and process faults in real time (estimator stopped, estimator killed
and restarted), checked against safe_state and the state's status, not wall time."""
import json
import os
import signal
import time

import numpy as np
import pytest

from esc_bringup.bus_testing import isolated_domain, realtime_stack, start_node
from esc_bringup.process_supervisor import ProcessSupervisor
from esc_bringup.run_stack import run_once
from esc_common import topics
from esc_common.metrics import spun_out
from esc_common.signals import BIT
from esc_pipeline.closed_loop import run_closed_loop
from esc_ros.bag_analysis import bag_series
from esc_ros.bag_io import read_messages

pytestmark = pytest.mark.bus
HIGH = 'paper_high_mu_turn_brake'
STATUS_OK, STATUS_DEGRADED = 0, 1


def diagnostics(bag, name: str) -> list[tuple[int, str]]:
    out = []
    for _, _, msg in read_messages(bag, [topics.DIAGNOSTICS]):
        for status in msg.status:
            if status.name == name:
                level = status.level
                out.append((int.from_bytes(level, 'little') if isinstance(level, bytes) else int(level),
                            status.message))
    return out


def lockstep_with_faults(tmp_path, faults: list[dict]):
    bag = tmp_path / 'faults'
    with isolated_domain() as domain:
        code, summary = run_once(HIGH, 'proposed', 'lockstep', bag, domain, {}, extra={
            'plant_sim': {'faults': json.dumps(faults)}})
    assert code == 0, summary
    offline = run_closed_loop(HIGH, 'proposed', scenario_overrides={'faults': faults})
    return bag, summary, offline


def test_sensor_fault_is_substituted_flagged_and_equal_offline(tmp_path):
    """Yaw rate NaN at 4.2-4.7 s (ESC braking in the turn while the driver brakes): the
    estimator substitutes it, says so in the state and the diagnostics, the ESC keeps
    acting; bus == offline."""
    faults = [{'channel': 'yaw_rate', 'kind': 'dropout', 'start_s': 4.2, 'end_s': 4.7}]
    bag, summary, offline = lockstep_with_faults(tmp_path, faults)
    assert summary['lockstep_timeouts'] == 0 and not summary['spin_out']
    state = bag_series(bag, topics.VEHICLE_STATE, ('status', 'sensor_faults'))
    fault = (state['step'] >= 210) & (state['step'] < 235)
    assert np.all(state['sensor_faults'][fault] & BIT['yaw_rate'])
    assert np.all(state['status'][fault] == STATUS_DEGRADED)
    assert np.all(state['sensor_faults'][state['step'] > 235 + 20] == 0)      # believed again
    brakes = bag_series(bag, topics.BRAKE_COMMAND, ('pressure', 'esc_pressure', 'safe_state'))
    assert np.any(brakes['esc_pressure'][fault] > 0.0) and not brakes['safe_state'].any()
    estimator = diagnostics(bag, 'esc_estimators: estimator')
    assert any(level == 1 and 'yaw_rate' in message for level, message in estimator)
    # the bus runs the same cores as the offline pipeline, faults included
    offline_pressure = np.array([o.brakes.pressure for o in offline.outputs])
    n = len(offline_pressure)                  # (the bus also answers the last sample)
    assert np.max(np.abs(brakes['pressure'][:n] - offline_pressure)) <= 1e-6


def test_far_ahead_step_counter_is_rejected_and_costs_one_step(tmp_path):
    """One sensor sample with its counter 1000 ahead (step 150): every node rejects it
    with an ERROR diagnostic, the plant applies the driver's pressure for that step (its
    one lockstep timeout), and the ESC goes on; bus == offline."""
    faults = [{'channel': 'step', 'kind': 'ahead', 'magnitude': 1000, 'start_s': 3.0, 'end_s': 3.02}]
    bag, summary, offline = lockstep_with_faults(tmp_path, faults)
    assert summary['lockstep_timeouts'] == 1 and not summary['spin_out']
    brakes = bag_series(bag, topics.BRAKE_COMMAND, ('pressure', 'esc_pressure'))
    assert 150 not in brakes['step'] and 1150 not in brakes['step']
    assert np.any(brakes['esc_pressure'][brakes['step'] > 151] > 0.0)
    for node in ('esc_estimators: estimator', 'esc_coordinator: coordinator'):
        assert any(level == 2 and 'implausible step 1150' in message
                   for level, message in diagnostics(bag, node)), node
    truth = bag_series(bag, topics.PLANT_TRUTH, ('beta',))
    assert np.max(np.abs(truth['beta'] - offline.recording.truth['beta'])) <= 1e-9


def longest_run(mask: np.ndarray, after: int = 0) -> tuple[int, int]:
    """(first, end) index of the longest run of True starting at index ``after`` or later
    (start-up timeouts of a just started stack come before it)."""
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
    runs = [run for run in zip(edges[::2], edges[1::2], strict=True) if run[0] >= after]
    return max(runs, key=lambda run: run[1] - run[0])


def test_stopped_estimator_gives_safe_state_then_the_esc_returns(tmp_path):
    """SIGSTOP the estimator for 1 s of wall time while the ESC brakes (half real time):
    the coordinator's safe state (driver pressure, no ESC) covers the outage, the
    supervisor reports its missing input, and after SIGCONT the ESC acts again."""
    time_scale = 0.5
    with isolated_domain() as domain, ProcessSupervisor(tmp_path / 'logs') as sup:
        bag = realtime_stack(tmp_path, sup, domain, HIGH, time_scale)
        time.sleep(2.2 / time_scale)
        pid = sup.processes['estimator'].process.pid
        os.kill(pid, signal.SIGSTOP)
        time.sleep(1.0)
        os.kill(pid, signal.SIGCONT)
        assert sup.wait_for('plant_sim', 120) == 0
    brakes = bag_series(bag, topics.BRAKE_COMMAND, ('pressure', 'esc_pressure', 'driver_pressure',
                                                    'safe_state'))
    safe = brakes['safe_state'].astype(bool)
    first, end = longest_run(safe, after=101)            # the SIGSTOP comes at sim 2.2 s
    assert end - first >= 0.8 * 50 * time_scale
    assert np.all(brakes['esc_pressure'][safe] == 0.0)
    later = brakes['step'] >= brakes['step'][end - 1]
    assert np.mean(safe[later]) <= 0.05 and np.any(brakes['esc_pressure'][later] > 0.0)
    assert any(level == 2 and 'no vehicle state' in message
               for level, message in diagnostics(bag, 'esc_coordinator: coordinator'))
    truth = bag_series(bag, topics.PLANT_TRUTH, ('beta', 'vx', 'vy'))
    assert not spun_out(truth['beta'], truth['vx'], truth['vy'])


@pytest.mark.slow     # real time, 40 s; the restart moment varies (README: 6 of 6 runs passed)
def test_restarted_estimator_is_never_ok_while_its_side_slip_is_wrong(tmp_path):
    """Kill the estimator mid-run and start a new one (quarter real time): the new one
    starts from the current measurements, is DEGRADED until its observer has converged,
    never OK while its beta is more than 1 deg off (up to 0.5 s after it is OK again),
    and the car does not spin."""
    time_scale = 0.25          # the node's start-up costs less sim time (a shorter outage)
    with isolated_domain() as domain, ProcessSupervisor(tmp_path / 'logs') as sup:
        bag = realtime_stack(tmp_path, sup, domain, HIGH, time_scale)
        time.sleep(1.2 / time_scale)
        sup.processes['estimator'].required = False
        sup.processes['estimator'].process.kill()
        time.sleep(0.5)
        start_node(sup, 'esc_estimators', 'estimator', domain, {'use_sim_time': True},
                   'estimator.yaml', name='estimator_again')
        assert sup.wait_for('plant_sim', 120) == 0
    state = bag_series(bag, topics.VEHICLE_STATE, ('beta', 'status'))
    truth = bag_series(bag, topics.PLANT_TRUTH, ('beta', 'vx', 'vy', 'fy', 'fz', 'mu'))
    steps = state['step'].astype(int)
    gap = int(np.argmax(np.diff(steps) > 1))              # the restart: a gap in the steps
    restart = gap + 1
    assert np.diff(steps)[gap] > 5
    error = np.abs(np.degrees(state['beta'] - truth['beta'][steps]))
    ok = state['status'] == STATUS_OK
    # from the restart to 0.5 s after it first says OK: never OK while more than 1 deg off
    # (later the error is the estimator's ordinary accuracy on this path, harsher than the
    # fault-free one: the ESC was passive while the estimator was down)
    first_ok = restart + int(np.argmax(ok[restart:]))
    assert ok[first_ok], 'never OK again after the restart'
    converging = slice(restart, first_ok + 25)
    assert not np.any(ok[converging] & (error[converging] > 1.0)), 'OK while beta is more than 1 deg off'
    # converged within 0.5 s when the axles were below 0.7 utilisation at the restart
    k = steps[restart]
    fy, capacity = np.abs(truth['fy'][k]), truth['mu'][k] * truth['fz'][k]
    utilisation = max(fy[:2].sum() / capacity[:2].sum(), fy[2:].sum() / capacity[2:].sum())
    if utilisation < 0.7:
        after = (steps > k + 25) & (steps <= k + 50)
        assert np.all(error[after] <= 1.0) and np.all(ok[after]), utilisation
    assert not spun_out(truth['beta'], truth['vx'], truth['vy'])
