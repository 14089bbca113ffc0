"""The Sharpe validation report (workflows/sharpe/report.py): findings computed from the data, the Markdown file,
the command line.

The findings are checked on synthetic datasets whose verdict is known by construction (a lag
decay rate that decreases with collective must give "does not hold", a block-diagonal
integral-coherence matrix "holds", ...).
"""

from __future__ import annotations

import importlib.util
import json
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from test_figures import check_png, sharpe_two_cases, synthetic_results  # noqa: F401 (fixture)

import rotorstab
from rotorstab.engine.results import open_dataset
from rotorstab.engine.study_files import load_study

REPORT = Path(__file__).resolve().parents[2] / "workflows" / "sharpe" / "report.py"


def _load_report():
    """The Sharpe report script as a module (it is run as a script, not installed)."""
    spec = importlib.util.spec_from_file_location("sharpe_report", REPORT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


rp = _load_report()


def _ident(off_block: float, on_block: float = 90.0) -> xr.Dataset:
    coords = ["flap1_collective", "lag1_collective", "flap1_differential", "lag1_differential"]
    groups = [c.split("_")[1] for c in coords]
    m = np.array([[on_block if go == gi else off_block for gi in groups] for go in groups])
    return xr.Dataset(
        {"integral_coherence": (("collective_pitch", "output", "coordinate"), m[None],
                                {"units": "Hz", "long_name": "integral coherence"}),
         "case_status": (("collective_pitch",), np.array(["ok"]), {"units": "1", "long_name": "s"})},
        coords={"collective_pitch": ("collective_pitch", [6.0], {"units": "degree", "long_name": "c"}),
                "output": coords, "coordinate": coords})


def test_lag_damping_decreasing_does_not_hold():
    # decay rate 3 -> 1 1/s as collective grows: by construction the finding fails
    f = rp.lag_growth_finding(synthetic_results(np.array([3.0, 2.0, 1.0])))
    assert f.holds is False and f.verdict == "does not hold"
    assert "decreasing from 0 to 1 deg" in f.evidence
    assert "3 1/s at 0 deg" in f.evidence


def test_lag_damping_increasing_holds():
    f = rp.lag_growth_finding(synthetic_results(np.array([0.1, 0.5, 2.0, 4.0])))
    assert f.holds is True and f.verdict == "holds"


def test_lag_damping_without_poles_is_not_checked():
    f = rp.lag_growth_finding(xr.Dataset())
    assert f.holds is None


def test_block_diagonal_finding():
    # off-block 3 Hz / on-block 90 Hz = 0.033 < 0.1: holds; 45/90 = 0.5: does not hold
    good = rp.block_diagonal_finding(_ident(3.0))
    assert good.holds is True and "ratio 0.0333" in good.evidence
    bad = rp.block_diagonal_finding(_ident(45.0))
    assert bad.holds is False and "ratio 0.5" in bad.evidence


def test_critical_lag_finding():
    # lag at 25 Hz with decay 1 1/s, flap decay 20 1/s: the critical pole is the lag mode near 25 Hz
    assert rp.critical_lag_finding(synthetic_results(np.array([1.0] * 7))).holds is True
    # lag decay 30 1/s > flap 20 1/s: flap1 becomes critical, the finding fails
    f = rp.critical_lag_finding(synthetic_results(np.array([30.0] * 7)))
    assert f.holds is False and "flap1_collective" in f.evidence


def test_coincidence_finding():
    # collective lag: -1 + 2 pi j 25; differential: -1.1 + 2 pi j 24.9 -> |dlambda|/|lambda| = 0.0040
    res = synthetic_results(np.array([1.0] * 7))
    f = rp.coincidence_finding(res)
    lc, ld = complex(-1.0, 2 * np.pi * 25.0), complex(-1.1, 2 * np.pi * 24.9)
    assert f.holds is True
    assert f"{abs(lc - ld) / abs(lc):.3g}" in f.evidence
    # move the differential lag pole to 20 Hz: 20 % apart, does not hold
    res["differential_frequency"][:, 2] = 20.0
    assert rp.coincidence_finding(res).holds is False


@pytest.fixture(scope="module")
def toy_dir(tmp_path_factory):
    from conftest import WORKFLOWS

    d = tmp_path_factory.mktemp("toy_report")
    for name in ("toy.yaml", "toy_rotor.yaml"):
        shutil.copy(WORKFLOWS / name, d / name)
    return rotorstab.run(d / "toy.yaml", out=d / "out", workers=0, plots=False).directory


def test_run_times_sum_the_step_records(toy_dir):
    # reference: the wall_time of every step record in the case files' own provenance
    expected = 0.0
    for path in toy_dir.glob("cases/*/*.nc"):
        rec = json.loads(open_dataset(path).attrs["provenance"])["steps"][0]
        expected += rec["wall_time"]
    t = rp.run_times(toy_dir, open_dataset(toy_dir / "results.nc"))
    assert t["total"] == pytest.approx(expected, rel=1e-9)
    assert t["cases"] == 3 and t["computed"] == sum(c for _, c in t["by_step"].values())
    assert t["wall"] is not None and t["wall"] > 0


def test_toy_report(toy_dir, tmp_path):
    out = tmp_path / "docs" / "sharpe.md"
    assert rp.main([str(toy_dir), "--out", str(out)]) == 0
    text = out.read_text()
    for heading in ("## Table 2", "## The critical pole at 6 deg", "## Lag decay rate", "## The paper's findings",
                    "## Run times"):
        assert heading in text
    assert "not run" in text  # no llfw study given
    # every finding line carries a verdict computed by the finding functions
    res = open_dataset(toy_dir / "results.nc")
    expected = rp.lag_growth_finding(res).verdict
    line = next(x for x in text.splitlines() if "lag damping grows" in x)
    assert line.split("**")[1] == expected
    for name in (out.parent / "figures").glob("*.png"):
        check_png(name)
    assert "![fig08_pole_map](figures/fig08_pole_map.png)" in text


def test_report_with_second_fidelity(toy_dir, tmp_path):
    out = rp.report(toy_dir, toy_dir, tmp_path / "r.md", draw=False)
    text = out.read_text()
    assert "not run" not in text
    assert "**llfw**" in text


def test_report_from_case_files_only(toy_dir, tmp_path):
    # without the assembled files (an interrupted assembly) the report is rebuilt from cases/*/*.nc;
    # reference: the same run times and lag table as from the assembled files
    d = tmp_path / "cases_only"
    shutil.copytree(toy_dir, d)
    for name in ("results", "identification", "structure", "trim"):
        (d / f"{name}.nc").unlink()
    full = rp.report(toy_dir, None, tmp_path / "full.md", draw=False).read_text()
    part = rp.report(d, None, tmp_path / "part.md", draw=False).read_text()
    assert rp.run_times(d)["total"] == pytest.approx(rp.run_times(toy_dir, open_dataset(toy_dir / "results.nc"))
                                                     ["total"], rel=1e-9)
    section = slice(full.index("## Lag decay rate"), full.index("## The paper's findings"))
    assert part[part.index("## Lag decay rate"):part.index("## The paper's findings")] == full[section]
    assert "Workflow `toy`" in part


def test_workflow_rebuilt_without_a_file_left(toy_dir, tmp_path, monkeypatch):
    # the workflow file gone: the report rebuilds the workflow from the text the results embed, through a
    # temporary directory that is removed; nothing is written into the results directory
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    before = sorted(p.relative_to(toy_dir) for p in toy_dir.rglob("*"))
    res = open_dataset(toy_dir / "results.nc")
    prov = json.loads(res.attrs["provenance"])
    prov["workflow"]["path"] = str(tmp_path / "gone" / "toy.yaml")
    res.attrs["provenance"] = json.dumps(prov)
    wf = rp.workflow_of(res)
    assert wf.name == "toy" and wf.rotor.name
    assert list(tmp_path.iterdir()) == []
    assert sorted(p.relative_to(toy_dir) for p in toy_dir.rglob("*")) == before


def test_report_without_modes_nc_says_how_to_make_it(toy_dir, tmp_path):
    d = tmp_path / "old_study"
    shutil.copytree(toy_dir, d)
    (d / "modes.nc").unlink()
    text = rp.report(d, None, tmp_path / "r.md", draw=False).read_text()
    table2 = text[text.index("## Table 2"):text.index("## The critical pole")]
    assert "the study has no modes.nc" in table2 and "rotorstab modes WORKFLOW --study DIR" in table2
    assert not (d / "modes.nc").exists()  # the report computes nothing


def test_cli_rejects_missing_directory(tmp_path, capsys):
    assert rp.main([str(tmp_path / "nope")]) == 2
    assert "not a directory" in capsys.readouterr().err


@pytest.mark.slow
def test_sharpe_two_case_report(sharpe_two_cases, tmp_path):  # noqa: F811 (the imported fixture)
    out = rp.report(sharpe_two_cases.directory, None, tmp_path / "sharpe.md")
    text = out.read_text()
    # Table 2 (paper): measured non-rotating frequencies, Hz
    for mode, hz in (("flap1", "5.22"), ("lag1", "23.79"), ("flap2", "30.05"), ("torsion1", "45.89")):
        assert any(line.startswith(f"| {mode} | {hz} |") for line in text.splitlines()), mode
    # the verdicts printed are those computed from the files
    data = load_study(sharpe_two_cases.directory)
    expected = [rp.block_diagonal_finding(data["identification"]), rp.critical_lag_finding(data["results"]),
                rp.lag_growth_finding(data["results"]), rp.coincidence_finding(data["results"])]
    lines = [x for x in text.splitlines() if x[:3] in ("1. ", "2. ", "3. ", "4. ")]
    assert [x.split("**")[1] for x in lines] == [f.verdict for f in expected]
    assert len(list((tmp_path / "figures").glob("fig*.png"))) == 9
    assert (tmp_path / "figures" / "rma_bode.png").exists()  # the rma plugin's figure through the hook


def test_report_script_help_and_bad_directory(tmp_path, capsys):
    # `python workflows/sharpe/report.py --help` is argparse's help (exit 0), a missing directory one line and
    # exit 2 (formerly the `rotorstab report` subcommand; the core has no study's report any more)
    with pytest.raises(SystemExit) as stop:
        rp.main(["--help"])
    assert stop.value.code == 0
    assert "--llfw" in capsys.readouterr().out
    assert rp.main([str(tmp_path / "missing")]) == 2
    assert "is not a directory" in capsys.readouterr().err


def test_core_has_no_report_subcommand(capsys):
    from rotorstab import cli

    with pytest.raises(SystemExit):
        cli.main(["report", "--help"])
    assert "invalid choice" in capsys.readouterr().err


def test_lag_table_reports_the_validation_error():
    # the identified model's validation error goes next to the poles it produced, per sweep value
    res = xr.Dataset(coords={"collective_pitch": ("collective_pitch", [0.0, 6.0], {"units": "degree"})})
    ident = xr.Dataset({"validation_error_overall": (("collective_pitch",), [0.25, 0.004])},
                       coords={"collective_pitch": [0.0, 6.0]})
    assert rp._validation_error(ident, "collective_pitch") == {0.0: 0.25, 6.0: 0.004}
    assert rp._validation_error(None, "collective_pitch") == {}
    assert rp._validation_error(res, "collective_pitch") == {}


def test_identification_table_per_case():
    # one row per case: validation error, the model-free floor, the off-block coherence ratio
    # (3 Hz / 90 Hz = 0.0333 by construction) and the number of aerodynamic states (NaN padding of
    # the assembled file not counted)
    ident = _ident(3.0).assign(
        validation_error_overall=(("collective_pitch",), [0.05]),
        validation_error_nonparametric=(("collective_pitch",), [0.04]),
        lag_pole_real=(("collective_pitch", "lag"), [[-10.0, -20.0, np.nan]]))
    lines = rp.identification_table({"llfw": ident, "bem": None})
    assert lines[0].startswith("| collective pitch")
    assert lines[2] == "| 6 | 0.050 | 0.040 | 0.033 | 2 | - | - | - | - |"


def test_previous_release_table(tmp_path):
    # the earlier release's decay rates beside the new ones, the change in per cent (2.0 -> 2.5: +25 %)
    csv = tmp_path / "previous.csv"
    csv.write_text("# made by release 0.1\n# why it moved\ncollective_pitch,bem_lag1_collective\n0,1.0\n1,2.0\n2,\n")
    note, columns = rp.read_previous(csv)
    assert note == ["made by release 0.1", "why it moved"]
    np.testing.assert_array_equal(columns["bem_lag1_collective"], [1.0, 2.0, np.nan])
    lines = rp._previous_table({"bem": synthetic_results(np.array([1.0, 2.5, 3.0]))}, (note, columns))
    assert lines[0] == "made by release 0.1 why it moved"
    assert lines[5] == "| 1 | 2.000 | 2.500 | +25.0 |"
    assert lines[6] == "| 2 | - | 3.000 | - |"


def test_run_wall_time_and_executor_come_from_the_provenance_not_the_log(toy_dir, tmp_path):
    # reference: the sweep's own record, written into results.nc when the study was assembled
    d = tmp_path / "study"
    shutil.copytree(toy_dir, d)
    (d / "rotorstab.log").unlink()
    results = open_dataset(d / "results.nc")
    run = json.loads(results.attrs["provenance"])["run"]
    t = rp.run_times(d, results)
    assert t["wall"] == run["sweep_wall_time"] > 0
    assert t["executor"] == run["executor"] and t["executor"]
    assert run["steps_computed"] + run["steps_reused"] == t["computed"] + t["reused"]
