"""Barnes-Hut tree code for the Biot-Savart sums of filaments and particles.

Every source element (a straight filament or a particle) is a vector
charge ``alpha`` at a point: ``Gamma (b - a)`` at the filament midpoint (its
first moment about the midpoint vanishes) or the particle strength.  An
octree is built over these points (leaves of at most ``leaf_size``
elements); each cell stores its strength-weighted centre ``c``, monopole
``M = sum alpha_k`` and dipole ``D = sum alpha_k (x_k - c)^T``, and its
radius ``rho = max |x_k - c| + size_k`` (``size`` = half the filament length
+ 2 core radii, or 2 particle core sizes: an expanded cell is then at least
``2/theta`` core sizes away, where the regularised kernels differ from the
singular one by < 1e-3 relative: Vatistas ``rc^4 / 2 h^4``, the algebraic
particle kernel ``15 / (8 rho^4)``).

A target ``x`` takes a cell's far-field expansion when ``rho < theta |x -
c|`` (Barnes & Hut 1986), otherwise opens it; leaves are summed with the
exact regularised kernels of :mod:`rotorstab_llfw.biot_savart`.  The
expansion of the point-vortex kernel ``u = alpha x r / (4 pi |r|^3)`` about
``c`` to first order in ``d = x_k - c`` (``R = x - c``)::

    4 pi u = M x R / R^3 - eps:D / R^3 + 3 eps:(D R) R^T / R^5

(``(eps:D)_i = eps_ilm D_lm``), so the truncation error is
``O((rho / R)^2)`` relative to the cell's contribution.
"""

from __future__ import annotations

import numba
import numpy as np

from .biot_savart import FOUR_PI, _filament_term, _particle_term

__all__ = ["TreeSummation", "build_tree", "tree_velocity"]


@numba.njit(cache=True)
def _partition_octants(pos, perm, tmp, s0, c, centre):  # pragma: no cover
    """Reorder ``perm[s0:s0 + c]`` by octant about ``centre`` (stable); the count and offset of each octant.

    Octant ``o`` has bit 0 set above the centre in x, bit 1 in y, bit 2 in z;
    ``tmp`` is scratch of ``perm``'s length.
    """
    octs = np.empty(c, np.int64)
    cnt = np.zeros(8, np.int64)
    for k in range(c):
        p = perm[s0 + k]
        o = 0
        if pos[p, 0] > centre[0]:
            o += 1
        if pos[p, 1] > centre[1]:
            o += 2
        if pos[p, 2] > centre[2]:
            o += 4
        octs[k] = o
        cnt[o] += 1
    offs = np.zeros(9, np.int64)
    for o in range(8):
        offs[o + 1] = offs[o] + cnt[o]
    fill = offs[:8].copy()
    for k in range(c):
        o = octs[k]
        tmp[s0 + fill[o]] = perm[s0 + k]
        fill[o] += 1
    for k in range(c):
        perm[s0 + k] = tmp[s0 + k]
    return cnt, offs


@numba.njit(cache=True)
def build_tree(pos, leaf_size):  # pragma: no cover
    """Octree over ``pos`` (n, 3): returns (perm, node arrays...)."""
    n = pos.shape[0]
    max_nodes = 16 * (n // max(leaf_size, 1) + 1) + 64
    start = np.zeros(max_nodes, np.int64)
    count = np.zeros(max_nodes, np.int64)
    child = -np.ones((max_nodes, 8), np.int64)
    centre = np.zeros((max_nodes, 3))
    half = np.zeros(max_nodes)
    depth = np.zeros(max_nodes, np.int64)
    perm = np.arange(n)
    tmp = np.empty(n, np.int64)
    lo = np.empty(3)
    hi = np.empty(3)
    for d in range(3):
        lo[d] = pos[:, d].min()
        hi[d] = pos[:, d].max()
    count[0] = n
    for d in range(3):
        centre[0, d] = 0.5 * (lo[d] + hi[d])
    half[0] = 0.5 * max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) + 1e-12
    n_nodes = 1
    stack = np.empty(max_nodes, np.int64)
    top = 0
    stack[0] = 0
    top = 1
    while top > 0:
        top -= 1
        nd = stack[top]
        if count[nd] <= leaf_size or depth[nd] >= 40:
            continue
        s0 = start[nd]
        cnt, offs = _partition_octants(pos, perm, tmp, s0, count[nd], centre[nd])
        for o in range(8):
            if cnt[o] == 0:
                continue
            if n_nodes >= max_nodes:
                raise RuntimeError("tree node storage exhausted")
            ch = n_nodes
            n_nodes += 1
            start[ch] = s0 + offs[o]
            count[ch] = cnt[o]
            h = 0.5 * half[nd]
            half[ch] = h
            depth[ch] = depth[nd] + 1
            centre[ch, 0] = centre[nd, 0] + (h if o & 1 else -h)
            centre[ch, 1] = centre[nd, 1] + (h if o & 2 else -h)
            centre[ch, 2] = centre[nd, 2] + (h if o & 4 else -h)
            child[nd, o] = ch
            stack[top] = ch
            top += 1
    return perm, start[:n_nodes], count[:n_nodes], child[:n_nodes], n_nodes


@numba.njit(cache=True)
def _moments(pos, alpha, weight, size, perm, start, count, n_nodes):  # pragma: no cover
    cen = np.zeros((n_nodes, 3))
    mono = np.zeros((n_nodes, 3))
    dip = np.zeros((n_nodes, 3, 3))
    rad = np.zeros(n_nodes)
    for nd in range(n_nodes):
        s0 = start[nd]
        c = count[nd]
        wsum = 0.0
        for k in range(c):
            p = perm[s0 + k]
            wsum += weight[p]
            for d in range(3):
                cen[nd, d] += weight[p] * pos[p, d]
        if wsum > 0:
            for d in range(3):
                cen[nd, d] /= wsum
        else:
            for k in range(c):
                p = perm[s0 + k]
                for d in range(3):
                    cen[nd, d] += pos[p, d] / c
        r = 0.0
        for k in range(c):
            p = perm[s0 + k]
            dd = np.empty(3)
            for d in range(3):
                dd[d] = pos[p, d] - cen[nd, d]
            for i in range(3):
                mono[nd, i] += alpha[p, i]
                for j in range(3):
                    dip[nd, i, j] += alpha[p, i] * dd[j]
            r = max(r, np.sqrt(dd[0] ** 2 + dd[1] ** 2 + dd[2] ** 2) + size[p])
        rad[nd] = r
    return cen, mono, dip, rad


@numba.njit(parallel=True, fastmath=True, cache=True)
def tree_velocity(targets, kind, ea, eb, es1, es2, perm, start, count, child, cen, mono, dip, rad,
                  theta):  # pragma: no cover
    """Velocity at ``targets``; element k is a filament (kind 0: start ``ea``, ``eb = b - a``,
    ``es1 = Gamma/4pi``, ``es2 = (rc |b-a|)^4``) or a particle (kind 1: position ``ea``,
    ``eb = alpha/4pi``, ``es1 = sigma^2``, ``es2 = 2.5 sigma^2``)."""
    nt = targets.shape[0]
    out = np.zeros((nt, 3))
    n_nodes = start.shape[0]
    for i in numba.prange(nt):
        x = targets[i, 0]
        y = targets[i, 1]
        z = targets[i, 2]
        stack = np.empty(min(n_nodes, 8 * 48), np.int64)  # depth <= 40: at most 7 per level + 1
        top = 1
        stack[0] = 0
        ux = 0.0
        uy = 0.0
        uz = 0.0
        while top > 0:
            top -= 1
            nd = stack[top]
            rx = x - cen[nd, 0]
            ry = y - cen[nd, 1]
            rz = z - cen[nd, 2]
            r2 = rx * rx + ry * ry + rz * rz
            if rad[nd] * rad[nd] < theta * theta * r2:
                inv = 1.0 / np.sqrt(r2)
                inv3 = inv * inv * inv
                inv5 = inv3 * inv * inv
                mx = mono[nd, 0]
                my = mono[nd, 1]
                mz = mono[nd, 2]
                # eps:D and eps:(D R) R
                ex = dip[nd, 1, 2] - dip[nd, 2, 1]
                ey = dip[nd, 2, 0] - dip[nd, 0, 2]
                ez = dip[nd, 0, 1] - dip[nd, 1, 0]
                drx = dip[nd, 0, 0] * rx + dip[nd, 0, 1] * ry + dip[nd, 0, 2] * rz
                dry = dip[nd, 1, 0] * rx + dip[nd, 1, 1] * ry + dip[nd, 1, 2] * rz
                drz = dip[nd, 2, 0] * rx + dip[nd, 2, 1] * ry + dip[nd, 2, 2] * rz
                ux += ((my * rz - mz * ry) - ex) * inv3 + 3.0 * (dry * rz - drz * ry) * inv5
                uy += ((mz * rx - mx * rz) - ey) * inv3 + 3.0 * (drz * rx - drx * rz) * inv5
                uz += ((mx * ry - my * rx) - ez) * inv3 + 3.0 * (drx * ry - dry * rx) * inv5
                continue
            if child[nd, 0] < 0 and child[nd, 1] < 0 and child[nd, 2] < 0 and child[nd, 3] < 0 and \
                    child[nd, 4] < 0 and child[nd, 5] < 0 and child[nd, 6] < 0 and child[nd, 7] < 0:
                s0 = start[nd]
                for k in range(s0, s0 + count[nd]):
                    if kind[k] == 0:
                        fx, fy, fz = _filament_term(x, y, z, ea[k, 0], ea[k, 1], ea[k, 2], eb[k, 0], eb[k, 1],
                                                    eb[k, 2], es1[k], es2[k])
                    else:
                        fx, fy, fz = _particle_term(x, y, z, ea[k, 0], ea[k, 1], ea[k, 2], eb[k, 0], eb[k, 1],
                                                    eb[k, 2], es1[k], es2[k])
                    ux += fx
                    uy += fy
                    uz += fz
                continue
            for o in range(8):
                ch = child[nd, o]
                if ch >= 0:
                    stack[top] = ch
                    top += 1
        out[i, 0] = ux
        out[i, 1] = uy
        out[i, 2] = uz
    return out


def _morton(points: np.ndarray, bits: int = 10) -> np.ndarray:
    """Morton (Z-order) keys of points, ``bits`` per axis (for locality only)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    q = ((points - lo) / np.maximum(hi - lo, 1e-300) * (2**bits - 1)).astype(np.int64)
    key = np.zeros(points.shape[0], np.int64)
    for b in range(bits):
        for d in range(3):
            key |= ((q[:, d] >> b) & 1) << (3 * b + d)
    return key


class TreeSummation:
    """Barnes-Hut fast summation with the interface ``velocity(...)`` used by the wake.

    Parameters
    ----------
    theta : float
        Opening criterion: a cell of radius ``rho`` at distance ``R`` is
        expanded when ``rho < theta R``.  The error is ``O(theta^2)`` per cell
        contribution; ``tests/llfw/test_llfw_tree.py`` measures it against the
        direct sum (about 1e-3 relative RMS at ``theta = 0.4``).
    leaf_size : int
        Maximum elements per leaf.
    """

    def __init__(self, theta: float = 0.4, leaf_size: int = 16) -> None:
        self.theta = float(theta)
        self.leaf_size = int(leaf_size)

    def velocity(self, targets: np.ndarray, start: np.ndarray, end: np.ndarray, gamma: np.ndarray,
                 core: np.ndarray, position: np.ndarray, alpha: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        """Velocity (m/s) at ``targets`` (m, 3) of filaments and particles (as in ``biot_savart``)."""
        targets = np.ascontiguousarray(np.asarray(targets, dtype=float).reshape(-1, 3))
        start = np.asarray(start, dtype=float).reshape(-1, 3)
        r0 = np.asarray(end, dtype=float).reshape(-1, 3) - start
        gamma = np.asarray(gamma, dtype=float).ravel()
        position = np.asarray(position, dtype=float).reshape(-1, 3)
        alpha = np.asarray(alpha, dtype=float).reshape(-1, 3)
        sigma = np.broadcast_to(np.asarray(sigma, dtype=float), position.shape[:1])
        core = np.broadcast_to(np.asarray(core, dtype=float), gamma.shape)
        nf, npart = gamma.size, position.shape[0]
        if nf + npart == 0 or targets.shape[0] == 0:
            return np.zeros_like(targets)
        length = np.sqrt(np.einsum("ij,ij->i", r0, r0))
        pos = np.concatenate([start + 0.5 * r0, position])
        vec = np.concatenate([gamma[:, None] * r0, alpha])
        size = np.concatenate([0.5 * length + 2.0 * core, 2.0 * sigma])
        weight = np.sqrt(np.einsum("ij,ij->i", vec, vec))
        kind = np.concatenate([np.zeros(nf, np.int64), np.ones(npart, np.int64)])
        ea = np.ascontiguousarray(np.concatenate([start, position]))
        eb = np.ascontiguousarray(np.concatenate([r0, alpha / FOUR_PI]))
        es1 = np.concatenate([gamma / FOUR_PI, sigma**2])
        # (rc |r0|)^4 floored as in biot_savart.filament_velocity: 0 / tiny on a singular line's axis
        es2 = np.concatenate([np.maximum((core * length) ** 4, 1e-300), 2.5 * sigma**2])
        # far field: (1/4pi) folded into the moments
        perm, st, cnt, child, n_nodes = build_tree(pos, self.leaf_size)
        cen, mono, dip, rad = _moments(pos, vec / FOUR_PI, weight, size, perm, st, cnt, n_nodes)
        # elements in tree order: every leaf is a contiguous range (no indirection in the inner loop)
        kind, ea, eb = kind[perm], np.ascontiguousarray(ea[perm]), np.ascontiguousarray(eb[perm])
        es1, es2 = es1[perm], es2[perm]
        # targets in tree order too: neighbouring targets (and threads) walk the same cells
        order = np.argsort(_morton(targets))
        out = np.empty_like(targets)
        out[order] = tree_velocity(np.ascontiguousarray(targets[order]), kind, ea, eb, es1, es2, perm, st, cnt,
                                   child, cen, mono, dip, rad, self.theta)
        return out
