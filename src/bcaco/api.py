"""``bcaco.plan``: one entry point for every planner, like ``scipy.optimize.minimize(method=...)``."""

from __future__ import annotations

import dataclasses
import os
from typing import Any

import numpy as np

from .errors import InputError, MemoryLimitError
from .geometry.graph import DEFAULT_MEMORY_LIMIT
from .geometry.segment import prune_path
from .maps.grid import GridMap
from .maps.readers import load_map
from .planners.base import Callback, Clock, PlanResult, Problem, Status, get_planner, path_length

_WARM: set[str] = set()


def make_problem(
    map: GridMap | str | os.PathLike,
    start,
    goal,
    collision: str = "strict",
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT,
) -> Problem:
    """A validated :class:`Problem` (loads the map when given a path)."""
    grid = map if isinstance(map, GridMap) else load_map(map)
    return Problem(grid, start, goal, collision, memory_limit)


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
    **params: Any,
) -> PlanResult:
    """Run a registered planner on a :class:`Problem` (see :func:`plan`)."""
    cls = get_planner(planner)
    instance = cls(cls.Params.from_mapping(params))
    if not isinstance(prune, (bool, np.bool_)):
        raise InputError(f"prune must be true or false, got {prune!r}")
    seed = _check_seed(seed)
    if cls.stochastic and seed is None:
        seed = int(np.random.SeedSequence().generate_state(1)[0])  # recorded, so the run can be repeated
    clock = Clock()
    if problem.start == problem.goal:
        result = _trivial(instance, problem, clock())
    else:
        if problem.labels[problem.start] != problem.labels[problem.goal]:
            result = dataclasses.replace(
                _trivial(instance, problem, clock()),
                status=Status.NO_PATH,
                path=(),
                length=float("inf"),
                nodes=0,
                stable_iteration=0,
                message=f"no path: start and goal are in different connected components under "
                f"collision={problem.collision}",
            )
        else:
            memory = int(instance.estimate_memory(problem))
            if problem.memory_limit is not None and memory > problem.memory_limit:
                raise MemoryLimitError(
                    f"{cls.name} on this {problem.map.height}x{problem.map.width} map", memory,
                    problem.memory_limit, "raise --memory-limit, or use a smaller map or a bounded max_step",
                )  # fmt: skip
            if cls.name not in _WARM:
                cls.warmup()
                _WARM.add(cls.name)
            result = instance.solve(problem, np.random.default_rng(seed), callback)
            result = dataclasses.replace(result, stats={**result.stats, "memory_bytes": memory})
    if prune and result:
        result = _pruned(result, problem)
    res = problem.map.resolution
    length_m = result.length * res if res is not None and np.isfinite(result.length) else None
    return dataclasses.replace(result, seed=seed if cls.stochastic else _check_seed(seed), length_m=length_m)


def _pruned(result: PlanResult, problem: Problem) -> PlanResult:
    """The result with its path pruned; the search's own figures stay in ``stats`` and ``history``."""
    path = tuple(prune_path(problem.map.occupancy, result.path, problem.collision))
    stats = {**result.stats, "pruned": True, "unpruned_length": result.length, "unpruned_nodes": result.nodes}
    return dataclasses.replace(result, path=path, length=path_length(path), nodes=len(path), stats=stats)


def _trivial(instance, problem: Problem, t: float) -> PlanResult:
    return PlanResult(
        status=Status.OK,
        path=(problem.start,),
        length=0.0,
        nodes=1,
        iterations=0,
        stable_iteration=0,
        history=(),
        time_s=t,
        time_to_stable_s=t,
        seed=None,
        params=instance.params.to_dict(),
        planner=instance.name,
        collision=problem.collision,
        start=problem.start,
        goal=problem.goal,
        message="start equals goal",
    )


def plan(
    map: GridMap | str | os.PathLike,
    start,
    goal,
    planner: str = "bc-aco",
    seed: int | None = None,
    collision: str = "strict",
    callback: Callback | None = None,
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT,
    prune: bool = False,
    **params: Any,
) -> PlanResult:
    """Plan a path from ``start`` to ``goal`` (cells ``(row, col)``) on ``map``.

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

    >>> import bcaco
    >>> r = bcaco.plan(bcaco.maps.literature("g20_classic"), (0, 0), (19, 19), planner="astar",
    ...                collision="touch")
    >>> round(r.length, 4)
    34.3848
    """
    problem = make_problem(map, start, goal, collision, memory_limit)
    return solve(problem, planner, seed=seed, callback=callback, prune=prune, **params)
