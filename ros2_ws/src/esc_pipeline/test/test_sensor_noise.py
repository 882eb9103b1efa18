"""The ESC with the production sensor set it is designed for (esc_plant_sim.sensors.
production_noise: gyro 0.3 deg/s 1 sigma + 0.5 deg/s offset, accelerometers 0.05 +
0.1 m/s^2, steering wheel in 0.1 deg steps + 2 deg offset, 48-tooth wheel encoders;
offsets in both signs): no intervention in normal driving, the estimator's accuracy, the
identification (offline closed loop)."""
from dataclasses import replace

import numpy as np
import pytest

from esc_common.vehicle import GRAVITY, load_vehicle
from esc_pipeline.closed_loop import run_closed_loop
from esc_plant_sim.sensors import production_noise

CARS = ('d_class_sedan', 'mid_size_suv')
SIGNS = (1.0, -1.0)


@pytest.mark.parametrize('car', CARS)
def test_the_plants_production_set_is_what_the_calibration_is_designed_for(car):
    """The plant's default production sensors (esc_plant_sim) and the ESC calibration's
    sensor_noise (esc.yaml) describe the same sensors: a drift between them would size the
    ESC's thresholds for sensors it is not tested with."""
    spec = load_vehicle(car).sensor_noise
    for sign in SIGNS:
        p = production_noise(sign)
        assert p.std['yaw_rate'] == pytest.approx(spec.yaw_rate_std, rel=0.01)
        assert abs(p.bias['yaw_rate']) == pytest.approx(spec.yaw_rate_offset, rel=0.01)
        assert p.std['ay'] == p.std['ax'] == pytest.approx(spec.acceleration_std)
        assert abs(p.bias['ay']) == pytest.approx(spec.acceleration_offset)
        assert p.resolution['steering_wheel_angle'] == pytest.approx(spec.steering_resolution, rel=0.03)
        assert abs(p.bias['steering_wheel_angle']) == pytest.approx(spec.steering_offset, rel=0.01)


def noisy(scenario: str, car: str, sign: float, **kwargs):
    return run_closed_loop(scenario, 'proposed', car, noise=production_noise(sign, seed=7), **kwargs)


def sign_id(sign: float) -> str:
    return 'offsets+' if sign > 0 else 'offsets-'


def cases(scenarios, ci):
    return [pytest.param(s, c, g, id=f'{s}-{c}-{sign_id(g)}',
                         marks=[] if (s, c, g) in ci else [pytest.mark.slow])
            for s in scenarios for c in CARS for g in SIGNS]


NORMAL = ('moderate_lane_change', 'steady_state_circle', 'fmvss126_slowly_increasing_steer')
NORMAL_CI = {('moderate_lane_change', 'd_class_sedan', 1.0), ('steady_state_circle', 'mid_size_suv', -1.0),
             ('steady_state_circle', 'd_class_sedan', 1.0)}


@pytest.mark.parametrize(('scenario', 'car', 'sign'), cases(NORMAL, NORMAL_CI))
def test_no_intervention_in_normal_driving(scenario, car, sign):
    """No corrective moment while |a_y| < 0.5 g (slowly increasing steer goes beyond)."""
    run = noisy(scenario, car, sign)
    mz = run.series(lambda o: o.command.mz)
    ay = np.abs(run.recording.truth['ay'][:len(mz)])
    assert not np.any((mz != 0.0) & (ay < 0.5 * GRAVITY))


LIMIT = ('paper_high_mu_turn_brake', 'paper_low_mu_slalom_brake')
LIMIT_CI = {('paper_high_mu_turn_brake', 'd_class_sedan', 1.0),
            ('paper_high_mu_turn_brake', 'mid_size_suv', -1.0)}


@pytest.mark.parametrize(('scenario', 'car', 'sign'), cases(LIMIT, LIMIT_CI))
def test_estimator_accuracy_with_noise(scenario, car, sign):
    """beta RMS <= 0.5 deg, peak <= max(1 deg, 25 % of the run's peak |beta|), v_x within
    2 % while moving (> 2 m/s)."""
    run = noisy(scenario, car, sign)
    t = run.recording.truth
    n = len(run.outputs)
    moving = t['vx'][:n] > 2.0
    error = np.degrees(run.series(lambda o: o.state.beta) - t['beta'][:n])[moving]
    assert np.sqrt(np.mean(error ** 2)) <= 0.5
    assert np.abs(error).max() <= max(1.0, 0.25 * np.degrees(np.abs(t['beta']).max()))
    vx = run.series(lambda o: o.state.vx)[moving]
    assert np.abs(vx / t['vx'][:n][moving] - 1.0).max() <= 0.02


@pytest.mark.parametrize('car', CARS)
@pytest.mark.parametrize('scale', [0.6, 1.5])
def test_the_identification_drive_with_noise_gets_both_stiffnesses_within_15_percent(car, scale):
    prior = load_vehicle(car)
    calibration = replace(prior, cornering_stiffness_front=scale * prior.cornering_stiffness_front,
                          cornering_stiffness_rear=scale * prior.cornering_stiffness_rear)
    run = noisy('identification_sweep', car, 1.0 if scale < 1.0 else -1.0, esc_vehicle=calibration)
    t = run.recording.truth
    n = len(run.outputs)
    c_true = t['cornering_stiffness'][:n][np.abs(t['ay'][:n]) > 0.5].mean(axis=0)
    est = run.outputs[-1].tires
    assert est.c_front == pytest.approx(c_true[0], rel=0.15)
    assert est.c_rear == pytest.approx(c_true[1], rel=0.15)


@pytest.mark.parametrize('sign', SIGNS, ids=sign_id)
def test_gyro_noise_does_not_drive_the_stiffnesses_to_their_bounds(sign):
    """Steady cornering excites C_f, C_r only through the gyro's noise; the instrumental
    variable keeps them within 20 % of the truth (plain RLS: at the bounds, 3x the prior)."""
    run = noisy('steady_state_circle', 'd_class_sedan', sign)
    t = run.recording.truth
    n = len(run.outputs)
    c_true = t['cornering_stiffness'][:n][np.abs(t['ay'][:n]) > 0.5].mean(axis=0)
    est = run.outputs[-1].tires
    assert not (est.c_front_clamped or est.c_rear_clamped)
    assert est.c_front == pytest.approx(c_true[0], rel=0.2)
    assert est.c_rear == pytest.approx(c_true[1], rel=0.2)
