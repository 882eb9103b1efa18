"""Tire identifier: converges on brush-generated data and on Magic Formula plant data,
holds when not excited."""
from dataclasses import replace
import math

import numpy as np
import pytest

from esc_common import brush_tire
from esc_common.config import load_config
from esc_common.signals import BIT, Degraded, StateEstimate, StateStatus
from esc_common.vehicle import load_vehicle
from esc_estimators.tire_identifier import IdentifierConfig, TireIdentifier
from esc_plant_sim.offline import make_plant, run

VEHICLE = load_vehicle('d_class_sedan')
CFG = load_config(IdentifierConfig, 'esc_estimators', 'tire_identifier.yaml', 'tire_identifier')


def sample(step, vx, alpha_f, alpha_r, fy_f, fy_r, fz_f=8800.0, fz_r=6000.0, status=StateStatus.OK,
           steer=None, yaw_rate=0.0, ay=None):
    """A state; by default delta - L r / v_x = alpha_f - alpha_r and a_y = (F_yf + F_yr) / m."""
    return StateEstimate(
        step=step, time=step * 0.02, status=status, status_reason='', vx=vx, vy=0.0, beta=0.0,
        beta_dot=0.0, yaw_rate=yaw_rate, yaw_acceleration=0.0, ax=0.0,
        ay=(fy_f + fy_r) / VEHICLE.mass if ay is None else ay,
        steer_angle=alpha_f - alpha_r if steer is None else steer,
        fx=np.zeros(4), fy_front=fy_f, fy_rear=fy_r,
        fz=np.array([fz_f / 2, fz_f / 2, fz_r / 2, fz_r / 2]), slip_ratio=np.zeros(4),
        slip_angle=np.array([alpha_f, alpha_f, alpha_r, alpha_r]))


def drive(ident, slips, c_f, c_r, mu, vx=20.0, fz_f=8800.0, fz_r=6000.0, offset=0.0):
    """Feed a lagged brush car: per step the axle slip angles (alpha_f, alpha_r); the yaw
    rate follows the yaw balance (trapezoidal, as r' is a backward difference), the steering
    closes (I1); ``offset`` is added to the steering (a sensor offset)."""
    v = VEHICLE
    lag, r, rdot_prev = np.zeros(2), 0.0, 0.0
    tau = v.relaxation_length / vx
    est = ident.last
    for k, slip in enumerate(slips):
        lag += (1.0 - math.exp(-0.02 / tau)) * (np.asarray(slip) - lag)
        fy_f = brush_tire.lateral_force(lag[0], c_f, mu, fz_f)
        fy_r = brush_tire.lateral_force(lag[1], c_r, mu, fz_r)
        rdot = (v.lf * fy_f - v.lr * fy_r) / v.yaw_inertia
        r += 0.01 * (rdot + rdot_prev) if k else 0.0
        rdot_prev = rdot
        est = ident.update(sample(k, vx, slip[0], slip[1], fy_f, fy_r, fz_f, fz_r,
                                  steer=slip[0] - slip[1] + v.wheelbase * r / vx + offset,
                                  yaw_rate=r))
    return est


def sine_slips(steps=400, amplitude=0.1, ratio=0.8, hz=0.4):
    out = []
    for k in range(steps):
        a_f = amplitude * math.sin(2 * math.pi * hz * k * 0.02) * min(1.0, k * 0.02 / 2.0)
        out.append((a_f, ratio * a_f))
    return out


@pytest.mark.parametrize('mu', [0.3, 0.6, 0.85, 1.0])
def test_converges_on_brush_data(mu):
    """A lagged brush tire (the identifier's own model), C_f = 125, C_r = 95 kN/rad, the
    force ratio varying (the rear slip angle 0.5-0.8 of the front's, at 0.25 Hz), which
    separates C_f from C_r. Measured: mu within 0.01 up to 0.85, 1.063 on 1.0 (the bent
    samples there see C 5-6 % low, taught near the linear range's edge); C within 1.5 %
    up to 0.85, -5.4 / -6.0 % on 1.0 (the 2 Hz regression filter and its settling gate
    leave fewer, smaller samples than the former 10 Hz one, which had 5 % on abrupt
    ratio steps)."""
    slips = [(a, (0.65 + 0.15 * math.sin(2 * math.pi * 0.25 * k * 0.02)) * a)
             for k, (a, _) in enumerate(sine_slips())]
    est = drive(TireIdentifier(VEHICLE, CFG), slips, 125000.0, 95000.0, mu)
    assert est.mu == pytest.approx(mu, abs=0.07 if mu >= 1.0 else 0.03)
    assert est.confidence > 0.8
    if mu >= 0.6:            # on low mu the linear range is too short to teach C: held
        rel = 0.07 if mu >= 1.0 else 0.05
        assert est.c_front == pytest.approx(125000.0, rel=rel)
        assert est.c_rear == pytest.approx(95000.0, rel=rel)
        # measured 0.66 / 0.36 on 0.6 (the rear learns least: its linear range is short)
        assert est.excitation_front > 0.5 and est.excitation_rear > 0.3


def test_steady_cornering_teaches_the_understeer_gradient_only():
    """Quasi-steady cornering (F_yf l_f = F_yr l_r, the force ratio fixed) is one equation
    in (C_f, C_r): the understeer gradient is learnt from priors 40 % low, C_f and C_r
    separately are not, and they are held once the direction the data see is known."""
    v = VEHICLE
    ident = TireIdentifier(replace(v, cornering_stiffness_front=0.6 * 125000.0,
                                   cornering_stiffness_rear=0.6 * 95000.0), CFG)
    ratio = 125000.0 * v.lf / (95000.0 * v.lr)
    est = drive(ident, sine_slips(ratio=ratio, amplitude=0.03, hz=0.1), 125000.0, 95000.0, 1.0)
    gradient = v.lr / est.c_front - v.lf / est.c_rear
    assert gradient == pytest.approx(v.lr / 125000.0 - v.lf / 95000.0, rel=0.05)
    assert abs(est.c_front / 125000.0 - 1.0) > 0.1      # not identifiable from these data
    assert est.c_front_held and est.c_rear_held         # the last samples said nothing new


def test_learns_a_steering_offset_in_straight_driving():
    """0.2 deg of road-wheel steering offset (3.2 deg at the steering wheel): straight
    driving teaches it, and the stiffnesses learnt afterwards are not biased by it."""
    offset = math.radians(0.2)
    ident = TireIdentifier(VEHICLE, CFG)
    drive(ident, [(0.0, 0.0)] * 200, 125000.0, 95000.0, 1.0, offset=offset)
    assert ident.last.slip_offset == pytest.approx(offset, rel=0.05)
    slips = [(a, 0.8 * a if k % 100 < 50 else 0.5 * a) for k, (a, _) in enumerate(sine_slips())]
    est = drive(ident, slips, 125000.0, 95000.0, 1.0, offset=offset)
    assert est.c_front == pytest.approx(125000.0, rel=0.05)
    assert est.c_rear == pytest.approx(95000.0, rel=0.05)


def test_mu_never_below_what_the_forces_prove():
    """A bent sample whose slip angle is far too large (a wrong v_y) would pull mu well
    below what the forces show; the axle forces of the last states prove mu >= 0.9 x
    their utilisation."""
    ident = TireIdentifier(VEHICLE, CFG)
    for k in range(20):           # a hard corner: front axle at 0.8 of its load
        est = ident.update(sample(k, 20.0, 0.06, 0.03, 0.8 * 8800.0, 0.6 * 6000.0))
    for k in range(20, 30):       # (friction samples are low-passed: a few in a row)
        est = ident.update(sample(k, 20.0, 0.3, 0.2, 0.8 * 8800.0, 0.6 * 6000.0))
        assert est.mu >= CFG.floor_fraction * 0.8 - 1e-9
    assert est.mu_clamped


def test_a_channel_flagged_late_rolls_the_learning_back():
    """A cross-check flags the yaw rate after 0.4 s of a corrupt signal: with rollback_s
    0.3 the identifier returns to the snapshot taken 0.4 s back (snapshots every 0.1 s, the
    oldest kept), so what the stretch taught C is forgotten and mu is not raised by it."""
    ident = TireIdentifier(VEHICLE, replace(CFG, rollback_s=0.3))
    slips = [(a, 0.8 * a if k % 100 < 50 else 0.5 * a) for k, (a, _) in enumerate(sine_slips(200))]
    before = drive(ident, slips, 125000.0, 95000.0, 1.0)      # steps 0..199
    # corrupt: the yaw rate reads 0 in a steady corner on the linear tire (F = C alpha: the
    # samples must pass the bent veto to teach C; at 3000 N the front reads as bent)
    for k in range(200, 220):
        ident.update(sample(k, 20.0, 0.03, 0.02, 3750.0, 1900.0, steer=0.03, yaw_rate=0.0))
    assert ident.last.c_front != pytest.approx(before.c_front, rel=0.01)
    flagged = replace(sample(220, 20.0, 0.03, 0.02, 3000.0, 2000.0, status=StateStatus.DEGRADED),
                      sensor_faults=BIT['yaw_rate'], sensor_faults_cross_check=BIT['yaw_rate'],
                      degraded_causes=Degraded.SENSOR)
    est = ident.update(flagged)
    assert est.c_front == pytest.approx(before.c_front, rel=1e-12)
    assert est.c_rear == pytest.approx(before.c_rear, rel=1e-12)
    assert est.slip_offset == pytest.approx(before.slip_offset, rel=1e-12)
    assert est.mu <= before.mu + 1e-12


def test_converges_on_magic_formula_plant_data():
    """Slowly increasing steer on mu 1.0, identifier fed with the plant's true signals:
    C = the plant's axle cornering stiffness at the manoeuvre's loads (the plant reports it),
    mu = the road's (the axle's peak over load is a little lower: load transfer)."""
    truth = run(make_plant('fmvss126_slowly_increasing_steer')).truth
    ident = TireIdentifier(VEHICLE, CFG)
    for k in range(len(truth['time'])):
        est = ident.update(StateEstimate(
            step=k, time=truth['time'][k], status=StateStatus.OK, status_reason='',
            vx=truth['vx'][k], vy=truth['vy'][k], beta=truth['beta'][k], beta_dot=0.0,
            yaw_rate=truth['yaw_rate'][k], yaw_acceleration=truth['yaw_acceleration'][k],
            ax=truth['ax'][k], ay=truth['ay'][k], steer_angle=truth['steer_angle'][k],
            fx=truth['fx'][k], fy_front=truth['fy'][k, 0] + truth['fy'][k, 1],
            fy_rear=truth['fy'][k, 2] + truth['fy'][k, 3], fz=truth['fz'][k],
            slip_ratio=truth['slip_ratio'][k], slip_angle=truth['slip_angle'][k]))
    cornering = np.abs(truth['ay']) > 0.5
    c_true = truth['cornering_stiffness'][cornering].mean(axis=0)
    assert est.c_front == pytest.approx(c_true[0], rel=0.10)
    assert est.c_rear == pytest.approx(c_true[1], rel=0.10)
    assert est.mu == pytest.approx(1.0, abs=0.1)


def test_holds_when_not_excited():
    ident = TireIdentifier(VEHICLE, CFG)
    prior = ident.last
    # nearly straight: slips of 1e-5 rad carry no information on C (h' P h / R far below
    # min_information), only on the offset
    est = drive(ident, [(1e-5 * math.sin(0.1 * k), 0.8e-5 * math.sin(0.1 * k)) for k in range(200)],
                110000.0, 100000.0, 1.0, vx=25.0)
    assert est.c_front == pytest.approx(prior.c_front, rel=1e-4)
    assert est.c_rear == pytest.approx(prior.c_rear, rel=1e-4)
    assert est.mu == prior.mu
    assert est.c_front_held and est.c_rear_held and not est.excited
    held = est
    for k in range(50):                                  # excited but too slow
        est = ident.update(sample(k, 5.0, 0.08, 0.06, 6000.0, 4000.0))
    assert (est.c_front, est.c_rear, est.mu) == (held.c_front, held.c_rear, held.mu)
    bad = replace(sample(0, 25.0, 0.08, 0.06, 6000.0, 4000.0), status=StateStatus.INVALID)
    assert ident.update(bad).mu == prior.mu


def test_stays_within_bounds_on_nonsense_data():
    ident = TireIdentifier(VEHICLE, CFG)
    rng = np.random.default_rng(0)
    for k in range(500):
        est = ident.update(sample(k, 20.0, rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
                                  rng.uniform(-3e4, 3e4), rng.uniform(-3e4, 3e4)))
        assert CFG.mu_bounds[0] <= est.mu <= CFG.mu_bounds[1]
        lo, hi = CFG.stiffness_bounds
        assert lo * VEHICLE.cornering_stiffness_front <= est.c_front \
            <= hi * VEHICLE.cornering_stiffness_front
