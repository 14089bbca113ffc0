"""Labels of aeroelastic poles from the participation of the states."""

from __future__ import annotations

import numpy as np

__all__ = ["pole_labels"]


def pole_labels(
    participation: np.ndarray,
    coordinates: list[str],
    n_struct: int,
    lam: np.ndarray,
    aero_threshold: float = 0.5,
) -> list[str]:
    """Mode labels of the poles (columns of ``participation``).

    A pole whose aerodynamic states (rows ``2 n_struct:``) carry more than
    ``aero_threshold`` of the participation is ``aero<k>`` (``k = 1, 2, ...`` by
    increasing ``|lambda|``); the others take the name of the coordinate
    whose ``q`` and ``q'`` rows participate most (``lag1_collective``).  A
    repeated name gets the suffix ``#2``, ``#3``, ... in order of ``|lambda|``.

    Parameters
    ----------
    participation : numpy.ndarray
        ``(2 n + P, n_pole)`` participation factors (columns sum to 1).
    coordinates : list of str
        The ``n`` structural coordinate names.
    n_struct : int
        ``n``.
    lam : numpy.ndarray
        ``(n_pole,)`` eigenvalues (1/s), for the ordering of repeated names.
    aero_threshold : float
        Aerodynamic participation above which a pole is aerodynamic.

    Returns
    -------
    list of str
    """
    n = n_struct
    per_coord = participation[:n] + participation[n:2 * n]
    aero = participation[2 * n:].sum(axis=0) if participation.shape[0] > 2 * n else np.zeros(lam.size)
    order = np.argsort(np.abs(lam), kind="stable")
    labels = [""] * lam.size
    seen: dict[str, int] = {}
    k_aero = 0
    for k in order:
        if aero[k] > aero_threshold or n == 0:
            k_aero += 1
            labels[k] = f"aero{k_aero}"
            continue
        name = coordinates[int(np.argmax(per_coord[:, k]))]
        seen[name] = seen.get(name, 0) + 1
        labels[k] = name if seen[name] == 1 else f"{name}#{seen[name]}"
    return labels
