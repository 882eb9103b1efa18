"""The condensed QP of one control step (compiled, numba): the variant's prediction model
at the current state (eq. 20 lagged, or eq. 1-2), its ZOH discretization (eq. 24), the
references over the horizon and the condensing of eq. 28-33, in one call.

The same functions the supervisor's blocks offer one by one (``prediction_models``,
``discretization``, ``mpc``), composed without leaving machine code: from Python each of
those calls costs more in dispatch than in arithmetic.
"""
import numpy as np

from esc_common.jit import njit
from esc_supervisor import mpc
from esc_supervisor.discretization import zoh
from esc_supervisor.prediction_models import AxleForces, Chassis, bicycle_model, lagged_model


@njit
def horizon_qp(lagged: bool, chassis: Chassis, tires: AxleForces, vx: float, delta: float,
               tau: float, tp: float, beta: float, beta_dot: float, yaw_rate: float,
               yaw_acceleration: float, beta_d: np.ndarray, r_d: np.ndarray, u_ref: np.ndarray,
               q_beta: float, q_r: float, r_weight: float) -> tuple[np.ndarray, np.ndarray]:
    """(H, g) of the step's QP: state [beta, beta_dot, r, r_dot] with Q = P =
    diag(q_beta, 0, q_r, 0) if ``lagged``, else [beta, r] with diag(q_beta, q_r); the
    references (beta_d, r_d) at steps 1..N and u_ref the desired inputs."""
    n = r_d.shape[0]
    if lagged:
        a, b_u, w = lagged_model(chassis, tires, vx, delta, tau)
        x0 = np.array([beta, beta_dot, yaw_rate, yaw_acceleration])
        x_ref = np.zeros((n, 4))
        x_ref[:, 0] = beta_d
        x_ref[:, 2] = r_d
        q = np.array([q_beta, 0.0, q_r, 0.0])
    else:
        a, b_u, w = bicycle_model(chassis, tires, vx, delta)
        x0 = np.array([beta, yaw_rate])
        x_ref = np.zeros((n, 2))
        x_ref[:, 0] = beta_d
        x_ref[:, 1] = r_d
        q = np.array([q_beta, q_r])
    ad, bd, ed = zoh(a, b_u, w, tp)
    return mpc.condensed(ad, bd, ed, x0, x_ref, u_ref, q, q, r_weight)
