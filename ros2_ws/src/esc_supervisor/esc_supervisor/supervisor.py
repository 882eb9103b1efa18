"""The supervisor (paper Sec. III-V): desired states, prediction model, closed-form MPC,
activation, the hydraulics' limit on M_z, output saturation; and the baseline controllers.

Activation (parameter ``gate``; the paper does not say how its ESC switches on):
- ``output`` (default): the controller is evaluated every step and acts once the moment it
  asks for, as a yaw acceleration |u_0| / I_z, reaches ``gate_on``; it stops after
  ``hold_time`` below ``gate_off``. Relative to I_z, so one threshold means the same on
  every car; and each variant switches on when its own model asks, so the paper's
  Fig. 7c "earlier actuation" of the lagged model is measurable.
- ``errors``: hysteresis on |r - r_d|, |beta - beta_d| and axle utilisation (the same
  instant for every variant by construction).
- ``none``: the MPC's moment as computed, every step (the paper's formulation).
No gate starts an intervention while the hand-wheel angle is held (VehicleState
``sensor_faults``: the estimator holds a faulty steering angle for up to a second): in a
turn-in a held angle reads as oversteer, and the ESC would brake against the driver (the
fault table's steering spike before the ESC acts: 2740 N m against the fault-free run's
moment). An intervention already running continues on the held value.

The hydraulics' limit (``rate_limited``): from one period to the next |M_z| grows by at
most what the calibration's build rate adds on a front wheel, brake_build_rate t_s K_B,f
(t_f / 2) / R (215 N m on the sedan), and shrinks by at most the release rate's share
(1431 N m); a reversal first releases, then builds the other side. The step that
activates is exempt (the hydraulics then start with their own build rate and lag).
Without it the MPC reversed M_z from -6.9 to +5.5 kN m in one step on the SUV's slalom.

Variants (parameter ``variant``):
- ``proposed``: lagged bicycle model with linearized tires (eq. 20), tracks r_d and
  beta_d with the desired input M_z,d (eq. 25).
- ``conventional``: the paper's baseline, ordinary MPC on the plain bicycle model with
  linear tires (eq. 1-4, identified C_f, C_r), tracking r_d only, u_d = 0; same N, t_p,
  R and yaw-rate weight.
- ``lag_only`` (Fig. 7a): proposed model, r_d only (no beta_d, u_d = 0).
- ``betad_only`` (Fig. 7b): plain bicycle model with linearized tires, r_d, beta_d, M_z,d.
- ``rule_based``: industry-style thresholds: M_z = k_r (r_d - r) outside a yaw-rate
  dead band plus k_beta sign(beta) (|beta| - beta_threshold) beyond a side-slip threshold.
- ``off``: never intervenes (mode OFF).

Weights: Q = P = diag(q_beta, 0, q_r, 0) (4 states) or diag(q_beta, q_r) (2 states), R.
The Table I exponent is unreadable in the scan; the default is 10^8 (Q = diag(1, 0, 7, 0)
1e8): straight at 22 m/s with a 0.1 rad/s yaw-rate error the proposed MPC's first move
asks 1063 N m (10^7: 141 N m, below the activation gate; 10^9: 4272 N m). It is a
parameter, ``weight_exponent``.
"""
from dataclasses import dataclass, replace
import math

import numpy as np

from esc_common.config import spec
from esc_common.signals import (
    BIT,
    Mode,
    Saturation,
    StateEstimate,
    StateStatus,
    TireEstimate,
    YawMoment,
)
from esc_common.vehicle import VehicleParams
from esc_supervisor import desired_states as ds
from esc_supervisor import mpc
from esc_supervisor.reference_model import ReferenceModel
from esc_supervisor.step_maths import Plan, finite, horizon_qp, plan

VARIANTS = ('proposed', 'conventional', 'lag_only', 'betad_only', 'rule_based', 'off')

#: VehicleState.sensor_faults bit of the hand-wheel angle (held while faulty)
STEERING_HELD = BIT['steering_wheel_angle']


@dataclass(frozen=True)
class SupervisorConfig:
    variant: str = spec('controller variant', choices=VARIANTS)
    period: float = spec('control period t_s, s', 0.001, 1.0)
    horizon: int = spec('prediction steps N', 1, 100)
    prediction_step: float = spec('prediction step t_p, s', 0.001, 1.0)
    weight_exponent: float = spec('Q = P = diag(q_beta, 0, q_r, 0) x 10^this', 0.0, 15.0)
    q_beta: float = spec('side-slip weight (before 10^weight_exponent)', 0.0, 1e6)
    q_yaw_rate: float = spec('yaw-rate weight (before 10^weight_exponent)', 0.0, 1e6)
    r_weight: float = spec('input weight R on (M_z - M_z,d)^2', 1e-9, 1e9)
    min_tau: float = spec('lower bound of tau = sigma / v_x, s', 1e-4, 1.0)
    saturation_threshold: float = spec('|F_y| / F_y,max at which an axle counts as saturated '
                                       '(understeer / oversteer case)', 0.0, 1.0)
    activation_utilisation: float = spec('axle utilisation that activates the ESC', 0.0, 1.5)
    deactivation_utilisation: float = spec('utilisation below which it may deactivate', 0.0, 1.5,
                                           below='activation_utilisation')
    yaw_error_on: float = spec('|r - r_d| that activates, rad/s', 0.0, 2.0)
    yaw_error_off: float = spec('|r - r_d| below which it may deactivate, rad/s', 0.0, 2.0,
                                below='yaw_error_on')
    beta_error_on: float = spec('|beta - beta_d| that activates, rad', 0.0, 1.0)
    beta_error_off: float = spec('|beta - beta_d| below which it may deactivate, rad', 0.0, 1.0,
                                 below='beta_error_on')
    hold_time: float = spec('time below all off thresholds before deactivating, s', 0.0, 10.0)
    linearisation: str = spec("eq. 18-19 'per_tire' (each tire's combined-slip curve at its own "
                              "kappa, alpha and F_z, summed per axle; the paper) or 'axle' (one "
                              "pure-lateral axle curve at the axle load, mu lowered by the "
                              "friction ellipse)", choices=('per_tire', 'axle'))
    gate: str = spec("activation: 'output' (the controller's |u_0| / I_z against gate_on / gate_off), "
                     "'errors' (hysteresis on errors and utilisation) or 'none' (the paper: "
                     "the MPC's moment as computed)", choices=('output', 'errors', 'none'))
    gate_on: float = spec("gate 'output': the controller acts once its |M_z| / I_z (the yaw "
                          "acceleration it asks for) reaches this, rad/s^2", 0.0, 100.0)
    gate_off: float = spec("gate 'output': below this for hold_time it stops, rad/s^2", 0.0,
                           100.0, below='gate_on')
    rate_limited: bool = spec('one-step |Delta M_z| limited to what the hydraulics build or '
                              'release in a period (the calibration\'s build / release rates)')
    min_speed: float = spec('no intervention below this v_x, m/s', 0.0, 50.0)
    rule_yaw_gain: float = spec('rule_based: M_z per yaw-rate error, N m s/rad', 0.0, 1e6)
    rule_beta_gain: float = spec('rule_based: M_z per side slip beyond threshold, N m/rad',
                                 0.0, 1e7)
    rule_beta_threshold: float = spec('rule_based: side-slip threshold, rad', 0.0, 1.0)


@dataclass(frozen=True)
class Design:
    """What a variant uses: model, weights, references."""

    lagged: bool
    linearized: bool
    track_beta: bool
    desired_input: bool


DESIGNS = {
    'proposed': Design(lagged=True, linearized=True, track_beta=True, desired_input=True),
    'conventional': Design(lagged=False, linearized=False, track_beta=False, desired_input=False),
    'lag_only': Design(lagged=True, linearized=True, track_beta=False, desired_input=False),
    'betad_only': Design(lagged=False, linearized=True, track_beta=True, desired_input=True),
}


class Supervisor:
    def __init__(self, vehicle: VehicleParams, config: SupervisorConfig) -> None:
        if config.deactivation_utilisation > config.activation_utilisation \
                or config.yaw_error_off > config.yaw_error_on \
                or config.beta_error_off > config.beta_error_on:
            raise ValueError('supervisor config: off thresholds must not exceed on thresholds')
        self.v = vehicle
        self.cfg = config
        self.reference = ReferenceModel(vehicle.cornering_stiffness_front,
                                        vehicle.cornering_stiffness_rear)
        self.active = False
        self._quiet_time = 0.0
        self._last_mz = 0.0
        #: the last step's plan (references, axles) and, if the MPC ran, its QP and U*
        #: (debug, tests, benchmark)
        self.last_info: Plan | None = None
        self.last_qp: mpc.CondensedQp | None = None
        self.last_u: np.ndarray | None = None
        # M_z per step the hydraulics can add (build) or remove (release) on a front wheel
        per_pa = vehicle.brake_gain_front * vehicle.half_track_front / vehicle.wheel_radius
        self.build_step = vehicle.brake_build_rate * config.period * per_pa
        self.release_step = vehicle.brake_release_rate * config.period * per_pa
        self.max_moment = moment_capacity(vehicle)

    def reconfigure(self, **changes) -> None:
        """Change parameters at run time (e.g. the ESC-off switch: variant='off')."""
        self.cfg = replace(self.cfg, **changes)

    def reset(self) -> None:
        self.reference.reset()
        self.active = False
        self._quiet_time = 0.0
        self._last_mz = 0.0

    # ---- one step ---------------------------------------------------------------------
    def step(self, s: StateEstimate, t: TireEstimate) -> YawMoment:
        cfg = self.cfg
        if cfg.variant == 'off':
            self.active = False
            return YawMoment(step=s.step, mz=0.0, mz_desired=0.0, yaw_rate_desired=0.0,
                             beta_desired=0.0, mode=Mode.OFF, saturation=Saturation.NONE,
                             reason='ESC off')
        scalars = s.vx + s.vy + s.beta + s.beta_dot + s.yaw_rate + s.yaw_acceleration \
            + s.steer_angle + s.fy_front + s.fy_rear + t.c_front + t.c_rear + t.mu
        if s.status == StateStatus.INVALID \
                or not finite(scalars, s.fx, s.fz, s.slip_angle, s.slip_ratio):
            self.reset()
            return self._safe(s.step, Saturation.INVALID_INPUT,
                              s.status_reason or 'non-finite state or tire estimate')
        if not (0.05 <= t.mu <= 2.0) or t.c_front <= 0.0 or t.c_rear <= 0.0:
            self.reset()
            return self._safe(s.step, Saturation.INVALID_INPUT,
                              f'tire parameters out of range (mu {t.mu:.3f}, C_f {t.c_front:.0f}, '
                              f'C_r {t.c_rear:.0f})')
        vx = s.vx
        if vx < max(cfg.min_speed, 0.5):
            self.reset()
            return self._safe(s.step, Saturation.LOW_SPEED, f'v_x {vx:.2f} m/s below '
                              f'{cfg.min_speed} m/s')

        delta = s.steer_angle
        self.reference.set_stiffness(t.c_front, t.c_rear)
        v = self.v
        p = plan(self.reference.state, v.mass, v.yaw_inertia, v.lf, v.lr,
                 self.reference.tires.c_front, self.reference.tires.c_rear, cfg.period,
                 cfg.prediction_step, cfg.horizon, cfg.saturation_threshold,
                 cfg.linearisation == 'per_tire', v.longitudinal_stiffness,
                 v.relaxation_length, cfg.min_tau, vx, delta, s.fy_front, s.fy_rear, s.fx, s.fz,
                 s.slip_angle, s.slip_ratio, t.c_front, t.c_rear, t.mu)
        self.last_info, self.last_qp, self.last_u = p, None, None
        r_now = p.r_now
        yaw_error = abs(s.yaw_rate - r_now)
        beta_error = abs(s.beta - p.beta_d[0])
        utilisation = max(p.fy_front / p.fy_front_max if p.fy_front_max else 1.0,
                          p.fy_rear / p.fy_rear_max if p.fy_rear_max else 1.0)
        was_active = self.active
        if cfg.gate == 'errors':
            self._update_activation(yaw_error, beta_error, utilisation)
            asked = self._controller_moment(s, t, p) if self.active else 0.0
        else:
            asked = self._controller_moment(s, t, p)
            self._gate(abs(asked))
        held = not was_active and self.active and bool(s.sensor_faults & STEERING_HELD)
        if held:
            self.active = False
        if self.active:
            mz, mode, saturation, reason = self._intervention(s, r_now, p.case, p.clamped,
                                                              asked)
        else:
            mz, mode, saturation, reason = 0.0, Mode.INACTIVE, Saturation.NONE, \
                'hand-wheel angle held: no intervention starts' if held else ''
        if cfg.rate_limited and was_active:
            # (the step that activates asks what the MPC computed: the hydraulics start from
            # the driver's pressure with their own build rate and lag)
            mz = moment_step(self._last_mz, mz, self.build_step, self.release_step)
        self._last_mz = mz
        return YawMoment(step=s.step, mz=mz, mz_desired=float(p.mz_d[0]), yaw_rate_desired=r_now,
                         beta_desired=float(p.beta_d[0]), mode=mode, saturation=saturation,
                         reason=reason, fy_front_max=p.fy_front_max, fy_rear_max=p.fy_rear_max,
                         c_front0=p.c_front0, c_rear0=p.c_rear0, fy_front0=p.fy_front0,
                         fy_rear0=p.fy_rear0, tau=p.tau)

    def _controller_moment(self, s: StateEstimate, t: TireEstimate, p: Plan) -> float:
        """The variant's moment as it asks for it (what the gate judges: before saturation)."""
        if self.cfg.variant == 'rule_based':
            return self._rule_based(s, p.r_now)
        return self._mpc(s, t, DESIGNS[self.cfg.variant], p)

    def _intervention(self, s: StateEstimate, r_now: float, case: int, clamped: bool,
                      mz: float) -> tuple[float, Mode, Saturation, str]:
        """(M_z, mode, saturation, reason) of an active ESC asking for ``mz``, limited to
        what the brakes of one side can make (``moment_capacity``)."""
        if case == ds.Case.NEITHER:
            mode = Mode.UNDERSTEER if s.yaw_rate * (r_now - s.yaw_rate) > 0.0 else Mode.OVERSTEER
        else:
            mode = Mode.UNDERSTEER if case == ds.Case.UNDERSTEER else Mode.OVERSTEER
        saturation, reason = (Saturation.FORCE_LIMIT, 'wanted axle force clamped') if clamped \
            else (Saturation.NONE, '')
        if abs(mz) > self.max_moment:
            mz = math.copysign(self.max_moment, mz)
            saturation, reason = Saturation.MOMENT_LIMIT, \
                f'|M_z| limited to {self.max_moment:.0f} N m (brake capacity)'
        return float(mz), mode, saturation, reason

    def _gate(self, asked: float) -> None:
        cfg = self.cfg
        if cfg.gate == 'none':
            self.active = True
            return
        if not self.active:
            if asked >= cfg.gate_on * self.v.yaw_inertia:
                self.active, self._quiet_time = True, 0.0
            return
        quiet = asked < cfg.gate_off * self.v.yaw_inertia
        self._quiet_time = self._quiet_time + cfg.period if quiet else 0.0
        if self._quiet_time >= cfg.hold_time:
            self.active = False

    def _update_activation(self, yaw_error: float, beta_error: float, utilisation: float) -> None:
        cfg = self.cfg
        if not self.active:
            if yaw_error >= cfg.yaw_error_on or beta_error >= cfg.beta_error_on \
                    or utilisation >= cfg.activation_utilisation:
                self.active = True
                self._quiet_time = 0.0
            return
        quiet = yaw_error < cfg.yaw_error_off and beta_error < cfg.beta_error_off \
            and utilisation < cfg.deactivation_utilisation
        self._quiet_time = self._quiet_time + cfg.period if quiet else 0.0
        if self._quiet_time >= cfg.hold_time:
            self.active = False

    def _mpc(self, s: StateEstimate, t: TireEstimate, design: Design, p: Plan) -> float:
        cfg, v = self.cfg, self.v
        scale = 10.0 ** cfg.weight_exponent
        if design.linearized:
            tires = (p.c_front0, p.c_rear0, p.fy_front0, p.fy_rear0)
        else:
            tires = (t.c_front, t.c_rear, 0.0, 0.0)
        u_ref = p.mz_d if design.desired_input else np.zeros_like(p.mz_d)
        qp = mpc.CondensedQp(*horizon_qp(
            design.lagged, v.mass, v.yaw_inertia, v.lf, v.lr, *tires, s.vx, s.steer_angle, p.tau,
            cfg.prediction_step, s.beta, s.beta_dot, s.yaw_rate, s.yaw_acceleration, p.beta_d,
            p.r_d, u_ref, cfg.q_beta * scale if design.track_beta else 0.0,
            cfg.q_yaw_rate * scale, cfg.r_weight))
        u = mpc.solve(qp)
        self.last_qp, self.last_u = qp, u
        return float(u[0])

    def _rule_based(self, s: StateEstimate, r_d: float) -> float:
        cfg = self.cfg
        error = r_d - s.yaw_rate
        dead = cfg.yaw_error_off
        mz = cfg.rule_yaw_gain * math.copysign(max(abs(error) - dead, 0.0), error)
        excess = abs(s.beta) - cfg.rule_beta_threshold
        if excess > 0.0:
            mz += cfg.rule_beta_gain * math.copysign(excess, s.beta)
        return mz

    def _safe(self, step: int, saturation: Saturation, reason: str) -> YawMoment:
        return YawMoment(step=step, mz=0.0, mz_desired=0.0, yaw_rate_desired=0.0,
                         beta_desired=0.0, mode=Mode.INACTIVE, saturation=saturation,
                         reason=reason)


def moment_capacity(v: VehicleParams) -> float:
    """Largest |M_z| the brakes can make: both wheels of one side at the calibration's
    maximum pressure, t_f K_B,f p_max / R + t_r K_B,r p_max / R (N m; the road's friction
    limits it further, the coordinator's slip limiter sees to that)."""
    return v.brake_max_pressure * (v.half_track_front * v.brake_gain_front
                                   + v.half_track_rear * v.brake_gain_rear) / v.wheel_radius


def moment_step(previous: float, target: float, build: float, release: float) -> float:
    """The M_z nearest ``target`` the hydraulics reach in one period from ``previous``:
    |M_z| grows by at most ``build`` and shrinks by at most ``release``; a reversal first
    releases to 0, then builds the other side with what is left of the period."""
    if previous * target < 0.0:
        if abs(previous) > release:
            return previous - math.copysign(release, previous)
        left = 1.0 - abs(previous) / release
        return math.copysign(min(abs(target), build * left), target)
    if abs(target) >= abs(previous):
        return math.copysign(min(abs(target), abs(previous) + build), target)
    return math.copysign(max(abs(target), abs(previous) - release), previous)
