"""rotorstab_llfw: lifting line with a free vortex wake (vortex lattice merged into vortex particles).

The mid-fidelity aerodynamic role of rotorstab (paper sections 4-5).  Registered
as plugin ``llfw`` through :mod:`rotorstab_llfw.plugin`; see ``docs/llfw.md``.
"""

from rotorstab.vector_width import use_full_vector_width

__version__ = "0.3.0"

# The Biot-Savart kernels are arithmetic-bound: 512-bit vectors where the CPU has them, set before any module of
# the package defines a kernel (numba fixes its code generation target at the first compilation of the process).
use_full_vector_width()
