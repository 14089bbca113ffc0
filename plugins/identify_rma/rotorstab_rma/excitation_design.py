"""Excitation design of the identification runs (time histories of q, q_dot, q_ddot).

Runs (each a prescribed motion of the multiblade modal coordinates about the trim):

* ``"fit"``, chirp excitation: one run per coordinate, only that coordinate
  moves (a tapered chirp, :mod:`rotorstab_rma.chirp`); H column ``j`` comes
  from run ``j``.
* ``"fit"``, multisine excitation: a single run in which every coordinate
  moves with a periodic multisine on its own interleaved set of frequency
  lines (line ``k`` of the band belongs to coordinate ``k mod n``), so the
  inputs are orthogonal and one run identifies every column.
* ``"linearity"`` (optional): the chirp runs repeated at ``ratio`` times the
  amplitude; H from both amplitudes gives the linearity check.
* ``"validation"``: one run with every coordinate moving at once, a
  random-phase multisine in a band different from the fit band (an input not
  used in the fit, paper Fig. 7).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .chirp import chirp, cosine_taper
from .multisine import multisine, schroeder_phases

__all__ = ["Run", "design_runs", "zipper_lines"]


@dataclass
class Run:
    purpose: str
    excited: str
    amplitude: float
    q: np.ndarray
    q_dot: np.ndarray
    q_ddot: np.ndarray
    info: dict = field(default_factory=dict)


def zipper_lines(n_coord: int, period: float, f_min: float, f_max: float) -> list[np.ndarray]:
    """DFT bins (of one period, ``period`` s) of each coordinate of the interleaved multisine."""
    k0 = max(1, int(np.ceil(f_min * period - 1e-9)))
    k1 = int(np.floor(f_max * period + 1e-9))
    bins = np.arange(k0, k1 + 1)
    return [bins[j::n_coord] for j in range(n_coord)]


def design_runs(coordinates: list[str], time: np.ndarray, opts: dict) -> list[Run]:
    """The runs of an identification (see the module docstring).

    Parameters
    ----------
    coordinates : list of str
        Multiblade modal coordinates.
    time : numpy.ndarray
        Common time axis (s), starting at 0.
    opts : dict
        The identifier options (``rotorstab_rma.identifier.OPTIONS_SCHEMA``).

    Returns
    -------
    list of Run
    """
    n = len(coordinates)
    n_t = time.size
    amp = float(opts["amplitude"])
    f0, f1 = float(opts["frequency_min"]), float(opts["frequency_max"])
    dur = float(opts["duration"])
    runs: list[Run] = []

    def single(j: int, a: float, purpose: str) -> Run:
        q = np.zeros((n_t, n))
        qd = np.zeros((n_t, n))
        qdd = np.zeros((n_t, n))
        q[:, j], qd[:, j], qdd[:, j] = chirp(time, f0, f1, dur, a, opts["taper"], opts["chirp_kind"])
        return Run(purpose, coordinates[j], a, q, qd, qdd)

    if opts["excitation"] == "chirp":
        runs += [single(j, amp, "fit") for j in range(n)]
    else:
        period = float(opts["segment_duration"])
        lines = zipper_lines(n, period, f0, f1)
        q = np.zeros((n_t, n))
        qd = np.zeros((n_t, n))
        qdd = np.zeros((n_t, n))
        # a smooth ramp over the first period (discarded in the analysis) starts from the trim
        span = 2.0 * time[-1] + 2.0 * period
        ramp, ramp_d, ramp_dd = cosine_taper(time, span, period / span)
        for j in range(n):
            fj = lines[j] / period
            ph = schroeder_phases(fj.size) + 2.0 * np.pi * j / max(n, 1)
            qj, qdj, qddj = multisine(time, fj, ph, time[-1] + 1.0, amp, taper=0.0)
            q[:, j] = ramp * qj
            qd[:, j] = ramp_d * qj + ramp * qdj
            qdd[:, j] = ramp_dd * qj + 2.0 * ramp_d * qdj + ramp * qddj
        runs.append(Run("fit", "all", amp, q, qd, qdd, {"lines": lines, "period": period}))
    if opts["linearity_check"]:
        ratio = float(opts["linearity_amplitude_ratio"])
        runs += [single(j, amp * ratio, "linearity") for j in range(n)]
    if opts["validation"]:
        rng = np.random.default_rng(int(opts["seed"]))
        # the validation band stays inside the excited band: the RMA is not asked to extrapolate
        fv0 = max(float(opts["validation_frequency_min"]), f0)
        fv1 = min(float(opts["validation_frequency_max"]), f1)
        n_lines = int(opts["validation_lines"])
        q = np.zeros((n_t, n))
        qd = np.zeros((n_t, n))
        qdd = np.zeros((n_t, n))
        for j in range(n):
            fj = np.sort(rng.uniform(fv0, fv1, n_lines))
            ph = rng.uniform(0.0, 2.0 * np.pi, n_lines)
            q[:, j], qd[:, j], qdd[:, j] = multisine(time, fj, ph, min(dur, time[-1]), amp, opts["taper"])
        runs.append(Run("validation", "all", amp, q, qd, qdd))
    return runs
