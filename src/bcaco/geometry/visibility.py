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


class Lines(NamedTuple):
    """A map's obstacles and corners by grid line, for :func:`scan`: per cell column the runs of blocked
    rows and per cell row the runs of blocked columns (inclusive, ascending), per lattice column the
    corners' ``y`` and per lattice row their ``x`` (ascending), with the corners' ids."""

    vr_ptr: np.ndarray  # int64[W + 1]: column c's runs are vr_lo/vr_hi[vr_ptr[c]:vr_ptr[c + 1]]
    vr_lo: np.ndarray  # int64[runs]
    vr_hi: np.ndarray
    hr_ptr: np.ndarray  # int64[H + 1]: row r's runs of blocked columns
    hr_lo: np.ndarray
    hr_hi: np.ndarray
    vc_ptr: np.ndarray  # int64[W + 2]: lattice column x's corners
    vc_at: np.ndarray  # int64[corners]: their y
    vc_id: np.ndarray  # int64[corners]: their ids
    hc_ptr: np.ndarray  # int64[H + 2]: lattice row y's corners
    hc_at: np.ndarray  # their x
    hc_id: np.ndarray


def _runs(lines: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The runs of True along each row of ``lines`` (2-D bool): ``(ptr, lo, hi)``, inclusive ends."""
    n, length = lines.shape
    pad = np.zeros((n, length + 2), dtype=np.int8)
    pad[:, 1:-1] = lines
    d = np.diff(pad, axis=1)
    rs, lo = np.nonzero(d == 1)
    _, hi = np.nonzero(d == -1)
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(rs, minlength=n), out=ptr[1:])
    return ptr, lo.astype(np.int64), (hi - 1).astype(np.int64)


def _by(key: np.ndarray, at: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Corner ids grouped by ``key`` (0..n-1), each group sorted by ``at``: ``(ptr, at, ids)``."""
    order = np.lexsort((at, key))
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(key, minlength=n), out=ptr[1:])
    return ptr, at[order].astype(np.int64), order.astype(np.int64)


def lines_of(occ: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> Lines:
    """The :class:`Lines` of ``occ`` with the corners ``(xs[i], ys[i])`` (id ``i``)."""
    occ = np.asarray(occ, dtype=bool)
    h, w = occ.shape
    vr = _runs(occ.T)
    hr = _runs(occ)
    vc = _by(xs, ys, w + 1)
    hc = _by(ys, xs, h + 1)
    return Lines(*vr, *hr, *vc, *hc)


@njit(cache=True, nogil=True, inline="always")
def _first_at_least(arr, lo, hi, v):
    """The first index in ``arr[lo:hi]`` (ascending) whose value is at least ``v`` (``hi`` when none)."""
    while lo < hi:
        mid = (lo + hi) >> 1
        if arr[mid] < v:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, nogil=True)
def scan(
    occ, lines, ox, oy, rule, mask, ids, masks, out_ids, out_d, lo_n, lo_d, hi_n, hi_d, nlo, nld, nhn, nhd
):
    """Every lattice point the lattice point ``(ox, oy)`` sees under ``rule`` that is a corner
    (``ids[y, x] >= 0``) and that an edge taut at both ends joins it to: taut at ``(ox, oy)`` by its own
    ``mask`` (:func:`taut`; :data:`ANY_DIRECTION` for an end point) and at the corner by ``masks``. Writes
    the corner ids to ``out_ids`` and their distances to ``out_d``; returns how many (at most ``out_ids``'
    size; more are dropped, and -1 is returned). ``lines`` (:class:`Lines`) gives each column's blocked
    runs and corners, so a column costs its visible intervals' runs and corners, not its cells. The eight
    interval buffers hold the visible slopes (each at least ``2·(H + W) + 8`` long)."""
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
        # the primary axis (a) and the secondary one (b) in real terms
        o1, s1, lim1 = (oy, sy, h) if swap else (ox, sx, w)
        o2, s2, lim2 = (ox, sx, w) if swap else (oy, sy, h)
        r_ptr, r_lo, r_hi = (
            (lines.hr_ptr, lines.hr_lo, lines.hr_hi) if swap else (lines.vr_ptr, lines.vr_lo, lines.vr_hi)
        )
        c_ptr, c_at, c_id = (
            (lines.hc_ptr, lines.hc_at, lines.hc_id) if swap else (lines.vc_ptr, lines.vc_at, lines.vc_id)
        )
        nvis = 1
        lo_n[0], lo_d[0], hi_n[0], hi_d[0] = 0, 1, 1, 1  # the slopes [0, 1]
        axis = k % 2 == 0
        m = 0
        while nvis > 0 or axis:
            m += 1
            line = o1 + (m - 1 if s1 > 0 else -m)  # the real cell line (column or row) of canonical column m
            lattice = o1 + s1 * m  # the lattice line at a = m
            if line < 0 or line >= lim1:
                break  # every ray has left the map
            # the axis ray b = 0, along grid lines: the piece a in (m-1, m) and the lattice point (m, 0)
            if axis:
                ra, ca = _cell(ox, oy, swap, sx, sy, m, 1)
                rb, cb = _cell(ox, oy, swap, sx, sy, m, 0)
                if gppc and blocked(occ, ra, ca) and blocked(occ, rb, cb):
                    axis = False  # (under touch a grid line is free wherever it is inside the map)
                else:
                    dx, dy = _real(swap, sx, sy, m, 0)
                    x, y = ox + dx, oy + dy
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
            # the rays off the axis: each interval loses the shadows of the blocked runs in its rows
            nn = 0
            p0, p1 = r_ptr[line], r_ptr[line + 1]
            for v in range(nvis):
                ln, ld, hn, hd = lo_n[v], lo_d[v], hi_n[v], hi_d[v]
                n0 = (ln * (m - 1)) // ld + 1
                n1 = m if hd == 0 else min(m, _ceil_div(hn * m, hd))
                if n0 < 1:
                    n0 = 1
                cn, cd = ln, ld  # the visible piece being built starts here
                # the blocked runs over canonical n0..n1, ascending in n: real cells o2 + s2·(n - 1) or
                # o2 - n, outside the map blocked
                a_real = o2 + n0 - 1 if s2 > 0 else o2 - n1
                b_real = o2 + n1 - 1 if s2 > 0 else o2 - n0
                t = _first_at_least(r_hi, p0, p1, a_real)  # the first run that ends at or after a_real
                t_end = _first_at_least(r_lo, t, p1, b_real + 1)  # the runs that start before b_real + 1
                count_runs = t_end - t
                extra_lo = a_real < 0  # the map's edge on the low side of the real range
                extra_hi = b_real >= lim2
                total = count_runs + (1 if extra_lo else 0) + (1 if extra_hi else 0)
                for u in range(total):
                    # the u-th blocked run in ascending n
                    if s2 > 0:
                        if extra_lo and u == 0:
                            ra_, rb_ = a_real, -1
                        elif extra_hi and u == total - 1:
                            ra_, rb_ = lim2, b_real
                        else:
                            i = t + u - (1 if extra_lo else 0)
                            ra_, rb_ = max(r_lo[i], a_real), min(r_hi[i], b_real)
                        na, nb = ra_ - o2 + 1, rb_ - o2 + 1
                    else:  # descending real rows are ascending n: the high runs first
                        if extra_hi and u == 0:
                            ra_, rb_ = lim2, b_real
                        elif extra_lo and u == total - 1:
                            ra_, rb_ = a_real, -1
                        else:
                            i = t_end - 1 - (u - (1 if extra_hi else 0))
                            ra_, rb_ = max(r_lo[i], a_real), min(r_hi[i], b_real)
                        na, nb = o2 - rb_, o2 - ra_
                    # the merged open shadow ((na - 1)/m, nb/(m - 1)): the piece below it ends at (na - 1)/m
                    if _le(cn, cd, na - 1, m) and _le(cn, cd, hn, hd):
                        en, ed = (na - 1, m) if _le(na - 1, m, hn, hd) else (hn, hd)
                        nlo[nn], nld[nn], nhn[nn], nhd[nn] = cn, cd, en, ed
                        nn += 1
                    if m == 1:
                        cn, cd = 1, 0  # +inf: nothing of this interval is left
                    elif not _le(nb, m - 1, cn, cd):
                        cn, cd = nb, m - 1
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
            # this column's far lattice line a = m: its corners (q, their b) on a visible slope
            if lattice < 0 or lattice > lim1:
                continue
            q_ptr0, q_ptr1 = c_ptr[lattice], c_ptr[lattice + 1]
            if q_ptr0 == q_ptr1:
                continue
            for v in range(nvis):
                q0 = _ceil_div(lo_n[v] * m, lo_d[v])
                q1 = m if hi_d[v] == 0 else (hi_n[v] * m) // hi_d[v]
                if q0 < 1:
                    q0 = 1
                if q1 > m:
                    q1 = m
                if k % 2 == 0 and q1 == m:
                    q1 = m - 1  # the diagonal belongs to the odd octant
                if q0 > q1:
                    continue
                lo2 = o2 + q0 if s2 > 0 else o2 - q1
                hi2 = o2 + q1 if s2 > 0 else o2 - q0
                e = _first_at_least(c_at, q_ptr0, q_ptr1, lo2)
                while e < q_ptr1 and c_at[e] <= hi2:
                    q = (c_at[e] - o2) * s2
                    j = c_id[e]
                    e += 1
                    dx, dy = _real(swap, sx, sy, m, q)
                    if not (taut(mask, dx, dy) and taut(masks[j], -dx, -dy)):
                        continue
                    if gppc:
                        g = _gcd(m, q)
                        ok = True
                        for tt in range(1, g):
                            ex, ey = _real(swap, sx, sy, m // g * tt, q // g * tt)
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
    return -1 if full else count


def scan_buffers(shape: tuple[int, int]) -> tuple[np.ndarray, ...]:
    """The eight slope-interval buffers :func:`scan` works in."""
    size = 2 * (shape[0] + shape[1]) + 8
    return tuple(np.empty(size, dtype=np.int64) for _ in range(8))


@njit(cache=True, nogil=True)
def svg_block(occ, lines, rule, xs, ys, masks, ids, first, last, bufs):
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
            n = scan(occ, lines, xs[i], ys[i], rule, masks[i], ids, masks, out_ids, out_d, *bufs)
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
    lines: Lines  # the map by grid line, for scans from end points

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
    lines = lines_of(occ, xs, ys)
    bufs = scan_buffers(occ.shape)
    lens, nbrs, dists = [], [], []
    for first in range(0, xs.shape[0], SVG_BATCH):
        if check is not None and check():
            return None
        last = min(first + SVG_BATCH, xs.shape[0])
        ln, nb, ds = svg_block(occ, lines, rule, xs, ys, masks, ids, first, last, bufs)
        lens.append(ln)
        nbrs.append(nb)
        dists.append(ds)
    indptr = np.zeros(xs.shape[0] + 1, dtype=np.int64)
    if lens:
        np.cumsum(np.concatenate(lens), out=indptr[1:])
    indices = np.concatenate(nbrs) if nbrs else np.empty(0, np.int32)
    dist = np.concatenate(dists) if dists else np.empty(0, np.float64)
    return CornerGraph(
        xs, ys, masks, ids, indptr, indices.astype(np.int32, copy=False), dist, int(rule), lines
    )


def corner_graph_bytes(occ: np.ndarray, rule: int) -> int:
    """An estimate of :func:`corner_graph`'s memory before building it: per corner its coordinates, mask
    and a row of up to 64 edges (12 bytes each), the lattice's id table and the map by line (at most one
    run a cell, 16 bytes, both ways)."""
    h, w = np.shape(occ)
    xs, _ = convex_corners(np.asarray(occ, dtype=bool), rule)
    return int(xs.shape[0]) * (8 * 5 + 8 + 64 * 12 + 32) + 8 * (h + 1) * (w + 1) + 32 * h * w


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
    n = scan(occ, graph.lines, lx, ly, graph.rule, mask, graph.ids, graph.masks, out_ids, out_d, *bufs)
    return out_ids[:n].copy(), out_d[:n].copy()
