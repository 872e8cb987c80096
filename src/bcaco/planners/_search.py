"""Shared numba machinery of the deterministic reference planners ("astar", "theta-star", "exact").

Best-first search over flat arrays: nodes are ``int32`` indices (``r * W + c`` on a grid, CSR node ids
on a graph), costs are ``float64``. The open list is an indexed binary heap: each open node is in it once,
and a better path to an open node re-keys it in place. Ties are broken deterministically: smaller ``f``,
then larger ``g`` (deeper first), then earlier offer (a per-search counter). Every key is distinct (the
counter is), so the expansion order is fixed by the keys alone, whatever the heap's shape. One loop,
:func:`best_first`, serves A*, Theta* and the graph search, and the lattice searches of :mod:`._lattice`
share its heap steps. Search state lives in one byte buffer (the :class:`Search` tuple of views into
it); a grid search's buffer is kept per map between runs (:mod:`.search`), and each search on it stamps
its flags with a new epoch, so the last search's marks read as new nodes without a pass over the map.

The grid searches' own kernels (their buffer kept per map, A* and Theta* one kernel per mode, the
landmark table) are in :mod:`._grid`, the corner lattice's in :mod:`._lattice`; numba's cache is keyed on
all of bcaco's sources (:mod:`bcaco._jit_cache`), so a change here recompiles them too.

Their Python side (the batch loop under the run's termination condition, the memory check, the result) is
:mod:`.search`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..geometry.cost import path_cost_kernel, segment_cost_kernel, segment_free_cost_kernel
from ..geometry.segment import segment_free_kernel

NEW = 0
OPEN = 1
CLOSED = 2
#: A grid search's flag of an obstacle cell (the padded grid's frame included): above every stamp, so one
#: test ``flag[v] >= closed`` rejects a closed node and an obstacle (see :func:`._grid.grid_begin`).
BLOCKED = 255
SQRT2 = math.sqrt(2.0)
#: Node ids are int32.
MAX_NODES = 2**31 - 1

#: Bytes of search state per node: a heap slot (f, g float64, offer counter int64, node int32), its heap
#: position (int32), g (float64), parent and diagonal steps (int32 each), flag (uint8); a grid search also
#: keeps the padded occupancy (1 byte a cell).
NODE_BYTES = (8 + 8 + 8 + 4) + 4 + 8 + 4 + 4 + 1
BYTES_PER_NODE = NODE_BYTES + 1


class Search(NamedTuple):
    """The arrays of one best-first search over ``n`` nodes (node arrays valid where ``flag != NEW``):
    views into one byte buffer (:func:`alloc_search`), so that Python hands a search to the kernels and
    back as one array (numba boxes every array it returns, at some microseconds each).

    The open list is an indexed binary heap: each open node is in it once, at slot ``pos[v]``, and a better
    offer to an open node re-keys it in place. So the heap never holds more than ``n`` entries, and every
    entry it hands out is live. Each slot holds a copy of its key, so comparisons read the heap only.
    """

    hf: np.ndarray  # float64[n], each heap entry's f = g + h; slot 0 is the next to expand
    hg: np.ndarray  # float64[n], its g (tie-break: larger first)
    hq: np.ndarray  # int64[n], the counter value of the offer that set it (last tie-break: earlier first)
    hv: np.ndarray  # int32[n], its node
    pos: np.ndarray  # int32[n], an open node's slot in the heap
    g: np.ndarray  # float64[n], cost of the best path found so far
    parent: np.ndarray  # int32[n], predecessor on that path (the start is its own parent)
    #: int32[n], the diagonal steps of that path, in the searches whose costs are exact (see
    #: :func:`best_first`): there ``g = a + nd·sqrt 2`` with ``a`` the straight steps
    nd: np.ndarray
    #: uint8[n]: OPEN is ``epoch + 1``, CLOSED ``epoch + 2`` (``epoch = meta[EPOCH]``, 0 unless a kept
    #: grid buffer's search stamped a later one: :func:`._grid.grid_begin`), any other value NEW; a grid
    #: search's obstacles are :data:`BLOCKED`
    flag: np.ndarray
    #: int64[META]: heap entries, offer counter, nodes expanded, RUNNING / FOUND / EXHAUSTED, the nodes
    #: of the path :func:`._grid.grid_trace` wrote, n, the epoch of the flags, the bytes of the padded grid at
    #: the buffer's end (0 for a graph search), and (as float64) that path's length
    meta: np.ndarray


#: int64 entries of a search buffer's header (:attr:`Search.meta`).
META = 16
#: Entries of the header: the path's nodes (:func:`._grid.grid_trace`), the flags' epoch, the path's length.
PATH_NODES = 4
EPOCH = 6
PATH_LENGTH = 8


def search_bytes(n: int, pad: int = 0) -> int:
    """Bytes of the buffer of a search over ``n`` nodes and a padded grid of ``pad`` cells."""
    return 8 * META + NODE_BYTES * n + pad


@njit(cache=True, nogil=True, inline="always")
def grid_search_bytes(n):
    """:func:`search_bytes` ``(n, n)`` inside a kernel: the buffer of a grid search over ``n`` padded
    cells, for kernels that allocate their own (:func:`._grid.landmark_table`)."""
    return 8 * META + NODE_BYTES * n + n


def alloc_search(n: int, pad: int = 0) -> np.ndarray:
    """An uninitialised search buffer (see :func:`init_search`); only the pages a search touches are
    ever written, so a large map's buffer costs what the search explores."""
    return np.empty(search_bytes(n, pad), np.uint8)


def search_meta(buf: np.ndarray) -> np.ndarray:
    """The header of a search buffer (:attr:`Search.meta`) as int64, for Python."""
    return buf[: 8 * META].view(np.int64)


@njit(cache=True, nogil=True, inline="always")
def search_of(buf):
    """The :class:`Search` whose arrays are views of ``buf`` (initialised by :func:`init_search`): the
    8-byte arrays (hf, hg, hq, g) and the 4-byte ones (hv, pos, parent, nd) are each slices of one view
    (a view costs some tens of nanoseconds, a slice next to nothing, and every kernel call makes these)."""
    meta = buf[: 8 * META].view(np.int64)
    n = meta[5]
    o = 8 * META
    wide = buf[o : o + 32 * n]
    f8 = wide.view(np.float64)
    hq = wide.view(np.int64)[2 * n : 3 * n]
    o += 32 * n
    i4 = buf[o : o + 16 * n].view(np.int32)
    o += 16 * n
    return Search(
        f8[:n], f8[n : 2 * n], hq, i4[:n], i4[n : 2 * n], f8[3 * n : 4 * n], i4[2 * n : 3 * n],
        i4[3 * n : 4 * n], buf[o : o + n], meta,
    )  # fmt: skip


@njit(cache=True, nogil=True, inline="always")
def grid_of(buf):
    """The padded occupancy grid kept at the end of a grid search's buffer (bool view)."""
    pad = buf[: 8 * META].view(np.int64)[7]
    return buf[buf.shape[0] - pad :].view(np.bool_)


@njit(cache=True, nogil=True)
def init_search(buf, n, pad):
    """Set up ``buf`` for a search over ``n`` nodes (and ``pad`` grid bytes): counters zero, every node
    NEW. Returns its :class:`Search`."""
    meta = buf[: 8 * META].view(np.int64)
    meta[:] = 0
    meta[5], meta[7] = n, pad
    s = search_of(buf)
    s.flag[:] = NEW
    return s


#: A resumable search's state (``meta[3]``): not finished, goal expanded, open list empty (no path).
RUNNING = 0
FOUND = 1
EXHAUSTED = 2
#: Expansions per call of :func:`._grid.astar_run` / :func:`._grid.theta_run` between the time-limit and
#: interrupt checks: one batch covers every map up to ~250x250, a batch of a large map takes a few
#: milliseconds.
GRID_BATCH = 2**16
#: (The "exact" planner's batch, ``GRAPH_BATCH``, is in :mod:`.exact`.)


@njit(cache=True, nogil=True, inline="always")
def _before(f0, g0, q0, f1, g1, q1):
    """True iff key 0 is expanded before key 1: smaller f, then larger g, then earlier offer."""
    return f0 < f1 or (f0 == f1 and (g0 > g1 or (g0 == g1 and q0 < q1)))


@njit(cache=True, nogil=True, inline="always")
def _push(hf, hg, hq, hv, size, f, g, q, v):
    """Add entry ``(f, g, q)`` of node ``v`` to a heap of entries that carry their keys (``size``
    entries, room for one more; the visibility-graph search's, :mod:`._svg_search`); returns the new
    size."""
    i = size
    while i > 0:
        p = (i - 1) >> 1
        if not _before(f, g, q, hf[p], hg[p], hq[p]):
            break
        hf[i], hg[i], hq[i], hv[i] = hf[p], hg[p], hq[p], hv[p]
        i = p
    hf[i], hg[i], hq[i], hv[i] = f, g, q, v
    return size + 1


@njit(cache=True, nogil=True)
def _sift_down(hf, hg, hq, hv, pos, size, i):
    """Move the entry in slot ``i`` of the indexed heap of ``size`` entries towards the leaves until it
    comes before its children (for the rare re-key that rounding made no better: the searches' own loops
    have the heap steps written out, see :func:`best_first`)."""
    v, f, g, q = hv[i], hf[i], hg[i], hq[i]
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        if c + 1 < size and _before(hf[c + 1], hg[c + 1], hq[c + 1], hf[c], hg[c], hq[c]):
            c += 1
        if not _before(hf[c], hg[c], hq[c], f, g, q):
            break
        x = hv[c]
        hf[i], hg[i], hq[i], hv[i] = hf[c], hg[c], hq[c], x
        pos[x] = i
        i = c
    hf[i], hg[i], hq[i], hv[i] = f, g, q, v
    pos[v] = i


@njit(cache=True, nogil=True)
def open_start(s, v, h):
    """Open node ``v`` as the search's start (cost 0, its own parent, heuristic ``h``)."""
    s.hf[0], s.hg[0], s.hq[0], s.hv[0] = h, 0.0, 0, v
    s.g[v] = 0.0
    s.pos[v] = 0
    s.parent[v] = v
    s.nd[v] = 0
    s.flag[v] = OPEN
    s.meta[0] = 1
    s.meta[1] = 1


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
def fill_padded(occ, out):
    """Write ``occ`` into ``out`` as a flat ``(H + 2) × (W + 2)`` array with a frame of obstacles, so that
    a search needs no bounds checks (cell ``(r, c)`` is entry ``(r + 1)·(W + 2) + c + 1``)."""
    h, w = occ.shape
    ww = w + 2
    out[:ww] = True
    out[(h + 1) * ww :] = True
    for r in range(h):
        base = (r + 1) * ww
        out[base] = True
        out[base + w + 1] = True
        for c in range(w):
            out[base + 1 + c] = occ[r, c]


@njit(cache=True, nogil=True)
def padded(occ):
    """:func:`fill_padded` into a new array."""
    h, w = occ.shape
    out = np.empty((h + 2) * (w + 2), dtype=np.bool_)
    fill_padded(occ, out)
    return out


#: :func:`best_first`'s neighbourhoods: A* and Theta* on the grid, A* over a CSR graph.
ASTAR = 0
THETA = 1
GRAPH = 2
#: Dijkstra over the grid's A* moves from one cell to every cell it reaches (no goal, no heuristic): the
#: distances of a landmark (:func:`._grid.landmark_table`).
DIJKSTRA = 3
#: The ``field`` argument of a cost-blind search (no graded costs). Read-only, like every cost field
#: (:func:`bcaco.geometry.base.cost_field`): the kernels take it with the same array type, one compilation.
NO_FIELD = np.empty((0, 0), np.float64)
NO_FIELD.setflags(write=False)
#: A landmark bound replaces the heuristic only when it is larger by more than this relative amount: where
#: the two are the same distance (open ground), the landmarks' sums differ from the octile formula by
#: rounding only, and the exact step-count ``f`` of cost-blind A* (equal paths, equal keys) is kept.
LANDMARK_RTOL = 1e-12
#: The ``marks`` argument of a search without landmarks (see :func:`best_first`); read-only, like a kept
#: landmark table (:func:`.landmarks.landmark_marks`).
NO_MARKS = np.empty((0, 0), np.float64)
NO_MARKS.setflags(write=False)
#: The ``order`` argument of a search that records no expansion order (an empty one).
NO_ORDER = np.empty(0, np.int32)
#: Theta*'s landmark bounds without graded costs are scaled by this (cos 22.5°): they are distances of
#: the 8-neighbour graph, which an any-angle path undercuts by at most that factor without costs. With
#: costs no such factor exists, and Theta* takes them unscaled, as estimates (see :mod:`.landmarks`).
THETA_MARK_SCALE = 1.0 / 1.0823922002923940
#: The 8 grid neighbours in the order they are offered (row-major around the cell).
DR = (-1, -1, -1, 0, 0, 1, 1, 1)
DC = (-1, 0, 1, -1, 1, -1, 0, 1)


@njit(cache=True, nogil=True, inline="always")
def best_first(mode, occ, flat, rows, cols, indptr, indices, field, marks, s, goal, strict, budget, order):
    """The one best-first loop of every search: pop the best open node, close it, offer its neighbours
    (see :func:`._grid.astar_run` for ``ASTAR`` / ``THETA`` on the :func:`padded` grid ``flat``, and
    :func:`graph_expand` for ``GRAPH`` over ``rows, cols, indptr, indices``), until ``goal`` is expanded,
    the open list is empty or ``budget`` is spent; returns the state and leaves the search resumable.

    ``field`` (float64 (H, W), or empty: cost-blind) is the graded-cost multiplier ``1 + w·cost``:
    an edge then costs :func:`~bcaco.geometry.cost.segment_cost_kernel` along its segment instead of its
    length, integrated only when its length alone could still improve its target; Theta* offers both the
    shortcut via ``parent(u)`` and the edge via ``u`` (with costs the straight line need not be cheaper).
    The heuristics stay admissible and consistent: a segment costs at least its length. Each integral
    counts one unit of ``budget`` per 16 cells.

    ``marks`` (float64 (H·W, K), or empty) are the distances of K landmarks to every cell on the A* move
    graph (:func:`._grid.landmark_table`): the heuristic of a grid search becomes the larger of its own
    and the landmark bound ``max_k |marks[goal, k] − marks[v, k]|`` (ALT; for cost-blind Theta* scaled
    by :data:`THETA_MARK_SCALE`), computed only when ``v`` is offered a better path.

    Cost-blind A* and Dijkstra (``exact``) form every ``g`` and ``f`` from their step counts, as
    ``a + b·sqrt 2`` with ``a`` straight and ``b`` diagonal steps (:attr:`Search.nd` keeps ``b``): two
    paths of one length get the same float whatever the order of their steps, so equal ``f`` tie exactly
    and fall to the larger ``g`` (summed step by step, rounding breaks such ties at random, and an equally
    long path can look better by an ulp and move a node in the heap for nothing).
    Distinct lengths ``a + b·sqrt 2`` differ by far more than an ulp on any map, so the order of distinct
    keys is the true one.

    Inlined into each caller, which passes ``mode`` as a constant (:func:`._grid.astar_batch`,
    :func:`._grid.theta_batch`, :func:`graph_expand`, :func:`._grid.landmark_table`): the compiler then
    drops the other modes' branches and knows the grid's 8 neighbours, a fifth to a quarter of a grid
    search's time.
    """
    hf, hg, hq, hv, pos, gs, parent, nd, flag, meta = s
    size, count, expanded = meta[0], meta[1], meta[2]
    opened = meta[EPOCH] + 1  # this search's OPEN and CLOSED stamps (see Search.flag)
    closed = opened + 1
    grid = mode != GRAPH
    if grid:
        h, w = occ.shape
        ww = w + 2
        gr, gc = goal // w, goal % w
        dst = (gr + 1) * ww + gc + 1
    else:
        w = ww = 1
        gr, gc = rows[goal], cols[goal]
        dst = goal
    record = order.shape[0] > 0
    costs = field.shape[0] > 0
    exact = (mode == ASTAR or mode == DIJKSTRA) and not costs
    alt = marks.shape[0] > 0 and grid
    nk = marks.shape[1]
    mark_scale = THETA_MARK_SCALE if mode == THETA and not costs else 1.0
    goal_marks = marks[goal] if alt else np.empty(0)
    done = 0
    state = EXHAUSTED
    gp = fu = fp = fv = au = av = 0.0
    bu = bv = dr = dc = lo = 0
    while size > 0:
        if done >= budget:
            state = RUNNING
            break
        # pop the first node (the heap steps are written out: see the docstring)
        u = hv[0]
        size -= 1
        if size > 0:
            x, fx, gx, qx = hv[size], hf[size], hg[size], hq[size]
            i = 0
            while True:
                c = 2 * i + 1
                if c >= size:
                    break
                if c + 1 < size and _before(hf[c + 1], hg[c + 1], hq[c + 1], hf[c], hg[c], hq[c]):
                    c += 1
                if not _before(hf[c], hg[c], hq[c], fx, gx, qx):
                    break
                y = hv[c]
                hf[i], hg[i], hq[i], hv[i] = hf[c], hg[c], hq[c], y
                pos[y] = i
                i = c
            hf[i], hg[i], hq[i], hv[i] = fx, gx, qx, x
            pos[x] = i
        flag[u] = closed
        if grid:
            ur, uc = u // ww - 1, u % ww - 1
            cell = ur * w + uc
        else:
            ur, uc = rows[u], cols[u]
            cell = u
        if record:
            order[expanded] = cell
        expanded += 1
        if u == dst:
            state = FOUND
            break
        gu = gs[u]
        pu = parent[u]
        if grid:
            pr, pc = pu // ww - 1, pu % ww - 1
            k0, k1 = 0, 8
            done += 1
            gp = gs[pu]  # (per expansion: the compiler cannot know the stores to gs leave these alone)
            if costs:
                fu, fp = field[ur, uc], field[pr, pc]
            if exact:  # u's straight steps (gu is formed from the two counts, so this is exact)
                bu = nd[u]
                au = math.floor(gu - bu * SQRT2 + 0.5)
        else:
            pr, pc = ur, uc
            k0, k1 = indptr[u], indptr[u + 1]
            done += 1 + k1 - k0
        for k in range(k0, k1):
            if grid:
                dr, dc = DR[k], DC[k]
                v = u + dr * ww + dc
                if flag[v] >= closed:  # closed, or an obstacle (BLOCKED)
                    continue
                diagonal = dr != 0 and dc != 0
                if diagonal and strict and (flat[u + dc] or flat[u + dr * ww]):
                    continue
                vr, vc = ur + dr, uc + dc
                par = u
                step = SQRT2 if diagonal else 1.0
                if costs:  # half the step in each cell (a diagonal touches the side cells at a point):
                    # segment_cost_kernel's sum, in its order
                    fv = field[vr, vc]
                    step = (0.5 * fu + 0.5 * fv) * step
                gv = gu + step
                if exact:
                    av, bv = (au, bu + 1) if diagonal else (au + 1.0, bu)
                    gv = av + bv * SQRT2
                if mode == THETA:
                    if pu != u and not (flag[v] == opened and parent[v] == pu):  # (the shortcut is v's path
                        # already: it cannot improve v, and the edge via u is offered below)
                        # a line of sight costs about an expansion per 16 cells it crosses
                        span = max(abs(vr - pr), abs(vc - pc))
                        length = euclid(pr, pc, vr, vc)
                        g2 = gp + length  # the shortcut's cost without costs; with them a lower bound,
                        if costs:  # raised by its pieces in its end cells (each ½·length/span long)
                            g2 += (0.5 - 1e-9) * length / span * (fp + fv - 2.0)
                        if flag[v] == opened and gs[v] <= g2 and gs[v] <= gv:
                            continue  # neither offer could improve v: no line of sight to test
                        done += span >> 4
                        if costs:  # free and cheaper than the edge and v's cost, in one traversal
                            bound = gs[v] if flag[v] == opened and gs[v] < gv else gv
                            if g2 < bound:
                                g2 = segment_free_cost_kernel(occ, field, pr, pc, vr, vc, strict, gp, bound)
                                if g2 < bound:  # (inf: blocked, or not cheaper)
                                    par = pu
                                    gv = g2
                        elif segment_free_kernel(occ, pr, pc, vr, vc, strict):
                            par = pu
                            gv = g2
            else:
                v = indices[k]
                if flag[v] >= closed:
                    continue
                vr, vc = rows[v], cols[v]
                par = u
                gv = gu + euclid(ur, uc, vr, vc)
                if costs and not (flag[v] == opened and gv >= gs[v]):  # integrate only a possible gain
                    done += max(abs(vr - ur), abs(vc - uc)) >> 4
                    gv = gu + segment_cost_kernel(field, ur, uc, vr, vc)
            # offer v the cost gv via par if it improves v (a closed node never gets an offer)
            if flag[v] == opened and gv >= gs[v]:
                continue
            if mode == ASTAR:
                dr, dc = abs(vr - gr), abs(vc - gc)
                lo = min(dr, dc)
                hh = (dr + dc) + (SQRT2 - 2.0) * lo  # octile()
            elif mode == DIJKSTRA:
                hh = 0.0
            else:
                hh = euclid(vr, vc, gr, gc)
            f = gv + hh
            if exact and mode == ASTAR:  # f from its step counts: equal f are equal floats
                f = (av + (dr + dc - 2 * lo)) + (bv + lo) * SQRT2
            if alt:  # the landmark bound (a NaN, from a landmark in another component, never wins)
                row = vr * w + vc
                lbmax = hh
                for j in range(nk):
                    lb = mark_scale * abs(goal_marks[j] - marks[row, j])
                    if lb > lbmax:
                        lbmax = lb
                if lbmax > hh * (1.0 + LANDMARK_RTOL):  # (above hh by rounding only: the exact f stays)
                    f = gv + lbmax
            parent[v] = par
            nd[v] = bv
            gs[v] = gv
            if flag[v] == opened:  # re-key in place: up (down if only rounding made the key no better)
                i = j = pos[v]
            else:
                flag[v] = opened
                i = j = size
                size += 1
            while i > 0:
                p = (i - 1) >> 1
                if not _before(f, gv, count, hf[p], hg[p], hq[p]):
                    break
                y = hv[p]
                hf[i], hg[i], hq[i], hv[i] = hf[p], hg[p], hq[p], y
                pos[y] = i
                i = p
            hf[i], hg[i], hq[i], hv[i] = f, gv, count, v
            pos[v] = i
            if i == j and j < size - 1:
                _sift_down(hf, hg, hq, hv, pos, size, i)
            count += 1
    meta[0], meta[1], meta[2], meta[3] = size, count, expanded, state
    return state


def graph_buffer(n: int) -> np.ndarray:
    """The search buffer of an A* search over a graph of ``n`` nodes (see :func:`graph_begin`)."""
    return alloc_search(n)


@njit(cache=True, nogil=True)
def graph_begin(rows, cols, buf, start, goal):
    """Set up in ``buf`` (:func:`graph_buffer`) an A* search over a CSR graph of cells from node
    ``start`` (see :func:`graph_expand`)."""
    n = rows.shape[0]
    s = init_search(buf, n, 0)
    open_start(s, start, euclid(rows[start], cols[start], rows[goal], cols[goal]))


@njit(cache=True, nogil=True)
def graph_expand(rows, cols, indptr, indices, buf, goal, budget, order, field):
    """A* over a CSR graph of cells, edge cost and heuristic the Euclidean distance between centres,
    resumable like :func:`._grid.astar_run`: scans at most about ``budget`` edges (whole nodes) per call.

    ``rows[i], cols[i]`` is node ``i``'s cell, its neighbours ``indices[indptr[i]:indptr[i + 1]]``;
    ``order`` (empty or one entry a node) receives the expanded nodes.
    """
    occ = np.empty((0, 0), np.bool_)
    s = search_of(buf)
    return best_first(
        GRAPH, occ, occ.ravel(), rows, cols, indptr, indices, field, NO_MARKS, s, goal, 0, budget, order
    )


@njit(cache=True, nogil=True)
def graph_nodes(buf, start, goal):
    """The nodes of a finished graph search's path from ``start`` to ``goal`` (empty when none)."""
    s = search_of(buf)
    if s.meta[3] != FOUND:
        return np.empty(0, np.int32)
    return trace(s.parent, start, goal)


@njit(cache=True, nogil=True)
def graph_search(rows, cols, indptr, indices, start, goal):
    """:func:`graph_expand` in one call: ``(rows, cols, length, expanded)`` of the path (see
    :func:`path_rc`); the path is empty when the goal is unreachable."""
    n = rows.shape[0]
    buf = np.empty(8 * META + NODE_BYTES * n, np.uint8)
    graph_begin(rows, cols, buf, start, goal)
    graph_expand(
        rows, cols, indptr, indices, buf, goal, np.iinfo(np.int64).max, np.empty(0, np.int32), NO_FIELD
    )
    nodes = graph_nodes(buf, start, goal)
    expanded = search_of(buf).meta[2]
    if nodes.shape[0] == 0:
        none = np.empty(0, np.int64)
        return none, none, np.inf, expanded
    pr, pc, length = path_rc(nodes, rows, cols)
    return pr, pc, length, expanded


@njit(cache=True, nogil=True)
def path_rc_cost(nodes, rows, cols, field):
    """:func:`path_rc` plus the path's cost: ``(rows, cols, length, cost)``."""
    pr, pc, length = path_rc(nodes, rows, cols)
    return pr, pc, length, path_cost_kernel(field, pr, pc)
