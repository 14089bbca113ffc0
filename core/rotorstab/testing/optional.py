"""Checks of the optional outputs a plugin writes: each as its role (or the plugin) declares it."""

from __future__ import annotations

from collections.abc import Callable

import xarray as xr

from rotorstab.roles import Plugin

from ._base import Check


def _as_declared(ds: xr.Dataset, variable: str, dims: tuple[str, ...], who: str, what: str) -> None:
    got = tuple(map(str, ds[variable].dims))
    assert set(got) == set(dims), (
        f"{who}: {what}: the optional output {variable!r} has dims {got}, its role declares {dims}")


def optional_output_checks(plugin: Plugin | type, group: str, who: str,
                           outputs: dict[str, Callable[[], xr.Dataset]]) -> list[tuple[str, Check]]:
    """One check per declared optional output the plugin writes, in any of ``outputs`` (step name -> output).

    The outputs are computed here, to learn what the plugin writes; a step
    that fails gives no optional-output check (its own checks report it).
    """
    cls = plugin if isinstance(plugin, type) else type(plugin)
    declared = getattr(cls, "optional_outputs", {}) or {}
    checks: list[tuple[str, Check]] = []
    seen: set[str] = set()  # a variable in two outputs (poles() and the cases track() returns) is checked once
    for what, output in outputs.items():
        try:
            ds = output()
        except Exception:  # noqa: BLE001 (reported by the step's own checks)
            continue
        if not isinstance(ds, xr.Dataset):
            continue
        for variable, spec in declared.items():
            if variable not in ds or variable in seen:
                continue
            seen.add(variable)
            name = f"{group}:optional_output[{variable}]"

            def run(ds: xr.Dataset = ds, variable: str = variable, dims: tuple[str, ...] = spec.dims,
                    what: str = what) -> None:
                _as_declared(ds, variable, dims, who, what)

            checks.append((name, Check(name, run, frozenset({group, "optional_output", variable}))))
    return checks
