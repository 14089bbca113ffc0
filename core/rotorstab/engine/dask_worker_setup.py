"""Preloaded in the worker processes of a local cluster (``distributed`` preload hook).

Ctrl-C in a terminal sends SIGINT to the whole process group: the client
handles it (saves, reports, exits 130) and closes the cluster, so the
workers ignore it instead of dying with a traceback each.

Before anything can compile a numba kernel, the worker sets numba's vector
width (:func:`rotorstab.vector_width.use_full_vector_width`; inherited from
the client's environment when the client had set it, decided here
otherwise).

Each worker also imports the engine and loads the plugin registry while the
cluster starts (all workers at once, about a second each), instead of
during its first step, where it would delay the first case of every worker.
"""

from __future__ import annotations

import signal


def dask_setup(worker) -> None:  # noqa: ARG001 - the signature distributed expects
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        from rotorstab.vector_width import use_full_vector_width

        use_full_vector_width()
        from rotorstab.engine import pipeline
        from rotorstab.engine.registry import get_registry

        pipeline.limit_threads()
        get_registry()
    except Exception:  # a broken plugin is reported by the step that needs it, not by a dead worker
        pass
