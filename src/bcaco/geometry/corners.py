"""The exact segment and path tests between real points, for corner mode's two rules (SPEC §1).

Points are fixed-point integers (:mod:`.points`: ``X = x · 2^16``); cells outside the map count as blocked.
A segment ``P → Q`` is cut by the grid lines into pieces, each in one cell's open interior, or, for a
segment that runs along a grid line, on one unit edge. The crossings are ordered exactly, by comparing
``(X_line − Px)·|dy|`` with ``(Y_line − Py)·|dx|`` (a supercover traversal, as :mod:`.segment` does between
centres); where both coincide the segment passes through a lattice point, from one cell to the diagonal
one. The rules (``touch`` and ``gppc``; ``strict`` is not a corner-mode rule: every obstacle corner
touches its obstacle):

* ``touch``: SPEC §1's rule read as it is written — the segment enters no blocked cell's open interior.
  It may touch obstacle corners, pass through a lattice point where two blocked cells meet diagonally (as
  centre mode's ``touch`` does), and run along any grid line inside the map, even between two blocked
  cells: in corner mode a grid line is a corridor of zero width, and paths use it (on the paper's 20×20
  map the optimum from corner to corner, 28.5173, does; within the free cells alone it is 32.7581). On
  segments between cell centres this is exactly centre mode's ``touch`` (such a segment never runs along
  a grid line). For a robot, ``gppc`` is the rule that keeps it in the free cells.
* ``gppc``: the GPPC any-angle rule (gppc-dev/startkit-anyangle ``Problem_Definition.md`` and its
  ``validator/``): the segment lies in the union of the free cells taken as closed squares — no piece in a
  blocked cell's interior, no piece along an edge whose two cells are both blocked (the map border counts
  as blocked) — and it does not pass through a double corner (two blocked cells meeting diagonally, the
  other two free). A path may still bend at a double corner when both of its segments there lie in the
  same free quadrant, and a start or goal on a double corner leaves or arrives through the quadrant of its
  own cell, the one whose top-left corner it is (south-east: +x, +y); see :func:`path_check`. GPPC also
  wants consecutive points at least 0.01 apart (:data:`MIN_GPPC_SQUARED`: up to the points' rounding to
  2^-16).

Every answer is ``(code, a, b, c, d)``: :data:`FREE` or the first violation met going from ``P`` — a point
outside the map (``a, b`` = its fixed-point x, y), a blocked cell entered (row ``a``, column ``b``), an edge
between two blocked cells followed (cells ``(a, b)`` and ``(c, d)``), a double corner passed
(:data:`DOUBLE_CORNER`) or badly bent at (:data:`BEND`; lattice point ``x = a, y = b``), or two points too
close. Nothing is sampled, nothing is rounded. :mod:`.validation` turns the answers into messages.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .points import FP_BITS, FP_ONE, from_fixed, to_fixed

#: Rule codes of corner mode (:data:`bcaco.geometry.base.RULES` holds ``"touch"`` 0 and ``"gppc"`` 2).
TOUCH = 0
GPPC = 2

#: Answers of the tests (the first element of the tuple).
FREE = 0
OUTSIDE = 1
BLOCKED_CELL = 2
BLOCKED_EDGE = 3
DOUBLE_CORNER = 4
TOO_CLOSE = 5
SAME_POINT = 6
BEND = 7  # gppc, at a point on a double corner: a bend between its two free quadrants, or a bad end point
#: GPPC: consecutive points at least 0.01 apart.
MIN_GPPC_LENGTH = 0.01
#: The squared fixed-point length below which two consecutive points are too close under ``gppc``: 0.01
#: less the most that holding two points to 2^-16 (:mod:`.points`) can move them together (half a unit a
#: coordinate, √2 units in all), so that points written 0.01 apart pass — ``(1, 1)`` and ``(1.01, 1)``,
#: held 655 units apart where 0.01 is 655.36 — and 0.0099 apart (648.8 units) does not.
MIN_GPPC_SQUARED = (MIN_GPPC_LENGTH * FP_ONE - math.sqrt(2.0)) ** 2


@njit(cache=True, nogil=True, inline="always")
def blocked(occ, r, c):
    """Cell ``(r, c)`` is an obstacle or outside the map."""
    h, w = occ.shape
    if r < 0 or c < 0 or r >= h or c >= w:
        return True
    return occ[r, c] != 0


@njit(cache=True, nogil=True, inline="always")
def _floor_div(a, b):
    """``floor(a / b)`` for ``b > 0`` in integers."""
    q = a // b
    return q


@njit(cache=True, nogil=True, inline="always")
def _first_cell(p, d):
    """The row or column of the cell the segment enters first along one axis: from coordinate ``p``
    (fixed point) moving by ``d``; on a grid line a move to minus enters the cell before it."""
    k = p >> FP_BITS  # floor, also for negative values
    if d < 0 and (p & (FP_ONE - 1)) == 0:
        return k - 1
    return k


@njit(cache=True, nogil=True, inline="always")
def is_double_corner(occ, x, y):
    """The lattice point ``(x, y)`` (integers) is where two blocked cells meet diagonally, the other two
    free: 1 when the north-west and south-east cells are blocked, 2 when north-east and south-west are,
    else 0."""
    nw = blocked(occ, y - 1, x - 1)
    ne = blocked(occ, y - 1, x)
    sw = blocked(occ, y, x - 1)
    se = blocked(occ, y, x)
    if nw and se and not ne and not sw:
        return 1
    if ne and sw and not nw and not se:
        return 2
    return 0


@njit(cache=True, nogil=True)
def segment_check(occ, px, py, qx, qy, rule):
    """The segment between fixed-point points ``(px, py)`` and ``(qx, qy)`` under ``rule`` (:data:`TOUCH`
    or :data:`GPPC`): ``(FREE, 0, 0, 0, 0)`` or the first violation (see the module docstring). Both
    points must be inside the map and distinct (:func:`path_check` checks that)."""
    dx = qx - px
    dy = qy - py
    one = FP_ONE
    mask = one - 1
    gppc = rule == GPPC
    if dy == 0 and (py & mask) == 0:  # along a horizontal grid line
        j = py >> FP_BITS
        sx = 1 if dx > 0 else -1
        c = _first_cell(px, dx)
        edge = (c + 1) * one if sx > 0 else c * one  # the lattice point that ends this unit edge
        while True:
            if gppc and blocked(occ, j - 1, c) and blocked(occ, j, c):
                return BLOCKED_EDGE, j - 1, c, j, c
            if (edge - qx) * sx >= 0:  # the segment ends on this edge piece
                return FREE, 0, 0, 0, 0
            lx = edge >> FP_BITS
            if gppc and is_double_corner(occ, lx, j):
                return DOUBLE_CORNER, lx, j, 0, 0
            c += sx
            edge += sx * one
    if dx == 0 and (px & mask) == 0:  # along a vertical grid line
        i = px >> FP_BITS
        sy = 1 if dy > 0 else -1
        r = _first_cell(py, dy)
        edge = (r + 1) * one if sy > 0 else r * one
        while True:
            if gppc and blocked(occ, r, i - 1) and blocked(occ, r, i):
                return BLOCKED_EDGE, r, i - 1, r, i
            if (edge - qy) * sy >= 0:
                return FREE, 0, 0, 0, 0
            ly = edge >> FP_BITS
            if gppc and is_double_corner(occ, i, ly):
                return DOUBLE_CORNER, i, ly, 0, 0
            r += sy
            edge += sy * one
    # a general segment: pieces in cells' open interiors, crossings ordered exactly
    sx = 1 if dx > 0 else (-1 if dx < 0 else 0)
    sy = 1 if dy > 0 else (-1 if dy < 0 else 0)
    adx = abs(dx)
    ady = abs(dy)
    c = _first_cell(px, dx)
    r = _first_cell(py, dy)
    nx = (c + 1) * one if sx > 0 else c * one  # the next vertical grid line met (if sx != 0)
    ny = (r + 1) * one if sy > 0 else r * one
    while True:
        if blocked(occ, r, c):
            return BLOCKED_CELL, r, c, 0, 0
        # distances to the next lines along the move, and whether each lies at or beyond Q
        ax = (nx - px) * sx  # >= 0; the crossing's parameter is ax / adx
        ay = (ny - py) * sy
        x_done = sx == 0 or ax >= adx
        y_done = sy == 0 or ay >= ady
        if x_done and y_done:
            return FREE, 0, 0, 0, 0
        if y_done:
            cross = -1  # vertical line first
        elif x_done:
            cross = 1
        else:
            lhs = ax * ady  # compares ax / adx with ay / ady
            rhs = ay * adx
            cross = -1 if lhs < rhs else (1 if lhs > rhs else 0)
        if cross < 0:
            c += sx
            nx += sx * one
        elif cross > 0:
            r += sy
            ny += sy * one
        else:  # through the lattice point (nx, ny), into the diagonal cell
            if (
                gppc
                and blocked(occ, r, c + sx)
                and blocked(occ, r + sy, c)
                and not blocked(occ, r + sy, c + sx)
            ):
                return (
                    DOUBLE_CORNER,
                    nx >> FP_BITS,
                    ny >> FP_BITS,
                    0,
                    0,
                )  # (a blocked next cell: entered next)
            c += sx
            r += sy
            nx += sx * one
            ny += sy * one


@njit(cache=True, nogil=True, inline="always")
def _quadrant(dx, dy):
    """The closed quadrant a direction lies in, for a double corner's free cells: 0 north-east (dx >= 0,
    dy <= 0), 1 south-west, 2 north-west, 3 south-east; the rays between two quadrants go to the one whose
    cell lies beside them when the other is blocked — here, to both, as ``(q1, q2)`` when on a ray."""
    if dx > 0 and dy < 0:
        return 0
    if dx < 0 and dy > 0:
        return 1
    if dx < 0 and dy < 0:
        return 2
    if dx > 0 and dy > 0:
        return 3
    return -1  # on an axis: between two quadrants


@njit(cache=True, nogil=True, inline="always")
def _in_free_quadrant(kind, dx, dy):
    """Which free quadrant of a double corner of ``kind`` (:func:`is_double_corner`) the direction lies in:
    kind 1 (north-west and south-east blocked) has the free quadrants north-east (0) and south-west (1),
    kind 2 has north-west (2) and south-east (3); an axis ray lies in the one free quadrant it borders.
    -1: the direction points into a blocked quadrant (the segment test finds that first)."""
    q = _quadrant(dx, dy)
    if q >= 0:
        if kind == 1:
            return q if q <= 1 else -1
        return q if q >= 2 else -1
    # on an axis: the free quadrant on that side
    if kind == 1:  # free NE (dx >= 0, dy <= 0) and SW (dx <= 0, dy >= 0)
        return 0 if (dx > 0 or dy < 0) else 1
    return 3 if (dx > 0 or dy > 0) else 2  # free SE (dx >= 0, dy >= 0) and NW


@njit(cache=True, nogil=True, inline="always")
def _outside(occ, x, y):
    """The fixed-point point lies outside ``[0, W] × [0, H]``."""
    h, w = occ.shape
    return x < 0 or y < 0 or x > w * FP_ONE or y > h * FP_ONE


@njit(cache=True, nogil=True)
def _bend_ok(occ, xs, ys, k):
    """``gppc`` at point ``k`` of the path, whose segments are free: True unless the point is a double
    corner where an inner point's two segments lie in different free quadrants, or an end point's segment
    leaves or arrives outside the quadrant of its own cell (south-east) — the start kit's rule."""
    mask = FP_ONE - 1
    if (xs[k] & mask) != 0 or (ys[k] & mask) != 0:
        return True
    kind = is_double_corner(occ, xs[k] >> FP_BITS, ys[k] >> FP_BITS)
    if kind == 0:
        return True
    n = xs.shape[0]
    if k == 0 or k == n - 1:  # an end point: through its own cell, the south-east quadrant
        o = 1 if k == 0 else n - 2
        return _in_free_quadrant(kind, xs[o] - xs[k], ys[o] - ys[k]) == 3
    q0 = _in_free_quadrant(kind, xs[k - 1] - xs[k], ys[k - 1] - ys[k])
    q1 = _in_free_quadrant(kind, xs[k + 1] - xs[k], ys[k + 1] - ys[k])
    return q0 == q1 and q0 >= 0


@njit(cache=True, nogil=True)
def path_check(occ, xs, ys, rule):
    """The path through the fixed-point points ``(xs[k], ys[k])`` under ``rule``: ``(k, code, a, b, c,
    d)`` for its first violation, or ``(-1, FREE, 0, 0, 0, 0)``. ``k`` is the segment (from point ``k`` to
    ``k + 1``) for :data:`SAME_POINT`, :data:`TOO_CLOSE` and the answers of :func:`segment_check`, and the
    point for :data:`OUTSIDE` (``a, b`` = its fixed-point x, y) and :data:`BEND` (``a, b`` = the lattice
    point).

    Besides each segment's :func:`segment_check`: every point inside ``[0, W] × [0, H]``; consecutive
    points distinct (``gppc``: at least :data:`MIN_GPPC_LENGTH` apart, :data:`MIN_GPPC_SQUARED`); and with
    ``gppc``, at a double corner, an inner point's two segments in the same free quadrant and an end
    point's segment in the quadrant of its own cell (south-east) — the start kit's rule for starts and
    goals on double corners. Checked in path order: point 0, then for each segment ``k`` its end point,
    the segment itself and then the rule at point ``k`` (whose two segments are known free by then), and
    last the rule at the goal.
    """
    n = xs.shape[0]
    gppc = rule == GPPC
    if n > 0 and _outside(occ, xs[0], ys[0]):
        return 0, OUTSIDE, xs[0], ys[0], 0, 0
    for k in range(n - 1):
        if _outside(occ, xs[k + 1], ys[k + 1]):
            return k + 1, OUTSIDE, xs[k + 1], ys[k + 1], 0, 0
        dx = xs[k + 1] - xs[k]
        dy = ys[k + 1] - ys[k]
        if dx == 0 and dy == 0:
            return k, SAME_POINT, xs[k], ys[k], 0, 0
        if gppc and float(dx) * float(dx) + float(dy) * float(dy) < MIN_GPPC_SQUARED:
            return k, TOO_CLOSE, xs[k], ys[k], 0, 0
        code, a, b, c, d = segment_check(occ, xs[k], ys[k], xs[k + 1], ys[k + 1], rule)
        if code != FREE:
            return k, code, a, b, c, d
        if gppc and not _bend_ok(occ, xs, ys, k):
            return k, BEND, xs[k] >> FP_BITS, ys[k] >> FP_BITS, 0, 0
    if gppc and n >= 2 and not _bend_ok(occ, xs, ys, n - 1):
        return n - 1, BEND, xs[n - 1] >> FP_BITS, ys[n - 1] >> FP_BITS, 0, 0
    return -1, FREE, 0, 0, 0, 0


@njit(cache=True, nogil=True)
def point_free(occ, px, py, rule):
    """The fixed-point point lies in free space under ``rule``: inside the map, and under ``gppc`` in at
    least one free cell taken as a closed square (a lattice point: one of its four cells; a point on a grid
    line: one of its two), under ``touch`` in no blocked cell's open interior (every point of a grid line
    inside the map is free)."""
    h, w = occ.shape
    if px < 0 or py < 0 or px > w * FP_ONE or py > h * FP_ONE:
        return False
    mask = FP_ONE - 1
    c = px >> FP_BITS
    r = py >> FP_BITS
    on_x = (px & mask) == 0
    on_y = (py & mask) == 0
    if rule != GPPC and (on_x or on_y):
        return True
    for dr in range(2 if on_y else 1):
        for dc in range(2 if on_x else 1):
            if not blocked(occ, r - dr, c - dc):
                return True
    return False


def corner_masks(occ: np.ndarray, rule: int) -> np.ndarray:
    """``(H + 1, W + 1)`` uint8: at each lattice point, which of its four cells are blocked, as bits — 1
    north-west, 2 north-east, 4 south-west, 8 south-east — cells outside the map counted under ``gppc``
    (its rule takes them as blocked) and not under ``touch`` (there the map's border is a line paths may
    follow, and nothing bends around the outside)."""
    h, w = occ.shape
    pad = np.full((h + 2, w + 2), rule == GPPC, dtype=bool)
    pad[1:-1, 1:-1] = np.asarray(occ, dtype=bool)
    nw, ne, sw, se = pad[:-1, :-1], pad[:-1, 1:], pad[1:, :-1], pad[1:, 1:]
    return (nw * 1 + ne * 2 + sw * 4 + se * 8).astype(np.uint8)


def convex_corners(occ: np.ndarray, rule: int) -> tuple[np.ndarray, np.ndarray]:
    """``(xs, ys)``, the lattice points where a shortest path may bend, row-major (y, then x): under
    ``gppc`` the convex corners of the obstacles (exactly one of the four cells blocked, outside counted:
    a double corner is never passed, and within one free quadrant a path never needs to bend there); under
    ``touch`` every lattice point with a blocked cell beside it (a path may wrap around any blocked cell:
    along the grid lines between blocked cells too)."""
    masks = corner_masks(occ, rule)
    if rule == GPPC:
        keep = (masks == 1) | (masks == 2) | (masks == 4) | (masks == 8)
    else:
        keep = masks != 0
    ys, xs = np.nonzero(keep)
    return xs.astype(np.int64), ys.astype(np.int64)


def _double_quadrant(occ: np.ndarray, x: int, y: int, ox: int, oy: int) -> int:
    """At the fixed-point point ``(x, y)``: -2 when it is no double corner, else the free quadrant the
    direction toward ``(ox, oy)`` lies in (:func:`_in_free_quadrant`)."""
    mask = FP_ONE - 1
    if (x & mask) or (y & mask):
        return -2
    kind = is_double_corner(occ, x >> FP_BITS, y >> FP_BITS)
    if kind == 0:
        return -2
    return int(_in_free_quadrant(kind, ox - x, oy - y))


def prune_points(occ: np.ndarray, points, collision: str) -> tuple[tuple[float, float], ...]:
    """A valid polyline of real points with every vertex removed that a straight segment makes
    unnecessary, greedily from the start: from each kept point the segment goes to the farthest point of
    the run after it that it can reach directly (:func:`segment_check` under ``collision``). Never longer
    (triangle inequality), still valid: under ``gppc`` a segment that ends or starts at a double corner
    keeps the quadrant of the one it replaces there, so every bend stays in one free quadrant."""
    rule = GPPC if collision == "gppc" else TOUCH
    xs = [to_fixed(x) for x, _ in points]
    ys = [to_fixed(y) for _, y in points]
    n = len(xs)
    if n <= 2:
        return tuple((from_fixed(x), from_fixed(y)) for x, y in zip(xs, ys, strict=True))

    def reach(i: int, j: int) -> bool:
        if segment_check(occ, xs[i], ys[i], xs[j], ys[j], rule)[0] != FREE:
            return False
        if rule == GPPC:  # the same quadrant as the segments replaced, at both of its ends
            if _double_quadrant(occ, xs[i], ys[i], xs[j], ys[j]) != _double_quadrant(
                occ, xs[i], ys[i], xs[i + 1], ys[i + 1]
            ):
                return False
            if _double_quadrant(occ, xs[j], ys[j], xs[i], ys[i]) != _double_quadrant(
                occ, xs[j], ys[j], xs[j - 1], ys[j - 1]
            ):
                return False
            dx, dy = xs[j] - xs[i], ys[j] - ys[i]
            if float(dx) * dx + float(dy) * dy < MIN_GPPC_SQUARED:
                return False
        return True

    keep = [0]
    i = 0
    while i < n - 1:
        j = i + 1
        while j + 1 < n and reach(i, j + 1):
            j += 1
        keep.append(j)
        i = j
    return tuple((from_fixed(xs[k]), from_fixed(ys[k])) for k in keep)


@njit(cache=True, nogil=True, inline="always")
def _edge_value(occ, field, r1, c1, r2, c2):
    """The field along a grid-line piece between cells ``(r1, c1)`` and ``(r2, c2)``: the mean over the
    free ones of the two inside the map (a segment there runs on the free side's boundary), or over both
    when neither is free (``touch``'s corridors between blocked cells)."""
    h, w = occ.shape
    acc = 0.0
    k = 0
    for r, c in ((r1, c1), (r2, c2)):
        if 0 <= r < h and 0 <= c < w and occ[r, c] == 0:
            acc += field[r, c]
            k += 1
    if k == 0:
        for r, c in ((r1, c1), (r2, c2)):
            if 0 <= r < h and 0 <= c < w:
                acc += field[r, c]
                k += 1
    return acc / k if k else 1.0


@njit(cache=True, nogil=True)
def point_segment_cost(occ, field, px, py, qx, qy):
    """``∫ field ds`` along the segment between the fixed-point points ``(px, py)`` and ``(qx, qy)`` (a
    valid one: :func:`segment_check`): the pieces of :func:`segment_check`'s traversal, each inside one
    cell (its ``field``) or along a grid line (:func:`_edge_value`), by their exact order and their
    floating-point lengths. Between cell centres it is :func:`~.cost.segment_cost_kernel`'s integral."""
    dx = qx - px
    dy = qy - py
    one = FP_ONE
    mask = one - 1
    length = math.sqrt(float(dx) * float(dx) + float(dy) * float(dy)) / one
    if length == 0.0:
        return 0.0
    if (dy == 0 and (py & mask) == 0) or (dx == 0 and (px & mask) == 0):  # along a grid line
        horizontal = dy == 0
        p0, p1 = (px, qx) if horizontal else (py, qy)
        line = (py if horizontal else px) >> FP_BITS
        s = 1 if p1 > p0 else -1
        c = _first_cell(p0, p1 - p0)
        acc = 0.0
        at = p0
        while (p1 - at) * s > 0:
            edge = (c + 1) * one if s > 0 else c * one
            end = edge if (edge - p1) * s < 0 else p1
            if horizontal:
                v = _edge_value(occ, field, line - 1, c, line, c)
            else:
                v = _edge_value(occ, field, c, line - 1, c, line)
            acc += abs(end - at) / one * v
            at = end
            c += s
        return acc
    sx = 1 if dx > 0 else (-1 if dx < 0 else 0)
    sy = 1 if dy > 0 else (-1 if dy < 0 else 0)
    adx = abs(dx)
    ady = abs(dy)
    c = _first_cell(px, dx)
    r = _first_cell(py, dy)
    nx = (c + 1) * one if sx > 0 else c * one
    ny = (r + 1) * one if sy > 0 else r * one
    t_prev = 0.0
    acc = 0.0
    while True:
        ax = (nx - px) * sx
        ay = (ny - py) * sy
        x_done = sx == 0 or ax >= adx
        y_done = sy == 0 or ay >= ady
        if x_done and y_done:
            acc += (1.0 - t_prev) * field[r, c]
            return acc * length
        if y_done:
            cross = -1
        elif x_done:
            cross = 1
        else:
            lhs = ax * ady
            rhs = ay * adx
            cross = -1 if lhs < rhs else (1 if lhs > rhs else 0)
        t = ax / adx if cross <= 0 else ay / ady
        acc += (t - t_prev) * field[r, c]
        t_prev = t
        if cross <= 0:
            c += sx
            nx += sx * one
        if cross >= 0:
            r += sy
            ny += sy * one


@njit(cache=True, nogil=True)
def edge_point_costs(occ, field, indptr, indices, xs, ys):
    """:func:`point_segment_cost` of every CSR edge between the fixed-point points ``(xs[i], ys[i])``."""
    out = np.empty(indices.shape[0], dtype=np.float64)
    for i in range(indptr.shape[0] - 1):
        for e in range(indptr[i], indptr[i + 1]):
            j = indices[e]
            out[e] = point_segment_cost(occ, field, xs[i], ys[i], xs[j], ys[j])
    return out
