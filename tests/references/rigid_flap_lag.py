"""Independent rigid-blade flap-lag hover reference model (Ormiston-Hodges kind).

This module is a test reference: it shares no code with ``rotorstab`` and is derived from the physics
spec of the lag-damping check alone, with sympy Lagrange equations and quasi-steady strip theory.

Model summary (SI units throughout)
-----------------------------------
* Rotating hub frame: x radial outward, z up the shaft (thrust direction), y towards the blade motion
  (rotor speed ``Omega`` about +z).
* One rigid, uniform blade (mass ``m`` per length) from the root joint at ``x = e ex`` to arc length ``L``;
  a point at arc length ``s`` is at ``x(s) = e ex + s E ex`` with the section frame ``E`` (columns: span
  ``e1``, chord towards the leading edge ``e2``, normal ``e3``).
* Generalised coordinates ``q = (beta, zeta)``: flap (tip up, rotation about -y) and lag (lead, rotation
  about +z), combined in one of three conventions (``lag_flap``, ``flap_lag``, ``rotation_vector``) and
  placed outboard (``E = Rx(theta) R_seq``) or inboard (``E = R_seq Rx(theta)``) of the pitch bearing.
* Root springs ``U = k_f beta^2 / 2 + k_l zeta^2 / 2``.
* Quasi-steady aerodynamics, linear lift polar with a three-quarter-chord pitch-rate term (the chord line's
  inertial rotation rate about the span, ``(omega + Omega ez) . e1``), constant drag,
  uniform hover inflow from momentum theory, solved with the equilibrium and frozen for the perturbations.

The blades are identical and uncoupled in hover (rigid hub, frozen inflow), so the linearised equations of
one blade give every multiblade mode; the number of blades enters only through the inflow.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any

import numpy as np
import scipy.optimize
import sympy as sp

CONVENTIONS: tuple[str, ...] = ("lag_flap", "flap_lag", "rotation_vector")
SPRING_PLACEMENTS: tuple[str, ...] = ("outboard", "inboard")

#: Number of terms of the Taylor series of sin(t)/t and (1 - cos t)/t^2 in u = t^2 used for the
#: rotation-vector convention. The first dropped term is u^N/(2N+1)!, i.e. below 1e-19 for |t| < 0.5 rad,
#: so the series is exact to machine precision where it is used (see ``_ROTATION_VECTOR_MAX_ANGLE``).
_SERIES_TERMS = 8
_ROTATION_VECTOR_MAX_ANGLE = 0.5  # rad


def hinge_inertia(mass_per_length: float, length: float) -> float:
    """Flap/lag moment of inertia of a uniform rigid blade about its root joint.

    Parameters
    ----------
    mass_per_length : float
        Mass per unit length ``m`` (kg/m).
    length : float
        Blade length ``L`` from the joint to the tip (m).

    Returns
    -------
    float
        ``I_root = m L^3 / 3`` (kg m^2).
    """
    return mass_per_length * length**3 / 3.0


def spring_constant(frequency: float, mass_per_length: float, length: float) -> float:
    """Root spring constant giving a non-rotating rigid-blade frequency.

    The non-rotating blade is a rigid rod on a torsional root spring, ``I_root beta'' + k beta = 0``,
    hence ``k = I_root (2 pi f)^2`` with ``I_root = m L^3 / 3``.

    Parameters
    ----------
    frequency : float
        Non-rotating natural frequency ``f`` (Hz).
    mass_per_length : float
        Mass per unit length ``m`` (kg/m).
    length : float
        Blade length ``L`` from the joint to the tip (m).

    Returns
    -------
    float
        Spring constant ``k`` (N m/rad).
    """
    return hinge_inertia(mass_per_length, length) * (2.0 * np.pi * frequency) ** 2


# Defaults of RigidBlade: the springs are sized on the default geometry (L = R - e) and mass.
_DEFAULT_HUB = 0.091
_DEFAULT_RADIUS = 0.9615
_DEFAULT_MASS = 0.25


@dataclass(frozen=True)
class RigidBlade:
    """Rigid blade on root flap and lag springs, hover rotor (SI units).

    Attributes
    ----------
    n_blades : int
        Number of blades; only enters through the momentum inflow.
    hub_radius : float
        Radius ``e`` of the root joint (pitch bearing and springs) (m).
    radius : float
        Tip radius ``R = e + L`` (m).
    root_cutout : float
        Radius ``r_cut`` where the lifting span starts (m), ``e <= r_cut < R``.
    chord : float
        Chord ``c`` (m).
    mass_per_length : float
        Uniform mass per length ``m`` (kg/m).
    pitch_axis : float
        Pitch-axis position ``x_pa`` as a fraction of chord from the leading edge (-).
    flap_stiffness : float
        Flap root spring ``k_f`` (N m/rad); default gives 5.22 Hz non-rotating for the default geometry.
    lag_stiffness : float
        Lag root spring ``k_l`` (N m/rad); default gives 23.79 Hz non-rotating for the default geometry.
    lift_slope : float
        Lift-curve slope ``a`` (1/rad).
    cd0 : float
        Constant profile drag coefficient (-).
    air_density : float
        Air density ``rho`` (kg/m^3); 0 gives the vacuum blade.
    rotor_speed : float
        Rotor speed ``Omega`` (rad/s); default 1000 rpm.
    """

    n_blades: int = 2
    hub_radius: float = _DEFAULT_HUB
    radius: float = _DEFAULT_RADIUS
    root_cutout: float = 0.091
    chord: float = 0.0864
    mass_per_length: float = _DEFAULT_MASS
    pitch_axis: float = 0.25
    flap_stiffness: float = field(
        default=spring_constant(5.22, _DEFAULT_MASS, _DEFAULT_RADIUS - _DEFAULT_HUB))
    lag_stiffness: float = field(
        default=spring_constant(23.79, _DEFAULT_MASS, _DEFAULT_RADIUS - _DEFAULT_HUB))
    lift_slope: float = 5.73
    cd0: float = 0.0079
    air_density: float = 1.225
    rotor_speed: float = 1000.0 * 2.0 * np.pi / 60.0

    @property
    def length(self) -> float:
        """Blade length ``L = R - e`` from the joint to the tip (m)."""
        return self.radius - self.hub_radius

    @property
    def inertia(self) -> float:
        """Moment of inertia about the root joint ``m L^3 / 3`` (kg m^2)."""
        return hinge_inertia(self.mass_per_length, self.length)

    @property
    def lock_number(self) -> float:
        """Lock number ``rho a c R^4 / I`` with ``I`` about the root joint (-)."""
        return self.air_density * self.lift_slope * self.chord * self.radius**4 / self.inertia

    def with_(self, **changes: Any) -> RigidBlade:
        """Copy with some attributes changed (``dataclasses.replace``)."""
        return replace(self, **changes)


# ---------------------------------------------------------------------------------------------------------
# Symbolic derivation
#
# The equations are derived once for a GENERIC section frame E(beta, zeta): its nine entries and their
# partial derivatives up to second order are plain symbols (``_E_SYMBOLS``), and derivatives with respect to
# beta and zeta follow from the chain rule (``_d_dq``). The Lagrange equations of the inertia and the
# strip-theory kinematics are thus derived once; a convention and spring placement enter only through the
# numerical values of the 54 derivatives of its explicit rotation matrix (a small derivation per
# convention). The result is exact, and it avoids the expression swell of differentiating atan2/sqrt
# through trigonometric (or rotation-vector series) matrices.
# ---------------------------------------------------------------------------------------------------------

_s = sp.Symbol("s", real=True)  # arc length from the joint (m)
_beta, _zeta = sp.symbols("beta zeta", real=True)  # flap, lag (rad)
_betad, _zetad = sp.symbols("betad zetad", real=True)  # rates (rad/s)
_betadd, _zetadd = sp.symbols("betadd zetadd", real=True)  # accelerations (rad/s^2)
_theta = sp.Symbol("theta", real=True)  # collective (rad)
_Om = sp.Symbol("Omega", positive=True)  # rotor speed (rad/s)
_e, _L, _m = sp.symbols("e L m", nonnegative=True)  # joint radius (m), length (m), mass/length (kg/m)
_v = sp.Symbol("v", real=True)  # inflow, positive down the shaft (m/s)
_c, _a, _cd0, _rho, _xpa = sp.symbols("c a cd0 rho x_pa", real=True)
_wc, _wn, _td = sp.symbols("w_c w_n thetadot", real=True)  # section inflow components (m/s), pitch rate

_Q = (_beta, _zeta)
_QD = (_betad, _zetad)
_QDD = (_betadd, _zetadd)
#: variables of the aerodynamic Jacobians, in this order
_JAC_VARS = (_beta, _zeta, _betad, _zetad, _v)

_EX = sp.Matrix([1, 0, 0])
_EY = sp.Matrix([0, 1, 0])
_EZ = sp.Matrix([0, 0, 1])

#: partial-derivative orders (d/dbeta, d/dzeta) of E that the equations need
_ORDERS = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))
#: plain symbols standing for d^(nb+nz) E_ij / dbeta^nb dzeta^nz, in the order (orders, i, j)
_E_INDEX = {sp.Symbol(f"E{i}{j}_{nb}{nz}", real=True): (i, j, nb, nz)
            for nb, nz in _ORDERS for i in range(3) for j in range(3)}
_E_SYMBOLS = tuple(_E_INDEX)
_E_BY_INDEX = {v: k for k, v in _E_INDEX.items()}


def _e_matrix(nb: int, nz: int) -> sp.Matrix:
    """Generic ``d^(nb+nz) E / dbeta^nb dzeta^nz`` as a matrix of plain symbols."""
    return sp.Matrix(3, 3, lambda i, j: _E_BY_INDEX[(i, j, nb, nz)])


def _d_dq(expr: sp.Expr, k: int) -> sp.Expr:
    """Total derivative of an expression in the generic E symbols with respect to ``q_k`` (chain rule)."""
    out = sp.diff(expr, _Q[k])
    for sym in expr.free_symbols & _E_INDEX.keys():
        i, j, nb, nz = _E_INDEX[sym]
        # a KeyError here would mean that the equations need third derivatives of E
        out += sp.diff(expr, sym) * _E_BY_INDEX[(i, j, nb + (k == 0), nz + (k == 1))]
    return out


def _rx(a: sp.Expr) -> sp.Matrix:
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a: sp.Expr) -> sp.Matrix:
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a: sp.Expr) -> sp.Matrix:
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _skew(w: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _vee(w: sp.Matrix) -> sp.Matrix:
    # Antisymmetric part: the result does not rely on E^T E = I holding symbolically.
    return sp.Matrix([(w[2, 1] - w[1, 2]) / 2, (w[0, 2] - w[2, 0]) / 2, (w[1, 0] - w[0, 1]) / 2])


def _cross_ez(w: sp.Matrix, scale: sp.Expr) -> sp.Matrix:
    # (scale ez) x w
    return sp.Matrix([-scale * w[1], scale * w[0], 0])


def rodrigues_series_coefficients(n_terms: int = _SERIES_TERMS) -> tuple[list[sp.Rational], list[sp.Rational]]:
    """Taylor coefficients, in ``u = t^2``, of ``sin(t)/t`` and ``(1 - cos t)/t^2``.

    Parameters
    ----------
    n_terms : int
        Number of terms kept.

    Returns
    -------
    tuple of list of sympy.Rational
        ``(a_k, b_k)`` with ``sin(t)/t = sum a_k u^k`` and ``(1 - cos t)/t^2 = sum b_k u^k`` (-).
    """
    a = [sp.Integer(-1) ** k / sp.factorial(2 * k + 1) for k in range(n_terms)]
    b = [sp.Integer(-1) ** k / sp.factorial(2 * k + 2) for k in range(n_terms)]
    return a, b


def _rotation_vector_matrix(phi: sp.Matrix) -> sp.Matrix:
    # Rodrigues: expm(K) = I + sin(t)/t K + (1 - cos t)/t^2 K^2, K = skew(phi), t = |phi|. The two scalar
    # functions are even and analytic in t, so their Taylor series in u = t^2 are smooth at phi = 0 (where
    # the zero-collective, zero-drag equilibrium lies) with all derivatives; truncated at _SERIES_TERMS
    # terms they are exact to machine precision for |t| < 0.5 rad (checked against scipy.linalg.expm).
    u = phi.dot(phi)
    a, b = rodrigues_series_coefficients()
    sinc = sum(ak * u**k for k, ak in enumerate(a))
    cosc = sum(bk * u**k for k, bk in enumerate(b))
    K = _skew(phi)
    return sp.eye(3) + sinc * K + cosc * (K * K)


def _spring_rotation(convention: str) -> sp.Matrix:
    """Root rotation ``R_seq(beta, zeta)`` of a convention (flap tip up = Ry(-beta), lead = Rz(zeta))."""
    if convention == "lag_flap":
        # intrinsic lag first, then flap about the lagged axis
        return _rz(_zeta) * _ry(-_beta)
    if convention == "flap_lag":
        return _ry(-_beta) * _rz(_zeta)
    if convention == "rotation_vector":
        return _rotation_vector_matrix(-_beta * _EY + _zeta * _EZ)
    raise ValueError(f"unknown convention {convention!r}; expected one of {CONVENTIONS}")


def section_frame(convention: str, springs: str) -> sp.Matrix:
    """Symbolic section frame ``E(beta, zeta, theta)`` (columns span, chord to the LE, normal).

    Parameters
    ----------
    convention : {"lag_flap", "flap_lag", "rotation_vector"}
        Root rotation sequence.
    springs : {"outboard", "inboard"}
        ``outboard``: the springs turn with pitch, ``E = Rx(theta) R_seq``; ``inboard``: the springs are
        fixed in the hub, ``E = R_seq Rx(theta)``.

    Returns
    -------
    sympy.Matrix
        3x3 rotation (rotating hub-frame components), in terms of the symbols ``beta``, ``zeta``, ``theta``.
    """
    r_seq = _spring_rotation(convention)
    if springs == "outboard":
        return _rx(_theta) * r_seq
    if springs == "inboard":
        return r_seq * _rx(_theta)
    raise ValueError(f"unknown spring placement {springs!r}; expected one of {SPRING_PLACEMENTS}")


def _time_derivative(expr: sp.Expr) -> sp.Expr:
    # d/dt of f(q, qdot) along a motion: chain rule (nothing depends explicitly on time in the rotating frame)
    return sum(_d_dq(expr, k) * _QD[k] + sp.diff(expr, _QD[k]) * _QDD[k] for k in range(2))


def _lambdify_array(args: tuple, exprs: list[sp.Expr]):
    """Lambdify expressions into ``f(*args) -> ndarray`` of shape ``(len(exprs), *broadcast shape)``."""
    f = sp.lambdify(args, exprs, modules="numpy", cse=True)

    def evaluate(*values):
        out = [np.asarray(x, dtype=float) for x in f(*values)]
        shape = np.broadcast_shapes(*[x.shape for x in out])  # constant entries come back as scalars
        return np.array([np.broadcast_to(x, shape) for x in out])

    return evaluate


@dataclass(frozen=True)
class _Generic:
    inertia: Any  # (*E, Omega, e, L, m) -> [M (4), C (4), K (4), static (2)]
    scalars: Any  # (s, *E, betad, zetad, v, Omega, e) -> 11 kinematic scalars of the strip (see below)
    scalars_jac: Any  # same args -> d(scalars)/d(beta, zeta, betad, zetad, v), 11 x 5
    section: Any  # (w_c, w_n, thetadot, c, a, cd0, rho, x_pa) -> [f_c, f_n, m_p] and their gradient (3 x 3)


@lru_cache(maxsize=1)
def _generic() -> _Generic:
    """Derive (sympy) and lambdify the convention-independent equations (cached)."""
    E = _e_matrix(0, 0)
    e1, e2, e3 = E[:, 0], E[:, 1], E[:, 2]
    E_q = [_e_matrix(1, 0), _e_matrix(0, 1)]
    de1 = [Ek[:, 0] for Ek in E_q]  # d e1 / d q_k; d x / d q_k = s de1[k]
    e1_dot = de1[0] * _betad + de1[1] * _zetad
    omega = _vee((E_q[0] * _betad + E_q[1] * _zetad) * E.T)  # angular velocity of E relative to the hub
    omega_qd = [_vee(Ek * E.T) for Ek in E_q]  # d omega / d qdot_k (omega is linear in qdot)
    E_args = _E_SYMBOLS

    # --- inertia, Lagrange: T = 1/2 int_0^L m |V_p|^2 ds with V_p = s (e1_dot + Omega ez x e1) + Omega e ey;
    # |V_p|^2 is a quadratic in s, integrated in closed form (the inertial speed equals |V_p|).
    a_vec = e1_dot + _cross_ez(e1, _Om)
    b_vec = _Om * _e * _EY
    T = _m / 2 * (_L**3 / 3 * a_vec.dot(a_vec) + _L**2 * a_vec.dot(b_vec) + _L * b_vec.dot(b_vec))
    eom = [_time_derivative(sp.diff(T, _QD[k])) - _d_dq(T, k) for k in range(2)]
    rest = {_betad: 0, _zetad: 0, _betadd: 0, _zetadd: 0}
    mass = [sp.diff(f, qdd) for f in eom for qdd in _QDD]
    # EOM is quadratic in qdot: its qdot-gradient at qdot = 0 is the linear (Coriolis/gyroscopic) part
    gyro = [sp.diff(f, qd).subs(rest) for f in eom for qd in _QD]
    static = [f.subs(rest) for f in eom]  # = -dT/dq at rest (centrifugal)
    centrifugal = [_d_dq(f, k) for f in static for k in range(2)]
    inertia = _lambdify_array((*E_args, _Om, _e, _L, _m), mass + gyro + centrifugal + static)

    # --- strip kinematics at arc length s
    x = _e * _EX + _s * e1
    v_p = _s * e1_dot + _cross_ez(x, _Om)  # rotating-frame velocity + Omega ez x x
    w = sp.Matrix([0, 0, -_v]) - v_p  # air velocity relative to the section (inflow v down the shaft)
    # The generalised forces are Q_k = f_c p_k + f_n n_k + m_p g_k with the projections of the virtual
    # displacement (dV_p/dqdot_k = dx/dq_k) and rotation (d omega/dqdot_k) onto e2, e3, e1; the z component
    # of the section force is f_c e2_z + f_n e3_z.
    # thetadot: the inertial rotation rate of the chord line about the span, the hub's rotation included
    # (a coned section turns at Omega e1_z about its span as it sweeps round)
    scalars = [w.dot(e2), w.dot(e3), (omega + sp.Matrix([0, 0, _Om])).dot(e1),  # w_c, w_n, thetadot
               *[e2.dot(_s * d) for d in de1], *[e3.dot(_s * d) for d in de1], *[e1.dot(g) for g in omega_qd],
               e2[2], e3[2]]
    jac = [d for f in scalars for d in (_d_dq(f, 0), _d_dq(f, 1), *[sp.diff(f, y) for y in _JAC_VARS[2:]])]
    args = (_s, *E_args, _betad, _zetad, _v, _Om, _e)
    scalars_f = _lambdify_array(args, scalars)
    jac_f = _lambdify_array(args, jac)

    # --- section aerodynamics (quasi-steady, linear polar, constant drag, cm = 0 about c/4)
    speed = sp.sqrt(_wc**2 + _wn**2)
    alpha = sp.atan2(_wn, -_wc)
    alpha34 = alpha + _td * _c * (sp.Rational(3, 4) - _xpa) / speed  # three-quarter-chord pitch-rate term
    cl = _a * alpha34
    half_rho_c_v = _rho * _c * speed / 2  # q c / V, written without the division by V
    f_c = half_rho_c_v * (cl * _wn + _cd0 * _wc)
    f_n = half_rho_c_v * (-cl * _wc + _cd0 * _wn)
    m_p = (_xpa - sp.Rational(1, 4)) * _c * f_n  # lift at the quarter chord, moment about the pitch axis
    loads = [f_c, f_n, m_p]
    grads = [sp.diff(f, y) for f in loads for y in (_wc, _wn, _td)]
    section = _lambdify_array((_wc, _wn, _td, _c, _a, _cd0, _rho, _xpa), loads + grads)
    return _Generic(inertia=inertia, scalars=scalars_f, scalars_jac=jac_f, section=section)


@lru_cache(maxsize=len(CONVENTIONS) * len(SPRING_PLACEMENTS))
def _frame_derivatives(convention: str, springs: str):
    """Lambdified ``(beta, zeta, theta) -> E and its partial derivatives`` (54 values, ``_E_SYMBOLS`` order)."""
    E = section_frame(convention, springs)
    exprs = []
    for nb, nz in _ORDERS:
        d = E
        for _ in range(nb):
            d = sp.diff(d, _beta)
        for _ in range(nz):
            d = sp.diff(d, _zeta)
        exprs.extend(d[i, j] for i in range(3) for j in range(3))
    return _lambdify_array((_beta, _zeta, _theta), exprs)


# ---------------------------------------------------------------------------------------------------------
# Numerics
# ---------------------------------------------------------------------------------------------------------


@lru_cache(maxsize=16)
def _gauss(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(n)


def _span(blade: RigidBlade, n_gauss: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre arc-length nodes (m) and weights (m) on the lifting span ``[r_cut - e, L]``."""
    s0 = blade.root_cutout - blade.hub_radius
    if not 0.0 <= s0 < blade.length:
        raise ValueError("need hub_radius <= root_cutout < radius")
    x, w = _gauss(n_gauss)
    half = (blade.length - s0) / 2
    return s0 + half * (x + 1.0), half * w


def _check_args(convention: str, springs: str) -> None:
    if convention not in CONVENTIONS:
        raise ValueError(f"unknown convention {convention!r}; expected one of {CONVENTIONS}")
    if springs not in SPRING_PLACEMENTS:
        raise ValueError(f"unknown spring placement {springs!r}; expected one of {SPRING_PLACEMENTS}")


def _frame_values(convention: str, springs: str, q: np.ndarray, collective: float) -> np.ndarray:
    if convention == "rotation_vector" and np.hypot(q[0], q[1]) > _ROTATION_VECTOR_MAX_ANGLE:
        raise ValueError("rotation-vector series evaluated beyond its machine-precision range")
    return _frame_derivatives(convention, springs)(q[0], q[1], collective)


#: rows of the strip scalars (w_c, w_n, thetadot, p_beta, p_zeta, n_beta, n_zeta, g_beta, g_zeta, e2_z, e3_z,
#: zero) weighting (f_c, f_n, m_p) in Q_beta, Q_zeta and F_z
_PROJECTION = np.array([[3, 5, 7], [4, 6, 8], [9, 10, 11]])


def _strip(blade: RigidBlade, collective: float, convention: str, springs: str, q: np.ndarray,
           qdot: np.ndarray, inflow: float, n_gauss: int, jacobian: bool):
    """Integrated aerodynamic ``(Q_beta, Q_zeta, F_z)`` and, optionally, their Jacobian (3 x 5)."""
    gen = _generic()
    kin = _frame_values(convention, springs, q, collective)
    s, w = _span(blade, n_gauss)
    args = (s, *kin, qdot[0], qdot[1], inflow, blade.rotor_speed, blade.hub_radius)
    k = gen.scalars(*args)  # (11, n)
    sec = gen.section(k[0], k[1], k[2], blade.chord, blade.lift_slope, blade.cd0, blade.air_density,
                      blade.pitch_axis)
    loads, grad = sec[:3], sec[3:].reshape(3, 3, -1)  # (f_c, f_n, m_p); d(loads)/d(w_c, w_n, thetadot)
    # projections of (f_c, f_n, m_p) onto (Q_beta, Q_zeta, F_z); index 11 is an appended zero row
    proj = np.concatenate([k, np.zeros_like(k[:1])])[_PROJECTION]  # (3 outputs, 3 loads, n)
    forces = np.einsum("ijn,jn,n->i", proj, loads, w)
    if not jacobian:
        return forces
    kj = gen.scalars_jac(*args).reshape(11, 5, -1)
    dloads = np.einsum("lmn,myn->lyn", grad, kj[:3])  # chain rule through (w_c, w_n, thetadot)
    dproj = np.concatenate([kj, np.zeros_like(kj[:1])])[_PROJECTION]  # (3, 3, 5, n)
    jac = np.einsum("ijn,jyn,n->iy", proj, dloads, w) + np.einsum("ijyn,jn,n->iy", dproj, loads, w)
    return forces, jac


def aero_forces(blade: RigidBlade, collective: float, convention: str, springs: str, q: np.ndarray,
                qdot: np.ndarray, inflow: float, n_gauss: int = 48) -> np.ndarray:
    """Spanwise-integrated aerodynamic generalised forces and thrust of one blade.

    Parameters
    ----------
    blade : RigidBlade
        Blade and rotor data.
    collective : float
        Collective pitch ``theta`` (rad).
    convention, springs : str
        Root rotation convention and spring placement (see :func:`section_frame`).
    q : numpy.ndarray
        ``(beta, zeta)`` (rad).
    qdot : numpy.ndarray
        ``(beta_dot, zeta_dot)`` (rad/s).
    inflow : float
        Uniform inflow ``v``, positive down the shaft (m/s).
    n_gauss : int
        Gauss-Legendre points on the lifting span.

    Returns
    -------
    numpy.ndarray
        ``(Q_beta, Q_zeta, F_z)``: generalised forces (N m) and the blade's thrust (N).
    """
    _check_args(convention, springs)
    return _strip(blade, collective, convention, springs, np.asarray(q, float), np.asarray(qdot, float),
                  inflow, n_gauss, jacobian=False)


def aero_jacobian(blade: RigidBlade, collective: float, convention: str, springs: str, q: np.ndarray,
                  qdot: np.ndarray, inflow: float, n_gauss: int = 48) -> np.ndarray:
    """Exact (symbolic chain rule) Jacobian of :func:`aero_forces`.

    Parameters
    ----------
    blade, collective, convention, springs, q, qdot, inflow, n_gauss
        As in :func:`aero_forces`.

    Returns
    -------
    numpy.ndarray
        3 x 5: ``d(Q_beta, Q_zeta, F_z) / d(beta, zeta, beta_dot, zeta_dot, v)`` (SI).
    """
    _check_args(convention, springs)
    return _strip(blade, collective, convention, springs, np.asarray(q, float), np.asarray(qdot, float),
                  inflow, n_gauss, jacobian=True)[1]


def aero_jacobian_central_difference(blade: RigidBlade, collective: float, convention: str, springs: str,
                                     q: np.ndarray, qdot: np.ndarray, inflow: float, step: float = 1e-6,
                                     n_gauss: int = 48) -> np.ndarray:
    """Central-difference counterpart of :func:`aero_jacobian` (independent check of the chain rule).

    Parameters
    ----------
    blade, collective, convention, springs, q, qdot, inflow, n_gauss
        As in :func:`aero_forces`.
    step : float
        Difference step (rad, rad/s, m/s).

    Returns
    -------
    numpy.ndarray
        3 x 5, as :func:`aero_jacobian`.
    """
    y0 = np.concatenate([q, qdot, [inflow]]).astype(float)
    out = np.zeros((3, 5))
    for j in range(5):
        dy = np.zeros(5)
        dy[j] = step
        fp, fm = (aero_forces(blade, collective, convention, springs, y[:2], y[2:4], y[4], n_gauss)
                  for y in (y0 + dy, y0 - dy))
        out[:, j] = (fp - fm) / (2 * step)
    return out


def _inertia(blade: RigidBlade, kin: np.ndarray):
    vals = _generic().inertia(*kin, blade.rotor_speed, blade.hub_radius, blade.length, blade.mass_per_length)
    mass, gyro, centrifugal = (vals[4 * i:4 * i + 4].reshape(2, 2) for i in range(3))
    return mass, gyro, centrifugal, vals[12:14]


def _initial_inflow(blade: RigidBlade, collective: float) -> float:
    # Blade-element momentum estimate of an untwisted hover rotor, C_T = sigma a/2 (theta/3 - lambda/2) and
    # C_T = 2 lambda^2 (Johnson 1980, Helicopter Theory, ch. 2): only the starting point of the equilibrium solution.
    sigma = blade.n_blades * blade.chord / (np.pi * blade.radius)
    sa = sigma * blade.lift_slope
    lam = (-sa / 4 + np.sqrt((sa / 4) ** 2 + 8 * sa * abs(collective) / 6)) / 4
    return float(np.sign(collective) * lam * blade.rotor_speed * blade.radius)


def _modes(mass: np.ndarray, damping: np.ndarray, stiffness: np.ndarray) -> tuple[dict, dict, np.ndarray]:
    """Flap and lag poles of ``M q'' + C q' + K q = 0`` (eigenvector dominated by beta, resp. zeta)."""
    minv = np.linalg.inv(mass)
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-minv @ stiffness, -minv @ damping]])
    lam, vec = np.linalg.eig(a)
    upper = np.flatnonzero(lam.imag > 0)
    if upper.size != 2:
        raise RuntimeError(f"expected two oscillatory modes, got eigenvalues {lam}")
    flap_share = [abs(vec[0, i]) / np.hypot(abs(vec[0, i]), abs(vec[1, i])) for i in upper]
    i_flap, i_lag = (upper[0], upper[1]) if flap_share[0] > flap_share[1] else (upper[1], upper[0])

    def pole(i: int) -> dict:
        return {"eigenvalue": complex(lam[i]), "decay_rate": float(-lam[i].real),
                "frequency": float(lam[i].imag / (2 * np.pi))}

    return pole(i_flap), pole(i_lag), lam


def rigid_flap_lag(blade: RigidBlade, collective: float, convention: str, springs: str, *,
                   n_gauss: int = 48) -> dict:
    """Hover equilibrium and linearised flap-lag poles of the rigid blade.

    The equilibrium ``(beta0, zeta0, v)`` solves the static Lagrange equations with the momentum inflow
    ``T = 2 rho A v |v|``; the perturbation equations ``M q'' + C q' + K q = 0`` are linearised about it
    with the inflow frozen.

    Parameters
    ----------
    blade : RigidBlade
        Blade and rotor data.
    collective : float
        Collective pitch ``theta`` (rad).
    convention : {"lag_flap", "flap_lag", "rotation_vector"}
        Root rotation convention.
    springs : {"outboard", "inboard"}
        Spring placement relative to the pitch bearing.
    n_gauss : int, keyword-only
        Gauss-Legendre points on the lifting span (default 48).

    Returns
    -------
    dict
        ``beta0``, ``zeta0`` (rad), ``inflow`` (m/s), ``thrust`` (N, whole rotor); ``mass`` (kg m^2),
        ``damping`` (N m s/rad), ``stiffness`` (N m/rad): 2x2 arrays in the order (beta, zeta);
        ``flap`` and ``lag``: dicts with ``eigenvalue`` (1/s, positive imaginary part), ``decay_rate``
        (1/s, ``-Re``) and ``frequency`` (Hz, ``Im / 2 pi``); ``eigenvalues``: all four poles (1/s).
    """
    _check_args(convention, springs)
    k_springs = np.array([blade.flap_stiffness, blade.lag_stiffness])
    disk = np.pi * blade.radius**2
    rho, nb = blade.air_density, blade.n_blades
    vacuum = rho == 0.0  # no thrust: the momentum equation leaves v free, take v = 0
    zero = np.zeros(2)

    def residual(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q, v = y[:2], (0.0 if vacuum else y[2])
        _, _, centrifugal, static = _inertia(blade, _frame_values(convention, springs, q, collective))
        aero, daero = _strip(blade, collective, convention, springs, q, zero, v, n_gauss, jacobian=True)
        # statics: centrifugal (-dT/dq) + springs = aerodynamic generalised forces
        r = np.append(static + k_springs * q - aero[:2], nb * aero[2] - 2 * rho * disk * v * abs(v))
        j = np.zeros((3, 3))
        j[:2, :2] = centrifugal + np.diag(k_springs) - daero[:2, :2]
        j[:2, 2] = -daero[:2, 4]
        j[2, :2] = nb * daero[2, :2]
        j[2, 2] = nb * daero[2, 4] - 4 * rho * disk * abs(v)
        return (r[:2], j[:2, :2]) if vacuum else (r, j)

    y = np.zeros(2) if vacuum else np.array([0.0, 0.0, _initial_inflow(blade, collective)])
    sol = scipy.optimize.root(residual, y, jac=True, method="hybr", options={"xtol": 1e-14})
    y = sol.x
    for _ in range(2):  # Newton steps with the exact Jacobian polish the solution to machine precision
        r, j = residual(y)
        y = y - np.linalg.solve(j, r)
    r, _ = residual(y)
    # residual scales: generalised force I Omega^2 (N m) and the thrust-coefficient reference rho A (Omega R)^2 (N)
    omega = blade.rotor_speed
    scale = np.array([blade.inertia * omega**2] * 2 + [rho * disk * (omega * blade.radius) ** 2])
    if not np.all(np.abs(r) <= 1e-12 * scale[:r.size]):
        raise RuntimeError(f"equilibrium not converged: residual {r} ({sol.message})")
    q0, v0 = y[:2], (0.0 if vacuum else float(y[2]))

    # linearisation about the equilibrium, inflow frozen
    mass, gyro, centrifugal, _ = _inertia(blade, _frame_values(convention, springs, q0, collective))
    aero, daero = _strip(blade, collective, convention, springs, q0, zero, v0, n_gauss, jacobian=True)
    damping = gyro - daero[:2, 2:4]
    stiffness = centrifugal + np.diag(k_springs) - daero[:2, :2]
    flap, lag, lam = _modes(mass, damping, stiffness)
    return {"beta0": float(q0[0]), "zeta0": float(q0[1]), "inflow": v0, "thrust": float(nb * aero[2]),
            "mass": mass, "damping": damping, "stiffness": stiffness, "flap": flap, "lag": lag,
            "eigenvalues": lam}


def rotation_matrix(convention: str, springs: str, beta: float, zeta: float, collective: float) -> np.ndarray:
    """Numerical section frame ``E`` (3x3) of a convention at ``(beta, zeta, theta)`` (rad)."""
    _check_args(convention, springs)
    return _frame_derivatives(convention, springs)(beta, zeta, collective)[:9].reshape(3, 3)
