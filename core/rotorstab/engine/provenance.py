"""Provenance: how a dataset was made, attached to every file rotorstab writes.

Each file carries the global attribute ``provenance`` (a JSON document, see
:func:`document`), a few flat attributes for quick reading
(``workflow_sha256``, ``rotor_sha256``, ``rotorstab_version``,
``source_revision``), the workflow text, and a CF ``history`` line.
:func:`to_prov_json` turns the document into W3C PROV-JSON.

Every step record has an ``id`` (made when the step is computed), the case
and step names, the times, host and process, and ``used``, the ids of the
step results it was computed from; a reused step keeps that record and adds
``reused`` (when, host, process, user).  The source revision of the running
code comes from its git checkout, else from the record the build wrote into
the installed package, and is always accompanied by the hash of the
installed source files (:func:`source_revision`).
"""

from __future__ import annotations

import datetime as _dt
import functools
import hashlib
import importlib.metadata as metadata
import itertools
import json
import platform
import re
import socket
import subprocess
import sys
import uuid
from pathlib import Path
from typing import Any

import xarray as xr

from rotorstab import __version__
from rotorstab._sourcehash import BUILD_RECORD, tree_sha256
from rotorstab.vector_width import vector_width

__all__ = ["environment", "source_revision", "engine_identity", "revision_text", "now", "document", "attach", "read",
           "to_prov_json", "format_text", "step_roles"]

_LIBRARIES = ("numpy", "scipy", "xarray", "dask", "distributed", "numba", "netCDF4", "pluggy", "matplotlib")


def step_roles(name: str) -> tuple[str, ...]:
    """The plugin roles whose code computes a step result (``trim``, ``response_03``): the agents of its activity.

    They are the step's ``roles`` in :data:`rotorstab.engine.steps.STEPS`;
    none for a name that is no step.
    """
    from rotorstab.engine.steps import kind_of  # the table imports the engine's step code: only when needed

    row = kind_of(name)
    return row.roles if row is not None else ()


def now() -> str:
    """UTC time stamp, ISO 8601."""
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds")


_PACKAGE = Path(__file__).resolve().parent.parent  # the rotorstab package, not engine/


@functools.cache
def _source_sha256() -> str:
    return tree_sha256([_PACKAGE])


def engine_identity() -> dict[str, str]:
    """The identity of the engine's code, part of every cache key: version and hash of the package's files.

    The hash (rule in :mod:`rotorstab._sourcehash`) changes with any edit of
    the core (``trim.py``, ``marching.py``, ...), released or not; it is
    computed once per process, like the import of the code it describes.
    """
    return {"version": __version__, "source_sha256": _source_sha256()}


def _git_revision(here: Path) -> dict[str, Any] | None:
    """Commit and dirty flag when ``here`` lies in a git checkout of rotorstab."""
    try:
        top = subprocess.run(["git", "-C", str(here), "rev-parse", "--show-toplevel"], capture_output=True,
                             text=True, timeout=5, check=True).stdout.strip()
        if not (Path(top) / "core" / "rotorstab" / "engine" / "provenance.py").exists():
            return None  # some other repository that happens to contain the installed package
        commit = subprocess.run(["git", "-C", top, "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=5, check=True).stdout.strip()
        status = subprocess.run(["git", "-C", top, "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True, timeout=5, check=True).stdout
        return {"git_commit": commit, "git_dirty": bool(status.strip()), "source": top}
    except Exception:  # no git, not a checkout, a timeout: the other sources apply
        return None


def _build_record(here: Path) -> dict[str, Any] | None:
    try:
        data = json.loads((here / BUILD_RECORD).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


@functools.cache
def source_revision() -> dict[str, Any]:
    """Where the running rotorstab code comes from.

    The git commit and dirty flag come from, in this order: the git checkout
    the package is imported from (a development or editable install); the
    record the build wrote into the installed package (``setup.py``: the
    revision of the tree ``pip install .`` built from); else they are
    unknown (None).  ``source_sha256``, the hash of the files actually
    imported, is always there, so the code is identified even without a
    commit; ``revision_from`` says which source applied, and
    ``modified_since_build`` whether the installed files differ from those
    the build recorded.
    """
    sha = _source_sha256()
    git = _git_revision(_PACKAGE)
    if git is not None:
        return {**git, "source_sha256": sha, "revision_from": "git checkout"}
    build = _build_record(_PACKAGE)
    if build is not None and build.get("git_commit"):
        out = {"git_commit": build["git_commit"], "git_dirty": bool(build.get("git_dirty")),
               "source": str(_PACKAGE), "source_sha256": sha, "revision_from": "recorded at build",
               "built": build.get("built")}
        if build.get("source_sha256") and build["source_sha256"] != sha:
            out["modified_since_build"] = True
        return out
    return {"git_commit": None, "git_dirty": None, "source": str(_PACKAGE), "source_sha256": sha,
            "revision_from": "unknown: no git checkout and no build record; the code is identified by source_sha256"}


def revision_text(rev: dict[str, Any]) -> str:
    """The ``source_revision`` attribute: the commit (``-dirty``), or the source hash when no commit is known."""
    if rev.get("git_commit"):
        text = f"{rev['git_commit']}{'-dirty' if rev.get('git_dirty') else ''}"
        return text + (" (installed files modified since the build)" if rev.get("modified_since_build") else "")
    if rev.get("source_sha256"):
        return f"unknown git revision; source sha256 {rev['source_sha256']}"
    return "unknown"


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


def _plugin_identities(plugins: dict[str, dict]) -> dict[str, dict]:
    """The plugin records with each plugin's source hash (its code identity, see the registry)."""
    from rotorstab.engine.registry import get_registry

    out = {}
    for role, p in plugins.items():
        try:
            sha = get_registry().info(role, p["name"]).source_sha256
        except Exception:  # a plugin of another registry (tests): its version still says what it was
            sha = p.get("source_sha256")
        out[role] = {**p, "source_sha256": sha}
    return out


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
        Step records: ``id``, ``step``, ``case``, ``key``, ``started``, ``finished``,
        ``wall_time`` (s), ``host``, ``pid``, ``used`` (``case/step`` -> id of the
        step results it read), ``cached``, and for a reused step ``reused``
        (``id``, ``time``, ``host``, ``pid``, ``user``).
    plugins : dict
        role -> {name, version, distribution, options}; the source hash of each
        plugin is added here.
    case : dict, optional
        The case (label, parameter, value, condition in SI).
    upstream : dict, optional
        Name -> content hash of the datasets this one was computed from.
    """
    return {
        "kind": kind,
        "id": uuid.uuid4().hex,  # this dataset's identity in PROV: no two files share it, across studies too
        "created": now(),
        "workflow": {"path": str(workflow.path), "sha256": workflow.sha256, "name": workflow.name},
        "rotor": {"sha256": workflow.rotor.hash, "source": workflow.rotor_source, "name": workflow.rotor.name},
        "rotorstab": {"version": __version__, **source_revision()},
        "plugins": _plugin_identities(plugins),
        "environment": environment(),
        "seeds": {"seed": workflow.seed},
        "case": case,
        "steps": steps,
        "upstream": upstream or {},
    }


def attach(ds: xr.Dataset, doc: dict[str, Any], workflow_text: str, title: str) -> xr.Dataset:
    """Return ``ds`` with the provenance document and CF attributes set."""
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
        "source_revision": revision_text(doc["rotorstab"]),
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
    lines.append(f"rotorstab {rs['version']}  revision {rs.get('git_commit') or 'unknown'}{dirty}"
                 + (f"  ({rs['revision_from']})" if rs.get("revision_from") else ""))
    if rs.get("source_sha256"):
        lines.append(f"          source sha256 {rs['source_sha256']}")
    lines.append("plugins")
    for role, p in doc["plugins"].items():
        src = f" source {p['source_sha256'][:12]}" if p.get("source_sha256") else ""
        lines.append(f"  {role:13s} {p['name']} {p['version']} ({p.get('distribution', '?')}){src}  "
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
        wall = s.get("wall_time")
        state = f"{wall:.3f} s" if isinstance(wall, (int, float)) else "?"
        line = (f"  {s.get('case', ''):24s} {s['step']:16s} {state:>10s}  {s.get('started', '')} -> "
                f"{s.get('finished', '')}  {s.get('host', '')}  key {s.get('key', '')[:12]}")
        reused = s.get("reused")
        if s.get("cached"):  # the times above are those of the run that computed it
            line += (f"  reused {reused.get('time', '')} on {reused.get('host', '')}" if isinstance(reused, dict)
                     else "  reused")
        lines.append(line)
    return "\n".join(lines)


# -- W3C PROV -------------------------------------------------------------------------------------

_NS = "rotorstab"
_NS_URI = "https://rotorstab.org/ns#"


def _local(text: Any) -> str:
    """A string safe as the local part of a qualified name."""
    return re.sub(r"[^A-Za-z0-9._-]", "_", str(text))


def _qname(name: str) -> dict[str, str]:
    """A ``prov:type`` value: a qualified name, not a string that merely looks like one."""
    return {"$": name, "type": "prov:QUALIFIED_NAME"}


def _attrs(**values: Any) -> dict[str, Any]:
    """``rotorstab:`` attributes; None dropped (PROV has no null), containers as JSON text."""
    out = {}
    for key, value in values.items():
        if value is None:
            continue
        if isinstance(value, (dict, list, tuple)):
            value = json.dumps(value, sort_keys=True, default=str)
        elif not isinstance(value, (str, int, float, bool)):
            value = str(value)
        out[f"{_NS}:{key}"] = value
    return out


def _record_id(step: dict[str, Any]) -> str:
    """A step record's id; a record of an older rotorstab gets one from its content."""
    if step.get("id"):
        return str(step["id"])
    text = json.dumps({k: step.get(k) for k in ("case", "step", "key", "started", "host", "pid")}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def to_prov_json(doc: dict[str, Any]) -> dict[str, Any]:
    """W3C PROV-JSON (https://www.w3.org/submissions/prov-json/) of a provenance document.

    The model:

    * entities: the workflow and rotor (by content hash), every step result
      (``rotorstab:step-<id>``, one per computation) and, for an assembled
      file, the file itself (``rotorstab:<kind>-<document id>``);
    * activities: each step's computation (``rotorstab:compute-<id>``, its
      times and host), which ``used`` the workflow, the rotor and the step
      results it read, generated its step result (exactly one generation per
      entity) and ``wasAssociatedWith`` rotorstab and the plugins of its
      roles (:func:`step_roles`, options on the association); the assembly
      of an assembled file; and each reuse of a stored step result
      (``rotorstab:reuse-<id>``: when, host, process, user);
    * agents: rotorstab and each plugin as ``prov:SoftwareAgent``, identified
      by name, version and source hash.

    Ids are made of the ids of computations and documents, so two studies
    (or two runs of one) never share an entity or activity, except the
    workflow and rotor when their contents are the same.
    """
    graph = _ProvGraph(doc)
    for s in graph.steps:
        graph.computation(s)
    if not graph.step_doc:
        graph.assembly()
    return {k: v for k, v in graph.prov.items() if v}


class _ProvGraph:
    """The PROV-JSON of one provenance document, built a part at a time (:func:`to_prov_json`).

    Made with the workflow and rotor entities and the software agents; the
    computations and the assembly are added by :meth:`computation` and
    :meth:`assembly`.  Relations are numbered in the order they are added.
    """

    def __init__(self, doc: dict[str, Any]) -> None:
        self.doc = doc
        self.prov: dict[str, Any] = {
            "prefix": {_NS: _NS_URI},
            "entity": {}, "activity": {}, "agent": {}, "wasGeneratedBy": {}, "used": {},
            "wasAssociatedWith": {}, "wasDerivedFrom": {},
        }
        self._counter = itertools.count()
        self._inputs()
        self._agents()
        self.upstream: dict[str, str] = doc.get("upstream") or {}
        self.steps: list[dict[str, Any]] = doc.get("steps") or []
        self.by_name = {f"{s.get('case', '')}/{s.get('step', '')}": f"{_NS}:step-{_record_id(s)}" for s in self.steps}
        self.step_doc = doc.get("case") is not None and len(self.steps) == 1

    def relation(self, kind: str, **formal: Any) -> None:
        body = {f"prov:{k}": v for k, v in formal.items() if v is not None and k != "attrs"}
        body.update(formal.get("attrs") or {})
        self.prov[kind][f"_:{kind}{next(self._counter)}"] = body

    def _inputs(self) -> None:
        """The workflow and the rotor, identified by content."""
        doc, prov = self.doc, self.prov
        self.wf_id = f"{_NS}:workflow-{doc['workflow']['sha256'][:16]}"
        prov["entity"][self.wf_id] = {"prov:type": _qname(f"{_NS}:Workflow"),
                                      "prov:location": doc["workflow"]["path"],
                                      **_attrs(sha256=doc["workflow"]["sha256"], name=doc["workflow"].get("name"))}
        self.rotor_id = f"{_NS}:rotor-{doc['rotor']['sha256'][:16]}"
        prov["entity"][self.rotor_id] = {"prov:type": _qname(f"{_NS}:Rotor"),
                                         **_attrs(sha256=doc["rotor"]["sha256"], name=doc["rotor"].get("name"),
                                                  source=doc["rotor"].get("source"))}

    def _agents(self) -> None:
        """rotorstab and each plugin, by name, version and source hash."""
        rs, prov = self.doc["rotorstab"], self.prov
        self.soft = f"{_NS}:rotorstab-{_local(rs['version'])}-{(rs.get('source_sha256') or 'unknown')[:12]}"
        prov["agent"][self.soft] = {"prov:type": _qname("prov:SoftwareAgent"),
                                    **_attrs(name="rotorstab", version=rs["version"], git_commit=rs.get("git_commit"),
                                             git_dirty=rs.get("git_dirty"), source_sha256=rs.get("source_sha256"))}
        self.agents: dict[str, tuple[str, dict]] = {}
        for role, p in self.doc["plugins"].items():
            aid = (f"{_NS}:plugin-{_local(role)}-{_local(p['name'])}-{_local(p['version'])}-"
                   f"{(p.get('source_sha256') or 'unknown')[:12]}")
            prov["agent"][aid] = {"prov:type": _qname("prov:SoftwareAgent"),
                                  **_attrs(role=role, name=p["name"], version=p["version"],
                                           distribution=p.get("distribution"), source_sha256=p.get("source_sha256"))}
            self.agents[role] = (aid, p.get("options", {}))

    def step_entity(self, eid: str, name: str, **extra: Any) -> None:
        case, _, step = name.partition("/")
        # ``upstream`` hashes the datasets this file was made from: a step file's inputs, or for an assembled
        # file the step results it records; not an older computation of the same step that a reused one read.
        sha = self.upstream.get(name) if self.step_doc or self.by_name.get(name) == eid else None
        if eid not in self.prov["entity"]:
            self.prov["entity"][eid] = {"prov:type": _qname(f"{_NS}:StepResult"),
                                        **_attrs(case=case, step=step, sha256=sha, **extra)}

    def computation(self, s: dict[str, Any]) -> None:
        """A step record: its computation, the result it generated, what it used, and its reuse if any."""
        rid = _record_id(s)
        name = f"{s.get('case', '')}/{s.get('step', '')}"
        eid, act = f"{_NS}:step-{rid}", f"{_NS}:compute-{rid}"
        if act in self.prov["activity"]:
            return  # one record per computation
        self.step_entity(eid, name, key=s.get("key"))
        self.prov["activity"][act] = {
            "prov:type": _qname(f"{_NS}:StepComputation"),
            **({"prov:startTime": s["started"]} if s.get("started") else {}),
            **({"prov:endTime": s["finished"]} if s.get("finished") else {}),
            **_attrs(case=s.get("case"), step=s.get("step"), key=s.get("key"), host=s.get("host"), pid=s.get("pid"),
                     wall_time=s.get("wall_time"), note=s.get("note"))}
        self.relation("wasGeneratedBy", entity=eid, activity=act, time=s.get("finished"))
        self.relation("wasAssociatedWith", activity=act, agent=self.soft, attrs=_attrs(role="engine"))
        for role in step_roles(str(s.get("step", ""))):
            if role in self.agents:
                agent, options = self.agents[role]
                self.relation("wasAssociatedWith", activity=act, agent=agent, attrs=_attrs(role=role, options=options))
        self.relation("used", activity=act, entity=self.wf_id)
        self.relation("used", activity=act, entity=self.rotor_id)
        for up_name, up_id in (s.get("used") or {}).items():
            up = f"{_NS}:step-{up_id}"
            self.step_entity(up, up_name)  # a step result this document has no record of (a step file's inputs)
            self.relation("used", activity=act, entity=up)
            self.relation("wasDerivedFrom", generatedEntity=eid, usedEntity=up, activity=act)
        reused = s.get("reused")
        if isinstance(reused, dict):
            self._reuse(reused, eid, rid)

    def _reuse(self, reused: dict[str, Any], eid: str, rid: str) -> None:
        ract = f"{_NS}:reuse-{_local(reused.get('id') or rid)}"
        self.prov["activity"][ract] = {
            "prov:type": _qname(f"{_NS}:CacheReuse"),
            **({"prov:startTime": reused["time"], "prov:endTime": reused["time"]} if reused.get("time") else {}),
            **_attrs(host=reused.get("host"), pid=reused.get("pid"), user=reused.get("user"))}
        self.relation("used", activity=ract, entity=eid, time=reused.get("time"))
        self.relation("wasAssociatedWith", activity=ract, agent=self.soft, attrs=_attrs(role="engine"))

    def assembly(self) -> None:
        """An assembled file (results.nc, ...): an entity of its own, made by the assembly from the step results."""
        doc = self.doc
        doc_id = _local(doc.get("id") or hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode())
                        .hexdigest()[:32])
        out_id, act = f"{_NS}:{_local(doc['kind'])}-{doc_id}", f"{_NS}:assemble-{doc_id}"
        self.prov["entity"][out_id] = {"prov:type": _qname(f"{_NS}:Dataset"),
                                       **_attrs(kind=doc["kind"], created=doc["created"])}
        self.prov["activity"][act] = {"prov:type": _qname(f"{_NS}:Assembly"), "prov:startTime": doc["created"],
                                      "prov:endTime": doc["created"], **_attrs(kind=doc["kind"])}
        self.relation("wasGeneratedBy", entity=out_id, activity=act, time=doc["created"])
        self.relation("wasAssociatedWith", activity=act, agent=self.soft, attrs=_attrs(role="engine"))
        self.relation("used", activity=act, entity=self.wf_id)
        self.relation("used", activity=act, entity=self.rotor_id)
        for name in self.upstream:
            up = self.by_name.get(name) or f"{_NS}:dataset-{_local(name)}-{self.upstream[name][:16]}-{doc_id}"
            self.step_entity(up, name)
            self.relation("used", activity=act, entity=up)
            self.relation("wasDerivedFrom", generatedEntity=out_id, usedEntity=up, activity=act)
