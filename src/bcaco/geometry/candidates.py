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

**One sweep per row** (:func:`visible_window`). Whether the segment between two centres is free depends
only on which cells it touches (enters, or under ``strict`` also meets at a corner point), and that set
depends only on the offset between the two cells. So for a window of radius ``R`` the *shadow* of every
offset ``q`` — the targets whose segment from the window's centre touches cell ``q`` — is computed once
per ``(R, rule)`` by the same lattice traversal as :func:`~.segment.segment_free_kernel`
(:func:`shadow_table`), one bit row per window row. A node's row is then one pass over its window, on
bit rows of the map (:func:`pack_rows`): it ORs the shadows of the obstacles that a segment from the node
can touch first (found by a bit-parallel fill of the cells reachable from it, :func:`visible_window`),
then emits the nodes whose bit is not shadowed, in row-major order: exactly the cells the segment test
accepts (property-tested cell by cell), about 5–10× cheaper than one segment test per cell. Windows
wider than 63 cells (``R > 31``) and unbounded rows keep one segment test per cell.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numba import njit
from numba.cpython.unsafe.numbers import trailing_zeros

from .cost import segment_cost_kernel
from .graph import Graph
from .segment import _direction, _step, segment_free_kernel


class Sweep(NamedTuple):
    """The shadow table of a ``(2R+1)²`` window, the map as bit rows, and scratch (see :func:`shadow_table`).

    Window offsets are ``q = (dr + R)·w + (dc + R)`` with ``w = 2R + 1``; bit ``t`` of a window row is
    its column ``dc = t − R``. Empty arrays when rows are not swept.
    """

    mask: np.ndarray  # int64[w*w, w]: bit t_c of mask[q, t_r] = target (t_r, t_c) is shadowed by cell q
    lo: np.ndarray  # int32[w*w]: first window row with a target in q's shadow
    hi: np.ndarray  # int32[w*w]: one past the last
    casts: np.ndarray  # int64[w]: per window row, the offsets whose shadow is not empty
    dist: np.ndarray  # float64[w*w]: distance of each offset from the centre, sqrt(dr² + dc²)
    occ_bits: np.ndarray  # int64[H, K]: the obstacles, 32 columns per entry, column c at bit c + PAD
    node_bits: np.ndarray  # int64[H, K]: the cells that are nodes, likewise
    blocked: np.ndarray  # int64[w]: scratch, the union of the shadows of the obstacles in one window


#: Columns of padding left of a packed map row (a window row starting left of the map reads zeros).
PAD = 32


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
    sweep: Sweep  # shadow table of the window (lazy rows with 1 <= radius <= MAX_SWEEP_RADIUS)
    #: float64[H, W], the graded-cost multiplier 1 + w·cost: ``pool_d`` then holds each edge's
    #: cost, :func:`~.cost.segment_cost_kernel`, instead of its length; (0, 0) without costs
    field: np.ndarray


#: Largest window radius that :func:`visible_window` handles (a window row must fit in 63 bits).
MAX_SWEEP_RADIUS = 31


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


@njit(cache=True, nogil=True)
def shadow_table(radius, strict):
    """``(mask, lo, hi, dist)`` of a window of ``radius`` under the rule ``strict`` (see :class:`Sweep`).

    For every target offset the lattice traversal of :func:`~.segment.segment_free_kernel` from the
    window's centre lists the cells the segment enters and, under ``strict``, the two side cells of every
    lattice point it passes; the target's bit is set in the shadow of each of them (the centre and the
    target themselves excluded). A target is then visible iff it is free and no obstacle shadows it.
    """
    w = 2 * radius + 1
    mask = np.zeros((w * w, w), dtype=np.int64)
    lo = np.full(w * w, w, dtype=np.int32)
    hi = np.zeros(w * w, dtype=np.int32)
    dist = np.empty(w * w, dtype=np.float64)
    for tr in range(w):
        for tc in range(w):
            dr = float(tr - radius)
            dc = float(tc - radius)
            dist[tr * w + tc] = math.sqrt(dr * dr + dc * dc)
            if tr == radius and tc == radius:
                continue
            bit = np.int64(1) << np.int64(tc)
            sr, sc, adr, adc = _direction(radius, radius, tr, tc)
            r = radius
            c = radius
            n = 0
            m = 0
            while n < adc or m < adr:
                rn, cn, n, m, corner = _step(r, c, n, m, sr, sc, adr, adc)
                for k in range(3):
                    if k == 0:
                        if not (corner and strict):
                            continue
                        qr, qc = r, cn
                    elif k == 1:
                        if not (corner and strict):
                            continue
                        qr, qc = rn, c
                    else:
                        qr, qc = rn, cn
                        if qr == tr and qc == tc:
                            continue
                    q = qr * w + qc
                    mask[q, tr] |= bit
                    lo[q] = min(lo[q], tr)
                    hi[q] = max(hi[q], tr + 1)
                r = rn
                c = cn
    return mask, lo, hi, dist


@njit(cache=True, nogil=True)
def pack_rows(cells):
    """Bit rows of a boolean ``(H, W)`` array: entry ``[r, k]`` holds columns ``32k − PAD ..`` as bits
    ``0..31`` (zeros outside the map), with room for a window read at any column of the map."""
    h, w = cells.shape
    k = (w + 2 * PAD) // 32 + 3
    out = np.zeros((h, k), dtype=np.int64)
    for r in range(h):
        for c in range(w):
            if cells[r, c]:
                b = c + PAD
                out[r, b >> 5] |= np.int64(1) << np.int64(b & 31)
    return out


@njit(cache=True, nogil=True, inline="always")
def _window_bits(packed, r, start, width):
    """``width`` (<= 63) bits of packed row ``r`` from map column ``start`` (may be negative, >= -PAD)."""
    s = start + PAD
    k = s >> 5
    o = s & 31
    x = (packed[r, k] >> o) | (packed[r, k + 1] << (32 - o))
    if o + width > 64:
        x |= packed[r, k + 2] << (64 - o)
    return x & ((np.int64(1) << np.int64(width)) - 1)


@njit(cache=True, nogil=True, inline="always")
def _away(x, up):
    """Bits ``x`` moved one column away from the window's centre (towards higher bits when ``up``)."""
    return x << np.int64(1) if up else x >> np.int64(1)


@njit(cache=True, nogil=True, inline="always")
def _fill(seeds, free, up):
    """The bits of ``free`` reachable from ``seeds`` (a subset of it) through runs of ``free`` bits, moving
    away from the centre only (Kogge–Stone: six doubling steps cover a 63-bit row)."""
    x = seeds
    g = free
    for k in (1, 2, 4, 8, 16, 32):
        s = np.int64(k)
        if up:
            x |= g & (x << s)
            g &= g << s
        else:
            x |= g & (x >> s)
            g &= g >> s
    return x


@lru_cache(maxsize=16)
def sweep_tables(radius: int, strict: int) -> tuple[np.ndarray, ...]:
    """The (read-only, shared) ``(mask, lo, hi, casts, dist)`` of a window of ``radius``."""
    mask, lo, hi, dist = shadow_table(int(radius), int(strict))
    w = 2 * int(radius) + 1
    casts = np.zeros(w, dtype=np.int64)
    for q in np.flatnonzero(hi > lo):
        casts[q // w] |= 1 << int(q % w)
    return tuple(_frozen(t) for t in (mask, lo, hi, casts, dist))


def make_sweep(occ: np.ndarray, node_of: np.ndarray, radius: int | None, strict: int) -> Sweep:
    """The sweep state of lazy rows of ``radius`` (empty arrays when rows are tested cell by cell)."""
    if radius is None or not 1 <= int(radius) <= MAX_SWEEP_RADIUS:
        return NO_SWEEP
    mask, lo, hi, casts, dist = sweep_tables(int(radius), int(strict))
    nodes = _frozen((node_of >= 0).reshape(occ.shape))  # read-only as the map's occupancy: one pack_rows
    return Sweep(
        mask, lo, hi, casts, dist, pack_rows(occ), pack_rows(nodes), np.zeros(2 * int(radius) + 1, np.int64)
    )


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


#: The cost field of a candidate set without graded costs: read-only, as a real one is
#: (:func:`bcaco.geometry.base.cost_field`), so that both give the kernels one array type (one compilation).
NO_FIELD = _frozen(np.zeros((0, 0), dtype=np.float64))

#: The sweep state of rows tested cell by cell (same array types as a real table, so one compilation).
NO_SWEEP = Sweep(
    _frozen(np.zeros((0, 1), dtype=np.int64)),
    _frozen(np.zeros(0, dtype=np.int32)),
    _frozen(np.zeros(0, dtype=np.int32)),
    _frozen(np.zeros(0, dtype=np.int64)),
    _frozen(np.zeros(0, dtype=np.float64)),
    np.zeros((0, 1), dtype=np.int64),
    np.zeros((0, 1), dtype=np.int64),
    np.zeros(0, dtype=np.int64),
)


@njit(cache=True, nogil=True)
def visible_window(node_of, w, ri, ci, i, radius, sw, out_idx, out_d, k):
    """Write the nodes visible from node ``i`` at ``(ri, ci)`` within ``radius`` to ``out_idx[k:]`` /
    ``out_d[k:]`` in row-major order; returns the new ``k``. ``sw`` is the window's :class:`Sweep`, ``w``
    the map's width.

    Pass 1, per quadrant and row outwards from the node, ORs into one bit row per window row the shadows
    of the obstacles that can be touched first (see the comment inside); pass 2 emits the node cells
    whose bit is not blocked. Both visit set bits only, so the cost follows what the window holds.
    """
    h = sw.occ_bits.shape[0]
    ww = 2 * radius + 1
    t0, t1 = max(0, radius - ri), min(ww, h - ri + radius)  # window rows inside the map
    blocked, mask, lo, hi = sw.blocked, sw.mask, sw.lo, sw.hi
    for t in range(ww):
        blocked[t] = 0
    left = ci - radius
    full = (np.int64(1) << np.int64(ww)) - 1
    for quad in range(4):
        # Only an obstacle that some segment from the centre touches first needs its shadow. Just before
        # that contact the segment is inside a node cell next to it (every cell a free segment passes is
        # in the component), reached from the centre by a staircase of node cells that only steps away
        # from it (the traversal's steps). ``lit`` is the set of node cells so reachable in this quadrant
        # (a superset of what segments reach); an obstacle none of whose nearer neighbours is lit is
        # never touched first, and its shadow is left out.
        sr = 1 if quad < 2 else -1
        up = quad % 2 == 0  # columns increase away from the centre
        half = (full >> np.int64(radius)) << np.int64(radius) if up else full >> np.int64(radius)
        prev = np.int64(0)
        for a in range(radius + 1):
            tr = radius + sr * a
            if tr < t0 or tr >= t1:
                break
            r = ri - radius + tr
            free = _window_bits(sw.node_bits, r, left, ww) & half
            if a == 0:
                seeds = np.int64(1) << np.int64(radius)
            else:
                seeds = free & (prev | _away(prev, up))
            lit = _fill(seeds, free, up)
            ob = _window_bits(sw.occ_bits, r, left, ww) & half & sw.casts[tr] & (prev | _away(prev | lit, up))
            while ob:
                q = tr * ww + trailing_zeros(ob)
                ob &= ob - 1
                for t in range(lo[q], hi[q]):
                    blocked[t] |= mask[q, t]
            if lit == 0:
                break
            prev = lit
    centre = np.int64(1) << np.int64(radius)
    for tr in range(t0, t1):
        cand = _window_bits(sw.node_bits, ri - radius + tr, left, ww) & ~blocked[tr]
        if tr == radius:
            cand &= ~centre
        base = (ri - radius + tr) * w + left
        while cand:
            tc = trailing_zeros(cand)
            cand &= cand - 1
            out_idx[k] = node_of[base + tc]
            out_d[k] = sw.dist[tr * ww + tc]
            k += 1
    return k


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
        NO_SWEEP,
        NO_FIELD,
    )


def point_candidates(
    occupancy: np.ndarray,
    indptr: np.ndarray,
    indices: np.ndarray,
    dist: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
) -> Candidates:
    """Candidates over a precomputed graph of real points (corner mode: every row available, ``dist`` the
    edges' lengths; ``x``, ``y`` the nodes' points, their cells kept in ``rows``/``cols``, no cell map)."""
    occ = np.ascontiguousarray(np.asarray(occupancy, dtype=bool))
    n = indptr.shape[0] - 1
    return Candidates(
        indptr[:-1].astype(np.int64),
        np.diff(indptr).astype(np.int32),
        indices.astype(np.int32, copy=False),
        np.ascontiguousarray(dist, dtype=np.float64),
        np.array([indices.shape[0], n], dtype=np.int64),
        occ,
        np.floor(y).astype(np.int32),
        np.floor(x).astype(np.int32),
        np.empty(0, dtype=np.int32),
        0,
        0,
        int(indices.shape[0]),
        NO_SWEEP,
        NO_FIELD,
    )


def lazy_memory_estimate(n_nodes: int, radius: int | None, cache_bytes: int) -> int:
    """Bytes of a lazy candidate set: the pool (bounded by ``cache_bytes``), scratch and per-node arrays."""
    n = int(n_nodes)
    full = n * max_row(n, radius) * ENTRY_BYTES
    return min(full, int(cache_bytes)) + max_row(n, radius) * ENTRY_BYTES + 12 * n


def lazy_candidates(
    occupancy: np.ndarray, rows: np.ndarray, cols: np.ndarray, node_of: np.ndarray, strict: int,
    radius: int | None, cache_bytes: int, field: np.ndarray | None = None,
) -> Candidates:  # fmt: skip
    """An empty lazy candidate set over the given nodes; rows fill in as ants visit nodes (with ``field``,
    the graded-cost multiplier, their entries are costs)."""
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
        make_sweep(occ, node_of, radius, strict),
        NO_FIELD if field is None else field,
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
    if cs.sweep.blocked.shape[0] > 0:
        k = visible_window(cs.node_of, w, ri, ci, i, cs.radius, cs.sweep, cs.pool_idx, cs.pool_d, base)
        return _keep_row(cs, i, base, k, cache)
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
    return _keep_row(cs, i, base, k, cache)


@njit(cache=True, nogil=True, inline="always")
def _keep_row(cs, i, base, k, cache):
    """Record the row just written to ``[base, k)`` (when it is cached; with graded costs its distances
    become costs first); returns ``(start, length)``."""
    if cs.field.shape[0] > 0:
        ri, ci = cs.rows[i], cs.cols[i]
        for e in range(base, k):
            j = cs.pool_idx[e]
            cs.pool_d[e] = segment_cost_kernel(cs.field, ri, ci, cs.rows[j], cs.cols[j])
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


@njit(cache=True, nogil=True)
def _compute_rows(cs):
    """Compute every row of a lazy candidate set whose pool holds them all, in node order."""
    for i in range(cs.rows.shape[0]):
        ensure_row(cs, i)


def swept_candidates(
    occupancy: np.ndarray, rows: np.ndarray, cols: np.ndarray, node_of: np.ndarray, strict: int, radius: int,
    field: np.ndarray | None = None,
) -> Candidates:  # fmt: skip
    """The candidate set :func:`dense_candidates` makes of :func:`~.graph.build_graph`'s graph (radius
    ``radius``; one that covers the map, ``max(H, W) - 1``, for the whole visibility graph), with every row
    computed by the visibility sweep (``1 <= radius <=`` :data:`MAX_SWEEP_RADIUS`): the same rows, entries
    and arrays, several times faster than a segment test per pair on a map of at most 32 cells a side
    (with ``field``, the entries are the edges' cost integrals, as for :func:`lazy_candidates`)."""
    if not 1 <= radius <= MAX_SWEEP_RADIUS:
        raise ValueError(f"the sweep handles radii 1..{MAX_SWEEP_RADIUS}, not {radius}")
    n = int(rows.shape[0])
    lazy = lazy_candidates(
        occupancy, rows, cols, node_of, strict, radius, n * max_row(n, radius) * ENTRY_BYTES, field
    )
    _compute_rows(lazy)
    edges = int(lazy.fill[0])
    return lazy._replace(
        pool_idx=lazy.pool_idx[:edges].copy(),
        pool_d=lazy.pool_d[:edges].copy(),
        radius=0,
        capacity=edges,
        sweep=NO_SWEEP,
    )
