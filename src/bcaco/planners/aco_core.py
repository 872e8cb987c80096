"""Machinery shared by the ant colony planners, as small numba kernels over flat arrays.

The planners import this module when a run starts (:mod:`.colony` holds the ACO family's parameters and
base class, the part their modules need at import: ``import bcaco`` loads no numba).

* a counter-free pseudo-random generator (xoshiro256**) whose state is a ``uint64[4]`` array seeded from
  the run's :class:`numpy.random.Generator` — kernels never touch a global RNG;
* roulette-wheel selection, eqs. (4)–(6) of the paper;
* integer-exponent powers (the ACO weights ``x^alpha`` with alpha = 1, 3, 7 are the hot path);
* ant-count schedules (eq. 1) and best-so-far bookkeeping.

A colony walks a :class:`MoveGraph`: CSR adjacency whose node ``i`` is the point ``(x[i], y[i])`` in grid
units, with the start and goal nodes. The node set is the graph's, not the colony's: in centre mode the free
cells of the start's component (:func:`~.move_graph.centre_graph` over :func:`bcaco.geometry.build_graph`,
each node at its cell's centre and keeping its cell), in corner mode the lattice of the cells' corners
(:func:`.corner_lattice.lattice_graph`); lengths, the goal heuristic and the answer come from the points.

**Graded costs** (``problem.cost_field`` is not None): the ACO family ("aco", "iaco",
"tdi-msaco") measures an edge by its exact cost integral (:func:`~bcaco.geometry.cost.edge_costs`)
instead of its length, so a walk's "length" — compared for the best, deposited as ``Q / L``, learned by
the TDI — is its cost; and the goal heuristic becomes ``eta_ij = d_ij / (c_ij · ‖j − E‖)``: the distance
to go, scaled by the mean cost multiplier ``c_ij / d_ij`` of the edge taken (1 on cells without cost, so
``w → 0`` gives back the cost-blind ``eta_j``). The weight of a candidate is multiplied by
``(d_ij / c_ij)^beta``, kept per edge in ``ColonyGraph.eta_edge`` (empty without costs: the cost-blind
code path, unchanged).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from ..geometry.candidates import edge_lengths
from ..geometry.corners import edge_point_costs
from ..geometry.cost import edge_costs
from ..geometry.points import FP_ONE
from ._native import spent
from .move_graph import MoveGraph
from .problem import Problem
from .record import Recorder, Recording, check_record
from .result import RunInfo
from .termination import ANTS, ANTS_TOTAL, AT, ITERATION, STAGE, STEPS, WALKING, Termination

# ------------------------------------------------------------------------------------------------
# Random numbers: xoshiro256** (Blackman & Vigna), state in a uint64[4] array
# ------------------------------------------------------------------------------------------------


def rng_state(rng: np.random.Generator) -> np.ndarray:
    """A fresh xoshiro256** state drawn from ``rng`` (never all zero): its bit generator's next four
    64-bit outputs — the values of ``rng.integers(0, 2**64, 4, dtype=np.uint64)``, which takes them as
    they come for the full range, at a tenth of its cost (tested)."""
    s = np.asarray(rng.bit_generator.random_raw(4), dtype=np.uint64)
    if not s.any():
        s[0] = np.uint64(0x9E3779B97F4A7C15)
    return s


@njit(cache=True, inline="always")
def _rotl(x, k):
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@njit(cache=True, nogil=True)
def next_u64(s):
    """Next 64-bit output; advances the state in place."""
    result = _rotl(s[1] * np.uint64(5), 7) * np.uint64(9)
    t = s[1] << np.uint64(17)
    s[2] ^= s[0]
    s[3] ^= s[1]
    s[1] ^= s[2]
    s[0] ^= s[3]
    s[2] ^= t
    s[3] = _rotl(s[3], 45)
    return result


@njit(cache=True, nogil=True)
def next_double(s):
    """Uniform double in [0, 1) with 53 random bits."""
    return float(next_u64(s) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


# ------------------------------------------------------------------------------------------------
# Small numeric helpers
# ------------------------------------------------------------------------------------------------


def int_exponent(a: float) -> int:
    """``int(a)`` when ``a`` is a small non-negative integer (fast power path), else -1."""
    return int(a) if float(a).is_integer() and 0 <= a <= 64 else -1


@njit(cache=True, inline="always")
def power(x, a, ai):
    """``x ** a``; ``ai >= 0`` is ``a`` as an integer, computed by repeated squaring."""
    if ai < 0:
        return x**a
    if ai == 1:
        return x
    if ai == 3:
        return x * x * x
    if ai == 6:
        x3 = x * x * x
        return x3 * x3
    result = 1.0
    base = x
    e = ai
    while e > 0:
        if e & 1:
            result *= base
        base *= base
        e >>= 1
    return result


@njit(cache=True, nogil=True)
def roulette_total(weights, m, total, s):
    """Roulette wheel over ``weights[:m]`` whose sum ``total`` the caller has already accumulated."""
    if not total > 0.0:
        return -1
    r = next_double(s) * total
    acc = 0.0
    last = -1
    for q in range(m):
        w = weights[q]
        if w > 0.0:
            acc += w
            last = q
            if r < acc:
                return q
    return last  # rounding left r at the very top


@njit(cache=True, nogil=True)
def roulette(weights, m, s):
    """Roulette-wheel selection, eqs. (4)–(6): index ``q < m`` with probability ``weights[q] / Σ``.

    Draws ``r = rand(0, 1)`` and returns the first ``q`` whose cumulative sum ``S_q ≥ r·Σ``. Zero
    weights are never chosen. Returns -1 when every weight is zero.
    """
    total = 0.0
    for q in range(m):
        total += weights[q]
    return roulette_total(weights, m, total, s)


# ------------------------------------------------------------------------------------------------
# Schedules and bookkeeping
# ------------------------------------------------------------------------------------------------


def adaptive_ant_count(k: int, iterations: int, ants: int, gamma: float) -> int:
    """Eq. (1): ``M_f(k) = M_r(k) = max(1, floor(χ/(2K) · (1 + γ·cos(πk/K))))`` with ``χ = M·(K − 1)``.

    ``χ = ∫_1^K M dk`` is the budget of a fixed colony of ``M`` ants over the run (eq. 1b).
    """
    chi = ants * (iterations - 1)
    value = chi / (2.0 * iterations) * (1.0 + gamma * math.cos(math.pi * k / iterations))
    return max(1, int(math.floor(value + 1e-9)))


def conventional_ant_count(ants: int) -> int:
    """The paper's "conventional" count for each population: ``M / 2`` (same total as one colony of M)."""
    return max(1, ants // 2)


class BestSoFar:
    """Best-so-far path and its per-iteration history and timestamps (local to one run).

    After every iteration :meth:`end_iteration` hands the run's termination condition (``stop``, whose
    clock is the run's) the best length, and the callback the best-so-far path (:meth:`best_path`): as
    cells when the nodes have cells (``rows``, ``cols``: the cell of each graph node), as points ``(x, y)``
    in corner mode (``points``: each node's ``(x, y)``). It also feeds the run's
    :class:`~bcaco.planners.record.Recorder` when the run records (``run.record``), on the nodes' cells or,
    without them, their points; ``fields()`` gives the snapshots of ``field_names``.
    """

    __slots__ = (
        "length", "path", "history", "times", "stop", "rows", "cols", "points", "recorder", "fields", "_best",
    )  # fmt: skip

    def __init__(
        self,
        stop: Termination,
        problem: Problem | None = None,
        run: RunInfo | None = None,
        rows: np.ndarray | None = None,
        cols: np.ndarray | None = None,
        *,
        planner: str = "",
        iterations: int = 0,
        field_names: tuple[str, ...] = (),
        fields: Callable[[], tuple[np.ndarray, ...]] | None = None,
        points: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        self.length = math.inf
        self.path: np.ndarray | None = None
        self.history: list[float] = []
        self.times: list[float] = []
        self.stop = stop
        self.rows, self.cols = rows, cols
        self.points = points
        self.fields = fields
        self._best: tuple[Any, ...] | None = None
        mode = None if run is None else check_record(run.record)
        self.recorder: Recorder | None = None
        has_nodes = (rows is not None and cols is not None) or points is not None
        if mode is not None and problem is not None and has_nodes:
            self.recorder = Recorder(
                mode, planner, iterations, rows, cols, problem.map.shape, field_names if fields else (),
                points=points,
            )  # fmt: skip

    @property
    def recording_walks(self) -> bool:
        """True when this run records its walks (the planner then offers them with :meth:`walk`)."""
        return self.recorder is not None and self.recorder.walks

    def walk(self, population: int, path_nodes: np.ndarray) -> None:
        """A complete walk of this iteration, for the recording."""
        if self.recorder is not None:
            self.recorder.walk(population, path_nodes)

    def offer(self, length: float, path_nodes: np.ndarray) -> bool:
        """Keep ``path_nodes`` if strictly shorter than the best so far; True when it improved."""
        if length < self.length:
            self.length = float(length)
            self.path = path_nodes.copy()
            self._best = None
            return True
        return False

    def best_path(self) -> tuple[Any, ...] | None:
        """The best-so-far path as the callback sees it: cells ``(row, col)`` when the nodes have cells,
        else points ``(x, y)`` when they have points; None before the first complete walk or without
        either."""
        if self._best is None and self.path is not None:
            a, b = (self.rows, self.cols) if self.rows is not None else (self.points or (None, None))
            if a is not None and b is not None:
                self._best = tuple(zip(a[self.path].tolist(), b[self.path].tolist(), strict=True))
        return self._best

    def end_iteration(self) -> bool:
        """Record the iteration; True when the termination condition says stop (the callback, patience,
        the time limit or an interrupt; see :meth:`~.termination.Termination.end_iteration`)."""
        self.history.append(self.length)
        self.times.append(self.stop.clock())
        if self.recorder is not None:
            self.recorder.end_iteration(len(self.history), self.length, self.path, self.fields)
        return self.stop.end_iteration(len(self.history), self.length, self.best_path)

    def recording(self) -> Recording | None:
        """The run's recording (None when it did not record)."""
        return None if self.recorder is None else self.recorder.finish()


# ------------------------------------------------------------------------------------------------
# The classic ant colony: pheromone on directed CSR edges, tabu lists, evaporation and deposit
# ------------------------------------------------------------------------------------------------


@njit(cache=True, nogil=True)
def reverse_edges(indptr, indices):
    """``rev[e]`` = index of the edge ``j → i`` for edge ``e = i → j`` (rows are sorted; -1 if absent)."""
    n = indptr.shape[0] - 1
    rev = np.full(indices.shape[0], -1, dtype=np.int64)
    for i in range(n):
        for e in range(indptr[i], indptr[i + 1]):
            j = indices[e]
            lo = indptr[j]
            hi = indptr[j + 1]
            while lo < hi:  # binary search for i in row j
                mid = (lo + hi) // 2
                if indices[mid] < i:
                    lo = mid + 1
                else:
                    hi = mid
            if lo < indptr[j + 1] and indices[lo] == i:
                rev[e] = lo
    return rev


class ColonyRule(NamedTuple):
    """How an ant of a pheromone colony picks its next cell (see :func:`ant_walk`): by the weight
    ``tau[e]^alpha · eta[j]^beta`` of each candidate edge ``e = i → j``."""

    #: Exponent of the pheromone, and the same as an int (or -1) for :func:`power`.
    alpha: float
    alpha_i: int
    #: Probability of taking the best-weighted candidate outright (pseudo-random rule; 0 = roulette only).
    q0: float
    #: Step back at a dead end (IACO's punishment) instead of being lost.
    backtrack: bool
    #: Factor on the pheromone of the edge into a dead end when stepping back.
    xi: float


class ColonyGraph(NamedTuple):
    """The move graph as the kernels read it: CSR rows and each edge's length (its cost, with costs)."""

    indptr: np.ndarray  # int64[n + 1]
    indices: np.ndarray  # int32[edges], target node of each edge
    edist: np.ndarray  # float64[edges], length of each edge (with graded costs: its cost integral)
    #: float64[edges], the cost factor ``(d_ij / c_ij)^beta`` of the heuristic; empty without costs
    eta_edge: np.ndarray


class ColonyState(NamedTuple):
    """Everything one colony run reads and writes in its kernels (allocated per run, never kept)."""

    tau: np.ndarray  # float64[edges], pheromone (unused by TDI colonies)
    tdi: np.ndarray  # float64[n], terminal distance index (unused by pheromone colonies)
    eta_pow: np.ndarray  # float64[n], goal heuristic eta_j^beta (a TDI colony's heuristic term)
    rng: np.ndarray  # uint64[4], xoshiro256** state
    stamp: np.ndarray  # int64[n], tabu list: stamp[j] == the ant's id once visited
    stamp_ctr: np.ndarray  # int64[1], last ant id
    path: np.ndarray  # int32[n + 1], the current walk's nodes
    edge: np.ndarray  # int64[n + 1], the edge taken into each node of the walk
    cand: np.ndarray  # int64[degree], candidate edges at the current node
    weight: np.ndarray  # float64[degree], their weights
    edges: np.ndarray  # int64[ants, n - 1], every ant's edges in this iteration
    lengths: np.ndarray  # float64[ants], every ant's walk length (inf when lost)


@njit(cache=True, nogil=True)
def ant_walk(src, dst, graph, rule, st, stamp_id, stop):
    """One ant of a pheromone colony from ``src`` to ``dst`` over ``graph`` (:class:`ColonyGraph`), under the
    run's termination condition ``stop`` (:class:`~.termination.KernelStop`, polled as it scans rows).

    ``rule`` (:class:`ColonyRule`): with probability ``q0`` the ant takes the best-weighted candidate
    (pseudo-random proportional rule), otherwise it draws by roulette. Visited nodes are tabu. At a dead
    end the ant is lost unless ``backtrack``: then it steps back, the dead cell stays forbidden for it,
    and the pheromone of the edge into the dead cell is multiplied by ``xi`` (IACO's dynamic punishment).

    Returns (nodes in the walk, 0 when lost, -1 when ``stop`` cut it; number of backtracks).
    ``st.path[:n]`` holds the nodes, ``st.edge[1:n]`` the edge taken into each of them.
    """
    indptr, indices, edist, eta_edge = graph
    costs = eta_edge.shape[0] > 0
    tau, eta_pow, stamp = st.tau, st.eta_pow, st.stamp
    path_buf, edge_buf, cbuf, wbuf = st.path, st.edge, st.cand, st.weight
    alpha, alpha_i = rule.alpha, rule.alpha_i
    cur = src
    npath = 1
    path_buf[0] = src
    stamp[src] = stamp_id
    backs = 0
    while cur != dst:
        if spent(stop, indptr[cur + 1] - indptr[cur]):
            return -1, backs
        m = 0
        total = 0.0
        for e in range(indptr[cur], indptr[cur + 1]):
            j = indices[e]
            if stamp[j] != stamp_id:
                w = power(tau[e], alpha, alpha_i) * eta_pow[j]
                if costs:
                    w *= eta_edge[e]
                cbuf[m] = e
                wbuf[m] = w
                total += w
                m += 1
        if m == 0:
            if rule.backtrack and npath > 1:
                tau[edge_buf[npath - 1]] *= rule.xi
                npath -= 1
                cur = path_buf[npath - 1]
                backs += 1
                continue
            return 0, backs
        pick = -1
        if rule.q0 > 0.0 and next_double(st.rng) < rule.q0:
            best_w = -1.0
            for q in range(m):
                if wbuf[q] > best_w:
                    best_w = wbuf[q]
                    pick = q
        else:
            pick = roulette_total(wbuf, m, total, st.rng)
        if pick < 0:  # every weight underflowed to zero: the ant cannot choose
            return 0, backs
        e = cbuf[pick]
        nxt = indices[e]
        stamp[nxt] = stamp_id
        stop.flag[AT + STEPS] += 1
        path_buf[npath] = nxt
        edge_buf[npath] = e
        npath += 1
        cur = nxt
    return npath, backs


@njit(cache=True, nogil=True)
def colony(n_ants, src, dst, graph, rule, st, stop):
    """Walk ``n_ants`` ants; ant ``a``'s edges go to ``st.edges[a, :n_edges[a]]``.

    Returns (number of edges per ant, 0 when lost; total backtracks; ants that walked to the end or were
    lost) and fills ``st.lengths[a]`` (inf when lost). When the termination condition ``stop`` cuts a
    walk, the call returns at once: that ant and the ones after it did not walk (``stop.state[0]`` says
    why).
    """
    edist = graph.edist
    edge_buf, edges, lengths = st.edge, st.edges, st.lengths
    n_edges = np.zeros(n_ants, dtype=np.int64)
    lengths[:] = np.inf
    backs = 0
    for a in range(n_ants):
        st.stamp_ctr[0] += 1
        npath, b = ant_walk(src, dst, graph, rule, st, st.stamp_ctr[0], stop)
        backs += b
        if npath < 0:
            return n_edges, backs, a
        stop.flag[AT + ANTS] += 1
        if npath == 0:
            lengths[a] = np.inf
            continue
        total = 0.0
        for t in range(1, npath):
            edges[a, t - 1] = edge_buf[t]
            total += edist[edge_buf[t]]
        lengths[a] = total
        n_edges[a] = npath - 1
    return n_edges, backs, n_ants


@njit(cache=True, nogil=True)
def deposit(tau, rev, edges, n_edges, ant, amount):
    """Add ``amount`` to both directions of every edge of ant ``ant``'s walk."""
    for t in range(n_edges[ant]):
        e = edges[ant, t]
        tau[e] += amount
        r = rev[e]
        if r >= 0:
            tau[r] += amount


@njit(cache=True, nogil=True)
def evaporate_and_deposit(tau, rev, edges, n_edges, lengths, rho, q):
    """``tau ← (1 − rho)·tau + Σ_k Q/L_k`` on both directions of each finished ant's edges."""
    tau *= 1.0 - rho
    for a in range(n_edges.shape[0]):
        if n_edges[a] > 0:
            deposit(tau, rev, edges, n_edges, a, q / lengths[a])


def node_path(src: int, indices: np.ndarray, edges_row: np.ndarray) -> np.ndarray:
    """The nodes of a walk from its edge sequence."""
    return np.concatenate([[src], indices[edges_row]]).astype(np.int64)


#: ``rule(k, improved)``: the rule of iteration ``k`` (``improved``: the last one improved), a
#: :class:`ColonyRule` (a TDI run's: a :class:`~.tdi_core.TDIRule`).
RuleHook = Callable[[int, bool], Any]
#: ``update(k, edges, n_edges, lengths)``: the pheromone (or TDI) update after iteration ``k``.
UpdateHook = Callable[[int, np.ndarray, np.ndarray, np.ndarray], Any]


class ColonyRun:
    """Per-run state and the iteration loop shared by "aco", "iaco" and "tdi-msaco".

    A planner builds one with its :class:`MoveGraph`, initial pheromone (or TDI) and goal heuristic (with
    graded costs also the edge costs ``edist`` and the heuristic's cost factor ``eta_edge``), then calls
    :meth:`run` with two hooks: ``rule(k, improved) -> ColonyRule`` (for :func:`ant_walk`) and
    ``update(k, edges, n_edges, lengths)`` (pheromone update after the iteration). Nothing here outlives
    the run.
    """

    def __init__(
        self,
        graph: MoveGraph,
        rng: np.random.Generator,
        *,
        ants: int,
        tau: np.ndarray | None = None,
        tdi: np.ndarray | None = None,
        eta_pow: np.ndarray,
        edist: np.ndarray | None = None,
        eta_edge: np.ndarray | None = None,
    ) -> None:
        self.graph = graph
        self.src = graph.src
        self.dst = graph.dst
        n = graph.n
        if edist is None:  # the distances between the nodes' points
            edist = edge_lengths(graph.indptr, graph.indices, graph.y, graph.x)
        self.csr = ColonyGraph(
            graph.indptr, graph.indices, edist, np.empty(0, np.float64) if eta_edge is None else eta_edge
        )
        deg = max(int(np.diff(graph.indptr).max()), 1)
        self.ants = int(ants)
        self.state = ColonyState(
            tau=np.zeros(1) if tau is None else tau,
            tdi=np.zeros(1) if tdi is None else tdi,
            eta_pow=eta_pow,
            rng=rng_state(rng),
            stamp=np.zeros(n, dtype=np.int64),
            stamp_ctr=np.zeros(1, dtype=np.int64),
            path=np.empty(n + 1, dtype=np.int32),
            edge=np.empty(n + 1, dtype=np.int64),
            cand=np.empty(deg, dtype=np.int64),
            weight=np.empty(deg, dtype=np.float64),
            edges=np.empty((self.ants, max(n - 1, 1)), dtype=np.int64),
            lengths=np.empty(self.ants, dtype=np.float64),
        )
        #: The initial TDI of every node but the goal (its largest value), for recordings.
        self.tdi0 = float(self.state.tdi.max()) if tdi is not None and len(tdi) else math.inf
        #: Edges and length of the best walk so far (for elitist updates).
        self.best_edges = np.empty(0, dtype=np.int64)
        self.best_length = np.inf

    @property
    def tau(self) -> np.ndarray:
        return self.state.tau

    @property
    def tdi(self) -> np.ndarray:
        return self.state.tdi

    def run(self, iterations: int, best: BestSoFar, rule: RuleHook, update: UpdateHook) -> dict[str, Any]:
        """Iterate until ``iterations`` are done or ``best.stop`` says stop (then the iteration it cut is
        the last, without its update); returns counters (lost ants, backtracks)."""
        st = self.state
        stop = best.stop
        kstop = stop.kernel()
        lost = backs = walked = 0
        improved = False
        counts = stop.counts  # the progress counters; the kernels count the ants and steps
        with stop.catching():
            for k in range(1, iterations + 1):
                counts[STAGE], counts[ITERATION], counts[ANTS], counts[ANTS_TOTAL] = WALKING, k, 0, self.ants
                n_edges, b, improved, ants = self.iteration(k, rule(k, improved), best, kstop)
                backs += b
                lost += int((n_edges[:ants] == 0).sum())
                walked += ants
                if stop.reason is not None:  # cut inside the iteration: its walks so far count, no update
                    best.end_iteration()
                    break
                update(k, st.edges, n_edges, st.lengths)
                if best.end_iteration():
                    break
        return {"lost_ants": lost, "backtracks": backs, "ants": walked}

    def iteration(self, k: int, rule: Any, best: BestSoFar, kstop: Any) -> tuple[np.ndarray, int, bool, int]:
        """Iteration ``k``'s ants (:func:`colony`), their best walk offered to ``best``: returns (edges per
        ant, backtracks, whether the best improved, ants walked)."""
        st = self.state
        n_edges, backs, walked = colony(self.ants, self.src, self.dst, self.csr, rule, st, kstop)
        if best.recording_walks:
            for ant in np.flatnonzero(n_edges > 0).tolist():
                best.walk(0, node_path(self.src, self.graph.indices, st.edges[ant, : n_edges[ant]]))
        improved = False
        if (n_edges > 0).any():
            a = int(np.argmin(st.lengths))
            walk = node_path(self.src, self.graph.indices, st.edges[a, : n_edges[a]])
            improved = best.offer(float(st.lengths[a]), walk)
            if improved:
                self.best_edges = st.edges[a, : n_edges[a]].copy()
                self.best_length = float(st.lengths[a])
        return n_edges, backs, improved, walked


# ------------------------------------------------------------------------------------------------
# What the planners of the ACO family share around the kernels (their parameters and base class,
# ColonyPlanner, are in .colony, which imports no numba)
# ------------------------------------------------------------------------------------------------


def goal_heuristic(graph: MoveGraph, beta: float, eta_goal: float) -> np.ndarray:
    """``eta_j^beta`` with ``eta_j = 1/‖j − E‖`` between the nodes' points and ``eta_E = eta_goal`` (G2D's
    ``Eta``)."""
    e = graph.dst
    d = np.hypot(graph.y - graph.y[e], graph.x - graph.x[e])
    with np.errstate(divide="ignore"):
        eta = np.where(d > 0, 1.0 / np.where(d > 0, d, 1.0), eta_goal)
    return eta**beta


def cost_heuristic(
    graph: MoveGraph, field: np.ndarray, beta: float, occ: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(c, (d / c)^beta)`` per edge: its exact cost integral over ``field`` and the heuristic's cost factor
    (``d`` the edge's length; ``c ≥ d`` because the field is at least 1). Centre mode: between the nodes'
    cells; corner mode: between their points (:func:`bcaco.geometry.corners.edge_point_costs`, on the
    occupancy ``occ``)."""
    if graph.rows is not None and graph.cols is not None:
        costs = edge_costs(graph.indptr, graph.indices, graph.rows, graph.cols, field)
        lengths = edge_lengths(graph.indptr, graph.indices, graph.rows, graph.cols)
    else:
        fx, fy = (np.round(v * FP_ONE).astype(np.int64) for v in (graph.x, graph.y))
        costs = edge_point_costs(occ, field, graph.indptr, graph.indices, fx, fy)
        lengths = edge_lengths(graph.indptr, graph.indices, graph.y, graph.x)
    return costs, (lengths / costs) ** beta


def node_pheromone(graph: MoveGraph, tau: np.ndarray) -> np.ndarray:
    """Pheromone per node: the mean over its outgoing edges (0 for a node without edges)."""
    deg = np.diff(graph.indptr)
    owner = np.repeat(np.arange(graph.n), deg)
    return np.bincount(owner, weights=tau[: len(owner)], minlength=graph.n) / np.maximum(deg, 1)


def tdi_field(tdi: np.ndarray, initial: float) -> np.ndarray:
    """TDI with the nodes no walk has lowered yet (still at ``initial``) as inf (never reached)."""
    return np.where(tdi < initial, tdi, np.inf)
