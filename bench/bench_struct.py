"""Benchmark of the structural plugin: blade modes at one speed and a 50-speed Campbell diagram.

Goals (issue 3): a 20-element blade's modes at one speed in under 50 ms
(model assembly included), a 50-speed Campbell diagram in under 2 s.

    python bench/bench_struct.py
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path

import numpy as np
import yaml

from rotorstab.engine.campbell import campbell
from rotorstab.rotor import Rotor
from rotorstab_timoshenko.assembly import BladeModel
from rotorstab_timoshenko.modes import blade_modes
from rotorstab_timoshenko.plugin import TimoshenkoStructure

ROTOR = Path(__file__).resolve().parents[1] / "workflows" / "rotors" / "sharpe.yaml"


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    rotor = Rotor.from_dict(yaml.safe_load(ROTOR.read_text()))
    omega = 1000.0 * 2 * np.pi / 60
    assert rotor.structure.get("elements", 20) == 20
    blade_modes(BladeModel(rotor), omega, 6)  # warm-up (imports, caches)
    t_modes = _best(lambda: blade_modes(BladeModel(rotor), omega, 6), 7)
    speeds = np.linspace(0.0, omega, 50)

    def run_campbell():
        campbell(rotor, TimoshenkoStructure(), speeds)  # a fresh plugin: model assembly included

    t_campbell = _best(run_campbell, 3)

    # equilibrium + linearisation under hover-like loads (no goal; for the trim loop's budget)
    from rotorstab import OperatingCondition, SectionLoads

    stations = np.linspace(0.12, 0.95, 30)
    loads = SectionLoads.zeros(1, stations.size)
    q = 0.5 * 1.225 * (omega * stations) ** 2 * rotor.chord(stations)
    loads.force[0, :, 2] = 0.5 * q  # c_l = 0.5
    cond = OperatingCondition(omega, np.radians(6.0))

    def run_static(warm: bool):
        plugin = TimoshenkoStructure()
        plugin.equilibrium(rotor, cond, stations, loads)
        if warm:
            return lambda: plugin.equilibrium(rotor, cond, stations, loads)
        return None

    t_cold = _best(lambda: run_static(False), 2)
    warm_call = run_static(True)
    t_warm = _best(warm_call, 3)
    plugin = TimoshenkoStructure()
    t_lin = _best(lambda: plugin.linearize(rotor, cond, stations, loads), 2)
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cpus, python {platform.python_version()}")
    print(f"blade modes, 20 elements, one speed (assembly + eigen): {1e3 * t_modes:8.2f} ms   "
          f"goal 50 ms   ratio {t_modes / 0.050:.3f}")
    print(f"Campbell diagram, 50 speeds:                            {t_campbell:8.3f} s    "
          f"goal 2 s     ratio {t_campbell / 2.0:.3f}")
    print(f"nonlinear equilibrium, c_l = 0.5 hover loads: cold {t_cold:.3f} s, warm-started {1e3 * t_warm:.1f} ms; "
          f"linearize about it {t_lin:.3f} s (no goal)")


if __name__ == "__main__":
    main()
