"""Desired yaw rate (paper Sec. IV-A): a linear bicycle reference with its own state.

The reference car is the linear car the driver expects: this car's own linear response,
with the cornering stiffnesses the tire identifier has learnt (the calibration's priors
until it has; a wrong prior then costs no intervention once the tires are identified).
Its state [beta_ref, r_ref] is advanced every control step by the
driver's steering and the current v_x and never reset to the measured state (were it
reset, r_d ~ r and the MPC would do nothing). The N desired yaw rates over the horizon
are predicted from that state holding the current steering and v_x, then truncated by
the friction limit (eq. 21): |r_d| <= (F_yf,max + F_yr,max) / (m v_x).
"""
import math

import numpy as np

from esc_supervisor.discretization import zoh
from esc_supervisor.prediction_models import AxleForces, Chassis, bicycle_model


class ReferenceModel:
    def __init__(self, chassis: Chassis, c_front: float, c_rear: float, period: float) -> None:
        self.chassis = chassis
        self.tires = AxleForces(c_front, c_rear)
        self.period = period
        self.state = np.zeros(2)        # [beta_ref, r_ref]

    def reset(self) -> None:
        self.state = np.zeros(2)

    def set_stiffness(self, c_front: float, c_rear: float) -> None:
        """The identified axle cornering stiffnesses (N/rad) of the reference car."""
        if (c_front, c_rear) != (self.tires.c_front, self.tires.c_rear):
            self.tires = AxleForces(c_front, c_rear)

    def advance(self, delta: float, vx: float) -> np.ndarray:
        """Move the reference car one control period; returns [beta_ref, r_ref]."""
        a, b_u, w = bicycle_model(self.chassis, self.tires, vx, delta)
        ad, _, ed = zoh(a, b_u, w, self.period)
        self.state = ad @ self.state + ed
        return self.state

    def predict(self, delta: float, vx: float, tp: float, n_steps: int,
                r_limit: float) -> tuple[np.ndarray, np.ndarray]:
        """(r_d, beta_ref) at steps 1..N of t_p from the current reference state, r_d
        truncated to +-r_limit (eq. 21)."""
        a, b_u, w = bicycle_model(self.chassis, self.tires, vx, delta)
        ad, _, ed = zoh(a, b_u, w, tp)
        x = self.state.copy()
        out = np.zeros((n_steps, 2))
        for k in range(n_steps):
            x = ad @ x + ed
            out[k] = x
        r_d = np.clip(out[:, 1], -r_limit, r_limit)
        return r_d, out[:, 0]


def yaw_rate_limit(fy_front_max: float, fy_rear_max: float, mass: float, vx: float) -> float:
    """Eq. 21: the largest yaw rate the available lateral force can sustain at v_x."""
    return (fy_front_max + fy_rear_max) / (mass * max(vx, 1e-3))


def sign_or_steer(r_d: float, delta: float) -> float:
    """Turn direction: the sign of r_d, or of the steering when r_d is zero."""
    if r_d != 0.0:
        return math.copysign(1.0, r_d)
    return math.copysign(1.0, delta) if delta != 0.0 else 1.0
