"""The numba kernels of the corner-mode searches: "astar" and "theta-star" on the 8-connected lattice.

**The graph.** Nodes are the lattice points ``(x, y)`` (integers, ``0 ≤ x ≤ W``, ``0 ≤ y ≤ H``) and the
start and goal when they are no lattice points. A lattice point moves to its 8 lattice neighbours: a unit
step runs along one edge (``gppc``: valid unless both cells beside it are blocked; ``touch``: valid inside
the map), a diagonal one crosses one cell (valid when it is free) — exactly what
:func:`~bcaco.geometry.corners.segment_check` decides for these segments, read here from a padded copy of
the grid. A non-lattice endpoint is joined to the corners of the free cells that hold it (of both cells on
a grid line; under ``touch`` a point on a grid line also to its edge's two ends), and the two endpoints to
each other when one cell holds both, wherever ``segment_check`` finds the segment valid (and, under
``gppc``, at least :data:`~bcaco.geometry.corners.MIN_GPPC_LENGTH` long).

**Double corners** (``gppc``). A path may bend at a lattice point where two blocked cells meet
diagonally only within one free quadrant, and a start or goal there leaves or arrives through its own
cell's quadrant, south-east (:func:`~bcaco.geometry.corners.path_check`). So the search expands such a
node only into the quadrant it was entered from (the start: south-east), offers such a goal only a
segment arriving from south-east, and Theta*'s shortcut from ``parent(u)`` keeps the quadrant
``parent(u)`` was entered from. Turning inside one quadrant is never shorter than the one move that
skips the corner (it stays in the quadrant's free cell), so A* loses nothing by keeping one entry per
node: its paths are the shortest valid lattice paths.

**The searches.** A*: lattice moves cost 1 and sqrt 2, an endpoint's segments their length (with graded
costs each move its exact cost integral, :func:`~bcaco.geometry.corners.point_segment_cost`); the heuristic
is the octile distance to the goal, or to a non-lattice goal the least of octile distance to one of its
corners plus that corner's segment (consistent, and exact on an empty map). Basic Theta* (Nash et al.
2007): when ``u`` offers ``v`` a path it first tries the segment from ``parent(u)`` (checked exactly by
``segment_check``), else the move from ``u``; its heuristic is the Euclidean distance. Both run on the
search state and binary heap of :mod:`._search` (same tie-breaking: smaller f, larger g, earlier offer),
resumable in batches like :func:`._grid.astar_run`.

Node ids: lattice point ``(x, y)`` is ``y·(W + 2) + x`` — the padded index of its north-west cell, so its
four cells are ``flat[v]``, ``flat[v + 1]``, ``flat[v + W + 2]``, ``flat[v + W + 3]`` of the
:func:`._search.padded` grid (column ``W + 1`` is never reached) — then the start and the goal.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..geometry.corners import (
    FREE,
    GPPC,
    MIN_GPPC_LENGTH,
    _in_free_quadrant,
    blocked,
    point_segment_cost,
    segment_check,
)
from ..geometry.points import FP_BITS, FP_ONE
from ._search import (
    CLOSED,
    EXHAUSTED,
    FOUND,
    META,
    NO_FIELD,
    NODE_BYTES,
    OPEN,
    RUNNING,
    SQRT2,
    _before,
    _sift_down,
    alloc_search,
    fill_padded,
    grid_of,
    init_search,
    octile,
    open_start,
    search_of,
    trace,
)

#: The endpoint table (int64, :data:`ENDS` entries) :func:`lattice_begin` fills: the start and goal nodes,
#: their fixed-point coordinates, whether the start–goal segment is an edge, each non-lattice endpoint's
#: corners (count, then up to :data:`MAX_CORNERS` node ids), the padded width and the lattice's node count.
START, GOAL, SX, SY, GX, GY, DIRECT, NS, S0 = 0, 1, 2, 3, 4, 5, 6, 7, 8
MAX_CORNERS = 6
NG = S0 + MAX_CORNERS
G0 = NG + 1
WW = G0 + MAX_CORNERS
NLAT = WW + 1
ENDS = NLAT + 1
#: The 8 lattice moves (dy, dx), in :mod:`._search`'s order.
DY = (-1, -1, -1, 0, 0, 1, 1, 1)
DX = (-1, 0, 1, -1, 1, -1, 0, 1)
#: Squared :data:`~bcaco.geometry.corners.MIN_GPPC_LENGTH` in fixed point, as ``path_check`` compares it.
MIN_SQ = (MIN_GPPC_LENGTH * FP_ONE) ** 2
#: Lattice expansions per :func:`lattice_expand` call between two checks of the termination condition.
LATTICE_BATCH = 2**16


def lattice_nodes(shape: tuple[int, int]) -> int:
    """Nodes of the corner-mode search on a map of ``shape``: the padded lattice and the two endpoints."""
    h, w = shape
    return (h + 1) * (w + 2) + 2


def lattice_buffer(shape: tuple[int, int]) -> np.ndarray:
    """The search buffer of a corner-mode search on a map of ``shape``, with room for the padded grid."""
    h, w = shape
    return alloc_search(lattice_nodes(shape), (h + 2) * (w + 2))


@njit(cache=True, nogil=True, inline="always")
def node_fixed(v, ends):
    """The fixed-point coordinates of node ``v``."""
    ww, nlat = ends[WW], ends[NLAT]
    if v < nlat:
        return (v % ww) << FP_BITS, (v // ww) << FP_BITS
    if v == nlat:
        return ends[SX], ends[SY]
    return ends[GX], ends[GY]


@njit(cache=True, nogil=True, inline="always")
def double_kind(flat, v, ww, nlat):
    """:func:`~bcaco.geometry.corners.is_double_corner` of node ``v`` read from the padded grid (0 for an
    endpoint node)."""
    if v >= nlat:
        return 0
    nw, ne, sw, se = flat[v], flat[v + 1], flat[v + ww], flat[v + ww + 1]
    if nw and se and not ne and not sw:
        return 1
    if ne and sw and not nw and not se:
        return 2
    return 0


@njit(cache=True, nogil=True, inline="always")
def _dist(ax, ay, bx, by):
    """Euclidean distance in grid units between two fixed-point points."""
    dx = (bx - ax) / FP_ONE
    dy = (by - ay) / FP_ONE
    return np.sqrt(dx * dx + dy * dy)


@njit(cache=True, nogil=True)
def _endpoint_corners(occ, px, py, rule, ww, ends, at):
    """Write to ``ends[at:]`` the corners of the free cells holding the non-lattice point ``(px, py)`` that
    it reaches by a valid segment (under ``gppc`` at least :data:`MIN_SQ` long); returns their number."""
    mask = FP_ONE - 1
    c = px >> FP_BITS
    r = py >> FP_BITS
    k = 0
    for dr in range(2 if (py & mask) == 0 else 1):
        for dc in range(2 if (px & mask) == 0 else 1):
            rr, cc = r - dr, c - dc
            if blocked(occ, rr, cc) and (rule == GPPC or ((py & mask) != 0 and (px & mask) != 0)):
                continue  # (touch: a point on a grid line also reaches the ends of its edge, any cells)
            for cy in range(rr, rr + 2):
                for cx in range(cc, cc + 2):
                    v = cy * ww + cx
                    seen = False
                    for j in range(k):
                        seen = seen or ends[at + j] == v
                    if seen or not _segment_ok(occ, px, py, cx << FP_BITS, cy << FP_BITS, rule):
                        continue
                    ends[at + k] = v
                    k += 1
    return k


@njit(cache=True, nogil=True, inline="always")
def _segment_ok(occ, px, py, qx, qy, rule):
    """The segment is valid under ``rule``, and under ``gppc`` long enough (:data:`MIN_SQ`)."""
    if rule == GPPC:
        dx, dy = float(qx - px), float(qy - py)
        if dx * dx + dy * dy < MIN_SQ:
            return False
    return segment_check(occ, px, py, qx, qy, rule)[0] == FREE


@njit(cache=True, nogil=True)
def _share_free_cell(occ, px, py, qx, qy):
    """Some cell, taken as a closed square, holds both fixed-point points (whether the segment between
    them is valid, blocked cell or not, is the segment test's to say)."""
    mask = FP_ONE - 1
    c = px >> FP_BITS
    r = py >> FP_BITS
    for dr in range(2 if (py & mask) == 0 else 1):
        for dc in range(2 if (px & mask) == 0 else 1):
            rr, cc = r - dr, c - dc
            if cc << FP_BITS <= qx <= (cc + 1) << FP_BITS and rr << FP_BITS <= qy <= (rr + 1) << FP_BITS:
                return True
    return False


@njit(cache=True, nogil=True)
def lattice_begin(occ, buf, ends, sx, sy, gx, gy, rule):
    """Set up in ``buf`` (:func:`lattice_buffer`) the search from the fixed-point start ``(sx, sy)`` to
    the goal ``(gx, gy)`` under ``rule`` and fill ``ends`` (:data:`ENDS` int64): the padded grid, the
    endpoints' nodes and corners, the start open."""
    h, w = occ.shape
    ww = w + 2
    nlat = (h + 1) * ww
    n = nlat + 2
    pad = (h + 2) * ww
    s = init_search(buf, n, pad)
    fill_padded(occ, grid_of(buf))
    mask = FP_ONE - 1
    ends[:] = 0
    ends[WW], ends[NLAT] = ww, nlat
    ends[SX], ends[SY], ends[GX], ends[GY] = sx, sy, gx, gy
    start_lattice = (sx & mask) == 0 and (sy & mask) == 0
    goal_lattice = (gx & mask) == 0 and (gy & mask) == 0
    ends[START] = (sy >> FP_BITS) * ww + (sx >> FP_BITS) if start_lattice else nlat
    ends[GOAL] = (gy >> FP_BITS) * ww + (gx >> FP_BITS) if goal_lattice else nlat + 1
    if not start_lattice:
        ends[NS] = _endpoint_corners(occ, sx, sy, rule, ww, ends, S0)
    if not goal_lattice:
        ends[NG] = _endpoint_corners(occ, gx, gy, rule, ww, ends, G0)
        if not start_lattice and _share_free_cell(occ, sx, sy, gx, gy):
            ends[DIRECT] = 1 if _segment_ok(occ, sx, sy, gx, gy, rule) else 0
    open_start(s, ends[START], _dist(sx, sy, gx, gy))


@njit(cache=True, nogil=True)
def lattice_expand(occ, buf, ends, rule, any_angle, budget, field, order):
    """A* (``any_angle=False``) or basic Theta* (True) on the lattice graph of the module docstring,
    resumable: expands at most about ``budget`` nodes of the search in ``buf`` (from :func:`lattice_begin`
    with ``ends``; a Theta* line of sight counts one node per 16 cells of its span) and returns its state,
    :data:`._search.RUNNING` (call again), ``FOUND`` or ``EXHAUSTED``. Closed nodes are never reopened.
    ``order`` (int32, empty or one entry a node, :func:`lattice_nodes`) receives each expanded node id in
    expansion order (:func:`lattice_points` gives their points).

    ``field`` (float64 (H, W), or empty: cost-blind) is the graded-cost multiplier ``1 + w·cost``: a move
    then costs its exact integral (:func:`~bcaco.geometry.corners.point_segment_cost`) instead of its
    length, and Theta* offers both the shortcut and the move via ``u`` (the straight line need not be the
    cheaper); the heuristics stay admissible and consistent (a segment costs at least its length)."""
    hf, hg, hq, hv, pos, gs, parent, _nd, flag, meta = search_of(buf)
    flat = grid_of(buf)
    size, count, expanded = meta[0], meta[1], meta[2]
    ww, nlat = ends[WW], ends[NLAT]
    start, goal = ends[START], ends[GOAL]
    gxf, gyf = ends[GX] / FP_ONE, ends[GY] / FP_ONE
    gppc = rule == GPPC
    costs = field.shape[0] > 0
    nh = nlat // ww - 1  # the map's height H: lattice rows 0..H
    goal_kind = double_kind(flat, goal, ww, nlat) if gppc else 0
    # A*'s heuristic targets: the goal, or a non-lattice goal's corners with their segments' lengths
    ng = ends[NG]
    nt = 1 if goal < nlat else ng
    tx = np.empty(max(nt, 1), np.float64)
    ty = np.empty_like(tx)
    td = np.zeros_like(tx)
    for j in range(nt):
        t = goal if goal < nlat else ends[G0 + j]
        tx[j], ty[j] = t % ww, t // ww
        if goal >= nlat:
            td[j] = _dist(tx[j] * FP_ONE, ty[j] * FP_ONE, ends[GX], ends[GY])
    succ = np.empty(MAX_CORNERS + 8, np.int64)
    step = np.empty(MAX_CORNERS + 8, np.float64)
    record = order.shape[0] > 0
    done = 0
    state = EXHAUSTED
    while size > 0:
        if done >= budget:
            state = RUNNING
            break
        # pop the first node (the heap steps written out, as in _search.best_first)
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
        flag[u] = CLOSED
        if record:
            order[expanded] = u
        expanded += 1
        done += 1
        if u == goal:
            state = FOUND
            break
        gu, pu = gs[u], parent[u]
        ux, uy = node_fixed(u, ends)
        # the successors, with the lengths of their moves
        m = 0
        if u < nlat:
            for k in range(8):
                dy, dx = DY[k], DX[k]
                a = u + (ww if dy > 0 else 0) + (1 if dx > 0 else 0)  # the cell a diagonal crosses
                if dx != 0 and dy != 0:  # a diagonal step through the cell it crosses
                    ok = not flat[a]
                elif not gppc:  # touch: a grid line inside the map is free
                    nx, ny = u % ww + dx, u // ww + dy
                    ok = 0 <= nx <= ww - 2 and 0 <= ny <= nh
                elif dy == 0:  # a unit step along a horizontal grid line: the cells north and south of it
                    ok = not (flat[u + (1 if dx > 0 else 0)] and flat[u + ww + (1 if dx > 0 else 0)])
                else:  # along a vertical one: the cells west and east of it
                    ok = not (flat[u + (ww if dy > 0 else 0)] and flat[u + (ww if dy > 0 else 0) + 1])
                if ok:
                    succ[m] = u + dy * ww + dx
                    step[m] = 1.0 if dy == 0 or dx == 0 else SQRT2
                    m += 1
            for j in range(ng):
                if ends[G0 + j] == u:
                    succ[m] = goal
                    step[m] = _dist(ux, uy, ends[GX], ends[GY])
                    m += 1
        else:  # the non-lattice start
            for j in range(ends[NS]):
                v = ends[S0 + j]
                succ[m] = v
                step[m] = _dist(ux, uy, (v % ww) << FP_BITS, (v // ww) << FP_BITS)
                m += 1
            if ends[DIRECT]:
                succ[m] = goal
                step[m] = _dist(ux, uy, ends[GX], ends[GY])
                m += 1
        # gppc: the quadrant a bend at u (and at parent(u), for a shortcut) must stay in (-2: any)
        ku = double_kind(flat, u, ww, nlat) if gppc else 0
        qu = -2
        if ku != 0:
            if u == start:
                qu = 3
            else:
                px, py = node_fixed(pu, ends)
                qu = _in_free_quadrant(ku, px - ux, py - uy)
        shortcut = any_angle and pu != u
        kp = qp = 0
        pux = puy = 0
        gp = 0.0
        if shortcut:
            pux, puy = node_fixed(pu, ends)
            gp = gs[pu]
            kp = double_kind(flat, pu, ww, nlat) if gppc else 0
            qp = -2
            if kp != 0:
                if pu == start:
                    qp = 3
                else:
                    ppx, ppy = node_fixed(parent[pu], ends)
                    qp = _in_free_quadrant(kp, ppx - pux, ppy - puy)
        for j in range(m):
            v = succ[j]
            if flag[v] == CLOSED:
                continue
            is_open = flag[v] == OPEN
            vx, vy = node_fixed(v, ends)
            arrive_kind = goal_kind if v == goal else 0
            gv = gu + (point_segment_cost(occ, field, ux, uy, vx, vy) if costs else step[j])
            edge = (ku == 0 or _in_free_quadrant(ku, vx - ux, vy - uy) == qu) and (
                arrive_kind == 0 or _in_free_quadrant(arrive_kind, ux - vx, uy - vy) == 3
            )
            par = u
            if shortcut:
                if is_open and parent[v] == pu:
                    continue  # v's path is the shortcut already (valid, and as short)
                d = _dist(pux, puy, vx, vy)
                g2 = gp + d
                if is_open and gs[v] <= g2 and (gs[v] <= gv or not edge):
                    continue  # neither offer could improve v: no line of sight to test
                if (kp == 0 or _in_free_quadrant(kp, vx - pux, vy - puy) == qp) and (
                    arrive_kind == 0 or _in_free_quadrant(arrive_kind, pux - vx, puy - vy) == 3
                ):
                    done += max(abs(vx - pux), abs(vy - puy)) >> (FP_BITS + 4)
                    if _segment_ok(occ, pux, puy, vx, vy, rule):
                        if costs:  # the shortcut's cost, offered only where it beats the move via u
                            g2 = gp + point_segment_cost(occ, field, pux, puy, vx, vy)
                            if not edge or g2 < gv:
                                par = pu
                                gv = g2
                                edge = True
                        else:
                            par = pu
                            gv = g2
                            edge = True
            if not edge or (is_open and gv >= gs[v]):
                continue
            if any_angle:
                ex, ey = vx / FP_ONE - gxf, vy / FP_ONE - gyf
                hh = np.sqrt(ex * ex + ey * ey)
            elif v == goal:
                hh = 0.0
            else:
                x, y = v % ww, v // ww
                hh = np.inf
                for t in range(nt):
                    e = octile(y, x, ty[t], tx[t]) + td[t]
                    if e < hh:
                        hh = e
            parent[v] = par
            f = gv + hh
            gs[v] = gv
            if is_open:  # re-key in place: up (down if only rounding made the key no better)
                i = j = pos[v]
            else:
                flag[v] = OPEN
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


@njit(cache=True, nogil=True)
def lattice_trace(buf, ends):
    """The node ids of a finished search's path, start to goal (empty when it found none)."""
    s = search_of(buf)
    if s.meta[3] != FOUND:
        return np.empty(0, np.int32)
    return trace(s.parent, ends[START], ends[GOAL])


@njit(cache=True, nogil=True)
def lattice_points(ends, n):
    """``(xs, ys)``: the points (float64, grid units) of the nodes ``0 .. n-1`` of the search whose endpoint
    table is ``ends`` (the padding column's ids get points off the map, which no search expands)."""
    xs = np.empty(n, np.float64)
    ys = np.empty(n, np.float64)
    for v in range(n):
        x, y = node_fixed(v, ends)
        xs[v] = x / FP_ONE
        ys[v] = y / FP_ONE
    return xs, ys


@njit(cache=True, nogil=True)
def lattice_path(buf, ends):
    """``(xs, ys)``: the fixed-point points of a finished search's path, start to goal (empty when it
    found none)."""
    nodes = lattice_trace(buf, ends)
    xs = np.empty(nodes.shape[0], np.int64)
    ys = np.empty(nodes.shape[0], np.int64)
    for i in range(nodes.shape[0]):
        xs[i], ys[i] = node_fixed(nodes[i], ends)
    return xs, ys


@njit(cache=True, nogil=True)
def lattice_search(occ, sx, sy, gx, gy, rule, any_angle):
    """The whole search in one call: ``(xs, ys, expanded)`` (empty arrays when there is no path)."""
    h, w = occ.shape
    n = (h + 1) * (w + 2) + 2
    buf = np.empty(8 * META + NODE_BYTES * n + (h + 2) * (w + 2), np.uint8)
    ends = np.empty(ENDS, np.int64)
    lattice_begin(occ, buf, ends, sx, sy, gx, gy, rule)
    lattice_expand(occ, buf, ends, rule, any_angle, np.iinfo(np.int64).max, NO_FIELD, np.empty(0, np.int32))
    xs, ys = lattice_path(buf, ends)
    return xs, ys, search_of(buf).meta[2]
