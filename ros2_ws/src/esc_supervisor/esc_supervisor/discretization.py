"""Zero-order-hold discretization (paper eq. 24) by the matrix exponential of the
augmented matrix [[A, B_u, w], [0, 0, 0], [0, 0, 0]] t_p:

    x_{k+1} = A_d x_k + B_d u_k + E_d,
    A_d = e^{A t_p},  B_d = int_0^t_p e^{A s} ds B_u,  E_d = int_0^t_p e^{A s} ds w.

Compiled (numba): the supervisor discretises three models every step.
"""
import numpy as np

from esc_common.jit import njit
from esc_common.small_linalg import expm


@njit
def zoh(a: np.ndarray, b_u: np.ndarray, w: np.ndarray, tp: float
        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = a.shape[0]
    aug = np.zeros((n + 2, n + 2))
    aug[:n, :n] = a * tp
    aug[:n, n] = b_u * tp
    aug[:n, n + 1] = w * tp
    phi = expm(aug)
    return phi[:n, :n].copy(), phi[:n, n].copy(), phi[:n, n + 1].copy()
