"""Desired side slip and corrective moment (paper Sec. IV-B, IV-C; eq. 22-23).

Understeer (front axle near saturation): the rear must carry
    F_yr,re = m v_x r_d - F_yf,max                                       (eq. 22)
so alpha_r,d = brush inverse of F_yr,re and beta_d = -alpha_r,d + l_r r_d / v_x (eq. 6),
    M_z,d = -l_f F_yf,max + l_r F_yr,re.
Oversteer (rear near saturation): F_yf,re = m v_x r_d - F_yr,max (eq. 23),
    beta_d = delta - alpha_f,d - l_f r_d / v_x (eq. 5),  M_z,d = -l_f F_yf,re + l_r F_yr,max.
A wanted force beyond what the axle can give is clamped to its maximum. Neither case:
beta_d is the linear reference model's and M_z,d = 0. Forces carry the turn direction:
the sign of r_d, or of the steering where r_d is 0. Compiled (numba) over the horizon.
"""
from enum import IntEnum
import math
from typing import NamedTuple

import numpy as np

from esc_common import brush_tire
from esc_common.jit import njit


class Case(IntEnum):
    NEITHER = 0
    UNDERSTEER = 1
    OVERSTEER = 2


class AxleState(NamedTuple):
    """What the desired-state generator needs of an axle (magnitudes, N and N/rad)."""

    force: float          # |F_y| now
    force_max: float      # F_y,max under the friction ellipse
    c: float              # identified cornering stiffness
    mu: float
    fz: float


class Desired(NamedTuple):
    beta: np.ndarray      # rad, per horizon step
    mz: np.ndarray        # N m
    clamped: bool


@njit
def saturation_case(front: AxleState, rear: AxleState, threshold: float) -> Case:
    """The axle whose |F_y| / F_y,max reaches ``threshold`` first decides."""
    use_f = front.force / front.force_max if front.force_max > 0.0 else 1.0
    use_r = rear.force / rear.force_max if rear.force_max > 0.0 else 1.0
    if max(use_f, use_r) < threshold:
        return Case.NEITHER
    return Case.UNDERSTEER if use_f >= use_r else Case.OVERSTEER


FORCE_TOLERANCE = 1e-9      # relative: a wanted force this close to the maximum is at it


@njit
def desired(case: Case, r_d: np.ndarray, vx: float, delta: float, mass: float, lf: float,
            lr: float, front: AxleState, rear: AxleState, beta_ref: np.ndarray) -> Desired:
    """beta_d and M_z,d for the horizon's r_d (with the ``beta_ref`` of each step);
    ``clamped`` if any wanted force was beyond its axle's maximum."""
    if case == Case.NEITHER:
        return Desired(beta_ref.copy(), np.zeros_like(r_d), False)
    steer_sign = 1.0 if delta == 0.0 else math.copysign(1.0, delta)
    direction = np.empty(r_d.shape[0])
    for k in range(r_d.shape[0]):
        direction[k] = steer_sign if r_d[k] == 0.0 else math.copysign(1.0, r_d[k])
    centripetal = mass * vx * r_d
    if case == Case.UNDERSTEER:
        fyf = direction * front.force_max
        wanted = centripetal - fyf                                          # eq. 22
        alpha, _ = brush_tire.slip_angle_for_force_array(wanted, rear.c, rear.mu, rear.fz,
                                                         rear.force_max)
        fyr = np.minimum(np.maximum(wanted, -rear.force_max), rear.force_max)
        return Desired(-alpha + lr * r_d / vx, -lf * fyf + lr * fyr,
                       beyond(wanted, rear.force_max))
    fyr = direction * rear.force_max
    wanted = centripetal - fyr                                              # eq. 23
    alpha, _ = brush_tire.slip_angle_for_force_array(wanted, front.c, front.mu, front.fz,
                                                     front.force_max)
    fyf = np.minimum(np.maximum(wanted, -front.force_max), front.force_max)
    return Desired(delta - alpha - lf * r_d / vx, -lf * fyf + lr * fyr,
                   beyond(wanted, front.force_max))


@njit
def beyond(wanted: np.ndarray, force_max: float) -> bool:
    """Whether a wanted force exceeds the axle's maximum by more than rounding (r_d on the
    eq. 21 limit asks for exactly the maximum, give or take 1e-12 N)."""
    return bool(np.any(np.abs(wanted) > force_max * (1.0 + FORCE_TOLERANCE)))
