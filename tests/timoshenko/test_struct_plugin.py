"""The timoshenko plugin honours the structural-solver contract, registers through its entry point, keeps no
call history."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import numpy as np
import yaml

from rotorstab import OperatingCondition, SectionLoads
from rotorstab.engine.registry import get_registry
from rotorstab.rotor import Rotor
from rotorstab.testing import parametrize_with_checks
from rotorstab_timoshenko.plugin import TimoshenkoStructure

SHARPE = Path(__file__).resolve().parents[2] / "workflows" / "rotors" / "sharpe.yaml"
OMEGA = 1000 * np.pi / 30


def _sharpe() -> Rotor:
    return Rotor.from_dict(yaml.safe_load(SHARPE.read_text()))


def _hover_loads(stations: np.ndarray, scale: float = 1.0) -> SectionLoads:
    """About the 8 deg Sharpe lift (N/m) with a little drag and a nose-down moment."""
    force = np.zeros((1, stations.size, 3))
    force[0, :, 2] = scale * 180.0 * (stations / stations[-1]) ** 2
    force[0, :, 1] = -0.05 * force[0, :, 2]
    moment = np.zeros_like(force)
    moment[0, :, 0] = -0.2 * scale
    return SectionLoads(force, moment)


@parametrize_with_checks([(TimoshenkoStructure, {"rotor": Rotor.from_dict(yaml.safe_load(SHARPE.read_text()))})])
def test_conformance_kit_on_the_sharpe_rotor(plugin, check):
    check()


def test_registered_through_the_entry_point():
    info = get_registry(refresh=True).info("structure", "timoshenko")
    assert info.cls is TimoshenkoStructure and info.version == TimoshenkoStructure.version


def test_equilibrium_does_not_depend_on_the_loads_solved_before():
    # Newton's iterates agree only to the tolerance: a start from the previous call's equilibrium (the
    # warm start this plugin had) changed the result by ~1e-9 with what the worker solved before, which
    # a resumed run showed as a changed result.  Every call starts from the same predictor now.
    rotor = _sharpe()
    cond = OperatingCondition(rotor_speed=OMEGA, collective_pitch=np.radians(8.0))
    stations = np.linspace(0.2, 0.95, 15)
    fresh = TimoshenkoStructure().equilibrium(rotor, cond, stations, _hover_loads(stations))
    solver = TimoshenkoStructure()
    solver.equilibrium(rotor, cond, stations, _hover_loads(stations, 1.3))
    after = solver.equilibrium(rotor, cond, stations, _hover_loads(stations))
    for name in ("displacement", "rotation", "root_flap_moment", "root_lag_moment"):
        np.testing.assert_array_equal(after[name].values, fresh[name].values)
    modal = solver.linearize(rotor, cond, stations, _hover_loads(stations))
    modal_fresh = TimoshenkoStructure().linearize(rotor, cond, stations, _hover_loads(stations))
    for name in ("stiffness", "mass", "damping", "frequency", "shape_displacement"):
        np.testing.assert_array_equal(modal[name].values, modal_fresh[name].values)


def test_models_are_kept_by_value_of_the_rotor_and_the_exact_pitch():
    # Rotor.hash is that of the definition as read: dataclasses.replace keeps it.  And a pitch 1e-13
    # rad away is another model (a rounded key served the model of whichever pitch came first).
    rotor = _sharpe()
    stiff = copy.deepcopy(rotor.structure)
    stiff["stiffness"]["GJ"] = 2.0 * stiff["stiffness"]["GJ"]
    stiffer = dataclasses.replace(rotor, structure=stiff)
    assert stiffer.hash == rotor.hash
    solver = TimoshenkoStructure()
    soft = solver.frequencies(rotor, np.array([OMEGA]), collective=0.1)
    hard = solver.frequencies(stiffer, np.array([OMEGA]), collective=0.1)
    assert not np.allclose(hard[0], soft[0], rtol=1e-3)  # the torsion mode stiffens
    np.testing.assert_array_equal(hard[0], TimoshenkoStructure().frequencies(stiffer, np.array([OMEGA]), 0.1)[0])
    stations = np.linspace(0.2, 0.95, 15)
    pitch = 0.1 + 1e-13
    here = solver.linearize(rotor, OperatingCondition(rotor_speed=OMEGA, collective_pitch=pitch), stations,
                            _hover_loads(stations))
    fresh = TimoshenkoStructure().linearize(rotor, OperatingCondition(rotor_speed=OMEGA, collective_pitch=pitch),
                                            stations, _hover_loads(stations))
    np.testing.assert_array_equal(here["stiffness"].values, fresh["stiffness"].values)
