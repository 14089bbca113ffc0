"""Block-diagonal RMA: the collective, differential and cyclic groups fitted separately.

In hover the multiblade aerodynamic matrix of an isotropic rotor is block
diagonal: collective motion loads only the collective coordinates, the
differential (N even) only the differential ones, and the cyclic ones among
themselves (paper Fig. 5).  Fitting each block with its own poles keeps the
hidden states of one group out of the others, and is needed where a block is
not well represented by poles common to all (for N = 2 the differential
coordinates see the cyclic inflow of a dynamic-inflow model through a
2/rev-periodic coupling, whose fitted poles would otherwise contaminate the
collective block).
"""

from __future__ import annotations

import numpy as np

from .realisation import StateSpaceRMA

__all__ = ["multiblade_groups", "assemble_blocks"]


def multiblade_groups(names: list[str]) -> list[tuple[str, np.ndarray]]:
    """Index groups ``collective``, ``differential`` and ``cyclic`` (the rest) of coordinate names.

    Empty groups are left out; the order of the indices is that of ``names``.
    """
    groups: dict[str, list[int]] = {"collective": [], "differential": [], "cyclic": []}
    for i, name in enumerate(names):
        if name.endswith("_collective"):
            groups["collective"].append(i)
        elif name.endswith("_differential"):
            groups["differential"].append(i)
        else:
            groups["cyclic"].append(i)
    return [(k, np.array(v, dtype=int)) for k, v in groups.items() if v]


def assemble_blocks(blocks: list[tuple[np.ndarray, np.ndarray, StateSpaceRMA]], n_out: int,
                    n_in: int) -> StateSpaceRMA:
    """One block-diagonal Eq. (9) realisation from per-block realisations.

    Parameters
    ----------
    blocks : list of (out_index, in_index, StateSpaceRMA)
        The rows and columns of H each block realises.
    n_out, n_in : int
        Size of the whole H.

    Returns
    -------
    StateSpaceRMA
        ``A`` block diagonal; ``B``, ``C``, ``A0``, ``A1``, ``A2`` zero outside the blocks.
    """
    n_states = sum(r.A.shape[0] for _, _, r in blocks)
    a = np.zeros((n_states, n_states))
    b = np.zeros((n_states, n_in))
    c = np.zeros((n_out, n_states))
    a0 = np.zeros((n_out, n_in))
    a1 = np.zeros((n_out, n_in))
    a2 = np.zeros((n_out, n_in))
    k = 0
    for out_idx, in_idx, r in blocks:
        m = r.A.shape[0]
        a[k:k + m, k:k + m] = r.A
        b[k:k + m, in_idx] = r.B
        c[out_idx, k:k + m] = r.C
        a0[np.ix_(out_idx, in_idx)] = r.a0
        a1[np.ix_(out_idx, in_idx)] = r.a1
        a2[np.ix_(out_idx, in_idx)] = r.a2
        k += m
    return StateSpaceRMA(a, b, c, a0, a1, a2)
