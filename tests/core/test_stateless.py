"""No result depends on call history (issue 12, item 3): the conformance kit's check_stateless.

Every built-in plugin and the third-party toy plugins pass
:func:`rotorstab.testing.check_stateless`: each step run with inputs A, B, A on
one instance and B, A on a fresh one gives bit for bit the same output for the
same inputs, and leaves its inputs as they were.  And the check catches the
ways a plugin comes to depend on its history: a warm start from the previous
call, a cache keyed by less than the inputs, a random generator drawn on from
call to call, inputs changed in place.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.optimize import brentq

from rotorstab import OperatingCondition, Rotor, SectionLoads, SectionMotion
from rotorstab.testing import _difference, check_stateless, example_rotor
from rotorstab_bem.plugin import BEMAerodynamics
from rotorstab_eigen.method import EigenStability
from rotorstab_llfw.plugin import LiftingLineFreeWake
from rotorstab_rma.identifier import RMAIdentifier
from rotorstab_timoshenko.plugin import TimoshenkoStructure

SHARPE = Path(__file__).resolve().parents[2] / "workflows" / "rotors" / "sharpe.yaml"
#: the cheapest free wake of tests/llfw/test_llfw_plugin.py: a short steady march, about 1 s for the whole check
LLFW_TINY = {"n_panels": 6, "azimuth_step": 30.0, "near_wake_revolutions": 1.0, "particle_max_age_revolutions": 2.0,
             "steady_min_revolutions": 2.0, "steady_max_revolutions": 3.0}


# -- every built-in plugin passes -----------------------------------------------------------------------

def test_bem_is_stateless():
    check_stateless(BEMAerodynamics)


def test_bem_without_dynamic_inflow_and_quasi_steady_is_stateless():
    check_stateless(BEMAerodynamics, options={"stations": 8, "inflow": "uniform", "dynamic_inflow": "none",
                                              "section_model": "quasi_steady"})


def test_llfw_is_stateless():
    check_stateless(LiftingLineFreeWake, options=LLFW_TINY)


def test_llfw_march_mode_without_twin_is_stateless():
    check_stateless(LiftingLineFreeWake, options={**LLFW_TINY, "steady_warm_mode": "march",
                                                  "steady_warm_revolutions": 1.0, "reference_subtraction": False})


def test_timoshenko_is_stateless():
    check_stateless(TimoshenkoStructure, rotor=Rotor.from_dict(yaml.safe_load(SHARPE.read_text())))


def test_rma_is_stateless():
    check_stateless(RMAIdentifier)


def test_rma_roger_multisine_is_stateless():
    check_stateless(RMAIdentifier, options={"excitation": "multisine", "method": "roger", "n_poles": 2,
                                            "duration": 4.0})


def test_eigen_is_stateless():
    check_stateless(EigenStability)


def test_an_instance_with_a_history_is_checked_against_a_fresh_one():
    solver = TimoshenkoStructure()
    rotor = Rotor.from_dict(yaml.safe_load(SHARPE.read_text()))
    check_stateless(solver, rotor=rotor)
    check_stateless(solver, rotor=rotor)  # the second time with the first check's history


@pytest.mark.usefixtures("toy_plugins")
def test_the_toy_plugins_are_stateless():
    # the third-party package of tests/third_party (installed by conftest.py): its own tests run
    # check_plugin, which includes check_stateless (tests/engine/test_registry.py runs them)
    from rotorstab_toy.aero import StripTheory
    from rotorstab_toy.identifier import LeastSquares
    from rotorstab_toy.stability import DirectEigen
    from rotorstab_toy.structure import RigidHinge

    check_stateless(StripTheory)
    check_stateless(RigidHinge, rotor=example_rotor({"mass_per_length": 0.6, "flap_stiffness": 100.0,
                                                     "lag_stiffness": 4000.0}))
    check_stateless(LeastSquares)
    check_stateless(DirectEigen)


# -- what the check catches ------------------------------------------------------------------------------

def _toy():
    from rotorstab_toy.aero import StripTheory
    from rotorstab_toy.identifier import LeastSquares
    from rotorstab_toy.structure import RigidHinge

    return StripTheory, RigidHinge, LeastSquares


def test_catches_a_warm_started_root_finder():
    StripTheory = _toy()[0]

    class WarmStrip(StripTheory):
        """The inflow bracketed about the previous call's: equal to the root only within xtol."""

        name = "warm_strip"

        def _inflow(self, rotor, cond, motion):
            area = np.pi * rotor.radius**2
            w = self._widths(rotor)

            def residual(v):
                loads, _ = self._loads(rotor, cond, motion, v)
                thrust = float(np.sum(loads.force[0, :, 2] * w)) * rotor.blades
                return thrust - 2 * cond.air_density * area * v * (v + cond.climb_speed)

            last = getattr(self, "_last", None)
            lo, hi = (0.0, cond.rotor_speed * rotor.radius) if last is None else (0.5 * last, 2.0 * last)
            self._last = brentq(residual, lo, hi, xtol=1e-9)
            return self._last

    with pytest.raises(AssertionError, match=r"steady\(\) depends on the call history"):
        check_stateless(WarmStrip)


def test_catches_a_cache_keyed_by_less_than_the_inputs():
    class NamesOnly(EigenStability):
        """Poles cached by the coordinate names: the values of a second system are never looked at."""

        name = "names_only"

        def poles(self, structure, aerodynamics):
            cache = self.__dict__.setdefault("_cache", {})
            key = tuple(map(str, structure["coordinate"].values))
            if key not in cache:
                cache[key] = super().poles(structure, aerodynamics)
            return cache[key]

    with pytest.raises(AssertionError, match=r"poles\(\) depends on the call history.*: input B after input A"):
        check_stateless(NamesOnly)


def test_catches_a_generator_drawn_on_from_call_to_call():
    LeastSquares = _toy()[2]

    class Drawn(LeastSquares):
        """One generator per instance: the second design gets other phases than the first."""

        name = "drawn"

        def design(self, coordinates, time_step, condition):
            rng = self.__dict__.setdefault("_rng", np.random.default_rng(self.options["seed"]))
            self.options = {**self.options, "seed": int(rng.integers(1 << 30))}
            return super().design(coordinates, time_step, condition)

    with pytest.raises(AssertionError, match=r"design\(\) depends on the call history"):
        check_stateless(Drawn)


def test_catches_inputs_changed_in_place():
    RigidHinge = _toy()[1]

    class InPlace(RigidHinge):
        """Adds the blade weight to the caller's loads: the caller's next step sees other loads."""

        name = "in_place"

        def equilibrium(self, rotor, condition, stations, loads):
            loads.force[..., 2] -= 9.81 * rotor.structure["mass_per_length"]
            return super().equilibrium(rotor, condition, stations, loads)

    rotor = example_rotor({"mass_per_length": 0.6, "flap_stiffness": 100.0, "lag_stiffness": 4000.0})
    with pytest.raises(AssertionError, match=r"equilibrium\(\) changed its input .*force"):
        check_stateless(InPlace, rotor=rotor)


def test_bit_for_bit_means_every_bit():
    a = np.array([1.0, np.nan, 0.0])
    assert _difference(a, a.copy()) is None  # NaN is NaN
    assert "largest difference" in _difference(a, a + np.array([np.spacing(1.0), 0.0, 0.0]))
    assert _difference(a, np.array([1.0, np.nan, -0.0])) is not None  # the sign of zero is a bit too
    loads = SectionLoads.zeros(2, 3)
    other = SectionLoads.zeros(2, 3)
    other.moment[1, 2, 0] = 1e-300
    assert "moment" in _difference(loads, other)
    motion = SectionMotion.zeros(1, 2)
    assert _difference(motion, SectionMotion.zeros(1, 2)) is None
    cond = OperatingCondition(rotor_speed=100.0, collective_pitch=0.1)
    assert _difference(cond, OperatingCondition(rotor_speed=100.0, collective_pitch=0.1)) is None
    assert "collective_pitch" in _difference(cond, OperatingCondition(rotor_speed=100.0,
                                                                      collective_pitch=np.nextafter(0.1, 1)))
