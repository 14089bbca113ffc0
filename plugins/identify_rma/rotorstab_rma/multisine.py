"""Multisine excitation with analytic derivatives.

``q(t) = w(t) sum_k a_k sin(2 pi f_k t + phi_k)`` on a set of frequency lines
``f_k``, scaled so that ``max |q| = amplitude``; ``w`` is the smooth taper of
:func:`rotorstab_rma.chirp.cosine_taper`.

Two uses:

* *validation input* of the RMA (paper Fig. 7): random phases drawn per
  coordinate make the coordinates uncorrelated, and a band that differs from
  the fit band makes the check independent of the fit data;
* *simultaneous excitation* (option ``excitation: multisine``): with ``n``
  coordinates and ``n`` runs, the phases of run ``r`` and coordinate ``j``
  are ``phi_k + 2 pi r j / n`` (an orthogonal design in the sense of
  Dobrowiecki, Schoukens & Guillaume, 2006, IEEE TIM 55(6)), so the input
  cross-spectral matrix summed over the runs is ``n`` times the identity at
  every line and the MIMO H1 estimate is well conditioned.
"""

from __future__ import annotations

import numpy as np

from .chirp import cosine_taper

__all__ = ["schroeder_phases", "multisine"]


def schroeder_phases(n_lines: int) -> np.ndarray:
    """Schroeder (1970) phases ``-pi k (k - 1) / n`` (rad) for a low crest factor."""
    k = np.arange(1, n_lines + 1)
    return -np.pi * k * (k - 1) / n_lines


def multisine(
    t: np.ndarray,
    frequencies: np.ndarray,
    phases: np.ndarray,
    duration: float,
    amplitude: float,
    taper: float = 0.05,
    weights: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tapered multisine and its analytic first and second derivatives.

    Parameters
    ----------
    t : numpy.ndarray
        Time (s); zero outside ``[0, duration]``.
    frequencies : numpy.ndarray
        Line frequencies f_k (Hz).
    phases : numpy.ndarray
        Line phases phi_k (rad), same length.
    duration : float
        Signal duration (s).
    amplitude : float
        Peak of ``|q|`` after scaling (units of q).
    taper : float
        Fraction of ``duration`` of each smooth ramp.
    weights : numpy.ndarray, optional
        Relative line amplitudes (default all 1).

    Returns
    -------
    q, q_dot, q_ddot : numpy.ndarray
        Coordinate, rate (1/s) and acceleration (1/s^2).
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(frequencies, dtype=float)
    ph = np.asarray(phases, dtype=float)
    a = np.ones_like(f) if weights is None else np.asarray(weights, dtype=float)
    om = 2.0 * np.pi * f
    arg = np.outer(t, om) + ph
    s = np.sin(arg) @ a
    c = np.cos(arg) @ (a * om)
    s2 = -(np.sin(arg) @ (a * om**2))
    w, wd, wdd = cosine_taper(t, duration, taper)
    q = w * s
    qd = wd * s + w * c
    qdd = wdd * s + 2.0 * wd * c + w * s2
    peak = np.max(np.abs(q)) if q.size else 0.0
    scale = amplitude / peak if peak > 0.0 else 0.0
    return q * scale, qd * scale, qdd * scale
