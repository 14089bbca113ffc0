"""Compiled Biot-Savart kernels: straight vortex filaments and regularised vortex particles.

All kernels take sources and targets as contiguous ``(n, 3)`` float64 arrays
(m), strengths in SI (filament circulation m^2/s, particle vector strength
``alpha = Gamma dl`` m^3/s) and return velocities (m/s) or stretching rates
(m^3/s^2).  The loops over targets run in parallel (``numba.prange``); the
inner loop over sources is written so that LLVM can vectorise it
(``fastmath`` is safe here: the sums have no cancellation-sensitive order
and every denominator is regularised, so no inf/nan reach the reductions).

Filament (Katz & Plotkin, *Low-Speed Aerodynamics*, 2001, eq. 10.115), with
``r1 = x - a``, ``r2 = x - b``, ``r0 = b - a``::

    u = Gamma / (4 pi) * (r1 x r2) / |r1 x r2|^2 * r0 . (r1/|r1| - r2/|r2|)

Viscous core: Vatistas n = 2 (Vatistas, Kozel & Mih 1991; Bhagwat & Leishman
2002), the swirl ``Gamma/(2 pi h)`` is multiplied by ``h^2 / sqrt(rc^4 +
h^4)`` where ``h = |r1 x r2| / |r0|`` is the distance to the filament.
Hence ``1 / |r1 x r2|^2`` becomes ``1 / sqrt(|r1 x r2|^4 + (rc |r0|)^4)``,
one square root and no special case on the axis.

Reciprocal square roots: the divide and square-root unit, not the
multiply-add units, bounded the kernels (one ``vsqrtpd`` or ``vdivpd`` costs
2-3 cycles per element, an FMA an eighth of one).  :func:`_rsqrt` takes a
single-precision estimate (``rsqrtps`` plus LLVM's Newton step, 23 bits) and
refines it by two Newton steps in double precision (error below 1e-15,
tested), all on the multiply-add units.  The filament kernel keeps one exact
root and division (its regularised ``|r1 x r2|^4 + (rc |r0|)^4``, a length to
the eighth power, can leave the single-precision range), which the divider
computes while the multiply-add units do the rest.

Particle: the high-order algebraic kernel of Winckelmans & Leonard (1993),
``u = 1/(4 pi) sum f(s) alpha x r`` with ``f(s) = (s^2 + 5/2 sigma^2) /
(s^2 + sigma^2)^(5/2)`` (``f -> 1/s^3`` in the far field, so a particle is
a Biot-Savart point vortex of strength ``alpha`` there).  Stretching in the
classical scheme ``d alpha_p/dt = (alpha_p . grad) u(x_p)`` (Winckelmans &
Leonard 1993, eq. 12).
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = [
    "FLOPS_FILAMENT",
    "FLOPS_PARTICLE",
    "FLOPS_STRETCHING",
    "filament_influence",
    "filament_velocity",
    "particle_velocity",
    "particle_stretching",
    "squire_core_radius",
    "vatistas_swirl",
]

FOUR_PI = 4.0 * np.pi
#: Floating-point operations per filament-target interaction of the formula (add, mul, div, sqrt
#: counted as one each, an FMA as two).  The kernels evaluate each reciprocal square root by an
#: estimate and Newton steps (:func:`_rsqrt`); those extra operations are not counted, so the
#: figures in ``bench/`` are rates of useful work.
FLOPS_FILAMENT = 59
#: Per particle-target interaction in ``_particle_kernel``.
FLOPS_PARTICLE = 30
#: Per particle-particle interaction in ``_stretching_kernel`` (velocity and stretching).
FLOPS_STRETCHING = 61
#: Oseen parameter of the Lamb-Oseen / Squire core growth (Bhagwat & Leishman 2002).
OSEEN_ALPHA = 1.25643


@numba.njit(inline="always", fastmath=True)
def _rsqrt(x):  # pragma: no cover - compiled
    """``1 / sqrt(x)`` to double precision for ``1e-37 <= x <= 3e38`` (0 is taken as 1e-37).

    Single-precision estimate (LLVM: ``rsqrtps`` and a Newton step, relative
    error e ~ 1e-7), then one second-order Householder step in double
    precision, ``y (1 + e/2 + 3 e^2/8)`` with ``e = 1 - x y^2``, which takes the
    error to ~e^3 (round-off); vectorises.
    """
    x = max(x, 1e-37)
    y = np.float64(np.float32(1.0) / np.sqrt(np.float32(x)))
    e = 1.0 - x * y * y
    return y * (1.0 + e * (0.5 + 0.375 * e))


@numba.njit(inline="always", fastmath=True)
def _filament_term(x, y, z, ax, ay, az, r0x, r0y, r0z, gam, core4):  # pragma: no cover - compiled
    """Velocity at ``(x, y, z)`` of the filament from ``a`` along ``r0`` (``gam`` = Gamma / 4 pi)."""
    r1x = x - ax
    r1y = y - ay
    r1z = z - az
    r2x = r1x - r0x
    r2y = r1y - r0y
    r2z = r1z - r0z
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    c2 = cx * cx + cy * cy + cz * cz
    d1 = r0x * r1x + r0y * r1y + r0z * r1z
    d2 = r0x * r2x + r0y * r2y + r0z * r2z
    # r0.(r1/|r1| - r2/|r2|) / sqrt(|r1 x r2|^4 + (rc |r0|)^4): the two distances by estimate and
    # Householder step on the multiply-add units, the regularised root (whose argument, a length^8,
    # can leave the single-precision range) on the divider, in parallel
    i1 = _rsqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    i2 = _rsqrt(r2x * r2x + r2y * r2y + r2z * r2z)
    f = gam * (d1 * i1 - d2 * i2) / np.sqrt(c2 * c2 + core4)
    return f * cx, f * cy, f * cz


@numba.njit(inline="always", fastmath=True)
def _particle_term(x, y, z, px, py, pz, qx, qy, qz, s2, s25):  # pragma: no cover - compiled
    """Velocity at ``(x, y, z)`` of the particle at ``p`` (``q`` = alpha / 4 pi, core ``s2`` = sigma^2)."""
    rx = x - px
    ry = y - py
    rz = z - pz
    rr = rx * rx + ry * ry + rz * rz
    w = _rsqrt(rr + s2)
    inv = w * w
    f = (rr + s25) * inv * inv * w
    return f * (qy * rz - qz * ry), f * (qz * rx - qx * rz), f * (qx * ry - qy * rx)  # f alpha x r


# The velocity kernels take two targets per pass over the sources (unroll and jam): each source is
# loaded once for both, and the two independent chains keep the vector units busier (+10 %).  An odd
# last target is computed twice and added once.  The two loops are written out rather than made from
# one template: a kernel built by a closure over the term function, with the sources as a tuple, lost
# the vectorisation (filament 1.7e8 against 9e8 interactions/s) and numba's on-disk cache.

def _filament_kernel_py(tx, ty, tz, ax, ay, az, r0x, r0y, r0z, gam, core4, ux, uy, uz):  # pragma: no cover
    nt = tx.size
    for j in numba.prange((nt + 1) // 2):
        i = 2 * j
        b = min(i + 1, nt - 1)
        xa, ya, za = tx[i], ty[i], tz[i]
        xb, yb, zb = tx[b], ty[b], tz[b]
        sxa = sya = sza = sxb = syb = szb = 0.0
        for k in range(ax.size):
            fx, fy, fz = _filament_term(xa, ya, za, ax[k], ay[k], az[k], r0x[k], r0y[k], r0z[k], gam[k], core4[k])
            sxa += fx
            sya += fy
            sza += fz
            fx, fy, fz = _filament_term(xb, yb, zb, ax[k], ay[k], az[k], r0x[k], r0y[k], r0z[k], gam[k], core4[k])
            sxb += fx
            syb += fy
            szb += fz
        ux[i] += sxa
        uy[i] += sya
        uz[i] += sza
        if b > i:
            ux[b] += sxb
            uy[b] += syb
            uz[b] += szb


def _particle_kernel_py(tx, ty, tz, px, py, pz, qx, qy, qz, s2, s25, ux, uy, uz):  # pragma: no cover
    nt = tx.size
    for j in numba.prange((nt + 1) // 2):
        i = 2 * j
        b = min(i + 1, nt - 1)
        xa, ya, za = tx[i], ty[i], tz[i]
        xb, yb, zb = tx[b], ty[b], tz[b]
        sxa = sya = sza = sxb = syb = szb = 0.0
        for k in range(px.size):
            fx, fy, fz = _particle_term(xa, ya, za, px[k], py[k], pz[k], qx[k], qy[k], qz[k], s2[k], s25[k])
            sxa += fx
            sya += fy
            sza += fz
            fx, fy, fz = _particle_term(xb, yb, zb, px[k], py[k], pz[k], qx[k], qy[k], qz[k], s2[k], s25[k])
            sxb += fx
            syb += fy
            szb += fz
        ux[i] += sxa
        uy[i] += sya
        uz[i] += sza
        if b > i:
            ux[b] += sxb
            uy[b] += syb
            uz[b] += szb


def _stretching_kernel_py(tx, ty, tz, ax_, ay_, az_, px, py, pz, qx, qy, qz, s2, s25, s105,
                       ux, uy, uz, wx, wy, wz):  # pragma: no cover
    """Velocity and (alpha_t . grad) u at particle targets with strengths ``a*_``."""
    nt = tx.size
    ns = px.size
    for i in numba.prange(nt):
        x = tx[i]
        y = ty[i]
        z = tz[i]
        at_x = ax_[i]
        at_y = ay_[i]
        at_z = az_[i]
        sx = 0.0
        sy = 0.0
        sz = 0.0
        gx = 0.0
        gy = 0.0
        gz = 0.0
        for k in range(ns):
            rx = x - px[k]
            ry = y - py[k]
            rz = z - pz[k]
            rr = rx * rx + ry * ry + rz * rz
            w = _rsqrt(rr + s2[k])
            inv = w * w
            q = inv * inv * w
            f = (rr + s25[k]) * q
            # f'(s)/s = -(3 s^2 + 21/2 sigma^2) / (s^2 + sigma^2)^(7/2)
            fp = -(3.0 * rr + s105[k]) * q * inv
            cx = qy[k] * rz - qz[k] * ry
            cy = qz[k] * rx - qx[k] * rz
            cz = qx[k] * ry - qy[k] * rx
            sx += f * cx
            sy += f * cy
            sz += f * cz
            ra = rx * at_x + ry * at_y + rz * at_z
            g = fp * ra
            # f (alpha_k x alpha_t) + f'/s (r . alpha_t) (alpha_k x r)
            gx += f * (qy[k] * at_z - qz[k] * at_y) + g * cx
            gy += f * (qz[k] * at_x - qx[k] * at_z) + g * cy
            gz += f * (qx[k] * at_y - qy[k] * at_x) + g * cz
        ux[i] += sx
        uy[i] += sy
        uz[i] += sz
        wx[i] += gx
        wy[i] += gy
        wz[i] += gz


# Below ~PARALLEL_THRESHOLD interactions (~0.5 ms of work) the fork/join of the thread
# pool costs more than it saves: run such calls on one thread.
PARALLEL_THRESHOLD = 200_000
_filament_kernel = numba.njit(parallel=True, fastmath=True, cache=True)(_filament_kernel_py)
_particle_kernel = numba.njit(parallel=True, fastmath=True, cache=True)(_particle_kernel_py)
_stretching_kernel = numba.njit(parallel=True, fastmath=True, cache=True)(_stretching_kernel_py)


def _run(kernel, n_interactions: int, *args) -> None:
    if n_interactions >= PARALLEL_THRESHOLD:
        kernel(*args)
        return
    previous = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        kernel(*args)
    finally:
        numba.set_num_threads(previous)


def _soa(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a = np.asarray(a, dtype=np.float64).reshape(-1, 3)
    return (np.ascontiguousarray(a[:, 0]), np.ascontiguousarray(a[:, 1]), np.ascontiguousarray(a[:, 2]))


def filament_velocity(
    targets: np.ndarray, start: np.ndarray, end: np.ndarray, gamma: np.ndarray, core_radius: np.ndarray | float
) -> np.ndarray:
    """Velocity induced by straight vortex filaments with a Vatistas (n = 2) core.

    Parameters
    ----------
    targets : ndarray (m, 3)
        Evaluation points (m).
    start, end : ndarray (k, 3)
        Filament end points (m); the vorticity points from ``start`` to ``end``.
    gamma : ndarray (k,)
        Circulation (m^2/s), right-handed about ``end - start``.
    core_radius : ndarray (k,) or float
        Vatistas core radius (m); 0 gives the singular line (regularised only
        on the filament axis, where the velocity is set to 0).

    Returns
    -------
    ndarray (m, 3)
        Induced velocity (m/s).
    """
    targets = np.asarray(targets, dtype=float)
    out_shape = targets.shape
    tx, ty, tz = _soa(targets)
    ax, ay, az = _soa(start)
    end = np.asarray(end, dtype=float).reshape(-1, 3)
    r0 = end - np.asarray(start, dtype=float).reshape(-1, 3)
    r0x, r0y, r0z = _soa(r0)
    gam = np.ascontiguousarray(np.asarray(gamma, dtype=float).ravel() / FOUR_PI)
    rc = np.broadcast_to(np.asarray(core_radius, dtype=float), gam.shape)
    # (rc |r0|)^4, at least the smallest normal double: on the axis of a singular (rc = 0) line,
    # and for a zero-length filament, 0 / tiny = 0 rather than 0 / 0
    core4 = np.ascontiguousarray(np.maximum((rc * np.sqrt(np.einsum("ij,ij->i", r0, r0))) ** 4, 1e-300))
    ux = np.zeros(tx.size)
    uy = np.zeros(tx.size)
    uz = np.zeros(tx.size)
    if tx.size and ax.size:
        _run(_filament_kernel, tx.size * ax.size, tx, ty, tz, ax, ay, az, r0x, r0y, r0z, gam, core4, ux, uy, uz)
    return np.stack([ux, uy, uz], axis=-1).reshape(out_shape)


def particle_velocity(targets: np.ndarray, position: np.ndarray, alpha: np.ndarray,
                      sigma: np.ndarray | float) -> np.ndarray:
    """Velocity induced by regularised vortex particles (high-order algebraic kernel).

    Parameters
    ----------
    targets : ndarray (m, 3)
        Evaluation points (m).
    position : ndarray (p, 3)
        Particle positions (m).
    alpha : ndarray (p, 3)
        Particle vector strengths ``integral of vorticity dV`` (m^3/s).
    sigma : ndarray (p,) or float
        Core sizes (m).

    Returns
    -------
    ndarray (m, 3)
        Induced velocity (m/s).
    """
    targets = np.asarray(targets, dtype=float)
    out_shape = targets.shape
    tx, ty, tz = _soa(targets)
    px, py, pz = _soa(position)
    qx, qy, qz = _soa(np.asarray(alpha, dtype=float) / FOUR_PI)
    sg = np.broadcast_to(np.asarray(sigma, dtype=float), px.shape)
    s2 = np.ascontiguousarray(sg * sg)
    ux = np.zeros(tx.size)
    uy = np.zeros(tx.size)
    uz = np.zeros(tx.size)
    if tx.size and px.size:
        _run(_particle_kernel, tx.size * px.size, tx, ty, tz, px, py, pz, qx, qy, qz, s2, 2.5 * s2, ux, uy, uz)
    return np.stack([ux, uy, uz], axis=-1).reshape(out_shape)


def particle_stretching(position: np.ndarray, alpha: np.ndarray, sigma: np.ndarray | float,
                        target_position: np.ndarray | None = None,
                        target_alpha: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Velocity and stretching term ``(alpha_t . grad) u`` induced by particles.

    Parameters
    ----------
    position, alpha, sigma
        The source particles, as in :func:`particle_velocity`.
    target_position, target_alpha : ndarray (m, 3), optional
        Target particles (m, m^3/s); default the sources themselves (the
        self term vanishes: ``r = 0`` gives ``alpha x alpha = 0``).

    Returns
    -------
    velocity : ndarray (m, 3)
        Induced velocity (m/s).
    stretching : ndarray (m, 3)
        ``(alpha_t . grad) u`` at the targets (m^3/s^2).
    """
    if target_position is None:
        target_position, target_alpha = position, alpha
    tx, ty, tz = _soa(target_position)
    atx, aty, atz = _soa(target_alpha)
    px, py, pz = _soa(position)
    qx, qy, qz = _soa(np.asarray(alpha, dtype=float) / FOUR_PI)
    sg = np.broadcast_to(np.asarray(sigma, dtype=float), px.shape)
    s2 = np.ascontiguousarray(sg * sg)
    u = [np.zeros(tx.size) for _ in range(6)]
    if tx.size and px.size:
        _run(_stretching_kernel, tx.size * px.size, tx, ty, tz, atx, aty, atz, px, py, pz, qx, qy, qz,
             s2, 2.5 * s2, 10.5 * s2, *u)
    return np.stack(u[:3], axis=-1), np.stack(u[3:], axis=-1)


def squire_core_radius(age: np.ndarray | float, initial_radius: float, circulation: np.ndarray | float,
                       kinematic_viscosity: float, turbulence_coefficient: float) -> np.ndarray:
    """Viscous core radius grown with vortex age (Squire 1965; Bhagwat & Leishman 2002, eq. 9).

    ``rc(t) = sqrt(rc0^2 + 4 alpha_L delta nu t)`` with ``alpha_L = 1.25643`` and
    the turbulent viscosity ratio ``delta = 1 + a1 |Gamma| / nu``.

    Parameters
    ----------
    age : array_like
        Vortex age (s).
    initial_radius : float
        Core radius at age 0 (m).
    circulation : array_like
        Vortex circulation (m^2/s).
    kinematic_viscosity : float
        nu (m^2/s).
    turbulence_coefficient : float
        Squire's a1 (1).

    Returns
    -------
    ndarray
        Core radius (m).
    """
    delta = 1.0 + turbulence_coefficient * np.abs(circulation) / kinematic_viscosity
    return np.sqrt(initial_radius**2 + 4.0 * OSEEN_ALPHA * delta * kinematic_viscosity * np.asarray(age))


def vatistas_swirl(distance: np.ndarray, circulation: float, core_radius: float) -> np.ndarray:
    """Swirl velocity of a Vatistas n = 2 vortex, ``Gamma/(2 pi) h / sqrt(rc^4 + h^4)`` (m/s)."""
    h = np.asarray(distance, dtype=float)
    return circulation / (2.0 * np.pi) * h / np.sqrt(core_radius**4 + h**4)


@numba.njit(cache=True)
def _influence_kernel(targets, start, end, core, out):  # pragma: no cover
    nt = targets.shape[0]
    ns = start.shape[0]
    for k in range(ns):
        r0x = end[k, 0] - start[k, 0]
        r0y = end[k, 1] - start[k, 1]
        r0z = end[k, 2] - start[k, 2]
        core4 = max((core[k] * core[k] * (r0x * r0x + r0y * r0y + r0z * r0z)) ** 2, 1e-300)
        for i in range(nt):
            out[i, k, 0], out[i, k, 1], out[i, k, 2] = _filament_term(
                targets[i, 0], targets[i, 1], targets[i, 2], start[k, 0], start[k, 1], start[k, 2],
                r0x, r0y, r0z, 1.0 / FOUR_PI, core4)


def filament_influence(targets: np.ndarray, start: np.ndarray, end: np.ndarray,
                       core_radius: np.ndarray | float) -> np.ndarray:
    """Velocity per unit circulation of each filament at each target.

    Parameters
    ----------
    targets : ndarray (m, 3)
        Evaluation points (m).
    start, end : ndarray (k, 3)
        Filament end points (m).
    core_radius : ndarray (k,) or float
        Vatistas core radius (m).

    Returns
    -------
    ndarray (m, k, 3)
        Velocity per unit circulation (1/m).
    """
    targets = np.ascontiguousarray(np.asarray(targets, dtype=float).reshape(-1, 3))
    start = np.ascontiguousarray(np.asarray(start, dtype=float).reshape(-1, 3))
    end = np.ascontiguousarray(np.asarray(end, dtype=float).reshape(-1, 3))
    core = np.ascontiguousarray(np.broadcast_to(np.asarray(core_radius, dtype=float), start.shape[:1]))
    out = np.zeros((targets.shape[0], start.shape[0], 3))
    _influence_kernel(targets, start, end, core, out)
    return out
