"""Linear algebra on the ESC's small dense matrices (2-8 rows), compiled by numba.

For matrices this small, a call into numpy / scipy / LAPACK costs far more than the
arithmetic (scipy's ``expm`` of a 6 x 6 matrix takes about 20 us, almost all of it
checks and dispatch); these loops take well under a microsecond each.

- ``matmul``, ``matvec``: the matrix-matrix and matrix-vector products.
- ``lu_solve``: A X = B by Gaussian elimination with partial pivoting.
- ``expm``: the matrix exponential by the [13/13] Pade approximant with scaling and
  squaring (Higham 2005, "The scaling and squaring method for the matrix exponential
  revisited", Algorithm 2.3 at its highest degree), the method scipy.linalg.expm is
  built on; it agrees with scipy to rounding (the supervisor's golden test).
- ``cholesky_solve``: H x = g for symmetric positive definite H (the MPC's Hessian).
"""
import math

import numpy as np

from esc_common.jit import njit

#: [13/13] Pade coefficients b_0 .. b_13 (Higham 2005, Table 10.4 / eq. 10.33)
PADE13 = np.array([64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
                   1187353796428800.0, 129060195264000.0, 10559470521600.0, 670442572800.0,
                   33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0])
#: largest 1-norm for which [13/13] Pade is accurate to double precision (theta_13)
THETA13 = 5.371920351148152


@njit
def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    n, m = a.shape
    p = b.shape[1]
    out = np.zeros((n, p))
    for i in range(n):
        for k in range(m):
            aik = a[i, k]
            if aik != 0.0:
                for j in range(p):
                    out[i, j] += aik * b[k, j]
    return out


@njit
def matvec(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    n, m = a.shape
    out = np.zeros(n)
    for i in range(n):
        acc = 0.0
        for k in range(m):
            acc += a[i, k] * x[k]
        out[i] = acc
    return out


@njit
def lu_solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """X with A X = B (B n x p); A must be non-singular."""
    n = a.shape[0]
    m = a.copy()
    x = b.copy()
    p = x.shape[1]
    for col in range(n):
        pivot = col
        for row in range(col + 1, n):
            if abs(m[row, col]) > abs(m[pivot, col]):
                pivot = row
        if m[pivot, col] == 0.0:
            raise ZeroDivisionError('lu_solve: singular matrix')
        if pivot != col:
            for j in range(n):
                m[col, j], m[pivot, j] = m[pivot, j], m[col, j]
            for j in range(p):
                x[col, j], x[pivot, j] = x[pivot, j], x[col, j]
        for row in range(col + 1, n):
            factor = m[row, col] / m[col, col]
            if factor != 0.0:
                for j in range(col, n):
                    m[row, j] -= factor * m[col, j]
                for j in range(p):
                    x[row, j] -= factor * x[col, j]
    for col in range(n - 1, -1, -1):
        for j in range(p):
            acc = x[col, j]
            for k in range(col + 1, n):
                acc -= m[col, k] * x[k, j]
            x[col, j] = acc / m[col, col]
    return x


@njit
def expm(a: np.ndarray) -> np.ndarray:
    """e^A of a square matrix."""
    n = a.shape[0]
    norm = 0.0
    for j in range(n):
        col = 0.0
        for i in range(n):
            col += abs(a[i, j])
        norm = max(norm, col)
    squarings = 0
    if norm > THETA13:
        squarings = max(0, int(math.ceil(math.log2(norm / THETA13))))
    scaled = a / 2.0 ** squarings
    b = PADE13
    eye = np.eye(n)
    a2 = matmul(scaled, scaled)
    a4 = matmul(a2, a2)
    a6 = matmul(a4, a2)
    u = matmul(scaled, matmul(a6, b[13] * a6 + b[11] * a4 + b[9] * a2)
               + b[7] * a6 + b[5] * a4 + b[3] * a2 + b[1] * eye)
    v = matmul(a6, b[12] * a6 + b[10] * a4 + b[8] * a2) \
        + b[6] * a6 + b[4] * a4 + b[2] * a2 + b[0] * eye
    r = lu_solve(v - u, v + u)
    for _ in range(squarings):
        r = matmul(r, r)
    return r


@njit
def cholesky_solve(h: np.ndarray, g: np.ndarray) -> np.ndarray:
    """x with H x = g, H symmetric positive definite (only its lower triangle is read)."""
    n = h.shape[0]
    low = np.zeros((n, n))
    for j in range(n):
        d = h[j, j]
        for k in range(j):
            d -= low[j, k] * low[j, k]
        if not d > 0.0:
            raise ValueError('cholesky_solve: matrix not positive definite')
        low[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            s = h[i, j]
            for k in range(j):
                s -= low[i, k] * low[j, k]
            low[i, j] = s / low[j, j]
    y = np.empty(n)
    for i in range(n):
        s = g[i]
        for k in range(i):
            s -= low[i, k] * y[k]
        y[i] = s / low[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= low[k, i] * x[k]
        x[i] = s / low[i, i]
    return x
