"""Reference subtraction: a perturbed free-wake run minus its unperturbed twin.

A free wake marched from a cached periodic state keeps moving aperiodically
(the wake scatters by about 1 % from revolution to revolution).  The loads an
identification records are therefore taken as ``steady + (perturbed − twin)``,
where the twin marches from the same wake with the blades held at the steady
deformation: the wake's own drift cancels and only the response to the motion
remains.

Every run of an identification starts from the same wake and marches at the
same times, so the twin is the same for all of them: :class:`ReferenceRun`
marches it once and replays its loads (bit for bit what a private twin would
give, since the marching is deterministic), which nearly halves the cost of
an identification.  A replay needs the very same times; at any other time a
caller gets a twin of its own, so a result never depends on which run marched
the shared twin first.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np

from rotorstab.kinematics import SectionLoads, SectionMotion

from .free_wake_simulation import FreeWakeSimulation, RecordedStep

__all__ = ["ReferenceRun", "TwinSimulation"]


class ReferenceRun:
    """The unperturbed twin, marched once and replayed.

    Parameters
    ----------
    sim : FreeWakeSimulation
        A simulation started from the reference wake with the blades at ``static``.
    static : SectionMotion
        The steady deformation (all rates zero).
    record_geometry : bool
        Keep the wake geometry of every step, for perturbed runs that follow it
        (``perturbation_wake: reference``; about 20-100 kB a step).
    """

    def __init__(self, sim: FreeWakeSimulation, static: SectionMotion, record_geometry: bool = False) -> None:
        self.sim = sim
        self.static = static
        self.times: list[float] = []
        self.loads: list[SectionLoads] = []
        # runs on several threads of one worker may share the twin: one marches it at a time
        self._lock = threading.Lock()
        if record_geometry:
            sim.record_geometry = []

    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k != "_lock"}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._lock = threading.Lock()

    def geometry(self, index: int) -> RecordedStep:
        """Wake geometry of step ``index``."""
        return self.sim.record_geometry[index]

    def loads_at(self, index: int, time: float) -> SectionLoads | None:
        """Loads of step ``index`` (0-based) at ``time`` (s); None if this run stepped at other times.

        The times must be equal, not close: a twin marched at a time 1 ulp
        off gives other loads, and which caller marched first would show.
        """
        with self._lock:
            if index == len(self.loads):
                self.loads.append(self.sim.advance(time, self.static))
                self.times.append(float(time))
            elif index > len(self.loads) or self.times[index] != float(time):
                return None
            return self.loads[index]


class TwinSimulation:
    """A perturbed free-wake simulation and its unperturbed twin (implements ``AeroSimulation``).

    ``advance`` returns ``steady + (perturbed - twin)``: with the blades at rest
    it is exactly the steady loads, and the perturbation loads are free of the
    wake's own slow aperiodic motion (the two wakes only part where the motion
    makes them part).  The twin is a shared :class:`ReferenceRun`; a caller
    advancing at other times than the one that marched it gets its own.

    Parameters
    ----------
    perturbed : FreeWakeSimulation
        The simulation that follows the prescribed motion.
    reference : ReferenceRun
        The twin, possibly shared with other runs from the same wake.
    new_reference : callable
        Makes a fresh, private :class:`ReferenceRun` (from the same wake).
    steady : SectionLoads
        The steady loads of the cached state.
    follow_geometry : bool
        The perturbed wake takes the twin's convected geometry at every step
        instead of convecting freely (``perturbation_wake: reference``): the
        two wakes cannot part chaotically, and the perturbed run skips the
        wake convection, its most expensive part.  The twin must record its
        geometry.
    """

    def __init__(self, perturbed: FreeWakeSimulation, reference: ReferenceRun,
                 new_reference: Callable[[], ReferenceRun], steady: SectionLoads,
                 follow_geometry: bool = False) -> None:
        self.perturbed = perturbed
        self.reference = reference
        self._new_reference = new_reference
        self.steady = steady
        self.follow_geometry = follow_geometry
        self._times: list[float] = []

    @property
    def time(self) -> float:
        return self.perturbed.time

    def advance(self, time: float, motion: SectionMotion) -> SectionLoads:
        """Loads of all blades (rotating frames) at ``time`` (s) with the blades at ``motion``."""
        self._times.append(float(time))
        index = len(self._times) - 1
        b = self.reference.loads_at(index, time)  # the twin first: its geometry may be followed
        if b is None:  # another time grid than the shared twin's: march a private one up to now
            self.reference = self._new_reference()
            for k, t in enumerate(self._times):
                b = self.reference.loads_at(k, t)
        if self.follow_geometry:
            self.perturbed.follow_geometry = self.reference.geometry(index)
        a = self.perturbed.advance(time, motion)
        # the difference first: exactly the steady loads when the two runs agree
        return SectionLoads(self.steady.force + (a.force - b.force), self.steady.moment + (a.moment - b.moment))


def steady_loads(force: np.ndarray, moment: np.ndarray, shape: tuple[int, ...]) -> SectionLoads:
    """The steady (station, component) loads broadcast to every blade."""
    return SectionLoads(np.broadcast_to(force, shape), np.broadcast_to(moment, shape))
