"""Memos for plugins: values that are pure functions of their inputs, kept by a digest of those inputs.

A plugin's result must not depend on what the instance computed before
(``rotorstab.testing.check_stateless``); what it may keep between calls is a
memo of a pure function, keyed by *every* input.  :func:`digest` turns the
inputs (rotors, conditions, options, arrays, nested containers) into such a
key, floats exactly; :class:`Memo` keeps the latest values, least recently
used dropped.
"""

from __future__ import annotations

import dataclasses
import hashlib
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, Generic, TypeVar

import numpy as np

__all__ = ["Memo", "digest"]

_K = TypeVar("_K", bound=Hashable)
_V = TypeVar("_V")


class Memo(Generic[_K, _V]):
    """A bounded memo of values that are pure functions of their key (least recently used dropped).

    The only state the plugin keeps between calls.  A value must be what
    ``make()`` returns for that key whatever ran before, so that a hit gives
    bit for bit what a fresh instance computes: the keys carry every input
    (:func:`digest`) and the values are never handed out to be changed.
    """

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self._items: OrderedDict[_K, _V] = OrderedDict()
        self._lock = threading.Lock()  # a worker with several threads shares the instance

    def get(self, key: _K, make: Callable[[], _V]) -> _V:
        """The value of ``key``, made by ``make()`` on a miss."""
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        value = make()  # outside the lock: two threads may both make it, and make the same
        with self._lock:
            self._items[key] = value
            while len(self._items) > self.size:
                self._items.popitem(last=False)
        return value

    def __len__(self) -> int:
        return len(self._items)

    def values(self) -> list[_V]:
        """The values kept, least recently used first."""
        with self._lock:
            return list(self._items.values())

    def clear(self) -> None:
        with self._lock:
            self._items.clear()

    def __getstate__(self) -> dict[str, Any]:
        # a copied or pickled plugin starts with an empty memo (a lock does not pickle; a memo may go)
        return {"size": self.size}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["size"])


def _feed(h: Any, obj: Any) -> None:
    """Add ``obj`` to the hash ``h``: arrays by dtype, shape and bytes, floats exactly, mappings sorted."""
    if isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        h.update(f"nd{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes() if a.dtype.kind != "O" else repr(a.tolist()).encode())
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        h.update(f"dc{type(obj).__qualname__}".encode())
        for f in dataclasses.fields(obj):
            h.update(f.name.encode())
            _feed(h, getattr(obj, f.name))
    elif isinstance(obj, dict):
        h.update(f"d{len(obj)}".encode())
        for k in sorted(obj, key=repr):
            _feed(h, k)
            _feed(h, obj[k])
    elif isinstance(obj, (list, tuple)):
        h.update(f"l{len(obj)}".encode())
        for item in obj:
            _feed(h, item)
    elif isinstance(obj, (float, np.floating)):
        h.update(b"f" + float(obj).hex().encode())  # exact: two floats share a key only when equal
    else:
        h.update(f"{type(obj).__name__}:{obj!r};".encode())


def digest(*parts: Any) -> str:
    """SHA-256 (hex) of ``parts`` (see :func:`_feed`)."""
    h = hashlib.sha256()
    for part in parts:
        _feed(h, part)
    return h.hexdigest()
