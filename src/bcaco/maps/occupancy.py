"""OccupancyGrid values ⇄ :class:`GridMap`: value classification, the lethal threshold, the unknown policy,
costs from values, and ``nav_msgs/OccupancyGrid`` fields, without ROS installed.

An OccupancyGrid is ``info.width`` × ``info.height`` int8 values in ``data``, row-major **from the bottom
row** (row 0 of ``data`` is at ``info.origin``, the map's lower-left corner), ``info.resolution`` metres per
cell and ``info.origin`` the world pose of that corner. Values: ``-1`` unknown, ``0..100`` occupancy
probability or cost (Nav2's costmaps publish ``100`` lethal, ``99`` inscribed, ``1..98`` inflation cost).

Values are read as costmap_2d's static layer reads them (:func:`classify_values`): the value as an
unsigned byte ``u``; ``u == 255`` is unknown, ``u >= lethal_threshold`` occupied, the rest free. Unknown
cells follow the ``unknown`` policy (:func:`check_unknown`: ``"obstacle"``, the default, or ``"free"``).
With ``costs=True`` a free cell's value ``v`` in 1..99 becomes its cost ``v / 100`` (:func:`value_costs`: a
Nav2 costmap's inflation, or a map_server map in ``scale`` mode); the default keeps them plain free.
:func:`planning_grid` applies the three; map_server maps (:mod:`.map_server`) and messages
(:mod:`.ros_messages`) both go through it.

:func:`grid_from_occupancy` reads OccupancyGrid fields: a cell is an obstacle when
``u >= lethal_threshold`` (default 65, map_server's ``occupied_thresh``; ``99`` keeps a costmap's inscribed
cells out, ``100`` only its lethal ones). The rows are flipped (bcaco's row 0 is the top), so
``GridMap.cell_to_world`` gives the same world point as the OccupancyGrid's cell. The origin's position
becomes the GridMap's origin; an origin with a yaw (a rotated map) is refused with
:class:`~bcaco.errors.InputError`, since neither bcaco nor Nav2's planners apply it.

:func:`occupancy_from_grid` is the inverse: obstacles ``100``, free ``0``, and ``-1`` where an optional
``unknown`` mask is set (a :class:`GridMap` itself keeps no unknown cells; a map_server map's
:class:`~bcaco.maps.map_server.RosOccupancy` does, and :func:`~bcaco.maps.map_server.occupancy_from_ros`
gives the fields map_server would publish for it). ``grid → fields → grid`` is exact, and so is ``fields →
grid → fields`` for fields whose values are only 0 and 100.

The message wrappers (``bcaco.ros.grid_from_msg`` / ``msg_from_grid``) sit on top of this module.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .grid import GridMap

#: OccupancyGrid values.
OCCUPIED, FREE, UNKNOWN = 100, 0, -1
#: What unknown cells become: obstacles or free cells.
UNKNOWN_POLICIES = ("obstacle", "free")
#: Default obstacle threshold for OccupancyGrid values (map_server's default ``occupied_thresh`` 0.65).
DEFAULT_LETHAL_THRESHOLD = 65
#: An origin yaw below this (radians) counts as zero (a quaternion round trip leaves ~1e-16).
YAW_TOLERANCE = 1e-9


# --------------------------------------------------------------------------------------------------
# values
# --------------------------------------------------------------------------------------------------


def check_unknown(unknown: str) -> str:
    """The unknown policy, ``"obstacle"`` or ``"free"`` (case and spaces ignored); else InputError."""
    u = str(unknown).strip().lower()
    if u not in UNKNOWN_POLICIES:
        raise InputError(f"unknown= must be 'obstacle' or 'free', got {unknown!r}")
    return u


def check_lethal(lethal_threshold) -> int:
    """The lethal threshold as an int 1..254; else InputError."""
    if isinstance(lethal_threshold, bool) or not isinstance(lethal_threshold, (int, np.integer)):
        raise InputError(f"lethal_threshold must be an integer 1..254, got {lethal_threshold!r}")
    if not 1 <= int(lethal_threshold) <= 254:
        raise InputError(f"lethal_threshold must be an integer 1..254, got {lethal_threshold!r}")
    return int(lethal_threshold)


def classify_values(data: np.ndarray, lethal_threshold: int = 100) -> tuple[np.ndarray, ...]:
    """``(occupied, free, unknown)`` masks of OccupancyGrid values, read as costmap_2d's static layer does.

    The value as an unsigned byte ``u``: 255 (−1) is unknown, ``u >= lethal_threshold`` occupied, the rest
    free.
    """
    u = np.asarray(data).astype(np.int8).view(np.uint8)
    unknown = u == 255
    occupied = (u >= lethal_threshold) & ~unknown
    free = ~(occupied | unknown)
    return occupied, free, unknown


def value_costs(values: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Costs from OccupancyGrid values (``(H, W)``, bcaco row order): ``v / 100`` where a cell is ``free``
    and ``1 ≤ v ≤ 99``, else 0."""
    v = np.asarray(values).astype(np.int16)
    keep = np.asarray(free, dtype=bool) & (v >= 1) & (v <= 99)
    return np.where(keep, v / 100.0, 0.0)


def planning_grid(
    values: np.ndarray,
    masks: tuple[np.ndarray, ...],
    unknown: str = "obstacle",
    *,
    costs: bool = False,
    resolution: float | None = None,
    origin=None,
    name: str = "",
) -> GridMap:
    """The :class:`GridMap` of OccupancyGrid ``values`` (``(H, W)``, bcaco row order) and their
    ``(occupied, free, unknown)`` ``masks`` (:func:`classify_values`): the occupied cells are obstacles,
    and the unknown ones unless ``unknown="free"``; ``costs=True`` keeps the free cells' values 1..99 as
    costs ``v / 100``."""
    policy = check_unknown(unknown)
    occupied, free, unk = masks
    occ = occupied | unk if policy == "obstacle" else occupied
    cost = value_costs(values, free) if costs else None
    return GridMap(occ, resolution=resolution, origin=origin, name=name, cost=cost)


# --------------------------------------------------------------------------------------------------
# OccupancyGrid fields
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class OccupancyFields:
    """The payload of a ``nav_msgs/OccupancyGrid``: ``data`` (int8, ``height * width``, row-major from the
    bottom row), ``width``, ``height``, ``resolution`` (m/cell) and ``origin`` ``(x, y, yaw)``."""

    data: np.ndarray
    width: int
    height: int
    resolution: float
    origin: tuple[float, float, float]

    def rows(self) -> np.ndarray:
        """``data`` as an ``(height, width)`` array in OccupancyGrid order (row 0 at the origin)."""
        return self.data.reshape(self.height, self.width)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, OccupancyFields):
            return NotImplemented
        return (
            (self.width, self.height, self.resolution, self.origin)
            == (other.width, other.height, other.resolution, other.origin)
            and bool(np.array_equal(self.data, other.data))
        )  # fmt: skip

    __hash__ = None  # type: ignore[assignment]


def _dimension(value, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) <= 0:
        raise InputError(f"OccupancyGrid {what} must be a positive integer, got {value!r}")
    return int(value)


def check_origin(origin, what: str = "OccupancyGrid") -> tuple[float, float, float]:
    """``(x, y[, yaw])`` as three finite floats; a yaw other than 0 raises :class:`InputError`."""
    try:
        o = tuple(float(v) for v in origin)
    except (TypeError, ValueError):
        raise InputError(f"{what} origin must be (x, y[, yaw]) numbers, got {origin!r}") from None
    if len(o) == 2:
        o = (*o, 0.0)
    if len(o) != 3 or not all(math.isfinite(v) for v in o):
        raise InputError(f"{what} origin must be (x, y[, yaw]) finite numbers, got {origin!r}")
    if abs(o[2]) > YAW_TOLERANCE:
        raise InputError(
            f"{what} origin has a yaw of {o[2]:.6g} rad ({math.degrees(o[2]):.4g} deg); only maps aligned "
            "with their frame (yaw 0) are supported: rotate the map, or publish it in a frame with that yaw"
        )
    return (o[0], o[1], 0.0)


def check_fields(data, width, height, resolution, origin=(0.0, 0.0, 0.0)) -> OccupancyFields:
    """Validated :class:`OccupancyFields` (``data`` may be any int sequence, bytes or an int8 array)."""
    w, h = _dimension(width, "width"), _dimension(height, "height")
    try:
        res = float(resolution)
    except (TypeError, ValueError):
        raise InputError(f"OccupancyGrid resolution must be a number, got {resolution!r}") from None
    if not (math.isfinite(res) and res > 0):
        raise InputError(f"OccupancyGrid resolution must be positive, got {resolution!r}")
    o = check_origin(origin)
    if isinstance(data, (bytes, bytearray, memoryview)):
        arr = np.frombuffer(bytes(data), dtype=np.int8)
    else:
        raw = np.asarray(data)
        if raw.dtype == np.int8:
            arr = raw.reshape(-1)
        elif raw.size == 0 or np.issubdtype(raw.dtype, np.integer):
            wide = raw.reshape(-1).astype(np.int64)
            if wide.size and (wide.min() < -128 or wide.max() > 127):
                lo, hi = int(wide.min()), int(wide.max())
                raise InputError(f"OccupancyGrid data must be int8 values (-128..127), got {lo}..{hi}")
            arr = wide.astype(np.int8)
        else:
            raise InputError(f"OccupancyGrid data must be integers, got dtype {raw.dtype}")
    if arr.size != w * h:
        raise InputError(
            f"OccupancyGrid data has {arr.size} values, but width x height is {w} x {h} = {w * h}"
        )
    arr = np.array(arr, dtype=np.int8, copy=True)
    arr.setflags(write=False)
    return OccupancyFields(arr, w, h, res, o)


def occupancy_masks(fields: OccupancyFields, lethal_threshold: int = DEFAULT_LETHAL_THRESHOLD):
    """``(occupied, free, unknown)`` boolean ``(H, W)`` masks in bcaco row order (row 0 = top)."""
    lethal = check_lethal(lethal_threshold)
    top_first = fields.rows()[::-1]
    return classify_values(top_first, lethal)


def grid_from_occupancy(
    data,
    width: int,
    height: int,
    resolution: float,
    origin=(0.0, 0.0, 0.0),
    *,
    lethal_threshold: int = DEFAULT_LETHAL_THRESHOLD,
    unknown: str = "obstacle",
    name: str = "",
    costs: bool = False,
) -> GridMap:
    """OccupancyGrid fields → :class:`GridMap` (see the module docstring for the rule).

    >>> g = grid_from_occupancy([0, 100, -1, 0, 0, 70], width=3, height=2, resolution=0.5, origin=(1, 2, 0))
    >>> g.occupancy.astype(int).tolist(), g.origin, g.cell_to_world((1, 1))
    ([[0, 0, 1], [0, 1, 1]], (1.0, 2.0, 0.0), (1.75, 2.25))
    """
    policy = check_unknown(unknown)
    fields = check_fields(data, width, height, resolution, origin)
    masks = occupancy_masks(fields, lethal_threshold)
    return planning_grid(
        fields.rows()[::-1],
        masks,
        policy,
        costs=costs,
        resolution=fields.resolution,
        origin=fields.origin,
        name=name,
    )


def grid_from_fields(fields: OccupancyFields, **options) -> GridMap:
    """:func:`grid_from_occupancy` for an :class:`OccupancyFields`."""
    return grid_from_occupancy(
        fields.data, fields.width, fields.height, fields.resolution, fields.origin, **options
    )


def occupancy_from_grid(grid: GridMap, unknown: np.ndarray | None = None) -> OccupancyFields:
    """:class:`GridMap` → OccupancyGrid fields: obstacles 100, free 0, ``-1`` where ``unknown`` (an
    ``(H, W)`` mask in bcaco row order) is set. The grid needs a resolution; its origin's yaw must be 0.

    >>> f = occupancy_from_grid(GridMap([[0, 1], [0, 0]], resolution=0.1, origin=(-1, -2)))
    >>> f.data.tolist(), f.width, f.height, f.origin
    ([0, 0, 0, 100], 2, 2, (-1.0, -2.0, 0.0))
    """
    if grid.resolution is None:
        raise InputError(
            f"map {grid.name or '<array>'} has no resolution: an OccupancyGrid needs one (give resolution=)"
        )
    values = np.where(grid.occupancy, np.int8(OCCUPIED), np.int8(FREE)).astype(np.int8)
    if unknown is not None:
        mask = np.asarray(unknown, dtype=bool)
        if mask.shape != grid.shape:
            raise InputError(f"unknown mask has shape {mask.shape}, the map {grid.shape}")
        values[mask] = UNKNOWN
    origin = check_origin(grid.origin or (0.0, 0.0, 0.0), f"map {grid.name or '<array>'}")
    return check_fields(values[::-1].reshape(-1), grid.width, grid.height, grid.resolution, origin)
