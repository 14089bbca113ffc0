"""``rotorstab modes FILE``: rotating natural frequencies and the Campbell diagram of a workflow's rotor.

Writes ``campbell.nc`` (frequency against rotor speed, with provenance) and
``campbell.png`` (1/rev to 6/rev lines, measured points from the rotor file)
into the output directory, and prints the frequencies at the top speed.

``rotorstab modes FILE --study DIR`` writes the study product ``DIR/modes.nc`` instead
(:func:`rotorstab.engine.modes.study_modes`, what ``rotorstab run`` does when it assembles a
study), e.g. for a study directory made before ``modes.nc`` existed.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from rotorstab.engine.modes import compute_modes, study_modes
from rotorstab.engine.results import write_dataset
from rotorstab.engine.workflow import load_workflow
from rotorstab.post.campbell import default_rotor_speeds
from rotorstab.post.plots import campbell_plot, save_figure

__all__ = ["modes"]


def modes(args: argparse.Namespace) -> int:
    """Run the ``modes`` subcommand (see :func:`rotorstab.cli.build_parser`)."""
    wf = load_workflow(args.file)
    if getattr(args, "study", None):
        print(f"wrote {study_modes(wf, Path(args.study).resolve())}")
        return 0
    max_rpm = args.max_rpm or wf.condition.rotor_speed * 60 / (2 * np.pi)
    # the same computation as the study product modes.nc (rotorstab.engine.modes), on this command's speeds
    ds = compute_modes(wf, default_rotor_speeds(args.speeds, max_rpm), kind="campbell")
    directory = Path(args.out).resolve() if args.out else wf.output_directory()
    path = write_dataset(ds, directory / "campbell.nc")
    png = save_figure(campbell_plot(ds, wf.rotor.measured_frequencies or None,
                                    title=f"Campbell diagram, {wf.rotor.name}"), directory / "campbell.png")
    top = ds.isel(rotor_speed=-1)
    print(f"rotating natural frequencies at {float(top['rotor_speed_rpm']):.0f} rpm ({wf.rotor.name}):")
    rev = float(top["rotor_speed"]) / (2 * np.pi)
    for f, mode in sorted((f, str(m)) for m, f in zip(top["mode"].values, top["frequency"].values, strict=True)
                          if np.isfinite(f)):
        print(f"  {mode:10s} {f:8.2f} Hz  {f / rev if rev > 0 else np.nan:5.2f}/rev")
    print(f"wrote {path} and {png}")
    return 0
