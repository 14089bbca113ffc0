"""Timoshenko structural plugin: natural frequencies against analytic and published references."""

from __future__ import annotations

import numpy as np
import pytest

from references.struct_references import (
    EB_CANTILEVER_BETA_L,
    rotating_flap_frobenius,
    shaft_with_root_spring,
    timoshenko_cantilever,
    uniform_rotor,
)
from rotorstab_timoshenko.assembly import BladeModel
from rotorstab_timoshenko.modes import blade_modes

#: Hodges & Rutkowski (1981), "Free-vibration analysis of rotating beams by a
#: variable-order finite-element method", AIAA J. 19(11), Table 1: uniform
#: cantilever, no hub offset, nondimensional flap frequencies w sqrt(m L^4/EI)
#: at rotation parameter lambda = Omega sqrt(m L^4/EI).  (The lambda = 6 and 12
#: rows; our Frobenius reference reproduces them to all printed digits.)
HODGES_RUTKOWSKI_1981 = {
    0.0: [3.5160, 22.0345, 61.6972],
    6.0: [7.3604, 26.8091, 66.6840],
    12.0: [13.1702, 37.6031, 79.6145],
}


def _by_kind(modes, kind, n):
    f = np.array([x for x, name in zip(modes.frequency, modes.names, strict=True) if name.startswith(kind)])
    return 2 * np.pi * f[:n]


def test_euler_bernoulli_cantilever_within_0p1_percent():
    # reference: Euler-Bernoulli cantilever beta_n L = 1.8751, 4.6941, 7.8548 (Blevins 1979, Table 8-1)
    model = BladeModel(uniform_rotor(ei_flap=2.0, ei_lag=8.0, mass=0.5, length=1.3, elements=20))
    modes = blade_modes(model, 0.0, 10)
    flap = _by_kind(modes, "flap", 3)
    lag = _by_kind(modes, "lag", 3)
    ref = EB_CANTILEVER_BETA_L**2 / 1.3**2
    np.testing.assert_allclose(flap, ref * np.sqrt(2.0 / 0.5), rtol=1e-3)
    np.testing.assert_allclose(lag, ref * np.sqrt(8.0 / 0.5), rtol=1e-3)
    assert modes.names[:3] == ["flap1", "lag1", "flap2"]


def test_thick_timoshenko_beam_against_analytic():
    # reference: exact roots of the Timoshenko clamped-free frequency equation (Huang 1961),
    # struct_references.timoshenko_cantilever; here shear lowers flap3 by 13 % from Euler-Bernoulli
    ei, kga, m, rho_i = 1.0, 300.0, 1.0, 1e-3
    ref = timoshenko_cantilever(ei, kga, m, rho_i, 1.0)
    eb = EB_CANTILEVER_BETA_L**2
    assert ref[2] < 0.9 * eb[2]  # the case is genuinely thick
    model = BladeModel(uniform_rotor(ga=kga, inertia_flap=rho_i, gj=100.0, elements=40))
    flap = _by_kind(blade_modes(model, 0.0, 10), "flap", 3)
    np.testing.assert_allclose(flap, ref, rtol=1e-3)


def test_no_shear_locking_for_a_slender_beam_with_few_elements():
    # reference: Euler-Bernoulli beta_1 L = 1.8751 (Blevins 1979); a locking element would be stiff
    model = BladeModel(uniform_rotor(ga=1e12, elements=2))
    flap = _by_kind(blade_modes(model, 0.0, 4), "flap", 1)
    np.testing.assert_allclose(flap, EB_CANTILEVER_BETA_L[0] ** 2, rtol=2e-3)


@pytest.mark.parametrize("spring", [np.inf, 2.0])
def test_torsion_against_analytic_shaft(spring):
    # reference: shaft with root spring, GJ b tan(bL) = k (Rao 2007, sec. 12.4); clamped: (2n-1) pi/2
    joint = {} if np.isinf(spring) else {"root_joint": {"pitch": {"stiffness": spring}}}
    model = BladeModel(uniform_rotor(gj=1.0, ei_flap=100.0, ei_lag=400.0, inertia_flap=5e-4,
                                     inertia_lag=5e-4, elements=20, **joint))
    torsion = _by_kind(blade_modes(model, 0.0, 10), "torsion", 2)
    ref = shaft_with_root_spring(1.0, 1e-3, 1.0, spring)
    np.testing.assert_allclose(torsion[0], ref[0], rtol=1e-3)
    np.testing.assert_allclose(torsion[1], ref[1], rtol=5e-3)


@pytest.mark.parametrize("rotation", [0.0, 6.0, 12.0])
def test_rotating_flap_against_hodges_rutkowski(rotation):
    # reference: Hodges & Rutkowski (1981) Table 1 (published), within 0.5 % (we get ~0.01 %)
    model = BladeModel(uniform_rotor(elements=20))
    flap = _by_kind(blade_modes(model, rotation, 10), "flap", 3)
    np.testing.assert_allclose(flap, HODGES_RUTKOWSKI_1981[rotation], rtol=5e-3)
    np.testing.assert_allclose(flap, HODGES_RUTKOWSKI_1981[rotation], rtol=2e-4)


@pytest.mark.parametrize("hub_ratio", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("rotation", [0.0, 2.0, 4.0, 8.0, 12.0])
def test_rotating_flap_and_lag_with_hub_offset(rotation, hub_ratio):
    # reference: Frobenius series solution (Wright et al. 1982 method), struct_references;
    # lag: w_lag^2 = w_flap^2 - lambda^2 (exact for a uniform beam, spin softening ~ mass)
    model = BladeModel(uniform_rotor(hub=hub_ratio, ei_lag=1.0, elements=20))
    modes = blade_modes(model, rotation, 12)
    ref = rotating_flap_frobenius(rotation, hub_ratio)
    np.testing.assert_allclose(_by_kind(modes, "flap", 3), ref, rtol=5e-3)
    ref_lag = np.sqrt(ref**2 - rotation**2)
    np.testing.assert_allclose(_by_kind(modes, "lag", 3), ref_lag, rtol=5e-3)


def test_mesh_convergence_is_second_order():
    # reference: exact Timoshenko frequencies; the error must fall ~4x per halving (O(h^2))
    ei, kga, m, rho_i = 1.0, 300.0, 1.0, 1e-3
    ref = timoshenko_cantilever(ei, kga, m, rho_i, 1.0)[2]
    errors = []
    for n in (5, 10, 20):
        model = BladeModel(uniform_rotor(ga=kga, inertia_flap=rho_i, gj=100.0, elements=n))
        errors.append(abs(_by_kind(blade_modes(model, 0.0, 12), "flap", 3)[2] / ref - 1))
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] / errors[1] > 3.0 and errors[1] / errors[2] > 3.0


def test_nonrotating_frequencies_do_not_depend_on_collective():
    # reference: at Omega = 0 pitch only turns the section rigidly, eigenvalues are invariant
    base = np.sort(blade_modes(BladeModel(uniform_rotor(), collective=0.0), 0.0, 8).frequency)
    for pitch in (np.radians(10.0), np.radians(45.0)):
        pitched = np.sort(blade_modes(BladeModel(uniform_rotor(), collective=pitch), 0.0, 8).frequency)
        np.testing.assert_allclose(pitched, base, rtol=1e-6)  # round-off of the stiff axial dofs


def test_rotating_frequencies_follow_the_pitched_principal_axes():
    """At 90 deg pitch the stiff (chordwise) principal axis is vertical.

    Reference: uniform beam, EI_lag = 4 EI_flap, lambda = 6 (relative to EI_flap): the
    in-plane (hub y) bending now uses EI_flap and carries the spin softening, so
    w_inplane^2 = w_F(EI_flap)^2 - Omega^2, and the out-of-plane one is the
    unsoftened w_F(EI_lag); at 0 deg it is the other way round.  At 30 deg, a
    principal-axes two-mode model (same shapes) predicts the eigenvalues of
    [[w_L^2 - O^2 cos^2, O^2 s c], [O^2 s c, w_F^2 - O^2 sin^2]] within 1 %.
    """
    omega = 6.0
    w_soft = rotating_flap_frobenius(omega, 0.0, n=1)[0]           # EI = 1
    w_stiff = 2.0 * rotating_flap_frobenius(omega / 2.0, 0.0, n=1)[0]  # EI = 4: lambda/2, w scales by 2
    freq = {}
    for deg in (0.0, 30.0, 90.0):
        model = BladeModel(uniform_rotor(ei_flap=1.0, ei_lag=4.0, elements=20), collective=np.radians(deg))
        freq[deg] = np.sort(2 * np.pi * blade_modes(model, omega, 4).frequency[:2])
    np.testing.assert_allclose(freq[0.0], np.sort([w_soft, np.sqrt(w_stiff**2 - omega**2)]), rtol=1e-3)
    np.testing.assert_allclose(freq[90.0], np.sort([np.sqrt(w_soft**2 - omega**2), w_stiff]), rtol=1e-3)
    th = np.radians(30.0)
    s, c = np.sin(th), np.cos(th)
    two = np.array([[w_stiff**2 - omega**2 * c**2, omega**2 * s * c], [omega**2 * s * c, w_soft**2 - omega**2 * s**2]])
    np.testing.assert_allclose(freq[30.0], np.sqrt(np.linalg.eigvalsh(two)), rtol=1e-2)
    # and the pitch really moves them (more than the tolerance above)
    assert abs(freq[30.0][0] / freq[0.0][0] - 1) > 0.02


def test_propeller_moment_on_torsion():
    # reference: uniform shaft with the propeller moment Omega^2 (I_lag - I_flap) theta
    # (Bielawa 2006, eq. 6.51): w^2 = w_0^2 + Omega^2 (I_lag - I_flap) / (I_lag + I_flap)
    i_lag, i_flap, omega = 8e-4, 2e-4, 30.0
    model = BladeModel(uniform_rotor(gj=1.0, ei_flap=1e3, ei_lag=4e3, inertia_flap=i_flap,
                                     inertia_lag=i_lag, elements=20, hub=0.3))
    w0 = shaft_with_root_spring(1.0, i_lag + i_flap, 1.0, np.inf, n=1)[0]
    torsion = _by_kind(blade_modes(model, omega, 10), "torsion", 1)[0]
    expected = np.sqrt(w0**2 + omega**2 * (i_lag - i_flap) / (i_lag + i_flap))
    np.testing.assert_allclose(torsion, expected, rtol=2e-3)
    assert expected / w0 - 1 > 0.05  # the effect is larger than the tolerance


def test_articulated_blade_hinge_frequencies():
    """Stiff uniform blade on free flap and lag hinges at offset e.

    Reference: rigid hinged blade, nu_flap^2 = 1 + (3/2) e / L, nu_lag^2 = (3/2) e / L,
    plus K / (I Omega^2) for a hinge spring, I = m L^3 / 3 (Johnson 1980, Helicopter
    Theory, eqs. 9.33 and 9.73; e measured to the hinge, L the blade length outboard).
    """
    e, omega, k_lag = 0.2, 10.0, 5.0
    rotor = uniform_rotor(hub=e, ei_flap=1e5, ei_lag=1e5, gj=1e3, inertia_flap=1e-4, inertia_lag=1e-4,
                          elements=10, root_joint={"flap": {"stiffness": 0.0}, "lag": {"stiffness": k_lag}})
    modes = blade_modes(BladeModel(rotor), omega, 4)
    flap = _by_kind(modes, "flap", 1)[0]
    lag = _by_kind(modes, "lag", 1)[0]
    inertia = 1.0 / 3.0
    np.testing.assert_allclose(flap, omega * np.sqrt(1 + 1.5 * e), rtol=2e-3)
    np.testing.assert_allclose(lag, np.sqrt(omega**2 * 1.5 * e + k_lag / inertia), rtol=2e-3)


@pytest.mark.parametrize("position", ["inboard", "outboard"])
def test_flap_hinge_axis_inboard_or_outboard_of_the_pitch_bearing(position):
    """Stiff blade on a free 'flap' hinge at 90 deg collective.

    Reference (rigid hinged blade, Johnson 1980 eqs. 9.33, 9.73): inboard of the bearing the
    hinge keeps the hub flap axis, nu^2 = 1 + 3e/2L; outboard it turns with the blade and
    becomes an in-plane hinge, nu^2 = 3e/2L (the blade is otherwise rigid in both planes).
    """
    e, omega = 0.2, 10.0
    rotor = uniform_rotor(hub=e, ei_flap=1e5, ei_lag=1e5, gj=1e3, inertia_flap=1e-5, inertia_lag=1e-5,
                          elements=8, root_joint={"flap": {"stiffness": 0.0, "position": position}})
    modes = blade_modes(BladeModel(rotor, collective=np.pi / 2), omega, 2)
    nu2 = 1 + 1.5 * e if position == "inboard" else 1.5 * e
    np.testing.assert_allclose(2 * np.pi * modes.frequency[0], omega * np.sqrt(nu2), rtol=2e-3)


def test_mode_sign_follows_its_own_kind():
    """A flap mode that twists more than it flaps at the tip keeps flap-up positive (definition of the modal
    coordinates' signs: flap up, lead, nose up), whichever tip component dominates."""
    from rotorstab_timoshenko.modes import normalise

    shapes = np.zeros((2, 3, 6))
    shapes[0, -1, 2] = -0.01 * 0.96  # flap mode: tip u_z/R = -0.01 (down) ...
    shapes[0, -1, 3] = 0.05          # ... and a larger nose-up twist
    shapes[1, -1, 1] = -0.02 * 0.96  # lag mode, tip towards -y
    scale = normalise(shapes, 0.96, ["flap1", "lag1"])
    assert scale[0] < 0 and scale[1] < 0  # both flipped: flap up and lead positive
    assert normalise(shapes, 0.96)[0] > 0  # the dominant-component rule would keep the twist positive
