"""Scalable candidate sets and pruning (issue 7): lazy rows equal dense ones, radius bounds are exact,
pruning never lengthens a path nor makes it collide."""

from __future__ import annotations

import numba
import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

import bcaco
from bcaco import GridMap
from bcaco.geometry import build_graph, components, path_is_free, prune_path
from bcaco.geometry.candidates import dense_candidates, ensure_row, lazy_candidates, swept_candidates
from bcaco.geometry.graph import component_nodes
from bcaco.planners import path_length
from tests.helpers import grid_with_free_pair, grids


def lazy_rows(occ, collision, seed, radius, cache_bytes=1 << 20):
    rows, cols, node_of = component_nodes(occ, collision, seed)
    code = 1 if collision == "strict" else 0
    cs = lazy_candidates(occ, rows, cols, node_of, code, radius, cache_bytes)
    out = {}
    for i in range(rows.shape[0]):
        start, length = ensure_row(cs, i)
        out[i] = (cs.pool_idx[start : start + length].tolist(), cs.pool_d[start : start + length].tolist())
    return out


@settings(max_examples=60)
@given(
    occ=grids(min_side=1, max_side=11, max_density=0.4),
    collision=st.sampled_from(["strict", "touch"]),
    radius=st.one_of(st.none(), st.integers(1, 6)),
    cache_bytes=st.sampled_from([0, 200, 1 << 20]),
)
def test_lazy_rows_equal_the_dense_graph(occ, collision, radius, cache_bytes):
    free = np.argwhere(~occ)
    if len(free) == 0:
        return
    seed = tuple(int(v) for v in free[0])
    dense = build_graph(occ, collision, radius=radius, seed_cell=seed)
    lazy = lazy_rows(occ, collision, seed, radius, cache_bytes)
    full = build_graph(occ, collision, radius=None, seed_cell=seed)
    for i in range(dense.n):
        ids, dists = lazy[i]
        assert ids == dense.neighbours(i).tolist(), "same rows, same (node) order, cached or not"
        ri, ci = dense.rows[i], dense.cols[i]
        assert np.allclose(dists, np.hypot(dense.rows[ids] - ri, dense.cols[ids] - ci))
        # the radius-bounded set is exactly the visible cells within the radius
        visible = full.neighbours(i)
        if radius is not None:
            near = np.maximum(np.abs(full.rows[visible] - ri), np.abs(full.cols[visible] - ci)) <= radius
            visible = visible[near]
        assert ids == visible.tolist()


@settings(max_examples=25)
@given(
    case=grid_with_free_pair(min_side=3, max_side=12, max_density=0.35),
    collision=st.sampled_from(["strict", "touch"]),
    seed=st.integers(0, 2**31 - 1),
    max_step=st.one_of(st.none(), st.integers(1, 5)),
)
def test_lazy_and_dense_bcaco_give_the_same_seeded_result(case, collision, seed, max_step):
    occ, start, goal = case
    labels = components(occ, collision)
    if start == goal or labels[start] != labels[goal]:
        return
    grid = GridMap(occ)
    kw = dict(seed=seed, collision=collision, iterations=12, ants=12, max_step=max_step)
    dense = bcaco.plan(grid, start, goal, candidates="dense", **kw)
    lazy = bcaco.plan(grid, start, goal, candidates="lazy", **kw)
    tiny = bcaco.plan(grid, start, goal, candidates="lazy", cache_mb=1e-4, **kw)
    assert dense.path == lazy.path == tiny.path
    assert dense.history == lazy.history == tiny.history
    assert (dense.params["candidates"], lazy.params["candidates"]) == ("dense", "lazy")


#: Found by hypothesis: one greedy pass leaves [(0,4), (1,2), (2,0)], which prunes again to [(0,4), (2,0)].
ONE_PASS_IS_NOT_ENOUGH = (np.array([[0] * 7, [0] * 7, [0, 0, 1, 0, 0, 0, 0]], dtype=bool), (0, 4), (2, 0))


@settings(max_examples=25)
@given(
    case=grid_with_free_pair(min_side=3, max_side=14, max_density=0.35),
    collision=st.sampled_from(["strict", "touch"]),
    planner=st.sampled_from(["astar", "theta-star", "bc-aco", "aco", "tdi-msaco"]),
    seed=st.integers(0, 2**31 - 1),
)
@example(case=ONE_PASS_IS_NOT_ENOUGH, collision="touch", planner="astar", seed=0)
def test_pruning_never_lengthens_nor_collides(case, collision, planner, seed):
    occ, start, goal = case
    labels = components(occ, collision)
    if labels[start] != labels[goal]:
        return
    grid = GridMap(occ)
    kw = {"iterations": 10, "ants": 10} if planner in ("bc-aco", "aco", "tdi-msaco") else {}
    raw = bcaco.plan(grid, start, goal, planner=planner, seed=seed, collision=collision, **kw)
    if not raw:
        return
    pruned = bcaco.plan(grid, start, goal, planner=planner, seed=seed, collision=collision, prune=True, **kw)
    assert pruned.path[0] == start and pruned.path[-1] == goal
    assert set(pruned.path) <= set(raw.path)
    assert path_is_free(occ, pruned.path, collision)
    assert pruned.length <= raw.length + 1e-9
    assert pruned.stats["unpruned_length"] == raw.length and pruned.stats["unpruned_nodes"] == raw.nodes
    assert pruned.length == path_length(pruned.path)
    assert prune_path(occ, pruned.path, collision) == list(pruned.path), "pruning leaves nothing to prune"


def test_pruning_runs_to_a_fixpoint():
    occ, start, goal = ONE_PASS_IS_NOT_ENOUGH
    path = bcaco.plan(GridMap(occ), start, goal, planner="astar", collision="touch").path
    assert path == ((0, 4), (1, 3), (1, 2), (2, 1), (2, 0))
    assert prune_path(occ, path, "touch") == [(0, 4), (2, 0)]


@settings(max_examples=60, deadline=None)
@given(
    occ=grids(min_side=2, max_side=12, max_density=0.45),
    collision=st.sampled_from(["strict", "touch"]),
    radius=st.one_of(st.none(), st.integers(1, 5)),
)
def test_swept_rows_are_the_dense_graphs_candidate_set(occ, collision, radius):
    """``swept_candidates`` (every row by the visibility sweep) is the candidate set ``dense_candidates``
    makes of ``build_graph``: the same arrays, byte for byte, and the same numba type."""
    free = np.argwhere(~occ)
    if len(free) == 0:
        return
    seed = tuple(int(v) for v in free[-1])
    rows, cols, node_of = component_nodes(occ, collision, seed)
    span = max(occ.shape) - 1 if radius is None else min(radius, max(occ.shape) - 1)
    swept = swept_candidates(occ, rows, cols, node_of, int(collision == "strict"), span)
    dense = dense_candidates(build_graph(occ, collision, radius=radius, seed_cell=seed), occ)
    assert numba.typeof(swept) == numba.typeof(dense)
    for name, a in zip(swept._fields, swept, strict=True):
        b = getattr(dense, name)
        if isinstance(a, np.ndarray):
            assert (a.dtype, a.shape, a.tobytes()) == (b.dtype, b.shape, b.tobytes()), name
        elif name != "sweep":
            assert a == b, name
