"""llfw section kinematics in forward flight: the in-plane free stream and shaft tilt (issue 16 item 8, step 1).

The lifting line turns the free stream of the shared convention (``OperatingCondition.free_stream``:
``(V cos alpha_s, 0, V sin alpha_s - V_c)`` in the non-rotating hub frame, ``+X`` aft) into each blade's rotating
frame.  The reference is the hand computation of Johnson (*Helicopter Theory*, 1980, ch. 5; the table of
docs/forward_flight.md): a section at radius ``r`` on an undeformed blade at azimuth ``psi`` sees the tangential
speed ``u_T = Omega r + V cos(alpha_s) sin psi``, the radial speed ``u_R = V cos(alpha_s) cos psi`` (dropped: the
spanwise component) and the axial inflow ``u_P = V_c - V sin(alpha_s)`` down through the disk; its angle of
attack is ``theta + atan2(-u_P, u_T)`` (``atan2`` of the relative velocity, reversed flow included).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorstab import OperatingCondition, Rotor, SectionMotion
from rotorstab_llfw.lifting_line import (
    BladeGeometry,
    angle_of_attack,
    free_stream_vector,
    relative_velocity,
    section_state,
)
from rotorstab_llfw.plugin import LiftingLineFreeWake

#: a four-bladed rotor with the pitch axis at 3/4 chord: the kinematic velocity of the 3/4-chord point of a blade
#: at rest is the rotation's ``Omega r`` alone, so the hand computation needs no chord offset
ROTOR = {"blades": 4, "hub_radius": 0.05, "blade_length": 0.95, "chord": 0.08, "pitch_axis": 0.75,
         "airfoil": "naca0012"}


@pytest.mark.parametrize("shaft_deg, climb", [(-5.0, 0.0), (4.0, 1.5)])
def test_relative_velocity_against_hand_computation(shaft_deg, climb):
    rotor = Rotor.from_dict(ROTOR)
    omega, speed, theta = 100.0, 40.0, math.radians(8.0)
    cond = OperatingCondition(omega, theta, forward_speed=speed, shaft_angle=math.radians(shaft_deg),
                              climb_speed=climb)
    geom = BladeGeometry.from_rotor(rotor, 8, "uniform")
    # four blades at t = 0 are at psi = 90, 180, 270, 360 deg (paper Eq. 7: psi_b = Omega t + 2 pi (b + 1) / N)
    sec = section_state(geom, cond, SectionMotion.zeros(4, 8), 0.0)
    w = relative_velocity(sec, np.zeros((4, 8, 3)), cond, sec.v_34)
    alpha = angle_of_attack(sec, w)
    # hand computation (Johnson 1980 ch. 5), written out with the numbers of this case
    u = speed * math.cos(math.radians(shaft_deg))          # in-plane free stream, aft
    u_p = climb - speed * math.sin(math.radians(shaft_deg))  # axial inflow, down through the disk
    for b, psi_deg in enumerate((90.0, 180.0, 270.0, 0.0)):
        psi = math.radians(psi_deg)
        for k, r in enumerate(geom.stations):
            u_t = omega * r + u * math.sin(psi)
            # rotating frame of the blade (x out, y the direction it moves, z up): the air comes at -u_T y - u_P z
            expected = np.array([0.0, -u_t, -u_p])
            np.testing.assert_allclose(w[b, k], expected, rtol=0, atol=1e-12 * omega * rotor.radius)
            # the same angle (atan2 returns it in (-pi, pi]; the hand formula may exceed pi in reversed flow)
            assert math.remainder(alpha[b, k] - (theta + math.atan2(-u_p, u_t)), 2 * math.pi) == pytest.approx(
                0.0, abs=1e-12)
    # reversed flow on the retreating blade (psi = 270 deg) inboard of r = mu R: the angle of attack is near
    # 180 deg (the air comes from the trailing edge), as the polar (over +-180 deg) is read
    reversed_ = geom.stations < u / omega
    assert reversed_.any()
    assert np.all(np.abs(alpha[2, reversed_]) > math.radians(90.0))
    assert np.all(np.abs(alpha[[0, 1, 3]]) < math.radians(30.0))


def test_free_stream_vector_is_the_shared_convention():
    """The same vector as ``OperatingCondition.free_stream`` (components in the hub frame), and hover's as before."""
    cond = OperatingCondition(100.0, 0.1, forward_speed=30.0, shaft_angle=math.radians(-6.0), climb_speed=2.0)
    fs = cond.free_stream(1.0)
    v = free_stream_vector(cond)
    assert v.tolist() == [fs.in_plane, 0.0, fs.axial]
    # independent: V cos(alpha_s), V sin(alpha_s) - V_c
    np.testing.assert_allclose(v, [30.0 * math.cos(math.radians(-6.0)), 0.0, 30.0 * math.sin(math.radians(-6.0)) - 2.0])
    assert free_stream_vector(OperatingCondition(100.0, 0.1, climb_speed=2.0)).tolist() == [0.0, 0.0, -2.0]


#: steady() and a short simulation of a coarse hover wake before the forward-flight change (llfw at commit
#: 16cf4d9, this machine), as exact binary floats.  In a fresh process the hover path gives them bit for bit
#: (checked before and after the change); asserted to 1e-12 relative, because in the full suite the same march
#: differs in its last bits (measured 4.53149961045213 against 4.531499610452137 N/m: the process's earlier
#: tests change it, which one not isolated), while any change of the hover kinematics or wake moves them by far more
_HOVER_FZ = ["0x1.220416f12ea28p+2", "0x1.44f175e0016fep+3", "0x1.8a9dec4c72670p+4", "0x1.73428cf7b0d68p+5",
             "0x1.3f88b922790b2p+6", "0x1.67c80ad8c09a8p+7"]
_CLIMB_FZ = ["0x1.46a082ae9c034p-1", "0x1.b25130988c159p+2", "0x1.43f7f37eda783p+4", "0x1.55f5ac7293976p+5",
             "0x1.3482b30123b90p+6", "0x1.20c31680c40b6p+7"]
_CLIMB_SIM_FZ = ["0x1.333d9fe55f918p-3", "0x1.745f3db511998p+2", "0x1.2d10ef3e79f5fp+4", "0x1.4705e9d528f04p+5",
                 "0x1.2b986b6a1b0a0p+6", "0x1.1c1dd871f0068p+7"]


def test_hover_and_climb_as_before():
    rotor = Rotor.from_dict({"blades": 2, "hub_radius": 0.091, "blade_length": 0.8705, "chord": 0.0864,
                             "airfoil": "naca0012"})
    # the wake and the averaging of llfw 0.4.0 (root vortex free, slipstream descent, 2 revolutions), with
    # which the values were recorded (the marching ran to its 4 revolutions then and does now)
    plugin = LiftingLineFreeWake(n_panels=6, azimuth_step=30.0, steady_min_revolutions=3, steady_max_revolutions=4,
                                 root_vortex="free", far_wake_descent="slipstream", steady_average_revolutions=2)
    omega = 1000 * np.pi / 30
    hover = plugin.steady(rotor, OperatingCondition(omega, np.radians(6.0)), SectionMotion.zeros(2, 6))
    np.testing.assert_allclose(hover.force.values[:, 2], [float.fromhex(h) for h in _HOVER_FZ], rtol=1e-12, atol=0)
    climb = OperatingCondition(omega, np.radians(6.0), climb_speed=1.5)
    np.testing.assert_allclose(plugin.steady(rotor, climb, SectionMotion.zeros(2, 6)).force.values[:, 2],
                               [float.fromhex(h) for h in _CLIMB_FZ], rtol=1e-12, atol=0)
    dt = np.radians(30.0) / omega
    sim = plugin.simulation(rotor, climb, SectionMotion.zeros(2, 6), dt)
    motion = SectionMotion.zeros(2, 6)
    motion.velocity[..., 2] = 0.1
    for k in range(3):
        loads = sim.advance((k + 1) * dt, motion)
    np.testing.assert_allclose(loads.force[0, :, 2], [float.fromhex(h) for h in _CLIMB_SIM_FZ], rtol=1e-12, atol=0)
