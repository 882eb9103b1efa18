"""FMVSS 126 (49 CFR 571.126 S5.2, S7.6, S7.9, S7.11) / UN GTR 8 data processing and
criteria, on plain arrays (no ROS).

- Filters: 12-pole phaseless Butterworth = a 6th-order Butterworth run forward and
  backward; 10 Hz for the steering-wheel angle, 6 Hz for lateral acceleration, yaw
  rate and speed.
- Zeroing: the mean over static pre-test data is removed.
- A (slowly increasing steer): the steering angle at 0.3 g from a linear regression of
  filtered steering angle on filtered lateral acceleration over 0.1-0.375 g.
- BOS: first time the filtered, zeroed steering reaches 5 deg in the direction of the
  first steer (interpolated). COS: the time it returns to zero after the dwell
  (interpolated). Peak yaw rate: the first local peak produced by the reversal (the
  second steering lobe's sign).
- Criteria: yaw rate at COS + 1.000 s <= 35 % of the peak, at COS + 1.750 s <= 20 %;
  lateral displacement (double integral of corrected a_y from BOS) at BOS + 1.07 s
  >= 1.83 m (GVWR <= 3500 kg) for amplitudes >= 5A.
"""
from dataclasses import asdict, dataclass
import math

import numpy as np
from scipy.signal import butter, sosfiltfilt

from esc_common.vehicle import GRAVITY
from esc_evaluation.run_data import RunData

DEG = math.pi / 180.0
STEER_CUTOFF_HZ = 10.0
MOTION_CUTOFF_HZ = 6.0
BOS_THRESHOLD = 5.0 * DEG
YAW_RATIO_1000 = 0.35
YAW_RATIO_1750 = 0.20
DISPLACEMENT_TIME = 1.07
DISPLACEMENT_MIN = 1.83          # m, GVWR <= 3500 kg
RESPONSIVENESS_FROM = 5.0        # x A
STATIC_MARGIN = 0.25             # s before the steer that still counts as static


def phaseless(x: np.ndarray, fs: float, cutoff_hz: float) -> np.ndarray:
    """12-pole phaseless Butterworth low-pass (6th order, forward and backward)."""
    sos = butter(6, cutoff_hz, fs=fs, output='sos')
    return sosfiltfilt(sos, np.asarray(x, dtype=float))


def zeroed(x: np.ndarray, t: np.ndarray, static_until: float) -> np.ndarray:
    """Remove the sensor offset: the mean over the static data before ``static_until``."""
    static = t < static_until
    return x - (np.mean(x[static]) if static.any() else 0.0)


def _crossing(t: np.ndarray, x: np.ndarray, level: float, start: int, rising: bool) -> float | None:
    """Interpolated time of the first crossing of ``level`` from index ``start``."""
    y = x[start:] - level
    idx = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0) if rising else (y[:-1] > 0.0) & (y[1:] <= 0.0))[0]
    if not idx.size:
        return None
    i = start + int(idx[0])
    return float(t[i] + (level - x[i]) * (t[i + 1] - t[i]) / (x[i + 1] - x[i]))


def characteristic_angle(steer: np.ndarray, ay: np.ndarray, fs: float) -> float:
    """Steering-wheel angle (rad) at 0.3 g of one slowly-increasing-steer run."""
    s = np.abs(phaseless(steer, fs, STEER_CUTOFF_HZ))
    a = np.abs(phaseless(ay, fs, MOTION_CUTOFF_HZ))
    window = (a >= 0.1 * GRAVITY) & (a <= 0.375 * GRAVITY)
    if window.sum() < 10:
        raise ValueError('slowly increasing steer: the run never spans 0.1-0.375 g')
    slope, intercept = np.polyfit(a[window], s[window], 1)
    return float(slope * 0.3 * GRAVITY + intercept)


@dataclass(frozen=True)
class SwdResult:
    amplitude_deg: float
    direction: str
    bos: float
    cos: float
    peak_yaw_rate: float
    yaw_ratio_1000: float
    yaw_ratio_1750: float
    lateral_displacement: float
    responsiveness_required: bool
    passed_1000: bool
    passed_1750: bool
    passed_displacement: bool

    @property
    def passed(self) -> bool:
        return self.passed_1000 and self.passed_1750 and self.passed_displacement

    def as_dict(self) -> dict:
        return {**asdict(self), 'passed': self.passed}


def corrected_ay(ay: np.ndarray, roll: np.ndarray) -> np.ndarray:
    """Lateral acceleration corrected for roll (the accelerometer rolls with the body;
    the test instrumentation measures roll) and placed at the C.G. (it is)."""
    return (np.asarray(ay) - GRAVITY * np.sin(roll)) / np.cos(roll)


def evaluate_sine_with_dwell(t: np.ndarray, steer: np.ndarray, yaw_rate: np.ndarray,
                             ay_corrected: np.ndarray, amplitude_deg: float, a_deg: float,
                             steer_start: float) -> SwdResult:
    """Verdict of one sine-with-dwell run from its time series (SI units)."""
    fs = 1.0 / float(np.median(np.diff(t)))
    # static data: up to a quarter second before the steer (the phaseless filter smears
    # the steer's onset backwards in time by some tens of milliseconds)
    static = steer_start - STATIC_MARGIN
    s = zeroed(phaseless(steer, fs, STEER_CUTOFF_HZ), t, static)
    r = zeroed(phaseless(yaw_rate, fs, MOTION_CUTOFF_HZ), t, static)
    a = zeroed(phaseless(ay_corrected, fs, MOTION_CUTOFF_HZ), t, static)
    start = int(np.searchsorted(t, static))
    beyond = np.nonzero(np.abs(s[start:]) >= BOS_THRESHOLD)[0]
    if not beyond.size:
        raise ValueError('sine with dwell: the steering never reaches 5 deg')
    sign = 1.0 if s[start + int(beyond[0])] > 0.0 else -1.0      # direction of the first steer
    first_lobe = beyond
    bos = _crossing(t, sign * s, BOS_THRESHOLD, start, rising=True)
    # the second lobe (opposite sign) and its dwell; COS: back to zero after it
    second = int(np.argmin(sign * s[start:])) + start
    cos = _crossing(t, sign * s, 0.0, second, rising=True)
    if bos is None or cos is None:
        raise ValueError('sine with dwell: BOS or COS not found')
    # peak yaw rate produced by the reversal: first local extremum of the second lobe's sign
    reversal = _crossing(t, sign * s, 0.0, start + int(first_lobe[0]), rising=False)
    i0 = int(np.searchsorted(t, reversal))
    lobe = -sign * r[i0:]
    local = np.nonzero((lobe[1:-1] >= lobe[:-2]) & (lobe[1:-1] > lobe[2:]) & (lobe[1:-1] > 0.0))[0]
    peak_index = i0 + 1 + int(local[0]) if local.size else i0 + int(np.argmax(lobe))
    peak = float(r[peak_index])
    r1000 = float(np.interp(cos + 1.0, t, r)) / peak if peak else math.inf
    r1750 = float(np.interp(cos + 1.75, t, r)) / peak if peak else math.inf
    # lateral displacement: double integral of corrected a_y from BOS
    after = t >= bos
    ta, aa = t[after], a[after]
    v = np.concatenate(([0.0], np.cumsum(0.5 * (aa[1:] + aa[:-1]) * np.diff(ta))))
    y = np.concatenate(([0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(ta))))
    displacement = float(abs(np.interp(bos + DISPLACEMENT_TIME, ta, y)))
    required = amplitude_deg >= RESPONSIVENESS_FROM * a_deg - 1e-9
    return SwdResult(
        amplitude_deg=amplitude_deg, direction='left' if sign > 0 else 'right', bos=bos, cos=cos,
        peak_yaw_rate=peak, yaw_ratio_1000=r1000, yaw_ratio_1750=r1750,
        lateral_displacement=displacement, responsiveness_required=bool(required),
        passed_1000=bool(r1000 <= YAW_RATIO_1000), passed_1750=bool(r1750 <= YAW_RATIO_1750),
        passed_displacement=bool(not required or displacement >= DISPLACEMENT_MIN))


def amplitude_series(a_deg: float) -> list[float]:
    """1.5A, 2A, ... in 0.5A steps up to the larger of 6.5A and 270 deg; a step beyond
    300 deg is replaced by a last run at 300 deg."""
    limit = max(6.5 * a_deg, 270.0)
    out: list[float] = []
    k = 3                                  # 1.5 = 3 x 0.5
    while True:
        amp = 0.5 * k * a_deg
        if amp > limit + 1e-9:
            if out[-1] < min(limit, 300.0) - 1e-9:
                out.append(round(min(limit, 300.0), 1))
            break
        if amp > 300.0 + 1e-9:
            if out[-1] < 300.0:
                out.append(300.0)
            break
        out.append(round(amp, 1))
        k += 1
    return out


def sis_angle_deg(run: RunData) -> float:
    """A of one slowly-increasing-steer run (deg), from its sensors and roll."""
    fs = 1.0 / float(np.median(np.diff(run.time)))
    return math.degrees(characteristic_angle(run.sensors['steering_wheel_angle'],
                                             corrected_ay(run.sensors['ay'], run.truth['roll']), fs))


def swd_result(run: RunData, amplitude_deg: float, a_deg: float, steer_start: float) -> SwdResult:
    """The verdict of one recorded sine-with-dwell run."""
    return evaluate_sine_with_dwell(run.time, run.sensors['steering_wheel_angle'],
                                    run.sensors['yaw_rate'],
                                    corrected_ay(run.sensors['ay'], run.truth['roll']),
                                    amplitude_deg, a_deg, steer_start)
