"""Magic Formula tire of the plant (Bakker, Nyborg & Pacejka, SAE 870421, 1987).

Pure-slip curves y = D sin(C atan(B x - E (B x - atan(B x)))) with the load-dependent
coefficients of the 1987 paper (F_z in kN, slip angle in deg, slip ratio in %):

    lateral:      C = a0, D = a1 Fz^2 + a2 Fz, BCD = a3 sin(a4 atan(a5 Fz)),
                  E = a6 Fz^2 + a7 Fz + a8
    longitudinal: C = b0, D = b1 Fz^2 + b2 Fz, BCD = (b3 Fz^2 + b4 Fz) exp(-b5 Fz),
                  E = b6 Fz^2 + b7 Fz + b8

Road friction scales D only (Pacejka's lambda_mu): the peak force over load equals the
road's mu at the nominal load, the cornering and slip stiffnesses stay the same.
Combined slip uses normalised slip (Pacejka, Tire and Vehicle Dynamics, Sec. 4.3.2):
each slip is divided by its pure-slip peak value, both curves are evaluated at the
resultant normalised slip rho, and the forces are directed like the normalised slip
vector. This stays finite at wheel lock (kappa = -1), unlike theoretical slip.

This is deliberately not the controller's brush model.
"""
import math

from esc_common.jit import njit

DEG = math.pi / 180.0
#: Newton steps of the peak-slip solve; from u = tan(pi / 2C) three reach 1e-9 relative
#: for -3 < E < 0.9 (the peak only normalises combined slip; pure slip is exact anyway).
NEWTON_STEPS = 3


@njit
def curve(x: float, b: float, c: float, d: float, e: float) -> float:
    """Magic Formula y(x) for slip x in the curve's own unit."""
    bx = b * x
    return d * math.sin(c * math.atan(bx - e * (bx - math.atan(bx))))


@njit
def peak_slip(b: float, c: float, e: float) -> float:
    """Slip of the curve's peak: solve B x - E (B x - atan B x) = tan(pi / (2 C))."""
    target = math.tan(0.5 * math.pi / c)
    u = target
    for _ in range(NEWTON_STEPS):
        f = (1.0 - e) * u + e * math.atan(u) - target
        u -= f / ((1.0 - e) + e / (1.0 + u * u))
    return u / b


@njit
def slope_per_degree(fz_kn: float, a) -> float:
    """The lateral curve's zero-slip slope BCD = a3 sin(a4 atan(a5 F_z)), N/deg (F_z in kN)."""
    return a[3] * math.sin(a[4] * math.atan(a[5] * fz_kn))


@njit
def lateral_coefficients(fz_kn: float, a, mu_scale: float):
    """(B [1/deg], C, D [N], E) of the pure lateral curve at load ``fz_kn``."""
    c = a[0]
    d = (a[1] * fz_kn + a[2]) * fz_kn * mu_scale
    bcd = slope_per_degree(fz_kn, a)
    e = min((a[6] * fz_kn + a[7]) * fz_kn + a[8], 0.99)
    return bcd / (c * d), c, d, e


@njit
def longitudinal_coefficients(fz_kn: float, b, mu_scale: float):
    """(B [1/%], C, D [N], E) of the pure longitudinal curve at load ``fz_kn``."""
    c = b[0]
    d = (b[1] * fz_kn + b[2]) * fz_kn * mu_scale
    bcd = (b[3] * fz_kn + b[4]) * fz_kn * math.exp(-b[5] * fz_kn)
    e = min((b[6] * fz_kn + b[7]) * fz_kn + b[8], 0.99)
    return bcd / (c * d), c, d, e


N_COEF = 10  # per wheel: By, Cy, Dy, Ey, Bx, Cx, Dx, Ex, tan(alpha_peak), kappa_peak


@njit
def wheel_coefficients(fz: float, mu: float, a, b, mu_nominal_y: float, mu_nominal_x: float,
                       out, row: int) -> None:
    """Curve coefficients and peak slips of one wheel at load ``fz`` into ``out[row]``."""
    fz_kn = max(fz, 1.0) * 1e-3
    by, cy, dy, ey = lateral_coefficients(fz_kn, a, mu / mu_nominal_y)
    bx, cx, dx, ex = longitudinal_coefficients(fz_kn, b, mu / mu_nominal_x)
    out[row, 0] = by
    out[row, 1] = cy
    out[row, 2] = dy
    out[row, 3] = ey
    out[row, 4] = bx
    out[row, 5] = cx
    out[row, 6] = dx
    out[row, 7] = ex
    out[row, 8] = math.tan(peak_slip(by, cy, ey) * DEG)
    out[row, 9] = peak_slip(bx, cx, ex) * 0.01


@njit
def combined_forces(kappa: float, tan_alpha: float, coef, row: int):
    """Tire forces (F_x, F_y) in N, wheel frame, at slip ratio ``kappa`` and tan(slip angle),
    with the coefficients of ``wheel_coefficients``.

    Positive slip angle (wheel-centre velocity pointing to the right of the wheel
    heading) gives positive, leftward F_y, matching the paper's eq. 3-6.
    """
    kn = kappa / coef[row, 9]
    an = tan_alpha / coef[row, 8]
    rho = math.sqrt(kn * kn + an * an)
    if rho < 1e-12:
        return 0.0, 0.0
    fx0 = curve(100.0 * rho * coef[row, 9], coef[row, 4], coef[row, 5], coef[row, 6], coef[row, 7])
    fy0 = curve(math.atan(rho * coef[row, 8]) / DEG, coef[row, 0], coef[row, 1], coef[row, 2],
                coef[row, 3])
    return fx0 * kn / rho, fy0 * an / rho


def pure_lateral(alpha: float, fz: float, mu: float, a, mu_nominal_y: float) -> float:
    """Pure-slip lateral force in N at slip angle ``alpha`` (rad)."""
    by, cy, dy, ey = lateral_coefficients(fz * 1e-3, a, mu / mu_nominal_y)
    return curve(alpha / DEG, by, cy, dy, ey)


def pure_longitudinal(kappa: float, fz: float, mu: float, b, mu_nominal_x: float) -> float:
    """Pure-slip longitudinal force in N at slip ratio ``kappa``."""
    bx, cx, dx, ex = longitudinal_coefficients(fz * 1e-3, b, mu / mu_nominal_x)
    return curve(100.0 * kappa, bx, cx, dx, ex)


def cornering_stiffness(fz: float, a) -> float:
    """dF_y / dalpha at zero slip, N/rad (``slope_per_degree``). Road friction does not
    change it (it scales D only)."""
    return slope_per_degree(max(fz, 0.0) * 1e-3, a) / DEG


def nominal_friction(coefficients, nominal_load: float) -> float:
    """Peak force / load of the unscaled curve at the nominal load (the set's own mu)."""
    fz_kn = nominal_load * 1e-3
    return (coefficients[1] * fz_kn + coefficients[2]) * fz_kn / nominal_load
