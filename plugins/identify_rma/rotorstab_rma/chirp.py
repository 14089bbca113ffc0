"""Tapered chirp excitation with analytic derivatives.

The identifier prescribes the multiblade modal coordinates, so the aerodynamic
solver needs the coordinate together with its first and second time
derivatives; they are computed analytically here (no finite differences), so
the prescribed velocity and acceleration are exactly consistent with ``q``.

A chirp is ``q(t) = a w(t) sin(phi(t))`` with the instantaneous frequency
``phi'(t) / 2 pi`` sweeping from ``f0`` to ``f1`` over the duration ``T``:

* linear: ``phi(t) = 2 pi (f0 t + (f1 - f0) t^2 / (2 T))``;
* logarithmic (exponential): ``phi(t) = 2 pi f0 T (k^(t/T) - 1) / ln k`` with
  ``k = f1 / f0`` (equal time per octave, more averages at low frequency).

``w(t)`` is a smooth taper rising over the first ``taper * T`` and falling
over the last ``taper * T`` (:func:`cosine_taper`, continuous up to the
second derivative); it makes ``q``, ``q_dot`` and ``q_ddot`` start from zero
and stay continuous, so the run starts smoothly from the trimmed state.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cosine_taper", "chirp"]


def cosine_taper(t: np.ndarray, duration: float, taper: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Smooth (C2) window and its first two derivatives.

    Each ramp is ``w = x - sin(2 pi x) / (2 pi)`` with ``x`` the fraction of
    the ramp covered, so ``w``, ``w'`` and ``w''`` are continuous everywhere
    (a Tukey cosine ramp has a jump of ``w''`` where it meets the flat part,
    which would put a step into the prescribed acceleration).

    Parameters
    ----------
    t : numpy.ndarray
        Time (s).
    duration : float
        Length of the window (s); ``w = 0`` outside ``[0, duration]``.
    taper : float
        Fraction of ``duration`` of each ramp, ``0 <= taper <= 0.5``.

    Returns
    -------
    w, w_dot, w_ddot : numpy.ndarray
        Window (1), its derivative (1/s) and second derivative (1/s^2).
    """
    t = np.asarray(t, dtype=float)
    w = np.where((t >= 0.0) & (t <= duration), 1.0, 0.0)
    wd = np.zeros_like(t)
    wdd = np.zeros_like(t)
    ramp = taper * duration
    if ramp <= 0.0:
        return w, wd, wdd
    two_pi = 2.0 * np.pi
    for sel, x, sign in (
        ((t >= 0.0) & (t < ramp), t / ramp, 1.0),
        ((t > duration - ramp) & (t <= duration), (duration - t) / ramp, -1.0),
    ):
        xs = x[sel]
        w[sel] = xs - np.sin(two_pi * xs) / two_pi
        wd[sel] = sign * (1.0 - np.cos(two_pi * xs)) / ramp
        wdd[sel] = two_pi * np.sin(two_pi * xs) / ramp**2
    return w, wd, wdd


def _phase(t: np.ndarray, f0: float, f1: float, duration: float, kind: str
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Phase (rad) and its first two derivatives (rad/s, rad/s^2)."""
    if kind == "linear":
        rate = (f1 - f0) / duration
        phi = 2.0 * np.pi * (f0 * t + 0.5 * rate * t**2)
        phid = 2.0 * np.pi * (f0 + rate * t)
        phidd = np.full_like(t, 2.0 * np.pi * rate)
    elif kind == "log":
        if f0 <= 0.0 or f1 <= 0.0:
            raise ValueError("a logarithmic chirp needs f0 > 0 and f1 > 0")
        lnk = np.log(f1 / f0)
        if abs(lnk) < 1e-12:
            return _phase(t, f0, f1, duration, "linear")
        growth = np.exp(lnk * t / duration)
        phi = 2.0 * np.pi * f0 * duration * (growth - 1.0) / lnk
        phid = 2.0 * np.pi * f0 * growth
        phidd = phid * lnk / duration
    else:
        raise ValueError(f"unknown chirp kind {kind!r}; use 'linear' or 'log'")
    return phi, phid, phidd


def chirp(
    t: np.ndarray,
    f0: float,
    f1: float,
    duration: float,
    amplitude: float = 1.0,
    taper: float = 0.05,
    kind: str = "linear",
    phase: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tapered sine sweep and its analytic first and second derivatives.

    Parameters
    ----------
    t : numpy.ndarray
        Time (s); the sweep runs over ``0 <= t <= duration`` and is zero outside.
    f0, f1 : float
        Start and end frequency (Hz).
    duration : float
        Sweep duration T (s).
    amplitude : float
        Peak amplitude a (units of q; modal coordinates are dimensionless).
    taper : float
        Fraction of ``duration`` of each smooth ramp (see :func:`cosine_taper`).
    kind : {"linear", "log"}
        Frequency law (module docstring).
    phase : float
        Phase offset added to ``phi`` (rad).

    Returns
    -------
    q, q_dot, q_ddot : numpy.ndarray
        The coordinate, its rate (1/s) and acceleration (1/s^2) times the
        units of ``amplitude``.
    """
    t = np.asarray(t, dtype=float)
    tc = np.clip(t, 0.0, duration)
    phi, phid, phidd = _phase(tc, f0, f1, duration, kind)
    phi = phi + phase
    w, wd, wdd = cosine_taper(t, duration, taper)
    s, c = np.sin(phi), np.cos(phi)
    q = amplitude * w * s
    qd = amplitude * (wd * s + w * phid * c)
    qdd = amplitude * (wdd * s + 2.0 * wd * phid * c + w * (phidd * c - phid**2 * s))
    inside = (t >= 0.0) & (t <= duration)
    return q * inside, qd * inside, qdd * inside
