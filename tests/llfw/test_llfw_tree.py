"""Barnes-Hut fast summation of the llfw plugin against the direct Biot-Savart sum."""

from __future__ import annotations

import numpy as np
import pytest

from rotorstab import OperatingCondition, Rotor, SectionMotion
from rotorstab_llfw import biot_savart as bs
from rotorstab_llfw import wake as wk
from rotorstab_llfw.plugin import LiftingLineFreeWake
from rotorstab_llfw.tree_code import TreeSummation

SHARPE = {"blades": 2, "hub_radius": 0.091, "blade_length": 0.8705, "chord": 0.0864, "airfoil": "naca0012"}
OMEGA = 1000 * np.pi / 30


@pytest.fixture(scope="module")
def wake_with_particles():
    """Sharpe rotor wake after 2 revolutions: lattice of 1/2 revolution plus particles."""
    rotor = Rotor.from_dict(SHARPE)
    cond = OperatingCondition(rotor_speed=OMEGA, collective_pitch=np.radians(6.0))
    plugin = LiftingLineFreeWake(n_panels=8, azimuth_step=30.0, near_wake_revolutions=0.5, panels_per_particle=2)
    motion = SectionMotion.zeros(2, 8)
    sim = plugin.new_simulation(rotor, cond, motion, np.radians(30.0) / OMEGA)
    for _ in range(24):
        sim.step(motion, sim.time_step)
    assert sim.wake.n_particles > 0
    return sim


def _rel_errors(approx, exact):
    rms = np.sqrt(np.mean(np.sum(exact**2, axis=1)))
    err = np.linalg.norm(approx - exact, axis=1)
    return np.sqrt(np.mean(err**2)) / rms, err.max() / rms


@pytest.mark.parametrize(("theta", "rms_bound", "max_bound"), [(0.3, 3e-3, 1e-2), (0.5, 2e-2, 6e-2)])
def test_tree_matches_direct_on_rotor_wake(wake_with_particles, theta, rms_bound, max_bound):
    # Reference: the direct sum (same kernels).  Stated error of the expansion: O(theta^2) of
    # each accepted cell's contribution, measured <= 3e-3 (theta 0.3) and 2e-2 (theta 0.5)
    # relative RMS over all wake nodes and particles.
    sim = wake_with_particles
    w = sim.wake
    pts = np.concatenate([w.nodes.reshape(-1, 3), w.particle_position])
    exact = wk.wake_velocity(w, pts, sim.core)
    approx = wk.wake_velocity(w, pts, sim.core, TreeSummation(theta))
    rms, mx = _rel_errors(approx, exact)
    assert rms < rms_bound and mx < max_bound


def test_tree_error_decreases_with_theta():
    # The truncation error is O(theta^2): halving theta must reduce it markedly (factor > 2).
    rng = np.random.default_rng(4)
    n = 6000
    t = np.linspace(0, 12 * np.pi, n + 1)
    p = np.stack([np.cos(t), np.sin(t), -0.04 * t], -1) + 0.02 * rng.standard_normal((n + 1, 3))
    g = 1.0 + 0.1 * rng.standard_normal(n)
    pp = rng.standard_normal((800, 3)) * 0.4 + [0, 0, -2.0]
    al = 0.01 * rng.standard_normal((800, 3))
    sg = np.full(800, 0.05)
    tg = np.concatenate([p[::5] + 0.03, rng.standard_normal((300, 3))])
    exact = bs.filament_velocity(tg, p[:-1], p[1:], g, 0.01) + bs.particle_velocity(tg, pp, al, sg)
    errs = []
    for theta in (0.6, 0.3):
        approx = TreeSummation(theta).velocity(tg, p[:-1], p[1:], g, np.full(n, 0.01), pp, al, sg)
        errs.append(_rel_errors(approx, exact)[0])
    assert errs[1] < 0.5 * errs[0]
    assert errs[1] < 3e-3


def test_tree_with_tiny_theta_is_direct():
    # With theta -> 0 no cell is expanded: the tree sum is the direct sum to round-off.
    rng = np.random.default_rng(5)
    a = rng.random((300, 3))
    b = a + 0.05 * rng.standard_normal((300, 3))
    g = rng.standard_normal(300)
    pp, al = rng.random((100, 3)), rng.standard_normal((100, 3))
    tg = rng.random((50, 3))
    exact = bs.filament_velocity(tg, a, b, g, 0.01) + bs.particle_velocity(tg, pp, al, 0.03)
    approx = TreeSummation(1e-9, leaf_size=4).velocity(tg, a, b, g, np.full(300, 0.01), pp, al, np.full(100, 0.03))
    assert np.abs(approx - exact).max() < 1e-11 * np.abs(exact).max()
