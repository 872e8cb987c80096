"""TDI-MSACO's kernels: the walks, the terminal distance index with its successor pointers, and the path
read from the pointers (the planner is :mod:`.tdi_msaco`; the shared colony machinery :mod:`.aco_core`).

A run keeps, per node ``p`` of the move graph, ``TDI[p]`` (the length of the shortest walk to E known so
far; ``tdi_factor · d(S, E)`` until a walk reaches E through ``p``, 0 at E) and ``succ[p]``, the edge
``p → q`` that length starts with (-1: none yet). After a walk ``p_0 … p_m = E`` it is lowered backwards
from the goal by the recurrence

    ``if d(p_i, p_i+1) + TDI[p_i+1] < TDI[p_i]: TDI[p_i] = d(p_i, p_i+1) + TDI[p_i+1]; succ[p_i] = p_i+1``

(:func:`lower_along`), so a node takes the better of its own tail and what later nodes of the walk learned
from other walks. Along the pointers TDI falls strictly (``TDI[p] ≥ d(p, succ p) + TDI[succ p]``: a node's
own value changes only with its pointer, its successor's only falls), so following them from S ends at E
(:func:`pointer_path`) on a path no longer than ``TDI[S]``, hence no longer than any completed walk.

A walk (:func:`tdi_walk`) picks its next node among the candidates ``j`` of its node ``i`` by roulette on
one of two weights (``TDIRule.weight``):

* :data:`SUM` (the public reference): ``(1/‖j − E‖)^alpha + (1/TDI_j)^beta``; the heuristic term is kept per
  node in ``h`` and the index term in ``tpow``, both with the goal's value ``eta_goal`` for ``1/0``;
* :data:`PRODUCT`: ``(1/(d_ij + TDI_j))^alpha · (1/‖j − E‖)^beta`` (``h`` holds the second factor).

With graded costs the heuristic term is multiplied by the edge's cost factor ``eta_edge[e]``. With a tabu
list (``tabu``) visited nodes are skipped and an ant without candidates is lost; without, a walk may
revisit nodes — a revisit cuts the loop it closed at once (the walk kept is the loop-erased one, which is
what a walk cut afterwards would be: the choice at a node never depends on the walk before it) — and a
walk that has taken ``cap`` steps without reaching E is lost.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba import njit

from ._native import spent
from .aco_core import (
    BestSoFar,
    ColonyRun,
    RuleHook,
    UpdateHook,
    next_double,
    node_path,
    power,
    roulette_total,
)
from .termination import ANTS, AT, STEPS

#: The walk's weight of a candidate ``j`` of node ``i`` (see the module docstring).
SUM = 0
PRODUCT = 1


class TDIRule(NamedTuple):
    """How a TDI ant picks its next node (:func:`tdi_walk`)."""

    #: :data:`SUM` or :data:`PRODUCT`.
    weight: int
    #: The exponent on the index term (``beta`` of the sum, ``alpha`` of the product), and as an int or -1.
    t_exp: float
    t_exp_i: int
    #: Visited nodes are tabu (an ant without candidates is lost).
    tabu: bool
    #: Steps a walk without tabu may take before it counts as lost.
    cap: int


class TDIState(NamedTuple):
    """The index's arrays beside the colony's :class:`~.aco_core.ColonyState` (allocated per run)."""

    tdi: np.ndarray  # float64[n], the terminal distance index (the colony state's own array)
    tpow: np.ndarray  # float64[n], (1/TDI_j)^beta for SUM (goal: eta_goal^beta); unused by PRODUCT
    succ: np.ndarray  # int64[n], the pointer edge p -> succ[p] (-1: none)
    pos: np.ndarray  # int64[n], position of each node in the current walk (valid where stamped)
    cum: np.ndarray  # float64[edges], the weights summed along each row (empty unless used)
    steps: np.ndarray  # int64[1], the steps every walk of the run has taken (loops and lost walks too)


@njit(cache=True, nogil=True)
def cumulative_weights(graph, h, rule, ts):
    """Every edge's weight summed along its row (``ts.cum``): with neither a tabu list nor an update
    within the iteration, an ant's candidates and their weights at a node are the same all iteration,
    and a step is a binary search in its row. (The weight is written out here and in :func:`tdi_walk`:
    a helper taking the state's arrays costs more than the arithmetic.)"""
    indptr, indices, edist, eta_edge = graph
    costs = eta_edge.shape[0] > 0
    tdi, tpow, cum = ts.tdi, ts.tpow, ts.cum
    texp, texp_i = rule.t_exp, rule.t_exp_i
    summed = rule.weight == SUM
    for i in range(indptr.shape[0] - 1):
        acc = 0.0
        for e in range(indptr[i], indptr[i + 1]):
            j = indices[e]
            heur = h[j] * eta_edge[e] if costs else h[j]
            if summed:
                acc += heur + tpow[j]
            else:
                acc += power(1.0 / (edist[e] + tdi[j]), texp, texp_i) * heur
            cum[e] = acc


@njit(cache=True, nogil=True)
def tdi_walk(src, dst, graph, h, rule, st, ts, stamp_id, stop, fixed):
    """One ant from ``src`` to ``dst`` (module docstring), ``h`` the heuristic term per node, ``st`` the
    colony's :class:`~.aco_core.ColonyState`, ``ts`` the :class:`TDIState`; with ``fixed`` it draws from
    the rows' cumulative weights ``ts.cum`` (:func:`cumulative_weights`: the same draw as the roulette
    over the row). Returns the nodes of the (loop-erased) walk, 0 when lost, -1 when ``stop`` cut it;
    ``st.path[:n]`` holds the nodes and ``st.edge[1:n]`` the edge into each."""
    indptr, indices, edist, eta_edge = graph
    costs = eta_edge.shape[0] > 0
    tdi, tpow = ts.tdi, ts.tpow
    texp, texp_i = rule.t_exp, rule.t_exp_i
    summed = rule.weight == SUM
    pos, stamp, cum = ts.pos, st.stamp, ts.cum
    path_buf, edge_buf, cbuf, wbuf = st.path, st.edge, st.cand, st.weight
    cur = src
    npath = 1
    path_buf[0] = src
    stamp[src] = stamp_id
    pos[src] = 0
    steps = 0
    while cur != dst:
        if spent(stop, indptr[cur + 1] - indptr[cur]):
            ts.steps[0] += steps
            return -1
        if not rule.tabu and steps >= rule.cap:
            break
        lo, hi = indptr[cur], indptr[cur + 1]
        if fixed:
            if hi == lo or not cum[hi - 1] > 0.0:
                break
            r = next_double(st.rng) * cum[hi - 1]
            while lo < hi - 1:  # the first edge whose cumulative weight exceeds r
                mid = (lo + hi - 1) // 2
                if cum[mid] > r:
                    hi = mid + 1
                else:
                    lo = mid + 1
            e = lo
        else:
            m = 0
            total = 0.0
            for e in range(lo, hi):
                j = indices[e]
                if rule.tabu and stamp[j] == stamp_id:
                    continue
                heur = h[j] * eta_edge[e] if costs else h[j]
                if summed:
                    w = heur + tpow[j]
                else:
                    w = power(1.0 / (edist[e] + tdi[j]), texp, texp_i) * heur
                cbuf[m] = e
                wbuf[m] = w
                total += w
                m += 1
            if m == 0:
                break
            pick = roulette_total(wbuf, m, total, st.rng)
            if pick < 0:  # every weight underflowed to zero: the ant cannot choose
                break
            e = cbuf[pick]
        nxt = indices[e]
        steps += 1
        stop.flag[AT + STEPS] += 1
        if stamp[nxt] == stamp_id:  # a revisit (no tabu): cut the loop back to the earlier visit
            keep = pos[nxt] + 1
            for t in range(keep, npath):
                stamp[path_buf[t]] = 0
            npath = keep
        else:
            stamp[nxt] = stamp_id
            pos[nxt] = npath
            path_buf[npath] = nxt
            edge_buf[npath] = e
            npath += 1
        cur = nxt
    ts.steps[0] += steps
    return npath if cur == dst else 0


@njit(cache=True, nogil=True)
def lower_along(src, edges_row, n_edges, indices, edist, ts, summed, t_exp, t_exp_i, goal_tpow):
    """The recurrence over one walk (its edges ``edges_row[:n_edges]`` from ``src``), backwards from the
    goal: ``TDI[p] = d(p, q) + TDI[q]`` and ``succ[p] = (p → q)`` wherever that is lower; with ``summed``
    also ``tpow[p] = (1/TDI[p])^t_exp``."""
    tdi, tpow, succ = ts.tdi, ts.tpow, ts.succ
    for t in range(n_edges - 1, -1, -1):
        e = edges_row[t]
        q = indices[e]
        p = src if t == 0 else indices[edges_row[t - 1]]
        v = edist[e] + tdi[q]
        if v < tdi[p]:
            tdi[p] = v
            succ[p] = e
            if summed:
                tpow[p] = power(1.0 / v, t_exp, t_exp_i) if v > 0.0 else goal_tpow


@njit(cache=True, nogil=True)
def tdi_colony(n_ants, src, dst, graph, h, rule, per_ant, goal_tpow, st, ts, stop):
    """Walk ``n_ants`` ants; ant ``a``'s edges go to ``st.edges[a, :n_edges[a]]``, its length to
    ``st.lengths[a]`` (inf when lost). The index learns from every complete walk: after each (``per_ant``)
    or after all of them, in the ants' order. Returns (edges per ant, 0 when lost; ants walked): when
    ``stop`` cuts a walk the call returns at once, and without ``per_ant`` the walks so far teach nothing."""
    indices, edist = graph.indices, graph.edist
    edge_buf, edges, lengths = st.edge, st.edges, st.lengths
    summed = rule.weight == SUM
    n_edges = np.zeros(n_ants, dtype=np.int64)
    lengths[:] = np.inf
    fixed = not rule.tabu and not per_ant
    if fixed:
        cumulative_weights(graph, h, rule, ts)
    for a in range(n_ants):
        st.stamp_ctr[0] += 1
        npath = tdi_walk(src, dst, graph, h, rule, st, ts, st.stamp_ctr[0], stop, fixed)
        if npath < 0:
            return n_edges, a
        stop.flag[AT + ANTS] += 1
        if npath == 0:
            continue
        total = 0.0
        for t in range(1, npath):
            edges[a, t - 1] = edge_buf[t]
            total += edist[edge_buf[t]]
        lengths[a] = total
        n_edges[a] = npath - 1
        if per_ant:
            lower_along(
                src, edges[a], n_edges[a], indices, edist, ts, summed, rule.t_exp, rule.t_exp_i, goal_tpow
            )
    if not per_ant:
        for a in range(n_ants):
            if n_edges[a] > 0:
                lower_along(
                    src, edges[a], n_edges[a], indices, edist, ts, summed, rule.t_exp, rule.t_exp_i, goal_tpow
                )
    return n_edges, n_ants


@njit(cache=True, nogil=True)
def pointer_path(src, dst, indices, edist, succ, out):
    """Follow ``succ`` from ``src``: the nodes go to ``out``; returns (their number, the path's length), or
    (0, inf) when the pointers do not lead from ``src`` to ``dst`` (no walk has reached E yet)."""
    n = succ.shape[0]
    cur = src
    out[0] = src
    count = 1
    length = 0.0
    while cur != dst:
        e = succ[cur]
        if e < 0 or count > n:  # no pointer yet (a loop cannot happen: TDI falls along the pointers)
            return 0, np.inf
        length += edist[e]
        cur = indices[e]
        out[count] = cur
        count += 1
    return count, length


class TDIRun(ColonyRun):
    """A :class:`~.aco_core.ColonyRun` whose ants learn the terminal distance index (module docstring).

    Built like a colony run (``tdi`` the initial index, ``eta_pow`` the heuristic term ``h`` per node) and
    with its rule; each iteration offers the best-so-far record the path read from the pointers, then the
    iteration's best walk, which replaces it only when strictly shorter: ``answer`` says which the best is.
    """

    def __init__(self, *args: Any, rule: TDIRule, per_ant: bool, goal_tpow: float, **kw: Any) -> None:
        super().__init__(*args, **kw)
        n = self.graph.n
        self.rule = rule
        self.per_ant = bool(per_ant)
        self.goal_tpow = float(goal_tpow)
        tdi = self.state.tdi
        with np.errstate(divide="ignore"):
            tpow = np.where(tdi > 0, (1.0 / np.where(tdi > 0, tdi, 1.0)) ** rule.t_exp, goal_tpow)
        cum = np.empty(self.graph.n_edges if not rule.tabu and not per_ant else 0, dtype=np.float64)
        self.index = TDIState(
            tdi,
            tpow,
            np.full(n, -1, dtype=np.int64),
            np.zeros(n, dtype=np.int64),
            cum,
            np.zeros(1, dtype=np.int64),
        )
        self._nodes = np.empty(n + 1, dtype=np.int64)
        #: Which the best-so-far path is: ``"pointers"`` or ``"walk"`` (None before the first).
        self.answer: str | None = None
        #: The length of the best complete walk so far.
        self.walk_length = np.inf

    @property
    def succ(self) -> np.ndarray:
        """The pointer edge of every node (-1: none); its target is ``graph.indices[succ[p]]``."""
        return self.index.succ

    def run(self, iterations: int, best: BestSoFar, rule: RuleHook, update: UpdateHook) -> dict[str, Any]:
        """:meth:`ColonyRun.run`, with ``answer``, ``walk_length`` and ``steps`` in the counters."""
        stats = super().run(iterations, best, rule, update)
        if self.answer is not None:
            stats.update(answer=self.answer, walk_length=float(self.walk_length))
        stats["steps"] = int(self.index.steps[0])
        return stats

    def iteration(self, k: int, rule: Any, best: BestSoFar, kstop: Any) -> tuple[np.ndarray, int, bool, int]:
        """Iteration ``k``'s ants (:func:`tdi_colony` under ``rule``, a :class:`TDIRule`), then the pointer
        path and the iteration's best walk offered to ``best``."""
        st, src, dst = self.state, self.src, self.dst
        indices = self.graph.indices
        n_edges, walked = tdi_colony(
            self.ants, src, dst, self.csr, st.eta_pow, rule, self.per_ant, self.goal_tpow, st, self.index,
            kstop,
        )  # fmt: skip
        if best.recording_walks:
            for ant in np.flatnonzero(n_edges > 0).tolist():
                best.walk(0, node_path(src, indices, st.edges[ant, : n_edges[ant]]))
        improved = False
        count, length = pointer_path(src, dst, indices, self.csr.edist, self.index.succ, self._nodes)
        if count and best.offer(length, self._nodes[:count]):
            improved, self.answer = True, "pointers"
        if (n_edges > 0).any():
            a = int(np.argmin(st.lengths))
            self.walk_length = min(self.walk_length, float(st.lengths[a]))
            walk = node_path(src, indices, st.edges[a, : n_edges[a]])
            if best.offer(float(st.lengths[a]), walk):
                improved, self.answer = True, "walk"
        return n_edges, 0, improved, walked
