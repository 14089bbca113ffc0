"""Roger-type rational matrix approximation with prescribed lag poles.

Roger (1977, AGARD-CP-228) approximates the aerodynamic transfer matrix as::

    H(s) = s^2 A2 + s A1 + A0 + sum_k s / (s + b_k) D_k

with prescribed lag roots ``b_k > 0`` (1/s); with the lags fixed the fit is a
linear least squares problem per element.  Since
``s / (s + b) = 1 - b / (s + b)``, this is Eq. (9) with
``A0 -> A0 + sum_k D_k`` and the residue ``R_k = -b_k D_k`` at the pole
``p_k = -b_k``, returned as a :class:`~rotorstab_rma.realisation.RationalModel`.
"""

from __future__ import annotations

import numpy as np

from .realisation import RationalModel

__all__ = ["default_lag_poles", "roger_fit"]


def default_lag_poles(n_lags: int, omega_min: float, omega_max: float) -> np.ndarray:
    """Lag roots ``b_k`` (1/s) spread logarithmically over ``[omega_min, omega_max]`` (rad/s)."""
    if n_lags <= 0:
        return np.zeros(0)
    if n_lags == 1:
        return np.array([np.sqrt(omega_min * omega_max)])
    return np.geomspace(omega_min, omega_max, n_lags)


def roger_fit(
    s: np.ndarray,
    h: np.ndarray,
    weight: np.ndarray,
    lag_poles: np.ndarray,
    terms: tuple[int, ...] = (0, 1, 2),
) -> RationalModel:
    """Roger least-squares RMA with prescribed lags.

    Parameters
    ----------
    s : numpy.ndarray
        ``(n_f,)`` Laplace variable ``j omega`` (1/s).
    h : numpy.ndarray
        ``(n_f, n_out, n_in)`` complex frequency response (force units).
    weight : numpy.ndarray
        ``(n_f, n_out, n_in)`` weights of the squared error.
    lag_poles : numpy.ndarray
        Lag roots ``b_k > 0`` (1/s); the poles are ``-b_k``.
    terms : tuple of int
        Polynomial powers of ``s``.

    Returns
    -------
    RationalModel
        Poles ``-b_k``, residues ``-b_k D_k`` and ``A0 + sum D_k``, A1, A2.
    """
    b = np.abs(np.asarray(lag_poles, dtype=float))
    n_f, n_out, n_in = h.shape
    scale = float(np.max(np.abs(s.imag))) or 1.0
    ss = s / scale
    bs = b / scale
    cols = [ss**k for k in terms] + [ss / (ss + bk) for bk in bs]
    base = np.column_stack(cols) if cols else np.zeros((n_f, 0), complex)
    sw = np.sqrt(np.maximum(weight, 0.0))
    poly = np.zeros((3, n_out, n_in))
    d = np.zeros((len(b), n_out, n_in))
    for i in range(n_out):
        for j in range(n_in):
            w = sw[:, i, j]
            if not np.any(w > 0.0):
                continue
            lhs = w[:, None] * base
            rhs = w * h[:, i, j]
            x = np.linalg.lstsq(np.concatenate([lhs.real, lhs.imag]),
                                np.concatenate([rhs.real, rhs.imag]), rcond=None)[0]
            for m, power in enumerate(terms):
                poly[power, i, j] = x[m] / scale**power
            d[:, i, j] = x[len(terms):]
    a0 = poly[0] + d.sum(axis=0)
    residues = (-b[:, None, None] * d).astype(complex)
    return RationalModel(poles=(-b).astype(complex), residues=residues, a0=a0, a1=poly[1], a2=poly[2])
