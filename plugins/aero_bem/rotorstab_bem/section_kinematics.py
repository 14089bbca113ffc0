"""Section kinematics: the relative air velocity in the axes of a deformed, pitched section.

The section axes and the motion of the section come from the core's one
definition (:mod:`rotorstab.section_frame`, docs/kinematics.md): axes ``e1``
(span), ``e2`` (chord, towards the leading edge), ``e3`` (normal), the inertial
velocity ``V`` of the reference point on the pitch axis and its rotating-frame
rate ``V'``, the angular velocity ``omega`` relative to the hub and its rate.
The BEM air velocity at the disk is the axial ``-(V_c + v_i)`` (climb plus
induced velocity, positive down through the disk) plus the swirl ``v_t``
(tangential induced velocity, towards ``+y``, the direction of rotation):

    W = (0, v_t, -(V_c + v_i)) - V,      w_c = W . e2,   w_n = W . e3.

The angle of attack at the pitch axis is ``alpha = atan2(w_n, -w_c)`` and the
in-plane speed ``|(w_c, w_n)|`` (the spanwise component is dropped:
independence principle).  In hover without deformation and swirl
``alpha = theta - atan((V_c + v_i) / (Omega r))``.  The non-circulatory loads
need the upwash rate at the pitch axis,

    dw_n/dt = W' . e3 + W . (omega x e3),      W' = (0, 0, -dv_i/dt) - V',

and the pitch rate of the chord line relative to the air and its rate, which
the frame gives (``SectionFrame.pitch_rate``, ``pitch_acceleration``).
"""

from __future__ import annotations

import numba

__all__ = ["section_flow"]


@numba.njit(cache=True)
def section_flow(axes, vel, vel_rate, angvel, swirl, axial, axial_rate):
    """Relative air velocity in the section axes and the upwash rate of one section.

    Parameters
    ----------
    axes : ndarray (3, 3)
        Section axes, columns span, chord, normal (hub frame).
    vel, vel_rate : ndarray (3,)
        Inertial velocity of the reference point (m/s) and its rotating-frame rate (m/s^2).
    angvel : ndarray (3,)
        Angular velocity relative to the hub (rad/s).
    swirl : float
        Tangential induced velocity towards +y (m/s).
    axial, axial_rate : float
        Climb plus induced velocity down through the disk (m/s) and its rate (m/s^2).

    Returns
    -------
    tuple
        ``(w_c, w_n, wdot_n)`` in m/s, m/s, m/s^2.
    """
    wx = -vel[0]
    wy = swirl - vel[1]
    wz = -axial - vel[2]
    w_c = wx * axes[0, 1] + wy * axes[1, 1] + wz * axes[2, 1]
    w_n = wx * axes[0, 2] + wy * axes[1, 2] + wz * axes[2, 2]
    # omega x e3: the rotating-frame rate of the normal axis
    n0 = angvel[1] * axes[2, 2] - angvel[2] * axes[1, 2]
    n1 = angvel[2] * axes[0, 2] - angvel[0] * axes[2, 2]
    n2 = angvel[0] * axes[1, 2] - angvel[1] * axes[0, 2]
    wdot_n = (-vel_rate[0] * axes[0, 2] - vel_rate[1] * axes[1, 2] + (-axial_rate - vel_rate[2]) * axes[2, 2]
              + wx * n0 + wy * n1 + wz * n2)
    return w_c, w_n, wdot_n
