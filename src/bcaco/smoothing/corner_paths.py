"""Corner mode's side of smoothing: paths of real points, and the exact check of a trajectory.

In corner mode (``vertices="corners"``, SPEC §1) a path is a polyline of real points ``(x, y)`` through the
cells' corners, under the rule ``touch`` or ``gppc``. :mod:`.smoother` smooths it as it smooths cell
centres, with this module's three pieces:

* :func:`as_points`: the path's points, checked (finite, inside the map's box ``[0, W] × [0, H]``);
* :func:`keys`: the points held to 2^-16 grid units as integers (:meth:`~bcaco.geometry.points.Point.fixed`),
  on which turning points and reversals are decided exactly (Python integers: no overflow);
* :func:`polyline_free`: the check of a trajectory's polyline under the map's rule by the one exact test
  the planners and ``bcaco validate`` use (:func:`bcaco.geometry.corners.path_check`), on its points held
  to 2^-16 grid units (:func:`held`; a corner-mode trajectory's points are so held, moved by at most
  2^-17 grid units a coordinate, so the check decides exactly the polyline written).

One clause of ``gppc`` is not about collisions and is not applied to a trajectory: GPPC's minimum of 0.01
between consecutive points of a path file (a curve's samples lie closer). Each shorter segment is checked
on its own; where one ends on a double corner, whose bend rule needs both segments there, the answer is
"not free" (conservative, and it needs a sample within 0.01 of a lattice point where two blocked cells
meet diagonally).

A turning point of a taut path is an obstacle's corner, and LQ-S's curve there cuts the corner on the
inside of the turn, into the obstacle: the check finds that, the corner's X is halved, and a corner whose
curve still enters the obstacle is left sharp. Bends in free space (a lattice path's) are smoothed as in
centre mode.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ..geometry import corners as _corners
from ..geometry.points import FP_BITS, FP_ONE, to_fixed
from ..maps.grid import GridMap


def as_points(raw: Any, grid: GridMap) -> np.ndarray:
    """``raw`` (pairs ``(x, y)`` or an ``(N, 2)`` array) as an ``(N, 2)`` float array of at least two
    points inside the map's box; else an :class:`InputError` naming the point."""
    if raw is None or isinstance(raw, (str, bytes)):
        raise InputError(f"cannot smooth {raw!r}: expected a path of points (x, y) or a PlanResult")
    try:
        arr = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise InputError("cannot smooth: the path must be a sequence of points (x, y)") from None
    if arr.size == 0:
        raise InputError("cannot smooth an empty path: need at least 2 points")
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InputError(f"cannot smooth: the path must be points (x, y), got an array of shape {arr.shape}")
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise InputError(f"cannot smooth: path point {k} {tuple(arr[k])} is not a pair of finite numbers")
    h, w = grid.shape
    inside = (arr[:, 0] >= 0) & (arr[:, 0] <= w) & (arr[:, 1] >= 0) & (arr[:, 1] <= h)
    if not inside.all():
        k = int(np.argmin(inside))
        x, y = (float(v) for v in arr[k])
        raise InputError(
            f"path point {k} ({x:.10g}, {y:.10g}) is outside the {grid.size_text} map "
            f"(x in 0..{w}, y in 0..{h})"
        )
    if len(arr) < 2:
        raise InputError("cannot smooth a single-point path: need at least 2 points")
    return arr


def keys(points: np.ndarray) -> np.ndarray:
    """The points held to 2^-16 grid units as an ``(N, 2)`` object array of Python integers ``(X, Y)``."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    out = np.empty(pts.shape, dtype=object)
    for i, (x, y) in enumerate(pts.tolist()):
        out[i, 0], out[i, 1] = to_fixed(x), to_fixed(y)
    return out


def held(points: np.ndarray) -> np.ndarray:
    """The points held to 2^-16 grid units, as floats (every such multiple is a float exactly)."""
    pts = np.asarray(points, dtype=float)
    return np.round(pts * FP_ONE) / FP_ONE


def dedupe(k: np.ndarray) -> np.ndarray:
    """Indices of the rows of ``k`` that differ from the row before (the first always kept)."""
    keep = np.ones(len(k), dtype=bool)
    if len(k) > 1:
        keep[1:] = ((k[1:, 0] != k[:-1, 0]) | (k[1:, 1] != k[:-1, 1])).astype(bool)
    return np.flatnonzero(keep)


def rule_of(collision: str) -> int:
    """The corner kernels' code of ``collision`` (``touch`` or ``gppc``)."""
    return _corners.GPPC if collision == "gppc" else _corners.TOUCH


def _on_double_corner(occ: np.ndarray, x: int, y: int) -> bool:
    mask = FP_ONE - 1
    if (x & mask) or (y & mask):
        return False
    return bool(_corners.is_double_corner(occ, x >> FP_BITS, y >> FP_BITS))


def polyline_free(occupancy: np.ndarray, points: np.ndarray, collision: str) -> bool:
    """True iff the polyline through ``points`` (held to 2^-16, consecutive repeats dropped) is valid under
    corner mode's ``collision`` on ``occupancy``, save GPPC's 0.01 spacing (see the module docstring); a
    single point: it lies in free space."""
    occ = np.ascontiguousarray(np.asarray(occupancy, dtype=bool))
    rule = rule_of(collision)
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if not len(pts):
        return True
    xs = np.array([to_fixed(v) for v in pts[:, 0]], dtype=np.int64)
    ys = np.array([to_fixed(v) for v in pts[:, 1]], dtype=np.int64)
    keep = np.ones(len(xs), dtype=bool)
    keep[1:] = (xs[1:] != xs[:-1]) | (ys[1:] != ys[:-1])
    xs, ys = np.ascontiguousarray(xs[keep]), np.ascontiguousarray(ys[keep])
    if len(xs) == 1:
        inside = _corners.path_check(occ, xs, ys, rule)[0] < 0
        return bool(inside and _corners.point_free(occ, xs[0], ys[0], rule))
    start = 0
    while True:
        k, code = (int(v) for v in _corners.path_check(occ, xs[start:], ys[start:], rule)[:2])
        if k < 0:
            return True
        if code != _corners.TOO_CLOSE:
            return False
        k += start  # segment k is shorter than 0.01: check it alone, then go on from its end
        ends = ((int(xs[k]), int(ys[k])), (int(xs[k + 1]), int(ys[k + 1])))
        if any(_on_double_corner(occ, x, y) for x, y in ends):
            return False
        if _corners.segment_check(occ, xs[k], ys[k], xs[k + 1], ys[k + 1], rule)[0] != _corners.FREE:
            return False
        start = k + 1


def as_tuples(points: np.ndarray) -> tuple[tuple[float, float], ...]:
    """The points as a tuple of ``(x, y)`` floats."""
    return tuple((float(x), float(y)) for x, y in np.asarray(points, dtype=float).reshape(-1, 2))


__all__ = ["as_points", "as_tuples", "dedupe", "held", "keys", "polyline_free", "rule_of"]
