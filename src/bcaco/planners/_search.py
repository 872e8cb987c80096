"""Shared numba machinery of the deterministic reference planners ("astar", "theta-star", "exact").

Best-first search over flat arrays: nodes are ``int32`` indices (``r * W + c`` on a grid, CSR node ids
on a graph), costs are ``float64``. The open list is an *indexed* 4-ary heap (``pos[v]`` = the slot of
node ``v``; four children a slot halve the depth of a binary heap), so a better path to an open node
updates its key in place and the heap never holds more than one entry per node. Ties are broken
deterministically: smaller ``f``, then larger ``g`` (deeper first), then earlier last update (a
per-search counter). Every key is distinct (the counter is), so the expansion order is fixed by the keys
alone, whatever the heap's shape. Search state lives in one :class:`Search`
tuple that is allocated per call and never kept, so nothing is left "dirty" between solves.

Every search kernel lives in this file, next to the heap it calls: numba's on-disk cache of a function
is keyed on the source file the function is defined in, so keeping callers and callees together means
editing the heap can never leave a stale compiled search behind.

The Python helpers at the bottom turn a kernel's node path into a :class:`~bcaco.planners.base.PlanResult`
(timing, callback, the ``no_path`` result), the same way for all three planners.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numba import njit

from ..errors import InputError, MemoryLimitError
from ..geometry.graph import visibility_row
from ..geometry.segment import segment_free_kernel
from ..maps.grid import GridMap
from .base import (
    Callback,
    Clock,
    IterationInfo,
    Planner,
    PlanResult,
    Problem,
    RunInfo,
    Status,
    check_interrupt,
    make_result,
)
from .record import Recording, check_record, search_recording

NEW = 0
OPEN = 1
CLOSED = 2
SQRT2 = math.sqrt(2.0)
#: Node ids are int32.
MAX_NODES = 2**31 - 1

#: Bytes of search state per node: heap slot (node int32, f and g float64, seq int64), pos, parent (int32),
#: g (float64), flag (uint8); a grid search also keeps the padded occupancy (1 byte a cell).
BYTES_PER_NODE = (4 + 8 + 8 + 8) + 4 + 4 + 8 + 1 + 1


class Search(NamedTuple):
    """The arrays of one best-first search over ``n`` nodes (node arrays valid where ``flag != NEW``).

    A heap slot holds a copy of its node's key, so comparisons read neighbouring memory only.
    """

    heap: np.ndarray  # int32[n], node in each heap slot; slot 0 is the next to expand
    #: float64[n, 3], the slot's key side by side: f = g + h, g (tie-break: larger first), and the counter
    #: value at the node's last key update (last tie-break: earlier first; exact as a float below 2^53)
    hk: np.ndarray
    pos: np.ndarray  # int32[n], slot of an open node
    g: np.ndarray  # float64[n], cost of the best path found so far
    parent: np.ndarray  # int32[n], predecessor on that path (the start is its own parent)
    flag: np.ndarray  # uint8[n], NEW / OPEN / CLOSED
    #: int64[4]: heap size, update counter, nodes expanded, and RUNNING / FOUND / EXHAUSTED
    meta: np.ndarray


#: A resumable search's state (``meta[3]``): not finished, goal expanded, open list empty (no path).
RUNNING = 0
FOUND = 1
EXHAUSTED = 2
#: Expansions per call of :func:`grid_expand` (A*, Theta*) between the time-limit and interrupt checks:
#: one batch covers every map up to ~250x250, a batch of a large map takes a few milliseconds.
GRID_BATCH = 2**16
#: (The "exact" planner's batch, ``GRAPH_BATCH``, is in :mod:`.exact`.)


@njit(cache=True, nogil=True)
def new_search(n):
    """Allocate the state of a search over ``n`` nodes (only ``flag`` and ``meta`` are initialised)."""
    return Search(
        np.empty(n, np.int32),
        np.empty((n, 3), np.float64),
        np.empty(n, np.int32),
        np.empty(n, np.float64),
        np.empty(n, np.int32),
        np.zeros(n, np.uint8),
        np.zeros(4, np.int64),
    )


@njit(cache=True, nogil=True, inline="always")
def _before(f0, g0, s0, f1, g1, s1):
    """True iff key 0 is expanded before key 1: smaller f, then larger g, then earlier update."""
    if f0 != f1:
        return f0 < f1
    if g0 != g1:
        return g0 > g1
    return s0 < s1


@njit(cache=True, nogil=True, inline="always")
def _put(s, i, v, f, g, q):
    s.heap[i] = v
    s.hk[i, 0] = f
    s.hk[i, 1] = g
    s.hk[i, 2] = float(q)
    s.pos[v] = i


@njit(cache=True, nogil=True, inline="always")
def _sift_up(s, i):
    v, f, g, q = s.heap[i], s.hk[i, 0], s.hk[i, 1], s.hk[i, 2]
    while i > 0:
        p = (i - 1) >> 2
        if not _before(f, g, q, s.hk[p, 0], s.hk[p, 1], s.hk[p, 2]):
            break
        _put(s, i, s.heap[p], s.hk[p, 0], s.hk[p, 1], s.hk[p, 2])
        i = p
    _put(s, i, v, f, g, q)


@njit(cache=True, nogil=True, inline="always")
def _sift_down(s, i):
    size = s.meta[0]
    v, f, g, q = s.heap[i], s.hk[i, 0], s.hk[i, 1], s.hk[i, 2]
    while True:
        first = 4 * i + 1
        if first >= size:
            break
        m = first
        for c in range(first + 1, min(first + 4, size)):
            if _before(s.hk[c, 0], s.hk[c, 1], s.hk[c, 2], s.hk[m, 0], s.hk[m, 1], s.hk[m, 2]):
                m = c
        if not _before(s.hk[m, 0], s.hk[m, 1], s.hk[m, 2], f, g, q):
            break
        _put(s, i, s.heap[m], s.hk[m, 0], s.hk[m, 1], s.hk[m, 2])
        i = m
    _put(s, i, v, f, g, q)


@njit(cache=True, nogil=True, inline="always")
def relax(s, v, par, gv, hv):
    """Offer node ``v`` the cost ``gv`` via ``par``; open or re-key it if that is better. Closed: no-op."""
    state = s.flag[v]
    if state == CLOSED or (state == OPEN and gv >= s.g[v]):
        return False
    s.g[v] = gv
    s.parent[v] = par
    q = s.meta[1]
    s.meta[1] = q + 1
    if state == NEW:
        s.flag[v] = OPEN
        i = s.meta[0]
        s.meta[0] = i + 1
    else:
        i = int(s.pos[v])
    _put(s, i, v, gv + hv, gv, q)
    _sift_up(s, i)
    if state == OPEN:  # f and the tie-break both changed: restore the heap in either direction
        _sift_down(s, int(s.pos[v]))
    return True


@njit(cache=True, nogil=True, inline="always")
def pop(s):
    """Remove and close the best open node (the heap must not be empty)."""
    v = s.heap[0]
    size = s.meta[0] - 1
    s.meta[0] = size
    if size > 0:
        _put(s, 0, s.heap[size], s.hk[size, 0], s.hk[size, 1], s.hk[size, 2])
        _sift_down(s, 0)
    s.flag[v] = CLOSED
    return v


@njit(cache=True, nogil=True)
def trace(parent, start, goal):
    """Nodes from ``start`` to ``goal`` along the ``parent`` links (``int32`` array)."""
    k = 1
    v = goal
    while v != start:
        v = parent[v]
        k += 1
    out = np.empty(k, np.int32)
    v = goal
    for i in range(k - 1, -1, -1):
        out[i] = v
        v = parent[v]
    return out


@njit(cache=True, nogil=True)
def rc_length(pr, pc):
    """:func:`~.base.path_length` of the path with cells ``(pr[k], pc[k])``: the same float (the same
    per-segment ``sqrt(dr² + dc²)``, summed in path order), so the caller converts nothing."""
    length = 0.0
    for t in range(1, pr.shape[0]):
        dr = float(pr[t] - pr[t - 1])
        dc = float(pc[t] - pc[t - 1])
        length += math.sqrt(dr * dr + dc * dc)
    return length


@njit(cache=True, nogil=True)
def path_rc(nodes, rows, cols):
    """``(rows, cols, length)`` of a path of graph nodes, node ``i`` being cell ``(rows[i], cols[i])``."""
    pr = rows[nodes].astype(np.int64)
    pc = cols[nodes].astype(np.int64)
    return pr, pc, rc_length(pr, pc)


@njit(cache=True, nogil=True, inline="always")
def octile(r0, c0, r1, c1):
    """8-neighbour distance on an empty grid (moves of cost 1 and sqrt 2)."""
    dr = abs(r1 - r0)
    dc = abs(c1 - c0)
    return (dr + dc) + (SQRT2 - 2.0) * min(dr, dc)


@njit(cache=True, nogil=True, inline="always")
def euclid(r0, c0, r1, c1):
    """Distance between the centres of two cells."""
    return math.sqrt(float((r1 - r0) * (r1 - r0) + (c1 - c0) * (c1 - c0)))


@njit(cache=True, nogil=True)
def padded(occ):
    """The occupancy as a flat ``(H + 2) × (W + 2)`` array with a frame of obstacles, so that a search
    needs no bounds checks (cell ``(r, c)`` is entry ``(r + 1)·(W + 2) + c + 1``)."""
    h, w = occ.shape
    ww = w + 2
    out = np.ones((h + 2) * ww, dtype=np.bool_)
    for r in range(h):
        base = (r + 1) * ww + 1
        for c in range(w):
            out[base + c] = occ[r, c]
    return out


@njit(cache=True, nogil=True)
def grid_begin(occ, start, goal, any_angle):
    """The state of an A* / Theta* search on ``occ`` from cell ``start`` to ``goal`` (flat ``r * W + c``):
    the :func:`padded` grid and the :class:`Search` with the start open (see :func:`grid_expand`)."""
    h, w = occ.shape
    ww = w + 2
    flat = padded(occ)
    s = new_search((h + 2) * ww)
    gr, gc = goal // w, goal % w
    sr, sc = start // w, start % w
    src = (sr + 1) * ww + sc + 1
    h0 = euclid(sr, sc, gr, gc) if any_angle else octile(sr, sc, gr, gc)
    relax(s, src, src, 0.0, h0)
    return flat, s


@njit(cache=True, nogil=True)
def grid_expand(occ, flat, s, goal, strict, any_angle, budget, order):
    """A* (``any_angle=False``) or basic Theta* (``any_angle=True``) on an occupancy grid, resumable:
    expands at most ``budget`` nodes of the search ``s`` (from :func:`grid_begin`; Theta*'s line-of-sight
    tests count too, one node per 16 cells of their length) and returns its state,
    :data:`RUNNING` (call again), :data:`FOUND` or :data:`EXHAUSTED`. Every call continues exactly where
    the last stopped, so the expansions are those of one uninterrupted search. ``order`` (int32, empty
    or one entry a cell) receives each expanded cell ``r * W + c`` in expansion order.

    Nodes are cells; a cell's successors are its 8 neighbours joined to it by a free segment under the
    rule ``strict`` (1 = closed squares / no corner cutting, 0 = touch): a straight step needs the
    neighbour free, a diagonal one under ``strict`` also the two cells beside it (exactly what
    :func:`~bcaco.geometry.segment_free_kernel` decides for a one-cell segment, inlined here). A* relaxes
    ``g(u) + cost(u, v)`` with the octile heuristic. Theta* first tries ``parent(u)``: if the segment
    ``parent(u) → v`` is free, ``v`` is offered ``g(parent(u)) + |parent(u) v|`` via ``parent(u)``, else
    the plain edge via ``u``; its heuristic is the Euclidean distance. Closed nodes are never reopened
    (both heuristics are consistent).

    The search runs on the :func:`padded` grid (node ``(r + 1)·(W + 2) + c + 1``), which only renames
    the nodes: neighbours are offered in the same order, so ties break exactly as on the grid.
    """
    h, w = occ.shape
    ww = w + 2
    gr, gc = goal // w, goal % w
    dst = (gr + 1) * ww + gc + 1
    record = order.shape[0] > 0
    done = 0
    while s.meta[0] > 0:
        if done >= budget:
            return RUNNING
        u = pop(s)
        done += 1
        ur, uc = u // ww - 1, u % ww - 1
        if record:
            order[s.meta[2]] = ur * w + uc
        s.meta[2] += 1
        if u == dst:
            s.meta[3] = FOUND
            return FOUND
        pu = s.parent[u]
        pr, pc = pu // ww - 1, pu % ww - 1
        gu = s.g[u]
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if dr == 0 and dc == 0:
                    continue
                v = u + dr * ww + dc
                if flat[v] or s.flag[v] == CLOSED:
                    continue
                diagonal = dr != 0 and dc != 0
                if diagonal and strict and (flat[u + dc] or flat[u + dr * ww]):
                    continue
                vr = ur + dr
                vc = uc + dc
                if any_angle:
                    hv = euclid(vr, vc, gr, gc)
                    if pu != u:  # a line of sight costs about an expansion per 16 cells it crosses
                        done += max(abs(vr - pr), abs(vc - pc)) >> 4
                    if pu != u and segment_free_kernel(occ, pr, pc, vr, vc, strict):
                        relax(s, v, pu, s.g[pu] + euclid(pr, pc, vr, vc), hv)
                        continue
                else:
                    hv = octile(vr, vc, gr, gc)
                relax(s, v, u, gu + (SQRT2 if diagonal else 1.0), hv)
    s.meta[3] = EXHAUSTED
    return EXHAUSTED


@njit(cache=True, nogil=True)
def grid_path(s, w, start, goal):
    """``(rows, cols, length)`` of a finished grid search's path (empty when it found none)."""
    ww = w + 2
    if s.meta[3] != FOUND:
        none = np.empty(0, np.int64)
        return none, none, np.inf
    src = (start // w + 1) * ww + start % w + 1
    dst = (goal // w + 1) * ww + goal % w + 1
    nodes = trace(s.parent, src, dst).astype(np.int64)
    pr, pc = nodes // ww - 1, nodes % ww - 1
    return pr, pc, rc_length(pr, pc)


@njit(cache=True, nogil=True)
def grid_search(occ, start, goal, strict, any_angle):
    """A* or Theta* in one call (:func:`grid_begin`, :func:`grid_expand` without a budget,
    :func:`grid_path`): ``(rows, cols, length, expanded)`` of the path (empty when there is none)."""
    flat, s = grid_begin(occ, start, goal, any_angle)
    grid_expand(occ, flat, s, goal, strict, any_angle, np.iinfo(np.int64).max, np.empty(0, np.int32))
    pr, pc, length = grid_path(s, occ.shape[1], start, goal)
    return pr, pc, length, s.meta[2]


@njit(cache=True, nogil=True)
def graph_begin(rows, cols, start, goal):
    """The state of an A* search over a CSR graph of cells from node ``start`` (see :func:`graph_expand`)."""
    s = new_search(rows.shape[0])
    relax(s, start, start, 0.0, euclid(rows[start], cols[start], rows[goal], cols[goal]))
    return s


@njit(cache=True, nogil=True)
def graph_expand(rows, cols, indptr, indices, s, goal, budget, order):
    """A* over a CSR graph of cells, edge cost and heuristic the Euclidean distance between centres,
    resumable like :func:`grid_expand`: scans at most about ``budget`` edges (whole nodes) per call.

    ``rows[i], cols[i]`` is node ``i``'s cell, its neighbours ``indices[indptr[i]:indptr[i + 1]]``;
    ``order`` (empty or one entry a node) receives the expanded nodes.
    """
    gr, gc = rows[goal], cols[goal]
    record = order.shape[0] > 0
    work = 0
    while s.meta[0] > 0:
        if work >= budget:
            return RUNNING
        u = pop(s)
        if record:
            order[s.meta[2]] = u
        s.meta[2] += 1
        if u == goal:
            s.meta[3] = FOUND
            return FOUND
        ur, uc = rows[u], cols[u]
        gu = s.g[u]
        work += 1 + indptr[u + 1] - indptr[u]
        for k in range(indptr[u], indptr[u + 1]):
            v = indices[k]
            if s.flag[v] == CLOSED:
                continue
            vr, vc = rows[v], cols[v]
            relax(s, v, u, gu + euclid(ur, uc, vr, vc), euclid(vr, vc, gr, gc))
    s.meta[3] = EXHAUSTED
    return EXHAUSTED


@njit(cache=True, nogil=True)
def graph_search(rows, cols, indptr, indices, start, goal):
    """:func:`graph_expand` in one call: ``(rows, cols, length, expanded)`` of the path (see
    :func:`path_rc`); the path is empty when the goal is unreachable."""
    s = graph_begin(rows, cols, start, goal)
    graph_expand(rows, cols, indptr, indices, s, goal, np.iinfo(np.int64).max, np.empty(0, np.int32))
    if s.meta[3] != FOUND:
        none = np.empty(0, np.int64)
        return none, none, np.inf, s.meta[2]
    pr, pc, length = path_rc(trace(s.parent, start, goal), rows, cols)
    return pr, pc, length, s.meta[2]


@njit(cache=True, nogil=True)
def visibility_block(occ, rows, cols, strict, vis, first, budget):
    """Rows ``first, first + 1, ...`` of the symmetric visibility matrix ``vis`` (pairs ``i < j``, both
    halves, as :func:`bcaco.geometry.build_graph`), until about ``budget`` pairs were tested; returns the
    next row to do (``n`` when done)."""
    n = rows.shape[0]
    i = first
    done = 0
    while i < n and done < budget:
        visibility_row(occ, rows, cols, strict, vis, i)
        done += n - i
        i += 1
    return i


@njit(cache=True, nogil=True)
def csr_block(vis, indptr, indices, first, budget, fill):
    """Rows ``first, ...`` of the CSR form of ``vis``, about ``budget`` entries a call: with ``fill=False``
    the row lengths into ``indptr`` (cumulated), with ``fill=True`` the column indices into ``indices``.
    Returns the next row to do."""
    n = vis.shape[0]
    i = first
    done = 0
    while i < n and done < budget:
        if fill:
            k = indptr[i]
            for j in range(n):
                if vis[i, j]:
                    indices[k] = j
                    k += 1
        else:
            c = 0
            for j in range(n):
                c += vis[i, j]
            indptr[i + 1] = indptr[i] + c
        done += n
        i += 1
    return i


# --------------------------------------------------------------------------------------------------
# Python side: memory check, the tiny warm-up problem, and the result
# --------------------------------------------------------------------------------------------------


def check_memory(problem: Problem, n_nodes: int, what: str, extra: int = 0) -> int:
    """Bytes of search state for ``n_nodes`` (plus ``extra``); raises :class:`MemoryLimitError` above the
    problem's limit."""
    est = BYTES_PER_NODE * int(n_nodes) + int(extra)
    if problem.memory_limit is not None and est > problem.memory_limit:
        raise MemoryLimitError(what, est, problem.memory_limit)
    return est


def warmup_map() -> GridMap:
    """A 3x3 map whose occupancy has the exact array type of a real problem's (read-only, C order)."""
    return GridMap(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool), name="warmup")


class Batches:
    """Runs a resumable kernel batch after batch, checking the problem's time limit in between (a
    KeyboardInterrupt, too, is raised between batches: a kernel call is short). Also the ``tracker`` of
    :func:`~.base.make_result`: ``stopped`` is ``"time_limit"`` when the limit cut the run."""

    __slots__ = ("clock", "time_limit", "stopped", "stop_where", "record")

    def __init__(self, problem: Problem, clock: Clock, run: RunInfo | None) -> None:
        self.clock = clock
        self.time_limit = problem.time_limit
        self.stopped: str | None = None
        self.stop_where = ""
        self.record = None if run is None else check_record(run.record)

    def run(self, step: Callable[[], bool], where: Callable[[], str]) -> bool:
        """Call ``step()`` until it returns True (done); False when the time limit stopped it first."""
        while not step():
            check_interrupt()
            if self.time_limit is not None and self.clock() >= self.time_limit:
                self.stopped = "time_limit"
                self.stop_where = where()
                return False
        return True


def solve_on_grid(
    planner: Planner, problem: Problem, any_angle: bool, callback: Callback | None, run: RunInfo | None
) -> PlanResult:
    """Run the grid search (:func:`grid_begin`, then :func:`grid_expand` in batches of :data:`GRID_BATCH`
    expansions) on ``problem`` and wrap its answer (shared by "astar" and "theta-star")."""
    clock = Clock()
    occ = problem.map.occupancy
    h, w = occ.shape
    if h * w >= MAX_NODES:
        raise InputError(f"{planner.name}: a {w}x{h} map has more cells than int32 node ids can index")
    loop = Batches(problem, clock, run)
    extra = 20 * h * w if loop.record else 0  # expansion order, and the cell of each node
    check_memory(problem, (h + 2) * (w + 2), f"the search arrays of the {w}x{h} grid", extra)
    start = problem.start[0] * w + problem.start[1]
    goal = problem.goal[0] * w + problem.goal[1]
    strict, any_angle = problem.strict, bool(any_angle)
    order = np.empty(h * w if loop.record else 0, np.int32)
    flat, s = grid_begin(occ, start, goal, any_angle)
    loop.run(
        lambda: grid_expand(occ, flat, s, goal, strict, any_angle, GRID_BATCH, order) != RUNNING,
        lambda: f"after {int(s.meta[2])} expansions",
    )
    rows, cols, length = grid_path(s, w, start, goal)
    expanded = int(s.meta[2])
    recording = None
    if loop.record:
        cells = np.arange(h * w, dtype=np.int64)
        path = rows * w + cols
        recording = search_recording(
            loop.record, planner.name, cells // w, cells % w, (h, w), order[:expanded], path
        )
    stats = {"expanded": expanded}
    return search_result(planner, problem, clock, rows, cols, length, stats, callback, run, loop, recording)


def search_result(
    planner: Planner,
    problem: Problem,
    clock: Clock,
    rows: np.ndarray,
    cols: np.ndarray,
    length: float,
    stats: dict,
    callback: Callback | None,
    run: RunInfo | None,
    loop: Batches | None = None,
    recording: Recording | None = None,
) -> PlanResult:
    """The one-iteration result of a deterministic search whose path has the cells ``(rows[k], cols[k])``
    and the length ``length`` (``no_path`` when they are empty and the search finished, ``failed`` when
    the time limit stopped it: see ``loop``); the path is converted once, here.

    ``callback`` (if given) sees that one iteration, with best length ``inf`` when there is no path.
    """
    t = clock()
    found = rows.shape[0] > 0
    length = float(length) if found else math.inf
    cells = tuple(zip(rows.tolist(), cols.tolist(), strict=True)) if found else None
    if callback is not None:
        callback(IterationInfo(1, length, t, cells))
    stopped = loop is not None and loop.stopped is not None
    return make_result(
        planner, problem, cells, history=[length], times=[t], time_s=t, stats=stats,
        status=None if found or stopped else Status.NO_PATH,
        message="" if found or stopped else "no path: the search exhausted the start's component",
        run=run, length=length, tracker=_Tracker(loop, recording),
    )  # fmt: skip


class _Tracker(NamedTuple):
    """What :func:`~.base.make_result` reads of a search: its stop reason and its recording."""

    loop: Batches | None
    rec: Recording | None

    @property
    def stopped(self) -> str | None:
        return None if self.loop is None else self.loop.stopped

    @property
    def stop_where(self) -> str:
        return "" if self.loop is None else self.loop.stop_where

    def recording(self) -> Recording | None:
        return self.rec
