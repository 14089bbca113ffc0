"""The ``rma`` identifier plugin: chirps -> H(jw), coherence -> rational matrix approximation.

A thin wrapper over the array functions of this package; see
``docs/identification.md`` for the method and every option.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import xarray as xr
from rotorstab.kinematics import OperatingCondition
from rotorstab.roles import Identifier

from .block_diagonal import assemble_blocks, multiblade_groups
from .excitation_design import design_runs, zipper_lines
from .fit_error import relative_rms_error
from .frequency_response import h1_columns, h1_lines, predict_with_response, transient_columns
from .integral_coherence import integral_coherence
from .pole_count import select_pole_count
from .realisation import realise, simulate
from .rma_common_poles import vector_fit
from .rma_roger import default_lag_poles, roger_fit

__all__ = ["RMAIdentifier", "OPTIONS_SCHEMA"]

_VERSION = "0.2.0"


def _num(default: float, description: str, minimum: float | None = 0.0, **kw: Any) -> dict[str, Any]:
    out: dict[str, Any] = {"type": "number", "default": default, "description": description, **kw}
    if minimum is not None:
        out["minimum"] = minimum
    return out


OPTIONS_SCHEMA: dict[str, Any] = {
    "type": "object",
    "additionalProperties": False,
    "properties": {
        "excitation": {"enum": ["chirp", "multisine"], "default": "chirp",
                       "description": "chirp: one run per coordinate; multisine: one run, all coordinates "
                                      "on interleaved (orthogonal) periodic multisine lines"},
        "frequency_min": _num(0.5, "lowest excited frequency (Hz)"),
        "frequency_max": _num(60.0, "highest excited frequency (Hz); must be below the Nyquist frequency"),
        "amplitude": _num(0.005, "peak amplitude of each modal coordinate (1; modal coordinates are "
                                 "normalised to max(|u|/R, |phi|) = 1)"),
        "duration": _num(8.0, "length of each run (s)", exclusiveMinimum=0.0),
        "taper": _num(0.05, "fraction of the duration of each smooth ramp of the chirp and validation input",
                      maximum=0.5),
        "chirp_kind": {"enum": ["linear", "log"], "default": "linear",
                       "description": "frequency law of the chirp"},
        "segment_duration": _num(2.0, "Welch segment length (s); frequency resolution 1/segment_duration; "
                                      "also the period of the multisine", exclusiveMinimum=0.0),
        "segment_overlap": _num(0.75, "Welch segment overlap (fraction); 0.75 makes the sum of the squared "
                                      "Hann windows constant", maximum=0.95),
        "pad_records": {"type": "boolean", "default": True,
                        "description": "pad each chirp record with one segment of zeros (rest at the trim) at "
                                       "both ends, so every instant is covered by the same window sum"},
        "estimator": {"enum": ["welch", "transient"], "default": "welch",
                      "description": "welch: H1 from Welch cross-spectra; transient: ratio of whole-record "
                                     "Fourier transforms at the Welch frequencies (no leakage for tapered chirps; "
                                     "the coherence is still the Welch one)"},
        "window": {"type": "string", "default": "hann", "description": "Welch segment taper (scipy name)"},
        "fit_frequency_min": _num(0.0, "lower end of the fit band (Hz); 0: frequency_min"),
        "fit_frequency_max": _num(0.0, "upper end of the fit band (Hz); 0: frequency_max"),
        "method": {"enum": ["vector_fitting", "roger"], "default": "vector_fitting",
                   "description": "vector_fitting: common optimised stable poles (relaxed vector fitting); "
                                  "roger: least squares with prescribed lag poles"},
        "n_poles": {"oneOf": [{"type": "integer", "minimum": 0}, {"const": "auto"}], "default": "auto",
                    "description": "number of RMA poles (a conjugate pair counts two; per block with blocks: "
                                   "multiblade), or auto: the smallest count whose weighted overall error meets "
                                   "error_target, refined while a pole halves the error"},
        "max_poles": {"type": "integer", "minimum": 0, "default": 8,
                      "description": "largest pole count tried by n_poles: auto"},
        "pole_count_criterion": {"enum": ["validation", "fit"], "default": "validation",
                                 "description": "n_poles: auto chooses per block by validation: the smallest count "
                                                "whose error on the validation run is within validation_tolerance "
                                                "of the smallest (falls back to fit without a validation run); fit: "
                                                "the in-sample error against error_target"},
        "validation_tolerance": _num(0.05, "pole_count_criterion: validation keeps the smallest count whose "
                                           "validation error is at most (1 + this) times the smallest one (1)"),
        "error_target": _num(0.02, "target of the coherence-weighted overall relative RMS fit error (1); "
                                   "pole_count_criterion: fit"),
        "damping_floor": _num(0.1, "smallest damping ratio of a fitted complex aerodynamic pole (1), enforced at "
                                   "every vector-fitting relocation like the flip of unstable poles; 0: stability "
                                   "only", maximum=0.99),
        "pole_magnitude_max": _num(3.0, "largest |pole| of vector fitting as a multiple of the fit band's top "
                                        "angular frequency (1); poles beyond are pulled back onto it; 0: unbounded"),
        "blocks": {"enum": ["full", "multiblade"], "default": "multiblade",
                   "description": "full: one RMA of the whole matrix; multiblade: the collective, differential "
                                  "and cyclic blocks fitted separately (own poles), zero coupling between them"},
        "lag_poles": {"type": "array", "items": {"type": "number", "exclusiveMinimum": 0.0}, "default": [],
                      "description": "Roger lag roots b_k (1/s); empty: n_poles roots spread "
                                     "logarithmically over the fit band"},
        "polynomial_terms": {"type": "array", "items": {"enum": [0, 1, 2]}, "default": [0, 1, 2],
                             "description": "powers of s of the polynomial part of Eq. (9)"},
        "weighting": {"enum": ["coherence", "uniform"], "default": "coherence",
                      "description": "weight of the squared fit error at each frequency and element"},
        "element_scaling": {"enum": ["none", "rms"], "default": "none",
                            "description": "rms: divide each element's weight by its mean |H|^2 so every "
                                           "element counts equally"},
        "iterations": {"type": "integer", "minimum": 1, "default": 30,
                       "description": "maximum pole relocations of vector fitting"},
        "residue_rank_tolerance": _num(1e-4, "a residue direction whose peak gain is below this fraction "
                                             "of max |H| gets no hidden state"),
        "integral_coherence_normalisation": {"enum": ["none", "bandwidth"], "default": "none",
                                             "description": "none: Eq. (12) as printed (Hz); bandwidth: "
                                                            "divided by the band width (1)"},
        "linearity_check": {"type": "boolean", "default": False,
                            "description": "repeat the chirps at a second amplitude and compare the H"},
        "linearity_amplitude_ratio": _num(2.0, "amplitude ratio of the linearity runs", exclusiveMinimum=0.0),
        "validation": {"type": "boolean", "default": True,
                       "description": "add a validation run (random-phase multisine, all coordinates)"},
        "validation_frequency_min": _num(1.0, "lowest validation frequency (Hz)"),
        "validation_frequency_max": _num(35.0, "highest validation frequency (Hz); both limits are kept "
                                               "inside the excited band"),
        "validation_lines": {"type": "integer", "minimum": 1, "default": 25,
                             "description": "number of sine lines per coordinate of the validation input"},
        "seed": {"type": "integer", "minimum": 0, "default": 0,
                 "description": "seed of the validation phases (default: the workflow's execution.seed)"},
    },
}


def _attrs(units: str, long_name: str) -> dict[str, str]:
    return {"units": units, "long_name": long_name}


class RMAIdentifier(Identifier):
    """Chirp (or multisine) identification and rational matrix approximation, Eq. (8)-(9), (12)."""

    name: ClassVar[str] = "rma"
    version: ClassVar[str] = _VERSION
    options_schema: ClassVar[dict[str, Any]] = OPTIONS_SCHEMA

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)  # the schema's defaults are filled in by Plugin
        unknown = set(options) - set(OPTIONS_SCHEMA["properties"])
        if unknown:
            raise TypeError(f"unknown rma identifier options: {sorted(unknown)}")

    # -- design ---------------------------------------------------------------
    def design(self, coordinates: list[str], time_step: float, condition: OperatingCondition) -> xr.Dataset:
        """Prescribed-motion runs; see :mod:`rotorstab_rma.excitation_design`.

        Returns dims ``run``, ``time`` (s), ``coordinate`` with ``q`` (1),
        ``q_dot`` (1/s), ``q_ddot`` (1/s^2) and run coordinates ``purpose``
        (``fit``, ``linearity`` or ``validation``), ``excited`` (coordinate
        name, or ``all``) and ``amplitude`` (1).
        """
        o = self.options
        nyquist = 0.5 / time_step
        if o["frequency_max"] >= nyquist:
            raise ValueError(f"frequency_max {o['frequency_max']} Hz is not below the Nyquist frequency "
                             f"{nyquist:g} Hz of time_step {time_step:g} s")
        n_t = int(round(o["duration"] / time_step)) + 1
        time = np.arange(n_t) * time_step
        runs = design_runs(list(coordinates), time, o)
        ds = xr.Dataset(
            {
                "q": (("run", "time", "coordinate"), np.stack([r.q for r in runs]),
                      _attrs("1", "prescribed multiblade modal coordinate")),
                "q_dot": (("run", "time", "coordinate"), np.stack([r.q_dot for r in runs]),
                          _attrs("1/s", "prescribed modal coordinate rate")),
                "q_ddot": (("run", "time", "coordinate"), np.stack([r.q_ddot for r in runs]),
                           _attrs("1/s^2", "prescribed modal coordinate acceleration")),
            },
            coords={
                "run": ("run", np.arange(len(runs)), _attrs("1", "identification run")),
                "time": ("time", time, _attrs("s", "time from the start of the run")),
                "coordinate": ("coordinate", list(coordinates), _attrs("1", "multiblade modal coordinate")),
                "purpose": ("run", [r.purpose for r in runs], _attrs("1", "use of the run")),
                "excited": ("run", [r.excited for r in runs], _attrs("1", "coordinate excited in the run")),
                "amplitude": ("run", [r.amplitude for r in runs], _attrs("1", "peak input amplitude")),
            },
            attrs={"identifier": self.name, "identifier_version": self.version,
                   "excitation": o["excitation"], "rotor_speed": condition.rotor_speed},
        )
        return ds

    # -- identification ------------------------------------------------------
    def _frequency_response(self, inputs: xr.Dataset, force: np.ndarray, purpose: str
                            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        o = self.options
        time = inputs["time"].values
        dt = float(time[1] - time[0])
        fs = 1.0 / dt
        coords = [str(c) for c in inputs["coordinate"].values]
        purposes = [str(p) for p in inputs["purpose"].values]
        excited = [str(e) for e in inputs["excited"].values]
        nperseg = int(round(o["segment_duration"] / dt))
        if o["excitation"] == "multisine" and purpose == "fit":
            r = purposes.index("fit")
            period = nperseg
            lines = zipper_lines(len(coords), period * dt, o["frequency_min"], o["frequency_max"])
            f, h, coh, mask = h1_lines(inputs["q"].values[r], force[r], fs, period, 1, lines)
            return f, h, coh, mask
        x, y = [], []
        for c in coords:
            idx = [k for k in range(len(purposes)) if purposes[k] == purpose and excited[k] == c]
            if not idx:
                raise ValueError(f"no {purpose!r} run excites coordinate {c!r}")
            k = idx[0]
            x.append(inputs["q"].values[k, :, coords.index(c)])
            y.append(force[k])
        noverlap = int(round(o["segment_overlap"] * nperseg))
        x, y = np.array(x), np.array(y)
        if o["pad_records"]:
            # before the run the system rests at the trim, after it the tapered input is zero:
            # zeros extend the records so that the first and last instants are windowed like the others
            x = np.pad(x, ((0, 0), (nperseg, nperseg)))
            y = np.pad(y, ((0, 0), (nperseg, nperseg), (0, 0)))
        f, h, coh = h1_columns(x, y, fs, nperseg, noverlap, o["window"])
        if o["estimator"] == "transient":
            h = transient_columns(x, y, fs, f)
        return f, h, coh, np.ones(h.shape, bool)

    def identify(self, inputs: xr.Dataset, forces: xr.Dataset) -> xr.Dataset:
        """H1 and coherence, integral coherence (Eq. 12), RMA (Eq. 9), fit errors, validation.

        The returned dataset is documented in ``docs/identification.md``.
        """
        o = self.options
        coords = [str(c) for c in inputs["coordinate"].values]
        outputs = [str(c) for c in forces["output"].values]
        funits = str(forces["force"].attrs.get("units", "N m"))
        force = forces["force"].transpose("run", "time", "output").values
        if force.shape[:2] != inputs["q"].shape[:2]:
            raise ValueError(f"forces have (run, time) = {force.shape[:2]}, the design {inputs['q'].shape[:2]}")
        bad = ~np.isfinite(force).all(axis=(1, 2))
        if bad.any():
            raise ValueError(f"non-finite generalised forces in run(s) {np.flatnonzero(bad).tolist()}: "
                             "the aerodynamic simulation diverged")
        # the records are perturbations about the trim: remove the trim value of each run
        force = force - force[:, :1, :]
        purposes = [str(p) for p in inputs["purpose"].values]

        f, h, coh, mask = self._frequency_response(inputs, force, "fit")
        lo = o["fit_frequency_min"] or o["frequency_min"]
        hi = o["fit_frequency_max"] or o["frequency_max"]
        band = (f >= lo - 1e-9) & (f <= hi + 1e-9) & (f > 0.0)
        f, h, coh, mask = f[band], h[band], coh[band], mask[band]
        s = 2j * np.pi * f
        weight = (coh if o["weighting"] == "coherence" else np.ones(h.shape)) * mask
        if o["element_scaling"] == "rms":
            ms = np.sum(weight * np.abs(h) ** 2, axis=0) / np.maximum(np.sum(weight, axis=0), 1e-300)
            floor = 1e-6 * ms.max() if ms.size and ms.max() > 0 else 1.0
            weight = weight / np.maximum(ms, floor)
        terms = tuple(sorted({int(t) for t in o["polynomial_terms"]}))

        om = 2.0 * np.pi * f
        gain = float(np.max(np.abs(h))) if h.size else None

        val = [k for k, p in enumerate(purposes) if p == "validation"]
        time = inputs["time"].values

        def validation_error(rma_b, out_idx: np.ndarray, in_idx: np.ndarray) -> float:
            """Relative RMS error of a block's realisation on the block's outputs of the validation runs."""
            num = den = 0.0
            for k in val:
                pred = simulate(rma_b, time, inputs["q"].values[k][:, in_idx], inputs["q_dot"].values[k][:, in_idx],
                                inputs["q_ddot"].values[k][:, in_idx])
                ref = force[k][:, out_idx]
                num += float(np.sum((pred - ref) ** 2))
                den += float(np.sum(ref**2))
            return float(np.sqrt(num / den)) if den > 0.0 else float("nan")

        def fit_block(hb: np.ndarray, wb: np.ndarray, out_idx: np.ndarray, in_idx: np.ndarray):
            if o["method"] == "roger":
                def model_of(n: int):
                    lags = np.asarray(o["lag_poles"], float) if o["lag_poles"] else \
                        default_lag_poles(n, max(om.min(), om.max() / 100.0), om.max())
                    return roger_fit(s, hb, wb, lags, terms)
                n_req = len(o["lag_poles"]) if o["lag_poles"] else o["n_poles"]
            else:
                def model_of(n: int):
                    return vector_fit(s, hb, wb, n, terms, iterations=int(o["iterations"]),
                                      damping_floor=float(o["damping_floor"]),
                                      magnitude_max=float(o["pole_magnitude_max"]) or None)
                n_req = o["n_poles"]

            def fit(n: int):
                # the count is judged on the realisation that is used, not on the pole-residue model
                return realise(model_of(n), o["residue_rank_tolerance"], gain)

            check = (lambda r: validation_error(r, out_idx, in_idx)) if val else None
            return select_pole_count(fit, s, hb, wb, n_req, o["error_target"], int(o["max_poles"]),
                                     o["pole_count_criterion"], check, float(o["validation_tolerance"]))

        if o["blocks"] == "multiblade":
            groups_out = dict(multiblade_groups(outputs))
            blocks, n_poles, history, history_block = [], 0, [], []
            for name, in_idx in multiblade_groups(coords):
                out_idx = groups_out.get(name, np.zeros(0, int))
                if out_idx.size == 0:
                    continue
                sub = np.ix_(np.arange(h.shape[0]), out_idx, in_idx)
                rma_b, n_b, hist = fit_block(h[sub], weight[sub], out_idx, in_idx)
                blocks.append((out_idx, in_idx, rma_b))
                n_poles += n_b
                history += hist
                history_block += [name] * len(hist)
            rma = assemble_blocks(blocks, len(outputs), len(coords))
            # what the block fit neglects: RMS |H| of the cross-block elements relative to the largest element
            inside = np.zeros(h.shape[1:], bool)
            for out_idx, in_idx, _ in blocks:
                inside[np.ix_(out_idx, in_idx)] = True
            rms = np.sqrt(np.mean(np.abs(h) ** 2, axis=0))
            cross = float(rms[~inside].max(initial=0.0) / max(float(rms.max(initial=0.0)), 1e-300))
        else:
            rma, n_poles, history = fit_block(h, weight, np.arange(len(outputs)), np.arange(len(coords)))
            history_block = ["all"] * len(history)
            cross = 0.0
        h_fit = rma(s)
        per, overall = relative_rms_error(h, h_fit, mask.astype(float))
        _, overall_w = relative_rms_error(h, h_fit, weight)
        icoh = integral_coherence(f, np.where(mask, coh, 0.0), (lo, hi),
                                  o["integral_coherence_normalisation"])
        ic_units = "Hz" if o["integral_coherence_normalisation"] == "none" else "1"
        n_lag = rma.A.shape[0]
        lag_poles = np.linalg.eigvals(rma.A) if n_lag else np.zeros(0, complex)
        zeta = -lag_poles.real / np.maximum(np.abs(lag_poles), 1e-300)
        at_floor = ((lag_poles.imag != 0.0) & (o["method"] == "vector_fitting") & (float(o["damping_floor"]) > 0.0)
                    & (np.abs(zeta - float(o["damping_floor"])) < 1e-6)).astype(np.int8)

        fu = funits
        data = {
            "H": (("frequency", "output", "coordinate"), h,
                  _attrs(fu, "frequency response f_M / q_M (H1 estimate), Eq. (8)")),
            "coherence": (("frequency", "output", "coordinate"), np.where(mask, coh, np.nan),
                          _attrs("1", "ordinary coherence of each input/output pair")),
            "weight": (("frequency", "output", "coordinate"), weight, _attrs("1", "fit weight")),
            "H_rma": (("frequency", "output", "coordinate"), h_fit,
                      _attrs(fu, "rational matrix approximation of H, Eq. (9)")),
            "integral_coherence": (("output", "coordinate"), icoh,
                                   _attrs(ic_units, "integral coherence, Eq. (12)")),
            "A2": (("output", "coordinate"), rma.a2, _attrs(f"{fu} s^2", "RMA apparent-mass matrix A2")),
            "A1": (("output", "coordinate"), rma.a1, _attrs(f"{fu} s", "RMA damping matrix A1")),
            "A0": (("output", "coordinate"), rma.a0, _attrs(fu, "RMA stiffness matrix A0")),
            "A": (("lag", "lag_"), rma.A, _attrs("1/s", "RMA hidden-state matrix A")),
            "B": (("lag", "coordinate"), rma.B, _attrs("1", "RMA input matrix B (states in s)")),
            "C": (("output", "lag"), rma.C, _attrs(f"{fu}/s", "RMA output matrix C")),
            "lag_pole_real": (("lag",), lag_poles.real, _attrs("1/s", "real part of the RMA poles")),
            "lag_pole_imag": (("lag",), lag_poles.imag, _attrs("1/s", "imaginary part of the RMA poles")),
            "lag_pole_at_damping_floor": (("lag",), at_floor, _attrs(
                "1", "1 where the pole's damping ratio is held at damping_floor (the fit wanted it lighter)")),
            "fit_error": (("output", "coordinate"), per,
                          _attrs("1", "relative RMS fit error of each element over the fit band")),
            "fit_error_overall": ((), overall, _attrs("1", "relative RMS fit error of the whole matrix")),
            "fit_error_weighted": ((), overall_w,
                                   _attrs("1", "weighted overall relative RMS fit error (pole-count criterion)")),
            "cross_block_coupling": ((), cross, _attrs(
                "1", "largest RMS |H| of an element outside the fitted blocks / largest RMS |H| (0 for blocks: full)")),
            "pole_count_block": (("pole_count",), np.array(history_block, dtype=str),
                                 _attrs("1", "block fitted (all, collective, differential, cyclic)")),
            "pole_count_tried": (("pole_count",), np.array([c for c, _, _ in history], int),
                                 _attrs("1", "pole count tried")),
            "pole_count_error": (("pole_count",), np.array([e for _, e, _ in history], float),
                                 _attrs("1", "weighted overall fit error of the pole count")),
            "pole_count_validation_error": (("pole_count",), np.array([v for _, _, v in history], float),
                                            _attrs("1", "validation error of the block's outputs with the pole "
                                                        "count (nan without a validation run)")),
        }
        coords_ds = {
            "frequency": ("frequency", f, _attrs("Hz", "frequency")),
            "output": ("output", outputs, _attrs("1", "generalised force of the multiblade coordinate")),
            "coordinate": ("coordinate", coords, _attrs("1", "multiblade modal coordinate (input)")),
            "lag": ("lag", np.arange(n_lag), _attrs("1", "aerodynamic hidden state")),
            "lag_": ("lag_", np.arange(n_lag), _attrs("1", "aerodynamic hidden state (columns)")),
        }
        if "linearity" in purposes:
            f2, h2, coh2, _ = self._frequency_response(inputs, force, "linearity")
            b2 = (f2 >= lo - 1e-9) & (f2 <= hi + 1e-9) & (f2 > 0.0)
            w2 = np.minimum(coh, coh2[b2])
            lin, lin_all = relative_rms_error(h, h2[b2], w2)
            data["linearity_error"] = (("output", "coordinate"), lin,
                                       _attrs("1", "relative RMS difference of H between the two amplitudes"))
            data["linearity_error_overall"] = ((), lin_all, _attrs("1", "overall linearity error"))
        if val:
            preds, errs = [], []
            for k in val:
                pred = simulate(rma, time, inputs["q"].values[k], inputs["q_dot"].values[k],
                                inputs["q_ddot"].values[k])
                preds.append(pred)
                ref = force[k]
                num = np.sqrt(np.mean((pred - ref) ** 2, axis=0))
                den = np.sqrt(np.mean(ref**2, axis=0))
                errs.append(np.where(den > 0.0, num / np.where(den > 0, den, 1.0), np.nan))
            vr = np.array(val)
            data.update({
                "validation_input": (("validation_run", "validation_time", "coordinate"),
                                     inputs["q"].values[vr], _attrs("1", "validation input q_M")),
                "validation_force": (("validation_run", "validation_time", "output"), force[vr],
                                     _attrs(fu, "validation generalised force from the aerodynamic solver")),
                "validation_force_rma": (("validation_run", "validation_time", "output"), np.array(preds),
                                         _attrs(fu, "validation generalised force from the RMA")),
                "validation_error": (("validation_run", "output"), np.array(errs),
                                     _attrs("1", "normalised RMS error RMS(f_rma - f) / RMS(f)")),
            })
            all_p = np.array(preds)
            ref_all = force[vr]
            data["validation_error_overall"] = ((), float(np.sqrt(np.mean((all_p - ref_all) ** 2)
                                                                   / np.mean(ref_all**2))),
                                                _attrs("1", "normalised RMS validation error, all outputs"))
            # the data's own floor: the validation forces predicted by the measured H (no rational model)
            dt = float(time[1] - time[0])
            free = np.array([predict_with_response(f, h, dt, inputs["q"].values[k]) for k in val])
            data["validation_error_nonparametric"] = ((), float(np.sqrt(np.mean((free - ref_all) ** 2)
                                                                         / np.mean(ref_all**2))), _attrs(
                "1", "normalised RMS validation error of the measured H itself (model-free floor)"))
            coords_ds["validation_run"] = ("validation_run", vr, _attrs("1", "run index of the validation"))
            coords_ds["validation_time"] = ("validation_time", time, _attrs("s", "validation time"))
        ds = xr.Dataset(data, coords=coords_ds, attrs={
            "identifier": self.name, "identifier_version": self.version, "method": o["method"],
            "n_poles": int(n_poles), "n_states": int(n_lag),
            "fit_frequency_min": float(lo), "fit_frequency_max": float(hi),
            "realisation": "zeta_dot = A zeta + B q; f = A2 q_ddot + A1 q_dot + A0 q + C zeta",
        })
        return ds
