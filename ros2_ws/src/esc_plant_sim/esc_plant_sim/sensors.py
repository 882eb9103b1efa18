"""Production-car sensor set with optional seeded noise, offsets, quantisation and
tooth-edge wheel speeds."""
from dataclasses import dataclass, field
import math

import numpy as np

from esc_common.signals import SensorSample

CHANNELS = ('steering_wheel_angle', 'wheel_speed', 'engine_torque', 'master_cylinder_pressure',
            'brake_pressure', 'ax', 'ay', 'yaw_rate')
PROFILES = ('production_plus', 'production_minus')


@dataclass(frozen=True)
class SensorNoise:
    """Per channel (SI units of the channel): Gaussian standard deviation, constant bias
    (offset) and quantisation step (applied last); wheel speeds from the edges of an
    ``encoder_teeth`` ring (0: the true speed); seeded."""

    std: dict[str, float] = field(default_factory=dict)
    bias: dict[str, float] = field(default_factory=dict)
    seed: int = 0
    resolution: dict[str, float] = field(default_factory=dict)
    encoder_teeth: int = 0

    def __post_init__(self) -> None:
        for table in (self.std, self.bias, self.resolution):
            for name, value in table.items():
                if name not in CHANNELS:
                    raise ValueError(f'sensor noise: unknown channel {name!r}; known: {CHANNELS}')
                if not math.isfinite(value):
                    raise ValueError(f'sensor noise: {name} = {value!r} is not finite')
        for kind, table in (('std', self.std), ('resolution', self.resolution)):
            for name, value in table.items():
                if value < 0.0:
                    raise ValueError(f'sensor noise: {kind} of {name} = {value!r} is negative')
        if self.encoder_teeth < 0:
            raise ValueError(f'sensor noise: encoder_teeth = {self.encoder_teeth} is negative')

    @property
    def enabled(self) -> bool:
        return any(self.std.values()) or any(self.bias.values()) \
            or any(self.resolution.values()) or self.encoder_teeth > 0


def production_noise(sign: float = 1.0, seed: int = 0) -> SensorNoise:
    """The production sensor set the ESC's thresholds are designed for (the adaptive-ESC
    issue's criteria): yaw-rate gyro 0.3 deg/s 1 sigma with a 0.5 deg/s offset;
    accelerometers 0.05 m/s^2 with 0.1 m/s^2; steering-wheel angle in 0.1 deg steps with a
    2 deg offset; wheel speeds from 48-tooth encoders. Every offset has the sign of ``sign``."""
    sign = math.copysign(1.0, sign)
    return SensorNoise(
        std={'yaw_rate': math.radians(0.3), 'ax': 0.05, 'ay': 0.05},
        bias={'yaw_rate': sign * math.radians(0.5), 'ax': sign * 0.1, 'ay': sign * 0.1,
              'steering_wheel_angle': sign * math.radians(2.0)},
        seed=seed, resolution={'steering_wheel_angle': math.radians(0.1)}, encoder_teeth=48)


def noise_profile(name: str, seed: int = 0) -> SensorNoise:
    """A named sensor set: ``production_plus`` / ``production_minus`` (offsets > 0 / < 0)."""
    if name not in PROFILES:
        raise ValueError(f'sensor noise profile {name!r} is not one of {list(PROFILES)}')
    return production_noise(1.0 if name == 'production_plus' else -1.0, seed)


class ToothEncoder:
    """Wheel speeds as an ABS wheel-speed sensor gives them: the times of the tooth edges
    passing the sensor in each sample period, speed = (edges - 1) x pitch / (last edge -
    first edge); one edge in the period: the pitch over the time since the edge before; none:
    the last speed, or pitch / time since the last edge once that is lower (a stopping
    wheel). Edge times come from the wheel angle interpolated between samples (the speed
    changes little in 20 ms). A passive sensor counts edges either way round: the sign is
    the wheel's."""

    def __init__(self, teeth: int) -> None:
        self.pitch = 2.0 * math.pi / teeth
        self.time: float | None = None
        self.omega = np.zeros(4)
        self.travel = np.zeros(4)             # rad turned since the start, either way round
        self.last_edge = np.zeros(4)          # s, time of the latest edge
        self.speed = np.zeros(4)              # rad/s, last measured magnitude

    def measure(self, time: float, omega: np.ndarray) -> np.ndarray:
        omega = np.asarray(omega, dtype=float)
        if self.time is None:                 # the sensor ran before: an edge just now
            self.time, self.omega = time, omega.copy()
            self.last_edge[:] = time
            self.speed = np.abs(omega)
            return omega.copy()
        dt = time - self.time
        turned = 0.5 * np.abs(self.omega + omega) * dt
        for i in range(4):
            first = math.floor(self.travel[i] / self.pitch) + 1
            last = math.floor((self.travel[i] + turned[i]) / self.pitch)
            if last >= first:
                edges = self.time + dt * (np.arange(first, last + 1) * self.pitch
                                          - self.travel[i]) / turned[i]
                if edges.size >= 2:
                    self.speed[i] = (edges.size - 1) * self.pitch / (edges[-1] - edges[0])
                else:
                    self.speed[i] = self.pitch / (edges[0] - self.last_edge[i])
                self.last_edge[i] = edges[-1]
            else:
                self.speed[i] = min(self.speed[i], self.pitch / (time - self.last_edge[i]))
        self.travel += turned
        self.time, self.omega = time, omega.copy()
        return np.copysign(self.speed, omega)


class SensorModel:
    """Applies the noise to true signals; the random stream depends only on the seed."""

    def __init__(self, noise: SensorNoise | None) -> None:
        self.noise = noise or SensorNoise()
        self._rng = np.random.default_rng(self.noise.seed)
        self._encoder = ToothEncoder(self.noise.encoder_teeth) if self.noise.encoder_teeth else None

    def corrupt(self, sample: SensorSample) -> SensorSample:
        if not self.noise.enabled:
            return sample
        values = {}
        for name in CHANNELS:
            value = getattr(sample, name)
            if name == 'wheel_speed' and self._encoder is not None:
                value = self._encoder.measure(sample.time, value)
            std = self.noise.std.get(name, 0.0)
            bias = self.noise.bias.get(name, 0.0)
            step = self.noise.resolution.get(name, 0.0)
            shape = np.shape(value)
            value = value + bias + (self._rng.normal(0.0, std, shape) if std else 0.0)
            if step:
                value = np.round(value / step) * step
            values[name] = float(value) if not shape else value
        for name in ('master_cylinder_pressure',):
            values[name] = max(values[name], 0.0)
        values['brake_pressure'] = np.maximum(values['brake_pressure'], 0.0)
        return SensorSample(step=sample.step, time=sample.time, **values)
