"""Rotations as rotation vectors: exponential, logarithm and the left Jacobian, batched.

A rotation vector ``phi`` (rad) stands for the rotation ``exp([phi]x)`` by
``|phi|`` about ``phi / |phi|`` (Rodrigues' formula).  Its time derivative
is not the angular velocity: ``d/dt exp([phi]x) = [omega]x exp([phi]x)`` with

    omega = J(phi) phi_dot,
    J(phi) = I + (1 - cos t)/t^2 [phi]x + (t - sin t)/t^3 [phi]x^2,   t = |phi|,

the left Jacobian of SO(3) (Bullo & Murray 1995; Bauchau 2011, *Flexible
Multibody Dynamics*, eq. 13.98), and a small spin ``dw`` applied to
``exp([phi]x)`` changes the rotation vector by ``J(phi)^-1 dw``.  Every
function takes arrays with the vector (or matrix) in the last axis (axes).
"""

from __future__ import annotations

import numpy as np

__all__ = ["skew", "exp", "log", "left_jacobian", "left_jacobian_inverse"]

#: Below this angle squared (rad^2) the series forms replace the trigonometric ones (error < 1e-16).
_SMALL = 1e-8


def skew(w: np.ndarray) -> np.ndarray:
    """Cross-product matrices ``[w]x`` with ``[w]x v = w x v``, shape ``w.shape + (3,)``."""
    w = np.asarray(w, dtype=float)
    s = np.zeros(w.shape[:-1] + (3, 3))
    s[..., 0, 1], s[..., 0, 2] = -w[..., 2], w[..., 1]
    s[..., 1, 0], s[..., 1, 2] = w[..., 2], -w[..., 0]
    s[..., 2, 0], s[..., 2, 1] = -w[..., 1], w[..., 0]
    return s


def _coefficients(w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``sin t / t``, ``(1 - cos t) / t^2``, ``(t - sin t) / t^3`` and ``t^2``, each ``(..., 1, 1)``."""
    t2 = np.sum(w * w, axis=-1)[..., None, None]
    small = t2 < _SMALL
    t = np.sqrt(np.where(small, 1.0, t2))
    a = np.where(small, 1.0 - t2 / 6.0, np.sin(t) / t)
    b = np.where(small, 0.5 - t2 / 24.0, (1.0 - np.cos(t)) / t**2)
    c = np.where(small, 1.0 / 6.0 - t2 / 120.0, (t - np.sin(t)) / t**3)
    return a, b, c, t2


def exp(w: np.ndarray) -> np.ndarray:
    """Rotation matrices ``exp([w]x)`` (Rodrigues' formula)."""
    w = np.asarray(w, dtype=float)
    a, b, _, _ = _coefficients(w)
    k = skew(w)
    return np.eye(3) + a * k + b * (k @ k)


def log(r: np.ndarray) -> np.ndarray:
    """Rotation vectors of rotation matrices with angles below pi.

    The angle is ``atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2)``, which keeps
    full relative precision for small rotations (``arccos`` would not).
    """
    r = np.asarray(r, dtype=float)
    v = 0.5 * np.stack([r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]], -1)
    s = np.linalg.norm(v, axis=-1)
    c = 0.5 * (np.trace(r, axis1=-2, axis2=-1) - 1.0)
    th = np.arctan2(s, c)
    small = s < 1e-8
    factor = np.where(small, 1.0 + th**2 / 6.0, th / np.where(small, 1.0, s))
    return v * factor[..., None]


def left_jacobian(w: np.ndarray) -> np.ndarray:
    """``J(w)``: the angular velocity of ``exp([w]x)`` is ``J(w) dw/dt``."""
    w = np.asarray(w, dtype=float)
    _, b, c, _ = _coefficients(w)
    k = skew(w)
    return np.eye(3) + b * k + c * (k @ k)


def left_jacobian_inverse(w: np.ndarray) -> np.ndarray:
    """``J(w)^-1 = I - [w]x / 2 + (1/t^2 - (1 + cos t) / (2 t sin t)) [w]x^2`` (angles below pi)."""
    w = np.asarray(w, dtype=float)
    a, b, _, t2 = _coefficients(w)
    small = t2 < _SMALL
    # 1/t^2 - (1 + cos t)/(2 t sin t) = (1 - a / (2 b)) / t^2, series 1/12 + t^2/720
    d = np.where(small, 1.0 / 12.0 + t2 / 720.0, (1.0 - a / (2.0 * b)) / np.where(small, 1.0, t2))
    k = skew(w)
    return np.eye(3) - 0.5 * k + d * (k @ k)
