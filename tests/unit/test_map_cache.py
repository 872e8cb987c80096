"""MapCache: an LRU bounded by entries and by bytes, whose byte total follows puts, takes and evictions."""

from __future__ import annotations

import numpy as np

from bcaco.maps.grid import GridMap
from bcaco.planners.cache import MapCache


def _maps(n: int) -> list[GridMap]:
    return [GridMap(np.zeros((2, 2), dtype=bool)) for _ in range(n)]


def test_the_byte_bound_drops_the_oldest_entries_and_follows_takes_and_replacements():
    a, b, c = _maps(3)
    cache = MapCache(maps=10, max_bytes=100)
    cache.put(a, "k", "A", 40)
    cache.put(b, "k", "B", 40)
    cache.put(c, "k", "C", 40)  # 120 > 100: a goes
    assert (a, "k") not in cache and (b, "k") in cache and (c, "k") in cache
    assert cache.take(b, "k") == "B" and cache.take(b, "k") is None  # checked out: 40 bytes left
    cache.put(a, "k", "A", 60)  # 100: both stay
    assert (a, "k") in cache and (c, "k") in cache
    cache.put(a, "k", "A2", 60)  # a replaced, not counted twice
    assert (c, "k") in cache and cache.peek(a, "k") == "A2"
    cache.put(b, "k", "B", 1)  # 60 + 60 + 1 > 100: c (the oldest) goes
    assert (c, "k") not in cache and len(cache) == 2
    cache.clear()
    cache.put(c, "k", "C", 100)  # after clear() the total starts from zero
    assert (c, "k") in cache and len(cache) == 1


def test_the_newest_entry_is_kept_even_above_the_bound_and_the_entry_bound_holds():
    a, b, c = _maps(3)
    cache = MapCache(maps=2, max_bytes=10)
    cache.put(a, "k", "A", 50)
    assert (a, "k") in cache  # alone above the bound: kept
    cache.put(b, "k", "B", 5)
    assert (a, "k") not in cache and (b, "k") in cache
    cache.put(c, "k", "C", 1)
    cache.put(a, "x", "A", 1)  # three entries > maps=2: b goes
    assert len(cache) == 2 and (b, "k") not in cache
