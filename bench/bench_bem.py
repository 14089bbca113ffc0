"""Benchmark of the bem plugin's time marching (issue 4).

Goal: one 10 s prescribed-motion simulation of a 2-bladed rotor, 30 stations,
5 degree azimuth step at 1000 rpm (12 000 steps), in under 5 s on one core.
The motion is a chirp-like prescribed motion of flap, lag and torsion shapes
on both blades, built as a new ``SectionMotion`` every step as a caller would.
Default plugin options (annular BEM, Pitt-Peters inflow, unsteady sections).

Run: ``python bench/bench_bem.py``
"""

from __future__ import annotations

import os
import platform
import time

import numpy as np

from rotorstab.kinematics import OperatingCondition, SectionMotion
from rotorstab.rotor import Rotor
from rotorstab_bem.plugin import BEMAerodynamics

GOAL_SECONDS = 5.0


def main() -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    rotor = Rotor.from_dict({"blades": 2, "hub_radius": 0.091, "blade_length": 0.87, "chord": 0.0864,
                             "airfoil": "naca0012"})
    omega = 1000 * np.pi / 30
    cond = OperatingCondition(rotor_speed=omega, collective_pitch=np.radians(8.0))
    aero = BEMAerodynamics(stations=30)
    r = aero.stations(rotor)
    x = (r - rotor.hub_radius) / rotor.blade_length
    shapes = np.zeros((3, r.size, 3))  # flap, lag, torsion unit shapes
    shapes[0, :, 2] = 0.05 * x**2
    shapes[1, :, 1] = 0.01 * x**2
    torsion = np.zeros((r.size, 3))
    torsion[:, 0] = np.radians(1.0) * x
    dt = np.radians(5.0) / omega
    n_steps = int(round(10.0 / dt))
    start = SectionMotion.zeros(2, r.size)

    t0 = time.perf_counter()
    aero.simulation(rotor, cond, start, dt).advance(dt, start)  # numba compilation or cache load
    t_jit = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim = aero.simulation(rotor, cond, start, dt)  # includes the steady BEM solution
    t_setup = time.perf_counter() - t0

    t = np.arange(1, n_steps + 1) * dt
    # chirp 1..40 Hz on all three shapes, opposite phase on the two blades (differential motion)
    phase = 2 * np.pi * (1.0 * t + 0.5 * (39.0 / 10.0) * t * t)
    rate = 2 * np.pi * (1.0 + 3.9 * t)
    q, qd, qdd = np.sin(phase), rate * np.cos(phase), -rate**2 * np.sin(phase)
    sign = np.array([1.0, -1.0])[:, None, None]
    thrust = np.empty(n_steps)
    w = sim.geometry.width
    t0 = time.perf_counter()
    for i in range(n_steps):
        disp = sign * (q[i] * (shapes[0] + shapes[1]))
        vel = sign * (qd[i] * (shapes[0] + shapes[1]))
        acc = sign * (qdd[i] * (shapes[0] + shapes[1]))
        rot = sign * (q[i] * torsion)
        motion = SectionMotion(disp, rot, vel, sign * (qd[i] * torsion), acc, sign * (qdd[i] * torsion))
        loads = sim.advance(t[i], motion)
        thrust[i] = loads.force[:, :, 2].sum(axis=0) @ w
    elapsed = time.perf_counter() - t0

    print("bench_bem: 10 s prescribed-motion simulation, 2 blades, 30 stations, 5 deg step at 1000 rpm")
    print(f"  machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"cpu_count={os.cpu_count()}, python {platform.python_version()}")
    print(f"  steps: {n_steps}, first use (JIT compile or cache load): {t_jit:.3f} s, "
          f"setup (steady BEM + simulation start): {t_setup:.3f} s")
    print(f"  marching: {elapsed:.3f} s  ({1e6 * elapsed / n_steps:.1f} us/step, motion construction included)")
    print(f"  goal: < {GOAL_SECONDS} s -> ratio elapsed/goal = {elapsed / GOAL_SECONDS:.3f} "
          f"({'met' if elapsed < GOAL_SECONDS else 'NOT met'})")
    print(f"  sanity: mean thrust {thrust.mean():.2f} N, range {thrust.min():.2f} .. {thrust.max():.2f} N")


if __name__ == "__main__":
    main()
