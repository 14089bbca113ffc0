"""Plugin discovery: entry points, broken plugins, name clashes, the third-party package."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from rotorstab import hookimpl
from rotorstab.engine.registry import Registry, UnknownPluginError

TOY_TESTS = Path(__file__).resolve().parents[1] / "third_party" / "rotorstab_toy" / "tests"


@pytest.fixture()
def bad_plugins(tmp_path, monkeypatch):
    """Two distributions on sys.path: one whose module does not import, one claiming 'strip' again."""
    def dist(name, entry, files):
        info = tmp_path / f"{name}-0.1.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
        (info / "entry_points.txt").write_text(f"[rotorstab.plugins]\n{entry}\n")
        for fname, text in files.items():
            (tmp_path / fname).write_text(textwrap.dedent(text))

    dist("broken-aero", "broken = broken_aero_module_that_fails", {
        "broken_aero_module_that_fails.py": "raise ImportError('needs libfoo 2.0')\n"})
    dist("clash-aero", "clash = clash_aero", {"clash_aero.py": """
        from rotorstab import hookimpl
        from rotorstab_toy.aero import StripTheory

        class AnotherStrip(StripTheory):
            name = "strip"

        @hookimpl
        def rotorstab_aerodynamic_fidelities():
            return [AnotherStrip]
        """})
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]))
    return tmp_path


def test_toy_plugins_found_through_their_entry_point():
    reg = Registry()
    reg.load_entry_points()
    info = reg.info("aerodynamics", "strip")
    assert info.distribution == "rotorstab-toy" and info.version == "1.0.0"
    assert info.entry_point == "toy (rotorstab-toy)"
    assert reg.names("structure").count("rigid_hinge") == 1


def test_broken_and_clashing_plugins_are_named_and_the_rest_work(bad_plugins):
    reg = Registry()
    reg.load_entry_points()
    problems = [str(p) for p in reg.problems]
    assert any("broken (broken-aero)" in p and "needs libfoo 2.0" in p for p in problems), problems
    assert any("clash (clash-aero)" in p and "'strip' is already claimed by" in p for p in problems), problems
    # the first registration wins (entry points in name order: 'clash' < 'toy'), the others still work
    assert reg.names("stability").count("direct_eigen") == 1
    assert "rigid_hinge" in reg.names("structure")


def test_plugins_command_reports_problems_and_exits_0(bad_plugins):
    proc = subprocess.run([sys.executable, "-m", "rotorstab.cli", "plugins"], capture_output=True, text=True)
    assert proc.returncode == 0
    assert "broken (broken-aero)" in proc.stderr and "needs libfoo 2.0" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert "rigid_hinge" in proc.stdout


def test_unknown_name_lists_known():
    reg = Registry()
    reg.load_entry_points()
    with pytest.raises(UnknownPluginError, match="unknown aerodynamics plugin 'nope'; known: .*strip"):
        reg.info("aerodynamics", "nope")


def test_not_a_plugin_class_is_reported():
    class Module:
        @staticmethod
        @hookimpl
        def rotorstab_identifiers():
            return [dict]

    reg = Registry()
    reg.register_module(Module, "weird (weird-dist)")
    assert any("not a Identifier subclass" in str(p) for p in reg.problems)


def test_a_hook_without_the_marker_is_reported():
    class Module:
        @staticmethod
        def rotorstab_identifiers():
            return [dict]

    reg = Registry()
    reg.register_module(Module, "unmarked (unmarked-dist)")
    assert any("without the @rotorstab.hookimpl marker" in str(p) for p in reg.problems)
    assert reg.names("identifier") == []


def test_third_party_package_passes_the_conformance_kit():
    """The toy package's own tests run the conformance kit against its pip-installed plugins."""
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(TOY_TESTS)],
                          capture_output=True, text=True, cwd=TOY_TESTS.parent.parent)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    # one test per check of the kit (parametrize_with_checks), the four check_plugin tests and the
    # test of the identifier's optional output
    from rotorstab.testing import example_rotor, plugin_checks
    from rotorstab_toy.aero import StripTheory
    from rotorstab_toy.identifier import LeastSquares
    from rotorstab_toy.stability import DirectEigen
    from rotorstab_toy.structure import RigidHinge

    rotor = example_rotor({"mass_per_length": 0.6, "flap_stiffness": 100.0, "lag_stiffness": 4000.0})
    n_checks = sum(len(list(plugin_checks(cls, rotor=rotor))) for cls in (StripTheory, RigidHinge, LeastSquares,
                                                                         DirectEigen))
    assert f"{n_checks + 4 + 1} passed" in proc.stdout
