"""The numbers of one supervisor step, compiled (numba) so that Python is not the cost:

- ``finite``: the state's validity check;
- ``plan``: the axles' forces, capacities and linearizations (eq. 18-19), the reference
  car's step and the horizon's r_d (Sec. IV-A, eq. 21), the saturation case and the
  desired side slip and moment (eq. 22-23), the lag tau = sigma / v_x;
- ``horizon_qp``: the variant's prediction model (eq. 20, or eq. 1-2), its ZOH
  discretization (eq. 24) and the condensed QP (eq. 28-33).

Both compose the blocks' own compiled functions (``brush_tire``, ``reference_model``,
``desired_states``, ``prediction_models``, ``discretization``, ``mpc``) without leaving
machine code: from Python each of those calls costs more in dispatch than in arithmetic.
What the supervisor decides (validity, gate, mode, limits) stays in ``supervisor.py``.
"""
from typing import NamedTuple

import numpy as np

from esc_common import brush_tire
from esc_common.jit import njit
from esc_supervisor import desired_states as ds
from esc_supervisor import mpc
from esc_supervisor.discretization import zoh
from esc_supervisor.prediction_models import AxleForces, Chassis, bicycle_model, lagged_model
from esc_supervisor.reference_model import advance, predict, yaw_rate_limit


class Plan(NamedTuple):
    """What ``plan`` computes for one step (flat: a nested result costs more to hand
    back to Python than the step's arithmetic)."""

    r_d: np.ndarray                 # desired yaw rate, steps 1..N, rad/s
    beta_d: np.ndarray              # desired side slip, steps 1..N, rad
    mz_d: np.ndarray                # desired moment, steps 1..N, N m
    clamped: bool                   # a wanted axle force was beyond its maximum
    case: int                       # desired_states.Case
    fy_front: float                 # |F_y| now, N
    fy_rear: float
    fy_front_max: float             # capacity under the friction ellipse, N
    fy_rear_max: float
    c_front0: float                 # eq. 18-19 slope, N/rad
    c_rear0: float
    fy_front0: float                # eq. 18-19 intercept, N
    fy_rear0: float
    tau: float                      # tire lag sigma / v_x, s
    r_now: float                    # the reference yaw rate now, within eq. 21, rad/s


@njit
def finite(scalar_sum: float, fx: np.ndarray, fz: np.ndarray, slip_angle: np.ndarray,
           slip_ratio: np.ndarray) -> bool:
    """Whether the state's wheel arrays and ``scalar_sum`` (a sum of its scalars: finite
    only if each of them is, or none near 1e308, implausible too) are finite."""
    total = scalar_sum
    for i in range(fx.shape[0]):
        total += fx[i] + fz[i] + slip_angle[i] + slip_ratio[i]
    return np.isfinite(total)


@njit
def axles(fx: np.ndarray, fz: np.ndarray, slip_angle: np.ndarray, slip_ratio: np.ndarray,
          fy_front: float, fy_rear: float, c_front: float, c_rear: float, mu: float,
          per_tire: bool, c_x: float
          ) -> tuple[ds.AxleState, ds.AxleState, brush_tire.Linearization,
                     brush_tire.Linearization]:
    """Front and rear: |F_y|, capacity under the friction ellipse, and the eq. 18-19
    linearization, per tire (each tire's combined-slip curve) or on one axle curve whose
    plateau is the ellipse's capacity."""
    cap_f = brush_tire.available_lateral(mu, fz[0], fx[0]) \
        + brush_tire.available_lateral(mu, fz[1], fx[1])
    cap_r = brush_tire.available_lateral(mu, fz[2], fx[2]) \
        + brush_tire.available_lateral(mu, fz[3], fx[3])
    fzf, fzr = fz[0] + fz[1], fz[2] + fz[3]
    mu_f = cap_f / fzf if fzf > 0.0 else mu
    mu_r = cap_r / fzr if fzr > 0.0 else mu
    alpha_f = 0.5 * (slip_angle[0] + slip_angle[1])
    alpha_r = 0.5 * (slip_angle[2] + slip_angle[3])
    if per_tire:
        lin_f = brush_tire.linearize_axle(alpha_f, slip_angle[:2], slip_ratio[:2], fz[:2], c_x,
                                          0.5 * c_front, mu)
        lin_r = brush_tire.linearize_axle(alpha_r, slip_angle[2:], slip_ratio[2:], fz[2:], c_x,
                                          0.5 * c_rear, mu)
    else:
        lin_f = brush_tire.linearize(alpha_f, c_front, mu_f, fzf)
        lin_r = brush_tire.linearize(alpha_r, c_rear, mu_r, fzr)
    front = ds.AxleState(abs(fy_front), cap_f, c_front, mu_f, fzf)
    rear = ds.AxleState(abs(fy_rear), cap_r, c_rear, mu_r, fzr)
    return front, rear, lin_f, lin_r


@njit
def plan(reference_state: np.ndarray, mass: float, yaw_inertia: float, lf: float, lr: float,
         c_front_reference: float, c_rear_reference: float, period: float, tp: float,
         n_steps: int, saturation_threshold: float, per_tire: bool, c_x: float,
         relaxation_length: float, min_tau: float, vx: float, delta: float, fy_front: float,
         fy_rear: float, fx: np.ndarray, fz: np.ndarray, slip_angle: np.ndarray,
         slip_ratio: np.ndarray, c_front: float, c_rear: float, mu: float) -> Plan:
    """One step's references; advances ``reference_state`` (in place) by one period with
    the reference car's stiffnesses (``*_reference``)."""
    chassis = Chassis(mass, yaw_inertia, lf, lr)
    reference_tires = AxleForces(c_front_reference, c_rear_reference, 0.0, 0.0)
    advance(chassis, reference_tires, reference_state, delta, vx, period)
    front, rear, lin_f, lin_r = axles(fx, fz, slip_angle, slip_ratio, fy_front, fy_rear,
                                      c_front, c_rear, mu, per_tire, c_x)
    r_limit = yaw_rate_limit(front.force_max, rear.force_max, mass, vx)
    r_d, beta_ref = predict(chassis, reference_tires, reference_state, delta, vx, tp, n_steps,
                            r_limit)
    case = ds.saturation_case(front, rear, saturation_threshold)
    d = ds.desired(case, r_d, vx, delta, mass, lf, lr, front, rear, beta_ref)
    tau = max(relaxation_length / vx, min_tau)
    r_now = min(max(reference_state[1], -r_limit), r_limit)
    return Plan(r_d, d.beta, d.mz, d.clamped, case.value, front.force, rear.force,
                front.force_max, rear.force_max, lin_f.slope, lin_r.slope, lin_f.intercept,
                lin_r.intercept, tau, r_now)


@njit
def horizon_qp(lagged: bool, mass: float, yaw_inertia: float, lf: float, lr: float,
               c_front: float, c_rear: float, fy_front0: float, fy_rear0: float, vx: float,
               delta: float, tau: float, tp: float, beta: float, beta_dot: float,
               yaw_rate: float, yaw_acceleration: float, beta_d: np.ndarray, r_d: np.ndarray,
               u_ref: np.ndarray, q_beta: float, q_r: float, r_weight: float
               ) -> tuple[np.ndarray, np.ndarray]:
    """(H, g) of the step's QP with the axle forces F_y = C alpha + F_y0: state
    [beta, beta_dot, r, r_dot] with Q = P = diag(q_beta, 0, q_r, 0) if ``lagged``, else
    [beta, r] with diag(q_beta, q_r); the references (beta_d, r_d) at steps 1..N and u_ref
    the desired inputs."""
    chassis = Chassis(mass, yaw_inertia, lf, lr)
    tires = AxleForces(c_front, c_rear, fy_front0, fy_rear0)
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


def compile_all() -> None:
    """Call every entry point once with the types a step uses (both linearisations, both
    models), so that the numba cache holds every version a run may need
    (``esc_pipeline.compile_cache``)."""
    wheels = np.full(4, 1.0)
    horizon = np.zeros(8)
    finite(0.0, wheels, wheels, wheels, wheels)
    for per_tire in (False, True):
        plan(np.zeros(2), 1500.0, 2500.0, 1.2, 1.5, 1e5, 1e5, 0.02, 0.03, 8, 0.9, per_tire,
             1e5, 0.5, 0.005, 20.0, 0.01, 1000.0, 1000.0, wheels, wheels * 4000.0, wheels * 0.01,
             wheels * 0.0, 1e5, 1e5, 1.0)
    for lagged in (False, True):
        h, g = horizon_qp(lagged, 1500.0, 2500.0, 1.2, 1.5, 1e5, 1e5, 0.0, 0.0, 20.0, 0.01,
                          0.025, 0.03, 0.0, 0.0, 0.1, 0.0, horizon, horizon, horizon, 1e8, 7e8,
                          1.0)
        mpc.solve(mpc.CondensedQp(h, g))
