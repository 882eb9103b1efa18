"""The coordinator's pressure arithmetic per step, compiled (``esc_common.jit``): eq. 38
on the allocated wheels, the hydraulic unit's build and release rates, its pressure limit
and the per-wheel slip limiter."""
import math

import numpy as np

from esc_common.jit import njit


@njit
def finite_total(scalars: float, *arrays: np.ndarray) -> bool:
    """True if ``scalars`` (a sum of scalars) plus every entry of ``arrays`` is finite,
    which it is only if every term is (or the total overflows)."""
    total = scalars
    for values in arrays:
        for x in values:
            total += x
    return math.isfinite(total)


@njit
def esc_pressures(fx: np.ndarray, used: np.ndarray, wheel_radius: float, brake_gains: np.ndarray,
                  driver: float) -> np.ndarray:
    """Eq. 38 on top of the driver's pressure: P = -F_x R / K_B - P_driver on the used
    wheels, never negative; 0 elsewhere."""
    esc = np.zeros(4)
    for i in range(4):
        if used[i]:
            esc[i] = max(-fx[i] * wheel_radius / brake_gains[i] - driver, 0.0)
    return esc


@njit
def rate_limited(esc: np.ndarray, previous: np.ndarray, release_step: float,
                 build_step: float) -> np.ndarray:
    """The ESC share as the hydraulic unit can move it in one period from ``previous``,
    never negative."""
    out = np.empty(4)
    for i in range(4):
        out[i] = max(min(max(esc[i], previous[i] - release_step), previous[i] + build_step), 0.0)
    return out


@njit
def limit_slip(cap: np.ndarray, target: np.ndarray, slip: np.ndarray, measured: np.ndarray,
               threshold: float, release: float, recovery: float,
               max_pressure: float) -> tuple[np.ndarray, np.ndarray]:
    """ABS-like cap per wheel, in place: a wheel slipping beyond ``threshold`` has its cap
    released by ``release`` below what it had (or measures); else the cap recovers by
    ``recovery`` up to ``max_pressure``. Returns the capped targets and which were capped."""
    out = np.empty(4)
    limited = np.zeros(4, dtype=np.bool_)
    for i in range(4):
        if slip[i] < -threshold:
            cap[i] = max(min(cap[i], measured[i]) - release, 0.0)
        else:
            cap[i] = min(cap[i] + recovery, max_pressure)
        limited[i] = target[i] > cap[i]
        out[i] = min(target[i], cap[i])
    return out, limited
