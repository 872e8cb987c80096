"""``nav_msgs/OccupancyGrid`` and ``nav_msgs/Path`` messages ⇄ bcaco, for rclpy and rosbags alike.

Reading is duck-typed: :func:`grid_from_msg` and :func:`path_poses` only read attributes
(``msg.info.width``, ``msg.poses[i].pose.position.x``, ...), which rclpy's message classes and rosbags'
dataclasses both have. Building needs the binding's classes, so :func:`msg_from_grid` and :func:`path_msg`
take a :class:`MessageKit`: :func:`rclpy_kit` (the ``ros`` extra) or :func:`rosbags_kit` (the ``bags``
extra). Every field is given when building, as rosbags' dataclasses have no defaults.

Conventions: the OccupancyGrid rule is :mod:`bcaco.maps.occupancy`'s; a pose's yaw is its rotation about
z, and a path's orientations are those of :func:`bcaco.maps.world.headings` /
:func:`bcaco.maps.world.quaternion_from_yaw` (each pose faces the segment leaving it, the last the segment
arriving at it). ``info.resolution`` is a float32 in the message: it is read back as the shortest decimal
that prints as the same float32 (0.05, not 0.05000000074505806), so a decimal resolution survives a round
trip exactly.
"""

from __future__ import annotations

import array
import importlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from .grid import GridMap
from .occupancy import DEFAULT_LETHAL_THRESHOLD, grid_from_occupancy, occupancy_from_grid
from .world import headings, quaternion_from_yaw

#: Roll or pitch quaternion components below this count as zero.
TILT_TOLERANCE = 1e-9


class MessageKit:
    """Builds the messages of one ROS binding: ``kit("nav_msgs/msg/Path", header=..., poses=[...])``.

    ``lookup(msgtype)`` returns the message class of a ``pkg/msg/Name`` type; ``int8_array(ndarray)``
    converts an int8 array to what the binding's ``int8[]`` fields take.
    """

    def __init__(self, lookup: Callable[[str], Any], int8_array: Callable[[np.ndarray], Any], name: str):
        self.lookup = lookup
        self.int8_array = int8_array
        self.name = name

    def __call__(self, msgtype: str, **fields: Any) -> Any:
        return self.lookup(msgtype)(**fields)

    def __repr__(self) -> str:
        return f"MessageKit({self.name})"


def rclpy_kit() -> MessageKit:
    """The kit of the rclpy message packages (``nav_msgs``, ``geometry_msgs``, ``std_msgs``, ...)."""

    def lookup(msgtype: str):
        pkg, kind, name = msgtype.split("/")
        try:
            return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
        except ImportError:
            raise InputError(
                f"ROS message package {pkg!r} is not installed: pip install 'bcaco[ros]'"
            ) from None

    return MessageKit(lookup, lambda a: array.array("b", np.asarray(a, dtype=np.int8).tobytes()), "rclpy")


def rosbags_kit(typestore: Any) -> MessageKit:
    """The kit of a rosbags typestore (``rosbags.typesys.get_typestore(...)``)."""
    return MessageKit(
        lambda msgtype: typestore.types[msgtype], lambda a: np.asarray(a, dtype=np.int8).copy(), "rosbags"
    )


# --------------------------------------------------------------------------------------------------
# small pieces
# --------------------------------------------------------------------------------------------------


def yaw_from_quaternion(q: Any, what: str = "orientation") -> float:
    """The rotation about z of quaternion ``q`` (``.x .y .z .w``); a roll or pitch raises InputError."""
    x, y, z, w = (float(getattr(q, k)) for k in ("x", "y", "z", "w"))
    if not all(math.isfinite(v) for v in (x, y, z, w)):
        raise InputError(f"{what} quaternion is not finite: ({x}, {y}, {z}, {w})")
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if norm == 0.0:
        raise InputError(f"{what} quaternion is zero")
    if abs(x) / norm > TILT_TOLERANCE or abs(y) / norm > TILT_TOLERANCE:
        raise InputError(f"{what} is tilted (quaternion x={x:g}, y={y:g}): only rotations about z are planar")
    z, w = z / norm, w / norm
    return math.atan2(2.0 * w * z, 1.0 - 2.0 * z * z)


def pose_xy_yaw(pose: Any, what: str = "pose") -> tuple[float, float, float]:
    """``(x, y, yaw)`` of a ``geometry_msgs/Pose`` (or of a PoseStamped's ``.pose``)."""
    p = getattr(pose, "pose", pose)
    x, y = float(p.position.x), float(p.position.y)
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InputError(f"{what} position is not finite: ({x}, {y})")
    return x, y, yaw_from_quaternion(p.orientation, f"{what} orientation")


def stamp_ns(stamp: Any) -> int:
    """Nanoseconds of a stamp: ``None`` (0), an int of nanoseconds, ``(sec, nanosec)`` or a Time message."""
    if stamp is None:
        return 0
    if isinstance(stamp, (int, np.integer)) and not isinstance(stamp, bool):
        ns = int(stamp)
    elif isinstance(stamp, tuple) and len(stamp) == 2:
        ns = int(stamp[0]) * 10**9 + int(stamp[1])
    elif hasattr(stamp, "sec") and hasattr(stamp, "nanosec"):
        ns = int(stamp.sec) * 10**9 + int(stamp.nanosec)
    else:
        raise InputError(f"stamp must be nanoseconds, (sec, nanosec) or a Time message, got {stamp!r}")
    if ns < 0:
        raise InputError(f"stamp must not be negative, got {stamp!r}")
    return ns


def _time(kit: MessageKit, stamp: Any):
    ns = stamp_ns(stamp)
    return kit("builtin_interfaces/msg/Time", sec=ns // 10**9, nanosec=ns % 10**9)


def _header(kit: MessageKit, stamp: Any, frame_id: str):
    return kit("std_msgs/msg/Header", stamp=_time(kit, stamp), frame_id=str(frame_id))


def _pose(kit: MessageKit, x: float, y: float, yaw: float):
    q = quaternion_from_yaw(float(yaw))
    return kit(
        "geometry_msgs/msg/Pose",
        position=kit("geometry_msgs/msg/Point", x=float(x), y=float(y), z=0.0),
        orientation=kit("geometry_msgs/msg/Quaternion", x=q["x"], y=q["y"], z=q["z"], w=q["w"]),
    )


def _float32_decimal(value: float) -> float:
    """The shortest decimal that prints as the same float32 (what a user wrote into the map's YAML)."""
    return float(np.format_float_positional(np.float32(value), unique=True, trim="0"))


# --------------------------------------------------------------------------------------------------
# OccupancyGrid
# --------------------------------------------------------------------------------------------------


def grid_from_msg(
    msg: Any,
    *,
    lethal_threshold: int = DEFAULT_LETHAL_THRESHOLD,
    unknown: str = "obstacle",
    name: str | None = None,
    costs: bool = False,
) -> GridMap:
    """A ``nav_msgs/OccupancyGrid`` message → :class:`GridMap` (rule: :mod:`bcaco.maps.occupancy`).

    ``name`` defaults to the message's ``header.frame_id``; ``costs=True`` keeps the free cells' values
    1..99 as costs ``v / 100``.
    """
    info = msg.info
    x, y, yaw = pose_xy_yaw(info.origin, "OccupancyGrid info.origin")
    data = msg.data
    if isinstance(data, array.array):
        data = np.frombuffer(data.tobytes(), dtype=np.int8)
    return grid_from_occupancy(
        data,
        info.width,
        info.height,
        _float32_decimal(float(info.resolution)),
        (x, y, yaw),
        lethal_threshold=lethal_threshold,
        unknown=unknown,
        name=str(msg.header.frame_id) if name is None else name,
        costs=costs,
    )


def msg_from_grid(
    grid: GridMap,
    stamp: Any = None,
    frame_id: str = "map",
    kit: MessageKit | None = None,
    unknown: np.ndarray | None = None,
) -> Any:
    """:class:`GridMap` → ``nav_msgs/OccupancyGrid`` (obstacles 100, free 0, ``-1`` where ``unknown``).

    ``kit`` defaults to :func:`rclpy_kit`; ``stamp`` (see :func:`stamp_ns`) goes to ``header.stamp`` and
    ``info.map_load_time``.
    """
    kit = rclpy_kit() if kit is None else kit
    f = occupancy_from_grid(grid, unknown)
    info = kit(
        "nav_msgs/msg/MapMetaData",
        map_load_time=_time(kit, stamp),
        resolution=float(f.resolution),
        width=f.width,
        height=f.height,
        origin=_pose(kit, f.origin[0], f.origin[1], f.origin[2]),
    )
    return kit(
        "nav_msgs/msg/OccupancyGrid",
        header=_header(kit, stamp, frame_id),
        info=info,
        data=kit.int8_array(f.data),
    )


# --------------------------------------------------------------------------------------------------
# Path
# --------------------------------------------------------------------------------------------------


def _world_points(points_world: Any) -> np.ndarray:
    try:
        pts = np.asarray(points_world, dtype=float)
    except (TypeError, ValueError):
        raise InputError("path points must be (x, y) numbers in metres") from None
    if pts.size == 0:
        return pts.reshape(0, 2)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InputError(f"path points must be an (N, 2) array of (x, y) metres, got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise InputError("path points must be finite")
    return pts


def path_msg(
    points_world: Any,
    stamp: Any = None,
    frame_id: str = "map",
    kit: MessageKit | None = None,
    yaw: Sequence[float] | np.ndarray | None = None,
) -> Any:
    """A ``nav_msgs/Path`` through world points ``(x, y)`` (metres; an empty path is allowed).

    Orientations: ``yaw`` when given (one per point), else :func:`bcaco.maps.world.headings`. Every pose
    has the path's stamp and frame.
    """
    kit = rclpy_kit() if kit is None else kit
    pts = _world_points(points_world)
    yaws = headings(pts) if yaw is None else np.asarray(yaw, dtype=float).reshape(-1)
    if len(yaws) != len(pts):
        raise InputError(f"path has {len(pts)} points but {len(yaws)} yaw values")
    poses = [
        kit("geometry_msgs/msg/PoseStamped", header=_header(kit, stamp, frame_id), pose=_pose(kit, x, y, a))
        for (x, y), a in zip(pts, yaws, strict=True)
    ]
    return kit("nav_msgs/msg/Path", header=_header(kit, stamp, frame_id), poses=poses)


@dataclass(frozen=True, eq=False)
class PathPoses:
    """A ``nav_msgs/Path`` read back: ``xy`` ``(N, 2)`` metres, ``yaw`` ``(N,)`` radians, frame and stamp."""

    xy: np.ndarray
    yaw: np.ndarray
    frame_id: str
    stamp_ns: int

    def __len__(self) -> int:
        return len(self.xy)


def path_poses(msg: Any) -> PathPoses:
    """The poses of a ``nav_msgs/Path`` message (rclpy or rosbags)."""
    rows = [pose_xy_yaw(p.pose, f"path pose {i}") for i, p in enumerate(msg.poses)]
    arr = np.asarray(rows, dtype=float).reshape(-1, 3)
    header = msg.header
    return PathPoses(arr[:, :2].copy(), arr[:, 2].copy(), str(header.frame_id), stamp_ns(header.stamp))
