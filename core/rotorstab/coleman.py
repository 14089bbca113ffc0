"""Multiblade (Coleman) transform, paper Eq. (4)-(7), for any number of blades.

Conventions
-----------
* Blade ``b = 0 .. N-1`` is the paper's blade ``i = b + 1``; its azimuth is
  ``psi_b = psi + 2 pi (b + 1) / N`` with ``psi = Omega t`` (rad).
* Multiblade coordinates per mode, in this order: ``collective``,
  ``cyclic_cos1``, ``cyclic_sin1``, ``cyclic_cos2``, ``cyclic_sin2``, ... and,
  for even ``N``, ``differential`` last; ``N`` of them in all.  For ``N = 2``
  only ``collective`` and ``differential``.
* **Ordering of the vectors.**  Individual blade coordinates ``q_G`` are
  *blade-major*: index ``b * n_modes + k`` (blade ``b``, mode ``k``).
  Multiblade coordinates ``q_M`` are *multiblade-major*: index
  ``j * n_modes + k`` (multiblade coordinate ``j``, mode ``k``), so that e.g.
  all collective coordinates form the first contiguous block;
  :func:`multiblade_names` lists them in this order.
* ``q_G = T(psi) q_M`` with ``T = kron(T_b, I_modes)``,
  ``T_b[b, j] = 1, cos(n psi_b), sin(n psi_b), (-1)^(b+1)``; its inverse is
  paper Eq. (7) (``1/N``, ``2/N`` sums).  Generalised forces transform as
  ``f_M = T^-1 f_G`` (paper sec. 3, ``f_M = T^-1 Z^T f_aer``).
* Time-invariant matrices (paper Eq. 5, with the product order corrected):
  ``M0 = mean(T^-1 M T)``, ``C0 = mean(T^-1 (C T + 2 M Tdot))``,
  ``K0 = mean(T^-1 (M Tddot + C Tdot + K T))``, the mean over one
  revolution.  They follow from substituting ``q_G = T q_M`` into
  ``M q_G'' + C q_G' + K q_G = f_G`` and pre-multiplying by ``T^-1``; in hover
  (identical blades, constant M, C, K) the products are exactly constant.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "groups",
    "blade_matrix",
    "multiblade_labels",
    "multiblade_names",
    "blade_transform",
    "transform",
    "inverse_transform",
    "multiblade_matrices",
    "blade_coordinates",
    "multiblade_coordinates",
    "multiblade_forces",
]


def multiblade_labels(n_blades: int) -> list[str]:
    """The ``N`` multiblade coordinate kinds in order (collective, cyclic_cos1, ..., differential)."""
    if n_blades < 1:
        raise ValueError("n_blades must be at least 1")
    labels = ["collective"]
    for n in range(1, (n_blades - 1) // 2 + 1):
        labels += [f"cyclic_cos{n}", f"cyclic_sin{n}"]
    if n_blades % 2 == 0:
        labels.append("differential")
    return labels


def groups(n_blades: int) -> list[str]:
    """Alias of :func:`multiblade_labels` (the multiblade groups of N blades)."""
    return multiblade_labels(n_blades)


def blade_matrix(n_blades: int, psi: float, rotor_speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Scalar Coleman matrix ``T_b[b, j]`` (one mode) and its first and second time derivatives."""
    return tuple(blade_transform(n_blades, psi, d) * rotor_speed**d for d in range(3))  # type: ignore[return-value]


def multiblade_names(n_blades: int, mode_names: list[str]) -> list[str]:
    """Names ``<mode>_<mb>`` of the multiblade coordinates, multiblade-major order.

    Example: ``multiblade_names(2, ["flap1", "lag1"])`` is
    ``["flap1_collective", "lag1_collective", "flap1_differential", "lag1_differential"]``.
    """
    return [f"{mode}_{mb}" for mb in multiblade_labels(n_blades) for mode in mode_names]


def _harmonics(n_blades: int) -> list[tuple[str, int]]:
    out = []
    for label in multiblade_labels(n_blades):
        if label == "collective":
            out.append(("c", 0))
        elif label == "differential":
            out.append(("d", n_blades // 2))
        else:
            order = int(label.removeprefix("cyclic_cos").removeprefix("cyclic_sin"))
            out.append(("c" if "cos" in label else "s", order))
    return out


def blade_transform(n_blades: int, psi: float | np.ndarray, derivative: int = 0) -> np.ndarray:
    """``T_b(psi)`` (N, N) mapping multiblade to blade coordinates of one mode, or its
    ``derivative``-th derivative with respect to ``psi`` (0, 1 or 2).

    ``psi`` may be an array; the result then has shape ``psi.shape + (N, N)``.
    """
    psi = np.asarray(psi, dtype=float)
    b = np.arange(n_blades)
    psi_b = psi[..., None] + 2 * np.pi * (b + 1) / n_blades  # (..., N)
    cols = []
    for kind, n in _harmonics(n_blades):
        if kind == "d":
            col = np.broadcast_to((-1.0) ** (b + 1), psi_b.shape)
            col = col if derivative == 0 else np.zeros_like(psi_b)
        elif n == 0:
            col = np.ones_like(psi_b) if derivative == 0 else np.zeros_like(psi_b)
        else:
            x = n * psi_b
            # d/dpsi cos = -n sin, d2 = -n^2 cos; d/dpsi sin = n cos, d2 = -n^2 sin
            if kind == "c":
                col = [np.cos(x), -n * np.sin(x), -(n**2) * np.cos(x)][derivative]
            else:
                col = [np.sin(x), n * np.cos(x), -(n**2) * np.sin(x)][derivative]
        cols.append(col)
    return np.stack(cols, axis=-1)


def transform(
    n_blades: int, n_modes: int, psi: float | np.ndarray, rotor_speed: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``T``, ``dT/dt`` and ``d2T/dt2`` for ``n_modes`` modes per blade.

    Parameters
    ----------
    n_blades, n_modes : int
    psi : float or ndarray
        Rotor azimuth ``Omega t`` (rad).
    rotor_speed : float
        Omega (rad/s).

    Returns
    -------
    T, Tdot, Tddot : ndarray, shape ``psi.shape + (N n_modes, N n_modes)``
        Rows blade-major (blade, mode), columns multiblade-major (mb, mode);
        ``Tdot`` in 1/s, ``Tddot`` in 1/s^2.
    """
    eye = np.eye(n_modes)
    out = []
    for d in range(3):
        tb = blade_transform(n_blades, psi, d) * rotor_speed**d
        out.append(np.kron(tb, eye) if tb.ndim == 2 else np.einsum("...ij,kl->...ikjl", tb, eye).reshape(
            tb.shape[:-2] + (n_blades * n_modes, n_blades * n_modes)))
    return out[0], out[1], out[2]


def inverse_transform(n_blades: int, n_modes: int, psi: float | np.ndarray) -> np.ndarray:
    """``T^-1(psi)``, paper Eq. (7): rows multiblade-major, columns blade-major."""
    psi = np.asarray(psi, dtype=float)
    tb = blade_transform(n_blades, psi)
    # Eq. (7): 1/N for collective and differential, 2/N for cyclic
    scale = np.array([2.0 if label.startswith("cyclic") else 1.0 for label in multiblade_labels(n_blades)])
    scale = scale / n_blades
    inv = np.swapaxes(tb, -1, -2) * scale[:, None]
    eye = np.eye(n_modes)
    if inv.ndim == 2:
        return np.kron(inv, eye)
    return np.einsum("...ij,kl->...ikjl", inv, eye).reshape(inv.shape[:-2] + (n_blades * n_modes,) * 2)


def multiblade_matrices(
    mass: np.ndarray, damping: np.ndarray, stiffness: np.ndarray, n_blades: int, rotor_speed: float,
    samples: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time-invariant multiblade ``M0, C0, K0`` of paper Eq. (5) for identical blades.

    Parameters
    ----------
    mass, damping, stiffness : ndarray (n_modes, n_modes)
        Modal matrices of one blade in the rotating frame (Eq. 3).
    n_blades : int
    rotor_speed : float
        Omega (rad/s).
    samples : int, optional
        Azimuth samples of the mean (default ``2 N + 4``, exact).

    Returns
    -------
    M0, C0, K0 : ndarray (N n_modes, N n_modes)
        Multiblade-major rows and columns (see :func:`multiblade_names`).
    """
    n_modes = np.shape(mass)[0]
    mb, cb, kb = (np.kron(np.eye(n_blades), np.asarray(a, dtype=float)) for a in (mass, damping, stiffness))
    # the integrands are trigonometric polynomials of degree <= 2 (N/2) in psi: this grid is exact
    n_psi = samples or 2 * n_blades + 4
    psi = 2 * np.pi * np.arange(n_psi) / n_psi
    t, td, tdd = transform(n_blades, n_modes, psi, rotor_speed)
    ti = inverse_transform(n_blades, n_modes, psi)
    m0 = np.mean(ti @ mb @ t, axis=0)
    c0 = np.mean(ti @ (cb @ t + 2.0 * mb @ td), axis=0)
    k0 = np.mean(ti @ (mb @ tdd + cb @ td + kb @ t), axis=0)
    return m0, c0, k0


def blade_coordinates(
    q_m: np.ndarray,
    psi: float | np.ndarray,
    n_blades: int,
    rotor_speed: float = 0.0,
    q_m_dot: np.ndarray | None = None,
    q_m_ddot: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Individual blade modal coordinates and rates from multiblade ones.

    ``q_G = T q_M``, ``q_G' = T q_M' + Tdot q_M``,
    ``q_G'' = T q_M'' + 2 Tdot q_M' + Tddot q_M``.

    Parameters
    ----------
    q_m : ndarray (..., N n_modes)
        Multiblade coordinates (multiblade-major), one row per ``psi``.
    psi : float or ndarray (...)
        Azimuth ``Omega t`` (rad).
    q_m_dot, q_m_ddot : ndarray, optional
        Their first and second time derivatives (1/s, 1/s^2); zero if omitted.

    Returns
    -------
    q, q_dot, q_ddot : ndarray (..., N, n_modes)
        Blade ``b``, mode ``k``.
    """
    q_m = np.asarray(q_m, dtype=float)
    n_modes = q_m.shape[-1] // n_blades
    t, td, tdd = transform(n_blades, n_modes, psi, rotor_speed)
    qd_m = np.zeros_like(q_m) if q_m_dot is None else np.asarray(q_m_dot, dtype=float)
    qdd_m = np.zeros_like(q_m) if q_m_ddot is None else np.asarray(q_m_ddot, dtype=float)
    mv = lambda a, v: np.einsum("...ij,...j->...i", a, v)  # noqa: E731
    q = mv(t, q_m)
    qd = mv(t, qd_m) + mv(td, q_m)
    qdd = mv(t, qdd_m) + 2 * mv(td, qd_m) + mv(tdd, q_m)
    shape = q.shape[:-1] + (n_blades, n_modes)
    return q.reshape(shape), qd.reshape(shape), qdd.reshape(shape)


def multiblade_coordinates(q_g: np.ndarray, psi: float | np.ndarray) -> np.ndarray:
    """``q_M = T^-1 q_G`` (paper Eq. 7); ``q_g`` of shape (..., N, n_modes)."""
    q_g = np.asarray(q_g, dtype=float)
    n_blades, n_modes = q_g.shape[-2:]
    ti = inverse_transform(n_blades, n_modes, psi)
    return np.einsum("...ij,...j->...i", ti, q_g.reshape(q_g.shape[:-2] + (-1,)))


def multiblade_forces(f_g: np.ndarray, psi: float | np.ndarray) -> np.ndarray:
    """Multiblade generalised forces ``f_M = T^-1 f_G``; ``f_g`` of shape (..., N, n_modes)."""
    return multiblade_coordinates(f_g, psi)
