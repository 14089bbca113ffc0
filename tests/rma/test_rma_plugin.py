"""The rma identifier and eigen stability plugins through the registry and the core's contract checks."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from scipy import signal

from rotorstab import OperatingCondition
from rotorstab.engine.registry import get_registry
from rotorstab.engine.results import check_attrs, open_dataset, write_dataset
from rotorstab.testing import parametrize_with_checks
from rotorstab_eigen.method import EigenStability
from rotorstab_rma.identifier import RMAIdentifier


@pytest.mark.parametrize(("role", "name"), [("identifier", "rma"), ("stability", "eigen")])
def test_registered_and_contract(role: str, name: str) -> None:
    reg = get_registry()
    info = reg.info(role, name)
    schema = info.cls.options_schema
    assert schema["additionalProperties"] is False
    for key, prop in schema["properties"].items():
        assert "default" in prop and "description" in prop, key
    # the class the registry finds is the one the core's role checks run on (test_rma_conforms)
    assert info.cls is {"rma": RMAIdentifier, "eigen": EigenStability}[name]
    plugin = reg.create(role, name, {})
    assert plugin.options == {k: v["default"] for k, v in schema["properties"].items()}
    # built directly, it has the same options: the defaults come from the schema alone
    assert info.cls().options == plugin.options


@parametrize_with_checks([RMAIdentifier])
def test_rma_conforms(plugin, check) -> None:
    # the core's role checks, one test each: a static system f = K q recovered, the declared dims of the
    # optional outputs (integral coherence, validation records), statelessness
    check()


def test_outputs_round_trip_netcdf(tmp_path) -> None:
    reg = get_registry()
    ident = reg.create("identifier", "rma", {"duration": 4.0, "n_poles": 1, "linearity_check": True})
    coords = ["flap1_collective", "flap1_differential"]
    inputs = ident.design(coords, 1e-3, OperatingCondition(rotor_speed=104.72, collective_pitch=0.1))
    t = inputs["time"].values
    lag = signal.StateSpace([[-30.0]], [[1.0, 0.0]], [[200.0], [0.0]], np.zeros((2, 2)))
    force = []
    for r in range(inputs.sizes["run"]):
        q = inputs["q"].values[r]
        force.append(signal.lsim(lag, q, t)[1] + q @ np.diag([50.0, 80.0]).T)
    forces = xr.Dataset({"force": (("run", "time", "output"), np.array(force), {"units": "N m"})},
                        coords={"output": coords})
    out = ident.identify(inputs, forces)
    assert check_attrs(out) == []
    back = open_dataset(write_dataset(out, tmp_path / "identification.nc"))
    np.testing.assert_allclose(back["H"].values, out["H"].values)
    assert np.iscomplexobj(back["H"].values)
    structure = xr.Dataset({v: (("coordinate", "coordinate_"), m, {"units": "1", "long_name": v}) for v, m in
                            (("mass", np.eye(2)), ("damping", 0.1 * np.eye(2)),
                             ("stiffness", np.diag([1000.0, 1500.0])))},
                           coords={"coordinate": coords, "coordinate_": coords})
    poles = reg.create("stability", "eigen", {}).poles(structure, out)
    assert check_attrs(poles) == []
    back = open_dataset(write_dataset(poles, tmp_path / "results.nc"))
    assert list(back["mode_label"].values) == list(poles["mode_label"].values)
