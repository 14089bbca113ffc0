"""Common-pole rational matrix approximation by relaxed vector fitting.

Fits Eq. (9) in pole-residue form (:class:`rotorstab_rma.realisation.RationalModel`)::

    H(s) = s^2 A2 + s A1 + A0 + sum_k R_k / (s - p_k)

with one set of poles shared by all elements of H, by the relaxed vector
fitting of Gustavsen & Semlyen (1999, IEEE Trans. Power Delivery 14(3)) and
Gustavsen (2006, IEEE TPWRD 21(3)), with the fast QR-based pole identification
of Deschrijver et al. (2008, IEEE MWCL 18(6)):

1. *Pole relocation.*  With the current poles ``a_k`` solve the linear least
   squares problem ``sigma(s) H_ij(s) = sum c_ijk phi_k + P(s) e_ij`` with
   ``sigma(s) = d + sum c~_k phi_k`` common to all elements (``phi_k``: real
   partial-fraction basis, conjugate pairs combined; ``P = [1, s, s^2]``);
   the relaxation row ``Re sum_f sigma(s_f) = N_f`` fixes the scale.  The
   zeros of ``sigma`` are the new poles, eig(A - b c~^T / d).  Unstable poles
   are flipped into the left half plane (Re p -> -|Re p|).  Optionally
   (:func:`constrain_poles`) poles below a damping-ratio floor are moved onto
   it at every relocation, the same kind of enforcement as the flip, and
   poles far above the band are pulled back to a largest magnitude before
   the residue fit.
2. *Residues.*  With the final poles, each element's residues and polynomial
   terms follow from a linear least squares fit.

Every row is multiplied by ``sqrt(weight)``: the cost is
``sum_f w_ij(f) |H_fit - H|^2``, with ``w`` the coherence by default.  The
Laplace variable is scaled by the band's highest angular frequency for
conditioning; poles, residues and polynomial terms are scaled back.
"""

from __future__ import annotations

import numpy as np

from .realisation import RationalModel, pair_poles

__all__ = ["partial_fraction_basis", "initial_poles", "constrain_poles", "vector_fit", "fit_residues"]


def partial_fraction_basis(s: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Real-coefficient partial-fraction basis (``n_s, n_p``), complex valued.

    A real pole gives ``1/(s - p)``; a pair ``p, conj(p)`` gives
    ``1/(s-p) + 1/(s-conj p)`` and ``j/(s-p) - j/(s-conj p)``, so that real
    coefficients ``c1, c2`` mean the residue ``c1 + j c2`` at ``p``.
    """
    n = len(poles)
    phi = np.empty((len(s), n), dtype=complex)
    k = 0
    while k < n:
        p = poles[k]
        if p.imag == 0.0:
            phi[:, k] = 1.0 / (s - p)
            k += 1
        else:
            a = 1.0 / (s - p)
            b = 1.0 / (s - np.conj(p))
            phi[:, k] = a + b
            phi[:, k + 1] = 1j * a - 1j * b
            k += 2
    return phi


def _basis_realisation(poles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Real (A, b) with ``c^T (sI - A)^-1 b = sum c_k phi_k`` (Gustavsen & Semlyen, 1999, App.)."""
    n = len(poles)
    a = np.zeros((n, n))
    b = np.zeros(n)
    k = 0
    while k < n:
        p = poles[k]
        if p.imag == 0.0:
            a[k, k] = p.real
            b[k] = 1.0
            k += 1
        else:
            a[k:k + 2, k:k + 2] = [[p.real, p.imag], [-p.imag, p.real]]
            b[k] = 2.0
            k += 2
    return a, b


def initial_poles(n_poles: int, omega_min: float, omega_max: float) -> np.ndarray:
    """Starting poles (1/s): lightly damped pairs ``-w/100 +- j w`` spread over the band.

    An odd count adds one real pole at ``-sqrt(omega_min omega_max)``.
    """
    n_pairs = n_poles // 2
    out: list[complex] = []
    if n_pairs:
        betas = np.linspace(omega_min, omega_max, n_pairs + 2)[1:-1] if n_pairs > 1 else \
            np.array([np.sqrt(omega_min * omega_max)])
        for beta in betas:
            out += [complex(-beta / 100.0, beta), complex(-beta / 100.0, -beta)]
    if n_poles % 2:
        out.append(complex(-np.sqrt(omega_min * omega_max), 0.0))
    return pair_poles(np.array(out, dtype=complex))


def constrain_poles(poles: np.ndarray, damping_floor: float = 0.0,
                    magnitude_max: float | None = None) -> np.ndarray:
    """Stability, damping-floor and magnitude enforcement of relocated poles.

    Parameters
    ----------
    poles : numpy.ndarray
        Poles (any units of 1/s, e.g. scaled by the band's top angular frequency).
    damping_floor : float
        Smallest damping ratio ``-Re p / |p|`` (1).  A complex pole below it
        keeps its imaginary part (the frequency of the feature it fits) and
        gets ``Re p = -zeta_min |Im p| / sqrt(1 - zeta_min^2)``, i.e. lands on
        the floor.  0 only flips unstable poles (Gustavsen & Semlyen 1999).
    magnitude_max : float, optional
        Largest ``|p|`` (same units as ``poles``); a pole beyond it is scaled
        back onto it along its own direction.  A pole far above the band adds
        only ``-R/p (1 + s/p + s^2/p^2 + ...)`` there, the same columns as A0,
        A1, A2: its residue is then ill-determined and huge.

    Returns
    -------
    numpy.ndarray
        The constrained poles, paired (:func:`~rotorstab_rma.realisation.pair_poles`).
    """
    p = np.asarray(poles, dtype=complex)
    p = np.where(p.real > 0.0, -p.real + 1j * p.imag, p)
    if magnitude_max is not None and magnitude_max > 0.0:
        mag = np.abs(p)
        p = np.where(mag > magnitude_max, p * (magnitude_max / np.maximum(mag, 1e-300)), p)
    if damping_floor > 0.0:
        z = min(float(damping_floor), 0.999)
        mag = np.maximum(np.abs(p), 1e-300)
        low = (p.imag != 0.0) & (-p.real / mag < z)
        re_floor = -z * np.abs(p.imag) / np.sqrt(1.0 - z * z)
        p = np.where(low, re_floor + 1j * p.imag, p)
    return pair_poles(p)


def _real_rows(m: np.ndarray) -> np.ndarray:
    return np.concatenate([m.real, m.imag], axis=0)


def _poly_matrix(s: np.ndarray, terms: tuple[int, ...]) -> np.ndarray:
    return np.column_stack([s**k for k in terms]) if terms else np.zeros((len(s), 0), complex)


def _relocate(s: np.ndarray, h: np.ndarray, sw: np.ndarray, poles: np.ndarray,
              terms: tuple[int, ...], damping_floor: float = 0.0,
              magnitude_max: float | None = None) -> np.ndarray:
    """One relaxed pole-relocation step on scaled data; returns new (constrained, paired) poles."""
    n_f, n_out, n_in = h.shape
    n = len(poles)
    phi = partial_fraction_basis(s, poles)
    poly = _poly_matrix(s, terms)
    n_lin = n + poly.shape[1]
    base = np.hstack([phi, poly])
    sig_basis = np.hstack([phi, np.ones((n_f, 1))])
    rows = []
    scale_sq = 0.0
    for i in range(n_out):
        for j in range(n_in):
            w = sw[:, i, j]
            if not np.any(w > 0.0):
                continue
            hij = h[:, i, j]
            block = np.hstack([w[:, None] * base, -(w * hij)[:, None] * sig_basis])
            blk = _real_rows(block)
            r = np.linalg.qr(blk, mode="r")
            rows.append(r[n_lin:n_lin + n + 1, n_lin:])
            scale_sq += float(np.sum(np.abs(w * hij) ** 2))
    scale = np.sqrt(scale_sq) / n_f
    relax = scale * np.concatenate([np.sum(phi.real, axis=0), [float(n_f)]])
    mat = np.vstack(rows + [relax[None, :]])
    rhs = np.zeros(mat.shape[0])
    rhs[-1] = scale * n_f
    col = np.linalg.norm(mat, axis=0)
    col[col == 0.0] = 1.0
    x = np.linalg.lstsq(mat / col, rhs, rcond=None)[0] / col
    c_t, d_t = x[:n], x[n]
    if abs(d_t) < 1e-8:
        d_t = np.copysign(1e-8, d_t if d_t != 0.0 else 1.0)
    a, b = _basis_realisation(poles)
    new = np.linalg.eigvals(a - np.outer(b, c_t) / d_t)
    return constrain_poles(new, damping_floor, magnitude_max)


def fit_residues(
    s: np.ndarray,
    h: np.ndarray,
    weight: np.ndarray,
    poles: np.ndarray,
    terms: tuple[int, ...] = (0, 1, 2),
) -> RationalModel:
    """Residues and polynomial terms for given poles: weighted linear least squares per element.

    Parameters
    ----------
    s : numpy.ndarray
        ``(n_f,)`` Laplace variable ``j omega`` (1/s).
    h : numpy.ndarray
        ``(n_f, n_out, n_in)`` complex frequency response.
    weight : numpy.ndarray
        ``(n_f, n_out, n_in)`` weights of the squared error (>= 0).
    poles : numpy.ndarray
        Poles (1/s), paired (:func:`~rotorstab_rma.realisation.pair_poles`).
    terms : tuple of int
        Powers of ``s`` of the polynomial part (subset of 0, 1, 2).

    Returns
    -------
    RationalModel
    """
    n_f, n_out, n_in = h.shape
    poles = pair_poles(poles)
    n = len(poles)
    scale = float(np.max(np.abs(s.imag))) or 1.0
    ss = s / scale
    ps = poles / scale
    base = np.hstack([partial_fraction_basis(ss, ps), _poly_matrix(ss, terms)])
    res = np.zeros((n, n_out, n_in), complex)
    poly = np.zeros((3, n_out, n_in))
    sw = np.sqrt(np.maximum(weight, 0.0))
    for i in range(n_out):
        for j in range(n_in):
            w = sw[:, i, j]
            if not np.any(w > 0.0):
                continue
            x = np.linalg.lstsq(_real_rows(w[:, None] * base), _real_rows(w * h[:, i, j]), rcond=None)[0]
            c = x[:n]
            k = 0
            while k < n:
                if ps[k].imag == 0.0:
                    res[k, i, j] = c[k]
                    k += 1
                else:
                    res[k, i, j] = c[k] + 1j * c[k + 1]
                    res[k + 1, i, j] = c[k] - 1j * c[k + 1]
                    k += 2
            for m, power in enumerate(terms):
                poly[power, i, j] = x[n + m]
    # back to unscaled s: R'/(s' - p') = scale R' / (s - p); e_k s'^k = e_k / scale^k s^k
    return RationalModel(
        poles=poles, residues=res * scale,
        a0=poly[0], a1=poly[1] / scale, a2=poly[2] / scale**2,
    )


def vector_fit(
    s: np.ndarray,
    h: np.ndarray,
    weight: np.ndarray,
    n_poles: int,
    terms: tuple[int, ...] = (0, 1, 2),
    iterations: int = 30,
    start_poles: np.ndarray | None = None,
    tolerance: float = 1e-10,
    damping_floor: float = 0.0,
    magnitude_max: float | None = None,
) -> RationalModel:
    """Common-pole RMA of a sampled frequency-response matrix (relaxed vector fitting).

    Parameters
    ----------
    s : numpy.ndarray
        ``(n_f,)`` Laplace variable ``j omega`` (1/s), ``omega > 0``.
    h : numpy.ndarray
        ``(n_f, n_out, n_in)`` complex frequency response (force units).
    weight : numpy.ndarray
        ``(n_f, n_out, n_in)`` weights of the squared error (coherence by default).
    n_poles : int
        Number of poles (a conjugate pair counts two).
    terms : tuple of int
        Polynomial powers of ``s`` (Eq. 9 has 0, 1 and 2).
    iterations : int
        Maximum number of pole relocations.
    start_poles : numpy.ndarray, optional
        Starting poles (1/s); default :func:`initial_poles` over the band.
    tolerance : float
        Stop when the largest relative pole change is below this.
    damping_floor : float
        Smallest damping ratio of a complex pole (1), enforced at every
        relocation (:func:`constrain_poles`); 0: stability only.
    magnitude_max : float, optional
        Largest pole magnitude as a multiple of the band's highest angular
        frequency (1), enforced on the final poles before the residue fit;
        None: unbounded.

    Returns
    -------
    RationalModel
        Stable poles, residues, A0, A1, A2 (unscaled, SI).
    """
    scale = float(np.max(np.abs(s.imag))) or 1.0
    ss = s / scale
    sw = np.sqrt(np.maximum(weight, 0.0))
    if n_poles > 0:
        if start_poles is None:
            om = np.abs(s.imag)
            lo = max(float(om.min()), 1e-3 * float(om.max()))
            poles = initial_poles(n_poles, lo / scale, float(om.max()) / scale)
        else:
            poles = pair_poles(np.asarray(start_poles, dtype=complex) / scale)
        for _ in range(iterations):
            new = _relocate(ss, h, sw, poles, tuple(terms), damping_floor)
            done = len(new) == len(poles) and np.max(
                np.abs(np.sort_complex(new) - np.sort_complex(poles)) / np.maximum(np.abs(new), 1e-12)
            ) < tolerance
            poles = new
            if done:
                break
        # the magnitude bound only after the relocations: the iteration may pass through far poles on its
        # way (from the lightly damped starting poles) and clipping them there would change where it goes
        poles = constrain_poles(poles, damping_floor, magnitude_max) * scale
    else:
        poles = np.zeros(0, complex)
    return fit_residues(s, h, weight, poles, tuple(terms))
