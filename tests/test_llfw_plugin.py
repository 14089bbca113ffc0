"""The llfw plugin's role contract, options, steady cache, frozen-wake steady and twin simulation."""

from __future__ import annotations

import numpy as np
import pytest
from rotorstab import OperatingCondition, Rotor, SectionMotion
from rotorstab.registry import get_registry
from rotorstab.testing import check_aerodynamic_fidelity, check_plugin_declaration
from rotorstab_llfw.plugin import LiftingLineFreeWake, TwinSimulation

SHARPE = {"blades": 2, "hub_radius": 0.091, "blade_length": 0.8705, "chord": 0.0864, "airfoil": "naca0012"}
OMEGA = 1000 * np.pi / 30
#: a deliberately coarse free wake: every interface path in a few seconds
TINY = {"n_panels": 6, "azimuth_step": 30.0, "near_wake_revolutions": 1.0, "particle_max_age_revolutions": 2.0,
        "steady_min_revolutions": 2.0, "steady_max_revolutions": 3.0}


@pytest.fixture(scope="module")
def marched():
    rotor = Rotor.from_dict(SHARPE)
    cond = OperatingCondition(rotor_speed=OMEGA, collective_pitch=np.radians(6.0))
    plugin = LiftingLineFreeWake(**TINY)
    ds = plugin.steady(rotor, cond, SectionMotion.zeros(2, 6))
    return plugin, rotor, cond, ds


def test_registered_and_declared():
    info = get_registry().info("aerodynamics", "llfw")
    assert info.cls is LiftingLineFreeWake
    check_plugin_declaration(LiftingLineFreeWake)
    for name, prop in LiftingLineFreeWake.options_schema["properties"].items():
        assert "default" in prop and prop.get("description"), name
    assert LiftingLineFreeWake.options_schema["additionalProperties"] is False
    # the paper's wake (sec. 5): lattice 4 revolutions, 4 panels per particle, particles dropped at 8
    d = {k: v["default"] for k, v in LiftingLineFreeWake.options_schema["properties"].items()}
    assert (d["near_wake_revolutions"], d["panels_per_particle"], d["particle_max_age_revolutions"]) == (4, 4, 8)


def test_conformance_kit():
    # The core's contract checks, including: with the blades at rest the simulation holds steady().
    check_aerodynamic_fidelity(LiftingLineFreeWake, options=TINY)


def test_steady_cached_and_frozen_exact_at_reference(marched):
    plugin, rotor, cond, ds = marched
    again = plugin.steady(rotor, cond, SectionMotion.zeros(1, 6))  # reference-blade motion: same key
    assert float(again.thrust) == float(ds.thrust)
    # a deformation of ~1e-14 rad goes through the frozen-wake path: equal to the marched result
    rot = np.full((2, 6, 3), 1e-14)
    frozen = plugin.steady(rotor, cond, SectionMotion(np.zeros((2, 6, 3)), rot))
    assert frozen.attrs.get("frozen_wake") == 1
    assert float(frozen.thrust) == pytest.approx(float(ds.thrust), rel=1e-9)


def test_frozen_steady_is_smooth_in_the_deformation(marched):
    # Nose-up elastic twist raises thrust; the frozen-wake map is smooth: the thrust change is
    # nearly linear in a small twist (second difference < 5 % of the first: smooth to O(dtheta^2)).
    plugin, rotor, cond, ds = marched
    thrust = []
    for deg in (0.1, 0.2, 0.3):
        rot = np.zeros((2, 6, 3))
        rot[..., 0] = np.radians(deg)
        thrust.append(float(plugin.steady(rotor, cond, SectionMotion(np.zeros((2, 6, 3)), rot)).thrust))
    d1 = thrust[1] - thrust[0]
    d2 = thrust[2] - 2 * thrust[1] + thrust[0]
    assert d1 > 0 and thrust[0] > float(ds.thrust)
    assert abs(d2) < 0.05 * d1


def test_twin_simulation_perturbation(marched):
    # With reference subtraction the response to a small collective-like twist step is the
    # difference of two marched wakes; its sign follows the quasi-steady lift (more pitch, more lift).
    plugin, rotor, cond, ds = marched
    dt = np.radians(30.0) / OMEGA
    sim = plugin.simulation(rotor, cond, SectionMotion.zeros(2, 6), dt)
    assert isinstance(sim, TwinSimulation)
    rot = np.zeros((2, 6, 3))
    rot[..., 0] = np.radians(0.5)
    moved = SectionMotion(np.zeros((2, 6, 3)), rot)
    loads = [sim.advance(k * dt, moved) for k in range(1, 4)]
    f0 = ds["force"].sel(component="z").values
    for lo in loads:
        assert np.all(lo.force[:, -3:, 2] > f0[-3:])


def test_shared_twin_replays_exactly(marched):
    # Every run of an identification marches the same unperturbed twin (same wake, same times):
    # the plugin marches it once and replays it.  The replayed loads must be bit for bit those of
    # a twin marched afresh (the marching is deterministic), also for a caller on another time grid.
    plugin, rotor, cond, ds = marched
    dt = np.radians(30.0) / OMEGA
    rot = np.zeros((2, 6, 3))
    rot[..., 0] = np.radians(0.5)
    moved = SectionMotion(np.zeros((2, 6, 3)), rot)
    start = SectionMotion.zeros(2, 6)

    def run(times):
        sim = plugin.simulation(rotor, cond, start, dt)
        return sim, [sim.advance(t, moved).force for t in times]

    grid = [k * dt for k in range(1, 4)]
    first, _ = run(grid)
    replayed, forces = run(grid)
    assert replayed.reference is first.reference  # shared, not marched again
    plugin._references.clear()
    fresh, forces_fresh = run(grid)
    assert fresh.reference is not first.reference
    for a, b in zip(forces, forces_fresh, strict=True):
        np.testing.assert_array_equal(a, b)
    # another time grid: a private twin, equal to a fresh one on that grid
    half = [0.5 * k * dt for k in range(1, 4)]
    other, forces_half = run(half)
    assert other.reference is not fresh.reference
    plugin._references.clear()
    _, forces_half_fresh = run(half)
    for a, b in zip(forces_half, forces_half_fresh, strict=True):
        np.testing.assert_array_equal(a, b)


def test_perturbation_wake_follows_the_twin():
    # perturbation_wake: reference.  Blades at rest: the perturbed run is the twin, so the loads are
    # the steady ones exactly (steady + (perturbed - twin), Kelvin-exact bookkeeping).  Blades moving:
    # the perturbed lattice rows behind the blade and the particles sit exactly where the twin's are
    # (one shared geometry), while the strengths respond to the motion.
    rotor = Rotor.from_dict(SHARPE)
    cond = OperatingCondition(rotor_speed=OMEGA, collective_pitch=np.radians(6.0))
    plugin = LiftingLineFreeWake(**TINY, perturbation_wake="reference")
    ds = plugin.steady(rotor, cond, SectionMotion.zeros(2, 6))
    dt = np.radians(30.0) / OMEGA
    rest = plugin.simulation(rotor, cond, SectionMotion.zeros(2, 6), dt)
    f0 = np.broadcast_to(ds["force"].transpose("station", "component").values, (2, 6, 3))
    for k in range(1, 16):  # past the first conversion into particles (1 revolution = 12 steps)
        np.testing.assert_array_equal(rest.advance(k * dt, SectionMotion.zeros(2, 6)).force, f0)
    rot = np.zeros((2, 6, 3))
    rot[..., 0] = np.radians(0.5)
    moved = plugin.simulation(rotor, cond, SectionMotion.zeros(2, 6), dt)  # replays the twin of `rest`
    for k in range(1, 16):
        lo = moved.advance(k * dt, SectionMotion(np.zeros((2, 6, 3)), rot))
    twin = moved.reference.sim.wake  # marched by `rest` to the same 15 steps
    np.testing.assert_array_equal(moved.perturbed.wake.nodes[:, 1:], twin.nodes[:, 1:])
    np.testing.assert_array_equal(moved.perturbed.wake.particle_position, twin.particle_position)
    assert moved.perturbed.wake.n_particles > 0
    assert np.all(lo.force[:, -3:, 2] > f0[:, -3:, 2])  # more pitch, more lift
