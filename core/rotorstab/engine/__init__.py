"""The engine: workflow files, plugin registry, the step table, sweep, cache, results and provenance.

Plugins do not import from here; they use the plugin API at the top of
:mod:`rotorstab` (roles, rotor, kinematics, section frame, Coleman, airfoil,
testing).  See ``docs/architecture.md``.
"""
