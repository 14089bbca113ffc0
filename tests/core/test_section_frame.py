"""The shared section frame, checked against kinematics derived independently of it.

References (none shares code with :mod:`rotorstab.so3` or :mod:`rotorstab.section_frame`):

* rotations: the matrix exponential of ``scipy.linalg.expm`` and finite differences in time of it
  (the angular velocity is the axial vector of ``dE/dt E^T``, Goldstein, *Classical Mechanics*, sec. 4.8);
* point velocities: central differences in time of the inertial positions ``X(t) = Rz(Omega t) x(t)``
  of the material points of a rigid section, rotated back to the rotating frame;
* angles of attack: ``atan2(W . e3, -W . e2)`` with ``W`` the air velocity relative to those points
  (blade-element kinematics, Leishman 2006, sec. 3.2), and the 3/4-chord rule
  ``alpha_34 = alpha + theta_dot c (3/4 - x_pa) / V`` with ``theta_dot`` the inertial rotation rate of
  the chord line (Theodorsen 1935; Katz & Plotkin 2001, sec. 13.8).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from rotorstab import so3
from rotorstab.kinematics import OperatingCondition, SectionMotion
from rotorstab.rotor import Rotor
from rotorstab.section_frame import section_frame, undeformed_sections

OMEGA = 104.72  # rad/s (1000 rpm)
RNG = np.random.default_rng(7)


def skew(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def vee(m):
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def rz(psi):
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_so3_against_matrix_exponential():
    for w in [np.zeros(3), np.array([1e-6, -2e-6, 3e-7]), np.array([0.3, -0.2, 0.5]), RNG.normal(size=3)]:
        np.testing.assert_allclose(so3.exp(w), expm(skew(w)), atol=1e-14)
        np.testing.assert_allclose(so3.log(so3.exp(w)), w, atol=1e-12)
        # angular velocity of exp([w(t)]) for w(t) = w + t w_dot: axial vector of dE/dt E^T, central difference
        w_dot = RNG.normal(size=3)
        h = 1e-6
        e_dot = (expm(skew(w + h * w_dot)) - expm(skew(w - h * w_dot))) / (2 * h)
        omega = vee(e_dot @ expm(skew(w)).T)
        np.testing.assert_allclose(so3.left_jacobian(w) @ w_dot, omega, atol=1e-8)
        np.testing.assert_allclose(so3.left_jacobian_inverse(w) @ so3.left_jacobian(w), np.eye(3), atol=1e-12)
        # a spin dw applied to exp([w]) changes the rotation vector by J^-1 dw (first order)
        dw = 1e-7 * RNG.normal(size=3)
        np.testing.assert_allclose((so3.log(expm(skew(dw)) @ so3.exp(w)) - w) / 1e-7,
                                   so3.left_jacobian_inverse(w) @ dw / 1e-7, atol=1e-6)


def make_rotor(precone=0.0, droop=0.0, twist=0.0) -> Rotor:
    return Rotor.from_dict({"blades": 2, "hub_radius": 0.091, "blade_length": 0.8705, "chord": 0.0864,
                            "airfoil": {"lift_slope": 5.73, "cd0": 0.0079}, "pitch_axis": 0.25,
                            "precone": precone, "droop": droop, "twist": twist})


def test_undeformed_geometry():
    # Precone alone: the blade and pitch axes coincide, tilted up by the precone; the chord stays along +y
    # at zero pitch (rotor geometry of docs/kinematics.md).
    beta = np.radians(3.0)
    sec = undeformed_sections(make_rotor(precone=3.0), 0.0, np.array([0.5]))
    np.testing.assert_allclose(sec.blade_axis, [np.cos(beta), 0.0, np.sin(beta)], atol=1e-15)
    np.testing.assert_allclose(sec.axes[0][:, 1], [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(sec.position[0], [0.091 + 0.409 * np.cos(beta), 0.0, 0.409 * np.sin(beta)])
    # Pitch 8 deg on an untilted blade: the chord line turns nose up about +x.
    th = np.radians(8.0)
    sec = undeformed_sections(make_rotor(), th, np.array([0.5]))
    np.testing.assert_allclose(sec.axes[0], [[1, 0, 0], [0, np.cos(th), -np.sin(th)], [0, np.sin(th), np.cos(th)]],
                               atol=1e-15)


def prescribed(t, n_station):
    """A finite deformation and its exact rates: u = u0 + u1 sin(nu t), phi = phi0 + phi1 sin(nu t)."""
    nu = 40.0
    u0 = np.array([0.002, -0.01, 0.04])[None] * np.linspace(0.3, 1.0, n_station)[:, None]
    u1 = np.array([0.0005, 0.004, -0.006])[None] * np.ones((n_station, 1))
    phi0 = np.array([0.05, -0.12, 0.04])[None] * np.ones((n_station, 1))
    phi1 = np.array([0.02, 0.03, -0.05])[None] * np.ones((n_station, 1))
    u = u0 + u1 * np.sin(nu * t)
    du = u1 * nu * np.cos(nu * t)
    ddu = -u1 * nu**2 * np.sin(nu * t)
    phi = phi0 + phi1 * np.sin(nu * t)
    return u, du, ddu, phi


def orientation(phi):
    return np.array([expm(skew(p)) for p in phi])


def independent_angular_velocity(t, n_station, h=1e-6):
    """omega (relative to the hub) and its rate by central differences of expm of the prescribed phi(t)."""
    def omega_at(tt):
        e_plus, e_minus = (orientation(prescribed(tt + d, n_station)[3]) for d in (h, -h))
        e_dot = (e_plus - e_minus) / (2 * h)
        return np.array([vee(ed @ e.T) for ed, e in zip(e_dot, orientation(prescribed(tt, n_station)[3]),
                                                          strict=True)])
    return omega_at(t), (omega_at(t + 1e-4) - omega_at(t - 1e-4)) / 2e-4


def motion_at(t, n_station):
    u, du, ddu, phi = prescribed(t, n_station)
    om, om_dot = independent_angular_velocity(t, n_station)
    return SectionMotion(u[None], phi[None], du[None], om[None], ddu[None], om_dot[None])


def inertial_point(rotor, collective, radii, t, offset):
    """Inertial positions of the points ``x_pa + offset * e2`` of the prescribed deformed sections."""
    u, _, _, phi = prescribed(t, radii.size)
    sec = undeformed_sections(rotor, collective, radii)
    axes = orientation(phi) @ sec.axes
    local = sec.position + u + offset[:, None] * axes[:, :, 1]
    return local @ rz(OMEGA * t).T


def test_frame_velocities_against_finite_differences():
    rotor = make_rotor(precone=2.0, droop=1.0, twist={"r": [0.091, 0.9615], "values": [4.0, -4.0]})
    radii = np.linspace(0.2, 0.95, 5)
    collective = np.radians(7.0)
    t, h = 0.013, 1e-6
    frame = section_frame(motion_at(t, radii.size), undeformed_sections(rotor, collective, radii), OMEGA)
    for offset in (0.0, -0.5 * 0.0864, 0.3):  # pitch axis, 3/4 chord, a point far ahead
        off = np.full(radii.size, offset)
        v_inertial = (inertial_point(rotor, collective, radii, t + h, off)
                      - inertial_point(rotor, collective, radii, t - h, off)) / (2 * h)
        expected = v_inertial @ rz(OMEGA * t)  # rotating-frame components: R^T v
        w_section = np.array([0.0, 0.0, OMEGA]) + frame.angular_velocity[0]
        got = frame.velocity[0] + np.cross(w_section, off[:, None] * frame.chord[0])
        np.testing.assert_allclose(got, expected, rtol=0, atol=2e-7)
    # pitch rate: the inertial rotation rate of the chord line about the span, from finite differences of
    # the inertial chord direction: d(e2)/dt . e3 = (Omega_s x e2) . e3 = Omega_s . e1
    def chord_inertial(tt):
        _, _, _, phi = prescribed(tt, radii.size)
        axes = orientation(phi) @ undeformed_sections(rotor, collective, radii).axes
        return axes[:, :, 1] @ rz(OMEGA * tt).T, axes[:, :, 2] @ rz(OMEGA * tt).T
    e2_dot = (chord_inertial(t + h)[0] - chord_inertial(t - h)[0]) / (2 * h)
    theta_dot = np.einsum("ni,ni->n", e2_dot, chord_inertial(t)[1])
    np.testing.assert_allclose(frame.pitch_rate[0], theta_dot, atol=1e-7)
    # its rate, by central differences of the same
    rates = []
    for tt in (t + 1e-4, t - 1e-4):
        rates.append(section_frame(motion_at(tt, radii.size), undeformed_sections(rotor, collective, radii),
                                   OMEGA).pitch_rate[0])
    # (truncation of the nested differences: ~3e-6 relative)
    np.testing.assert_allclose(frame.pitch_acceleration[0], (rates[0] - rates[1]) / 2e-4, rtol=1e-5)


def test_llfw_section_kinematics_use_the_shared_frame():
    from rotorstab_llfw.lifting_line import BladeGeometry, angle_of_attack, relative_velocity, section_state

    rotor = make_rotor(precone=2.0, twist={"r": [0.091, 0.9615], "values": [4.0, -4.0]})
    geom = BladeGeometry.from_rotor(rotor, 6)
    cond = OperatingCondition(rotor_speed=OMEGA, collective_pitch=np.radians(6.0))
    t, h = 0.004, 1e-6
    motion = motion_at(t, geom.stations.size)
    # state at t for the one blade given; the blade's azimuth is psi = Omega t + 2 pi (blade 1 of 1)
    state = section_state(geom, cond, motion, t)
    frame = section_frame(motion, undeformed_sections(rotor, cond.collective_pitch, geom.stations), OMEGA)
    np.testing.assert_allclose(state.e_span, frame.span, atol=1e-15)
    np.testing.assert_allclose(state.e_chord, frame.chord, atol=1e-15)
    np.testing.assert_allclose(state.e_normal, frame.normal, atol=1e-15)
    # 3/4-chord velocity against finite differences of the inertial position of that material point
    off = np.full(geom.stations.size, (rotor.pitch_axis - 0.75) * 0.0864)
    v_in = (inertial_point(rotor, cond.collective_pitch, geom.stations, t + h, off)
            - inertial_point(rotor, cond.collective_pitch, geom.stations, t - h, off)) / (2 * h)
    np.testing.assert_allclose(state.v_34[0], v_in @ rz(OMEGA * t), atol=2e-7)
    # angle of attack of a uniform downwash of 3 m/s, against atan2(W.e3, -W.e2) of the independent geometry
    down = np.zeros((1, geom.stations.size, 3))
    down[..., 2] = -3.0
    rot_blade = state.rot[0]
    w = relative_velocity(state, down @ rot_blade.T, cond, state.v_34)
    _, _, _, phi = prescribed(t, geom.stations.size)
    axes = orientation(phi) @ undeformed_sections(rotor, cond.collective_pitch, geom.stations).axes
    w_ref = np.array([0.0, 0.0, -3.0]) - v_in @ rz(OMEGA * t)
    alpha_ref = np.arctan2(np.einsum("ni,ni->n", w_ref, axes[:, :, 2]), -np.einsum("ni,ni->n", w_ref, axes[:, :, 1]))
    np.testing.assert_allclose(angle_of_attack(state, w)[0], alpha_ref, atol=1e-8)


def test_bem_angles_of_a_deformed_moving_section():
    from rotorstab_bem.plugin import BEMAerodynamics

    rotor = make_rotor(twist={"r": [0.091, 0.9615], "values": [4.0, -4.0]})
    cond = OperatingCondition(rotor_speed=OMEGA, collective_pitch=np.radians(6.0), speed_of_sound=340.0)
    aero = BEMAerodynamics(stations=8, inflow="uniform", dynamic_inflow="none", section_model="quasi_steady",
                           compressibility=False)
    radii = aero.stations(rotor)
    n = radii.size
    t, h = 0.004, 1e-6
    start = motion_at(0.0, n)
    v = float(aero.steady(rotor, cond, SectionMotion(start.displacement, start.rotation)).induced_velocity[0])
    sim = aero.simulation(rotor, cond, SectionMotion(start.displacement, start.rotation), t)
    motion = motion_at(t, n)
    sim.advance(t, SectionMotion(*(np.repeat(getattr(motion, k), 2, axis=0) for k in (
        "displacement", "rotation", "velocity", "angular_velocity", "acceleration", "angular_acceleration"))))
    d = sim.diagnostics()
    # blade 0 of the simulation: independent kinematics of the pitch-axis point
    vp = (inertial_point(rotor, cond.collective_pitch, radii, t + h, np.zeros(n))
          - inertial_point(rotor, cond.collective_pitch, radii, t - h, np.zeros(n))) / (2 * h) @ rz(OMEGA * t)
    _, _, _, phi = prescribed(t, n)
    axes = orientation(phi) @ undeformed_sections(rotor, cond.collective_pitch, radii).axes
    w = np.array([0.0, 0.0, -v]) - vp
    wc, wn = np.einsum("ni,ni->n", w, axes[:, :, 1]), np.einsum("ni,ni->n", w, axes[:, :, 2])
    alpha = np.arctan2(wn, -wc)
    np.testing.assert_allclose(d["alpha"][0], alpha, atol=1e-8)
    np.testing.assert_allclose(d["speed"][0], np.hypot(wc, wn), rtol=1e-8)
    # 3/4-chord angle with the chord line's inertial rotation rate about the span
    def chord_normal(tt):
        _, _, _, p = prescribed(tt, n)
        ax = orientation(p) @ undeformed_sections(rotor, cond.collective_pitch, radii).axes
        return ax[:, :, 1] @ rz(OMEGA * tt).T, ax[:, :, 2] @ rz(OMEGA * tt).T
    theta_dot = np.einsum("ni,ni->n", (chord_normal(t + h)[0] - chord_normal(t - h)[0]) / (2 * h), chord_normal(t)[1])
    alpha_34 = alpha + theta_dot * 0.0864 * (0.75 - rotor.pitch_axis) / np.hypot(wc, wn)
    np.testing.assert_allclose(d["alpha_effective"][0], alpha_34, atol=1e-8)
    assert np.ptp(theta_dot) > 0 and np.all(np.abs(theta_dot) > 0.1)  # the check sees a real pitch rate


STIFF_STRUCTURE = {
    "elements": 4, "mass_per_length": 0.25,
    "stiffness": {"EA": 2e6, "GA2": 5e5, "GA3": 5e5, "EI_flap": 1e4, "EI_lag": 1e4, "GJ": 1e4},
    "inertia": {"flap": 1e-8, "lag": 1e-8},
    "root_joint": {"pitch": {"stiffness": 50.0}, "flap": {"stiffness": 59.0, "position": "outboard"},
                   "lag": {"stiffness": 1228.0, "position": "outboard"}},
}


@pytest.mark.parametrize("phi", [np.array([0.0, 0.1, 0.05]), np.array([0.2, 0.1, -0.3])])
def test_root_joint_spin_is_the_rotation_vector_law(phi):
    """Timoshenko root joint: angles phi_j turn the root by exp([sum phi_j a_j]) (the springs act on phi_j), so a
    change of phi_j spins the root by the axial vector of dR/dphi_j R^T, here by finite differences of expm."""
    from rotorstab_timoshenko.assembly import BladeModel

    rotor = Rotor.from_dict({**make_rotor().data, "structure": STIFF_STRUCTURE})
    model = BladeModel(rotor, collective=np.radians(8.0))
    axes = model.joint.axes
    h = 1e-7
    got = model.root_map_at(phi)
    for j in range(len(phi)):
        dphi = np.zeros(len(phi))
        dphi[j] = h
        spin = vee((expm(skew(axes.T @ (phi + dphi))) - expm(skew(axes.T @ (phi - dphi)))) / (2 * h)
                   @ expm(skew(axes.T @ phi)).T)
        np.testing.assert_allclose(got[3:, j], spin, atol=1e-7)
        np.testing.assert_allclose(got[:3, j], 0.0)
