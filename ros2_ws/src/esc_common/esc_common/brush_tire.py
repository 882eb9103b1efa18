"""Combined-slip brush tire model of the controller (paper eq. 14-17) and its uses:
local linearization (eq. 18-19) of an axle curve or per tire, force available under the
friction ellipse, inverse.

Sign convention (ISO 8855): positive slip angle gives positive (leftward) lateral force,
negative slip ratio (braking) gives negative longitudinal force. The scalar functions are
compiled (numba: the hot path of every ESC block, and callable from the supervisor's
compiled maths); ``*_array`` versions take arrays. Squares and cubes are products, not
``**``: numba multiplies where CPython calls pow(), and the two differ in the last bit for
a quarter of all cubes, which the MPC's 10^8 weights made a 1.5e-5 difference of M_z
between the compiled and the pure-Python cores (``test_pipeline_golden``).

The normalised force magnitude of eq. 15 factorises as
    F(f) = mu F_z (1 - (1 - f / (3 mu F_z))^3)   for f < 3 mu F_z,  mu F_z beyond,
which gives the slope dF/df = (1 - f / (3 mu F_z))^2 and a closed-form inverse.
"""
import math
from typing import NamedTuple

import numpy as np

from esc_common.jit import njit

#: smallest 1 + kappa used (kappa -> -1 is wheel lock; the force direction stays finite)
MIN_ROLL = 1e-3


@njit
def force_magnitude(f: float, mu_fz: float) -> float:
    """Eq. 15: resultant brush force for the stiffness-weighted slip f (N)."""
    if mu_fz <= 0.0:
        return 0.0
    u = f / (3.0 * mu_fz)
    if u >= 1.0:
        return mu_fz
    rest = 1.0 - u
    return mu_fz * (1.0 - rest * rest * rest)


@njit
def weighted_slip(force: float, mu_fz: float) -> float:
    """Inverse of eq. 15: the stiffness-weighted slip f that gives ``force`` (signed like
    it), f = 3 mu F_z (1 - (1 - |F| / (mu F_z))^(1/3)), the force capped at the plateau;
    in pure lateral slip f = C tan(alpha)."""
    if mu_fz <= 0.0:
        return 0.0
    ratio = min(abs(force) / mu_fz, 1.0)
    return math.copysign(3.0 * mu_fz * (1.0 - (1.0 - ratio) ** (1.0 / 3.0)), force)


@njit
def forces(kappa: float, tan_alpha: float, c_x: float, c_alpha: float, mu: float,
           fz: float) -> tuple[float, float]:
    """Eq. 14-17: (F_x, F_y) of one tire at slip ratio ``kappa`` and tan(slip angle)."""
    gx = c_x * kappa
    gy = c_alpha * tan_alpha
    g = math.hypot(gx, gy)
    if g == 0.0 or fz <= 0.0:
        return 0.0, 0.0
    f = g / max(1.0 + kappa, MIN_ROLL)          # eq. 14 with the common 1 / (1 + kappa)
    total = force_magnitude(f, mu * fz)
    return total * gx / g, total * gy / g


@njit
def lateral_force(alpha: float, c_alpha: float, mu: float, fz: float) -> float:
    """Pure lateral brush force (kappa = 0) at slip angle ``alpha`` (rad)."""
    t = math.tan(alpha)
    return math.copysign(force_magnitude(c_alpha * abs(t), mu * fz), t)


def sliding_slip_angle(c_alpha: float, mu: float, fz: float) -> float:
    """Slip angle of full sliding: tan(alpha_sl) = 3 mu F_z / C_alpha."""
    return math.atan(3.0 * mu * fz / c_alpha)


class Linearization(NamedTuple):
    """F_y ~= slope * alpha + intercept near alpha0 (eq. 18-19)."""

    slope: float       # N/rad, C_0
    intercept: float   # N, F_y0
    force: float       # N, F_y(alpha0)


@njit
def linearize(alpha0: float, c_alpha: float, mu: float, fz: float) -> Linearization:
    """Local slope and intercept of the lateral force curve at ``alpha0`` (eq. 18-19)."""
    t = math.tan(alpha0)
    mu_fz = mu * fz
    u = c_alpha * abs(t) / (3.0 * mu_fz) if mu_fz > 0.0 else 1.0
    force = lateral_force(alpha0, c_alpha, mu, fz)
    rest = 1.0 - u
    slope = c_alpha * (rest * rest) * (1.0 + t * t) if u < 1.0 else 0.0
    return Linearization(slope, force - slope * alpha0, force)


#: slip-angle step of the per-tire slope's central difference, rad
SLOPE_STEP = 1e-5


@njit
def linearize_axle(alpha_axle: float, alphas: np.ndarray, kappas: np.ndarray, fzs: np.ndarray,
                   c_x: float, c_alpha_tire: float, mu: float) -> Linearization:
    """Eq. 18-19 per tire, summed over an axle: each tire's combined-slip curve (eq. 14-17)
    linearised in the slip angle at its own kappa_i, alpha_i and F_z,i, so that
    F_y,axle ~= slope * alpha_axle + intercept passes through the sum of the tires' forces
    at the current slips with the sum of their slopes (the tires' slip angles differ from
    the axle's by a fixed offset over the step)."""
    slope = force = 0.0
    for i in range(len(alphas)):
        alpha, kappa, fz = alphas[i], kappas[i], fzs[i]
        force += forces(kappa, math.tan(alpha), c_x, c_alpha_tire, mu, fz)[1]
        up = forces(kappa, math.tan(alpha + SLOPE_STEP), c_x, c_alpha_tire, mu, fz)[1]
        down = forces(kappa, math.tan(alpha - SLOPE_STEP), c_x, c_alpha_tire, mu, fz)[1]
        slope += (up - down) / (2.0 * SLOPE_STEP)
    return Linearization(slope, force - slope * alpha_axle, force)


@njit
def linear_slip_ratio(fx: float, c_x: float, fz: float, fz_static: float) -> float:
    """Slip ratio of a tire in its linear range, kappa = F_x / C_x(F_z), with the brush
    model's C_x growing in proportion to the load (``c_x`` at ``fz_static``, F_z at least
    1 N)."""
    return fx / (c_x * max(fz, 1.0) / fz_static)


@njit
def available_lateral(mu: float, fz: float, fx: float) -> float:
    """Friction ellipse: lateral force left when F_x is used, sqrt((mu F_z)^2 - F_x^2)."""
    top = mu * fz
    rest = top * top - fx * fx
    return math.sqrt(rest) if rest > 0.0 else 0.0


@njit
def slip_angle_for_force(force: float, c_alpha: float, mu: float, fz: float,
                         limit: float = math.inf) -> tuple[float, bool]:
    """Inverse of the pure lateral curve: the slip angle giving ``force``.

    The force is clamped to ``limit`` (at most mu F_z; pass the friction-ellipse value
    under braking). Returns (alpha, clamped). At the limit the slip angle is the one of
    full sliding, the smallest angle that delivers it.
    """
    mu_fz = mu * fz
    cap = min(limit, mu_fz)
    if cap <= 0.0:
        return 0.0, True
    clamped = abs(force) >= cap
    return math.copysign(math.atan(weighted_slip(min(abs(force), cap), mu_fz) / c_alpha),
                         force), clamped


def forces_array(kappa, tan_alpha, c_x, c_alpha, mu, fz):
    """Vectorised ``forces`` (numpy broadcasting over any of the arguments)."""
    kappa = np.asarray(kappa, dtype=float)
    gx = c_x * kappa
    gy = c_alpha * np.asarray(tan_alpha, dtype=float)
    g = np.hypot(gx, gy)
    mu_fz = np.maximum(mu * np.asarray(fz, dtype=float), 0.0)
    f = g / np.maximum(1.0 + kappa, MIN_ROLL)
    u = np.minimum(f / np.maximum(3.0 * mu_fz, 1e-12), 1.0)
    total = mu_fz * (1.0 - (1.0 - u) ** 3)
    scale = total / np.maximum(g, 1e-300)
    return scale * gx, scale * gy


@njit
def slip_angle_for_force_array(force: np.ndarray, c_alpha: float, mu: float, fz: float,
                               limit: float) -> tuple[np.ndarray, np.ndarray]:
    """``slip_angle_for_force`` over the array ``force``: (alpha, clamped) arrays."""
    alpha = np.empty(force.shape[0])
    clamped = np.empty(force.shape[0], dtype=np.bool_)
    for i in range(force.shape[0]):
        alpha[i], clamped[i] = slip_angle_for_force(force[i], c_alpha, mu, fz, limit)
    return alpha, clamped
