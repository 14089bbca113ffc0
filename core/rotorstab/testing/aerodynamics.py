"""Checks of the aerodynamic-fidelity contract: stations, the steady dataset, a simulation at rest."""

from __future__ import annotations

import numpy as np

from rotorstab.kinematics import OperatingCondition, SectionLoads, SectionMotion
from rotorstab.roles import AerodynamicFidelity, AeroSimulation
from rotorstab.rotor import Rotor

from ._base import Check, Lazy, dataset_checks, example_condition, example_rotor, instance, named, run_checks, who

#: required variables of ``steady()`` and their dims
STEADY_VARIABLES: dict[str, tuple[str, ...]] = {
    "force": ("station", "component"), "moment": ("station", "component"),
    "induced_velocity": ("station",), "angle_of_attack": ("station",),
    "thrust": (), "torque": (), "power": ()}

#: ``advance`` calls of the at-rest simulation check
_STEPS = 3


def aerodynamics_checks(plugin: AerodynamicFidelity | type, options: dict | None = None,
                        rotor: Rotor | None = None, condition: OperatingCondition | None = None,
                        rtol: float = 1e-6) -> list[tuple[str, Check]]:
    """``(name, check)`` of each rule of the aerodynamic-fidelity contract.

    The steady state (blades at rest, 6 deg collective) and the simulation
    from it are computed once and shared by the checks that read them.
    """
    aero = Lazy(lambda: instance(plugin, options))
    name = who(plugin)
    rotor = rotor or example_rotor()
    condition = condition or example_condition()
    r = Lazy(lambda: np.asarray(aero().stations(rotor), dtype=float))
    motion = Lazy(lambda: SectionMotion.zeros(rotor.blades, r().size))
    steady = Lazy(lambda: aero().steady(rotor, condition, motion()))
    dt = np.radians(5.0) / condition.rotor_speed
    simulation = Lazy(lambda: aero().simulation(rotor, condition, motion(), dt))
    advanced = Lazy(lambda: [simulation().advance(k * dt, motion()) for k in range(1, _STEPS + 1)])

    def stations_shape() -> None:
        assert r().ndim == 1 and r().size >= 2, f"{name}: stations must be a 1-D array of at least 2 radii"

    def stations_increase() -> None:
        assert np.all(np.diff(r()) > 0), f"{name}: stations must increase"

    def stations_within_rotor() -> None:
        x = r()
        assert x[0] >= 0 and x[-1] <= rotor.radius * (1 + 1e-12), f"{name}: stations must lie within the rotor"

    def steady_station_count() -> None:
        n = steady().sizes["station"]
        assert n == r().size, f"{name}: steady() has {n} stations, not {r().size}"

    def steady_positive_thrust() -> None:
        assert float(steady()["thrust"]) > 0, f"{name}: positive collective in hover must give positive thrust"

    def simulation_protocol() -> None:
        assert isinstance(simulation(), AeroSimulation), (
            f"{name}: simulation() must return an object with advance(time, motion)")

    def advance_returns_loads() -> None:
        for loads in advanced():
            assert isinstance(loads, SectionLoads), f"{name}: advance() must return SectionLoads"
            assert loads.force.shape == (rotor.blades, r().size, 3), (
                f"{name}: advance() loads have shape {loads.force.shape}")

    def advance_holds_steady_loads() -> None:
        f0 = steady()["force"].transpose("station", "component").values
        scale = np.max(np.abs(f0))
        for loads in advanced():
            err = np.max(np.abs(loads.force - f0[None])) / scale
            assert err < 1e3 * rtol or err < 1e-3, (
                f"{name}: with the blades held at the steady state the loads drift from steady() by {err:.2e} "
                "(relative)")

    return [
        *named("aerodynamics", {"stations_shape": stations_shape, "stations_increase": stations_increase,
                                "stations_within_rotor": stations_within_rotor}),
        *dataset_checks("aerodynamics", "steady", steady, name, "steady()", STEADY_VARIABLES),
        *named("aerodynamics", {"steady_station_count": steady_station_count,
                                "steady_positive_thrust": steady_positive_thrust,
                                "simulation_protocol": simulation_protocol,
                                "advance_returns_loads": advance_returns_loads,
                                "advance_holds_steady_loads": advance_holds_steady_loads}),
    ]


def check_aerodynamic_fidelity(plugin: AerodynamicFidelity | type, options: dict | None = None,
                               rotor: Rotor | None = None, condition: OperatingCondition | None = None,
                               rtol: float = 1e-6) -> None:
    """Stations, steady dataset, and a simulation that holds the steady loads when nothing moves."""
    run_checks(aerodynamics_checks(plugin, options, rotor, condition, rtol))
