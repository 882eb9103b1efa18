"""Wheel positions, wheel-centre velocities, yaw-moment lever arms and the axle force
balance (ISO 8855).

Wheel i sits at (x_i, y_i) from the C.G.: x = +l_f front, -l_r rear; y = +t left,
-t right (t = half track). Only the front wheels steer (angle delta). The per-step
functions are compiled (numba): every ESC block calls them on four wheels each step.
"""
import math

import numpy as np

from esc_common.jit import njit
from esc_common.vehicle import VehicleParams


def positions(v: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    x = np.array([v.lf, v.lf, -v.lr, -v.lr])
    y = np.array([v.half_track_front, -v.half_track_front, v.half_track_rear, -v.half_track_rear])
    return x, y


@njit
def steer_angles(delta: float) -> np.ndarray:
    return np.array([delta, delta, 0.0, 0.0])


@njit
def wheel_velocities(vx: float, vy: float, r: float, delta: float, x: np.ndarray,
                     y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Wheel-centre velocity in each wheel's frame: (V_cx, V_cy) (eq. 17)."""
    d = steer_angles(delta)
    c, s = np.cos(d), np.sin(d)
    vxi = vx - r * y
    vyi = vy + r * x
    return vxi * c + vyi * s, -vxi * s + vyi * c


@njit
def moment_arms(delta: float, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Yaw moment per unit wheel-frame force: dM_z = a_i dF_x,i + b_i dF_y,i.

    From M_z = x_i F_y,body - y_i F_x,body with the wheel forces rotated by delta_i:
        a_i = x_i sin(delta_i) - y_i cos(delta_i),  b_i = x_i cos(delta_i) + y_i sin(delta_i)
    (front left: a = l_f sin(delta) - t cos(delta), b = l_f cos(delta) + t sin(delta); rear
    left: a = -t, b = -l_r: the digest's corrected form of the paper's eq. 34-35).
    """
    d = steer_angles(delta)
    c, s = np.cos(d), np.sin(d)
    return x * s - y * c, x * c + y * s


@njit
def axle_lateral_forces(mass: float, yaw_inertia: float, lr: float, x: np.ndarray,
                        y: np.ndarray, ay: float, rdot: float, delta: float, fx: np.ndarray,
                        fz: np.ndarray) -> tuple[float, float]:
    """F_yf, F_yr from the lateral and yaw balance (eq. 1-2 with the F_x terms):
    m a_y = F_yf cos d + F_yr + (F_xFL + F_xFR) sin d and
    I_z r' = sum(a_i F_x,i) + sum(b_i F_y,i), the front force split by load."""
    a, b = moment_arms(delta, x, y)
    front_load = fz[0] + fz[1]
    share_left = fz[0] / front_load if front_load > 0.0 else 0.5
    b_front = b[0] * share_left + b[1] * (1.0 - share_left)
    c, s = math.cos(delta), math.sin(delta)
    rhs1 = mass * ay - (fx[0] + fx[1]) * s
    rhs2 = yaw_inertia * rdot - (a[0] * fx[0] + a[1] * fx[1] + a[2] * fx[2] + a[3] * fx[3])
    # [[c, 1], [b_front, -l_r]] [F_yf, F_yr] = [rhs1, rhs2]
    det = -c * lr - b_front
    return (-lr * rhs1 - rhs2) / det, (c * rhs2 - b_front * rhs1) / det
