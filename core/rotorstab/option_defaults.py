"""The defaults of a JSON Schema filled into a mapping: how plugin options and workflow sections are completed.

Part of the plugin API (:meth:`rotorstab.roles.Plugin.complete_options` uses
it) and of the engine (the workflow's own sections,
:mod:`rotorstab.engine.workflow`): one rule for both.
"""

from __future__ import annotations

import copy
from typing import Any

__all__ = ["apply_defaults"]


def apply_defaults(schema: dict[str, Any], data: dict[str, Any]) -> dict[str, Any]:
    """Return ``data`` with the ``default`` of every absent property filled in (recursively)."""
    out = copy.deepcopy(data)
    for key, sub in schema.get("properties", {}).items():
        if key not in out and "default" in sub:
            out[key] = copy.deepcopy(sub["default"])
        if isinstance(out.get(key), dict) and sub.get("type") == "object":
            out[key] = apply_defaults(sub, out[key])
    return out
