"""What a planner solves: :class:`Problem` (a map, a start and a goal, the collision rule and the run's
limits), validated once on construction."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..geometry.base import DEFAULT_MEMORY_LIMIT, cost_field, rule_code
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
    """What to solve: a map, a start and a goal cell ``(row, col)``, and the collision rule.

    ``cost_weight`` ``w`` (≥ 0) makes planners minimise ``∫ (1 + w·cost) ds`` over the map's cell costs
    (:attr:`cost_field`); 0 (default), or a map without costs, is plain length.
    """

    map: GridMap
    start: Cell
    goal: Cell
    collision: str = "strict"
    #: Largest number of bytes a planner may allocate for its data structures (None = no limit).
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT
    #: Seconds a run may take (None = no limit): checked between iterations (ACO) or expansion batches
    #: (search planners); a run that exceeds it stops there with ``stats["stopped"] = "time_limit"``.
    time_limit: float | None = None
    #: Weight ``w`` of the map's cell costs: a path costs ``∫ (1 + w·cost) ds`` (0 = its length).
    cost_weight: float = 0.0

    def __post_init__(self) -> None:
        rule_code(self.collision)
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
        h, w = occ.shape
        for label in ("start", "goal"):
            cell = _as_cell(getattr(self, label), label)
            object.__setattr__(self, label, cell)
            r, c = cell
            if not (0 <= r < h and 0 <= c < w):
                raise InputError(
                    f"{label} {r},{c} is outside the {self.map.size_text} map "
                    f"(rows 0..{h - 1}, columns 0..{w - 1})"
                )
            if occ[r, c]:
                raise InputError(f"{label} {r},{c} is on an obstacle (map value 1)")

    @property
    def strict(self) -> int:
        return rule_code(self.collision)

    @_computed_once
    def labels(self) -> np.ndarray:
        """Connected-component labels of the map under the problem's rule (read-only; computed once per
        map and rule, see :func:`component_labels`)."""
        return component_labels(self.map, self.collision)[0]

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
        labels, sizes = component_labels(self.map, self.collision)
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
