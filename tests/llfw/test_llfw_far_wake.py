"""The hover far-wake closure of the llfw plugin: the vortex cylinder against its closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from rotorstab_llfw import biot_savart as bs
from rotorstab_llfw.far_wake import VortexCylinder, momentum_strength

R = 0.9615
CYL = VortexCylinder(top=-2.0 * R, radius=0.78 * R, strength=6.5, rotor_radius=R)


def _velocity(cyl: VortexCylinder, points: np.ndarray) -> np.ndarray:
    return bs.filament_velocity(points, *cyl.filaments())


@pytest.mark.parametrize("height", [0.5, 1.0, 2.0, 4.0])
def test_axial_velocity_on_the_axis_above_a_semi_infinite_cylinder(height):
    # Reference: Biot-Savart integral of a semi-infinite cylinder of azimuthal vorticity gamma,
    # radius a, on its axis at a height h above its end (Branlard & Gaunaa 2015, eq. 15; the
    # solenoid of elementary magnetostatics): u_z = -gamma/2 (1 - h / sqrt(h^2 + a^2)).
    h = height * R
    point = np.array([[0.0, 0.0, CYL.top + h]])
    exact = -0.5 * CYL.strength * (1.0 - h / np.hypot(h, CYL.radius))
    u = _velocity(CYL, point)[0]
    # tolerance 0.3 % of gamma (the scale of the inflow it adds): 24-sided rings, strips from 0.05 R
    assert u[2] == pytest.approx(exact, abs=3e-3 * CYL.strength)
    assert np.hypot(u[0], u[1]) < 1e-9 * CYL.strength


@pytest.mark.parametrize("depth", [0.0, 0.5, 1.0])
def test_axial_velocity_on_the_axis_inside(depth):
    # Reference: same closed form below the end, u_z = -gamma/2 (1 + h / sqrt(h^2 + a^2)) at a depth
    # h below it: gamma/2 at the end plane's centre, tending to gamma (the infinite solenoid).
    # (The strips grow with depth: the closure is meant for the field above it, where the free
    # wake and the blades are; no particle lives inside it.)
    h = depth * R
    exact = -0.5 * CYL.strength * (1.0 + h / np.hypot(h, CYL.radius))
    u = _velocity(CYL, np.array([[0.0, 0.0, CYL.top - h]]))[0, 2]
    assert u == pytest.approx(exact, abs=3e-3 * CYL.strength)


def test_momentum_strength_of_uniform_circulation():
    # Reference: momentum theory, T = rho pi R_w^2 w_inf^2 with w_inf = gamma, and Kutta-Joukowski
    # thrust of uniform circulation Gamma on N blades from r0 to R: T = N rho Omega Gamma (R^2 - r0^2)/2.
    n_blade, gamma_b, omega, r0, rw = 2, 1.5, 104.72, 0.091, 0.78 * R
    edges = np.linspace(r0, R, 9)
    strength = momentum_strength(np.full((n_blade, 8), gamma_b), edges, omega, rw)
    thrust_over_rho = n_blade * omega * gamma_b * (R**2 - r0**2) / 2.0
    assert strength == pytest.approx(np.sqrt(thrust_over_rho / (np.pi * rw**2)), rel=1e-12)
    assert momentum_strength(np.full((n_blade, 8), -gamma_b), edges, omega, rw) == 0.0


def _helix_wake(dt: float, omega: float, steps: np.ndarray, tags: np.ndarray):
    """A wake whose particles lie on known helices: tag t at age m dt sits at radius 0.7 + 0.1 t,
    azimuth psi_t - Omega m dt (emitted by a blade turning at Omega) and height -0.2 m dt."""
    from rotorstab_llfw.wake import WakeState

    age = steps * dt
    rad = 0.7 + 0.1 * tags
    psi = np.pi * tags - omega * age
    pos = np.stack([rad * np.cos(psi), rad * np.sin(psi), -0.2 * age], axis=-1)
    nodes = np.zeros((1, 3, 2, 3))
    nodes[0, :, 1, 0] = 1.0
    nodes[0, :, :, 2] = -0.01 * np.arange(3)[:, None]
    return WakeState(nodes=nodes, gamma=np.zeros((1, 2, 1)), row_age=np.arange(3) * dt,
                     gamma_converted=np.zeros((1, 1)), particle_position=pos, particle_alpha=np.zeros_like(pos),
                     particle_sigma=np.full(age.size, 0.1), particle_age=age, particle_tag=tags), pos

def test_frozen_wake_is_the_periodic_state_turned_with_the_rotor():
    # Reference: hover periodicity (the wake is steady in the rotating frame): the particle of age
    # (m + k) dt at time k dt is where the state at time 0 has its particle of that age, turned by
    # Omega k dt; here the exact helix of _helix_wake.  A particle missing from the state (one of tag
    # 1 at age 7 dt) is filled in on the same helix, and a group's particles leave past its oldest age.
    from rotorstab_llfw.frozen_wake import FrozenWakeGeometry
    from rotorstab_llfw.lifting_line import rotation_z

    dt, omega = 1e-3, 100.0
    steps = np.concatenate([np.arange(5, 20), np.delete(np.arange(5, 15), 2)])
    tags = np.concatenate([np.zeros(15, int), np.ones(9, int)])
    wake, _ = _helix_wake(dt, omega, steps, tags)
    frozen = FrozenWakeGeometry(wake, dt, omega)
    k = 3
    query_steps = np.concatenate([np.arange(5, 22), np.arange(5, 16)])
    query_tags = np.concatenate([np.zeros(17, int), np.ones(11, int)])
    keep, pos = frozen.particles(query_steps * dt, query_tags, k * dt)
    expect_keep = np.concatenate([np.arange(5, 22) <= 19, np.arange(5, 16) <= 14])
    assert np.array_equal(keep, expect_keep)
    _, exact = _helix_wake(dt, omega, query_steps[keep], query_tags[keep])
    np.testing.assert_allclose(pos, exact @ rotation_z(omega * k * dt).T, atol=1e-12)
    # the lattice: the state's rows turned, and one extrapolated row for the conversion
    nodes = frozen.nodes(k * dt)
    np.testing.assert_allclose(nodes[:, :3], wake.nodes @ rotation_z(omega * k * dt).T, atol=1e-15)
    np.testing.assert_allclose(nodes[0, 3, :, 2], -0.03, atol=1e-15)


HUB = VortexCylinder(top=-2.0 * R, radius=0.78 * R, strength=0.0, rotor_radius=R, hub_circulation=-1.3,
                     hub_core=0.05 * R)


def _hub_velocity(points: np.ndarray) -> np.ndarray:
    start, end, gam, core = HUB.filaments()
    hub = gam != 0.0  # the cylinder's rings carry 0 here
    return bs.filament_velocity(points, start[hub], end[hub], gam[hub], core[hub])


@pytest.mark.parametrize(("height", "distance"), [(0.5, 0.2), (0.0, 0.3), (-0.5, 0.2), (2.0, 0.5)])
def test_hub_vortex_swirl_against_the_semi_infinite_line(height, distance):
    # Reference: Biot-Savart of a straight vortex with one end at infinity (Katz & Plotkin 2001, ch. 2):
    # at a distance rho from the line and a height h above its end the velocity is azimuthal,
    # u_theta = Gamma / (4 pi rho) (1 - h / sqrt(h^2 + rho^2)), right-handed about the line (pointing down).
    # Outside the core (rho >= 4 core radii, Vatistas n = 2: 1 - rho^2/sqrt(rho^4 + rc^4) < 4e-3) and
    # 40 R long (the missing rest adds Gamma rho / (8 pi (40 R)^2)): within 0.5 %.
    h, rho = height * R, distance * R
    point = np.array([[rho, 0.0, HUB.top + h]])
    exact = HUB.hub_circulation / (4.0 * np.pi * rho) * (1.0 - h / np.hypot(h, rho))
    u = _hub_velocity(point)[0]
    # about -e_z, right-handed: at +x the velocity points along -y for a positive circulation
    assert -u[1] == pytest.approx(exact, rel=5e-3)
    assert abs(u[0]) < 1e-12 and abs(u[2]) < 1e-12


def test_hub_vortex_against_quadrature_of_biot_savart():
    # Reference: direct numerical quadrature (Gauss-Legendre on a mapped semi-infinite interval) of the
    # Biot-Savart integral u = Gamma/(4 pi) int dl x (x - y)/|x - y|^3 of a singular line along -e_z from
    # the top, at points off the axis, independent of the filament kernel.
    t, w = np.polynomial.legendre.leggauss(400)
    s = 0.5 * (t + 1.0)  # in (0, 1); depth below the top z = L s / (1 - s)
    length_scale = R
    depth = length_scale * s / (1.0 - s)
    jac = 0.5 * w * length_scale / (1.0 - s) ** 2
    points = np.array([[0.3 * R, 0.1 * R, HUB.top + 0.4 * R], [-0.2 * R, 0.25 * R, HUB.top - 0.3 * R]])
    for x in points:
        y = np.stack([np.zeros_like(depth), np.zeros_like(depth), HUB.top - depth], axis=-1)
        d = x[None] - y
        dl = np.array([0.0, 0.0, -1.0])
        integrand = np.cross(dl, d) / np.linalg.norm(d, axis=1)[:, None] ** 3
        exact = HUB.hub_circulation / (4.0 * np.pi) * (jac[:, None] * integrand).sum(axis=0)
        np.testing.assert_allclose(_hub_velocity(x[None])[0], exact, atol=5e-3 * np.abs(exact).max())


def test_hub_circulation_and_scaling():
    # Reference: Helmholtz / Kelvin: the root trailed filament of a blade carries minus its root panel's bound
    # circulation (lattice_filaments: trailed = Gamma_{j-1} - Gamma_j with Gamma_{-1} = 0), so the merged hub
    # vortex of N blades carries -sum of the root panels'; it scales with the circulation, the sheet strength
    # with its square root (momentum theory, T ~ gamma^2 ~ Gamma).
    from rotorstab_llfw.far_wake import hub_circulation

    g = np.array([[0.4, 0.9, 1.1], [0.5, 0.8, 1.0]])
    assert hub_circulation(g) == pytest.approx(-0.9, rel=1e-14)
    cyl = VortexCylinder(top=-1.0, radius=0.7, strength=4.0, rotor_radius=1.0, hub_circulation=-0.9, hub_core=0.05)
    half = cyl.scaled(0.25)
    assert half.strength == pytest.approx(2.0, rel=1e-14)
    assert half.hub_circulation == pytest.approx(-0.225, rel=1e-14)


def test_local_descent_continues_each_groups_free_descent():
    # far_wake_descent: local.  Reference: the arithmetic mean, computed here group by group, of the free
    # axial velocity given to the particles of the group in the hand-over (ages free_age - blend ... free_age
    # + blend, the blend excluded where it is over); a particle past the blend takes it alone, one inside the blend the
    # linear mix of its own velocity and it; a group without free particles in that window (tag 2) the
    # slipstream's gamma / 2; a group whose free particles rise (tag 3) does not rise (hover: no free stream).
    from types import SimpleNamespace

    from rotorstab_llfw.free_wake_simulation import FreeWakeSimulation, WakeSettings
    from rotorstab_llfw.wake import WakeState

    rev = 0.06
    settings = WakeSettings(near_wake_age=rev, particle_max_age=20 * rev, panels_per_particle=1,
                            particle_core_factor=1.0, particle_stretching=False, integration="heun",
                            circulation_tolerance=1e-6, circulation_max_iterations=10, non_circulatory=False,
                            far_wake_depth=2.0, far_wake_radius=0.78, free_age=4 * rev, far_wake_blend=rev,
                            far_wake_descent="local")
    sim = FreeWakeSimulation.__new__(FreeWakeSimulation)
    sim.settings = settings
    sim.condition = SimpleNamespace(climb_speed=0.0, forward_speed=0.0, shaft_angle=0.0)
    sim.time_step, sim._band_rate = rev / 36, None
    # 4 groups on 2 blades (tag = blade * 4 + group)
    age = np.array([3.2, 3.5, 3.9, 3.6, 3.95, 4.5, 6.0, 3.3, 4.2, 5.5, 2.0, 5.2, 3.4, 4.8]) * rev
    tag = np.array([0, 4, 0, 1, 5, 0, 1, 4, 5, 2, 6, 6, 3, 7])
    # the blade-1 tags carry all four groups, so the group count is that of the state
    wake = WakeState(nodes=np.zeros((2, 2, 2, 3)), gamma=np.zeros((2, 1, 1)), row_age=np.zeros(2),
                     gamma_converted=np.zeros((2, 1)), particle_position=np.zeros((age.size, 3)),
                     particle_alpha=np.zeros((age.size, 3)), particle_sigma=np.full(age.size, 0.1),
                     particle_age=age, particle_tag=tag, far_wake=SimpleNamespace(strength=4.0))
    u = np.zeros((age.size, 3))
    u[:, 0] = 0.3  # horizontal motion of the free particles, not continued
    u[:, 2] = [-1.0, -1.4, -1.2, -0.2, -0.4, -1.9, 9.0, -0.9, -0.6, 9.0, -7.0, 9.0, 0.5, 0.3]
    free, blend = sim._particle_convection(wake)
    np.testing.assert_allclose(free, np.clip(1.0 - (age - 4 * rev) / rev, 0.0, 1.0))
    out = blend(u)
    # window means: group 0 (tags 0, 4; ages 3.2, 3.5, 3.9, 4.5, 3.3 rev): -1.28; group 1 (tags 1, 5; 3.6,
    # 3.95, 4.2): -0.4; group 2: none in the window (2.0 rev too young, 5.5 and 5.2 past the blend) ->
    # -gamma/2 = -2; group 3 (3.4, 4.8): +0.4 -> 0
    rate = {0: -1.28, 1: -0.4, 2: -2.0, 3: 0.0}
    for i in range(age.size):
        f = free[i]
        expect = f * u[i] + (1.0 - f) * np.array([0.0, 0.0, rate[tag[i] % 4]])
        np.testing.assert_allclose(out[i], expect, atol=1e-12)
    assert out[6, 2] == pytest.approx(-0.4) and out[6, 0] == 0.0  # past the blend: the group's rate alone


@pytest.mark.parametrize(("handover", "depth"), [(0.0, 0.5), (0.25, 1.0), (0.5, 0.5), (0.3, 0.1)])
def test_slipstream_acceleration_against_the_cylinder_biot_savart(handover, depth):
    # far_wake_descent: accelerating.  Reference: the axial velocity on the axis of the discretised
    # semi-infinite vortex cylinder starting at the disk (its Biot-Savart sum, checked above against the
    # closed form), at the two depths: its ratio is the growth factor of the slipstream's velocity.  Its
    # range: 1 at the disk, 2 far below (momentum theory: v at the disk, 2 v in the far wake).
    from rotorstab_llfw.free_wake_simulation import slipstream_acceleration

    cyl = VortexCylinder(top=0.0, radius=0.78 * R, strength=6.5, rotor_radius=R)
    u = _velocity(cyl, np.array([[0.0, 0.0, -handover * R], [0.0, 0.0, -depth * R]]))[:, 2]
    factor = slipstream_acceleration(np.array(depth * R), np.array(handover * R), cyl.radius)
    assert factor == pytest.approx(u[1] / u[0], rel=1e-2)
    assert slipstream_acceleration(np.array(1e6), np.array(0.0), cyl.radius) == pytest.approx(2.0, rel=1e-9)


def test_accelerating_descent_scales_each_groups_rate_with_depth():
    # far_wake_descent: accelerating.  Reference: the group rate of the local descent (mean free axial
    # velocity of the group's particles in the hand-over, as in the test above), times the closed-form
    # growth g(z) / g(z_band) of the semi-infinite cylinder's axial velocity, g(z) = 1 + z / sqrt(z^2 + R_w^2)
    # (Branlard & Gaunaa 2015, eq. 15), z_band the mean depth of the group's hand-over particles; a group
    # without hand-over particles at gamma / 2, unscaled.
    from types import SimpleNamespace

    from rotorstab_llfw.free_wake_simulation import FreeWakeSimulation, WakeSettings
    from rotorstab_llfw.wake import WakeState

    rev, rw = 0.06, 0.78
    settings = WakeSettings(near_wake_age=rev, particle_max_age=20 * rev, panels_per_particle=1,
                            particle_core_factor=1.0, particle_stretching=False, integration="heun",
                            circulation_tolerance=1e-6, circulation_max_iterations=10, non_circulatory=False,
                            far_wake_depth=2.0, far_wake_radius=rw, free_age=4 * rev, far_wake_blend=rev,
                            far_wake_descent="accelerating")
    sim = FreeWakeSimulation.__new__(FreeWakeSimulation)
    sim.settings = settings
    sim.condition = SimpleNamespace(climb_speed=0.0, forward_speed=0.0, shaft_angle=0.0)
    sim.time_step, sim._band_rate = rev / 36, None
    # groups 0, 1 on one blade; group 0: two hand-over particles (3.5, 4.5 rev) and one prescribed (7 rev);
    # group 1: only prescribed particles (6, 8 rev)
    age = np.array([3.5, 4.5, 7.0, 6.0, 8.0]) * rev
    tag = np.array([0, 0, 0, 1, 1])
    depth = np.array([0.2, 0.4, 1.5, 1.0, 1.8])
    pos = np.zeros((age.size, 3))
    pos[:, 2] = -depth
    wake = WakeState(nodes=np.zeros((1, 2, 3, 3)), gamma=np.zeros((1, 1, 2)), row_age=np.zeros(2),
                     gamma_converted=np.zeros((1, 2)), particle_position=pos,
                     particle_alpha=np.zeros((age.size, 3)), particle_sigma=np.full(age.size, 0.1),
                     particle_age=age, particle_tag=tag, far_wake=SimpleNamespace(strength=4.0))
    u = np.zeros((age.size, 3))
    u[:, 2] = [-0.6, -1.0, 9.0, 9.0, 9.0]
    free, blend = sim._particle_convection(wake)
    out = blend(u)

    def g(z):
        return 1.0 + z / np.hypot(z, rw)

    rate0 = -0.8 * g(depth) / g(0.3)  # group 0: mean rate -0.8 at the mean hand-over depth 0.3
    for i, expect in ((0, free[0] * u[0, 2] + (1 - free[0]) * rate0[0]),
                      (1, free[1] * u[1, 2] + (1 - free[1]) * rate0[1]), (2, rate0[2]), (3, -2.0), (4, -2.0)):
        assert out[i, 2] == pytest.approx(expect, rel=1e-12)
    assert out[2, 2] < -0.8 * 1.35  # 1.5 R deep: 1.39 times the band's hand-over rate (0.3 R deep)


def test_relaxed_descent_is_the_exponential_mean_of_the_hand_over_rates():
    # far_wake_descent_relaxation.  Reference: the explicit-Euler exponential mean written out here,
    # r_k = r_(k-1) + (dt / tau) (q_k - r_(k-1)), started from the first rate q_1 of each band; a band
    # without particles in the hand-over keeps its mean; none ever: the slipstream's gamma / 2.
    from types import SimpleNamespace

    from rotorstab_llfw.free_wake_simulation import FreeWakeSimulation, WakeSettings
    from rotorstab_llfw.wake import WakeState

    rev = 0.06
    dt, tau = rev / 36, 8 * rev
    settings = WakeSettings(near_wake_age=rev, particle_max_age=20 * rev, panels_per_particle=1,
                            particle_core_factor=1.0, particle_stretching=False, integration="heun",
                            circulation_tolerance=1e-6, circulation_max_iterations=10, non_circulatory=False,
                            far_wake_depth=2.0, far_wake_radius=0.78, free_age=4 * rev, far_wake_blend=rev,
                            far_wake_descent="local", descent_relaxation_time=tau)
    sim = FreeWakeSimulation.__new__(FreeWakeSimulation)
    sim.settings = settings
    sim.condition = SimpleNamespace(climb_speed=0.0, forward_speed=0.0, shaft_angle=0.0)
    sim.time_step, sim._band_rate = dt, None
    # three groups on one blade: group 0 one hand-over particle and one prescribed; group 1 a hand-over
    # particle in the first step only; group 2 prescribed particles only
    tag = np.array([0, 0, 1, 2])

    def step(age, rate_0, rate_1):
        wake = WakeState(nodes=np.zeros((1, 2, 4, 3)), gamma=np.zeros((1, 1, 3)), row_age=np.zeros(2),
                         gamma_converted=np.zeros((1, 3)), particle_position=np.zeros((4, 3)),
                         particle_alpha=np.zeros((4, 3)), particle_sigma=np.full(4, 0.1),
                         particle_age=np.asarray(age) * rev, particle_tag=tag,
                         far_wake=SimpleNamespace(strength=4.0))
        u = np.zeros((4, 3))
        u[:, 2] = [rate_0, 9.0, rate_1, 9.0]
        _, blend = sim._particle_convection(wake)
        blend(2 * u)  # a predictor call: the corrector's velocities are the step's
        return blend(u)[:, 2]

    w = dt / tau
    out = step([3.5, 7.0, 3.6, 7.0], -1.0, -0.5)
    np.testing.assert_allclose(out[[1, 3]], [-1.0, -2.0], rtol=1e-12)  # the first rates; gamma / 2
    out = step([3.5, 7.0, 6.0, 7.0], -2.0, 9.0)
    r0 = -1.0 + w * (-2.0 + 1.0)
    np.testing.assert_allclose(out[[1, 2, 3]], [r0, -0.5, -2.0], rtol=1e-12)
    out = step([3.5, 7.0, 6.0, 7.0], -2.0, 9.0)
    np.testing.assert_allclose(out[1], r0 + w * (-2.0 - r0), rtol=1e-12)
