"""The best-first search's open list (``planners/_search.py``): a binary heap with lazy deletion whose
expansion order is fixed by the keys alone — smaller f, larger g, earlier offer — exactly the order of a
search that re-keys open nodes in place; and the compaction of a full heap leaves that order unchanged."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bcaco.planners import _search
from tests.helpers import random_grid

SQRT2 = math.sqrt(2.0)


def reference_order(occ: np.ndarray, start, goal, strict: bool, peaks: list | None = None) -> list[int]:
    """8-neighbour A* in plain Python with re-keying in place: every step expands the open node of
    smallest key (f, -g, counter at its last improvement), found by a scan — no heap at all."""
    h, w = occ.shape
    gr, gc = goal

    def octile(r, c):
        dr, dc = abs(r - gr), abs(c - gc)
        return (dr + dc) + (SQRT2 - 2.0) * min(dr, dc)

    g = {start: 0.0}
    key = {start: (octile(*start), -0.0, 0)}
    closed: set = set()
    counter = 1
    order = []
    while key:
        if peaks is not None:
            peaks.append(len(key))
        u = min(key, key=key.__getitem__)
        del key[u]
        closed.add(u)
        order.append(u[0] * w + u[1])
        if u == goal:
            break
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                v = (u[0] + dr, u[1] + dc)
                if (dr, dc) == (0, 0) or not (0 <= v[0] < h and 0 <= v[1] < w) or occ[v] or v in closed:
                    continue
                diagonal = dr != 0 and dc != 0
                if diagonal and strict and (occ[u[0], v[1]] or occ[v[0], u[1]]):
                    continue
                gv = g[u] + (SQRT2 if diagonal else 1.0)
                if v in key and gv >= g[v]:
                    continue
                g[v] = gv
                key[v] = (gv + octile(*v), -gv, counter)
                counter += 1
    return order


def heap_search(occ: np.ndarray, start, goal, strict: bool, cap: int = -1):
    """The kernel's A* with ``cap`` heap slots: ``(expansion order, compactions)``."""
    w = occ.shape[1]
    buf = _search.grid_buffer(occ.shape, None if cap < 0 else cap)
    (sr, sc), (gr, gc) = start, goal
    order = np.empty(occ.size, np.int32)
    _search.grid_start(
        occ,
        buf,
        sr * w + sc,
        gr * w + gc,
        int(strict),
        False,
        1 << 40,
        order,
        _search.NO_FIELD,
        _search.NO_MARKS,
    )
    meta = _search.search_meta(buf)
    return order[: int(meta[2])].tolist(), int(meta[4])


@pytest.mark.parametrize("strict", [False, True])
def test_the_expansion_order_is_that_of_a_search_that_rekeys_in_place(strict):
    rng = np.random.default_rng(3)
    total = 0
    for _ in range(8):
        occ = random_grid(rng, 14, 17, 0.3)
        free = np.argwhere(~occ)
        start, goal = tuple(map(int, free[0])), tuple(map(int, free[-1]))
        got, _ = heap_search(occ, start, goal, strict)
        assert got == reference_order(occ, start, goal, strict)
        total += len(got)
    assert total > 200  # the maps are not all trivial


@pytest.mark.parametrize("strict", [False, True])
def test_a_full_heap_is_compacted_without_changing_the_order(strict):
    rng = np.random.default_rng(5)
    compacted = 0
    for _ in range(10):
        occ = random_grid(rng, 16, 16, 0.2)
        free = np.argwhere(~occ)
        start, goal = tuple(map(int, free[0])), tuple(map(int, free[-1]))
        full, none = heap_search(occ, start, goal, strict)
        assert none == 0  # one slot a node: never full
        # as few slots as the open list needs at its largest (the reference re-keys in place, so its
        # open set is the open list without stale entries)
        peak = max_open(occ, start, goal, strict)
        small, compactions = heap_search(occ, start, goal, strict, cap=peak + 1)
        assert small == full
        compacted += compactions
    assert compacted > 0


def max_open(occ: np.ndarray, start, goal, strict: bool) -> int:
    """The largest number of open nodes during the reference search of :func:`reference_order`."""
    peaks: list[int] = []
    reference_order(occ, start, goal, strict, peaks)
    return max(peaks)


def test_compact_keeps_exactly_the_live_entries_as_a_heap():
    n = 12
    buf = _search.alloc_search(n)
    s = _search.init_search(buf, n, n, 0)
    s.flag[:] = _search.OPEN
    s.flag[[2, 7]] = _search.CLOSED
    s.g[:] = np.arange(n, dtype=float)
    # entries: every node once with its g (live unless closed), node 5 also with a superseded larger g
    nodes = [*range(n), 5]
    gvals = [float(v) for v in range(n)] + [9.5]
    for i, (v, gv) in enumerate(zip(nodes[:n], gvals[:n], strict=True)):
        s.hv[i], s.hf[i], s.hg[i], s.hq[i] = v, 20.0 - gv, gv, i
    # make the table one slot short of the 13 entries: replace node 11's entry by the stale one of 5
    s.hv[11], s.hf[11], s.hg[11], s.hq[11] = 5, 11.0, 9.5, 99
    size = _search._compact(s.hf, s.hg, s.hq, s.hv, s.g, s.flag, n)
    live = sorted(s.hv[:size].tolist())
    assert live == [v for v in range(11) if v not in (2, 7)]
    for i in range(1, size):  # heap property: a parent comes first
        p = (i - 1) // 2
        assert (s.hf[p], -s.hg[p], s.hq[p]) < (s.hf[i], -s.hg[i], s.hq[i])
