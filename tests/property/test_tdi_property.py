"""TDI-MSACO's terminal distance index and multi-step moves, on random maps (hypothesis)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import bcaco
from bcaco import GridMap, Status
from bcaco.geometry import build_graph, components, path_is_free
from bcaco.planners.tdi_msaco import TDIMSACO
from tests.helpers import grid_with_free_pair


@settings(max_examples=30)
@given(
    case=grid_with_free_pair(min_side=3, max_side=12, max_density=0.35),
    step=st.sampled_from([1, 2, 3]),
    collision=st.sampled_from(["strict", "touch"]),
    seed=st.integers(0, 2**31 - 1),
)
def test_tdi_never_increases_and_bounds_the_true_distance(case, step, collision, seed):
    occ, start, goal = case
    labels = components(occ, collision)
    if start == goal or labels[start] != labels[goal]:
        return
    problem = bcaco.make_problem(GridMap(occ), start, goal, collision)
    trace: list[np.ndarray] = []
    planner = TDIMSACO(iterations=8, ants=10, step=step)
    res = planner.search(problem, np.random.default_rng(seed), trace=trace)
    assert len(trace) == res.iterations + 1
    graph = build_graph(occ, collision, radius=step, seed_cell=start)
    e = graph.node(goal)
    init = 10 * math.hypot(start[0] - goal[0], start[1] - goal[1])
    assert (trace[0] == np.where(np.arange(graph.n) == e, 0.0, init)).all()
    for before, after in zip(trace, trace[1:], strict=False):
        assert (after <= before).all(), "TDI never increases"
    # true distance to E on the same move graph
    src = np.repeat(np.arange(graph.n), np.diff(graph.indptr))
    w = np.hypot(graph.rows[src] - graph.rows[graph.indices], graph.cols[src] - graph.cols[graph.indices])
    true = dijkstra(csr_matrix((w, graph.indices, graph.indptr), shape=(graph.n, graph.n)), indices=e)
    final = trace[-1]
    lowered = final < init
    assert (final[lowered] >= true[lowered] - 1e-9).all(), "a lowered TDI is a real walk's length"
    if res.status is Status.OK:
        jumps = np.abs(np.diff(np.array(res.path), axis=0)).max(axis=1)
        assert jumps.max() <= step
        assert path_is_free(occ, res.path, collision)
        s = graph.node(start)
        # the answer follows the pointers, no longer than the start's index (a real walk's length) and
        # than the best walk, which lowered that index at least to its own length
        assert res.length <= final[s] + 1e-9
        assert final[s] <= res.stats["walk_length"] + 1e-9
