"""rotorstab_rma: identification of the unsteady aerodynamics and rational matrix approximation.

Array functions (scipy.signal style) in small modules, the plugin class
:class:`~rotorstab_rma.identifier.RMAIdentifier` a thin wrapper:

* :mod:`.chirp`, :mod:`.multisine`, :mod:`.excitation_design` -- inputs;
* :mod:`.frequency_response`, :mod:`.integral_coherence` -- H1, coherence, Eq. (12);
* :mod:`.rma_roger`, :mod:`.rma_common_poles`, :mod:`.pole_count`, :mod:`.fit_error` -- Eq. (9);
* :mod:`.realisation` -- state space of Eq. (9) and its time-domain simulation.
"""
