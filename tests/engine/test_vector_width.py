"""Importing rotorstab has no side effects; the packages that compile numba kernels choose its vector width.

``rotorstab.vector_width.use_full_vector_width`` sets numba's target in
``os.environ`` (512-bit vectors on AVX-512 CPUs).  It used to run when
``rotorstab`` was imported; now the plugin packages with numba kernels call
it in their ``__init__`` (and the local Dask worker set-up does), so a
program that imports rotorstab for its data classes keeps its environment.
Each check runs in a fresh interpreter: numba's target is fixed per process.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

#: The variables the vector-width choice reads or writes: absent, as in a fresh shell.
_CHOICE = ("NUMBA_CPU_FEATURES", "NUMBA_CPU_NAME", "ROTORSTAB_VECTOR_WIDTH")


def _fresh(script: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in _CHOICE}
    run = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_importing_rotorstab_leaves_the_environment_unchanged():
    out = _fresh("import json, os\n"
                 "def changed(before):\n"
                 "    keys = before.keys() | os.environ.keys()\n"
                 "    return sorted(k for k in keys if before.get(k) != os.environ.get(k))\n"
                 "before = dict(os.environ)\n"
                 "import rotorstab, rotorstab.airfoil, rotorstab.section_frame, rotorstab.coleman\n"
                 "api = changed(before)\n"
                 "import rotorstab.engine.study, rotorstab.cli\n"
                 "print(json.dumps({'api': api, 'engine': changed(before)}))\n")
    assert out["api"] == [], out
    # The engine imports netCDF4, which sets HDF5_PLUGIN_PATH for itself; nothing of numba's target changes.
    assert not [k for k in out["engine"] if k.startswith(("NUMBA_", "ROTORSTAB_"))], out


@pytest.mark.parametrize("package", ["rotorstab_bem", "rotorstab_llfw"])
def test_a_package_with_numba_kernels_asks_for_full_vectors(package):
    """On an AVX-512 CPU the package's import sets 512-bit vectors before its kernels exist; elsewhere nothing."""
    out = _fresh("import json, os\n"
                 "import llvmlite.binding as llvm\n"
                 f"import {package}\n"
                 "from rotorstab.vector_width import vector_width\n"
                 "print(json.dumps({'avx512f': bool(llvm.get_host_cpu_features().get('avx512f', False)),\n"
                 "                  'set': 'NUMBA_CPU_FEATURES' in os.environ, 'width': vector_width()}))\n")
    assert out["set"] == out["avx512f"], out
    if out["avx512f"]:
        assert out["width"] == 512, out
