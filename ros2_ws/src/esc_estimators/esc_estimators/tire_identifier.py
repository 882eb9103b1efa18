"""Online identification of C_f, C_r and mu (paper Sec. II, ref. [22]) by linearized
recursive least squares on the brush model.

Per axle, the brush lateral force (eq. 14-15) with the axle's longitudinal force F_x
taking its share of the friction ellipse is
    F_y = mu_y F_z (1 - (1 - u)^3) sign(alpha),   u = min(C |tan alpha| / (3 mu_y F_z), 1),
    mu_y = sqrt(mu^2 - (F_x / F_z)^2).
It is linearized at the current estimate every step; the gradients
    dF/dC  = (1 - u)^2 |tan alpha|                              (0 once sliding)
    dF/dmu = F_z (1 - (1 - u)^3 - 3 u (1 - u)^2) mu / mu_y       (F_z mu / mu_y once sliding)
are the regressors of recursive least-squares steps (Kalman form, with a small random
walk of the parameters instead of exponential forgetting, so the covariance cannot
wind up). The two parameters are taught by different data: a sample on the linear part
of the curve (measured |F_y| / (C |tan alpha|) above ``linear_ratio``, a test that does
not depend on the mu estimate) updates C, a sample clearly on the bent or sliding part
(ratio below ``bent_ratio``) updates mu; the samples in between, where a transient of
the tire lag looks like curvature, teach neither. C is then the initial slope of the
real curve, whatever its shape, and mu the level of its top. Forces are normalised by the axle load.

The tires lag the slip angle by tau = sigma / v_x (eq. 7-9): the force of a sample is
matched with the slip angle passed through that first-order lag (sigma: the vehicle
file's relaxation length), otherwise every steering transient would bias C and mu.

Excitation checks: a sample with |alpha| below ``min_slip_angle``, a force of the wrong
sign, low speed or a state that is not OK is not used and the estimate is held.
Estimates are bounded. ``confidence`` = 1 - sqrt(variance of mu / initial variance): how
much the data has pinned down the friction, the parameter the supervisor leans on.
The two axles' mu are fused by their information (1 / variance).
"""
from dataclasses import dataclass
import math

import numpy as np

from esc_common.config import spec
from esc_common.signals import (
    LATERAL_SIGNALS,
    Degraded,
    StateEstimate,
    StateStatus,
    TireEstimate,
    prior_tires,
)
from esc_common.vehicle import VehicleParams


@dataclass(frozen=True)
class IdentifierConfig:
    period: float = spec('update period, s', 0.001, 1.0)
    initial_covariance: float = spec('initial variance of C / C_prior and mu / mu_prior', 1e-6, 1e3)
    process_noise: float = spec('random-walk variance added per update (tracking speed)', 0.0, 1.0)
    measurement_noise: float = spec('variance of F_y / F_z residuals', 1e-9, 1.0)
    min_slip_angle: float = spec('|alpha| below which a sample is not informative, rad', 0.0, 0.2)
    linear_ratio: float = spec('|F_y| / (C |tan alpha|) above which a sample is on the linear '
                               'part of the curve and teaches C', 0.0, 1.0)
    bent_ratio: float = spec('|F_y| / (C |tan alpha|) below which a sample is on the bent or '
                             'sliding part and teaches mu (in between: neither)', 0.0, 1.0,
                             below='linear_ratio')
    min_speed: float = spec('no identification below this speed, m/s', 0.0, 50.0)
    stiffness_bounds: tuple[float, ...] = spec('C bounds as multiples of the prior [low, high]',
                                               0.05, 20.0, ordered=True)
    mu_bounds: tuple[float, ...] = spec('mu bounds [low, high]', 0.05, 2.0, ordered=True)


class AxleIdentifier:
    """Linearized RLS on the scaled parameters C / C_prior and mu / mu_prior of one axle."""

    def __init__(self, c_prior: float, mu_prior: float, cfg: IdentifierConfig) -> None:
        self.cfg = cfg
        self.scale = np.array([c_prior, mu_prior])
        self.theta = np.ones(2)
        self.var = np.full(2, cfg.initial_covariance)
        self.updates = {'C': 0, 'mu': 0}      # samples that taught each parameter

    @property
    def c(self) -> float:
        lo, hi = self.cfg.stiffness_bounds
        return min(max(float(self.theta[0] * self.scale[0]), lo * self.scale[0]), hi * self.scale[0])

    @property
    def mu(self) -> float:
        lo, hi = self.cfg.mu_bounds
        return min(max(float(self.theta[1] * self.scale[1]), lo), hi)

    def model(self, t: float, fz: float, fx: float) -> tuple[float, float, float]:
        """Brush F_y / F_z at the current estimate and its gradients w.r.t. the scaled
        C and mu."""
        c, mu = self.c, self.mu
        mu_y = math.sqrt(max(mu * mu - (fx / fz) ** 2, 1e-4))
        u = min(c * abs(t) / (3.0 * mu_y * fz), 1.0)
        sign = math.copysign(1.0, t)
        force = sign * mu_y * (1.0 - (1.0 - u) ** 3)
        d_c = sign * (1.0 - u) ** 2 * abs(t) / fz
        d_mu = sign * (1.0 - (1.0 - u) ** 3 - 3.0 * u * (1.0 - u) ** 2) * mu / mu_y
        return force, d_c * self.scale[0], d_mu * self.scale[1]

    def update(self, t: float, fy: float, fz: float, fx: float) -> str:
        """One RLS step on C (linear sample) or mu (bent sample); returns which ('' if
        the sample lies in between and teaches neither)."""
        cfg = self.cfg
        predicted, h_c, h_mu = self.model(t, fz, fx)
        ratio = abs(fy) / (self.c * abs(t))
        if cfg.bent_ratio < ratio < cfg.linear_ratio:
            return ''
        linear = ratio >= cfg.linear_ratio
        i, h = (0, h_c) if linear else (1, h_mu)
        self.var[i] = min(self.var[i] + cfg.process_noise, cfg.initial_covariance)
        gain = self.var[i] * h / (h * h * self.var[i] + cfg.measurement_noise)
        self.theta[i] += gain * (fy / fz - predicted)
        self.var[i] *= 1.0 - gain * h
        lo, hi = cfg.stiffness_bounds
        self.theta[0] = min(max(self.theta[0], lo), hi)
        mu_lo, mu_hi = cfg.mu_bounds
        self.theta[1] = min(max(self.theta[1], mu_lo / self.scale[1]), mu_hi / self.scale[1])
        taught = 'C' if linear else 'mu'
        self.updates[taught] += 1
        return taught


def lateral_quantities_trusted(state: StateEstimate) -> bool:
    """The state's slip angles and axle forces may be learnt from: OK, or DEGRADED only
    because a channel the lateral state is not built from is substituted (a_x, whose
    substitute comes from the wheels, a wheel speed, the engine torque, the
    master-cylinder pressure)."""
    if state.status == StateStatus.OK:
        return True
    return state.status == StateStatus.DEGRADED and state.degraded_causes == Degraded.SENSOR \
        and not state.sensor_faults & LATERAL_SIGNALS


class TireIdentifier:
    """C_f, C_r, mu from estimated axle forces and slips; ``update`` once per step."""

    def __init__(self, vehicle: VehicleParams, config: IdentifierConfig) -> None:
        if len(config.stiffness_bounds) != 2 or len(config.mu_bounds) != 2:
            raise ValueError('identifier config: stiffness_bounds and mu_bounds need 2 values')
        self.v = vehicle
        self.cfg = config
        self.lagged_slip = np.zeros(2)       # front, rear axle slip angle through the tire lag
        self.front = AxleIdentifier(vehicle.cornering_stiffness_front, vehicle.mu_prior, config)
        self.rear = AxleIdentifier(vehicle.cornering_stiffness_rear, vehicle.mu_prior, config)
        self.last = prior_tires(self.front.c, self.rear.c, vehicle.mu_prior)

    def update(self, state: StateEstimate) -> TireEstimate:
        """Learn from one state estimate; returns the estimate for the next step."""
        cfg = self.cfg
        excited = False
        lateral_ok = lateral_quantities_trusted(state)
        usable = lateral_ok and state.vx >= cfg.min_speed
        slip = np.array([0.5 * (state.slip_angle[0] + state.slip_angle[1]),
                         0.5 * (state.slip_angle[2] + state.slip_angle[3])])
        if lateral_ok and np.all(np.isfinite(slip)):
            tau = self.v.relaxation_length / max(state.vx, 0.5)
            self.lagged_slip += (1.0 - math.exp(-cfg.period / tau)) * (slip - self.lagged_slip)
        for axle, alpha, fy, fz, fx in (
                (self.front, self.lagged_slip[0], state.fy_front, state.fz[0] + state.fz[1],
                 state.fx[0] + state.fx[1]),
                (self.rear, self.lagged_slip[1], state.fy_rear, state.fz[2] + state.fz[3],
                 state.fx[2] + state.fx[3])):
            if usable and fz > 0.0 and abs(alpha) >= cfg.min_slip_angle \
                    and fy * alpha > 0.0 and math.isfinite(fy) and math.isfinite(fx):
                excited = bool(axle.update(math.tan(alpha), fy, fz, fx)) or excited
        info_f = 1.0 / self.front.var[1]
        info_r = 1.0 / self.rear.var[1]
        mu = (info_f * self.front.mu + info_r * self.rear.mu) / (info_f + info_r)
        mu = min(max(float(mu), cfg.mu_bounds[0]), cfg.mu_bounds[1])   # rounding of the mean
        mu_var = 1.0 / (info_f + info_r)
        confidence = max(0.0, 1.0 - math.sqrt(mu_var / cfg.initial_covariance))
        self.last = TireEstimate(step=state.step, c_front=self.front.c, c_rear=self.rear.c,
                                 mu=mu, confidence=confidence, excited=excited)
        return self.last
