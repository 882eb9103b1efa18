"""Offline closed loop, plant + ESC pipeline: the paper's claims as numbers, estimator
accuracy with the ESC braking, no intervention in normal driving, robustness to model
mismatch, safe behaviour on bad input."""
from dataclasses import replace
from functools import cache
import itertools
import math

import numpy as np
import pytest

from esc_common.metrics import SPIN_OUT_BETA, moving
from esc_common.signals import StateStatus
from esc_common.vehicle import load_vehicle
from esc_pipeline.closed_loop import run_closed_loop, summarize
from esc_pipeline.pipeline import EscPipeline
from esc_plant_sim.offline import make_plant, run

HIGH, LOW = 'paper_high_mu_turn_brake', 'paper_low_mu_slalom_brake'
ROAD_MU = {HIGH: 0.85, LOW: 0.3}
SWEEP = (7.0, 7.5, 8.0, 8.5, 9.0)
VEHICLES = ('d_class_sedan', 'mid_size_suv')


@cache
def closed_loop(scenario: str, variant: str, exponent: float | None = None):
    overrides = {'supervisor': {'weight_exponent': exponent}} if exponent is not None else None
    return run_closed_loop(scenario, variant, overrides=overrides)


@cache
def metrics(scenario: str, variant: str, exponent: float | None = None) -> dict:
    return summarize(closed_loop(scenario, variant, exponent))


def test_proposed_prevents_the_high_mu_spin_out():
    assert summarize(run_closed_loop(HIGH, None))['spin_out']        # the car alone spins
    assert metrics(HIGH, 'off')['spin_out']                           # ABS alone does not help
    assert not metrics(HIGH, 'proposed')['spin_out']


def test_proposed_beats_the_conventional_mpc_on_high_mu():
    """Same N, t_p, R and yaw-rate weight (Table I, 10^8): a lower peak |beta| than the
    conventional MPC's with no more integral |M_z| (paper Sec. VII-A; measured 42 % lower
    with 21 % less moment, README). Over a sweep of the
    conventional's weights, every run that spends no more integral |M_z| than the
    proposed ESC has a higher peak |beta|."""
    proposed = metrics(HIGH, 'proposed')
    conventional = metrics(HIGH, 'conventional')
    assert proposed['peak_abs_beta_deg'] < conventional['peak_abs_beta_deg']
    assert proposed['integral_abs_mz'] <= conventional['integral_abs_mz']
    assert proposed['rms_yaw_rate_error'] < conventional['rms_yaw_rate_error']
    frugal = [m for m in (metrics(HIGH, 'conventional', k) for k in SWEEP)
              if m['integral_abs_mz'] <= proposed['integral_abs_mz']]
    assert frugal
    assert all(m['peak_abs_beta_deg'] > proposed['peak_abs_beta_deg'] for m in frugal)


def test_ablations_both_stabilise_better_than_conventional():
    """Fig. 7: the lag alone and beta_d alone each beat the conventional MPC."""
    conventional = metrics(HIGH, 'conventional')['peak_abs_beta_deg']
    for variant in ('lag_only', 'betad_only'):
        m = metrics(HIGH, variant)
        assert not m['spin_out']
        assert m['peak_abs_beta_deg'] < conventional


def first_moment_s(scenario: str, variant: str) -> float:
    run = closed_loop(scenario, variant)
    mz = run.series(lambda o: o.command.mz)
    return float(run.series(lambda o: o.state.time)[np.argmax(mz != 0.0)])


def test_proposed_acts_earlier_than_the_conventional():
    """Fig. 7c: the lag model and beta_d make the proposed MPC ask for a moment earlier.
    The gate acts on each controller's own output, so the variants can differ in when
    they act."""
    assert first_moment_s(HIGH, 'proposed') < first_moment_s(HIGH, 'conventional')


def test_low_mu_tracking_with_no_more_moment():
    """Sec. VII-B: the proposed ESC tracks r_d better than the conventional one, and keeps
    beta near beta_d, at no more moment (measured: 1100 vs 1250 N m peak, 1460 vs 1700
    N m s integral)."""
    proposed, conventional = metrics(LOW, 'proposed'), metrics(LOW, 'conventional')
    assert proposed['rms_yaw_rate_error'] < conventional['rms_yaw_rate_error']
    assert proposed['peak_abs_mz'] <= 1.05 * conventional['peak_abs_mz']
    assert proposed['integral_abs_mz'] <= 1.05 * conventional['integral_abs_mz']

    def beta_tracking(variant):
        run = closed_loop(LOW, variant)
        beta = run.series(lambda o: o.state.beta)
        beta_d = run.series(lambda o: o.command.beta_desired)
        return np.sqrt(np.mean((beta - beta_d) ** 2))
    # the proposed keeps beta nearer beta_d (RMS beta - beta_d measured 0.61 vs 1.05 deg;
    # 0.85 vs 0.74 at 33e112d)
    proposed_tracking = beta_tracking('proposed')
    assert proposed_tracking < beta_tracking('conventional')
    assert proposed_tracking < math.radians(1.0)
    assert proposed['peak_abs_beta_deg'] < 6.0                       # no excessive side slip


@pytest.mark.parametrize('scenario', [HIGH, LOW])
def test_estimator_accuracy_with_the_esc_braking(scenario):
    run = closed_loop(scenario, 'proposed')
    t = run.recording.truth
    n = len(run.outputs)
    ok = moving(t['vx'][:n], t['vy'][:n])
    beta_err = np.degrees(run.series(lambda o: o.state.beta) - t['beta'][:n])[ok]
    assert np.sqrt(np.mean(beta_err ** 2)) <= 1.0 and np.max(np.abs(beta_err)) <= 3.0
    vx_err = np.abs(run.series(lambda o: o.state.vx) - t['vx'][:n]) / t['vx'][:n]
    braking = run.series(lambda o: o.brakes.esc_active)
    assert braking[ok].any()
    assert np.max(vx_err[ok]) <= 0.02 and np.max(vx_err[ok & braking]) <= 0.02


@pytest.mark.parametrize('scenario', [HIGH, LOW])
def test_mu_is_identified_after_1_6_seconds_of_excitation(scenario):
    """Within 0.1 of the road after 80 mu-teaching samples (1.6 s at 50 Hz; low mu has 94 in
    all since a bent sample must fall short of the linear tire by 3 sigma of force noise)."""
    run = closed_loop(scenario, 'proposed')
    mu = run.series(lambda o: o.tires.mu)
    informative = np.cumsum(np.r_[False, np.diff(mu) != 0.0])       # mu-teaching samples
    start = int(np.argmax(informative >= 80))
    assert informative[-1] >= 80
    assert np.max(np.abs(mu[start:] - ROAD_MU[scenario])) <= 0.1


@pytest.mark.parametrize('vehicle', VEHICLES)
@pytest.mark.parametrize('scenario', [HIGH, LOW])
def test_every_vehicle_file_is_stabilised_by_the_same_esc(scenario, vehicle):
    """No gain is fitted to one car: the SUV (heavier, higher C.G., rear drive) gets the
    sedan's ESC configuration and only its own vehicle file."""
    excessive = 6.0                                    # deg, the paper's low-mu claim
    assert summarize(run_closed_loop(scenario, None, vehicle))['peak_abs_beta_deg'] > excessive
    m = summarize(run_closed_loop(scenario, 'proposed', vehicle))
    assert not m['spin_out'] and m['peak_abs_beta_deg'] < excessive


@pytest.mark.parametrize('vehicle', VEHICLES)
@pytest.mark.parametrize('scenario, limit_g', [('fmvss126_slowly_increasing_steer', 0.5),
                                               ('steady_state_circle', None),
                                               ('moderate_lane_change', None)])
def test_no_intervention_in_normal_driving(scenario, limit_g, vehicle):
    run = run_closed_loop(scenario, 'proposed', vehicle)
    t = run.recording.truth
    n = len(run.outputs)
    esc = run.series(lambda o: o.brakes.esc_pressure)
    window = np.ones(n, dtype=bool) if limit_g is None else \
        np.abs(t['ay'][:n]) <= limit_g * 9.80665
    if limit_g is not None:
        window &= np.cumsum(~window) == 0          # up to the first time 0.5 g is passed
    assert window.sum() > 100
    assert np.all(esc[window] == 0.0)


def _mismatch_runs(selection):
    vehicle = load_vehicle('d_class_sedan')
    for scale in selection:
        yield scale, summarize(run_closed_loop(HIGH, 'proposed', esc_vehicle=vehicle.scaled(*scale)))


def test_stabilises_with_ten_percent_model_mismatch():
    for scale, m in _mismatch_runs([(1.1, 1.1, 1.1), (0.9, 0.9, 0.9), (1.1, 0.9, 0.9)]):
        assert not m['spin_out'], scale


@pytest.mark.slow
def test_stabilises_with_every_ten_percent_mismatch_combination():
    for scale, m in _mismatch_runs(itertools.product((0.9, 1.1), repeat=3)):
        assert not m['spin_out'], scale


def test_nan_yaw_rate_during_intervention_is_substituted_and_recovers():
    plant = make_plant(HIGH)
    pipeline = EscPipeline.from_config(plant.scenario.vehicle, 'proposed')
    for _ in range(260):                    # into the braking turn, ESC active
        sample, _ = plant.sample()
        plant.advance(pipeline(sample))
    sample, _ = plant.sample()
    out = pipeline.step(replace(sample, yaw_rate=math.nan))
    # every wheel is braked here: (a_y - v_y') / v_x stands in; the ESC keeps acting
    assert out.state.status == StateStatus.DEGRADED and 'yaw_rate' in out.state.status_reason
    assert out.state.sensor_faults and np.all(np.isfinite(out.brakes.pressure))
    assert abs(out.state.yaw_rate - sample.yaw_rate) < 0.05 and out.command.mz != 0.0
    plant.advance(out.brakes.pressure)
    statuses = []
    for _ in range(30):
        sample, truth = plant.sample()
        out = pipeline.step(sample)
        statuses.append(out.state.status)
        plant.advance(out.brakes.pressure)
    assert abs(truth.beta) < SPIN_OUT_BETA
    assert statuses[-1] == StateStatus.OK and out.state.sensor_faults == 0


def test_slip_limiter_stops_driver_braking_from_locking_on_low_mu():
    """80 bar of driver braking on mu 0.3: without the ESC every wheel locks; with the
    ESC switched off (the slip limiter stays on, as ABS does) the wheels cycle."""
    brake = {'time': [0.0, 1.0, 1.2, 4.0], 'pressure_bar': [0.0, 0.0, 80.0, 80.0]}
    overrides = {'road': {'mu': 0.3}, 'driver.brake': brake, 'duration': 4.0}
    plain = run(make_plant('split_mu_straight_brake', overrides=overrides)).truth
    assert np.all(plain['slip_ratio'][plain['time'] > 2.0] < -0.9)          # locked
    limited = run(make_plant('split_mu_straight_brake', overrides=overrides),
                  EscPipeline.from_config('d_class_sedan', 'off')).truth
    after_first_cycle = limited['time'] > 1.8
    slip = limited['slip_ratio'][after_first_cycle]
    assert np.percentile(slip, 5) > -0.35
    assert slip.min() > -0.5
    assert limited['vx'][-1] < plain['vx'][-1]                               # brakes better
    assert np.all(np.isfinite(limited['vx']))
