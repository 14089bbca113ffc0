"""``rotorstab modes FILE``: rotating natural frequencies and the Campbell diagram of a workflow's rotor.

Writes ``campbell.nc`` (frequency against rotor speed, with provenance) and
``campbell.png`` (1/rev to 6/rev lines, measured points from the rotor file)
into the output directory, and prints the frequencies at the top speed.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from rotorstab.engine import provenance
from rotorstab.engine.registry import get_registry
from rotorstab.engine.results import write_dataset
from rotorstab.engine.sweep import plugin_records
from rotorstab.engine.workflow import load_workflow
from rotorstab.post.campbell import campbell, default_rotor_speeds, plot_campbell

__all__ = ["modes"]


def modes(args: argparse.Namespace) -> int:
    """Run the ``modes`` subcommand (see :func:`rotorstab.cli.build_parser`)."""
    wf = load_workflow(args.file)
    name, options = wf.models["structure"]
    solver = get_registry().create("structure", name, options)
    max_rpm = args.max_rpm or wf.condition.rotor_speed * 60 / (2 * np.pi)
    started, t0 = provenance.now(), time.perf_counter()
    ds = campbell(wf.rotor, solver, default_rotor_speeds(args.speeds, max_rpm))
    record = {"case": "", "step": "campbell", "started": started, "finished": provenance.now(),
              "wall_time": time.perf_counter() - t0, "host": provenance.environment()["host"]}
    directory = Path(args.out).resolve() if args.out else wf.output_directory()
    doc = provenance.document(wf, kind="campbell", steps=[record],
                              plugins={"structure": plugin_records(wf)["structure"]})
    path = write_dataset(provenance.attach(ds, doc, wf.text, f"rotorstab Campbell diagram: {wf.rotor.name}"),
                         directory / "campbell.nc")
    png = plot_campbell(ds, directory / "campbell.png", wf.rotor.measured_frequencies or None,
                        title=f"Campbell diagram, {wf.rotor.name}")
    top = ds.isel(rotor_speed=-1)
    print(f"rotating natural frequencies at {float(top['rotor_speed_rpm']):.0f} rpm ({wf.rotor.name}):")
    rev = float(top["rotor_speed"]) / (2 * np.pi)
    for f, mode in sorted((f, str(m)) for m, f in zip(top["mode"].values, top["frequency"].values, strict=True)
                          if np.isfinite(f)):
        print(f"  {mode:10s} {f:8.2f} Hz  {f / rev if rev > 0 else np.nan:5.2f}/rev")
    print(f"wrote {path} and {png}")
    return 0
