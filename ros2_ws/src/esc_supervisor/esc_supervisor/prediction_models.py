"""Prediction models of the supervisor in continuous time, x' = A x + B_u M_z + w.

- ``lagged_model``: the bicycle model with lagged, linearized tire forces, state
  x = [beta, beta_dot, r, r_dot] (paper eq. 12-13 and 20). B_u is the paper's: it treats
  M_z as acting through the same first-order lag (the dM_z/dt / I_z term of exact
  differentiation of eq. 11 is dropped); as tau -> 0 the model reduces to eq. 1-2.
- ``bicycle_model``: the plain bicycle model, x = [beta, r] (eq. 1-2 with eq. 3-6 or, with
  a linearization, eq. 18-19 without the lag).

Both take the axle tire force as F_y = C0 alpha + F_y0 (eq. 18-19); the plain linear tire
of eq. 3-4 is the special case F_y0 = 0, C0 = C. Compiled (numba); the parameters are
named tuples so compiled code takes them as they are.
"""
from typing import NamedTuple

import numpy as np

from esc_common.jit import njit


class AxleForces(NamedTuple):
    """Axle lateral force model F_y = slope * alpha + intercept, front and rear."""

    c_front: float
    c_rear: float
    fy_front0: float = 0.0
    fy_rear0: float = 0.0


class Chassis(NamedTuple):
    mass: float
    yaw_inertia: float
    lf: float
    lr: float


@njit
def lagged_model(ch: Chassis, tires: AxleForces, vx: float, delta: float, tau: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B_u, w) of eq. 20 with w = B_s0 delta + E_add."""
    m, iz, lf, lr = ch.mass, ch.yaw_inertia, ch.lf, ch.lr
    cf, cr = tires.c_front, tires.c_rear
    a = np.array([
        [0.0, 1.0, 0.0, 0.0],
        [-(cf + cr) / (tau * m * vx), -1.0 / tau,
         (cr * lr - cf * lf) / (tau * m * vx * vx) - 1.0 / tau, -1.0],
        [0.0, 0.0, 0.0, 1.0],
        [(cr * lr - cf * lf) / (tau * iz), 0.0, -(cf * lf * lf + cr * lr * lr) / (tau * iz * vx),
         -1.0 / tau],
    ])
    b_u = np.array([0.0, 0.0, 0.0, 1.0 / (tau * iz)])
    b_s = np.array([0.0, cf / (tau * m * vx), 0.0, cf * lf / (tau * iz)])
    e_add = np.array([0.0, (tires.fy_front0 + tires.fy_rear0) / (tau * m * vx), 0.0,
                      (lf * tires.fy_front0 - lr * tires.fy_rear0) / (tau * iz)])
    return a, b_u, b_s * delta + e_add


@njit
def bicycle_model(ch: Chassis, tires: AxleForces, vx: float, delta: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B_u, w) of the plain bicycle model (eq. 1-2), state [beta, r]."""
    m, iz, lf, lr = ch.mass, ch.yaw_inertia, ch.lf, ch.lr
    cf, cr = tires.c_front, tires.c_rear
    a = np.array([
        [-(cf + cr) / (m * vx), (cr * lr - cf * lf) / (m * vx * vx) - 1.0],
        [(cr * lr - cf * lf) / iz, -(cf * lf * lf + cr * lr * lr) / (iz * vx)],
    ])
    b_u = np.array([0.0, 1.0 / iz])
    w = np.array([(cf * delta + tires.fy_front0 + tires.fy_rear0) / (m * vx),
                  (cf * lf * delta + lf * tires.fy_front0 - lr * tires.fy_rear0) / iz])
    return a, b_u, w
