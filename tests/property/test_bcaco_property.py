"""BC-ACO's promises (issue 11): walkback indices stay upper bounds of the true distances and never rise;
with ``backtrack="first"`` the preliminary iteration completes a walk on every connected map."""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import bcaco
from bcaco import GridMap
from bcaco.geometry import build_graph, components, path_is_free
from bcaco.geometry.candidates import dense_candidates, edge_lengths
from bcaco.planners.aco_core import int_exponent
from bcaco.planners.bcaco_scan import TIE_RTOL, _favoured, _favoured_near, _spin
from bcaco.planners.bcaco_walk import NO_LOG, NO_PASS, WALKBACK_PASS, Side, WalkRule, _population, walk_state
from bcaco.planners.termination import Termination
from tests.helpers import grid_with_free_pair


def _connected(occ, collision, start, goal) -> bool:
    labels = components(occ, collision)
    return labels[start] == labels[goal] and labels[start] >= 0


@settings(max_examples=60, deadline=None)
@given(
    data=grid_with_free_pair(min_side=2, max_side=14, max_density=0.45),
    collision=st.sampled_from(["strict", "touch"]),
    adaptive_step=st.booleans(),
    max_step=st.sampled_from([None, 1, 2]),
    seed=st.integers(0, 2**16),
)
def test_backtracking_completes_a_walk_in_iteration_one(data, collision, adaptive_step, max_step, seed):
    occ, start, goal = data
    if start == goal or not _connected(occ, collision, start, goal):
        return
    # iterations=1 is the preliminary planning alone, with one ant per population (eq. 1: chi = 0)
    res = bcaco.plan(
        GridMap(occ), start, goal, seed=seed, collision=collision, iterations=1, adaptive_step=adaptive_step,
        max_step=max_step, candidates="lazy" if max_step else "auto",
    )  # fmt: skip
    assert res, res.message
    assert res.stats["first_complete_iteration"] == 1
    assert res.path[0] == start and res.path[-1] == goal
    assert path_is_free(occ, res.path, collision)


def _true_distances(graph, source: int) -> np.ndarray:
    w = edge_lengths(graph.indptr, graph.indices, graph.rows, graph.cols)
    m = csr_matrix((w, graph.indices, graph.indptr), shape=(graph.n, graph.n))
    return dijkstra(m, indices=source)


def _colony(occ, collision, start, goal, seed):
    """The dense visibility graph of ``start``'s component, its candidate set, the forward and reverse
    sides over fresh indices (``SE[S] = ES[E] = 0``, the rest inf) and fresh walk state."""
    graph = build_graph(occ, collision, radius=None, seed_cell=start)
    cs = dense_candidates(graph, occ)
    S, E, n = graph.node(start), graph.node(goal), graph.n
    indices = np.full(2 * n, np.inf)  # SE and ES side by side
    se, es = indices[0::2], indices[1::2]
    se[S] = es[E] = 0.0
    h_e = np.hypot(graph.rows - goal[0], graph.cols - goal[1])
    h_s = np.hypot(graph.rows - start[0], graph.cols - start[1])
    forward, reverse = Side(S, E, 0, indices, h_e), Side(E, S, 1, indices, h_s)
    st_ = walk_state(np.random.default_rng(seed), n, max(int(cs.row_len.max()), 1))
    return graph, cs, forward, reverse, st_


@settings(max_examples=40, deadline=None)
@given(
    data=grid_with_free_pair(min_side=2, max_side=10, max_density=0.4),
    collision=st.sampled_from(["strict", "touch"]),
    seed=st.integers(0, 2**16),
    backtrack=st.booleans(),
    relax=st.booleans(),
)
def test_walkback_indices_never_rise_and_stay_upper_bounds(data, collision, seed, backtrack, relax):
    """Every population call with walkback (and with or without the row relaxation): SE and ES only fall,
    and never below the true distance (Dijkstra on the visibility graph the ants walk)."""
    occ, start, goal = data
    if start == goal or not _connected(occ, collision, start, goal):
        return
    graph, cs, forward, reverse, st_ = _colony(occ, collision, start, goal, seed)
    S, E, se, es = forward.src, forward.dst, forward.write_idx, forward.read_idx
    to_s, to_e = _true_distances(graph, S), _true_distances(graph, E)
    rng = np.random.default_rng(seed)
    lowered = False
    for k in range(1, 7):
        rule = WalkRule(
            k == 1, 3.5**3, 3.0, int_exponent(3.0), 7.0, 7, bool(rng.integers(2)), backtrack, relax
        )
        for side in (forward, reverse):
            before_se, before_es = se.copy(), es.copy()
            length, nb, _, _ = _population(
                4, side, cs, rule, WALKBACK_PASS, False, st_, Termination().kernel(), NO_LOG, 0
            )
            assert (se <= before_se).all() and (es <= before_es).all(), "an index rose"
            lowered |= bool((es < before_es).any() if side is forward else (se < before_se).any())
            assert (se >= to_s - 1e-9).all() and (es >= to_e - 1e-9).all(), "an index below the true distance"
            if nb:  # a complete walk: walkback made the read index along it consistent with the walk
                read = es if side is forward else se
                assert read[side.src] <= length + 1e-9
    best = min(se[E], es[S])
    assert best >= to_s[E] - 1e-9
    if np.isfinite(best):
        assert lowered, "complete walks happened but walkback lowered nothing"


def test_walkback_pass_lowers_the_read_index_only_when_asked():
    """The same seeded walks with and without the backward pass (no row relaxation): without it ES is
    written only by the reverse population, so the forward population leaves it untouched."""
    occ = np.zeros((6, 6), dtype=bool)
    occ[1:5, 3] = True
    graph = build_graph(occ, "strict", radius=None, seed_cell=(0, 0))
    cs = dense_candidates(graph, occ)
    S, E, n = graph.node((5, 0)), graph.node((0, 5)), graph.n
    deg = int(cs.row_len.max())
    out = {}
    for backward in (NO_PASS, WALKBACK_PASS):
        indices = np.full(2 * n, np.inf)  # SE and ES side by side
        se, es = indices[0::2], indices[1::2]
        se[S] = es[E] = 0.0
        h = np.hypot(graph.rows - 0, graph.cols - 5)
        st_ = walk_state(np.random.default_rng(3), n, deg)
        rule = WalkRule(True, 1.0, 3.0, 3, 7.0, 7, True, True, False)
        length, nb, lost, _ = _population(
            3, Side(S, E, 0, indices, h), cs, rule, backward, False, st_, Termination().kernel(), NO_LOG, 0
        )
        assert nb > 0 and lost == 0
        out[backward] = (es.copy(), length)
    es_none, _ = out[NO_PASS]
    es_back, length = out[WALKBACK_PASS]
    assert np.isinf(np.delete(es_none, E)).all()  # only ES[E] = 0: nobody wrote ES
    assert es_back[S] <= length + 1e-12 and np.isfinite(es_back).sum() >= 3


@settings(max_examples=40, deadline=None)
@given(
    data=grid_with_free_pair(min_side=2, max_side=10, max_density=0.4),
    collision=st.sampled_from(["strict", "touch"]),
    seed=st.integers(0, 2**16),
)
def test_row_relaxation_leaves_every_scanned_row_consistent(data, collision, seed):
    """One forward ant with ``relax``: for every node p it scanned (every visited node but E, where it
    stops) and every candidate j of p that it never visited, SE[j] <= SE[p] + d(p, j)."""
    occ, start, goal = data
    if start == goal or not _connected(occ, collision, start, goal):
        return
    graph, cs, forward, _, st_ = _colony(occ, collision, start, goal, seed)
    S, E, se = forward.src, forward.dst, forward.write_idx
    rule = WalkRule(True, 1.0, 3.0, 3, 7.0, 7, True, True, True)
    length, nb, lost, _ = _population(
        1, forward, cs, rule, NO_PASS, False, st_, Termination().kernel(), NO_LOG, 0
    )
    assert nb > 0 and lost == 0  # backtracking: the one ant completes
    walk = list(st_.best[:nb])
    visited = st_.stamp == st_.stamp_ctr[0]
    w = edge_lengths(graph.indptr, graph.indices, graph.rows, graph.cols)
    for p in np.flatnonzero(visited):
        if p == E:
            continue
        for e in range(graph.indptr[p], graph.indptr[p + 1]):
            j = graph.indices[e]
            if not visited[j]:
                assert se[j] <= se[p] + w[e] + 1e-9
    assert se[E] <= length + 1e-9 and walk[0] == S and walk[-1] == E


# -- the roulette wheel over a scanned row ----------------------------------------------------------


def _one_pass_wheel(weight, fav, boost_w, r):
    """The roulette of eqs. (4)-(6) as one pass over the boosted weights (the kernel's reading before the
    prefix sums): the first entry of positive weight whose running sum exceeds r, else the last one."""
    acc, pick = 0.0, -1
    for q, w in enumerate(weight):
        w = w * boost_w if q == fav else w
        if w > 0.0:
            acc += w
            pick = q
            if r < acc:
                break
    return pick


@settings(max_examples=300, deadline=None)
@given(
    weight=st.lists(
        st.one_of(st.just(0.0), st.floats(1e-300, 1.0), st.sampled_from([1e-17, 0.25, 0.5])),
        min_size=1,
        max_size=40,
    ),
    fav=st.integers(-1, 39),
    boost_w=st.sampled_from([0.0, 1.0, 3.4**3, 7.3**6, 1e-300]),
    u=st.one_of(st.floats(0.0, 1.0, exclude_max=True), st.sampled_from([0.0, 1.0 - 2**-53])),
    extra=st.sampled_from([0.0, 1e-16, -1e-16]),
)
def test_the_wheel_over_prefix_sums_picks_as_one_pass(weight, fav, boost_w, u, extra):
    """``_spin`` (prefix sums up to the favoured entry, one by one past it) picks exactly the entry of the
    one-pass wheel, for any weights (zeros, tiny, absorbed), favoured entry, boost and draw, also when
    rounding leaves the draw at the very top."""
    w = np.array(weight)
    fav = fav if fav < len(w) else -1
    cum = np.cumsum(w)  # numpy's cumsum adds in order: the running sums of the scan
    total = (cum[-1] + (boost_w - 1.0) * w[fav] if fav >= 0 else cum[-1]) * (1.0 + extra)
    r = u * total
    assert _spin(w, cum, len(w), fav, boost_w, r) == _one_pass_wheel(w, fav, boost_w, r)


# -- the favoured entry of a row ----------------------------------------------------------------------


@settings(max_examples=500, deadline=None)
@given(
    low=st.one_of(st.floats(1e-3, 1e4), st.sampled_from([1.0, 28.284271247461902, 1e-300, 1e300])),
    steps=st.lists(
        st.one_of(
            st.integers(0, 10).map(lambda k: k / 2),  # multiples of TIE_RTOL / 2 around the bounds
            st.integers(0, 10).map(lambda k: k / 2),
            st.floats(0.0, 10.0),
            st.sampled_from([1e3, 1e9, np.nan]),  # far keys, entries not kept
        ),
        min_size=1,
        max_size=16,
    ),
    ulps=st.lists(st.integers(-3, 3), min_size=16, max_size=16),
    d=st.lists(st.sampled_from([1.0, 1.4142135623730951, 2.0, 2.23606797749979]), min_size=16, max_size=16),
    smallest=st.integers(0, 15),
)
@example(low=1.0, steps=[1.0, 0.0, 2.0], ulps=[0] * 16, d=[1.0, 1.0, 2.0] + [1.0] * 13, smallest=1)  # a tie
@example(low=1.0, steps=[0.5, 0.0, 4.5], ulps=[0] * 16, d=[1.0] * 16, smallest=1)  # between the bounds
def test_the_favoured_entry_from_the_keys_near_the_smallest(low, steps, ulps, d, smallest):
    """``_favoured_near`` (only the keys up to 4 TIE_RTOL above the smallest, the whole row if one lies
    between 4 and 8 TIE_RTOL above it) finds the entry of ``_favoured``'s pass over the whole row: keys
    clustered around the tie bounds, a few ulps either side, far keys, NaNs, in any order."""
    n = len(steps)
    keys = np.array([low * (1.0 + s * TIE_RTOL) for s in steps])
    for q in range(n):
        for _ in range(abs(ulps[q])):
            keys[q] = np.nextafter(keys[q], np.inf if ulps[q] > 0 else -np.inf)
    keys[keys < low] = low  # low is the smallest kept key, as in the scan
    keys[smallest % n] = low
    pool_d = np.array(d[:n])
    expected = _favoured(keys, n, 0, pool_d)
    assert _favoured_near(keys, n, 0, pool_d, low) == expected
    assert expected >= 0 and keys[expected] <= low * (1.0 + 2.0 * TIE_RTOL)


def test_the_favoured_entry_of_a_row_without_kept_keys_is_none():
    keys = np.full(5, np.nan)
    assert _favoured(keys, 5, 0, np.ones(5)) == -1 == _favoured_near(keys, 5, 0, np.ones(5), np.inf)
