"""The move graph of the ACO family ("aco", "iaco", "tdi-msaco") in corner mode: the lattice of the cells'
corners, built from the start as CSR adjacency whose nodes are real points (a
:class:`~.move_graph.MoveGraph`).

**Nodes.** The lattice points ``(x, y)`` (integers, ``0 ≤ x ≤ W``, ``0 ≤ y ≤ H``) in free space under the
rule (:func:`~bcaco.geometry.corners.point_free`) that the start reaches, and the start and the goal when
they are not lattice points. Under ``gppc`` a double corner (two blocked cells meeting diagonally) is two
nodes, one per free quadrant: a path may bend there only within one quadrant
(:func:`~bcaco.geometry.corners.path_check`), so each node is joined only to the points in its own
quadrant; a start or goal on a double corner is only the node of its own cell's quadrant (south-east), as
the rule for end points there says. So a walk is a valid path whatever it does at a double corner, for
every move length. (Leaving double corners out would also do for the 8 lattice moves — a bend inside one
free quadrant between two unit moves is replaced by the one move across that quadrant's free cell, never
longer — but that argument does not cover "tdi-msaco"'s longer moves; two nodes cost a few more nodes
and no argument.)

**Edges.** From a lattice point to every other lattice point within Chebyshev distance ``radius`` (1: the
8 lattice neighbours of "aco" and "iaco"; ``step`` for "tdi-msaco") whose segment
:func:`~bcaco.geometry.corners.segment_check` finds valid under the rule, exactly. A non-lattice endpoint
is joined to the corners of the cells holding it, and the start to the goal when one cell holds both,
by the rule the corner-mode searches use (:func:`._lattice._endpoint_corners`,
:func:`._lattice._share_free_cell`, :func:`._lattice._segment_ok`). The graph is symmetric and each row
lists its neighbours in increasing node order (what :func:`~.aco_core.reverse_edges` needs).

**Node ids.** Every node has a key: ``2·(y·(W + 1) + x) + q`` for a lattice point (``q``: 0, or at a
double corner the low bit of its quadrant, :func:`~bcaco.geometry.corners._in_free_quadrant`), then
``K = 2·(H + 1)·(W + 1)`` for a non-lattice start and ``K + 1`` for a non-lattice goal. The nodes are
numbered in increasing key order: row-major lattice points, then the start, then the goal.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..geometry.corners import (
    FREE,
    GPPC,
    TOUCH,
    _in_free_quadrant,
    is_double_corner,
    point_free,
    segment_check,
)
from ..geometry.points import FP_BITS, FP_ONE
from ._lattice import MAX_CORNERS, _endpoint_corners, _segment_ok, _share_free_cell
from ._native import spent
from .move_graph import MoveGraph
from .problem import Problem
from .termination import Termination

__all__ = ["lattice_graph", "lattice_memory"]

#: Most neighbours of a non-lattice endpoint: the corners of the cells holding it and the other endpoint.
MAX_LINKS = MAX_CORNERS + 1


class Ends(NamedTuple):
    """The two endpoints as the kernels read them: fixed-point points, keys and (for a non-lattice one) the
    keys of its neighbours, sorted."""

    sx: int
    sy: int
    gx: int
    gy: int
    #: Keys of the start and the goal (a lattice point's own, or ``K`` / ``K + 1``).
    skey: int
    gkey: int
    #: int64[MAX_LINKS]: the keys a non-lattice start (goal) is joined to, the first ``ns`` (``ng``).
    snb: np.ndarray
    ns: int
    gnb: np.ndarray
    ng: int
    #: ``W + 1`` and ``K``.
    w1: int
    nk: int


def lattice_memory(shape: tuple[int, int], radius: int, doubles: int) -> int:
    """Upper bound (bytes) of :func:`lattice_graph` on a map of ``shape`` with ``doubles`` double corners (0
    under ``touch``): the key table (4 bytes a key, two keys a lattice point), and per node its key (in
    search order and sorted), the sort's permutation, its degree, row pointer and point, and ``(2r + 1)² − 1``
    edges."""
    h, w = shape
    points = (h + 1) * (w + 1)
    n = points + doubles + 2
    degree = (2 * int(radius) + 1) ** 2 - 1
    return 8 * points + 8 + n * (8 + 8 + 8 + 4 + 8 + 16) + 4 * n * degree


@njit(cache=True, nogil=True, inline="always")
def _key_toward(occ, x, y, ox, oy, rule, w1, endpoint):
    """The key of lattice point ``(x, y)`` as seen from the fixed-point point ``(ox, oy)``: at a double
    corner (``gppc``) the node of the quadrant that direction lies in; -1 when there is none (a blocked
    quadrant, or another quadrant than an ``endpoint``'s south-east)."""
    p = y * w1 + x
    if rule != GPPC:
        return 2 * p
    kind = is_double_corner(occ, x, y)
    if kind == 0:
        return 2 * p
    q = _in_free_quadrant(kind, ox - (x << FP_BITS), oy - (y << FP_BITS))
    if q < 0 or (endpoint and q != 3):
        return -1
    return 2 * p + (q & 1)


@njit(cache=True, nogil=True)
def _endpoint_links(occ, px, py, rule, w1, other_p, out):
    """Write to ``out`` the keys of the corners the non-lattice point ``(px, py)`` is joined to (the rule
    of :func:`._lattice._endpoint_corners`; ``other_p``: the other endpoint's lattice point, or -1);
    returns their number."""
    corners = np.empty(MAX_CORNERS, np.int64)
    k = _endpoint_corners(occ, px, py, rule, w1, corners, 0)
    m = 0
    for j in range(k):
        p = corners[j]
        key = _key_toward(occ, p % w1, p // w1, px, py, rule, w1, p == other_p)
        if key >= 0:
            out[m] = key
            m += 1
    return m


@njit(cache=True, nogil=True)
def endpoint_table(occ, sx, sy, gx, gy, rule):
    """``(skey, gkey, snb, ns, gnb, ng)`` of :class:`Ends` for the fixed-point start and goal."""
    h, w = occ.shape
    w1 = w + 1
    nk = 2 * (h + 1) * w1
    mask = FP_ONE - 1
    s_lat = (sx & mask) == 0 and (sy & mask) == 0
    g_lat = (gx & mask) == 0 and (gy & mask) == 0
    sp = (sy >> FP_BITS) * w1 + (sx >> FP_BITS) if s_lat else -1
    gp = (gy >> FP_BITS) * w1 + (gx >> FP_BITS) if g_lat else -1
    # a lattice endpoint's node: at a double corner the one of its own cell's quadrant, south-east
    skey = nk
    if s_lat:
        skey = _key_toward(occ, sx >> FP_BITS, sy >> FP_BITS, sx + 1, sy + 1, rule, w1, True)
    gkey = nk + 1
    if g_lat:
        gkey = _key_toward(occ, gx >> FP_BITS, gy >> FP_BITS, gx + 1, gy + 1, rule, w1, True)
    snb = np.empty(MAX_LINKS, np.int64)
    gnb = np.empty(MAX_LINKS, np.int64)
    ns = 0 if s_lat else _endpoint_links(occ, sx, sy, rule, w1, gp, snb)
    ng = 0 if g_lat else _endpoint_links(occ, gx, gy, rule, w1, sp, gnb)
    direct = not s_lat and not g_lat and _share_free_cell(occ, sx, sy, gx, gy)
    if direct and _segment_ok(occ, sx, sy, gx, gy, rule):
        snb[ns] = nk + 1
        ns += 1
        gnb[ng] = nk
        ng += 1
    snb[:ns].sort()
    gnb[:ng].sort()
    return skey, gkey, snb, ns, gnb, ng


@njit(cache=True, nogil=True, inline="always")
def _listed(key, keys, m):
    for j in range(m):
        if keys[j] == key:
            return True
    return False


@njit(cache=True, nogil=True)
def _neighbours(occ, u, rule, radius, ends, out):
    """Write to ``out`` the keys node ``u`` (a key) is joined to, in increasing order; returns their
    number."""
    nk = ends.nk
    if u == nk:
        out[: ends.ns] = ends.snb[: ends.ns]
        return ends.ns
    if u == nk + 1:
        out[: ends.ng] = ends.gnb[: ends.ng]
        return ends.ng
    h, w = occ.shape
    w1 = ends.w1
    p = u >> 1
    x, y = p % w1, p // w1
    fx, fy = x << FP_BITS, y << FP_BITS
    kind = is_double_corner(occ, x, y) if rule == GPPC else 0
    qu = (u & 1) + (2 if kind == 2 else 0)  # this node's quadrant at a double corner
    s_p = ends.skey >> 1 if ends.skey < nk else -1
    g_p = ends.gkey >> 1 if ends.gkey < nk else -1
    m = 0
    for ny in range(max(0, y - radius), min(h, y + radius) + 1):
        for nx in range(max(0, x - radius), min(w, x + radius) + 1):
            if nx == x and ny == y:
                continue
            if kind != 0 and _in_free_quadrant(kind, nx - x, ny - y) != qu:
                continue
            qx, qy = nx << FP_BITS, ny << FP_BITS
            if not point_free(occ, qx, qy, rule) or segment_check(occ, fx, fy, qx, qy, rule)[0] != FREE:
                continue
            q = ny * w1 + nx
            key = _key_toward(occ, nx, ny, fx, fy, rule, w1, q == s_p or q == g_p)
            if key >= 0:
                out[m] = key
                m += 1
    if ends.skey == nk and _listed(u, ends.snb, ends.ns):
        out[m] = nk
        m += 1
    if ends.gkey == nk + 1 and _listed(u, ends.gnb, ends.ng):
        out[m] = nk + 1
        m += 1
    return m


@njit(cache=True, nogil=True)
def build_lattice(occ, rule, radius, ends, kstop):
    """The graph of the module docstring from ``ends.skey``: ``(complete, keys, indptr, indices)`` — the
    nodes' keys in increasing order (node ``i`` has key ``keys[i]``) and the CSR rows. ``complete`` is
    False (and the arrays empty) when the termination condition ``kstop`` cut the build."""
    nk = ends.nk
    h, w = occ.shape
    cap = (h + 1) * (w + 1) + 2
    if rule == GPPC:  # a second node at every double corner
        for y in range(h + 1):
            for x in range(w + 1):
                if is_double_corner(occ, x, y) != 0:
                    cap += 1
    mark = np.full(nk + 2, -1, np.int32)  # -1 unseen, then the node's id
    order = np.empty(cap, np.int64)
    deg = np.empty(cap, np.int32)
    nbr = np.empty((2 * radius + 1) ** 2 + MAX_LINKS, np.int64)
    none64, none32 = np.empty(0, np.int64), np.empty(0, np.int32)
    order[0] = ends.skey
    mark[ends.skey] = 0
    n = 1
    head = 0
    while head < n:  # breadth first from the start: the nodes it reaches and their degrees
        u = order[head]
        m = _neighbours(occ, u, rule, radius, ends, nbr)
        deg[head] = m
        head += 1
        if spent(kstop, (2 * radius + 1) ** 2):
            return False, none64, none64, none32
        for j in range(m):
            v = nbr[j]
            if mark[v] < 0:
                mark[v] = 0
                order[n] = v
                n += 1
    perm = np.argsort(order[:n], kind="mergesort")
    keys = order[:n][perm]
    indptr = np.zeros(n + 1, np.int64)
    for i in range(n):
        mark[keys[i]] = i
        indptr[i + 1] = indptr[i] + deg[perm[i]]
    indices = np.empty(indptr[n], np.int32)
    for i in range(n):
        if spent(kstop, (2 * radius + 1) ** 2):
            return False, none64, none64, none32
        m = _neighbours(occ, keys[i], rule, radius, ends, nbr)
        k = indptr[i]
        for j in range(m):
            indices[k + j] = mark[nbr[j]]
    return True, keys, indptr, indices


def lattice_graph(problem: Problem, radius: int, stop: Termination) -> MoveGraph | None:
    """The corner-mode move graph of ``problem`` with lattice moves up to Chebyshev distance ``radius``, its
    nodes' points in grid units (``dst`` -1 when the start does not reach the goal); None when the run's
    termination condition cut the build."""
    occ = problem.map.occupancy
    h, w = occ.shape
    rule = GPPC if problem.collision == "gppc" else TOUCH
    (sx, sy), (gx, gy) = problem.start_point.fixed(), problem.goal_point.fixed()
    skey, gkey, snb, ns, gnb, ng = endpoint_table(occ, sx, sy, gx, gy, rule)
    nk = 2 * (h + 1) * (w + 1)
    ends = Ends(sx, sy, gx, gy, int(skey), int(gkey), snb, int(ns), gnb, int(ng), w + 1, nk)
    complete, keys, indptr, indices = build_lattice(occ, rule, int(radius), ends, stop.kernel())
    if not complete:
        return None
    p = keys >> 1
    x = (p % (w + 1)).astype(np.float64)
    y = (p // (w + 1)).astype(np.float64)
    for key, px, py in ((nk, sx, sy), (nk + 1, gx, gy)):
        at = np.flatnonzero(keys == key)
        x[at], y[at] = px / FP_ONE, py / FP_ONE
    dst = np.flatnonzero(keys == gkey)
    kind = "8-neighbour" if radius == 1 else f"radius-{radius}"
    return MoveGraph(
        indptr, indices, x, y, src=int(np.flatnonzero(keys == skey)[0]), dst=int(dst[0]) if dst.size else -1,
        kind=f"corner {kind} lattice",
    )  # fmt: skip
