"""bem in the core's loops with the Timoshenko structure: trim, then prescribed multiblade motion.

Slow (numba compilation of two plugins and a trim with the beam model).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from rotorstab.engine.marching import prescribed_response
from rotorstab.engine.registry import Registry
from rotorstab.engine.schema import apply_defaults
from rotorstab.engine.trim import steady_loads, trim
from rotorstab.kinematics import OperatingCondition
from rotorstab.rotor import Rotor
from rotorstab_bem.plugin import BEMAerodynamics

pytestmark = pytest.mark.slow


def _structure():
    reg = Registry()
    reg.load_entry_points()
    if "timoshenko" not in reg.plugins["structure"]:
        pytest.skip("the timoshenko structural plugin is not registered")
    cls = reg.plugins["structure"]["timoshenko"].cls
    return cls(**apply_defaults(cls.options_schema, {}))


def test_trim_and_prescribed_multiblade_response():
    from rotorstab.engine.pipeline import multiblade_structure

    structure = _structure()
    # A Sharpe-sized blade with assumed uniform properties (not the calibrated rotor file).
    st = dict(elements=12, mass_per_length=0.25,
              stiffness=dict(EA=1e7, GA2=1e6, GA3=1e6, GJ=5.0, EI_flap=8.0, EI_lag=300.0),
              inertia=dict(flap=1e-6, lag=5e-5))
    rotor = Rotor.from_dict(dict(blades=2, hub_radius=0.091, blade_length=0.87, chord=0.0864,
                                 airfoil="naca0012", structure=st))
    cond = OperatingCondition(rotor_speed=1000 * np.pi / 30, collective_pitch=np.radians(8.0))
    aero = BEMAerodynamics()
    trimmed = trim(rotor, cond, aero, structure, tolerance=1e-9)
    assert trimmed.attrs["trim_iterations"] < 20
    modal = structure.linearize(rotor, cond, aero.stations(rotor), steady_loads(trimmed))
    mb = multiblade_structure(modal, 2, cond.rotor_speed)
    coords = [str(c) for c in mb.coordinate.values]
    dt = np.radians(5.0) / cond.rotor_speed
    t = np.arange(int(1.0 / dt)) * dt
    q = np.zeros((t.size, len(coords)))
    j = coords.index("lag1_collective")
    w = 2 * np.pi * 20.0
    q[:, j] = 1e-3 * np.sin(w * t)
    qd = np.zeros_like(q)
    qdd = np.zeros_like(q)
    qd[:, j] = 1e-3 * w * np.cos(w * t)
    qdd[:, j] = -1e-3 * w * w * np.sin(w * t)

    def run(scale: float) -> np.ndarray:
        exc = xr.Dataset({"q": (("time", "coordinate"), scale * q), "q_dot": (("time", "coordinate"), scale * qd),
                          "q_ddot": (("time", "coordinate"), scale * qdd)},
                         coords={"time": t, "coordinate": coords})
        return prescribed_response(rotor, cond, aero, mb, trimmed, exc, dt).force.transpose("time", "output").values

    f = run(1.0)
    f0 = run(0.0)
    collective = [i for i, c in enumerate(coords) if c.endswith("_collective")]
    differential = [i for i, c in enumerate(coords) if c.endswith("_differential")]
    peak = np.abs(f[:, collective]).max()
    assert peak > 0
    # Isotropic rotor in hover: a collective motion forces no differential coordinate (exact symmetry).
    assert np.abs(f[:, differential]).max() < 1e-9 * peak
    # No motion about the trim, no perturbation force (the simulation starts at the trimmed steady state).
    assert np.abs(f0).max() < 1e-6 * peak
    # Small-amplitude linearity: half the motion, half the force (to second order in the amplitude).
    f_half = run(0.5)
    np.testing.assert_allclose(2 * f_half[:, collective], f[:, collective], atol=2e-3 * peak)
