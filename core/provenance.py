"""Provenance: how a dataset was made, attached to every file rotorstab writes.

Each file carries the global attribute ``provenance`` (a JSON document, see
:func:`document`), a few flat attributes for quick reading
(``workflow_sha256``, ``rotor_sha256``, ``rotorstab_version``,
``source_revision``), the workflow text, and a CF ``history`` line.
:func:`to_prov_json` turns the document into W3C PROV-JSON.
"""

from __future__ import annotations

import datetime as _dt
import functools
import importlib.metadata as metadata
import json
import platform
import socket
import subprocess
import sys
from pathlib import Path
from typing import Any

import xarray as xr

from . import __version__
from .vector_width import vector_width

__all__ = ["environment", "source_revision", "now", "document", "attach", "read", "to_prov_json", "format_text"]

_LIBRARIES = ("numpy", "scipy", "xarray", "dask", "distributed", "numba", "netCDF4", "pluggy", "matplotlib")


def now() -> str:
    """UTC time stamp, ISO 8601."""
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds")


@functools.cache
def source_revision() -> dict[str, Any]:
    """Git commit and dirty flag of the rotorstab source, when run from a checkout."""
    here = Path(__file__).resolve().parent
    try:
        top = subprocess.run(["git", "-C", str(here), "rev-parse", "--show-toplevel"], capture_output=True,
                             text=True, timeout=5, check=True).stdout.strip()
        if not (Path(top) / "core" / "provenance.py").exists():
            raise RuntimeError("not the rotorstab checkout")
        commit = subprocess.run(["git", "-C", top, "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=5, check=True).stdout.strip()
        status = subprocess.run(["git", "-C", top, "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True, timeout=5, check=True).stdout
        return {"git_commit": commit, "git_dirty": bool(status.strip()), "source": top}
    except Exception:
        return {"git_commit": None, "git_dirty": None, "source": str(here)}


def _blas() -> list[dict[str, Any]]:
    try:
        from threadpoolctl import threadpool_info

        return [{k: info.get(k) for k in ("user_api", "internal_api", "version", "num_threads", "filepath")}
                for info in threadpool_info()]
    except Exception as exc:  # threadpoolctl missing or failing: still say what we know
        return [{"error": str(exc)}]


@functools.cache
def environment() -> dict[str, Any]:
    """Versions, BLAS, host and platform of this process."""
    versions = {}
    for lib in _LIBRARIES:
        try:
            versions[lib] = metadata.version(lib)
        except metadata.PackageNotFoundError:
            versions[lib] = None
    return {
        "python": sys.version.split()[0],
        "python_implementation": platform.python_implementation(),
        "libraries": versions,
        "blas": _blas(),
        "host": socket.gethostname(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "numba_vector_width_bits": vector_width(),
        "processor": platform.processor(),
    }


def document(workflow: Any, *, kind: str, steps: list[dict], plugins: dict[str, dict],
             case: dict | None = None, upstream: dict[str, str] | None = None) -> dict[str, Any]:
    """The provenance document of one dataset.

    Parameters
    ----------
    workflow : Workflow
        The loaded workflow.
    kind : str
        What the dataset is (``trim``, ``results``, ...).
    steps : list of dict
        Step records: ``step``, ``case``, ``key``, ``started``, ``finished``,
        ``wall_time`` (s), ``host``, ``cached``.
    plugins : dict
        role -> {name, version, distribution, options}.
    case : dict, optional
        The case (label, parameter, value, condition in SI).
    upstream : dict, optional
        Name -> content hash of the datasets this one was computed from.
    """
    return {
        "kind": kind,
        "created": now(),
        "workflow": {"path": str(workflow.path), "sha256": workflow.sha256, "name": workflow.name},
        "rotor": {"sha256": workflow.rotor.hash, "source": workflow.rotor_source, "name": workflow.rotor.name},
        "rotorstab": {"version": __version__, **source_revision()},
        "plugins": plugins,
        "environment": environment(),
        "seeds": {"seed": workflow.seed},
        "case": case,
        "steps": steps,
        "upstream": upstream or {},
    }


def attach(ds: xr.Dataset, doc: dict[str, Any], workflow_text: str, title: str) -> xr.Dataset:
    """Return ``ds`` with the provenance document and CF attributes set."""
    rev = doc["rotorstab"]
    revision = f"{rev['git_commit']}{'-dirty' if rev['git_dirty'] else ''}" if rev["git_commit"] else "unknown"
    ds = ds.copy()
    ds.attrs.update({
        "title": title,
        "Conventions": "CF-1.10",
        "institution": "rotorstab",
        "source": f"rotorstab {__version__}",
        "history": f"{doc['created']}: rotorstab {__version__} run {doc['workflow']['path']} "
                   f"(workflow sha256 {doc['workflow']['sha256'][:12]})",
        "workflow_sha256": doc["workflow"]["sha256"],
        "rotor_sha256": doc["rotor"]["sha256"],
        "rotorstab_version": __version__,
        "source_revision": revision,
        "workflow_text": workflow_text,
        "provenance": json.dumps(doc, default=str),
    })
    return ds


def read(ds: xr.Dataset) -> dict[str, Any]:
    """The provenance document of a dataset (as written by :func:`attach`)."""
    text = ds.attrs.get("provenance")
    if not text:
        raise ValueError("this dataset carries no rotorstab provenance")
    return json.loads(text)


def format_text(doc: dict[str, Any]) -> str:
    """A readable summary of a provenance document."""
    lines = [f"{doc['kind']} created {doc['created']}"]
    wf = doc["workflow"]
    lines.append(f"workflow  {wf['path']}\n          sha256 {wf['sha256']}")
    rotor = doc["rotor"]
    lines.append(f"rotor     {rotor['name']} ({rotor['source']})\n          sha256 {rotor['sha256']}")
    rs = doc["rotorstab"]
    dirty = " (dirty)" if rs.get("git_dirty") else ""
    lines.append(f"rotorstab {rs['version']}  revision {rs.get('git_commit') or 'unknown'}{dirty}")
    lines.append("plugins")
    for role, p in doc["plugins"].items():
        lines.append(f"  {role:13s} {p['name']} {p['version']} ({p.get('distribution', '?')})  "
                     f"options {json.dumps(p.get('options', {}), sort_keys=True)}")
    env = doc["environment"]
    libs = ", ".join(f"{k} {v}" for k, v in env["libraries"].items() if v)
    lines.append(f"python    {env['python']}  {libs}")
    blas = "; ".join(f"{b.get('internal_api')} {b.get('version')} ({b.get('num_threads')} threads)"
                     for b in env["blas"] if b.get("user_api") == "blas") or "unknown"
    lines.append(f"blas      {blas}")
    lines.append(f"host      {env['host']}  {env['platform']}")
    lines.append(f"seeds     {doc['seeds']}")
    if doc.get("case"):
        lines.append(f"case      {doc['case']}")
    if doc.get("upstream"):
        lines.append("upstream datasets")
        for name, h in doc["upstream"].items():
            lines.append(f"  {name:28s} {h}")
    lines.append("steps")
    for s in doc["steps"]:
        state = "cached" if s.get("cached") else f"{s.get('wall_time', 0):.3f} s"
        lines.append(f"  {s.get('case', ''):24s} {s['step']:16s} {state:>10s}  {s.get('started', '')} -> "
                     f"{s.get('finished', '')}  {s.get('host', '')}  key {s.get('key', '')[:12]}")
    return "\n".join(lines)


def to_prov_json(doc: dict[str, Any]) -> dict[str, Any]:
    """W3C PROV-JSON (https://www.w3.org/submissions/prov-json/) of a provenance document."""
    ns = "rotorstab"
    prov: dict[str, Any] = {
        "prefix": {ns: "https://rotorstab.org/ns#", "prov": "http://www.w3.org/ns/prov#"},
        "entity": {}, "activity": {}, "agent": {}, "wasGeneratedBy": {}, "used": {},
        "wasAssociatedWith": {}, "wasDerivedFrom": {},
    }
    out_id = f"{ns}:{doc['kind']}"
    prov["entity"][out_id] = {"prov:type": "rotorstab:dataset", "rotorstab:created": doc["created"]}
    wf_id = f"{ns}:workflow-{doc['workflow']['sha256'][:16]}"
    prov["entity"][wf_id] = {"prov:type": "rotorstab:workflow", "prov:location": doc["workflow"]["path"],
                             "rotorstab:sha256": doc["workflow"]["sha256"]}
    rotor_id = f"{ns}:rotor-{doc['rotor']['sha256'][:16]}"
    prov["entity"][rotor_id] = {"prov:type": "rotorstab:rotor", "rotorstab:sha256": doc["rotor"]["sha256"]}
    soft = f"{ns}:software-rotorstab-{doc['rotorstab']['version']}"
    prov["agent"][soft] = {"prov:type": "prov:SoftwareAgent", "rotorstab:version": doc["rotorstab"]["version"],
                           "rotorstab:git_commit": doc["rotorstab"].get("git_commit")}
    for role, p in doc["plugins"].items():
        prov["agent"][f"{ns}:plugin-{role}-{p['name']}"] = {
            "prov:type": "prov:SoftwareAgent", "rotorstab:role": role, "rotorstab:version": p["version"],
            "rotorstab:options": json.dumps(p.get("options", {}), sort_keys=True)}
    for name, h in (doc.get("upstream") or {}).items():
        eid = f"{ns}:dataset-{h[:16]}"
        prov["entity"][eid] = {"prov:type": "rotorstab:dataset", "rotorstab:name": name, "rotorstab:sha256": h}
        prov["wasDerivedFrom"][f"_:d-{h[:16]}"] = {"prov:generatedEntity": out_id, "prov:usedEntity": eid}
    for i, s in enumerate(doc["steps"]):
        aid = f"{ns}:step-{s.get('case', '')}-{s['step']}".replace("=", "_")
        prov["activity"][aid] = {"prov:startTime": s.get("started"), "prov:endTime": s.get("finished"),
                                 "rotorstab:key": s.get("key"), "rotorstab:host": s.get("host"),
                                 "rotorstab:cached": bool(s.get("cached"))}
        prov["used"][f"_:u{i}w"] = {"prov:activity": aid, "prov:entity": wf_id}
        prov["used"][f"_:u{i}r"] = {"prov:activity": aid, "prov:entity": rotor_id}
        prov["wasAssociatedWith"][f"_:a{i}"] = {"prov:activity": aid, "prov:agent": soft}
        prov["wasGeneratedBy"][f"_:g{i}"] = {"prov:entity": out_id, "prov:activity": aid}
    return prov
