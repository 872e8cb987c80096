"""Values derived from an immutable map and kept for the next run on it: :class:`MapCache`, the
component labels every problem reads, and the cost fields of graded costs."""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import Any

import numpy as np

from ..maps.grid import GridMap


class MapCache:
    """A small LRU of values derived from an immutable :class:`GridMap` (component labels, cost fields,
    landmark tables, dense candidate sets), keyed by the map object itself and a key of the caller's: an
    entry holds a reference to its map, so the map's ``id`` cannot be reused while it is cached. At most
    ``maps`` entries and ``max_bytes`` of arrays are kept (the newest entry always). Thread-safe; a value
    is built outside the lock (two threads may both build it; both answers are equal). A value that its
    user changes (lazy candidate sets) is checked out with :meth:`take` and back in with :meth:`put`."""

    def __init__(self, maps: int, max_bytes: int) -> None:
        self.maps = maps
        self.max_bytes = max_bytes
        self._entries: OrderedDict[tuple, tuple[GridMap, Any, int]] = OrderedDict()
        self._bytes = 0  # the sizes of the entries, summed
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self._entries)

    def clear(self) -> None:
        """Drop every entry (their memory goes once nothing else holds them)."""
        with self._lock:
            self._entries.clear()
            self._bytes = 0

    def __contains__(self, grid_key: tuple[GridMap, Any]) -> bool:
        grid, key = grid_key
        hit = self._entries.get((id(grid), key))
        return hit is not None and hit[0] is grid

    def get(
        self, grid: GridMap, key: Any, build: Callable[[], Any], nbytes: Callable[[Any], int] | None = None
    ):
        """The value kept for ``(grid, key)``, made by ``build()`` the first time: by default a tuple of
        arrays, which are made read-only; with ``nbytes`` (its size in bytes) any value, left as built."""
        k = (id(grid), key)
        with self._lock:
            hit = self._entries.get(k)
            if hit is not None and hit[0] is grid:
                self._entries.move_to_end(k)
                return hit[1]
        value = build()
        if nbytes is None:
            for a in value:
                a.setflags(write=False)
            size = sum(a.nbytes for a in value)
        else:
            size = int(nbytes(value))
        self.put(grid, key, value, size)
        return value

    def peek(self, grid: GridMap, key: Any):
        """The value kept for ``(grid, key)`` or None, without building it or changing the order."""
        hit = self._entries.get((id(grid), key))
        return hit[1] if hit is not None and hit[0] is grid else None

    def take(self, grid: GridMap, key: Any):
        """The value kept for ``(grid, key)``, removed from the cache (its taker has it to itself until it
        puts it back with :meth:`put`), or None."""
        with self._lock:
            hit = self._entries.pop((id(grid), key), None)
            if hit is not None:
                self._bytes -= hit[2]
        return hit[1] if hit is not None and hit[0] is grid else None

    def put(self, grid: GridMap, key: Any, value: Any, size: int) -> None:
        """Keep ``value`` (of ``size`` bytes) for ``(grid, key)`` as the newest entry, dropping the oldest
        ones beyond the bounds."""
        k = (id(grid), key)
        size = int(size)
        entries = self._entries
        with self._lock:
            old = entries.pop(k, None)
            if old is not None:
                self._bytes -= old[2]
            entries[k] = (grid, value, size)
            self._bytes += size
            while len(entries) > 1 and (len(entries) > self.maps or self._bytes > self.max_bytes):
                self._bytes -= entries.popitem(last=False)[1][2]


#: Maps whose component labels are kept (per rule), and the most bytes of labels kept in all.
LABEL_CACHE_MAPS = 8
LABEL_CACHE_BYTES = 64 * 2**20
_labels_cache = MapCache(LABEL_CACHE_MAPS, LABEL_CACHE_BYTES)
#: Cost fields ``1 + w·cost`` kept (per map and weight): a query on a costmap does not recompute it.
_fields_cache = MapCache(4, 256 * 2**20)


def component_labels(grid: GridMap, collision: str) -> tuple[np.ndarray, np.ndarray]:
    """``(labels, sizes)`` of ``grid``'s free cells under ``collision`` (see
    :func:`~bcaco.geometry.components`; ``sizes[k]`` = cells labelled ``k``, ``sizes[0] = 0``), read-only,
    kept for the last :data:`LABEL_CACHE_MAPS` maps (at most :data:`LABEL_CACHE_BYTES`): repeated queries
    on one map label it once.
    """

    def build() -> tuple[np.ndarray, np.ndarray]:
        from ..geometry.graph import components  # here: a numba kernel module (base imports without numba)

        labels = components(grid.occupancy, collision)
        sizes = np.bincount(labels.ravel())
        sizes[0] = 0
        return labels, sizes

    labels, sizes = _labels_cache.get(grid, collision, build)
    return labels, sizes
