"""rotorstab_llfw: lifting line with a free vortex wake (vortex lattice merged into vortex particles).

The mid-fidelity aerodynamic role of rotorstab (paper sections 4-5).  Registered
as plugin ``llfw`` through :mod:`rotorstab_llfw.plugin`; see ``docs/llfw.md``.
"""

from rotorstab.vector_width import use_full_vector_width

__version__ = "0.3.0"

# The Biot-Savart kernels are arithmetic-bound: 512-bit vectors where the CPU has them, also when
# rotorstab_llfw.biot_savart is imported on its own (rotorstab's import does the same for plugins).
use_full_vector_width()
