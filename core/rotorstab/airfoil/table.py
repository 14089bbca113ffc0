"""The airfoil table model: cl, cd, cm over +-180 degree and Reynolds number, with compressibility.

A :class:`Polar` holds one or more tables of ``cl, cd, cm`` on a common
angle-of-attack grid covering -180..180 degree, each at one Reynolds number
(read from a file by :mod:`rotorstab.airfoil.file_format`, or sampled from a formula
by :mod:`rotorstab.airfoil.analytic`; :func:`rotorstab.airfoil.load_polar`
gives either).

Interpolation is linear in angle of attack and linear in ``log(Re)`` between
tables (clamped at the extreme tables: no extrapolation in Reynolds number).
The compressibility correction is Prandtl-Glauert (Anderson, *Modern
Compressible Flow*, 2003, eq. 9.36): ``cl`` and ``cm`` are divided by
``beta = sqrt(1 - M^2)`` in attached flow; the factor is blended out over 10
degree past the stall angle of the table, because the linear small-
disturbance theory says nothing about separated flow; ``cd`` is not corrected
(no drag-divergence model, so stay below about M = 0.7).

Sign conventions: ``alpha`` in rad, nose up positive; ``cl`` normal to the
relative wind; ``cd`` along it; ``cm`` about the quarter chord, nose up
positive.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Polar", "prandtl_glauert_factor", "MACH_LIMIT"]

#: Mach number above which the Prandtl-Glauert factor is frozen (it diverges at M = 1).
MACH_LIMIT = 0.9
#: Width (rad) beyond the stall angle over which the compressibility factor fades to 1.
_PG_BLEND = np.radians(10.0)


def prandtl_glauert_factor(mach: np.ndarray | float) -> np.ndarray:
    """``1 / sqrt(1 - M^2)`` with ``M`` clipped to ``[0, MACH_LIMIT]`` (dimensionless)."""
    m = np.clip(np.asarray(mach, dtype=float), 0.0, MACH_LIMIT)
    return 1.0 / np.sqrt(1.0 - m * m)


@dataclass(frozen=True)
class Polar:
    """Airfoil coefficients against angle of attack and Reynolds number.

    Attributes
    ----------
    name : str
        Airfoil name from the file.
    alpha : ndarray (n_alpha,)
        Angle-of-attack grid (rad), increasing, -pi .. pi.
    reynolds : ndarray (n_re,)
        Reynolds numbers of the tables (1), increasing.
    cl, cd, cm : ndarray (n_re, n_alpha)
        Incompressible coefficients (1); ``cm`` about the quarter chord.
    stall_angle : ndarray (n_re,)
        Positive stall angle of each table (rad): the first angle above
        ``alpha0`` where ``cl`` stops increasing (pi/2 if it never does).
        Computed from ``cl`` when not given; a model that knows its stall
        angle (:func:`analytic_polar`) passes it.
    reference_reynolds : float
        Reynolds number at which the scalar properties ``lift_slope`` and
        ``alpha0`` are evaluated.
    metadata : dict
        ``key: value`` header lines of the file (source, notes).
    """

    name: str
    alpha: np.ndarray
    reynolds: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    reference_reynolds: float
    metadata: dict = field(default_factory=dict)
    stall_angle: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.stall_angle is not None:
            given = np.array(self.stall_angle, dtype=float).reshape(-1)
            if given.shape != self.reynolds.shape:
                raise ValueError(f"stall_angle has {given.size} values for {self.reynolds.size} tables")
            object.__setattr__(self, "stall_angle", given)
            return
        stall = []
        for row in self.cl:
            a0 = _zero_lift_angle(self.alpha, row)
            i0 = int(np.searchsorted(self.alpha, a0))
            slope = np.diff(row[i0:])
            down = np.nonzero(slope <= 0.0)[0]
            stall.append(self.alpha[i0 + down[0]] if down.size else np.pi / 2)
        object.__setattr__(self, "stall_angle", np.array(stall))

    # -- evaluation ----------------------------------------------------------
    def _reynolds_weights(self, reynolds: np.ndarray | float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Lower table index and interpolation weight for ``reynolds`` (linear in log Re)."""
        n = self.reynolds.size
        re = np.asarray(self.reference_reynolds if reynolds is None else reynolds, dtype=float)
        if n == 1:
            z = np.zeros(re.shape, dtype=int)
            return z, z, np.zeros(re.shape)
        logre = np.log(np.clip(re, self.reynolds[0], self.reynolds[-1]))
        logtab = np.log(self.reynolds)
        lo = np.clip(np.searchsorted(logtab, logre, side="right") - 1, 0, n - 2)
        w = (logre - logtab[lo]) / (logtab[lo + 1] - logtab[lo])
        return lo, lo + 1, w

    def coefficients(
        self,
        alpha: np.ndarray | float,
        reynolds: np.ndarray | float | None = None,
        mach: np.ndarray | float = 0.0,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Section coefficients at the given conditions.

        Parameters
        ----------
        alpha : array_like
            Angle of attack (rad); wrapped into [-pi, pi).
        reynolds : array_like, optional
            Reynolds number (1) based on chord and relative speed; ``None``
            uses ``reference_reynolds``.
        mach : array_like
            Section Mach number (1) for the Prandtl-Glauert correction.

        Returns
        -------
        cl, cd, cm : ndarray
            Lift, drag and quarter-chord pitching-moment coefficients (1),
            broadcast over the inputs.
        """
        a = np.asarray(alpha, dtype=float)
        a = np.mod(a + np.pi, 2.0 * np.pi) - np.pi
        re = None if reynolds is None else np.asarray(reynolds, dtype=float)
        a, mach_b = np.broadcast_arrays(a, np.asarray(mach, dtype=float))
        if re is not None:
            a, mach_b, re = np.broadcast_arrays(a, mach_b, re)
        lo, hi, w = self._reynolds_weights(re)
        lo, hi, w = (np.broadcast_to(x, a.shape) for x in (lo, hi, w))
        # Index into the common alpha grid once; linear in alpha.
        j = np.clip(np.searchsorted(self.alpha, a, side="right") - 1, 0, self.alpha.size - 2)
        t = (a - self.alpha[j]) / (self.alpha[j + 1] - self.alpha[j])
        out = []
        for table in (self.cl, self.cd, self.cm):
            v_lo = table[lo, j] * (1.0 - t) + table[lo, j + 1] * t
            v_hi = table[hi, j] * (1.0 - t) + table[hi, j + 1] * t
            out.append(v_lo * (1.0 - w) + v_hi * w)
        cl, cd, cm = out
        if np.any(mach_b):
            stall = self.stall_angle[lo] * (1.0 - w) + self.stall_angle[hi] * w
            # Full correction in attached flow, fading linearly to none 10 degree past stall.
            blend = np.clip(1.0 - (np.abs(a) - stall) / _PG_BLEND, 0.0, 1.0)
            factor = 1.0 + (prandtl_glauert_factor(mach_b) - 1.0) * blend
            cl = cl * factor
            cm = cm * factor
        return cl, cd, cm

    # -- scalar properties ---------------------------------------------------
    def alpha0_at(self, reynolds: float | None = None) -> float:
        """Zero-lift angle (rad) at ``reynolds`` (default ``reference_reynolds``)."""
        lo, hi, w = self._reynolds_weights(reynolds)
        row = self.cl[int(lo)] * (1.0 - float(w)) + self.cl[int(hi)] * float(w)
        return _zero_lift_angle(self.alpha, row)

    def lift_slope_at(self, reynolds: float | None = None) -> float:
        """Incompressible lift-curve slope near zero lift (1/rad), +-2 degree about ``alpha0``."""
        a0 = self.alpha0_at(reynolds)
        da = np.radians(2.0)
        cl = self.coefficients(np.array([a0 - da, a0 + da]), reynolds)[0]
        return float((cl[1] - cl[0]) / (2.0 * da))

    @property
    def alpha0(self) -> float:
        """Zero-lift angle of attack (rad) at ``reference_reynolds``."""
        return self.alpha0_at(None)

    @property
    def lift_slope(self) -> float:
        """Incompressible lift-curve slope near zero lift (1/rad) at ``reference_reynolds``."""
        return self.lift_slope_at(None)


def _zero_lift_angle(alpha: np.ndarray, cl: np.ndarray) -> float:
    """The zero crossing of ``cl`` (rising) closest to alpha = 0 (rad)."""
    s = np.sign(cl)
    idx = np.nonzero((s[:-1] <= 0) & (s[1:] > 0))[0]
    if idx.size == 0:
        return 0.0
    i = idx[np.argmin(np.abs(alpha[idx]))]
    if cl[i] == 0.0:
        return float(alpha[i])
    return float(alpha[i] - cl[i] * (alpha[i + 1] - alpha[i]) / (cl[i + 1] - cl[i]))

