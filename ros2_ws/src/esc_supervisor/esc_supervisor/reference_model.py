"""Desired yaw rate (paper Sec. IV-A): a linear bicycle reference with its own state.

The reference car is the linear car the driver expects: this car's own linear response,
with the cornering stiffnesses the tire identifier has learnt (the calibration's priors
until it has; a wrong prior then costs no intervention once the tires are identified).
Its state [beta_ref, r_ref] is advanced every control step by the
driver's steering and the current v_x and never reset to the measured state (were it
reset, r_d ~ r and the MPC would do nothing). The N desired yaw rates over the horizon
are predicted from that state holding the current steering and v_x, then truncated by
the friction limit (eq. 21): |r_d| <= (F_yf,max + F_yr,max) / (m v_x). The model's
maths is compiled (numba).
"""

import numpy as np

from esc_common.jit import njit
from esc_common.small_linalg import matvec
from esc_supervisor.discretization import zoh
from esc_supervisor.prediction_models import AxleForces, Chassis, bicycle_model


class ReferenceModel:
    """The reference car's state [beta_ref, r_ref] and its axle cornering stiffnesses;
    ``advance`` and ``predict`` move and extrapolate it (the supervisor calls them from
    its compiled step)."""

    def __init__(self, c_front: float, c_rear: float) -> None:
        self.tires = AxleForces(c_front, c_rear, 0.0, 0.0)
        self.state = np.zeros(2)

    def reset(self) -> None:
        self.state = np.zeros(2)

    def set_stiffness(self, c_front: float, c_rear: float) -> None:
        """The identified axle cornering stiffnesses (N/rad) of the reference car."""
        if (c_front, c_rear) != (self.tires.c_front, self.tires.c_rear):
            self.tires = AxleForces(c_front, c_rear, 0.0, 0.0)


@njit
def advance(chassis: Chassis, tires: AxleForces, state: np.ndarray, delta: float, vx: float,
            period: float) -> None:
    """Move the reference car (``state``, in place) one control period."""
    a, b_u, w = bicycle_model(chassis, tires, vx, delta)
    ad, _, ed = zoh(a, b_u, w, period)
    state[:] = matvec(ad, state) + ed


@njit
def predict(chassis: Chassis, tires: AxleForces, state: np.ndarray, delta: float, vx: float,
            tp: float, n_steps: int, r_limit: float) -> tuple[np.ndarray, np.ndarray]:
    """(r_d, beta_ref) at steps 1..N of t_p from the reference ``state``, holding the
    steering and v_x, r_d truncated to +-r_limit (eq. 21)."""
    a, b_u, w = bicycle_model(chassis, tires, vx, delta)
    ad, _, ed = zoh(a, b_u, w, tp)
    x = state.copy()
    r_d = np.empty(n_steps)
    beta = np.empty(n_steps)
    for k in range(n_steps):
        x = matvec(ad, x) + ed
        beta[k] = x[0]
        r_d[k] = min(max(x[1], -r_limit), r_limit)
    return r_d, beta


@njit
def yaw_rate_limit(fy_front_max: float, fy_rear_max: float, mass: float, vx: float) -> float:
    """Eq. 21: the largest yaw rate the available lateral force can sustain at v_x."""
    return (fy_front_max + fy_rear_max) / (mass * max(vx, 1e-3))
