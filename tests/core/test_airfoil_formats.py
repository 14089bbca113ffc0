"""C81 and AeroDyn polar files: read back exactly, interpolated linearly, malformed files named by file and line.

The two files in ``tests/data/airfoils`` were written by hand from the format descriptions cited in
:mod:`rotorstab.airfoil.c81` and :mod:`rotorstab.airfoil.aerodyn`; every expected number below is
read off those files or interpolated by hand.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rotorstab.airfoil import PolarFileError, load_polar, parse_polar_text, polar_format
from rotorstab.errors import InputError

DATA = Path(__file__).resolve().parents[1] / "data" / "airfoils"
C81 = DATA / "small.c81"
AERODYN = DATA / "two_re.aerodyn.dat"


def coefficients(polar, alpha_deg, reynolds=None, mach=0.0):
    return polar.coefficients(np.radians(np.asarray(alpha_deg, dtype=float)), reynolds, mach)


def nodes(polar, alpha_deg, table=0):
    """The stored ``cl, cd, cm`` of one table at the grid nodes nearest the given angles (no arithmetic)."""
    idx = [int(np.argmin(np.abs(np.degrees(polar.alpha) - a))) for a in alpha_deg]
    np.testing.assert_allclose(np.degrees(polar.alpha[idx]), alpha_deg, rtol=0, atol=1e-12)
    return polar.cl[table, idx], polar.cd[table, idx], polar.cm[table, idx]


# -- detection -----------------------------------------------------------------------------------------------------
def test_format_detection_by_content():
    assert polar_format(C81.read_text()) == "c81"
    assert polar_format(AERODYN.read_text()) == "aerodyn"
    shipped = Path(__import__("rotorstab.data", fromlist=["x"]).__file__).parent / "naca0012.dat"
    assert polar_format(shipped.read_text()) == "rotorstab"
    assert polar_format("anything", "wing.C81") == "c81"  # the suffix alone says C81


# -- C81 -----------------------------------------------------------------------------------------------------------
def test_c81_nodes_are_the_files_values():
    polar = load_polar(str(C81))
    assert polar.name == "TEST C81 SECTION"
    assert polar.reynolds.tolist() == [1e6]
    # CL at its own nodes, first (lowest, M = 0) Mach column
    cl, _, _ = nodes(polar, [-180, -10, 0, 10, 180])
    np.testing.assert_array_equal(cl, [0.0, -1.05, 0.05, 1.15, 0.0])
    np.testing.assert_allclose(coefficients(polar, [-10, 10])[0], [-1.05, 1.15], rtol=1e-14)
    # CD at its nodes (its single Mach column, M = 0.3)
    _, cd, _ = nodes(polar, [-180, 0, 90, 180])
    np.testing.assert_array_equal(cd, [0.02, 0.008, 1.8, 0.02])
    # CM: 11 Mach numbers, i.e. rows continued on a second line; the M = 0 column
    _, _, cm = nodes(polar, [-180, 0, 180])
    np.testing.assert_array_equal(cm, [0.0, -0.012, 0.0])
    assert polar.metadata["mach_used"] == "CL=0 CD=0.3 CM=0"
    assert polar.metadata["mach_ignored"].startswith("CL: 0.5; CD: none; CM: 0.1 0.2")


def test_c81_interpolates_linearly_between_nodes():
    polar = load_polar(str(C81))
    cl, cd, cm = coefficients(polar, [5.0, 45.0, -5.0])
    # by hand: cl(5) = 0.05 + (1.15 - 0.05) / 2; cl(45) between 10 (1.15) and 180 (0): 1.15 * (1 - 35/170)
    np.testing.assert_allclose(cl, [0.6, 1.15 * (1 - 35 / 170), 0.05 + (-1.05 - 0.05) / 2], rtol=1e-13)
    # cd(5) = 0.008 + (1.8 - 0.008) * 5/90; cd(45) = midway between 0 and 90 degree
    np.testing.assert_allclose(cd, [0.008 + 1.792 * 5 / 90, 0.008 + 1.792 / 2, 0.008 + (0.02 - 0.008) * 5 / 180],
                               rtol=1e-13)
    # cm(5) between 0 (-0.012) and 180 (0)
    np.testing.assert_allclose(cm, [-0.012 * (1 - 5 / 180), -0.012 * (1 - 45 / 180), -0.012 * (1 - 5 / 180)],
                               rtol=1e-13)


def test_c81_prandtl_glauert_applies_on_the_lowest_mach_column():
    polar = load_polar(str(C81))
    cl0 = coefficients(polar, 5.0)[0]
    cl5 = coefficients(polar, 5.0, mach=0.5)[0]
    np.testing.assert_allclose(cl5, cl0 / np.sqrt(1 - 0.25), rtol=1e-13)


def _c81_lines():
    return C81.read_text().splitlines()


def _write(tmp_path, name, lines):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def _error(path) -> PolarFileError:
    with pytest.raises(PolarFileError) as info:
        load_polar(str(path))
    err = info.value
    assert isinstance(err, InputError) and isinstance(err, ValueError)
    assert str(err).startswith(f"{path.resolve()}:{err.line}: ")
    return err


def test_c81_wrong_count_names_file_and_line(tmp_path):
    lines = _c81_lines()
    lines[0] = lines[0][:30] + " 2 6 1 411 3"  # NL = 6 but the CL table has 5 rows
    err = _error(_write(tmp_path, "count.c81", lines))
    assert err.line == 8  # the CD Mach row, read as the sixth CL row
    assert "CL row 6 of 6" in err.message and "empty" in err.message


def test_c81_too_few_mach_numbers_in_header(tmp_path):
    lines = _c81_lines()
    lines[0] = lines[0][:30] + " 1 5 1 411 3"  # ML = 1 but each CL row has 2 values
    err = _error(_write(tmp_path, "ml.c81", lines))
    assert err.line == 2 and "more values than the header" in err.message


def test_c81_non_numeric_field(tmp_path):
    lines = _c81_lines()
    lines[4] = "   0.00  0.0x0  0.060"
    err = _error(_write(tmp_path, "nan.c81", lines))
    assert err.line == 5 and "'0.0x0' in columns 8-14 is not a number" in err.message


def test_c81_bad_header_and_trailing_content(tmp_path):
    err = _error(_write(tmp_path, "head.c81", ["TEST C81 SECTION               2 5 1 4"] + _c81_lines()[1:]))
    assert err.line == 1 and "six 2-digit counts" in err.message
    err = _error(_write(tmp_path, "tail.c81", _c81_lines() + ["  999.0  1.000"]))
    assert err.line == 21 and "after the CM table" in err.message


def test_c81_must_cover_the_full_circle(tmp_path):
    lines = _c81_lines()
    lines[6] = "  20.00  0.000  0.000"
    err = _error(_write(tmp_path, "narrow.c81", lines))
    assert err.line == 3 and "-180..180" in err.message


# -- AeroDyn -------------------------------------------------------------------------------------------------------
def test_aerodyn_tables_are_the_files_values():
    polar = load_polar(str(AERODYN))
    assert polar.reynolds.tolist() == [0.5e6, 2.0e6]  # Re in millions in the file
    rows1 = [(-180, 0.0, 0.02, 0.0), (-10, -0.9, 0.015, 0.01), (0, 0.1, 0.007, -0.02), (10, 1.0, 0.012, -0.03),
             (180, 0.0, 0.02, 0.0)]
    rows2 = [(-180, 0.0, 0.018, 0.0), (0, 0.12, 0.006, -0.025), (5, 0.65, 0.007, -0.028), (180, 0.0, 0.018, 0.0)]
    for table, (re, rows) in enumerate(((0.5e6, rows1), (2e6, rows2))):
        alpha, *expected = np.array(rows).T
        for got, want in zip(nodes(polar, alpha, table), expected, strict=True):
            np.testing.assert_array_equal(got, want)
        for got, want in zip(coefficients(polar, alpha, re), expected, strict=True):
            np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-15)
    assert polar.metadata["format"] == "AeroDyn"


def test_aerodyn_interpolates_in_alpha_and_log_reynolds():
    polar = load_polar(str(AERODYN))
    # alpha = 5 degree: table 1 midway between 0 and 10 degree, table 2 at its node
    cl1, cd1, cm1 = 0.55, 0.0095, -0.025
    cl2, cd2, cm2 = 0.65, 0.007, -0.028
    # Re = 1e6 is midway between 0.5e6 and 2e6 in log(Re)
    got = coefficients(polar, 5.0, 1e6)
    np.testing.assert_allclose(got, [(cl1 + cl2) / 2, (cd1 + cd2) / 2, (cm1 + cm2) / 2], rtol=1e-13)
    # below the lowest and above the highest table: clamped
    np.testing.assert_allclose(coefficients(polar, 5.0, 1e5), [cl1, cd1, cm1], rtol=1e-13)
    np.testing.assert_allclose(coefficients(polar, 5.0, 1e7), [cl2, cd2, cm2], rtol=1e-13)


def _aerodyn_lines():
    return AERODYN.read_text().splitlines()


def test_aerodyn_num_alf_too_large(tmp_path):
    lines = [ln.replace("          5   NumAlf", "          6   NumAlf") for ln in _aerodyn_lines()]
    err = _error(_write(tmp_path, "numalf.dat", lines))
    assert err.line == 31 and "row 6 of 6" in err.message  # the next table's Re line


def test_aerodyn_num_alf_too_small(tmp_path):
    lines = [ln.replace("          5   NumAlf", "          4   NumAlf") for ln in _aerodyn_lines()]
    err = _error(_write(tmp_path, "numalf.dat", lines))
    assert err.line == 27 and "more rows than its NumAlf = 4" in err.message


def test_aerodyn_num_tabs_wrong(tmp_path):
    lines = [ln.replace("          2   NumTabs", "          3   NumTabs") for ln in _aerodyn_lines()]
    err = _error(_write(tmp_path, "numtabs.dat", lines))
    assert err.line == 8 and "NumTabs = 3 but the file has 2" in err.message


def test_aerodyn_non_numeric_row_and_value(tmp_path):
    lines = _aerodyn_lines()
    lines[24] = "      0.00    0.1OO   0.0070   -0.0200"
    err = _error(_write(tmp_path, "row.dat", lines))
    assert err.line == 25 and "row 3 of 5" in err.message
    lines = [ln.replace("        2.0   Re", "        two   Re") for ln in _aerodyn_lines()]
    err = _error(_write(tmp_path, "re.dat", lines))
    assert err.line == 31 and "Re: 'two' is not a number" in err.message


def test_aerodyn_equal_reynolds_numbers(tmp_path):
    lines = [ln.replace("        2.0   Re", "        0.5   Re") for ln in _aerodyn_lines()]
    err = _error(_write(tmp_path, "same.dat", lines))
    assert "two tables at Re=0.5e6" in err.message


def test_aerodyn_three_columns_mean_cm_zero():
    text = "\n".join(["1 NumTabs", "1.0 Re", "False InclUAdata", "3 NumAlf",
                      "-180 0 0.02", "0 0.1 0.01", "180 0 0.02"])
    polar = parse_polar_text(text, file="three.dat")
    np.testing.assert_allclose(coefficients(polar, 0.0), [0.1, 0.01, 0.0])


def test_own_format_errors_name_the_file_too(tmp_path):
    path = _write(tmp_path, "own.dat", ["reynolds: 1e6", "-180 0 0.01 0", "0 0.1 x 0", "180 0 0.01 0"])
    err = _error(path)
    assert err.line == 3
