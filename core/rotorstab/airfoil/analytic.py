"""Analytic airfoils (``docs/airfoil.md``, "Analytic airfoil"): a polar from formulas instead of a file.

Linear lift, constant drag and moment, optionally a flat-plate post-stall
range, sampled into an ordinary one-table :class:`~rotorstab.airfoil.table.Polar`
so that every consumer of tables works unchanged;
:func:`rotorstab.airfoil.load_polar` accepts the parameters as a mapping
(the ``airfoil:`` mapping of a rotor file).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from rotorstab.airfoil.table import Polar

__all__ = ["analytic_polar", "analytic_key", "ANALYTIC_STEP_DEG", "ANALYTIC_STALL_BLEND_DEG", "ANALYTIC_REYNOLDS"]

#: Angle step (degree) of the table an analytic polar is sampled on, uniform in ``alpha - alpha0``.
ANALYTIC_STEP_DEG = 0.1
#: Width (degree) past the stall angle over which an analytic polar's lift and drag go over to the flat plate.
ANALYTIC_STALL_BLEND_DEG = 10.0
#: Reynolds number of the single table of an analytic polar (the model does not depend on it).
ANALYTIC_REYNOLDS = 1e6
_ANALYTIC_REQUIRED = ("lift_slope", "cd0")
_ANALYTIC_OPTIONAL = ("cm0", "alpha0", "stall_angle", "name")


def _wrap_deg(angle: np.ndarray) -> np.ndarray:
    """Angles (degree) wrapped into [-180, 180)."""
    return np.mod(angle + 180.0, 360.0) - 180.0


def _checked(lift_slope: float, cd0: float, cm0: float, alpha0: float,
             stall_angle: float | None) -> tuple[float, float, float, float, float | None]:
    """The parameters of :func:`analytic_polar` as floats, after checking their ranges (raises ValueError)."""
    k, c_d0, c_m0, a0_deg = (float(v) for v in (lift_slope, cd0, cm0, alpha0))
    if not np.isfinite(k) or k <= 0.0:
        raise ValueError(f"lift_slope must be > 0 (1/rad), got {lift_slope!r}")
    if not np.isfinite(c_d0) or c_d0 < 0.0:
        raise ValueError(f"cd0 must be >= 0, got {cd0!r}")
    if not np.isfinite(c_m0):
        raise ValueError(f"cm0 must be finite, got {cm0!r}")
    if not -90.0 < a0_deg < 90.0:
        raise ValueError(f"alpha0 must be within (-90, 90) degree, got {alpha0!r}")
    s_deg = None if stall_angle is None else float(stall_angle)
    if s_deg is not None and not 0.0 < s_deg < 90.0:
        raise ValueError(f"stall_angle must be within (0, 90) degree, got {stall_angle!r}")
    return k, c_d0, c_m0, a0_deg, s_deg


def _nodes(a0_deg: float, s_deg: float | None) -> np.ndarray:
    """The angles (degree, increasing, -180..180) an analytic polar is sampled at.

    Uniform in ``a = alpha - alpha0`` (integer multiples of the step, so
    ``a`` = 45, 90 degree are nodes exactly), plus the breakpoints of the
    stall model: linear interpolation is then exact wherever the model is
    linear.
    """
    n = int(round(180.0 / ANALYTIC_STEP_DEG))
    a_deg = np.arange(-n, n + 1) * 180.0 / n  # (i 180) / n: correctly rounded, 45.0 exactly
    if s_deg is not None:
        breaks = np.array([s_deg, s_deg + ANALYTIC_STALL_BLEND_DEG])
        breaks = np.concatenate([-breaks, breaks])
        # Drop grid nodes next to a breakpoint: a sliver interval would only add round-off.
        near = np.min(np.abs(a_deg[:, None] - breaks[None, :]), axis=1) < 1e-6
        a_deg = np.concatenate([a_deg[~near], breaks])
    alpha_deg = _wrap_deg(a0_deg + a_deg)
    # The table edges are given exactly; nodes within 1e-6 degree of them (a = +-180 after the shift) go.
    alpha_deg = alpha_deg[(alpha_deg > -180.0 + 1e-6) & (alpha_deg < 180.0 - 1e-6)]
    return np.unique(np.concatenate([[-180.0, 180.0], alpha_deg]))


def analytic_polar(
    lift_slope: float,
    cd0: float,
    cm0: float = 0.0,
    alpha0: float = 0.0,
    stall_angle: float | None = None,
    name: str = "analytic",
) -> Polar:
    """A polar from formulas instead of a file: linear lift, optional flat-plate post-stall (``docs/airfoil.md``).

    With ``a = alpha - alpha0`` and ``s = stall_angle``: ``cl = lift_slope a``,
    ``cd = cd0``, ``cm = cm0`` while ``|a| <= s``; flat plate
    ``cl = 2 sin a cos a``, ``cd = cd0 + 2 sin^2 a`` (Hoerner 1965; the leading
    terms of Viterna & Corrigan 1982 with ``cd_max = 2``) for
    ``|a| >= s + ANALYTIC_STALL_BLEND_DEG``, the differences at ``s`` fading
    linearly to zero in between so ``cl`` and ``cd`` are continuous; ``cm =
    cm0`` at every angle.  Without ``stall_angle`` the lift is linear over the
    whole table, ``cl = lift_slope (alpha - alpha0)`` for ``alpha`` in
    [-180, 180) degree (an analytic model for verification, not an airfoil).

    The result is an ordinary one-table :class:`Polar` sampled every
    ``ANALYTIC_STEP_DEG`` in ``a`` with the breakpoints ``a = +-s`` and
    ``+-(s + ANALYTIC_STALL_BLEND_DEG)`` as nodes, so its linear interpolation
    reproduces the linear lift exactly (to round-off) in the attached range.

    Parameters
    ----------
    lift_slope : float
        Lift-curve slope (1/rad), > 0.
    cd0 : float
        Drag coefficient (1), >= 0.
    cm0 : float
        Quarter-chord pitching-moment coefficient (1), nose up positive.
    alpha0 : float
        Zero-lift angle of attack (degree), within (-90, 90) (so that
        :attr:`Polar.alpha0`, the rising zero of ``cl`` nearest 0, finds it and
        not the flat plate's zero at ``alpha0 - 180``).
    stall_angle : float, optional
        Stall angle relative to ``alpha0`` (degree), within (0, 90); ``None``
        for no stall.
    name : str
        Label of the polar.

    Returns
    -------
    Polar
        One table at ``ANALYTIC_REYNOLDS``; ``stall_angle`` is ``alpha0 + s``
        (rad), or pi without stall, so the Prandtl-Glauert factor of
        :meth:`Polar.coefficients` applies at every angle of the table.

    Raises
    ------
    ValueError
        For a parameter outside the ranges above.
    """
    k, c_d0, c_m0, a0_deg, s_deg = _checked(lift_slope, cd0, cm0, alpha0, stall_angle)
    alpha_deg = _nodes(a0_deg, s_deg)
    alpha = np.radians(alpha_deg)
    alpha0_rad = np.radians(a0_deg)
    cd = np.full(alpha.shape, c_d0)
    cm = np.full(alpha.shape, c_m0)
    if s_deg is None:
        # Linear in the table's own angle (no wrap about alpha0): the only jump is at +-180 degree, where the
        # table wraps anyway.
        cl = k * (alpha - alpha0_rad)
        stall = np.pi  # |alpha| <= pi: Polar.coefficients treats every angle as attached
    else:
        a = np.radians(_wrap_deg(alpha_deg - a0_deg))
        cl, cd = _stall_model(a, k, c_d0, np.radians(s_deg), np.radians(ANALYTIC_STALL_BLEND_DEG))
        stall = alpha0_rad + np.radians(s_deg)
    metadata = {
        "airfoil": str(name),
        "source": "analytic model, docs/airfoil.md",
        "lift_slope": repr(k),
        "cd0": repr(c_d0),
        "cm0": repr(c_m0),
        "alpha0": repr(a0_deg),
        "stall_angle": "none" if s_deg is None else repr(s_deg),
    }
    return Polar(
        name=str(name),
        alpha=alpha,
        reynolds=np.array([ANALYTIC_REYNOLDS]),
        cl=cl[None, :],
        cd=cd[None, :],
        cm=cm[None, :],
        reference_reynolds=ANALYTIC_REYNOLDS,
        metadata=metadata,
        stall_angle=np.array([stall]),
    )


def _stall_model(a: np.ndarray, k: float, cd0: float, stall: float, blend: float) -> tuple[np.ndarray, np.ndarray]:
    """``(cl, cd)`` (1) of the analytic polar with stall at ``a = alpha - alpha0`` (rad, in [-pi, pi)).

    ``stall`` and ``blend`` in rad; the formulas are in ``docs/airfoil.md``.
    """
    plate_cl = 2.0 * np.sin(a) * np.cos(a)
    plate_cd = cd0 + 2.0 * np.sin(a) ** 2
    # Weight of the attached-flow values at the stall angle: 1 at |a| = stall, 0 from stall + blend on.
    w = np.clip((stall + blend - np.abs(a)) / blend, 0.0, 1.0)
    jump_cl = k * stall - 2.0 * np.sin(stall) * np.cos(stall)
    jump_cd = -2.0 * np.sin(stall) ** 2
    cl = plate_cl + np.sign(a) * w * jump_cl
    cd = plate_cd + w * jump_cd
    attached = np.abs(a) <= stall
    cl = np.where(attached, k * a, cl)
    cd = np.where(attached, cd0, cd)
    return cl, cd


def analytic_key(spec: Mapping[str, Any]) -> tuple[tuple[str, Any], ...]:
    """The parameters of an ``airfoil:`` mapping as a hashable, normalized key (of the loader's memo).

    Raises
    ------
    ValueError
        For unknown or missing keys.
    """
    unknown = sorted(set(spec) - set(_ANALYTIC_REQUIRED) - set(_ANALYTIC_OPTIONAL))
    if unknown:
        raise ValueError(f"analytic airfoil: unknown key(s) {unknown}; "
                         f"allowed: {list(_ANALYTIC_REQUIRED + _ANALYTIC_OPTIONAL)}")
    missing = [key for key in _ANALYTIC_REQUIRED if key not in spec]
    if missing:
        raise ValueError(f"analytic airfoil: missing required key(s) {missing}")
    # Numbers as float, so {cd0: 0} and {cd0: 0.0} share one cache entry.
    items = [(key, str(v) if key == "name" else (None if v is None else float(v))) for key, v in spec.items()]
    return tuple(sorted(items))
