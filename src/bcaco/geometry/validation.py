"""The exact check of a path given as real points, with the first violation explained (``bcaco validate``).

:func:`validate_points` takes any polyline of points ``(x, y)`` (grid units; our corner-mode answers,
centre-mode paths as their cell centres, another planner's output) and a collision rule:

* ``gppc`` and ``touch``: corner mode's rules, decided by :func:`.corners.path_check` on the points held
  to 2^-16 grid units (:mod:`.points`), in path order;
* ``strict``: centre mode's rule, for paths whose every point is a cell centre (else an
  :class:`~bcaco.errors.InputError`), each segment decided by :func:`.segment.segment_free_kernel`.

It returns ``None`` for a valid path or the first :class:`Violation`, whose :meth:`~Violation.message`
names the segment or point and the cell, edge or lattice point it violates. Nothing is sampled.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from . import corners
from .base import STRICT
from .points import FP_ONE, MAX_SIDE, from_fixed, to_fixed
from .segment import segment_free_kernel

#: The collision rules a path of points is validated under.
VALIDATION_RULES = ("gppc", "touch", "strict")

#: :attr:`Violation.kind` values; the first group is about one point (:attr:`Violation.index` is the
#: point), the second about a segment (the index of its first point).
OUTSIDE = "outside"  # the point lies outside [0, W] x [0, H]
BLOCKED_POINT = "blocked_point"  # a one-point path whose point lies in no free cell
BEND = "bend"  # gppc: an inner point on a double corner between its two free quadrants
ENDPOINT = "endpoint"  # gppc: a start or goal on a double corner, not through its own cell's quadrant
BLOCKED_CELL = "blocked_cell"  # the segment enters a blocked cell's interior
BLOCKED_EDGE = "blocked_edge"  # the segment runs along an edge between two blocked cells
DOUBLE_CORNER = "double_corner"  # gppc: the segment passes through a double corner
CORNER_TOUCH = "corner_touch"  # strict: the segment touches a blocked cell at one of its corners
TOO_CLOSE = "too_close"  # gppc: the segment is shorter than 0.01
SAME_POINT = "same_point"  # the segment's two points coincide
POINT_KINDS = (OUTSIDE, BLOCKED_POINT, BEND, ENDPOINT)


def _num(v: float) -> str:
    return f"{v:.10g}"


def _xy(p: tuple[float, float]) -> str:
    return f"({_num(p[0])}, {_num(p[1])})"


def _cell(cell: tuple[int, int]) -> str:
    return f"(row {cell[0]}, col {cell[1]})"


@dataclass(frozen=True)
class Violation:
    """The first violation of a path: what (:attr:`kind`), where (:attr:`index`: the point, or the segment
    from point ``index`` to ``index + 1``), the points' held coordinates (:attr:`points`: the point, or the
    segment's two), the cells ``(row, col)`` concerned (:attr:`cells`) and the lattice point ``(x, y)``
    (:attr:`corner`); :attr:`size` is the map's ``(W, H)``."""

    kind: str
    index: int
    points: tuple[tuple[float, float], ...]
    size: tuple[int, int]
    cells: tuple[tuple[int, int], ...] = ()
    corner: tuple[int, int] | None = None
    last: bool = False  # ENDPOINT: the point is the goal (else the start)

    def message(self) -> str:
        """One line, e.g. ``segment 3 (12.5, 4) -> (20, 9) enters blocked cell (row 5, col 14)``."""
        k, kind = self.index, self.kind
        if kind in POINT_KINDS:
            where = f"point {k} {_xy(self.points[0])}"
        else:
            where = f"segment {k} {_xy(self.points[0])} -> {_xy(self.points[1])}"
        if kind == OUTSIDE:
            w, h = self.size
            return f"{where} is outside the {w}x{h} map (x in 0..{w}, y in 0..{h})"
        if kind == BLOCKED_POINT:
            return f"{where} lies in no free cell"
        x, y = self.corner if self.corner is not None else (0, 0)
        if kind == BEND:
            return f"{where} bends at the double corner ({x}, {y}) from one free quadrant into the other"
        if kind == ENDPOINT:
            role, move = ("goal", "arrives") if self.last else ("start", "leaves")
            if self.cells:  # its own cell is blocked
                return (
                    f"{where}, the {role}, is the double corner ({x}, {y}) whose own cell "
                    f"{_cell(self.cells[0])} is blocked: the gppc rule admits no start or goal there"
                )
            return (
                f"{where}, the {role}, is the double corner ({x}, {y}) and {move} through another quadrant "
                "than its own cell's (the south-east one, toward +x, +y)"
            )
        if kind == BLOCKED_CELL:
            return f"{where} enters blocked cell {_cell(self.cells[0])}"
        if kind == BLOCKED_EDGE:
            w, h = self.size
            inside = [(r, c) for r, c in self.cells if 0 <= r < h and 0 <= c < w]
            if len(inside) == 1:
                return f"{where} runs along the map border beside blocked cell {_cell(inside[0])}"
            (r0, c0), (r1, c1) = self.cells
            return f"{where} runs along the edge between blocked cells ({r0},{c0}) and ({r1},{c1})"
        if kind == DOUBLE_CORNER:
            return f"{where} passes through the double corner at ({x}, {y})"
        if kind == CORNER_TOUCH:
            return f"{where} touches blocked cell {_cell(self.cells[0])} at its corner ({x}, {y}) (strict)"
        if kind == TOO_CLOSE:
            return f"{where}: points {k} and {k + 1} are less than {corners.MIN_GPPC_LENGTH:g} apart"
        if kind == SAME_POINT:
            return f"{where}: points {k} and {k + 1} are the same point"
        raise ValueError(f"unknown violation kind {kind!r}")


def points_array(points: Iterable) -> np.ndarray:
    """``points`` (pairs, :class:`~.points.Point` values or an ``(N, 2)`` array) as an ``(N, 2)`` float
    array; an :class:`InputError` for anything else or a coordinate that is not a finite number."""
    try:
        p = np.asarray([tuple(pt) for pt in points], dtype=float)
    except (TypeError, ValueError):
        raise InputError("points must be pairs (x, y) of numbers") from None
    if p.size == 0:
        return p.reshape(0, 2)
    if p.ndim != 2 or p.shape[1] != 2:
        raise InputError("points must be pairs (x, y) of numbers")
    bad = np.flatnonzero(~np.isfinite(p).all(axis=1))
    if bad.size:
        k = int(bad[0])
        raise InputError(f"point {k} ({p[k, 0]}, {p[k, 1]}) has a coordinate that is not a finite number")
    return p


def _fixed(v: float) -> int:
    """A coordinate in fixed point; one far beyond every map is kept just beyond it (outside, at a centre's
    half unit)."""
    return to_fixed(min(max(v, -1.5), MAX_SIDE + 1.5))


def _held(fixed: int, v: float) -> float:
    """The coordinate ``v`` as the check holds it (its multiple of 2^-16), or as given where
    :func:`_fixed` kept it just beyond the largest map."""
    return from_fixed(int(fixed)) if -1.5 <= v <= MAX_SIDE + 1.5 else float(v)


def validate_points(
    occupancy: np.ndarray, points: Sequence | np.ndarray, collision: str = "gppc"
) -> Violation | None:
    """The first :class:`Violation` of the polyline ``points`` (``(x, y)`` in grid units) on the map
    ``occupancy`` (True = obstacle) under ``collision`` (``"gppc"``, ``"touch"`` or ``"strict"``; see the
    module docstring), or ``None`` when it is valid. A one-point path is valid when its point lies in
    free space. :class:`InputError`: no points, a coordinate that is no finite number, an unknown rule, a
    map too large for exact points, or under ``strict`` a point that is no cell centre.

    >>> import numpy as np
    >>> occ = np.array([[0, 1], [1, 0]], dtype=bool)
    >>> validate_points(occ, [(0, 0), (2, 2)], "touch") is None
    True
    >>> validate_points(occ, [(0, 0), (2, 2)], "gppc").message()
    'segment 0 (0, 0) -> (2, 2) passes through the double corner at (1, 1)'
    """
    if collision not in VALIDATION_RULES:
        raise InputError(f"unknown collision rule {collision!r}; valid: {', '.join(VALIDATION_RULES)}")
    occ = np.asarray(occupancy, dtype=bool)
    if occ.ndim != 2:
        raise InputError(f"the map must be a 2-D occupancy array, got shape {occ.shape}")
    h, w = occ.shape
    if max(h, w) > MAX_SIDE:
        raise InputError(f"a {w}x{h} map is larger than exact points allow ({MAX_SIDE} cells a side)")
    p = points_array(points)
    if len(p) == 0:
        raise InputError("the path has no points")
    xs = np.array([_fixed(v) for v in p[:, 0]], dtype=np.int64)
    ys = np.array([_fixed(v) for v in p[:, 1]], dtype=np.int64)
    held = [(_held(x, v), _held(y, u)) for x, y, v, u in zip(xs, ys, p[:, 0], p[:, 1], strict=True)]
    if collision == "strict":
        return _validate_centres(occ, xs, ys, held, p)
    rule = corners.GPPC if collision == "gppc" else corners.TOUCH
    if len(p) == 1:
        if corners.path_check(occ, xs, ys, rule)[0] >= 0:
            return Violation(OUTSIDE, 0, (held[0],), (w, h))
        if not corners.point_free(occ, xs[0], ys[0], rule):
            return Violation(BLOCKED_POINT, 0, (held[0],), (w, h))
        return None
    k, code, a, b, c, d = (int(v) for v in corners.path_check(occ, xs, ys, rule))
    return None if k < 0 else _violation(occ, held, k, code, (a, b, c, d))


def _violation(occ: np.ndarray, held, k: int, code: int, abcd: tuple[int, int, int, int]) -> Violation:
    """The :class:`Violation` of :func:`.corners.path_check`'s answer ``(k, code, *abcd)``."""
    h, w = occ.shape
    a, b, c, d = abcd
    size = (w, h)
    if code == corners.OUTSIDE:
        return Violation(OUTSIDE, k, (held[k],), size)
    if code == corners.BEND:
        n = len(held)
        if k not in (0, n - 1):
            return Violation(BEND, k, (held[k],), size, corner=(a, b))
        own = (b, a)  # the cell whose top-left corner the point is
        cells = (own,) if corners.is_double_corner(occ, a, b) == 1 else ()
        return Violation(ENDPOINT, k, (held[k],), size, cells=cells, corner=(a, b), last=k == n - 1)
    seg = (held[k], held[k + 1])
    if code == corners.BLOCKED_CELL:
        return Violation(BLOCKED_CELL, k, seg, size, cells=((a, b),))
    if code == corners.BLOCKED_EDGE:
        return Violation(BLOCKED_EDGE, k, seg, size, cells=((a, b), (c, d)))
    if code == corners.DOUBLE_CORNER:
        return Violation(DOUBLE_CORNER, k, seg, size, corner=(a, b))
    if code == corners.TOO_CLOSE:
        return Violation(TOO_CLOSE, k, seg, size)
    if code == corners.SAME_POINT:
        return Violation(SAME_POINT, k, seg, size)
    raise ValueError(f"unknown path_check code {code}")


def _validate_centres(occ: np.ndarray, xs: np.ndarray, ys: np.ndarray, held, given) -> Violation | None:
    """``strict``: every point a cell centre (held to 2^-16; ``given`` names a point that is none), each
    segment free by the exact centre test."""
    h, w = occ.shape
    half = FP_ONE // 2
    for k, (x, y) in enumerate(zip(xs, ys, strict=True)):
        if (int(x) - half) % FP_ONE or (int(y) - half) % FP_ONE:
            raise InputError(
                f"point {k} {_xy(given[k])} is no cell centre: collision strict checks paths between cell "
                "centres (c + 0.5, r + 0.5); use gppc or touch for other points"
            )
    cells = [(int(y) // FP_ONE, int(x) // FP_ONE) for x, y in zip(xs, ys, strict=True)]
    for k, (r, c) in enumerate(cells):  # in path order: point k, then segment k - 1
        if not (0 <= r < h and 0 <= c < w):
            return Violation(OUTSIDE, k, (held[k],), (w, h))
        if k == 0:
            continue
        (r0, c0), seg = cells[k - 1], (held[k - 1], held[k])
        if (r0, c0) == (r, c):
            return Violation(SAME_POINT, k - 1, seg, (w, h))
        if not segment_free_kernel(occ, r0, c0, r, c, STRICT):
            return _strict_cause(occ, k - 1, (r0, c0), (r, c), seg)
    if len(cells) == 1 and occ[cells[0]]:
        return Violation(BLOCKED_POINT, 0, (held[0],), (w, h))
    return None


def _strict_cause(occ: np.ndarray, k: int, a: tuple[int, int], b: tuple[int, int], seg) -> Violation:
    """Why the centre segment ``a → b`` (cells) collides under ``strict``: the first blocked cell it enters
    or touches at a corner, going from ``a``. The lattice points on it lie at the parameters
    ``(2m + 1) / (2g)`` (``g`` = gcd of the steps), where both reduced steps are odd."""
    h, w = occ.shape
    (r0, c0), (r1, c1) = a, b
    dr, dc = r1 - r0, c1 - c0
    g = math.gcd(dr, dc)
    sr, sc = dr // g, dc // g
    px, py = c0 * FP_ONE + FP_ONE // 2, r0 * FP_ONE + FP_ONE // 2
    end = (c1 * FP_ONE + FP_ONE // 2, r1 * FP_ONE + FP_ONE // 2)
    if sr % 2 and sc % 2:
        for m in range(g):  # the lattice point c0 + 0.5 + (m + 0.5)·sc, r0 + 0.5 + (m + 0.5)·sr
            x = c0 + (1 + sc) // 2 + m * sc
            y = r0 + (1 + sr) // 2 + m * sr
            sides = (
                (y - 1 if sr > 0 else y, x if sc > 0 else x - 1),
                (y if sr > 0 else y - 1, x - 1 if sc > 0 else x),
            )
            touched = [cell for cell in sides if occ[cell]]
            if touched:  # a blocked cell entered before it comes first
                code, ra, cb, _, _ = corners.segment_check(occ, px, py, x * FP_ONE, y * FP_ONE, corners.TOUCH)
                if code == corners.BLOCKED_CELL:
                    return Violation(BLOCKED_CELL, k, seg, (w, h), cells=((int(ra), int(cb)),))
                return Violation(CORNER_TOUCH, k, seg, (w, h), cells=(touched[0],), corner=(x, y))
    code, ra, cb, _, _ = corners.segment_check(occ, px, py, *end, corners.TOUCH)
    return Violation(BLOCKED_CELL, k, seg, (w, h), cells=((int(ra), int(cb)),))
