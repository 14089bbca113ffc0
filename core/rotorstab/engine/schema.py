"""JSON-Schema validation with messages a person can act on.

Workflow files, rotor files and plugin options are all checked here, so
every bad input gives the same kind of message: the file, the dotted key
path, the line where the YAML parser knows it, and what is expected.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterable
from typing import Any

import jsonschema

from rotorstab.errors import InputError
from rotorstab.option_defaults import apply_defaults

__all__ = ["apply_defaults", "validate", "key_path", "did_you_mean", "check_finite", "line_of"]

_TYPE_NAMES = {
    "number": "a number",
    "integer": "an integer",
    "string": "a string",
    "object": "a mapping",
    "array": "a list",
    "boolean": "true or false",
    "null": "null",
}


def key_path(parts: Iterable[Any]) -> str:
    """``('models', 'aerodynamics', 'stations')`` -> ``'models.aerodynamics.stations'``; list indices as ``[i]``."""
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """A ' (did you mean ...?)' suffix, or ''."""
    close = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _type_name(types: str | list[str]) -> str:
    types = [types] if isinstance(types, str) else types
    return " or ".join(_TYPE_NAMES.get(t, t) for t in types)


def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, str):
        return f"'{value}' (a string)"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if value is None:
        return "nothing (null)"
    return f"{value!r} ({_type_name('integer' if isinstance(value, int) else 'number')})"


def _hint(schema: Any) -> str:
    """`` (description)`` of the schema an error is about, or ''."""
    return f" ({schema['description']})" if isinstance(schema, dict) and "description" in schema else ""


def _unknown_key(error: jsonschema.ValidationError, path: list[Any]) -> tuple[list[Any], str]:
    allowed = list(error.schema.get("properties", {}))
    extra = [k for k in error.instance if k not in allowed]
    key = extra[0] if extra else "?"
    known = ", ".join(allowed) or "none"
    return path + [key], f"unknown key '{key}'{did_you_mean(key, allowed)}; allowed keys here: {known}"


def _missing_key(error: jsonschema.ValidationError, path: list[Any]) -> tuple[list[Any], str]:
    missing = [k for k in error.validator_value if k not in error.instance]
    key = missing[0] if missing else "?"
    sub = error.schema.get("properties", {}).get(key, {})
    desc = f" ({sub['description']})" if "description" in sub else ""
    return path + [key], f"missing required key '{key}'{desc}"


def _bound(error: jsonschema.ValidationError, path: list[Any]) -> tuple[list[Any], str]:
    op = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=", "exclusiveMaximum": "<"}[error.validator]
    return path, f"must be {op} {error.validator_value}{_hint(error.schema)}, got {error.instance!r}"


def _enum(error: jsonschema.ValidationError, path: list[Any]) -> tuple[list[Any], str]:
    value = error.instance
    options = ", ".join(repr(o) for o in error.validator_value)
    sugg = did_you_mean(value, [str(o) for o in error.validator_value]) if isinstance(value, str) else ""
    return path, f"expected one of {options}{sugg}, got {_describe(value)}"


def _min_items(error: jsonschema.ValidationError, path: list[Any]) -> tuple[list[Any], str]:
    if error.validator_value == 1:
        return path, f"must not be empty{_hint(error.schema)}"
    return path, f"needs at least {error.validator_value} items{_hint(error.schema)}, got {len(error.instance)}"


def _alternatives(error: jsonschema.ValidationError, path: list[Any]) -> tuple[list[Any], str]:
    # Report the alternative that went deepest: usually what the user meant.
    value = error.instance
    if error.context:
        best = max(error.context, key=lambda e: (len(e.absolute_path), -len(e.message)))
        if len(best.absolute_path) > len(path) or isinstance(value, dict):
            return _message(best)
    alts = [_type_name(s.get("type", "value")) for s in error.validator_value if isinstance(s, dict)]
    return path, f"expected {' or '.join(alts)}{_hint(error.schema)}, got {_describe(value)}"


#: The message of each kind of schema error (JSON Schema keyword) that has one of its own.
_MESSAGES: dict[str, Callable[[jsonschema.ValidationError, list[Any]], tuple[list[Any], str]]] = {
    "additionalProperties": _unknown_key,
    "required": _missing_key,
    "type": lambda e, path: (path, f"expected {_type_name(e.validator_value)}{_hint(e.schema)}, "
                                   f"got {_describe(e.instance)}"),
    **dict.fromkeys(("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"), _bound),
    "enum": _enum,
    "minItems": _min_items,
    "maxItems": lambda e, path: (path, f"takes at most {e.validator_value} items{_hint(e.schema)}, "
                                       f"got {len(e.instance)}"),
    **dict.fromkeys(("oneOf", "anyOf"), _alternatives),
    "const": lambda e, path: (path, f"must be {e.validator_value!r}, got {_describe(e.instance)}"),
    "pattern": lambda e, path: (path, f"must match the pattern {e.validator_value!r}{_hint(e.schema)}, "
                                      f"got {e.instance!r}"),
}


def _message(error: jsonschema.ValidationError) -> tuple[list[Any], str]:
    """(path, message) of one schema error."""
    path = list(error.absolute_path)
    handler = _MESSAGES.get(error.validator)
    if handler is None:
        return path, f"{error.message}{_hint(error.schema)}"
    return handler(error, path)


def validate(
    data: Any,
    schema: dict[str, Any],
    file: str,
    lines: dict[tuple, int] | None = None,
    prefix: tuple = (),
) -> None:
    """Validate ``data`` against ``schema``; raise one :class:`InputError` for the first problem.

    Parameters
    ----------
    data : object
        The loaded YAML.
    schema : dict
        A JSON Schema (draft 2020-12).
    file : str
        File name for the message.
    lines : dict, optional
        Key path tuple -> 1-based line number (from :func:`rotorstab.engine.yamlio.load`).
    prefix : tuple
        Key path of ``data`` inside the file (for plugin options and inline blocks).
    """
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: (list(map(str, e.absolute_path)), e.validator))
    if not errors:
        return
    error = jsonschema.exceptions.best_match(errors)
    path, message = _message(error)
    full = tuple(prefix) + tuple(path)
    raise InputError(file, key_path(full), message, line_of(lines, full))


def line_of(lines: dict[tuple, int] | None, path: tuple) -> int | None:
    """Line of the deepest known prefix of ``path``."""
    if not lines:
        return None
    path = tuple(path)
    while path:
        if path in lines:
            return lines[path]
        path = path[:-1]
    return lines.get((), None)


def _not_finite(value: Any) -> str | None:
    """How a number that no computation can use reads in YAML, or None for anything else."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        x = float(value)
    except OverflowError:
        return f"an integer of {value.bit_length()} bits, beyond the range of a floating-point number"
    if math.isnan(x):
        return ".nan (not a number)"
    if math.isinf(x):
        return f"{'-' if x < 0 else ''}.inf (infinite)"
    return None


def check_finite(data: Any, file: str, lines: dict[tuple, int] | None = None, prefix: tuple = ()) -> None:
    """Reject NaN, infinity and integers beyond floating point anywhere in ``data``.

    JSON Schema lets ``.nan`` through every bound (each comparison with NaN is
    false) and ``.inf`` through every lower bound; a case computed from either
    fails far from its cause, so they are caught here, with their key path.

    Parameters
    ----------
    data : object
        Loaded YAML (mappings, lists, scalars).
    file : str
        File name for the message.
    lines : dict, optional
        Key path -> line, from :func:`load`.
    prefix : tuple
        Key path of ``data`` inside the file.

    Raises
    ------
    InputError
        Naming the first non-finite number's key path and line.
    """
    seen: set[int] = set()  # aliases share objects: each is visited once
    stack: list[tuple[tuple, Any]] = [(tuple(prefix), data)]
    while stack:
        path, value = stack.pop()
        if isinstance(value, (dict, list)):
            if id(value) in seen:
                continue
            seen.add(id(value))
            items = value.items() if isinstance(value, dict) else enumerate(value)
            stack.extend((path + (k,), v) for k, v in reversed(list(items)))
            continue
        bad = _not_finite(value)
        if bad is not None:
            raise InputError(file, key_path(path), f"must be a finite number, got {bad}", line_of(lines, path))
