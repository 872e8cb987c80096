"""Corner mode's exact search: A* with the Euclidean heuristic over the sparse visibility graph of the
obstacles' corners (:mod:`bcaco.geometry.visibility`) and the two end points, in numba.

Nodes ``0 .. V−1`` are the graph's corners, ``V`` the start and ``V + 1`` the goal. The start's edges are
the corners it sees (taut at the corner's end), and the goal is reached from every corner that sees it
(``goal_d[u]``, its distance; ``inf`` elsewhere) and from the start when they see each other. Edge lengths
are Euclidean and the heuristic ``|u − goal|`` is consistent, so the goal's first expansion ends an optimal
search. The heap holds ``(f, g, order)`` entries with lazy deletion; ties go to the larger ``g``, then to the
earlier offer, so the search is deterministic. It is resumable: each call expands at most ``budget``
nodes and leaves its state in the arrays for the next.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._search import _before, _push

#: Nodes expanded per call of :func:`svg_expand` between two looks at the termination condition.
SVG_SEARCH_BATCH = 2**14


@njit(cache=True, nogil=True)
def _pop(hf, hg, hq, hv, size):
    """Remove the top entry (the caller read it); returns the new size."""
    size -= 1
    if size == 0:
        return 0
    f, g, q, v = hf[size], hg[size], hq[size], hv[size]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        d = c + 1
        if d < size and _before(hf[d], hg[d], hq[d], hf[c], hg[c], hq[c]):
            c = d
        if not _before(hf[c], hg[c], hq[c], f, g, q):
            break
        hf[i], hg[i], hq[i], hv[i] = hf[c], hg[c], hq[c], hv[c]
        i = c
    hf[i], hg[i], hq[i], hv[i] = f, g, q, v
    return size


class SearchState:
    """The arrays of one search (allocated per run, never kept)."""

    def __init__(self, n_nodes: int, heap_cap: int) -> None:
        self.g = np.full(n_nodes, np.inf)
        self.parent = np.full(n_nodes, -1, dtype=np.int64)
        self.closed = np.zeros(n_nodes, dtype=np.bool_)
        self.hf = np.empty(heap_cap)
        self.hg = np.empty(heap_cap)
        self.hq = np.empty(heap_cap, dtype=np.int64)
        self.hv = np.empty(heap_cap, dtype=np.int64)
        self.meta = np.zeros(4, dtype=np.int64)  # heap size, offers, expansions, state


#: ``meta[3]``: still searching, the goal expanded, or the open list empty.
RUNNING, FOUND, EXHAUSTED = 0, 1, 2


@njit(cache=True, nogil=True)
def svg_begin(px, py, start_idx, start_d, g, parent, hf, hg, hq, hv, meta, gx, gy):
    """Open the search at the start (node ``V``): its lattice and float coordinates are ``px[V], py[V]``;
    ``start_idx``/``start_d`` are its edges."""
    v = px.shape[0] - 2
    g[v] = 0.0
    h = math.hypot(px[v] - gx, py[v] - gy)
    meta[0] = _push(hf, hg, hq, hv, 0, h, 0.0, 0, v)
    meta[1] = 1


@njit(cache=True, nogil=True)
def svg_expand(px, py, indptr, indices, dist, start_idx, start_d, goal_d, direct, g, parent, closed,
               hf, hg, hq, hv, meta, budget, order):  # fmt: skip
    """Expand up to ``budget`` nodes (see the module docstring); returns the state (``meta[3]``).

    ``px, py`` (float64, ``V + 2``) are the nodes' coordinates; ``direct`` is the start-to-goal length
    (inf when they do not see each other). ``order`` (int32, empty or one entry a node) receives each
    expanded node in expansion order."""
    nv = px.shape[0] - 2
    s = nv
    t = nv + 1
    gx, gy = px[t], py[t]
    size, count, expanded = meta[0], meta[1], meta[2]
    done = 0
    state = EXHAUSTED
    cap = hv.shape[0]
    record = order.shape[0] > 0
    while size > 0:
        if done >= budget:
            state = RUNNING
            break
        u = hv[0]
        gu_entry = hg[0]
        size = _pop(hf, hg, hq, hv, size)
        if closed[u] or gu_entry != g[u]:
            continue
        closed[u] = True
        if record:
            order[expanded] = u
        expanded += 1
        done += 1
        if u == t:
            state = FOUND
            break
        gu = g[u]
        if u == s:
            k0, k1 = 0, start_idx.shape[0]
        else:
            k0, k1 = indptr[u], indptr[u + 1]
        for k in range(k0, k1 + 1):
            if k < k1:
                v = start_idx[k] if u == s else indices[k]
                d = start_d[k] if u == s else dist[k]
            else:  # the goal, last
                v = t
                d = direct if u == s else goal_d[u]
                if not d < np.inf:
                    continue
            if closed[v]:
                continue
            gv = gu + d
            if gv >= g[v]:
                continue
            g[v] = gv
            parent[v] = u
            if size == cap:  # heap full: drop the stale entries
                j = 0
                for i in range(size):
                    w = hv[i]
                    if not closed[w] and hg[i] == g[w]:
                        hf[j], hg[j], hq[j], hv[j] = hf[i], hg[i], hq[i], hv[i]
                        j += 1
                size = 0
                for i in range(j):  # rebuild the heap
                    size = _push(hf, hg, hq, hv, size, hf[i], hg[i], hq[i], hv[i])
            f = gv + math.hypot(px[v] - gx, py[v] - gy)
            size = _push(hf, hg, hq, hv, size, f, gv, count, v)
            count += 1
    meta[0], meta[1], meta[2], meta[3] = size, count, expanded, state
    return state


@njit(cache=True, nogil=True)
def svg_path(parent, t):
    """The nodes from the start to node ``t`` (empty when ``t`` was not reached)."""
    n = 0
    v = t
    while v >= 0:
        n += 1
        v = parent[v]
    out = np.empty(n, dtype=np.int64)
    v = t
    for i in range(n - 1, -1, -1):
        out[i] = v
        v = parent[v]
    if out.shape[0] == 1:
        return np.empty(0, dtype=np.int64)
    return out
