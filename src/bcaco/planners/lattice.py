"""The Python side of the corner-mode searches ("astar" and "theta-star" with ``vertices="corners"``): what
they refuse, the memory check, the batch loop under the run's termination condition, the recording (the
expanded lattice points and end points in expansion order) and the result.

The kernels are in :mod:`._lattice` (the graph and the searches are described there); this module imports
them, so the planners import it only when they first plan in corner mode.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ..geometry.corners import GPPC, TOUCH
from ..geometry.paths import polyline_length
from ..geometry.points import FP_ONE, Point
from ..maps.grid import GridMap
from ._lattice import (
    ENDS,
    LATTICE_BATCH,
    lattice_begin,
    lattice_buffer,
    lattice_expand,
    lattice_nodes,
    lattice_path,
    lattice_points,
    lattice_trace,
)
from ._search import NO_FIELD, RUNNING, search_bytes, search_meta
from .problem import Problem
from .record import Recording, search_recording
from .result import PlanResult, RunInfo, Status, make_result, points_cost
from .search import Batches, check_memory
from .termination import Termination

if TYPE_CHECKING:
    from .base import Planner

__all__ = ["lattice_memory", "solve_on_lattice", "warmup_problem"]


def lattice_memory(shape: tuple[int, int]) -> int:
    """Bytes of a corner-mode search's buffer on a map of ``shape`` (:func:`._lattice.lattice_buffer`)."""
    h, w = shape
    return search_bytes(lattice_nodes(shape), (h + 2) * (w + 2))


def warmup_problem() -> Problem:
    """The tiny corner-mode problem the searches warm up on: across a 3x3 map with its centre blocked, from
    a corner to a cell centre (both kinds of endpoint), under ``gppc``."""
    grid = GridMap(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool), name="warmup")
    start: Any = Point(0, 0)  # (Problem takes a Point in corner mode; its field is annotated as a cell)
    return Problem(grid, start, (2, 2), collision="gppc", vertices="corners")


def check_corner_run(planner: Planner) -> None:
    """Refuse, with one line, what the corner-mode searches do not do: landmarks."""
    name = planner.name
    if int(getattr(planner.params, "landmarks", 0)):
        raise InputError(
            f"{name} with vertices=corners takes no landmarks (their distances are between cell centres): "
            "use landmarks=0"
        )


def solve_on_lattice(
    planner: Planner, problem: Problem, any_angle: bool, stop: Termination, run: RunInfo | None
) -> PlanResult:
    """Run the corner-mode search (:func:`._lattice.lattice_begin`, then :func:`._lattice.lattice_expand`
    in batches of :data:`._lattice.LATTICE_BATCH` expansions) on ``problem`` and wrap its answer (shared by
    "astar" and "theta-star"); ``stats["expanded"]`` counts the expanded nodes."""
    check_corner_run(planner)
    occ = problem.map.occupancy
    h, w = occ.shape
    loop = Batches(stop, run)
    n = lattice_nodes((h, w))
    extra = 28 * n if loop.record else 0  # expansion order (int32, then int64) and the nodes' points
    what = f"the search arrays of the {w + 1}x{h + 1} lattice"
    check_memory(problem, 0, what, lattice_memory((h, w)) + extra)
    sx, sy = problem.start_point.fixed()
    gx, gy = problem.goal_point.fixed()
    if (sx, sy) == (gx, gy):
        t = stop.clock()
        pts = [tuple(problem.start_point)]
        stop.notify(1, 0.0, lambda: tuple(pts))
        return make_result(
            planner, problem, pts, history=[0.0], times=[t], time_s=t, stats={"expanded": 0},
            message="start equals goal", run=run, length=0.0, stop=stop,
        )  # fmt: skip
    rule = GPPC if problem.collision == "gppc" else TOUCH
    buf = lattice_buffer((h, w))
    meta = search_meta(buf)
    ends = np.empty(ENDS, np.int64)
    any_angle = bool(any_angle)
    lattice_begin(occ, buf, ends, sx, sy, gx, gy, rule)

    field = problem.cost_field
    kfield = NO_FIELD if field is None else field
    order = np.empty(n if loop.record else 0, np.int32)

    def step() -> bool:
        return lattice_expand(occ, buf, ends, rule, any_angle, LATTICE_BATCH, kfield, order) != RUNNING

    loop.run(step, lambda: f"after {int(meta[2])} expansions", lambda: int(meta[2]))
    xs, ys = lattice_path(buf, ends)
    points = np.column_stack([xs, ys]).astype(np.float64) / FP_ONE
    expanded = int(meta[2])
    recording = None
    if loop.record:
        length = polyline_length(points) if len(points) else None
        recording = search_recording(
            loop.record, planner.name, None, None, (h, w), order[:expanded], lattice_trace(buf, ends),
            points=lattice_points(ends, n), length=length,
        )  # fmt: skip
    return points_result(planner, problem, stop, points, {"expanded": expanded}, run, recording)


def points_result(
    planner: Planner,
    problem: Problem,
    stop: Termination,
    points: np.ndarray,
    stats: dict,
    run: RunInfo | None,
    recording: Recording | None = None,
) -> PlanResult:
    """The one-iteration result of a corner-mode search whose path is the polyline ``points`` (an ``(N, 2)``
    array of ``(x, y)``; ``no_path`` when it is empty and the search finished, ``failed`` when the
    termination condition cut it), with the search's ``recording``. The callback (if any) sees that one
    iteration, its ``best_path`` being the points."""
    t = stop.clock()
    found = len(points) > 0
    pts = tuple(map(tuple, points.tolist())) if found else None
    length = polyline_length(points) if found else math.inf
    best = length
    if pts is not None and problem.cost_field is not None:  # the objective: the cost, as in centre mode
        best = points_cost(problem, pts)
    stop.notify(1, best, lambda: pts)
    stopped = stop.reason is not None
    return make_result(
        planner, problem, pts, history=[best], times=[t], time_s=t, stats=stats,
        status=None if found or stopped else Status.NO_PATH,
        message="" if found or stopped else "no path: the search exhausted the start's component",
        run=run, length=length, stop=stop, recording=recording,
    )  # fmt: skip
