"""Online identification of C_f, C_r and mu (paper Sec. II, ref. [22]).

The paper's brush model (eq. 14-15) per axle, pure lateral slip, is
    F_y = mu_y F_z (1 - (1 - u)^3) sign(alpha),   u = min(C |tan alpha| / (3 mu_y F_z), 1),
    mu_y = sqrt(mu^2 - (F_x / F_z)^2)        (the axle's F_x takes its share of the ellipse).
C and mu are learnt from different evidence, so that neither echoes its own prior.

Cornering stiffness: a slip reference that does not depend on C
-----------------------------------------------------------------
The state's slip angles come from v_y, which the estimator's tire-model observer takes
from the brush inverse with the identified C: fitting C to them would return the prior.
The difference of the axle slip angles needs no v_y (eq. 5-6, small angles):
    alpha_f - alpha_r = delta - L r / v_x.                                        (I1)
The brush inverse writes each slip angle as the axle force times 1/C:
    tan alpha = s(F_y) / C,   s(F) = 3 mu_y F_z (1 - (1 - |F| / (mu_y F_z))^(1/3)) sign F
(``brush_tire.weighted_slip``; s = F in the linear range), so with theta_i = C_prior,i / C_i, regressors
h = (s_f / C_prior,f, -s_r / C_prior,r, 1) and a slip-angle offset b (what the
estimator's offset learning leaves of the steering and gyro offsets)
    lag(delta - L r / v_x) = h . (theta_f, theta_r, b)                            (I2)
is linear in the unknowns. ``lag`` is the tire's first-order lag tau = sigma / v_x (eq.
7-9): the forces of a sample answer the lagged slip. Timing: the axle forces need r', a
filtered difference (half a period late, then a first-order low-pass at
``regression_cutoff_hz``); a turn-in would read as a soft front tire if the forces came
later than the slips. So the identifier balances the forces itself (eq. 1-2, as the
estimator does) from a_y, delta and F_x passed through the same delay and low-pass as its
own r', and filters delta - L r / v_x alike: every signal of (I2) is equally late. The
low-pass also holds the samples of the last few tenths of a second: a C sample is taken
only while under ``bent_share`` of that memory comes from bent samples.

Noise: instrumental variables. The gyro's noise enters (I2) twice, in r' (the force
split) and in L r / v_x, correlated. In steady cornering the force split has no signal
but that noise, and least squares on noisy regressors drives the estimate in that
direction to the noise's own regression coefficient (C at its bounds within seconds). The
update therefore uses an instrument zeta: the same regressor with r' replaced by the r' of
the linear single-track car driven by the measured steering (linear_car.py, the current C),
correlated with the true r', not with the gyro's noise:
    theta += P zeta (z - h . theta) / (zeta' P zeta + R),  P -= P zeta zeta' P / (zeta' P zeta + R)
(a small random walk on P per update instead of forgetting). R is ``slip_noise`` plus the
steering quantisation and the gyro noise in L r / v_x, from the calibration's
``sensor_noise``. A sample whose instrument forces stay below what the accelerometer's
offset and noise can make is straight driving: it measures b alone (h = (0, 0, 1); C moves
only through P's correlation of C with b).
One sample is one equation in (C_f, C_r): steady cornering, where F_yf / F_yr stays at
l_r / l_f, pins only the understeer gradient (K = m / L (l_r / C_f - l_f / C_r)); C_f and
C_r separate only when the force ratio varies (turn-in and turn-out, reversals,
differential braking). The prior carries the direction the data do not see, and a
sample teaches only if it is informative: its information zeta' P zeta / R (the fraction of
the measurement variance R the parameters still explain) must reach ``min_information``,
otherwise the estimate is held. Per parameter the excitation is 1 - sqrt(P_ii / P_ii,0),
how much the data have pinned it down. Samples are taken only on the near-linear part of
both axles (|F_y| / (mu_y F_z) <= ``linear_utilisation``), where (I2) does not depend on
mu, and neither axle's state looks bent (|F_y| / (C |tan alpha|) >= ``linear_ratio``: on a
road whose mu is not yet known the utilisation alone passes a tire near its top); a
trusted state (no lateral channel flagged), and v_x >= ``min_speed``.

Friction
--------
mu is the level of the curve's top: a sample on the bent or sliding part of an axle's
curve (measured |F_y| below ``bent_ratio`` C |tan alpha| by ``noise_significance`` sigma
of the state's force noise, alpha from the state) makes a one-parameter RLS step on
mu / mu_prior (measurement variance: ``measurement_noise`` plus that force noise over F_z)
with the gradient
    dF/dmu = F_z (1 - (1 - u)^3 - 3 u (1 - u)^2) mu / mu_y      (F_z mu / mu_y once sliding);
the two axles' mu are fused by their information (1 / variance). The force proves a lower
bound: mu is never below ``floor_fraction`` (0.9: the estimated forces and loads have
errors, and a floor taken as a maximum over noisy samples would creep up) of the largest
axle utilisation sqrt(F_x^2 + F_y^2) / F_z of the last ``floor_steps`` states (their mean,
remembered for ``floor_memory_s``), whatever a bent sample suggests; the forces need no
v_y, so the floor holds while the v_y observer converges after a restart too.
While the state's v_y is not to be believed (its observer converging after a restart or a
re-initialisation at the limit, where it stays so until the car is back near linear),
no sample is bent or not for want of slip angles. The car's limit is then recognised
without v_y: with the hand wheel held (``limit_steady_s``), the linear car asks for
a_y,lin = v_x r_lin (the linear car's, driven by the measured steering) and the car
makes at most 1 / ``limit_shortfall`` of it; at its limit an axle uses what the road gives, so mu is
lowered to at most the largest axle utilisation / ``ceiling_fraction`` (the force floor
still holds: what the forces proved in the last ``floor_memory_s`` wins). (Applied in
every state it lowers the fault-free high-mu peak |beta| from 3.58 to 3.14 deg, the
conventional MPC's from 6.16 to 5.06, and the paper's equal-effort claim no longer
holds: kept to the unconverged states for now.)
Friction from the slip-angle difference. A road that turns slippery under a held turn can
leave the car at 85 % of the new grip without any axle's state looking bent: v_y comes
from the brush inverse at the old mu, so the state's slip angles say the tires are linear
(mu_step_turn: 0.85 -> 0.3 at 60 km/h, mu stayed 1.0). (I1) sees it, since it needs no v_y:
with the learnt C and b, (I2) predicts
    z(mu) = s(F_yf, mu_y,f F_zf) / C_f - s(F_yr, mu_y,r F_zr) / C_r + b,              (I3)
which grows as the road's mu falls wherever one axle bends more than the other (the front,
in an understeering car, and the front first when the car drives onto the patch). With
the hand wheel held (``limit_steady_s``) and both axles below ``linear_utilisation`` of the
current mu (the region where the bent test above is blind), a shortfall z - z(mu) beyond
``noise_significance`` sigma, sigma^2 = R + h' P h (what C and b are still uncertain by:
from the priors nothing is significant), is a measurement of the road's mu: the highest mu
in [floor, mu) that closes (I3) (a scan, then bisection), with variance sigma^2 / (dz/dmu)^2
split over the two axles, each taking it as a Kalman step (one road under both: their
fusion holds one measurement's information); that sample teaches no C. It only ever
lowers mu (the other side is the bent test's and the floor's; overestimated friction is
the dangerous side). A car that bends both axles alike (near-neutral steer) gives (I3) little to see:
the SUV's shortfall on the same step is 0.05 deg against a threshold of 0.18.
``confidence`` = 1 - sqrt(variance of the fused mu / its initial variance, which is half
an axle's): 0 before any data.

Faults: nothing is learnt from a state whose lateral channels are flagged. A channel that
a model cross-check newly flags (VehicleState ``sensor_faults_cross_check``) was already
wrong while the sensor monitor qualified it (up to half a second here): the identifier
then rolls back to what it knew ``rollback_s`` before (snapshots every
``snapshot_period``), forgetting what that fault taught, except a lower mu (a rollback
never gives back grip). A range or rate fault is caught in the sample it happens and
needs no rollback.
"""
from collections import deque
from dataclasses import dataclass
import math

import numpy as np

from esc_common import brush_tire
from esc_common.config import spec
from esc_common.signals import (
    LATERAL_SIGNALS,
    Degraded,
    StateEstimate,
    StateStatus,
    TireEstimate,
)
from esc_common.vehicle import VehicleParams
from esc_common.vehicle_geometry import positions
from esc_estimators.filters import FilteredDerivative
from esc_estimators.identifier_maths import friction_sample, iv_rls_step, regression_sample
from esc_estimators.linear_car import LinearCar
from esc_estimators.sensor_monitor import STEADY_STEER_RATE

#: excitation gain below which a parameter counts as held in a step (fraction of its variance)
TAUGHT_FRACTION = 1e-3
#: samples after the matched filters (re)start before C is taught (r' needs two samples and
#: its low-pass a few more; the slips' lags start from zero)
WARM_UP_STEPS = 5
#: mu grid points scanned for the highest root of (I3), and bisections on the bracket found
SLIP_DIFFERENCE_GRID = 12
SLIP_DIFFERENCE_BISECTIONS = 12


@dataclass(frozen=True)
class IdentifierConfig:
    period: float = spec('update period, s', 0.001, 1.0)
    filter_cutoff_hz: float = spec("low-pass cut-off of r' and of every signal of a friction "
                                   "sample (as the estimator's derivative_cutoff_hz), Hz",
                                   0.5, 50.0)
    regression_cutoff_hz: float = spec("low-pass cut-off of r' and of every signal of (I2), Hz",
                                       0.1, 50.0)
    stiffness_variance: float = spec('initial variance of C_prior / C (1 = the prior may be off '
                                     'by its own size)', 1e-6, 10.0)
    offset_variance: float = spec('initial variance of the slip-angle offset b, rad^2', 0.0, 1.0)
    stiffness_process_noise: float = spec('random-walk variance of C_prior / C per update',
                                          0.0, 1.0)
    offset_process_noise: float = spec('random-walk variance of b per update, rad^2', 0.0, 1.0)
    slip_noise: float = spec('variance of lag(delta - L r / v_x) about the model, rad^2',
                             1e-12, 1.0)
    min_information: float = spec("a sample teaches C only if zeta' P zeta / R reaches this", 0.0, 1e6)
    noise_significance: float = spec('sigma of its noise a force must exceed to count: a '
                                     'shortfall from the linear tire as bent, an instrument force '
                                     'as cornering (else only the offset b is learnt)', 0.0, 10.0)
    linear_utilisation: float = spec('|F_y| / (mu_y F_z) of both axles at most this for a C '
                                     'sample (near-linear tires)', 0.0, 1.0)
    bent_share: float = spec("largest share of samples where (I2) fails (bent, near sliding) "
                             "in the regression filter's memory of a C sample", 0.0, 1.0)
    linear_ratio: float = spec('|F_y| / (C |tan alpha|) of the state below which an axle looks '
                               'bent and no C is learnt', 0.0, 1.0)
    initial_covariance: float = spec('initial variance of mu / mu_prior', 1e-6, 1e3)
    process_noise: float = spec('random-walk variance of mu / mu_prior per update', 0.0, 1.0)
    measurement_noise: float = spec('variance of F_y / F_z residuals', 1e-9, 1.0)
    min_slip_angle: float = spec('|alpha| below which a sample does not teach mu, nor vetoes C as '
                                 'bent, rad', 0.0, 0.2)
    bent_ratio: float = spec('|F_y| / (C |tan alpha|) below which a sample is on the bent or '
                             'sliding part and teaches mu', 0.0, 1.0, below='linear_ratio')
    floor_steps: int = spec('states over which the axle utilisation is averaged', 1, 50)
    floor_fraction: float = spec('share of the proven utilisation mu may not go below (the '
                                 'rest: errors of the estimated forces and loads)', 0.0, 1.0)
    floor_memory_s: float = spec('mu stays above the largest averaged utilisation of this past '
                                 'window, s (the road does not change faster)', 0.0, 5.0)
    limit_shortfall: float = spec('the car is at its limit when the linear car asks at least this '
                                  'multiple of the measured |a_y| for the held steering', 1.0, 10.0)
    limit_steady_s: float = spec('hand wheel held this long before the limit test, s', 0.0, 5.0)
    ceiling_fraction: float = spec('at the limit mu is at most the largest axle utilisation '
                                   'over this (the utilisation a saturated axle reaches)',
                                   0.1, 1.0)
    rollback_s: float = spec('a channel newly flagged by a cross-check discards what was '
                             'learnt over this past time (the monitor qualifies a fault first), s',
                             0.0, 10.0)
    snapshot_period: float = spec('period of the rollback snapshots, s', 0.001, 1.0)
    min_speed: float = spec('no identification below this speed, m/s', 0.0, 50.0)
    stiffness_bounds: tuple[float, ...] = spec('C bounds as multiples of the prior [low, high]',
                                               0.05, 20.0, ordered=True)
    mu_bounds: tuple[float, ...] = spec('mu bounds [low, high]', 0.05, 2.0, ordered=True)


class StiffnessIdentifier:
    """Instrumental-variable RLS of (I2) on theta = (C_prior,f / C_f, C_prior,r / C_r, b)."""

    def __init__(self, c_prior: tuple[float, float], cfg: IdentifierConfig) -> None:
        self.cfg = cfg
        self.prior = np.array(c_prior, dtype=float)
        self.theta = np.array([1.0, 1.0, 0.0])
        self.p0 = np.diag([cfg.stiffness_variance, cfg.stiffness_variance, cfg.offset_variance])
        self.p0_diagonal = np.diag(self.p0).copy()
        self.p = self.p0.copy()
        self.q = np.array([cfg.stiffness_process_noise, cfg.stiffness_process_noise,
                           cfg.offset_process_noise])
        self.taught = np.zeros(3, dtype=bool)   # which parameters this step's sample taught

    @property
    def c(self) -> tuple[float, float]:
        return self.prior[0] / self.theta[0], self.prior[1] / self.theta[1]

    @property
    def clamped(self) -> tuple[bool, bool]:
        lo, hi = self.cfg.stiffness_bounds
        return tuple(bool(t <= 1.0 / hi or t >= 1.0 / lo) for t in self.theta[:2])

    def variances(self) -> tuple[float, float]:
        """Variance of C_f, C_r (N^2/rad^2), first order: dC / dtheta = -C_prior / theta^2."""
        (prior_f, prior_r), (theta_f, theta_r, _) = self.prior.tolist(), self.theta.tolist()
        return ((prior_f / theta_f ** 2) ** 2 * float(self.p[0, 0]),
                (prior_r / theta_r ** 2) ** 2 * float(self.p[1, 1]))

    def excitation(self) -> tuple[float, float]:
        p0 = self.p0_diagonal
        return (max(0.0, 1.0 - math.sqrt(float(self.p[0, 0]) / float(p0[0]))),
                max(0.0, 1.0 - math.sqrt(float(self.p[1, 1]) / float(p0[1]))))

    def regressor(self, s: tuple[float, float]) -> np.ndarray:
        """(I2)'s regressor h = (s_f / C_prior,f, -s_r / C_prior,r, 1) of the axle slips s."""
        return np.array([s[0] / self.prior[0], -s[1] / self.prior[1], 1.0])

    def update(self, z: float, s: tuple[float, float], s_instrument: tuple[float, float],
               noise: float, offset_only: bool = False) -> bool:
        """One instrumental-variable RLS step if the sample is informative; True if it
        taught. ``s``: the axle slips s_f, s_r of the measured forces; ``s_instrument``: the
        same from the instrument forces; ``noise``: variance of z about the model;
        ``offset_only``: the forces are within their noise (straight driving), the sample
        measures b alone."""
        cfg = self.cfg
        self.taught[:] = False
        if offset_only:             # a measurement of b (it refines C only through P's correlations)
            h = zeta = np.array([0.0, 0.0, 1.0])
        else:
            h, zeta = self.regressor(s), self.regressor(s_instrument)
        lo, hi = cfg.stiffness_bounds
        return iv_rls_step(self.theta, self.p, self.p0_diagonal, self.q, h, zeta, z, noise,
                           cfg.min_information, 1.0 / hi, 1.0 / lo, TAUGHT_FRACTION, self.taught)


class FrictionIdentifier:
    """One-parameter RLS on mu / mu_prior of one axle from bent or sliding samples
    (``update``), and direct measurements of mu from (I3) (``measure``)."""

    def __init__(self, mu_prior: float, cfg: IdentifierConfig) -> None:
        self.cfg = cfg
        self.scale = mu_prior
        self.theta = 1.0
        self.var = cfg.initial_covariance

    @property
    def mu(self) -> float:
        lo, hi = self.cfg.mu_bounds
        return min(max(self.theta * self.scale, lo), hi)

    def update(self, t: float, fy: float, fz: float, fx: float, c: float, force_std: float) -> bool:
        """A bent sample (|F_y| below bent_ratio C |tan alpha| by more than noise_significance
        x ``force_std``, the force's noise) teaches mu; True if it did."""
        cfg = self.cfg
        if abs(fy) >= cfg.bent_ratio * c * abs(t) - cfg.noise_significance * force_std:
            return False
        mu = self.mu
        mu_y = math.sqrt(max(mu * mu - (fx / fz) ** 2, 1e-4))
        u = min(c * abs(t) / (3.0 * mu_y * fz), 1.0)
        sign = math.copysign(1.0, t)
        predicted = sign * mu_y * (1.0 - (1.0 - u) ** 3)
        h = sign * (1.0 - (1.0 - u) ** 3 - 3.0 * u * (1.0 - u) ** 2) * mu / mu_y * self.scale
        self.var = min(self.var + cfg.process_noise, cfg.initial_covariance)
        gain = self.var * h / (h * h * self.var + cfg.measurement_noise + (force_std / fz) ** 2)
        self.theta += gain * (fy / fz - predicted)
        self.var *= 1.0 - gain * h
        lo, hi = cfg.mu_bounds
        self.theta = min(max(self.theta, lo / self.scale), hi / self.scale)
        return True

    def measure(self, mu: float, variance: float) -> bool:
        """A measurement of mu (absolute) with its variance, from (I3): a Kalman step that
        only lowers mu (module docstring); True if it did."""
        if mu >= self.mu:
            return False
        self.var = min(self.var + self.cfg.process_noise, self.cfg.initial_covariance)
        gain = self.var / (self.var + variance / self.scale ** 2)
        self.theta += gain * (mu / self.scale - self.theta)
        self.var *= 1.0 - gain
        lo, hi = self.cfg.mu_bounds
        self.theta = min(max(self.theta, lo / self.scale), hi / self.scale)
        return True

    def raise_to(self, floor: float) -> None:
        """The forces prove mu >= ``floor``."""
        self.theta = max(self.theta, floor / self.scale)


def lateral_quantities_trusted(state: StateEstimate) -> bool:
    """The state's slip angles and axle forces may be learnt from: OK, or DEGRADED only
    because a channel the lateral state is not built from is substituted (a_x, whose
    substitute comes from the wheels, a wheel speed, the engine torque, the
    master-cylinder pressure)."""
    if state.status == StateStatus.OK:
        return True
    return state.status == StateStatus.DEGRADED and state.degraded_causes == Degraded.SENSOR \
        and not state.sensor_faults & LATERAL_SIGNALS


def forces_trusted(state: StateEstimate) -> bool:
    """The state's axle forces may be believed (they come from a_y, r', delta, F_x; not from
    v_y): a valid state whose lateral channels are all believed, whether or not its v_y
    observer has converged."""
    return state.status != StateStatus.INVALID and not state.sensor_faults & LATERAL_SIGNALS


def slips_unknown(state: StateEstimate) -> bool:
    """A state whose forces may be believed but whose v_y (so its slip angles) not: its
    observer converges after a (re)start, with no lateral channel flagged."""
    return forces_trusted(state) and state.status == StateStatus.DEGRADED \
        and bool(state.degraded_causes & (Degraded.CONVERGING | Degraded.REINITIALISED))


def axle_utilisation(state: StateEstimate) -> float:
    """Largest axle sqrt(F_x^2 + F_y^2) / F_z of a state: what its forces prove of mu."""
    out = 0.0
    for fx, fy, fz in ((state.fx[0] + state.fx[1], state.fy_front, state.fz[0] + state.fz[1]),
                       (state.fx[2] + state.fx[3], state.fy_rear, state.fz[2] + state.fz[3])):
        if fz > 0.0 and math.isfinite(fx) and math.isfinite(fy):
            out = max(out, math.hypot(fx, fy) / fz)
    return out


class MatchedSignals:
    """r' as a filtered difference and ``size`` other signals delayed by half a period and
    low-passed alike (``identifier_maths``), so that forces and slips stay in time with
    each other."""

    def __init__(self, period: float, cutoff_hz: float, size: int) -> None:
        self.rdot = FilteredDerivative(period, cutoff_hz)
        self.alpha = self.rdot.alpha
        self.previous = np.zeros(size)
        self.value = np.zeros(size)
        self.started = False

    def reset(self) -> None:
        self.rdot.reset()
        self.started = False

    def noise_gains(self) -> tuple[float, float]:
        """Standard deviation of r' and of a matched signal per unit of white noise on
        their input (stationary): r' = low-pass of (x_k - x_k-1) / dt gives
        sqrt(2 a^2 / (1 + b)) / dt with b = 1 - a; the half-period mean then low-pass,
        sqrt(sum g_j^2) of its impulse response g."""
        a, dt = self.alpha, self.rdot.dt
        b = 1.0 - a
        low_pass = a * b ** np.arange(math.ceil(math.log(1e-9) / math.log(b)) if b > 0 else 1)
        mean = 0.5 * (low_pass + np.concatenate(([0.0], low_pass[:-1])))
        return math.sqrt(2.0 * a * a / (1.0 + b)) / dt, float(np.sqrt(np.sum(mean ** 2)))


class TireIdentifier:
    """C_f, C_r, mu from estimated axle forces, steering and yaw rate; ``update`` once per step."""

    def __init__(self, vehicle: VehicleParams, config: IdentifierConfig) -> None:
        if len(config.stiffness_bounds) != 2 or len(config.mu_bounds) != 2:
            raise ValueError('identifier config: stiffness_bounds and mu_bounds need 2 values')
        if config.snapshot_period < config.period:
            raise ValueError(f'identifier config: snapshot_period {config.snapshot_period} s is '
                             f'shorter than the update period {config.period} s')
        self.v = vehicle
        self.cfg = config
        self.x, self.y = positions(vehicle)
        gyro = vehicle.sensor_noise.yaw_rate_std
        self.matched = MatchedSignals(config.period, config.regression_cutoff_hz, 11)
        self.linear_car = LinearCar(vehicle, config.period)
        # the instrument's r': the linear car's r differenced and low-passed as the gyro's
        self.instrument_rdot = FilteredDerivative(config.period, config.regression_cutoff_hz)
        regression_level = self.matched.noise_gains()[1]
        self.level_std = gyro * regression_level      # rad/s: the gyro's noise after the (I2) filter
        self.spoilt_share = 0.0      # low-passed (as (I2)) indicator of samples where (I2) fails
        # friction samples: forces and slip angles through one filter, as the state's r'
        self.friction_signals = MatchedSignals(config.period, config.filter_cutoff_hz, 12)
        rdot_gain, level_gain = self.friction_signals.noise_gains()
        self.steer_std = vehicle.sensor_noise.steering_resolution / math.sqrt(12.0) \
            / vehicle.steering_ratio
        # their axle-force noise (eq. 1-2): m a_y split by l_r / L, l_f / L; I_z r' / L
        ay_force = vehicle.mass * vehicle.sensor_noise.acceleration_std / vehicle.wheelbase
        yaw_force = vehicle.yaw_inertia * gyro * rdot_gain / vehicle.wheelbase
        self.force_std = (math.hypot(ay_force * vehicle.lr * level_gain, yaw_force),
                          math.hypot(ay_force * vehicle.lf * level_gain, yaw_force))
        # the instrument's axle forces of (I2) come from m a_y alone (its r' has no gyro
        # noise): below what the accelerometer's offset and noise (low-passed) can make,
        # within noise_significance sigma, a sample is straight driving
        noise_spec = vehicle.sensor_noise
        straight_ay = noise_spec.acceleration_offset \
            + config.noise_significance * noise_spec.acceleration_std * regression_level
        self.straight_force = tuple(vehicle.mass * straight_ay * arm / vehicle.wheelbase
                                    for arm in (vehicle.lr, vehicle.lf))
        self.lagged_slip = np.zeros(2)       # front, rear slip angle of the state, lagged
        self.warm = 0                        # samples since the matched filters (re)started
        self.lagged_z = 0.0                  # lag(delta - L r / v_x), (I2)
        self.stiffness = StiffnessIdentifier(
            (vehicle.cornering_stiffness_front, vehicle.cornering_stiffness_rear), config)
        self.front = FrictionIdentifier(vehicle.mu_prior, config)
        self.rear = FrictionIdentifier(vehicle.mu_prior, config)
        self.utilisation: deque[float] = deque(maxlen=config.floor_steps)
        self.proven: deque[float] = deque(maxlen=max(1, round(config.floor_memory_s / config.period)))
        self.faults = 0                      # lateral cross-check faults of the last state
        self.held_since: float | None = None  # sim time since the hand wheel is held
        self.last_steer: float | None = None
        # (step, learnt) every snapshot_period over the last rollback_s
        self.snapshot_every = max(1, round(config.snapshot_period / config.period))
        self.snapshots: deque[tuple[int, tuple]] = deque(
            [(-1, self._learnt())],
            maxlen=math.ceil(config.rollback_s / (self.snapshot_every * config.period) - 1e-9) + 1)
        self.last = self._estimate(-1, False, False, False)

    def _learnt(self) -> tuple:
        """What the data taught (restored by a rollback)."""
        st = self.stiffness
        return st.theta.copy(), st.p.copy(), self.front.theta, self.rear.theta

    def _roll_back(self) -> None:
        """A lateral channel was just flagged: the samples since the oldest snapshot may
        have carried the fault while the monitor qualified it; forget what they taught,
        except a lower mu (a rollback never gives back grip: overestimated friction is
        the dangerous side)."""
        st = self.stiffness
        theta, p, front, rear = self.snapshots[0][1]
        st.theta, st.p = theta.copy(), p.copy()
        for axle, old in ((self.front, front), (self.rear, rear)):
            axle.theta = min(axle.theta, old)     # the weights of the fusion stay: mu cannot rise
        self.snapshots = deque([self.snapshots[0]], maxlen=self.snapshots.maxlen)
        self.linear_car.reset()               # it ran on the C being forgotten
        self.utilisation.clear()
        self.proven.clear()

    def _snapshot(self, step: int) -> None:
        if step % self.snapshot_every == 0:
            self.snapshots.append((step, self._learnt()))

    def update(self, state: StateEstimate) -> TireEstimate:
        """Learn from one state estimate; returns the estimate for the next step."""
        cfg = self.cfg
        qualified = state.sensor_faults_cross_check & LATERAL_SIGNALS
        new_faults = qualified & ~self.faults
        self.faults = qualified
        if new_faults:
            self._roll_back()
        self._snapshot(state.step)
        trusted = lateral_quantities_trusted(state)
        fzf, fzr = state.fz[0] + state.fz[1], state.fz[2] + state.fz[3]
        fxf, fxr = state.fx[0] + state.fx[1], state.fx[2] + state.fx[3]
        # (one sum is finite only if every term is)
        finite = fzf > 0.0 and fzr > 0.0 and math.isfinite(
            state.fy_front + state.fy_rear + fxf + fxr + state.yaw_rate + state.steer_angle
            + state.ay)
        forces = forces_trusted(state) and finite and state.vx > 0.0
        c_taught = mu_taught = held = False
        self.stiffness.taught[:] = False
        if forces:
            if not self.matched.started:        # (re)start: no lag history to keep
                self.lagged_z, self.lagged_slip[:] = 0.0, 0.0
            self.warm = min(self.warm + 1, WARM_UP_STEPS)
            tau = self.v.relaxation_length / max(state.vx, 0.5)
            lag = 1.0 - math.exp(-cfg.period / tau)
            self.lagged_slip += lag * (np.array([
                0.5 * (state.slip_angle[0] + state.slip_angle[1]),
                0.5 * (state.slip_angle[2] + state.slip_angle[3])]) - self.lagged_slip)
            z, matched, instrument = self._matched(state, lag)
            friction = self._friction_sample(state)
            unbent = self._on_linear_part(state)
            self.spoilt_share += self.matched.alpha * ((0.0 if unbent else 1.0) - self.spoilt_share)
            held = self._hand_wheel_held(state)
            if trusted and state.vx >= cfg.min_speed and self.warm >= WARM_UP_STEPS:
                mu_taught = self._teach_friction(*friction)
                # (I3) first: a shortfall a lower mu explains is no C sample
                slip_taught = not mu_taught and held \
                    and self._friction_from_slip_difference(state, z, matched)
                c_taught = unbent and not slip_taught \
                    and self._teach_stiffness(state, z, matched, instrument)
                mu_taught = mu_taught or slip_taught
        else:
            self.matched.reset()
            self.instrument_rdot.reset()
            self.friction_signals.reset()
            self.linear_car.reset()
            self.warm, self.spoilt_share = 0, 0.0
        floored = False
        if forces:
            self.utilisation.append(axle_utilisation(state))
            self.proven.append(sum(self.utilisation) / len(self.utilisation))
            if held and self._at_limit(state) and slips_unknown(state):
                ceiling = max(self.utilisation[-1] / cfg.ceiling_fraction, cfg.mu_bounds[0])
                for axle in (self.front, self.rear):
                    if axle.mu > ceiling:
                        axle.theta = ceiling / axle.scale
                        mu_taught = True
            floor = min(cfg.floor_fraction * max(self.proven), cfg.mu_bounds[1])
            for axle in (self.front, self.rear):
                if axle.mu < floor:
                    axle.raise_to(floor)
                    floored = True
        else:
            self.held_since = None
        c_taught = c_taught and bool(self.stiffness.taught[:2].any())   # an offset is no tire data
        self.last = self._estimate(state.step, c_taught or mu_taught, mu_taught, floored)
        return self.last

    def _hand_wheel_held(self, state: StateEstimate) -> bool:
        """The hand wheel has been held still (below STEADY_STEER_RATE) for
        ``limit_steady_s``: the car is quasi-steady and the filters' lags do not matter.
        Tracks the hand wheel: call it once per step with trusted forces."""
        cfg = self.cfg
        still = self.last_steer is not None \
            and abs(state.steer_angle - self.last_steer) \
            < STEADY_STEER_RATE / self.v.steering_ratio * cfg.period
        self.last_steer = state.steer_angle
        if not still:
            self.held_since = None
            return False
        if self.held_since is None:
            self.held_since = state.time
        return state.time - self.held_since >= cfg.limit_steady_s - 1e-9

    def _at_limit(self, state: StateEstimate) -> bool:
        """The car is at its limit (needs no v_y): with the hand wheel held (checked by the
        caller), the linear car asks for at least ``limit_shortfall`` times the
        measured lateral acceleration, a_y,lin = v_x r_lin with the yaw rate of the linear
        car driven by the measured steering (linear_car.py, the current C, stepped this
        step by ``_matched``). Its dynamic r, not the steady-state v_x delta / (L + K v_x^2):
        in a lane change the car's a_y lags the steady value by more than 30 %, and a
        restarted observer had taken that lag for the limit (mu 1.0 -> 0.18 on a dry road)."""
        cfg = self.cfg
        if state.vx < cfg.min_speed:
            return False
        linear_ay = state.vx * float(self.linear_car.state[1])
        return linear_ay * state.ay > 0.0 and abs(linear_ay) >= cfg.limit_shortfall * abs(state.ay)

    def _matched(self, state: StateEstimate, lag: float) -> tuple[float, tuple, tuple]:
        """lag(delta - L r / v_x), the axle forces and loads, all equally late, and the
        instrument forces: the same balance with r' replaced by the linear car's
        (linear_car.py, the current C): correlated with the true r', not with the gyro's
        noise."""
        v, signals = self.v, self.matched
        model_rdot = self.instrument_rdot.update(
            self.linear_car.step(state.steer_angle, state.vx, *self.stiffness.c))
        rdot = signals.rdot.update(state.yaw_rate)
        z, *matched, in_f, in_r = regression_sample(
            signals.value, signals.previous, signals.started, signals.alpha, state.ay,
            state.steer_angle, state.yaw_rate, state.vx, state.fx, state.fz, v.wheelbase, rdot,
            model_rdot, v.mass, v.yaw_inertia, v.lr, self.x, self.y)
        signals.started = True
        self.lagged_z += lag * (z - self.lagged_z)
        return self.lagged_z, tuple(matched), (in_f, in_r)

    def _teach_stiffness(self, state: StateEstimate, z: float, matched: tuple,
                         instrument: tuple[float, float]) -> bool:
        """A C sample while both axles are near-linear and the regression filter holds less
        than ``bent_share`` of samples where (I2) fails (an axle bent in the state's slip
        angles): its low-pass would otherwise carry them into a linear present. (Samples
        above linear_utilisation teach nothing, their s(F) depends on the still uncertain
        mu, but do not spoil the filter: the brush inverse holds there if the curve is not
        bent; judging them by mu would stop all learning under a low mu prior.)"""
        fy_f, fy_r = matched[:2]
        tops = self._near_linear_tops(matched)
        if tops is None or self.spoilt_share > self.cfg.bent_share:
            return False
        noise = self._slip_noise(state.vx)
        slips = tuple(brush_tire.weighted_slip(f, top) for f, top in zip((fy_f, fy_r), tops, strict=True))
        instrument_slips = tuple(brush_tire.weighted_slip(f, top)
                                 for f, top in zip(instrument, tops, strict=True))
        significant = any(abs(f) >= floor
                          for f, floor in zip(instrument, self.straight_force, strict=True))
        return self.stiffness.update(z, slips, instrument_slips, noise, offset_only=not significant)

    def _near_linear_tops(self, matched: tuple) -> list[float] | None:
        """The axles' available lateral force mu_y F_z under the current mu, if both use at
        most ``linear_utilisation`` of it (a C sample's, and (I3)'s, near-linear part);
        else None."""
        fy_f, fy_r, fzf, fzr, fxf, fxr = matched
        mu = self._fused_mu()[0]
        tops = [brush_tire.available_lateral(mu, fz, fx) for fz, fx in ((fzf, fxf), (fzr, fxr))]
        if any(top <= 0.0 or abs(fy) > self.cfg.linear_utilisation * top
               for fy, top in zip((fy_f, fy_r), tops, strict=True)):
            return None
        return tops

    def _slip_noise(self, vx: float) -> float:
        """Variance of lag(delta - L r / v_x) about (I2): the model's, the steering's
        quantisation and the gyro's noise after the regression filter."""
        return self.cfg.slip_noise + self.steer_std ** 2 + (self.v.wheelbase * self.level_std / vx) ** 2

    def _friction_from_slip_difference(self, state: StateEstimate, z: float,
                                       matched: tuple) -> bool:
        """(I3): mu from the slip-angle difference, which needs no v_y (module docstring).
        With both axles below ``linear_utilisation`` of the current mu (|F_y| / mu_y F_z, as
        for a C sample; the caller checks that the hand wheel is held), a shortfall of z
        from (I3) beyond ``noise_significance`` sigma that a lower road mu explains is a
        measurement of mu: the highest mu in [floor, mu) that closes (I3), with the variance
        the slope of (I3) in mu gives it, split over the two axles (one road under both:
        their fusion then holds one measurement's information). True if mu was lowered."""
        cfg, st = self.cfg, self.stiffness
        if self._near_linear_tops(matched) is None:
            return False
        fy_f, fy_r, fzf, fzr, fxf, fxr = matched
        loads = ((fy_f, fzf, fxf), (fy_r, fzr, fxr))
        mu = self._fused_mu()[0]

        def regressor(m: float) -> np.ndarray:
            return st.regressor(tuple(
                brush_tire.weighted_slip(fy, brush_tire.available_lateral(m, fz, fx))
                for fy, fz, fx in loads))

        def shortfall(m: float) -> float:
            return z - float(regressor(m) @ st.theta)

        h = regressor(mu)
        variance = self._slip_noise(state.vx) + float(h @ st.p @ h)
        now = shortfall(mu)
        if abs(now) <= cfg.noise_significance * math.sqrt(variance):
            return False
        # the highest mu that closes (I3): a scan down to where an axle would slide, bisected
        floor = cfg.floor_fraction * max(self.proven) if self.proven else 0.0
        lowest = max(floor, cfg.mu_bounds[0],
                     *(math.hypot(fy, fx) / fz * (1.0 + 1e-6) for fy, fz, fx in loads))
        if lowest >= mu:
            return False
        sign = math.copysign(1.0, now)
        grid = np.linspace(mu, lowest, SLIP_DIFFERENCE_GRID)
        crossing = next((i for i in range(1, grid.size)
                         if math.copysign(1.0, shortfall(float(grid[i]))) != sign), None)
        if crossing is None:
            return False
        high, low = float(grid[crossing - 1]), float(grid[crossing])
        for _ in range(SLIP_DIFFERENCE_BISECTIONS):
            middle = 0.5 * (high + low)
            high, low = (middle, low) if math.copysign(1.0, shortfall(middle)) == sign \
                else (high, middle)
        measured = 0.5 * (high + low)
        step = 1e-3 * measured          # (above the root: below it an axle may slide)
        slope = (shortfall(measured) - shortfall(measured + step)) / step
        each = 2.0 * variance / max(slope * slope, 1e-300)
        lowered = [axle.measure(measured, each) for axle in (self.front, self.rear)]
        return any(lowered)

    def _on_linear_part(self, state: StateEstimate) -> bool:
        """No axle's state looks bent: |F_y| / (C |tan alpha|) >= linear_ratio wherever
        |alpha| >= min_slip_angle (a veto only: on a road whose mu is still unknown the
        utilisation test alone passes a tire near its top). The state's own forces and
        lagged slips, not the friction sample's: taking those (3 Hz, 50 ms later) left the
        ISO lane change's C_r 17 % low and the brush-model test's C 10-40 % off."""
        cfg = self.cfg
        for alpha, fy, c in zip(self.lagged_slip, (state.fy_front, state.fy_rear),
                                self.stiffness.c, strict=True):
            if abs(alpha) >= cfg.min_slip_angle and abs(fy) < cfg.linear_ratio * c * abs(math.tan(alpha)):
                return False
        return True

    def _friction_sample(self, state: StateEstimate) -> tuple:
        """The axle forces, loads and lagged slip angles of a friction sample, all through
        the state's r' filter (the state's own forces mix an instantaneous m a_y with a late
        I_z r': at a fast turn-in they lag the slips and read as a bent curve)."""
        v, signals = self.v, self.friction_signals
        rdot = signals.rdot.update(state.yaw_rate)
        sample = friction_sample(signals.value, signals.previous, signals.started, signals.alpha,
                                 state.ay, state.steer_angle, state.fx, state.fz,
                                 self.lagged_slip, rdot, v.mass, v.yaw_inertia, v.lr, self.x,
                                 self.y)
        signals.started = True
        return sample[:4], sample[4:]

    def _teach_friction(self, front: tuple, rear: tuple) -> bool:
        """Each axle's (alpha, F_y, F_z, F_x) sample teaches its mu if it is bent."""
        c_f, c_r = self.stiffness.c
        taught = False
        for axle, (alpha, fy, fz, fx), c, std in ((self.front, front, c_f, self.force_std[0]),
                                                  (self.rear, rear, c_r, self.force_std[1])):
            if abs(alpha) >= self.cfg.min_slip_angle and fy * alpha > 0.0:
                taught = axle.update(math.tan(alpha), fy, fz, fx, c, std) or taught
        return taught

    def _fused_mu(self) -> tuple[float, float]:
        info_f, info_r = 1.0 / self.front.var, 1.0 / self.rear.var
        mu = (info_f * self.front.mu + info_r * self.rear.mu) / (info_f + info_r)
        mu = min(max(float(mu), self.cfg.mu_bounds[0]), self.cfg.mu_bounds[1])
        return mu, 1.0 / (info_f + info_r)

    def _estimate(self, step: int, excited: bool, mu_taught: bool, floored: bool) -> TireEstimate:
        cfg = self.cfg
        fused, mu_var = self._fused_mu()
        c_f, c_r = self.stiffness.c
        var_f, var_r = self.stiffness.variances()
        exc_f, exc_r = self.stiffness.excitation()
        clamp_f, clamp_r = self.stiffness.clamped
        taught = self.stiffness.taught
        return TireEstimate(
            step=step, c_front=c_f, c_rear=c_r, mu=fused,
            confidence=max(0.0, 1.0 - math.sqrt(2.0 * mu_var / cfg.initial_covariance)),
            excited=excited, c_front_variance=var_f, c_rear_variance=var_r,
            mu_variance=mu_var * self.v.mu_prior ** 2, excitation_front=exc_f,
            excitation_rear=exc_r, c_front_held=not taught[0], c_rear_held=not taught[1],
            mu_held=not mu_taught, c_front_clamped=clamp_f, c_rear_clamped=clamp_r,
            mu_clamped=floored or not cfg.mu_bounds[0] < fused < cfg.mu_bounds[1],
            slip_offset=float(self.stiffness.theta[2]))
