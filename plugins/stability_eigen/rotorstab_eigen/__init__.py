"""rotorstab_eigen: aeroelastic poles of Eq. (11), mode labels, subsystems and MAC tracking.

:mod:`.eigenproblem` (state matrix and eigenvalues), :mod:`.labels`,
:mod:`.mac`; the plugin class :class:`~rotorstab_eigen.method.EigenStability`.
"""
