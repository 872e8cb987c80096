"""ROS ``nav_msgs/OccupancyGrid`` fields ⇄ :class:`GridMap`, without ROS installed.

An OccupancyGrid is ``info.width`` × ``info.height`` int8 values in ``data``, row-major **from the bottom
row** (row 0 of ``data`` is at ``info.origin``, the map's lower-left corner), ``info.resolution`` metres per
cell and ``info.origin`` the world pose of that corner. Values: ``-1`` unknown, ``0..100`` occupancy
probability or cost (Nav2's costmaps publish ``100`` lethal, ``99`` inscribed, ``1..98`` inflation cost).

:func:`grid_from_occupancy` reads such fields as costmap_2d's static layer reads them (the value as an
unsigned byte ``u``; ``u == 255`` is unknown, :func:`bcaco.maps.ros.classify_values`): a cell is an obstacle
when ``u >= lethal_threshold`` (default 65, map_server's ``occupied_thresh``; ``99`` keeps a costmap's
inscribed cells out, ``100`` only its lethal ones), unknown cells follow the ``unknown`` policy
(``"obstacle"``, the default, or ``"free"``, as for map_server maps). The rows are flipped (bcaco's row 0 is
the top), so ``GridMap.cell_to_world`` gives the same world point as the OccupancyGrid's cell. With
``costs=True`` a free cell's value ``v`` in 1..99 becomes its cost ``v / 100`` (a Nav2 costmap's inflation,
:func:`bcaco.maps.costs.value_costs`); the default keeps them plain free. The origin's
position becomes the GridMap's origin; an origin with a yaw (a rotated map) is refused with
:class:`~bcaco.errors.InputError`, since neither bcaco nor Nav2's planners apply it.

:func:`occupancy_from_grid` is the inverse: obstacles ``100``, free ``0``, and ``-1`` where an optional
``unknown`` mask is set (a :class:`GridMap` itself keeps no unknown cells; :class:`RosOccupancy` does, and
:func:`occupancy_from_ros` gives the fields map_server would publish for a map file). ``grid → fields →
grid`` is exact, and so is ``fields → grid → fields`` for fields whose values are only 0 and 100.

The message wrappers (``bcaco.ros.grid_from_msg`` / ``msg_from_grid``) sit on top of this module.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .costs import value_costs
from .grid import GridMap
from .ros import FREE, OCCUPIED, UNKNOWN, RosOccupancy, _check_lethal, check_unknown, classify_values

#: Default obstacle threshold for OccupancyGrid values (map_server's default ``occupied_thresh`` 0.65).
DEFAULT_LETHAL_THRESHOLD = 65
#: An origin yaw below this (radians) counts as zero (a quaternion round trip leaves ~1e-16).
YAW_TOLERANCE = 1e-9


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
    lethal = _check_lethal(lethal_threshold)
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
    occupied, free, unk = occupancy_masks(fields, lethal_threshold)
    occ = occupied | unk if policy == "obstacle" else occupied
    cost = value_costs(fields.rows()[::-1], free) if costs else None
    return GridMap(occ, resolution=fields.resolution, origin=fields.origin, name=name, cost=cost)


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
            f"map {grid.name or '<array>'} has no resolution: an OccupancyGrid needs one (give --resolution)"
        )
    values = np.where(grid.occupancy, np.int8(OCCUPIED), np.int8(FREE)).astype(np.int8)
    if unknown is not None:
        mask = np.asarray(unknown, dtype=bool)
        if mask.shape != grid.shape:
            raise InputError(f"unknown mask has shape {mask.shape}, the map {grid.shape}")
        values[mask] = UNKNOWN
    origin = check_origin(grid.origin or (0.0, 0.0, 0.0), f"map {grid.name or '<array>'}")
    return check_fields(values[::-1].reshape(-1), grid.width, grid.height, grid.resolution, origin)


def occupancy_from_ros(occ: RosOccupancy) -> OccupancyFields:
    """The OccupancyGrid fields map_server publishes for a map file read by
    :func:`bcaco.maps.ros.read_ros_occupancy` (its values, rows flipped to bottom-first)."""
    m = occ.meta
    h, w = occ.shape
    return check_fields(np.asarray(occ.data)[::-1].reshape(-1), w, h, m.resolution, m.origin)
