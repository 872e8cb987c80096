"""The grid searches' kernels — A* and basic Theta* on an occupancy grid, and the landmark table — over
:func:`._search.best_first`, inlined into one kernel per mode so that the compiler drops the other modes'
branches.

A grid search's state is one buffer (:func:`grid_buffer`) that the Python side keeps per map between runs
(:mod:`.search`): it holds the map's padded grid, which the next search on that map need not write
again, and the nodes' flags, which each search stamps with a new epoch (:func:`grid_begin`), so that the
last search's marks read as new nodes without a pass over the map. A search runs in batches, one kernel
call each (:func:`astar_run`, :func:`theta_run`); a finished search leaves its path in the buffer
(:func:`grid_trace`, read through :func:`path_view`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._search import (
    ASTAR,
    BLOCKED,
    CLOSED,
    DIJKSTRA,
    EPOCH,
    FOUND,
    META,
    NEW,
    NO_FIELD,
    NO_MARKS,
    PATH_LENGTH,
    PATH_NODES,
    RUNNING,
    THETA,
    alloc_search,
    best_first,
    euclid,
    fill_padded,
    grid_of,
    grid_search_bytes,
    octile,
    open_start,
    rc_length,
    search_of,
)


def grid_buffer(shape: tuple[int, int]) -> np.ndarray:
    """The search buffer of an A* / Theta* search on a map of ``shape`` (see :func:`grid_begin`)."""
    n = (shape[0] + 2) * (shape[1] + 2)
    return alloc_search(n, n)


@njit(cache=True, nogil=True)
def grid_begin(occ, buf, start, goal, any_angle, fill=True):
    """Set up in ``buf`` (:func:`grid_buffer`) an A* / Theta* search on ``occ`` from cell ``start`` to
    ``goal`` (flat ``r * W + c``): the :func:`padded` grid, the flags (NEW, obstacles :data:`BLOCKED`) and
    the start open (see :func:`astar_run`).

    With ``fill=False`` ``buf`` holds an earlier search on ``occ``, its padded grid and its flags: this
    search takes the next epoch (two above the last), so that the last search's stamps read NEW and no
    flag is written; only when the stamps would reach BLOCKED are the flags written again, from epoch 0.
    """
    grid_state(occ, buf, True, fill, start, goal, any_angle)


@njit(cache=True, nogil=True, inline="always")
def grid_state(occ, buf, begin, fill, start, goal, any_angle):
    """``(search, padded grid)`` of the grid search in ``buf``, with ``begin`` set up first as
    :func:`grid_begin` says (the views are made once a kernel call: making them costs some tenths of a
    microsecond)."""
    h, w = occ.shape
    ww = w + 2
    n = (h + 2) * ww
    meta = buf[: 8 * META].view(np.int64)
    epoch = 0
    if begin:
        epoch = 0 if fill else meta[EPOCH] + 2
        meta[:] = 0
        meta[5], meta[7] = n, n
    s = search_of(buf)
    flat = grid_of(buf)
    if begin:
        if fill:
            fill_padded(occ, flat)
        if fill or epoch + 2 >= BLOCKED:
            epoch = 0
            flag = s.flag
            for i in range(n):
                flag[i] = BLOCKED if flat[i] else NEW
        meta[EPOCH] = epoch
        gr, gc = goal // w, goal % w
        sr, sc = start // w, start % w
        h0 = euclid(sr, sc, gr, gc) if any_angle else octile(sr, sc, gr, gc)
        src = (sr + 1) * ww + sc + 1
        open_start(s, src, h0)
        s.flag[src] = epoch + 1
    return s, flat


@njit(cache=True, nogil=True)
def astar_batch(occ, flat, field, marks, s, goal, strict, budget, order):
    """:func:`best_first` for A* on the padded grid ``flat`` of the search ``s`` (see :func:`astar_run`)."""
    none = np.empty(0, np.int32)
    ptr = np.empty(0, np.int64)
    return best_first(ASTAR, occ, flat, none, none, ptr, none, field, marks, s, goal, strict, budget, order)


@njit(cache=True, nogil=True)
def theta_batch(occ, flat, field, marks, s, goal, strict, budget, order):
    """:func:`best_first` for Theta* (see :func:`astar_batch`)."""
    none = np.empty(0, np.int32)
    ptr = np.empty(0, np.int64)
    return best_first(THETA, occ, flat, none, none, ptr, none, field, marks, s, goal, strict, budget, order)


#: :func:`astar_run`'s and :func:`theta_run`'s option bits: the collision rule strict, a new search
#: (else the next batch of the search in the buffer), and (with BEGIN) the padded grid to be written.
STRICT, BEGIN, FILL = 1, 4, 8


@njit(cache=True, nogil=True)
def astar_run(occ, buf, start, goal, opts, budget, order, field, marks):
    """A* on an occupancy grid (:func:`theta_run`: basic Theta*), one call per batch: with ``opts & BEGIN``
    the search is set up in ``buf`` first (:func:`grid_begin`; ``opts & FILL``: its padded grid written
    too, else ``buf`` holds it from an earlier search on ``occ``); then at most ``budget`` nodes are
    expanded (Theta*'s line-of-sight tests count too, one node per 16 cells of their length) and the state
    returned, :data:`RUNNING` (call again without BEGIN), :data:`FOUND` or :data:`EXHAUSTED`; a finished
    search's path goes into the buffer (:func:`grid_trace`), so that a search that ends in its first batch
    is one call returning an int. Every call continues exactly where
    the last stopped, so the expansions are those of one uninterrupted search. ``order`` (int32, empty
    or one entry a cell) receives each expanded cell ``r * W + c`` in expansion order.

    Nodes are cells; a cell's successors are its 8 neighbours joined to it by a free segment under the
    rule ``opts & STRICT`` (closed squares / no corner cutting; else touch): a straight step needs the
    neighbour free, a diagonal one under ``strict`` also the two cells beside it (exactly what
    :func:`~bcaco.geometry.segment_free_kernel` decides for a one-cell segment, inlined here). A* relaxes
    ``g(u) + cost(u, v)`` with the octile heuristic. Theta* first tries ``parent(u)``: if the segment
    ``parent(u) → v`` is free, ``v`` is offered ``g(parent(u)) + |parent(u) v|`` via ``parent(u)``, else
    the plain edge via ``u``; its heuristic is the Euclidean distance. Closed nodes are never reopened
    (both heuristics are consistent).

    The search runs on the :func:`padded` grid (node ``(r + 1)·(W + 2) + c + 1``), which only renames
    the nodes: neighbours are offered in the same order, so ties break exactly as on the grid.
    """
    s, flat = grid_state(occ, buf, (opts & BEGIN) != 0, (opts & FILL) != 0, start, goal, False)
    state = astar_batch(occ, flat, field, marks, s, goal, opts & STRICT, budget, order)
    if state != RUNNING:
        grid_trace(s, buf, occ.shape[1], start, goal)
    return state


@njit(cache=True, nogil=True)
def theta_run(occ, buf, start, goal, opts, budget, order, field, marks):
    """:func:`astar_run` for Theta* (a kernel of its own, compiled only when a run uses it)."""
    s, flat = grid_state(occ, buf, (opts & BEGIN) != 0, (opts & FILL) != 0, start, goal, True)
    state = theta_batch(occ, flat, field, marks, s, goal, opts & STRICT, budget, order)
    if state != RUNNING:
        grid_trace(s, buf, occ.shape[1], start, goal)
    return state


@njit(cache=True, nogil=True)
def astar_plain(occ, buf, start, goal, opts, budget):
    """:func:`astar_run` without graded costs, landmarks or a recorded order (three arrays fewer to pass:
    numba's dispatch of a call costs about a tenth of a microsecond an argument). Returns ``(state, path
    nodes, expanded, path length)`` (:func:`plain_head`), which Python would read from the header one
    numpy scalar at a time. It passes the read-only placeholders (:data:`NO_FIELD`, :data:`NO_MARKS`), as
    Python's calls do, so that :func:`astar_run` has one compilation for both."""
    order = np.empty(0, np.int32)
    return plain_head(buf, astar_run(occ, buf, start, goal, opts, budget, order, NO_FIELD, NO_MARKS))


@njit(cache=True, nogil=True)
def theta_plain(occ, buf, start, goal, opts, budget):
    """:func:`astar_plain` for Theta*."""
    order = np.empty(0, np.int32)
    return plain_head(buf, theta_run(occ, buf, start, goal, opts, budget, order, NO_FIELD, NO_MARKS))


@njit(cache=True, nogil=True, inline="always")
def plain_head(buf, state):
    """``(state, meta[PATH_NODES], meta[2], the PATH_LENGTH entry)`` of the grid search in ``buf``: the
    state a batch returned, the nodes of the path :func:`grid_trace` wrote (0 while the search runs or
    without a path), the nodes expanded and the path's length."""
    meta = buf[: 8 * META].view(np.int64)
    return state, meta[PATH_NODES], meta[2], buf[: 8 * META].view(np.float64)[PATH_LENGTH]


def path_view(buf: np.ndarray, n: int) -> np.ndarray:
    """Where :func:`grid_trace` writes the path of a grid search over ``n`` padded cells in ``buf``: int64
    ``[2 n]``, the path's ``k = meta[PATH_NODES]`` rows and then its ``k`` columns (in the heap's slots,
    which a finished search no longer reads)."""
    return buf[8 * META : 8 * META + 16 * n].view(np.int64)


@njit(cache=True, nogil=True, inline="always")
def grid_trace(s, buf, w, start, goal):
    """Write the path of the finished grid search ``s`` (:func:`search_of` ``buf``) into ``buf`` (see
    :func:`path_view`): its cells' rows and columns, their number in ``meta[PATH_NODES]`` (0 when it
    found none) and its length (:func:`rc_length`; inf without a path) in the header's float64 entry
    ``PATH_LENGTH``. Inlined into :func:`astar_run` and :func:`theta_run` (a call passes the search's
    ten arrays: some tenths of a microsecond of a small search)."""
    meta = s.meta
    lengths = buf[: 8 * META].view(np.float64)
    if meta[3] != FOUND:
        meta[PATH_NODES] = 0
        lengths[PATH_LENGTH] = np.inf
        return
    n = meta[5]
    ww = w + 2
    src = (start // w + 1) * ww + start % w + 1
    dst = (goal // w + 1) * ww + goal % w + 1
    parent = s.parent
    k = 1
    v = dst
    while v != src:
        v = parent[v]
        k += 1
    out = buf[8 * META : 8 * META + 16 * n].view(np.int64)
    v = dst
    for i in range(k - 1, -1, -1):
        out[i] = v // ww - 1
        out[k + i] = v % ww - 1
        v = parent[v]
    meta[PATH_NODES] = k
    lengths[PATH_LENGTH] = rc_length(out[:k], out[k : 2 * k])


@njit(cache=True, nogil=True)
def landmark_table(occ, strict, field, first, k):
    """``(marks, cells)``: the A* move-graph distances (float64 (H·W, ``k``), inf where unreached) of ``k``
    landmarks to every cell, and the landmarks' cells, chosen farthest-first: a Dijkstra from cell
    ``first`` picks the cell farthest from it as landmark 0, then each next landmark is the reached cell
    farthest from all landmarks so far (ties: the lowest cell). Steps cost as in A* (``field``: with
    graded costs), so ``|d_L(goal) − d_L(v)|`` bounds v's distance to the goal from below (triangle
    inequality; Goldberg & Harrelson's ALT) and is consistent.
    """
    h, w = occ.shape
    ww = w + 2
    buf = np.empty(grid_search_bytes((h + 2) * ww), np.uint8)
    order = np.empty(0, np.int32)
    marks = np.empty((h * w, k), np.float64)
    cells = np.empty(k, np.int64)
    near = np.empty(h * w, np.float64)  # distance to the nearest landmark so far
    none = np.empty(0, np.int32)
    indptr = np.empty(0, np.int64)
    source = first
    for j in range(-1, k):
        grid_begin(occ, buf, source, source, False)
        s = search_of(buf)
        flat, big = grid_of(buf), np.iinfo(np.int64).max
        best_first(DIJKSTRA, occ, flat, none, none, indptr, none, field, NO_MARKS, s, -1, strict, big, order)
        far, far_d = source, -1.0
        for cell in range(h * w):
            node = (cell // w + 1) * ww + cell % w + 1
            d = s.g[node] if s.flag[node] == CLOSED else np.inf
            if j >= 0:
                marks[cell, j] = d
            near[cell] = d if j <= 0 else min(near[cell], d)
            if near[cell] < np.inf and near[cell] > far_d:
                far, far_d = cell, near[cell]
        if j >= 0:
            cells[j] = source
        source = far
    return marks, cells
