"""Lag and flap damping of the whole chain against an independent rigid-blade flap-lag model (issue 11).

The case: a stiff uniform blade (0.25 kg/m, R = 0.9615 m, hub offset 0.091 m, chord 0.0864 m) on root
flap and lag springs (non-rotating 5.22 / 23.79 Hz as a rigid blade), 1000 rpm; the BEM plugin with
uniform frozen inflow, quasi-steady sections without apparent mass, no tip or root loss, no
compressibility, a linear analytic airfoil (cl = 5.73 alpha, cd = 0.0079).  Springs outboard of the pitch
bearing (they turn with the pitch, Rc = 1) and inboard (fixed in the hub, Rc = 0), 2 and 4 blades.

The reference is ``tests/references/rigid_flap_lag.py``: Lagrange's equations of the rigid blade derived with sympy
from the exact kinematics, the same quasi-steady strip aerodynamics as written in docs/kinematics.md, and
the root rotation in three conventions (lag then flap, flap then lag, rotation vector).  It shares no code
with rotorstab.  rotorstab's root joint is a rotation vector with the springs on its components
(docs/kinematics.md), so the ``rotation_vector`` column is the one the pipeline must reproduce: 3 % on the
lag decay rate, 2 % on the flap decay rate, 0.5 % on both frequencies (issue 11).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import signal

import rotorstab
from references.rigid_flap_lag import RigidBlade, rigid_flap_lag, spring_constant
from rotorstab.engine import marching
from rotorstab.engine.pipeline import multiblade_structure
from rotorstab.engine.registry import get_registry
from rotorstab.engine.trim import steady_loads, trim
from rotorstab.kinematics import OperatingCondition
from rotorstab.rotor import Rotor

MASS, HUB, LENGTH, CHORD = 0.25, 0.091, 0.8705, 0.0864
K_FLAP = spring_constant(5.22, MASS, LENGTH)
K_LAG = spring_constant(23.79, MASS, LENGTH)
COLLECTIVES = [0.0, 3.0, 6.0, 9.0, 12.0]
RPM = 1000.0

AERO = {"plugin": "bem", "stations": 30, "inflow": "uniform", "dynamic_inflow": "none",
        "section_model": "quasi_steady", "apparent_mass": False, "tip_loss": False, "root_loss": False,
        "compressibility": False, "swirl": False}


def rotor_data(springs: str, blades: int) -> dict:
    """The stiff blade on root springs: bending and torsion 4 orders stiffer than the springs' modes."""
    return {
        "name": f"rigid_flap_lag_{springs}_{blades}", "blades": blades, "hub_radius": HUB, "blade_length": LENGTH,
        "chord": CHORD, "airfoil": {"lift_slope": 5.73, "cd0": 0.0079}, "pitch_axis": 0.25,
        "structure": {
            "elements": 10, "mass_per_length": MASS,
            "stiffness": {"EA": 1e8, "GA2": 1e8, "GA3": 1e8, "EI_flap": 1e6, "EI_lag": 1e6, "GJ": 1e6},
            # a line mass: section inertia 1e-6 kg m changes the rigid modes by < 2e-5
            "inertia": {"flap": 1e-6, "lag": 1e-6},
            "root_joint": {"flap": {"stiffness": K_FLAP, "position": springs},
                           "lag": {"stiffness": K_LAG, "position": springs}},
            "damping": {"type": "none"},
        },
    }


def reference_blade(blades: int) -> RigidBlade:
    return RigidBlade(n_blades=blades, hub_radius=HUB, radius=HUB + LENGTH, root_cutout=HUB, chord=CHORD,
                      mass_per_length=MASS, flap_stiffness=K_FLAP, lag_stiffness=K_LAG,
                      rotor_speed=RPM * np.pi / 30.0)


def run_sweep(tmp_path: Path, springs: str, blades: int, collectives: list[float], workers: int):
    """``rotorstab run`` of the case at ``collectives`` (degree): trim, structure, chirps, RMA, eigenproblem."""
    folder = tmp_path / f"{springs}_{blades}"
    folder.mkdir()
    (folder / "rotor.yaml").write_text(yaml.safe_dump(rotor_data(springs, blades)))
    workflow = {
        "name": f"rigid_{springs}_{blades}", "rotor": "rotor.yaml",
        "condition": {"rotor_speed": RPM, "collective_pitch": 6.0, "air_density": 1.225, "speed_of_sound": 340.3},
        "sweep": {"parameter": "collective_pitch", "values": collectives},
        "models": {"aerodynamics": AERO, "structure": {"plugin": "timoshenko"},
                   "identifier": {"plugin": "rma", "duration": 4.0, "estimator": "transient"},
                   "stability": {"plugin": "eigen"}},
        "identification": {"azimuth_step": 5, "modes": ["flap1", "lag1"]},
        "output": {"directory": "out", "plots": False},
    }
    (folder / "workflow.yaml").write_text(yaml.safe_dump(workflow, sort_keys=False))
    return rotorstab.run(folder / "workflow.yaml", out=folder / "out", workers=workers, plots=False).results


def collective_poles(results, k: int) -> dict[str, complex]:
    case = results.isel(collective_pitch=k)
    lam = case["eigenvalue_real"].values + 1j * case["eigenvalue_imag"].values
    return {str(label): complex(v) for label, v in zip(case["mode_label"].values, lam, strict=True)}


def compare(results, springs: str, blades: int) -> list[str]:
    """Rows of the comparison table; asserts the issue's tolerances against the rotation-vector model."""
    rows, failures = [], []
    for k, pitch in enumerate(results["collective_pitch"].values):
        chain = collective_poles(results, k)
        ref = {conv: rigid_flap_lag(reference_blade(blades), np.radians(pitch), conv, springs)
               for conv in ("rotation_vector", "lag_flap", "flap_lag")}
        for mode in ("lag", "flap"):
            lam = chain[f"{mode}1_collective"]
            r = ref["rotation_vector"][mode]
            decay_err = -lam.real / r["decay_rate"] - 1.0
            freq_err = lam.imag / (2 * np.pi) / r["frequency"] - 1.0
            rows.append(f"{springs:8s} N={blades} {pitch:4.1f} deg {mode:4s}: rotorstab decay {-lam.real:8.4f} 1/s "
                        f"{lam.imag / (2 * np.pi):7.3f} Hz | rotation vector {r['decay_rate']:8.4f} 1/s "
                        f"{r['frequency']:7.3f} Hz ({100 * decay_err:+.2f} %, {100 * freq_err:+.3f} %) | "
                        f"lag-flap {ref['lag_flap'][mode]['decay_rate']:8.4f} flap-lag "
                        f"{ref['flap_lag'][mode]['decay_rate']:8.4f}")
            # reference: the rigid-blade flap-lag model in the structure's convention (issue 11 tolerances)
            limit = 0.03 if mode == "lag" else 0.02
            if abs(decay_err) > limit or abs(freq_err) > 0.005:
                failures.append(rows[-1])
    print("\n".join(rows))
    assert not failures, "\n".join(failures)
    return rows


def test_lag_damping_matches_rigid_blade_model_one_case(tmp_path: Path) -> None:
    """Outboard springs, 2 blades, 6 deg (the default run's quick check of the sweep below)."""
    compare(run_sweep(tmp_path, "outboard", 2, [6.0], workers=0), "outboard", 2)


@pytest.mark.slow
@pytest.mark.parametrize("springs", ["outboard", "inboard"])
@pytest.mark.parametrize("blades", [2, 4])
def test_lag_damping_matches_rigid_blade_model(tmp_path: Path, springs: str, blades: int) -> None:
    """The sweep 0, 3, 6, 9, 12 deg for both spring placements and 2 and 4 blades."""
    compare(run_sweep(tmp_path, springs, blades, COLLECTIVES, workers=2), springs, blades)


def decay_fit(x: np.ndarray, time: np.ndarray, frequency: float, start: float, cycles: int = 6) -> float:
    """Decay rate (1/s) by moving-block analysis (Hammond & Doggett 1975): minus the slope of ln|F(t0)|,
    the Fourier amplitude at the modal frequency of a block of ``cycles`` periods starting at t0."""
    dt = float(time[1] - time[0])
    n_block = int(round(cycles / frequency / dt))
    starts = np.flatnonzero((time >= start) & (time + n_block * dt <= time[-1]))
    kernel = np.exp(-2j * np.pi * frequency * np.arange(n_block) * dt)
    amp = np.array([abs(np.dot(x[i:i + n_block], kernel)) for i in starts])
    return -float(np.polyfit(time[starts], np.log(amp), 1)[0])


@pytest.mark.slow
def test_lag_transient_decay_matches_eigenvalue(tmp_path: Path) -> None:
    """Time-domain cross-check: the nonlinear coupled marching (structure modal equations with the BEM
    loads in the loop, ``coupled_response``) released from a small collective lag rate; the moving-block
    decay rate of the lag record against the chain's lag1_collective eigenvalue of the same case (outboard
    springs, 2 blades, 9 deg), 3 % (issue 11)."""
    pitch = 9.0
    chain = collective_poles(run_sweep(tmp_path, "outboard", 2, [pitch], workers=0), 0)["lag1_collective"]
    rotor = Rotor.from_dict(rotor_data("outboard", 2))
    omega = RPM * np.pi / 30.0
    condition = OperatingCondition(rotor_speed=omega, collective_pitch=np.radians(pitch), air_density=1.225,
                                   speed_of_sound=340.3)
    reg = get_registry()
    aero = reg.create("aerodynamics", "bem", {k: v for k, v in AERO.items() if k != "plugin"})
    structure = reg.create("structure", "timoshenko", {})
    trimmed = trim(rotor, condition, aero, structure, tolerance=1e-9)
    modal = structure.linearize(rotor, condition, trimmed["station"].values, steady_loads(trimmed))
    model = multiblade_structure(modal, 2, omega, ["flap1", "lag1"])
    # a quarter of the chain's 5 deg step: the staggered coupling's error is first order in the step
    step = np.radians(1.25) / omega
    out = marching.coupled_response(rotor, condition, aero, model, trimmed, {"lag1_collective": 0.05}, 4.0, step)
    time = out["time"].values
    x = out["q"].sel(coordinate="lag1_collective").values
    # the flap content (16 Hz) the Coriolis and aerodynamic couplings put in the record
    sos = signal.butter(4, [20.0, 30.0], btype="band", fs=1.0 / step, output="sos")
    x = signal.sosfiltfilt(sos, x - np.mean(x[-200:]))
    fitted = decay_fit(x, time, chain.imag / (2 * np.pi), start=0.3)
    print(f"lag decay: transient {fitted:.4f} 1/s, chain eigenvalue {-chain.real:.4f} 1/s")
    # reference: the chain's eigenvalue; issue 11: 3 %
    assert abs(fitted / -chain.real - 1.0) < 0.03
