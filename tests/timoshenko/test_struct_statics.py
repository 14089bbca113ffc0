"""Timoshenko structural plugin: statics, large deflection, load projection, role contract."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from references.struct_references import rotating_flap_frobenius, uniform_rotor
from rotorstab import OperatingCondition, SectionLoads
from rotorstab_timoshenko.assembly import BladeModel
from rotorstab_timoshenko.corotational import CorotationalBlade, EquilibriumError, log_so3
from rotorstab_timoshenko.plugin import TimoshenkoStructure

#: Mattiasson (1981), "Numerical results from large deflection beam and frame problems
#: analysed by means of elliptic integrals", Int. J. Numer. Meth. Eng. 17, 145-153,
#: Table 1 (cantilever, vertical tip load, alpha = P L^2 / EI): horizontal tip
#: displacement u/L and vertical tip deflection w/L (the Bisshopp & Drucker 1945 problem).
MATTIASSON_1981 = {1.0: (0.05643, 0.30172), 2.0: (0.16064, 0.49346), 5.0: (0.38763, 0.71379),
                   10.0: (0.55500, 0.81061)}


def _elastica_tip_angle(alpha: float) -> float:
    """Tip slope of the inextensible elastica (theta'' = -alpha cos theta), by shooting."""
    def end(k0):
        sol = solve_ivp(lambda s, y: [y[1], -alpha * np.cos(y[0])], [0, 1], [0.0, k0], rtol=1e-11, atol=1e-12)
        return sol.y[:, -1]
    k0 = brentq(lambda k: end(k)[1], 1e-9, alpha * 1.0001)
    return float(end(k0)[0])


def _tip_load(model: BladeModel, force_z: float) -> np.ndarray:
    ext = np.zeros(model.n_dof_full)
    ext[-4] = force_z  # tip node, hub z
    return ext


def test_small_tip_load_against_timoshenko_cantilever():
    # reference: delta = P L^3 / (3 EI) + P L / (kGA), slope P L^2 / (2 EI) (Timoshenko & Gere 1972)
    ei, ga, p = 2.0, 50.0, 1e-4
    model = BladeModel(uniform_rotor(ei_flap=ei, ga=ga, elements=10))
    state, _, reaction = CorotationalBlade(model).solve(0.0, _tip_load(model, p))
    tip = state.x[-1] - model.position(model.nodes_s)[-1]
    np.testing.assert_allclose(tip[2], p / (3 * ei) + p / ga, rtol=1e-6)
    np.testing.assert_allclose(log_so3(state.rot[-1])[1], -p / (2 * ei), rtol=1e-6)  # phi_y = -w'
    np.testing.assert_allclose(reaction[4], p * 1.0, rtol=1e-6)  # root moment P L (hub reaction)


@pytest.mark.parametrize("alpha", [1.0, 2.0, 5.0, pytest.param(10.0, marks=pytest.mark.slow)])
def test_large_deflection_cantilever_against_mattiasson(alpha):
    # reference: Mattiasson (1981) Table 1; tip rotation from an independent elastica shooting solution
    model = BladeModel(uniform_rotor(ei_flap=1.0, ga=1e7, elements=20))
    state, _, _ = CorotationalBlade(model).solve(0.0, _tip_load(model, alpha))
    tip = state.x[-1] - model.position(model.nodes_s)[-1]
    u_ref, w_ref = MATTIASSON_1981[alpha]
    np.testing.assert_allclose(-tip[0], u_ref, rtol=2e-3)
    np.testing.assert_allclose(tip[2], w_ref, rtol=2e-3)
    np.testing.assert_allclose(-log_so3(state.rot[-1])[1], _elastica_tip_angle(alpha), rtol=2e-3)


def test_centrifugal_stretch():
    # reference: u(L) = m Omega^2 / EA (e L^2 / 2 + L^3 / 3), the integral of T(x)/EA
    model = BladeModel(uniform_rotor(hub=0.5, elements=10))
    omega = 30.0
    state, _, _ = CorotationalBlade(model).solve(omega, np.zeros(model.n_dof_full))
    stretch = state.x[-1, 0] - model.position(model.nodes_s)[-1, 0]
    # rtol: the stretch itself adds m Omega^2 u to the load, relative m Omega^2 L^2 / EA ~ 1e-5
    np.testing.assert_allclose(stretch, omega**2 / 1e8 * (0.5 / 2 + 1 / 3), rtol=2e-5)


def _stations():
    return np.linspace(0.1, 1.1, 41)


def test_equilibrium_root_moments_and_tip_deflection():
    """Uniform load q_z, q_y and pitching moment m_x on a non-rotating blade (hub 0.1 m, L = 1 m).

    References: root moments q L^2 / 2 and m L (statics); tip deflection
    q L^4 / (8 EI) + q L^2 / (2 kGA) (Timoshenko & Gere 1972); twist m L^2 / (2 GJ).
    """
    plugin = TimoshenkoStructure()
    rotor = uniform_rotor(hub=0.1, ei_flap=3.0, ei_lag=12.0, ga=1e3, gj=2.0, inertia_flap=1e-4, inertia_lag=1e-4)
    st = _stations()
    loads = SectionLoads.zeros(1, st.size)
    q, qy, mx = 1e-3, -2e-3, 5e-4
    loads.force[0, :, 2], loads.force[0, :, 1], loads.moment[0, :, 0] = q, qy, mx
    eq = plugin.equilibrium(rotor, OperatingCondition(0.0, 0.0), st, loads)
    for name in ("displacement", "rotation", "root_flap_moment", "root_lag_moment", "root_torsion_moment"):
        assert "units" in eq[name].attrs and "long_name" in eq[name].attrs
    np.testing.assert_allclose(float(eq.root_flap_moment), q / 2, rtol=1e-4)
    np.testing.assert_allclose(float(eq.root_lag_moment), qy / 2, rtol=1e-4)
    np.testing.assert_allclose(float(eq.root_torsion_moment), mx, rtol=1e-4)
    tip = eq.displacement.values[-1]
    np.testing.assert_allclose(tip[2], q / (8 * 3.0) + q / (2 * 1e3), rtol=1e-4)
    np.testing.assert_allclose(tip[1], qy / (8 * 12.0) + qy / (2 * 1e3), rtol=1e-4)
    np.testing.assert_allclose(eq.rotation.values[-1, 0], mx / (2 * 2.0), rtol=1e-4)


def test_load_projection_work_equivalence():
    """P^T f (the consistent nodal loads of the station loads) does the same work as the load.

    Reference: for every nodal displacement pattern d, d . (sum_j P_j f_j) =
    int (f(r) . u_d(r) + m(r) . theta_d(r)) dr with the FE interpolation u_d, theta_d and
    the exact smooth load, integrated on a fine grid (consistent loads, Bathe 1996, eq. 4.19);
    the difference is the linear interpolation of the load between 41 stations.
    """
    plugin = TimoshenkoStructure(modes=4)
    rotor = uniform_rotor(hub=0.1, gj=2.0, inertia_flap=1e-4, inertia_lag=1e-4)
    st = _stations()
    def load(r):
        f = np.zeros((r.size, 6))
        f[:, 2] = 0.3 * np.sin(2.0 * r) + r**2
        f[:, 1] = -0.1 * r
        f[:, 3] = 0.02 * np.cos(r)
        return f
    model = plugin.model(rotor, 0.0)
    proj = model.load_projection(st - 0.1)
    nodal = np.einsum("rjc,jc->r", proj, load(st))  # full dofs
    fine = np.linspace(0.1, 1.1, 2001)
    shapes = model.interpolation_at(fine - 0.1)[0]  # (s, 6, full dof)
    work = np.trapezoid(np.einsum("scn,sc->ns", shapes, load(fine)), fine, axis=1)
    np.testing.assert_allclose(nodal, work, atol=2e-4 * np.abs(work).max())
    # and the modal projection of the dataset is Z^T of it: generalised force = work on the mode
    ds = plugin.linearize(rotor, OperatingCondition(0.0, 0.0), st, SectionLoads.zeros(1, st.size))
    f = load(st)
    gen = (np.einsum("msc,sc->m", ds.load_projection_force.values, f[:, :3])
           + np.einsum("msc,sc->m", ds.load_projection_moment.values, f[:, 3:]))
    # a lift-like load does positive work on flap1 when its shape moves the tip up
    # (the normaliser makes the dominant tip component, here the slope phi_y = -w', positive)
    assert ds.mode.values[0] == "flap1"
    assert np.sign(gen[0]) == np.sign(ds.shape_displacement.values[0, -1, 2])


def test_linearize_contract_and_deformed_state():
    plugin = TimoshenkoStructure()
    rotor = uniform_rotor(hub=0.1, gj=2.0, inertia_flap=1e-4, inertia_lag=4e-4,
                          root_joint={"pitch": {"stiffness": 5.0, "damping": 0.01}})
    st = _stations()
    cond = OperatingCondition(rotor_speed=8.0, collective_pitch=np.radians(6.0))
    zero = plugin.linearize(rotor, cond, st, SectionLoads.zeros(1, st.size))
    for name, var in list(zero.data_vars.items()) + list(zero.coords.items()):
        assert "units" in var.attrs and "long_name" in var.attrs, name
    assert list(zero.mode.values[:3]) == ["lag1", "flap1", "flap2"]
    # normalisation (common brief): max(|u|/R, |theta|) = 1 over the stations
    amp = np.maximum(np.abs(zero.shape_displacement).max(("station", "component")) / rotor.radius,
                     np.abs(zero.shape_rotation).max(("station", "component")))
    np.testing.assert_allclose(amp.values, 1.0, rtol=1e-12)
    # modal frequencies consistent with the modal matrices (diagonal in the M, K metric)
    w2 = np.diag(zero.stiffness.values) / np.diag(zero.mass.values)
    np.testing.assert_allclose(np.sqrt(w2) / (2 * np.pi), zero.frequency.values, rtol=1e-8)
    # Coriolis is gyroscopic (skew) in the modal damping, plus the pitch damper (symmetric)
    loads = SectionLoads.zeros(1, st.size)
    loads.force[0, :, 2] = 0.5 * st
    loaded = plugin.linearize(rotor, cond, st, loads)
    eq = plugin.equilibrium(rotor, cond, st, loads)
    np.testing.assert_allclose(loaded.steady_displacement.values, eq.displacement.values, atol=1e-12)
    assert eq.displacement.values[-1, 2] > 0  # lift bends the blade up
    # the steady deflection changes the model a little, not a lot
    np.testing.assert_allclose(loaded.frequency.values, zero.frequency.values, rtol=0.05)
    assert np.max(np.abs(loaded.frequency.values / zero.frequency.values - 1)) > 1e-6


def test_equilibrium_failure_is_reported():
    plugin = TimoshenkoStructure(max_iterations=1)
    rotor = uniform_rotor(hub=0.1, ei_flap=1e-3)
    st = _stations()
    loads = SectionLoads.zeros(1, st.size)
    loads.force[0, :, 2] = 10.0
    with pytest.raises(EquilibriumError, match="did not converge"):
        plugin.equilibrium(rotor, OperatingCondition(0.0, 0.0), st, loads)


def test_coning_creates_the_coriolis_flap_lag_coupling():
    """Linearising about the coned equilibrium brings in the Coriolis flap-lag coupling.

    Reference: rigid articulated blade coned by beta_0 (Johnson 1980, Helicopter Theory,
    eq. 9.83): I beta'' ... - 2 Omega beta_0 I zeta' and I zeta'' ... + 2 Omega beta_0 I beta',
    I = m L^3 / 3 about the hinge; the modal coordinates are the hinge angles (the slope
    dominates the normalisation).  Without the coning the coupling vanishes.
    """
    e, omega = 0.1, 10.0
    rotor = uniform_rotor(hub=e, ei_flap=1e5, ei_lag=1e5, gj=1e3, inertia_flap=1e-5, inertia_lag=1e-5,
                          elements=10, root_joint={"flap": {"stiffness": 0.0}, "lag": {"stiffness": 50.0}})
    plugin = TimoshenkoStructure(modes=3)
    st = np.linspace(e + 0.05, e + 1.0, 20)
    cond = OperatingCondition(omega, 0.0)
    loads = SectionLoads.zeros(1, st.size)
    loads.force[0, :, 2] = 5.0
    eq = plugin.equilibrium(rotor, cond, st, loads)
    beta0 = -float(eq.rotation.values[-1, 1])  # phi_y = -beta for the rigid coned blade
    assert 0.03 < beta0 < 0.1
    ds = plugin.linearize(rotor, cond, st, loads)
    c = ds.damping.sel(mode="flap1", mode_="lag1").values
    inertia = 1.0 / 3.0
    np.testing.assert_allclose(abs(c), 2 * omega * beta0 * inertia, rtol=0.03)
    np.testing.assert_allclose(ds.damping.sel(mode="lag1", mode_="flap1").values, -c, rtol=1e-6)  # gyroscopic
    flat = plugin.linearize(rotor, cond, st, SectionLoads.zeros(1, st.size))
    assert abs(flat.damping.sel(mode="flap1", mode_="lag1").values) < 1e-6 * abs(c)


def test_structural_damping_models():
    # reference: modal damping adds 2 zeta w m_ii on the diagonal; Rayleigh C = a M + b K gives
    # zeta = a / (2 w) + b w / 2 for an undamped-mode basis (Clough & Penzien 1993, eq. 12-41)
    st = _stations()
    cond = OperatingCondition(0.0, 0.0)
    zero = SectionLoads.zeros(1, st.size)
    for spec, zeta in (({"type": "modal", "ratio": 0.02}, lambda w: 0.02 + 0 * w),
                       ({"type": "proportional", "mass": 0.3, "stiffness": 2e-4}, lambda w: 0.15 / w + 1e-4 * w)):
        rotor = uniform_rotor(hub=0.1, gj=2.0, inertia_flap=1e-4, inertia_lag=1e-4, damping=spec)
        ds = TimoshenkoStructure(modes=4).linearize(rotor, cond, st, zero)
        w = 2 * np.pi * ds.frequency.values
        ratio = np.diag(ds.damping.values) / (2 * w * np.diag(ds.mass.values))
        np.testing.assert_allclose(ratio, zeta(w), rtol=1e-6)


def test_preconed_blade_on_a_free_flap_hinge_returns_to_the_rotor_plane():
    """Reference: without air loads a rigid blade on a free flap hinge settles in the plane of
    rotation (the centrifugal moment about the hinge vanishes only at beta = 0; Johnson 1980,
    sec. 9.2), so the elastic rotation undoes the precone: phi_y = +beta_p, tip height -> 0."""
    from rotorstab.rotor import Rotor

    base = uniform_rotor(hub=0.1, ei_flap=1e5, ei_lag=1e5, gj=1e3, inertia_flap=1e-6, inertia_lag=1e-6,
                         elements=8, root_joint={"flap": {"stiffness": 0.0}})
    data = dict(base.data, precone=5.0)
    rotor = Rotor.from_dict(data)
    st = np.linspace(0.2, 1.1, 10)
    eq = TimoshenkoStructure().equilibrium(rotor, OperatingCondition(10.0, 0.0), st, SectionLoads.zeros(1, st.size))
    np.testing.assert_allclose(eq.rotation.values[:, 1], np.radians(5.0), rtol=1e-3)
    tip_height = (st[-1] - 0.1) * np.sin(np.radians(5.0)) + eq.displacement.values[-1, 2]
    assert abs(tip_height) < 1e-3 * (st[-1] - 0.1)


def test_linearize_about_an_axially_loaded_blade_has_its_geometric_stiffness():
    """A non-rotating cantilever under a uniform outward load q_x (T = q (L - x)).

    Reference: Frobenius series of w'''' - (q L^3/EI) [(1 - x) w']' = w_bar^2 w
    (struct_references.rotating_flap_frobenius with centrifugal=False); linearize must take
    the tension from the loaded co-rotational equilibrium.
    """
    q = 20.0  # N/m on EI = m = L = 1: q L^3 / EI = 20
    rotor = uniform_rotor(hub=0.1, ei_lag=1.0, gj=2.0, inertia_flap=1e-6, inertia_lag=1e-6, elements=20)
    st = np.linspace(0.1, 1.1, 21)
    loads = SectionLoads.zeros(1, st.size)
    loads.force[0, :, 0] = q
    ds = TimoshenkoStructure(modes=6).linearize(rotor, OperatingCondition(0.0, 0.0), st, loads)
    ref = rotating_flap_frobenius(1.0, q, n=2, centrifugal=False)
    flap = [2 * np.pi * f for f, name in zip(ds.frequency.values, ds.mode.values, strict=True) if "flap" in name]
    np.testing.assert_allclose(flap[:2], ref, rtol=5e-3)
    assert ref[0] > 1.3 * 3.516  # the tension matters: +30 % on flap1 over the unloaded beam
