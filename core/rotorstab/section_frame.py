"""The deformed section frame: one definition of the section axes and their motion for every role.

The structural solver describes a section by the displacement ``u`` of its
reference point on the pitch axis and the rotation vector ``phi`` that turns
its undeformed, pitched frame ``E0`` into the deformed one; the aerodynamic
fidelities need the deformed axes and the velocities the air sees.  Both
sides use the definitions below, so a plugin never builds its own axes
(docs/kinematics.md has the derivation).

Undeformed blade (rotating hub frame of the blade, :mod:`rotorstab.kinematics`):
the pitch bearing is at ``(e, 0, 0)``, ``e`` the hub radius; the pitch axis
``a_p = (cos beta_p, 0, sin beta_p)`` is tilted up by the precone ``beta_p``;
the blade outboard of the bearing is drooped by ``beta_d`` (tip down) and
turned with the collective ``theta_0`` about ``a_p``; the section at arc
length ``s`` is further turned by the built-in twist about the blade axis:

    B    = R(a_p, theta_0) Ry(-(beta_p - beta_d))                 columns: blade axis, chord, normal
    E0(s) = R(B e_x, twist(e + s)) B
    x0(s) = (e, 0, 0) + s B e_x

An aerodynamic station at radius ``r`` is at arc length ``s = r - e``.

Deformed section (exact, any rotation size):

    E = exp([phi]x) E0,     x = x0 + u,

with columns ``e1`` (span), ``e2`` (chord, towards the leading edge), ``e3``
(normal, up at zero pitch).  With ``omega`` the angular velocity of the
section relative to the rotating hub (``dE/dt = [omega]x E``, the
``angular_velocity`` of :class:`~rotorstab.kinematics.SectionMotion`) and the
rotor turning at ``Omega`` about ``+z``:

    V     = du/dt + Omega e_z x x           velocity of the reference point (inertial, hub components)
    V'    = d2u/dt2 + Omega e_z x du/dt     its time derivative in the rotating frame
    Omega_s = Omega e_z + omega             angular velocity of the section (inertial)

An aerodynamic model with the air velocity ``V_air`` (hub components) at the
section then has the relative velocity ``W = V_air - V``, the chordwise and
normal components ``w_c = W . e2``, ``w_n = W . e3``, their rotating-frame
rates ``d(W . e_k)/dt = W' . e_k + W . (omega x e_k)`` and the pitch rate
``Omega_s . e1`` (the rotation of the chord line relative to the air, which is
what thin-airfoil theory's 3/4-chord rule and apparent mass need).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from rotorstab import so3
from rotorstab.kinematics import SectionMotion
from rotorstab.rotor import Rotor

__all__ = ["UndeformedSections", "SectionFrame", "undeformed_sections", "section_frame"]


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix about a unit ``axis`` by ``angle`` (rad)."""
    a = np.asarray(axis, dtype=float)
    return so3.exp(angle * a / np.linalg.norm(a))


@dataclass(frozen=True)
class UndeformedSections:
    """Undeformed, pitched sections of one blade at some radii.

    Attributes
    ----------
    radius : ndarray (n,)
        Station radii ``r`` (m); arc length ``s = r - e`` along the blade axis.
    position : ndarray (n, 3)
        Reference point on the pitch axis ``x0`` (m), hub frame.
    axes : ndarray (n, 3, 3)
        ``E0``: columns span, chord (towards the leading edge) and normal, hub frame.
    base : ndarray (3, 3)
        ``B``: the pitched, drooped frame before the built-in twist.
    blade_axis : ndarray (3,)
        Unit vector along the straight undeformed blade (``B e_x``).
    pitch_axis : ndarray (3,)
        Unit pitch-bearing axis ``a_p``.
    """

    radius: np.ndarray
    position: np.ndarray
    axes: np.ndarray
    base: np.ndarray
    blade_axis: np.ndarray
    pitch_axis: np.ndarray


def undeformed_sections(rotor: Rotor, collective: float, radii: np.ndarray) -> UndeformedSections:
    """The undeformed sections ``x0``, ``E0`` at ``radii`` (m) for a collective (rad); module docstring."""
    radii = np.atleast_1d(np.asarray(radii, dtype=float))
    pitch_axis = np.array([np.cos(rotor.precone), 0.0, np.sin(rotor.precone)])
    cone = rotor.precone - rotor.droop
    unpitched = np.array([[np.cos(cone), 0.0, -np.sin(cone)], [0.0, 1.0, 0.0], [np.sin(cone), 0.0, np.cos(cone)]])
    base = _axis_rotation(pitch_axis, collective) @ unpitched
    blade_axis = base[:, 0]
    twist = np.asarray(rotor.twist(radii), dtype=float).reshape(radii.shape)
    axes = so3.exp(twist[:, None] * blade_axis) @ base
    s = radii - rotor.hub_radius
    position = np.array([rotor.hub_radius, 0.0, 0.0]) + s[:, None] * blade_axis
    return UndeformedSections(radii, position, axes, base, blade_axis, pitch_axis)


@dataclass(frozen=True)
class SectionFrame:
    """The deformed sections of every blade at one instant (module docstring for the equations).

    Arrays have the shape ``(n_blade, n_station, 3)`` (``axes``: ``(..., 3, 3)``),
    hub-frame components of each blade's rotating frame.

    Attributes
    ----------
    position : ndarray
        Reference point on the pitch axis ``x = x0 + u`` (m).
    axes : ndarray
        ``E = exp([phi]x) E0``; ``axes[..., :, 0]`` span, ``[..., :, 1]`` chord
        (towards the leading edge), ``[..., :, 2]`` normal.
    velocity : ndarray
        ``V``: inertial velocity of the reference point (m/s).
    velocity_rate : ndarray
        ``V'``: rotating-frame time derivative of ``V`` (m/s^2).
    angular_velocity, angular_acceleration : ndarray
        ``omega`` relative to the rotating hub (rad/s) and its rate (rad/s^2).
    pitch_rate : ndarray (n_blade, n_station)
        ``(Omega e_z + omega) . e1`` (rad/s): rotation rate of the chord line relative to the air.
    pitch_acceleration : ndarray (n_blade, n_station)
        Time derivative of ``pitch_rate`` (rad/s^2): ``omega' . e1 + Omega e_z . (omega x e1)``.
    rotor_speed : float
        ``Omega`` (rad/s); the section's inertial angular velocity is ``Omega e_z + omega``.
    """

    position: np.ndarray
    axes: np.ndarray
    velocity: np.ndarray
    velocity_rate: np.ndarray
    angular_velocity: np.ndarray
    angular_acceleration: np.ndarray
    pitch_rate: np.ndarray
    pitch_acceleration: np.ndarray
    rotor_speed: float

    @property
    def span(self) -> np.ndarray:
        return self.axes[..., :, 0]

    @property
    def chord(self) -> np.ndarray:
        return self.axes[..., :, 1]

    @property
    def normal(self) -> np.ndarray:
        return self.axes[..., :, 2]


@numba.njit(cache=True)
def _frames(x0, e0, omega, disp, rot, vel, acc, angvel, angacc, position, axes, velocity, velocity_rate,
            pitch_rate, pitch_acceleration):
    """Fill the frame arrays for every blade and station (the equations of the module docstring)."""
    n_blade, n_station = disp.shape[0], disp.shape[1]
    r = np.empty((3, 3))
    for b in range(n_blade):
        for s in range(n_station):
            p0, p1, p2 = rot[b, s, 0], rot[b, s, 1], rot[b, s, 2]
            t2 = p0 * p0 + p1 * p1 + p2 * p2
            if t2 < 1e-8:
                ca = 1.0 - t2 / 6.0
                cb = 0.5 - t2 / 24.0
            else:
                t = np.sqrt(t2)
                ca = np.sin(t) / t
                cb = (1.0 - np.cos(t)) / t2
            # Rodrigues: I + a [p] + b [p]^2, with [p]^2 = p p^T - |p|^2 I
            r[0, 0] = 1.0 + cb * (p0 * p0 - t2)
            r[1, 1] = 1.0 + cb * (p1 * p1 - t2)
            r[2, 2] = 1.0 + cb * (p2 * p2 - t2)
            r[0, 1] = -ca * p2 + cb * p0 * p1
            r[1, 0] = ca * p2 + cb * p0 * p1
            r[0, 2] = ca * p1 + cb * p0 * p2
            r[2, 0] = -ca * p1 + cb * p0 * p2
            r[1, 2] = -ca * p0 + cb * p1 * p2
            r[2, 1] = ca * p0 + cb * p1 * p2
            for i in range(3):
                for j in range(3):
                    axes[b, s, i, j] = r[i, 0] * e0[s, 0, j] + r[i, 1] * e0[s, 1, j] + r[i, 2] * e0[s, 2, j]
                position[b, s, i] = x0[s, i] + disp[b, s, i]
            velocity[b, s, 0] = vel[b, s, 0] - omega * position[b, s, 1]
            velocity[b, s, 1] = vel[b, s, 1] + omega * position[b, s, 0]
            velocity[b, s, 2] = vel[b, s, 2]
            velocity_rate[b, s, 0] = acc[b, s, 0] - omega * vel[b, s, 1]
            velocity_rate[b, s, 1] = acc[b, s, 1] + omega * vel[b, s, 0]
            velocity_rate[b, s, 2] = acc[b, s, 2]
            w0, w1, w2 = angvel[b, s, 0], angvel[b, s, 1], angvel[b, s, 2]
            s0, s1, s2 = axes[b, s, 0, 0], axes[b, s, 1, 0], axes[b, s, 2, 0]
            pitch_rate[b, s] = omega * s2 + w0 * s0 + w1 * s1 + w2 * s2
            pitch_acceleration[b, s] = (angacc[b, s, 0] * s0 + angacc[b, s, 1] * s1 + angacc[b, s, 2] * s2
                                        + omega * (w0 * s1 - w1 * s0))  # Omega (omega x e1)_z


def section_frame(motion: SectionMotion, sections: UndeformedSections, rotor_speed: float) -> SectionFrame:
    """The deformed sections of ``motion`` (SectionMotion at the radii of ``sections``) at ``rotor_speed`` (rad/s)."""
    n_blade, n_station = motion.n_blade, motion.n_station
    if n_station != sections.radius.size:
        raise ValueError(f"the motion has {n_station} stations; the sections {sections.radius.size}")
    shape = (n_blade, n_station, 3)
    position, velocity, velocity_rate = np.empty(shape), np.empty(shape), np.empty(shape)
    axes = np.empty(shape + (3,))
    pitch_rate, pitch_acceleration = np.empty(shape[:2]), np.empty(shape[:2])
    angvel = np.ascontiguousarray(motion.angular_velocity)
    angacc = np.ascontiguousarray(motion.angular_acceleration)
    _frames(np.ascontiguousarray(sections.position), np.ascontiguousarray(sections.axes), float(rotor_speed),
            np.ascontiguousarray(motion.displacement), np.ascontiguousarray(motion.rotation),
            np.ascontiguousarray(motion.velocity), np.ascontiguousarray(motion.acceleration), angvel, angacc,
            position, axes, velocity, velocity_rate, pitch_rate, pitch_acceleration)
    return SectionFrame(position, axes, velocity, velocity_rate, angvel, angacc, pitch_rate, pitch_acceleration,
                        float(rotor_speed))
