"""Closed-form unconstrained MPC (paper eq. 25-33).

Prediction over N steps (eq. 28-29): X = [x_1 .. x_N] = S x_0 + S' U + psi, with
S = [A; A^2; ...; A^N], S' the block lower-triangular matrix of A^{i-j} B, and
psi_i = sum_{j<i} A^j E. With Q_bar = blockdiag(Q, ..., Q, P) and R_bar = R I_N the cost
J = sum_{k=0}^{N-1} (x_k - x_d,k)' Q (x_k - x_d,k) + (u_k - u_d,k)' R (u_k - u_d,k)
    + (x_N - x_d,N)' P (x_N - x_d,N)
is minimised by (eq. 33, rearranged; the k = 0 state term is a constant)
    U* = (S'^T Q_bar S' + R_bar)^-1 [S'^T Q_bar (X_d - S x_0 - psi) + R_bar U_d].
Only u_0 is applied (receding horizon). Condensing and the solve are compiled (numba).

Condensing uses the structure of S' instead of forming it: its block (t, j) is
A^{t-j} B for t >= j, so with b_m = A^m B and the free response f_t = S_t x_0 + psi_t
(x_{t+1} with U = 0, iterated as f_t = A f_{t-1} + E),
    H_ij = sum_{t >= max(i, j)} b_{t-i}' W_t b_{t-j} + R delta_ij,
    g_i  = sum_{t >= i} b_{t-i}' W_t (x_d,t+1 - f_t) + R u_d,i,
W_t = Q for t < N-1 and P for t = N-1 (t = 0..N-1 indexes x_1..x_N).
"""
from dataclasses import dataclass

import numpy as np

from esc_common.jit import njit
from esc_common.small_linalg import cholesky_solve, matvec


@dataclass(frozen=True)
class CondensedQp:
    """min_U 0.5 U' H U - g' U  (H = S'^T Q_bar S' + R_bar, g = S'^T Q_bar (...) + R_bar U_d)."""

    hessian: np.ndarray
    gradient: np.ndarray


def condense(a: np.ndarray, b: np.ndarray, e: np.ndarray, x0: np.ndarray, x_ref: np.ndarray,
             u_ref: np.ndarray, q: np.ndarray, p: np.ndarray, r: float) -> CondensedQp:
    """The QP in U of the cost above; ``x_ref`` is (N, n) for steps 1..N; ``q`` and ``p``
    are the diagonals of Q and P."""
    return CondensedQp(*condensed(a, b, e, x0, np.ascontiguousarray(x_ref), u_ref, q, p, r))


@njit
def condensed(a: np.ndarray, b: np.ndarray, e: np.ndarray, x0: np.ndarray, x_ref: np.ndarray,
              u_ref: np.ndarray, q: np.ndarray, p: np.ndarray, r: float
              ) -> tuple[np.ndarray, np.ndarray]:
    """(H, g) of ``condense`` (compiled; ``x_ref`` C-contiguous)."""
    n_steps, n = u_ref.shape[0], a.shape[0]
    powers_b = np.empty((n_steps, n))           # b_m = A^m B
    free = np.empty((n_steps, n))               # f_t: x_{t+1} with U = 0
    powers_b[0] = b
    free[0] = matvec(a, x0) + e
    for t in range(1, n_steps):
        powers_b[t] = matvec(a, powers_b[t - 1])
        free[t] = matvec(a, free[t - 1]) + e
    weighted = np.empty((n_steps, n))           # W_t b_m, per (t - i) = m below
    hessian = np.zeros((n_steps, n_steps))
    gradient = r * u_ref
    for t in range(n_steps):
        w = p if t == n_steps - 1 else q
        for i in range(t + 1):
            for k in range(n):
                weighted[i, k] = w[k] * powers_b[t - i, k]
        for i in range(t + 1):
            acc = 0.0
            for k in range(n):
                acc += weighted[i, k] * (x_ref[t, k] - free[t, k])
            gradient[i] += acc
            for j in range(i, t + 1):
                acc = 0.0
                for k in range(n):
                    acc += weighted[i, k] * powers_b[t - j, k]
                hessian[i, j] += acc
    for i in range(n_steps):
        hessian[i, i] += r
        for j in range(i):
            hessian[i, j] = hessian[j, i]
    return hessian, gradient


def solve(qp: CondensedQp) -> np.ndarray:
    """U* = H^-1 g of the condensed QP by one Cholesky solve (H is symmetric positive
    definite since R > 0)."""
    return cholesky_solve(qp.hessian, qp.gradient)
