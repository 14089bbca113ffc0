"""Post-processing: analysis of result datasets (poles, tables, findings, Campbell data) and plots.

Everything here reads result files or datasets only; nothing calls a plugin
or recomputes a step.  Analysis functions return datasets; the plot
functions of :mod:`rotorstab.post.plots` take datasets and an optional
``ax`` and return the ``Figure``.
"""
