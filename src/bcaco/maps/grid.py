"""The immutable occupancy grid every planner reads.

Conventions (SPEC §1), fixed here once for the whole package:

* ``occupancy`` has shape ``(H, W)``; ``True`` = obstacle. Cells are ``(row, col)``; row 0 is the
  first line of a text map and the top row of an image.
* Cell ``(r, c)`` is the closed unit square ``x ∈ [c, c+1], y ∈ [r, r+1]`` in grid units; its centre is
  ``(c + 0.5, r + 0.5)``. Continuous points are always ``(x, y)``, x along columns, y down the rows.
* With a ``resolution`` (metres per cell) and an ``origin`` (world pose ``(x, y, yaw)`` of the map's
  lower-left corner, ROS map_server convention), ``world = origin + resolution · (x, H − y)``.
  Like Nav2's costmap, the origin's yaw is stored but not applied.
* An optional ``cost`` array ``(H, W)`` of floats in ``[0, 1]`` grades the free cells: a planner
  given ``cost_weight=w`` minimises ``∫ (1 + w·cost(p)) ds`` along its path (:mod:`bcaco.geometry.cost`).
  Obstacles stay boolean: a cost of 1 is traversable but expensive.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from ..errors import InputError

Cell = tuple[int, int]
Point = tuple[float, float]


class GridMap:
    """An immutable occupancy grid with optional metric frame.

    >>> m = GridMap([[0, 1], [0, 0]])
    >>> m.shape, m.is_free((0, 0)), m.is_free((0, 1))
    ((2, 2), True, False)
    >>> m.cell_center((1, 0))
    (0.5, 1.5)
    """

    __slots__ = ("_occ", "_resolution", "_origin", "_name", "_key", "_free_count", "_cost")
    _occ: np.ndarray
    _cost: np.ndarray | None
    _resolution: float | None
    _origin: tuple[float, float, float] | None
    _name: str
    _key: str | None
    _free_count: int

    def __init__(
        self,
        occupancy: Iterable,
        resolution: float | None = None,
        origin: Sequence[float] | None = None,
        name: str = "",
        cost: Iterable | None = None,
    ) -> None:
        occ = np.array(occupancy, dtype=bool, copy=True)
        if occ.ndim != 2:
            raise InputError(f"map {name or '<array>'}: occupancy must be 2-D, got shape {occ.shape}")
        if occ.size == 0:
            raise InputError(f"map {name or '<array>'}: the map is empty")
        occ = np.ascontiguousarray(occ)
        occ.setflags(write=False)
        if resolution is not None:
            resolution = float(resolution)
            if not math.isfinite(resolution) or resolution <= 0:
                raise InputError(f"map {name or '<array>'}: resolution must be positive, got {resolution}")
        if origin is not None:
            o = tuple(float(v) for v in origin)
            if len(o) == 2:
                o = (*o, 0.0)
            if len(o) != 3 or not all(math.isfinite(v) for v in o):
                raise InputError(f"map {name or '<array>'}: origin must be (x, y[, yaw]), got {origin!r}")
            origin = o
        elif resolution is not None:
            origin = (0.0, 0.0, 0.0)
        object.__setattr__(self, "_occ", occ)
        object.__setattr__(self, "_cost", None if cost is None else _check_cost(cost, occ.shape, name))
        object.__setattr__(self, "_resolution", resolution)
        object.__setattr__(self, "_origin", origin)
        object.__setattr__(self, "_name", str(name))
        object.__setattr__(self, "_key", None)
        object.__setattr__(self, "_free_count", int(occ.size - int(occ.sum())))

    def __setattr__(self, key, value):  # immutability
        raise AttributeError("GridMap is immutable")

    # -- basic properties -------------------------------------------------------------------
    @property
    def occupancy(self) -> np.ndarray:
        """Read-only boolean array ``(H, W)``; True = obstacle (a view that cannot be made writeable)."""
        view = self._occ.view()
        view.setflags(write=False)
        return view

    @property
    def resolution(self) -> float | None:
        """Metres per cell, or None when the map has no metric frame."""
        return self._resolution

    @property
    def origin(self) -> tuple[float, float, float] | None:
        """World pose ``(x, y, yaw)`` of the map's lower-left corner (ROS convention)."""
        return self._origin

    @property
    def name(self) -> str:
        return self._name

    @property
    def cost(self) -> np.ndarray | None:
        """Read-only float64 array ``(H, W)`` of cell costs in ``[0, 1]``, or None when the map has none."""
        if self._cost is None:
            return None
        view = self._cost.view()
        view.setflags(write=False)
        return view

    @property
    def shape(self) -> tuple[int, int]:
        h, w = self._occ.shape
        return h, w

    @property
    def height(self) -> int:
        return self._occ.shape[0]

    @property
    def width(self) -> int:
        return self._occ.shape[1]

    @property
    def size_text(self) -> str:
        """``"WxH"``, width by height, as image sizes are written: every size bcaco prints uses it (the
        array ``shape`` is ``(H, W)``). ``GridMap(np.zeros((2, 3))).size_text == "3x2"``."""
        return f"{self.width}x{self.height}"

    @property
    def free_count(self) -> int:
        return self._free_count

    @property
    def obstacle_count(self) -> int:
        return self._occ.size - self._free_count

    @property
    def key(self) -> str:
        """Content hash of the occupancy (and of the costs, when the map has them): equal grids have equal
        keys; a map without costs keeps the key it always had."""
        key = self._key
        if key is None:
            import hashlib  # here: OpenSSL's start-up costs `import bcaco` (the key is computed on demand)

            h = hashlib.sha1()
            h.update(np.asarray(self.shape, dtype=np.int64).tobytes())
            h.update(np.packbits(self._occ).tobytes())
            if self._cost is not None:
                h.update(b"cost")
                h.update(self._cost.tobytes())
            key = h.hexdigest()
            object.__setattr__(self, "_key", key)
        return key

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GridMap):
            return NotImplemented
        return (
            self.shape == other.shape
            and self._resolution == other._resolution
            and self._origin == other._origin
            and bool(np.array_equal(self._occ, other._occ))
            and _same_cost(self._cost, other._cost)
        )

    def __hash__(self) -> int:
        return hash((self.key, self._resolution, self._origin))

    def __repr__(self) -> str:
        extra = f", resolution={self._resolution}, origin={self._origin}" if self._resolution else ""
        if self._cost is not None:
            extra += ", with costs"
        nm = f"{self._name!r}, " if self._name else ""
        return f"GridMap({nm}{self.size_text}, {self.obstacle_count} obstacles{extra})"

    def with_(self, **changes: Any) -> GridMap:
        """A copy with some of occupancy / resolution / origin / name / cost replaced."""
        kw: dict[str, Any] = dict(
            occupancy=self._occ, resolution=self._resolution, origin=self._origin, name=self._name,
            cost=self._cost,
        )  # fmt: skip
        kw.update(changes)
        return GridMap(**kw)

    def with_cost(self, cost: Iterable | None) -> GridMap:
        """A copy with the cell costs ``cost`` (float ``(H, W)`` in ``[0, 1]``; None removes them)."""
        return self.with_(cost=cost)

    # -- cells --------------------------------------------------------------------------------
    def in_bounds(self, cell: Cell) -> bool:
        r, c = cell
        return 0 <= r < self.height and 0 <= c < self.width

    def is_free(self, cell: Cell) -> bool:
        """True when ``cell`` is inside the map and not an obstacle."""
        return self.in_bounds(cell) and not bool(self._occ[cell[0], cell[1]])

    def free_cells(self) -> np.ndarray:
        """All free cells as an ``(N, 2)`` int array of ``(row, col)``, row-major order."""
        return np.argwhere(~self._occ)

    # -- conversions --------------------------------------------------------------------------
    @staticmethod
    def cell_center(cell: Cell) -> Point:
        """Centre ``(x, y)`` of cell ``(row, col)`` in grid units."""
        r, c = cell
        return (c + 0.5, r + 0.5)

    def point_to_cell(self, point: Point) -> Cell:
        """The cell ``(row, col)`` containing point ``(x, y)`` (points on a shared edge go right/down)."""
        x, y = point
        return (int(math.floor(y)), int(math.floor(x)))

    def _require_frame(self) -> tuple[float, tuple[float, float, float]]:
        if self._resolution is None or self._origin is None:
            raise InputError(f"map {self._name or '<array>'} has no resolution: world coordinates unknown")
        return self._resolution, self._origin

    def point_to_world(self, point: Point) -> Point:
        """Grid point ``(x, y)`` → world ``(X, Y)`` in metres: ``origin + res·(x, H − y)``."""
        res, (ox, oy, _yaw) = self._require_frame()
        x, y = point
        return (ox + res * x, oy + res * (self.height - y))

    def world_extent(self) -> tuple[float, float, float, float]:
        """``(x0, x1, y0, y1)``: the world box the map covers, in metres (matplotlib's ``extent`` order)."""
        res, (ox, oy, _yaw) = self._require_frame()
        return (ox, ox + self.width * res, oy, oy + self.height * res)

    def world_to_point(self, world: Point) -> Point:
        """World ``(X, Y)`` in metres → grid point ``(x, y)``."""
        res, (ox, oy, _yaw) = self._require_frame()
        wx, wy = world
        return ((wx - ox) / res, self.height - (wy - oy) / res)

    def cell_to_world(self, cell: Cell) -> Point:
        """World coordinates of a cell's centre."""
        return self.point_to_world(self.cell_center(cell))

    def world_to_cell(self, world: Point) -> Cell:
        """The cell containing a world point."""
        return self.point_to_cell(self.world_to_point(world))

    def points_to_world(self, points: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`point_to_world` for an ``(N, 2)`` array of ``(x, y)``."""
        res, (ox, oy, _yaw) = self._require_frame()
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.column_stack([ox + res * p[:, 0], oy + res * (self.height - p[:, 1])])


def _same_cost(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is b
    return bool(np.array_equal(a, b))


def _check_cost(cost: Iterable, shape: tuple[int, ...], name: str) -> np.ndarray:
    """``cost`` as a read-only float64 copy of ``shape``, every value finite and in ``[0, 1]``."""
    where = f"map {name or '<array>'}"
    try:
        arr = np.array(cost, dtype=np.float64, copy=True)
    except (TypeError, ValueError):
        raise InputError(f"{where}: cost must be an array of numbers in [0, 1]") from None
    if arr.shape != tuple(shape):
        raise InputError(f"{where}: cost has shape {arr.shape}, the occupancy {tuple(shape)}")
    bad = ~np.isfinite(arr) | (arr < 0) | (arr > 1)
    if bad.any():
        r, c = (int(v) for v in np.argwhere(bad)[0])
        raise InputError(
            f"{where}: cost must be finite and in [0, 1], got {float(arr[r, c])!r} at cell {r},{c}"
        )
    arr = np.ascontiguousarray(arr)
    arr.setflags(write=False)
    return arr
