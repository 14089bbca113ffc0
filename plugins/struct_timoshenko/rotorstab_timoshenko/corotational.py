"""Co-rotational large-deflection statics of the blade, and its tangent stiffness.

Each element carries a frame that follows its rigid motion (Crisfield 1990,
Comput. Methods Appl. Mech. Eng. 81, 131-150; Battini & Pacoste 2002, CMAME
191, 1755-1789): the frame's first axis is the current chord ``x_b - x_a`` and
its orientation is the mean of the two nodal rotations, turned minimally onto
the chord.  Measured in that frame the element only stretches by
``l - L0`` and its nodes turn by the small *local* rotations
``theta_a = log(E^T R_a E_0)``, ``theta_b = log(E^T R_b E_0)``; the strain
energy is that of the linear exact-static Timoshenko element
(:mod:`.beam_element`), ``U = 1/2 d^T K d``.  Large displacements and
rotations come only from the frame, so a few dozen linear elements capture
e.g. the elastica.

Nodal variables: positions ``x_i`` and rotation matrices ``R_i``; variations
are translations and *spatial* spins ``R -> exp([dw]x) R``.  The deformation
map ``d(x_a, x_b, R_a, R_b)`` (7 numbers) is differentiated numerically, its
Jacobian ``B`` by central differences and its second derivatives by
four-point differences, which gives the internal force ``B^T K d`` and the
consistent tangent ``B^T K B + sum_k (K d)_k d2 d_k`` (material + geometric
stiffness) with the element stiffness applied analytically, to ~1e-8
relative accuracy.

Centrifugal forces are applied through the rotating-frame potential of
:mod:`.rotating`, exact in the translations and to second order in the
section rotations; aerodynamic loads have fixed hub-frame directions.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from threadpoolctl import threadpool_limits

from rotorstab import so3

__all__ = ["exp_so3", "log_so3", "CorotationalBlade", "EquilibriumError", "StaticState"]

_IDX7 = [3, 4, 5, 6, 9, 10, 11]  # local dofs theta_a (3), u_b,x, theta_b (3)


class EquilibriumError(RuntimeError):
    """The Newton iteration of the static equilibrium did not converge."""


#: The rotation exponential and logarithm are the core's (one definition with the section frame).
exp_so3 = so3.exp
log_so3 = so3.log


def _align(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest rotation turning unit vectors ``a`` onto ``b`` (not opposite), batched."""
    v = np.cross(a, b)
    c = np.sum(a * b, axis=-1)[..., None, None]
    k = so3.skew(v)
    return np.eye(3) + k + (k @ k) / (1.0 + c)


class StaticState:
    """Nodal positions ``x`` (n_node, 3), rotations ``R`` (n_node, 3, 3) and joint angles ``phi``."""

    def __init__(self, x: np.ndarray, rot: np.ndarray, phi: np.ndarray) -> None:
        self.x, self.rot, self.phi = x, rot, phi

    def copy(self) -> StaticState:
        return StaticState(self.x.copy(), self.rot.copy(), self.phi.copy())

    def full_vector(self, x0: np.ndarray) -> np.ndarray:
        """Total displacement ``[u, log R]`` per node, flattened (full dof layout)."""
        return np.hstack([self.x - x0, log_so3(self.rot)]).ravel()


class CorotationalBlade:
    """Co-rotational statics of a :class:`~rotorstab_timoshenko.assembly.BladeModel`."""

    def __init__(self, model) -> None:
        self.model = model
        n_node = model.n_elements + 1
        self.x0 = model.position(model.nodes_s)
        self.frames0 = np.array(model.frames)  # (n_el, 3, 3)
        self.length0 = np.array([length for _, length, _ in model.elements])
        self.k7 = np.array([k[np.ix_(_IDX7, _IDX7)] for k in model.local_stiffness])
        self.n_node = n_node

    # -- element kinematics ------------------------------------------------------
    def _deformation(self, xa, xb, ra, rb, frame0, length0, with_frame=False):
        chord = xb - xa
        length = np.linalg.norm(chord, axis=-1)
        e1 = chord / length[..., None]
        rel = np.swapaxes(ra, -1, -2) @ rb
        rm = ra @ exp_so3(0.5 * log_so3(rel))
        f = rm @ frame0
        e = _align(f[..., :, 0], e1) @ f
        et = np.swapaxes(e, -1, -2)
        tha = log_so3(et @ ra @ frame0)
        thb = log_so3(et @ rb @ frame0)
        d = np.concatenate([tha, (length - length0)[..., None], thb], axis=-1)
        return (d, e) if with_frame else d

    def element_frames(self, state: StaticState) -> tuple[np.ndarray, np.ndarray]:
        """Local deformations (n_el, 7) and co-rotated element frames (n_el, 3, 3)."""
        return self._deformation(state.x[:-1], state.x[1:], state.rot[:-1], state.rot[1:], self.frames0,
                                 self.length0, with_frame=True)

    def element_forces(self, state: StaticState, tangent: bool = True):
        """Internal forces (n_el, 12) and tangents (n_el, 12, 12), global spatial variations.

        Element dof order: ``[dx_a, dw_a, dx_b, dw_b]`` (translations m, spins rad).
        """
        n_el = self.n_node - 1
        xa, xb = state.x[:-1], state.x[1:]
        ra, rb = state.rot[:-1], state.rot[1:]
        scale = np.concatenate([np.repeat(self.length0[:, None], 3, 1), np.ones((n_el, 3)),
                                np.repeat(self.length0[:, None], 3, 1), np.ones((n_el, 3))], axis=1)

        def perturbed(deltas):  # deltas (p, n_el, 12) physical increments
            dxa, dwa, dxb, dwb = deltas[..., 0:3], deltas[..., 3:6], deltas[..., 6:9], deltas[..., 9:12]
            return self._deformation(xa + dxa, xb + dxb, exp_so3(dwa) @ ra, exp_so3(dwb) @ rb,
                                     self.frames0, self.length0)

        eye = np.eye(12)
        h1 = 1e-5
        plus_minus = np.concatenate([eye, -eye])[:, None, :] * h1 * scale[None]
        dd = perturbed(plus_minus)  # (24, n_el, 7)
        jac = (dd[:12] - dd[12:]) / (2 * h1 * scale.T[:, :, None])  # (12, n_el, 7)
        jac = np.transpose(jac, (1, 2, 0))  # (n_el, 7, 12)
        d0 = perturbed(np.zeros((1, n_el, 12)))[0]
        s = np.einsum("eij,ej->ei", self.k7, d0)  # local resultants K d
        force = np.einsum("eki,ek->ei", jac, s)
        if not tangent:
            return force, None, d0
        h2 = 1e-4
        i_idx, j_idx = np.triu_indices(12)
        pairs = []
        for si, sj in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
            pairs.append(si * eye[i_idx] + sj * eye[j_idx])
        deltas = np.concatenate(pairs)[:, None, :] * h2 * scale[None]
        vals = perturbed(deltas).reshape(4, i_idx.size, n_el, 7)
        second = (vals[0] - vals[1] - vals[2] + vals[3]) / (4 * h2**2)  # (pairs, n_el, 7), scaled units
        hess = np.zeros((n_el, 7, 12, 12))
        second = np.transpose(second, (1, 2, 0))
        hess[:, :, i_idx, j_idx] = second
        hess[:, :, j_idx, i_idx] = second
        hess /= (scale[:, None, :, None] * scale[:, None, None, :])
        # the diagonal (i == j) used 2h steps: [d(2h) - 2 d0 + d(-2h)] / (4h^2) is the same formula
        k_mat = np.einsum("eki,ekl,elj->eij", jac, self.k7, jac)
        k_geo = np.einsum("ek,ekij->eij", s, hess)
        return force, k_mat + k_geo, d0

    # -- assembly ----------------------------------------------------------------
    def assemble(self, state: StaticState, tangent: bool = True):
        """Global internal force (full dofs) and tangent."""
        force, kt, _ = self.element_forces(state, tangent)
        n = 6 * self.n_node
        f = np.zeros(n)
        k = np.zeros((n, n)) if tangent else None
        for e in range(self.n_node - 1):
            sl = slice(6 * e, 6 * e + 12)
            f[sl] += force[e]
            if tangent:
                k[sl, sl] += kt[e]
        return f, (0.5 * (k + k.T) if tangent else None)

    def initial_state(self) -> StaticState:
        return StaticState(self.x0.copy(), np.repeat(np.eye(3)[None], self.n_node, 0), np.zeros(self.model.n_joint))

    def predictor(self, rotor_speed: float, external: np.ndarray) -> StaticState:
        """Start from the linear rotating solution ``K(Omega) q = Omega^2 F_c + F``.

        The linear stiffness carries the centrifugal tension (geometric
        stiffness), which the co-rotational tangent of the unstressed blade
        lacks: without it a blade on a free flap hinge has no stiffness at all
        in the first Newton step.
        """
        m = self.model
        _, _, k_lin = m.matrices(rotor_speed)
        try:
            q = np.linalg.solve(k_lin, m.expand.T @ external + rotor_speed**2 * m.centrifugal_omega2)
        except np.linalg.LinAlgError:
            return self.initial_state()
        full = (m.expand @ q).reshape(-1, 6)
        length = m.rotor.blade_length
        if not np.all(np.isfinite(full)) or np.abs(full[:, :3]).max() > 0.5 * length or np.abs(full[:, 3:]).max() > 0.5:
            return self.initial_state()  # the linear solution is far outside its validity
        st = StaticState(self.x0 + full[:, :3], exp_so3(full[:, 3:]), q[: m.n_joint].copy())
        return st

    def _set_root(self, state: StaticState) -> None:
        axes = self.model.joint.axes
        w = axes.T @ state.phi if axes.size else np.zeros(3)
        state.x[0] = self.x0[0]
        state.rot[0] = exp_so3(w)

    def residual(self, state: StaticState, rotor_speed: float, external: np.ndarray, tangent: bool = True):
        """Reduced residual and tangent: internal + centrifugal - external (+ joint springs).

        The joint dofs are the rotation-vector components ``phi_j`` of the root
        (``exp([sum phi_j a_j]x)``), so their generalised forces are the root
        moment on the spins ``J(w) a_j`` (:meth:`BladeModel.root_map_at`), and
        the tangent has the extra term ``M_root . d(J(w) a_j)/d phi_k`` of
        those spins turning with the root.
        """
        m = self.model
        nj = m.n_joint
        f_int, k_int = self.assemble(state, tangent)
        q = state.full_vector(self.x0)
        om2 = rotor_speed**2
        f_full = f_int + om2 * (m.ks_full @ q) - om2 * m.fc_full - external
        root_map = m.root_map_at(state.phi)
        r = np.concatenate([root_map.T @ f_full[:6], f_full[6:]])
        r[:nj] += m.joint.stiffness * state.phi
        kt = None
        if tangent:
            kt = m.reduce(k_int + om2 * m.ks_full, root_map) + m.k_joint
            h = 1e-6
            for k in range(nj):
                step = np.zeros(nj)
                step[k] = h
                d_map = (m.root_map_at(state.phi + step) - m.root_map_at(state.phi - step)) / (2.0 * h)
                kt[:nj, k] += d_map.T @ f_full[:6]
        return r, kt, f_full

    def solve(self, rotor_speed: float, external: np.ndarray, tolerance: float = 1e-9,
              max_iterations: int = 60, state: StaticState | None = None) -> tuple[StaticState, np.ndarray, np.ndarray]:
        """Newton iteration with load stepping when a full step fails.

        Parameters
        ----------
        rotor_speed : float
            Omega (rad/s).
        external : ndarray (n_dof_full,)
            Consistent external nodal loads (N, N m), hub frame.
        tolerance : float
            Convergence on the increment norm relative to the displacement scale
            and on the residual relative to the load scale.

        Returns
        -------
        state, tangent (reduced), full residual (reactions at the root node)

        Raises
        ------
        EquilibriumError
            If the iteration does not converge with 64 load steps.
        """
        m = self.model
        with threadpool_limits(1):
            base = self.predictor(rotor_speed, external) if state is None else state.copy()
            self._set_root(base)
            load_scale = max(np.abs(external).max(), rotor_speed**2 * np.abs(m.fc_full).max(), 1e-12)
            steps = 1
            while steps <= 64:
                st = base.copy()
                ok = True
                for k in range(1, steps + 1):
                    lam = k / steps
                    ok = self._newton(st, rotor_speed, lam, external, tolerance, max_iterations, load_scale)
                    if not ok:
                        break
                if ok:
                    r, kt, f_full = self.residual(st, rotor_speed * np.sqrt(1.0), external)
                    return st, kt, f_full
                steps *= 4
        raise EquilibriumError(
            f"static equilibrium did not converge (Omega = {rotor_speed:.4g} rad/s, max load "
            f"{np.abs(external).max():.4g}) in {max_iterations} Newton iterations with up to 64 load steps; "
            "the loads may exceed what the blade carries (buckling) or the tolerance may be too tight")

    def _newton(self, st, rotor_speed, lam, external, tolerance, max_iterations, load_scale) -> bool:
        m = self.model
        length = m.rotor.blade_length
        for _ in range(max_iterations):
            # load factor on the aerodynamic loads and on Omega^2 (centrifugal)
            r, kt, _ = self.residual(st, rotor_speed * np.sqrt(lam), lam * external)
            try:
                delta = -np.linalg.solve(kt, r)
            except np.linalg.LinAlgError:
                return False
            if not np.all(np.isfinite(delta)):
                return False
            self._update(st, delta)
            du = np.abs(delta[m.n_joint:].reshape(-1, 6))
            step = max(du[:, :3].max() / length if du.size else 0.0, du[:, 3:].max() if du.size else 0.0,
                       np.abs(delta[: m.n_joint]).max() if m.n_joint else 0.0)
            if step > 1.0:  # a step of more than a radian or a blade length: diverging
                return False
            if step < tolerance and np.abs(r).max() < 1e-6 * load_scale + 1e-12:
                return True
            if step < 1e-3 * tolerance:
                return True
        return False

    def _update(self, st: StaticState, delta: np.ndarray) -> None:
        m = self.model
        nj = m.n_joint
        st.phi = st.phi + delta[:nj]
        nodal = delta[nj:].reshape(-1, 6)
        st.x[1:] += nodal[:, :3]
        st.rot[1:] = exp_so3(nodal[:, 3:]) @ st.rot[1:]
        self._set_root(st)


def station_state(model, state: StaticState, stations_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Displacement (m) and rotation vector (rad) at arc lengths ``stations_s``, hub frame.

    Co-rotational interpolation: inside element ``e`` the local (small) fields of
    the linear element, ``[u, theta](xi) = N(xi) d_local``, are carried by the
    element frame ``E``: ``x(s) = x_a + E (xi e1 + u)``, ``R(s) = E exp(theta) E0^T``;
    exact for rigid motions of any size.
    """
    from .beam_element import element_interpolation

    cr = CorotationalBlade(model)
    d, frames = cr.element_frames(state)
    s = np.clip(np.asarray(stations_s, dtype=float), 0.0, model.nodes_s[-1])
    elem = np.clip(np.searchsorted(model.nodes_s, s, side="right") - 1, 0, model.n_elements - 1)
    disp = np.zeros((s.size, 3))
    rot = np.zeros((s.size, 3))
    x_ref = model.position(s)
    for i, (si, e) in enumerate(zip(s, elem, strict=True)):
        s_a, length, stiff = model.elements[e]
        xi = si - s_a
        interp = element_interpolation(stiff, length, np.array([xi]))
        d12 = np.zeros(12)
        d12[3:6], d12[6], d12[9:12] = d[e, 0:3], d[e, 3], d[e, 4:7]
        local = interp.shape[0] @ d12
        pos = state.x[e] + frames[e] @ (np.array([xi, 0.0, 0.0]) + local[:3])
        disp[i] = pos - x_ref[i]
        rot[i] = log_so3(frames[e] @ exp_so3(local[3:]) @ cr.frames0[e].T)
    return disp, rot


def equilibrium_dataset(disp: np.ndarray, rot: np.ndarray, radii: np.ndarray, moments: np.ndarray) -> xr.Dataset:
    """Dataset of the static equilibrium (role contract of ``StructuralSolver.equilibrium``)."""
    comp = ["x", "y", "z"]
    ds = xr.Dataset(
        {
            "displacement": (("station", "component"), disp,
                             {"units": "m", "long_name": "elastic displacement of the pitch axis, hub frame"}),
            "rotation": (("station", "component"), rot,
                         {"units": "rad", "long_name": "elastic rotation vector of the section, hub frame"}),
            "root_flap_moment": ((), moments[0], {
                "units": "N m", "long_name": "root flap moment at the hub radius, -M_y of the outboard loads "
                "(positive for lift up)"}),
            "root_lag_moment": ((), moments[1], {
                "units": "N m", "long_name": "root lag moment at the hub radius, M_z of the outboard loads "
                "(positive towards lead, +y)"}),
            "root_torsion_moment": ((), moments[2], {
                "units": "N m", "long_name": "root torsion moment at the hub radius, M_x of the outboard loads "
                "(nose up positive)"}),
        },
        coords={
            "station": ("station", radii, {"units": "m", "long_name": "radius of the aerodynamic station"}),
            "component": ("component", comp, {"units": "1", "long_name": "hub-frame component"}),
        },
    )
    return ds
