"""W3C PROV-JSON export of a rotorstab provenance document (``rotorstab provenance FILE --prov-json``).

The document attached to every file (:mod:`rotorstab.engine.provenance`)
becomes a PROV graph: the input files as entities, each step computation as
an activity with the plugins of its roles as agents (from the step table,
:data:`rotorstab.engine.steps.STEPS`), reuse as a separate activity, and the
assembled file as the entity generated from the step results.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
from typing import Any

from rotorstab.engine.steps import kind_of

__all__ = ["to_prov_json", "step_roles"]


def step_roles(name: str) -> tuple[str, ...]:
    """The plugin roles whose code computes a step result (``trim``, ``response_03``): the agents of its activity.

    They are the step's ``roles`` in :data:`rotorstab.engine.steps.STEPS`;
    none for a name that is no step.
    """
    row = kind_of(name)
    return row.roles if row is not None else ()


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
