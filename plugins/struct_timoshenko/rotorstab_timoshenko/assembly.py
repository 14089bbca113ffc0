"""Assembly of one blade: geometry, element matrices, rotating terms, root joint.

Geometry (hub frame of the blade, see :mod:`rotorstab.kinematics`): the root
(pitch bearing) is at ``(e, 0, 0)``, ``e`` the hub radius.  The pitch axis
points along ``a_p = (cos beta_p, 0, sin beta_p)`` (precone ``beta_p``, tip up);
the blade outboard of the bearing is drooped by ``beta_d`` (tip down) and the
whole outboard blade turns with the collective ``theta_0`` about ``a_p``.  The
blade is straight, so every element shares the axis ``e1``; the section frame
of an element is turned by ``theta_0`` and the built-in twist at its middle.
An aerodynamic station at radius ``r`` is at arc length ``s = r - e`` along
the blade axis.

Global dofs: 6 per node ``[u_x, u_y, u_z, theta_x, theta_y, theta_z]`` in hub
components, nodes 0 (root) .. n_el (tip).  The root node's dofs are replaced
by the joint rotations (:mod:`.root_joint`), so the reduced vector is
``[joint dofs, node 1 dofs, ..., node n_el dofs]``; ``expand`` maps it back.

Matrices are kept split by their dependence on the rotor speed ``Omega``:
``K(Omega) = K_e + K_joint + Omega^2 (K_G + K_s + K_r)``,
``G(Omega) = Omega G_1`` (Coriolis), with the centrifugal tension of ``K_G``
(geometric stiffness ``int T u'^T P_perp u' dx``, Bathe 1996, Finite Element
Procedures, eq. 6.59) integrated exactly along the span.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from threadpoolctl import threadpool_limits

from rotorstab import so3
from rotorstab.rotor import Rotor
from rotorstab.section_frame import undeformed_sections

from .beam_element import element_interpolation, gauss_legendre
from .root_joint import RootJoint, root_joint
from .rotating import mass_points, rotating_terms
from .section import section_properties

__all__ = ["BladeModel"]

_N_GAUSS = 5  # exact for the degree-6 mass integrand of the cubic fields (+ smooth tables)
#: the rotating inertia matrices accumulated over the blade (rotating_terms)
_INERTIA_TERMS = ("mass", "coriolis", "spin", "rotation")


def _block(r: np.ndarray, n: int) -> np.ndarray:
    return np.kron(np.eye(n), r)


def _hat_weights(nodes: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Weights (n_nodes, n_x) of piecewise-linear interpolation, constant beyond the ends."""
    w = np.zeros((nodes.size, x.size))
    if nodes.size == 1:
        w[0] = 1.0
        return w
    xc = np.clip(x, nodes[0], nodes[-1])
    i = np.clip(np.searchsorted(nodes, xc, side="right") - 1, 0, nodes.size - 2)
    t = (xc - nodes[i]) / (nodes[i + 1] - nodes[i])
    cols = np.arange(x.size)
    w[i, cols] += 1.0 - t
    w[i + 1, cols] += t
    return w


@dataclass
class BladeModel:
    """Finite-element model of one blade at a collective pitch.

    Parameters
    ----------
    rotor : Rotor
        The rotor (SI); its ``structure`` block holds the section tables.
    collective : float
        Collective pitch at the bearing (rad).
    n_elements : int
        Number of beam elements (uniform mesh) if the rotor file gives none.
    """

    rotor: Rotor
    collective: float = 0.0
    n_elements: int = 20
    nodes_s: np.ndarray = field(init=False)
    joint: RootJoint = field(init=False)

    def __post_init__(self) -> None:
        st = self.rotor.structure
        n_el = int(st.get("elements", self.n_elements))
        self.n_elements = n_el
        rotor = self.rotor
        length = rotor.blade_length
        if "element_edges" in st:
            edges = np.asarray(st["element_edges"], dtype=float)  # r/R of the nodes
            self.nodes_s = edges * rotor.radius - rotor.hub_radius
            self.n_elements = n_el = self.nodes_s.size - 1
        else:
            self.nodes_s = np.linspace(0.0, length, n_el + 1)
        # The undeformed geometry is the core's (rotorstab.section_frame), shared with the aerodynamics.
        root_section = undeformed_sections(rotor, self.collective, np.array([rotor.hub_radius]))
        self.pitch_axis = root_section.pitch_axis
        self.axis = root_section.blade_axis
        self.base_frame = root_section.base  # columns e1, e2, e3 at zero twist
        self.root = root_section.position[0]
        self.n_dof_full = 6 * (n_el + 1)
        with threadpool_limits(1):  # small dense matrices: BLAS threading only costs here
            self._build()

    # -- geometry --------------------------------------------------------------
    def position(self, s: np.ndarray) -> np.ndarray:
        """Undeformed reference-axis position at arc length ``s`` (m), hub frame."""
        s = np.asarray(s, dtype=float)
        return self.root + s[..., None] * self.axis

    def section_frame(self, s: float) -> np.ndarray:
        """Pitched and twisted section frame ``E0`` at arc length ``s`` (columns e1, e2, e3)."""
        return undeformed_sections(self.rotor, self.collective, np.array([self.rotor.hub_radius + s])).axes[0]

    # -- assembly --------------------------------------------------------------
    def _build(self) -> None:
        """Elastic and geometric stiffness, rotating inertia, point masses; then the root joint's reduction."""
        ndof = self.n_dof_full
        self.frames = []
        self.elements = []
        self.local_stiffness = []
        gauss = self._gauss_points()
        k_el, kg, shape_glob = self._element_stiffness(gauss)
        acc = {k: np.zeros((ndof, ndof)) for k in _INERTIA_TERMS}
        fc = np.zeros(ndof)
        self._add_inertia(gauss, shape_glob, acc, fc)
        self._add_point_masses(acc, fc)
        self.k_elastic = 0.5 * (k_el + k_el.T)
        self.m_full = 0.5 * (acc["mass"] + acc["mass"].T)
        self.g1_full = 0.5 * (acc["coriolis"] - acc["coriolis"].T)
        self.kg_full = 0.5 * (kg + kg.T)
        self.ks_full = 0.5 * (acc["spin"] + acc["spin"].T) + 0.5 * (acc["rotation"] + acc["rotation"].T)
        self.k2_full = self.kg_full + self.ks_full
        self.fc_full = fc
        self._reduce_at_root_joint(fc)

    def _gauss_points(self) -> dict[str, np.ndarray]:
        """Element starts and lengths (m), Gauss points and weights (m) from node a, frames and section properties.

        One vectorised table look-up for all element midpoints and Gauss points.
        """
        rotor = self.rotor
        s_a_all = self.nodes_s[:-1]
        lengths = np.diff(self.nodes_s)
        xi, wi = gauss_legendre(_N_GAUSS, 1.0)
        xg_all = lengths[:, None] * xi[None, :]  # (e, g) from node a
        wg_all = lengths[:, None] * wi[None, :]
        r_mid = rotor.hub_radius + s_a_all + 0.5 * lengths
        r_gauss = rotor.hub_radius + s_a_all[:, None] + xg_all
        return {"s_a": s_a_all, "length": lengths, "x": xg_all, "w": wg_all,
                "props_mid": section_properties(rotor.structure, rotor.radius, r_mid),
                "props": section_properties(rotor.structure, rotor.radius, r_gauss.ravel()),
                # element frames at their middles
                "frames": undeformed_sections(rotor, self.collective, r_mid).axes}

    def _element_stiffness(self, gauss: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Elastic stiffness, geometric stiffness of the centrifugal tension (per Omega^2), element shapes.

        Also keeps each element's frame, (start, length, stiffness) and local stiffness matrix.
        """
        n_el, ndof = self.n_elements, self.n_dof_full
        k_el = np.zeros((ndof, ndof))
        kg = np.zeros((ndof, ndof))
        tension = self._tension_per_omega2()
        s_a_all, lengths, xg_all, wg_all = gauss["s_a"], gauss["length"], gauss["x"], gauss["w"]
        props_mid, frames = gauss["props_mid"], gauss["frames"]
        shape_glob = np.empty((n_el, _N_GAUSS, 6, 12))
        for e in range(n_el):
            s_a, length, frame = s_a_all[e], lengths[e], frames[e]
            self.frames.append(frame)
            interp = element_interpolation(props_mid.stiffness[e], length, xg_all[e])
            self.elements.append((s_a, length, props_mid.stiffness[e]))
            self.local_stiffness.append(interp.stiffness)
            t12 = _block(frame, 4)
            dofs = slice(6 * e, 6 * e + 12)
            k_el[dofs, dofs] += t12 @ interp.stiffness @ t12.T
            # geometric stiffness of the centrifugal tension (per Omega^2)
            slope = interp.shape_slope @ t12.T  # u' (element frame components) per global dof
            tg = np.interp(s_a + xg_all[e], *tension)
            perp = slope[:, 1:, :]
            kg[dofs, dofs] += np.einsum("g,gin,gim->nm", wg_all[e] * tg, perp, perp)
            shape_glob[e] = _block(frame, 2) @ interp.shape @ t12.T
        return k_el, kg, shape_glob

    def _add_inertia(self, gauss: dict, shape_glob: np.ndarray, acc: dict[str, np.ndarray], fc: np.ndarray) -> None:
        """Add the rotating inertia terms of the distributed mass, at the Gauss points of all elements, hub frame."""
        n_el = self.n_elements
        props, wg_all, xg_all = gauss["props"], gauss["w"], gauss["x"]
        fr = np.repeat(gauss["frames"], _N_GAUSS, axis=0)  # (e g, 3, 3)
        off = np.einsum("kij,kj->ki", fr, props.mass_offset)
        sec = fr @ props.second_moment @ np.swapaxes(fr, 1, 2)
        w = wg_all.ravel()
        pm, po = mass_points(props.mass * w, off, sec * w[:, None, None])
        pos = self.position(gauss["s_a"][:, None] + xg_all)
        terms = rotating_terms(pm.reshape(n_el, _N_GAUSS, -1), po.reshape(n_el, _N_GAUSS, -1, 3),
                               pos, shape_glob)
        for e in range(n_el):
            dofs = slice(6 * e, 6 * e + 12)
            for k in _INERTIA_TERMS:
                acc[k][dofs, dofs] += terms[k][e]
            fc[dofs] += terms["centrifugal"][e]

    def _add_point_masses(self, acc: dict[str, np.ndarray], fc: np.ndarray) -> None:
        """Add the rotating inertia terms of the rotor's point masses (offsets in the section frame)."""
        rotor = self.rotor
        for pmass in rotor.structure.get("point_masses", []) or []:
            s = float(pmass["r"]) - rotor.hub_radius
            shape, _ = self.interpolation_at(np.array([s]))
            frame = self.section_frame(s)
            off = frame @ np.array([0.0, pmass.get("offset_chordwise", 0.0), pmass.get("offset_normal", 0.0)])
            terms = rotating_terms(np.array([[float(pmass["mass"])]]), off[None, None, :],
                                   self.position(np.array([s])), shape)
            for k in _INERTIA_TERMS:
                acc[k] += terms[k]
            fc += terms["centrifugal"]

    def _reduce_at_root_joint(self, fc: np.ndarray) -> None:
        """The root joint's dofs replace the root node's: the reduced matrices and centrifugal force."""
        ndof = self.n_dof_full
        self.joint = root_joint(self.rotor.structure.get("root_joint"), self.pitch_axis, self.section_frame(0.0))
        nj = len(self.joint.names)
        self.n_joint = nj
        t = np.zeros((ndof, nj + ndof - 6))
        t[:6, :nj] = self.joint.root_map
        t[6:, nj:] = np.eye(ndof - 6)
        self.expand = t
        kj = np.zeros((nj + ndof - 6,) * 2)
        cj = np.zeros_like(kj)
        kj[:nj, :nj] = np.diag(self.joint.stiffness)
        cj[:nj, :nj] = np.diag(self.joint.damping)
        self.k_joint, self.c_joint = kj, cj
        self.mass = self.reduce(self.m_full)
        self.stiffness_elastic = self.reduce(self.k_elastic) + kj
        self.stiffness_omega2 = self.reduce(self.k2_full)
        self.coriolis_omega = self.reduce(self.g1_full)
        self.centrifugal_omega2 = t.T @ fc
        self.n_dof = t.shape[1]

    def root_map_at(self, phi: np.ndarray) -> np.ndarray:
        """Root node ``[u, spin]`` per joint dof about the joint angles ``phi``, shape (6, n_joint).

        The root turns by ``exp([w]x)``, ``w = sum_j phi_j a_j`` (the springs act
        on the rotation-vector components ``phi_j``), so a change ``d phi_j`` spins
        it by ``J(w) a_j d phi_j`` with ``J`` the left Jacobian of SO(3)
        (:mod:`rotorstab.so3`): ``a_j + (w x a_j) / 2 + ...``; about the
        undeformed root this is ``a_j`` (:attr:`RootJoint.root_map`).
        """
        m = np.zeros((6, self.n_joint))
        if self.n_joint:
            axes = self.joint.axes
            m[3:] = so3.left_jacobian(axes.T @ np.asarray(phi, dtype=float)) @ axes.T
        return m

    def expand_at(self, phi: np.ndarray) -> np.ndarray:
        """``expand`` with the root block :meth:`root_map_at` ``(phi)``: reduced dofs about a deformed root."""
        t = self.expand.copy()
        t[:6, : self.n_joint] = self.root_map_at(phi)
        return t

    def reduce(self, a: np.ndarray, root_map: np.ndarray | None = None) -> np.ndarray:
        """``T^T A T`` for the root-joint reduction ``T = expand`` (by blocks: T is sparse).

        ``root_map`` replaces the root block of ``T`` (see :meth:`root_map_at`).
        """
        r = self.joint.root_map if root_map is None else root_map
        nj = self.n_joint
        out = np.empty((nj + a.shape[0] - 6,) * 2)
        out[:nj, :nj] = r.T @ a[:6, :6] @ r
        out[:nj, nj:] = r.T @ a[:6, 6:]
        out[nj:, :nj] = a[6:, :6] @ r
        out[nj:, nj:] = a[6:, 6:]
        return out

    def _tension_per_omega2(self) -> tuple[np.ndarray, np.ndarray]:
        """Centrifugal tension T(s)/Omega^2 along the blade (kg m), exact outboard integral."""
        rotor, st = self.rotor, self.rotor.structure
        s = np.linspace(0.0, rotor.blade_length, 4001)
        props = section_properties(st, rotor.radius, rotor.hub_radius + s)
        off = props.mass_offset @ self.base_frame.T  # twist of the c.g. offset is second order here
        pos = self.position(s) + off
        f = props.mass * (pos[:, :2] @ self.axis[:2])  # e1 . P (r0 + rho_c) per unit mass
        seg = 0.5 * (f[1:] + f[:-1]) * np.diff(s)
        t = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
        for pmass in st.get("point_masses", []) or []:
            sp = float(pmass["r"]) - rotor.hub_radius
            ppos = self.position(np.array([sp]))[0]
            t = t + np.where(s <= sp, float(pmass["mass"]) * (ppos[:2] @ self.axis[:2]), 0.0)
        return s, t

    # -- interpolation ---------------------------------------------------------
    def interpolation_at(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Section ``[u, theta]`` (hub frame) per *full* dof at arc lengths ``s``.

        Returns
        -------
        shape : ndarray (n, 6, n_dof_full)
        element : ndarray (n,) of int
        """
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.nodes_s[-1])
        elem = np.clip(np.searchsorted(self.nodes_s, s, side="right") - 1, 0, self.n_elements - 1)
        out = np.zeros((s.size, 6, self.n_dof_full))
        for i, (si, e) in enumerate(zip(s, elem, strict=True)):
            s_a, length, stiff = self.elements[e]
            frame = self.frames[e]
            interp = element_interpolation(stiff, length, np.array([si - s_a]))
            t12 = _block(frame, 4)
            out[i, :, 6 * e: 6 * e + 12] = _block(frame, 2) @ interp.shape[0] @ t12.T
        return out, elem

    def station_shapes(self, s: np.ndarray, expand: np.ndarray | None = None) -> np.ndarray:
        """Station ``[u, theta]`` per reduced dof, shape (n_station, 6, n_dof).

        ``expand`` replaces :attr:`expand` (e.g. :meth:`expand_at` about a deflected root).
        """
        shape, _ = self.interpolation_at(s)
        return shape @ (self.expand if expand is None else expand)

    def load_projection(self, s_stations: np.ndarray, s_start: float = 0.0) -> np.ndarray:
        """Consistent nodal loads per unit station load, *full* dofs, shape (n_dof_full, n_station, 6).

        The section loads per unit span are interpolated linearly between the
        stations and held constant from ``s_start`` to the first station and
        from the last station to the tip; the virtual work
        ``int N^T [f, m] ds`` is integrated with Gauss points per element.
        """
        s_st = np.asarray(s_stations, dtype=float)
        n_st = s_st.size
        proj = np.zeros((self.n_dof_full, n_st, 6))
        for e in range(self.n_elements):
            s_a, length, stiff = self.elements[e]
            lo, hi = max(s_a, s_start), s_a + length
            if hi <= lo:
                continue
            # split the element at the stations so the integrand is smooth per piece
            cuts = np.unique(np.concatenate([[lo, hi], s_st[(s_st > lo) & (s_st < hi)]]))
            frame = self.frames[e]
            t12 = _block(frame, 4)
            for c0, c1 in zip(cuts[:-1], cuts[1:], strict=True):
                xg, wg = gauss_legendre(4, c1 - c0)
                sg = c0 + xg
                interp = element_interpolation(stiff, length, sg - s_a)
                shape = _block(frame, 2) @ interp.shape @ t12.T  # (g, 6, 12)
                weights = _hat_weights(s_st, sg)
                # (12, station, 6): sum_g w_g N_g^T[:, c] * weight_j(s_g)
                proj[6 * e: 6 * e + 12] += np.einsum("g,gcn,jg->njc", wg, shape, weights)
        return proj

    # -- operators at a rotor speed --------------------------------------------
    def matrices(self, rotor_speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reduced ``M, G, K`` at ``rotor_speed`` (rad/s); G is the Coriolis matrix only."""
        om = float(rotor_speed)
        return self.mass, om * self.coriolis_omega, self.stiffness_elastic + om**2 * self.stiffness_omega2

    def section_axes_at_nodes(self) -> np.ndarray:
        """Section frame per node (n_node, 3, 3); the outboard element's frame, the last for the tip."""
        frames = list(self.frames) + [self.frames[-1]]
        return np.array(frames)


