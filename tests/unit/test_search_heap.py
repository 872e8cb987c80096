"""The best-first search's open list (``planners/_search.py``): an indexed binary heap whose expansion
order is fixed by the keys alone — smaller f, larger g, earlier offer — exactly the order of a search that
finds the smallest key by a scan; cost-blind A* forms each g and f from its step counts, so equally long
paths tie exactly."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bcaco.planners import _grid, _search
from tests.helpers import random_grid

SQRT2 = math.sqrt(2.0)


def reference_order(occ: np.ndarray, start, goal, strict: bool) -> list[int]:
    """8-neighbour A* in plain Python with re-keying in place: every step expands the open node of
    smallest key (f, -g, counter at its last improvement), found by a scan — no heap at all. A cost
    ``a + b·sqrt 2`` (a straight, b diagonal steps) is the float ``a + b * SQRT2``."""
    h, w = occ.shape
    gr, gc = goal

    def length(a, b):
        return a + b * SQRT2

    def octile(r, c):  # (straight, diagonal) steps to the goal on an empty grid
        dr, dc = abs(r - gr), abs(c - gc)
        return max(dr, dc) - min(dr, dc), min(dr, dc)

    steps = {start: (0, 0)}
    key = {start: (length(*octile(*start)), -0.0, 0)}
    closed: set = set()
    counter = 1
    order = []
    while key:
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
                a, b = steps[u]
                a, b = (a, b + 1) if diagonal else (a + 1, b)
                gv = length(a, b)
                if v in key and gv >= length(*steps[v]):
                    continue
                steps[v] = (a, b)
                ha, hb = octile(*v)
                key[v] = (length(a + ha, b + hb), -gv, counter)
                counter += 1
    return order


def heap_search(occ: np.ndarray, start, goal, strict: bool) -> list[int]:
    """The planner's A* kernel (:func:`._grid.astar_run`, one batch): its expansion order."""
    w = occ.shape[1]
    buf = _grid.grid_buffer(occ.shape)
    (sr, sc), (gr, gc) = start, goal
    order = np.empty(occ.size, np.int32)
    opts = _grid.BEGIN | _grid.FILL | (_grid.STRICT if strict else 0)
    state = _grid.astar_run(
        occ, buf, sr * w + sc, gr * w + gc, opts, 1 << 40, order, _search.NO_FIELD, _search.NO_MARKS
    )
    assert state != _search.RUNNING
    meta = _search.search_meta(buf)
    return order[: int(meta[2])].tolist()


@pytest.mark.parametrize("strict", [False, True])
def test_the_expansion_order_is_that_of_a_search_that_rekeys_in_place(strict):
    rng = np.random.default_rng(3)
    total = 0
    for _ in range(8):
        occ = random_grid(rng, 14, 17, 0.3)
        free = np.argwhere(~occ)
        start, goal = tuple(map(int, free[0])), tuple(map(int, free[-1]))
        got = heap_search(occ, start, goal, strict)
        assert got == reference_order(occ, start, goal, strict)
        total += len(got)
    assert total > 200  # the maps are not all trivial


@pytest.mark.parametrize("strict", [False, True])
def test_equal_lengths_tie_exactly_on_an_empty_map(strict):
    # every cell of the parallelogram of shortest paths has the same f; the larger g goes first, so the
    # search walks one shortest path and expands nothing else
    occ = np.zeros((30, 41), dtype=bool)
    for goal in ((29, 40), (0, 40), (17, 3), (29, 0)):
        got = heap_search(occ, (5, 12), goal, strict)
        steps = max(abs(goal[0] - 5), abs(goal[1] - 12))
        assert len(got) == steps + 1
