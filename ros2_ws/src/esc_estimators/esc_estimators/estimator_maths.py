"""The state estimator's per-step arithmetic, compiled (``esc_common.jit``).

``VehicleStateEstimator.update`` keeps the decisions a reader follows (faults, status,
re-initialisation); the numbers of a step are computed here, on the wheel arrays at once:
the wheels' filtered accelerations and longitudinal forces, the loads, the v_x
correction by the believed wheels, the brush-inverse v_y of the least-utilised axle and
the slips with the tire model's lateral acceleration.
"""
import math

import numpy as np

from esc_common import brush_tire
from esc_common.jit import njit
from esc_common.vehicle_geometry import steer_angles, wheel_velocities

V_MIN = 0.5   # m/s, smallest speed used as a slip denominator


@njit
def filtered_derivatives(x: np.ndarray, previous: np.ndarray, value: np.ndarray, started: bool,
                         dt: float, alpha: float) -> None:
    """Backward difference + first-order low-pass of each entry of ``x``, in place:
    ``value`` holds the filtered derivatives, ``previous`` becomes ``x``."""
    for i in range(x.size):
        if started:
            raw = (x[i] - previous[i]) / dt
            value[i] += alpha * (raw - value[i])
        previous[i] = x[i]


@njit
def wheel_forces(engine_torque: float, overall_ratio: float, efficiency: float,
                 drive_share: np.ndarray, brake_gains: np.ndarray, brake_pressure: np.ndarray,
                 wheel_speed: np.ndarray, wheel_inertia: float, wheel_acceleration: np.ndarray,
                 wheel_radius: float) -> np.ndarray:
    """F_x,i from the wheel dynamics: drive minus brake torque (opposing the spin) minus
    the wheel's inertia torque, over the radius."""
    drive = engine_torque * overall_ratio * efficiency
    fx = np.empty(4)
    for i in range(4):
        brake = brake_gains[i] * brake_pressure[i] * np.sign(wheel_speed[i])
        fx[i] = (drive * drive_share[i] - brake - wheel_inertia * wheel_acceleration[i]) \
            / wheel_radius
    return fx


@njit
def wheel_loads(static: np.ndarray, dlong: float, front_per_ay: float, rear_per_ay: float,
                ay: float) -> np.ndarray:
    """F_z,i: static + longitudinal transfer ``dlong`` (m h a_x / (2 L), off the front) +
    steady lateral transfer per m/s^2 on each axle (left -, right +), never negative."""
    fz = static.copy()
    fz[0] += -dlong
    fz[1] += -dlong
    fz[2] += dlong
    fz[3] += dlong
    fz[0] += -front_per_ay * ay
    fz[1] += front_per_ay * ay
    fz[2] += -rear_per_ay * ay
    fz[3] += rear_per_ay * ay
    return np.maximum(fz, 0.0)


@njit
def wheel_speed_estimates(wheel_speed: np.ndarray, wheel_radius: float, vy: float, r: float,
                          delta: float, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """C.G. speed implied by each wheel rolling without slip (inverse of eq. 17)."""
    d = steer_angles(delta)
    vyi = vy + r * x
    return (wheel_speed * wheel_radius - vyi * np.sin(d)) / np.cos(d) + r * y


@njit
def corrected_speed(vx: float, vy: float, dt: float, ax: float, r: float, wheel_vx: np.ndarray,
                    wheel_acc: np.ndarray, free_torque: np.ndarray, brake_pressure: np.ndarray,
                    believed: np.ndarray, fx: np.ndarray, fz: np.ndarray, static_fz: np.ndarray,
                    fy_front: float, fy_rear: float, mu: float, c_x: float, free_pressure: float,
                    free_slip: float, free_acceleration: float, linear_utilisation: float,
                    gain_free: float, gain_braked: float) -> float:
    """v_x from a_x integration corrected by the believed wheels: the free-rolling ones
    (``free_torque``: drive torque small enough, no pressure, small slip); else the braked
    ones in the linear range, each corrected by its slip kappa = F_x / C_x(F_z); else only
    the second-fastest may pull v_x up (a braked wheel is slower than the car; the second,
    so that one faulty wheel speed reading high cannot drag v_x up). A free wheel (no
    pressure, no drive torque, its ``wheel_acc`` R w' within ``free_acceleration``: not
    spinning up after a lock) has no slip: if two or more such wheels agree with each
    other within ``free_slip`` of their median but not with the prediction, the prediction
    is what is wrong (an a_x error the monitor could not see) and they correct it."""
    predicted = vx + dt * (ax + r * vy)
    denominator = max(abs(predicted), V_MIN)
    n_free = n_linear = n_believed = n_idle = 0
    sum_free = sum_linear = 0.0
    fastest = second = -math.inf
    idle = np.empty(4)
    for i in range(4):
        slip = (wheel_vx[i] - predicted) / denominator
        kappa = brush_tire.linear_slip_ratio(fx[i], c_x, fz[i], static_fz[i])
        axle_fz = fz[0] + fz[1] if i < 2 else fz[2] + fz[3]
        fy = (fy_front if i < 2 else fy_rear) * fz[i] / max(axle_fz, 1.0)
        if not believed[i]:
            continue
        n_believed += 1
        if wheel_vx[i] > fastest:
            fastest, second = wheel_vx[i], fastest
        elif wheel_vx[i] > second:
            second = wheel_vx[i]
        if brake_pressure[i] < free_pressure and free_torque[i]:
            if abs(slip) < free_slip:
                n_free += 1
                sum_free += wheel_vx[i]
            if abs(wheel_acc[i]) <= free_acceleration:
                idle[n_idle] = wheel_vx[i]
                n_idle += 1
        if math.hypot(fx[i], fy) < linear_utilisation * mu * fz[i] and abs(slip - kappa) < free_slip:
            n_linear += 1
            sum_linear += wheel_vx[i] / (1.0 + kappa)
    if n_free == 0 and n_idle >= 2:
        middle = np.median(idle[:n_idle])
        for i in range(n_idle):
            if abs(idle[i] - middle) < free_slip * max(abs(middle), V_MIN):
                n_free += 1
                sum_free += idle[i]
        if n_free < 2:
            n_free, sum_free = 0, 0.0
    if n_free:
        target, gain = sum_free / n_free, gain_free
    elif n_linear:
        target, gain = sum_linear / n_linear, gain_braked
    else:
        target = max(second, predicted) if n_believed >= 2 else predicted
        gain = gain_braked
    return predicted + min(gain * dt, 1.0) * (target - predicted)


def wheel_force_ax(delta: float, fx: np.ndarray, fy_front: float, mass: float) -> float:
    """a_x the wheel forces make (body frame, no drag or rolling resistance):
    m a_x = (F_xFL + F_xFR) cos delta - F_yf sin delta + F_xRL + F_xRR."""
    return ((fx[0] + fx[1]) * math.cos(delta) - fy_front * math.sin(delta)
            + fx[2] + fx[3]) / mass


@njit
def model_lateral_speed(vx: float, r: float, delta: float, fy_front: float, fy_rear: float,
                        fz: np.ndarray, fx: np.ndarray, c_front: float, c_rear: float, mu: float,
                        lf: float, lr: float, linear_utilisation: float,
                        saturated_utilisation: float) -> tuple[float, float]:
    """v_y from the least-utilised axle's brush inverse (eq. 14-16), and the trust weight
    (1 up to ``linear_utilisation``, 0 from ``saturated_utilisation``)."""
    fzf, fzr = fz[0] + fz[1], fz[2] + fz[3]
    cap_f = brush_tire.available_lateral(mu, fz[0], fx[0]) \
        + brush_tire.available_lateral(mu, fz[1], fx[1])
    cap_r = brush_tire.available_lateral(mu, fz[2], fx[2]) \
        + brush_tire.available_lateral(mu, fz[3], fx[3])
    use_f = abs(fy_front) / cap_f if cap_f > 0.0 else 1.0
    use_r = abs(fy_rear) / cap_r if cap_r > 0.0 else 1.0
    vx_safe = max(vx, V_MIN)
    if use_r <= use_f:
        alpha = brush_tire.slip_angle_for_force(fy_rear, c_rear, mu, fzr, cap_r)[0]
        vy = lr * r - vx_safe * math.tan(alpha)
        use = use_r
    else:
        alpha = brush_tire.slip_angle_for_force(fy_front, c_front, mu, fzf, cap_f)[0]
        vy = vx_safe * math.tan(delta - alpha) - lf * r
        use = use_f
    span = saturated_utilisation - linear_utilisation
    weight = min(max((saturated_utilisation - use) / span, 0.0), 1.0)
    return vy, weight


@njit
def slips(vx: float, vy: float, r: float, delta: float, x: np.ndarray, y: np.ndarray,
          wheel_speed: np.ndarray, wheel_radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Slip ratio kappa_i and slip angle alpha_i of each wheel at the estimated state."""
    vcx, vcy = wheel_velocities(vx, vy, r, delta, x, y)
    ref = np.maximum(np.abs(vcx), V_MIN)
    return (wheel_speed * wheel_radius - vcx) / ref, np.arctan2(-vcy, ref)


@njit
def tire_model_ay(delta: float, fx: np.ndarray, fz: np.ndarray, kappa: np.ndarray,
                  alpha: np.ndarray, c_x: float, c_front: float, c_rear: float, mu: float,
                  mass: float) -> float:
    """a_y the brush model (eq. 14-17) gives at the estimated slips: the monitor's
    substitute for a faulty accelerometer."""
    fy = np.empty(4)
    for i in range(4):
        c_alpha = 0.5 * c_front if i < 2 else 0.5 * c_rear
        fy[i] = brush_tire.forces(kappa[i], math.tan(alpha[i]), c_x, c_alpha, mu, fz[i])[1]
    c, s = math.cos(delta), math.sin(delta)
    return ((fy[0] + fy[1]) * c + fy[2] + fy[3] + (fx[0] + fx[1]) * s) / mass
