"""Zero-point offsets of the gyro, the accelerometers and the steering-wheel angle sensor,
learnt while driving as production ESCs learn them.

Learning happens in straight driving only, where the references are exact: the wheel
speeds of a free-rolling axle give a yaw rate of their own, r_wheels = (v_right - v_left) /
track (the sensor monitor's ``wheel_yaw_rate``, each wheel corrected by its linear-tire
slip), without the gyro's offset; the car drives straight while |r_wheels| stays below
``straight_yaw_rate`` and the corrected a_y and road-wheel angle stay within
``LEARNING_AY`` and ``LEARNING_STEER`` (well above the largest offsets). A sample is
learnt from once the car has driven straight for ``settle_s`` before and after it (the
learning runs ``settle_s`` late, so neither a turn-in nor a turn-out is taken for
straight). Then r_gyro - r_wheels is the gyro's offset, a_y reads its offset, and the
road-wheel angle its offset plus L r / v_x (eq. 5-6 at a near-zero slip difference). a_x
less the free-rolling wheels' acceleration R w' (wheels without brake pressure or drive
torque roll without slip) is a_x's offset plus g sin(grade): together what v_x's a_x
integration must not integrate while every wheel brakes (a grade is a constant of the road
to the integration, as the offset is of the sensor). In cornering the wheel reference is
not exact (lateral slip, load-dependent rolling radii): nothing is learnt there.

Each offset is a first-order low-pass of its target with time constant ``time_constant``,
starting from 0 and bounded by twice the calibration's largest offset of that sensor (a
larger one is a sensor fault, the monitor's business). Nothing is learnt from a channel the
monitor flags, nor from a sample whose window (``settle_s`` before and after) holds one
that could not teach that offset (a flagged channel; for a_x, a braked or driven wheel
among the free ones). The corrected signals are what the estimator, and through the state
every block downstream, works with: the v_x integration, and the load transfer too (right
for a sensor offset; on a grade the specific force, not the kinematic a_x, moves the
load, off by m h g sin(grade) / L, about 30 N per axle on a 2 % grade). The bound of twice
the calibration's offset also bounds the grade a_x learns: about 2 % (a_x offset 0.1
m/s^2); beyond it v_x's integration is corrected only in part.
"""
from collections import deque
from dataclasses import dataclass
import math

from esc_common.vehicle import VehicleParams

#: the learnt offset may reach this multiple of the calibration's largest offset
OFFSET_MARGIN = 2.0
LEARNING_AY = 0.5        # m/s^2, |a_y - offset| of straight driving
LEARNING_STEER = 0.01    # rad, |road-wheel angle - offset| of straight driving


@dataclass
class Offsets:
    yaw_rate: float = 0.0          # rad/s
    ay: float = 0.0                # m/s^2
    ax: float = 0.0                # m/s^2 (with the grade's g sin(theta))
    steer_angle: float = 0.0       # rad, road wheel


class OffsetLearner:
    """Learns the offsets of ``Offsets`` from believed samples, one update per step."""

    def __init__(self, vehicle: VehicleParams, period: float, time_constant: float,
                 min_speed: float, straight_yaw_rate: float, settle_s: float) -> None:
        self.v = vehicle
        half = max(1, round(settle_s / period))
        # the last 2 x settle_s + 1 samples: (straight, targets); the centre one is learnt
        self.window: deque[tuple[bool, dict[str, float]]] = deque(maxlen=2 * half + 1)
        self.straight_run = 0            # consecutive straight samples up to now
        self.gain = 1.0 - math.exp(-period / time_constant) if time_constant > 0.0 else 0.0
        self.min_speed = min_speed
        self.straight_yaw_rate = straight_yaw_rate
        noise = vehicle.sensor_noise
        self.bounds = Offsets(yaw_rate=OFFSET_MARGIN * noise.yaw_rate_offset,
                              ay=OFFSET_MARGIN * noise.acceleration_offset,
                              ax=OFFSET_MARGIN * noise.acceleration_offset,
                              steer_angle=OFFSET_MARGIN * noise.steering_offset
                              / vehicle.steering_ratio)
        self.offsets = Offsets()

    def _learn(self, name: str, target: float) -> None:
        bound = getattr(self.bounds, name)
        value = getattr(self.offsets, name)
        value += self.gain * (target - value)
        setattr(self.offsets, name, min(max(value, -bound), bound))

    def update(self, yaw_rate: float, wheel_yaw_rate: float | None, ay: float, steer_angle: float,
               vx: float | None, believed: dict[str, bool], ax: float = 0.0,
               free_wheel_acceleration: float | None = None) -> Offsets:
        """One step with the raw (believed) gyro, a_y, road-wheel angle and a_x and the
        free-rolling wheels' mean R w' (None: no wheel rolls free); ``believed`` names the
        channels the monitor did not flag. Returns the offsets to subtract."""
        off = self.offsets
        straight = wheel_yaw_rate is not None and vx is not None and vx >= self.min_speed \
            and abs(wheel_yaw_rate) < self.straight_yaw_rate and abs(ay - off.ay) < LEARNING_AY \
            and abs(steer_angle - off.steer_angle) < LEARNING_STEER
        targets = {}
        if straight:
            if believed['yaw_rate']:
                targets['yaw_rate'] = yaw_rate - wheel_yaw_rate
            if believed['ay']:
                targets['ay'] = ay
            if believed['steering_wheel_angle']:
                targets['steer_angle'] = steer_angle - self.v.wheelbase * wheel_yaw_rate / vx
            if believed['ax'] and free_wheel_acceleration is not None:
                targets['ax'] = ax - free_wheel_acceleration
        self.window.append((straight, targets))
        self.straight_run = self.straight_run + 1 if straight else 0
        if self.straight_run >= self.window.maxlen:       # the whole window is straight
            for name, target in self.window[len(self.window) // 2][1].items():
                # and the channel believed (a_x: wheels free) over all of it: the filtered
                # a_x and wheel derivatives still carry a brake release or a substitute
                if all(name in sample for _, sample in self.window):
                    self._learn(name, target)
        return off
