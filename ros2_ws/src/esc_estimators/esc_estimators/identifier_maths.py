"""The tire identifier's per-step arithmetic, compiled (``esc_common.jit``): the matched
filters of its regression signals and one instrumental-variable RLS step of (I2)."""
import math

import numpy as np

from esc_common.jit import njit


@njit
def matched_step(value: np.ndarray, previous: np.ndarray, signals: np.ndarray,
                 alpha: float) -> None:
    """Half-period mean then first-order low-pass of every signal, in place: ``value``
    moves towards (signals + previous) / 2, ``previous`` becomes ``signals``."""
    for i in range(signals.size):
        value[i] += alpha * (0.5 * (signals[i] + previous[i]) - value[i])
        previous[i] = signals[i]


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
