"""``bcaco.smooth``: turn a grid path into a trajectory (SPEC §3).

Methods: ``"lqs"`` (the paper's local quadratic segmented B-spline, eq. 12–14, with the safety rules
below), ``"bspline"`` (the traditional global B-spline of Fig. 5, not repaired) and ``"none"`` (the
polyline through the cell centres, for trajectory output without smoothing).

A corner-mode path (a :class:`~bcaco.PlanResult` planned with ``vertices="corners"``, or points with
``vertices="corners"``) is smoothed the same way through its real points instead of cell centres, and
checked under its rule (``touch`` or ``gppc``) by the exact corner-mode test; :mod:`.corner_paths` says
how (its turning points at obstacle corners stay sharp: their curves would cut into the obstacle).

LQ-S, step by step:

1. The path's cells become their centres; consecutive duplicates are dropped, and so are vertices where
   the path goes straight on (exact integer cross product): only turning points are corners. A path
   without turning points is returned unchanged (its centres, curvature 0).
2. Corner ``i`` reaches ``X_i·(1 + sin θ_i)`` along both of its legs (``lqs.corner_reach``). On a leg of
   length ``L`` between corners ``i`` and ``j`` both get ``X ≤ L / (f_i + f_j)`` (``f = 1 + sin θ``), on
   the first and last leg ``X ≤ L / f``: neighbouring corners' control points never overlap and never pass
   the start or goal. ``X_i = min(x_safe, those bounds)`` (reason ``"overlap"`` when smaller).
3. Each corner's curve (samples of the quadratic B-spline on Q1..Q5) is checked with the conservative
   float segment test (:mod:`bcaco.geometry.polyline`); while it collides its ``X`` is halved, at most
   ``max_halvings`` times (reason ``"collision"``); if it still collides the corner is left sharp.
   A path that turns back on itself (interior angle 0) keeps that corner sharp.
4. The trajectory is start → (straight, curve)… → straight → goal, and the whole polyline is checked once
   more: that check is ``collision_free``. For a path that is itself free under the rule it is always
   True, because a corner that cannot be made free falls back to the path's own (free) segments.

Guarantees (for ``"lqs"``): the first point is exactly the start centre and the last the goal centre (in
corner mode the start and goal points); the curve meets the straight legs with the legs' direction; each
curve lies in the triangle Q1 F Q5 and strays at most ``X·sin θ·cos θ ≤ X/2`` from the path (at Q3), so
the deviation is below ``x_safe/2``; each curve is no longer than ``4X·sin θ ≤ 2X(1 + sin θ)``, the
stretch of path it replaces, and its sampled polyline no longer than the curve, so the trajectory is never
longer than the path.
"""

from __future__ import annotations

import math
from numbers import Real
from typing import Any

import numpy as np

from ..errors import InputError
from ..geometry.base import check_vertices
from ..geometry.paths import path_length, polyline_length
from ..geometry.polyline import EPS, polyline_free
from ..geometry.segment import lattice_points, path_is_free, rule_code
from ..maps.grid import GridMap
from ..planners.result import PlanResult, Status
from . import bspline as _bspline
from . import corner_paths as _cp
from . import lqs as _lqs
from .trajectory import (
    SHARP,
    SHRUNK,
    SMOOTHED,
    Corner,
    Trajectory,
    heading_curvature,
    max_deviation,
    write_empty_csv,
)

#: Methods of :func:`smooth`.
METHODS = ("lqs", "bspline", "none")
#: Default safety distance X (Table I).
DEFAULT_X_SAFE = 0.5
#: Points sampled on each corner's curve (10 per knot span of the quadratic B-spline).
DEFAULT_SAMPLES = 31
#: How often a colliding corner's X is halved before the corner is left sharp.
DEFAULT_MAX_HALVINGS = 5
#: Samples per control-polygon leg of the global B-spline.
BSPLINE_SAMPLES_PER_SPAN = 24
#: Points closer than this (grid units) are merged when the trajectory is assembled.
_MERGE = 1e-12


def check_x_safe(x_safe: Any) -> float:
    """``x_safe`` as a positive finite float, else :class:`InputError`."""
    if isinstance(x_safe, (bool, np.bool_)) or not isinstance(x_safe, (Real, np.integer, np.floating)):
        raise InputError(f"x_safe must be a positive number, got {x_safe!r}")
    v = float(x_safe)
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"x_safe must be a positive finite number, got {x_safe!r}")
    return v


def _as_map(map: Any) -> GridMap:
    if isinstance(map, GridMap):
        return map
    if map is None:
        raise InputError("smooth needs the map the path was planned on")
    return GridMap(map)


def _corner_path(result_or_path: Any, vertices: str | None) -> bool:
    """Whether ``result_or_path`` is a corner-mode path (a result planned so, or ``vertices="corners"``)."""
    if vertices not in (None, "centres", "corners"):
        raise InputError(f"vertices must be centres or corners, got {vertices!r}")
    if vertices is None and isinstance(result_or_path, PlanResult):
        return result_or_path.vertices == "corners"
    return vertices == "corners"


def _as_path(result_or_path: Any) -> tuple[np.ndarray, str | None]:
    """``(cells (N, 2) int64, collision rule of a PlanResult or None)``."""
    rule = None
    if isinstance(result_or_path, PlanResult):
        rule = result_or_path.collision
        if not result_or_path.path:
            status = Status(result_or_path.status).value
            raise InputError(
                f"cannot smooth: the {result_or_path.planner} result has no path (status {status})"
            )
        raw = result_or_path.path
    else:
        raw = result_or_path
    if raw is None or isinstance(raw, (str, bytes)):
        raise InputError(f"cannot smooth {raw!r}: expected a path of cells (row, col) or a PlanResult")
    try:
        arr = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise InputError("cannot smooth: the path must be a sequence of cells (row, col)") from None
    if arr.size == 0:
        raise InputError("cannot smooth an empty path: need at least 2 cells")
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InputError(
            f"cannot smooth: the path must be cells (row, col), got an array of shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)) or not np.all(arr == np.round(arr)):
        k = int(np.argmax(~np.isfinite(arr).all(axis=1) | (arr != np.round(arr)).any(axis=1)))
        raise InputError(f"cannot smooth: path cell {k} {tuple(arr[k])} is not a pair of integers (row, col)")
    if len(arr) < 2:
        raise InputError("cannot smooth a single-point path: need at least 2 cells")
    return arr.astype(np.int64), rule


def _validate_on_map(cells: np.ndarray, grid: GridMap) -> None:
    h, w = grid.shape
    inside = (cells[:, 0] >= 0) & (cells[:, 0] < h) & (cells[:, 1] >= 0) & (cells[:, 1] < w)
    if not inside.all():
        k = int(np.argmin(inside))
        r, c = (int(v) for v in cells[k])
        raise InputError(
            f"path cell {k} ({r},{c}) is outside the {w}x{h} map (rows 0..{h - 1}, columns 0..{w - 1})"
        )
    occ = grid.occupancy
    on = occ[cells[:, 0], cells[:, 1]]
    if on.any():
        k = int(np.argmax(on))
        r, c = (int(v) for v in cells[k])
        raise InputError(f"path cell {k} ({r},{c}) is on an obstacle")


def _dedupe(cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cells without consecutive repeats, and their indices in the input."""
    keep = np.ones(len(cells), dtype=bool)
    keep[1:] = np.any(cells[1:] != cells[:-1], axis=1)
    idx = np.flatnonzero(keep)
    return cells[idx], idx


def _centres(cells: np.ndarray) -> np.ndarray:
    return np.column_stack([cells[:, 1] + 0.5, cells[:, 0] + 0.5]).astype(float)


def smooth(
    result_or_path: Any,
    map: Any,
    method: str = "lqs",
    x_safe: float = DEFAULT_X_SAFE,
    *,
    collision: str | None = None,
    samples: int = DEFAULT_SAMPLES,
    max_halvings: int = DEFAULT_MAX_HALVINGS,
    vertices: str | None = None,
) -> Trajectory:
    """Smooth a path (or a :class:`~bcaco.PlanResult`'s path) on ``map`` into a :class:`Trajectory`.

    ``method``: ``"lqs"`` (default), ``"bspline"`` or ``"none"``. ``x_safe``: the safety distance X of
    eq. (14), grid units (LQ-S only; Table I's 0.5 by default). ``collision``: the rule the trajectory is
    checked under; default the result's rule, or ``"strict"`` for a bare path (``"gppc"`` for bare
    corner-mode points). ``samples``: points per corner curve; ``max_halvings``: how often a colliding
    corner's X is halved before it is left sharp. ``vertices``: ``"corners"`` reads a bare path as
    corner mode's points ``(x, y)`` (default: the result's node set, or cells ``(row, col)``).

    Bad input — ``x_safe`` not a positive number, an empty or one-point path, a cell outside the map or on
    an obstacle, an unknown method — raises :class:`~bcaco.InputError`. A path that is already straight
    is returned unchanged.

    >>> import bcaco
    >>> grid = bcaco.GridMap([[0, 0, 0], [0, 0, 0], [0, 0, 0]])
    >>> t = bcaco.smooth([(0, 0), (0, 2), (2, 2)], grid)
    >>> t.start, t.goal, t.collision_free, round(t.length, 4) < 4.0
    ((0.5, 0.5), (2.5, 2.5), True, True)
    """
    if method not in METHODS:
        raise InputError(f"unknown smoothing method {method!r}; valid: {', '.join(METHODS)}")
    x = check_x_safe(x_safe)
    grid = _as_map(map)
    if _corner_path(result_or_path, vertices):
        ctx = _corner_context(result_or_path, grid, collision)
    else:
        cells, rule = _as_path(result_or_path)
        rule = collision if collision is not None else (rule or "strict")
        rule_code(rule)
        ctx = None
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 3:
        raise InputError(f"samples must be an integer >= 3, got {samples!r}")
    if isinstance(max_halvings, bool) or not isinstance(max_halvings, (int, np.integer)) or max_halvings < 0:
        raise InputError(f"max_halvings must be a non-negative integer, got {max_halvings!r}")
    if ctx is None:
        _validate_on_map(cells, grid)
        path = tuple((int(r), int(c)) for r, c in cells)
        cells, index = _dedupe(cells)
        if len(cells) < 2:
            raise InputError(
                "cannot smooth a path whose cells are all the same: need at least 2 distinct cells"
            )
        ctx = _Context(grid, path, cells, index, rule, path_length(path), _centres(cells))
    if method == "none":
        return _polyline(ctx, method="none")
    turning = _turning_points(ctx.keys)
    if not turning.any():
        return _polyline(ctx, method=method, x_safe=x if method == "lqs" else None)
    if method == "bspline":
        return _global(ctx)
    return _lqs_trajectory(ctx, turning, x, int(samples), int(max_halvings))


def _corner_context(result_or_path: Any, grid: GridMap, collision: str | None) -> _Context:
    """The :class:`_Context` of a corner-mode path: its points held to 2^-16 grid units
    (:mod:`.corner_paths`), consecutive repeats dropped, under ``touch`` or ``gppc``."""
    if isinstance(result_or_path, PlanResult):
        if not result_or_path.points:
            status = Status(result_or_path.status).value
            raise InputError(
                f"cannot smooth: the {result_or_path.planner} result has no path (status {status})"
            )
        raw, rule = result_or_path.points, result_or_path.collision
    else:
        raw, rule = result_or_path, "gppc"
    rule = collision if collision is not None else rule
    check_vertices("corners", rule)  # one line for strict (every obstacle corner touches its obstacle)
    given = _cp.held(_cp.as_points(raw, grid))
    keys = _cp.keys(given)
    index = _cp.dedupe(keys)
    if len(index) < 2:
        raise InputError(
            "cannot smooth a path whose points are all the same: need at least 2 distinct points"
        )
    pts = given[index]
    return _Context(grid, (), keys[index], index, rule, polyline_length(given), pts, corners=True)


class _Context:
    """What every method needs: the map, the original path, its de-duplicated vertices (``xy``, cell
    centres or corner mode's points) and their exact keys (cells, or the points' fixed-point integers)."""

    def __init__(self, grid, path, keys, index, rule, length, xy, corners=False):
        self.grid = grid
        self.path = path  # the input path, as given (cells; empty in corner mode)
        self.keys = keys  # the vertices' exact keys, without consecutive duplicates
        self.index = index  # their indices in the input path
        self.xy = xy  # the vertices (x, y)
        self.rule = rule
        self.path_length = float(length)
        self.corners = corners
        self._allowed = None

    @property
    def path_points(self) -> tuple[tuple[float, float], ...]:
        """The original path's points (its cell centres in centre mode)."""
        if self.corners:
            return _cp.as_tuples(self.xy)
        return tuple((c + 0.5, r + 0.5) for r, c in self.path)

    def cell_of(self, i: int) -> tuple[int, int]:
        """The cell of de-duplicated vertex ``i`` for :attr:`Corner.cell` (corner mode: the cell whose
        top-left corner is at or before the point, ``(floor(y), floor(x))``)."""
        if self.corners:
            x, y = self.xy[i]
            return (math.floor(y), math.floor(x))
        return (int(self.keys[i][0]), int(self.keys[i][1]))

    @property
    def allowed(self) -> np.ndarray:
        """Lattice points the original path passes (``touch`` corner passages)."""
        if self._allowed is None:
            self._allowed = lattice_points(self.keys, self.grid.shape)
        return self._allowed

    def free(self, points: np.ndarray) -> bool:
        if self.corners:
            return _cp.polyline_free(self.grid.occupancy, points, self.rule)
        return polyline_free(self.grid.occupancy, points, self.rule, self.allowed, EPS)

    def path_free(self) -> bool:
        """The original path is free under the rule (decided by the exact test of its mode)."""
        if self.corners:
            return self.free(self.xy)
        return bool(path_is_free(self.grid.occupancy, self.keys, self.rule))

    def finish(
        self, method, points, heading, curvature, x_safe=None, corners=(), free=None, kmax=0.0
    ) -> Trajectory:
        pts = np.asarray(points, dtype=float)
        if self.corners:  # the points as the exact check holds them, repeats dropped
            pts = _cp.held(pts)
            keep = _cp.dedupe(_cp.keys(pts))
            if keep[-1] != len(pts) - 1:  # the goal itself stays last
                keep[-1] = len(pts) - 1
            pts, heading, curvature = pts[keep], np.asarray(heading)[keep], np.asarray(curvature)[keep]
        d = np.diff(pts, axis=0)
        length = float(np.hypot(d[:, 0], d[:, 1]).sum())
        kappa = np.abs(np.asarray(curvature, dtype=float))
        return Trajectory(
            method=method,
            points=pts,
            heading=heading,
            curvature=curvature,
            length=length,
            max_curvature=max(float(kappa.max()) if len(kappa) else 0.0, float(kmax)),
            max_deviation=max_deviation(pts, self.xy),
            collision_free=self.free(pts) if free is None else bool(free),
            collision=self.rule,
            path=self.path,
            path_length=self.path_length,
            x_safe=x_safe,
            corners=tuple(corners),
            resolution=self.grid.resolution,
            path_points=self.path_points,
        )


def _turning_points(cells: np.ndarray) -> np.ndarray:
    """Boolean mask over ``cells``: True at interior vertices where the direction changes (exact)."""
    mask = np.zeros(len(cells), dtype=bool)
    if len(cells) < 3:
        return mask
    a = cells[1:-1] - cells[:-2]
    b = cells[2:] - cells[1:-1]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = (a * b).sum(axis=1)
    mask[1:-1] = (cross != 0) | (dot < 0)
    return mask


def _polyline(ctx: _Context, method: str, x_safe: float | None = None) -> Trajectory:
    """The polyline through the path's centres (all given vertices): heading of the outgoing leg,
    curvature 0 where it goes straight on and ``inf`` at a turning point."""
    xy = ctx.xy
    d = np.diff(xy, axis=0)
    legs = np.arctan2(d[:, 1], d[:, 0])
    heading = np.concatenate([legs, legs[-1:]])
    turning = _turning_points(ctx.keys)
    curvature = np.where(turning, np.inf, 0.0)
    straight = not turning.any()
    traj = ctx.finish(method, xy, heading, curvature, x_safe=x_safe, free=ctx.path_free())
    if straight:  # "returned unchanged": the length is the path's own
        object.__setattr__(traj, "length", ctx.path_length)
    return traj


def _global(ctx: _Context) -> Trajectory:
    """The traditional global B-spline on every (de-duplicated) path vertex."""
    pts, d1, d2 = _bspline.sample_global(ctx.xy, BSPLINE_SAMPLES_PER_SPAN)
    heading, kappa = heading_curvature(d1, d2)
    return ctx.finish("bspline", pts, heading, kappa)


class _Builder:
    """Assembles points with heading and curvature, merging coincident joints."""

    def __init__(self) -> None:
        self.pts: list[np.ndarray] = []
        self.head: list[np.ndarray] = []
        self.kappa: list[np.ndarray] = []
        self.last: np.ndarray | None = None

    def add(self, pts: np.ndarray, head: np.ndarray, kappa: np.ndarray) -> None:
        pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        if self.last is not None and len(pts) and math.dist(pts[0], self.last) <= _MERGE:
            pts, head, kappa = pts[1:], head[1:], kappa[1:]  # keep the point already there
        if len(pts):
            self.pts.append(pts)
            self.head.append(np.asarray(head, dtype=float))
            self.kappa.append(np.asarray(kappa, dtype=float))
            self.last = pts[-1]

    def end_at(self, goal: np.ndarray, heading: float) -> None:
        """Finish exactly at ``goal`` (replacing a last point that coincides with it)."""
        if self.last is not None and math.dist(goal, self.last) <= _MERGE:
            self.pts[-1] = self.pts[-1].copy()
            self.pts[-1][-1] = goal
            self.last = goal
            return
        self.add(goal[None, :], np.array([heading]), np.array([0.0]))

    def arrays(self):
        return np.vstack(self.pts), np.concatenate(self.head), np.concatenate(self.kappa)


def _lqs_trajectory(ctx: _Context, turning: np.ndarray, x_safe: float, samples: int, max_halvings: int):
    vidx = np.flatnonzero(turning)  # positions of the turning points in ctx.keys
    order = np.concatenate([[0], vidx, [len(ctx.keys) - 1]])
    v = ctx.xy[order]  # start, turning points, goal
    vc = ctx.keys[order]
    m = len(v) - 1  # legs
    leg = np.diff(v, axis=0)
    leg_len = np.hypot(leg[:, 0], leg[:, 1])
    leg_dir = leg / leg_len[:, None]
    leg_head = np.arctan2(leg_dir[:, 1], leg_dir[:, 0])

    # per corner (vertex 1..m-1): frame, reversal, reach factor f = 1 + sin(theta)
    n = m - 1
    theta = np.zeros(n)
    reversal = np.zeros(n, dtype=bool)
    for i in range(n):
        a = vc[i] - vc[i + 1]
        b = vc[i + 2] - vc[i + 1]
        reversal[i] = (a[0] * b[1] - a[1] * b[0]) == 0 and (a @ b) > 0
        theta[i] = _lqs.corner_frame(v[i], v[i + 1], v[i + 2])[2]
    f = np.where(reversal, 1.0, 1.0 + np.sin(theta))
    # the room rule: on a leg shared by two corners both get X <= L/(f_i + f_j); end legs X <= L/f
    bound = np.full(n, np.inf)
    for j in range(m):  # leg j joins vertex j and j+1; corners are vertices 1..m-1 (corner k = vertex k+1)
        left, right = j - 1, j  # corner indices at the leg's ends (-1 / n mean start / goal)
        fl = f[left] if left >= 0 else 0.0
        fr = f[right] if right < n else 0.0
        b = leg_len[j] / (fl + fr)
        if left >= 0:
            bound[left] = min(bound[left], b)
        if right < n:
            bound[right] = min(bound[right], b)

    b = _Builder()
    b.add(v[0][None, :], np.array([leg_head[0]]), np.array([0.0]))
    corners = []
    kmax = 0.0  # exact max |curvature| of the corner curves (between samples too)
    for i in range(n):
        F, P, N = v[i + 1], v[i], v[i + 2]
        cell = ctx.cell_of(int(order[i + 1]))
        angle = math.degrees(2.0 * theta[i])
        pidx = int(ctx.index[order[i + 1]])
        reasons: list[str] = []
        if reversal[i]:
            corners.append(
                Corner(pidx, cell, (float(F[0]), float(F[1])), angle, x_safe, 0.0, SHARP, ("reversal",))
            )
            b.add(F[None, :], np.array([leg_head[i + 1]]), np.array([np.inf]))
            continue
        X = min(x_safe, float(bound[i]))
        if X < x_safe:
            reasons.append("overlap")
        halvings = 0
        curve = None
        while True:
            q = _lqs.control_points(P, F, N, X)
            pts, d1, d2 = _lqs.corner_curve(q, samples)
            if ctx.free(pts):
                curve = (q, pts, d1, d2)
                break
            if halvings >= max_halvings:
                break
            X *= 0.5
            halvings += 1
        if halvings:
            reasons.append("collision")
        if curve is None:
            reasons.append("collides")
            corners.append(
                Corner(
                    pidx,
                    cell,
                    (float(F[0]), float(F[1])),
                    angle,
                    x_safe,
                    0.0,
                    SHARP,
                    tuple(reasons),
                    halvings,
                )
            )
            b.add(F[None, :], np.array([leg_head[i + 1]]), np.array([np.inf]))
            continue
        q, pts, d1, d2 = curve
        heading, kappa = heading_curvature(d1, d2)
        kappa = _lqs.fix_knot_samples(q, samples, kappa)
        kmax = max(kmax, _lqs.max_curvature(q))
        b.add(pts, heading, kappa)
        status = SMOOTHED if not reasons else SHRUNK
        q.setflags(write=False)
        corners.append(
            Corner(
                pidx, cell, (float(F[0]), float(F[1])), angle, x_safe, X, status, tuple(reasons), halvings, q
            )
        )
    b.end_at(v[-1], leg_head[-1])
    pts, heading, kappa = b.arrays()
    return ctx.finish("lqs", pts, heading, kappa, x_safe=x_safe, corners=corners, kmax=kmax)


def trajectory_for(
    result: Any, map: GridMap, method: str = "none", x_safe: float = DEFAULT_X_SAFE
) -> Trajectory:
    """The CLI's trajectory of a successful result: ``smooth(result, map, method, x_safe)``, and for a
    one-point path (start equals goal) the single point with heading 0 and curvature 0."""
    if method not in METHODS:
        raise InputError(f"unknown smoothing method {method!r}; valid: {', '.join(METHODS)}")
    x = check_x_safe(x_safe)
    corners = getattr(result, "vertices", "centres") == "corners"
    path = tuple(result.path)
    if len(path) == 1 or (corners and len(result.points) == 1):
        grid = _as_map(map)
        if corners:
            xy = np.asarray(result.points, dtype=float).reshape(-1, 2)
            free = _cp.polyline_free(grid.occupancy, xy, result.collision)
        else:
            xy = _centres(np.asarray(path, dtype=np.int64))
            free = grid.is_free(path[0])
        return Trajectory(
            method=method,
            points=xy,
            heading=np.zeros(1),
            curvature=np.zeros(1),
            length=0.0,
            max_curvature=0.0,
            max_deviation=0.0,
            collision_free=free,
            collision=result.collision,
            path=path,
            path_length=0.0,
            x_safe=x if method == "lqs" else None,
            resolution=grid.resolution,
            path_points=_cp.as_tuples(xy),
        )
    return smooth(result, map, method, x)


def write_trajectory_csv(path, trajectory: Trajectory | None, map: GridMap | None = None):
    """Write ``trajectory`` as CSV (:meth:`Trajectory.write_csv`); ``None`` writes the header only."""
    if trajectory is None:
        return write_empty_csv(path, map)
    return trajectory.write_csv(path, map)


def polyline_trajectory(
    result_or_path: Any, map: Any, collision: str | None = None, vertices: str | None = None
) -> Trajectory:
    """The unsmoothed trajectory: the polyline through the path's cell centres, or corner mode's points
    (``smooth(method="none")``)."""
    return smooth(result_or_path, map, method="none", collision=collision, vertices=vertices)


__all__ = [
    "METHODS",
    "check_x_safe",
    "polyline_trajectory",
    "smooth",
    "trajectory_for",
    "write_trajectory_csv",
]
