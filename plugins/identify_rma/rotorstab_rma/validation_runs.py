"""Identification stage 3: the identified model on the runs it was not fitted to.

The validation runs (a random-phase multisine of all coordinates) are
simulated through the realisation of Eq. (9) and compared with the solver's
forces; the measured H itself predicts them too, the floor any linear model
of the records can reach.  The linearity runs (a second amplitude) give the
relative change of H.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from .fit_error import relative_rms_error
from .frequency_response import predict_with_response
from .measured_response import FitBand, in_band, measured_response
from .realisation import simulate

__all__ = ["ValidationRuns", "linearity_variables"]


def _attrs(units: str, long_name: str) -> dict[str, str]:
    return {"units": units, "long_name": long_name}


class ValidationRuns:
    """The validation runs of a design and their forces.

    Parameters
    ----------
    inputs : xarray.Dataset
        The design (``q``, ``q_dot``, ``q_ddot`` (run, time, coordinate), run coordinate ``purpose``).
    force : ndarray (run, time, output)
        Perturbation generalised forces (force units).
    """

    def __init__(self, inputs: xr.Dataset, force: np.ndarray) -> None:
        self.inputs = inputs
        self.force = force
        self.runs = [k for k, p in enumerate(str(p) for p in inputs["purpose"].values) if p == "validation"]
        self.time = inputs["time"].values

    def __bool__(self) -> bool:
        return bool(self.runs)

    def _simulate(self, rma: Any, k: int, in_idx: Any = slice(None)) -> np.ndarray:
        q = self.inputs
        return simulate(rma, self.time, q["q"].values[k][:, in_idx], q["q_dot"].values[k][:, in_idx],
                        q["q_ddot"].values[k][:, in_idx])

    def block_error(self, rma_b: Any, out_idx: np.ndarray, in_idx: np.ndarray) -> float:
        """Relative RMS error of a block's realisation on the block's outputs of the validation runs (1)."""
        num = den = 0.0
        for k in self.runs:
            pred = self._simulate(rma_b, k, in_idx)
            ref = self.force[k][:, out_idx]
            num += float(np.sum((pred - ref) ** 2))
            den += float(np.sum(ref**2))
        return float(np.sqrt(num / den)) if den > 0.0 else float("nan")

    def variables(self, rma: Any, band: FitBand, units: str) -> tuple[dict[str, tuple], dict[str, tuple]]:
        """The validation outputs of the identification dataset (variables, coordinates).

        The records (``validation_input``, ``validation_force``,
        ``validation_force_rma``), the errors per run and output and overall,
        and the error of the measured H (``validation_error_nonparametric``);
        ``units`` are those of the forces.
        """
        inputs, force, val, time = self.inputs, self.force, self.runs, self.time
        preds, errs = [], []
        for k in val:
            pred = simulate(rma, time, inputs["q"].values[k], inputs["q_dot"].values[k], inputs["q_ddot"].values[k])
            preds.append(pred)
            ref = force[k]
            num = np.sqrt(np.mean((pred - ref) ** 2, axis=0))
            den = np.sqrt(np.mean(ref**2, axis=0))
            errs.append(np.where(den > 0.0, num / np.where(den > 0, den, 1.0), np.nan))
        vr = np.array(val)
        all_p = np.array(preds)
        ref_all = force[vr]
        # the data's own floor: the validation forces predicted by the measured H (no rational model)
        dt = float(time[1] - time[0])
        free = np.array([predict_with_response(band.f, band.h, dt, inputs["q"].values[k]) for k in val])
        data = {
            "validation_input": (("validation_run", "validation_time", "coordinate"),
                                 inputs["q"].values[vr], _attrs("1", "validation input q_M")),
            "validation_force": (("validation_run", "validation_time", "output"), force[vr],
                                 _attrs(units, "validation generalised force from the aerodynamic solver")),
            "validation_force_rma": (("validation_run", "validation_time", "output"), all_p,
                                     _attrs(units, "validation generalised force from the RMA")),
            "validation_error": (("validation_run", "output"), np.array(errs),
                                 _attrs("1", "normalised RMS error RMS(f_rma - f) / RMS(f)")),
            "validation_error_overall": ((), float(np.sqrt(np.mean((all_p - ref_all) ** 2) / np.mean(ref_all**2))),
                                         _attrs("1", "normalised RMS validation error, all outputs")),
            "validation_error_nonparametric": ((), float(np.sqrt(np.mean((free - ref_all) ** 2)
                                                                 / np.mean(ref_all**2))), _attrs(
                "1", "normalised RMS validation error of the measured H itself (model-free floor)")),
        }
        coords = {"validation_run": ("validation_run", vr, _attrs("1", "run index of the validation")),
                  "validation_time": ("validation_time", time, _attrs("s", "validation time"))}
        return data, coords


def linearity_variables(inputs: xr.Dataset, force: np.ndarray, band: FitBand, o: dict[str, Any]
                        ) -> dict[str, tuple]:
    """Relative RMS difference of H between the fit and the linearity amplitude (per element, overall)."""
    f2, h2, coh2, _ = measured_response(inputs, force, "linearity", o)
    b2 = in_band(f2, band.lo, band.hi)
    w2 = np.minimum(band.coh, coh2[b2])
    lin, lin_all = relative_rms_error(band.h, h2[b2], w2)
    return {"linearity_error": (("output", "coordinate"), lin,
                                _attrs("1", "relative RMS difference of H between the two amplitudes")),
            "linearity_error_overall": ((), lin_all, _attrs("1", "overall linearity error"))}
