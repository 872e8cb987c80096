"""BC-ACO: the equations as implemented, the ablation switches, and solution quality on the paper's map."""

from __future__ import annotations

import math

import numpy as np
import pytest

import bcaco
from bcaco import GridMap
from bcaco.geometry.candidates import dense_candidates
from bcaco.geometry.graph import Graph
from bcaco.planners.aco_core import adaptive_ant_count
from bcaco.planners.bcaco import BCACO
from bcaco.planners.bcaco_walk import Side, WalkRule, _walk, walk_state
from bcaco.planners.termination import Termination

G20 = bcaco.maps.literature("g20_classic")
EXACT_G20_TOUCH = 34.0285


def plan20(**kw):
    kw.setdefault("collision", "touch")
    return bcaco.plan(G20, (0, 0), (19, 19), planner="bc-aco", **kw)


# -- eq. (1): adaptive ant count ------------------------------------------------------------------


def test_adaptive_ant_count_follows_eq1():
    # chi = M (K - 1) = 2450, chi / (2K) = 24.5
    counts = [BCACO().ant_count(k) for k in range(1, 51)]
    assert len(counts) == 50
    assert counts[0] == math.floor(24.5 * (1 + 0.5 * math.cos(math.pi / 50))) == 36
    assert counts[24] == 24  # k = 25: cos(pi/2) = 0, floor(24.5)
    assert counts[-1] == math.floor(24.5 * 0.5) == 12
    assert all(a >= b for a, b in zip(counts, counts[1:], strict=False)), "many ants early, few late"
    assert {BCACO(adaptive_ants=False).ant_count(k) for k in range(1, 51)} == {25}
    assert adaptive_ant_count(1, 2, 1, 1.0) == 1, "never fewer than one ant"


# -- eq. (3a): the probability extension, both readings ----------------------------------------------


def _first_move_frequency(boost_estimate: bool, alpha: float, factor: float, draws: int = 20000) -> float:
    """Frequency with which an ant at node 0 moves first to node 1 rather than node 2.

    Node 1 has the smaller index (ES = 1.0) but is 3 away; node 2 has ES = 1.5 and is 1 away, so the
    smallest ES is node 1 and the smallest ES + d is node 2 (2.5 < 4).
    """
    rows = np.array([0, 0, 1, 5], dtype=np.int32)
    cols = np.array([0, 3, 0, 5], dtype=np.int32)
    indptr = np.array([0, 2, 3, 4, 4], dtype=np.int64)
    indices = np.array([1, 2, 3, 3], dtype=np.int32)
    node_of = np.full(36, -1, dtype=np.int32)
    node_of[rows * 6 + cols] = np.arange(4)
    graph = Graph(rows, cols, indptr, indices, node_of, 6, "hand-made", "strict")
    cs = dense_candidates(graph, np.zeros((6, 6), dtype=bool))
    indices = np.empty(8)  # SE and ES side by side
    indices[1::2] = [np.inf, 1.0, 1.5, 0.0]  # ES
    h = np.zeros(4)
    st = walk_state(np.random.default_rng(1), 4, 2)
    ai = int(alpha) if float(alpha).is_integer() else -1
    rule = WalkRule(False, factor**alpha, alpha, ai, 7.0, 7, boost_estimate, False, False)
    hits = 0
    for t in range(draws):
        indices[0::2] = [0.0, np.inf, np.inf, np.inf]  # SE
        n, _, _ = _walk(Side(0, 3, 0, indices, h), cs, rule, st, t + 1, False, Termination().kernel())
        assert n == 3
        hits += st.path[1] == 1
    return hits / draws


@pytest.mark.parametrize(
    "boost_estimate, alpha, factor",
    [(False, 1.0, 5.0), (True, 1.0, 5.0), (False, 2.0, 5.0), (True, 2.5, 3.0)],
)
def test_probability_extension_matches_eq3(boost_estimate, alpha, factor):
    eps1, eps2 = 1 / (1.0 + 3.0), 1 / (1.5 + 1.0)
    if boost_estimate:
        eps2 *= factor  # smallest ES + d
    else:
        eps1 *= factor  # smallest ES (eq. 3a literally)
    expected = eps1**alpha / (eps1**alpha + eps2**alpha)
    freq = _first_move_frequency(boost_estimate, alpha, factor)
    assert freq == pytest.approx(expected, abs=0.012)


# -- ablation switches --------------------------------------------------------------------------------


def test_adaptive_step_off_moves_only_to_8_neighbours():
    res = plan20(seed=3, adaptive_step=False)
    steps = np.abs(np.diff(np.array(res.path), axis=0)).max(axis=1)
    assert res and (steps == 1).all()
    assert res.length >= 34.3848 - 1e-4  # the 8-neighbour optimum
    assert res.stats["graph_edges"] == 1708  # the 8-neighbour graph of the component (touch)
    on = plan20(seed=3)
    assert on.stats["graph_edges"] == 19790 and np.abs(np.diff(np.array(on.path), axis=0)).max() > 1


def test_bidirectional_off_has_no_reverse_population():
    res = plan20(seed=4, bidirectional=False)
    budget = 2 * sum(BCACO().ant_count(k) for k in range(1, 51))
    assert res.stats["reverse_ants"] == 0 and res.stats["forward_ants"] == budget
    on = plan20(seed=4)
    assert on.stats["forward_ants"] == on.stats["reverse_ants"] == budget // 2
    assert res and res.path != on.path


def test_adaptive_ants_off_uses_half_colonies():
    res = plan20(seed=5, adaptive_ants=False)
    assert res.stats["forward_ants"] == res.stats["reverse_ants"] == 25 * 50


def test_patience_stops_early_and_only_truncates():
    full = plan20(seed=6, iterations=200)
    short = plan20(seed=6, iterations=200, patience=2)
    assert short.iterations < 200  # measured: 80-90 iterations on this map
    assert short.history == full.history[: short.iterations]


def test_callback_sees_each_iteration_and_can_stop():
    seen = []

    def cb(info):
        seen.append((info.iteration, info.best_length))
        return info.iteration == 5

    res = plan20(seed=8, callback=cb)
    assert [k for k, _ in seen] == [1, 2, 3, 4, 5]
    assert res.iterations == 5 and res.history == tuple(b for _, b in seen)


def test_boost_choice_validated():
    with pytest.raises(bcaco.InputError, match=r"boost='nearest' is not valid \(valid: estimate \| index\)"):
        plan20(seed=0, boost="nearest")


@pytest.mark.parametrize("bad", [{"ants": 0}, {"alpha": -1}, {"iterations": "abc"}, {"gamma": 1.5}])
def test_bad_parameter_values(bad):
    ((name, value),) = bad.items()
    with pytest.raises(bcaco.InputError, match=f"parameter {name}"):
        plan20(seed=0, **bad)


# -- quality on the paper's 20x20 map -----------------------------------------------------------------


def _lengths(boost: str) -> np.ndarray:
    return np.array([plan20(seed=s, boost=boost).length for s in range(20)])


def test_estimate_reaches_the_exact_optimum():
    """Issue 2: seeds 0..19, boost="estimate": best within 0.5 % of exact, mean within 3 %."""
    lengths = _lengths("estimate")
    assert lengths.min() <= EXACT_G20_TOUCH * 1.005
    assert lengths.mean() <= EXACT_G20_TOUCH * 1.03
    assert lengths.min() >= EXACT_G20_TOUCH - 1e-4


def test_index_reading_is_worse_than_estimate():
    """eq. (3a) read literally favours the smallest ES alone; measured 1.10 (best) / 1.14 (mean) x exact."""
    est, idx = _lengths("estimate"), _lengths("index")
    assert idx.mean() > est.mean()
    assert 1.0 <= idx.mean() / EXACT_G20_TOUCH <= 1.25


def u_trap() -> GridMap:
    """A U-shaped trap opening towards the start (Fig. 2): the straight line S→E runs into its bottom."""
    occ = np.zeros((20, 20), dtype=bool)
    occ[4:16, 13] = True  # bottom of the U, facing the goal
    occ[4, 6:14] = True  # arms towards the start
    occ[15, 6:14] = True
    return GridMap(occ, name="u_trap")


def test_escapes_a_u_trap():
    grid = u_trap()
    exact = bcaco.plan(grid, (10, 1), (10, 18), planner="exact", collision="touch").length
    lengths = [bcaco.plan(grid, (10, 1), (10, 18), seed=s, collision="touch").length for s in range(10)]
    assert max(lengths) <= exact * 1.05


# -- issue 11: dead ends, walkback and a plain failure ---------------------------------------------------

#: A comb: the straight way towards the goal runs into dead-end teeth; the way through is the bottom row.
COMB = np.array(
    [[0, 0, 0, 0, 0, 0, 0, 0, 0], [1, 1, 0, 1, 0, 1, 0, 1, 0], [0, 0, 0, 1, 0, 1, 0, 1, 0],
     [0, 1, 1, 1, 0, 1, 0, 1, 0], [0, 0, 0, 0, 0, 1, 0, 0, 0]], dtype=bool,
)  # fmt: skip


def test_dead_ends_kill_ants_without_backtracking_and_the_failure_is_plain():
    grid = GridMap(COMB)
    kw = dict(seed=None, collision="strict", iterations=1, adaptive_step=False)
    fails = []
    for seed in range(40):
        kw["seed"] = seed
        none = bcaco.plan(grid, (2, 0), (4, 8), backtrack="none", **kw)
        first = bcaco.plan(grid, (2, 0), (4, 8), backtrack="first", **kw)
        assert first and first.stats["lost_ants"] == 0, "backtracking ants never die on a connected map"
        if not none:
            fails.append(none)
    assert fails, "the comb should kill some tabu-list ants"
    for res in fails:
        assert res.status == bcaco.Status.FAILED and res.path == () and res.stats["lost_ants"] == 2
        assert "no ant reached the goal in 1 iterations although a path exists" in res.message
        assert "backtrack=all" in res.message and "theta-star" in res.message


def test_walkback_reaches_the_optimum_on_the_paper_map():
    """The defaults on the 20x20 map (touch): every one of 8 seeds at the exact optimum 34.0285, stable
    early (issue 11 targets: >= 18/20 at the optimum, mean stable iteration <= 8; benchmarks measure 20)."""
    runs = [plan20(seed=s) for s in range(8)]
    assert all(abs(r.length - 34.02848514110362) < 1e-9 for r in runs)
    assert np.mean([r.stable_iteration for r in runs]) <= 8
    one_way = [plan20(seed=s, walkback=False, relax=False) for s in range(8)]
    assert np.mean([r.length for r in one_way]) > np.mean([r.length for r in runs])


# -- the iteration kernel: one seeded run however it is driven (issue 12) ---------------------------------

KERNEL_CASES = [  # (collision, params, seed)
    ("touch", {}, 0),
    ("strict", {"boost": "index", "alpha": 2.5}, 1),
    ("touch", {"bidirectional": False, "walkback": False}, 2),
    ("strict", {"backtrack": "all", "relax": False, "prelim_beta": 6.5}, 3),
    ("touch", {"max_step": 3, "adaptive_ants": False, "patience": 4}, 4),
    ("strict", {"adaptive_step": False, "backtrack": "none"}, 5),
]


def _same_run(a, b):
    assert (a.path, a.length, a.history) == (b.path, b.length, b.history)
    assert a.stable_iteration == b.stable_iteration
    counters = ("lost_ants", "forward_ants", "reverse_ants", "first_complete_iteration", "candidate_scans")
    assert {k: a.stats[k] for k in counters} == {k: b.stats[k] for k in counters}


@pytest.mark.parametrize("collision, params, seed", KERNEL_CASES)
def test_the_iteration_kernel_runs_as_the_stepwise_and_the_recorded_loops(collision, params, seed):
    """A plain run (the iterations in one kernel call), one with a callback (a call per iteration, Python
    ending each) and one recording the walks (a call per ant): the same seeded run, ant for ant."""
    kw = dict(seed=seed, collision=collision, iterations=12, **params)
    plain = plan20(**kw)
    seen = []
    stepwise = plan20(callback=lambda info: seen.append(info.iteration), **kw)
    recorded = plan20(record="walks", **kw)
    _same_run(plain, stepwise)
    _same_run(plain, recorded)
    assert seen == list(range(1, plain.iterations + 1))
    assert 0 < plain.time_to_stable_s <= plain.time_s  # the kernel's clock is the run's


@pytest.mark.parametrize(
    "collision, params",
    [("touch", {}), ("strict", {"prelim_beta": 6.5, "relax": False}), ("touch", {"backtrack": "all"})],
)
def test_preliminary_weights_kept_by_row_leave_every_walk_as_it_was(monkeypatch, collision, params):
    """Issue 12: iteration 1 weighs a row by ``(1/(d + ‖j − T‖))^prelim_beta``, the same for every ant of a
    population, so a dense set's rows are weighed once a run (``Side.pre_w``); without (lazy sets, large
    dense ones) each scan weighs its row. Both give the same seeded runs, ant for ant."""
    from bcaco.planners import bcaco as module
    from bcaco.planners.aco_core import power
    from bcaco.planners.bcaco_scan import _prelim_row, _scan_classic
    from bcaco.planners.problem import Problem

    kept = [plan20(seed=s, collision=collision, iterations=6, **params) for s in range(3)]
    monkeypatch.setattr(module, "PRELIM_WEIGHTS_MAX", 0)
    for a, s in zip(kept, range(3), strict=True):
        _same_run(a, plan20(seed=s, collision=collision, iterations=6, **params))
    # one row, scanned both ways: the same weights, sums and relaxed indices, bit for bit
    cs = BCACO().build_candidates(Problem(G20, (0, 0), (19, 19), collision=collision))[0]
    n = cs.row_len.shape[0]
    rng = np.random.default_rng(5)
    h, idx = rng.random(n) * 30, np.where(rng.random(2 * n) < 0.3, np.inf, rng.random(2 * n) * 40)
    stamp = np.where(rng.random(n) < 0.2, 9, 0)
    pre_w = np.full(cs.pool_idx.shape[0], np.nan)
    for cur in (0, 57, n - 1):
        row, deg = cs.row_start[cur], cs.row_len[cur]
        _prelim_row(row, deg, cs.pool_idx, cs.pool_d, h, 6.5, -1, pre_w)
        j = cs.pool_idx[row : row + deg]
        want = [power(1.0 / x, 6.5, -1) for x in cs.pool_d[row : row + deg] + h[j]]
        assert np.array_equal(pre_w[row : row + deg], want)
        outs = []
        for classic in (True, False):
            w, c, ix = np.empty(deg), np.empty(deg), idx.copy()
            head = (row, deg, 9, 1.5, cs.pool_idx, cs.pool_d, stamp, ix, 0, True)
            tail = (h, 6.5, -1, w, c, h, False) if classic else (h, 1.0, 1, w, c, pre_w, True)  # given
            res = _scan_classic(*head, *tail)
            outs.append((res, w.tolist(), c.tolist(), ix.tolist()))
        assert outs[0] == outs[1] and outs[0][0][0] == np.sum(stamp[j] != 9)


def test_the_iteration_kernel_keeps_the_time_limit():
    """Without a callback the kernel times the iterations itself: it stops at the end of the first one
    past the limit, as the stepwise loop does."""
    r = plan20(seed=1, iterations=1_000_000, time_limit=0.05)
    assert r.stats["stopped"] == "time_limit" and 1 <= r.iterations < 1_000_000
    assert len(r.history) == r.iterations and r.time_s >= 0.05
    assert r.status == "ok" and r.length == min(r.history)


def test_dense_candidate_sets_are_kept_per_map_and_reused_unchanged():
    """Issue 12: a dense candidate set is built once per map, component, rule, bound and cost weight, and
    the walks leave it as built (a cached run equals a fresh one, seed for seed)."""
    from bcaco.planners import bcaco as module
    from bcaco.planners.problem import Problem

    grid = bcaco.maps.literature("g20_classic")
    problem = Problem(grid, (0, 0), (19, 19), collision="touch")
    planner = bcaco.get_planner("bc-aco")()
    first = planner.build_candidates(problem)
    assert planner.build_candidates(Problem(grid, (19, 19), (0, 0), collision="touch")) is first
    before = [a.copy() for a in (first[0].pool_idx, first[0].pool_d, first[0].row_start, first[0].row_len)]
    cached = [bcaco.plan(grid, (0, 0), (19, 19), seed=s, collision="touch") for s in range(3)]
    after = (first[0].pool_idx, first[0].pool_d, first[0].row_start, first[0].row_len)
    assert all(np.array_equal(a, b) for a, b in zip(before, after, strict=True))
    module.DENSE_CACHE.clear()
    fresh = [bcaco.plan(grid, (0, 0), (19, 19), seed=s, collision="touch") for s in range(3)]
    assert [(r.path, r.history) for r in cached] == [(r.path, r.history) for r in fresh]
    strict = planner.build_candidates(Problem(grid, (0, 0), (19, 19), collision="strict"))
    assert strict is not planner.build_candidates(problem)  # another rule, another set


def _lazy_runs(grid, queries, **kw):
    return [
        bcaco.plan(grid, s, g, seed=seed, collision="touch", candidates="lazy", max_step=4, **kw)
        for s, g, seed in queries
    ]


def test_lazy_candidate_sets_are_kept_with_their_rows_and_results_unchanged():
    """Issue 12: a lazy set goes back to LAZY_CACHE after a run with the rows it computed; the next run on
    the map computes only the rows it lacks, and every run equals the same run on a fresh set."""
    from bcaco.planners import bcaco as module

    grid = bcaco.maps.literature("g30_pso")
    queries = [((29, 0), (0, 29), 0), ((29, 0), (0, 29), 0), ((0, 0), (29, 29), 1), ((29, 0), (0, 29), 2)]
    module.LAZY_CACHE.clear()
    kept = _lazy_runs(grid, queries)
    first, again = kept[0].stats, kept[1].stats
    assert first["rows_reused"] == 0 and first["rows_computed"] > 0
    # the same query and seed visit the same nodes: every row is there already
    assert again["rows_reused"] == first["rows_computed"] and again["rows_computed"] == 0
    assert kept[2].stats["rows_reused"] == first["rows_computed"]
    fresh = []
    for q in queries:
        module.LAZY_CACHE.clear()
        fresh += _lazy_runs(grid, [q])
    assert all(r.stats["rows_reused"] == 0 for r in fresh)
    assert [(r.path, r.history) for r in kept] == [(r.path, r.history) for r in fresh]
    assert len(module.LAZY_CACHE) == 1


def test_lazy_sets_are_checked_out_and_dropped_when_half_full_or_after_an_error():
    """A kept set is taken out while a run uses it (a second taker gets none), a set more than half full
    is not put back (a tiny ``cache_mb``), and a run that raises does not put its set back."""
    from bcaco.planners import bcaco as module
    from bcaco.planners.cache import MapCache

    grid = bcaco.maps.literature("g30_pso")
    cache = MapCache(2, 1000)
    cache.put(grid, "k", "value", 10)
    assert ((grid, "k") in cache) and cache.take(grid, "k") == "value"
    assert cache.take(grid, "k") is None and len(cache) == 0
    cache.put(grid, "a", 1, 600)
    cache.put(grid, "b", 2, 600)  # over max_bytes: the older entry goes
    assert (grid, "b") in cache and (grid, "a") not in cache
    module.LAZY_CACHE.clear()
    small = _lazy_runs(grid, [((29, 0), (0, 29), 0)], cache_mb=0.01)[0]
    assert small.stats["rows_computed"] > 0 and len(module.LAZY_CACHE) == 0
    big = _lazy_runs(grid, [((29, 0), (0, 29), 0)])[0]
    assert (small.path, small.history) == (big.path, big.history) and len(module.LAZY_CACHE) == 1
    module.LAZY_CACHE.clear()

    def fail(info):
        raise RuntimeError("stop")

    with pytest.raises(RuntimeError):
        _lazy_runs(grid, [((29, 0), (0, 29), 0)], callback=fail)
    assert len(module.LAZY_CACHE) == 0


def test_concurrent_lazy_runs_on_one_map_each_get_their_own_set():
    """Two threads planning on one map at once (nogil kernels): the one that finds the set kept takes it,
    the other builds its own; both results equal the sequential ones."""
    from concurrent.futures import ThreadPoolExecutor

    from bcaco.planners import bcaco as module

    grid = bcaco.maps.literature("g30_pso")
    queries = [((29, 0), (0, 29), s) for s in range(4)]
    module.LAZY_CACHE.clear()
    want = [(r.path, r.history) for r in _lazy_runs(grid, queries)]
    with ThreadPoolExecutor(2) as pool:
        got = list(pool.map(lambda q: _lazy_runs(grid, [q])[0], queries))
    assert [(r.path, r.history) for r in got] == want
