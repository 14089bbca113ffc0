"""Tests of the independent rigid-blade flap-lag reference model (tests/references/rigid_flap_lag.py) itself.

Every check compares the reference with a closed-form result or a physics property; nothing here imports
``rotorstab``. Run with ``-s`` to see the table of hover poles of the Ormiston-Hodges-type case.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from references.rigid_flap_lag import (
    CONVENTIONS,
    SPRING_PLACEMENTS,
    RigidBlade,
    aero_jacobian,
    aero_jacobian_central_difference,
    rigid_flap_lag,
    rotation_matrix,
)

DEG = np.pi / 180.0
COLLECTIVES_DEG = (0, 3, 6, 9, 12)
BLADE_COUNTS = (2, 4)


def _hinge_moments(blade: RigidBlade) -> tuple[float, float]:
    # first moment S = m L^2 / 2 (kg m) and moment of inertia I = m L^3 / 3 (kg m^2) about the root joint
    m, L = blade.mass_per_length, blade.length
    return m * L**2 / 2, m * L**3 / 3


@pytest.mark.parametrize("springs", SPRING_PLACEMENTS)
@pytest.mark.parametrize("convention", CONVENTIONS)
def test_vacuum_rotating_frequencies(convention: str, springs: str) -> None:
    blade = RigidBlade(air_density=0.0)
    res = rigid_flap_lag(blade, 0.0, convention, springs)
    S, I = _hinge_moments(blade)
    e, omega = blade.hub_radius, blade.rotor_speed
    # Rigid blade on offset root springs, rotating (Johnson, Helicopter Theory 1980, sec. 9.3; Bramwell):
    #   omega_beta^2 = k_f / I + Omega^2 (1 + e S / I),  omega_zeta^2 = k_l / I + Omega^2 e S / I
    flap = np.sqrt(blade.flap_stiffness / I + omega**2 * (1 + e * S / I)) / (2 * np.pi)
    lag = np.sqrt(blade.lag_stiffness / I + omega**2 * e * S / I) / (2 * np.pi)
    assert res["flap"]["frequency"] == pytest.approx(flap, rel=1e-6)
    assert res["lag"]["frequency"] == pytest.approx(lag, rel=1e-6)
    # no air, no dissipation: the poles are on the imaginary axis (gyroscopic terms vanish at q0 = 0)
    assert abs(res["flap"]["decay_rate"]) < 1e-9
    assert abs(res["lag"]["decay_rate"]) < 1e-9
    assert res["beta0"] == 0.0 and res["zeta0"] == 0.0 and res["thrust"] == 0.0


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_centrally_hinged_flap_damping_lock_number(convention: str) -> None:
    # centrally hinged (e = 0), no flap spring, lifting from the centre, zero collective, no drag
    blade = RigidBlade(hub_radius=0.0, root_cutout=0.0, cd0=0.0, flap_stiffness=0.0)
    res = rigid_flap_lag(blade, 0.0, convention, "outboard")
    gamma = blade.air_density * blade.lift_slope * blade.chord * blade.radius**4 / blade.inertia
    omega = blade.rotor_speed
    # Flap equation of the hinged blade in hover, beta'' + (gamma/8) Omega beta' + nu^2 Omega^2 beta = 0:
    # decay rate gamma Omega / 16 (Johnson, Helicopter Theory 1980, ch. 5, flap dynamics in hover; Bramwell,
    # Helicopter Dynamics).  The pitch-rate term sees the chord line turn at Omega sin(beta) about the span
    # (docs/kinematics.md): alpha_34 gains beta c d / r (d = 3/4 - x_pa), a flap moment
    # rho a c^2 d Omega^2 R^3 beta / 6, so nu^2 = 1 - gamma c d / (6 R) (derived by hand in the same
    # small-angle strip theory), and the damped frequency is Omega sqrt(nu^2 - (gamma/16)^2).
    # Tolerance 0.5 % as for a small-angle result; the exact linearisation about q0 = 0, v = 0 matches to ~1e-14.
    nu2 = 1.0 - gamma * blade.chord * (0.75 - blade.pitch_axis) / (6.0 * blade.radius)
    assert res["flap"]["decay_rate"] == pytest.approx(gamma * omega / 16, rel=5e-3)
    assert res["flap"]["frequency"] == pytest.approx(omega * np.sqrt(nu2 - (gamma / 16) ** 2) / (2 * np.pi), rel=5e-3)


def test_zero_collective_lag_damping_profile_drag() -> None:
    # default blade, zero collective: no lift, no thrust, no inflow; the lag damping is the profile drag's
    blade = RigidBlade()
    res = rigid_flap_lag(blade, 0.0, "rotation_vector", "outboard")
    _, I = _hinge_moments(blade)
    e, L = blade.hub_radius, blade.length
    # Strip theory: drag per span f = rho c cd0 (Omega r + s zeta')^2 / 2, so dQ_zeta/dzeta' =
    # -rho c cd0 Omega int_0^L (e + s) s^2 ds = -rho c cd0 Omega (e L^3/3 + L^4/4); decay rate C/(2 I)
    # (elementary lag damping of hover, e.g. Ormiston & Hodges 1972, J. AHS 17(2), the cd0/a lag term)
    c_lag = blade.air_density * blade.chord * blade.cd0 * blade.rotor_speed * (e * L**3 / 3 + L**4 / 4)
    assert res["thrust"] == 0.0 and res["inflow"] == 0.0
    # (the small residual, ~3e-8, is the coupling through the drag-induced lag deflection zeta0)
    assert res["lag"]["decay_rate"] == pytest.approx(c_lag / (2 * I), rel=1e-6)


@pytest.mark.parametrize("springs", SPRING_PLACEMENTS)
def test_conventions_agree_without_equilibrium_deflection(springs: str) -> None:
    blade = RigidBlade(cd0=0.0)
    poles = []
    for convention in CONVENTIONS:
        res = rigid_flap_lag(blade, 0.0, convention, springs)
        # zero collective, zero drag: no aerodynamic load, so q0 = 0 and v = 0
        assert (res["beta0"], res["zeta0"], res["inflow"]) == (0.0, 0.0, 0.0)
        poles.append(np.sort_complex(res["eigenvalues"]))
    # the three conventions share the same first-order kinematics (they differ at second order in q), so
    # about q0 = 0 the linearised equations, hence the poles, coincide
    for p in poles[1:]:
        np.testing.assert_allclose(p, poles[0], rtol=1e-8, atol=0)


def test_rotation_vector_series_and_second_order_twist() -> None:
    beta, zeta = 0.02, 0.01
    rv = rotation_matrix("rotation_vector", "inboard", beta, zeta, 0.0)
    # the Taylor form of Rodrigues' formula equals the matrix exponential (spec: R = expm(skew(phi)))
    for b, z in ((beta, zeta), (0.3, -0.2), (0.0, 0.0)):
        phi = np.array([0.0, -b, z])
        expm = scipy.linalg.expm(np.array([[0, -phi[2], phi[1]], [phi[2], 0, -phi[0]], [-phi[1], phi[0], 0]]))
        np.testing.assert_allclose(rotation_matrix("rotation_vector", "inboard", b, z, 0.0), expm, atol=1e-15)
    # Baker-Campbell-Hausdorff: exp(A) exp(B) = exp(A + B + [A, B]/2 + ...); with A = skew(zeta ez),
    # B = skew(-beta ey): [A, B] = skew(beta zeta ex), so lag-then-flap and flap-then-lag differ from the
    # rotation vector by a section twist of +-(beta zeta)/2 about the span (to third order)
    for conv, sign in (("lag_flap", 1.0), ("flap_lag", -1.0)):
        rel = scipy.linalg.logm(rv.T @ rotation_matrix(conv, "inboard", beta, zeta, 0.0)).real
        twist = rel[2, 1]  # rotation about ex (hub axes; e1 is ex to first order)
        assert twist == pytest.approx(sign * beta * zeta / 2, rel=1e-3)


@pytest.fixture(scope="module")
def hover_table() -> dict:
    blade = RigidBlade()
    return {(nb, springs, conv, deg): rigid_flap_lag(blade.with_(n_blades=nb), deg * DEG, conv, springs)
            for nb in BLADE_COUNTS for springs in SPRING_PLACEMENTS for conv in CONVENTIONS
            for deg in COLLECTIVES_DEG}


def test_hover_table_convention_ordering_and_momentum(hover_table: dict) -> None:
    header = (f"{'Nb':>2} {'springs':>8} {'convention':>15} {'theta':>5} {'beta0':>8} {'zeta0':>9} {'v':>6} "
              f"{'T':>7} {'flap decay':>10} {'flap Hz':>8} {'lag decay':>9} {'lag Hz':>7}")
    print("\nRigid flap-lag reference, hover (decay rates 1/s, frequencies Hz, angles deg, v m/s, T N)")
    print(header)
    for (nb, springs, conv, deg), r in hover_table.items():
        print(f"{nb:>2} {springs:>8} {conv:>15} {deg:>5} {r['beta0'] / DEG:8.4f} {r['zeta0'] / DEG:9.5f} "
              f"{r['inflow']:6.3f} {r['thrust']:7.2f} {r['flap']['decay_rate']:10.4f} {r['flap']['frequency']:8.4f} "
              f"{r['lag']['decay_rate']:9.4f} {r['lag']['frequency']:7.4f}")

    blade = RigidBlade()
    disk = np.pi * blade.radius**2
    for (_, _, _, deg), r in hover_table.items():
        # hover momentum theory at the equilibrium: T = 2 rho A v^2 (Johnson, Helicopter Theory 1980, ch. 2;
        # Glauert)
        if deg == 0:
            assert r["thrust"] == 0.0 and r["inflow"] == 0.0
        else:
            assert r["thrust"] > 0
            assert 2 * blade.air_density * disk * r["inflow"] ** 2 == pytest.approx(r["thrust"], rel=1e-10)

    for nb in BLADE_COUNTS:
        for deg in (6, 12):
            lag = {conv: hover_table[nb, "outboard", conv, deg]["lag"]["decay_rate"] for conv in CONVENTIONS}
            # The conventions differ at second order by a section twist of +-(beta zeta)/2 (see
            # test_rotation_vector_series_and_second_order_twist), the rotation vector being the midpoint:
            # its lag damping lies between lag-then-flap and flap-then-lag.
            low, high = sorted((lag["lag_flap"], lag["flap_lag"]))
            assert low < lag["rotation_vector"] < high


@pytest.mark.parametrize("springs", SPRING_PLACEMENTS)
@pytest.mark.parametrize("convention", CONVENTIONS)
def test_spanwise_quadrature_converged(convention: str, springs: str) -> None:
    blade = RigidBlade()
    coarse = rigid_flap_lag(blade, 12 * DEG, convention, springs, n_gauss=48)["lag"]["decay_rate"]
    fine = rigid_flap_lag(blade, 12 * DEG, convention, springs, n_gauss=96)["lag"]["decay_rate"]
    # smooth integrands on [r_cut, R]: Gauss-Legendre converges spectrally, 48 points suffice
    assert abs(coarse - fine) < 1e-6 * abs(fine)


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_exact_aero_jacobian_matches_central_differences(convention: str) -> None:
    blade = RigidBlade()
    res = rigid_flap_lag(blade, 12 * DEG, convention, "outboard")
    q = np.array([res["beta0"], res["zeta0"]])
    for qdot in (np.zeros(2), np.array([0.5, -0.3])):
        exact = aero_jacobian(blade, 12 * DEG, convention, "outboard", q, qdot, res["inflow"])
        diff = aero_jacobian_central_difference(blade, 12 * DEG, convention, "outboard", q, qdot, res["inflow"],
                                                step=1e-6)
        # central differences, step 1e-6: truncation ~1e-12, round-off ~1e-16/1e-6 of the force scale
        np.testing.assert_allclose(diff, exact, rtol=0, atol=1e-6 * np.abs(exact).max())
