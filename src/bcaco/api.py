"""``bcaco.plan``: one entry point for every planner, like ``scipy.optimize.minimize(method=...)``."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from .errors import InputError, Interrupted, MemoryLimitError
from .geometry.base import DEFAULT_MEMORY_LIMIT, default_rule
from .maps.grid import GridMap
from .maps.registry import load_map
from .planners.base import Planner, get_planner
from .planners.problem import Problem
from .planners.record import check_record
from .planners.result import Callback, PlanResult, RunInfo, Status, make_result
from .planners.termination import Clock, StopFlag, Termination

_WARM: set[tuple[str, bool, bool]] = set()
#: Each planner class's instance with its default parameters, made on first use: a planner holds nothing
#: but its frozen parameters (see :class:`~bcaco.planners.base.Planner`), so one serves every call, and a
#: call without parameters skips their validation (a sixth of a small query's overhead).
_DEFAULT: dict[type, Planner] = {}
#: The generator of deterministic runs without a seed (they draw nothing), made on first use: creating it
#: imports numpy.random, which ``import bcaco`` (and ``bcaco planners``) need not.
_SHARED_RNG: np.random.Generator | None = None


def make_problem(
    map: GridMap | str | os.PathLike | np.ndarray,
    start,
    goal,
    collision: str | None = None,
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT,
    time_limit: float | None = None,
    cost_weight: float = 0.0,
    vertices: str = "centres",
) -> Problem:
    """A validated :class:`Problem`: ``map`` is a :class:`GridMap`, a path (loaded) or a 2-D occupancy array
    (bool or integer, non-zero = obstacle; SPEC §1); ``time_limit`` in seconds (None = none);
    ``cost_weight`` weighs the map's cell costs (:attr:`Problem.cost_field`); ``vertices`` is the node set
    (``"centres"`` or ``"corners"``); ``collision=None`` is the node set's default rule (``strict`` with
    centres, ``gppc`` with corners)."""
    if isinstance(map, GridMap):
        grid = map
    elif isinstance(map, np.ndarray):
        if map.ndim != 2 or not (map.dtype == bool or np.issubdtype(map.dtype, np.integer)):
            raise InputError(
                f"a map array must be 2-D of bool or integer dtype (non-zero = obstacle), got a "
                f"{map.ndim}-D {map.dtype} array"
            )
        grid = GridMap(map != 0)
    elif isinstance(map, (str, os.PathLike)):
        grid = load_map(map)
    else:
        raise InputError(f"map must be a GridMap, a path or a 2-D occupancy array, got {type(map).__name__}")
    rule = default_rule(vertices, collision)
    return Problem(grid, start, goal, rule, memory_limit, time_limit, cost_weight, vertices)


def _default_instance(cls: type[Planner]) -> Planner:
    """``cls`` with its default parameters, made once (:data:`_DEFAULT`)."""
    instance = _DEFAULT.get(cls)
    if instance is None:
        instance = _DEFAULT[cls] = cls(cls.Params.from_mapping({}))
    return instance


def _check_seed(seed: Any) -> int | None:
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    return int(seed)


def solve(
    problem: Problem,
    planner: str = "bc-aco",
    seed: int | None = None,
    callback: Callback | None = None,
    prune: bool = False,
    record: str | None = None,
    stop_flag: StopFlag | None = None,
    warm_start: Any = None,
    **params: Any,
) -> PlanResult:
    """Run a registered planner on a :class:`Problem` (see :func:`plan`)."""
    cls = get_planner(planner)
    instance = cls(cls.Params.from_mapping(params)) if params else _default_instance(cls)
    if not isinstance(prune, (bool, np.bool_)):
        raise InputError(f"prune must be true or false, got {prune!r}")
    if stop_flag is not None and not isinstance(stop_flag, StopFlag):
        raise InputError(f"stop_flag must be a bcaco.StopFlag or None, got {type(stop_flag).__name__}")
    if callback is not None and not callable(callback):
        raise InputError(f"callback must be callable or None, got {type(callback).__name__}")
    record = check_record(record)
    seed = _check_seed(seed)
    if cls.stochastic and seed is None:
        seed = int(np.random.SeedSequence().generate_state(1)[0])  # recorded, so the run can be repeated
    if problem.corners and not cls.corners:
        raise InputError(f"planner {cls.name} does not plan with vertices=corners")
    clock = Clock()
    if problem.corners and problem.start_point == problem.goal_point:
        return make_result(
            instance, problem, [tuple(problem.start_point)], time_s=clock(), message="start equals goal",
            run=RunInfo(seed, None, False),
        )  # fmt: skip
    if problem.start == problem.goal and not problem.corners:
        return make_result(
            instance, problem, [problem.start], time_s=clock(), message="start equals goal",
            run=RunInfo(seed, None, bool(prune)),
        )  # fmt: skip
    if problem.labels[problem.start] != problem.labels[problem.goal]:
        return make_result(
            instance, problem, None, time_s=clock(), status=Status.NO_PATH, run=RunInfo(seed, None, False),
            message="no path: start and goal are in different connected components under "
            f"collision={problem.collision}" + (", vertices=corners" if problem.corners else ""),
        )  # fmt: skip
    memory = int(instance.estimate_memory(problem)) + instance.record_memory(problem, record)
    memory += problem.cost_bytes()  # the cost field, when costs are in use
    if problem.memory_limit is not None and memory > problem.memory_limit:
        raise MemoryLimitError(
            f"{cls.name} on this {problem.map.size_text} map", memory,
            problem.memory_limit, "raise memory_limit=, or use a smaller map or a bounded max_step",
        )  # fmt: skip
    warm = (cls.name, problem.cost_field is not None, problem.corners)
    if warm not in _WARM:
        if problem.corners:
            cls.warmup_corners()
        else:
            cls.warmup(costs=warm[1])
        _WARM.add(warm)
    # A deterministic planner draws nothing; without a seed it gets a shared generator instead of a fresh
    # one seeded from the OS (which costs more than a small search).
    if seed is None and not cls.stochastic:
        global _SHARED_RNG
        rng = _SHARED_RNG = _SHARED_RNG or np.random.default_rng()
    else:
        rng = np.random.default_rng(seed)
    patience = getattr(instance.params, "patience", None)
    stop = Termination(problem.time_limit, callback, patience, stop_flag)  # the run's clock starts here
    result = instance.solve(problem, rng, stop, RunInfo(seed, memory, bool(prune), record, warm_start))
    if stop.raised:  # Ctrl-C reached the run: the best path so far goes with the KeyboardInterrupt
        raise Interrupted(result)
    return result


def plan(
    map: GridMap | str | os.PathLike | np.ndarray,
    start,
    goal,
    planner: str = "bc-aco",
    seed: int | None = None,
    collision: str | None = None,
    callback: Callback | None = None,
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT,
    prune: bool = False,
    time_limit: float | None = None,
    record: str | None = None,
    cost_weight: float = 0.0,
    stop_flag: StopFlag | None = None,
    vertices: str = "centres",
    warm_start: Any = None,
    **params: Any,
) -> PlanResult:
    """Plan a path from ``start`` to ``goal`` on ``map``: cells ``(row, col)`` with ``vertices="centres"``
    (default; paths join cell centres), or with ``vertices="corners"`` points (:class:`~bcaco.Point`)
    anywhere in free space (a cell means its centre), paths then being polylines through the cells'
    corners and ``result.points`` the answer. ``collision`` is the rule (SPEC §1): ``"strict"`` (the
    default between centres) or ``"touch"`` with centres; ``"gppc"`` (the GPPC any-angle rule, the default
    between corners) or ``"touch"`` with corners.

    ``planner`` is a registry name (``bcaco.planners.PLANNERS``); ``**params`` are its parameters (unknown
    names raise :class:`~bcaco.errors.InputError` listing the valid ones). Stochastic planners are
    reproducible from ``seed``; with ``seed=None`` a fresh seed is drawn and recorded in the result.
    ``callback(IterationInfo)`` is called after each iteration and may return True to stop.

    A goal in another connected component gives status ``no_path`` at once, before any search. Before
    a search the planner estimates its peak memory (``stats["memory_bytes"]``); above ``memory_limit``
    bytes it refuses with :class:`~bcaco.errors.MemoryLimitError`, giving the estimate.

    ``prune=True`` post-processes the path: a vertex is removed when the segment joining its neighbours is
    free (:func:`bcaco.geometry.prune_path`), which never lengthens it. ``path``, ``length`` and ``nodes``
    are then the pruned ones; ``stats["unpruned_length"]`` / ``["unpruned_nodes"]`` and ``history`` keep
    the search's own. Off by default, so the planners' results are the algorithms' own.

    One termination condition governs the run (:class:`~bcaco.planners.termination.Termination`): the
    ``time_limit`` (seconds), the ``callback``, the planner's ``patience`` parameter (iterative planners:
    stop once the best length has not improved for that many iterations) and an interrupt — a
    ``stop_flag`` (:class:`~bcaco.planners.termination.StopFlag`) set from a signal handler or another
    thread, or Ctrl-C. Every planner looks at it inside its iterations (between and within ant walks,
    between batches of expansions), so a cut run stops within milliseconds, keeping the best path so far
    (status ok) or, without one, status failed; ``stats["stopped"]`` says why (``"time_limit"``,
    ``"callback"``, ``"patience"``, ``"interrupt"``). A Ctrl-C (KeyboardInterrupt) that reaches the run
    is raised again as :class:`~bcaco.errors.Interrupted`, which carries that result as ``.result``.
    ``record="best"`` keeps the best-so-far path per iteration (a search: its expansion order),
    ``record="walks"`` also the walks and index / pheromone snapshots, in ``result.recording`` (for
    :func:`bcaco.viz.animate`; memory bounded and counted in the estimate); in corner mode its nodes are
    the graph's points (:class:`~bcaco.planners.record.Recording`).

    ``warm_start`` (bc-aco; others ignore it): ``True`` keeps the run's final node distance indices in
    ``result.warm_state``, and an earlier result's ``warm_state`` starts the run from them when it walks
    the same node set (:mod:`bcaco.planners.warm`; ``stats["warm_start"]`` says whether it did). None
    (default) is an ordinary run.

    ``cost_weight`` ``w`` ≥ 0 plans on the map's cell costs (:attr:`GridMap.cost`, in ``[0, 1]``): a path
    then costs ``∫ (1 + w·cost) ds``, integrated exactly along its segments
    (:func:`bcaco.geometry.path_cost`), and ``result.cost`` reports it (``result.length`` stays the
    Euclidean length). 0 (default), or a map without costs, is exactly the cost-blind planning.

    >>> import bcaco
    >>> r = bcaco.plan(bcaco.maps.literature("g20_classic"), (0, 0), (19, 19), planner="astar",
    ...                collision="touch")
    >>> round(r.length, 4)
    34.3848
    """
    problem = make_problem(map, start, goal, collision, memory_limit, time_limit, cost_weight, vertices)
    return solve(
        problem, planner, seed=seed, callback=callback, prune=prune, record=record, stop_flag=stop_flag,
        warm_start=warm_start, **params,
    )  # fmt: skip
