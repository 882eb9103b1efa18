"""The tire identifier's per-step arithmetic, compiled (``esc_common.jit``): the matched
filters of its regression signals with the axle forces they give, and one
instrumental-variable RLS step of (I2)."""
import math

import numpy as np

from esc_common.jit import njit
from esc_common.vehicle_geometry import axle_lateral_forces


@njit
def matched_step(value: np.ndarray, previous: np.ndarray, signals: np.ndarray, alpha: float,
                 started: bool) -> None:
    """Half-period mean then first-order low-pass of every signal, in place: ``value``
    moves towards (signals + previous) / 2 (starts at ``signals``), ``previous`` becomes
    ``signals``."""
    for i in range(signals.size):
        if started:
            value[i] += alpha * (0.5 * (signals[i] + previous[i]) - value[i])
        else:
            value[i] = signals[i]
        previous[i] = signals[i]


@njit
def regression_sample(value: np.ndarray, previous: np.ndarray, started: bool, alpha: float,
                      ay: float, steer: float, yaw_rate: float, vx: float, fx: np.ndarray,
                      fz: np.ndarray, wheelbase: float, rdot: float, model_rdot: float,
                      mass: float, yaw_inertia: float, lr: float, x: np.ndarray,
                      y: np.ndarray) -> tuple[float, float, float, float, float, float, float,
                                              float, float]:
    """One step of (I2)'s matched filter over [a_y, delta, delta - L r / v_x, F_x, F_z];
    returns the filtered delta - L r / v_x, the axle forces from the filtered balance with
    the gyro's r' and with the instrument's r' (``model_rdot``), and the filtered axle
    loads and longitudinal forces: (z, F_yf, F_yr, F_zf, F_zr, F_xf, F_xr, F_yf,instr,
    F_yr,instr)."""
    raw = np.empty(11)
    raw[0], raw[1], raw[2] = ay, steer, steer - wheelbase * yaw_rate / vx
    raw[3:7] = fx
    raw[7:11] = fz
    matched_step(value, previous, raw, alpha, started)
    f_x, f_z = value[3:7], value[7:11]
    fy_f, fy_r = axle_lateral_forces(mass, yaw_inertia, lr, x, y, value[0], rdot, value[1],
                                     f_x, f_z)
    in_f, in_r = axle_lateral_forces(mass, yaw_inertia, lr, x, y, value[0], model_rdot,
                                     value[1], f_x, f_z)
    return (value[2], fy_f, fy_r, f_z[0] + f_z[1], f_z[2] + f_z[3], f_x[0] + f_x[1],
            f_x[2] + f_x[3], in_f, in_r)


@njit
def friction_sample(value: np.ndarray, previous: np.ndarray, started: bool, alpha: float,
                    ay: float, steer: float, fx: np.ndarray, fz: np.ndarray,
                    lagged_slip: np.ndarray, rdot: float, mass: float, yaw_inertia: float,
                    lr: float, x: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float,
                                                                      float, float, float, float]:
    """One step of the friction sample's matched filter over [a_y, delta, F_x, F_z, the
    lagged axle slip angles]; returns per axle (alpha, F_y, F_z, F_x), front then rear."""
    raw = np.empty(12)
    raw[0], raw[1] = ay, steer
    raw[2:6] = fx
    raw[6:10] = fz
    raw[10:12] = lagged_slip
    matched_step(value, previous, raw, alpha, started)
    f_x, f_z = value[2:6], value[6:10]
    fy_f, fy_r = axle_lateral_forces(mass, yaw_inertia, lr, x, y, value[0], rdot, value[1],
                                     f_x, f_z)
    return (value[10], fy_f, f_z[0] + f_z[1], f_x[0] + f_x[1],
            value[11], fy_r, f_z[2] + f_z[3], f_x[2] + f_x[3])


@njit
def iv_rls_step(theta: np.ndarray, p: np.ndarray, p0_diagonal: np.ndarray, q: np.ndarray,
                h: np.ndarray, zeta: np.ndarray, z: float, noise: float,
                min_information: float, theta_low: float, theta_high: float,
                taught_fraction: float, taught: np.ndarray) -> bool:
    """One IV-RLS step on ``theta`` (regressor ``h``, instrument ``zeta``, measurement
    ``z`` of variance ``noise``) after a random walk ``q``, in place, if the sample's
    information zeta' P zeta / noise reaches ``min_information``; True if it did. The
    covariance is symmetrised and its variances kept at most their initial values
    (``p0_diagonal``, no wind-up); ``taught[i]``: variance i fell by more than
    ``taught_fraction``; C-ratios clipped to [theta_low, theta_high]."""
    n = theta.size
    walked = p.copy()
    for i in range(n):
        walked[i, i] += q[i]
    pz = walked @ zeta
    information = 0.0
    for i in range(n):
        information += zeta[i] * pz[i]
    if information / noise < min_information:
        return False
    gain = pz / (information + noise)
    predicted = 0.0
    for i in range(n):
        predicted += h[i] * theta[i]
    innovation = z - predicted
    for i in range(n):
        theta[i] += gain[i] * innovation
    for i in range(n):
        for j in range(n):
            walked[i, j] -= gain[i] * pz[j]
    scale = np.empty(n)
    for i in range(n):
        scale[i] = math.sqrt(min(p0_diagonal[i] / max(walked[i, i], 1e-300), 1.0))
    for i in range(n):
        before = p[i, i] + q[i]
        for j in range(n):
            p[i, j] = 0.5 * (walked[i, j] + walked[j, i]) * (scale[i] * scale[j])
        taught[i] = (before - p[i, i]) > taught_fraction * before
    for i in range(2):
        theta[i] = min(max(theta[i], theta_low), theta_high)
    return True
