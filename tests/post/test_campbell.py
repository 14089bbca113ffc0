"""Campbell diagram (core/rotorstab/engine/campbell.py) with the Timoshenko plugin and with a generic solver."""

from __future__ import annotations

import numpy as np
import xarray as xr

from references.struct_references import rotating_flap_frobenius, uniform_rotor
from rotorstab import StructuralSolver
from rotorstab.engine.campbell import campbell, default_rotor_speeds
from rotorstab.post.plots import campbell_plot, save_figure
from rotorstab_timoshenko.plugin import TimoshenkoStructure


def test_campbell_of_a_uniform_blade_against_frobenius():
    # reference: uniform rotating cantilever, Frobenius series (Wright et al. 1982 method);
    # L = 1 m, EI = m = 1 so lambda = Omega (rad/s) and w_bar = w (rad/s)
    rotor = uniform_rotor(hub=0.5, ei_lag=1.0, elements=20)
    speeds = np.array([0.0, 4.0, 10.0])
    ds = campbell(rotor, TimoshenkoStructure(modes=6), speeds)
    assert ds["frequency"].attrs["units"] == "Hz" and ds["rotor_speed"].attrs["units"] == "rad/s"
    np.testing.assert_allclose(ds["rotor_speed_rpm"].values, speeds * 60 / (2 * np.pi))
    for i, om in enumerate(speeds):
        ref = rotating_flap_frobenius(om, 0.5, n=2) / (2 * np.pi)
        np.testing.assert_allclose(ds["frequency"].sel(mode=["flap1", "flap2"]).values[i], ref, rtol=5e-3)
        np.testing.assert_allclose(ds["frequency"].sel(mode="lag1").values[i],
                                   np.sqrt(ref[0] ** 2 - (om / (2 * np.pi)) ** 2), rtol=5e-3)


class _SpringMass(StructuralSolver):
    """A solver without the fast path: w^2 = w0^2 + k Omega^2 (Southwell form, exact by construction)."""

    name = "spring_mass"

    def equilibrium(self, rotor, condition, stations, loads):  # pragma: no cover - not used here
        raise NotImplementedError

    def linearize(self, rotor, condition, stations, loads):
        w = np.sqrt(np.array([5.0, 20.0]) ** 2 + np.array([1.2, 0.3]) * condition.rotor_speed**2)
        names = ["flap1", "lag1"] if w[0] < w[1] else ["lag1", "flap1"]
        w = np.sort(w)
        return xr.Dataset({"frequency": (("mode",), w / (2 * np.pi), {"units": "Hz"})}, coords={"mode": names})


def test_generic_path_matches_modes_by_label():
    # reference: the Southwell forms of _SpringMass; flap1 crosses lag1 near Omega = 19.4 rad/s
    speeds = np.linspace(0.0, 40.0, 9)
    rotor = uniform_rotor()
    ds = campbell(rotor, _SpringMass(), speeds)
    assert list(ds["mode"].values) == ["flap1", "lag1"]
    np.testing.assert_allclose(ds["frequency"].sel(mode="flap1").values,
                               np.sqrt(25.0 + 1.2 * speeds**2) / (2 * np.pi), rtol=1e-12)
    np.testing.assert_allclose(ds["frequency"].sel(mode="lag1").values,
                               np.sqrt(400.0 + 0.3 * speeds**2) / (2 * np.pi), rtol=1e-12)


def test_plot_writes_png_with_measured_points(tmp_path):
    rotor = uniform_rotor()
    ds = campbell(rotor, TimoshenkoStructure(), default_rotor_speeds(11, 60.0))
    fig = campbell_plot(ds, {"nonrotating": {"flap1": 0.56}, "rotating": [{"rotor_speed": 30.0,
                                                                            "frequencies": {"lag1": 1.2}}]})
    out = save_figure(fig, tmp_path / "campbell.png")
    # what is drawn: one line per mode, 6 per-rev lines, the two measured points, the axes' units
    ax = fig.axes[0]
    assert ax.get_xlabel() == "rotor speed (rpm)" and ax.get_ylabel() == "natural frequency (Hz)"
    assert len(ax.lines) == ds.sizes["mode"] + 6 + 2
    np.testing.assert_allclose(ax.lines[6].get_xdata(), ds["rotor_speed_rpm"].values)
    np.testing.assert_allclose(ax.lines[6].get_ydata(), ds["frequency"].isel(mode=0).values)
    assert [tuple(line.get_xydata()[0]) for line in ax.lines[-2:]] == [(0.0, 0.56), (30.0, 1.2)]
    assert out.exists() and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000


def test_default_speeds_are_0_to_1000_rpm():
    s = default_rotor_speeds()
    assert s[0] == 0.0 and np.isclose(s[-1] * 60 / (2 * np.pi), 1000.0) and s.size == 51

