"""Natural modes of a blade: eigen-solution, labels, ordering and normalisation.

The modes are those of ``M^-1 K`` (paper sec. 2, before Eq. 2): the rotating
stiffness (centrifugal stiffening, spin softening, propeller moment) is in
``K``; the Coriolis matrix is left to the modal damping matrix.  A mode is
labelled by where its kinetic energy sits, in the pitched section frame:
``flap`` (motion along e3 and rotation about e2), ``lag`` (along e2, about e3),
``torsion`` (about e1) and ``axial`` (along e1); the modes of each kind are
numbered in frequency order (``flap1``, ``flap2``, ``lag1``, ``torsion1``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from threadpoolctl import threadpool_limits

__all__ = ["Modes", "solve_modes", "energy_fractions", "label_modes", "normalise", "blade_modes"]

_KINDS = ("axial", "lag", "flap", "torsion")


@dataclass
class Modes:
    """Modes of the reduced blade model.

    Attributes
    ----------
    frequency : ndarray (n_mode,)
        Natural frequencies (Hz), increasing.
    vectors : ndarray (n_dof, n_mode)
        Reduced-dof mode shapes (columns).
    names : list of str
        ``flap1``, ``lag1``, ...
    """

    frequency: np.ndarray
    vectors: np.ndarray
    names: list[str]


def solve_modes(mass: np.ndarray, stiffness: np.ndarray, n_modes: int) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``n_modes`` eigenpairs of ``K v = w^2 M v`` (frequencies in Hz).

    Raises
    ------
    numpy.linalg.LinAlgError
        If the mass matrix is not positive definite and the stiffness is not
        either (no well-posed modal problem).
    """
    n = min(n_modes, mass.shape[0])
    try:
        # the divide-and-conquer driver: accurate for the stiff axial dofs (gvx's
        # default tolerance loses ~1e-5 relative on the low modes)
        w2, v = scipy.linalg.eigh(stiffness, mass, driver="gvd")
        w2, v = w2[:n], v[:, :n]
    except np.linalg.LinAlgError:
        # massless dofs: solve M v = mu K v, mu = 1 / w^2, largest mu first
        mu, v = scipy.linalg.eigh(mass, stiffness)
        order = np.argsort(-mu)[:n]
        w2, v = 1.0 / mu[order], v[:, order]
    freq = np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi) * np.sign(w2)
    return freq, v


def energy_fractions(vectors_full: np.ndarray, mass_full: np.ndarray, node_frames: np.ndarray) -> np.ndarray:
    """Kinetic-energy fraction per kind (axial, lag, flap, torsion), shape (n_mode, 4)."""
    n_node = node_frames.shape[0]
    # rotate each node's u and theta into its section frame: local = R^T global
    rt = np.zeros((6 * n_node, 6 * n_node))
    for i in range(n_node):
        r = node_frames[i]
        rt[6 * i: 6 * i + 3, 6 * i: 6 * i + 3] = r.T
        rt[6 * i + 3: 6 * i + 6, 6 * i + 3: 6 * i + 6] = r.T
    local = rt @ vectors_full
    m_local = rt @ mass_full @ rt.T
    contrib = local * (m_local @ local)  # per dof row
    contrib = contrib.reshape(n_node, 6, -1).sum(axis=0)  # (6, n_mode)
    kinds = np.vstack([
        contrib[0],               # axial: u1
        contrib[1] + contrib[5],  # lag: u2, theta3
        contrib[2] + contrib[4],  # flap: u3, theta2
        contrib[3],               # torsion: theta1
    ]).T
    total = np.abs(kinds).sum(axis=1, keepdims=True)
    return np.abs(kinds) / np.where(total > 0, total, 1.0)


def label_modes(fractions: np.ndarray) -> list[str]:
    """Names from the dominant kind, numbered per kind in the given (frequency) order."""
    count = dict.fromkeys(_KINDS, 0)
    names = []
    for row in fractions:
        kind = _KINDS[int(np.argmax(row))]
        count[kind] += 1
        names.append(f"{kind}{count[kind]}")
    return names


#: The tip component that fixes the sign of a mode of each kind: u_x, u_y (lead), u_z (flap up), theta_x (nose up).
_SIGN_COMPONENT = {"axial": 0, "lag": 1, "flap": 2, "torsion": 3}


def normalise(shapes: np.ndarray, radius: float, names: list[str] | None = None) -> np.ndarray:
    """Scale factors so that ``max(|u|/R, |theta|) = 1`` and the mode's own tip component is positive.

    With ``names`` (``flap1``, ``lag2``, ...) the sign is that of the tip
    component of the mode's kind, so a positive flap coordinate is flap up, a
    positive lag coordinate is lead (+y) and a positive torsion coordinate is
    nose up at every collective: the dominant component can change along a
    sweep (a flap mode of a soft-pitch-link blade twists more than it flaps at
    the tip), and a sign flip of the modal basis from one case to the next
    would scramble the mode tracking.  Without ``names`` the dominant tip
    component among the displacements and the twist decides.

    Parameters
    ----------
    shapes : ndarray (n_mode, n_point, 6)
        ``[u, theta]`` per mode at the points (stations), outermost last.
    radius : float
        Rotor radius R (m).
    names : list of str, optional
        Mode names from :func:`label_modes`.
    """
    scaled = shapes.copy()
    scaled[..., :3] /= radius
    amp = np.abs(scaled).max(axis=(1, 2))
    amp = np.where(amp > 0, amp, 1.0)
    tip = scaled[:, -1, :4]  # u_x/R, u_y/R, u_z/R and the twist theta_x: the slopes follow from u
    if names is None:
        comp = np.argmax(np.abs(tip), axis=1)
    else:
        comp = np.array([_SIGN_COMPONENT[name.rstrip("0123456789")] for name in names])
    sign = np.sign(tip[np.arange(tip.shape[0]), comp])
    sign = np.where(sign == 0, 1.0, sign)
    return sign / amp


def blade_modes(model, rotor_speed: float, n_modes: int) -> Modes:
    """Labelled modes of a :class:`~rotorstab_timoshenko.assembly.BladeModel` at ``rotor_speed`` (rad/s)."""
    with threadpool_limits(1):  # small dense problem: BLAS threading only costs here
        mass, _, stiffness = model.matrices(rotor_speed)
        freq, vec = solve_modes(mass, stiffness, n_modes)
        names = label_modes(energy_fractions(model.expand @ vec, model.m_full, model.section_axes_at_nodes()))
    return Modes(freq, vec, names)
