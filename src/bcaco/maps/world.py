"""Paths and trajectories in world coordinates, and robot-ready output (a nav_msgs/Path as YAML).

World coordinates follow SPEC §1 and ROS map_server: ``world = origin + resolution · (x, H − y)``, metres,
x to the right, **y up** (image rows grow downward, so the y axis flips). A heading ``yaw`` is measured in
that world frame, counter-clockwise from +x, and a pose's orientation is the quaternion of a rotation by
``yaw`` about z: ``(0, 0, sin(yaw/2), cos(yaw/2))``.

:func:`poses_from_points` turns points ``(x, y)`` in grid units — a path's points (its cell centres, or
corner mode's real points), or a smoothed trajectory's points — into the layout of a ``nav_msgs/Path``
message as ``ros2 topic echo`` prints it
(``header.frame_id`` = ``"map"``, ``poses[i].pose.position``/``orientation``; stamps are zero). Each
pose's yaw is the direction of the segment leaving it; the last pose keeps the direction of the segment
arriving at it (repeated points take the direction of the next real segment).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .grid import GridMap

#: Decimals kept in written poses (1e-9 m: float noise such as -1.9499999999999993 disappears).
POSE_DECIMALS = 9


def _require_resolution(grid: GridMap, what: str) -> None:
    if grid.resolution is None:
        raise InputError(
            f"{what} needs world coordinates, but map {grid.name or '<array>'} has no resolution "
            "(use a ROS .yaml map, or give the image's resolution=)"
        )


def cell_centres(path) -> np.ndarray:
    """Cell centres ``(x, y)`` of a path of cells ``(row, col)`` as an ``(N, 2)`` array."""
    cells = np.asarray(path, dtype=float).reshape(-1, 2)
    return np.column_stack([cells[:, 1] + 0.5, cells[:, 0] + 0.5])


def points_to_world(points_xy_grid, grid: GridMap) -> np.ndarray:
    """Points ``(x, y)`` in grid units → world ``(X, Y)`` in metres (``(N, 2)`` array)."""
    _require_resolution(grid, "a world path")
    return grid.points_to_world(np.asarray(points_xy_grid, dtype=float).reshape(-1, 2))


def headings(world_xy: np.ndarray) -> np.ndarray:
    """Yaw (radians, world frame) at each point: the direction of the next segment of non-zero length,
    for the last point the previous one; 0 for a single point."""
    p = np.asarray(world_xy, dtype=float).reshape(-1, 2)
    n = len(p)
    yaw = np.zeros(n)
    if n < 2:
        return yaw
    d = np.diff(p, axis=0)
    seg = np.arctan2(d[:, 1], d[:, 0])
    nonzero = np.hypot(d[:, 0], d[:, 1]) > 0
    nxt = None
    for i in range(n - 2, -1, -1):  # backwards: each point takes the next non-zero segment
        if nonzero[i]:
            nxt = seg[i]
        yaw[i] = nxt if nxt is not None else 0.0
    last = next((seg[i] for i in range(n - 2, -1, -1) if nonzero[i]), 0.0)
    yaw[n - 1] = last
    return yaw


def quaternion_from_yaw(yaw: float) -> dict[str, float]:
    """``{x, y, z, w}`` of a rotation by ``yaw`` about the z axis."""
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2.0), "w": math.cos(yaw / 2.0)}


def poses_from_points(points_xy_grid, grid: GridMap, frame_id: str = "map") -> dict[str, Any]:
    """A ``nav_msgs/Path``-shaped mapping from points ``(x, y)`` in grid units (see the module docstring).

    >>> g = GridMap([[0, 0], [0, 0]], resolution=0.5, origin=(1.0, 2.0))
    >>> msg = poses_from_points([(0.5, 1.5), (1.5, 0.5)], g)
    >>> msg["poses"][0]["pose"]["position"], round(msg["poses"][0]["pose"]["orientation"]["z"], 4)
    ({'x': 1.25, 'y': 2.25, 'z': 0.0}, 0.3827)
    """
    world = points_to_world(points_xy_grid, grid)
    yaw = headings(world)
    stamp = {"sec": 0, "nanosec": 0}
    poses = [
        {
            "header": {"stamp": dict(stamp), "frame_id": frame_id},
            "pose": {
                "position": {
                    "x": round(float(x), POSE_DECIMALS),
                    "y": round(float(y), POSE_DECIMALS),
                    "z": 0.0,
                },
                "orientation": {k: round(v, POSE_DECIMALS) for k, v in quaternion_from_yaw(float(a)).items()},
            },
        }
        for (x, y), a in zip(world, yaw, strict=True)
    ]
    return {"header": {"stamp": stamp, "frame_id": frame_id}, "poses": poses}


def smoothed_points(smoothed: Any) -> np.ndarray | None:
    """The ``points`` ``(x, y)`` (grid units) of a smoothing result (mapping or object), or None."""
    if smoothed is None:
        return None
    pts = smoothed.get("points") if isinstance(smoothed, Mapping) else getattr(smoothed, "points", None)
    if pts is None:
        return None
    arr = np.asarray(pts, dtype=float).reshape(-1, 2)
    return arr if len(arr) else None


def result_points(result) -> np.ndarray:
    """A result's path as an ``(N, 2)`` array of points ``(x, y)`` in grid units: its ``points`` (the cell
    centres in centre mode, the real points in corner mode)."""
    return np.asarray(result.points, dtype=float).reshape(-1, 2)


def trajectory_points(result, smoothed: Any = None) -> np.ndarray:
    """What a robot should follow, in grid units: the smoothed trajectory's points when there are any,
    else the path's points (:func:`result_points`)."""
    pts = smoothed_points(smoothed)
    return pts if pts is not None else result_points(result)


def write_poses(path: str | os.PathLike, result, grid: GridMap, smoothed: Any = None) -> Path:
    """Write the trajectory (smoothed if given, else the path's points) as nav_msgs/Path YAML."""
    import yaml  # here, not at module top: PyYAML costs cold start and only --poses needs it

    p = Path(path)
    msg = poses_from_points(trajectory_points(result, smoothed), grid)
    text = yaml.safe_dump(msg, sort_keys=False, default_flow_style=None, width=120)
    try:
        p.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write poses file {p}: {exc.strerror or exc}") from None
    return p
