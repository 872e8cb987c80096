"""The planner contract: problem, parameters, result, status and the registry.

After OMPL's ``Planner``: a planner is a class with a ``name``, a frozen ``Params`` dataclass and one
method, ``solve(problem, rng, callback) -> PlanResult``. Everything else (parameter listing and
validation, the CLI, benchmarks, the shared contract test) works through that interface. A planner keeps
no search state on itself or on the map: all of it is local to one ``solve`` call.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
import sys
import threading
import time
import types
import typing
from abc import ABC, abstractmethod
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, ClassVar, NamedTuple

import numpy as np

from ..errors import InputError
from ..geometry.base import DEFAULT_MEMORY_LIMIT, cost_field, rule_code
from ..maps.grid import Cell, GridMap
from .record import record_memory


class Status(StrEnum):
    """Outcome of a planning run; truthy only when a path was found (like OMPL's ``PlannerStatus``)."""

    OK = "ok"
    #: Start and goal are in different connected components: no path exists (proved before searching).
    NO_PATH = "no_path"
    #: A path exists but this run did not find one (e.g. every ant died); try more iterations or a seed.
    FAILED = "failed"

    def __bool__(self) -> bool:
        return self is Status.OK

    def __str__(self) -> str:
        return self.value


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


class MapCache:
    """A small LRU of values derived from an immutable :class:`GridMap` (component labels, cost fields,
    landmark tables, dense candidate sets), keyed by the map object itself and a key of the caller's: an
    entry holds a reference to its map, so the map's ``id`` cannot be reused while it is cached. At most
    ``maps`` entries and ``max_bytes`` of arrays are kept (the newest entry always). Thread-safe; a value
    is built outside the lock (two threads may both build it; both answers are equal). A value that its
    user changes (lazy candidate sets) is checked out with :meth:`take` and back in with :meth:`put`."""

    def __init__(self, maps: int, max_bytes: int) -> None:
        self.maps = maps
        self.max_bytes = max_bytes
        self._entries: OrderedDict[tuple, tuple[GridMap, Any, int]] = OrderedDict()
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self._entries)

    def clear(self) -> None:
        """Drop every entry (their memory goes once nothing else holds them)."""
        with self._lock:
            self._entries.clear()

    def __contains__(self, grid_key: tuple[GridMap, Any]) -> bool:
        grid, key = grid_key
        hit = self._entries.get((id(grid), key))
        return hit is not None and hit[0] is grid

    def get(
        self, grid: GridMap, key: Any, build: Callable[[], Any], nbytes: Callable[[Any], int] | None = None
    ):
        """The value kept for ``(grid, key)``, made by ``build()`` the first time: by default a tuple of
        arrays, which are made read-only; with ``nbytes`` (its size in bytes) any value, left as built."""
        k = (id(grid), key)
        with self._lock:
            hit = self._entries.get(k)
            if hit is not None and hit[0] is grid:
                self._entries.move_to_end(k)
                return hit[1]
        value = build()
        if nbytes is None:
            for a in value:
                a.setflags(write=False)
            size = sum(a.nbytes for a in value)
        else:
            size = int(nbytes(value))
        self.put(grid, key, value, size)
        return value

    def take(self, grid: GridMap, key: Any):
        """The value kept for ``(grid, key)``, removed from the cache (its taker has it to itself until it
        puts it back with :meth:`put`), or None."""
        with self._lock:
            hit = self._entries.pop((id(grid), key), None)
        return hit[1] if hit is not None and hit[0] is grid else None

    def put(self, grid: GridMap, key: Any, value: Any, size: int) -> None:
        """Keep ``value`` (of ``size`` bytes) for ``(grid, key)`` as the newest entry, dropping the oldest
        ones beyond the bounds."""
        k = (id(grid), key)
        with self._lock:
            self._entries[k] = (grid, value, int(size))
            self._entries.move_to_end(k)
            while len(self._entries) > 1 and (
                len(self._entries) > self.maps or sum(v[2] for v in self._entries.values()) > self.max_bytes
            ):
                self._entries.popitem(last=False)


#: Maps whose component labels are kept (per rule), and the most bytes of labels kept in all.
LABEL_CACHE_MAPS = 8
LABEL_CACHE_BYTES = 64 * 2**20
_labels_cache = MapCache(LABEL_CACHE_MAPS, LABEL_CACHE_BYTES)
#: Cost fields ``1 + w·cost`` kept (per map and weight): a query on a costmap does not recompute it.
_fields_cache = MapCache(4, 256 * 2**20)


def component_labels(grid: GridMap, collision: str) -> tuple[np.ndarray, np.ndarray]:
    """``(labels, sizes)`` of ``grid``'s free cells under ``collision`` (see
    :func:`~bcaco.geometry.components`; ``sizes[k]`` = cells labelled ``k``, ``sizes[0] = 0``), read-only,
    kept for the last :data:`LABEL_CACHE_MAPS` maps (at most :data:`LABEL_CACHE_BYTES`): repeated queries
    on one map label it once.
    """

    def build() -> tuple[np.ndarray, np.ndarray]:
        from ..geometry.graph import components  # here: a numba kernel module (base imports without numba)

        labels = components(grid.occupancy, collision)
        sizes = np.bincount(labels.ravel())
        sizes[0] = 0
        return labels, sizes

    labels, sizes = _labels_cache.get(grid, collision, build)
    return labels, sizes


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


# --------------------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------------------


#: Finite ranges of the iteration- and ant-like parameters every planner shares (issue 15): a run's time and
#: its per-iteration bookkeeping grow with them, so a typo such as ``iterations=1e8`` is refused, not run.
MAX_ITERATIONS = 10**6
MAX_ANTS = 10**5
#: Longest move in cells (Chebyshev radius) a multi-step or radius-bounded planner may be given.
MAX_STEP = 10**4
#: Largest candidate cache, in MiB (1 TiB).
MAX_CACHE_MB = 2**20


def param(
    default: Any,
    *,
    help: str,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    choices: Sequence[str] | None = None,
) -> Any:
    """Declare a planner parameter with its range (OMPL's ``declareParam``), for a ``Params`` dataclass."""
    meta = dict(help=help, low=low, high=high, low_open=low_open, high_open=high_open, choices=choices)
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class ParamSpec:
    """Description of one parameter, for listings and sweeps."""

    name: str
    type: str
    default: Any
    help: str
    range: str

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def _type_info(tp: Any) -> tuple[type, bool]:
    """(base type, optional) of an annotation like ``int`` or ``float | None``."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return tp, False


def _bound_text(v: float) -> str:
    """A range bound as written: whole numbers in full (``1000000``, not ``1e+06``), others ``:g``."""
    return str(int(v)) if float(v).is_integer() and abs(v) < 1e15 else f"{v:g}"


def _range_text(meta: Mapping, base: type, optional: bool) -> str:
    if meta.get("choices"):
        text = " | ".join(meta["choices"])
    elif base is bool:
        text = "true | false"
    else:
        lo, hi = meta.get("low"), meta.get("high")
        left = "(" if meta.get("low_open") or lo is None else "["
        right = ")" if meta.get("high_open") or hi is None else "]"
        lo_s = "-inf" if lo is None else _bound_text(lo)
        hi_s = "inf" if hi is None else _bound_text(hi)
        text = f"{left}{lo_s}, {hi_s}{right}"
    return text + (" or none" if optional else "")


_TRUE = {"true", "1", "yes", "on"}
_FALSE = {"false", "0", "no", "off"}


class _Field(NamedTuple):
    """What validating one parameter needs, computed once per ``Params`` class (:func:`_fields`)."""

    name: str
    base: type
    optional: bool
    meta: Mapping
    range: str
    default: Any


_FIELDS: dict[type, tuple[_Field, ...]] = {}


def _fields(cls: type) -> tuple[_Field, ...]:
    """The parameters of a ``Params`` class with their resolved types and range texts (cached per class:
    resolving the annotations, ``typing.get_type_hints``, is by far the slowest part of a validation)."""
    info = _FIELDS.get(cls)
    if info is None:
        hints = typing.get_type_hints(cls)
        out = []
        for f in dataclasses.fields(cls):
            base, optional = _type_info(hints[f.name])
            out.append(
                _Field(f.name, base, optional, f.metadata, _range_text(f.metadata, base, optional), f.default)
            )
        info = _FIELDS[cls] = tuple(out)
    return info


@dataclass(frozen=True)
class Params:
    """Base class of every planner's frozen parameter dataclass; validates on construction."""

    #: Filled in by :func:`register`: the planner's registry name, for messages.
    _planner: ClassVar[str] = "planner"

    def __post_init__(self) -> None:
        for f in _fields(type(self)):
            value = getattr(self, f.name)
            checked = self._check(f, value)
            if checked is not value:
                object.__setattr__(self, f.name, checked)

    @classmethod
    def _check(cls, f: _Field, value: Any) -> Any:
        base, optional, meta, rng = f.base, f.optional, f.meta, f.range
        where = f"{cls._planner}: parameter {f.name}"
        if value is None or (optional and isinstance(value, str) and value.strip().lower() == "none"):
            if optional:
                return None
            raise InputError(f"{where} must be set, got none (valid: {rng})")
        if isinstance(value, str):
            value = cls._parse(f.name, base, value.strip(), rng)
        if base is bool:
            if not isinstance(value, (bool, np.bool_)):
                raise InputError(f"{where} must be true or false, got {value!r}")
            return bool(value)
        if base is int:
            if isinstance(value, (bool, np.bool_)) or not isinstance(
                value, (int, np.integer, float, np.floating)
            ):
                raise InputError(f"{where} must be an integer, got {value!r} (valid: {rng})")
            if isinstance(value, (float, np.floating)) and not float(value).is_integer():
                raise InputError(f"{where} must be an integer, got {value!r} (valid: {rng})")
            value = int(value)
        elif base is float:
            numeric = (int, float, np.integer, np.floating)
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, numeric):
                raise InputError(f"{where} must be a number, got {value!r} (valid: {rng})")
            try:
                value = float(value)
            except OverflowError:
                raise InputError(f"{where}={value!r} is too large (valid: {rng})") from None
            if not math.isfinite(value):
                raise InputError(f"{where} must be finite, got {value!r} (valid: {rng})")
        elif base is str:
            if not isinstance(value, str):
                raise InputError(f"{where} must be a string, got {value!r} (valid: {rng})")
        if meta.get("choices") and value not in meta["choices"]:
            raise InputError(f"{where}={value!r} is not valid (valid: {rng})")
        lo, hi = meta.get("low"), meta.get("high")
        if lo is not None and (value < lo or (meta.get("low_open") and value == lo)):
            raise InputError(f"{where}={value!r} is out of range (valid: {rng})")
        if hi is not None and (value > hi or (meta.get("high_open") and value == hi)):
            raise InputError(f"{where}={value!r} is out of range (valid: {rng})")
        return value

    @classmethod
    def _parse(cls, name: str, base: type, text: str, rng: str) -> Any:
        where = f"{cls._planner}: parameter {name}"
        if base is bool:
            t = text.lower()
            if t in _TRUE:
                return True
            if t in _FALSE:
                return False
            raise InputError(f"{where} must be true or false, got {text!r}")
        if base is int:
            try:
                return int(text)
            except ValueError:
                try:
                    v = float(text)
                except ValueError:
                    v = math.nan
                if v.is_integer():
                    return int(v)
                raise InputError(f"{where} must be an integer, got {text!r} (valid: {rng})") from None
        if base is float:
            try:
                return float(text)
            except ValueError:
                raise InputError(f"{where} must be a number, got {text!r} (valid: {rng})") from None
        return text

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any] | None = None) -> Params:
        """Build from keyword values (strings are parsed); unknown names raise, listing the valid ones."""
        values = dict(values or {})
        names = [f.name for f in _fields(cls)]
        unknown = [k for k in values if k not in names]
        if unknown:
            who = cls._planner
            valid = f"valid parameters: {', '.join(names)}" if names else f"{who} takes no parameters"
            raise InputError(f"{who}: unknown parameter {unknown[0]!r}; {valid}")
        return cls(**values)

    @classmethod
    def specs(cls) -> list[ParamSpec]:
        """Every parameter with type, default, help and valid range."""
        return [
            ParamSpec(
                f.name,
                f.base.__name__ + (" | None" if f.optional else ""),
                f.default,
                f.meta.get("help", ""),
                f.range,
            )  # fmt: skip
            for f in _fields(cls)
        ]

    def to_dict(self) -> dict[str, Any]:
        """The parameters by name, a fresh dict (built once per instance: the values are frozen scalars)."""
        kept = self.__dict__.get("_as_dict")
        if kept is None:
            kept = {f.name: getattr(self, f.name) for f in _fields(type(self))}
            object.__setattr__(self, "_as_dict", kept)
        return dict(kept)


# --------------------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class IterationInfo:
    """What a callback sees after each iteration; return True from the callback to stop the run.

    ``best_path`` is the best-so-far path (cells ``(row, col)``, start to goal), None before the first.
    """

    iteration: int
    best_length: float
    elapsed_s: float
    best_path: tuple[Cell, ...] | None = None


Callback = Callable[[IterationInfo], Any]


@dataclass(frozen=True)
class PlanResult:
    """The answer of one planning run (truthy when a path was found).

    ``path`` is a tuple of cells ``(row, col)`` from start to goal; ``length`` is in grid units
    (``length_m`` in metres when the map has a resolution). ``cost`` is the path's cost integral
    ``∫ (1 + w·cost) ds`` (:func:`bcaco.geometry.path_cost`; equal to ``length`` without costs) for the
    problem's ``cost_weight`` ``w``. ``history[k]`` is the best-so-far objective (the length, or the cost
    when costs are in use) after iteration ``k + 1``; ``stable_iteration`` is the first iteration
    (1-based) whose best-so-far equals the final best, reached after ``time_to_stable_s``. ``time_s`` is
    planning time alone.
    """

    status: Status
    path: tuple[Cell, ...]
    length: float
    nodes: int
    iterations: int
    stable_iteration: int
    history: tuple[float, ...]
    time_s: float
    time_to_stable_s: float
    seed: int | None
    params: Mapping[str, Any]
    planner: str
    collision: str = "strict"
    start: Cell | None = None
    goal: Cell | None = None
    length_m: float | None = None
    message: str = ""
    #: The path's cost integral in grid units (``inf`` without a path); NaN when built directly = ``length``.
    cost: float = math.nan
    #: The problem's cost weight ``w`` (0 = cost is length).
    cost_weight: float = 0.0
    #: Planner-specific counters, e.g. ``lost_ants``, ``expanded``, ``graph_edges``.
    stats: Mapping[str, Any] = field(default_factory=dict)
    #: What the run recorded for an animation (``record="best"`` or ``"walks"``), else None; see
    #: :class:`bcaco.planners.record.Recording`.
    recording: Any = field(default=None, compare=False, repr=False)
    #: The map the run planned on (for drawing the result, e.g. its notebook display); not compared.
    grid: GridMap | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if math.isnan(self.cost):
            object.__setattr__(self, "cost", self.length)

    def __bool__(self) -> bool:
        return bool(self.status)

    @property
    def success(self) -> bool:
        return bool(self.status)

    def path_array(self) -> np.ndarray:
        """The path as an ``(N, 2)`` int array of ``(row, col)``."""
        return np.array(self.path, dtype=np.int64).reshape(-1, 2)

    def points(self) -> np.ndarray:
        """Cell centres ``(x, y)`` of the path, shape ``(N, 2)``."""
        p = self.path_array()
        return np.column_stack([p[:, 1] + 0.5, p[:, 0] + 0.5]).astype(float)

    def __repr__(self) -> str:
        extra = f", cost={self.cost:.4f}, cost_weight={self.cost_weight:g}" if self.cost_weight else ""
        return (
            f"PlanResult(planner={self.planner!r}, status={self.status.value}, length={self.length:.4f}, "
            f"nodes={self.nodes}, iterations={self.iterations}, stable_iteration={self.stable_iteration}, "
            f"time_s={self.time_s:.4f}{extra})"
        )


def _plan_result(**fields: Any) -> PlanResult:
    """A :class:`PlanResult` from every one of its fields, already checked by :func:`make_result`; the same
    object the dataclass constructor makes, without its per-field frozen ``__setattr__`` (a third of a
    small query's overhead)."""
    res = object.__new__(PlanResult)
    res.__dict__.update(fields)
    return res


def as_cells(path: Sequence[Cell] | np.ndarray) -> tuple[Cell, ...]:
    """A path as a tuple of ``(row, col)`` tuples of Python ints (one conversion; a tuple whose ends are
    such tuples, as the planners build it, is returned as it is)."""
    if isinstance(path, np.ndarray):
        rows: list[Any] = path.reshape(-1, 2).astype(np.int64, copy=False).tolist()
        return tuple(map(tuple, rows))
    if type(path) is tuple:
        first, last = path[0], path[-1]
        if (
            type(first) is tuple
            and type(last) is tuple
            and type(first[0]) is type(first[1]) is int
            and (type(last[0]) is type(last[1]) is int)
        ):
            return path
    return tuple((int(r), int(c)) for r, c in path)


def path_length(path: Sequence[Cell] | np.ndarray) -> float:
    """Sum of Euclidean distances between consecutive cell centres.

    Summed in path order with ``sqrt(dr² + dc²)`` per segment — exactly as the numba kernels accumulate
    a walk's length — so a planner's recorded best length and its path's length are the same float.
    """
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) < 2:
        return 0.0
    d = np.diff(p, axis=0)
    return float(np.add.accumulate(np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]))[-1])


#: Relative tolerance of "the same length" for the stable iteration (SPEC §4): lengths are float sums, so
#: an "improvement" by rounding is none.
STABLE_RTOL = 1e-9


def stable_index(history: Sequence[float]) -> int:
    """0-based index of the first entry within a relative :data:`STABLE_RTOL` of the last (-1 if empty)."""
    if not len(history):
        return -1
    final = float(history[-1])
    bound = final + STABLE_RTOL * abs(final)
    for k, value in enumerate(history):
        if value <= bound:
            return k
    raise AssertionError("unreachable: the last entry is within its own bound")


def stable_point(history: Sequence[float], times: Sequence[float]) -> tuple[int, float]:
    """(stable iteration, time to it): the first iteration (1-based) whose best-so-far is within a relative
    :data:`STABLE_RTOL` of the final best (SPEC §4); (0, 0) for an empty history."""
    k = stable_index(history)
    if k < 0:
        return 0, 0.0
    return k + 1, float(times[k])


#: Set by the SIGINT handler of ``bcaco plan`` (:mod:`bcaco.cli`). The handler also raises
#: KeyboardInterrupt at once, but that raise can be lost (an exception in a ctypes callback, e.g. while
#: numba compiles, is only printed): planners call :func:`check_interrupt` at every iteration and batch
#: boundary, so the run still stops there.
INTERRUPTED = threading.Event()


def search_kernels() -> types.ModuleType:
    """:mod:`bcaco.planners._search`, the search kernels (numba), imported by the first search so that
    ``import bcaco`` stays light. Later calls cost a dict lookup: an import statement in a function runs
    the import machinery each time (about 1 µs, twice in a small query's overhead)."""
    return sys.modules.get(_SEARCH_MODULE) or importlib.import_module(_SEARCH_MODULE)


_SEARCH_MODULE = __package__ + "._search"


def check_interrupt() -> None:
    """Raise KeyboardInterrupt when :data:`INTERRUPTED` is set."""
    if INTERRUPTED.is_set():
        raise KeyboardInterrupt


class Clock:
    """Elapsed time since construction (``time.perf_counter``)."""

    __slots__ = ("t0",)

    def __init__(self) -> None:
        self.t0 = time.perf_counter()

    def __call__(self) -> float:
        return time.perf_counter() - self.t0


class RunInfo(NamedTuple):
    """What the caller of a planner knows about one run and the result must record (``bcaco.solve``)."""

    #: The seed the run's generator was made from (drawn and recorded when the caller gave none).
    seed: int | None = None
    #: The planner's peak-memory estimate, checked against the limit before the run.
    memory_bytes: int | None = None
    #: Post-process the path with :func:`bcaco.geometry.prune_path`.
    prune: bool = False
    #: What to record for an animation: None, ``"best"`` (the best-so-far path per iteration, or a
    #: search's expansion order) or ``"walks"`` (also the walks and index / pheromone snapshots).
    record: str | None = None


def make_result(
    planner: Planner,
    problem: Problem,
    path: Sequence[Cell] | np.ndarray | None = None,
    history: Sequence[float] = (),
    times: Sequence[float] = (),
    time_s: float = 0.0,
    stats: Mapping[str, Any] | None = None,
    status: Status | None = None,
    message: str = "",
    *,
    run: RunInfo | None = None,
    params: Mapping[str, Any] | None = None,
    length: float | None = None,
    tracker: Any = None,
    cost: float | None = None,
) -> PlanResult:
    """The one builder of a :class:`PlanResult`, for every outcome: ok, trivial, ``no_path``, failed.

    ``path`` is the planner's cell sequence (its length is computed here, once); ``status`` defaults to
    ok with a path and failed without. ``params`` are the resolved parameters when the planner made
    automatic choices (default: its own). ``run`` adds what the caller knows: the seed, the memory
    estimate (``stats["memory_bytes"]``) and whether to prune (the search's own figures are kept in
    ``stats["unpruned_length"]`` / ``["unpruned_nodes"]``, and ``history`` stays the search's).
    ``length`` is the path's :func:`path_length` when the caller has it already (see :func:`as_cells`).
    The result's ``cost`` is computed here from the path (:func:`bcaco.geometry.path_cost_kernel` over
    ``problem.cost_field``; = ``length`` without costs), so every planner reports it; ``cost`` passes it
    when the caller has it already. With costs, pruning removes a vertex only when that does not raise the
    cost (:func:`bcaco.geometry.prune_path_cost`; ``stats["unpruned_cost"]`` keeps the search's).
    ``tracker`` (the run's :class:`~bcaco.planners.aco_core.BestSoFar` or a search's loop) says whether
    the run was cut (``stopped``, e.g. ``"time_limit"``, recorded in ``stats["stopped"]``; ``stop_where``
    for the message) and gives its :class:`~bcaco.planners.record.Recording` (``recording()``). A
    problem's time limit is recorded in ``stats["time_limit"]``.
    """
    run = run or RunInfo()
    cells = as_cells(path) if path is not None and len(path) else ()
    if status is None:
        status = Status.OK if cells else Status.FAILED
    stats = dict(stats or {})
    recording = None
    if problem.time_limit is not None:
        stats["time_limit"] = problem.time_limit
    if tracker is not None:
        stopped = getattr(tracker, "stopped", None)
        if stopped:
            stats["stopped"] = stopped
            if not cells and status is Status.FAILED:
                where = getattr(tracker, "stop_where", "") or f"after {len(history)} iterations"
                message = f"stopped by the time limit of {problem.time_limit:g} s {where}, before any path"
        recording = tracker.recording() if hasattr(tracker, "recording") else None
    field = problem.cost_field
    if not cells:
        length = cost = math.inf
    else:
        if length is None:
            length = path_length(cells)
        if field is None:
            cost = length
        elif cost is None:
            cost = _path_cost(field, cells)
    if run.prune and cells and status is Status.OK:
        from ..geometry.segment import prune_path  # here: a numba kernel module, as components above

        if field is None:
            pruned = tuple(prune_path(problem.map.occupancy, cells, problem.collision))
        else:
            from ..geometry.cost import prune_path_cost  # here: likewise

            pruned = tuple(prune_path_cost(problem.map.occupancy, field, cells, problem.collision))
            stats["unpruned_cost"] = cost
        stats.update(pruned=True, unpruned_length=length, unpruned_nodes=len(cells))
        cells, length = pruned, path_length(pruned)
        cost = length if field is None else _path_cost(field, cells)
    if run.memory_bytes is not None:
        stats["memory_bytes"] = int(run.memory_bytes)
    if not cells or not len(history):
        stable, t_stable = 0, time_s
    elif len(history) == 1:  # a search: one iteration
        stable, t_stable = 1, float(times[0])
    else:
        stable, t_stable = stable_point(history, times)
    res = problem.map.resolution
    return _plan_result(
        status=status,
        path=cells,
        length=length,
        nodes=len(cells),
        iterations=len(history),
        stable_iteration=stable,
        history=tuple(map(float, history)),
        time_s=float(time_s),
        time_to_stable_s=float(t_stable),
        seed=run.seed,
        params=dict(params) if params is not None else planner.params.to_dict(),
        planner=planner.name,
        collision=problem.collision,
        start=problem.start,
        goal=problem.goal,
        length_m=length * res if res is not None and math.isfinite(length) else None,
        message=message,
        cost=float(cost),
        cost_weight=problem.cost_weight,
        stats=stats,
        recording=recording,
        grid=problem.map,
    )


def _path_cost(field: np.ndarray, cells: Sequence[Cell]) -> float:
    """:func:`bcaco.geometry.path_cost` of a path already checked to lie inside the map."""
    from ..geometry.cost import path_cost_kernel  # here: a numba kernel module, loaded with costs only

    p = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    return float(path_cost_kernel(field, p[:, 0].copy(), p[:, 1].copy())) if len(p) > 1 else 0.0


# --------------------------------------------------------------------------------------------------
# Planner protocol and registry
# --------------------------------------------------------------------------------------------------


#: The parameter base class under a name the :class:`Planner` body does not shadow (its ``Params``).
ParamsBase = Params


class Planner(ABC):
    """Base of every planner. Subclasses set the class attributes and implement :meth:`solve`.

    An instance holds its frozen :attr:`params` and nothing else: every run's state lives in the run
    (:meth:`solve` may be called from several threads at once on one instance, and ``bcaco.solve`` keeps one
    default instance per class).
    """

    #: Registry name, e.g. ``"bc-aco"``.
    name: ClassVar[str]
    #: The frozen parameter dataclass (defaults = SPEC §2).
    Params: ClassVar[type[Params]]
    #: One line for listings.
    summary: ClassVar[str] = ""
    #: True when results depend on the seed.
    stochastic: ClassVar[bool] = False
    #: ``"8-neighbour"``, ``"multi-step"`` or ``"any-angle"``: which graph its paths live on.
    moves: ClassVar[str] = "8-neighbour"

    #: This planner's parameters (subclasses narrow the type to their own ``Params``).
    params: ParamsBase

    def __init__(self, params: ParamsBase | None = None, **kwargs: Any) -> None:
        if params is None:
            params = self.Params.from_mapping(kwargs)
        elif kwargs:
            params = dataclasses.replace(params, **kwargs)
        if not isinstance(params, self.Params):
            raise InputError(f"{self.name}: params must be {self.Params.__qualname__}")
        self.params = params

    @abstractmethod
    def solve(
        self,
        problem: Problem,
        rng: np.random.Generator,
        callback: Callback | None = None,
        run: RunInfo | None = None,
    ) -> PlanResult:
        """Plan on ``problem``; all randomness from ``rng``; call ``callback`` after each iteration.

        Build the answer with :func:`make_result`, handing it ``run`` (what the caller knows: seed,
        memory estimate, pruning) unchanged.
        """

    def estimate_memory(self, problem: Problem) -> int:
        """Upper bound of the bytes this run's data structures need (checked before solving)."""
        h, w = problem.map.shape
        return 16 * h * w

    def record_memory(self, problem: Problem, record: str | None) -> int:
        """Upper bound of the bytes a recording (``record=``) adds to :meth:`estimate_memory`: for the
        start's component, the frames of :func:`bcaco.planners.record.record_memory` (at most two
        snapshot arrays); a search: its expansion order and node cells (24 bytes a cell) and the path."""
        if record is None:
            return 0
        n = problem.component_size
        if not self.stochastic:  # a search: the expansion order, node cells and the path
            h, w = problem.map.shape
            return 24 * h * w + record_memory("best", 1, n, 0)
        iterations = int(getattr(self.params, "iterations", 1))
        return record_memory(record, iterations, n, 2)

    @classmethod
    def warmup(cls, costs: bool = False) -> None:
        """Compile (or load from numba's cache) the planner's kernels, so timings exclude JIT: those of
        cost-blind runs, or with ``costs`` those of runs with graded costs (another specialisation, only
        compiled when a run uses costs)."""
        return None

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.params})"


PLANNERS: dict[str, type[Planner]] = {}


def register(cls: type[Planner]) -> type[Planner]:
    """Class decorator: add a planner to the registry under ``cls.name``."""
    if not getattr(cls, "name", None):
        raise TypeError("a planner needs a name")
    if cls.name in PLANNERS:
        raise ValueError(f"planner {cls.name!r} registered twice")
    cls.Params._planner = cls.name
    PLANNERS[cls.name] = cls
    return cls


def get_planner(name: str | type[Planner]) -> type[Planner]:
    """The planner class registered as ``name`` (a Planner subclass is returned as is)."""
    if isinstance(name, type) and issubclass(name, Planner):
        return name
    try:
        return PLANNERS[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown planner {name!r}; valid planners: {', '.join(PLANNERS)}") from None
