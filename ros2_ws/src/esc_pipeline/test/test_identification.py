"""Tire identification in the closed loop from wrong priors, against the plant's truth
(its effective axle cornering stiffness at the manoeuvre's loads)."""
from dataclasses import replace

import numpy as np
import pytest

from esc_common.vehicle import load_vehicle
from esc_pipeline.closed_loop import run_closed_loop


def identify(scenario: str, car: str, scale: float):
    prior = load_vehicle(car)
    calibration = replace(prior, cornering_stiffness_front=scale * prior.cornering_stiffness_front,
                          cornering_stiffness_rear=scale * prior.cornering_stiffness_rear)
    run = run_closed_loop(scenario, 'proposed', car, esc_vehicle=calibration)
    truth = run.recording.truth
    n = len(run.outputs)
    cornering = np.abs(truth['ay'][:n]) > 0.5
    c_true = truth['cornering_stiffness'][:n][cornering].mean(axis=0)
    return run.outputs[-1].tires, c_true, calibration, prior


def understeer_gradient(v, c_front: float, c_rear: float) -> float:
    return v.mass / v.wheelbase * (v.lr / c_front - v.lf / c_rear)


@pytest.mark.parametrize('car', ['d_class_sedan', 'mid_size_suv'])
@pytest.mark.parametrize('scale', [0.6, 1.5])
def test_a_lane_change_identifies_the_tires_from_wrong_priors(car, scale):
    """After moderate_lane_change: understeer gradient within 5 %, C_f and C_r within
    20 % and closer to the truth than the prior."""
    est, c_true, calibration, v = identify('moderate_lane_change', car, scale)
    assert understeer_gradient(v, est.c_front, est.c_rear) == pytest.approx(
        understeer_gradient(v, *c_true), rel=0.05)
    for got, true, prior in ((est.c_front, c_true[0], calibration.cornering_stiffness_front),
                             (est.c_rear, c_true[1], calibration.cornering_stiffness_rear)):
        assert got == pytest.approx(true, rel=0.20)
        assert abs(got - true) < abs(prior - true)


@pytest.mark.parametrize('car', ['d_class_sedan', 'mid_size_suv'])
@pytest.mark.parametrize('scale', [0.6, 1.5])
def test_the_identification_drive_gets_both_stiffnesses_within_ten_percent(car, scale):
    """The shipped identification drive (steering sweep 0.2-0.8 Hz at 80 km/h)."""
    est, c_true, _, _ = identify('identification_sweep', car, scale)
    assert est.c_front == pytest.approx(c_true[0], rel=0.10)
    assert est.c_rear == pytest.approx(c_true[1], rel=0.10)


@pytest.mark.parametrize('scale', [0.6, 1.5])
def test_the_iso_lane_change_identifies_the_sedan_within_ten_percent(scale):
    est, c_true, _, _ = identify('iso3888_2_double_lane_change', 'd_class_sedan', scale)
    assert est.c_front == pytest.approx(c_true[0], rel=0.10)
    assert est.c_rear == pytest.approx(c_true[1], rel=0.10)


@pytest.mark.parametrize('scenario', ['paper_high_mu_turn_brake', 'paper_low_mu_slalom_brake'])
def test_mu_is_never_below_what_the_forces_prove(scenario):
    """At every step the mu used is >= 0.9 x the largest axle sqrt(F_x^2 + F_y^2) / F_z of
    the states it was made from (3-step mean), and at the end within 0.1 of the road."""
    run = run_closed_loop(scenario, 'proposed')
    used = run.series(lambda o: o.tires.mu)
    util = run.series(lambda o: max(
        np.hypot(o.state.fx[0] + o.state.fx[1], o.state.fy_front) / (o.state.fz[0] + o.state.fz[1]),
        np.hypot(o.state.fx[2] + o.state.fx[3], o.state.fy_rear) / (o.state.fz[2] + o.state.fz[3])))
    mean3 = np.convolve(util, np.ones(3) / 3.0)[:len(util)]
    assert np.all(used[1:] >= 0.9 * mean3[:-1])
    road = run.recording.truth['mu'][len(used) - 1].mean()
    assert used[-1] == pytest.approx(road, abs=0.1)


PRIORS = {'C x0.6': 0.6, 'C x1.5': 1.5, 'mu prior 0.5': 0.5, 'mu prior 1.2': 1.2}
#: measured misses (README): the peak |beta| is 1.16 deg above the nominal-prior run's on
#: high mu from a mu prior of 0.5 (C is learnt only once mu has risen: the near-linear test
#: is relative to the identified mu) and 0.63 deg above it on low mu from C x0.6
WRONG_PRIOR_MISSES = {('paper_high_mu_turn_brake', 'mu prior 0.5'),
                      ('paper_low_mu_slalom_brake', 'C x0.6')}
WRONG_PRIOR_CASES = [
    pytest.param(s, p, id=f'{s}-{p}', marks=[pytest.mark.xfail(strict=True, reason='README')]
                 if (s, p) in WRONG_PRIOR_MISSES else [])
    for s in ('paper_high_mu_turn_brake', 'paper_low_mu_slalom_brake') for p in PRIORS]


@pytest.mark.parametrize(('scenario', 'prior'), WRONG_PRIOR_CASES)
def test_wrong_priors_cost_no_side_slip(scenario, prior):
    """C priors x0.6 / x1.5 and mu priors 0.5 / 1.2: peak |beta| within 0.5 deg of the
    nominal-prior run (the moment is not yet within 15 % on high mu: README)."""
    v = load_vehicle('d_class_sedan')
    factor = PRIORS[prior]
    changes = {'mu_prior': factor} if prior.startswith('mu') else {
        'cornering_stiffness_front': factor * v.cornering_stiffness_front,
        'cornering_stiffness_rear': factor * v.cornering_stiffness_rear}

    def peak(calibration):
        run = run_closed_loop(scenario, 'proposed', 'd_class_sedan', esc_vehicle=calibration)
        return np.degrees(np.abs(run.recording.truth['beta']).max())
    assert abs(peak(replace(v, **changes)) - peak(v)) <= 0.5


@pytest.mark.parametrize('noise', [None, 1.0, -1.0], ids=['clean', 'offsets+', 'offsets-'])
def test_a_friction_drop_in_a_held_turn_is_identified_within_half_a_second(noise):
    """mu_step_turn: from 0.5 s after the front wheels reach the ice to the end, the mu used
    is within 0.1 of the new road (0.15 with the production sensors). No axle's state reads
    as bent there (the v_y observer inverts the tire with the old mu): the slip-angle
    difference (I3) shows it."""
    from esc_plant_sim.sensors import production_noise
    run = run_closed_loop('mu_step_turn', 'proposed',
                          noise=None if noise is None else production_noise(noise))
    used = run.series(lambda o: o.tires.mu)
    road = run.recording.truth['mu'][:len(used)]
    reached = int(np.argmax(road[:, 0] < road[0, 0]))
    assert reached > 0
    period = float(np.diff(run.recording.truth['time'][:2])[0])
    settled = reached + round(0.5 / period)
    tolerance = 0.1 if noise is None else 0.15
    assert np.all(np.abs(used[settled:] - road[settled:, 0]) <= tolerance)
    assert np.all(used[:reached] >= road[0, 0] - tolerance)    # not lowered on the dry road
