"""Build ``naca0012.dat``, the shipped NACA 0012 polar, from published tables and stated models.

Run ``python -m rotorstab.data.naca0012`` to rewrite the file; its header
repeats what is measured and what is modelled.

Published data used
-------------------
[SK] Sheldahl, R. E. and Klimas, P. C. (1981), *Aerodynamic Characteristics of
     Seven Symmetrical Airfoil Sections Through 180-Degree Angle of Attack for
     Use in Aerodynamic Analysis of Vertical Axis Wind Turbines*, SAND80-2114,
     Sandia National Laboratories.

* Lift and drag, -180..180 degree, Re = 3.6e5 (:data:`SK_360K`): the [SK]
  NACA 0012 table as distributed with the BYU FLOW Lab VAWT wake model
  (``wake_model/data/airfoils/NACA_0012.dat``; its header says "3.6" million,
  but its drag column is, value for value, the [SK] Re = 3.6e5 column below,
  so it is the Re = 3.6e5 table).  One transcription slip is corrected: that
  file lists alpha = 15 twice; the second row (cl 0.3792, cd 0.2100) is
  alpha = 16, where [SK] has cd = 0.2100 and where it continues the rise of cl
  from 0.3306 (15) to 0.4455 (17).
* Drag at 0..17 degree for Re = 1.6e5, 3.6e5, 7e5, 1e6 (:data:`SK_DRAG`) and
  the quarter-chord moment at 11..22 degree for Re = 3.6e5 (:data:`SK_CM_360K`):
  the [SK] tables as re-tabulated by L. Lazauskas
  (http://www.cyberiad.net/library/airfoils/foildata/n0012cd.htm, n0012cm.htm).

Models (assumptions)
--------------------
* Lift is the Re = 3.6e5 curve at every Reynolds number (the complete [SK]
  lift tables at other Re were not available here).
* Drag depends on Re in attached flow only: for |alpha| <= 10 degree the
  measured drag of each Re, blended linearly into the Re = 3.6e5 drag
  between 10 and 13 degree (past stall the [SK] drag is the same at all Re,
  as its own drag table shows from 15 degree on).
* Pitching moment: 0 for |alpha| <= 10 degree (symmetric section, aerodynamic
  centre at the quarter chord, thin-airfoil theory; the [SK] moments scatter
  within +-0.026 there, which would imply a spurious aerodynamic-centre
  shift); the measured [SK] values at 11..22 degree (Re = 3.6e5, 19 and 21 by
  linear interpolation); beyond 22 degree ``cm = -cn (x_cp - 1/4)`` with the
  normal force ``cn = cl cos(alpha) + cd sin(alpha)`` and a centre of
  pressure ``x_cp / c = 1/4 + sin(alpha) / 4`` up to 90 degree (mid-chord on
  a flat plate broadside, Hoerner 1965) and ``3/4 - sin(alpha) / 4`` beyond
  (3/4 chord in reversed attached flow).  At 22 degree the model gives
  -0.074 against the measured -0.068.
* Symmetric section: cl, cm odd and cd even in alpha; the [SK] table is
  symmetric already.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: [SK] NACA 0012, Re = 3.6e5: alpha (degree), cl, cd for 0..180 degree (the table is symmetric).
SK_360K = np.array([
    [0, 0.0000, 0.0079], [1, 0.1100, 0.0080], [2, 0.2200, 0.0084], [3, 0.3300, 0.0089],
    [4, 0.4400, 0.0098], [5, 0.5500, 0.0113], [6, 0.6600, 0.0125], [7, 0.7700, 0.0135],
    [8, 0.8542, 0.0153], [9, 0.9352, 0.0167], [10, 0.9811, 0.0184], [11, 0.9132, 0.0204],
    [12, 0.4832, 0.0217], [13, 0.2759, 0.0222], [14, 0.2893, 0.1060], [15, 0.3306, 0.1900],
    [16, 0.3792, 0.2100], [17, 0.4455, 0.2310], [18, 0.5047, 0.2520], [19, 0.5591, 0.2740],
    [20, 0.6120, 0.2970], [21, 0.6643, 0.3200], [22, 0.7179, 0.3440], [23, 0.7715, 0.3690],
    [24, 0.8246, 0.3940], [25, 0.8780, 0.4200], [26, 0.9313, 0.4460], [27, 0.9846, 0.4730],
    [30, 0.9150, 0.5700], [35, 1.0200, 0.7450], [40, 1.0750, 0.9200], [45, 1.0850, 1.0750],
    [50, 1.0400, 1.2150], [55, 0.9650, 1.3450], [60, 0.8750, 1.4700], [65, 0.7650, 1.5750],
    [70, 0.6500, 1.6650], [75, 0.5150, 1.7350], [80, 0.3700, 1.7800], [85, 0.2200, 1.8000],
    [90, 0.0700, 1.8000], [95, -0.0700, 1.7800], [100, -0.2200, 1.7500], [105, -0.3700, 1.7000],
    [110, -0.5100, 1.6350], [115, -0.6250, 1.5550], [120, -0.7350, 1.4650], [125, -0.8400, 1.3500],
    [130, -0.9100, 1.2250], [135, -0.9450, 1.0850], [140, -0.9450, 0.9250], [145, -0.9100, 0.7550],
    [150, -0.8500, 0.5750], [155, -0.7400, 0.4200], [160, -0.6600, 0.3200], [165, -0.6750, 0.2300],
    [170, -0.8500, 0.1400], [175, -0.6900, 0.0550], [180, 0.0000, 0.0250],
])

#: [SK] NACA 0012 drag at alpha = 0..17 degree by Reynolds number (Lazauskas re-tabulation).
SK_DRAG = {
    160000: [0.0103, 0.0104, 0.0108, 0.0114, 0.0124, 0.0140, 0.0152, 0.0170, 0.0185, 0.0203,
             0.0188, 0.0760, 0.1340, 0.1520, 0.1710, 0.1900, 0.2100, 0.2310],
    360000: [0.0079, 0.0080, 0.0084, 0.0089, 0.0098, 0.0113, 0.0125, 0.0135, 0.0153, 0.0167,
             0.0184, 0.0204, 0.0217, 0.0222, 0.1060, 0.1900, 0.2100],
    700000: [0.0067, 0.0068, 0.0070, 0.0075, 0.0083, 0.0097, 0.0108, 0.0118, 0.0128, 0.0144,
             0.0159, 0.0175, 0.0195, 0.0216, 0.0236, 0.1170, 0.2100],
    1000000: [0.0065, 0.0066, 0.0068, 0.0071, 0.0078, 0.0091, 0.0101, 0.0110, 0.0119, 0.0134,
              0.0147, 0.0162, 0.0180, 0.0200, 0.0222, 0.0245, 0.1280],
}

#: [SK] NACA 0012 quarter-chord moment at Re = 3.6e5, alpha (degree) -> cm (Lazauskas re-tabulation).
SK_CM_360K = {11: 0.0120, 12: -0.0500, 13: -0.0590, 14: -0.0790, 15: -0.0810, 16: -0.0880,
              17: -0.0830, 18: -0.0750, 20: -0.0810, 22: -0.0680}

ATTACHED_DEG = 10.0
BLEND_END_DEG = 13.0


def _grid() -> np.ndarray:
    """0..180 degree: 1 degree to 27, then the 5 degree points of [SK] (30 .. 180)."""
    return np.concatenate([np.arange(0.0, 28.0), np.arange(30.0, 181.0, 5.0)])


def _moment(alpha: np.ndarray, cl: np.ndarray, cd: np.ndarray) -> np.ndarray:
    a = np.radians(alpha)
    cn = cl * np.cos(a) + cd * np.sin(a)
    xcp = np.where(alpha <= 90.0, 0.25 + 0.25 * np.sin(a), 0.75 - 0.25 * np.sin(a))
    cm = -cn * (xcp - 0.25)
    meas_a = np.array(sorted(SK_CM_360K))
    meas_cm = np.array([SK_CM_360K[k] for k in meas_a])
    measured = (alpha > ATTACHED_DEG) & (alpha <= meas_a[-1])
    cm = np.where(measured, np.interp(alpha, meas_a, meas_cm), cm)
    cm = np.where(alpha <= ATTACHED_DEG, 0.0, cm)
    cm[alpha >= 180.0] = 0.0
    return cm


def table(reynolds: int) -> np.ndarray:
    """Rows ``alpha_deg, cl, cd, cm`` from -180 to 180 degree at ``reynolds``."""
    alpha = _grid()
    cl = np.interp(alpha, SK_360K[:, 0], SK_360K[:, 1])
    cd_360 = np.interp(alpha, SK_360K[:, 0], SK_360K[:, 2])
    measured = np.array(SK_DRAG[reynolds])
    cd_re = np.interp(alpha, np.arange(measured.size), measured)
    weight = np.clip((BLEND_END_DEG - alpha) / (BLEND_END_DEG - ATTACHED_DEG), 0.0, 1.0)
    cd = cd_360 + (cd_re - cd_360) * weight
    cm = _moment(alpha, cl, cd)
    full = lambda v, odd: np.concatenate([(-v if odd else v)[:0:-1], v])  # noqa: E731
    return np.column_stack([full(alpha, True), full(cl, True), full(cd, False), full(cm, True)])


def write(path: Path) -> None:
    """Write the polar file (format in docs/airfoil.md)."""
    header = [
        "# NACA 0012 polar for rotorstab (format: docs/airfoil.md).",
        "# GENERATED by `python -m rotorstab.data.naca0012` (core/rotorstab/data/naca0012.py); do not edit by hand.",
        "# MEASURED (Sheldahl & Klimas 1981, SAND80-2114, NACA 0012):",
        "#   cl and cd over -180..180 deg at Re = 3.6e5 (as distributed with the BYU FLOW Lab VAWT wake",
        "#   model, alpha = 16 row restored); cd at 0..17 deg for Re = 1.6e5, 7e5, 1e6 and cm at 11..22 deg",
        "#   (Re = 3.6e5) as re-tabulated by L. Lazauskas (cyberiad.net/library/airfoils/foildata/).",
        "# MODELLED: the Re = 3.6e5 lift at all Re; Re-dependent drag only for |alpha| <= 10 deg, blended",
        "#   into the Re = 3.6e5 drag over 10..13 deg; cm = 0 for |alpha| <= 10 deg (symmetric section);",
        "#   beyond 22 deg cm = -cn (x_cp - 1/4), x_cp/c = 1/4 + sin(a)/4 (a <= 90), 3/4 - sin(a)/4 (a > 90).",
        "airfoil: NACA 0012",
        "source: Sheldahl & Klimas 1981 SAND80-2114 (cl, cd; cm 11-22 deg); models in core/rotorstab/data/naca0012.py",
        "reference_reynolds: 360000",
    ]
    lines = list(header)
    for re in sorted(SK_DRAG):
        lines += ["", f"reynolds: {re}", "# alpha_deg        cl        cd        cm"]
        for row in table(re):
            lines.append(f"{row[0]:8.1f} {row[1]:9.4f} {row[2]:9.4f} {row[3]:9.4f}")
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    write(Path(__file__).with_name("naca0012.dat"))
