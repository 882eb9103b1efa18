"""The sensor monitor's per-sample arithmetic, compiled (``esc_common.jit``): the signal
checks of all fourteen channels at once, the wheels' torques and slips, the wheel yaw
rate of an axle and each free wheel against the other three. The decisions (debounce,
fault memory, substitution) stay in ``sensor_monitor.py``."""
import math

import numpy as np

from esc_common.brush_tire import linear_slip_ratio
from esc_common.jit import njit

OK, NOT_FINITE, RANGE, RATE = 0, 1, 2, 3
REASONS = ('', 'not_finite', 'range', 'rate')     # by the codes above


@njit
def signal_checks(x: np.ndarray, low: np.ndarray, high: np.ndarray, rate: np.ndarray,
                  last_good: np.ndarray, last_good_time: np.ndarray, t: float,
                  period: float) -> np.ndarray:
    """Per channel: finite, inside [low, high], and moved no faster than ``rate`` since its
    last plausible value (NaN: none yet). Codes OK, NOT_FINITE, RANGE, RATE."""
    codes = np.zeros(x.size, dtype=np.int64)
    for i in range(x.size):
        if not math.isfinite(x[i]):
            codes[i] = NOT_FINITE
        elif not low[i] <= x[i] <= high[i]:
            codes[i] = RANGE
        elif not math.isnan(last_good[i]):
            elapsed = max(t - last_good_time[i], period)
            if abs(x[i] - last_good[i]) > rate[i] * elapsed:
                codes[i] = RATE
    return codes


@njit
def wheel_torques(engine_torque: float, overall_ratio: float, efficiency: float,
                  drive_share: np.ndarray, brake_gains: np.ndarray, pressure: np.ndarray,
                  signed: bool) -> np.ndarray:
    """N m at each wheel: drive (through the driveline to each wheel's share) plus brake
    (signed: drive positive, brake negative; else both as magnitudes)."""
    drive = engine_torque * overall_ratio * efficiency
    out = np.empty(4)
    for i in range(4):
        brake = brake_gains[i] * max(pressure[i], 0.0)
        out[i] = drive * drive_share[i] - brake if signed else abs(drive) * drive_share[i] + brake
    return out


@njit
def axle_yaw_rate(speeds: np.ndarray, wheel_good: np.ndarray, steer_good: bool, steer: float,
                  torque: np.ndarray, wheel_radius: float, c_x: float, fz: np.ndarray,
                  static_fz: np.ndarray, mu: float, slip_limit: float, track_front: float,
                  track_rear: float) -> float:
    """r from the wheel-speed difference of an axle, v_right - v_left = r x track (x cos
    delta in front), each wheel corrected by its linear-tire slip kappa = T / (R C_x F_z /
    F_z,static); the axle with less slip, if both its wheels are believed, in the linear
    range (|T| / R < mu F_z / 2) and within ``slip_limit``. NaN if neither axle is."""
    kappa = np.empty(4)
    linear = np.empty(4, dtype=np.bool_)
    for i in range(4):
        kappa[i] = linear_slip_ratio(torque[i] / wheel_radius, c_x, fz[i], static_fz[i])
        linear[i] = abs(torque[i]) / wheel_radius < 0.5 * mu * max(fz[i], 0.0)
    rear_slip = max(abs(kappa[2]), abs(kappa[3]))
    front_slip = max(abs(kappa[0]), abs(kappa[1]))
    order = (2, 0) if rear_slip <= front_slip else (0, 2)
    for left in order:
        right = left + 1
        if not (wheel_good[left] and wheel_good[right]) \
                or max(abs(kappa[left]), abs(kappa[right])) > slip_limit \
                or not (linear[left] and linear[right]):
            continue
        if left == 0:
            if not steer_good:
                continue
            track = track_front * math.cos(steer)
        else:
            track = track_rear
        centre_left = speeds[left] * wheel_radius / (1.0 + kappa[left])
        centre_right = speeds[right] * wheel_radius / (1.0 + kappa[right])
        return (centre_right - centre_left) / track
    return math.nan


@njit
def rolling_reference(speeds: np.ndarray, free: np.ndarray, believed: np.ndarray, vx: float,
                      free_slip: float, rolling: np.ndarray) -> tuple[bool, int, float]:
    """The free, believed wheels rolling within ``free_slip`` x v_x (at least 0.3 m/s) of
    v_x, written into ``rolling``: (whether the set changed, how many, their mean speed)."""
    band = max(free_slip * vx, 0.3)
    changed = False
    count = 0
    total = 0.0
    for i in range(4):
        now = free[i] and believed[i] and abs(speeds[i] - vx) < band
        changed = changed or now != rolling[i]
        rolling[i] = now
        if now:
            count += 1
            total += speeds[i]
    return changed, count, total / count if count else math.nan


@njit
def wheel_outliers(speeds: np.ndarray, believed: np.ndarray, testable: np.ndarray,
                   tolerance: float) -> np.ndarray:
    """Each testable wheel against the median of the other three, when those three are
    believed and agree within ``tolerance`` x their median (at least 1 m/s): 1 if it
    differs by more, 0 if not, -1 if not tested."""
    out = np.full(4, -1, dtype=np.int64)
    for i in range(4):
        if not testable[i]:
            continue
        others = np.empty(3)
        n = 0
        for j in range(4):
            if j != i and believed[j]:
                if n < 3:
                    others[n] = speeds[j]
                n += 1
        if n < 3:
            continue
        others.sort()
        scale = tolerance * max(abs(others[1]), 1.0)
        if others[2] - others[0] < scale:
            out[i] = 1 if abs(speeds[i] - others[1]) > scale else 0
    return out
