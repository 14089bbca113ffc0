"""The compiled per-step kernel: section loads of every blade and station.

One call evaluates, for all ``(blade, station)``, the relative air velocity
in the section axes (:mod:`.section_kinematics`, from the core's section
frame), the 3/4-chord angle, the Wagner lag states
(:mod:`.section_unsteady`, or none for the quasi-steady model) and the loads
(:mod:`.section_quasi_steady`), and returns them in the hub frame.  It is
the only hot loop of the time marching, so it is compiled with numba.

``mode`` 0 sets the lag states to their equilibrium with the given motion
(steady loads, start of a simulation); ``mode`` 1 advances them from the
stored previous 3/4-chord angle over ``dt``.  ``commit = False`` leaves the
states untouched (a predictor evaluation).
"""

from __future__ import annotations

import numba

from .section_kinematics import section_flow
from .section_quasi_steady import alpha_three_quarter, section_loads
from .section_unsteady import WAGNER_A, lag_rates, wagner_step

__all__ = ["blade_loads", "N_AUX", "AUX_NAMES"]

#: Auxiliary outputs per section, in this order.
AUX_NAMES = ("alpha", "alpha_effective", "cl", "cd", "cm", "speed", "mach", "reynolds", "drag")
N_AUX = len(AUX_NAMES)


@numba.njit(cache=True)
def blade_loads(chord, x_pa, swirl, axial, axial_rate,
                axes, vel, vel_rate, angvel, pitch_rate, pitch_acc,
                rho, nu, sound_speed, compressible, unsteady, apparent_mass, mode, commit, dt,
                states, alpha34_prev,
                p_alpha, p_logre, p_cl, p_cd, p_cm, p_stall,
                force, moment, aux):
    """Fill ``force``, ``moment`` (n_blade, n_station, 3) and ``aux`` (n_blade, n_station, N_AUX).

    ``chord`` (n_station,) in m; ``swirl`` (n_station,) the tangential induced
    velocity (m/s, towards +y); ``axial, axial_rate`` (n_blade, n_station) the
    climb + induced velocity down through the disk (m/s) and its rate; ``axes``
    (n_blade, n_station, 3, 3), ``vel``, ``vel_rate``, ``angvel`` (n_blade, n_station, 3) and
    ``pitch_rate``, ``pitch_acc`` (n_blade, n_station) the arrays of
    :class:`rotorstab.section_frame.SectionFrame`;
    ``states`` (n_blade, n_station, 2) and ``alpha34_prev`` (n_blade, n_station)
    the Wagner states (rad).  ``apparent_mass`` switches Theodorsen's
    non-circulatory loads.
    """
    n_blade = axes.shape[0]
    n_station = axes.shape[1]
    a_sum = WAGNER_A[0] + WAGNER_A[1]
    for b in range(n_blade):
        for s in range(n_station):
            e = axes[b, s]
            theta_dot = pitch_rate[b, s]
            theta_ddot = pitch_acc[b, s]
            w_c, w_n, wdot_n = section_flow(e, vel[b, s], vel_rate[b, s], angvel[b, s], swirl[s],
                                            axial[b, s], axial_rate[b, s])
            alpha, alpha_34, speed = alpha_three_quarter(w_c, w_n, theta_dot, chord[s], x_pa)
            mach = speed / sound_speed if compressible else 0.0
            if not unsteady:
                alpha_e = alpha_34
            elif mode == 0:
                alpha_e = alpha_34
                if commit:
                    states[b, s, 0] = WAGNER_A[0] * alpha_34
                    states[b, s, 1] = WAGNER_A[1] * alpha_34
                    alpha34_prev[b, s] = alpha_34
            else:
                beta1, beta2 = lag_rates(speed, chord[s], mach)
                z1, z2, alpha_e = wagner_step(states[b, s, 0], states[b, s, 1], alpha34_prev[b, s],
                                              alpha_34, beta1, beta2, dt)
                if commit:
                    states[b, s, 0] = z1
                    states[b, s, 1] = z2
                    alpha34_prev[b, s] = alpha_34
            f_c, f_n, m_p, cl, cd, cm, mach, reynolds = section_loads(
                w_c, w_n, wdot_n, theta_dot, theta_ddot, alpha_e, speed, chord[s], x_pa,
                rho, nu, sound_speed, compressible, apparent_mass, p_alpha, p_logre, p_cl, p_cd, p_cm, p_stall)
            for i in range(3):
                force[b, s, i] = f_c * e[i, 1] + f_n * e[i, 2]
                moment[b, s, i] = m_p * e[i, 0]
            aux[b, s, 0] = alpha
            aux[b, s, 1] = alpha_e
            aux[b, s, 2] = cl
            aux[b, s, 3] = cd
            aux[b, s, 4] = cm
            aux[b, s, 5] = speed
            aux[b, s, 6] = mach
            aux[b, s, 7] = reynolds
            aux[b, s, 8] = 0.5 * rho * speed * speed * chord[s] * cd
    return a_sum
