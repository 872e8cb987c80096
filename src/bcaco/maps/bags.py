"""ROS 2 bags: read a map (``nav_msgs/OccupancyGrid``) from a bag, write planned paths (``nav_msgs/Path``).

Needs the ``bags`` extra (``pip install 'bcaco[bags]'``, the pure-Python ``rosbags`` package); it is imported
only when a bag is read or written, and its absence is one clear :class:`~bcaco.errors.InputError`.

:func:`read_map_bag` (also ``bcaco.load_map(BAG, topic=..., bag_index=...)``, through the registry's entry in
:mod:`.bag_source`) reads a rosbag2 bag directory
(sqlite3 or MCAP storage, as ``ros2 bag record`` or rosbags' ``Writer`` make it) or a bare ``.mcap`` /
``.db3`` file. The topic defaults to the only ``nav_msgs/msg/OccupancyGrid`` topic of the bag (several, or
none, is an error that lists them); ``index`` picks the message on it (``-1``, the default, the last one;
``0`` the first). The message becomes a :class:`GridMap` by :func:`bcaco.maps.occupancy.grid_from_occupancy`'s
rule (``lethal_threshold``, ``unknown``).

:func:`write_path_bag` writes world points (metres) as a ``nav_msgs/msg/Path`` on ``topic`` (and further
paths, e.g. the smoothed trajectory on ``/plan_smoothed``, from ``extra``), ``header.frame_id`` =
``frame_id``, one message per topic at ``stamp`` (default: now), orientations as
:func:`bcaco.maps.ros_messages.path_msg` gives them. ``OUT.mcap`` is written as a bare MCAP file (replaces an
existing file; ``ros2 bag play``, Foxglove and RViz's bag tools read it); any other path becomes a new rosbag2
directory (MCAP storage, or ``storage="sqlite3"``) and must not exist yet. :func:`read_path_bag` reads such a
Path back.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from collections import deque
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .grid import GridMap
from .occupancy import DEFAULT_LETHAL_THRESHOLD
from .ros_messages import grid_from_msg, path_msg, path_poses, rosbags_kit, stamp_ns

OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
PATH = "nav_msgs/msg/Path"
#: The storages :func:`write_path_bag` writes a rosbag2 directory in.
STORAGES = ("mcap", "sqlite3")


def _rosbags():
    """The rosbags modules, or one clear error when the extra is not installed."""
    try:
        from rosbags import highlevel, rosbag2, typesys
    except ImportError:
        raise InputError(
            "reading or writing ROS 2 bags needs the 'rosbags' package: pip install 'bcaco[bags]'"
        ) from None
    return highlevel, rosbag2, typesys


def _typestore():
    _, _, typesys = _rosbags()
    return typesys.get_typestore(typesys.Stores.ROS2_KILTED)


def _index(index: Any) -> int:
    if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
        raise InputError(f"bag index must be an integer (-1 = the last message), got {index!r}")
    return int(index)


class _Reader:
    """``AnyReader`` opened on ``path`` with rosbags' errors turned into :class:`InputError`."""

    def __init__(self, path: Path):
        highlevel, rosbag2, _ = _rosbags()
        if not path.exists():
            raise InputError(f"bag not found: {path}")
        self._errors = (highlevel.AnyReaderError, rosbag2.ReaderError, KeyError, ValueError, OSError)
        try:
            self.reader = highlevel.AnyReader([path], default_typestore=_typestore())
            self.reader.open()
        except self._errors as exc:
            raise InputError(f"{path}: not a readable ROS 2 bag ({_reason(exc)})") from None
        self.path = path

    def __enter__(self):
        return self.reader

    def __exit__(self, *exc):
        self.reader.close()
        return False


def _reason(exc: BaseException) -> str:
    text = " ".join(str(a) for a in exc.args) or type(exc).__name__
    return text.splitlines()[0] if text else type(exc).__name__


def _topics(reader) -> dict[str, str]:
    return {c.topic: c.msgtype for c in reader.connections}


def _pick_topic(path: Path, reader, topic: str | None, msgtype: str) -> str:
    topics = _topics(reader)
    matching = sorted(t for t, ty in topics.items() if ty == msgtype)
    listing = ", ".join(f"{t} ({ty})" for t, ty in sorted(topics.items())) or "none"
    if topic is None:
        if len(matching) == 1:
            return matching[0]
        if not matching:
            raise InputError(f"{path}: the bag has no {msgtype} topic; its topics: {listing}")
        raise InputError(
            f"{path}: the bag has {len(matching)} {msgtype} topics ({', '.join(matching)}); choose one with "
            "topic="
        )
    if topic not in topics:
        have = ", ".join(matching) or "none"
        raise InputError(f"{path}: no topic {topic!r} in the bag; its {msgtype} topics: {have}")
    if topics[topic] != msgtype:
        raise InputError(f"{path}: topic {topic} carries {topics[topic]}, not {msgtype}")
    return topic


def _message(path: Path, topic: str | None, index: Any, msgtype: str):
    """The ``index``-th message of ``msgtype`` on ``topic`` (deserialized), and the topic."""
    i = _index(index)
    with _Reader(path) as reader:
        chosen = _pick_topic(path, reader, topic, msgtype)
        conns = [c for c in reader.connections if c.topic == chosen]
        keep: deque = deque(maxlen=-i if i < 0 else 1)
        count = 0
        for conn, _stamp, raw in reader.messages(connections=conns):
            if i < 0 or count == i:
                keep.append((conn, raw))
            count += 1
            if 0 <= i < count:
                break
        if not count:
            raise InputError(f"{path}: topic {chosen} has no messages")
        if (i >= 0 and count <= i) or (i < 0 and count < -i):
            many = "message" if count == 1 else "messages"
            raise InputError(
                f"{path}: topic {chosen} has {count} {many}; the bag index must be in {-count}..{count - 1}"
            )
        conn, raw = keep[0]
        try:
            return reader.deserialize(raw, conn.msgtype), chosen
        except Exception as exc:  # rosbags raises its own error types for corrupt data
            raise InputError(
                f"{path}: cannot decode a {msgtype} message on {chosen} ({_reason(exc)})"
            ) from None


def read_map_bag(
    path: str | os.PathLike,
    topic: str | None = None,
    index: int = -1,
    *,
    lethal_threshold: int = DEFAULT_LETHAL_THRESHOLD,
    unknown: str = "obstacle",
    name: str | None = None,
    costs: bool = False,
) -> GridMap:
    """The OccupancyGrid number ``index`` (default the last) on ``topic`` of a bag, as a :class:`GridMap`
    (``costs=True``: the free cells' values 1..99 as costs ``v / 100``)."""
    p = Path(path)
    msg, chosen = _message(p, topic, index, OCCUPANCY_GRID)
    try:
        return grid_from_msg(
            msg,
            lethal_threshold=lethal_threshold,
            unknown=unknown,
            name=p.stem if name is None else name,
            costs=costs,
        )
    except InputError as exc:
        raise InputError(f"{p}, topic {chosen}: {exc}") from None


def _storage(storage: str | None) -> str:
    s = "mcap" if storage is None else str(storage).strip().lower()
    if s not in STORAGES:
        raise InputError(f"bag storage must be one of {', '.join(STORAGES)}, got {storage!r}")
    return s


def write_path_bag(
    path: str | os.PathLike,
    points_world,
    frame_id: str = "map",
    topic: str = "/plan",
    stamp: Any = None,
    extra: Mapping[str, Any] | None = None,
    *,
    storage: str | None = None,
) -> Path:
    """Write ``points_world`` (``(N, 2)`` metres) as a ``nav_msgs/msg/Path`` on ``topic`` (see the module
    docstring); ``extra`` maps more topics to more point arrays. Returns the path written."""
    _, rosbag2, _ = _rosbags()
    out = Path(path)
    bare = out.suffix.lower() == ".mcap"
    kind = "mcap" if bare else _storage(storage)
    if bare and storage is not None and _storage(storage) != "mcap":
        raise InputError(f"{out}: a .mcap file is MCAP storage; drop storage={storage!r} or rename it")
    paths = {topic: points_world, **dict(extra or {})}
    for t in paths:
        if not isinstance(t, str) or not t.startswith("/") or len(t) < 2:
            raise InputError(f"bag topic must be an absolute ROS name like /plan, got {t!r}")
    ns = time.time_ns() if stamp is None else stamp_ns(stamp)
    store = _typestore()
    kit = rosbags_kit(store)
    msgs = {t: path_msg(pts, ns, frame_id, kit) for t, pts in paths.items()}
    for t, m in msgs.items():
        if not m.poses:
            raise InputError(f"no points to write on {t}: a path needs at least one point")
    if not out.parent.is_dir():
        raise InputError(f"path bag {out}: directory {out.parent} does not exist")
    if not bare and out.exists():
        raise InputError(f"path bag {out} exists already; give a new directory name (or a .mcap file)")
    if bare and out.is_dir():
        raise InputError(f"path bag {out} is a directory")
    tmp = Path(tempfile.mkdtemp(prefix=".bcaco-bag-", dir=out.parent)) if bare else None
    target = tmp / out.stem if tmp is not None else out
    plugin = rosbag2.StoragePlugin.MCAP if kind == "mcap" else rosbag2.StoragePlugin.SQLITE3
    try:
        writer = rosbag2.Writer(target, version=rosbag2.Writer.VERSION_LATEST, storage_plugin=plugin)
        with writer:
            for t, m in msgs.items():
                conn = writer.add_connection(t, PATH, typestore=store)
                writer.write(conn, ns, store.serialize_cdr(m, PATH))
        if bare:
            os.replace(target / f"{target.name}.mcap", out)
    except OSError as exc:
        raise InputError(f"cannot write path bag {out}: {exc.strerror or exc}") from None
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    return out


def read_path_bag(path: str | os.PathLike, topic: str | None = None, index: int = -1):
    """The ``nav_msgs/msg/Path`` number ``index`` on ``topic`` of a bag, as
    :class:`bcaco.maps.ros_messages.PathPoses` (``xy``, ``yaw``, ``frame_id``, ``stamp_ns``)."""
    msg, _ = _message(Path(path), topic, index, PATH)
    return path_poses(msg)


def bag_topics(path: str | os.PathLike) -> dict[str, str]:
    """``{topic: message type}`` of a bag."""
    p = Path(path)
    with _Reader(p) as reader:
        return _topics(reader)
