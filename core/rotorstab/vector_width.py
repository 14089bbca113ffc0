"""512-bit vectors for the numba kernels, on CPUs that have them (AVX-512).

On AVX-512 CPUs LLVM vectorises loops for 256-bit registers unless told
otherwise (early AVX-512 parts lowered their clock on 512-bit code).  The
Biot-Savart kernels of the lifting-line plugin are arithmetic-bound and run
1.4-1.7 times faster with 512-bit vectors (``python bench/bench_biot_savart.py``
with ``ROTORSTAB_VECTOR_WIDTH=256`` and without).  Numba fixes its code
generation target once per process, when it first compiles, so a package
that compiles numba kernels calls :func:`use_full_vector_width` in its
``__init__.py``, before any of its modules defines a kernel (the built-in
``rotorstab_bem`` and ``rotorstab_llfw`` do), and so does the set-up of a
local Dask worker.  Importing ``rotorstab`` itself changes nothing.  The
setting goes into the environment, so worker processes started later
inherit it.

Nothing changes when the user has set ``NUMBA_CPU_NAME`` or
``NUMBA_CPU_FEATURES``, or sets ``ROTORSTAB_VECTOR_WIDTH=256``.
"""

from __future__ import annotations

import os
import sys

__all__ = ["use_full_vector_width", "vector_width"]

_PREFER_512 = ",-prefer-256-bit"


def use_full_vector_width() -> None:
    """Let numba vectorise for 512-bit registers if the CPU has AVX-512F (see the module docstring)."""
    if os.environ.get("ROTORSTAB_VECTOR_WIDTH") == "256":
        return
    if "NUMBA_CPU_NAME" in os.environ or "NUMBA_CPU_FEATURES" in os.environ:
        return  # the user's own choice, or already set by a parent process
    try:
        import llvmlite.binding as llvm

        features = llvm.get_host_cpu_features()
    except Exception:  # no llvmlite (no numba) or an unknown platform: nothing to tune
        return
    if not features.get("avx512f", False):
        return
    value = features.flatten() + _PREFER_512
    os.environ["NUMBA_CPU_FEATURES"] = value
    if "numba" in sys.modules:  # imported already: effective if nothing has been compiled yet
        sys.modules["numba"].core.config.CPU_FEATURES = value


def vector_width() -> int:
    """The widest vectors numba generates in this process (bits), for the provenance record."""
    features = os.environ.get("NUMBA_CPU_FEATURES", "")
    if features.endswith(_PREFER_512) and "+avx512f" in features:
        return 512
    try:
        import llvmlite.binding as llvm

        host = llvm.get_host_cpu_features()
    except Exception:
        return 0
    return 256 if host.get("avx2", False) or host.get("avx", False) else 128
