"""Driver inputs: steering-wheel profiles, brake pedal, speed control, a path follower.

Open-loop profiles are functions of time; the path follower (pure pursuit on a polyline)
closes the loop on the true pose, as a human driver does, at the 50 Hz control rate.
Angles here are steering-wheel angles in rad, positive counter-clockwise (steer left).
"""
from dataclasses import dataclass
import math
from typing import Protocol

import numpy as np


class Steering(Protocol):
    """Steering-wheel angle (rad) at time t; ``open_loop`` profiles ignore the pose."""

    open_loop: bool

    def __call__(self, t: float, pose: 'Pose') -> float: ...


@dataclass(frozen=True)
class Pose:
    """What a closed-loop driver sees: global pose and speed."""

    x: float
    y: float
    yaw: float
    vx: float


@dataclass(frozen=True)
class TableSteering:
    """Piecewise-linear angle over time, held at the ends."""

    open_loop = True

    time: np.ndarray
    angle: np.ndarray

    def __call__(self, t: float, pose: Pose) -> float:
        return float(np.interp(t, self.time, self.angle))


@dataclass(frozen=True)
class SineWithDwell:
    """FMVSS 126 S7.9 sine with dwell: 0.7 Hz sine, 500 ms dwell at the second peak.

    ``direction`` +1 steers counter-clockwise (left) first, -1 clockwise.
    """

    open_loop = True

    amplitude: float
    start: float
    direction: float
    frequency: float = 0.7
    dwell: float = 0.5

    def __call__(self, t: float, pose: Pose) -> float:
        tau = t - self.start
        quarter3 = 0.75 / self.frequency
        w = 2.0 * math.pi * self.frequency
        if tau <= 0.0:
            return 0.0
        if tau <= quarter3:
            value = math.sin(w * tau)
        elif tau <= quarter3 + self.dwell:
            value = -1.0
        elif tau <= 1.0 / self.frequency + self.dwell:
            value = math.sin(w * (tau - self.dwell))
        else:
            value = 0.0
        return self.direction * self.amplitude * value

    @property
    def completion_time(self) -> float:
        """Time the steer returns to zero after the dwell (COS)."""
        return self.start + 1.0 / self.frequency + self.dwell


@dataclass(frozen=True)
class RampSteering:
    """Slowly increasing steer: constant rate from ``start`` up to ``limit``."""

    open_loop = True

    rate: float
    start: float
    limit: float
    direction: float

    def __call__(self, t: float, pose: Pose) -> float:
        return self.direction * min(max(t - self.start, 0.0) * self.rate, self.limit)


@dataclass(frozen=True)
class SineSteering:
    """Slalom: ``cycles`` periods of a sine starting at ``start``."""

    open_loop = True

    amplitude: float
    frequency: float
    start: float
    cycles: float
    direction: float

    def __call__(self, t: float, pose: Pose) -> float:
        tau = t - self.start
        if tau <= 0.0 or tau >= self.cycles / self.frequency:
            return 0.0
        return self.direction * self.amplitude * math.sin(2.0 * math.pi * self.frequency * tau)


@dataclass(frozen=True)
class SweepSteering:
    """Frequency sweep (ISO 7401-style identification drive): a sine whose frequency rises
    linearly from ``f_start`` to ``f_end`` over ``duration`` from ``start``, the phase
    2 pi (f_start tau + (f_end - f_start) tau^2 / (2 duration))."""

    open_loop = True

    amplitude: float
    f_start: float
    f_end: float
    start: float
    duration: float
    direction: float

    def __call__(self, t: float, pose: Pose) -> float:
        tau = t - self.start
        if tau <= 0.0 or tau >= self.duration:
            return 0.0
        phase = self.f_start * tau + 0.5 * (self.f_end - self.f_start) * tau * tau / self.duration
        return self.direction * self.amplitude * math.sin(2.0 * math.pi * phase)


class PathFollower:
    """Pure-pursuit driver on a polyline path (global X, Y in m).

    Look-ahead distance max(min_preview, preview_time * v_x); the steering-wheel angle
    is steering_ratio * atan(wheelbase * curvature), limited to ``max_angle``.
    The nearest path point is searched forward from the last one (deterministic).
    """

    open_loop = False

    def __init__(self, path: np.ndarray, wheelbase: float, steering_ratio: float,
                 preview_time: float, min_preview: float, max_angle: float) -> None:
        self.path = np.asarray(path, dtype=float)
        seg = np.diff(self.path, axis=0)
        self.arc = np.concatenate(([0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))))
        self.wheelbase = wheelbase
        self.ratio = steering_ratio
        self.preview_time = preview_time
        self.min_preview = min_preview
        self.max_angle = max_angle
        self._index = 0

    def __call__(self, t: float, pose: Pose) -> float:
        lo = self._index
        hi = min(lo + 200, len(self.path))
        d2 = (self.path[lo:hi, 0] - pose.x) ** 2 + (self.path[lo:hi, 1] - pose.y) ** 2
        self._index = lo + int(np.argmin(d2))
        preview = max(self.min_preview, self.preview_time * abs(pose.vx))
        s_target = self.arc[self._index] + preview
        tx = float(np.interp(s_target, self.arc, self.path[:, 0]))
        ty = float(np.interp(s_target, self.arc, self.path[:, 1]))
        dx, dy = tx - pose.x, ty - pose.y
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        xb = c * dx + s * dy
        yb = -s * dx + c * dy
        curvature = 2.0 * yb / max(xb * xb + yb * yb, 1e-6)
        angle = self.ratio * math.atan(self.wheelbase * curvature)
        return min(max(angle, -self.max_angle), self.max_angle)


def iso3888_2_path(start_x: float, vehicle_width: float, spacing: float = 0.25,
                   run_out: float = 60.0) -> np.ndarray:
    """Centreline of the ISO 3888-2 double lane change course.

    Sections (length, lane width): 1 entry 12 m, 1.1 b + 0.25; 2 transition 13.5 m;
    3 side lane 11 m, b + 1; 4 transition 12.5 m; 5 exit 12 m, max(1.3 b + 0.25, 3).
    The side lane's centre is offset by w1/2 + 1 m + w3/2 to the left; transitions are
    cosine blends of the centreline.
    """
    w1 = 1.1 * vehicle_width + 0.25
    w3 = vehicle_width + 1.0
    offset = 0.5 * w1 + 1.0 + 0.5 * w3
    marks = np.array([0.0, 12.0, 25.5, 36.5, 49.0, 61.0]) + start_x
    xs = np.arange(-50.0, marks[-1] + run_out, spacing)

    def blend(x: np.ndarray, x0: float, x1: float) -> np.ndarray:
        u = np.clip((x - x0) / (x1 - x0), 0.0, 1.0)
        return 0.5 - 0.5 * np.cos(math.pi * u)

    ys = offset * (blend(xs, marks[1], marks[2]) - blend(xs, marks[3], marks[4]))
    return np.column_stack((xs, ys))


def lane_change_path(start_x: float, offset: float, length: float, spacing: float = 0.25,
                     run_out: float = 200.0) -> np.ndarray:
    """Single lane change: cosine blend of ``offset`` m over ``length`` m from ``start_x``."""
    xs = np.arange(-50.0, start_x + length + run_out, spacing)
    u = np.clip((xs - start_x) / length, 0.0, 1.0)
    return np.column_stack((xs, offset * (0.5 - 0.5 * np.cos(math.pi * u))))


def circle_path(radius: float, direction: float, lead_in: float = 30.0,
                turns: float = 3.0, spacing: float = 0.25) -> np.ndarray:
    """Straight lead-in along +X from X = -10 m to ``lead_in``, then a circle of
    ``radius`` (direction +1 = left)."""
    xs = np.arange(-10.0, lead_in, spacing)
    lead = np.column_stack((xs, np.zeros_like(xs)))
    phi = np.arange(0.0, 2.0 * math.pi * turns, spacing / radius)
    arc = np.column_stack((lead_in + radius * np.sin(phi),
                           direction * radius * (1.0 - np.cos(phi))))
    return np.vstack((lead, arc))


@dataclass
class SpeedControl:
    """Coast, or hold a target speed with a PI throttle until ``release_time``.

    The throttle is released while the driver brakes. Gains in throttle per m/s.
    """

    hold: bool
    target: float
    release_time: float = math.inf
    kp: float = 0.3
    ki: float = 0.1
    _integral: float = 0.0

    def throttle(self, t: float, vx: float, braking: bool, dt: float) -> float:
        if not self.hold or braking or t >= self.release_time:
            return 0.0
        error = self.target - vx
        command = self.kp * error + self.ki * self._integral
        if 0.0 < command < 1.0 or command * error < 0.0:
            self._integral += error * dt        # anti-windup: integrate only when unsaturated
        return min(max(command, 0.0), 1.0)


@dataclass(frozen=True)
class DriverCommand:
    steering_wheel_angle: float   # rad
    throttle: float               # 0..1
    master_pressure: float        # Pa


class Driver:
    """Steering profile + brake pedal (master-cylinder pressure over time) + speed control."""

    def __init__(self, steering: Steering, brake_time: np.ndarray, brake_pressure: np.ndarray,
                 speed: SpeedControl) -> None:
        self.steering = steering
        self.brake_time = brake_time
        self.brake_pressure = brake_pressure
        self.speed = speed

    def master_pressure(self, t: float) -> float:
        return float(np.interp(t, self.brake_time, self.brake_pressure))

    def command(self, t: float, pose: Pose, dt: float) -> DriverCommand:
        pressure = self.master_pressure(t)
        throttle = self.speed.throttle(t, pose.vx, pressure > 0.0, dt)
        return DriverCommand(self.steering(t, pose), throttle, pressure)
