"""What a planner solves: :class:`Problem` (a map, a start and a goal, the collision rule, the node set and
the run's limits), validated once on construction."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..geometry.base import DEFAULT_MEMORY_LIMIT, check_vertices, cost_field, default_rule, rule_code
from ..geometry.points import MAX_SIDE, Point, home_cell
from ..maps.grid import Cell, GridMap
from .cache import _fields_cache, component_labels


class _computed_once:
    """A property computed on first access and kept in the instance's ``__dict__`` (which later accesses
    read without calling anything). ``functools.cached_property`` does the same under a lock in Python
    3.11, which took the two reads of a query 3.5-5 µs against 2.6 here; the values are pure functions of
    the frozen instance, so two threads computing one at once agree."""

    def __init__(self, func: Callable[[Any], Any]) -> None:
        self.func = func
        self.name = func.__name__
        self.__doc__ = func.__doc__

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            return self
        value = obj.__dict__[self.name] = self.func(obj)
        return value


@dataclass(frozen=True)
class Problem:
    """What to solve: a map, a start and a goal, the collision rule and the node set (``vertices``).

    ``vertices="centres"`` (default): the start and goal are cells ``(row, col)`` (a :class:`Point` at a
    cell's centre is taken as that cell) and paths join cell centres. ``vertices="corners"``: they are
    points (:class:`Point`) anywhere in free space, or cells meaning their centres, and paths are polylines of
    real points through the lattice (SPEC §1). Either way :attr:`start_point` / :attr:`goal_point` are the
    endpoints as points and :attr:`start` / :attr:`goal` the cells they lie in (for a point on a grid line or
    a lattice point: a free cell it touches — under ``gppc`` at a double corner its own cell, the one whose
    top-left corner it is).

    ``cost_weight`` ``w`` (≥ 0) makes planners minimise ``∫ (1 + w·cost) ds`` over the map's cell costs
    (:attr:`cost_field`); 0 (default), or a map without costs, is plain length.
    """

    map: GridMap
    #: The start as given (a cell, or a :class:`Point`), and after construction the cell it lies in.
    start: Cell
    #: The goal, as :attr:`start`.
    goal: Cell
    #: The collision rule (SPEC §1). None, allowed on construction only, is the node set's default
    #: (``strict`` with centres, ``gppc`` with corners): after construction it is always a rule's name.
    collision: str = None  # type: ignore[assignment]
    #: Largest number of bytes a planner may allocate for its data structures (None = no limit).
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT
    #: Seconds a run may take (None = no limit): checked between iterations (ACO) or expansion batches
    #: (search planners); a run that exceeds it stops there with ``stats["stopped"] = "time_limit"``.
    time_limit: float | None = None
    #: Weight ``w`` of the map's cell costs: a path costs ``∫ (1 + w·cost) ds`` (0 = its length).
    cost_weight: float = 0.0
    #: The node set: ``"centres"`` or ``"corners"``.
    vertices: str = "centres"

    def __post_init__(self) -> None:
        object.__setattr__(self, "collision", default_rule(self.vertices, self.collision))
        check_vertices(self.vertices, self.collision)
        object.__setattr__(self, "cost_weight", check_cost_weight(self.cost_weight))
        limit = self.memory_limit
        if (
            limit is not None
            and not (type(limit) is int and limit >= 0)
            and (isinstance(limit, bool) or not isinstance(limit, (int, np.integer)) or limit < 0)
        ):
            raise InputError(f"memory_limit must be a non-negative number of bytes or None, got {limit!r}")
        if self.time_limit is not None:
            object.__setattr__(self, "time_limit", check_time_limit(self.time_limit))
        occ = self.map._occ  # read only here: the public view is made afresh on every access
        corners = self.vertices == "corners"
        if corners and max(occ.shape) > MAX_SIDE:
            size = self.map.size_text
            raise InputError(f"vertices=corners takes maps of up to {MAX_SIDE} cells a side, not {size}")
        for label in ("start", "goal"):
            value = getattr(self, label)
            if isinstance(value, Point):
                point = value
                if not corners:
                    cell = _centre_cell(point, label)
                    _check_cell(self.map, occ, cell, label)
                else:
                    cell = home_cell(occ, point, self.collision, label, self.map.size_text)
            else:
                cell = _as_cell(value, label)
                _check_cell(self.map, occ, cell, label)
                point = None
            object.__setattr__(self, label, cell)
            self.__dict__["_start_point" if label == "start" else "_goal_point"] = point

    @property
    def start_point(self) -> Point:
        """The start as a :class:`Point` (a cell's centre unless given as a point in corner mode)."""
        p = self.__dict__.get("_start_point")
        return p if p is not None else Point.centre(self.start)

    @property
    def goal_point(self) -> Point:
        """The goal as a :class:`Point` (see :attr:`start_point`)."""
        p = self.__dict__.get("_goal_point")
        return p if p is not None else Point.centre(self.goal)

    @property
    def corners(self) -> bool:
        """True in corner mode (``vertices="corners"``)."""
        return self.vertices == "corners"

    @property
    def strict(self) -> int:
        return rule_code(self.collision)

    @property
    def label_rule(self) -> str:
        """The centre-mode rule whose components are this problem's: cells joined through an edge
        (``strict``, and ``gppc``, which passes no double corner) or also through a corner (``touch``)."""
        return "strict" if self.collision == "gppc" else self.collision

    @_computed_once
    def labels(self) -> np.ndarray:
        """Connected-component labels of the map under the problem's rule (read-only; computed once per
        map and rule, see :func:`component_labels`). In corner mode under ``touch`` every grid line inside
        the map is free, so every point reaches every other: one label for all cells."""
        if self.corners and self.collision == "touch":
            everything = np.ones(self.map.shape, dtype=np.int32)
            everything.setflags(write=False)
            return everything
        return component_labels(self.map, self.label_rule)[0]

    @_computed_once
    def cost_field(self) -> np.ndarray | None:
        """The read-only float64 ``(H, W)`` multiplier ``1 + w·cost`` the kernels integrate, or None when
        ``cost_weight`` is 0 or the map has no costs (then every planner runs its cost-blind code)."""
        cost = self.map.cost
        if cost is None or self.cost_weight == 0.0:
            return None
        weight = self.cost_weight  # (numpy only: geometry.base; kept per map and weight)
        return _fields_cache.get(self.map, weight, lambda: (cost_field(cost, weight),))[0]

    def cost_bytes(self) -> int:
        """Bytes of the cost field a run holds (8 a cell when costs are in use, else 0)."""
        if self.map.cost is None or self.cost_weight == 0.0:
            return 0
        return 8 * self.map.height * self.map.width

    @property
    def component_size(self) -> int:
        """Free cells in the start's component: the nodes any planner's graph has."""
        if self.corners and self.collision == "touch":
            return self.map.height * self.map.width
        labels, sizes = component_labels(self.map, self.label_rule)
        return int(sizes[labels[self.start]]) if labels[self.start] > 0 else 0


def check_time_limit(value: Any) -> float | None:
    """``value`` as a time limit in seconds (a finite number > 0) or None; anything else is an
    :class:`InputError`."""
    if value is None:
        return None
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
    if ok:
        value = float(value)
    if not ok or not math.isfinite(value) or value <= 0:
        raise InputError(f"time_limit must be a finite number of seconds > 0 or None, got {value!r}")
    return value


def check_cost_weight(value: Any) -> float:
    """``value`` as a cost weight (a finite number ≥ 0); anything else is an :class:`InputError`."""
    if type(value) is float and 0.0 <= value < math.inf:  # the common case (NaN fails the comparison)
        return value
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
    if ok:
        value = float(value)
    if not ok or not math.isfinite(value) or value < 0:
        raise InputError(f"cost_weight must be a finite number >= 0, got {value!r}")
    return value


def _check_cell(grid: GridMap, occ: np.ndarray, cell: Cell, label: str) -> None:
    h, w = occ.shape
    r, c = cell
    if not (0 <= r < h and 0 <= c < w):
        raise InputError(
            f"{label} {r},{c} is outside the {grid.size_text} map (rows 0..{h - 1}, columns 0..{w - 1})"
        )
    if occ[r, c]:
        raise InputError(f"{label} {r},{c} is on an obstacle (map value 1)")


def _centre_cell(point: Point, label: str) -> Cell:
    """The cell a point is the centre of (centre mode takes no other point)."""
    cx, cy = point.x - 0.5, point.y - 0.5
    if not (cx.is_integer() and cy.is_integer()):
        raise InputError(
            f"{label} {point} is not a cell centre: with vertices=centres paths join cell centres; use "
            "vertices=corners to plan from any point"
        )
    return (int(cy), int(cx))


def _as_cell(value: Any, label: str) -> Cell:
    if type(value) is tuple and len(value) == 2 and type(value[0]) is int and type(value[1]) is int:
        return value  # the common case, already a cell
    try:
        r, c = value
        if isinstance(r, (bool, np.bool_)) or isinstance(c, (bool, np.bool_)):
            raise TypeError
        if int(r) != r or int(c) != c:
            raise ValueError
        return (int(r), int(c))
    except (TypeError, ValueError):
        raise InputError(f"{label} must be a cell (row, col) of two integers, got {value!r}") from None
