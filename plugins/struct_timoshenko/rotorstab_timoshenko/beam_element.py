"""Two-node, 6-dof-per-node Timoshenko beam element with full 6x6 section stiffness.

The element uses the *exact static* (flexibility-based) interpolation of a
uniform beam: the fields inside the element are those of the uniform beam
loaded only at its ends, for any 6x6 section stiffness ``C`` (couplings
included).  This is the generalisation of the "interdependent interpolation"
element (Reddy 1997, Comput. Methods Appl. Mech. Eng. 149, eq. 24) to
anisotropic sections; it is free of shear locking because the shear strain is
never forced to vanish (Friedman & Kosmatka 1993, Comput. Struct. 47).

Local dofs are ``d = [u_a, theta_a, u_b, theta_b]`` (12), element frame
components, node ``a`` at ``x = 0`` and ``b`` at ``x = L``.

Construction: the cantilever clamped at ``a`` and loaded at ``b`` by
``P = [F, M]`` has resultants ``S(x) = [F, M + (L - x) e1 x F]``, strains
``e = C^-1 S``, rotations ``theta = int kappa`` and displacements
``u = int (gamma + theta x e1)``; with the rigid motion of node ``a`` this gives
``N(x)`` with ``[u(x), theta(x)] = N(x) d``.  The stiffness is
``K = H^T F^-1 H`` with the tip flexibility ``F`` and ``H = [-R(L), I]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotorstab import so3

__all__ = ["ElementInterpolation", "element_interpolation", "gauss_legendre"]

_E1 = np.array([1.0, 0.0, 0.0])




_S1 = so3.skew(_E1)


def gauss_legendre(n: int, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre points and weights on ``[0, length]``."""
    xi, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * length * (xi + 1.0), 0.5 * length * w


@dataclass(frozen=True)
class ElementInterpolation:
    """Element stiffness and interpolation at given points (element frame).

    Attributes
    ----------
    length : float
        Element length L (m).
    stiffness : ndarray (12, 12)
        Element stiffness (SI).
    x : ndarray (g,)
        Interpolation points (m from node a).
    shape : ndarray (g, 6, 12)
        ``[u, theta](x) = shape @ d``.
    shape_slope : ndarray (g, 3, 12)
        ``u'(x) = shape_slope @ d`` (1).
    strain : ndarray (g, 6, 12)
        ``e(x) = strain @ d``.
    """

    length: float
    stiffness: np.ndarray
    x: np.ndarray
    shape: np.ndarray
    shape_slope: np.ndarray
    strain: np.ndarray


def _rigid(x: np.ndarray) -> np.ndarray:
    """Fields of the rigid motion of node a at x: u = u_a + theta_a x (x e1)."""
    r = np.zeros((x.size, 6, 6))
    r[:, :3, :3] = np.eye(3)
    r[:, 3:, 3:] = np.eye(3)
    r[:, :3, 3:] = -x[:, None, None] * _S1
    return r


def element_interpolation(section_stiffness: np.ndarray, length: float, x: np.ndarray) -> ElementInterpolation:
    """Exact-static interpolation of a uniform element.

    Parameters
    ----------
    section_stiffness : ndarray (6, 6)
        Section stiffness C in the element frame (SI).
    length : float
        Element length (m).
    x : ndarray
        Points (m from node a) where the interpolation is wanted.
    """
    x = np.atleast_1d(np.asarray(x, dtype=float))
    compliance = np.linalg.inv(section_stiffness)
    s0 = np.zeros((6, 6))
    s0[:3, :3] = np.eye(3)
    s0[3:, 3:] = np.eye(3)
    s0[3:, :3] = length * _S1
    s1 = np.zeros((6, 6))
    s1[3:, :3] = -_S1
    e0 = compliance @ s0  # strain per tip load at x = 0 ...
    e1 = compliance @ s1  # ... and its slope in x
    k0, k1 = e0[3:], e1[3:]
    g0, g1 = e0[:3], e1[:3]

    def fields(xx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        xx = xx[:, None, None]
        theta = k0 * xx + k1 * xx**2 / 2
        # u' = gamma + theta x e1 = gamma - [e1]x theta
        slope = g0 + g1 * xx - _S1 @ theta
        u = g0 * xx + g1 * xx**2 / 2 - _S1 @ (k0 * xx**2 / 2 + k1 * xx**3 / 6)
        phi = np.concatenate([u, theta], axis=1)
        strain = e0 + e1 * xx
        return phi, slope, strain

    phi_tip = fields(np.array([length]))[0][0]
    flex = 0.5 * (phi_tip + phi_tip.T)
    flex_inv = np.linalg.inv(flex)
    r_tip = _rigid(np.array([length]))[0]
    h = np.hstack([-r_tip, np.eye(6)])
    stiffness = h.T @ flex_inv @ h
    stiffness = 0.5 * (stiffness + stiffness.T)

    phi, slope, strain = fields(x)
    rig = _rigid(x)
    pmap = flex_inv @ h  # tip load from the nodal dofs
    shape = phi @ pmap
    shape[:, :, :6] += rig
    rig_slope = np.zeros((x.size, 3, 6))
    rig_slope[:, :, 3:] = -_S1
    shape_slope = slope @ pmap
    shape_slope[:, :, :6] += rig_slope
    return ElementInterpolation(length, stiffness, x, shape, shape_slope, strain @ pmap)
