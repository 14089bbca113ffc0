"""Tests of rotorstab.airfoil: file format, interpolation, compressibility, shipped NACA 0012, analytic polars."""

from __future__ import annotations

import numpy as np
import pytest

from rotorstab.airfoil import (
    ANALYTIC_STALL_BLEND_DEG,
    ANALYTIC_STEP_DEG,
    Polar,
    analytic_polar,
    load_polar,
    parse_polar,
    prandtl_glauert_factor,
)

TWO_TABLES = """
airfoil: test plate
reynolds: 1e5
-180 0 1 0
0 0 0.01 0
180 0 1 0
reynolds: 1e6
-180 0 2 0
0 0 0.02 0
180 0 2 0
"""

LINEAR = """
airfoil: linear
default_reynolds: 5e5
-180 0 0 0
-20 -2 0.1 0
20 2 0.1 0
180 0 0 0
"""


def test_shipped_naca0012_matches_sheldahl_klimas_drag():
    p = load_polar("naca0012")
    # Reference: Sheldahl & Klimas (1981) SAND80-2114, NACA 0012 cd at alpha = 5 deg,
    # Re = 3.6e5: 0.0113; Re = 1e6: 0.0091 (tabulated values, reproduced at the table Re).
    assert p.coefficients(np.radians(5.0), 3.6e5)[1] == pytest.approx(0.0113, abs=1e-6)
    assert p.coefficients(np.radians(5.0), 1e6)[1] == pytest.approx(0.0091, abs=1e-6)
    # Reference: Sheldahl & Klimas (1981) NACA 0012 lift at Re = 3.6e5: cl = 0.11 per degree up to 7 deg,
    # cl(8 deg) = 0.8542, maximum 0.9811 at 10 deg; symmetric section alpha0 = 0.
    assert p.lift_slope == pytest.approx(0.11 * 180 / np.pi, rel=1e-9)
    assert p.alpha0 == pytest.approx(0.0, abs=1e-12)
    assert p.coefficients(np.radians(8.0), 3.6e5)[0] == pytest.approx(0.8542, abs=1e-9)
    assert np.degrees(p.stall_angle) == pytest.approx([10.0] * p.reynolds.size)


def test_shipped_naca0012_symmetry_and_range():
    p = load_polar("naca0012")
    a = np.radians(np.linspace(-179.5, 179.5, 719))
    cl, cd, cm = p.coefficients(a, 6e5)
    cl_n, cd_n, cm_n = p.coefficients(-a, 6e5)
    # Symmetric airfoil (exact property): cl, cm odd and cd even in alpha.
    np.testing.assert_allclose(cl_n, -cl, atol=1e-12)
    np.testing.assert_allclose(cd_n, cd, atol=1e-12)
    np.testing.assert_allclose(cm_n, -cm, atol=1e-12)
    assert np.all(cd > 0)
    # Sheldahl & Klimas (1981) at 90 deg: cl = 0.07, cd = 1.80 (tabulated).
    cl90, cd90, _ = p.coefficients(np.pi / 2, 6e5)
    assert cl90 == pytest.approx(0.07, abs=1e-9) and cd90 == pytest.approx(1.80, abs=1e-9)


def test_reynolds_interpolation_is_linear_in_log_re_and_clamped():
    p = parse_polar(TWO_TABLES)
    # Half way in log(Re) between 1e5 and 1e6 is sqrt(10)*1e5: cd = mean of 0.01 and 0.02.
    assert p.coefficients(0.0, np.sqrt(10) * 1e5)[1] == pytest.approx(0.015)
    assert p.coefficients(0.0, 1e4)[1] == pytest.approx(0.01)
    assert p.coefficients(0.0, 1e8)[1] == pytest.approx(0.02)
    # Broadcast over arrays of alpha and Re.
    cl, cd, cm = p.coefficients(np.zeros((2, 3)), np.array([1e5, 1e6, 1e7]))
    assert cd.shape == (2, 3)


def test_prandtl_glauert_on_attached_lift():
    p = parse_polar(LINEAR)
    assert p.reference_reynolds == 5e5
    alpha = np.radians(4.0)
    cl0 = p.coefficients(alpha, mach=0.0)[0]
    cl5 = p.coefficients(alpha, mach=0.5)[0]
    # Reference: Prandtl-Glauert rule cl(M) = cl(0) / sqrt(1 - M^2) (Anderson 2003, eq. 9.36).
    assert cl5 / cl0 == pytest.approx(1.0 / np.sqrt(1.0 - 0.25), rel=1e-12)
    assert prandtl_glauert_factor(0.99) == pytest.approx(1 / np.sqrt(1 - 0.81))
    # Wrapping: alpha + 2 pi gives the same coefficients.
    assert p.coefficients(alpha + 2 * np.pi)[0] == pytest.approx(cl0)


def test_bad_files_are_reported_with_line_numbers(tmp_path):
    with pytest.raises(ValueError, match="line 3"):
        parse_polar("reynolds: 1e6\n-180 0 1 0\n0 0 0.01\n180 0 1 0\n")
    with pytest.raises(ValueError, match="-180..180"):
        parse_polar("reynolds: 1e6\n-10 0 1 0\n10 0 1 0\n")
    with pytest.raises(FileNotFoundError, match="naca0012"):
        load_polar("no_such_airfoil")
    f = tmp_path / "plate.dat"
    f.write_text(TWO_TABLES)
    assert load_polar(str(f)).name == "test plate"


# -- analytic polars (docs/airfoil.md, "Analytic airfoil") ----------------------------------------------

#: The documented example: NACA 0012-like slope and drag, stall at 12 degree.
ANALYTIC = {"lift_slope": 5.73, "cd0": 0.0079, "cm0": -0.01, "alpha0": -1.5, "stall_angle": 12.0, "name": "linear"}


def _attached_angles(alpha0_deg: float, stall_deg: float) -> np.ndarray:
    """Angles (rad) strictly inside the attached range, on and between table nodes."""
    rng = np.random.default_rng(7)
    a = np.concatenate([np.linspace(-stall_deg, stall_deg, 241), rng.uniform(-stall_deg, stall_deg, 200)])
    return np.radians(alpha0_deg + a)


@pytest.mark.parametrize("stall", [12.0, None])
def test_analytic_polar_attached_range_is_the_formula(stall):
    spec = dict(ANALYTIC, stall_angle=stall)
    p = analytic_polar(**spec)
    k, a0 = spec["lift_slope"], np.radians(spec["alpha0"])
    alpha = _attached_angles(spec["alpha0"], 12.0)
    cl, cd, cm = p.coefficients(alpha)
    # Reference: the analytic definition (docs/airfoil.md): cl = lift_slope (alpha - alpha0), cd = cd0, cm = cm0;
    # piecewise-linear interpolation of a linear function is exact when the breakpoints +-stall are nodes.
    np.testing.assert_allclose(cl, k * (alpha - a0), rtol=0, atol=1e-12)
    np.testing.assert_allclose(cd, spec["cd0"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(cm, spec["cm0"], rtol=0, atol=1e-12)
    # Reference: the same definition; Polar.lift_slope is a central difference over +-2 degree about alpha0,
    # exact for linear lift, and Polar.alpha0 the zero of cl.
    assert p.lift_slope == pytest.approx(k, rel=1e-12)
    assert p.alpha0 == pytest.approx(a0, abs=1e-12)
    assert p.reynolds.size == 1 and p.name == "linear"


def test_analytic_polar_without_stall_is_linear_over_the_whole_table():
    p = analytic_polar(lift_slope=2 * np.pi, cd0=0.0, alpha0=2.0)
    alpha = np.radians(np.linspace(-179.95, 179.95, 3001))
    cl, cd, cm = p.coefficients(alpha)
    # Reference: analytic definition without stall_angle, cl = lift_slope (alpha - alpha0) for alpha in [-180, 180).
    np.testing.assert_allclose(cl, 2 * np.pi * (alpha - np.radians(2.0)), rtol=0, atol=1e-12)
    assert np.all(cd == 0.0) and np.all(cm == 0.0)
    # Reference: docs/airfoil.md, stall_angle = pi without stall, so the Prandtl-Glauert factor 1/sqrt(1 - M^2)
    # (Anderson 2003, eq. 9.36) applies at every angle, here 150 degree, far past any table's stall.
    assert p.stall_angle == pytest.approx([np.pi], abs=0)
    a = np.radians(150.0)
    assert p.coefficients(a, mach=0.6)[0] / p.coefficients(a)[0] == pytest.approx(1 / np.sqrt(1 - 0.36), rel=1e-12)


def test_analytic_polar_is_continuous_at_stall():
    p = analytic_polar(**ANALYTIC)
    k, a0, s = ANALYTIC["lift_slope"], np.radians(ANALYTIC["alpha0"]), np.radians(ANALYTIC["stall_angle"])
    eps = 1e-9
    for sign in (1.0, -1.0):
        below = p.coefficients(a0 + sign * (s - eps))
        above = p.coefficients(a0 + sign * (s + eps))
        # Reference: docs/airfoil.md, the offsets of cl and cd at the stall angle fade linearly over the blend
        # width, so both are continuous: a step of 2 eps changes them by at most max|slope| 2 eps (slopes < 10).
        assert abs(above[0] - below[0]) < 20 * eps and abs(above[1] - below[1]) < 20 * eps
        # Reference: analytic definition at the stall angle itself, cl = lift_slope stall_angle (odd in a).
        assert p.coefficients(a0 + sign * s)[0] == pytest.approx(sign * k * s, abs=1e-12)
    # Reference: Polar.stall_angle convention (docs/airfoil.md): alpha0 + stall_angle, the same value the table
    # analysis of Polar finds when it is left to compute it (cl drops past stall for this lift slope).
    assert p.stall_angle == pytest.approx([a0 + s], abs=1e-15)
    computed = Polar(p.name, p.alpha, p.reynolds, p.cl, p.cd, p.cm, p.reference_reynolds)
    assert computed.stall_angle == pytest.approx(p.stall_angle, abs=1e-12)


def test_analytic_polar_post_stall_is_the_flat_plate():
    cd0 = 0.0079
    p = analytic_polar(lift_slope=5.73, cd0=cd0, stall_angle=12.0)
    # Reference: flat plate, cl = 2 sin a cos a, cd = cd0 + 2 sin^2 a (normal force 2 sin a: Hoerner 1965, 2-D
    # plate normal to the flow cd = 2; the leading terms of Viterna & Corrigan 1982 with cd_max = 2):
    # cl(45) = 1, cd(45) = 1 + cd0, cl(90) = 0, cd(90) = 2 + cd0, cl(135) = -1 (the plate flying backwards).
    for deg, cl_ref, cd_ref in ((45.0, 1.0, 1.0 + cd0), (90.0, 0.0, 2.0 + cd0), (135.0, -1.0, 1.0 + cd0),
                                (-45.0, -1.0, 1.0 + cd0), (-90.0, 0.0, 2.0 + cd0), (180.0, 0.0, cd0)):
        cl, cd, cm = p.coefficients(np.radians(deg))
        assert cl == pytest.approx(cl_ref, abs=1e-12) and cd == pytest.approx(cd_ref, abs=1e-12), deg
        assert cm == 0.0
    # Between the nodes the table is the flat plate to the linear-interpolation error bound h^2/8 max|f''|
    # (Burden & Faires, Numerical Analysis, interpolation error theorem), |f''| <= 4 for both formulas.
    a = np.radians(np.linspace(12.0 + ANALYTIC_STALL_BLEND_DEG, 179.99, 5001))
    a = np.concatenate([a, -a])
    cl, cd, _ = p.coefficients(a)
    bound = np.radians(ANALYTIC_STEP_DEG) ** 2 / 8 * 4
    assert np.max(np.abs(cl - 2 * np.sin(a) * np.cos(a))) <= bound
    assert np.max(np.abs(cd - cd0 - 2 * np.sin(a) ** 2)) <= bound
    # Reference: docs/airfoil.md, inside the blend the attached-flow offsets at stall fade linearly, half way
    # (blend/2 past stall) half of each is left.
    s, mid = np.radians(12.0), np.radians(12.0 + ANALYTIC_STALL_BLEND_DEG / 2)
    cl, cd, _ = p.coefficients(mid)
    assert cl == pytest.approx(np.sin(2 * mid) + 0.5 * (5.73 * s - np.sin(2 * s)), abs=bound)
    assert cd == pytest.approx(cd0 + 2 * np.sin(mid) ** 2 - 0.5 * 2 * np.sin(s) ** 2, abs=bound)


def test_load_polar_of_a_mapping_is_the_cached_analytic_polar():
    p = load_polar(ANALYTIC)
    q = analytic_polar(**ANALYTIC)
    # Reference: load_polar docstring, a mapping holds the parameters of analytic_polar.
    for attr in ("alpha", "reynolds", "cl", "cd", "cm", "stall_angle"):
        np.testing.assert_array_equal(getattr(p, attr), getattr(q, attr), err_msg=attr)
    assert (p.name, p.reference_reynolds, p.metadata) == (q.name, q.reference_reynolds, q.metadata)
    # Cached like files: an equal mapping (ints for floats, other key order) gives the same object.
    assert load_polar(dict(reversed(list(ANALYTIC.items())))) is p
    assert load_polar({"lift_slope": 6, "cd0": 0}) is load_polar({"cd0": 0.0, "lift_slope": 6.0})


@pytest.mark.parametrize(("spec", "match"), [
    ({"lift_slope": -5.7, "cd0": 0.01}, "lift_slope must be > 0"),
    ({"lift_slope": 5.7, "cd0": -0.01}, "cd0 must be >= 0"),
    ({"lift_slope": 5.7, "cd0": 0.01, "stall_angle": 90}, "stall_angle must be within"),
    ({"lift_slope": 5.7, "cd0": 0.01, "alpha0": -95}, "alpha0 must be within"),
    ({"lift_slope": 5.7, "cd0": 0.01, "stal_angle": 12}, "unknown key"),
    ({"lift_slope": 5.7}, "missing required key"),
])
def test_bad_analytic_polar_parameters(spec, match):
    with pytest.raises(ValueError, match=match):
        load_polar(spec)


def test_rotor_with_an_analytic_airfoil():
    from rotorstab.engine.schema import validate
    from rotorstab.rotor import ROTOR_SCHEMA, Rotor

    data = {"blades": 2, "hub_radius": 0.091, "blade_length": 0.87, "chord": 0.0864, "airfoil": dict(ANALYTIC)}
    validate(data, ROTOR_SCHEMA, "rotor.yaml")
    rotor = Rotor.from_dict(data)
    assert rotor.airfoil == ANALYTIC and rotor.airfoil is not data["airfoil"]
    assert load_polar(rotor.airfoil) is load_polar(ANALYTIC)
    # The hash is of the definition: another analytic airfoil is another rotor.
    other = Rotor.from_dict(dict(data, airfoil=dict(ANALYTIC, cd0=0.01)))
    assert len(rotor.hash) == 64 and rotor.hash != other.hash
    assert Rotor.from_dict(dict(data, airfoil="naca0012")).airfoil == "naca0012"


def test_an_edited_polar_file_is_read_again(tmp_path):
    """The parsed table follows the file's contents within one process (the cache key does already)."""
    from rotorstab.airfoil import load_polar

    path = tmp_path / "lin.dat"
    rows = [(-180.0, 0.0), (-10.0, -1.0), (10.0, 1.0), (180.0, 0.0)]
    path.write_text("\n".join(f"{a} {cl} 0.01 0" for a, cl in rows) + "\n")
    first = load_polar(str(path)).coefficients(np.radians(5.0), 1e6, 0.0)[0]
    path.write_text("\n".join(f"{a} {2 * cl} 0.01 0" for a, cl in rows) + "\n")
    second = load_polar(str(path)).coefficients(np.radians(5.0), 1e6, 0.0)[0]
    # reference: linear interpolation of the tables as written, 0.5 then 1.0 at 5 deg
    assert float(first) == pytest.approx(0.5) and float(second) == pytest.approx(1.0)
