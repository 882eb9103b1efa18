"""Vehicle state estimator (paper Sec. II, Fig. 1 "Estimators").

From the production sensors it estimates, every 20 ms:
- v_x: a_x integration (v_x' = a_x + r v_y) corrected towards the speed implied by the
  wheels that are free-rolling (little brake pressure, little drive torque); while every
  wheel is braked, towards the braked wheels still in the linear range (F_x and their
  share of the axle's F_y within ``linear_utilisation`` of their grip), each corrected by the slip its force
  implies (kappa = F_x / C_x, C_x scaled with the load); else only the fastest wheel may
  pull the estimate up (a braked wheel is slower than the car), so ESC or driver braking
  cannot drag v_x down.
- v_y by multiple observers (paper ref. [21]): a kinematic observer
  (v_y' = a_y - r v_x, a_y corrected for body roll) and a tire-model observer that
  inverts the brush curve (eq. 14-15) of the least-utilised axle with the identified
  C and mu (v_y = l_r r - v_x tan(alpha_r), or the front-axle form of eq. 5). The model
  observer pulls the kinematic one with a weight that falls from 1 to 0 as that axle
  goes from linear to saturated, so drift is removed in linear driving and the
  short-term kinematics carry the estimate at the limit.
- F_x,i from wheel dynamics: I_w w' = T_drive - K_B P - R F_x.
- F_yf, F_yr from m a_y and I_z r' (eq. 1-2) including the yaw moment of the
  longitudinal forces and the front forces through delta (the digest's estimator note).
- F_z,i with longitudinal and lateral (roll-stiffness distribution) load transfer.
- kappa_i, alpha_i from the wheel-centre velocities (eq. 17).

Sensor offsets (gyro, a_y, a_x with the grade, steering angle) are learnt while driving and
subtracted (sensor_offsets.py; a_x against the R w' of wheels rolling free for
FREE_SETTLE_S, a_x passed through the wheels' derivative filter, so that neither leads).
Every sample first passes the sensor monitor (sensor_monitor.py): the estimator works on
the believed sample, in which faulty channels are substituted or held; with no usable
substitute the state is INVALID (the ESC is passive) until the channel is plausible again
(v_x follows the wheels meanwhile; v_y restarts). The states are bounded: a v_x outside
[-1 m/s, top wheel speed] or a v_y beyond
45 deg of side slip (or non-finite) is re-initialised from the wheels and the tire model.

While a_y is being dequalified (flagged, its samples passing every check for
``dequalification_s``) v_y integrates the substitute; what those samples would have added
to v_y' = a_y - r v_x, carried through the observer's correction (a factor 1 - gain per
step), is kept and added to v_y in the step a_y is believed again: the samples are then
believed, and at the limit, where the tire model no longer corrects v_y, the substitute's
drift would otherwise stay for as long as the car is at the limit. A sample that fails a
check discards it. (Not for the yaw rate: r also enters r' and the axle forces, so its
samples' share of v_y is not the kinematic term alone.)

An a_x newly flagged by a cross-check re-initialises v_x from the wheels (it integrated
the bad a_x until the flag; while every wheel is braked the wheels cannot pull it back,
each looks slipping against it).

Convergence: after (re)initialisation (start, bounds, or an a_y or yaw rate newly flagged
by a cross-check, whose bad values the kinematic observer integrated until the flag) v_y starts from the
tire-model observer when the least-utilised axle is below saturation (else it keeps its
value, 0 at a start), and the state is DEGRADED until that
observer has been trusted for ``convergence_s`` (the sum of its weight x dt over the
steps where its weight is at least 0.5, i.e. the axle is at most 2/3 of the way from
linear to saturated: at the limit the tire model cannot vouch for v_y, so a restart
there stays DEGRADED until the car is back in near-linear driving, and where the model
and the estimate agree within ``convergence_slip``: an error still decaying fast, after a
restart in a spin, is not convergence); a start while
driving straight (|a_y| < 0.3 m/s^2, |r| < 0.01 rad/s, or within the sensors' offset + 3
sigma if that is larger: 0.024 rad/s for the 0.3 deg/s gyro with its 0.5 deg/s offset)
knows v_y = 0 and is OK at once.
"""
from dataclasses import dataclass
import math

import numpy as np

from esc_common.config import spec
from esc_common.signals import BIT, Degraded, SensorSample, StateEstimate, StateStatus, TireEstimate
from esc_common.vehicle import GRAVITY, VehicleParams
from esc_common.vehicle_geometry import axle_lateral_forces, positions
from esc_estimators import estimator_maths as maths
from esc_estimators.estimator_maths import V_MIN
from esc_estimators.filters import FilteredDerivative
from esc_estimators.sensor_monitor import MonitorConfig, MonitorResult, SensorMonitor
from esc_estimators.sensor_offsets import OffsetLearner, Offsets

BETA_BOUND = math.radians(45.0)   # |beta| beyond this is not a state the estimator keeps
STRAIGHT_AY, STRAIGHT_YAW_RATE = 0.3, 0.01   # m/s^2, rad/s: driving straight, v_y = 0
NOISE_SIGMAS = 3.0        # a sensor reading within offset + 3 sigma of zero may be zero
LATERAL_INPUTS = BIT['ay'] | BIT['yaw_rate']   # a new fault of these re-initialises v_y
WHEEL_SPEED_BITS = tuple(BIT[f'wheel_speed[{i}]'] for i in range(4))
#: a wheel's speed and pressure: what makes it a free-rolling reference
FREE_WHEEL_BITS = tuple(BIT[f'wheel_speed[{i}]'] | BIT[f'brake_pressure[{i}]'] for i in range(4))
#: s a wheel must have rolled free before its filtered R w' is an a_x reference (four time
#: constants of the 3 Hz derivative filter: a released wheel spins up from its slip)
FREE_SETTLE_S = 0.2
#: what the wheel forces F_x,i come from (the monitor's wheel-force a_x needs them believed)
FORCE_INPUTS = BIT['engine_torque'] | sum(
    BIT[f'{name}[{i}]'] for name in ('wheel_speed', 'brake_pressure') for i in range(4))
TRUSTED_WEIGHT = 0.5      # the model observer counts towards convergence only from this weight


@dataclass(frozen=True)
class EstimatorConfig(MonitorConfig):
    derivative_cutoff_hz: float = spec('low-pass cut-off of r_dot and wheel accelerations, Hz',
                                       0.5, 50.0)
    speed_gain_free: float = spec('v_x correction gain from free-rolling wheels, 1/s', 0.0, 100.0)
    speed_gain_braked: float = spec('v_x pull-up gain from the fastest braked wheel, 1/s',
                                    0.0, 100.0)
    free_wheel_pressure: float = spec('wheel pressure below which a wheel counts as free, Pa',
                                      0.0, 5e6)
    free_wheel_slip: float = spec('|slip| below which a wheel may correct v_x', 0.0, 0.5)
    free_wheel_acceleration: float = spec('|R w\'| above which a wheel without pressure or '
                                          'drive torque is spinning up after a lock, not rolling '
                                          'free, m/s^2', 0.0, 1000.0)
    free_wheel_drive_slip: float = spec('a driven wheel counts as free while its drive torque '
                                        'would make at most this slip, T / (R C_x)', 0.0, 0.1)
    lateral_gain: float = spec('v_y correction gain of the tire-model observer, 1/s', 0.0, 100.0)
    linear_utilisation: float = spec('axle utilisation |F_y| / F_y,max below which the tire '
                                     'model is fully trusted', 0.0, 1.0,
                                     below='saturated_utilisation', strictly=True)
    saturated_utilisation: float = spec('axle utilisation above which the tire model is not '
                                        'trusted', 0.0, 1.0)
    min_speed: float = spec('below this v_x the estimate is DEGRADED (slip undefined), m/s',
                            0.0, 20.0)
    convergence_s: float = spec('trusted tire-model observer time after (re)initialisation '
                                'before the state is OK, s', 0.0, 10.0)
    convergence_slip: float = spec('a step counts towards convergence only while the tire-model '
                                   'observer and the estimate agree on the side slip within '
                                   'this, rad', 0.0, 0.5)
    offset_time_constant_s: float = spec('time constant of the gyro, a_y, a_x and steering '
                                         'offset learning, s (0: not learnt)', 0.0, 1000.0)
    offset_settle_s: float = spec('straight driving before offsets are learnt, s', 0.0, 10.0)


class VehicleStateEstimator:
    """Stateful estimator; ``update`` takes sample k and the tire parameters of step k-1."""

    def __init__(self, vehicle: VehicleParams, config: EstimatorConfig) -> None:
        if not config.linear_utilisation < config.saturated_utilisation:
            raise ValueError('estimator config: linear_utilisation must be below '
                             'saturated_utilisation')
        self.v = vehicle
        self.cfg = config
        self.x, self.y = positions(vehicle)
        self.kb = np.array(vehicle.brake_gains)
        self.drive_share = np.array(vehicle.drive_share)
        self._roll_gain = vehicle.roll_gain()
        self._lateral_transfer = self._lateral_transfer_per_ay(vehicle)
        self._yaw_acc = FilteredDerivative(config.period, config.derivative_cutoff_hz)
        self._wheel_alpha = FilteredDerivative(config.period, config.derivative_cutoff_hz).alpha
        self._wheel_previous = np.zeros(4)      # the four wheels' FilteredDerivative, as arrays
        self._wheel_acc = np.zeros(4)
        self._wheel_started = False
        self._ax_matched = 0.0                  # a_x through the wheels' derivative filter
        self._ax_previous = 0.0
        self._free_steps = [0, 0, 0, 0]         # steps each wheel has rolled free
        self._free_settle_steps = round(FREE_SETTLE_S / config.period)
        self._beta_rate = FilteredDerivative(config.period, config.derivative_cutoff_hz)
        self.monitor = SensorMonitor(vehicle, config)
        # a start counts as straight ahead while a_y and r read no more than the car's
        # straight-line values or, if larger, what the sensors' offsets and noise can make
        noise = vehicle.sensor_noise
        self._straight_ay = max(STRAIGHT_AY, noise.acceleration_offset
                                + NOISE_SIGMAS * noise.acceleration_std)
        self._straight_r = max(STRAIGHT_YAW_RATE, noise.yaw_rate_offset
                               + NOISE_SIGMAS * noise.yaw_rate_std)
        self.offsets = OffsetLearner(vehicle, config.period, config.offset_time_constant_s,
                                     config.min_speed, STRAIGHT_YAW_RATE, config.offset_settle_s)
        self._vx_max = vehicle.sensor_limits.wheel_speed_max * vehicle.wheel_radius
        self._static_fz = np.array(vehicle.static_loads())
        self.vx: float | None = None
        self.vy = 0.0
        self._trust = 0.0                 # s of trusted model observer since (re)init
        self._init_vy = True
        self._model_ay: float | None = None
        self._model_ax: float | None = None
        self._rdot = 0.0
        self._fz: np.ndarray | None = None
        self._faulty = 0
        self._dequalified_vy = 0.0    # m/s, the a_y samples being dequalified (docstring)

    def _lateral_transfer_per_ay(self, v: VehicleParams) -> tuple[float, float]:
        """Steady load transfer (N per m/s^2) on the front and rear axle (left -, right +)."""
        unsprung = 0.5 * (v.mass - v.sprung_mass)
        roll = self._roll_gain
        front = (v.roll_stiffness_front * roll + v.sprung_mass * v.lr / v.wheelbase
                 * v.roll_centre_height_front + unsprung * v.wheel_radius) / v.track_front
        rear = (v.roll_stiffness_rear * roll + v.sprung_mass * v.lf / v.wheelbase
                * v.roll_centre_height_rear + unsprung * v.wheel_radius) / v.track_rear
        return front, rear

    def reset(self) -> None:
        """Forget the vehicle state (the sensor monitor's faults and memory, and the learnt
        sensor offsets, persist)."""
        self.vx = None
        self.vy = 0.0
        self._trust = 0.0
        self._init_vy = True
        self._model_ay = None
        self._model_ax = None
        self._rdot = 0.0
        self._fz = None
        self._faulty = 0
        self._dequalified_vy = 0.0
        self._yaw_acc.reset()
        self._beta_rate.reset()
        self._wheel_acc = np.zeros(4)
        self._wheel_started = False
        self._ax_matched = 0.0                  # a_x through the wheels' derivative filter
        self._ax_previous = 0.0
        self._free_steps = [0, 0, 0, 0]         # steps each wheel has rolled free

    # ---- one step -------------------------------------------------------------------
    def update(self, raw: SensorSample, tires: TireEstimate) -> StateEstimate:
        v, cfg, dt = self.v, self.cfg, self.cfg.period
        checked = self.monitor.check(raw, self.vx, self._rdot, self._model_ay, tires.mu,
                                     self._fz, self._model_ax)
        if checked.passive:
            # keep a v_x (the monitor's cross-checks need it) from the wheels; v_y restarts
            wheels = np.asarray(checked.sample.wheel_speed, dtype=float)
            wheels = wheels[np.isfinite(wheels)]
            if self.vx is not None and wheels.size:
                self.vx = float(np.median(wheels)) * self.v.wheel_radius
            self._restart_lateral()
            self._model_ax = None
            return self._invalid(raw, f'sensor fault, passive: {checked.passive}', checked)
        s = checked.sample
        new = checked.faulty & ~self._faulty & LATERAL_INPUTS
        if new and any(checked.reasons.get(n, '').startswith('cross_check')
                       for n in ('ay', 'yaw_rate') if new & BIT[n]):
            self._restart_lateral()     # v_y integrated the bad value until the cross-check flagged it
        believed_again = self._faulty & ~checked.faulty
        notes = []
        if checked.faulty & ~self._faulty & BIT['ax'] \
                and checked.reasons.get('ax', '').startswith('cross_check'):
            self.vx = None              # so did v_x: it starts again from the wheels
            notes.append('v_x re-initialised from the wheels (a_x flagged by its cross-check)')
        self._faulty = checked.faulty

        wheel_speed = np.asarray(s.wheel_speed, dtype=float)
        brake_pressure = np.asarray(s.brake_pressure, dtype=float)
        maths.filtered_derivatives(wheel_speed, self._wheel_previous, self._wheel_acc,
                                   self._wheel_started, dt, self._wheel_alpha)
        if self._wheel_started:     # (the difference is half a period late: so is this mean)
            self._ax_matched += self._wheel_alpha * (0.5 * (s.ax + self._ax_previous)
                                                     - self._ax_matched)
        self._ax_previous = s.ax
        self._wheel_started = True
        wdot = self._wheel_acc
        good = {n: not checked.faulty & BIT[n]
                for n in ('yaw_rate', 'ay', 'steering_wheel_angle', 'ax')}
        off = self.offsets.update(s.yaw_rate, self.monitor.wheel_yaw_rate, s.ay,
                                  s.steering_wheel_angle / v.steering_ratio, self.vx, good,
                                  self._ax_matched,
                                  self._free_wheel_acceleration(brake_pressure, checked.faulty))
        delta = s.steering_wheel_angle / v.steering_ratio - off.steer_angle
        r = s.yaw_rate - (off.yaw_rate if good['yaw_rate'] else 0.0)   # (a substitute has none)
        rdot = self._yaw_acc.update(r)
        # (a reading, or a substitute standing for one, has the sensor's offset and roll; the
        # tire model's a_y alone is the body's)
        ay = self._body_ay(s.ay, off.ay) if good['ay'] or checked.ay_reading else s.ay
        ax = s.ax - (off.ax if good['ax'] else 0.0)
        rw = v.wheel_radius

        # longitudinal tire forces from wheel dynamics (brake torque opposes the spin)
        fx = maths.wheel_forces(float(s.engine_torque), v.overall_ratio, v.driveline_efficiency,
                                self.drive_share, self.kb, brake_pressure, wheel_speed,
                                v.wheel_inertia, wdot, rw)

        # vertical loads: static + longitudinal + steady lateral transfer
        dlong = 0.5 * v.mass * v.cg_height * ax / v.wheelbase
        fz = maths.wheel_loads(self._static_fz, dlong, *self._lateral_transfer, ay)

        # axle lateral forces: force and moment balance (eq. 1-2 with F_x terms)
        fy_front, fy_rear = axle_lateral_forces(v.mass, v.yaw_inertia, v.lr, self.x, self.y, ay,
                                                rdot, delta, fx, fz)

        # longitudinal speed
        believed = np.array([not checked.faulty & bit for bit in WHEEL_SPEED_BITS])
        vx = self._update_speed(s, wheel_speed, brake_pressure, ax, r, delta, fx, fz,
                                    (fy_front, fy_rear), tires.mu, believed)
        if not (math.isfinite(vx) and -1.0 <= vx <= self._vx_max):
            notes.append(f'v_x {vx:.3g} m/s out of bounds: re-initialised from the wheels')
            self.vx = None
            vx = self._update_speed(s, wheel_speed, brake_pressure, ax, r, delta, fx, fz,
                                    (fy_front, fy_rear), tires.mu, believed)
            self._restart_lateral()

        # lateral speed: kinematic prediction + tire-model correction
        vy_model, weight = maths.model_lateral_speed(
            vx, r, delta, fy_front, fy_rear, fz, fx, tires.c_front, tires.c_rear, tires.mu, v.lf,
            v.lr, cfg.linear_utilisation, cfg.saturated_utilisation)
        if self._init_vy:
            if weight > 0.0:
                self.vy = vy_model       # (else it keeps its value: 0 after a reset)
            self._init_vy = False
            if abs(ay) < self._straight_ay and abs(r) < self._straight_r:
                self.vy, self._trust = 0.0, cfg.convergence_s    # straight ahead: v_y = 0 is known
        if believed_again & BIT['ay']:
            self.vy += self._dequalified_vy
            self._dequalified_vy = 0.0
        vy_pred = self.vy + dt * (ay - r * vx)
        gain = min(cfg.lateral_gain * dt * weight, 1.0)
        self._keep_dequalified(raw, checked, off, ay, gain)
        self.vy = vy_pred + gain * (vy_model - vy_pred) if vx >= cfg.min_speed else 0.0
        if not (math.isfinite(self.vy) and abs(self.vy) <= max(vx, 1.0) * math.tan(BETA_BOUND)):
            notes.append(f'v_y {self.vy:.3g} m/s out of bounds: re-initialised')
            self._restart_lateral()
            self.vy = vy_model if weight > 0.0 and math.isfinite(vy_model) else 0.0
        agrees = abs(vy_model - vy_pred) <= cfg.convergence_slip * max(vx, 1.0)
        self._trust += weight * dt if weight >= TRUSTED_WEIGHT and agrees else 0.0

        causes, reasons = 0, []
        if checked.faulty:
            causes |= Degraded.SENSOR
            reasons.append('sensor fault, substituted: ' + ', '.join(
                f'{n} ({why})' for n, why in checked.reasons.items()))
        if vx < cfg.min_speed:
            causes |= Degraded.LOW_SPEED
            reasons.append(f'low speed v_x = {vx:.2f} m/s')
        if self._trust < cfg.convergence_s - 1e-9:
            causes |= Degraded.CONVERGING
            reasons.append(f'observer converging ({self._trust:.2f} of {cfg.convergence_s:.2f} s trusted)')
        if notes:
            causes |= Degraded.REINITIALISED
            reasons = notes + reasons
        status = StateStatus.DEGRADED if causes else StateStatus.OK
        reason = '; '.join(reasons)

        beta = math.atan2(self.vy, max(vx, V_MIN))
        beta_dot = self._beta_rate.update(beta)
        slip_ratio, slip_angle = maths.slips(vx, self.vy, r, delta, self.x, self.y, wheel_speed, rw)
        self._rdot = rdot
        self._fz = fz
        self._model_ay = maths.tire_model_ay(delta, fx, fz, slip_ratio, slip_angle,
                                             v.longitudinal_stiffness, tires.c_front,
                                             tires.c_rear, tires.mu, v.mass)
        self._model_ax = None if checked.faulty & FORCE_INPUTS \
            else maths.wheel_force_ax(delta, fx, fy_front, v.mass)
        return StateEstimate(
            step=s.step, time=s.time, status=status, status_reason=reason, vx=vx, vy=self.vy,
            beta=beta, beta_dot=beta_dot, yaw_rate=r, yaw_acceleration=rdot, ax=ax, ay=ay,
            steer_angle=delta, fx=fx, fy_front=fy_front, fy_rear=fy_rear, fz=fz,
            slip_ratio=slip_ratio, slip_angle=slip_angle, sensor_faults=checked.faulty,
            sensor_faults_latched=checked.latched, degraded_causes=causes,
            sensor_faults_cross_check=checked.cross_checked,
            master_cylinder_pressure=s.master_cylinder_pressure,
            brake_pressure=brake_pressure.copy())

    def _restart_lateral(self) -> None:
        self._trust = 0.0
        self._init_vy = True
        self._dequalified_vy = 0.0

    def _body_ay(self, reading: float, offset: float) -> float:
        """The body's a_y from an accelerometer reading less its offset (the sensor rolls
        with the body)."""
        return (reading - offset) / (1.0 + GRAVITY * self._roll_gain)

    def _keep_dequalified(self, raw: SensorSample, checked: MonitorResult, off: Offsets,
                          ay: float, gain: float) -> None:
        """Carry what the samples of a_y being dequalified would have added to v_y (module
        docstring); a failing sample of the flagged channel discards it."""
        if checked.pending & BIT['ay']:
            believed = self._body_ay(raw.ay, off.ay)
            self._dequalified_vy = (1.0 - gain) * (self._dequalified_vy
                                                   + self.cfg.period * (believed - ay))
        elif checked.faulty & BIT['ay']:
            self._dequalified_vy = 0.0

    def _free_wheel_acceleration(self, brake_pressure: np.ndarray, faulty: int) -> float | None:
        """Mean R w' of the wheels that have rolled free (no brake pressure, no drive
        torque, speed and pressure believed) for FREE_SETTLE_S; None if there is none."""
        free = []
        for i in range(4):
            rolling = brake_pressure[i] < self.cfg.free_wheel_pressure \
                and self.drive_share[i] == 0.0 and not faulty & FREE_WHEEL_BITS[i]
            self._free_steps[i] = self._free_steps[i] + 1 if rolling else 0
            if self._free_steps[i] > self._free_settle_steps:
                free.append(self._wheel_acc[i] * self.v.wheel_radius)
        return sum(free) / len(free) if free else None

    def _update_speed(self, s: SensorSample, wheel_speed: np.ndarray, brake_pressure: np.ndarray,
                      ax: float, r: float, delta: float, fx: np.ndarray, fz: np.ndarray,
                      fy_axles: tuple[float, float], mu: float, believed: np.ndarray) -> float:
        """v_x from a_x integration corrected by the believed wheels (a substituted wheel
        speed is not evidence; ``estimator_maths.corrected_speed``); the first step starts
        from the believed wheels' median."""
        cfg, v = self.cfg, self.v
        wheel_vx = maths.wheel_speed_estimates(wheel_speed, v.wheel_radius, self.vy, r, delta,
                                               self.x, self.y)
        if self.vx is None:
            self.vx = float(np.median(wheel_vx[believed] if believed.any() else wheel_vx))
            return self.vx
        wheel_torque = abs(s.engine_torque) * v.overall_ratio * v.driveline_efficiency \
            * self.drive_share
        torque_free = wheel_torque <= cfg.free_wheel_drive_slip * v.wheel_radius \
            * v.longitudinal_stiffness
        self.vx = maths.corrected_speed(
            self.vx, self.vy, cfg.period, ax, r, wheel_vx, self._wheel_acc * v.wheel_radius,
            torque_free, brake_pressure, believed, fx, fz, self._static_fz,
            fy_axles[0], fy_axles[1], mu, v.longitudinal_stiffness, cfg.free_wheel_pressure,
            cfg.free_wheel_slip, cfg.free_wheel_acceleration, cfg.linear_utilisation,
            cfg.speed_gain_free, cfg.speed_gain_braked)
        return self.vx

    def _invalid(self, s: SensorSample, reason: str, checked: MonitorResult) -> StateEstimate:
        zeros = np.zeros(4)
        return StateEstimate(
            step=s.step, time=s.time, status=StateStatus.INVALID, status_reason=reason, vx=0.0,
            vy=0.0, beta=0.0, beta_dot=0.0, yaw_rate=0.0, yaw_acceleration=0.0, ax=0.0, ay=0.0,
            steer_angle=0.0, fx=zeros, fy_front=0.0, fy_rear=0.0, fz=zeros.copy(),
            slip_ratio=zeros.copy(), slip_angle=zeros.copy(), sensor_faults=checked.faulty,
            sensor_faults_latched=checked.latched,
            sensor_faults_cross_check=checked.cross_checked,
            master_cylinder_pressure=0.0,
            brake_pressure=zeros.copy())
