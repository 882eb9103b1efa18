"""Closed-form unconstrained MPC (paper eq. 25-33).

Prediction over N steps (eq. 28-29): X = [x_1 .. x_N] = S x_0 + S' U + psi, with
S = [A; A^2; ...; A^N], S' the block lower-triangular matrix of A^{i-j} B, and
psi_i = sum_{j<i} A^j E. With Q_bar = blockdiag(Q, ..., Q, P) and R_bar = R I_N the cost
J = sum_{k=0}^{N-1} (x_k - x_d,k)' Q (x_k - x_d,k) + (u_k - u_d,k)' R (u_k - u_d,k)
    + (x_N - x_d,N)' P (x_N - x_d,N)
is minimised by (eq. 33, rearranged; the k = 0 state term is a constant)
    U* = (S'^T Q_bar S' + R_bar)^-1 [S'^T Q_bar (X_d - S x_0 - psi) + R_bar U_d].
Only u_0 is applied (receding horizon). Condensing and the solve are compiled (numba).
"""
from dataclasses import dataclass

import numpy as np

from esc_common.jit import njit
from esc_common.small_linalg import cholesky_solve, matmul, matvec


@dataclass(frozen=True)
class CondensedQp:
    """min_U 0.5 U' H U - g' U  (H = S'^T Q_bar S' + R_bar, g = S'^T Q_bar (...) + R_bar U_d)."""

    hessian: np.ndarray
    gradient: np.ndarray


@njit
def prediction_matrices(a: np.ndarray, b: np.ndarray, e: np.ndarray, n_steps: int
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(S, S', psi) of eq. 28-29 for x_{k+1} = A x_k + B u_k + E."""
    n = a.shape[0]
    s = np.empty((n * n_steps, n))
    powers_b = np.empty(n * n_steps)        # [B; A B; ...; A^{N-1} B]
    psi = np.empty(n * n_steps)
    power = np.eye(n)
    acc_e = np.zeros(n)
    for i in range(n_steps):
        acc_e = matvec(a, acc_e) + e        # psi_i = sum_{j<i} A^j E
        powers_b[i * n:(i + 1) * n] = matvec(power, b)
        power = matmul(a, power)
        s[i * n:(i + 1) * n] = power
        psi[i * n:(i + 1) * n] = acc_e
    s_u = np.zeros((n * n_steps, n_steps))
    for j in range(n_steps):                # column j: u_j acts from x_{j+1} on
        s_u[j * n:, j] = powers_b[:(n_steps - j) * n]
    return s, s_u, psi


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
    n_steps = u_ref.shape[0]
    n = a.shape[0]
    s, s_u, psi = prediction_matrices(a, b, e, n_steps)
    weights = np.empty(n * n_steps)
    for i in range(n_steps - 1):
        weights[i * n:(i + 1) * n] = q
    weights[(n_steps - 1) * n:] = p
    residual = x_ref.reshape(-1) - psi              # X_d - S x_0 - psi
    for i in range(n * n_steps):
        for j in range(n):
            residual[i] -= s[i, j] * x0[j]
    hessian = np.zeros((n_steps, n_steps))
    gradient = r * u_ref
    for i in range(n_steps):                        # S'^T Q_bar S' + R I, S'^T Q_bar residual
        for k in range(n * n_steps):
            wik = s_u[k, i] * weights[k]
            if wik != 0.0:
                gradient[i] += wik * residual[k]
                for j in range(n_steps):
                    hessian[i, j] += wik * s_u[k, j]
        hessian[i, i] += r
    return hessian, gradient


def solve(qp: CondensedQp) -> np.ndarray:
    """U* = H^-1 g of the condensed QP by one Cholesky solve (H is symmetric positive
    definite since R > 0)."""
    return cholesky_solve(qp.hessian, qp.gradient)
