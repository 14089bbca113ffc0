"""Choice of the number of RMA poles: fixed, by the in-sample fit error, or by held-out validation error.

Two criteria for ``n_poles: auto`` (``pole_count_criterion``):

* ``fit``: the smallest count whose weighted in-sample fit error meets a
  target, refined while one more pole halves the error.  The in-sample error
  can only fall with more poles, so when noise keeps it above the target the
  scan runs to ``max_poles`` and the extra poles fit the noise.
* ``validation``: every count ``0..max_poles`` is fitted and its realisation
  simulated on the validation run (an input not used in the fit); the chosen
  count is the smallest whose validation error is within a relative
  tolerance of the smallest validation error (a parsimony rule in the spirit
  of the one-standard-error rule, Hastie, Tibshirani & Friedman 2009,
  *Elements of Statistical Learning*, 2nd ed., sec. 7.10).  Poles that only
  fit the noise of the fit records do not lower the error on another record,
  so they are not kept.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .fit_error import relative_rms_error

__all__ = ["select_pole_count"]


def _finite(x: float) -> float:
    return float(x) if np.isfinite(x) else float("inf")


def select_pole_count(
    fit: Callable[[int], object],
    s: np.ndarray,
    h: np.ndarray,
    weight: np.ndarray,
    n_poles: int | str,
    error_target: float,
    max_poles: int,
    criterion: str = "fit",
    validation: Callable[[object], float] | None = None,
    validation_tolerance: float = 0.05,
) -> tuple[object, int, list[tuple[int, float, float]]]:
    """Fit with a given pole count, or choose the count (``"auto"``).

    Parameters
    ----------
    fit : callable
        ``fit(n) -> model`` for ``n`` poles; ``model(s)`` evaluates the fitted
        H (a :class:`~rotorstab_rma.realisation.StateSpaceRMA`, i.e. the
        realisation that is actually used, or a ``RationalModel``).
    s, h, weight : numpy.ndarray
        Laplace variable (1/s), frequency response and weights (as for the fits).
    n_poles : int or "auto"
        A fixed count, or ``"auto"``.
    error_target : float
        Target of the weighted overall relative RMS error (1); criterion ``fit`` only.
    max_poles : int
        Largest count tried by ``"auto"``.
    criterion : {"fit", "validation"}
        How ``"auto"`` chooses (module docstring).  ``validation`` needs
        ``validation``; without it ``fit`` is used.
    validation : callable, optional
        ``validation(model) -> float``: the relative RMS error of the model on
        the validation run (1).
    validation_tolerance : float
        Criterion ``validation``: the smallest count whose validation error is
        at most ``(1 + validation_tolerance)`` times the smallest one is chosen.

    Returns
    -------
    model : object
        The chosen fit.  Criterion ``fit``: the smallest count whose weighted
        overall error is at most ``error_target``; from there one more pole at
        a time while each added pole at least halves the error and the error
        is still above ``error_target / 10``; if no count meets the target,
        the count with the smallest error.  Criterion ``validation``: see
        ``validation_tolerance``.
    n : int
        Its pole count.
    history : list of (int, float, float)
        ``(count, weighted overall fit error, validation error)`` of every fit
        tried (validation error ``nan`` when not computed).
    """
    def errors(model: object) -> tuple[float, float]:
        fe = relative_rms_error(h, model(s), weight)[1]
        ve = _finite(validation(model)) if validation is not None else float("nan")
        return _finite(fe), ve

    if n_poles != "auto":
        model = fit(int(n_poles))
        fe, ve = errors(model)
        return model, int(n_poles), [(int(n_poles), fe, ve)]
    if criterion == "validation" and validation is not None:
        return _by_validation(fit, errors, int(max_poles), float(validation_tolerance))
    return _by_fit_error(fit, errors, float(error_target), int(max_poles))


Errors = Callable[[object], tuple[float, float]]
History = list[tuple[int, float, float]]


def _by_validation(fit: Callable[[int], object], errors: Errors, max_poles: int, tolerance: float
                   ) -> tuple[object, int, History]:
    """Every count 0..max_poles; the smallest whose validation error is within ``tolerance`` of the smallest."""
    history: History = []
    fits: list[tuple[int, float, object]] = []
    for n in range(0, max_poles + 1):
        try:
            model = fit(n)
        except np.linalg.LinAlgError:
            continue
        fe, ve = errors(model)
        history.append((n, fe, ve))
        fits.append((n, ve, model))
    if not fits:
        raise RuntimeError("no rational approximation could be fitted")
    best = min(v for _, v, _ in fits)
    limit = (1.0 + tolerance) * best
    for n, ve, model in fits:
        if ve <= limit:
            return model, n, history
    raise RuntimeError("no rational approximation has a finite validation error")  # pragma: no cover


def _by_fit_error(fit: Callable[[int], object], errors: Errors, error_target: float, max_poles: int
                  ) -> tuple[object, int, History]:
    """The smallest count meeting ``error_target``, refined while a pole halves the error; else the best."""
    history: History = []
    best_f: tuple[float, int, object] | None = None
    chosen: tuple[float, int, object] | None = None
    for n in range(0, max_poles + 1):
        try:
            model = fit(n)
        except np.linalg.LinAlgError:
            continue
        err, ve = errors(model)
        history.append((n, err, ve))
        if best_f is None or err < best_f[0]:
            best_f = (err, n, model)
        if chosen is None:
            if err <= error_target:
                chosen = (err, n, model)
                if err <= 0.1 * error_target:
                    break
            continue
        # past the target: one more pole is kept only if it at least halves the error
        if err <= 0.5 * chosen[0]:
            chosen = (err, n, model)
            if err <= 0.1 * error_target:
                break
        else:
            break
    if chosen is not None:
        return chosen[2], chosen[1], history
    if best_f is None:
        raise RuntimeError("no rational approximation could be fitted")
    return best_f[2], best_f[1], history
