"""FMVSS 126 processing and criteria on hand-built signals with known answers."""
import math

import numpy as np
import pytest

from esc_common.vehicle import GRAVITY
from esc_evaluation import fmvss126 as f
from esc_plant_sim.driver import Pose, SineWithDwell

FS = 50.0
T = np.arange(0.0, 6.0, 1.0 / FS)
POSE = Pose(0.0, 0.0, 0.0, 22.0)


def swd(amplitude_deg=100.0, direction=1.0, start=1.0):
    p = SineWithDwell(amplitude=math.radians(amplitude_deg), start=start, direction=direction)
    return np.array([p(t, POSE) for t in T]), p


def test_phaseless_filter_has_no_delay_and_passes_low_frequencies():
    x = np.sin(2 * math.pi * 0.7 * T)
    y = f.phaseless(x, FS, 6.0)
    core = slice(50, -50)
    assert np.max(np.abs(y[core] - x[core])) < 1e-3          # 0.7 Hz through 6 Hz: unchanged
    noise = np.sin(2 * math.pi * 20.0 * T)
    assert np.max(np.abs(f.phaseless(noise, FS, 6.0)[core])) < 1e-3


@pytest.mark.parametrize('direction', [1.0, -1.0])
def test_bos_and_cos_on_a_synthetic_steering_trace(direction):
    steer, profile = swd(100.0, direction)
    zeros = np.zeros_like(T)
    result = f.evaluate_sine_with_dwell(T, steer, zeros + 1e-9, zeros, 100.0, 30.0, 1.0)
    # BOS: 100 sin(2 pi 0.7 t) = 5 deg -> t = asin(0.05) / (2 pi 0.7)
    assert result.bos == pytest.approx(1.0 + math.asin(0.05) / (2 * math.pi * 0.7), abs=2e-3)
    # the steer ends exactly at a zero sample: the interpolation is good to one sample
    assert result.cos == pytest.approx(profile.completion_time, abs=1.0 / FS + 1e-3)
    assert result.direction == ('left' if direction > 0 else 'right')


def test_criteria_on_hand_built_yaw_and_acceleration():
    steer, profile = swd(180.0, 1.0)
    cos = profile.completion_time
    # yaw rate: a negative lobe (the reversal) peaking at -0.6 rad/s, then decaying
    tau = 0.4
    r = np.where(T < cos - 0.5, -0.6 * np.clip((T - 1.5) / 0.5, 0, 1),
                 -0.6 * np.exp(-np.clip(T - (cos - 0.5), 0, None) / tau))
    ay = np.where((T > 1.0) & (T < 2.0), 6.0, 0.0)
    res = f.evaluate_sine_with_dwell(T, steer, r, ay, 180.0, 30.0, 1.0)
    assert res.peak_yaw_rate == pytest.approx(-0.6, rel=0.02)
    assert res.yaw_ratio_1000 == pytest.approx(math.exp(-1.5 / tau), abs=0.02)
    assert res.yaw_ratio_1750 == pytest.approx(math.exp(-2.25 / tau), abs=0.02)
    assert res.passed_1000 and res.passed_1750
    # 6 m/s^2 from t = 1.0 to 2.0: displacement from BOS (about 1.01 s) at BOS + 1.07
    t1 = 2.0 - res.bos
    expected = 0.5 * 6.0 * t1 ** 2 + 6.0 * t1 * (1.07 - t1)
    assert res.lateral_displacement == pytest.approx(expected, rel=0.05)
    assert res.responsiveness_required and res.passed_displacement == (expected >= 1.83)


def test_failing_yaw_ratio_is_reported():
    steer, profile = swd(180.0, 1.0)
    r = np.where(T < 1.5, 0.0, -0.6)                     # never decays: spin-like
    res = f.evaluate_sine_with_dwell(T, steer, r, np.zeros_like(T), 180.0, 30.0, 1.0)
    assert res.yaw_ratio_1000 == pytest.approx(1.0, abs=0.05)
    assert not res.passed_1000 and not res.passed


def test_characteristic_angle_by_regression():
    ay = np.linspace(0.0, 0.5 * GRAVITY, 400)
    steer = 0.5 * ay / GRAVITY + 0.002 * (ay / GRAVITY) ** 2     # rad, gently non-linear
    expected = 0.5 * 0.3 + 0.002 * 0.3 ** 2
    assert f.characteristic_angle(steer, ay, FS) == pytest.approx(expected, rel=0.02)
    with pytest.raises(ValueError, match='0.1-0.375 g'):
        f.characteristic_angle(steer[:50], ay[:50], FS)


def test_amplitude_series_follows_the_rule():
    series = f.amplitude_series(30.0)                     # 6.5A = 195 < 270: up to 270
    assert series[0] == 45.0 and series[1] == 60.0 and series[-1] == 270.0
    assert all(b - a == pytest.approx(15.0) for a, b in zip(series[:-2], series[1:-1], strict=True))
    series = f.amplitude_series(50.0)                     # 6.5A = 325 > 300: capped at 300
    assert series[-1] == 300.0 and max(series) == 300.0
    series = f.amplitude_series(44.0)                     # 6.5A = 286: up to 286
    assert series[-1] == pytest.approx(286.0)
