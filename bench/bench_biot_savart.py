"""Biot-Savart kernel throughput of the llfw plugin against a measured compute roof.

Prints interactions per second and GFLOP/s of the filament, particle and
particle-stretching kernels (flop counts per interaction from
``rotorstab_llfw.biot_savart.FLOPS_*``: add, mul, div, sqrt one each, FMA two),
the machine's measured float64 roof (a numba FMA loop on all threads, and
numpy matmul for reference) and the ratio to the goal (30 % of the roof).

The cores may be shared with other jobs, so every figure is the best of
several repetitions, the roof and the kernels measured alternately.

Run: ``python bench/bench_biot_savart.py [--targets 4000 --sources 8000]``
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numba
import numpy as np

from rotorstab_llfw import biot_savart as bs

GOAL = 0.30


@numba.njit(parallel=True, fastmath=True, cache=True)
def _fma_roof(n_blocks, iters, b, c):  # pragma: no cover
    """Independent FMA chains: 64 doubles per block (vectorised), 2 flops per element per iteration."""
    total = 0.0
    for blk in numba.prange(n_blocks):
        x = np.empty(64)
        for j in range(64):
            x[j] = 1.0 + 1e-3 * j + blk * 1e-6
        for _ in range(iters):
            for j in range(64):
                x[j] = x[j] * b + c
        s = 0.0
        for j in range(64):
            s += x[j]
        total += s
    return total


def roof_gflops(repeats: int = 5) -> tuple[float, float]:
    """(numba FMA roof, numpy matmul) in GFLOP/s, best of ``repeats``."""
    n_blocks, iters = 8 * numba.get_num_threads(), 200_000
    _fma_roof(2, 10, 0.999999, 1e-7)
    best_fma = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        _fma_roof(n_blocks, iters, 0.999999, 1e-7)
        best_fma = max(best_fma, 2.0 * 64 * n_blocks * iters / (time.perf_counter() - t0) / 1e9)
    a = np.random.default_rng(0).random((2000, 2000))
    a @ a
    best_mm = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        a @ a
        best_mm = max(best_mm, 2.0 * 2000**3 / (time.perf_counter() - t0) / 1e9)
    return best_fma, best_mm


def kernel_rates(n_t: int, n_s: int, repeats: int = 5) -> dict[str, tuple[float, float]]:
    """{kernel: (interactions/s, GFLOP/s)}, best of ``repeats``."""
    rng = np.random.default_rng(1)
    t = rng.standard_normal((n_t, 3))
    s = rng.standard_normal((n_s, 3))
    e = s + 0.05 * rng.standard_normal((n_s, 3))
    g = rng.standard_normal(n_s)
    al = rng.standard_normal((n_s, 3))
    cases = {
        "filament": (lambda: bs.filament_velocity(t, s, e, g, 0.01), n_t * n_s, bs.FLOPS_FILAMENT),
        "particle": (lambda: bs.particle_velocity(t, s, al, 0.05), n_t * n_s, bs.FLOPS_PARTICLE),
        "stretching": (lambda: bs.particle_stretching(s, al, 0.05, t, al[:n_t] if n_t <= n_s else t),
                       n_t * n_s, bs.FLOPS_STRETCHING),
    }
    out = {}
    for name, (fn, n_int, flops) in cases.items():
        fn()
        best = 0.0
        for _ in range(repeats):
            t0 = time.perf_counter()
            fn()
            best = max(best, n_int / (time.perf_counter() - t0))
        out[name] = (best, best * flops / 1e9)
    return out


def tree_vs_direct(sizes: tuple[int, ...] = (4000, 16000, 64000), theta: float = 0.4) -> list[tuple]:
    """Direct vs Barnes-Hut time and error on a helical filament wake with particles (sources = targets / 2)."""
    from rotorstab_llfw.tree_code import TreeSummation

    rng = np.random.default_rng(2)
    out = []
    for n in sizes:
        t = np.linspace(0, 2 * np.pi * n / 400, n + 1)
        p = np.stack([np.cos(t), np.sin(t), -0.02 * t], -1) + 0.01 * rng.standard_normal((n + 1, 3))
        g = np.ones(n)
        npart = n // 4
        pp = rng.standard_normal((npart, 3)) * 0.5 + [0.0, 0.0, -0.04 * t[-1]]
        al = 0.01 * rng.standard_normal((npart, 3))
        tg = p[::2] + 0.005
        bs.filament_velocity(tg[:10], p[:-1], p[1:], g, 0.01)
        t0 = time.perf_counter()
        ud = bs.filament_velocity(tg, p[:-1], p[1:], g, 0.01) + bs.particle_velocity(tg, pp, al, 0.05)
        t_direct = time.perf_counter() - t0
        tree = TreeSummation(theta)
        tree.velocity(tg[:10], p[:-1], p[1:], g, np.full(n, 0.01), pp, al, np.full(npart, 0.05))
        t0 = time.perf_counter()
        ut = tree.velocity(tg, p[:-1], p[1:], g, np.full(n, 0.01), pp, al, np.full(npart, 0.05))
        t_tree = time.perf_counter() - t0
        err = np.sqrt(np.mean(np.sum((ut - ud) ** 2, 1)) / np.mean(np.sum(ud**2, 1)))
        out.append((n + npart, tg.shape[0], t_direct, t_tree, err))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--targets", type=int, default=4000)
    ap.add_argument("--sources", type=int, default=8000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"cpu_count={os.cpu_count()}, numba threads={numba.get_num_threads()} "
          f"({numba.threading_layer() if hasattr(numba, 'threading_layer') else '?'}), "
          f"load average={os.getloadavg()[0]:.2f}")
    roof_fma, roof_mm = 0.0, 0.0
    rates: dict[str, tuple[float, float]] = {}
    for _ in range(2):  # alternate, keep the best of each (shared cores)
        f, m = roof_gflops(args.repeats)
        roof_fma, roof_mm = max(roof_fma, f), max(roof_mm, m)
        for k, v in kernel_rates(args.targets, args.sources, args.repeats).items():
            rates[k] = max(rates.get(k, (0.0, 0.0)), v)
    roof = max(roof_fma, roof_mm)
    print(f"measured float64 roof: numba FMA loop {roof_fma:.1f} GFLOP/s, numpy matmul {roof_mm:.1f} GFLOP/s "
          f"-> roof {roof:.1f} GFLOP/s")
    print(f"problem: {args.targets} targets x {args.sources} sources")
    print("tree code (theta 0.4) vs direct sum, helical filament wake + particles:")
    for n_src, n_tgt, td, tt, err in tree_vs_direct():
        print(f"  {n_src:6d} sources x {n_tgt:6d} targets: direct {td:7.3f} s, tree {tt:7.3f} s "
              f"(speed-up {td / tt:5.2f}), relative RMS error {err:.1e}")
    for name, (ips, gf) in rates.items():
        frac = gf / roof
        print(f"{name:10s}: {ips:.3e} interactions/s, {gf:6.1f} GFLOP/s = {100 * frac:5.1f} % of roof "
              f"({100 * gf / roof_fma:5.1f} % of the numba FMA loop); ratio to goal (30 % of roof): {frac / GOAL:.2f}")


if __name__ == "__main__":
    main()
