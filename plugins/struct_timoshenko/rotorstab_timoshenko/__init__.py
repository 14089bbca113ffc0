"""rotorstab_timoshenko: rotating Timoshenko beam finite elements, the ``timoshenko`` structural solver.

Modules
-------
section        cross-section stiffness and inertia from the rotor file's ``structure`` block
beam_element   exact-static (shear-locking free) 2-node Timoshenko element, full 6x6 section stiffness
rotating       rotating-frame inertia: mass, Coriolis, spin softening, propeller moment, centrifugal load
root_joint     pitch bearing and optional flap/lag hinges at the hub radius
assembly       the blade model (geometry, pitch, precone, droop, matrices split by Omega)
modes          eigen-solution, labels (flap1, lag1, ...), normalisation
corotational   large-deflection statics (co-rotational, Newton) and the tangent about the deformed state
plugin         the StructuralSolver plugin and its pluggy hook
calibrate      ``python -m rotorstab_timoshenko.calibrate ROTOR.yaml``: fit stiffnesses to measured frequencies
"""

__version__ = "0.2.0"
