"""Rational matrix approximation in pole-residue form, its Eq. (9) state-space
realisation, and time-domain simulation.

Both fitting methods (:mod:`rotorstab_rma.rma_roger`,
:mod:`rotorstab_rma.rma_common_poles`) return a :class:`RationalModel`::

    H(s) = s^2 A2 + s A1 + A0 + sum_k R_k / (s - p_k)

with real ``A2, A1, A0`` (n_out, n_in), stable poles ``p_k`` (1/s) that are
real or come in conjugate pairs (stored consecutively, positive imaginary
part first) and residue matrices ``R_k`` (conjugate for conjugate poles).

The realisation is the paper's Eq. (9), ``H = s^2 A2 + s A1 + A0 + C (sI - A)^-1 B``,
in the time domain (the paper's Eq. 10 with the misprint corrected, see
docs/identification.md, section 5)::

    zeta_dot = A zeta + B q,     f = A2 q_ddot + A1 q_dot + A0 q + C zeta

Each residue is factored by a singular value decomposition ``R = U S V^H``
and only the directions with ``s_i > rank_tolerance * max(s)`` get states
(Gilbert's realisation: a rank-r residue needs r states, a conjugate pair 2r
real states), so a residue of rank one costs one state per pole.  The hidden
states ``zeta`` have units of ``q`` times seconds; ``B`` is then
dimensionless and ``C`` carries (force units)/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

__all__ = ["RationalModel", "StateSpaceRMA", "pair_poles", "realise", "simulate"]

#: residue directions below this fraction of a pole's strongest direction are dropped
RELATIVE_RANK_TOLERANCE = 1e-2


def pair_poles(poles: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
    """Order poles as real ones and conjugate pairs (positive imaginary first).

    Poles whose imaginary part is below ``rtol * |p|`` are made exactly real;
    the others are replaced by exact conjugate pairs of their upper-half-plane
    members.  The result is sorted by increasing ``|p|``.
    """
    p = np.asarray(poles, dtype=complex)
    real = p[np.abs(p.imag) <= rtol * np.maximum(np.abs(p), 1e-300)].real
    upper = p[p.imag > rtol * np.maximum(np.abs(p), 1e-300)]
    items: list[tuple[float, list[complex]]] = [(abs(r), [complex(r)]) for r in real]
    items += [(abs(u), [complex(u), complex(np.conj(u))]) for u in upper]
    items.sort(key=lambda it: it[0])
    out = [z for _, zs in items for z in zs]
    return np.array(out, dtype=complex)


@dataclass
class RationalModel:
    """``H(s) = s^2 A2 + s A1 + A0 + sum_k R_k / (s - p_k)`` (see module docstring).

    Attributes
    ----------
    poles : numpy.ndarray
        ``(n_p,)`` complex (1/s), conjugate pairs consecutive.
    residues : numpy.ndarray
        ``(n_p, n_out, n_in)`` complex (force units / s).
    a0, a1, a2 : numpy.ndarray
        ``(n_out, n_in)`` real (force units, x s, x s^2).
    """

    poles: np.ndarray
    residues: np.ndarray
    a0: np.ndarray
    a1: np.ndarray
    a2: np.ndarray

    def __call__(self, s: np.ndarray) -> np.ndarray:
        """Evaluate H at the Laplace variables ``s`` (1/s); returns ``(n_s, n_out, n_in)``."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        h = (s[:, None, None] ** 2 * self.a2 + s[:, None, None] * self.a1 + self.a0).astype(complex)
        for p, r in zip(self.poles, self.residues, strict=True):
            h = h + r[None] / (s[:, None, None] - p)
        return h


@dataclass
class StateSpaceRMA:
    """Eq. (9) realisation: ``zeta' = A zeta + B q``, ``f = A2 q'' + A1 q' + A0 q + C zeta``."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    a0: np.ndarray
    a1: np.ndarray
    a2: np.ndarray

    def __call__(self, s: np.ndarray) -> np.ndarray:
        """Evaluate Eq. (9) at ``s`` (1/s); returns ``(n_s, n_out, n_in)``."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        h = (s[:, None, None] ** 2 * self.a2 + s[:, None, None] * self.a1 + self.a0).astype(complex)
        n = self.A.shape[0]
        if n:
            eye = np.eye(n)
            for k, sk in enumerate(s):
                h[k] += self.C @ np.linalg.solve(sk * eye - self.A, self.B)
        return h


def realise(model: RationalModel, rank_tolerance: float = 1e-6,
            reference_gain: float | None = None) -> StateSpaceRMA:
    """Real state-space realisation of a :class:`RationalModel` (Gilbert's method).

    Parameters
    ----------
    model : RationalModel
        Pole-residue model; conjugate poles consecutive (:func:`pair_poles`).
    rank_tolerance : float
        Without ``reference_gain``: residue singular values below
        ``rank_tolerance * max`` (of that residue) get no state.
    reference_gain : float, optional
        A typical magnitude of H (force units).  If given, a direction of
        singular value ``s`` at pole ``p`` gets no state when its peak gain
        ``s / |Re p|`` is below ``rank_tolerance * reference_gain``: directions
        that cannot change H by more than that fraction are dropped.

    Returns
    -------
    StateSpaceRMA
        ``A`` block diagonal (a real pole ``p`` gives ``p``, a pair
        ``a +- j b`` gives ``[[a, -b], [b, a]]`` per retained direction).
    """
    n_out, n_in = model.a0.shape
    blocks_a: list[np.ndarray] = []
    rows_b: list[np.ndarray] = []
    cols_c: list[np.ndarray] = []
    k = 0
    poles, res = model.poles, model.residues
    while k < len(poles):
        p = poles[k]
        r = res[k]
        u, sv, vh = np.linalg.svd(r)
        if reference_gain is None:
            keep = sv > rank_tolerance * max(sv.max(initial=0.0), 1e-300)
        else:
            keep = sv / max(abs(p.real), 1e-300) > rank_tolerance * reference_gain
            # A direction far weaker than the pole's main one is fit noise, not a physical state: one
            # scalar inflow state otherwise came with a spurious second one (1.4e-3 of the first).
            keep &= sv > RELATIVE_RANK_TOLERANCE * max(sv.max(initial=0.0), 1e-300)
        if abs(p.imag) == 0.0:
            for i in np.flatnonzero(keep):
                # real residue -> real singular vectors (up to a common sign)
                ui = np.real(u[:, i] * sv[i])
                vi = np.real(vh[i])
                blocks_a.append(np.array([[p.real]]))
                rows_b.append(vi[None, :])
                cols_c.append(ui[:, None])
            k += 1
        else:
            a, b = p.real, p.imag
            for i in np.flatnonzero(keep):
                c = u[:, i] * sv[i]
                bb = vh[i]
                # z' = p z + bb q, z = x + j y; output c z + conj(c z) = 2 Re(c z)
                blocks_a.append(np.array([[a, -b], [b, a]]))
                rows_b.append(np.vstack([bb.real, bb.imag]))
                cols_c.append(np.column_stack([2.0 * c.real, -2.0 * c.imag]))
            k += 2
    if blocks_a:
        n = sum(blk.shape[0] for blk in blocks_a)
        A = np.zeros((n, n))
        i0 = 0
        for blk in blocks_a:
            m = blk.shape[0]
            A[i0:i0 + m, i0:i0 + m] = blk
            i0 += m
        B = np.vstack(rows_b)
        C = np.hstack(cols_c)
    else:
        A = np.zeros((0, 0))
        B = np.zeros((0, n_in))
        C = np.zeros((n_out, 0))
    return StateSpaceRMA(A, B, C, model.a0.copy(), model.a1.copy(), model.a2.copy())


def simulate(
    rma: StateSpaceRMA,
    time: np.ndarray,
    q: np.ndarray,
    q_dot: np.ndarray,
    q_ddot: np.ndarray,
) -> np.ndarray:
    """Generalised forces of the RMA for prescribed coordinates (zero initial state).

    The hidden states are integrated exactly for a first-order-hold
    (piecewise linear) input between samples, by the matrix exponential of
    the augmented system (Franklin, Powell & Workman, 1998, *Digital Control*,
    section 6.3.2).

    Parameters
    ----------
    rma : StateSpaceRMA
        The realisation.
    time : numpy.ndarray
        ``(n_t,)`` uniformly spaced (s).
    q, q_dot, q_ddot : numpy.ndarray
        ``(n_t, n_in)`` coordinates (1), rates (1/s), accelerations (1/s^2).

    Returns
    -------
    numpy.ndarray
        ``(n_t, n_out)`` generalised forces (force units).
    """
    f = q @ rma.a0.T + q_dot @ rma.a1.T + q_ddot @ rma.a2.T
    n = rma.A.shape[0]
    if n == 0 or len(time) < 2:
        return f
    dt = float(time[1] - time[0])
    m = rma.B.shape[1]
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = rma.A * dt
    big[:n, n:n + m] = rma.B * dt
    big[n:n + m, n + m:] = np.eye(m)
    e = expm(big)
    phi = e[:n, :n]
    g1 = e[:n, n:n + m]
    g2 = e[:n, n + m:]
    # zeta_{k+1} = phi zeta_k + (g1 - g2) q_k + g2 q_{k+1}
    gam0 = g1 - g2
    zeta = np.zeros(n)
    out = np.empty((len(time), n))
    out[0] = zeta
    for k in range(len(time) - 1):
        zeta = phi @ zeta + gam0 @ q[k] + g2 @ q[k + 1]
        out[k + 1] = zeta
    return f + out @ rma.C.T
