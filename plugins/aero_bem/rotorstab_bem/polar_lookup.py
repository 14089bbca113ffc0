"""Compiled airfoil-table lookup, the same interpolation as ``rotorstab.airfoil.Polar``.

The time-marching kernel cannot call Python objects, so the polar is
unpacked once into plain arrays (:func:`polar_arrays`) and looked up with
:func:`coefficients` (linear in alpha, linear in log Re and clamped, and the
Prandtl-Glauert factor faded out past stall, exactly as
:meth:`rotorstab.airfoil.Polar.coefficients`; a test checks they agree).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from rotorstab.airfoil import MACH_LIMIT, Polar

__all__ = ["PolarArrays", "polar_arrays", "coefficients"]

#: Width (rad) past stall over which the Prandtl-Glauert factor fades (as in rotorstab.airfoil).
PG_BLEND = math.radians(10.0)
MACH_LIMIT_ = float(MACH_LIMIT)


class PolarArrays(NamedTuple):
    alpha: np.ndarray  # (n_alpha,) rad
    log_reynolds: np.ndarray  # (n_re,)
    cl: np.ndarray  # (n_re, n_alpha)
    cd: np.ndarray
    cm: np.ndarray
    stall: np.ndarray  # (n_re,) rad


def polar_arrays(polar: Polar) -> PolarArrays:
    """The polar as contiguous float arrays for :func:`coefficients`."""
    return PolarArrays(
        np.ascontiguousarray(polar.alpha, dtype=float),
        np.ascontiguousarray(np.log(polar.reynolds), dtype=float),
        np.ascontiguousarray(polar.cl, dtype=float),
        np.ascontiguousarray(polar.cd, dtype=float),
        np.ascontiguousarray(polar.cm, dtype=float),
        np.ascontiguousarray(polar.stall_angle, dtype=float),
    )


@numba.njit(cache=True, fastmath=False)
def coefficients(alpha, reynolds, mach, p_alpha, p_logre, p_cl, p_cd, p_cm, p_stall):
    """``(cl, cd, cm)`` (1) at one angle of attack (rad), Reynolds number and Mach number."""
    a = (alpha + math.pi) % (2.0 * math.pi) - math.pi
    n_a = p_alpha.size
    j = np.searchsorted(p_alpha, a, side="right") - 1
    if j < 0:
        j = 0
    elif j > n_a - 2:
        j = n_a - 2
    t = (a - p_alpha[j]) / (p_alpha[j + 1] - p_alpha[j])
    n_re = p_logre.size
    if n_re == 1:
        lo = 0
        hi = 0
        w = 0.0
    else:
        lr = math.log(max(reynolds, 1e-300))
        if lr < p_logre[0]:
            lr = p_logre[0]
        elif lr > p_logre[n_re - 1]:
            lr = p_logre[n_re - 1]
        lo = np.searchsorted(p_logre, lr, side="right") - 1
        if lo < 0:
            lo = 0
        elif lo > n_re - 2:
            lo = n_re - 2
        hi = lo + 1
        w = (lr - p_logre[lo]) / (p_logre[hi] - p_logre[lo])
    cl = ((p_cl[lo, j] * (1.0 - t) + p_cl[lo, j + 1] * t) * (1.0 - w)
          + (p_cl[hi, j] * (1.0 - t) + p_cl[hi, j + 1] * t) * w)
    cd = ((p_cd[lo, j] * (1.0 - t) + p_cd[lo, j + 1] * t) * (1.0 - w)
          + (p_cd[hi, j] * (1.0 - t) + p_cd[hi, j + 1] * t) * w)
    cm = ((p_cm[lo, j] * (1.0 - t) + p_cm[lo, j + 1] * t) * (1.0 - w)
          + (p_cm[hi, j] * (1.0 - t) + p_cm[hi, j + 1] * t) * w)
    if mach != 0.0:
        stall = p_stall[lo] * (1.0 - w) + p_stall[hi] * w
        blend = 1.0 - (abs(a) - stall) / PG_BLEND
        if blend > 1.0:
            blend = 1.0
        elif blend < 0.0:
            blend = 0.0
        m = min(max(mach, 0.0), MACH_LIMIT_)
        factor = 1.0 + (1.0 / math.sqrt(1.0 - m * m) - 1.0) * blend
        cl *= factor
        cm *= factor
    return cl, cd, cm

