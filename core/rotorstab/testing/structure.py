"""Checks of the structural-solver contract: equilibrium and modal datasets, mass, frequencies, normalisation."""

from __future__ import annotations

import jsonschema
import numpy as np

from rotorstab.kinematics import OperatingCondition, SectionLoads
from rotorstab.roles import StructuralSolver
from rotorstab.rotor import Rotor

from ._base import Check, Lazy, dataset_checks, example_condition, instance, named, run_checks, who

#: required variables of ``equilibrium()`` checked by the kit, and their dims
EQUILIBRIUM_VARIABLES: dict[str, tuple[str, ...]] = {"displacement": ("station", "component"),
                                                     "rotation": ("station", "component")}
#: required variables of ``linearize()`` and their dims
MODAL_VARIABLES: dict[str, tuple[str, ...]] = {
    "mass": ("mode", "mode_"), "damping": ("mode", "mode_"), "stiffness": ("mode", "mode_"),
    "frequency": ("mode",), "shape_displacement": ("mode", "station", "component"),
    "shape_rotation": ("mode", "station", "component"),
    "load_projection_force": ("mode", "station", "component"),
    "load_projection_moment": ("mode", "station", "component"),
    "steady_displacement": ("station", "component"), "steady_rotation": ("station", "component")}


def stations_of(rotor: Rotor, n_station: int) -> np.ndarray:
    """``n_station`` panel centres between the root cutout and the tip (m)."""
    return np.linspace(rotor.root_cutout, rotor.radius, n_station + 1)[1:] - 0.5 * (
        rotor.radius - rotor.root_cutout) / n_station


def structure_checks(plugin: StructuralSolver | type, rotor: Rotor, options: dict | None = None,
                     condition: OperatingCondition | None = None, n_station: int = 12) -> list[tuple[str, Check]]:
    """``(name, check)`` of each rule of the structural-solver contract (no loads, ``n_station`` stations)."""
    solver = Lazy(lambda: instance(plugin, options))
    name = who(plugin)
    condition = condition or example_condition()
    stations = stations_of(rotor, n_station)
    zero = SectionLoads.zeros(1, stations.size)
    equilibrium = Lazy(lambda: solver().equilibrium(rotor, condition, stations, zero))
    modal = Lazy(lambda: solver().linearize(rotor, condition, stations, zero))

    def rotor_fits_schema() -> None:
        jsonschema.validate(rotor.structure, solver().rotor_schema)

    def mass_symmetric() -> None:
        M = modal()["mass"].values
        assert np.allclose(M, M.T, rtol=1e-8, atol=1e-12 * np.abs(M).max()), f"{name}: modal mass is not symmetric"

    def mass_positive_definite() -> None:
        M = modal()["mass"].values
        assert np.all(np.linalg.eigvalsh(0.5 * (M + M.T)) > 0), f"{name}: modal mass is not positive definite"

    def frequencies_positive_ordered() -> None:
        freq = modal()["frequency"].values
        assert np.all(freq > 0) and np.all(np.diff(freq) >= -1e-9 * freq.max()), (
            f"{name}: frequencies must be >0, ordered")

    def modes_normalised() -> None:
        ds = modal()
        peak = np.maximum(np.abs(ds["shape_displacement"]).max(("station", "component")).values / rotor.radius,
                          np.abs(ds["shape_rotation"]).max(("station", "component")).values)
        assert np.allclose(peak, 1.0, rtol=1e-6), (
            f"{name}: modes must be normalised to max(|u|/R, |phi|) = 1, got {peak}")

    return [
        *named("structure", {"rotor_fits_rotor_schema": rotor_fits_schema}),
        *dataset_checks("structure", "equilibrium", equilibrium, name, "equilibrium()", EQUILIBRIUM_VARIABLES),
        *dataset_checks("structure", "linearize", modal, name, "linearize()", MODAL_VARIABLES),
        *named("structure", {"modal_mass_symmetric": mass_symmetric,
                             "modal_mass_positive_definite": mass_positive_definite,
                             "frequencies_positive_and_ordered": frequencies_positive_ordered,
                             "modes_normalised": modes_normalised}),
    ]


def check_structural_solver(plugin: StructuralSolver | type, rotor: Rotor, options: dict | None = None,
                            condition: OperatingCondition | None = None, n_station: int = 12) -> None:
    """Equilibrium and modal datasets, symmetric positive mass, ordered positive frequencies, normalisation."""
    run_checks(structure_checks(plugin, rotor, options, condition, n_station))
