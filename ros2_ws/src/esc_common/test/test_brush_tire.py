"""The controller's brush tire (paper eq. 14-19): analytic limits, friction ellipse,
linearization and inverse."""
import math

import numpy as np
import pytest

from esc_common import brush_tire as bt

C, MU, FZ, CX = 60000.0, 0.85, 4000.0, 120000.0


def test_full_sliding_at_the_analytic_slip_angle():
    alpha_sl = bt.sliding_slip_angle(C, MU, FZ)
    assert math.tan(alpha_sl) == pytest.approx(3 * MU * FZ / C)
    assert bt.lateral_force(alpha_sl, C, MU, FZ) == pytest.approx(MU * FZ, rel=1e-12)
    for alpha in (alpha_sl * 1.01, 0.5, 1.2):
        assert bt.lateral_force(alpha, C, MU, FZ) == pytest.approx(MU * FZ, rel=1e-12)
        assert bt.lateral_force(-alpha, C, MU, FZ) == pytest.approx(-MU * FZ, rel=1e-12)


def test_below_sliding_it_is_the_printed_cubic():
    for alpha in np.linspace(0.001, 0.9 * bt.sliding_slip_angle(C, MU, FZ), 7):
        f = C * math.tan(alpha)
        printed = f - f * f / (3 * MU * FZ) + f ** 3 / (27 * MU ** 2 * FZ ** 2)   # eq. 15
        assert bt.lateral_force(alpha, C, MU, FZ) == pytest.approx(printed, rel=1e-12)


def test_initial_slope_is_the_cornering_stiffness():
    h = 1e-7
    assert (bt.lateral_force(h, C, MU, FZ) - bt.lateral_force(-h, C, MU, FZ)) / (2 * h) \
        == pytest.approx(C, rel=1e-6)


def test_combined_slip_respects_the_friction_ellipse():
    for kappa in np.linspace(-0.99, 0.3, 27):
        for alpha in np.linspace(-0.4, 0.4, 17):
            fx, fy = bt.forces(kappa, math.tan(alpha), CX, C, MU, FZ)
            assert math.hypot(fx, fy) <= MU * FZ * (1 + 1e-12)
    # deep in sliding the force is on the ellipse, pointing like the slip
    kappa, alpha = -0.5, 0.2
    fx, fy = bt.forces(kappa, math.tan(alpha), CX, C, MU, FZ)
    assert math.hypot(fx, fy) == pytest.approx(MU * FZ)
    assert fx / fy == pytest.approx(CX * kappa / (C * math.tan(alpha)))
    # at wheel lock (kappa = -1) the force stays finite and on the ellipse
    fx, fy = bt.forces(-1.0, math.tan(0.05), CX, C, MU, FZ)
    assert math.isfinite(fx) and math.hypot(fx, fy) == pytest.approx(MU * FZ)


def test_available_lateral_force_under_braking():
    assert bt.available_lateral(MU, FZ, 0.0) == pytest.approx(MU * FZ)
    assert bt.available_lateral(MU, FZ, -0.6 * MU * FZ) == pytest.approx(0.8 * MU * FZ)
    assert bt.available_lateral(MU, FZ, -2 * MU * FZ) == 0.0


@pytest.mark.parametrize('alpha0', [0.0, 0.02, 0.05, -0.04, 0.2])
def test_linearization_is_slope_and_intercept(alpha0):
    lin = bt.linearize(alpha0, C, MU, FZ)
    h = 1e-7
    numeric = (bt.lateral_force(alpha0 + h, C, MU, FZ) - bt.lateral_force(alpha0 - h, C, MU, FZ)) / (2 * h)
    assert lin.slope == pytest.approx(numeric, rel=1e-5, abs=1e-3)
    assert lin.slope * alpha0 + lin.intercept == pytest.approx(bt.lateral_force(alpha0, C, MU, FZ))


def test_inverse_solves_back_and_clamps():
    for alpha in np.linspace(-0.95, 0.95, 11) * bt.sliding_slip_angle(C, MU, FZ):
        force = bt.lateral_force(alpha, C, MU, FZ)
        back, clamped = bt.slip_angle_for_force(force, C, MU, FZ)
        assert back == pytest.approx(alpha, abs=1e-12) and not clamped
    back, clamped = bt.slip_angle_for_force(2 * MU * FZ, C, MU, FZ)
    assert clamped and back == pytest.approx(bt.sliding_slip_angle(C, MU, FZ))
    limit = 0.5 * MU * FZ
    back, clamped = bt.slip_angle_for_force(-0.7 * MU * FZ, C, MU, FZ, limit)
    assert clamped and bt.lateral_force(back, C, MU, FZ) == pytest.approx(-limit)


def test_array_versions_match_the_scalar_ones():
    kappa = np.linspace(-0.9, 0.2, 12)
    t = np.tan(np.linspace(-0.3, 0.3, 12))
    fx, fy = bt.forces_array(kappa, t, CX, C, MU, FZ)
    for i in range(12):
        assert (fx[i], fy[i]) == pytest.approx(bt.forces(kappa[i], t[i], CX, C, MU, FZ))
    forces = np.linspace(-4000, 4000, 9)
    alpha, clamped = bt.slip_angle_for_force_array(forces, C, MU, FZ, MU * FZ)
    for i, f in enumerate(forces):
        a, c = bt.slip_angle_for_force(f, C, MU, FZ)
        assert alpha[i] == pytest.approx(a) and clamped[i] == c


def test_per_tire_linearisation_of_two_equal_tires_is_the_axle_curve():
    """Two tires with half the axle's C and load each, no slip ratio: the brush model is
    homogeneous in (C, F_z), so the per-tire sum is the axle curve's eq. 18-19."""
    for alpha in (0.0, 0.02, 0.05, -0.08):
        axle = bt.linearize(alpha, 120000.0, 0.9, 8000.0)
        tires = bt.linearize_axle(alpha, (alpha, alpha), (0.0, 0.0), (4000.0, 4000.0),
                                          120000.0, 60000.0, 0.9)
        assert tires.force == pytest.approx(axle.force, rel=1e-9, abs=1e-9)
        assert tires.slope == pytest.approx(axle.slope, rel=1e-4)   # central difference
        assert tires.intercept == pytest.approx(axle.intercept, rel=1e-4, abs=1e-2)


def test_per_tire_linearisation_sees_braking_and_load_transfer():
    """A braked tire (kappa -0.05) is laterally softer than a free one, and a load moved
    to the outer tire lowers the axle's slope at the limit."""
    free = bt.linearize_axle(0.03, (0.03, 0.03), (0.0, 0.0), (4000.0, 4000.0),
                                     120000.0, 60000.0, 0.9)
    braked = bt.linearize_axle(0.03, (0.03, 0.03), (-0.05, -0.05), (4000.0, 4000.0),
                                       120000.0, 60000.0, 0.9)
    assert braked.slope < free.slope and abs(braked.force) < abs(free.force)
    shifted = bt.linearize_axle(0.03, (0.03, 0.03), (0.0, 0.0), (2000.0, 6000.0),
                                        120000.0, 60000.0, 0.9)
    assert shifted.slope < free.slope
