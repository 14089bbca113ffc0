"""The blade as the kernel sees it: station arrays, polar arrays and flow constants."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotorstab.airfoil import load_polar
from rotorstab.kinematics import OperatingCondition, SectionMotion
from rotorstab.rotor import Rotor
from rotorstab.section_frame import SectionFrame, UndeformedSections, section_frame, undeformed_sections

from .polar_lookup import PolarArrays, polar_arrays
from .stations import stations_and_widths

__all__ = ["BladeGeometry", "blade_frame", "frame_arrays"]


@dataclass(frozen=True)
class BladeGeometry:
    """Stations and everything constant during a run.

    Attributes
    ----------
    r, width, chord : ndarray (n_station,)
        Radius (m), panel width (m), chord (m).
    x_pa : float
        Pitch axis, fraction of chord from the leading edge.
    sections : UndeformedSections
        The undeformed, pitched sections at ``r`` (the core's definition: collective,
        twist, precone and droop).
    """

    n_blade: int
    radius: float
    root: float
    r: np.ndarray
    width: np.ndarray
    chord: np.ndarray
    x_pa: float
    sections: UndeformedSections
    polar: PolarArrays
    omega: float
    climb: float
    rho: float
    nu: float
    sound_speed: float

    @classmethod
    def build(cls, rotor: Rotor, condition: OperatingCondition, n_station: int, spacing: str) -> BladeGeometry:
        r, width = stations_and_widths(rotor.root_cutout, rotor.radius, n_station, spacing)
        return cls(
            n_blade=rotor.blades,
            radius=rotor.radius,
            root=rotor.root_cutout,
            r=r,
            width=width,
            chord=np.ascontiguousarray(rotor.chord(r), dtype=float),
            x_pa=float(rotor.pitch_axis),
            sections=undeformed_sections(rotor, condition.collective_pitch, r),
            polar=polar_arrays(load_polar(rotor.airfoil)),
            omega=float(condition.rotor_speed),
            climb=float(condition.climb_speed),
            rho=float(condition.air_density),
            nu=float(condition.kinematic_viscosity),
            sound_speed=float(condition.speed_of_sound),
        )

    @property
    def disk_area(self) -> float:
        """pi R^2 (m^2)."""
        return float(np.pi * self.radius**2)

    @property
    def coefficient_scale(self) -> float:
        """rho pi R^2 (Omega R)^2 (N), the thrust-coefficient divisor."""
        return self.rho * self.disk_area * (self.omega * self.radius) ** 2


def frame_arrays(frame: SectionFrame) -> tuple[np.ndarray, ...]:
    """The frame arrays the kernels read (axes, velocities, angular velocity, pitch rate and its rate), contiguous."""
    return tuple(np.ascontiguousarray(a, dtype=float) for a in (
        frame.axes, frame.velocity, frame.velocity_rate, frame.angular_velocity, frame.pitch_rate,
        frame.pitch_acceleration))


def blade_frame(g: BladeGeometry, motion: SectionMotion, n_blade: int) -> SectionFrame:
    """The deformed sections of ``motion`` (1 or ``n_blade`` blades) on ``n_blade`` blades."""
    n_station = g.r.size
    if motion.n_station != n_station:
        raise ValueError(f"the motion has {motion.n_station} stations; the bem plugin uses {n_station} "
                         "(call stations(rotor) for the radii)")
    if motion.n_blade not in (1, n_blade):
        raise ValueError(f"the motion has {motion.n_blade} blades; expected 1 or {n_blade}")
    if motion.n_blade != n_blade:
        motion = SectionMotion(*(np.broadcast_to(getattr(motion, name), (n_blade, n_station, 3)) for name in (
            "displacement", "rotation", "velocity", "angular_velocity", "acceleration", "angular_acceleration")))
    return section_frame(motion, g.sections, g.omega)
