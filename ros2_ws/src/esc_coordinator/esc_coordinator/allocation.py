"""Optimal allocation of the corrective yaw moment to wheel brake forces (eq. 34-38).

Braking wheel i to slip ratio kappa changes both of its forces (friction ellipse,
Fig. 4); with the brush model at the wheel's current slip angle and load, its moment is

    M_i(kappa) = a_i [F_x(kappa) - F_x(kappa_0)] + b_i [F_y(kappa) - F_y(kappa_0)]

with the geometry-correct lever arms a_i, b_i (vehicle_geometry.moment_arms; the
digest's corrected eq. 34-35) and kappa_0 the slip of the driver's own braking.
minimise |dF_xf| + |dF_xr| s.t. M_z = sum M_i (eq. 36-37) has an L1 cost, so the optimum
brakes one wheel: of the wheels that can deliver M_z alone, the one needing the least
brake force (found on a slip grid, then refined). Only when no wheel can (each wheel's
moment peaks at some slip, Fig. 4b) the wheel with the largest moment is saturated at
its peak and the rest goes to the next wheel. Each wheel's slip is found by a
Newton-Raphson iteration bracketed by the grid (bisection when a Newton step leaves the
bracket); a request beyond every wheel's peak is met as far as possible and reported as
saturated.
Pressure (eq. 38): P_i = -F_x,i(kappa*) R / K_B,i, the wheel-cylinder pressure whose brake
torque balances the tire force (K_B: brake torque per pressure, N m/Pa; R: tire radius).

Compiled (numba): the grid and the iterations are some 500 tire evaluations a step.
"""
from dataclasses import dataclass, field
import math
from typing import NamedTuple

import numpy as np

from esc_common import brush_tire
from esc_common.jit import njit

GRID = 48   # slip samples between kappa_0 and the slip limit, to find the moment peak


class WheelModel(NamedTuple):
    """What the allocation knows of the four wheels at this step."""

    a: np.ndarray            # moment per unit F_x (wheel frame), m
    b: np.ndarray            # moment per unit F_y, m
    tan_alpha: np.ndarray
    fz: np.ndarray
    c_alpha: np.ndarray      # per tire, N/rad
    c_x: float               # per tire, N per unit slip
    mu: float
    kappa0: np.ndarray       # slip of the driver's braking alone (<= 0)
    fx0: np.ndarray          # forces at kappa0, N
    fy0: np.ndarray


@njit
def wheel_model(a: np.ndarray, b: np.ndarray, tan_alpha: np.ndarray, fz: np.ndarray,
                c_alpha: np.ndarray, c_x: float, mu: float, kappa0: np.ndarray) -> WheelModel:
    fx0 = np.empty(4)
    fy0 = np.empty(4)
    for i in range(4):
        fx0[i], fy0[i] = brush_tire.forces(kappa0[i], tan_alpha[i], c_x, c_alpha[i], mu, fz[i])
    return WheelModel(a, b, tan_alpha, fz, c_alpha, c_x, mu, kappa0, fx0, fy0)


@dataclass
class Allocation:
    kappa: np.ndarray                      # target slip per wheel (kappa0 where unused)
    fx: np.ndarray                         # longitudinal force at the target slip, N
    moment: float                          # N m the allocation delivers (model)
    saturated: bool
    wheels: list[int] = field(default_factory=list)   # wheels used, in order


@njit
def wheel_moment(m: WheelModel, i: int, kappa: float) -> float:
    """M_i(kappa) relative to the driver-only slip kappa_0 (scalar)."""
    fx, fy = brush_tire.forces(kappa, m.tan_alpha[i], m.c_x, m.c_alpha[i], m.mu, m.fz[i])
    return m.a[i] * (fx - m.fx0[i]) + m.b[i] * (fy - m.fy0[i])


@njit
def solve_slip(m: WheelModel, i: int, target: float, lo: float, hi: float,
               tol: float = 1e-3, iterations: int = 30) -> float:
    """kappa in [lo, hi] (lo < hi <= 0) with M_i(kappa) = target; M_i monotone there,
    M_i(hi) = 0 side. Bracketed Newton with a finite-difference slope."""
    g_lo, g_hi = wheel_moment(m, i, lo) - target, wheel_moment(m, i, hi) - target
    if g_lo * g_hi > 0.0:
        return lo if abs(g_lo) < abs(g_hi) else hi
    k = lo + (hi - lo) * g_hi / (g_hi - g_lo)     # secant start
    for _ in range(iterations):
        gk = wheel_moment(m, i, k) - target
        if abs(gk) <= tol * max(abs(target), 1.0):
            return k
        if gk * g_lo > 0.0:
            lo, g_lo = k, gk
        else:
            hi, g_hi = k, gk
        h = 1e-5
        slope = (wheel_moment(m, i, k + h) - target - gk) / h
        step = k - gk / slope if slope != 0.0 else 0.5 * (lo + hi)
        k = step if lo < step < hi else 0.5 * (lo + hi)
    return k


def allocate(m: WheelModel, mz: float, slip_limit: float) -> Allocation:
    """Slip per wheel delivering ``mz`` with the least total brake force."""
    kappa, fx, moment, saturated, used = _allocate(m, mz, slip_limit)
    return Allocation(kappa, fx, moment, saturated, used.tolist())


@njit
def _allocate(m: WheelModel, mz: float, slip_limit: float
              ) -> tuple[np.ndarray, np.ndarray, float, bool, np.ndarray]:
    kappa = m.kappa0.copy()
    fx = m.fx0.copy()
    used = np.empty(4, dtype=np.int64)
    taken = np.zeros(4, dtype=np.bool_)
    n_used = 0
    if mz == 0.0:
        return kappa, fx, 0.0, False, used[:0]
    sign = math.copysign(1.0, mz)
    # every wheel's moment on a slip grid from kappa_0 to the slip limit
    grid = np.empty((4, GRID))
    moments = np.empty((4, GRID))
    peak_index = np.empty(4, dtype=np.int64)
    peak = np.empty(4)
    for i in range(4):
        lo = min(-slip_limit, m.kappa0[i])
        for j in range(GRID):
            grid[i, j] = m.kappa0[i] + (lo - m.kappa0[i]) * ((j + 1) / GRID)
            moments[i, j] = sign * wheel_moment(m, i, grid[i, j])
        peak_index[i] = np.argmax(moments[i])
        peak[i] = moments[i, peak_index[i]]
    remaining = abs(mz)
    while remaining > 0.0:
        # a wheel that can deliver the rest alone: the one that needs the least force;
        # none can: saturate the wheel with the most moment, the rest goes on
        best, best_force, best_slip, strongest = -1, math.inf, 0.0, -1
        for w in range(4):
            if taken[w] or peak[w] <= 0.0:
                continue
            if strongest < 0 or peak[w] > peak[strongest]:
                strongest = w
            if peak[w] >= remaining:
                k = int(np.argmax(moments[w] >= remaining))
                upper = grid[w, k - 1] if k > 0 else m.kappa0[w]
                slip = solve_slip(m, w, sign * remaining, grid[w, k], upper)
                force = brush_tire.forces(slip, m.tan_alpha[w], m.c_x, m.c_alpha[w], m.mu,
                                          m.fz[w])[0]
                if abs(force - m.fx0[w]) < best_force:
                    best, best_force, best_slip = w, abs(force - m.fx0[w]), slip
        if strongest < 0:
            break
        if best >= 0:
            i = best
            kappa[i] = best_slip
            remaining = 0.0
        else:
            i = strongest
            kappa[i] = grid[i, peak_index[i]]
            remaining -= peak[i]
        used[n_used] = i
        taken[i] = True
        n_used += 1
        fx[i] = brush_tire.forces(kappa[i], m.tan_alpha[i], m.c_x, m.c_alpha[i], m.mu, m.fz[i])[0]
    delivered = 0.0
    for n in range(n_used):
        delivered += wheel_moment(m, used[n], kappa[used[n]])
    return kappa, fx, delivered, remaining > 1e-6 * abs(mz), used[:n_used].copy()


@njit
def driver_slips(brake_gain: np.ndarray, pressure: float, wheel_radius: float,
                 tan_alpha: np.ndarray, c_x: float, c_alpha: np.ndarray, mu: float,
                 fz: np.ndarray, slip_limit: float) -> np.ndarray:
    """kappa_0 of each wheel: the slip at which the tire force balances the driver's brake
    torque K_B p (regula falsi, Illinois variant, bracketed in [-slip_limit, 0]); the slip
    limit where the driver alone would lock the wheel (the slip limiter's job)."""
    kappa0 = np.zeros(4)
    for i in range(4):
        wanted = -brake_gain[i] * pressure / wheel_radius
        if wanted >= 0.0:
            continue
        lo, hi = -slip_limit, 0.0
        g_lo = brush_tire.forces(lo, tan_alpha[i], c_x, c_alpha[i], mu, fz[i])[0] - wanted
        g_hi = brush_tire.forces(hi, tan_alpha[i], c_x, c_alpha[i], mu, fz[i])[0] - wanted
        if g_lo >= 0.0:
            kappa0[i] = lo
            continue
        side = 0
        k = hi
        for _ in range(30):
            k = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
            gk = brush_tire.forces(k, tan_alpha[i], c_x, c_alpha[i], mu, fz[i])[0] - wanted
            if abs(gk) < 1.0:              # N
                break
            if gk > 0.0:
                hi, g_hi = k, gk
                g_lo = 0.5 * g_lo if side == 1 else g_lo
                side = 1
            else:
                lo, g_lo = k, gk
                g_hi = 0.5 * g_hi if side == -1 else g_hi
                side = -1
        kappa0[i] = k
    return kappa0
