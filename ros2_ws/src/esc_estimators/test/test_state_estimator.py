"""State estimator: invalid inputs and open-loop accuracy on the plant."""
from dataclasses import replace
import math

import numpy as np

from esc_common.config import load_config
from esc_common.signals import StateStatus
from esc_common.vehicle import load_vehicle
from esc_estimators.state_estimator import EstimatorConfig, VehicleStateEstimator
from esc_estimators.tire_identifier import IdentifierConfig, TireIdentifier
from esc_plant_sim.offline import make_plant, run

VEHICLE = load_vehicle('d_class_sedan')
CFG = load_config(EstimatorConfig, 'esc_estimators', 'estimator.yaml', 'estimator')
ID_CFG = load_config(IdentifierConfig, 'esc_estimators', 'tire_identifier.yaml', 'tire_identifier')


def estimate(scenario):
    est = VehicleStateEstimator(VEHICLE, CFG)
    ident = TireIdentifier(VEHICLE, ID_CFG)
    states = []

    def observe(sample):
        states.append(est.update(sample, ident.last))
        ident.update(states[-1])
    return run(make_plant(scenario), observe).truth, states


def test_steady_circle_accuracy_and_roll_compensation():
    truth, states = estimate('steady_state_circle')
    n = len(states)
    beta = np.array([s.beta for s in states])
    ay = np.array([s.ay for s in states])
    settled = truth['time'][:n] > 5.0
    # 0.21 deg measured: steady cornering identifies only the understeer gradient, so the
    # rear stiffness the v_y observer inverts keeps part of its prior (under 0.2 deg when the
    # identifier fitted C to the observer's own slip angles)
    assert np.max(np.abs(np.degrees(beta - truth['beta'][:n]))[settled]) < 0.25
    # the accelerometer reads a_y + g sin(roll); the estimate removes the roll term
    assert np.allclose(ay[settled], truth['ay'][:n][settled], rtol=0.01)
    fz = np.array([s.fz for s in states])
    assert np.allclose(fz[settled], truth['fz'][:n][settled], rtol=0.02)


def test_open_loop_limit_manoeuvre_accuracy():
    truth, states = estimate('paper_low_mu_slalom_brake')
    n = len(states)
    beta_err = np.degrees(np.array([s.beta for s in states]) - truth['beta'][:n])
    vx_err = (np.array([s.vx for s in states]) - truth['vx'][:n]) / truth['vx'][:n]
    assert np.sqrt(np.mean(beta_err ** 2)) < 1.0 and np.max(np.abs(beta_err)) < 3.0
    assert np.max(np.abs(vx_err)) < 0.02
    fy_front = np.array([s.fy_front for s in states])
    true_front = truth['fy'][:n, 0] + truth['fy'][:n, 1]
    # 3.0 % of the peak measured: r' is low-passed at 3 Hz against the gyro's noise (at
    # 10 Hz it was 2.5 %), the force balance lags it in the transients
    assert np.sqrt(np.mean((fy_front - true_front) ** 2)) < 0.035 * np.max(np.abs(true_front))


def test_nan_sensor_at_start_is_passive_naming_the_field_then_recovers():
    plant = make_plant('moderate_lane_change')
    est = VehicleStateEstimator(VEHICLE, CFG)
    ident = TireIdentifier(VEHICLE, ID_CFG)
    sample, _ = plant.sample()
    bad = replace(sample, ay=math.nan, wheel_speed=np.array([70.0, np.inf, 70.0, 70.0]))
    out = est.update(bad, ident.last)
    assert out.status == StateStatus.INVALID      # no v_x yet to substitute the wheel with
    assert 'ay' in out.status_reason and 'wheel_speed[1]' in out.status_reason
    statuses = []
    for _ in range(30):
        plant.advance(None)
        sample, _ = plant.sample()
        statuses.append(est.update(sample, ident.last).status)
    # believed again after dequalification_s (0.3 s) of plausible samples, never INVALID
    ok_from = statuses.index(StateStatus.OK)
    assert StateStatus.INVALID not in statuses[ok_from:] and all(
        s == StateStatus.OK for s in statuses[ok_from:])
    assert abs(ok_from * CFG.period - CFG.dequalification_s) <= 2 * CFG.period


def test_a_dropped_lateral_acceleration_costs_v_y_nothing_once_believed_again():
    """One NaN a_y sample at the limit (open loop, paper high-mu turn, 2.5 s): v_y integrates
    the substitute while a_y is dequalified; once it is believed again the samples that
    dequalified it are credited to v_y, so the side slip is the fault-free estimate's
    (without the credit 0.07 deg off, and at the limit the tire model would not pull it back)."""
    def estimates(bad_step):
        est, ident, states = VehicleStateEstimator(VEHICLE, CFG), TireIdentifier(VEHICLE, ID_CFG), []

        def observe(sample):
            if sample.step == bad_step:
                sample = replace(sample, ay=math.nan)
            states.append(est.update(sample, ident.last))
            ident.update(states[-1])
        run(make_plant('paper_high_mu_turn_brake'), observe)
        return states
    clean, faulty = estimates(-1), estimates(125)
    end = next(k for k in range(125, len(faulty)) if not faulty[k].sensor_faults)
    assert all(faulty[k].sensor_faults for k in range(125, end))
    assert not faulty[124].sensor_faults and end - 125 == round(CFG.dequalification_s / CFG.period) + 1
    after = range(end, end + 15)
    assert max(abs(math.degrees(faulty[k].beta - clean[k].beta)) for k in after) < 0.01


def test_the_a_x_offset_is_learnt_against_free_rolling_wheels_only():
    """The first second of the lane change is straight driving: an a_x offset of +0.1 m/s^2
    is learnt against the free (rear, undriven, unbraked) wheels' R w', and nothing is
    learnt while every wheel has brake pressure (their slip makes R w' no reference)."""
    learnt = {}
    for pressure in (0.0, 5.0e5):
        est, ident = VehicleStateEstimator(VEHICLE, CFG), TireIdentifier(VEHICLE, ID_CFG)

        def observe(sample, est=est, ident=ident, pressure=pressure):
            if sample.time <= 1.0:
                sample = replace(sample, ax=sample.ax + 0.1, brake_pressure=np.full(4, pressure))
                state = est.update(sample, ident.last)
                assert state.sensor_faults == 0
                ident.update(state)
        run(make_plant('moderate_lane_change'), observe)
        learnt[pressure] = est.offsets.offsets.ax
    assert 0.03 < learnt[0.0] <= 0.1 and learnt[5.0e5] == 0.0
