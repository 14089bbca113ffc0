"""Figures contributed by plugins through the ``rotorstab_figures`` hook: the rma plugin's identification figures
(checked for what they draw against a synthetic identification dataset), and the fault isolation of the hook."""

from __future__ import annotations

import logging
import types

import numpy as np
import pytest
import xarray as xr

from rotorstab import hookimpl
from rotorstab.engine.registry import get_registry
from rotorstab.post import figures as fg
from rotorstab_rma import figures as rf

COORDS = ["flap1_collective", "lag1_collective", "flap1_differential", "lag1_differential"]


def synthetic_identification() -> xr.Dataset:
    """Two cases (5, 6 deg); H = (k + j w c) per element with known k, c; H_rma = 1.01 H; a known coherence."""
    f = np.linspace(1.0, 40.0, 40)
    w = 2 * np.pi * f
    k = np.arange(1.0, 17.0).reshape(4, 4)
    h = (k[None] + 1j * w[:, None, None] * 0.1 * k[None])
    coh = np.broadcast_to(np.linspace(0.2, 1.0, f.size)[:, None, None], h.shape)
    ic = np.where(np.equal.outer([c.split("_")[1] for c in COORDS], [c.split("_")[1] for c in COORDS]), 30.0, 1.0)
    t = np.linspace(0.0, 1.0, 101)
    q = np.zeros((1, t.size, 4))
    q[0, :, 0] = np.sin(2 * np.pi * 5 * t)
    force = np.zeros((1, t.size, 4))
    force[0, :, 0] = 2 * np.sin(2 * np.pi * 5 * t)

    def cases(x):
        return np.stack([x, x])

    return xr.Dataset(
        {"H": (("collective_pitch", "frequency", "output", "coordinate"), cases(h), {"units": "N m"}),
         "H_rma": (("collective_pitch", "frequency", "output", "coordinate"), cases(1.01 * h), {"units": "N m"}),
         "coherence": (("collective_pitch", "frequency", "output", "coordinate"), cases(coh), {"units": "1"}),
         "integral_coherence": (("collective_pitch", "output", "coordinate"), cases(ic), {"units": "Hz"}),
         "validation_input": (("collective_pitch", "validation_run", "validation_time", "coordinate"), cases(q),
                              {"units": "1"}),
         "validation_force": (("collective_pitch", "validation_run", "validation_time", "output"), cases(force),
                              {"units": "N m"}),
         "validation_force_rma": (("collective_pitch", "validation_run", "validation_time", "output"),
                                  cases(0.9 * force), {"units": "N m"}),
         "case_status": (("collective_pitch",), np.array(["ok", "ok"]), {"units": "1"})},
        coords={"collective_pitch": ("collective_pitch", [5.0, 6.0], {"units": "degree"}),
                "frequency": ("frequency", f, {"units": "Hz"}), "output": COORDS, "coordinate": COORDS,
                "validation_run": [0], "validation_time": ("validation_time", t, {"units": "s"})})


def test_bode_plot_draws_h_and_the_rma_per_on_block_pair():
    ident = synthetic_identification()
    fig = rf.bode_plot(ident, 6.0)
    assert len(fig.axes) == 2 * 4  # magnitude and phase of 4 pairs
    mags, phases = fig.axes[:4], fig.axes[4:]
    # the pairs: in turn from the collective and the differential block
    assert [a.get_title() for a in mags] == ["flap1_collective", "flap1_differential", "lag1_collective",
                                             "lag1_differential"]
    h = ident["H"].sel(collective_pitch=6.0)
    for a_mag, a_ph in zip(mags, phases, strict=True):
        c = a_mag.get_title()
        measured, model = a_mag.lines
        np.testing.assert_allclose(measured.get_xdata(), ident["frequency"].values)
        np.testing.assert_allclose(measured.get_ydata(), np.abs(h.sel(output=c, coordinate=c).values))
        np.testing.assert_allclose(model.get_ydata(), 1.01 * np.abs(h.sel(output=c, coordinate=c).values))
        np.testing.assert_allclose(a_ph.lines[0].get_ydata(), np.degrees(np.angle(h.sel(output=c, coordinate=c))))
        assert a_mag.get_yscale() == "log" and a_mag.get_ylabel() == "|H| (N m)"
        assert a_ph.get_ylabel() == "phase (deg)" and a_ph.get_xlabel() == "frequency (Hz)"


def test_coherence_and_integral_coherence_plots():
    ident = synthetic_identification()
    fig = rf.coherence_plot(ident)
    assert len(fig.axes) == 2  # the first coordinate on its own force, the first differential on it
    assert fig.axes[0].get_title() == "flap1_collective -> force of flap1_collective, integral 30 Hz"
    assert fig.axes[1].get_title() == "flap1_differential -> force of flap1_collective, integral 1 Hz"
    np.testing.assert_allclose(fig.axes[0].lines[0].get_ydata(), np.linspace(0.2, 1.0, 40))
    fig = rf.integral_coherence_plot(ident)
    ax = fig.axes[0]
    assert len(ax.texts) == 16 and {t.get_text() for t in ax.texts} == {"30", "1"}
    assert ax.get_xlabel() == "output: generalised force of"
    np.testing.assert_allclose(ax.images[0].get_array(), ident["integral_coherence"].isel(collective_pitch=0).T)


def test_validation_plot_draws_solver_and_rma():
    ident = synthetic_identification()
    fig = rf.validation_plot(ident)
    ax_in, ax_out = fig.axes
    assert ax_in.get_title() == "validation input (1 of 4 coordinates excited at once)"
    solver, rma = ax_out.lines
    assert solver.get_label() == "aerodynamic solver" and rma.get_label() == "RMA, Eq. (9)"
    np.testing.assert_allclose(rma.get_ydata(), 0.9 * solver.get_ydata())
    assert ax_out.get_xlabel() == "time (s)"


def test_the_rma_plugin_offers_its_figures_through_the_hook():
    offered = fg.plugin_figures({"identification": synthetic_identification()}, 6.0)
    assert {"fig05_integral_coherence", "fig06_coherence", "fig07_rma_validation", "rma_bode"} <= set(offered)
    assert "toy_pole_frequencies" in offered  # the third-party package's
    assert len(offered["rma_bode"]().axes) == 8


@pytest.fixture()
def broken_figure_plugin():
    """A plugin module whose rotorstab_figures hook raises, registered for one test."""
    module = types.ModuleType("broken_figures")

    @hookimpl
    def rotorstab_figures(study):
        raise RuntimeError("no figures today")

    module.rotorstab_figures = rotorstab_figures
    reg = get_registry()
    reg.register_module(module, "broken (test)")
    yield
    reg.manager.unregister(name="broken (test)")


def test_a_raising_figure_hook_loses_only_its_own_figures(broken_figure_plugin, tmp_path, caplog):
    data = {"identification": synthetic_identification(), "results": None, "trim": None, "modes": None}
    with caplog.at_level(logging.WARNING, logger="rotorstab"):
        jobs = fg.figure_jobs(None, data, case=6.0)
        drawn = fg.draw_figures(jobs, tmp_path)
    assert {"fig05_integral_coherence", "rma_bode"} <= set(drawn)
    assert any("broken (test)" in r.message and "no figures today" in r.message for r in caplog.records)
