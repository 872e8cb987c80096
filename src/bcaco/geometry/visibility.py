"""Which lattice points a lattice point sees, exactly, and the sparse visibility graph of the obstacles'
corners built from it (corner mode's exact planner and BC-ACO's candidate sets).

**The scan.** From a lattice point ``O`` the plane is cut into eight octants; in each, in canonical
coordinates ``(a, b)`` (``a`` along the octant's primary axis, ``0 ≤ b ≤ a``), the grid's columns ``a ∈ [m−1,
m]`` are swept outward, ``m = 1, 2, ...`` (recursive shadow casting, done iteratively). The rays still
unblocked are kept as closed intervals of slopes ``b/a``, exact fractions of integers. A blocked cell ``(m,
n)`` (``b ∈ [n−1, n]``) casts the open shadow ``((n−1)/m, n/(m−1))``: exactly the slopes of the rays that
enter its open interior, so the slopes left are the rays that enter no blocked interior — ``touch``'s rule for
a ray off the grid lines. The axis ray ``b = 0`` runs along grid lines and is followed on its own: under
``gppc`` it is blocked where both cells beside it are, and beyond a double corner on it; under ``touch`` it
runs on to the map's edge (a grid line is free there). Under ``gppc`` a ray to ``(m, q)`` with ``g = gcd(m, q)
> 1`` passes through the lattice points ``k·(m, q)/g`` and is blocked when one of them is a double corner. So
the lattice points emitted are exactly those whose segment from ``O`` is valid (property-tested against
:func:`bcaco.geometry.corners.segment_check`), in time proportional to the area seen. Each axis ray belongs to
one octant (the even ones), each diagonal to one (the odd ones).

**Tautness.** A shortest path bends only at a lattice point with a blocked cell beside it, and only around
one of its blocked cells ``B``: the directions it can leave in are the two quadrants beside ``B``, each with
its ray along ``B``'s edge and without the ray pointing away from ``B`` (:func:`taut`). Under ``gppc`` the
only such points a path can bend at are the convex corners (one of the four cells blocked, outside the
map counted); under ``touch``, whose grid lines are corridors, every lattice point with a blocked cell
beside it. An edge between two corners is kept only when it is taut at both ends (the sparse visibility
graph of Oh & Leong, "Strict Theta*: Shorter Motion Path Planning Using Taut Paths", ICAPS 2016, and their
Edge N-Level SVG): every shortest path uses only such edges, so the graph has every shortest path of the
plane and far fewer edges than the full visibility graph.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numba import njit

from .corners import FREE, GPPC, blocked, convex_corners, corner_masks, is_double_corner, segment_check
from .points import FP_ONE

#: The octants as ``(swap, sx, sy)``: canonical ``(a, b)`` is the real offset ``(dx, dy) = (sx·a, sy·b)``,
#: or with ``swap`` ``(sx·b, sy·a)``; octant ``k`` covers the angles from ``45k`` to ``45(k+1)`` degrees,
#: y down (east, south-east, south, ...). Even octants own their axis ray, odd ones their diagonal.
OCTANTS = np.array(
    [[0, 1, 1], [1, 1, 1], [1, -1, 1], [0, -1, 1], [0, -1, -1], [1, -1, -1], [1, 1, -1], [0, 1, -1]],
    dtype=np.int64,
)


@njit(cache=True, nogil=True, inline="always")
def _real(swap, sx, sy, a, b):
    """The real offset ``(dx, dy)`` of canonical ``(a, b)``."""
    if swap:
        return sx * b, sy * a
    return sx * a, sy * b


@njit(cache=True, nogil=True, inline="always")
def _cell(ox, oy, swap, sx, sy, m, n):
    """The real cell ``(row, col)`` of canonical cell ``(m, n)`` (``a ∈ [m−1, m]``, ``b ∈ [n−1, n]``) seen
    from the lattice point ``(ox, oy)``."""
    ca = m - 1 if (sy if swap else sx) > 0 else -m  # offset of the cell's low corner along the real axis of a
    cb = n - 1 if (sx if swap else sy) > 0 else -n
    if swap:
        return oy + ca, ox + cb
    return oy + cb, ox + ca


@njit(cache=True, nogil=True, inline="always")
def _le(an, ad, bn, bd):
    """``an/ad <= bn/bd`` for fractions with ``ad, bd >= 0`` (a zero denominator is +inf)."""
    if ad == 0:
        return bd == 0
    if bd == 0:
        return True
    return an * bd <= bn * ad


@njit(cache=True, nogil=True, inline="always")
def _ceil_div(a, b):
    return -((-a) // b)


#: :func:`taut`'s mask of an end point: every direction; and of an end point on a double corner under
#: ``gppc``: its own cell's quadrant only (south-east, ``dx, dy >= 0``).
ANY_DIRECTION = 0
OWN_QUADRANT = 16


@njit(cache=True, nogil=True, inline="always")
def _taut_one(bx, by, dx, dy):
    """Around one blocked cell toward ``(bx, by)`` (±1 each): the two quadrants beside it, each with the
    ray along the cell's edge and without the ray pointing away from it."""
    px = dx * bx
    py = dy * by
    return (px > 0 and py <= 0) or (px <= 0 and py > 0)


@njit(cache=True, nogil=True, inline="always")
def taut(mask, dx, dy):
    """Whether a shortest path may leave (or arrive at) a lattice point in direction ``(dx, dy)``, given
    the point's blocked cells ``mask`` (bits 1 north-west, 2 north-east, 4 south-west, 8 south-east;
    :func:`~.corners.corner_masks`): it bends only around one of them (:func:`_taut_one`, any of them). An
    end point: :data:`ANY_DIRECTION`, or :data:`OWN_QUADRANT`."""
    if mask == ANY_DIRECTION:
        return True
    if mask == OWN_QUADRANT:
        return dx >= 0 and dy >= 0
    if mask & 1 and _taut_one(-1, -1, dx, dy):
        return True
    if mask & 2 and _taut_one(1, -1, dx, dy):
        return True
    if mask & 4 and _taut_one(-1, 1, dx, dy):
        return True
    return (mask & 8) != 0 and _taut_one(1, 1, dx, dy)


@njit(cache=True, nogil=True)
def _gcd(a, b):
    while b:
        a, b = b, a % b
    return a


@njit(cache=True, nogil=True)
def scan(occ, ox, oy, rule, mask, ids, masks, out_ids, out_d, lo_n, lo_d, hi_n, hi_d, nlo, nld, nhn, nhd):
    """Every lattice point the lattice point ``(ox, oy)`` sees under ``rule`` that is a corner
    (``ids[y, x] >= 0``) and that an edge taut at both ends joins it to: taut at ``(ox, oy)`` by its own
    ``mask`` (:func:`taut`; :data:`ANY_DIRECTION` for an end point) and at the corner by ``masks``. Writes the
    corner ids to ``out_ids`` and their distances to ``out_d``; returns how many (at most ``out_ids``'
    size; more are dropped, and -1 is returned). The eight interval buffers hold the visible slopes
    (each at least ``2·(H + W) + 8`` long)."""
    h, w = occ.shape
    gppc = rule == GPPC
    count = 0
    cap = out_ids.shape[0]
    full = False
    for k in range(8):
        swap, sx, sy = OCTANTS[k, 0], OCTANTS[k, 1], OCTANTS[k, 2]
        # scan this octant only where a direction taut at the origin lies in it: its inside or its own ray
        ix, iy = _real(swap, sx, sy, 2, 1)
        if k % 2 == 0:
            rx, ry = _real(swap, sx, sy, 1, 0)
        else:
            rx, ry = _real(swap, sx, sy, 1, 1)
        if not (taut(mask, ix, iy) or taut(mask, rx, ry)):
            continue
        nvis = 1
        lo_n[0], lo_d[0], hi_n[0], hi_d[0] = 0, 1, 1, 1  # the slopes [0, 1]
        axis = k % 2 == 0
        m = 0
        while nvis > 0 or axis:
            m += 1
            # the axis ray b = 0, along grid lines: the piece a in (m-1, m) and the lattice point (m, 0)
            if axis:
                ra, ca = _cell(ox, oy, swap, sx, sy, m, 1)
                rb, cb = _cell(ox, oy, swap, sx, sy, m, 0)
                if gppc and blocked(occ, ra, ca) and blocked(occ, rb, cb):
                    axis = False  # (under touch a grid line is free wherever it is inside the map)
                else:
                    dx, dy = _real(swap, sx, sy, m, 0)
                    x, y = ox + dx, oy + dy
                    if 0 <= x <= w and 0 <= y <= h:
                        j = ids[y, x]
                        if j >= 0 and taut(mask, dx, dy) and taut(masks[j], -dx, -dy):
                            if count < cap:
                                out_ids[count] = j
                                out_d[count] = float(m)
                                count += 1
                            else:
                                full = True
                        if gppc and is_double_corner(occ, x, y):
                            axis = False
                    else:
                        axis = False
            # the rays off the axis: shadows of this column's blocked cells, then its lattice points
            nn = 0
            for v in range(nvis):
                ln, ld, hn, hd = lo_n[v], lo_d[v], hi_n[v], hi_d[v]
                n0 = (ln * (m - 1)) // ld + 1
                n1 = m if hd == 0 else min(m, _ceil_div(hn * m, hd))
                if n0 < 1:
                    n0 = 1
                cn, cd = ln, ld  # the visible piece being built starts here
                for n in range(n0, n1 + 1):
                    r, c = _cell(ox, oy, swap, sx, sy, m, n)
                    if not blocked(occ, r, c):
                        continue
                    # the open shadow ((n-1)/m, n/(m-1)): the piece below it ends at (n-1)/m
                    if _le(cn, cd, n - 1, m) and _le(cn, cd, hn, hd):
                        en, ed = (n - 1, m) if _le(n - 1, m, hn, hd) else (hn, hd)
                        nlo[nn], nld[nn], nhn[nn], nhd[nn] = cn, cd, en, ed
                        nn += 1
                    if m == 1:
                        cn, cd = 1, 0  # +inf: nothing of this interval is left
                    elif not _le(n, m - 1, cn, cd):
                        cn, cd = n, m - 1
                if _le(cn, cd, hn, hd):
                    nlo[nn], nld[nn], nhn[nn], nhd[nn] = cn, cd, hn, hd
                    nn += 1
            nvis = 0
            for v in range(nn):
                # a lone axis or diagonal slope left is the other octant's ray (or, on the axis, followed
                # above): dropped, so that the sweep ends where every ray it owns is blocked
                if nlo[v] * nhd[v] == nhn[v] * nld[v] and nld[v] != 0:
                    if nlo[v] == 0 or (k % 2 == 0 and nlo[v] == nld[v]):
                        continue
                lo_n[nvis], lo_d[nvis], hi_n[nvis], hi_d[nvis] = nlo[v], nld[v], nhn[v], nhd[v]
                nvis += 1
            # this column's far lattice points (m, q), q >= 1, on a visible slope
            for v in range(nvis):
                q0 = _ceil_div(lo_n[v] * m, lo_d[v])
                q1 = m if hi_d[v] == 0 else (hi_n[v] * m) // hi_d[v]
                if q0 < 1:
                    q0 = 1
                if q1 > m:
                    q1 = m
                if k % 2 == 0 and q1 == m:
                    q1 = m - 1  # the diagonal belongs to the odd octant
                for q in range(q0, q1 + 1):
                    dx, dy = _real(swap, sx, sy, m, q)
                    x, y = ox + dx, oy + dy
                    if not (0 <= x <= w and 0 <= y <= h):
                        continue
                    j = ids[y, x]
                    if j < 0:
                        continue
                    if not (taut(mask, dx, dy) and taut(masks[j], -dx, -dy)):
                        continue
                    if gppc:
                        g = _gcd(m, q)
                        ok = True
                        for t in range(1, g):
                            ex, ey = _real(swap, sx, sy, m // g * t, q // g * t)
                            if is_double_corner(occ, ox + ex, oy + ey):
                                ok = False
                                break
                        if not ok:
                            continue
                    if count < cap:
                        out_ids[count] = j
                        out_d[count] = math.sqrt(float(m * m + q * q))
                        count += 1
                    else:
                        full = True
            if m > h + w + 2:
                break
    return -1 if full else count


def scan_buffers(shape: tuple[int, int]) -> tuple[np.ndarray, ...]:
    """The eight slope-interval buffers :func:`scan` works in."""
    size = 2 * (shape[0] + shape[1]) + 8
    return tuple(np.empty(size, dtype=np.int64) for _ in range(8))


@njit(cache=True, nogil=True)
def svg_block(occ, rule, xs, ys, masks, ids, first, last, bufs):
    """The sparse visibility graph's rows of corners ``first .. last - 1`` (:func:`scan` from each, taut at
    both ends): ``(row lengths, neighbour ids, distances)`` of those rows, concatenated."""
    h, w = occ.shape
    cap = 4 * (h + w) + 64
    out_ids = np.empty(cap, dtype=np.int64)
    out_d = np.empty(cap, dtype=np.float64)
    lens = np.zeros(last - first, dtype=np.int64)
    size = 1024
    nbr = np.empty(size, dtype=np.int32)
    dist = np.empty(size, dtype=np.float64)
    total = 0
    for i in range(first, last):
        while True:
            n = scan(occ, xs[i], ys[i], rule, masks[i], ids, masks, out_ids, out_d, *bufs)
            if n >= 0:
                break
            cap *= 2  # a corner that sees more corners than there was room for: again, with more room
            out_ids = np.empty(cap, dtype=np.int64)
            out_d = np.empty(cap, dtype=np.float64)
        if total + n > size:
            while total + n > size:
                size *= 2
            nbr2 = np.empty(size, dtype=np.int32)
            dist2 = np.empty(size, dtype=np.float64)
            nbr2[:total] = nbr[:total]
            dist2[:total] = dist[:total]
            nbr, dist = nbr2, dist2
        for t in range(n):
            nbr[total + t] = out_ids[t]
            dist[total + t] = out_d[t]
        total += n
        lens[i - first] = n
    return lens, nbr[:total].copy(), dist[:total].copy()


@njit(cache=True, nogil=True)
def corner_ids(shape_h, shape_w, xs, ys):
    """``(H + 1, W + 1)`` int64: each lattice point's corner id, -1 for the others."""
    ids = np.full((shape_h + 1, shape_w + 1), -1, dtype=np.int64)
    for i in range(xs.shape[0]):
        ids[ys[i], xs[i]] = i
    return ids


class CornerGraph(NamedTuple):
    """The sparse visibility graph of a map's corners under one rule (:func:`corner_graph`)."""

    xs: np.ndarray  # int64[V], the corners' lattice x
    ys: np.ndarray  # int64[V], their lattice y
    masks: np.ndarray  # int64[V], the corners' blocked cells, as :func:`taut` takes them
    ids: np.ndarray  # int64[H + 1, W + 1], each lattice point's corner id or -1
    indptr: np.ndarray  # int64[V + 1], CSR rows
    indices: np.ndarray  # int32[E], neighbour corner ids
    dist: np.ndarray  # float64[E], the edges' lengths
    rule: int

    @property
    def n(self) -> int:
        return int(self.xs.shape[0])

    @property
    def n_edges(self) -> int:
        return int(self.indices.shape[0])

    @property
    def nbytes(self) -> int:
        return sum(
            a.nbytes for a in (self.xs, self.ys, self.masks, self.ids, self.indptr, self.indices, self.dist)
        )


#: Corners whose rows one :func:`svg_block` call builds (the termination condition is looked at between).
SVG_BATCH = 512


def corner_graph(occ: np.ndarray, rule: int, check: Callable[[], bool] | None = None) -> CornerGraph | None:
    """The sparse visibility graph of ``occ``'s corners under ``rule`` (:data:`.corners.TOUCH` or
    :data:`.corners.GPPC`): nodes the convex corners (under ``touch`` also the double corners), edges
    between mutually visible corners taut at both ends, built in batches of :data:`SVG_BATCH` corners;
    ``check()`` between batches may stop the build (then None)."""
    occ = np.ascontiguousarray(occ, dtype=bool)
    h, w = occ.shape
    xs, ys = convex_corners(occ, rule)
    masks = corner_masks(occ, rule)[ys, xs].astype(np.int64)
    ids = corner_ids(h, w, xs, ys)
    bufs = scan_buffers(occ.shape)
    lens, nbrs, dists = [], [], []
    for first in range(0, xs.shape[0], SVG_BATCH):
        if check is not None and check():
            return None
        last = min(first + SVG_BATCH, xs.shape[0])
        ln, nb, ds = svg_block(occ, rule, xs, ys, masks, ids, first, last, bufs)
        lens.append(ln)
        nbrs.append(nb)
        dists.append(ds)
    indptr = np.zeros(xs.shape[0] + 1, dtype=np.int64)
    if lens:
        np.cumsum(np.concatenate(lens), out=indptr[1:])
    indices = np.concatenate(nbrs) if nbrs else np.empty(0, np.int32)
    dist = np.concatenate(dists) if dists else np.empty(0, np.float64)
    return CornerGraph(xs, ys, masks, ids, indptr, indices.astype(np.int32, copy=False), dist, int(rule))


def corner_graph_bytes(occ: np.ndarray, rule: int) -> int:
    """An estimate of :func:`corner_graph`'s memory before building it: per corner its coordinates, mask
    and a row of up to 64 edges (12 bytes each), and the lattice's id table."""
    h, w = np.shape(occ)
    xs, _ = convex_corners(np.asarray(occ, dtype=bool), rule)
    return int(xs.shape[0]) * (8 * 5 + 8 + 64 * 12) + 8 * (h + 1) * (w + 1)


@njit(cache=True, nogil=True)
def point_links(occ, rule, px, py, xs, ys, masks):
    """The corners a real point (fixed point ``px, py``, not a lattice point) sees, by the exact segment
    test to every corner, taut at the corner's end: ``(ids, distances)``. (A lattice point's come from
    :func:`scan`, in time proportional to the area it sees; this one tests every corner.)"""
    n = xs.shape[0]
    ids = np.empty(n, dtype=np.int64)
    ds = np.empty(n, dtype=np.float64)
    k = 0
    one = float(FP_ONE)
    for i in range(n):
        cx = xs[i] * FP_ONE
        cy = ys[i] * FP_ONE
        dx = cx - px
        dy = cy - py
        if dx == 0 and dy == 0:
            continue
        if not taut(masks[i], -dx, -dy):
            continue
        if segment_check(occ, px, py, cx, cy, rule)[0] != FREE:
            continue
        ids[k] = i
        ds[k] = math.hypot(dx / one, dy / one)
        k += 1
    return ids[:k].copy(), ds[:k].copy()


def endpoint_links(occ: np.ndarray, graph: CornerGraph, point) -> tuple[np.ndarray, np.ndarray]:
    """The corners of ``graph`` an end point (a :class:`~bcaco.geometry.points.Point`) sees, each edge taut
    at the corner; under ``gppc`` an end point on a double corner leaves or arrives only through its own
    cell's quadrant (south-east). ``(ids int64, distances float64)``."""
    one = FP_ONE
    x, y = point.fixed()
    if x % one or y % one:
        return point_links(occ, graph.rule, x, y, graph.xs, graph.ys, graph.masks)
    lx, ly = x // one, y // one
    mask = OWN_QUADRANT if graph.rule == GPPC and is_double_corner(occ, lx, ly) else ANY_DIRECTION
    cap = graph.n + 8
    out_ids = np.empty(cap, dtype=np.int64)
    out_d = np.empty(cap, dtype=np.float64)
    bufs = scan_buffers(occ.shape)
    n = scan(occ, lx, ly, graph.rule, mask, graph.ids, graph.masks, out_ids, out_d, *bufs)
    return out_ids[:n].copy(), out_d[:n].copy()
