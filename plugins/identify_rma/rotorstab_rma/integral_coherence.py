"""Integral coherence of a frequency-response matrix (paper Eq. 12).

Eq. (12) of the paper (after Tischler & Remple, 2012, and the mutual-information
rate of Gelfand & Yaglom, 1959)::

    I_ij = -(1 / 2 pi) * integral_{f1}^{f2} ln(1 - gamma_ij^2(f)) df

Units
-----
``gamma^2`` is dimensionless and ``f`` is in Hz, so, taken literally, ``I`` is
in Hz (the 1/(2 pi) is a pure number).  Read as an information measure,
``-integral ln(1 - gamma^2) df`` over [0, inf) is the Gelfand-Yaglom mutual
information rate between input and output in nat/s for Gaussian signals, so
``I`` (normalisation ``"none"``) is that rate restricted to the band divided
by 2 pi.  With normalisation ``"bandwidth"`` the integral is divided by
``f2 - f1``, giving a dimensionless band-average that does not grow with the
band (useful to compare cases with different bands).  The coherence is
clipped at ``1 - clip`` before the logarithm so that a noise-free (exactly
linear) pair gives a finite number: each fully coherent frequency contributes
``-ln(clip) / 2 pi`` per Hz (``clip = 1e-6``: 2.2 per Hz).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import trapezoid

__all__ = ["integral_coherence"]


def integral_coherence(
    frequency: np.ndarray,
    coherence: np.ndarray,
    band: tuple[float, float] | None = None,
    normalisation: str = "none",
    clip: float = 1e-6,
) -> np.ndarray:
    """Integral coherence matrix, Eq. (12), by the trapezoidal rule.

    Parameters
    ----------
    frequency : numpy.ndarray
        Frequencies (Hz), increasing, axis 0 of ``coherence``.
    coherence : numpy.ndarray
        ``(n_f, ...)`` coherence (1).
    band : (float, float), optional
        Integration limits f1, f2 (Hz); default the whole frequency axis.
    normalisation : {"none", "bandwidth"}
        ``"none"``: Eq. (12) as printed, units Hz; ``"bandwidth"``: divided by
        ``f2 - f1``, dimensionless.
    clip : float
        ``gamma^2`` is limited to ``1 - clip``.

    Returns
    -------
    numpy.ndarray
        ``coherence.shape[1:]`` integral coherence (Hz or 1).
    """
    f = np.asarray(frequency, dtype=float)
    g2 = np.clip(np.asarray(coherence, dtype=float), 0.0, 1.0 - clip)
    if band is not None:
        sel = (f >= band[0]) & (f <= band[1])
        f, g2 = f[sel], g2[sel]
    if f.size < 2:
        return np.zeros(g2.shape[1:])
    value = -trapezoid(np.log1p(-g2), f, axis=0) / (2.0 * np.pi)
    if normalisation == "bandwidth":
        value = value / (f[-1] - f[0])
    elif normalisation != "none":
        raise ValueError(f"unknown normalisation {normalisation!r}")
    return value
