"""Periodic hover states of the free wake: the marching to one, and the memos of one plugin instance.

The undeformed blade's state is marched from rest until the revolution-mean
thrust settles (:func:`march_to_periodic`); a deformed blade's state starts
from it.  :class:`SteadyStates` keeps the latest marched states and the
unperturbed twins of the identification runs, as memos of pure functions of
their keys (rotor, polar, condition, options, deformation, time step): a
result never depends on which steps the instance ran before
(tests/core/test_stateless.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from rotorstab.kinematics import SectionMotion
from rotorstab.memo import Memo

from .free_wake_simulation import FreeWakeSimulation
from .reference_run import ReferenceRun
from .wake import WakeState

__all__ = ["SteadyState", "SteadyStates", "PeriodicMarch", "march_to_periodic", "wake_complete", "renewed"]

#: Marched free wakes kept per plugin instance: the undeformed blade's periodic state of the latest
#: rotors and conditions (a worker may take the steps of several cases in turn).
KEEP_MARCHED = 4
#: Twins kept per plugin instance (each holds a wake, and with perturbation_wake: reference the geometry
#: of every step: 20-110 MB for the Sharpe runs).
KEEP_TWINS = 2


@dataclass
class SteadyState:
    """A periodic hover state of a blade deformation: what ``steady()`` returns and ``simulation()`` starts from.

    Attributes
    ----------
    dataset : xarray.Dataset
        The steady dataset (kept in a memo: copied before it is handed out).
    wake : WakeState
        The wake as seen from t = 0 (blade ``b`` at azimuth 2 pi (b+1)/N), inertial frame (m, m^2/s).
    bound_gamma : ndarray (n_blade, n_panel)
        Bound circulation (m^2/s).
    fields : tuple of ndarray
        Revolution-mean force (N/m), moment (N m/m), circulation (m^2/s), angle of attack (rad),
        induced velocity (m/s) and lift coefficient (1) of the reference blade.
    motion : SectionMotion
        The static deformation of the state (all blades, rates zero).
    frozen_reference : tuple of ndarray or None
        The frozen-wake solution at ``motion`` in ``wake`` (made once, when a deformed blade is first
        solved in this wake; a function of this state alone).
    """

    dataset: xr.Dataset
    wake: WakeState
    bound_gamma: np.ndarray
    fields: tuple[np.ndarray, ...]
    motion: SectionMotion
    frozen_reference: tuple[np.ndarray, ...] | None = None


class SteadyStates:
    """The memos of one plugin instance: marched periodic states and unperturbed twins.

    Attributes
    ----------
    marched : Memo of str to SteadyState
        The undeformed blade's marched state, by the key of everything it depends on.
    twins : Memo of (str, float) to ReferenceRun
        The unperturbed twin of the identification runs, by state key and time step (s).
    """

    def __init__(self) -> None:
        self.marched: Memo[str, SteadyState] = Memo(KEEP_MARCHED)
        self.twins: Memo[tuple[str, float], ReferenceRun] = Memo(KEEP_TWINS)


@dataclass(frozen=True)
class PeriodicMarch:
    """The outcome of :func:`march_to_periodic`.

    Attributes
    ----------
    fields : tuple of ndarray
        Force (N/m), moment (N m/m), circulation (m^2/s), angle of attack (rad), induced velocity (m/s)
        and lift coefficient (1), averaged over the last revolutions and the blades.
    converged : bool
        The window-mean thrust settled to ``steady_tolerance`` (with the wake complete and renewed).
    revolutions : float
        Revolutions marched.
    thrust_history : list of float
        Revolution-mean rotor thrust (N) of each revolution.
    """

    fields: tuple[np.ndarray, ...]
    converged: bool
    revolutions: float
    thrust_history: list[float]


def wake_complete(sim: FreeWakeSimulation) -> bool:
    """The kept wake is complete: particles reached the far-wake depth or their age limit (or no closure)."""
    return sim.settings.far_wake_depth is None or sim.wake_reached_depth or sim.particles_aged_out


def renewed(sim: FreeWakeSimulation, since: float) -> bool:
    """Every particle of the kept wake was shed from the blades after the time ``since`` (s)."""
    ages = sim.wake.particle_age
    return ages.size == 0 or sim.time - float(ages.max()) >= since


def march_to_periodic(sim: FreeWakeSimulation, static: SectionMotion, n_blade: int, omega: float, dt: float,
                      min_revs: float, from_rest: bool, o: dict[str, Any]) -> PeriodicMarch:
    """March ``sim`` with the blades held at ``static`` until the revolution-mean thrust settles.

    The marching stops when the mean thrust of the last
    ``steady_average_revolutions`` revolutions differs by less than
    ``steady_tolerance`` (relative) from the mean of the as many before,
    after ``min_revs`` revolutions, with the wake complete and, from rest,
    *renewed*: every particle kept was shed after the wake first became
    complete, so that no vorticity of the build-up is left (in it the
    shed circulation and the wake's descent are not yet the periodic
    state's; at 3 deg the Sharpe rotor's revolution means dipped by 20 to
    40 % and recovered only after the first-shed particles had left, 20 to
    40 revolutions on; docs/llfw.md); or at ``steady_max_revolutions``.
    Window means, not single revolutions: a free wake's revolution means
    scatter by about 1 %, and two of them agreed by chance inside the
    build-up.  ``omega`` (rad/s) and ``dt`` (s) give the steps of a
    revolution; ``from_rest`` marks an impulsive start, whose starting
    vortex is removed with ``steady_remove_starting_vortex``.
    """
    steps_rev = max(int(round(2.0 * np.pi / omega / dt)), 1)
    max_revs = float(o["steady_max_revolutions"])
    geom = sim.geom
    thrust_rev: list[float] = []
    rev_means: list[list[np.ndarray]] = []
    window = max(int(o["steady_average_revolutions"]), 1)
    acc = None
    step = 0
    converged = False
    complete_time = None  # when the kept wake first became complete
    while True:
        step += 1
        res = sim.step(static, dt)
        if step == 1 and from_rest and o["steady_remove_starting_vortex"]:
            # Kelvin's starting vortex of the impulsive start is an artefact for the periodic
            # state: it drifts down only slowly and its particles live for the particle age.
            sim.wake.gamma_converted = sim.wake.gamma[:, -1].copy()
        snap = [res.force, res.moment, res.gamma, res.alpha, res.induced, res.cl]
        if acc is None or (step - 1) % steps_rev == 0:
            acc = snap
        else:
            acc = [a + b for a, b in zip(acc, snap, strict=True)]
        if step % steps_rev == 0:
            mean = [a / steps_rev for a in acc]
            rev_means.append(mean)
            thrust_rev.append(float(n_blade * np.mean(mean[0][..., 2] @ geom.width)))
            revs = step / steps_rev
            if complete_time is None and wake_complete(sim):
                complete_time = sim.time
            if len(thrust_rev) >= 2 * window and revs >= min_revs and complete_time is not None and (
                    not from_rest or renewed(sim, complete_time)):
                last, before = np.mean(thrust_rev[-window:]), np.mean(thrust_rev[-2 * window:-window])
                if abs(last - before) <= float(o["steady_tolerance"]) * max(abs(last), 1e-12):
                    converged = True
                    break
            if revs >= max_revs:
                break
    last = rev_means[-window:]
    mean = [sum(parts) / len(last) for parts in zip(*last, strict=True)]
    fields = tuple(a.mean(axis=0) for a in mean)
    return PeriodicMarch(fields=fields, converged=converged, revolutions=float(step / steps_rev),
                         thrust_history=thrust_rev)
