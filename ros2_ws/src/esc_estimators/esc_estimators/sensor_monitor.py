"""Sensor plausibility monitor of the estimator (production-ESC style signal monitoring).

Every signal of a SensorSample is checked before the estimator believes it:

1. **Signal checks**, each sample: finite, inside the physical range of the vehicle
   file's ``sensors`` section, and changing no faster than its rate limit (from the last
   plausible value, so a signal cannot creep back through a fault). Detected in the
   sample it happens (20 ms).
2. **Model cross-checks** (analytical redundancy), qualified over ``qualification_s``:
   - yaw rate against two references: the kinematic yaw rate of a free-rolling axle,
     r_w = (v_right - v_left) / track, and r_ay = a_y / v_x. The odd one out is faulty:
     r when both references agree with each other and not with r; a_y when r and r_w
     agree and a_y / v_x disagrees while the car is quasi-steady (|r_dot| small and the
     hand wheel still for 0.5 s, which excludes the spin-in and the transients, where
     a_y / v_x legitimately differs from r by beta_dot) and yaws no more than the steering
     asks, |r| <= |r_ss(delta)| + tolerance (a slide being caught with the hand wheel
     still: beta decays at several m/s^2 of v_y'). Compared as the rolling sensor reads
     (r v_x (1 + g k_roll), the sensor's offset of at most a few tenths of the tolerance
     left out). Where no axle rolls free and believed (every wheel braked, driven or one of
     each axle not believed) the tire model's a_y, plus the error it had against the
     believed readings, takes the wheels' place when it agrees with r v_x within half the
     tolerance (it rests on the gyro alone then). A flagged a_y is confirmed only by
     agreement within half the tolerance (hysteresis); a sample between the two neither
     confirms nor counts as untestable.
   - steering against the bicycle model r = v_x delta / (L + K_us v_x^2), in the linear
     range only (|a_y| below half the friction limit, quasi-steady), when the yaw rate
     and the wheel reference agree.
   - each wheel speed against the others: a wheel whose rolling speed differs from the
     median of the other three by more than ``wheel_tolerance`` times it, while the other
     three agree among themselves, and which is not braked or driven (a braked or
     driven wheel may legitimately slip).
   - a_x against the derivative of the free-rolling wheels' speed; where fewer than two
     wheels roll free or the car corners (every wheel braked, an ESC intervention), against
     the wheel forces instead: m a_x = (F_xFL + F_xFR) cos delta - F_yf sin delta + F_xRL
     + F_xRR, with F_x,i from the wheel dynamics (the estimator's previous step, whose
     wheel speeds, pressures and engine torque were all believed). That balance leaves out
     drag and rolling resistance: 0.2-0.4 m/s^2 on the shipped runs of both cars (0.9
     m/s^2 under ABS cycling on split mu), well inside the tolerance.
   Smallest detectable faults (defaults): yaw rate off by 0.1 rad/s + 20 %; a_y off by
   2.0 m/s^2 when steady; a wheel speed off by 25 % when free; a_x off by 2.5 m/s^2
   against the free wheels, by 1 m/s^2 + 15 % against the wheel forces; any step change
   beyond the rate limits in one sample.
3. **Debounce**: a channel that failed is *faulty* until it has been plausible again,
   every check passing, for ``dequalification_s``; after a cross-check fault that means
   samples in which the cross-check ran (its references available) and agreed, or, when
   it cannot run, ``hold_max_s`` of plausible values without a new failure. A
   channel that became faulty ``latch_count`` times in a drive is *latched*: the telltale
   stays on (ERROR diagnostics, ``sensor_faults_latched``) until the fault memory is
   cleared, while the channel itself is still believed whenever it is plausible, so no
   recurring fault switches the ESC off for the rest of a drive.
4. **Fault memory**: per fault code (``channel:check``) the first and last occurrence
   (sim time) and the count.

What replaces a faulty channel (the estimator never uses a flagged value):
- ``yaw_rate``: substituted by the free-rolling axle's wheel yaw rate, else by a braked
  axle's (slip-corrected, linear range), else held for at most ``hold_max_s`` (a / v_x
  based substitute would integrate the estimator's own v_y rate and diverge), then
  passive (INVALID).
- ``ay``: substituted by the tire-model lateral acceleration (estimator's own forces) plus
  the model's error against the a_y readings just before the fault (low-passed over 0.1
  s, learnt while a_y, yaw rate and steering are all believed: at the limit the brush
  model with the identified C and mu is off the car's a_y by a steady amount, which a
  0.2 s outage would otherwise integrate into v_y). That substitute stands for a reading
  (``MonitorResult.ay_reading``: the estimator removes the learnt offset from it as from a
  believed one); after a cross-check fault the model alone if that error is beyond the
  cross-check's tolerance (a bound, not a proof: an error that large is taken for the
  fault's, learnt while v_y' hid the fault from the check; a smaller corrupted share is
  kept).
- ``ax``: substituted by the derivative of the free wheels' speed, else by the wheel
  forces' a_x (above), else held (at most ``hold_max_s``, then 0).
- ``wheel_speed[i]``: substituted by the speed the wheel would have rolling free at the
  estimated v_x (no slip); excluded from the v_x correction.
- ``brake_pressure[i]``: substituted by the master-cylinder pressure.
- ``master_cylinder_pressure``: held for at most ``hold_max_s`` as an estimate; the
  coordinator commands *relative* to the master cylinder (BrakeCommand
  ``master_relative``: the hydraulics apply its pressures plus the difference between the
  true and the assumed master-cylinder pressure; with conventional hydraulics it always
  does), so a driver who brakes harder or less during the fault is still obeyed; after
  ``hold_max_s`` unknown (NaN): safe state.
- ``steering_wheel_angle``, ``engine_torque``: held at the last plausible value for at
  most ``hold_max_s``, then passive (INVALID).
"""
from collections.abc import Callable
from dataclasses import dataclass, field
import math

import numpy as np

from esc_common.config import spec
from esc_common.signals import BIT, SIGNALS, SensorSample
from esc_common.vehicle import GRAVITY, VehicleParams
from esc_estimators.linear_car import steady_yaw_rate, understeer_gradient
from esc_estimators.monitor_maths import (
    REASONS,
    axle_yaw_rate,
    rolling_reference,
    signal_checks,
    wheel_outliers,
    wheel_torques,
)

HELD = ('steering_wheel_angle', 'engine_torque')
WHEEL_SPEEDS = tuple(f'wheel_speed[{i}]' for i in range(4))
PRESSURES = tuple(f'brake_pressure[{i}]' for i in range(4))
INDEX = {name: i for i, name in enumerate(SIGNALS)}
MIN_CHECK_SPEED = 5.0     # m/s: below it the model cross-checks are not evaluated
FREE_SLIP = 0.03          # a wheel is a speed reference only within 3 % of v_x
FREE_TORQUE_SLIP = 0.005  # drive/brake torque that slips a wheel by 0.5 %: still "free"
BRAKED_SLIP = 0.03        # a braked axle substitutes the yaw rate up to 3 % linear slip
STEADY_S = 0.5            # s of small r_dot and a still hand wheel: quasi-steady
STEADY_STEER_RATE = 0.5   # rad/s of hand wheel below which it counts as held still
AY_ERROR_TIME = 0.1       # s, low-pass time constant of the tire model's a_y error


@dataclass(frozen=True)
class MonitorConfig:
    """The monitor's part of the estimator's configuration (EstimatorConfig extends it)."""

    period: float = spec('control period, s', 0.001, 1.0)
    qualification_s: float = spec('a cross-check must fail this long to flag a channel, s',
                                  0.0, 5.0)
    dequalification_s: float = spec('a flagged channel must be plausible this long to be '
                                    'believed again, s', 0.0, 10.0)
    latch_count: int = spec('faults of one channel in a drive after which its telltale stays on',
                            1, 1000)
    hold_max_s: float = spec('longest hold of a faulty channel without a substitute, s',
                             0.0, 10.0)
    yaw_rate_tolerance: float = spec('yaw-rate cross-check tolerance, absolute part, rad/s',
                                     0.0, 10.0)
    yaw_rate_tolerance_rel: float = spec('yaw-rate cross-check tolerance, relative part',
                                         0.0, 10.0)
    lateral_tolerance: float = spec('a_y cross-check tolerance, m/s^2', 0.0, 100.0)
    steady_yaw_acceleration: float = spec('|r_dot| below which the car counts as '
                                          'quasi-steady, rad/s^2', 0.0, 100.0)
    wheel_tolerance: float = spec('relative wheel-speed disagreement that flags a free '
                                  'wheel', 0.0, 10.0)
    longitudinal_tolerance: float = spec('a_x cross-check tolerance against the free wheels, '
                                         'm/s^2', 0.0, 100.0)
    force_tolerance: float = spec('a_x cross-check tolerance against the wheel forces, '
                                  'absolute part, m/s^2', 0.0, 100.0)
    force_tolerance_rel: float = spec('the same, relative part (of the wheel forces\' a_x: '
                                      'brake-gain and mass errors grow with it)', 0.0, 10.0)


@dataclass
class FaultRecord:
    """Fault memory entry of one fault code."""

    code: str
    first: float
    last: float
    count: int = 1


@dataclass
class _Signal:
    faulty: bool = False
    latched: bool = False
    reason: str = ''
    occurrences: int = 0
    suspect_since: float | None = None    # cross-check failing since (sim time)
    plausible_since: float | None = None  # every check passing since (while faulty)
    unrefuted_since: float | None = None  # cross-check fault not testable since


@dataclass
class MonitorResult:
    """The believed sample, and what the monitor found in this step."""

    sample: SensorSample
    faulty: int                       # bit mask (BIT) of signals not believed
    latched: int                      # bit mask of latched signals
    reasons: dict[str, str] = field(default_factory=dict)
    passive: str = ''                 # non-empty: no usable substitute (state INVALID)
    pending: int = 0                  # of ``faulty``: this sample passed every check (the
                                      # channel is being dequalified)
    ay_reading: bool = False          # a faulty a_y's substitute stands for a reading

    @property
    def cross_checked(self) -> int:
        """Bit mask of the faulty signals a model cross-check flagged (qualified over time,
        so the fault may predate the flag)."""
        return sum(BIT[n] for n, why in self.reasons.items() if why.startswith('cross_check'))


class SensorMonitor:
    def __init__(self, vehicle: VehicleParams, config: MonitorConfig) -> None:
        self.v = vehicle
        self.cfg = config
        lim = vehicle.sensor_limits
        self.limits = lim
        p_rate = lim.pressure_rate_max
        self._range = {'steering_wheel_angle': (-lim.steering_wheel_angle_max,
                                                lim.steering_wheel_angle_max),
                       'engine_torque': (lim.engine_torque_min, lim.engine_torque_max),
                       'master_cylinder_pressure': (-0.05 * lim.pressure_max, lim.pressure_max),
                       'ax': (-lim.acceleration_max, lim.acceleration_max),
                       'ay': (-lim.acceleration_max, lim.acceleration_max),
                       'yaw_rate': (-lim.yaw_rate_max, lim.yaw_rate_max)}
        self._rate = {'steering_wheel_angle': lim.steering_rate_max,
                      'engine_torque': math.inf, 'master_cylinder_pressure': p_rate,
                      'ax': lim.jerk_max, 'ay': lim.jerk_max,
                      'yaw_rate': lim.yaw_acceleration_max}
        for i in range(4):
            self._range[f'wheel_speed[{i}]'] = (lim.wheel_speed_min, lim.wheel_speed_max)
            self._rate[f'wheel_speed[{i}]'] = lim.wheel_acceleration_max
            self._range[f'brake_pressure[{i}]'] = (-0.05 * lim.pressure_max, lim.pressure_max)
            self._rate[f'brake_pressure[{i}]'] = p_rate
        self._low = np.array([self._range[n][0] for n in SIGNALS])
        self._high = np.array([self._range[n][1] for n in SIGNALS])
        self._rate_limit = np.array([self._rate[n] for n in SIGNALS])
        self._drive_share = np.asarray(vehicle.drive_share, dtype=float)
        self._brake_gains = np.asarray(vehicle.brake_gains, dtype=float)
        self.signals = {name: _Signal() for name in SIGNALS}
        # each channel's last plausible value (NaN: none yet) and its time
        self._last_good = np.full(len(SIGNALS), math.nan)
        self._last_good_time = np.zeros(len(SIGNALS))
        self.memory: dict[str, FaultRecord] = {}
        self._wheel_ref_speed: float | None = None
        self._wheel_acc = 0.0
        self._rolling = np.zeros(4, dtype=bool)     # the wheels the a_x check rolls on
        self._steady_since: float | None = None
        self._previous_steer: float | None = None
        self._static_fz = np.asarray(vehicle.static_loads(), dtype=float)
        self.wheel_yaw_rate: float | None = None   # r from the wheels in the last check
        self._fz = self._static_fz
        self._mu = vehicle.mu_prior
        self._model_ax: float | None = None    # the estimator's wheel-force a_x (last step)
        self._model_ay: float | None = None    # its tire-model a_y plus the learnt error
        self._rolled = 1.0 + GRAVITY * vehicle.roll_gain()   # reading per body a_y (roll)
        self._yaw_out: float | None = None      # the yaw rate handed on last step
        self._ay_model_error = 0.0   # a_y reading - tire-model a_y, low-passed (substitute)
        self._ay_error_gain = 1.0 - math.exp(-config.period / AY_ERROR_TIME)
        self._steer_gradient = understeer_gradient(
            vehicle, vehicle.cornering_stiffness_front, vehicle.cornering_stiffness_rear)

    def reset(self) -> None:
        """New drive: every signal believed again, latches and fault memory cleared."""
        self.signals = {name: _Signal() for name in SIGNALS}
        self._last_good[:] = math.nan
        self._last_good_time[:] = 0.0
        self.memory.clear()
        self._wheel_ref_speed = None
        self._wheel_acc = 0.0
        self._rolling[:] = False
        self._steady_since = None
        self._previous_steer = None
        self._yaw_out = None
        self._ay_model_error = 0.0

    # ---- per step ------------------------------------------------------------------------
    def check(self, s: SensorSample, vx: float | None, yaw_acceleration: float,
              model_ay: float | None, mu: float, fz: np.ndarray | None = None,
              model_ax: float | None = None) -> MonitorResult:
        """Check sample ``s`` given the estimator's previous v_x, r_dot, its tire-model
        a_y (None before the first step), the identified mu, its wheel loads (None:
        static) and its wheel-force a_x (None: its inputs were not all believed); return the
        believed sample."""
        self._fz = self._static_fz if fz is None else np.asarray(fz, dtype=float)
        self._mu = mu
        self._model_ax = model_ax
        self._model_ay = model_ay + self._ay_model_error \
            if model_ay is not None and math.isfinite(model_ay) else None
        self.wheel_yaw_rate = None
        x = self._values(s)
        values = dict(zip(SIGNALS, x.tolist(), strict=True))
        codes = signal_checks(x, self._low, self._high, self._rate_limit, self._last_good,
                              self._last_good_time, s.time, self.cfg.period)
        failures = dict(zip(SIGNALS, [REASONS[c] for c in codes.tolist()], strict=True))
        confirmed: set[str] = set()
        undecided: set[str] = set()
        if vx is not None and vx > MIN_CHECK_SPEED:
            confirmed, undecided = self._cross_checks(s, values, failures, vx, yaw_acceleration)
        # a plausible channel that is neither flagged nor suspect only renews its hold
        # value; the others go through the debounce
        attention = [bool(reason) or sig.faulty or sig.suspect_since is not None
                     for reason, sig in zip(failures.values(), self.signals.values(), strict=True)]
        quiet = ~np.array(attention)
        self._last_good[quiet] = x[quiet]
        self._last_good_time[quiet] = s.time
        if any(attention):
            for index, (name, reason) in enumerate(failures.items()):
                if attention[index]:
                    self._debounce(index, name, reason, values[name], s.time, name in confirmed,
                                   name in undecided)
        self._learn_ay_model_error(values['ay'], model_ay)
        result = self._substitute(s, values, vx, model_ay)
        for name, sig in self.signals.items():
            # (after a cross-check fault only the samples the cross-check confirmed)
            if sig.faulty and not failures[name] and sig.suspect_since is None \
                    and (sig.reason != 'cross_check' or name in confirmed):
                result.pending |= BIT[name]
        return result

    @staticmethod
    def _values(s: SensorSample) -> np.ndarray:
        """The sample's channels in SIGNALS order."""
        return np.array([s.steering_wheel_angle, s.engine_torque, s.master_cylinder_pressure,
                         s.ax, s.ay, s.yaw_rate, *s.wheel_speed, *s.brake_pressure], dtype=float)

    def _cross_checks(self, s: SensorSample, values: dict[str, float], failures: dict[str, str],
                      vx: float, rdot: float) -> tuple[set[str], set[str]]:
        """Model cross-checks; a channel failing one for qualification_s gets it as its
        failure. Returns the channels a cross-check confirmed in this sample, and those it
        tested that agreed only within a hysteresis band (neither confirmed nor refuted). A
        channel is tested whether or not it is flagged (so a flag can be confirmed or
        lifted); only believed channels serve as references."""
        cfg, v = self.cfg, self.v
        ref = {n: not failures[n] and not self.signals[n].faulty for n in SIGNALS}
        r = values['yaw_rate']
        ay = values['ay']
        r_wheel = self._wheel_yaw_rate(values, ref)
        self.wheel_yaw_rate = r_wheel
        tol = cfg.yaw_rate_tolerance + cfg.yaw_rate_tolerance_rel * abs(r)
        steady = self._steady(s, values, rdot)
        suspects: dict[str, str] = {}
        confirmed: set[str] = set()
        undecided: set[str] = set()     # tested, within the hysteresis band

        def test(name: str, fails: bool, confirms: bool = True) -> None:
            if fails:
                suspects[name] = 'cross_check'
            elif confirms:
                confirmed.add(name)
            else:
                undecided.add(name)
        if r_wheel is not None and not failures['yaw_rate']:
            off_wheel = abs(r - r_wheel)
            if not ref['ay']:
                test('yaw_rate', off_wheel >= 2.0 * tol)
            else:
                off_ay = abs(r - ay / vx)
                test('yaw_rate', off_wheel >= tol and off_ay >= tol and (
                    abs(r_wheel - ay / vx) < tol or off_ay >= 2.0 * tol))
        delta = values['steering_wheel_angle'] / v.steering_ratio
        r_model = steady_yaw_rate(v, delta, vx, self._steer_gradient)
        # a_y = r v_x holds only while v_y' = 0: not while the car yaws beyond what the
        # steering asks (a slide being caught: beta decays, v_y' of several m/s^2 with the
        # hand wheel still and r' small)
        yawing_beyond = not ref['steering_wheel_angle'] or abs(r) > abs(r_model) + tol \
            or (r * r_model < 0.0 and abs(r) > tol)          # (against a counter-steer too)
        if ref['yaw_rate'] and steady and not failures['ay'] and not yawing_beyond:
            lat = cfg.lateral_tolerance
            # (in the reading's units: the sensor's offset, at most a few tenths of the
            # tolerance, is left out)
            gyro_ay = r * vx * self._rolled
            second = None
            if r_wheel is not None:
                if abs(r - r_wheel) < 0.5 * tol:
                    second = r_wheel * vx * self._rolled
            elif self._model_ay is not None and abs(gyro_ay - self._model_ay) < 0.5 * lat:
                # no free axle (a wheel braked, driven or not believed on each): the tire
                # model's a_y, with the error it had against the believed readings, is the
                # second reference
                second = self._model_ay
            if second is not None:
                off = min(abs(ay - gyro_ay), abs(ay - second))
                test('ay', off > lat, off < 0.5 * lat)
        if r_wheel is not None and ref['yaw_rate'] and ref['ay'] and steady \
                and not failures['steering_wheel_angle'] and abs(r - r_wheel) < tol \
                and abs(ay) < 0.4 * self._mu * GRAVITY:
            test('steering_wheel_angle', abs(r - r_model) > tol + cfg.yaw_rate_tolerance)
        if not self._wheel_checks(values, failures, ref, vx, test) and not failures['ax'] \
                and self._forces_believed(ref):
            test('ax', abs(values['ax'] - self._model_ax)
                 > cfg.force_tolerance + cfg.force_tolerance_rel * abs(self._model_ax))
        for name in SIGNALS:
            sig = self.signals[name]
            if name in suspects:
                if sig.suspect_since is None:
                    sig.suspect_since = s.time
                if s.time - sig.suspect_since >= cfg.qualification_s - 1e-9 and not failures[name]:
                    failures[name] = suspects[name]
            else:
                sig.suspect_since = None
        return confirmed, undecided

    def _steady(self, s: SensorSample, values: dict[str, float], rdot: float) -> bool:
        """Quasi-steady for STEADY_S: small r_dot and a hand wheel held still (where
        a_y = r v_x and the bicycle model hold)."""
        steer, previous = values['steering_wheel_angle'], self._previous_steer
        self._previous_steer = steer
        # on the raw signal (plausible this sample), so a flagged hand wheel can be confirmed
        still = math.isfinite(steer) and previous is not None and math.isfinite(previous) \
            and abs(steer - previous) < STEADY_STEER_RATE * self.cfg.period
        if abs(rdot) < self.cfg.steady_yaw_acceleration and still:
            if self._steady_since is None:
                self._steady_since = s.time
        else:
            self._steady_since = None
        return self._steady_since is not None and s.time - self._steady_since >= STEADY_S - 1e-9

    def _forces_believed(self, good: dict[str, bool]) -> bool:
        """The wheel-force a_x may serve as a reference: the estimator gave one and the
        signals it comes from (wheel speeds, pressures, engine torque) are believed now."""
        return self._model_ax is not None and good['engine_torque'] \
            and all(good[n] for n in WHEEL_SPEEDS) and all(good[n] for n in PRESSURES)

    def _wheel_torques(self, values: dict[str, float], signed: bool = False) -> np.ndarray:
        """N m at each wheel from the given (checked or believed) values: drive plus brake
        (signed: drive positive, brake negative); NaN where a value is not finite."""
        v = self.v
        pressure = np.array([values[name] for name in PRESSURES])
        return wheel_torques(values['engine_torque'], v.overall_ratio, v.driveline_efficiency,
                             self._drive_share, self._brake_gains, pressure, signed)

    def _free_wheels(self, values: dict[str, float], good: dict[str, bool]) -> list[bool]:
        """Wheels whose drive and brake torque leave them within FREE_TORQUE_SLIP of pure
        rolling (slip = torque / (R C_x)), with plausible pressure and engine signals."""
        limit = FREE_TORQUE_SLIP * self.v.longitudinal_stiffness * self.v.wheel_radius   # N m
        engine = good['engine_torque']
        return [engine and good[p] and torque < limit
                for p, torque in zip(PRESSURES, self._wheel_torques(values).tolist(), strict=True)]

    def _wheel_yaw_rate(self, values: dict[str, float], good: dict[str, bool],
                        braked: bool = False) -> float | None:
        """r from the wheel-speed difference of an axle (``monitor_maths.axle_yaw_rate``):
        the axle with less slip, if both its wheels are believed, in the linear range and
        within FREE_TORQUE_SLIP of rolling (for a check), or BRAKED_SLIP (``braked``: for a
        substitute); None if neither axle is."""
        v = self.v
        speeds = np.array([values[name] for name in WHEEL_SPEEDS])
        wheel_good = np.array([good[w] and good[p] for w, p in zip(WHEEL_SPEEDS, PRESSURES,
                                                                    strict=True)])
        r = axle_yaw_rate(speeds, wheel_good, good['steering_wheel_angle'],
                          values['steering_wheel_angle'] / v.steering_ratio,
                          self._wheel_torques(values, signed=True), v.wheel_radius,
                          v.longitudinal_stiffness, self._fz, self._static_fz, self._mu,
                          BRAKED_SLIP if braked else FREE_TORQUE_SLIP, v.track_front,
                          v.track_rear)
        return None if math.isnan(r) else r

    def _wheel_checks(self, values: dict[str, float], failures: dict[str, str],
                      ref: dict[str, bool], vx: float, test: Callable[[str, bool], None]) -> bool:
        """Each free wheel against the other three; a_x against the free wheels' speed
        derivative (``test(name, fails)`` records the outcome); True if a_x was tested."""
        cfg, rw = self.cfg, self.v.wheel_radius
        speeds = np.array([values[name] for name in WHEEL_SPEEDS]) * rw
        free = self._free_wheels(values, ref)
        believed = np.array([ref[name] for name in WHEEL_SPEEDS])
        testable = np.array([f and not failures[name] for f, name in zip(free, WHEEL_SPEEDS,
                                                                          strict=True)])
        for name, outcome in zip(WHEEL_SPEEDS, wheel_outliers(speeds, believed, testable,
                                                              cfg.wheel_tolerance).tolist(),
                                 strict=True):
            if outcome >= 0:
                test(name, bool(outcome))
        changed, count, mean = rolling_reference(speeds, np.array(free), believed, vx, FREE_SLIP,
                                                 self._rolling)
        if changed:
            self._wheel_ref_speed = None
        tested = False
        if count >= 2:
            if self._wheel_ref_speed is None:
                self._wheel_acc = values['ax'] if ref['ax'] else 0.0
            else:
                raw = (mean - self._wheel_ref_speed) / cfg.period
                self._wheel_acc += 0.2 * (raw - self._wheel_acc)
                if not failures['ax'] and ref['yaw_rate'] and abs(values['yaw_rate']) * vx < 0.3 * GRAVITY:
                    test('ax', abs(values['ax'] - self._wheel_acc) > cfg.longitudinal_tolerance)
                    tested = True
            self._wheel_ref_speed = mean
        else:
            self._wheel_ref_speed = None
        return tested

    def _debounce(self, index: int, name: str, reason: str, x: float, t: float,
                  confirmed: bool, undecided: bool) -> None:
        """Flag on a failure; lift the flag after dequalification_s of plausible samples,
        which for a cross-check fault means samples its cross-check confirmed (``undecided``:
        tested, agreeing only within the hysteresis band, so not untestable either)."""
        sig = self.signals[name]
        if reason:
            code = f'{name}:{reason}'
            record = self.memory.get(code)
            if record is None:
                self.memory[code] = FaultRecord(code, t, t)
            elif not sig.faulty or record.last < t - self.cfg.period - 1e-9:
                record.count += 1
                record.last = t
            else:
                record.last = t
            if not sig.faulty:
                sig.occurrences += 1
                sig.latched = sig.latched or sig.occurrences >= self.cfg.latch_count
            sig.faulty, sig.reason, sig.plausible_since, sig.unrefuted_since = True, reason, None, None
            return
        if sig.faulty:
            if sig.reason == 'cross_check' and not confirmed:
                # not confirmed: refuted (the check fails or agrees only within its
                # hysteresis band) or not testable (its references missing); untestable for
                # hold_max_s with plausible values, it is believed again rather than keep the
                # ESC passive (a new failure flags it again)
                sig.plausible_since = None
                if sig.suspect_since is not None or undecided:
                    sig.unrefuted_since = None
                    return
                if sig.unrefuted_since is None:
                    sig.unrefuted_since = t
                if t - sig.unrefuted_since < self.cfg.hold_max_s - 1e-9:
                    return
                sig.faulty, sig.reason, sig.unrefuted_since = False, '', None
                return
            if sig.plausible_since is None:
                sig.plausible_since = t
            if t - sig.plausible_since >= self.cfg.dequalification_s - 1e-9:
                sig.faulty, sig.reason = False, ''
        if not sig.faulty and sig.suspect_since is None:
            # (a suspect sample is no hold value)
            self._last_good[index], self._last_good_time[index] = x, t

    def _learn_ay_model_error(self, ay: float, model_ay: float | None) -> None:
        """Low-pass the a_y reading's difference from the tire model's a_y (the a_y
        substitute's correction) while a_y, yaw rate and steering are believed and
        unsuspected: like a hold value, it never comes from a doubtful sample."""
        if model_ay is None or not (math.isfinite(model_ay) and math.isfinite(ay)) or any(
                self.signals[n].faulty or self.signals[n].suspect_since is not None
                for n in ('ay', 'yaw_rate', 'steering_wheel_angle')):
            return
        self._ay_model_error += self._ay_error_gain * (ay - model_ay - self._ay_model_error)

    # ---- substitution -----------------------------------------------------------------
    def _substitute(self, s: SensorSample, values: dict[str, float], vx: float | None,
                    model_ay: float | None) -> MonitorResult:
        faulty = latched = 0
        reasons: dict[str, str] = {}
        passive: list[str] = []
        for name, sig in self.signals.items():
            if sig.faulty:
                faulty |= BIT[name]
                reasons[name] = sig.reason + (' (latched)' if sig.latched else '')
            if sig.latched:
                latched |= BIT[name]
        if not faulty:
            self._yaw_out = float(s.yaw_rate)
            return MonitorResult(s, 0, latched)
        out = dict(values)
        good = {n: not self.signals[n].faulty for n in SIGNALS}
        if not good['master_cylinder_pressure']:
            # an estimate the coordinator commands relative to (the plant's hydraulics add
            # the true pressure's difference); unknown (NaN, safe state) after hold_max_s
            held = self._held('master_cylinder_pressure', s.time)
            out['master_cylinder_pressure'] = math.nan if held is None else held
        for name in HELD:
            if good[name]:
                continue
            held = self._held(name, s.time)
            if held is None:
                passive.append(f'{name} faulty ({self.signals[name].reason}), no value to hold')
            else:
                out[name] = held
        for i in range(4):
            if not good[f'brake_pressure[{i}]']:
                out[f'brake_pressure[{i}]'] = out['master_cylinder_pressure']
        for i in range(4):
            if not good[f'wheel_speed[{i}]']:
                if vx is None:
                    passive.append(f'wheel_speed[{i}] faulty before v_x is known')
                    continue
                out[f'wheel_speed[{i}]'] = vx / self.v.wheel_radius
        if not good['yaw_rate']:
            r_wheel = self._wheel_yaw_rate(out, good, braked=True)
            if r_wheel is not None:
                out['yaw_rate'] = r_wheel
            elif self._yaw_out is not None and self._held('yaw_rate', s.time) is not None:
                out['yaw_rate'] = self._yaw_out     # hold the last r handed on (gyro or substitute)
            else:
                passive.append(f'yaw_rate faulty ({self.signals["yaw_rate"].reason}), no reference')
        self._yaw_out = out['yaw_rate']
        ay_reading = False
        if not good['ay']:
            if model_ay is None:
                passive.append('ay faulty before the tire model has a state')
            elif self.signals['ay'].reason == 'cross_check' \
                    and abs(self._ay_model_error) >= self.cfg.lateral_tolerance:
                out['ay'] = model_ay       # (the error came from the faulty samples)
            else:
                out['ay'] = model_ay + self._ay_model_error
                ay_reading = True
        if not good['ax']:
            held = self._held('ax', s.time)
            if self._wheel_ref_speed is not None:
                out['ax'] = self._wheel_acc
            elif self._forces_believed(good):
                out['ax'] = self._model_ax
            else:
                out['ax'] = held or 0.0
        believed = SensorSample(
            step=s.step, time=s.time, steering_wheel_angle=out['steering_wheel_angle'],
            wheel_speed=np.array([out[f'wheel_speed[{i}]'] for i in range(4)]),
            engine_torque=out['engine_torque'],
            master_cylinder_pressure=out['master_cylinder_pressure'],
            brake_pressure=np.array([out[f'brake_pressure[{i}]'] for i in range(4)]),
            ax=out['ax'], ay=out['ay'], yaw_rate=out['yaw_rate'])
        return MonitorResult(believed, faulty, latched, reasons, '; '.join(passive),
                             ay_reading=ay_reading)

    def _held(self, name: str, t: float) -> float | None:
        """The channel's last plausible value if it is at most hold_max_s old, else None."""
        index = INDEX[name]
        last = float(self._last_good[index])
        if math.isnan(last) or t - self._last_good_time[index] > self.cfg.hold_max_s:
            return None
        return last

    def fault_memory(self) -> list[dict]:
        """The fault memory, oldest first: code, first / last occurrence (s), count."""
        return [{'code': r.code, 'first_s': r.first, 'last_s': r.last, 'count': r.count}
                for r in sorted(self.memory.values(), key=lambda r: r.first)]
