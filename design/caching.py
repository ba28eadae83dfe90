"""Memo caches keyed by value, safe across threads.

The CasADi models built from a declaration (the twin, the index model, compiled global
indices) cost seconds to build and are pure functions of the declaration's class, its
instance state and its structural parameters; a ``ValueCache`` keeps them under such a
key (``MechanismDeclaration.cache_key``), so two declarations of one mechanism share
them, whichever object they are. These caches are the project's only module-level
mutable objects; they hold nothing that changes a result.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Callable, Generic, Hashable, TypeVar

V = TypeVar("V")


class ValueCache(Generic[V]):
    """A bounded least-recently-used map from hashable keys to built values."""

    def __init__(self, maxsize: int = 32):
        self.maxsize = maxsize
        self._items: OrderedDict[Hashable, V] = OrderedDict()
        self._lock = threading.RLock()  # a factory may use another cache (or this one) again
        self.hits = 0
        self.misses = 0

    def get(self, key: Hashable, factory: Callable[[], V]) -> V:
        """The value cached under ``key``, built by ``factory()`` on a miss."""
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                self.hits += 1
                return self._items[key]
            self.misses += 1
            value = factory()  # built under the lock: threads asking for one key build it once
            self._items[key] = value
            while len(self._items) > self.maxsize:
                self._items.popitem(last=False)
            return value

    def clear(self) -> None:
        """Forget every cached value (and the hit and miss counts)."""
        with self._lock:
            self._items.clear()
            self.hits = self.misses = 0

    def __len__(self) -> int:
        return len(self._items)
