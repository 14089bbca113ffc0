"""Rotating-frame inertia of a beam section represented by equivalent mass points.

A section slice (mass ``m`` per length, first moment ``m rho_c`` and second
moment ``int rho rho^T dm`` about the reference axis) is replaced by six
points ``rho_c +- sqrt(3) sigma_k v_k`` (``sigma_k^2, v_k`` the eigenpairs of
the covariance about the c.g.) each of mass ``m/6``: they reproduce the mass,
its first and its second moments exactly, so every term below is exact for the
continuous section.

A point at ``r_p = r_0 + rho + u + theta x rho + 1/2 theta x (theta x rho)``
(second-order rotation kept for the centrifugal potential) in a frame turning
with ``Omega = Omega e_z`` has the kinetic energy
``1/2 |r_p' + Omega x r_p|^2 dm`` (Meirovitch 1970, Methods of Analytical
Dynamics, eq. 4.121).  Its quadratic part gives

* mass ``L^T L dm``;
* Coriolis (gyroscopic) ``G = L^T 2 W L dm`` with ``W = [Omega]x`` (skew);
* spin softening ``K_s = L^T W W L dm`` (negative semi-definite);
* the second-order rotation term of the centrifugal potential
  ``K_r = (c . rho) I - sym(c rho^T)`` on the rotations, ``c = Omega^2 P (r_0 + rho)``
  with ``P = diag(1, 1, 0)``; for a chordwise mass distribution this is the
  propeller (tennis-racquet) moment ``Omega^2 int y^2 dm`` on the twist
  (Bielawa 2006, Rotary Wing Structural Dynamics and Aeroelasticity, eq. 6.51);
* the centrifugal load ``F_c = L^T c dm``,

where ``L = [I, -[rho]x]`` maps ``[u, theta]`` to the point displacement.
All terms are returned per unit ``Omega`` (G) or ``Omega^2`` (the others).
"""

from __future__ import annotations

import numpy as np

from rotorstab import so3

__all__ = ["mass_points", "rotating_terms"]

_P = np.diag([1.0, 1.0, 0.0])
_WZ = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # [e_z]x




def mass_points(mass: np.ndarray, offset: np.ndarray, second: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Six equivalent mass points per section.

    Parameters
    ----------
    mass : ndarray (g,)
        Mass (kg, or kg/m times a quadrature weight).
    offset : ndarray (g, 3)
        Centre of mass offset from the reference axis (m), any frame.
    second : ndarray (g, 3, 3)
        ``int rho rho^T dm`` in the same frame and scaling as ``mass`` (kg m^2).

    Returns
    -------
    point_mass : ndarray (g, 6)
    point_offset : ndarray (g, 6, 3)
    """
    g = mass.size
    safe = np.where(mass > 0, mass, 1.0)
    cov = second / safe[:, None, None] - offset[:, :, None] * offset[:, None, :]
    w, v = np.linalg.eigh(0.5 * (cov + np.swapaxes(cov, 1, 2)))
    w = np.clip(w, 0.0, None)
    step = np.sqrt(3.0 * w)[:, None, :] * v  # columns: sqrt(3 sigma^2) v_k
    pts = np.empty((g, 6, 3))
    for k in range(3):
        pts[:, 2 * k] = offset + step[:, :, k]
        pts[:, 2 * k + 1] = offset - step[:, :, k]
    return np.repeat(mass[:, None] / 6.0, 6, axis=1), pts


def rotating_terms(
    point_mass: np.ndarray, point_offset: np.ndarray, position: np.ndarray, shape: np.ndarray
) -> dict[str, np.ndarray]:
    """Mass, Coriolis, spin-softening, rotation and centrifugal-load terms.

    Parameters
    ----------
    point_mass : ndarray ([e,] g, p)
        Point masses (kg); an optional leading element axis ``e`` batches elements.
    point_offset : ndarray ([e,] g, p, 3)
        Point offsets from the reference axis, hub frame (m).
    position : ndarray ([e,] g, 3)
        Undeformed position of the reference axis at the points, hub frame (m).
    shape : ndarray ([e,] g, 6, n)
        ``[u, theta]`` at the sections per dof, hub frame.

    Returns
    -------
    dict
        ``mass`` ([e,] n, n; kg), ``coriolis`` (per Omega; kg/s per rad/s),
        ``spin`` and ``rotation`` (per Omega^2; kg), ``centrifugal`` (n; per
        Omega^2, kg m).
    """
    batched = shape.ndim == 4
    if not batched:  # add an element axis
        point_mass, point_offset = point_mass[None], point_offset[None]
        position, shape = position[None], shape[None]
    nu = shape[:, :, :3]
    nt = shape[:, :, 3:]
    # point displacement maps L_p N = N_u - [rho]x N_theta: (e, g, p, 3, n)
    lp = nu[:, :, None] - so3.skew(point_offset) @ nt[:, :, None]
    mlp = point_mass[..., None, None] * lp
    mass = np.einsum("egpin,egpim->enm", mlp, lp)
    cor = np.einsum("egpin,egpim->enm", mlp, np.einsum("ij,egpjm->egpim", 2.0 * _WZ, lp))
    spin = np.einsum("egpin,egpim->enm", mlp, np.einsum("ij,egpjm->egpim", _WZ @ _WZ, lp))
    c = (position[:, :, None, :] + point_offset) @ _P  # centrifugal acceleration per Omega^2
    cdotr = np.einsum("egpi,egpi->egp", c, point_offset)
    outer = c[..., :, None] * point_offset[..., None, :]
    kp = cdotr[..., None, None] * np.eye(3) - 0.5 * (outer + np.swapaxes(outer, -1, -2))
    kg = np.einsum("egp,egpij->egij", point_mass, kp)
    rot = np.einsum("egin,egij,egjm->enm", nt, kg, nt)
    fc = np.einsum("egpin,egpi->en", mlp, c)
    out = {"mass": mass, "coriolis": cor, "spin": spin, "rotation": rot, "centrifugal": fc}
    return out if batched else {k: v[0] for k, v in out.items()}
