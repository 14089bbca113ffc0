"""Fit error of a rational matrix approximation: relative RMS per element and overall."""

from __future__ import annotations

import numpy as np

__all__ = ["relative_rms_error"]


def relative_rms_error(
    h: np.ndarray, h_fit: np.ndarray, weight: np.ndarray | None = None
) -> tuple[np.ndarray, float]:
    """Relative RMS error of a fitted frequency-response matrix.

    ``e_ij = sqrt(sum_f w |H_fit - H|^2 / sum_f w |H|^2)`` per element and
    ``e = sqrt(sum_fij w |H_fit - H|^2 / sum_fij w |H|^2)`` overall.

    Parameters
    ----------
    h, h_fit : numpy.ndarray
        ``(n_f, n_out, n_in)`` complex, measured and fitted.
    weight : numpy.ndarray, optional
        ``(n_f, n_out, n_in)`` non-negative weights (default 1).

    Returns
    -------
    per_element : numpy.ndarray
        ``(n_out, n_in)`` relative RMS error (1); ``nan`` where ``H`` is zero.
    overall : float
        Relative RMS error of the whole matrix (1).
    """
    w = np.ones(h.shape) if weight is None else np.asarray(weight, dtype=float)
    num = np.sum(w * np.abs(h_fit - h) ** 2, axis=0)
    den = np.sum(w * np.abs(h) ** 2, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        per = np.sqrt(np.where(den > 0.0, num / den, np.nan))
    tot = float(np.sqrt(num.sum() / den.sum())) if den.sum() > 0.0 else float("nan")
    return per, tot
