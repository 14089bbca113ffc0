"""Calibrate a rotor file's unknown stiffnesses to its measured non-rotating frequencies.

Usage::

    python -m rotorstab_timoshenko.calibrate workflows/rotors/sharpe.yaml [--dry-run]

Fitted (least squares on ``log(f_model / f_measured)``):

* ``EI_flap`` root value and the root-to-tip taper ratio (a two-point table,
  shared with ``EI_lag``): ``flap1`` and ``flap2``;
* ``EI_lag`` root value: ``lag1``;
* ``GJ`` (uniform): ``torsion1`` (with the root pitch spring in series).

Only the ``EI_flap``, ``EI_lag`` and ``GJ`` lines of the ``structure.stiffness``
block are rewritten (comments and every other line are kept); the script
prints the frequencies before and after, and the rotating frequencies at the
nominal speed (default 1000 rpm).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np
import yaml
from scipy.optimize import least_squares

from rotorstab.rotor import Rotor

from .assembly import BladeModel
from .modes import blade_modes

__all__ = ["calibrate", "frequencies", "main"]

_MODES = ("flap1", "lag1", "flap2", "torsion1")


def _set(data: dict, p: np.ndarray, radius: float, hub: float) -> dict:
    ei_f, taper, ei_l, gj = p
    st = data["structure"]["stiffness"]
    r = [hub, radius]
    st["EI_flap"] = {"r": r, "values": [float(ei_f), float(ei_f * taper)]}
    st["EI_lag"] = {"r": r, "values": [float(ei_l), float(ei_l * taper)]}
    st["GJ"] = float(gj)
    return data


def _get(data: dict) -> np.ndarray:
    st = data["structure"]["stiffness"]

    def two(spec):
        if isinstance(spec, (int, float)):
            return float(spec), float(spec)
        return float(spec["values"][0]), float(spec["values"][-1])

    f0, f1 = two(st["EI_flap"])
    l0, _ = two(st["EI_lag"])
    return np.array([f0, f1 / f0, l0, float(st["GJ"])])


def frequencies(data: dict, rotor_speed: float = 0.0, n_modes: int = 8) -> dict[str, float]:
    """Labelled natural frequencies (Hz) of a rotor definition at ``rotor_speed`` (rad/s), zero pitch."""
    modes = blade_modes(BladeModel(Rotor.from_dict(data)), rotor_speed, n_modes)
    out: dict[str, float] = {}
    for name, f in zip(modes.names, modes.frequency, strict=True):
        out.setdefault(name, float(f))
    return out


def calibrate(data: dict) -> tuple[dict, np.ndarray]:
    """Fit EI_flap (root, taper), EI_lag (root) and GJ to ``measured_frequencies.nonrotating``.

    Returns
    -------
    data : dict
        The rotor definition with the fitted values.
    residual : ndarray
        ``f_model / f_measured - 1`` for flap1, lag1, flap2, torsion1.
    """
    measured = data["measured_frequencies"]["nonrotating"]
    target = np.array([measured[m] for m in _MODES])
    radius = data["hub_radius"] + data["blade_length"]
    hub = data["hub_radius"]
    p0 = _get(data)

    def unpack(z):
        ei_f, ei_l, gj = np.exp(z[[0, 2, 3]])
        taper = 0.05 + 0.95 / (1.0 + np.exp(-z[1]))  # tip/root ratio in (0.05, 1)
        return np.array([ei_f, taper, ei_l, gj])

    def residual(z):
        f = frequencies(_set(data, unpack(z), radius, hub))
        return np.log([f.get(m, np.nan) for m in _MODES] / target)

    t0 = np.clip((p0[1] - 0.05) / 0.95, 1e-3, 1 - 1e-3)
    z0 = np.array([np.log(p0[0]), np.log(t0 / (1 - t0)), np.log(p0[2]), np.log(p0[3])])
    fit = least_squares(residual, z0, x_scale=1.0, diff_step=1e-6, xtol=1e-12, ftol=1e-12)
    data = _set(data, unpack(fit.x), radius, hub)
    return data, np.expm1(residual(fit.x))


def _number(x: float) -> str:
    """Six significant digits that YAML 1.1 (PyYAML) reads back as a float."""
    s = f"{x:.6g}"
    if "e" in s and "." not in s:
        s = s.replace("e", ".0e")
    return s


def _rewrite(text: str, data: dict) -> str:
    st = data["structure"]["stiffness"]

    def table(spec):
        r0, r1 = (_number(v) for v in spec["r"])
        v0, v1 = (_number(v) for v in spec["values"])
        return f"{{r: [{r0}, {r1}], values: [{v0}, {v1}]}}"

    new = {"EI_flap": table(st["EI_flap"]), "EI_lag": table(st["EI_lag"]), "GJ": _number(st["GJ"])}
    for key, value in new.items():
        pattern = re.compile(rf"^(\s+{key}:\s*)([^#\n]*?)(\s*#.*)?$", re.MULTILINE)
        if not pattern.search(text):
            raise ValueError(f"no '{key}:' line in the structure block to rewrite")
        text = pattern.sub(lambda m, v=value: f"{m.group(1)}{v}{m.group(3) or ''}", text, count=1)
    return text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rotor_file", type=Path)
    parser.add_argument("--dry-run", action="store_true", help="print the fit, leave the file unchanged")
    parser.add_argument("--rpm", type=float, default=1000.0, help="rotor speed for the rotating report (rpm)")
    args = parser.parse_args(argv)
    text = args.rotor_file.read_text()
    data = yaml.safe_load(text)
    measured = data["measured_frequencies"]["nonrotating"]
    before = frequencies(data)
    data, res = calibrate(data)
    after = frequencies(data)
    print(f"{'mode':10s} {'measured':>9s} {'before':>9s} {'after':>9s} {'error':>8s}   (Hz, non-rotating)")
    for m in _MODES:
        print(f"{m:10s} {measured[m]:9.3f} {before.get(m, np.nan):9.3f} {after[m]:9.3f} "
              f"{100 * (after[m] / measured[m] - 1):7.3f}%")
    st = data["structure"]["stiffness"]
    print(f"EI_flap {st['EI_flap']['values']} N m^2, EI_lag {st['EI_lag']['values']} N m^2, GJ {st['GJ']:.6g} N m^2")
    omega = args.rpm * 2 * np.pi / 60
    rot = frequencies(data, omega)
    print(f"rotating at {args.rpm:g} rpm (Omega = {omega:.3f} rad/s, 1/rev = {omega / (2 * np.pi):.3f} Hz):")
    for name, f in rot.items():
        print(f"  {name:10s} {f:9.3f} Hz  ({f / (omega / (2 * np.pi)):.3f}/rev)")
    if np.max(np.abs(res)) > 0.01:
        print("warning: the fit is outside 1 % of the measurements", file=sys.stderr)
    if not args.dry_run:
        args.rotor_file.write_text(_rewrite(text, data))
        print(f"rewrote EI_flap, EI_lag, GJ in {args.rotor_file}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
