"""Safe YAML loading that remembers where each key is.

Only plain data is built (``yaml.SafeLoader``): a workflow file never
executes code.  Alongside the data a map ``key path -> line`` is returned so
that errors can name the line.

The document is bounded before anything walks it: its size in bytes
(:data:`MAX_BYTES`), the number of values it holds once every alias is
expanded (:data:`MAX_VALUES`) and its nesting depth (:data:`MAX_DEPTH`).
Aliases share nodes, so a small file of nested aliases (an "alias bomb")
expands exponentially in every consumer that walks it (the duplicate-key
check, the schema validation, hashing); counting the expansion on the shared
node graph costs one visit per distinct node and answers at once.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from rotorstab.errors import InputError

__all__ = ["load", "load_text", "MAX_BYTES", "MAX_VALUES", "MAX_DEPTH"]

#: Largest workflow or rotor file read (bytes): about 60 times a rotor file with full spanwise structural tables.
MAX_BYTES = 256 * 1024
#: Most values (mappings, lists, keys and scalars) a document may hold with every alias expanded: some hundred
#: times a rotor file with detailed tables, and few enough that checking any document takes well under a second.
MAX_VALUES = 50_000
#: Deepest nesting of mappings and lists (a workflow needs about 6).
MAX_DEPTH = 64


class _TooDeep(Exception):
    """Raised by the scanner of :class:`_Loader` at the first level of nesting beyond :data:`MAX_DEPTH`."""

    def __init__(self, mark: yaml.Mark) -> None:
        self.line = mark.line + 1


class _Loader(yaml.SafeLoader):
    """``yaml.SafeLoader`` whose scanner refuses nesting beyond :data:`MAX_DEPTH` as it reads it.

    The scanner keeps one possible simple key per open ``[`` or ``{`` and
    revisits them all at every token, so deep flow nesting costs the square
    of the depth (seconds for 2000 ``[``, long before the composer's
    recursion gives up); counting the levels where they open keeps any input
    linear.
    """

    def fetch_flow_collection_start(self, TokenClass: type) -> None:  # noqa: N803 - PyYAML's name
        if self.flow_level >= MAX_DEPTH:
            raise _TooDeep(self.get_mark())
        super().fetch_flow_collection_start(TokenClass)

    def add_indent(self, column: int) -> bool:
        if len(self.indents) > MAX_DEPTH:  # block nesting (``- - - x`` nests without new lines)
            raise _TooDeep(self.get_mark())
        return super().add_indent(column)


def _walk(node: yaml.Node, path: tuple, lines: dict[tuple, int]) -> None:
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = key_node.value
            lines[path + (key,)] = key_node.start_mark.line + 1
            _walk(value_node, path + (key,), lines)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            lines[path + (i,)] = item.start_mark.line + 1
            _walk(item, path + (i,), lines)


def _children(node: yaml.Node) -> list[tuple[Any, yaml.Node]]:
    """(key, child) pairs: mapping keys and values (a key's label is its text), list items."""
    if isinstance(node, yaml.MappingNode):
        out: list[tuple[Any, yaml.Node]] = []
        for key_node, value_node in node.value:
            out += [(None, key_node), (key_node.value, value_node)]
        return out
    if isinstance(node, yaml.SequenceNode):
        return list(enumerate(node.value))
    return []


def _measure(root: yaml.Node, file: str) -> tuple[dict[int, int], dict[int, int]]:
    """Expanded value count and height of every distinct node, without recursion or expansion.

    Raises
    ------
    InputError
        For an alias inside the node it refers to (a recursive structure).
    """
    size: dict[int, int] = {}
    height: dict[int, int] = {}
    visiting: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, finished = stack.pop()
        nid = id(node)
        if finished:
            kids = [child for _, child in _children(node)]
            size[nid] = 1 + sum(size[id(c)] for c in kids)
            height[nid] = 1 + max((height[id(c)] for c in kids), default=0)
            visiting.discard(nid)
            continue
        if nid in size:
            continue
        if nid in visiting:
            raise InputError(file, "", "an alias (*name) refers to a mapping or list that contains it: "
                             "the document would be infinite", node.start_mark.line + 1)
        visiting.add(nid)
        stack.append((node, True))
        stack.extend((child, False) for _, child in _children(node))
    return size, height


def _locate(root: yaml.Node, measure: dict[int, int], limit: int) -> tuple[tuple, int]:
    """(key path, line) of the first node in document order, going down, whose measure exceeds ``limit``
    while none of its children's does: where an alias bomb is defined."""
    path: tuple = ()
    node, line = root, root.start_mark.line + 1
    while True:
        if isinstance(node, yaml.MappingNode):
            kids = [(k.value, v, k.start_mark.line + 1) for k, v in node.value]
        else:
            kids = [(i, c, c.start_mark.line + 1) for i, c in _children(node)]
        over = next(((k, c, n) for k, c, n in kids if measure[id(c)] > limit), None)
        if over is None:
            return path, line
        key, node, line = over
        path += (key,)


def _check_bounds(root: yaml.Node, file: str) -> None:
    from rotorstab.engine.schema import key_path

    size, height = _measure(root, file)
    if height[id(root)] > MAX_DEPTH:  # first: it also bounds the key path of the size message
        deepest = max(((k, c) for k, c in _children(root) if k is not None), key=lambda kc: height[id(kc[1])])
        raise InputError(file, key_path(deepest[:1]), f"nested more than {MAX_DEPTH} levels deep",
                         deepest[1].start_mark.line + 1)
    if size[id(root)] > MAX_VALUES:
        path, line = _locate(root, size, MAX_VALUES)
        if len(size) > MAX_VALUES:  # as many distinct nodes: a big file, not an alias expansion
            message = f"holds more than {MAX_VALUES} values, more than any workflow or rotor file needs"
        else:
            message = (f"with its aliases (*name) expanded this holds more than {MAX_VALUES} values, more than any "
                       "workflow or rotor file needs (an alias bomb?); write the values out")
        raise InputError(file, key_path(path), message, line)


def load_text(text: str, file: str) -> tuple[Any, dict[tuple, int]]:
    """Parse YAML text safely; return ``(data, lines)``.

    Raises
    ------
    InputError
        On a YAML syntax error (with its line), duplicate keys, or a document
        beyond the bounds of size, alias expansion or depth.
    """
    size = len(text.encode("utf-8", "surrogatepass"))
    if size > MAX_BYTES:
        raise InputError(file, "", f"the file has {size} bytes, more than the {MAX_BYTES} bytes a workflow or "
                         "rotor file may have")
    loader = _Loader(text)
    try:
        # One parse: the node graph is checked (bounds, duplicates, lines) before any data is built from it.
        node = loader.get_single_node()
        lines: dict[tuple, int] = {(): 1}
        if node is None:
            return None, lines
        _check_bounds(node, file)
        _check_duplicates(node, (), file)
        _walk(node, (), lines)
        data = loader.construct_document(node)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        what = " ".join(s for s in (exc.context, exc.problem) if s)
        raise InputError(file, "", f"YAML syntax error: {what}", line) from None
    except yaml.YAMLError as exc:
        raise InputError(file, "", f"YAML error: {exc}") from None
    except _TooDeep as exc:
        raise InputError(file, "", f"nested more than {MAX_DEPTH} levels deep", exc.line) from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise InputError(file, "", f"cannot read a value: {exc}") from None
    except RecursionError:  # the composer recurses per level: a last resort, the scanner counts them first
        raise InputError(file, "", f"nested more than {MAX_DEPTH} levels deep") from None
    finally:
        loader.dispose()
    return data, lines


def _check_duplicates(node: yaml.Node, path: tuple, file: str) -> None:
    from rotorstab.engine.schema import key_path

    if isinstance(node, yaml.MappingNode):
        seen: dict[str, int] = {}
        for key_node, value_node in node.value:
            key = key_node.value
            if not isinstance(key, str):
                raise InputError(file, key_path(path), "a key must be a plain name, not a mapping or list",
                                 key_node.start_mark.line + 1)
            if key in seen:
                raise InputError(file, key_path(path + (key,)),
                                 f"duplicate key (first given on line {seen[key]})", key_node.start_mark.line + 1)
            seen[key] = key_node.start_mark.line + 1
            _check_duplicates(value_node, path + (key,), file)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _check_duplicates(item, path + (i,), file)


def load(path: str | Path) -> tuple[Any, dict[tuple, int], str]:
    """Read and parse a YAML file; return ``(data, lines, text)``."""
    p = Path(path)
    try:
        with p.open("rb") as f:
            raw = f.read(MAX_BYTES + 1)  # never more than the bound: the path may name a huge file or a device
        if len(raw) > MAX_BYTES:
            raise InputError(str(path), "", f"the file has more than the {MAX_BYTES} bytes a workflow or rotor "
                             "file may have")
        # Universal newlines, as Path.read_text: the text (hashed, stored in every result) does not depend on them.
        text = raw.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")
    except FileNotFoundError:
        raise InputError(str(path), "", "file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(str(path), "", f"cannot read the file: {exc}") from None
    data, lines = load_text(text, str(path))
    return data, lines, text
