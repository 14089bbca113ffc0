"""The llfw hover thrust against BEM's, and how much of the difference the inflow explains (docs/llfw.md).

For each collective: the steady hover state of the Sharpe rotor (the slow test's rotor, 12 panels, 15 degree
steps, 60 revolutions marched, the last 16 averaged) and BEM's at the same condition; the thrust, the
induced-power factor, the inflow at r/R 0.2, 0.5, 0.8, 0.9 and the root panel's angle of attack of both; and
blade-element strip theory (tests/references/blade_element.py) on BEM's strips with BEM's inflow and with the
free wake's (interpolated): the ratio of the two strip thrusts against the ratio of the two models' thrusts.
A Markdown row per collective.

Run:  python tests/llfw/hover_vs_bem_strips.py 3 6 9 12     (about 3 min a collective on one core)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from llfw.test_llfw_hover import OMEGA, RHO, SHARPE  # noqa: E402
from references.blade_element import blade_element_thrust  # noqa: E402
from rotorstab import OperatingCondition, Rotor, SectionMotion  # noqa: E402
from rotorstab.airfoil import load_polar  # noqa: E402
from rotorstab.engine.registry import get_registry  # noqa: E402
from rotorstab_llfw.plugin import LiftingLineFreeWake  # noqa: E402

#: the resolution of the slow test, marched as the convergence study (docs/llfw.md)
OPTIONS = {"n_panels": 12, "azimuth_step": 15.0, "steady_min_revolutions": 60, "steady_max_revolutions": 60,
           "steady_average_revolutions": 16}
STATIONS = (0.2, 0.5, 0.8, 0.9)


def kappa(ds, widths: np.ndarray, rotor: Rotor) -> float:
    """Induced-power factor ``sum dT v_i / (T v_h)`` (the BEM plugin's definition)."""
    thrust = float(ds.thrust)
    vh = np.sqrt(thrust / (2 * RHO * np.pi * rotor.radius**2))
    d_thrust = rotor.blades * ds.force.sel(component="z").values * widths
    return float(d_thrust @ ds.induced_velocity.values / (thrust * vh))


def row(collective: float) -> str:
    rotor = Rotor.from_dict(SHARPE)
    cond = OperatingCondition(rotor_speed=OMEGA, collective_pitch=np.radians(collective))
    plugin = LiftingLineFreeWake(**OPTIONS)
    ds = plugin.steady(rotor, cond, SectionMotion.zeros(rotor.blades, OPTIONS["n_panels"]))
    bem = get_registry().create("aerodynamics", "bem", {})
    ref = bem.steady(rotor, cond, SectionMotion.zeros(rotor.blades, bem.stations(rotor).size))
    r, r_b, w_b = ds.station.values, ref.station.values, ref.station_width.values
    v, v_b = ds.induced_velocity.values, ref.induced_velocity.values
    polar = load_polar(SHARPE["airfoil"]).coefficients

    def strips(inflow: np.ndarray) -> float:
        return blade_element_thrust(r_b, w_b, inflow, cond.collective_pitch, OMEGA, SHARPE["chord"],
                                    rotor.blades, polar, RHO)

    t, t_b = float(ds.thrust), float(ref.thrust)
    inflow = " | ".join(f"{np.interp(x * rotor.radius, r_b, v_b):.2f} / {np.interp(x * rotor.radius, r, v):.2f}"
                        for x in STATIONS)
    return (f"| {collective:g} | {t_b:.2f} | {t:.2f} | {100 * (t / t_b - 1):+.1f} | "
            f"{t / t_b:.4f} / {strips(np.interp(r_b, r, v)) / strips(v_b):.4f} | "
            f"{kappa(ref, w_b, rotor):.3f} | {kappa(ds, plugin._geometry(rotor).width, rotor):.3f} | {inflow} | "
            f"{np.degrees(ds.angle_of_attack.values[0]):.2f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("collectives", nargs="+", type=float, help="degree")
    args = parser.parse_args()
    print("| collective (deg) | BEM thrust (N) | llfw thrust (N) | difference (%) | thrust ratio: models / strip "
          "theory | BEM kappa | llfw kappa | inflow r/R " + " | ".join(f"{x}" for x in STATIONS)
          + " (m/s, BEM / llfw) | llfw root alpha (deg) |")
    print("|---|---|---|---|---|---|---|" + "---|" * len(STATIONS) + "---|")
    for collective in args.collectives:
        print(row(collective), flush=True)


if __name__ == "__main__":
    main()
