"""The answer of a run: :class:`Status`, :class:`PlanResult` and its one builder :func:`make_result`, what
a callback sees (:class:`IterationInfo`) and the stable iteration of SPEC §4."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol

import numpy as np

from ..geometry.paths import path_length, polyline_length
from ..geometry.points import Point
from ..maps.grid import Cell, GridMap
from .problem import Problem

if TYPE_CHECKING:
    from .params import Params
    from .record import Recording


class PlannerView(Protocol):
    """What :func:`make_result` reads of the planner (:class:`.base.Planner`): its name and parameters."""

    @property
    def name(self) -> str: ...

    @property
    def params(self) -> Params: ...


class StopView(Protocol):
    """What :func:`make_result` reads of the run's termination condition (:class:`.termination.Termination`):
    why and where it stopped the run, and the patience it counted."""

    @property
    def reason(self) -> str | None: ...

    @property
    def where(self) -> str: ...

    @property
    def patience(self) -> int | None: ...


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


@dataclass(frozen=True)
class IterationInfo:
    """What a callback sees after each iteration; return True from the callback to stop the run.

    ``best_path`` is the best-so-far path from start to goal, None before the first: cells ``(row, col)``
    in centre mode, real points ``(x, y)`` in corner mode (``vertices="corners"``).
    """

    iteration: int
    best_length: float
    elapsed_s: float
    best_path: tuple[Cell, ...] | tuple[tuple[float, float], ...] | None = None


Callback = Callable[[IterationInfo], Any]


@dataclass(frozen=True)
class PlanResult:
    """The answer of one planning run (truthy when a path was found).

    ``path`` is a tuple of cells ``(row, col)`` from start to goal in centre mode (``vertices="centres"``)
    and empty in corner mode, where the answer is :attr:`points`, the polyline of real points ``(x, y)``
    (in centre mode: the path's cell centres). ``length`` is in grid units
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
    #: The node set the run planned on: ``"centres"`` or ``"corners"``.
    vertices: str = "centres"
    #: Corner mode's endpoints (:attr:`start_point`, :attr:`goal_point`); None in centre mode.
    endpoints: tuple[Point, Point] | None = None
    #: Corner mode's polyline (the :attr:`points`); None in centre mode, where they come from ``path``.
    corner_points: tuple[tuple[float, float], ...] | None = None
    #: A bc-aco run's final node distance indices, kept when asked for (``warm_start``); not compared.
    warm_state: Any = field(default=None, compare=False, repr=False)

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

    @property
    def start_point(self) -> Point | None:
        """The start as a point: corner mode's, or the start cell's centre (None when unknown)."""
        if self.endpoints is not None:
            return self.endpoints[0]
        return None if self.start is None else Point.centre(self.start)

    @property
    def goal_point(self) -> Point | None:
        """The goal as a point (see :attr:`start_point`)."""
        if self.endpoints is not None:
            return self.endpoints[1]
        return None if self.goal is None else Point.centre(self.goal)

    @property
    def points(self) -> tuple[tuple[float, float], ...]:
        """The path as real points ``(x, y)`` from start to goal: corner mode's polyline, or the cell
        centres of ``path`` (empty without a path)."""
        if self.corner_points is not None:
            return self.corner_points
        return tuple((c + 0.5, r + 0.5) for r, c in self.path)

    def points_array(self) -> np.ndarray:
        """:attr:`points` as an ``(N, 2)`` float array of ``(x, y)``."""
        return np.array(self.points, dtype=float).reshape(-1, 2)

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
    #: A warm start (bc-aco; :mod:`bcaco.planners.warm`): None (an ordinary run), True (keep the run's
    #: final indices in ``result.warm_state``) or an earlier run's :class:`~.warm.ColonyIndices`.
    warm: Any = None


def make_result(
    planner: PlannerView,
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
    stop: StopView | None = None,
    recording: Recording | None = None,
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
    ``stop`` (the run's :class:`~.termination.Termination`) says whether the run was cut: its reason goes
    to ``stats["stopped"]`` (and, for a run cut before any path, into the message, with ``stop.where``).
    ``recording`` is what the run recorded for an animation. A problem's time limit is recorded in
    ``stats["time_limit"]``.
    """
    run = run or RunInfo()
    if problem.vertices == "corners":
        return _corner_result(
            planner, problem, path, history, times, time_s, stats, status, message, run, params, length, stop,
            recording,
        )  # fmt: skip
    cells = as_cells(path) if path is not None and len(path) else ()
    if status is None:
        status = Status.OK if cells else Status.FAILED
    stats = dict(stats or {})
    if problem.time_limit is not None:
        stats["time_limit"] = problem.time_limit
    stopped = None if stop is None else stop.reason
    if stopped:
        stats["stopped"] = stopped
        if not cells and status is Status.FAILED:
            where = stop.where or f"after {len(history)} iterations"  # type: ignore[union-attr]
            cause = stop_cause(stopped, problem.time_limit, stop.patience)  # type: ignore[union-attr]
            message = f"stopped by {cause} {where}, before any path"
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
        vertices="centres",
        endpoints=None,
        corner_points=None,
    )


def _corner_result(
    planner: PlannerView,
    problem: Problem,
    path: Any,
    history: Sequence[float],
    times: Sequence[float],
    time_s: float,
    stats: Mapping[str, Any] | None,
    status: Status | None,
    message: str,
    run: RunInfo,
    params: Mapping[str, Any] | None,
    length: float | None,
    stop: StopView | None,
    recording: Recording | None,
) -> PlanResult:
    """:func:`make_result` in corner mode: ``path`` is the polyline of real points ``(x, y)`` (an ``(N, 2)``
    array or a sequence of pairs), ``PlanResult.path`` stays empty and ``points`` holds it."""
    pts: tuple[tuple[float, float], ...] = ()
    if path is not None and len(path):
        pts = tuple((float(x), float(y)) for x, y in np.asarray(path, dtype=float).reshape(-1, 2))
    if status is None:
        status = Status.OK if pts else Status.FAILED
    stats = dict(stats or {})
    if problem.time_limit is not None:
        stats["time_limit"] = problem.time_limit
    stopped = None if stop is None else stop.reason
    if stopped:
        stats["stopped"] = stopped
        if not pts and status is Status.FAILED:
            where = stop.where or f"after {len(history)} iterations"  # type: ignore[union-attr]
            cause = stop_cause(stopped, problem.time_limit, stop.patience)  # type: ignore[union-attr]
            message = f"stopped by {cause} {where}, before any path"
    if not pts:
        length = math.inf
    elif length is None:
        length = polyline_length(pts)
    if run.prune and pts and status is Status.OK:
        from ..geometry.corners import prune_points  # here: a numba kernel module, as in centre mode

        pruned = prune_points(problem.map.occupancy, pts, problem.collision)
        stats.update(pruned=True, unpruned_length=length, unpruned_nodes=len(pts))
        pts, length = pruned, polyline_length(pruned)
    cost = length
    if problem.cost_field is not None and pts:
        cost = points_cost(problem, pts)
    if run.memory_bytes is not None:
        stats["memory_bytes"] = int(run.memory_bytes)
    if not pts or not len(history):
        stable, t_stable = 0, time_s
    elif len(history) == 1:
        stable, t_stable = 1, float(times[0])
    else:
        stable, t_stable = stable_point(history, times)
    res = problem.map.resolution
    start_point, goal_point = problem.start_point, problem.goal_point
    return _plan_result(
        status=status,
        path=(),
        length=length,
        nodes=len(pts),
        iterations=len(history),
        stable_iteration=stable,
        history=tuple(map(float, history)),
        time_s=float(time_s),
        time_to_stable_s=float(t_stable),
        seed=run.seed,
        params=dict(params) if params is not None else planner.params.to_dict(),
        planner=planner.name,
        collision=problem.collision,
        start=problem.start if start_point == Point.centre(problem.start) else None,
        goal=problem.goal if goal_point == Point.centre(problem.goal) else None,
        length_m=length * res if res is not None and math.isfinite(length) else None,
        message=message,
        cost=float(cost),
        cost_weight=problem.cost_weight,
        stats=stats,
        recording=recording,
        grid=problem.map,
        vertices="corners",
        endpoints=(start_point, goal_point),
        corner_points=pts,
    )


def points_cost(problem: Problem, pts: Sequence[tuple[float, float]]) -> float:
    """The cost integral of a polyline of points over ``problem.cost_field`` (:func:`bcaco.geometry.corners.
    point_segment_cost` of each segment)."""
    from ..geometry.corners import point_segment_cost  # here: a numba kernel module, loaded with costs only
    from ..geometry.points import to_fixed

    occ, field = problem.map.occupancy, problem.cost_field
    fx = [to_fixed(x) for x, _ in pts]
    fy = [to_fixed(y) for _, y in pts]
    return float(
        sum(point_segment_cost(occ, field, fx[k], fy[k], fx[k + 1], fy[k + 1]) for k in range(len(pts) - 1))
    )


def stop_cause(reason: str, time_limit: float | None, patience: int | None = None) -> str:
    """What cut a run (``stats["stopped"]``), in words: ``"the time limit of 2 s"``, ``"an interrupt"``,
    ...; ``time_limit`` and ``patience`` are the run's."""
    if reason == "time_limit":
        return f"the time limit of {time_limit:g} s"
    if reason == "patience":
        return f"patience ({patience} iterations without improvement)"
    return {"callback": "the callback", "interrupt": "an interrupt"}.get(reason, reason)


def _path_cost(field: np.ndarray, cells: Sequence[Cell]) -> float:
    """:func:`bcaco.geometry.path_cost` of a path already checked to lie inside the map."""
    from ..geometry.cost import path_cost_kernel  # here: a numba kernel module, loaded with costs only

    p = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    return float(path_cost_kernel(field, p[:, 0].copy(), p[:, 1].copy())) if len(p) > 1 else 0.0
