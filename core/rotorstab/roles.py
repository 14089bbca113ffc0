"""The four roles a plugin can fill, as small typed interfaces.

A plugin is a class deriving from one of :class:`AerodynamicFidelity`,
:class:`StructuralSolver`, :class:`Identifier` or :class:`StabilityMethod`.
It declares ``name``, ``version`` and an ``options_schema`` (a JSON Schema for
the ``options`` mapping a workflow gives it) and is constructed as
``Plugin(**options)``.  Plugins reach the engine through the pluggy hooks in
:mod:`rotorstab.hookspecs`; what they exchange are the plain objects of
:mod:`rotorstab.kinematics` and documented :class:`xarray.Dataset` objects,
never one another's classes.  :mod:`rotorstab.testing` checks the contracts.

The couplings between roles (trim loop, prescribed-motion and coupled time
marching, multiblade transform) live in the core, so that every fidelity
shares them.
"""

from __future__ import annotations

import abc
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
import xarray as xr

from rotorstab.kinematics import OperatingCondition, SectionLoads, SectionMotion
from rotorstab.rotor import Rotor

__all__ = [
    "ROLES",
    "Plugin",
    "AerodynamicFidelity",
    "AeroSimulation",
    "StructuralSolver",
    "Identifier",
    "StabilityMethod",
]


class Plugin(abc.ABC):
    """Base of every plugin.

    Class attributes
    ----------------
    name : str
        The name a workflow uses to choose the plugin (``plugin: bem``).
    role : str
        One of :data:`ROLES`; set by the role base classes.
    version : str
        The plugin's version; part of every cache key of its steps.
    options_schema : dict
        JSON Schema of the keyword options.  Defaults given here are applied
        by the engine before construction, so ``self.options`` is complete.
    """

    name: ClassVar[str]
    role: ClassVar[str]
    version: ClassVar[str] = "0"
    options_schema: ClassVar[dict[str, Any]] = {"type": "object", "additionalProperties": False}

    def __init__(self, **options: Any) -> None:
        self.options: dict[str, Any] = dict(options)

    def __repr__(self) -> str:
        return f"<{self.role} plugin {self.name!r} v{self.version} {self.options}>"


class AerodynamicFidelity(Plugin):
    """Aerodynamic fidelity: section loads from blade motion.

    Every method works on a whole rotor of ``rotor.blades`` blades;
    :class:`~rotorstab.kinematics.SectionMotion` and
    :class:`~rotorstab.kinematics.SectionLoads` carry ``(n_blade, n_station, 3)``
    arrays at the radii returned by :meth:`stations`.
    """

    role: ClassVar[str] = "aerodynamics"

    @abc.abstractmethod
    def stations(self, rotor: Rotor) -> np.ndarray:
        """Radii of the aerodynamic stations (m, from the shaft axis), increasing."""

    @abc.abstractmethod
    def steady(self, rotor: Rotor, condition: OperatingCondition, motion: SectionMotion) -> xr.Dataset:
        """Steady (trimmed) aerodynamics for a steady blade deformation.

        Returns
        -------
        xarray.Dataset
            With dims ``station`` (radius, m) and ``component`` (x, y, z) and at
            least the variables ``force`` (N/m) and ``moment`` (N m/m) of the
            reference blade (all blades are equal in hover), ``induced_velocity``
            (station; m/s, positive down the shaft), ``angle_of_attack``
            (station; rad), and the scalars ``thrust`` (N), ``torque`` (N m) and
            ``power`` (W) of the whole rotor.
        """

    @abc.abstractmethod
    def simulation(
        self, rotor: Rotor, condition: OperatingCondition, motion: SectionMotion, time_step: float
    ) -> AeroSimulation:
        """Start a time-marching simulation at the steady state of ``motion``.

        ``time_step`` (s) is the step the caller will advance by.
        """


@runtime_checkable
class AeroSimulation(Protocol):
    """A running aerodynamic simulation (returned by ``AerodynamicFidelity.simulation``)."""

    def advance(self, time: float, motion: SectionMotion) -> SectionLoads:
        """Advance the aerodynamic state to ``time`` (s) with the blades at ``motion``.

        Calls come with increasing ``time`` by one time step each; the first
        call is one step after the start (t = time_step).  The blades are at
        azimuth ``psi_b = Omega t + 2 pi (b + 1) / N``.
        """
        ...


class StructuralSolver(Plugin):
    """Structural solver: the blade's static equilibrium and its linearisation.

    ``stations`` are the aerodynamic stations (m); ``loads`` are section loads
    of the reference blade, ``SectionLoads`` with ``n_blade = 1``.
    """

    role: ClassVar[str] = "structure"
    #: JSON Schema of the ``structure`` block of a rotor file.
    rotor_schema: ClassVar[dict[str, Any]] = {"type": "object"}

    @abc.abstractmethod
    def equilibrium(
        self, rotor: Rotor, condition: OperatingCondition, stations: np.ndarray, loads: SectionLoads
    ) -> xr.Dataset:
        """Nonlinear static equilibrium under centrifugal and the given loads.

        Returns
        -------
        xarray.Dataset
            Dims ``station``, ``component``: ``displacement`` (m) and
            ``rotation`` (rad) of the stations (see ``SectionMotion``), and the
            root moments ``root_flap_moment``, ``root_lag_moment``,
            ``root_torsion_moment`` (N m) at the hub radius.
        """

    @abc.abstractmethod
    def linearize(
        self, rotor: Rotor, condition: OperatingCondition, stations: np.ndarray, loads: SectionLoads
    ) -> xr.Dataset:
        """Modal model of one blade about the deformed equilibrium under ``loads``.

        Returns
        -------
        xarray.Dataset
            Dims ``mode`` (names ``flap1``, ``lag1``, ...; ordered by
            frequency), ``mode_`` (its copy for matrix columns), ``station``
            and ``component``:

            * ``mass``, ``damping``, ``stiffness`` (mode, mode_): modal matrices
              of Eq. (3), Z^T M Z etc., rotating frame;
            * ``frequency`` (mode; Hz): rotating natural frequencies;
            * ``shape_displacement``, ``shape_rotation`` (mode, station,
              component): station motion per unit modal coordinate (m, rad);
            * ``load_projection_force``, ``load_projection_moment`` (mode,
              station, component): the generalised force of mode m is
              ``sum(P_f[m] * force) + sum(P_m[m] * moment)`` for section loads
              per unit span (this carries the spanwise integration weights);
            * ``steady_displacement``, ``steady_rotation`` (station, component):
              the equilibrium about which it is linearised.
        """


class Identifier(Plugin):
    """Identifier: excitation design, and time records -> H(jw), coherence, RMA."""

    role: ClassVar[str] = "identifier"

    @abc.abstractmethod
    def design(self, coordinates: list[str], time_step: float, condition: OperatingCondition) -> xr.Dataset:
        """Prescribed-motion inputs for the identification runs.

        Returns
        -------
        xarray.Dataset
            Dims ``run``, ``time`` (s), ``coordinate`` (the multiblade modal
            coordinates given): ``q`` (coordinate units), ``q_dot``, ``q_ddot``;
            coordinate ``purpose`` on ``run`` (``"fit"`` or ``"validation"``).
        """

    @abc.abstractmethod
    def identify(self, inputs: xr.Dataset, forces: xr.Dataset) -> xr.Dataset:
        """Frequency response, coherence and rational matrix approximation.

        ``inputs`` is what :meth:`design` returned; ``forces`` has the variable
        ``force`` (run, time, output) with the perturbation generalised forces
        f_M = T^-1 Z^T f_aer (output names equal the coordinate names).

        Returns
        -------
        xarray.Dataset
            At least the RMA matrices of Eq. (9), ``A2``, ``A1``, ``A0``
            (output, coordinate), ``A`` (lag, lag_), ``B`` (lag, coordinate),
            ``C`` (output, lag), plus ``H`` (frequency, output, coordinate;
            complex) and ``coherence``.
        """


class StabilityMethod(Plugin):
    """Stability method: assembled aeroelastic model -> poles."""

    role: ClassVar[str] = "stability"

    @abc.abstractmethod
    def poles(self, structure: xr.Dataset, aerodynamics: xr.Dataset) -> xr.Dataset:
        """Aeroelastic poles of Eq. (11).

        ``structure`` holds the multiblade matrices ``mass``, ``damping``,
        ``stiffness`` (coordinate, coordinate_); ``aerodynamics`` is an
        identifier result.

        Returns
        -------
        xarray.Dataset
            Dim ``pole``: ``eigenvalue_real``, ``eigenvalue_imag`` (1/s),
            ``decay_rate`` (1/s, -Re lambda), ``damping_ratio`` (1),
            ``frequency`` (Hz) and ``mode_label`` (str).
        """

    def track(self, cases: list[xr.Dataset]) -> list[xr.Dataset]:
        """Order the poles of the cases of a sweep consistently (default: as is)."""
        return cases


ROLES: dict[str, type[Plugin]] = {
    "aerodynamics": AerodynamicFidelity,
    "structure": StructuralSolver,
    "identifier": Identifier,
    "stability": StabilityMethod,
}
