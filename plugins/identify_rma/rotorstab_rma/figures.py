"""Figures of the identification (``identification.nc``), offered to the core through the ``rotorstab_figures``
hook (:mod:`rotorstab_rma.plugin`).

* ``fig05_integral_coherence``: the integral coherence matrix, Eq. (12), inputs in rows, outputs in columns;
* ``fig06_coherence``: the coherence of a few transfer functions against frequency;
* ``fig07_rma_validation``: the time-domain validation, aerodynamic solver against the RMA, Eq. (9);
* ``rma_bode``: Bode plot of the measured frequency response ``H`` (H1 estimate, Eq. 8) against the
  fitted rational model ``H_rma`` for a few on-block pairs (a coordinate and its own generalised force).

Every function takes the identification dataset (all cases, or one) and returns a matplotlib ``Figure``;
it reads what :class:`rotorstab_rma.identifier.RMAIdentifier` wrote and computes nothing else.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from rotorstab.post.plots import axes_of, new_figure, require
from rotorstab.post.poles import case_text, select_case, unit

__all__ = ["integral_coherence_plot", "coherence_plot", "validation_plot", "bode_plot", "on_block_pairs",
           "study_figures"]


def integral_coherence_plot(identification: xr.Dataset, case: float | None = None, ax: Any = None) -> Any:
    """Integral coherence matrix, Eq. (12), of one case: inputs in rows, outputs in columns, values written in.

    Parameters
    ----------
    identification : xarray.Dataset
        With ``integral_coherence`` (output, coordinate), in Hz (or 1 when normalised by the bandwidth).
    case : float, optional
        Sweep value of the case (:func:`rotorstab.post.poles.select_case`).
    ax : matplotlib Axes, optional
    """
    one = select_case(require(identification, "integral_coherence"), case)
    ic = one["integral_coherence"]
    out_dim, in_dim = ic.dims  # (output, coordinate)
    mat = np.asarray(ic.transpose(in_dim, out_dim).values, dtype=float)
    n_in, n_out = mat.shape
    fig, (ax,) = axes_of(ax, 1, (1.0 + 0.75 * n_out + 1.8, 1.2 + 0.6 * n_in + 1.5))
    im = ax.imshow(mat, cmap="viridis", vmin=0.0, aspect="auto")
    top = np.nanmax(mat) if np.isfinite(mat).any() else 1.0
    for i, j in zip(*np.nonzero(np.isfinite(mat)), strict=True):
        ax.text(j, i, f"{mat[i, j]:.3g}", ha="center", va="center", fontsize=8,
                color="white" if mat[i, j] < 0.5 * top else "black")
    ax.set_xticks(range(n_out), [str(s) for s in ic[out_dim].values], rotation=45, ha="right", fontsize=8)
    ax.set_yticks(range(n_in), [str(s) for s in ic[in_dim].values], fontsize=8)
    ax.set_xlabel("output: generalised force of")
    ax.set_ylabel("input: multiblade modal coordinate")
    fig.colorbar(im, ax=ax, label=f"integral coherence ({unit(ic)})")
    ax.set_title(f"Fig. 5 - integral coherence, Eq. (12), {case_text(one)}", fontsize=9)
    fig.tight_layout()
    return fig


def _default_pairs(outputs: list[str], inputs: list[str]) -> list[tuple[str, str]]:
    """(input, output): the first coordinate on its own force, and the first differential (or second)
    coordinate on the same force (cells 1-1 and 2-1 of the integral coherence matrix)."""
    first = inputs[0]
    own = first if first in outputs else outputs[0]
    other = next((c for c in inputs if c.endswith("_differential")), inputs[1] if len(inputs) > 1 else first)
    pairs = [(first, own)]
    if other != first or own != outputs[0]:
        pairs.append((other, own))
    return pairs


def coherence_plot(identification: xr.Dataset, case: float | None = None,
                   pairs: list[tuple[str, str]] | None = None, ax: Any = None) -> Any:
    """Coherence (1) against frequency (Hz) of transfer functions (input, output), one panel per pair.

    ``pairs`` default: the first coordinate to its own generalised force and the first differential
    coordinate to the same force.  ``ax``: one Axes per pair.
    """
    one = select_case(require(identification, "coherence"), case)
    coh = one["coherence"]
    f_dim, out_dim, in_dim = coh.dims
    pairs = pairs or _default_pairs([str(s) for s in coh[out_dim].values], [str(s) for s in coh[in_dim].values])
    fig, axes = axes_of(ax, len(pairs), (7.0, 2.2 + 2.4 * len(pairs)), sharex=True)
    freq = np.asarray(coh[f_dim].values, dtype=float)
    ic = one["integral_coherence"] if "integral_coherence" in one else None
    for a, (inp, outp) in zip(axes, pairs, strict=True):
        a.plot(freq, coh.sel({out_dim: outp, in_dim: inp}).values, color="tab:blue")
        note = ""
        if ic is not None:
            note = f", integral {float(ic.sel({ic.dims[0]: outp, ic.dims[1]: inp})):.3g} {unit(ic)}"
        a.set_title(f"{inp} -> force of {outp}{note}", fontsize=9)
        a.set_ylabel(f"coherence ({unit(coh)})")
        a.set_ylim(-0.02, 1.05)
        a.grid(alpha=0.3)
    axes[-1].set_xlabel(f"frequency ({unit(coh[f_dim])})")
    fig.suptitle(f"Fig. 6 - transfer function coherence, {case_text(one)}", fontsize=10)
    fig.tight_layout()
    return fig


def _validation_error_text(one: xr.Dataset, run: int, output: str) -> str:
    if "validation_error" not in one:
        return ""
    ve = one["validation_error"]
    try:
        return f", normalised RMS error {float(ve.isel({ve.dims[0]: run}).sel({ve.dims[1]: output})):.3g}"
    except (KeyError, IndexError, ValueError):
        return ""


def validation_plot(identification: xr.Dataset, case: float | None = None, output: str | None = None,
                    run: int = 0, ax: Any = None) -> Any:
    """Time-domain validation of one case: the input, and the generalised force of the solver and of the RMA.

    ``output`` default: the first generalised force.  ``ax``: two Axes (input, force).
    """
    one = select_case(require(identification, "validation_input", "validation_force", "validation_force_rma"),
                      case)
    q, f, f_rma = one["validation_input"], one["validation_force"], one["validation_force_rma"]
    run_dim, t_dim, in_dim = q.dims
    out_dim = f.dims[2]
    if q.sizes[run_dim] == 0:
        raise LookupError("no validation run")
    q, f, f_rma = (x.isel({run_dim: run}) for x in (q, f, f_rma))
    output = output or str(f[out_dim].values[0])
    t = np.asarray(q[t_dim].values, dtype=float)
    fig, (ax_in, ax_out) = axes_of(ax, 2, (8.0, 6.0), sharex=True)
    # the input of the output's own coordinate; the other coordinates, excited at the same time by the
    # validation design, are only counted
    shown = output if output in [str(c) for c in q[in_dim].values] else str(q[in_dim].values[0])
    active = int(sum(np.any(np.abs(q.sel({in_dim: c}).values) > 0) for c in q[in_dim].values))
    ax_in.plot(t, q.sel({in_dim: shown}).values, color="tab:blue", lw=0.9)
    ax_in.set_ylabel(f"input q_M {shown} ({unit(q)})")
    ax_in.set_title(f"validation input ({active} of {q.sizes[in_dim]} coordinates excited at once)", fontsize=9)
    ax_in.grid(alpha=0.3)
    ax_out.plot(t, f.sel({out_dim: output}).values, color="tab:blue", lw=1.2, label="aerodynamic solver")
    ax_out.plot(t, f_rma.sel({out_dim: output}).values, color="tab:red", lw=1.0, ls="--", label="RMA, Eq. (9)")
    ax_out.set_ylabel(f"generalised force {output} ({unit(f)})")
    ax_out.set_xlabel(f"time ({unit(q[t_dim])})")
    ax_out.grid(alpha=0.3)
    ax_out.legend(fontsize=8)
    fig.suptitle(f"Fig. 7 - RMA time-domain validation, {case_text(one)}{_validation_error_text(one, run, output)}",
                 fontsize=10)
    fig.tight_layout()
    return fig


def on_block_pairs(h: xr.DataArray, count: int = 4) -> list[str]:
    """Up to ``count`` coordinates that are also outputs (each on its own generalised force), taken in turn from
    each multiblade group (``*_collective``, ``*_differential``, ...) so that every block is shown, in file order."""
    outputs = {str(s) for s in h[h.dims[1]].values}
    groups: dict[str, list[str]] = {}
    for c in (str(c) for c in h[h.dims[2]].values if str(c) in outputs):
        groups.setdefault(c.rpartition("_")[2], []).append(c)
    turns = [[g[k] for g in groups.values() if k < len(g)] for k in range(max(map(len, groups.values()), default=0))]
    return [c for turn in turns for c in turn][:count]


def bode_plot(identification: xr.Dataset, case: float | None = None, coordinates: list[str] | None = None,
              ax: Any = None) -> Any:
    """Bode plot of the measured frequency response ``H`` against the fitted rational model ``H_rma``.

    Parameters
    ----------
    identification : xarray.Dataset
        With ``H`` and ``H_rma`` (frequency, output, coordinate), complex, in the generalised force's units
        per unit coordinate.
    case : float, optional
        Sweep value of the case (:func:`rotorstab.post.poles.select_case`).
    coordinates : list of str, optional
        The on-block pairs shown, each coordinate on its own force; default :func:`on_block_pairs`.
    ax : sequence of matplotlib Axes, optional
        ``2 * len(coordinates)``: the magnitudes, then the phases.

    Returns
    -------
    matplotlib.figure.Figure
        Per pair: magnitude |H| (log scale) and phase (deg) against frequency (Hz), the measured H as
        points, the RMA as a line.
    """
    one = select_case(require(identification, "H", "H_rma"), case)
    h, fit = one["H"], one["H_rma"]
    f_dim, out_dim, in_dim = h.dims
    coordinates = coordinates or on_block_pairs(h)
    if not coordinates:
        raise LookupError("no coordinate that is also an output: no on-block pair")
    n = len(coordinates)
    if ax is None:
        fig = new_figure((3.2 * n + 1.0, 6.0))
        grid = fig.subplots(2, n, sharex=True, squeeze=False)
        mags, phases = list(grid[0]), list(grid[1])
    else:
        fig, axes = axes_of(ax, 2 * n, (3.2 * n + 1.0, 6.0))
        mags, phases = axes[:n], axes[n:]
    freq = np.asarray(h[f_dim].values, dtype=float)
    for a_mag, a_ph, c in zip(mags, phases, coordinates, strict=True):
        sel = {out_dim: c, in_dim: c}
        measured, model = np.asarray(h.sel(sel).values), np.asarray(fit.sel(sel).values)
        a_mag.semilogy(freq, np.abs(measured), "o", ms=2.5, color="tab:blue", label="measured H")
        a_mag.semilogy(freq, np.abs(model), "-", lw=1.2, color="tab:red", label="RMA, Eq. (9)")
        a_ph.plot(freq, np.degrees(np.angle(measured)), "o", ms=2.5, color="tab:blue")
        a_ph.plot(freq, np.degrees(np.angle(model)), "-", lw=1.2, color="tab:red")
        a_mag.set_title(c, fontsize=9)
        a_mag.set_ylabel(f"|H| ({unit(h)})")
        a_ph.set_ylabel("phase (deg)")
        a_ph.set_ylim(-185.0, 185.0)
        a_ph.set_xlabel(f"frequency ({unit(h[f_dim])})")
        for a in (a_mag, a_ph):
            a.grid(alpha=0.3)
    mags[0].legend(fontsize=8)
    fig.suptitle(f"Bode plot of the measured frequency response and the RMA, on-block pairs, {case_text(one)}",
                 fontsize=10)
    fig.tight_layout()
    return fig


def study_figures(study: dict[str, xr.Dataset | None], case: float | None) -> dict[str, Any]:
    """The figure factories of this package for a study (the ``rotorstab_figures`` hook's answer)."""
    ident = study.get("identification")
    return {
        "fig05_integral_coherence": lambda: integral_coherence_plot(require(ident), case),
        "fig06_coherence": lambda: coherence_plot(require(ident), case),
        "fig07_rma_validation": lambda: validation_plot(require(ident), case),
        "rma_bode": lambda: bode_plot(require(ident), case),
    }
