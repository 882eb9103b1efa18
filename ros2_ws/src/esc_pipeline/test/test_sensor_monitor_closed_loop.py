"""Sensor monitor in the closed loop: faults are flagged, substituted, never acted on, and
forgotten when they end; latches, fault memory and the restart convergence."""
from dataclasses import replace
import math

import numpy as np
import pytest

from esc_common.config import load_config
from esc_common.signals import BIT, StateStatus
from esc_common.vehicle import load_vehicle
from esc_estimators.state_estimator import EstimatorConfig, VehicleStateEstimator
from esc_pipeline.pipeline import EscPipeline
from esc_plant_sim.offline import make_plant

HIGH = 'paper_high_mu_turn_brake'
CFG = load_config(EstimatorConfig, 'esc_estimators', 'estimator.yaml', 'estimator')


def closed_loop(scenario, corrupt=None):
    """Truth and pipeline outputs; ``corrupt(sample)`` changes only what the ESC sees."""
    plant = make_plant(scenario)
    pipeline = EscPipeline.from_config(plant.scenario.vehicle, 'proposed')
    truths, outs = [], []
    while True:
        sample, truth = plant.sample()
        truths.append(truth)
        if plant.done:
            return truths, outs, pipeline
        out = pipeline.step(corrupt(sample) if corrupt else sample)
        outs.append(out)
        plant.advance(None if out.brakes.safe_state else out.brakes.pressure)


def window(t0, t1, **change):
    def corrupt(s):
        if not t0 <= s.time < t1:
            return s
        return replace(s, **{k: f(s) for k, f in change.items()})
    return corrupt


def test_fault_free_high_mu_run_flags_nothing():
    _, outs, pipeline = closed_loop(HIGH)
    assert all(o.state.status == StateStatus.OK and o.state.sensor_faults == 0 for o in outs)
    assert pipeline.estimator.monitor.fault_memory() == []


def test_wheel_speed_minus_1e9_is_range_fault_substituted_and_never_acted_on():
    truths, outs, pipeline = closed_loop(HIGH, window(4.5, 4.9, wheel_speed=lambda s: np.array(
        [s.wheel_speed[0], -1e9, s.wheel_speed[2], s.wheel_speed[3]])))
    hit = [o for o in outs if 4.5 <= o.state.time < 4.9]
    assert all(o.state.sensor_faults & BIT['wheel_speed[1]'] for o in hit)
    assert all('wheel_speed[1] (range)' in o.state.status_reason for o in hit)
    for o in outs:
        assert np.all(np.isfinite(o.brakes.pressure)) and abs(o.state.vx) < 40.0
        assert np.all(o.brakes.pressure >= 0.0) and np.all(o.brakes.pressure <= 1.8e7)
    # no slip-limiter release caused by the fault: the wheel keeps at least the driver's
    assert all(o.brakes.pressure[1] >= o.brakes.driver_pressure - 1.0 for o in hit)
    assert max(abs(math.degrees(t.beta)) for t in truths) < 4.1
    codes = {r['code'] for r in pipeline.estimator.monitor.fault_memory()}
    assert codes == {'wheel_speed[1]:range'}


def test_yaw_rate_1e6_for_0_2_s_leaves_no_trace():
    _, clean, _ = closed_loop(HIGH)
    truths, outs, _ = closed_loop(HIGH, window(2.0, 2.2, yaw_rate=lambda s: 1e6))
    vx_err = [abs(o.state.vx - c.state.vx) / c.state.vx for o, c in zip(outs, clean, strict=True)]
    assert max(vx_err) < 0.02      # the estimator's v_x bound (1.03 % measured)
    assert max(abs(math.degrees(t.beta)) for t in truths) < 3.59 + 0.5
    after = [o for o in outs if o.state.time >= 2.2 + CFG.dequalification_s + 0.02]
    assert all(o.state.sensor_faults == 0 for o in after)


def test_frozen_yaw_rate_is_caught_by_the_cross_check():
    frozen = {}

    def corrupt(s):
        if 1.0 <= s.time < 2.0:
            frozen.setdefault('r', s.yaw_rate)
            return replace(s, yaw_rate=frozen['r'])
        return s
    _, outs, pipeline = closed_loop(HIGH, corrupt)
    codes = {r['code'] for r in pipeline.estimator.monitor.fault_memory()}
    assert 'yaw_rate:cross_check' in codes
    flagged = [o.state.time for o in outs if o.state.sensor_faults & BIT['yaw_rate']]
    assert flagged and flagged[0] < 2.0 and flagged[-1] < 2.0 + CFG.dequalification_s + 0.1


def test_a_fault_that_keeps_coming_back_latches_the_telltale_not_the_esc():
    def corrupt(s):
        return replace(s, yaw_rate=math.nan) if s.step in (20, 60, 100) else s
    _, outs, pipeline = closed_loop('moderate_lane_change', corrupt)
    memory = pipeline.estimator.monitor.fault_memory()
    assert memory == [{'code': 'yaw_rate:not_finite', 'first_s': 0.4, 'last_s': 2.0, 'count': 3}]
    # latched: the telltale stays on, but the channel is believed again when plausible
    assert outs[-1].state.sensor_faults_latched == BIT['yaw_rate']
    assert outs[-1].state.sensor_faults == 0 and outs[-1].state.status == StateStatus.OK
    assert outs[99].state.sensor_faults_latched == 0 and outs[100].state.sensor_faults_latched
    pipeline.estimator.monitor.reset()                           # the workshop clears it
    assert pipeline.estimator.monitor.fault_memory() == []


def test_held_channel_goes_passive_after_hold_max_and_recovers():
    _, outs, _ = closed_loop('moderate_lane_change',
                             window(1.0, 2.6, steering_wheel_angle=lambda s: math.nan))
    status = {round(o.state.time, 2): o.state.status for o in outs}
    assert status[1.5] == StateStatus.DEGRADED                     # held
    assert status[2.5] == StateStatus.INVALID                      # held too long: passive
    assert all(o.brakes.safe_state for o in outs if o.state.status == StateStatus.INVALID)
    # believed again after dequalification_s, then the restarted observer converges (only
    # steps where its two observers agree count: measured 0.12 s of disagreement here)
    ok_at = round(2.6 + CFG.dequalification_s + CFG.convergence_s + 0.2, 2)
    assert status[ok_at] == StateStatus.OK
    assert all(s == StateStatus.OK for t, s in status.items() if t >= ok_at)


def axle_utilisation(truth) -> float:
    fy, capacity = np.abs(truth.fy), truth.mu * truth.fz
    return max(fy[:2].sum() / capacity[:2].sum(), fy[2:].sum() / capacity[2:].sum())


@pytest.mark.parametrize('scenario', [HIGH, 'iso3888_2_double_lane_change'])
def test_restarted_estimator_is_never_ok_while_beta_is_off_by_a_degree(scenario):
    """A fresh estimator joins the running manoeuvre (as a restarted node does) every
    0.2 s from 1.0 to 6.0 s: it is never OK while its beta is more than 1 deg off, and
    where the axles were below 0.7 utilisation at the restart its error is within 1 deg
    from 0.5 s after it on."""
    vehicle = load_vehicle('d_class_sedan')
    truths, outs, _ = closed_loop(scenario)
    plant = make_plant(scenario)
    samples = []
    while not plant.done:
        samples.append(plant.sample()[0])
        plant.advance(outs[len(samples) - 1].brakes.pressure)
    linear_restarts = 0
    for start in range(50, 300, 10):
        est = VehicleStateEstimator(vehicle, CFG)
        linear = axle_utilisation(truths[start]) < 0.7
        linear_restarts += linear
        for k in range(start, min(start + 50, len(outs))):
            state = est.update(samples[k], outs[k].tires)
            err = abs(math.degrees(state.beta - truths[k].beta))
            if state.status == StateStatus.OK:
                assert err <= 1.0, (start, k, err)
            if linear and k >= start + 25:
                assert err <= 1.0, (start, k, err)
    assert linear_restarts >= 2


def test_a_x_bias_while_every_wheel_brakes_is_caught_by_the_wheel_forces():
    """+3 m/s^2 on a_x while the driver brakes in the turn (no wheel rolls free, so the
    free-wheel check cannot run): the wheel forces' a_x flags it within 0.2 s, replaces
    it, and v_x (re-initialised from the wheels) stays within 5 % (it drifted 3 m/s, 20 %,
    and the slip limiter released every wheel on a slip it did not have, before)."""
    truths, outs, pipeline = closed_loop(HIGH, window(4.2, 5.2, ax=lambda s: s.ax + 3.0))
    flagged = [o.state.time for o in outs if o.state.sensor_faults & BIT['ax']]
    assert flagged and 4.2 <= flagged[0] <= 4.4
    assert 'ax:cross_check' in {r['code'] for r in pipeline.estimator.monitor.fault_memory()}
    vx_err = [abs(o.state.vx - t.vx) / t.vx for o, t in zip(outs, truths, strict=False)
              if o.state.time >= 4.2]
    assert max(vx_err) < 0.05
    # the slip limiter acts only on a wheel whose true slip passed its threshold lately
    for k, o in enumerate(outs):
        for wheel in np.flatnonzero(o.brakes.slip_limited):
            assert min(t.slip_ratio[wheel] for t in truths[max(0, k - 25):k + 1]) < -0.15, k


def test_a_y_bias_while_every_wheel_brakes_is_caught_by_the_tire_model():
    """+3 m/s^2 on a_y while the driver brakes in the turn (no wheel rolls free, so no
    wheel yaw rate to judge it by): the gyro's r v_x and the tire model's a_y agree and
    a_y disagrees with both, so it is flagged within 0.2 s (it went undetected for the
    whole second before) and is not believed again while biased."""
    _, outs, pipeline = closed_loop(HIGH, window(4.2, 5.2, ay=lambda s: s.ay + 3.0))
    flagged = [o.state.time for o in outs if o.state.sensor_faults & BIT['ay']]
    assert flagged and 4.2 <= flagged[0] <= 4.4
    assert 'ay:cross_check' in {r['code'] for r in pipeline.estimator.monitor.fault_memory()}
    assert not [o for o in outs
                if flagged[0] <= o.state.time < 5.2 and not o.state.sensor_faults & BIT['ay']]


def test_one_wheel_speed_stuck_high_cannot_drag_v_x_up():
    """The front-left wheel speed frozen while the car brakes reads ever faster than the
    car: only the second-fastest braked wheel may pull v_x up, so v_x stays within 3 %
    (it was 10 % high, and the slip limiter dropped the driver's pressure, before)."""
    frozen = {}

    def corrupt(s):
        if 4.2 <= s.time < 5.2:
            frozen.setdefault('w', s.wheel_speed[0])
            return replace(s, wheel_speed=np.array([frozen['w'], *s.wheel_speed[1:]]))
        return s
    truths, outs, _ = closed_loop(HIGH, corrupt)
    vx_err = [abs(o.state.vx - t.vx) / t.vx for o, t in zip(outs, truths, strict=False)
              if o.state.time >= 4.2]
    assert max(vx_err) < 0.03
    assert not any(o.brakes.slip_limited.any() for o in outs if o.state.time >= 4.2)


def test_a_restart_at_the_limit_learns_mu_without_v_y():
    """The v_y observer restarted at the limit stays DEGRADED (no friction sample can be
    judged bent without slip angles); the held hand wheel and the a_y shortfall against the
    linear car still bring mu from the prior 1.0 to the 0.85 road's neighbourhood."""
    plant = make_plant(HIGH)
    pipeline = EscPipeline.from_config(plant.scenario.vehicle, 'proposed')
    mus = []
    while True:
        sample, _ = plant.sample()
        if plant.done:
            break
        if sample.step == 90:                                    # 1.8 s: at the limit
            pipeline.estimator = VehicleStateEstimator(pipeline.vehicle, CFG)
        if sample.step < 60 or sample.step >= 90:                 # dead from 1.2 s to 1.8 s
            out = pipeline.step(sample)
            mus.append((sample.time, out.tires.mu))
            plant.advance(None if out.brakes.safe_state else out.brakes.pressure)
        else:
            plant.advance(None)
    assert all(mu == 1.0 for t, mu in mus if t < 1.2)
    assert 0.8 <= min(mu for t, mu in mus if 2.0 <= t < 4.0) <= 0.92


@pytest.mark.parametrize('restart_s', [
    pytest.param(t, marks=() if i % 4 == 0 or t == 5.12 else pytest.mark.slow)
    for i, t in enumerate(np.arange(1.4, 5.2, 0.12).round(2))])
def test_restarted_after_an_outage_never_says_ok_while_a_degree_off(restart_s):
    """The estimator dead from 1.2 s (the ESC passive meanwhile, the car at and beyond its
    limit, at 5 s spinning) and restarted at ``restart_s``: never OK while its beta is
    more than 1 deg off (a restart at 5.12 s once said OK 1.08 deg off, its error still
    decaying fast)."""
    plant = make_plant(HIGH)
    pipeline = EscPipeline.from_config(plant.scenario.vehicle, 'proposed')
    restart = round(restart_s / 0.02)
    while True:
        sample, truth = plant.sample()
        if plant.done:
            break
        if sample.step == restart:
            pipeline.estimator = VehicleStateEstimator(pipeline.vehicle, CFG)
        target = None
        if sample.step < 60 or sample.step >= restart:
            out = pipeline.step(sample)
            if out is not None:
                if not out.brakes.safe_state:
                    target = out.brakes.pressure
                if sample.step >= restart and out.state.status == StateStatus.OK:
                    assert abs(math.degrees(out.state.beta - truth.beta)) <= 1.0, sample.time
        plant.advance(target)
