"""The Python side of the deterministic searches ("astar", "theta-star", "exact"): the memory check, the
tiny warm-up problem, the batch loop under the run's termination condition, and the result.

The kernels are in :mod:`._search`; this module imports them, so the planners import it when they first
run (:func:`~.base.search_module`), and ``import bcaco`` loads no numba.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError, MemoryLimitError
from ..geometry.cost import path_cost_kernel
from ..maps.grid import GridMap
from . import landmarks
from ._grid import (
    BEGIN,
    FILL,
    STRICT,
    astar_plain,
    astar_run,
    grid_buffer,
    path_view,
    theta_plain,
    theta_run,
)
from ._search import (
    BYTES_PER_NODE,
    GRID_BATCH,
    MAX_NODES,
    NO_FIELD,
    NO_MARKS,
    NO_ORDER,
    PATH_LENGTH,
    PATH_NODES,
    RUNNING,
    search_meta,
)
from .problem import Problem
from .record import Recording, check_record, search_recording
from .result import PlanResult, RunInfo, Status, make_result
from .termination import EXPANDED, Termination

if TYPE_CHECKING:
    from .base import Planner

__all__ = ["BYTES_PER_NODE", "Batches", "check_memory", "search_result", "solve_on_grid", "warmup_problem"]


class BufferPool:
    """Values kept per map and taken out while in use (the grid searches' buffers): at most ``maps``
    entries, the most recently returned. :meth:`take` removes its map's entry, so concurrent runs never
    share one. Thread-safe: a take and a put are each one OrderedDict call, which the interpreter makes
    atomic, and the lock guards the eviction (a :class:`~.cache.MapCache` takes a lock and keeps a byte
    total in both, microseconds of a small search)."""

    __slots__ = ("maps", "_entries", "_lock")

    def __init__(self, maps: int) -> None:
        self.maps = maps
        self._entries: OrderedDict[int, tuple[GridMap, Any]] = OrderedDict()
        self._lock = threading.Lock()

    def take(self, grid: GridMap) -> Any:
        """The value kept for ``grid``, removed from the pool, or None (an entry holds its map, so the
        map's ``id`` is not reused while it is kept)."""
        hit = self._entries.pop(id(grid), None)
        return hit[1] if hit is not None and hit[0] is grid else None

    def put(self, grid: GridMap, value: Any) -> None:
        """Keep ``value`` for ``grid`` as the newest entry, dropping the oldest beyond :attr:`maps`."""
        entries = self._entries
        entries[id(grid)] = (grid, value)
        if len(entries) > self.maps:
            with self._lock:
                while len(entries) > self.maps:
                    entries.popitem(last=False)


#: Grid search buffers kept between runs, one per map (with the map's padded grid and its flags in it,
#: which the next search on that map need not write again: :func:`._grid.grid_begin`), for maps whose
#: buffer is at most :data:`KEEP_BYTES` (so at most 4 × 16 MiB in all). A fresh buffer costs page faults
#: as the search first touches its pages, and the padded grid a pass over the map.
KEEP_BYTES = 16 * 2**20
_buffers = BufferPool(4)


def check_memory(problem: Problem, n_nodes: int, what: str | Callable[[], str], extra: int = 0) -> int:
    """Bytes of search state for ``n_nodes`` (plus ``extra``); raises :class:`MemoryLimitError` above the
    problem's limit, saying ``what`` (or ``what()``: a message made only then)."""
    est = BYTES_PER_NODE * int(n_nodes) + int(extra)
    if problem.memory_limit is not None and est > problem.memory_limit:
        raise MemoryLimitError(what if isinstance(what, str) else what(), est, problem.memory_limit)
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
        self,
        step: Callable[[], bool],
        where: Callable[[], str],
        expanded: Callable[[], int] | None = None,
        started: bool = False,
    ) -> bool:
        """Call ``step()`` until it returns True (done); False when the condition stopped it first
        (``where()`` says where, for the message). ``expanded()``, the search's nodes expanded so far, goes
        into the run's progress counters after each batch that leaves the search unfinished (a progress
        display reads them from another thread). ``started``: the caller ran the first batch itself, and
        it left the search unfinished."""
        stop = self.stop
        try:  # (what Termination.catching does, without a generator's context manager per call)
            if not started and step():
                return True
            while True:
                if expanded is not None:
                    stop.counts[EXPANDED] = expanded()
                if stop.check(where):
                    return False
                if step():
                    return True
        except KeyboardInterrupt:
            stop.interrupted()
            return False


def solve_on_grid(
    planner: Planner, problem: Problem, any_angle: bool, stop: Termination, run: RunInfo | None
) -> PlanResult:
    """Run the grid search (:func:`._grid.astar_run` or :func:`._grid.theta_run`, in batches of
    :data:`._search.GRID_BATCH` expansions) on ``problem`` and wrap its answer (shared by "astar" and
    "theta-star").

    A search without graded costs, landmarks or a recording, the common case, runs here in as few Python
    steps as it can (:func:`._grid.astar_plain` / :func:`._grid.theta_plain`, its path read as one list):
    on a small query that Python is most of the time. The others run in :func:`_solve_full`."""
    h, w = problem.map.shape
    if h * w >= MAX_NODES:
        raise InputError(f"{planner.name}: a {w}x{h} map has more cells than int32 node ids can index")
    record = None if run is None or run.record is None else check_record(run.record)
    k = getattr(planner.params, "landmarks", 0)
    field = problem.cost_field
    if record or k or field is not None:
        return _solve_full(planner, problem, any_angle, stop, run, record, int(k), field)
    est = BYTES_PER_NODE * (h + 2) * (w + 2)  # (check_memory's test written out: no call, no closure)
    limit = problem.memory_limit
    if limit is not None and est > limit:
        raise MemoryLimitError(f"the search arrays of the {w}x{h} grid", est, limit)
    sr, sc = problem.start
    gr, gc = problem.goal
    start, goal = sr * w + sc, gr * w + gc
    opts = STRICT if problem.collision == "strict" else 0  # (centre mode: "strict" or "touch")
    kept = _buffers.take(problem.map)
    begin = BEGIN
    if kept is None:
        kept, begin = _new_kept(problem, h, w), BEGIN | FILL
    buf, meta, fmeta, traced, occ = kept
    try:  # the first batch, which begins the search (and on a small map ends it), called directly
        plain_run = theta_plain if any_angle else astar_plain
        state, nodes, expanded, length = plain_run(occ, buf, start, goal, opts | begin, GRID_BATCH)
    except KeyboardInterrupt:  # (as Batches.run takes it)
        stop.interrupted()
        state = nodes = -1
    if state == RUNNING or nodes < 0:
        grid_run = theta_run if any_angle else astar_run
        args = occ, buf, start, goal, opts, NO_ORDER, NO_FIELD, NO_MARKS
        nodes, expanded, length = _finish(stop, run, state, grid_run, args, meta, fmeta)
    route = traced[: 2 * nodes].tolist()  # (nodes: 0 when the search was cut or found no path)
    if buf.nbytes <= KEEP_BYTES:  # (the path is out of it: a list)
        _buffers.put(problem.map, kept)
    rows, cols = route[:nodes], route[nodes:]
    return search_result(planner, problem, stop, rows, cols, length, {"expanded": expanded}, run)


def _new_kept(problem: Problem, h: int, w: int) -> tuple:
    """A new grid search buffer for ``problem``'s map as :data:`_buffers` keeps it: (buffer, its header as
    int64 and float64, its path_view, the map's occupancy)."""
    buf = grid_buffer((h, w))
    meta = search_meta(buf)
    return buf, meta, meta.view(np.float64), path_view(buf, (h + 2) * (w + 2)), problem.map.occupancy


def _finish(
    stop: Termination, run: RunInfo | None, state: int, grid_run: Callable, args: tuple, meta: Any, fmeta: Any
) -> tuple[int, int, float]:
    """``(path nodes, expanded, path length)`` of the grid search in ``meta``'s buffer whose first batch
    returned ``state``: while it runs, batch after batch (``grid_run(*args)`` with the batch size
    inserted, no BEGIN) under the run's termination condition."""
    if state == RUNNING:
        occ, buf, start, goal, opts, order, kfield, marks = args
        Batches(stop, run).run(
            lambda: grid_run(occ, buf, start, goal, opts, GRID_BATCH, order, kfield, marks) != RUNNING,
            lambda: f"after {int(meta[2])} expansions",
            lambda: int(meta[2]),
            started=True,
        )
    return int(meta[PATH_NODES]), int(meta[2]), fmeta[PATH_LENGTH]


def _solve_full(
    planner: Planner,
    problem: Problem,
    any_angle: bool,
    stop: Termination,
    run: RunInfo | None,
    record: str | None,
    k: int,
    field: np.ndarray | None,
) -> PlanResult:
    """:func:`solve_on_grid` with graded costs (``field``), ``k`` landmarks or a ``record``."""
    h, w = problem.map.shape
    extra = 20 * h * w if record else 0  # expansion order, and the cell of each node
    marks = NO_MARKS
    if k:
        extra += landmarks.build_bytes(problem, k)
    check_memory(problem, (h + 2) * (w + 2), lambda: f"the search arrays of the {w}x{h} grid", extra)
    if k:
        marks = landmarks.landmark_marks(problem, k)
    start = problem.start[0] * w + problem.start[1]
    goal = problem.goal[0] * w + problem.goal[1]
    opts = STRICT if problem.strict else 0
    grid_run = theta_run if any_angle else astar_run
    order = np.empty(h * w, np.int32) if record else NO_ORDER
    kept = _buffers.take(problem.map)
    begin = BEGIN
    if kept is None:
        kept, begin = _new_kept(problem, h, w), BEGIN | FILL
    buf, meta, fmeta, traced, occ = kept
    kfield = NO_FIELD if field is None else field
    try:  # (as in solve_on_grid)
        state = grid_run(occ, buf, start, goal, opts | begin, GRID_BATCH, order, kfield, marks)
    except KeyboardInterrupt:
        stop.interrupted()
        state = -1
    args = occ, buf, start, goal, opts, order, kfield, marks
    nodes, expanded, length = _finish(stop, run, state, grid_run, args, meta, fmeta)
    route = traced[: 2 * nodes].copy()  # (the buffer goes back to the pool below)
    rows, cols = route[:nodes], route[nodes:]
    if buf.nbytes <= KEEP_BYTES:
        _buffers.put(problem.map, kept)
    cost = None
    if field is not None:
        cost = path_cost_kernel(field, rows, cols) if rows.shape[0] else math.inf
    recording = None
    if record:
        cells = np.arange(h * w, dtype=np.int64)
        path = rows * w + cols
        recording = search_recording(
            record, planner.name, cells // w, cells % w, (h, w), order[:expanded], path
        )
    stats = {"expanded": expanded, "landmarks": k} if k else {"expanded": expanded}
    return search_result(planner, problem, stop, rows, cols, length, stats, run, recording, cost)


def search_result(
    planner: Planner,
    problem: Problem,
    stop: Termination,
    rows: np.ndarray | list[int],
    cols: np.ndarray | list[int],
    length: float,
    stats: dict,
    run: RunInfo | None,
    recording: Recording | None = None,
    cost: float | None = None,
) -> PlanResult:
    """The one-iteration result of a deterministic search whose path has the cells ``(rows[k], cols[k])``
    (int arrays, or lists of ints) and the length ``length`` (``no_path`` when they are empty and the search
    finished, ``failed`` when the termination condition cut it); the path is converted once, here.

    The callback (if any) sees that one iteration, with best length ``inf`` when there is no path. With
    graded costs, ``cost`` is the path's cost: the objective, so the history and the callback see it
    instead of the length.
    """
    t = stop.clock()
    found = len(rows) > 0
    length = float(length) if found else math.inf
    cost = None if cost is None else (float(cost) if found else math.inf)
    best = length if cost is None else cost
    cells = None
    if found:
        if isinstance(rows, np.ndarray):
            rows = rows.tolist()
        if isinstance(cols, np.ndarray):
            cols = cols.tolist()
        cells = tuple(zip(rows, cols, strict=True))
    stop.notify(1, best, lambda: cells)
    stopped = stop.reason is not None
    return make_result(
        planner, problem, cells, history=[best], times=[t], time_s=t, stats=stats, cost=cost,
        status=None if found or stopped else Status.NO_PATH,
        message="" if found or stopped else "no path: the search exhausted the start's component",
        run=run, length=length, stop=stop, recording=recording,
    )  # fmt: skip
