"""BC-ACO: bi-directional collaborative ant colony optimisation (the paper, §III; SPEC §2 "bc-aco").

The planner in five pieces, with the paper's equation numbers:

1. **Adaptive step size** (§III-A, Algorithm 1): an ant at node ``i`` may move to any free cell ``j`` whose
   centre it sees, ``allowed(i)`` = the visibility graph of :func:`bcaco.geometry.build_graph`
   (``adaptive_step=False``: the free 8-neighbours).
2. **Node distance indices** (§III-B, Algorithm 2, eq. 7): ``SE[j]`` is the shortest distance from S to
   ``j`` walked so far by any forward ant, ``ES[j]`` the same from E by reverse ants; updated on every
   move, ``SE[next] = min(SE[next], L_now)``. Both are upper bounds of the true distances.
3. **Adaptive ant count** (§III-C, eq. 1): ``M_f(k) = M_r(k) = max(1, ⌊χ/(2K)·(1 + γ cos(πk/K))⌋)``,
   ``χ = M(K − 1)``: many ants early, few late (``adaptive_ants=False``: ``M/2`` each).
4. **Heuristic with probability extension** (§III-D, eqs. 2–3): a forward ant at ``i`` weighs each
   unvisited candidate ``j`` by ``ε_j = 1/(ES[j] + d_ij)`` (0 where ``ES[j] = ∞``), multiplies the
   favoured candidate's ``ε`` by ``β1 + β2·k + β3·M_f`` and picks by roulette with ``P_j ∝ ε_j^α``
   (eqs. 4–6). Reverse ants do the same with S↔E and SE↔ES swapped. The favoured candidate is, with
   ``boost="index"``, the ``j`` of smallest ``ES[j]`` (eq. 3a read literally) or, with
   ``boost="estimate"`` (default), the ``j`` of smallest ``ES[j] + d_ij`` — the estimated S→E length
   through ``j``, which is what the convergence argument of eqs. (9)–(10) needs. One candidate is
   favoured: among keys equal up to a relative 1e-9 (cells in a line on one shortest route) the farthest,
   so that a walk takes the long straight step. With no finite index among the candidates the ant falls
   back to ``ε_j = 1/(d_ij + ‖j − E‖)``. ``alpha=None`` is Table I's 3 on the unbounded visibility graph
   and 6 where moves are bounded by ``max_step`` (many short choices per walk need a sharper rule).
5. **Process** (§III-E): iteration 1 is the preliminary planning, where ``M_f(1)`` forward and
   ``M_r(1)`` reverse ants walk by the classic rule ``p_j ∝ (1/(d_ij + ‖j − T‖))^7`` only to seed SE and
   ES. In every iteration the forward population walks first (updating SE), then the reverse population,
   reading that SE. An ant with no unvisited candidate dies; its index updates stand. The result is the
   shortest complete walk of either population (reverse walks reversed).

Beyond the paper's text, with eq. (9)'s reading of ES(i) as "the known shortest distance from node i to
the endpoint" (each can be switched off): **walkback** — every complete walk also lowers the index
it reads, backwards along the walk; **relax** — every row an ant scans relaxes both indices, the ant's node
from its candidates (``ES[i] ≤ ES[j] + d_ij``) and its unvisited candidates from the node
(``SE[j] ≤ SE[i] + d_ij``), so the indices approach the true distances over the whole band the ants see, not
only on the cells they step on; **backtrack** — a population's ants step back at dead ends until its first
walk reaches the target (``"first"``), which seeds the indices wherever a path exists.

Ablations: ``bidirectional=False`` lets only forward ants walk (``M_f + M_r`` of them, the same budget);
after each walk that reaches E, ES is updated by a backward pass over it (distance to E along the walk),
and the same rule reads it. ``patience`` stops early once the best length has not
improved for that many iterations. The walk loop is one numba kernel; the Python loop around it keeps the
per-iteration bookkeeping (history, timing, callback).

**Large maps** (beyond the paper). The dense visibility graph needs O(N²) memory. With
``candidates="auto"`` (default) it is used while it needs at most 64 MiB (about 3,600 free cells — every
map of the paper), and above that the candidate rows are computed lazily, the first time an ant stands on
a node, bounded to ``max_step`` = 16 cells (Chebyshev) and cached in ``cache_mb`` MiB
(:mod:`bcaco.geometry.candidates`). The choice made is reported in the result's ``params``; lazy and dense
rows are identical, so the same seed gives the same result either way. Dense sets are kept per map
(:data:`DENSE_CACHE`); a lazy set is checked out of :data:`LAZY_CACHE` for a run and put back with the
rows it computed, so a map's next query computes only the rows it lacks.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ..geometry.base import radius_memory_estimate, visibility_memory_estimate
from ..geometry.points import FP_ONE
from ..maps.grid import GridMap
from . import corner_exact
from .base import Planner, kernel_module, register
from .cache import MapCache
from .params import MAX_ANTS, MAX_CACHE_MB, MAX_ITERATIONS, MAX_STEP, Params, param
from .problem import Problem
from .result import PlanResult, RunInfo, make_result
from .termination import SETTING_UP, STAGE, Termination
from .warm import ColonyIndices, node_key, warm_indices


class NodeSet(NamedTuple):
    """What a run walks on, in either mode: the candidate set, each node's point ``(x, y)`` (centre mode:
    the cell's ``(col, row)``, which gives the same distances), the start and goal nodes, and how a walk
    becomes the answer (cells, or corner mode's points)."""

    cs: Candidates
    x: np.ndarray  # float64[n]
    y: np.ndarray  # float64[n]
    src: int
    dst: int
    mode: str  # "dense" or "lazy"
    radius: int | None
    path: Callable[[np.ndarray], Any]
    rows: np.ndarray | None  # centre mode: the nodes' cells
    cols: np.ndarray | None
    lazy_key: tuple | None  # a lazy set checked out of LAZY_CACHE, to put back
    built: tuple | None
    rows_before: int
    preprocess_s: float
    #: Corner mode: the end points' rows (neighbours, distances), for a warm start; None in centre mode.
    end_rows: tuple | None = None


if TYPE_CHECKING:
    from types import ModuleType

    from ..geometry.candidates import Candidates
    from .aco_core import BestSoFar
    from .bcaco_walk import Side, WalkRule, WalkState


# The numba kernel modules a run uses, each reached through one accessor (imported by the first run, so that
# `import bcaco` and `bcaco planners` load none).
def _walks() -> ModuleType:
    """:mod:`.bcaco_walk`: the walk, population and iteration kernels."""
    return kernel_module(__package__ + ".bcaco_walk")


def _colony() -> ModuleType:
    """:mod:`.aco_core`: the ACO family's shared machinery (best-so-far bookkeeping, ant counts)."""
    return kernel_module(__package__ + ".aco_core")


def _candidates() -> ModuleType:
    """:mod:`bcaco.geometry.candidates`: dense and lazy candidate sets."""
    return kernel_module("bcaco.geometry.candidates")


#: α of Table I, used on the unbounded visibility graph (the paper's setting).
TABLE_ALPHA = 3.0
#: α where moves are bounded by ``max_step``: a walk then makes many short choices, and Table I's α spreads
#: them so thinly over the hundreds of candidates of a bounded row that walks drift (Berlin_1_256, lak303d:
#: 1.05-1.09 × theta-star at α = 3, 0.998 at α = 4-40; the paper's maps keep α = 3).
BOUNDED_ALPHA = 6.0
#: Dense candidate sets kept (with their node maps), and the most bytes kept in all: repeated runs on one
#: map (a benchmark's seeds, a ROS node's queries) build Algorithm 1's sets once.
DENSE_CACHE = MapCache(4, 64 * 2**20)
#: Lazy candidate sets kept with the rows they hold, and the most bytes of rows kept in all. A run checks its
#: set out (another run on the same map at the same time builds its own) and puts it back with the rows it
#: computed, so repeated runs on one map compute each row once (while half its pool is free, see _checkin).
LAZY_CACHE = MapCache(2, 512 * 2**20)


def _dense_bytes(value) -> int:
    cs, rows, cols, node_of = value
    return _candidates().candidates_nbytes(cs) + rows.nbytes + cols.nbytes + node_of.nbytes


def _lazy_bytes(value) -> int:
    """Bytes a kept lazy set holds in memory: its rows so far (the rest of its pool is never touched)."""
    cand = _candidates()
    cs, rows, cols, node_of = value
    unfilled = (cs.pool_idx.shape[0] - int(cs.fill[0])) * cand.ENTRY_BYTES
    return cand.candidates_nbytes(cs) - unfilled + rows.nbytes + cols.nbytes + node_of.nbytes


#: Above this many bytes for the dense visibility graph, "auto" switches to lazy, radius-bounded rows.
DENSE_AUTO_BYTES = 64 * 2**20
#: The radius bound "auto" uses when the dense graph does not fit.
AUTO_MAX_STEP = 16
#: Dense sets of up to this many entries keep the preliminary planning's weights by entry for a run
#: (``Side.pre_w``, 8 bytes an entry and population); larger ones, and lazy sets, weigh each scan afresh.
PRELIM_WEIGHTS_MAX = 2**20
#: The most bytes of a run's kept scans, the weights and running sums of a walk's rows for the next walk
#: to take where it repeats the walk (:attr:`~.bcaco_walk.WalkState.m_w`).
MEMO_BYTES = 2**21


def memo_scans(n: int, max_deg: int) -> int:
    """Scans of a walk kept for the next: as many as a walk on ``n`` nodes can make (``2n + 1``, with
    backtracking), within :data:`MEMO_BYTES` for rows of ``max_deg`` candidates."""
    return max(1, min(2 * n + 1, MEMO_BYTES // (16 * max(max_deg, 1))))


@dataclass(frozen=True)
class BCACOParams(Params):
    """Defaults are the paper's Table I (SPEC §2)."""

    iterations: int = param(50, low=1, high=MAX_ITERATIONS, help="K_max, number of iterations (Table I)")
    ants: int = param(
        50, low=1, high=MAX_ANTS, help="M, ants per iteration of a conventional colony (Table I)"
    )
    alpha: float | None = param(
        None,
        low=0,
        high=100,
        help=f"α, weight of the heuristic ε in P ∝ ε^α (eq. 2); none = {TABLE_ALPHA:g} (Table I) on the "
        f"unbounded visibility graph, {BOUNDED_ALPHA:g} where moves are bounded by max_step (the result's "
        "params say which)",
    )
    beta1: float = param(3.4, low=0, help="β1 of the probability extension (eq. 3a)")
    beta2: float = param(0.078, low=0, help="β2, per-iteration growth of the extension (eq. 3a)")
    beta3: float = param(0.02, low=0, help="β3, per-ant growth of the extension (eq. 3a)")
    gamma: float = param(0.5, low=0, high=1, help="γ, amplitude of the adaptive ant count (eq. 1)")
    boost: str = param(
        "estimate",
        choices=("estimate", "index"),
        help="favoured candidate: smallest ES[j]+d_ij (estimate) or smallest ES[j] (index, eq. 3a literal)",
    )
    adaptive_step: bool = param(True, help="move to any visible cell (Algorithm 1); false: 8-neighbours")
    bidirectional: bool = param(True, help="forward and reverse populations (§III-B); false: forward only")
    adaptive_ants: bool = param(True, help="ant count of eq. (1); false: M/2 per population")
    walkback: bool = param(
        True, help="every complete walk also lowers the index it reads, backwards (eq. 9); false: one way"
    )
    backtrack: str = param(
        "first",
        choices=("first", "all", "none"),
        help="at a dead end step back instead of dying: until the population's first walk reaches its "
        "target (first), always (all), or never (none)",
    )
    relax: bool = param(
        True,
        help="every candidate scan also relaxes the indices (eq. 9's known shortest distance): the ant's "
        "node from its candidates, its candidates from the node; false: indices change along walks only",
    )
    patience: int | None = param(
        None,
        low=1,
        high=MAX_ITERATIONS,
        help="stop once the best length has not improved for this many iterations (none: run all iterations)",
    )
    prelim_beta: float = param(7.0, low=0, help="exponent of the classic rule in the preliminary iteration")
    max_step: int | None = param(
        None,
        low=1,
        high=MAX_STEP,
        help="longest move in cells (Chebyshev); none = unbounded where the dense graph fits, "
        f"else {AUTO_MAX_STEP} (the result's params say which)",
    )
    candidates: str = param(
        "auto",
        choices=("auto", "dense", "lazy"),
        help="visible sets precomputed (dense) or computed per node on first visit and cached (lazy)",
    )
    cache_mb: float = param(256.0, low=0, high=MAX_CACHE_MB, help="size of the lazy candidate cache (MiB)")


@register
class BCACO(Planner):
    """Bi-directional collaborative ACO (Chen et al.): see the module docstring for the algorithm."""

    name = "bc-aco"
    Params = BCACOParams
    params: BCACOParams
    summary = "bi-directional collaborative ACO, any-angle moves, node distance indices (the paper)"
    stochastic = True
    moves = "any-angle"
    corners = True

    def candidate_plan(self, n_nodes: int) -> tuple[str, int | None]:
        """("dense" | "lazy", radius or None) for a component of ``n_nodes`` free cells.

        ``candidates="auto"`` keeps the paper's dense, unbounded visibility graph while it needs at most
        :data:`DENSE_AUTO_BYTES`, and switches to lazy rows bounded by :data:`AUTO_MAX_STEP` above that.
        """
        p = self.params
        if not p.adaptive_step:
            return "dense", 1
        cap = DENSE_AUTO_BYTES
        if p.candidates != "auto":
            return p.candidates, p.max_step
        if p.max_step is None:
            if visibility_memory_estimate(n_nodes) <= cap:
                return "dense", None
            return "lazy", AUTO_MAX_STEP
        return ("dense" if radius_memory_estimate(n_nodes, p.max_step) <= cap else "lazy"), p.max_step

    def estimate_memory(self, problem: Problem) -> int:
        """Peak bytes of the run's data structures (upper bound): candidate set plus per-node arrays."""
        n = problem.component_size
        mode, radius = self.candidate_plan(n)
        if mode == "lazy":
            cand = _candidates().lazy_memory_estimate(n, radius, int(self.params.cache_mb * 2**20))
        else:
            if radius is None:
                entries = n * max(n - 1, 0)
                cand = visibility_memory_estimate(n) + 8 * entries
            else:
                entries = n * ((2 * radius + 1) ** 2 - 1)
                cand = radius_memory_estimate(n, radius) * 4
            # the preliminary weights of both populations (Side.pre_w for a set of up to PRELIM_WEIGHTS_MAX
            # entries, of which ``entries`` is a bound, and pre_row)
            cand += 16 * min(entries, PRELIM_WEIGHTS_MAX) + 2 * n
        # the kept scans: weights and running sums of rows of at most ``deg`` candidates (a bound: their
        # bytes grow with the degree), and 44 bytes a scan (WalkState's m_node int32 and five 8-byte
        # fields) for at most memo_scans(n, 1) scans (the most a row of one candidate allows)
        deg = max(n - 1, 1) if radius is None else (2 * radius + 1) ** 2 - 1
        memo = 16 * memo_scans(n, deg) * deg + 44 * memo_scans(n, 1)
        # SE, ES, stamps, to_s, to_e, walked lengths (8 bytes each), walk buffers (2 x 4), node maps
        return cand + memo + n * (6 * 8 + 2 * 4 + 12) + 4 * problem.map.height * problem.map.width

    def ant_count(self, k: int) -> int:
        """Ants per population in iteration ``k`` (eq. 1, or M/2 each without ``adaptive_ants``), computed
        when the iteration starts: nothing of size K is built before iteration 1."""
        return self.ant_counts(k, k)[0]

    def resolved_alpha(self, radius: int | None) -> float:
        """``alpha``, or with ``alpha=None`` :data:`TABLE_ALPHA` on the unbounded visibility graph and
        :data:`BOUNDED_ALPHA` where moves are bounded (``radius`` = the rows' bound, see
        :meth:`candidate_plan`)."""
        if self.params.alpha is not None:
            return float(self.params.alpha)
        return TABLE_ALPHA if radius is None else BOUNDED_ALPHA

    def ant_counts(self, first: int = 1, last: int | None = None) -> list[int]:
        """Ants per population for iterations ``first..last`` (default 1..K): eq. (1), or M/2 each without
        ``adaptive_ants``; the iterations ask for theirs a chunk at a time (one call, not one a chunk's
        iteration)."""
        core = _colony()
        p = self.params
        ks = range(first, (p.iterations if last is None else last) + 1)
        if p.adaptive_ants:
            return [core.adaptive_ant_count(k, p.iterations, p.ants, p.gamma) for k in ks]
        return [core.conventional_ant_count(p.ants)] * len(ks)

    def build_candidates(self, problem: Problem) -> tuple[Candidates, np.ndarray, np.ndarray, np.ndarray]:
        """The candidate sets ``allowed(i)`` of the start's component (Algorithm 1; dense or lazy, see
        :meth:`candidate_plan`) and its node maps ``rows, cols, node_of``. Dense sets are only read by the
        walks, so they are kept (:data:`DENSE_CACHE`) for the next run on the same map, component, rule,
        bound and cost weight; lazy sets fill their rows during a run and are built here afresh (a run
        takes a kept one from :data:`LAZY_CACHE` instead, see :meth:`_checkout`)."""
        mode, radius = self.candidate_plan(problem.component_size)
        if mode == "dense":
            return self._dense(problem, radius)
        return self._build(problem, mode, radius)

    def _dense(self, problem: Problem, radius: int | None):
        """The dense set, read-only during the walks: kept for the next run on this map and component."""
        key = self._cache_key(problem, radius)
        return DENSE_CACHE.get(problem.map, key, lambda: self._build(problem, "dense", radius), _dense_bytes)

    @staticmethod
    def _cache_key(problem: Problem, radius: int | None) -> tuple:
        """What a kept candidate set of ``problem``'s map depends on beyond the map."""
        return (problem.collision, int(problem.labels[problem.start]), radius, problem.cost_weight)

    def _checkout(self, problem: Problem) -> tuple[tuple, str, int | None, tuple | None]:
        """``(build_candidates' value, mode, radius, LAZY_CACHE key or None)``, the plan decided once: a
        lazy set is taken from :data:`LAZY_CACHE` when one is kept for this map (with the rows of the runs
        before; its pool size, ``cache_mb``, is part of the key), else built."""
        mode, radius = self.candidate_plan(problem.component_size)
        if mode == "dense":
            return self._dense(problem, radius), mode, radius, None
        key = (*self._cache_key(problem, radius), float(self.params.cache_mb))
        kept = LAZY_CACHE.take(problem.map, key)
        return (kept if kept is not None else self._build(problem, mode, radius)), mode, radius, key

    @staticmethod
    def _checkin(problem: Problem, key: tuple, built: tuple) -> None:
        """Put a lazy set back into :data:`LAZY_CACHE` after a run while at most half its pool is filled
        (so that every run starts with room to keep its new rows; a fuller set is dropped and the next run
        starts afresh)."""
        cs = built[0]
        if 2 * int(cs.fill[0]) <= cs.capacity:
            LAZY_CACHE.put(problem.map, key, built, _lazy_bytes(built))

    def _build(self, problem: Problem, mode: str, radius: int | None):
        """:meth:`build_candidates`' work, uncached."""
        cand = _candidates()
        graphs = kernel_module("bcaco.geometry.graph")

        p = self.params
        occ = problem.map.occupancy
        field = problem.cost_field
        rows, cols, node_of = graphs.component_nodes(occ, problem.collision, problem.start, problem.labels)
        # rows of the dense graph by the visibility sweep where its window covers them (maps of up to 32
        # cells a side; the same candidate set as the graph's, 3-4x faster), else by build_graph
        span = max(occ.shape) - 1 if radius is None else min(radius, max(occ.shape) - 1)
        if mode == "dense" and 1 <= span <= cand.MAX_SWEEP_RADIUS:
            cs = cand.swept_candidates(occ, rows, cols, node_of, problem.strict, span, field)
        elif mode == "dense":
            graph = graphs.build_graph(
                occ, problem.collision, radius=radius, seed_cell=problem.start,
                memory_limit=problem.memory_limit, labels=problem.labels,
            )  # fmt: skip
            cs = cand.dense_candidates(graph, occ)
            if field is not None:  # graded costs: every d_ij is the edge's cost integral
                edge_costs = kernel_module("bcaco.geometry.cost").edge_costs
                costs = edge_costs(graph.indptr, graph.indices, graph.rows, graph.cols, field)
                cs = cs._replace(pool_d=costs, field=field)
        else:
            cache = int(p.cache_mb * 2**20)
            cs = cand.lazy_candidates(occ, rows, cols, node_of, problem.strict, radius, cache, field)
        return cs, rows, cols, node_of

    def solve(
        self,
        problem: Problem,
        rng: np.random.Generator,
        stop: Termination | None = None,
        run: RunInfo | None = None,
    ) -> PlanResult:
        stop = stop or Termination()
        result = None
        with stop.catching():  # a KeyboardInterrupt while the run is set up: cut there, as by the flag
            result = self._solve(problem, rng, stop, run)
        return result if result is not None else self._cut(problem, stop, run)

    def _cut(self, problem: Problem, stop: Termination, run: RunInfo | None) -> PlanResult:
        """The result of a run the termination condition cut before any ant walked."""
        stop.where = stop.where or "while the candidate sets were set up"
        return make_result(self, problem, None, history=[], times=[], time_s=stop.clock(), run=run, stop=stop)

    def _solve(
        self, problem: Problem, rng: np.random.Generator, stop: Termination, run: RunInfo | None
    ) -> PlanResult:
        walks, cand = _walks(), _candidates()
        p = self.params
        stop.counts[STAGE] = SETTING_UP  # (a progress display says so until the walks start)
        nodes = self._corner_nodes(problem, stop) if problem.corners else self._centre_nodes(problem)
        if nodes is None or stop.check():  # the set-up (on a large map: seconds) is cut between its steps
            return self._cut(problem, stop, run)
        cs, mode, radius = nodes.cs, nodes.mode, nodes.radius
        S, E = nodes.src, nodes.dst
        n = nodes.x.shape[0]
        warm = run.warm if run is not None else None
        key = node_key(problem, mode, radius, n) if warm is not None else None
        ends = None
        if problem.corners:
            ends = ((float(nodes.x[S]), float(nodes.y[S])), (float(nodes.x[E]), float(nodes.y[E])))
        started = None
        if isinstance(warm, ColonyIndices) and key is not None:
            started = warm_indices(warm, key, S, E, ends, nodes.end_rows)
        indices = np.full(2 * n, np.inf) if started is None else started  # SE and ES side by side (Side)
        se, es = indices[0::2], indices[1::2]
        se[S] = 0.0
        es[E] = 0.0
        to_e = np.hypot(nodes.y - nodes.y[E], nodes.x - nodes.x[E])
        if stop.check():
            return self._cut(problem, stop, run)
        to_s = np.hypot(nodes.y - nodes.y[S], nodes.x - nodes.x[S])
        pre = cs.pool_idx.shape[0] if mode == "dense" and cs.pool_idx.shape[0] <= PRELIM_WEIGHTS_MAX else 0
        alpha = self.resolved_alpha(radius)
        rule = self.walk_rule(alpha)
        forward, reverse = (
            walks.Side(
                src, dst, col, indices, h, np.empty(pre), np.zeros(n if pre else 0, dtype=np.bool_),
                *walks.scan_kinds(rule, col, pre > 0),
            )
            for src, dst, col, h in ((S, E, 0, to_e), (E, S, 1, to_s))
        )  # fmt: skip
        max_deg = max(int(cs.row_len.max()) if mode == "dense" else cand.max_row(n, radius), 1)
        st = walks.walk_state(rng, n, max_deg, memo_scans(n, max_deg))
        if stop.check():
            return self._cut(problem, stop, run)
        cells = (None, None) if problem.corners else (nodes.rows, nodes.cols)
        best = _colony().BestSoFar(
            stop, problem, run, *cells, planner=self.name, iterations=p.iterations,
            field_names=("SE", "ES"), fields=lambda: (se, es),
            points=(nodes.x, nodes.y) if problem.corners else None,
        )  # fmt: skip
        counts = self.iterate(forward, reverse, cs, st, best, rule, prelim=started is None)
        if nodes.lazy_key is not None and nodes.built is not None:  # (after an exception it is dropped)
            self._checkin(problem, nodes.lazy_key, nodes.built)
        path = None if best.path is None else nodes.path(best.path)
        first_complete = counts.pop("first_complete_iteration")
        stats = {
            **counts,
            "graph_nodes": n,
            "graph_edges": int(cs.row_len.sum()),  # entries of the rows held (all of them when dense)
            "rows_computed": int(cs.fill[1]) - nodes.rows_before,  # by this run
            "rows_reused": nodes.rows_before,  # held from earlier runs on the map (LAZY_CACHE)
            "candidate_bytes": cand.candidates_nbytes(cs),
            "first_complete_iteration": first_complete,
            "candidate_scans": int(st.scans[0]),
        }
        if problem.corners:
            stats["preprocess_s"] = nodes.preprocess_s
        if warm is not None:
            stats["warm_start"] = started is not None
        chosen = dict(
            p.to_dict(), candidates=mode, max_step=radius if p.adaptive_step else p.max_step, alpha=alpha
        )
        result = make_result(
            self, problem, path, best.history, best.times, stop.clock(), stats,
            message="" if path is not None else self.failure_message(len(best.history)),
            run=run, params=chosen, stop=stop, recording=best.recording(),
        )  # fmt: skip
        if key is None:
            return result
        kept = ColonyIndices(key, se.copy(), es.copy(), S, E, *(ends or (None, None)))
        return replace(result, warm_state=kept)

    def _centre_nodes(self, problem: Problem) -> NodeSet:
        """The node set of centre mode: the start component's free cells (:meth:`_checkout`)."""
        built, mode, radius, lazy_key = self._checkout(problem)
        cs, rows, cols, node_of = built
        width = problem.map.width
        S = int(node_of[problem.start[0] * width + problem.start[1]])
        E = int(node_of[problem.goal[0] * width + problem.goal[1]])

        def path(walk: np.ndarray) -> list[tuple[int, int]]:
            return [(int(rows[v]), int(cols[v])) for v in walk]

        rows_before = 0 if lazy_key is None else int(cs.fill[1])  # a kept lazy set's rows of earlier runs
        x, y = cols.astype(np.float64), rows.astype(np.float64)  # (distances between centres)
        return NodeSet(cs, x, y, S, E, mode, radius, path, rows, cols, lazy_key, built, rows_before, 0.0)

    def _corner_nodes(self, problem: Problem, stop: Termination) -> NodeSet | None:
        """The node set of corner mode: the map's corners (the sparse visibility graph of
        :mod:`.corner_exact`, its edges taut at both ends: it holds every shortest path) and the two end
        points, each joined to the corners it sees; None when the termination condition cut the build."""
        graph, built_s = corner_exact.graph_for(problem, stop)
        if graph is None:
            return None
        (indptr, indices, dist), x, y = corner_exact.with_endpoints(problem, graph)
        field = problem.cost_field
        if field is not None:  # graded costs: each edge weighs its exact cost integral (the graph stays the
            # corners', whose edges are the length-optimal ones: with costs a heuristic set of moves)
            fx, fy = (np.round(v * FP_ONE).astype(np.int64) for v in (x, y))
            edge_costs = kernel_module("bcaco.geometry.corners").edge_point_costs
            dist = edge_costs(problem.map.occupancy, field, indptr, indices, fx, fy)
        cs = _candidates().point_candidates(problem.map.occupancy, indptr, indices, dist, x, y)
        n = x.shape[0]

        def path(walk: np.ndarray) -> np.ndarray:
            return np.column_stack([x[walk], y[walk]])

        spans = [(indptr[v], indptr[v + 1]) for v in (n - 2, n - 1)]
        ends = tuple((indices[a:b], dist[a:b]) for a, b in spans)  # the end points' rows (warm starts)
        return NodeSet(cs, x, y, n - 2, n - 1, "dense", None, path, None, None, None, None, 0, built_s, ends)

    def failure_message(self, iterations: int) -> str:
        """Why a run that had a path to find found none, and what to try (status ``failed``)."""
        p = self.params
        tips = ["more iterations", "another seed"]
        if p.backtrack != "all":
            tips.insert(0, "backtrack=all")
        if p.max_step is not None or p.candidates == "lazy":
            tips.append("a larger max_step")
        return (
            f"no ant reached the goal in {iterations} iterations although a path exists; try "
            f"{', '.join(tips)}, or the planner theta-star"
        )

    def walk_rule(self, alpha: float) -> WalkRule:
        """The rule of this run's walks (its per-iteration fields are set by the kernels)."""
        core, p = _colony(), self.params
        beta = float(p.prelim_beta)
        return _walks().WalkRule(
            False, 1.0, alpha, core.int_exponent(alpha), beta, core.int_exponent(beta), p.boost == "estimate",
            False, p.relax,
        )  # fmt: skip

    def iterate(
        self,
        forward: Side,
        reverse: Side,
        cs: Candidates,
        st: WalkState,
        best: BestSoFar,
        rule: WalkRule,
        prelim: bool = True,
    ) -> dict:
        """The iterations of §III-E: per iteration the forward population walks (updating SE), then the
        reverse one (reading it); ``best`` collects the shortest complete walk. Returns counters.
        ``prelim=False`` (a warm start) walks iteration 1 by eqs. (2)-(3) too.

        The iterations run in the kernel :func:`~.bcaco_walk._iterations`, :data:`~.bcaco_walk.CHUNK` at
        a time, which times them and counts ``patience``; with a callback or a recording, one at a time,
        ``best`` ending each (and a recording of the walks takes each iteration's complete walks from the
        kernel's :class:`~.bcaco_walk.WalkLog`). Every way gives the same seeded results. The run's
        termination condition (``best.stop``) is polled inside the walks, so a cut lands within one poll.
        """
        walks = _walks()
        p = self.params
        stop = best.stop
        stepwise = stop.callback is not None or best.recorder is not None
        passes = walks.WALKBACK_PASS if p.walkback else walks.NO_PASS
        passes = passes if p.bidirectional or p.walkback else walks.WALK_PASS
        backtrack_all, backtrack_first = p.backtrack == "all", p.backtrack == "first"
        plan = walks.RunPlan(p.bidirectional, passes, backtrack_all, backtrack_first, not stepwise, prelim)
        kstop = stop.kernel(patience=not stepwise)
        chunk = 1 if stepwise else min(walks.CHUNK, p.iterations)
        n = st.best.shape[0] - 1
        run = walks.run_state(n, chunk, plan.backtrack_first)
        log = walks.NO_LOG
        if best.recording_walks:  # room for every walk of the iteration with the most ants
            log = walks.walk_log(2 * max(self.ant_counts()), n)
        k, alpha = 1, rule.alpha
        with stop.catching():  # a KeyboardInterrupt between the kernel calls ends the loop, as a cut does
            while k <= p.iterations:
                counts = self.ant_counts(k, min(k + chunk - 1, p.iterations))
                boosts = [(p.beta1 + p.beta2 * j + p.beta3 * m) ** alpha for j, m in enumerate(counts, k)]
                log.n[0] = 0
                walks._iterations(
                    k, np.array(counts), np.array(boosts), forward, reverse, cs, rule, plan, st, run, kstop,
                    log,
                )  # fmt: skip
                done = int(run.done[0])
                if run.best_n[0]:
                    best.offer(run.best_len[0], run.walk[: run.best_n[0]])
                for w in range(int(log.n[0])):
                    start = int(log.ends[w - 1]) if w else 0
                    best.walk(int(log.pops[w]), log.nodes[start : log.ends[w]])
                if stepwise:
                    if best.end_iteration():
                        break
                else:  # the kernel timed the iterations (as BestSoFar.end_iteration would have)
                    best.history.extend(run.lengths[:done].tolist())
                    best.times.extend(run.times[:done].tolist())
                    if stop.reason is not None:
                        break
                k += done
        return {
            "lost_ants": int(run.lost[0]),
            "forward_ants": int(run.ants[0]),
            "reverse_ants": int(run.ants[1]),
            "first_complete_iteration": int(run.first_complete[0]),
        }

    @classmethod
    def warmup(cls, costs: bool = False) -> None:
        grid = GridMap(np.zeros((3, 3), dtype=bool))
        problem = Problem(grid, (0, 0), (2, 2))
        if costs:
            problem = Problem(grid.with_cost(np.zeros((3, 3))), (0, 0), (2, 2), cost_weight=1.0)
        for adaptive in (True, False):
            cls(iterations=2, ants=2, adaptive_step=adaptive).solve(problem, np.random.default_rng(0))

    @classmethod
    def warmup_corners(cls) -> None:
        for problem in kernel_module(__package__ + ".corner_exact").warmup_problems():
            for adaptive in (True, False):
                cls(iterations=2, ants=2, adaptive_step=adaptive).solve(problem, np.random.default_rng(0))
