"""Equations of motion of the plant: planar body, roll, four wheels, transient tires, brakes.

All functions work on flat float64 arrays so numba compiles them (see ``jit``).
Axes ISO 8855: x forward, y left, z up; roll positive with the right side down.

States (index constants below): global pose X, Y, psi; body-frame v_x, v_y, r; roll
phi and its rate; wheel spin w_i; transient slip ratio kappa'_i and tan(alpha')_i
(first-order relaxation, Pacejka Ch. 7: sigma d(kappa')/dt + |V_cx| kappa' = R w - V_cx,
sigma d(tan a')/dt + |V_cx| tan a' = -V_cy, so the lag time constant is sigma / v_x);
accelerations seen by the load transfer (a 10 ms filter that breaks the algebraic loop
between forces and loads, standing for suspension transients); wheel-cylinder
pressures (first-order lag with build/release rate limits, integrated once per step);
path length.

The Magic Formula coefficients follow the wheel loads at the 1 kHz integration rate:
they are computed once per RK4 step, at its start (the loads move on a 10 ms time
scale, so the four stages would give the same values to about 1e-4); this halves the
cost of a step. Pure-slip curves stay exact at the frozen load.

Singularities: slip states relax with max(|V_cx|, V_MIN) so they stay defined at
standstill; the brake and rolling-resistance torques oppose the wheel spin through
tanh(w / W_EPS) so a locked wheel does not chatter; below V_LOW a damping force on the
slip velocity fades in (Pacejka Ch. 7 low-speed treatment), limited to mu F_z, so the
lightly damped tire-spring mode cannot rock a stopped car; a lifted wheel (F_z <= 0)
gives no force.
"""
import math

import numpy as np

from esc_common.jit import njit
from esc_common.vehicle import GRAVITY
from esc_plant_sim.magic_formula import N_COEF, combined_forces, wheel_coefficients

V_MIN = 0.5      # m/s, lowest speed used by the slip relaxation
W_EPS = 1.0      # rad/s, width of the smooth sign of the friction torques
V_LOW = 3.0      # m/s, below it a slip-velocity damping fades in (zero above)
DAMP_X = 5000.0  # N s/m, longitudinal low-speed damping (wheel mode c R^2 / I_w < 600 1/s)
DAMP_Y = 7000.0   # N s/m, lateral low-speed damping

# ---- state layout -------------------------------------------------------------------
X, Y, PSI, VX, VY, R, PHI, PHI_DOT = 0, 1, 2, 3, 4, 5, 6, 7
OMEGA = 8        # 8..11 wheel spin
KAPPA = 12       # 12..15 transient slip ratio
TAN_ALPHA = 16   # 16..19 transient tan(slip angle)
AX_LT, AY_LT = 20, 21
PRESSURE = 22    # 22..25 wheel-cylinder pressure
DISTANCE = 26
N_STATE = 27

# ---- parameter layout ---------------------------------------------------------------
(P_M, P_MS, P_IZ, P_IXX, P_LF, P_LR, P_TF, P_TR, P_HCG, P_HRCF, P_HRCR, P_KPHIF, P_KPHIR,
 P_CPHIF, P_CPHIR, P_CDA, P_RHO, P_FRR, P_RW, P_IW, P_KBF, P_KBR, P_BR_TAU, P_BR_BUILD,
 P_BR_RELEASE, P_BR_MAX, P_PT_FRONT, P_PT_RATIO, P_PT_EFF, P_PT_TMAX, P_PT_DRAG0, P_PT_DRAG1,
 P_PT_IDLE, P_SIGMA_Y, P_SIGMA_X, P_MU_NOM_Y, P_MU_NOM_X, P_LT_TAU) = range(38)
N_PARAM = 38

# ---- auxiliary outputs (forces and accelerations at the evaluated state) ------------
A_FX, A_FY, A_FZ, A_KAPPA, A_ALPHA = 0, 4, 8, 12, 16   # 4 each, wheel frames
A_AX, A_AY, A_RDOT, A_MZ, A_TE, A_PHI_DDOT = 20, 21, 22, 23, 24, 25
N_AUX = 26


@njit
def road_mu(x, p, mu_start, mu_left, mu_right, out):
    """Friction under each wheel: segment i of the tables holds for global X >= mu_start[i]."""
    c = math.cos(x[PSI])
    s = math.sin(x[PSI])
    for i in range(4):
        xi = p[P_LF] if i < 2 else -p[P_LR]
        yi = (p[P_TF] if i < 2 else p[P_TR]) * (1.0 if i % 2 == 0 else -1.0)
        gx = x[X] + xi * c - yi * s
        k = 0
        for j in range(mu_start.shape[0]):
            if gx >= mu_start[j]:
                k = j
        out[i] = mu_left[k] if i % 2 == 0 else mu_right[k]


@njit
def vertical_loads(x, p, fz):
    """F_z per wheel: static + longitudinal transfer + lateral transfer per axle (roll
    springs/dampers, roll-centre moment of the sprung mass, unsprung mass); >= 0."""
    m = p[P_M]
    lf = p[P_LF]
    lr = p[P_LR]
    wb = lf + lr
    axl = x[AX_LT]
    ayl = x[AY_LT]
    ms = p[P_MS]
    mu_axle = 0.5 * (m - ms)
    fz_f = 0.5 * m * (GRAVITY * lr - p[P_HCG] * axl) / wb
    fz_r = 0.5 * m * (GRAVITY * lf + p[P_HCG] * axl) / wb
    dfz_f = (p[P_KPHIF] * x[PHI] + p[P_CPHIF] * x[PHI_DOT]
             + (ms * lr / wb * p[P_HRCF] + mu_axle * p[P_RW]) * ayl) / (2.0 * p[P_TF])
    dfz_r = (p[P_KPHIR] * x[PHI] + p[P_CPHIR] * x[PHI_DOT]
             + (ms * lf / wb * p[P_HRCR] + mu_axle * p[P_RW]) * ayl) / (2.0 * p[P_TR])
    fz[0] = max(fz_f - dfz_f, 0.0)
    fz[1] = max(fz_f + dfz_f, 0.0)
    fz[2] = max(fz_r - dfz_r, 0.0)
    fz[3] = max(fz_r + dfz_r, 0.0)


@njit
def tire_coefficients(x, p, a, b, mu, coef):
    """Magic Formula coefficients of the four tires at the loads of state ``x``."""
    fz = np.empty(4)
    vertical_loads(x, p, fz)
    for i in range(4):
        wheel_coefficients(fz[i], mu[i], a, b, p[P_MU_NOM_Y], p[P_MU_NOM_X], coef, i)


@njit
def derivatives(x, delta, throttle, mu, p, coef, dx, aux):
    """Time derivative ``dx`` of state ``x`` at road-wheel steer ``delta`` (rad) and
    throttle in [0, 1]; forces, loads and accelerations go to ``aux``."""
    m = p[P_M]
    lf = p[P_LF]
    lr = p[P_LR]
    wb = lf + lr
    vx = x[VX]
    vy = x[VY]
    r = x[R]
    phi = x[PHI]
    phid = x[PHI_DOT]
    rw = p[P_RW]
    ms = p[P_MS]
    fz4 = np.empty(4)
    vertical_loads(x, p, fz4)

    # powertrain: engine torque through a locked clutch above idle, open differential
    front = p[P_PT_FRONT]
    w_drv = front * 0.5 * (x[OMEGA] + x[OMEGA + 1]) \
        + (1.0 - front) * 0.5 * (x[OMEGA + 2] + x[OMEGA + 3])
    w_eng = p[P_PT_RATIO] * w_drv
    t_eng = throttle * p[P_PT_TMAX] \
        - (1.0 - throttle) * (p[P_PT_DRAG0] + p[P_PT_DRAG1] * abs(w_eng))
    idle = p[P_PT_IDLE]
    engaged = min(max((w_eng - 0.8 * idle) / (0.4 * idle), 0.0), 1.0)
    t_eng *= engaged
    t_axle = t_eng * p[P_PT_RATIO] * p[P_PT_EFF]

    sum_fx = 0.0
    sum_fy = 0.0
    mz = 0.0
    for i in range(4):
        is_front = i < 2
        xi = lf if is_front else -lr
        yi = (p[P_TF] if is_front else p[P_TR]) * (1.0 if i % 2 == 0 else -1.0)
        di = delta if is_front else 0.0
        fz = fz4[i]
        c = math.cos(di)
        s = math.sin(di)
        vxi = vx - r * yi
        vyi = vy + r * xi
        vcx = vxi * c + vyi * s
        vcy = -vxi * s + vyi * c
        om = x[OMEGA + i]
        kap = x[KAPPA + i]
        tan_a = x[TAN_ALPHA + i]
        if fz > 0.0:
            fxw, fyw = combined_forces(kap, tan_a, coef, i)
        else:
            fxw, fyw = 0.0, 0.0
        fade = max(0.0, 1.0 - abs(vcx) / V_LOW)
        if fade > 0.0:
            fxw += fade * DAMP_X * (om * rw - vcx)
            fyw -= fade * DAMP_Y * vcy
            limit = mu[i] * fz
            total = math.sqrt(fxw * fxw + fyw * fyw)
            if total > limit:
                fxw *= limit / total
                fyw *= limit / total
        v_rel = max(abs(vcx), V_MIN)
        dx[KAPPA + i] = ((om * rw - vcx) - v_rel * kap) / p[P_SIGMA_X]
        dx[TAN_ALPHA + i] = (-vcy - v_rel * tan_a) / p[P_SIGMA_Y]

        share = 0.5 * front if is_front else 0.5 * (1.0 - front)
        kb = p[P_KBF] if is_front else p[P_KBR]
        spin_sign = math.tanh(om / W_EPS)
        t_brake = kb * x[PRESSURE + i] * spin_sign
        t_roll = p[P_FRR] * fz * rw * spin_sign
        dx[OMEGA + i] = (share * t_axle - t_brake - t_roll - rw * fxw) / p[P_IW]

        fxb = fxw * c - fyw * s
        fyb = fxw * s + fyw * c
        sum_fx += fxb
        sum_fy += fyb
        mz += xi * fyb - yi * fxb
        aux[A_FX + i] = fxw
        aux[A_FY + i] = fyw
        aux[A_FZ + i] = fz
        aux[A_KAPPA + i] = (om * rw - vcx) / v_rel
        aux[A_ALPHA + i] = math.atan2(-vcy, v_rel)
        dx[PRESSURE + i] = 0.0

    f_aero = 0.5 * p[P_RHO] * p[P_CDA] * vx * abs(vx)
    ax = (sum_fx - f_aero) / m
    ay = sum_fy / m
    rdot = mz / p[P_IZ]
    cpsi = math.cos(x[PSI])
    spsi = math.sin(x[PSI])
    dx[X] = vx * cpsi - vy * spsi
    dx[Y] = vx * spsi + vy * cpsi
    dx[PSI] = r
    dx[VX] = ax + r * vy
    dx[VY] = ay - r * vx
    dx[R] = rdot
    hrc = (p[P_HRCF] * lr + p[P_HRCR] * lf) / wb
    hs = p[P_HCG] - hrc
    phidd = (ms * hs * (x[AY_LT] * math.cos(phi) + GRAVITY * math.sin(phi))
             - (p[P_KPHIF] + p[P_KPHIR]) * phi - (p[P_CPHIF] + p[P_CPHIR]) * phid) / p[P_IXX]
    dx[PHI] = phid
    dx[PHI_DOT] = phidd
    dx[AX_LT] = (ax - x[AX_LT]) / p[P_LT_TAU]
    dx[AY_LT] = (ay - x[AY_LT]) / p[P_LT_TAU]
    dx[DISTANCE] = math.sqrt(vx * vx + vy * vy)
    aux[A_AX] = ax
    aux[A_AY] = ay
    aux[A_RDOT] = rdot
    aux[A_MZ] = mz
    aux[A_TE] = t_eng
    aux[A_PHI_DDOT] = phidd


@njit
def update_brakes(x, p, target, dt):
    """Wheel-cylinder pressures one step ``dt`` towards ``target`` (Pa): first-order lag,
    build/release rate limits, [0, max_pressure]."""
    pmax = p[P_BR_MAX]
    for i in range(4):
        goal = min(max(target[i], 0.0), pmax)
        rate = (goal - x[PRESSURE + i]) / p[P_BR_TAU]
        rate = min(max(rate, -p[P_BR_RELEASE]), p[P_BR_BUILD])
        x[PRESSURE + i] = min(max(x[PRESSURE + i] + rate * dt, 0.0), pmax)


@njit
def advance(x, p, a, b, delta0, delta1, throttle, target, mu_start, mu_left, mu_right,
            dt, n, aux):
    """Integrate ``n`` RK4 steps of ``dt`` in place. Steer goes linearly from ``delta0`` to
    ``delta1`` over the n steps; throttle and target pressures are held."""
    k1 = np.empty(N_STATE)
    k2 = np.empty(N_STATE)
    k3 = np.empty(N_STATE)
    k4 = np.empty(N_STATE)
    tmp = np.empty(N_STATE)
    mu = np.empty(4)
    coef = np.empty((4, N_COEF))
    for j in range(n):
        d0 = delta0 + (delta1 - delta0) * j / n
        dm = delta0 + (delta1 - delta0) * (j + 0.5) / n
        d1 = delta0 + (delta1 - delta0) * (j + 1.0) / n
        road_mu(x, p, mu_start, mu_left, mu_right, mu)
        tire_coefficients(x, p, a, b, mu, coef)
        derivatives(x, d0, throttle, mu, p, coef, k1, aux)
        for s in range(N_STATE):
            tmp[s] = x[s] + 0.5 * dt * k1[s]
        derivatives(tmp, dm, throttle, mu, p, coef, k2, aux)
        for s in range(N_STATE):
            tmp[s] = x[s] + 0.5 * dt * k2[s]
        derivatives(tmp, dm, throttle, mu, p, coef, k3, aux)
        for s in range(N_STATE):
            tmp[s] = x[s] + dt * k3[s]
        derivatives(tmp, d1, throttle, mu, p, coef, k4, aux)
        for s in range(N_STATE):
            x[s] += dt / 6.0 * (k1[s] + 2.0 * k2[s] + 2.0 * k3[s] + k4[s])
        update_brakes(x, p, target, dt)


@njit
def evaluate(x, p, a, b, delta, throttle, mu_start, mu_left, mu_right, dx, aux, mu):
    """Forces and derivatives at the current state (for sensors and ground truth)."""
    road_mu(x, p, mu_start, mu_left, mu_right, mu)
    coef = np.empty((4, N_COEF))
    tire_coefficients(x, p, a, b, mu, coef)
    derivatives(x, delta, throttle, mu, p, coef, dx, aux)
