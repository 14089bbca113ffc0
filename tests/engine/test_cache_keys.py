"""Cache keys hold everything a result depends on (issue 12, item 2).

File contents (the airfoil polar, any file a plugin option names), the
engine's and each plugin's code identity (version and source hash), and the
options with their defaults applied.  End to end with the toy plugins in
this process; the source hash on a temporary package.
"""

from __future__ import annotations

import hashlib
import importlib
import shutil
import sys
from importlib import resources

import pytest

import rotorstab
from rotorstab._sourcehash import BUILD_RECORD, tree_sha256
from rotorstab.engine import pipeline, provenance, registry
from rotorstab.engine.workflow import load_workflow


def _edit(path, old, new):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


@pytest.fixture()
def study(toy_workflow, tmp_path):
    return rotorstab.run(toy_workflow, out=tmp_path / "out", workers=0, plots=False)


def test_editing_the_polar_file_recomputes(toy_workflow, tmp_path):
    polar = tmp_path / "polar.dat"
    polar.write_bytes(resources.files("rotorstab.data").joinpath("naca0012.dat").read_bytes())
    _edit(tmp_path / "toy_rotor.yaml", "airfoil: naca0012", f"airfoil: {polar}")
    first = rotorstab.run(toy_workflow, out=tmp_path / "out", workers=0, plots=False)
    assert first.report.computed == 30
    assert rotorstab.run(toy_workflow, out=tmp_path / "out", workers=0, plots=False).report.computed == 0
    _edit(polar, "  -175.0    0.6900", "  -175.0    0.7000")  # the rotor file itself is unchanged
    again = rotorstab.run(toy_workflow, out=tmp_path / "out", workers=0, plots=False, explain=True)
    assert again.report.computed == 30, again.report.explanations
    assert any(e.startswith("collective_pitch_0 trim: recompute (airfoil.sha256:") for e in again.report.explanations)


def test_airfoil_identity_of_names_paths_and_mappings(tmp_path):
    shipped = resources.files("rotorstab.data").joinpath("naca0012.dat").read_bytes()
    assert pipeline.airfoil_identity("naca0012") == {"shipped": "naca0012.dat",
                                                     "sha256": hashlib.sha256(shipped).hexdigest()}
    polar = tmp_path / "mine.dat"
    polar.write_bytes(shipped + b"# edited\n")
    assert pipeline.airfoil_identity(str(polar))["sha256"] == hashlib.sha256(shipped + b"# edited\n").hexdigest()
    # an analytic airfoil is all in the rotor definition (its hash); a missing file is said, not raised
    assert pipeline.airfoil_identity({"lift_slope": 5.7, "cd0": 0.01}) == {"analytic": True}
    assert pipeline.airfoil_identity(str(tmp_path / "nope.dat")) == {"missing": str(tmp_path / "nope.dat")}


def test_a_file_named_by_a_plugin_option_enters_the_key_by_content(toy_workflow, tmp_path):
    wf = load_workflow(toy_workflow)
    table = tmp_path / "table.csv"
    table.write_text("1,2\n")
    name, options = wf.models["aerodynamics"]
    models = {**wf.models, "aerodynamics": (name, {**options, "tables": {"lift": [str(table)]}, "mode": "fast"})}
    ctx = pipeline.CaseContext(wf.rotor, wf.cases[0], models, wf.plugin_versions, wf.trim, wf.identification,
                               wf.seed)
    spec = pipeline.StepSpec("trim", ())
    before = pipeline.key_parts(spec, ctx, {})
    assert before["aerodynamics"]["files"] == {str(table): hashlib.sha256(b"1,2\n").hexdigest()}
    table.write_text("1,3\n")
    after = pipeline.key_parts(spec, ctx, {})
    assert after["aerodynamics"]["files"] != before["aerodynamics"]["files"]
    assert "files" not in pipeline.key_parts(spec, pipeline.CaseContext(
        wf.rotor, wf.cases[0], wf.models, wf.plugin_versions, wf.trim, wf.identification, wf.seed), {})["aerodynamics"]


def test_options_equal_to_the_defaults_give_the_same_keys(study, toy_workflow):
    """Keys are made of the options with defaults applied: spelling out a default changes nothing."""
    _edit(toy_workflow, "{plugin: strip, stations: 10}", "{plugin: strip, stations: 10, drag: 0.01}")
    _edit(toy_workflow, "{plugin: direct_eigen}", "{plugin: direct_eigen, aero_threshold: 10.0}")
    again = rotorstab.run(toy_workflow, out=study.directory, workers=0, plots=False)
    assert again.report.computed == 0


def test_a_changed_plugin_source_recomputes_its_steps(study, toy_workflow, monkeypatch):
    """The toy strip theory edited in place without a version bump: its steps (and what follows) are recomputed."""
    real = registry.package_source_sha256

    def edited(module):
        return "0" * 64 if module.startswith("rotorstab_toy.aero") else real(module)

    monkeypatch.setattr(registry, "package_source_sha256", edited)
    again = rotorstab.run(toy_workflow, out=study.directory, workers=0, plots=False, explain=True)
    assert again.report.computed == 30
    trim = next(e for e in again.report.explanations if e.startswith("collective_pitch_0 trim"))
    assert "aerodynamics.source_sha256:" in trim and '-> "0000000000' in trim


def test_a_changed_engine_source_recomputes_everything(study, toy_workflow, monkeypatch):
    """An edit of the engine (``engine/trim.py``, ``engine/marching.py``) changes its source hash, in every key."""
    monkeypatch.setattr(provenance, "_source_sha256", lambda: "f" * 64)
    again = rotorstab.run(toy_workflow, out=study.directory, workers=0, plots=False, explain=True)
    assert again.report.computed == 30
    assert all("rotorstab.source_sha256:" in e for e in again.report.explanations), again.report.explanations


def test_engine_identity_is_the_hash_of_the_core_package():
    ident = provenance.engine_identity()
    assert ident["version"] == rotorstab.__version__
    assert ident["source_sha256"] == tree_sha256([provenance._PACKAGE])
    assert all((provenance._PACKAGE / "engine" / name).is_file() for name in ("trim.py", "marching.py"))


def test_plugin_source_hash_follows_every_file_of_its_package(tmp_path, monkeypatch):
    """The hashing rule on a temporary package: any source or data file counts, byte code and caches do not."""
    pkg = tmp_path / "rs_tmp_plugin_pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "plugin.py").write_text("VERSION = '1.0'\n")
    (pkg / "sub" / "table.dat").write_text("1 2\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.invalidate_caches()
    importlib.import_module("rs_tmp_plugin_pkg.plugin")

    def sha():
        registry.package_source_sha256.cache_clear()
        return registry.package_source_sha256("rs_tmp_plugin_pkg.plugin")

    try:
        base = sha()
        assert base == tree_sha256([pkg])
        # not part of the code: byte code, numba caches, hidden files, editor leftovers, the build record
        (pkg / "__pycache__").mkdir(exist_ok=True)
        (pkg / "__pycache__" / "plugin.cpython-311.pyc").write_bytes(b"\0")
        for name in (".plugin.py.swp", "plugin.py~", BUILD_RECORD):
            (pkg / name).write_text("x")
        assert sha() == base
        # the code: a changed line of a module, a changed table, a new module
        (pkg / "plugin.py").write_text("VERSION = '1.0'  # same version, other code\n")
        edited = sha()
        assert edited != base
        (pkg / "sub" / "table.dat").write_text("1 3\n")
        assert sha() not in (base, edited)
        (pkg / "plugin.py").write_text("VERSION = '1.0'\n")
        (pkg / "sub" / "table.dat").write_text("1 2\n")
        assert sha() == base
        (pkg / "helpers.py").write_text("")
        assert sha() != base
        # a file moved to another folder is another tree
        assert tree_sha256([pkg]) != tree_sha256([pkg / "sub"])
    finally:
        registry.package_source_sha256.cache_clear()
        for name in [m for m in sys.modules if m.startswith("rs_tmp_plugin_pkg")]:
            del sys.modules[name]


def test_toy_plugin_identity_is_its_installed_package(toy_plugins):
    info = registry.get_registry().info("aerodynamics", "strip")
    assert info.source_sha256 == tree_sha256([toy_plugins / "rotorstab_toy"])
    assert info.as_dict()["source_sha256"] == info.source_sha256


def test_every_key_holds_the_code_identity(toy_workflow):
    wf = load_workflow(toy_workflow)
    ctx = pipeline.CaseContext(wf.rotor, wf.cases[0], wf.models, wf.plugin_versions, wf.trim, wf.identification,
                               wf.seed)
    keys = {}
    for spec in pipeline.step_specs({"response": 2}):
        parts = pipeline.key_parts(spec, ctx, {n: "k" for n in spec.needs})
        assert parts["rotorstab"] == provenance.engine_identity(), spec.name
        keys[spec.name] = parts
    assert keys["trim"]["aerodynamics"]["source_sha256"] == registry.get_registry().info("aerodynamics",
                                                                                         "strip").source_sha256
    assert keys["trim"]["airfoil"]["shipped"] == "naca0012.dat"
    assert keys["stability"]["stability"]["version"] == "1.0.0"


def test_copying_a_study_keeps_its_keys(study, toy_workflow, tmp_path):
    """Absolute paths are no part of a key: a study copied elsewhere recomputes nothing."""
    other = tmp_path / "elsewhere"
    other.mkdir()
    for name in ("toy.yaml", "toy_rotor.yaml"):
        shutil.copy(toy_workflow.parent / name, other / name)
    shutil.copytree(study.directory, other / "out")
    assert rotorstab.run(other / "toy.yaml", out=other / "out", workers=0, plots=False).report.computed == 0
