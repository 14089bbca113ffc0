"""First-order form of the coupled aeroelastic equations, Eq. (11), and its eigenvalues.

With the multiblade structural matrices ``M, C, K`` (Eq. 5) and the RMA of
Eq. (9) (``zeta' = A zeta + B q``, ``f = A2 q'' + A1 q' + A0 q + C_a zeta``)
Eq. (4) becomes (Eq. 11 with the misprint of the paper corrected, see
docs/identification.md, section 5)::

    (M - A2) q'' + (C - A1) q' + (K - A0) q - C_a zeta = 0
    zeta' = A zeta + B q

and with the state ``x = [q, q', zeta]``, ``x' = S x`` with::

        [ 0              I              0            ]
    S = [ -Mt^-1 Kt      -Mt^-1 Ct      Mt^-1 C_a    ]     Mt = M - A2, Ct = C - A1, Kt = K - A0
        [ B              0              A            ]
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

__all__ = ["state_matrix", "eigen", "keep_upper"]


def state_matrix(
    mass: np.ndarray,
    damping: np.ndarray,
    stiffness: np.ndarray,
    a2: np.ndarray | None = None,
    a1: np.ndarray | None = None,
    a0: np.ndarray | None = None,
    a: np.ndarray | None = None,
    b: np.ndarray | None = None,
    c: np.ndarray | None = None,
) -> np.ndarray:
    """State matrix ``S`` of ``[q, q', zeta]`` (module docstring).

    Parameters
    ----------
    mass, damping, stiffness : numpy.ndarray
        ``(n, n)`` multiblade structural matrices (kg m^2-like modal units;
        only their consistency with the aerodynamic matrices matters).
    a2, a1, a0 : numpy.ndarray, optional
        ``(n, n)`` RMA polynomial matrices (default zero: no aerodynamics).
    a, b, c : numpy.ndarray, optional
        RMA hidden-state matrices ``(P, P)``, ``(P, n)``, ``(n, P)`` (default none).

    Returns
    -------
    numpy.ndarray
        ``(2n + P, 2n + P)`` state matrix (1/s).
    """
    n = mass.shape[0]
    z = np.zeros((n, n))
    a2 = z if a2 is None else a2
    a1 = z if a1 is None else a1
    a0 = z if a0 is None else a0
    p = 0 if a is None else a.shape[0]
    mt = mass - a2
    minv_k = np.linalg.solve(mt, stiffness - a0)
    minv_c = np.linalg.solve(mt, damping - a1)
    s = np.zeros((2 * n + p, 2 * n + p))
    s[:n, n:2 * n] = np.eye(n)
    s[n:2 * n, :n] = -minv_k
    s[n:2 * n, n:2 * n] = -minv_c
    if p:
        s[n:2 * n, 2 * n:] = np.linalg.solve(mt, c)
        s[2 * n:, :n] = b
        s[2 * n:, 2 * n:] = a
    return s


def eigen(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues, right eigenvectors and participation factors of ``S``.

    Returns
    -------
    lam : numpy.ndarray
        ``(m,)`` eigenvalues (1/s).
    right : numpy.ndarray
        ``(m, m)`` right eigenvectors (columns).
    participation : numpy.ndarray
        ``(m, m)``: ``|l_ik r_ik| / sum_i |l_ik r_ik|`` of state ``i`` in mode
        ``k`` (Perez-Arriaga, Verghese & Schweppe, 1982, IEEE PAS-101(9));
        invariant under scaling of the states, so structural coordinates
        and aerodynamic states can be compared.
    """
    if s.shape[0] == 0:
        return np.zeros(0, complex), np.zeros((0, 0), complex), np.zeros((0, 0))
    lam, left, right = linalg.eig(s, left=True, right=True)
    part = np.abs(np.conj(left) * right)
    part = part / np.maximum(part.sum(axis=0, keepdims=True), 1e-300)
    return lam, right, part


def keep_upper(lam: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
    """Indices of one member of each conjugate pair (Im >= 0) and of all real eigenvalues."""
    tol = rtol * np.maximum(np.abs(lam), 1e-300)
    return np.flatnonzero(lam.imag > -tol)
