"""Steady verification of the bem plugin: closed-form thrust, induced power, load and momentum balance."""

from __future__ import annotations

import numpy as np
import pytest

from rotorstab.kinematics import OperatingCondition, SectionMotion
from rotorstab.rotor import Rotor
from rotorstab.testing import parametrize_with_checks
from rotorstab_bem.plugin import BEMAerodynamics

LIFT_SLOPE = 2.0 * np.pi


def linear_polar(path, drag: float = 0.0) -> str:
    """A Reynolds-independent polar with cl = 2 pi alpha for |alpha| <= 20 deg and constant cd."""
    lines = ["airfoil: linear test section"]
    for a in (-180.0, -20.0, 20.0, 180.0):
        cl = LIFT_SLOPE * np.radians(a) if abs(a) <= 20 else 0.0
        lines.append(f"{a} {cl:.15g} {drag} 0")
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def make_rotor(airfoil: str, blades: int = 2, twist=0.0, hub: float = 0.05, length: float = 0.95,
               chord: float = 0.06) -> Rotor:
    return Rotor.from_dict({"blades": blades, "hub_radius": hub, "blade_length": length, "chord": chord,
                            "twist": twist, "airfoil": airfoil})


HOVER = OperatingCondition(rotor_speed=100.0, collective_pitch=np.radians(8.0))


def closed_form_ct(sigma: float, theta: float, x0: float) -> tuple[float, float]:
    """Uniform-inflow BEMT of an untwisted rectangular blade from x0 = r0/R to the tip, linear lift.

    C_T = (sigma a / 2) [theta (1 - x0^3)/3 - lambda (1 - x0^2)/2], lambda = sqrt(C_T / 2)
    (Johnson 1980, Helicopter Theory, sections 2.4 and 2.6; Leishman 2006, eq. 3.63 with root cutout).
    """
    a = sigma * LIFT_SLOPE / 2 * theta * (1 - x0**3) / 3
    b = sigma * LIFT_SLOPE / 2 * (1 - x0**2) / 2
    lam = (-b + np.sqrt(b * b + 8 * a)) / 4
    return 2 * lam * lam, lam


@pytest.mark.parametrize("collective_deg", [4.0, 8.0, 12.0])
def test_uniform_inflow_hover_thrust_matches_closed_form(tmp_path, collective_deg):
    rotor = make_rotor(linear_polar(tmp_path / "lin.dat"))
    aero = BEMAerodynamics(inflow="uniform", tip_loss=False, root_loss=False, compressibility=False,
                           stations=60)
    cond = HOVER.with_(collective_pitch=np.radians(collective_deg))
    ds = aero.steady(rotor, cond, SectionMotion.zeros(2, 60))
    sigma = 2 * 0.06 / (np.pi * rotor.radius)
    ct_ref, lam_ref = closed_form_ct(sigma, cond.collective_pitch, rotor.root_cutout / rotor.radius)
    # Reference: closed-form blade-element/momentum hover thrust (small angles), within 0.5 % (issue 4).
    assert float(ds.thrust_coefficient) == pytest.approx(ct_ref, rel=5e-3)
    assert float(ds.inflow_ratio[0]) == pytest.approx(lam_ref, rel=5e-3)


def test_induced_power_factor_of_momentum_theory(tmp_path):
    polar = linear_polar(tmp_path / "lin.dat", drag=0.01)
    # Ideal twist theta = theta_tip R / r gives uniform inflow, the minimum induced power; over the
    # annulus x0 < r/R < 1 momentum theory gives v = sqrt(T / (2 rho pi R^2 (1 - x0^2))), i.e.
    # kappa = 1 / sqrt(1 - x0^2) against the full-disk ideal (Leishman 2006, sections 3.3.4 and 3.3.5).
    x0 = 0.2
    r = np.linspace(x0, 1.0, 200)
    theta_tip = 6.0
    twist = {"r": r.tolist(), "values": (theta_tip / r - theta_tip).tolist()}
    rotor = make_rotor(polar, twist=twist, hub=x0, length=1.0 - x0)
    cond = HOVER.with_(collective_pitch=np.radians(theta_tip))
    # (momentum theory without swirl: the ideal twist is derived for an irrotational wake)
    ideal = BEMAerodynamics(inflow="bem", tip_loss=False, root_loss=False, compressibility=False, swirl=False,
                            stations=80).steady(rotor, cond, SectionMotion.zeros(2, 80))
    assert float(ideal.induced_power_factor) == pytest.approx(1 / np.sqrt(1 - x0**2), rel=3e-3)
    lam = ideal.inflow_ratio.values
    assert np.ptp(lam) / lam.mean() < 0.02  # the inflow is uniform (to the small-angle terms)
    # Uniform momentum inflow: P_i = T v exactly, kappa = 1.
    rect = make_rotor(polar)
    uni = BEMAerodynamics(inflow="uniform", compressibility=False).steady(rect, cond, SectionMotion.zeros(2, 30))
    assert float(uni.induced_power_factor) == pytest.approx(1.0, rel=1e-9)
    # Annular BEM with Prandtl tip loss on a rectangular untwisted blade: kappa > 1, in the
    # 1.1 .. 1.3 band of untwisted rotors (Leishman 2006 fig. 3.13 / section 3.3.5).
    tl = BEMAerodynamics(inflow="bem", tip_loss=True, root_loss=False, compressibility=False,
                         stations=60).steady(rect, cond, SectionMotion.zeros(2, 60))
    assert 1.1 < float(tl.induced_power_factor) < 1.3


def test_load_and_momentum_balance_and_energy(tmp_path):
    rotor = make_rotor("naca0012")
    aero = BEMAerodynamics(stations=30)
    motion = SectionMotion.zeros(2, 30)
    ds = aero.steady(rotor, HOVER, motion)
    w = ds.station_width.values
    f = ds.force.sel(component=["x", "y", "z"]).values
    r = ds.station.values
    # Integrated station loads equal the reported thrust and torque (load balance, issue 4).
    assert 2 * np.sum(f[:, 2] * w) == pytest.approx(float(ds.thrust), rel=1e-12)
    torque = -2 * np.sum((r * f[:, 1] + ds.moment.values[:, 2]) * w)
    assert torque == pytest.approx(float(ds.torque), rel=1e-12)
    assert float(ds.power) == pytest.approx(float(ds.torque) * HOVER.rotor_speed, rel=1e-12)
    # Annular momentum balance (the BEM equations): N dT/dr = 4 pi rho r F v (V_c + v).
    v = ds.induced_velocity.values
    momentum = 4 * np.pi * HOVER.air_density * r * ds.loss_factor.values * v * v
    np.testing.assert_allclose(2 * f[:, 2], momentum, rtol=1e-9, atol=1e-9 * momentum.max())
    # Energy: shaft power = induced + profile + swirl power (hover), an independent assembly of the same
    # loads: the section force does the work D|W| + f_z v + (-f_y) v_t on the air (W = relative velocity).
    assert float(ds.swirl_power) > 0.0
    assert float(ds.power) == pytest.approx(float(ds.induced_power + ds.profile_power + ds.swirl_power), rel=1e-9)
    # Swirl at the disk from Kelvin's theorem, v_t = N Gamma / (4 pi r F) (Glauert 1935).
    gamma = 0.5 * ds.chord.values * ds.section_speed.values * ds.cl.values
    vt = 2 * gamma / (4 * np.pi * r * ds.loss_factor.values)
    np.testing.assert_allclose(ds.swirl_velocity.values, vt, rtol=1e-8, atol=1e-9 * vt.max())
    # The widths tile the lifting span exactly.
    assert w.sum() == pytest.approx(rotor.radius - rotor.root_cutout, rel=1e-14)


def test_elastic_twist_acts_as_pitch_and_dataset_contract(tmp_path):
    rotor = make_rotor("naca0012")
    aero = BEMAerodynamics()
    n = len(aero.stations(rotor))
    rot = np.zeros((2, n, 3))
    rot[..., 0] = np.radians(1.5)
    twisted = aero.steady(rotor, HOVER, SectionMotion(np.zeros((2, n, 3)), rot))
    pitched = aero.steady(rotor, HOVER.with_(collective_pitch=HOVER.collective_pitch + np.radians(1.5)),
                          SectionMotion.zeros(2, n))
    # A uniform elastic twist is kinematically identical to the same extra collective.
    assert float(twisted.thrust) == pytest.approx(float(pitched.thrust), rel=1e-12)
    # A flap-up slope phi_y = -du_z/dx tilts the lift inwards: f_x < 0 (Newton, geometry).
    rot = np.zeros((2, n, 3))
    rot[..., 1] = -0.05
    coned = aero.steady(rotor, HOVER, SectionMotion(np.zeros((2, n, 3)), rot))
    assert np.all(coned.force.sel(component="x").values < 0)
    ratio = coned.force.sel(component="x") / coned.force.sel(component="z")
    np.testing.assert_allclose(ratio.values, -0.05, rtol=0.05)
    for name, var in {**twisted.data_vars, **twisted.coords}.items():
        assert "units" in var.attrs and "long_name" in var.attrs, name
    assert twisted.force.dims == ("station", "component")


def test_registered_through_entry_point_and_options_schema():
    from rotorstab.engine.registry import Registry

    reg = Registry()
    reg.load_entry_points()
    assert reg.plugins["aerodynamics"]["bem"].cls is BEMAerodynamics
    schema = BEMAerodynamics.options_schema
    assert schema["additionalProperties"] is False
    for prop in schema["properties"].values():
        assert "default" in prop and "description" in prop
    with pytest.raises(TypeError):
        BEMAerodynamics(no_such_option=1)


@parametrize_with_checks([BEMAerodynamics])
def test_conformance_kit(plugin, check):
    # The core's contract checks for an aerodynamic fidelity (stations, dataset, steady simulation), one test each.
    check()


def test_section_kinematics_in_hover():
    rotor = make_rotor("naca0012")
    ds = BEMAerodynamics(compressibility=False).steady(rotor, HOVER, SectionMotion.zeros(2, 30))
    r = ds.station.values
    v = ds.induced_velocity.values
    vt = ds.swirl_velocity.values
    # Reference: blade-element kinematics, alpha = theta - atan((V_c + v) / (Omega r - v_t)),
    # V = sqrt((Omega r - v_t)^2 + (V_c + v)^2) (Leishman 2006, eq. 3.50, with the swirl v_t).
    in_plane = HOVER.rotor_speed * r - vt
    np.testing.assert_allclose(ds.angle_of_attack.values, HOVER.collective_pitch - np.arctan2(v, in_plane),
                               rtol=0, atol=1e-14)
    np.testing.assert_allclose(ds.section_speed.values, np.hypot(in_plane, v), rtol=1e-13)
    # A lead velocity adds to the rotational speed, a flap-up velocity to the inflow (simulation, frozen
    # inflow, quasi-steady sections, no accelerations -> no non-circulatory loads).
    aero = BEMAerodynamics(compressibility=False, dynamic_inflow="none", section_model="quasi_steady")
    sim = aero.simulation(rotor, HOVER, SectionMotion.zeros(2, 30), 1e-3)
    vel = np.zeros((2, 30, 3))
    vel[..., 1] = 3.0
    vel[..., 2] = 0.5
    sim.advance(1e-3, SectionMotion(np.zeros((2, 30, 3)), np.zeros((2, 30, 3)), vel))
    d = sim.diagnostics()
    expected_alpha = HOVER.collective_pitch - np.arctan2(v + 0.5, in_plane + 3.0)
    np.testing.assert_allclose(d["alpha"][0], expected_alpha, atol=1e-14)
    np.testing.assert_allclose(d["speed"][1], np.hypot(in_plane + 3.0, v + 0.5), rtol=1e-13)
