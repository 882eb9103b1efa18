"""The linear single-track car driven by the measured steering: its yaw rate, differenced
like the gyro's, is the identifier's instrument for r' (tire_identifier.py).

    m (v_y' + r v_x) = C_f (delta - (v_y + l_f r) / v_x) + C_r (l_r r - v_y) / v_x
    I_z r'           = l_f C_f (delta - (v_y + l_f r) / v_x) - l_r C_r (l_r r - v_y) / v_x

(eq. 1-2 with linear axle forces, small angles). Its r' follows the true r' in phase and
size wherever the tires are near-linear, and it carries none of the gyro's noise. Stepped
backward-Euler (stable at any speed; at 50 Hz the car's modes, -(C_f + C_r) / (m v_x),
are fast at walking pace).
"""
import math

import numpy as np

from esc_common.jit import njit
from esc_common.vehicle import VehicleParams

V_MIN = 1.0     # m/s, smallest speed in the slip denominators


def understeer_gradient(v: VehicleParams, c_front: float, c_rear: float) -> float:
    """K = m / L (l_r / C_f - l_f / C_r), rad per m/s^2 of lateral acceleration."""
    return v.mass * (v.lr / c_front - v.lf / c_rear) / v.wheelbase


def steady_yaw_rate(v: VehicleParams, delta: float, vx: float, gradient: float) -> float:
    """The linear car's steady-state yaw rate for the steering delta: v_x delta /
    (L + K v_x^2) (eq. 1-4 with v_y' = r' = 0)."""
    return vx * delta / (v.wheelbase + gradient * vx * vx)


@njit
def matrices(mass: float, yaw_inertia: float, lf: float, lr: float, c_front: float,
             c_rear: float, vx: float) -> tuple[np.ndarray, np.ndarray]:
    """x' = A x + B delta for x = [v_y, r]."""
    m, iz, a, b, u = mass, yaw_inertia, lf, lr, max(vx, V_MIN)
    system = np.array([
        [-(c_front + c_rear) / (m * u), (b * c_rear - a * c_front) / (m * u) - u],
        [(b * c_rear - a * c_front) / (iz * u), -(a * a * c_front + b * b * c_rear) / (iz * u)]])
    return system, np.array([c_front / m, a * c_front / iz])


@njit
def solve2(a: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """x with a x = rhs for a 2 x 2 ``a`` (Cramer's rule); NaN if ``a`` is singular."""
    det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
    if det == 0.0:
        return np.full(2, math.nan)
    return np.array([(rhs[0] * a[1, 1] - a[0, 1] * rhs[1]) / det,
                     (a[0, 0] * rhs[1] - rhs[0] * a[1, 0]) / det])


@njit
def step_state(state: np.ndarray, system: np.ndarray, gain: np.ndarray, delta: float,
               period: float) -> np.ndarray:
    """One backward-Euler period: (I - T A) x_k+1 = x_k + T B delta."""
    lhs = -period * system
    lhs[0, 0] += 1.0
    lhs[1, 1] += 1.0
    return solve2(lhs, state + period * gain * delta)


class LinearCar:
    """State [v_y, r]; ``step`` moves it one period with the step's steering and returns r."""

    def __init__(self, vehicle: VehicleParams, period: float) -> None:
        self.v = vehicle
        self.period = period
        self.state: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the state: the next step starts from the steady state of its steering
        (a restart mid-corner would otherwise start a step response from zero)."""
        self.state = None

    def step(self, delta: float, vx: float, c_front: float, c_rear: float) -> float:
        v = self.v
        system, gain = matrices(v.mass, v.yaw_inertia, v.lf, v.lr, c_front, c_rear, vx)
        if self.state is None:
            steady = -solve2(system, gain * delta)
            # (singular at the critical speed of an oversteerer: start from rest)
            self.state = steady if np.isfinite(steady).all() else np.zeros(2)
        self.state = step_state(self.state, system, gain, delta, self.period)
        return float(self.state[1])
