"""Move graphs over free cells as compact CSR adjacency, built by numba kernels.

* ``visibility`` — Algorithm 1 of the paper (feasible node selection / adaptive step size): node ``i``'s
  neighbours are every other node ``j`` whose centre is joined to ``i``'s by a free segment.
* ``radius`` ``R`` — the visible nodes within Chebyshev distance ``R`` (``R = 1`` is the 8-neighbour
  graph; TDI-MSACO's multi-step candidate set is ``R = step``).

Nodes are the free cells of one connected component (the start's, when given): every planner only ever
needs those, and a goal outside it is unreachable (see :func:`components`). Rows of the CSR list the
neighbours in increasing node order, which is row-major cell order, so graphs are deterministic.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from ..errors import InputError, MemoryLimitError
from .base import DEFAULT_MEMORY_LIMIT, radius_memory_estimate, rule_code, visibility_memory_estimate
from .segment import segment_free_kernel


@dataclass(frozen=True, eq=False)
class Graph:
    """CSR adjacency over a set of free cells.

    ``rows[i], cols[i]`` is node ``i``'s cell; ``node_of[r * W + c]`` the node of a cell (``-1`` if none);
    the neighbours of ``i`` are ``indices[indptr[i]:indptr[i + 1]]``.
    """

    rows: np.ndarray
    cols: np.ndarray
    indptr: np.ndarray
    indices: np.ndarray
    node_of: np.ndarray
    width: int
    kind: str
    collision: str

    @property
    def n(self) -> int:
        return int(self.rows.shape[0])

    @property
    def n_edges(self) -> int:
        """Number of directed edges (each undirected pair counts twice)."""
        return int(self.indices.shape[0])

    def node(self, cell) -> int:
        """Node index of ``(row, col)``, or -1 when the cell is not in the graph."""
        return int(self.node_of[int(cell[0]) * self.width + int(cell[1])])

    def cell(self, node: int) -> tuple[int, int]:
        return (int(self.rows[node]), int(self.cols[node]))

    def neighbours(self, node: int) -> np.ndarray:
        return self.indices[self.indptr[node] : self.indptr[node + 1]]

    @property
    def nbytes(self) -> int:
        return int(sum(a.nbytes for a in (self.rows, self.cols, self.indptr, self.indices, self.node_of)))


def components(occupancy: np.ndarray, collision: str = "strict") -> np.ndarray:
    """Connected-component labels of the free cells under a collision rule (0 = obstacle).

    Any free segment can be replaced by 8-neighbour steps through the cells it crosses that the same rule
    allows, so these are also the components of the visibility graph. Under ``touch`` a diagonal step is
    always allowed (8-connectivity); under ``strict`` it needs both orthogonal cells free, so the
    components are the 4-connected ones.
    """
    occ = np.ascontiguousarray(np.asarray(occupancy, dtype=bool))
    return _label(occ, rule_code(collision) == 0)


@njit(cache=True, nogil=True)
def _label(occ, diagonal):
    """Flood fill: int32 labels 1..k of the free cells (0 = obstacle), row-major order of first cells."""
    h, w = occ.shape
    labels = np.zeros((h, w), dtype=np.int32)
    stack = np.empty(h * w, dtype=np.int64)
    nxt = 0
    for r0 in range(h):
        for c0 in range(w):
            if occ[r0, c0] or labels[r0, c0] != 0:
                continue
            nxt += 1
            labels[r0, c0] = nxt
            top = 0
            stack[0] = r0 * w + c0
            top = 1
            while top > 0:
                top -= 1
                r = stack[top] // w
                c = stack[top] % w
                for dr in range(-1, 2):
                    for dc in range(-1, 2):
                        if (dr == 0 and dc == 0) or (not diagonal and dr != 0 and dc != 0):
                            continue
                        rr = r + dr
                        cc = c + dc
                        if 0 <= rr < h and 0 <= cc < w and not occ[rr, cc] and labels[rr, cc] == 0:
                            labels[rr, cc] = nxt
                            stack[top] = rr * w + cc
                            top += 1
    return labels


def _nodes(occupancy: np.ndarray, collision: str, seed_cell, labels=None) -> tuple[np.ndarray, np.ndarray]:
    occ = np.asarray(occupancy, dtype=bool)
    if seed_cell is None:
        mask = ~occ
    else:
        r, c = int(seed_cell[0]), int(seed_cell[1])
        if not (0 <= r < occ.shape[0] and 0 <= c < occ.shape[1]):
            raise InputError(f"seed cell {r},{c} is outside the {occ.shape[1]}x{occ.shape[0]} (WxH) map")
        if labels is None:
            labels = components(occ, collision)
        lab = labels[r, c]
        mask = labels == lab if lab > 0 else np.zeros_like(occ)
    rc = np.argwhere(mask)
    return rc[:, 0].astype(np.int32), rc[:, 1].astype(np.int32)


def _node_of(rows: np.ndarray, cols: np.ndarray, shape) -> np.ndarray:
    node_of = np.full(shape[0] * shape[1], -1, dtype=np.int32)
    node_of[rows.astype(np.int64) * shape[1] + cols] = np.arange(rows.shape[0], dtype=np.int32)
    return node_of


def component_nodes(
    occupancy: np.ndarray, collision: str, seed_cell, labels=None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(rows, cols, node_of)`` of the nodes :func:`build_graph` would use (the seed's component).

    ``labels`` (from :func:`components`, same rule) saves recomputing them; with them the three arrays
    come from one pass over the labels (:func:`_label_nodes`).
    """
    occ = np.asarray(occupancy, dtype=bool)
    if labels is not None and seed_cell is not None:
        r, c = int(seed_cell[0]), int(seed_cell[1])
        if 0 <= r < occ.shape[0] and 0 <= c < occ.shape[1] and labels[r, c] > 0:
            return _label_nodes(labels, labels[r, c])
    rows, cols = _nodes(occ, collision, seed_cell, labels)
    return rows, cols, _node_of(rows, cols, occ.shape)


@njit(cache=True, nogil=True)
def _label_nodes(labels, lab):
    """``(rows, cols, node_of)`` of the cells labelled ``lab``, row-major (as :func:`_nodes` and
    :func:`_node_of` give them), in two passes over ``labels``."""
    h, w = labels.shape
    n = 0
    for r in range(h):
        for c in range(w):
            if labels[r, c] == lab:
                n += 1
    rows = np.empty(n, dtype=np.int32)
    cols = np.empty(n, dtype=np.int32)
    node_of = np.full(h * w, -1, dtype=np.int32)
    k = 0
    for r in range(h):
        for c in range(w):
            if labels[r, c] == lab:
                rows[k] = r
                cols[k] = c
                node_of[r * w + c] = k
                k += 1
    return rows, cols, node_of


def component_size(occupancy: np.ndarray, collision: str, seed_cell, labels=None) -> int:
    """Free cells in ``seed_cell``'s connected component (``labels`` as for :func:`component_nodes`)."""
    if labels is None:
        labels = components(occupancy, collision)
    lab = labels[int(seed_cell[0]), int(seed_cell[1])]
    return int((labels == lab).sum()) if lab > 0 else 0


@njit(cache=True, nogil=True)
def visibility_row(occ, rows, cols, strict, vis, i):
    """Row ``i`` of the symmetric 0/1 visibility matrix ``vis``: the pairs ``(i, j > i)``, both halves
    (each pair is tested once, by the row of its smaller node)."""
    ri = rows[i]
    ci = cols[i]
    for j in range(i + 1, rows.shape[0]):
        if segment_free_kernel(occ, ri, ci, rows[j], cols[j], strict):
            vis[i, j] = 1
            vis[j, i] = 1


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


@njit(cache=True, nogil=True)
def _visibility_rows(occ, rows, cols, strict, vis, first, step):
    """Fill rows ``first, first + step, ...`` of the visibility matrix (:func:`visibility_row`)."""
    for i in range(first, rows.shape[0], step):
        visibility_row(occ, rows, cols, strict, vis, i)


@njit(cache=True, nogil=True)
def _visibility_matrix(occ, rows, cols, strict):
    """Symmetric 0/1 matrix of free segments between node centres (each pair tested once), one thread."""
    n = rows.shape[0]
    vis = np.zeros((n, n), dtype=np.uint8)
    _visibility_rows(occ, rows, cols, strict, vis, 0, 1)
    return vis


@njit(cache=True, nogil=True, parallel=True)
def _visibility_matrix_parallel(occ, rows, cols, strict, threads):
    """:func:`_visibility_matrix` on ``threads`` threads. The rows are dealt round-robin (row ``i`` has
    ``n - i - 1`` pairs, so contiguous blocks would be unbalanced); every pair is written by one thread
    only, so the result is the same whatever the thread count."""
    n = rows.shape[0]
    vis = np.zeros((n, n), dtype=np.uint8)
    for t in prange(threads):
        _visibility_rows(occ, rows, cols, strict, vis, t, threads)
    return vis


def default_threads() -> int:
    """Threads for the visibility graph when the caller gives none: 1 on machines with at most 2 cores
    (where a second worker only competes with the caller and other processes), else numba's count."""
    cores = os.cpu_count() or 1
    return 1 if cores <= 2 else int(numba.get_num_threads())


@njit(cache=True, nogil=True)
def _matrix_to_csr(vis):
    n = vis.shape[0]
    indptr = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        s = 0
        for j in range(n):
            s += vis[i, j]
        indptr[i + 1] = indptr[i] + s
    indices = np.empty(indptr[n], dtype=np.int32)
    for i in range(n):
        k = indptr[i]
        for j in range(n):
            if vis[i, j]:
                indices[k] = j
                k += 1
    return indptr, indices


@njit(cache=True, nogil=True)
def _radius_csr(occ, rows, cols, node_of, radius, strict):
    h, w = occ.shape
    n = rows.shape[0]
    indptr = np.zeros(n + 1, dtype=np.int64)
    for p in range(2):  # pass 0 counts, pass 1 fills
        if p == 1:
            indices = np.empty(indptr[n], dtype=np.int32)
        else:
            indices = np.empty(0, dtype=np.int32)
        for i in range(n):
            ri = rows[i]
            ci = cols[i]
            k = indptr[i]
            cnt = 0
            for r in range(max(0, ri - radius), min(h, ri + radius + 1)):
                for c in range(max(0, ci - radius), min(w, ci + radius + 1)):
                    j = node_of[r * w + c]
                    if j < 0 or j == i:
                        continue
                    if segment_free_kernel(occ, ri, ci, r, c, strict):
                        if p == 1:
                            indices[k] = j
                            k += 1
                        cnt += 1
            if p == 0:
                indptr[i + 1] = indptr[i] + cnt
    return indptr, indices


def build_graph(
    occupancy: np.ndarray,
    collision: str = "strict",
    radius: int | None = None,
    seed_cell=None,
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT,
    labels: np.ndarray | None = None,
    threads: int | None = None,
) -> Graph:
    """Build a move graph.

    ``radius=None`` gives the full visibility graph (Algorithm 1); an integer the visible nodes within that
    Chebyshev distance (1 = 8-neighbour). With ``seed_cell`` only that cell's component is included.
    The memory needed is estimated first; above ``memory_limit`` bytes :class:`MemoryLimitError` is raised
    before anything large is allocated. ``labels`` (from :func:`components`, same rule) saves
    recomputing the components. ``threads`` builds the full visibility graph on that many threads
    (default :func:`default_threads`; 1 runs a serial kernel and starts no thread pool at all).
    """
    occ = np.ascontiguousarray(np.asarray(occupancy, dtype=bool))
    strict = rule_code(collision)
    rows, cols = _nodes(occ, collision, seed_cell, labels)
    n = rows.shape[0]
    node_of = _node_of(rows, cols, occ.shape)
    h, w = occ.shape
    if radius is not None and (isinstance(radius, bool) or int(radius) != radius or radius < 1):
        raise InputError(f"graph radius must be a whole number >= 1, got {radius!r}")
    if radius is not None and radius >= max(h, w) - 1:
        radius = None  # the window covers the whole map: same graph, cheaper kernel
    if radius is None:
        est = visibility_memory_estimate(n)
        if memory_limit is not None and est > memory_limit:
            raise MemoryLimitError(
                f"the dense visibility graph of {n} free cells",
                est,
                memory_limit,
                "use a smaller map or a radius-bounded candidate set",
            )
        threads = default_threads() if threads is None else int(threads)
        if threads < 1:
            raise InputError(f"threads must be a whole number >= 1, got {threads!r}")
        if threads == 1 or n < 2:
            vis = _visibility_matrix(occ, rows, cols, strict)
        else:
            threads = min(threads, int(numba.get_num_threads()))
            vis = _visibility_matrix_parallel(occ, rows, cols, strict, threads)
        indptr, indices = _matrix_to_csr(vis)
        kind = "visibility"
    else:
        est = radius_memory_estimate(n, radius)
        if memory_limit is not None and est > memory_limit:
            raise MemoryLimitError(f"the radius-{radius} graph of {n} free cells", est, memory_limit)
        indptr, indices = _radius_csr(occ, rows, cols, node_of, int(radius), strict)
        kind = "8-neighbour" if radius == 1 else f"radius-{radius}"
    return Graph(rows, cols, indptr, indices, node_of, w, kind, collision)
