"""Candidate sets of any-angle ants: dense CSR rows, or rows computed lazily per node and cached.

BC-ACO's ``allowed(i)`` (Algorithm 1) is the set of free cells visible from ``i``. On a 30×30 map the
whole visibility graph costs a few milliseconds and a few hundred kilobytes; on a 256×256 city map its
O(N²) pairs do not fit at all. :class:`Candidates` serves both cases through one interface used by the
walk kernels: ``start, length = ensure_row(cs, i)`` gives node ``i``'s row in ``cs.pool_idx`` /
``cs.pool_d`` (neighbour ids and distances, in increasing node order).

* **dense** (:func:`dense_candidates`): every row precomputed from a :class:`~.graph.Graph`;
  ``ensure_row`` is a lookup.
* **lazy** (:func:`lazy_candidates`): a row is computed the first time an ant stands on the node — the
  visible free cells within Chebyshev distance ``radius`` (``radius <= 0``: the whole map) — and cached in
  a pool of bounded size. When the pool is full, rows are still computed (into a scratch area at its end)
  but no longer cached, so memory stays bounded and results stay the same.

Rows list neighbours in the same order as the dense graph (row-major = node order), so the same seed gives
the same walk whichever representation is used.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .graph import Graph
from .segment import segment_free_kernel


class Candidates(NamedTuple):
    """Arrays of a candidate set (a numba-friendly tuple; see the module docstring)."""

    row_start: np.ndarray  # int64[n], offset of node i's row in the pool; -1 = not computed yet
    row_len: np.ndarray  # int32[n], its length
    pool_idx: np.ndarray  # int32[capacity + scratch], neighbour node ids
    pool_d: np.ndarray  # float64[capacity + scratch], distances to them
    fill: np.ndarray  # int64[2], [pool entries used, rows cached]
    occ: np.ndarray  # bool[H, W], the occupancy (lazy rows are computed from it)
    rows: np.ndarray  # int32[n], node cells
    cols: np.ndarray
    node_of: np.ndarray  # int32[H * W], node of a cell or -1
    radius: int  # Chebyshev bound of lazy rows; <= 0 = unbounded
    strict: int  # collision rule code
    capacity: int  # pool entries that may be cached


#: Bytes per pool entry (int32 id + float64 distance).
ENTRY_BYTES = 12


def max_row(n_nodes: int, radius: int | None) -> int:
    """Largest possible row: every other node, or every other cell of a ``radius`` window."""
    if radius is None or radius <= 0:
        return max(int(n_nodes) - 1, 0)
    return min(max(int(n_nodes) - 1, 0), (2 * int(radius) + 1) ** 2 - 1)


@njit(cache=True, nogil=True)
def edge_lengths(indptr, indices, rows, cols):
    """Length of every CSR edge: the distance between the two centres, ``sqrt(dr² + dc²)``."""
    out = np.empty(indices.shape[0], dtype=np.float64)
    for i in range(indptr.shape[0] - 1):
        for e in range(indptr[i], indptr[i + 1]):
            j = indices[e]
            dr = float(rows[i] - rows[j])
            dc = float(cols[i] - cols[j])
            out[e] = math.sqrt(dr * dr + dc * dc)
    return out


def dense_candidates(graph: Graph, occupancy: np.ndarray) -> Candidates:
    """Candidates over a precomputed graph (every row available)."""
    occ = np.ascontiguousarray(np.asarray(occupancy, dtype=bool))
    pool_d = edge_lengths(graph.indptr, graph.indices, graph.rows, graph.cols)
    return Candidates(
        graph.indptr[:-1].astype(np.int64),
        np.diff(graph.indptr).astype(np.int32),
        graph.indices.astype(np.int32, copy=False),
        pool_d,
        np.array([graph.n_edges, graph.n], dtype=np.int64),
        occ,
        graph.rows,
        graph.cols,
        graph.node_of,
        0,
        1 if graph.collision == "strict" else 0,
        graph.n_edges,
    )


def lazy_memory_estimate(n_nodes: int, radius: int | None, cache_bytes: int) -> int:
    """Bytes of a lazy candidate set: the pool (bounded by ``cache_bytes``), scratch and per-node arrays."""
    n = int(n_nodes)
    full = n * max_row(n, radius) * ENTRY_BYTES
    return min(full, int(cache_bytes)) + max_row(n, radius) * ENTRY_BYTES + 12 * n


def lazy_candidates(
    occupancy: np.ndarray, rows: np.ndarray, cols: np.ndarray, node_of: np.ndarray, strict: int,
    radius: int | None, cache_bytes: int,
) -> Candidates:  # fmt: skip
    """An empty lazy candidate set over the given nodes; rows fill in as ants visit nodes."""
    occ = np.ascontiguousarray(np.asarray(occupancy, dtype=bool))
    n = int(rows.shape[0])
    scratch = max_row(n, radius)
    capacity = max(min(n * scratch, int(cache_bytes) // ENTRY_BYTES), 0)
    return Candidates(
        np.full(n, -1, dtype=np.int64),
        np.zeros(n, dtype=np.int32),
        np.empty(capacity + scratch, dtype=np.int32),
        np.empty(capacity + scratch, dtype=np.float64),
        np.zeros(2, dtype=np.int64),
        occ,
        rows,
        cols,
        node_of,
        0 if radius is None else int(radius),
        int(strict),
        int(capacity),
    )


@njit(cache=True, nogil=True)
def ensure_row(cs, i):
    """``(start, length)`` of node ``i``'s row in ``cs.pool_idx`` / ``cs.pool_d``, computing it if needed.

    An uncached row (pool full) lives in the scratch area until the next uncached row is computed.
    """
    s = cs.row_start[i]
    if s >= 0:
        return s, cs.row_len[i]
    occ = cs.occ
    h, w = occ.shape
    scratch = cs.pool_idx.shape[0] - cs.capacity
    base = cs.fill[0]
    cache = base + scratch <= cs.capacity
    if not cache:
        base = cs.capacity
    ri = cs.rows[i]
    ci = cs.cols[i]
    if cs.radius > 0:
        r0, r1 = max(0, ri - cs.radius), min(h, ri + cs.radius + 1)
        c0, c1 = max(0, ci - cs.radius), min(w, ci + cs.radius + 1)
    else:
        r0, r1, c0, c1 = 0, h, 0, w
    k = base
    for r in range(r0, r1):
        for c in range(c0, c1):
            j = cs.node_of[r * w + c]
            if j < 0 or j == i:
                continue
            if segment_free_kernel(occ, ri, ci, r, c, cs.strict):
                cs.pool_idx[k] = j
                dr = float(ri - r)
                dc = float(ci - c)
                cs.pool_d[k] = math.sqrt(dr * dr + dc * dc)
                k += 1
    length = k - base
    if cache:
        cs.row_start[i] = base
        cs.row_len[i] = length
        cs.fill[0] = k
        cs.fill[1] += 1
    return base, length


def candidates_nbytes(cs: Candidates) -> int:
    """Bytes held by the candidate set's own arrays (not the shared occupancy)."""
    return int(sum(a.nbytes for a in (cs.row_start, cs.row_len, cs.pool_idx, cs.pool_d, cs.fill)))
