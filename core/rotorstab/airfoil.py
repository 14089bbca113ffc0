"""Airfoil polars: table-driven cl, cd, cm over +-180 degree, Reynolds and Mach dependence.

A polar file (format in ``docs/airfoil.md``) holds one or more tables of
``alpha (degree), cl, cd, cm`` covering -180..180 degree, each at one
Reynolds number.  :func:`load_polar` resolves a bare name (``"naca0012"``) to
a file shipped in :mod:`rotorstab.data` and anything else to a path;
:func:`resolve_airfoil` makes the path of a rotor file's ``airfoil:``
absolute against the folder of that rotor file, so that a study does not
depend on the directory it is run from.

Interpolation is linear in angle of attack and linear in ``log(Re)`` between
tables (clamped at the extreme tables: no extrapolation in Reynolds number).
The compressibility correction is Prandtl-Glauert (Anderson, *Modern
Compressible Flow*, 2003, eq. 9.36): ``cl`` and ``cm`` are divided by
``beta = sqrt(1 - M^2)`` in attached flow; the factor is blended out over 10
degree past the stall angle of the table, because the linear small-
disturbance theory says nothing about separated flow; ``cd`` is not corrected
(no drag-divergence model, so stay below about M = 0.7).

Instead of a file, :func:`analytic_polar` builds a polar from a formula
(linear lift, constant drag and moment, optionally a flat-plate post-stall
range; ``docs/airfoil.md``), sampled into an ordinary :class:`Polar` so that
every consumer of tables works unchanged; :func:`load_polar` accepts its
parameters as a mapping (the ``airfoil:`` mapping of a rotor file).

Sign conventions: ``alpha`` in rad, nose up positive; ``cl`` normal to the
relative wind; ``cd`` along it; ``cm`` about the quarter chord, nose up
positive.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Polar", "analytic_polar", "load_polar", "parse_polar", "prandtl_glauert_factor", "resolve_airfoil"]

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


def parse_polar(text: str, name: str = "airfoil") -> Polar:
    """Parse the text of a polar file (format in ``docs/airfoil.md``).

    Raises
    ------
    ValueError
        With the line number, for malformed lines, missing columns, tables not
        covering -180..180 degree, or non-increasing angles.
    """
    metadata: dict[str, str] = {}
    tables: list[tuple[float, list[list[float]]]] = []
    current: list[list[float]] | None = None
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if ":" in line:
            key, value = (s.strip() for s in line.split(":", 1))
            key = key.lower()
            if key == "reynolds":
                try:
                    re = float(value)
                except ValueError:
                    raise ValueError(f"line {lineno}: bad Reynolds number {value!r}") from None
                current = []
                tables.append((re, current))
            else:
                metadata[key] = value
            continue
        try:
            row = [float(x) for x in line.replace(",", " ").split()]
        except ValueError:
            raise ValueError(f"line {lineno}: expected 'alpha_deg cl cd cm', got {raw!r}") from None
        if len(row) != 4:
            raise ValueError(f"line {lineno}: expected 4 columns (alpha_deg cl cd cm), got {len(row)}")
        if current is None:  # a file with a single table and no 'reynolds:' line
            current = []
            tables.append((float(metadata.get("default_reynolds", 1e6)), current))
        current.append(row)
    if not tables:
        raise ValueError("polar file has no table")
    tables.sort(key=lambda t: t[0])
    grids = []
    for re, rows in tables:
        arr = np.array(rows)
        if arr.shape[0] < 2:
            raise ValueError(f"table at Re={re:g} has fewer than 2 rows")
        if np.any(np.diff(arr[:, 0]) <= 0):
            raise ValueError(f"table at Re={re:g}: angles must increase strictly")
        if arr[0, 0] > -180.0 + 1e-9 or arr[-1, 0] < 180.0 - 1e-9:
            raise ValueError(f"table at Re={re:g} must cover -180..180 degree, has {arr[0, 0]}..{arr[-1, 0]}")
        grids.append(arr)
    alpha_deg = np.unique(np.concatenate([g[:, 0] for g in grids]))
    alpha_deg = alpha_deg[(alpha_deg >= -180.0) & (alpha_deg <= 180.0)]
    # Resampling onto the union grid keeps each piecewise-linear table exactly.
    coef = np.array([[np.interp(alpha_deg, g[:, 0], g[:, k]) for g in grids] for k in (1, 2, 3)])
    reynolds = np.array([t[0] for t in tables])
    if np.any(np.diff(reynolds) <= 0):
        raise ValueError("two tables share one Reynolds number")
    ref = float(metadata.get("reference_reynolds", reynolds[len(reynolds) // 2]))
    return Polar(
        name=metadata.get("airfoil", name),
        alpha=np.radians(alpha_deg),
        reynolds=reynolds,
        cl=coef[0],
        cd=coef[1],
        cm=coef[2],
        reference_reynolds=ref,
        metadata=metadata,
    )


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

    # Nodes uniform in a = alpha - alpha0 (integer multiples of the step, so a = 45, 90 degree are nodes exactly),
    # plus the breakpoints of the stall model: linear interpolation is then exact wherever the model is linear.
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
    alpha_deg = np.unique(np.concatenate([[-180.0, 180.0], alpha_deg]))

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


def _analytic_key(spec: Mapping[str, Any]) -> tuple[tuple[str, Any], ...]:
    """The parameters of an ``airfoil:`` mapping as a hashable, normalized cache key.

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


@lru_cache(maxsize=32)
def _analytic_cached(key: tuple[tuple[str, Any], ...]) -> Polar:
    return analytic_polar(**dict(key))


def _load_cached(path: str) -> Polar:
    """The parsed polar of a file, memoised by the file's *contents* (an edited file is parsed again).

    Keyed by path alone, a process (a notebook, an in-process run) kept the table it read first while
    the cache key of the study, which holds the file's contents, already said the polar had changed.
    """
    p = Path(path)
    text = p.read_text()
    return _parse_cached(text, p.stem)


@lru_cache(maxsize=32)
def _parse_cached(text: str, name: str) -> Polar:
    return parse_polar(text, name=name)


def _shipped_names() -> list[str]:
    return sorted(p.name[:-4] for p in resources.files("rotorstab.data").iterdir() if p.name.endswith(".dat"))


def resolve_airfoil(spec: str | Mapping[str, Any], base: str | Path) -> str | Mapping[str, Any]:
    """The ``airfoil:`` of a rotor definition with a relative polar path made absolute against ``base``.

    The precedence is that of :func:`load_polar`: an existing file first,
    then a shipped name; but a relative path is taken relative to ``base``
    (the folder of the rotor file, or of the workflow for an inline rotor),
    never to the working directory.

    Parameters
    ----------
    spec : str or mapping
        The ``airfoil:`` value as read; a mapping (analytic airfoil) is returned as is.
    base : str or Path
        The folder relative paths are resolved against.

    Returns
    -------
    str or mapping
        The absolute path of the polar file, the shipped name, or ``spec`` itself.

    Raises
    ------
    FileNotFoundError
        When the string is neither a file (relative to ``base``) nor a shipped polar.
    """
    if isinstance(spec, Mapping):
        return spec
    text = str(spec)
    candidate = Path(base) / Path(text).expanduser()  # an absolute path stays as it is
    if candidate.is_file():
        return str(candidate.resolve())
    if resources.files("rotorstab.data").joinpath(f"{text.lower()}.dat").is_file():
        return text
    raise FileNotFoundError(f"'{text}' is neither a polar file (looked for {candidate.resolve()}) nor a shipped "
                            f"airfoil ({', '.join(_shipped_names())})")


def load_polar(name_or_path: str | Mapping[str, Any]) -> Polar:
    """Load a polar by shipped name (``"naca0012"``), by file path, or build an analytic one.

    A name without a directory part or suffix is looked up as
    ``<name>.dat`` in :mod:`rotorstab.data`; any other string is a path.  A
    mapping holds the parameters of :func:`analytic_polar` (the ``airfoil:``
    mapping of a rotor file: ``lift_slope``, ``cd0``, optional ``cm0``,
    ``alpha0``, ``stall_angle``, ``name``).  Results are cached: equal inputs
    give the same :class:`Polar` object.

    Raises
    ------
    FileNotFoundError
        Naming the shipped airfoils when a string resolves to neither.
    ValueError
        For a mapping with unknown, missing or out-of-range parameters.
    """
    if isinstance(name_or_path, Mapping):
        return _analytic_cached(_analytic_key(name_or_path))
    text = str(name_or_path)
    candidate = Path(text).expanduser()
    if candidate.is_file():
        return _load_cached(str(candidate.resolve()))
    data_dir = resources.files("rotorstab.data")
    shipped = data_dir.joinpath(f"{text.lower()}.dat")
    if shipped.is_file():
        return _load_cached(str(shipped))
    raise FileNotFoundError(f"airfoil {text!r} is neither a file nor a shipped polar (shipped: {_shipped_names()})")
