"""The linear single-track car driven by the measured steering: its yaw rate, differenced
like the gyro's, is the identifier's instrument for r' (tire_identifier.py).

    m (v_y' + r v_x) = C_f (delta - (v_y + l_f r) / v_x) + C_r (l_r r - v_y) / v_x
    I_z r'           = l_f C_f (delta - (v_y + l_f r) / v_x) - l_r C_r (l_r r - v_y) / v_x

(eq. 1-2 with linear axle forces, small angles). Its r' follows the true r' in phase and
size wherever the tires are near-linear, and it carries none of the gyro's noise. Stepped
backward-Euler (stable at any speed; at 50 Hz the car's modes, -(C_f + C_r) / (m v_x),
are fast at walking pace).
"""
import numpy as np

from esc_common.vehicle import VehicleParams

V_MIN = 1.0     # m/s, smallest speed in the slip denominators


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

    def matrices(self, c_front: float, c_rear: float, vx: float) -> tuple[np.ndarray, np.ndarray]:
        """x' = A x + B delta for x = [v_y, r]."""
        v, u = self.v, max(vx, V_MIN)
        m, iz, a, b = v.mass, v.yaw_inertia, v.lf, v.lr
        system = np.array([
            [-(c_front + c_rear) / (m * u), (b * c_rear - a * c_front) / (m * u) - u],
            [(b * c_rear - a * c_front) / (iz * u), -(a * a * c_front + b * b * c_rear) / (iz * u)]])
        return system, np.array([c_front / m, a * c_front / iz])

    def step(self, delta: float, vx: float, c_front: float, c_rear: float) -> float:
        system, gain = self.matrices(c_front, c_rear, vx)
        if self.state is None:
            try:
                self.state = -np.linalg.solve(system, gain * delta)
            except np.linalg.LinAlgError:        # at the critical speed of an oversteerer
                self.state = np.zeros(2)
        self.state = np.linalg.solve(np.eye(2) - self.period * system,
                                     self.state + self.period * gain * delta)
        return float(self.state[1])
