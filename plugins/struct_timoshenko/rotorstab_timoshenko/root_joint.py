"""Root joint at the hub radius: pitch bearing and optional flap/lag hinges.

The blade root node has no translation (the hub is rigid, paper sec. 5: "the
drive-train is assumed to be significantly stiffer than the blades").  Its
rotation is the sum of the joint rotations ``phi_j a_j`` of the joints that are
present; a joint absent from the rotor file is rigid.  Each joint carries a
torsional spring ``k_j`` (N m/rad) and damper ``c_j`` (N m s/rad); stiffness 0
is a free hinge.

Axes (hub frame of the blade): the pitch bearing turns nose up about the
pitch axis ``a_p``; a flap hinge turns the tip up (about ``-y``) and a lag
hinge turns it to lead (about ``+z``).  A hinge *inboard* of the pitch bearing
keeps these hub axes whatever the collective; one *outboard* of it turns with
the pitched blade (its axes are the pitched section axes ``-e2`` and ``e3``),
which is what distinguishes e.g. a soft-inplane hingeless rotor with an
outboard flexure from an articulated hub.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RootJoint", "root_joint"]

_KINDS = ("pitch", "flap", "lag")


@dataclass(frozen=True)
class RootJoint:
    """The joint dofs of one blade.

    Attributes
    ----------
    names : list of str
        Joint dof names, a subset of ``pitch``, ``flap``, ``lag``.
    axes : ndarray (n_joint, 3)
        Rotation axis of each joint dof, hub frame.
    stiffness, damping : ndarray (n_joint,)
        Spring (N m/rad) and damper (N m s/rad) constants.
    """

    names: list[str]
    axes: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray

    @property
    def root_map(self) -> np.ndarray:
        """Root node dofs ``[u, theta]`` (6) per joint dof, shape (6, n_joint)."""
        m = np.zeros((6, len(self.names)))
        m[3:] = self.axes.T
        return m


def root_joint(spec: dict | None, pitch_axis: np.ndarray, section_frame: np.ndarray) -> RootJoint:
    """Build the joint of a rotor file's ``structure.root_joint`` block.

    Parameters
    ----------
    spec : dict or None
        ``{pitch: {stiffness, damping}, flap: {stiffness, damping, position},
        lag: {...}}``; None or ``{}`` is a rigid (cantilevered) root.
    pitch_axis : ndarray (3,)
        Unit pitch-axis direction, hub frame.
    section_frame : ndarray (3, 3)
        Pitched section frame at the root, columns ``e1, e2, e3`` (hub frame).
    """
    spec = spec or {}
    names, axes, k, c = [], [], [], []
    for kind in _KINDS:
        joint = spec.get(kind)
        if joint is None:
            continue
        position = joint.get("position", "inboard")
        if kind == "pitch":
            axis = pitch_axis
        elif kind == "flap":
            axis = -section_frame[:, 1] if position == "outboard" else np.array([0.0, -1.0, 0.0])
        else:
            axis = section_frame[:, 2] if position == "outboard" else np.array([0.0, 0.0, 1.0])
        names.append(kind)
        axes.append(np.asarray(axis, dtype=float))
        k.append(float(joint.get("stiffness", 0.0)))
        c.append(float(joint.get("damping", 0.0)))
    return RootJoint(names, np.array(axes).reshape(-1, 3), np.array(k), np.array(c))
