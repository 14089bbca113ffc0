"""Hover verification of the llfw plugin on the Sharpe rotor (slow: free-wake marching).

The self-convergence studies (panel count, time step, kept wake) march several wakes of 16 revolutions each:
they are ``long`` (``python -m pytest -m long tests/llfw``), outside the CI budget.

Rotor: 2 blades, R = 0.9615 m, hub 0.091 m, chord 0.0864 m, NACA 0012, untwisted,
1000 rpm, collective 6 degree (paper Table 1; workflows/rotors/sharpe.yaml).
"""

from __future__ import annotations

import numpy as np
import pytest

from rotorstab import OperatingCondition, Rotor, SectionMotion
from rotorstab.engine.registry import get_registry
from rotorstab_llfw.plugin import LiftingLineFreeWake

SHARPE = {"blades": 2, "hub_radius": 0.091, "blade_length": 0.8705, "chord": 0.0864, "airfoil": "naca0012"}
OMEGA = 1000 * np.pi / 30
RHO = 1.225
#: the default wake (lattice 4 rev, far wake from 4 rev, cut 2 R below the disk; docs/llfw.md) at 12 panels
#: and 15 degree steps (the defaults take 10 degree)
HOVER = {"n_panels": 12, "azimuth_step": 15.0}


@pytest.fixture(scope="module")
def hover():
    rotor = Rotor.from_dict(SHARPE)
    cond = OperatingCondition(rotor_speed=OMEGA, collective_pitch=np.radians(6.0))
    plugin = LiftingLineFreeWake(**HOVER)
    n = HOVER["n_panels"]
    ds = plugin.steady(rotor, cond, SectionMotion.zeros(2, n))
    state = plugin._states.marched.values()[0]  # the marched wake of the undeformed blade
    return plugin, rotor, cond, ds, state


def _momentum(ds, rotor):
    thrust = float(ds.thrust)
    area = np.pi * rotor.radius**2
    vh = np.sqrt(thrust / (2 * RHO * area))
    ct = thrust / (RHO * area * (OMEGA * rotor.radius) ** 2)
    sigma = rotor.blades * 0.0864 / (np.pi * rotor.radius)
    return thrust, vh, ct, sigma


@pytest.mark.slow
def test_induced_power_factor_vs_momentum_theory(hover):
    # Reference: momentum theory (Leishman 2006, eq. 2.15 and sec. 3.3.3): the ideal (uniform)
    # inflow v_h = sqrt(T / (2 rho A)) needs the least induced power, T v_h, so kappa >= 1; measured
    # hover rotors have kappa ~ 1.1-1.25 (tip loss, non-uniform inflow).  Checked: the lifting-line
    # sum(dT v_i) / (T v_h) lies in [1.0, 1.25].  The lower end is the theory's bound, not the
    # measured 1.1: with the half-chord vortex core the returning tip vortex induces less tip loss
    # than the measured ones (docs/llfw.md gives kappa against collective).  (llfw 0.3.0, wake cut
    # by age: up to 1.4.)
    plugin, rotor, cond, ds, _ = hover
    thrust, vh, ct, sigma = _momentum(ds, rotor)
    dT = rotor.blades * ds.force.sel(component="z").values * plugin._geometry(rotor).width
    kappa = float(np.sum(dT * ds.induced_velocity.values) / (thrust * vh))
    assert 1.0 <= kappa <= 1.25
    # blade-loading range of Sharpe's 6 degree point: C_T/sigma ~ 0.05 (simple BEM, Leishman eq. 3.63:
    # C_T = sigma a/2 (theta/3 - lambda/2) with a ~ 5.7, lambda = sqrt(C_T/2) gives 0.047)
    assert 0.040 < ct / sigma < 0.058


@pytest.mark.slow
def test_thrust_and_inflow_vs_bem(hover):
    # Reference: the BEM plugin (independent method: annulus momentum + Prandtl tip loss) at the same
    # condition, and the blade-element strip theory (tests/references/blade_element.py, Leishman 2006 sec.
    # 3.2), which knows the two models by their inflow alone.  Issue 13, item 2: thrust within 5 % of BEM,
    # or the difference explained by the inflow distributions.  Measured (llfw 0.5.0, 12 panels, 15 deg,
    # 6 deg): 97.38 N against BEM's 102.25 N (-4.8 %); strip theory with each model's own inflow 98.17 and
    # 103.42 N (0.8 and 1.1 % above the models' loads: the two models' own load formulations);
    # with the free wake's inflow on BEM's strips the thrust ratio 0.9520 against the models' 0.9524.
    from references.blade_element import blade_element_thrust
    from rotorstab.airfoil import load_polar

    plugin, rotor, cond, ds, _ = hover
    try:
        bem = get_registry().create("aerodynamics", "bem", {})
    except Exception as exc:  # pragma: no cover - the BEM plugin is another package
        pytest.skip(f"bem plugin unavailable: {exc}")
    r_b = bem.stations(rotor)
    ref = bem.steady(rotor, cond, SectionMotion.zeros(2, r_b.size))
    r = ds.station.values
    v_l, v_b = ds.induced_velocity.values, ref.induced_velocity.values
    t_l, t_b = float(ds.thrust), float(ref.thrust)

    def strips(radius, width, inflow):
        return blade_element_thrust(radius, width, inflow, cond.collective_pitch, OMEGA, SHARPE["chord"],
                                    rotor.blades, load_polar(SHARPE["airfoil"]).coefficients, RHO)

    w_b = ref.station_width.values
    # each model's loads are the strip theory's with its own inflow (to 1.5 %)
    assert strips(r, plugin._geometry(rotor).width, v_l) == pytest.approx(t_l, rel=0.015)
    assert strips(r_b, w_b, v_b) == pytest.approx(t_b, rel=0.015)
    # the free wake's inflow on BEM's strips (linear interpolation, held beyond the end stations): the
    # thrust ratio of the two models is that of their inflows, to 1 %
    explained = strips(r_b, w_b, np.interp(r_b, r, v_l)) / strips(r_b, w_b, v_b)
    assert explained == pytest.approx(t_l / t_b, rel=0.01)
    # the two agree to first order (10 %); the 5 % of the issue holds at 9-12 deg and not at 3-6 deg, where
    # the difference is the inflow's as asserted above (docs/llfw.md, 16-revolution means at 3-12 deg)
    assert t_l == pytest.approx(t_b, rel=0.10)
    # the inflow distributions agree to 25 % of v_h in RMS over 0.3 < r/R < 0.9 (llfw 0.4.0: 18 %; the free
    # wake's inflow rises more steeply towards the tip)
    _, vh, _, _ = _momentum(ds, rotor)
    sel = (r / rotor.radius > 0.3) & (r / rotor.radius < 0.9)
    rms = np.sqrt(np.mean((v_l[sel] - np.interp(r[sel], r_b, v_b)) ** 2))
    assert rms < 0.25 * vh


def _tip_vortex(w):
    """Tip-vortex position per node row of blade 0: the centroid of the outboard trailed vorticity.

    Betz roll-up: the vorticity trailed outboard of the peak bound circulation rolls up into the tip
    vortex, whose centre is its circulation-weighted centroid; with a fine tip discretisation the tip
    node alone carries only part of it.
    """
    g = w.gamma[0]  # (rings, n)
    j_peak = int(np.argmax(g[0]))
    gp = np.pad(g, ((0, 0), (1, 1)))
    trail = (gp[:, :-1] - gp[:, 1:])[:, j_peak + 1:]  # (rings, nodes outboard of the peak)
    weight = np.clip(trail, 0.0, None)
    weight = np.concatenate([weight, weight[-1:]])  # the last node row takes the last ring's weights
    nodes = w.nodes[0, :, j_peak + 1:]
    return (weight[..., None] * nodes).sum(axis=1) / weight.sum(axis=1)[:, None]


def _landgrebe(hover):
    """Tip-vortex radius and height (r/R, z/R) over the first revolution of age, and Landgrebe's.

    Landgrebe's prescribed-wake relations (Landgrebe 1972; Leishman 2006, eq. 10.15-10.17):
    r/R = A + (1 - A) exp(-lambda psi_w), A = 0.78, lambda = 0.145 + 27 C_T;
    z/R = k1 psi_w for psi_w <= 2 pi / N, k1 2 pi/N + k2 (psi_w - 2 pi/N) beyond,
    k1 = -0.25 (C_T/sigma + 0.001 theta_tw), k2 = -(1 + 0.01 theta_tw) sqrt(C_T), theta_tw = 0 (deg).
    The tip vortex is the centroid of the outboard trailed vorticity (see _tip_vortex).
    """
    plugin, rotor, cond, ds, state = hover
    thrust, vh, ct, sigma = _momentum(ds, rotor)
    w = state.wake
    tip = _tip_vortex(w)
    psi = OMEGA * w.row_age
    sel = psi <= 2 * np.pi + 1e-9
    r = np.hypot(tip[sel, 0], tip[sel, 1]) / rotor.radius
    z = tip[sel, 2] / rotor.radius
    lam = 0.145 + 27 * ct
    r_l = 0.78 + 0.22 * np.exp(-lam * psi[sel])
    k1, k2, b = -0.25 * ct / sigma, -np.sqrt(ct), 2 * np.pi / rotor.blades
    z_l = np.where(psi[sel] <= b, k1 * psi[sel], k1 * b + k2 * (psi[sel] - b))
    return r, z, r_l, z_l


# Compared over the first revolution of wake age (beyond, free-wake hover wakes wander: Leishman 2006 sec.
# 10.7): RMS deviation <= 0.03 R radially and 0.02 R axially, at most 0.06 R radially and 0.05 R axially (the
# aperiodic free wake is sampled at one instant; near the passage under the next blade, psi_w ~ 180 degree, the
# outboard trailed vorticity is momentarily displaced); the scatter of the data Landgrebe fitted and the known
# under-contraction of coarse free wakes set these.

@pytest.mark.slow
def test_tip_vortex_contraction_vs_landgrebe(hover):
    # Reference: Landgrebe's contraction (see _landgrebe).  Measured (llfw 0.2.0): radial RMS 0.028 R,
    # largest 0.051 R at one revolution of age.
    r, z, r_l, _ = _landgrebe(hover)
    assert np.sqrt(np.mean((r - r_l) ** 2)) < 0.03 and np.abs(r - r_l).max() < 0.06
    # and the tip vortex does contract and descend over the first revolution
    assert r[-1] < 0.95 and z[-1] < -0.1


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the converged wake's tip vortex descends faster than Landgrebe's after "
                                       "the first blade passage (docs/llfw.md, 'Hover validation')")
def test_tip_vortex_descent_vs_landgrebe(hover):
    # Reference: Landgrebe's descent (see _landgrebe).  Measured (llfw 0.5.0, 12 panels, 15 deg, 6 deg):
    # axial RMS 0.0216 R, at one revolution of age -0.247 R against -0.200 R; llfw 0.4.0 (root vortex free,
    # slipstream descent) met it.  Kept as a strict expected failure: it passes again when the descent after
    # the passage (Landgrebe's k2 = -sqrt(C_T)) is met, and then the mark must go.
    _, z, _, z_l = _landgrebe(hover)
    assert np.sqrt(np.mean((z - z_l) ** 2)) < 0.02 and np.abs(z - z_l).max() < 0.05


def _steady(**opts):
    rotor = Rotor.from_dict(SHARPE)
    cond = OperatingCondition(rotor_speed=OMEGA, collective_pitch=np.radians(6.0))
    plugin = LiftingLineFreeWake(**opts)
    n = plugin.options["n_panels"]
    return plugin.steady(rotor, cond, SectionMotion.zeros(2, n))


def _thrust(**opts):
    return float(_steady(**opts).thrust)


#: how the self-convergence runs march: at least 16 revolutions, the loads averaged over the last 8.  The free
#: wake's revolution-mean thrust scatters by about 1 % and drifts for ten revolutions or so after the start, so
#: the default mean (the last 2 of at least 6) carries differences of the order the tests resolve
#: (workflows/llfw_hover_convergence.py, MEASURE).
MEASURE = {"steady_min_revolutions": 16.0, "steady_average_revolutions": 8}


@pytest.mark.long
def test_convergence_with_panel_count():
    # Self-convergence (uniform panels, 15 degree steps): 4 -> 8 -> 16 panels (one particle per
    # 2, 2 and 4 panels: particles a quarter of the radius wide), the thrust change shrinks and the
    # finest pair agrees to 3 %.  Marched as MEASURE says: with the default 2-revolution mean a fresh
    # build of the kernels (numba's round-off differs from its cached build) gave 102.06 and 98.69 N at
    # 8 and 16 panels, 3.4 %: the free wake's scatter, not the panel count.
    t4, t8, t16 = (_thrust(n_panels=n, azimuth_step=15.0, panels_per_particle=p, **MEASURE)
                   for n, p in ((4, 1), (8, 2), (16, 4)))
    assert abs(t16 - t8) < abs(t8 - t4)
    assert abs(t16 - t8) < 0.03 * t16


@pytest.mark.long
def test_convergence_with_time_step():
    # Self-convergence in the azimuth step (8 panels, 2 per particle): 30 -> 15 -> 7.5 degree, the
    # change shrinks and the finest pair agrees to 3 %.  Measured (llfw 0.4.0, MEASURE): 97.34, 101.10,
    # 101.87 N; with the default 2-revolution mean 97.7, 100.1, 102.5 N, which failed the first condition
    # (this test was a strict xfail).
    t30, t15, t75 = (_thrust(n_panels=8, panels_per_particle=2, azimuth_step=a, **MEASURE) for a in (30.0, 15.0, 7.5))
    assert abs(t75 - t15) < abs(t15 - t30)
    assert abs(t75 - t15) < 0.03 * t75


def _kept_wake_doubled() -> dict:
    """Every length of the default kept wake doubled: lattice depth and age, free age, cut depth, particle age."""
    d = {k: v["default"] for k, v in LiftingLineFreeWake.options_schema["properties"].items()}
    keys = ("near_wake_depth", "near_wake_revolutions", "free_wake_revolutions", "far_wake_depth",
            "particle_max_age_revolutions")
    return {k: 2 * d[k] for k in keys}


#: how the kept-wake test marches: 60 revolutions, the last 16 averaged.  The doubled kept wake's start
#: transient lasts about twice as long as the default's (the vorticity shed at the start takes twice as long
#: to leave it): at 6 degree its revolution means settle after about 30 revolutions, at 3 degree after about
#: 40, so 8 of 16 revolutions (MEASURE) averaged the doubled wake inside its transient (docs/llfw.md)
KEPT_WAKE_MEASURE = {"steady_min_revolutions": 60.0, "steady_max_revolutions": 60.0, "steady_average_revolutions": 16}


#: the wake of llfw 0.4.0 and earlier: the root vortex left free, every prescribed particle at the slipstream's
#: tip-vortex speed
WAKE_040 = {"root_vortex": "free", "far_wake_descent": "slipstream"}


@pytest.mark.long
@pytest.mark.parametrize("treatment", [
    pytest.param({}, id="defaults"),
    pytest.param(WAKE_040, id="llfw-0.4.0-wake", marks=pytest.mark.xfail(
        strict=True, reason="the llfw 0.4.0 wake (root vortex free, slipstream descent) is not converged in "
        "the kept wake: doubled and marched 60 revolutions, 16 averaged, the 6 degree thrust falls from 98.30 to "
        "95.06 N (docs/llfw.md)")),
])
def test_converged_in_the_kept_wake_length(treatment):
    # Self-convergence in the wake truncation (issue 13): doubling the kept wake (every length of it: the
    # lattice depth and its backstop age, the free age, the far-wake cut depth, the particle age) changes
    # thrust and power by less than 1.5 % and the inflow over 0.2 < r/R < 0.95 by less than 3 % of v_h in
    # RMS; both marched as KEPT_WAKE_MEASURE says.  Measured with the defaults (llfw 0.5.0,
    # workflows/llfw_hover_convergence.py --average 16 with 60 revolutions, docs/llfw.md): 95.31 ->
    # 94.57 N (-0.77 %, standard error of the difference 1.15 %), power -0.22 %, RMS inflow 0.46 %;
    # llfw 0.4.0 with its options root_vortex: hub, far_wake_descent: accelerating, no relaxation: 94.40 ->
    # 94.52 N (+0.12 %, standard error of the difference 0.66 %), power -0.48 %.  (llfw 0.3.0, wake cut by
    # age, moved the 6 degree thrust by 9 % from 4 to 8 revolutions.)
    rotor = Rotor.from_dict(SHARPE)
    ds = _steady(**HOVER, **KEPT_WAKE_MEASURE, **treatment)
    long = _steady(**HOVER, **KEPT_WAKE_MEASURE, **treatment, **_kept_wake_doubled())
    assert float(long.thrust) == pytest.approx(float(ds.thrust), rel=0.015)
    assert float(long.power) == pytest.approx(float(ds.power), rel=0.015)
    _, vh, _, _ = _momentum(ds, rotor)
    r = ds.station.values / rotor.radius
    sel = (r > 0.2) & (r < 0.95)
    diff = long.induced_velocity.values[sel] - ds.induced_velocity.values[sel]
    assert np.sqrt(np.mean(diff**2)) < 0.03 * vh
