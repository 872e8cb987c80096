"""The Python side of the deterministic searches ("astar", "theta-star", "exact"): the memory check, the
tiny warm-up problem, the batch loop under the run's termination condition, and the result.

The kernels are in :mod:`._search`; this module imports them, so the planners import it when they first
run (:func:`~.base.search_module`), and ``import bcaco`` loads no numba.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError, MemoryLimitError
from ..geometry.cost import path_cost_kernel
from ..maps.grid import GridMap
from . import landmarks
from ._search import (
    BYTES_PER_NODE,
    GRID_BATCH,
    MAX_NODES,
    NO_FIELD,
    NO_MARKS,
    RUNNING,
    grid_buffer,
    grid_expand,
    grid_path,
    grid_start,
    search_meta,
)
from .cache import MapCache
from .problem import Problem
from .record import Recording, check_record, search_recording
from .result import PlanResult, RunInfo, Status, make_result
from .termination import EXPANDED, Termination

if TYPE_CHECKING:
    from .base import Planner

__all__ = ["BYTES_PER_NODE", "Batches", "check_memory", "search_result", "solve_on_grid", "warmup_problem"]

#: Grid search buffers kept between runs, one per map (with the map's padded grid in it, which the next
#: search on that map need not write again), for maps whose buffer is at most :data:`KEEP_BYTES`. A run
#: takes its map's buffer out while it searches, so concurrent runs never share one. A fresh buffer
#: costs page faults as the search first touches its pages, and the padded grid a pass over the map.
KEEP_BYTES = 16 * 2**20
_buffers = MapCache(4, 4 * KEEP_BYTES)


def check_memory(problem: Problem, n_nodes: int, what: str, extra: int = 0) -> int:
    """Bytes of search state for ``n_nodes`` (plus ``extra``); raises :class:`MemoryLimitError` above the
    problem's limit."""
    est = BYTES_PER_NODE * int(n_nodes) + int(extra)
    if problem.memory_limit is not None and est > problem.memory_limit:
        raise MemoryLimitError(what, est, problem.memory_limit)
    return est


def warmup_problem(costs: bool = False) -> Problem:
    """The tiny problem a search planner warms up on (with ``costs``: with graded costs)."""
    grid = warmup_map()
    if not costs:
        return Problem(grid, (0, 0), (2, 2))
    return Problem(grid.with_cost(np.zeros((3, 3))), (0, 0), (2, 2), cost_weight=1.0)


def warmup_map() -> GridMap:
    """A 3x3 map whose occupancy has the exact array type of a real problem's (read-only, C order)."""
    return GridMap(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool), name="warmup")


class Batches:
    """Runs a resumable kernel batch after batch (each a bounded amount of work: milliseconds), with the
    run's termination condition checked in between; a KeyboardInterrupt in a batch stops it too
    (:meth:`~.termination.Termination.catching`)."""

    __slots__ = ("stop", "record")

    def __init__(self, stop: Termination, run: RunInfo | None) -> None:
        self.stop = stop
        self.record = None if run is None else check_record(run.record)

    def run(
        self, step: Callable[[], bool], where: Callable[[], str], expanded: Callable[[], int] | None = None
    ) -> bool:
        """Call ``step()`` until it returns True (done); False when the condition stopped it first
        (``where()`` says where, for the message). ``expanded()``, the search's nodes expanded so far, goes
        into the run's progress counters after each batch that leaves the search unfinished (a progress
        display reads them from another thread)."""
        counts = self.stop.counts
        with self.stop.catching():
            while not step():
                if expanded is not None:
                    counts[EXPANDED] = expanded()
                if self.stop.check(where):
                    return False
            return True
        return False  # a KeyboardInterrupt, taken by catching()


def solve_on_grid(
    planner: Planner, problem: Problem, any_angle: bool, stop: Termination, run: RunInfo | None
) -> PlanResult:
    """Run the grid search (:func:`._search.grid_start`, then :func:`._search.grid_expand` in batches of
    :data:`._search.GRID_BATCH` expansions) on ``problem`` and wrap its answer (shared by "astar" and
    "theta-star")."""
    occ = problem.map.occupancy
    h, w = occ.shape
    if h * w >= MAX_NODES:
        raise InputError(f"{planner.name}: a {w}x{h} map has more cells than int32 node ids can index")
    loop = Batches(stop, run)
    extra = 20 * h * w if loop.record else 0  # expansion order, and the cell of each node
    k = int(getattr(planner.params, "landmarks", 0))
    extra += landmarks.build_bytes(problem, k)
    check_memory(problem, (h + 2) * (w + 2), f"the search arrays of the {w}x{h} grid", extra)
    marks = landmarks.landmark_marks(problem, k) if k else NO_MARKS
    start = problem.start[0] * w + problem.start[1]
    goal = problem.goal[0] * w + problem.goal[1]
    strict, any_angle = problem.strict, bool(any_angle)
    order = np.empty(h * w if loop.record else 0, np.int32)
    kept = _buffers.take(problem.map, "grid")  # (buffer, its header), or None
    fill = kept is None
    if kept is None:
        buf = grid_buffer((h, w))
        kept = buf, search_meta(buf)
    buf, meta = kept
    field = problem.cost_field
    kfield = NO_FIELD if field is None else field
    first = [True]

    def step() -> bool:
        if first[0]:
            first[0] = False
            state = grid_start(
                occ, buf, start, goal, strict, any_angle, GRID_BATCH, order, kfield, marks, fill
            )
        else:
            state = grid_expand(occ, buf, goal, strict, any_angle, GRID_BATCH, order, kfield, marks)
        return state != RUNNING

    loop.run(step, lambda: f"after {int(meta[2])} expansions", lambda: int(meta[2]))
    rows, cols, length = grid_path(buf, w, start, goal)
    expanded = int(meta[2])
    if buf.nbytes <= KEEP_BYTES:
        _buffers.put(problem.map, "grid", kept, buf.nbytes)
    cost = None
    if field is not None:
        cost = path_cost_kernel(field, rows, cols) if rows.shape[0] else math.inf
    recording = None
    if loop.record:
        cells = np.arange(h * w, dtype=np.int64)
        path = rows * w + cols
        recording = search_recording(
            loop.record, planner.name, cells // w, cells % w, (h, w), order[:expanded], path
        )
    stats = {"expanded": expanded, "landmarks": k} if k else {"expanded": expanded}
    return search_result(planner, problem, stop, rows, cols, length, stats, run, recording, cost)


def search_result(
    planner: Planner,
    problem: Problem,
    stop: Termination,
    rows: np.ndarray,
    cols: np.ndarray,
    length: float,
    stats: dict,
    run: RunInfo | None,
    recording: Recording | None = None,
    cost: float | None = None,
) -> PlanResult:
    """The one-iteration result of a deterministic search whose path has the cells ``(rows[k], cols[k])``
    and the length ``length`` (``no_path`` when they are empty and the search finished, ``failed`` when
    the termination condition cut it); the path is converted once, here.

    The callback (if any) sees that one iteration, with best length ``inf`` when there is no path. With
    graded costs, ``cost`` is the path's cost: the objective, so the history and the callback see it
    instead of the length.
    """
    t = stop.clock()
    found = rows.shape[0] > 0
    length = float(length) if found else math.inf
    cost = None if cost is None else (float(cost) if found else math.inf)
    best = length if cost is None else cost
    cells = tuple(zip(rows.tolist(), cols.tolist(), strict=True)) if found else None
    stop.notify(1, best, lambda: cells)
    stopped = stop.reason is not None
    return make_result(
        planner, problem, cells, history=[best], times=[t], time_s=t, stats=stats, cost=cost,
        status=None if found or stopped else Status.NO_PATH,
        message="" if found or stopped else "no path: the search exhausted the start's component",
        run=run, length=length, stop=stop, recording=recording,
    )  # fmt: skip
