"""Provenance that says what happened (issue 12, item 6).

* a reused step keeps the record of the run that computed it and adds the reuse;
* the source revision of an installed package (``pip install .``) is known, from the build;
  without one, the hash of the installed source stands in and says so;
* ``rotorstab provenance --prov-json`` is PROV that the ``prov`` package reads (its warnings
  as errors) and the PROV-JSON schema accepts, with one generation per entity, activities
  linked to the plugin agents and to what they used, and ids that no two studies share;
* netCDF outputs get the permissions of the other outputs (the umask's).
"""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import rotorstab
from rotorstab.cli import main
from rotorstab.engine import provenance
from rotorstab.engine.results import open_dataset

ROOT = Path(__file__).resolve().parents[2]
QN = "prov:QUALIFIED_NAME"


def _study(directory: Path) -> rotorstab.engine.study.Study:
    from conftest import WORKFLOWS

    directory.mkdir(parents=True, exist_ok=True)
    for name in ("toy.yaml", "toy_rotor.yaml"):
        shutil.copy(WORKFLOWS / name, directory / name)
    return rotorstab.run(directory / "toy.yaml", out=directory / "out", workers=0, plots=False)


@pytest.fixture(scope="module")
def rerun(tmp_path_factory):
    """A study run twice: every step of the second run is reused."""
    d = tmp_path_factory.mktemp("rerun")
    first = _study(d)
    # the second run writes results.nc again: keep the first one's
    first.files["results"] = Path(shutil.copy(first.files["results"], d / "results_first_run.nc"))
    second = rotorstab.run(d / "toy.yaml", out=d / "out", workers=0, plots=False)
    assert second.report.computed == 0
    return first, second


def _prov_json(path: Path, capsys) -> dict:
    assert main(["provenance", str(path), "--prov-json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture()
def prov_model():
    """The ``prov`` package's model (a test dependency: ``pip install rotorstab[test]``)."""
    return pytest.importorskip("prov.model", reason="the 'prov' package (pip install rotorstab[test])")


def _read_prov(data: dict):
    """Read with the prov package; anything it would drop or read differently is an error."""
    import prov.model as prov_model

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return prov_model.ProvDocument.deserialize(content=json.dumps(data), format="json")


def _schema_errors(data: dict) -> list[str]:
    """Errors against the PROV-JSON submission's schema (vendored by the prov package for its tests)."""
    import jsonschema
    import prov

    path = Path(prov.__file__).parent / "tests" / "schemas" / "prov-json.schema.json"
    if not path.is_file():
        pytest.skip("this prov installation ships no PROV-JSON schema")
    schema = json.loads(path.read_text())
    validator = jsonschema.validators.validator_for(schema)(schema)
    return [f"{list(e.absolute_path)}: {e.message}" for e in validator.iter_errors(data)]


# -- reused steps keep their record ---------------------------------------------------------------------

def test_reused_steps_keep_the_record_of_the_run_that_computed_them(rerun):
    first, second = rerun
    computed = {s["id"]: s for s in provenance.read(first.results)["steps"]}
    reused = provenance.read(second.results)["steps"]
    assert len(reused) == len(computed) == 30
    for s in reused:
        original = computed[s["id"]]  # the same computation, by its id
        assert not original["cached"] and s["cached"] is True
        for field in ("case", "step", "key", "started", "finished", "wall_time", "host", "pid", "used"):
            assert s[field] == original[field], field
        assert set(s["reused"]) == {"id", "time", "host", "pid", "user"}
        assert s["reused"]["time"] > original["finished"] and s["reused"]["pid"] == os.getpid()
    text = provenance.format_text(provenance.read(second.results))
    assert "reused 20" in text and " -> " in text


def test_step_records_say_what_they_used(rerun):
    first, _ = rerun
    steps = {(s["case"], s["step"]): s for s in provenance.read(first.results)["steps"]}
    stab = steps[("collective_pitch_4", "stability")]
    assert stab["used"] == {"collective_pitch_4/structure": steps[("collective_pitch_4", "structure")]["id"],
                            "collective_pitch_4/identification": steps[("collective_pitch_4", "identification")]["id"]}
    ident = steps[("collective_pitch_4", "identification")]
    assert sorted(ident["used"]) == ["collective_pitch_4/excitation"] + [f"collective_pitch_4/response_{r:02d}"
                                                                          for r in range(5)]
    assert steps[("collective_pitch_4", "trim")]["used"] == {}


# -- PROV-JSON ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("which", ["first", "second"])
def test_prov_json_of_results_is_valid_prov(rerun, which, capsys, prov_model):
    study = rerun[0] if which == "first" else rerun[1]
    data = _prov_json(study.files["results"], capsys)
    assert _schema_errors(data) == []
    doc = _read_prov(data)
    records = doc.get_records()
    n_json = sum(len(v) for k, v in data.items() if k != "prefix")
    assert len(records) == n_json  # nothing dropped on reading

    def ident(rec, attr):
        return str(rec.get_attribute(attr).pop()) if rec.get_attribute(attr) else None

    entities = {str(r.identifier): r for r in doc.get_records(prov_model.ProvEntity)}
    activities = {str(r.identifier): r for r in doc.get_records(prov_model.ProvActivity)}
    agents = {str(r.identifier): r for r in doc.get_records(prov_model.ProvAgent)}
    # every prov:type is a qualified name, not a string that looks like one
    for rec in [*entities.values(), *activities.values(), *agents.values()]:
        for value in rec.get_attribute("prov:type"):
            assert isinstance(value, prov_model.QualifiedName), (rec.identifier, value)
    # one generation per generated entity
    generations: dict[str, int] = {}
    for g in doc.get_records(prov_model.ProvGeneration):
        e = ident(g, "prov:entity")
        generations[e] = generations.get(e, 0) + 1
    assert generations and set(generations.values()) == {1}, generations
    results = [e for e, r in entities.items() if ":results-" in e]
    assert len(results) == 1 and generations[results[0]] == 1
    steps = [e for e in entities if ":step-" in e]
    assert len(steps) == 30 and all(generations.get(e) == 1 for e in steps)
    # each step computation: associated with rotorstab and its role's plugins, used the workflow, rotor, inputs
    assoc: dict[str, set] = {}
    for a in doc.get_records(prov_model.ProvAssociation):
        assoc.setdefault(ident(a, "prov:activity"), set()).add(ident(a, "prov:agent"))
    used: dict[str, set] = {}
    for u in doc.get_records(prov_model.ProvUsage):
        used.setdefault(ident(u, "prov:activity"), set()).add(ident(u, "prov:entity"))
    plugin_agents = {a for a in agents if ":plugin-" in a}
    assert len(plugin_agents) == 4 and all(any(a in s for s in assoc.values()) for a in plugin_agents)
    computations = [a for a in activities if ":compute-" in a]
    assert len(computations) == 30
    for act in computations:
        assert assoc[act] & plugin_agents, act
        assert any(":rotorstab-" in a for a in assoc[act]), act
        assert any(":workflow-" in e for e in used[act]) and any(":rotor-" in e for e in used[act])
        step = ident(activities[act], "rotorstab:step")
        if step != "trim":
            assert any(":step-" in e for e in used[act]), (act, step)
    trims = [a for a in computations if ident(activities[a], "rotorstab:step") == "trim"]
    assert all(any(":plugin-aerodynamics-" in g for g in assoc[a]) and
               any(":plugin-structure-" in g for g in assoc[a]) for a in trims)
    # the reuses of the second run, with who and when
    reuses = [a for a in activities if ":reuse-" in a]
    assert len(reuses) == (30 if which == "second" else 0)
    for act in reuses:
        assert activities[act].get_startTime() is not None and ident(activities[act], "rotorstab:host")
        assert len(used[act]) == 1 and next(iter(used[act])) in steps


def test_prov_json_of_a_step_file_is_valid_prov(rerun, capsys, prov_model):
    first, _ = rerun
    data = _prov_json(first.directory / "cases" / "collective_pitch_8" / "identification.nc", capsys)
    assert _schema_errors(data) == []
    doc = _read_prov(data)
    generated = [r for r in doc.get_records(prov_model.ProvGeneration)]
    assert len(generated) == 1  # the file itself, by its one computation
    used = {str(u.get_attribute("prov:entity").pop()) for u in doc.get_records(prov_model.ProvUsage)}
    assert sum(":step-" in e for e in used) == 6  # the excitation and the 5 responses


def test_prov_ids_are_unique_per_study(rerun, tmp_path, capsys):
    """Two studies (here of the same workflow) share agents and their identical inputs, nothing else."""
    other = _study(tmp_path / "other")
    a = _prov_json(rerun[0].files["results"], capsys)
    b = _prov_json(other.files["results"], capsys)
    for kind in ("entity", "activity"):
        shared = set(a[kind]) & set(b[kind])
        assert all(":workflow-" in i or ":rotor-" in i for i in shared), shared
    assert set(a["agent"]) == set(b["agent"])  # the same code: the same agents
    # within one document no id is used twice across kinds either
    ids = [i for kind in ("entity", "activity", "agent") for i in a[kind]]
    assert len(ids) == len(set(ids))


# -- source revision ------------------------------------------------------------------------------------

def test_source_revision_of_an_installed_package_comes_from_the_build(tmp_path):
    """``pip install .`` of a git tree: the installed package knows the commit; its source hash matches."""
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "setup.py", "README.md"):
        shutil.copy(ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build")
    for name in ("core", "plugins"):
        shutil.copytree(ROOT / name, src / name, ignore=ignore)
    git = ["git", "-C", str(src), "-c", "user.email=t@example.org", "-c", "user.name=t"]
    subprocess.run(git[:3] + ["init", "-q"], check=True)
    subprocess.run(git + ["add", "-A"], check=True)
    subprocess.run(git + ["commit", "-qm", "test"], check=True)
    commit = subprocess.run(git[:3] + ["rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--disable-pip-version-check",
                    "--target", str(site), str(src)], check=True)
    code = ("import json, rotorstab, rotorstab.engine.provenance as p; "
            "print(json.dumps([rotorstab.__file__, p.source_revision(), p.revision_text(p.source_revision())]))")
    env = {**os.environ, "PYTHONPATH": str(site)}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env,
                         cwd=tmp_path)
    where, rev, text = json.loads(run.stdout)
    assert Path(where).parent == site / "rotorstab"
    assert rev["git_commit"] == commit and rev["git_dirty"] is False and text == commit
    assert rev["revision_from"] == "recorded at build" and "modified_since_build" not in rev
    record = json.loads((site / "rotorstab" / "_build_revision.json").read_text())
    assert rev["source_sha256"] == record["source_sha256"]
    # an installed file edited afterwards: said so
    with open(site / "rotorstab" / "trim.py", "a") as f:
        f.write("\n# edited after installation\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env,
                         cwd=tmp_path)
    _, rev, text = json.loads(run.stdout)
    assert rev["modified_since_build"] is True and "modified since the build" in text


def test_without_git_or_build_record_the_source_hash_stands_in(tmp_path, monkeypatch):
    package = tmp_path / "rotorstab"
    # (an installed package carries its build record: leave it out, as a package built without one)
    shutil.copytree(provenance._PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__", "_build_revision.json"))
    monkeypatch.setattr(provenance, "_PACKAGE", package)
    monkeypatch.setattr(provenance, "_source_sha256", lambda: provenance.tree_sha256([package]))
    rev = provenance.source_revision.__wrapped__()
    assert rev["git_commit"] is None and rev["source_sha256"] == provenance.tree_sha256([package])
    assert rev["revision_from"].startswith("unknown")
    assert provenance.revision_text(rev) == f"unknown git revision; source sha256 {rev['source_sha256']}"


def test_source_revision_in_a_checkout():
    rev = provenance.source_revision()
    if rev["revision_from"] != "git checkout":
        pytest.skip("not run from a git checkout of rotorstab")
    assert len(rev["git_commit"]) == 40 and rev["source_sha256"] == provenance.engine_identity()["source_sha256"]


# -- permissions ----------------------------------------------------------------------------------------

def test_outputs_have_the_permissions_of_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        study = _study(tmp_path / "s")
    finally:
        os.umask(old)
    files = [p for p in study.directory.rglob("*") if p.is_file()]
    assert any(p.suffix == ".nc" for p in files) and any(p.name.endswith(".key.json") for p in files)
    modes = {p.relative_to(study.directory).as_posix(): oct(stat.S_IMODE(p.stat().st_mode)) for p in files}
    assert set(modes.values()) == {"0o644"}, modes
    assert open_dataset(study.files["results"]).attrs["rotorstab_checksum"].startswith("sha256:")
