"""The result of smoothing: a sampled trajectory with its geometry, per-corner record and checks.

A :class:`Trajectory` is the polyline through its ``points`` ``(x, y)`` (grid units, SPEC §1): that is
what a controller follows, and what ``collision_free`` was decided on. Along it, ``heading`` is the
direction of travel ``atan2(dy, dx)`` in the grid frame (x along columns, y *down* the rows) and
``curvature`` is ``dheading/ds`` in 1/grid-unit, from the spline's analytic derivatives
``(x'y'' − y'x'')/|v|³``; straight stretches have curvature 0 and a corner left sharp has ``inf`` (the
robot must stop and turn in place there). In the world frame (ROS, y up) the heading is ``yaw = −heading``
and the curvature ``−curvature / resolution``.
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit

from ..errors import InputError
from ..maps.grid import Cell, GridMap

#: Corner states in :attr:`Corner.status`.
SMOOTHED, SHRUNK, SHARP = "smoothed", "shrunk", "sharp"

#: Legend names of the methods.
METHOD_LABELS = {"lqs": "LQ-S B-spline", "bspline": "global B-spline", "none": "polyline"}
#: CSV columns of :meth:`Trajectory.write_csv` (the world columns only when the map has a resolution).
CSV_COLUMNS = ("x", "y", "heading_rad", "curvature")
CSV_WORLD_COLUMNS = ("x_m", "y_m", "yaw_rad")


@dataclass(frozen=True, eq=False)
class Corner:
    """One turning point of the path and what smoothing did there.

    ``x_safe`` is the distance actually used (``0.0`` when the corner is left sharp), ``x_requested`` the
    one asked for. ``reasons`` says why they differ: ``"overlap"`` (shrunk so that the neighbouring
    corners' control points, or the start/goal, are not overrun), ``"collision"`` (halved
    ``halvings`` times until its curve was free), ``"reversal"`` (the path turns back on itself: kept
    sharp), ``"collides"`` (no tried ``x_safe`` gave a free curve: kept sharp).
    """

    index: int  #: index of the turning point in the input path
    #: its cell (corner mode: ``(floor(y), floor(x))``, the cell whose top-left corner a lattice point is)
    cell: Cell
    point: tuple[float, float]  #: F = the cell's centre (x, y), or corner mode's point
    angle_deg: float  #: interior angle P–F–N in degrees (180 = straight on, 90 = right angle)
    x_requested: float
    x_safe: float
    status: str  #: "smoothed", "shrunk" or "sharp"
    reasons: tuple[str, ...] = ()
    halvings: int = 0
    #: Q1..Q5 (eq. 14) as a (5, 2) array, None for a sharp corner.
    control_points: np.ndarray | None = field(default=None, repr=False)

    @property
    def adjusted(self) -> bool:
        """True when the corner did not get the requested ``x_safe`` (shrunk or left sharp)."""
        return self.status != SMOOTHED

    @property
    def theta(self) -> float:
        """θ of eq. (14): half the interior angle, in radians."""
        return math.radians(self.angle_deg) / 2.0


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A smoothed (or plain polyline) trajectory; see the module doc for the conventions.

    The fields ``method, points, length, max_curvature, max_deviation, collision_free`` are SPEC §5's
    ``smoothed`` object (:func:`bcaco.results.smoothed_to_dict` writes it).
    """

    method: str  #: "lqs", "bspline" or "none" (the polyline through the path's points)
    #: (N, 2) sampled points (x, y), grid units; first = the start (centre, or corner mode's point), last =
    #: the goal; in corner mode held to 2^-16 grid units, as the exact check decides them
    points: np.ndarray
    heading: np.ndarray  #: (N,) direction of travel at each point, radians, grid frame
    curvature: np.ndarray  #: (N,) signed curvature at each point, 1/grid unit (inf at a sharp corner)
    length: float  #: polyline length through ``points``, grid units
    max_curvature: float  #: max |curvature| (inf when a corner is left sharp)
    max_deviation: float  #: max distance of the trajectory from the original path, grid units
    collision_free: (
        bool  #: the polyline through ``points`` is free under ``collision`` (exact-conservative test)
    )
    collision: str  #: the collision rule checked
    path: tuple[Cell, ...]  #: the original path (cells; empty in corner mode, see ``path_points``)
    path_length: float  #: its length (grid units)
    x_safe: float | None = None  #: the requested safety distance (LQ-S only)
    corners: tuple[Corner, ...] = ()  #: every turning point (LQ-S only)
    resolution: float | None = None  #: metres per cell of the map, when known
    #: the original path as points (x, y): its cell centres, or corner mode's points (empty: unknown,
    #: then the centres of ``path``)
    path_points: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        for name in ("points", "heading", "curvature"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    # -- views ------------------------------------------------------------------------------------
    @property
    def path_xy(self) -> np.ndarray:
        """The original path's points as an ``(N, 2)`` array ``(x, y)`` (:attr:`path_points`, or the
        centres of :attr:`path`)."""
        if self.path_points:
            return np.asarray(self.path_points, dtype=float).reshape(-1, 2)
        cells = np.asarray(self.path, dtype=float).reshape(-1, 2)
        return np.column_stack([cells[:, 1] + 0.5, cells[:, 0] + 0.5])

    @property
    def adjusted(self) -> tuple[int, ...]:
        """Path indices of the corners that were shrunk or left sharp."""
        return tuple(c.index for c in self.corners if c.adjusted)

    @property
    def sharp(self) -> tuple[int, ...]:
        """Path indices of the corners left sharp."""
        return tuple(c.index for c in self.corners if c.status == SHARP)

    @property
    def start(self) -> tuple[float, float]:
        return (float(self.points[0, 0]), float(self.points[0, 1]))

    @property
    def goal(self) -> tuple[float, float]:
        return (float(self.points[-1, 0]), float(self.points[-1, 1]))

    @property
    def length_m(self) -> float | None:
        return None if self.resolution is None else self.length * self.resolution

    @property
    def label(self) -> str:
        """A name for legends: "LQ-S B-spline", "global B-spline" or "polyline"."""
        return METHOD_LABELS.get(self.method, self.method)

    def __len__(self) -> int:
        return len(self.points)

    def __repr__(self) -> str:
        extra = ""
        if self.corners:
            extra = f", corners={len(self.corners)}, adjusted={len(self.adjusted)}, sharp={len(self.sharp)}"
        return (
            f"Trajectory(method={self.method!r}, points={len(self.points)}, length={self.length:.4f} "
            f"(path {self.path_length:.4f}), max_curvature={self.max_curvature:.4g}, "
            f"max_deviation={self.max_deviation:.4g}, collision_free={self.collision_free}{extra})"
        )

    def summary(self) -> str:
        """One line for the CLI: method, length, curvature, deviation, safety, corner adjustments."""
        free = "yes" if self.collision_free else "NO"
        text = (
            f"{self.method}: length {self.length:.4f} (path {self.path_length:.4f}), max curvature "
            f"{self.max_curvature:.4g}, max deviation {self.max_deviation:.4f}, collision-free {free}"
        )
        if self.corners:
            text += f", {len(self.adjusted)} of {len(self.corners)} corners adjusted"
            if self.sharp:
                text += f" ({len(self.sharp)} left sharp)"
        return text

    def world(self, map: GridMap) -> np.ndarray:
        """``(N, 3)`` array ``x_m, y_m, yaw_rad`` in the map's world frame (ROS: y up, so yaw = −heading)."""
        xy = map.points_to_world(self.points)
        yaw = np.arctan2(-np.sin(self.heading), np.cos(self.heading))
        return np.column_stack([xy, yaw])

    def rows(self, map: GridMap | None = None) -> tuple[tuple[str, ...], np.ndarray]:
        """``(columns, values)`` of the CSV table (world columns when ``map`` has a resolution)."""
        cols: tuple[str, ...] = CSV_COLUMNS
        table = np.column_stack([self.points, self.heading, self.curvature])
        if map is not None and map.resolution is not None:
            cols = cols + CSV_WORLD_COLUMNS
            table = np.column_stack([table, self.world(map)])
        return cols, table

    def write_csv(self, path: str | os.PathLike, map: GridMap | None = None) -> Path:
        """Write the sampled points with heading and curvature as CSV (header row; see :data:`CSV_COLUMNS`).

        Values are written with full float precision; a sharp corner's curvature is ``inf``.
        """
        p = Path(path)
        cols, table = self.rows(map)
        try:
            with p.open("w", newline="", encoding="utf-8") as fh:
                w = csv.writer(fh)
                w.writerow(cols)
                for row in table:
                    w.writerow([repr(float(v)) for v in row])
        except OSError as exc:
            raise InputError(f"cannot write trajectory file {p}: {exc.strerror or exc}") from None
        return p


def write_empty_csv(path: str | os.PathLike, map: GridMap | None = None) -> Path:
    """A header-only trajectory CSV (for a run that found no path)."""
    p = Path(path)
    cols = CSV_COLUMNS + (CSV_WORLD_COLUMNS if map is not None and map.resolution is not None else ())
    try:
        p.write_text(",".join(cols) + "\n", encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write trajectory file {p}: {exc.strerror or exc}") from None
    return p


# -- geometry helpers ---------------------------------------------------------------------------------


def polyline_length(points: np.ndarray) -> float:
    d = np.diff(np.asarray(points, dtype=float).reshape(-1, 2), axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


def heading_curvature(d1: np.ndarray, d2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Heading ``atan2(y', x')`` and signed curvature ``(x'y'' − y'x'')/|v|³`` from derivatives."""
    vx, vy = d1[:, 0], d1[:, 1]
    speed = np.hypot(vx, vy)
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = (vx * d2[:, 1] - vy * d2[:, 0]) / speed**3
    kappa = np.where(speed > 0, kappa, np.inf)
    return np.arctan2(vy, vx), kappa


@njit(cache=True, nogil=True)
def _max_distance_to_polyline(px, py, vx, vy):
    """max over points of (min over polyline segments of the point–segment distance)."""
    worst = 0.0
    for i in range(px.shape[0]):
        best = math.inf
        for j in range(vx.shape[0] - 1):
            x0 = vx[j]
            y0 = vy[j]
            dx = vx[j + 1] - x0
            dy = vy[j + 1] - y0
            ll = dx * dx + dy * dy
            t = 0.0
            if ll > 0.0:
                t = ((px[i] - x0) * dx + (py[i] - y0) * dy) / ll
                t = min(max(t, 0.0), 1.0)
            ex = x0 + t * dx - px[i]
            ey = y0 + t * dy - py[i]
            d = ex * ex + ey * ey
            if d < best:
                best = d
        if best > worst:
            worst = best
    return math.sqrt(worst)


def max_deviation(points: np.ndarray, path_xy: np.ndarray) -> float:
    """Largest distance from the trajectory to the original path polyline ``path_xy``, measured at every
    trajectory point and at the midpoint of every trajectory segment."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    probe = np.vstack([pts, 0.5 * (pts[1:] + pts[:-1])]) if len(pts) > 1 else pts
    v = np.asarray(path_xy, dtype=float).reshape(-1, 2)
    if len(v) == 1:
        v = np.vstack([v, v])
    return float(
        _max_distance_to_polyline(
            np.ascontiguousarray(probe[:, 0]),
            np.ascontiguousarray(probe[:, 1]),
            np.ascontiguousarray(v[:, 0]),
            np.ascontiguousarray(v[:, 1]),
        )
    )
