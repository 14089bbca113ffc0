"""Trim with the bem plugin through the core trim loop: convergence, and a clear error on divergence.

The structure is a test-local rigid blade on the Sharpe pitch-link spring (41.21 N m/rad at the hub,
paper sec. 5, workflows/rotors/sharpe.yaml): the elastic twist is uniform, phi = M_pitch / k, with
M_pitch the spanwise integral of the aerodynamic pitching moment about the pitch axis.  The trimmed
twist is then the root of the scalar equation phi k = M_pitch(phi), found independently with scipy's
brentq.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from scipy.optimize import brentq

from rotorstab.engine.trim import trim
from rotorstab.errors import TrimError
from rotorstab.kinematics import OperatingCondition, SectionLoads, SectionMotion
from rotorstab.roles import StructuralSolver
from rotorstab.rotor import Rotor
from rotorstab_bem.plugin import BEMAerodynamics
from rotorstab_bem.stations import stations_and_widths


class PitchSpringBlade(StructuralSolver):
    """A rigid blade twisting on a root torsional spring (test double of the structure role)."""

    name = "pitch_spring_blade"
    version = "0"
    options_schema = {"type": "object", "additionalProperties": False,
                      "properties": {"stiffness": {"type": "number", "default": 41.21,
                                                   "description": "pitch spring (N m/rad)"}}}

    def equilibrium(self, rotor, condition, stations, loads: SectionLoads) -> xr.Dataset:
        _, width = stations_and_widths(rotor.root_cutout, rotor.radius, stations.size)
        moment = float(loads.moment[0, :, 0] @ width)
        rot = np.zeros((stations.size, 3))
        rot[:, 0] = moment / self.options["stiffness"]
        attrs = {"units": "m", "long_name": "displacement"}
        return xr.Dataset({
            "displacement": (("station", "component"), np.zeros((stations.size, 3)), attrs),
            "rotation": (("station", "component"), rot, {"units": "rad", "long_name": "rotation"}),
            "root_torsion_moment": ((), moment, {"units": "N m", "long_name": "root torsion moment"}),
        })

    def linearize(self, rotor, condition, stations, loads):  # pragma: no cover - not used by trim
        raise NotImplementedError


ROTOR = Rotor.from_dict({"blades": 2, "hub_radius": 0.091, "blade_length": 0.87, "chord": 0.0864,
                         "airfoil": "naca0012", "pitch_axis": 0.35})
HOVER = OperatingCondition(rotor_speed=1000 * np.pi / 30, collective_pitch=np.radians(8.0))


def test_trim_converges_to_the_pitch_spring_equilibrium():
    aero = BEMAerodynamics()
    spring = PitchSpringBlade(stiffness=41.21)
    out = trim(ROTOR, HOVER, aero, spring, tolerance=1e-10, max_iterations=60)
    assert out.attrs["trim_iterations"] < 30
    phi = float(out["rotation"].sel(component="x").values[0])
    n = aero.stations(ROTOR).size

    def residual(p: float) -> float:
        rot = np.zeros((2, n, 3))
        rot[..., 0] = p
        ds = aero.steady(ROTOR, HOVER, SectionMotion(np.zeros((2, n, 3)), rot))
        return p * 41.21 - float(ds.aero_root_torsion_moment)

    # Reference: the scalar root of k phi = M_pitch(phi) (brentq), independent of the trim loop.
    phi_ref = brentq(residual, -0.2, 0.2, xtol=1e-14)
    assert phi == pytest.approx(phi_ref, rel=1e-6, abs=1e-9)
    # The lift ahead of the pitch axis (x_pa = 0.35 > 0.25) twists the blade nose up.
    assert phi > 0
    assert float(out.thrust) > float(aero.steady(ROTOR, HOVER, SectionMotion.zeros(2, n)).thrust)


def test_trim_reports_torsional_divergence():
    # A spring far softer than the aerodynamic stiffness dM/dphi: static torsional divergence.
    with pytest.raises(TrimError, match="converge|diverge"):
        trim(ROTOR, HOVER, BEMAerodynamics(), PitchSpringBlade(stiffness=0.5), tolerance=1e-10,
             max_iterations=30)
