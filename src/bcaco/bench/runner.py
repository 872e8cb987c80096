"""Run a selection of (case, config) pairs for seeds ``0..runs-1`` and store every run.

Three executors run the same :class:`Task` list and give the same rows (every run is seeded; only the
timings differ): serially in this process, on ``jobs`` local processes
(:class:`concurrent.futures.ProcessPoolExecutor`), or on a Dask distributed cluster (``scheduler`` is
its address, e.g. ``tcp://127.0.0.1:8786``). Workers only plan; this process alone writes the database,
committing as results arrive, so an interrupted bench keeps what it finished and the same command
resumes it: runs already in the store (same map, config and seed) are skipped.

Executors pull tasks lazily (a few per worker in flight), and each task's seeds are *claimed* in the store
just before the task is handed out (:meth:`~bcaco.bench.claims.ClaimQueue.claim`): benches started
together on one database share the work, and runs claimed by a bench that died (SIGKILL, power loss) are
taken over by the next. A bench's summary adds up: new + already stored + taken by other benches = the
selection.
"""

from __future__ import annotations

import datetime as _dt
import itertools
import math
import multiprocessing
import os
import platform
import socket
import subprocess
import sys
import time
import tracemalloc
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, replace
from importlib import metadata
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from ..api import plan
from ..errors import InputError
from ..geometry.points import Point
from ..maps.grid import GridMap
from ..planners.base import get_planner
from .cases import Case
from .claims import Lease
from .records import RunRecord, cost_bytes
from .selection import Selection
from .store import Store
from .suites import DEFAULT_RUNS

#: Seeds per task: enough to amortise a task's overhead, few enough for load balance and a lively ETA.
DEFAULT_CHUNK = 10
#: Tasks in flight per worker: enough to keep workers busy, few enough that claims stay fair.
IN_FLIGHT_PER_WORKER = 2


@dataclass(frozen=True)
class Task:
    """Some seeds of one (case, config) pair, self-contained so that any worker can run it."""

    map_id: int
    config_id: int
    name: str
    shape: tuple[int, int]
    packed: bytes  # numpy.packbits of the occupancy, row-major
    key: str  # GridMap.key of the occupancy (worker-side cache)
    start: tuple[int, int]
    goal: tuple[int, int]
    collision: str
    planner: str
    params: tuple[tuple[str, Any], ...]
    seeds: tuple[int, ...]
    trace_memory: bool = False
    #: Seconds each run may take (``plan(time_limit=...)``; recorded in the run's stats), None = none.
    time_limit: float | None = None
    #: The cell costs as float64 bytes (None: the map has none) and their weight.
    cost: bytes | None = None
    cost_weight: float = 0.0
    #: The node set; in corner mode the endpoints are ``start_point`` / ``goal_point`` ``(x, y)`` (and
    #: ``start`` / ``goal`` their home cells).
    vertices: str = "centres"
    start_point: tuple[float, float] | None = None
    goal_point: tuple[float, float] | None = None

    def endpoints(self) -> tuple[Any, Any]:
        """What :func:`bcaco.plan` takes as start and goal: the cells, or in corner mode the points."""
        if self.vertices == "corners" and self.start_point is not None and self.goal_point is not None:
            return Point(*self.start_point), Point(*self.goal_point)
        return self.start, self.goal


_GRIDS: dict[str, Any] = {}


def _grid(task: Task):
    g = _GRIDS.get(task.key)
    if g is None:
        h, w = task.shape
        bits = np.unpackbits(np.frombuffer(task.packed, dtype=np.uint8), count=h * w).astype(bool)
        cost = None if task.cost is None else np.frombuffer(task.cost, dtype="<f8").reshape(h, w)
        g = GridMap(bits.reshape(h, w), name=task.name, cost=cost)
        if len(_GRIDS) > 64:
            _GRIDS.clear()
        _GRIDS[task.key] = g
    return g


def run_one(grid, task: Task, seed: int) -> RunRecord:
    """Plan once with ``seed``; a planner's :class:`~bcaco.errors.InputError` (e.g. a memory limit) is
    recorded as status ``error`` with its message instead of stopping the bench."""
    progress: list[tuple[int, float, float]] = []

    def callback(info) -> None:
        progress.append((int(info.iteration), float(info.best_length), float(info.elapsed_s)))

    tracing = False
    if task.trace_memory:
        if not tracemalloc.is_tracing():
            tracemalloc.start()
            tracing = True
        tracemalloc.reset_peak()
    start, goal = task.endpoints()
    try:
        result = plan(
            grid,
            start,
            goal,
            planner=task.planner,
            seed=seed,
            collision=task.collision,
            callback=callback,
            time_limit=task.time_limit,
            cost_weight=task.cost_weight,
            vertices=task.vertices,
            **dict(task.params),
        )
    except InputError as exc:
        return RunRecord(seed, "error", None, 0, 0, 0, 0.0, 0.0, message=" ".join(str(exc).split()))
    finally:
        peak = None
        if task.trace_memory:
            peak = int(tracemalloc.get_traced_memory()[1])
            if tracing:
                tracemalloc.stop()
    return RunRecord.from_result(result, progress, peak_traced_bytes=peak, seed=seed)


def run_task(task: Task) -> tuple[int, int, list[RunRecord]]:
    """Run every seed of ``task`` (in a worker or here): ``(map_id, config_id, records)``."""
    grid = _grid(task)
    return task.map_id, task.config_id, [run_one(grid, task, s) for s in task.seeds]


# --------------------------------------------------------------------------------------------------
# executors
# --------------------------------------------------------------------------------------------------


def execute_serial(tasks: Iterable[Task]) -> Iterator[tuple[int, int, list[RunRecord]]]:
    for t in tasks:
        yield run_task(t)


def execute_processes(tasks: Iterable[Task], jobs: int) -> Iterator[tuple[int, int, list[RunRecord]]]:
    """Run ``tasks`` on ``jobs`` local processes, pulling a task only when a worker will soon be free."""
    # spawn: workers start clean (no inherited threads or numba state), the same on every platform
    ex = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"))
    todo = iter(tasks)
    running: set = set()
    try:
        for t in itertools.islice(todo, IN_FLIGHT_PER_WORKER * jobs):
            running.add(ex.submit(run_task, t))
        while running:
            done, running = wait(running, return_when=FIRST_COMPLETED)
            for t in itertools.islice(todo, len(done)):
                running.add(ex.submit(run_task, t))
            for f in done:
                yield f.result()
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


def execute_dask(tasks: Iterable[Task], scheduler: str) -> Iterator[tuple[int, int, list[RunRecord]]]:
    """Run ``tasks`` on a Dask cluster, a few per worker thread in flight."""
    try:
        from distributed import Client, as_completed  # optional dependency (bcaco[dask])
    except ImportError:
        raise InputError("--scheduler needs Dask distributed: pip install 'bcaco[dask]'") from None
    try:
        client = Client(scheduler, timeout="20s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"cannot connect to the Dask scheduler {scheduler}: {exc}") from None
    futures = []
    try:
        threads = max(1, sum(client.nthreads().values()))
        todo = iter(tasks)
        first = itertools.islice(todo, IN_FLIGHT_PER_WORKER * threads)
        futures = [client.submit(run_task, t, pure=False) for t in first]
        pending = as_completed(futures, loop=client.loop)
        for f in pending:
            for t in itertools.islice(todo, 1):
                futures.append(client.submit(run_task, t, pure=False))
                pending.add(futures[-1])
            yield f.result()
    finally:
        if futures:
            client.cancel(futures)
        client.close()


# --------------------------------------------------------------------------------------------------
# progress bar
# --------------------------------------------------------------------------------------------------


def _hms(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "--:--"
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class ProgressBar:
    """``[#####.....]  120/1350 runs  48.1 runs/s  ETA 0:25`` on a stream (stderr).

    On a terminal the line is redrawn in place (at most 10 times a second); otherwise a line is printed
    every 10 % or 15 s, so logs stay short.
    """

    def __init__(self, total: int, stream: TextIO | None = None, enabled: bool = True, width: int = 28):
        self.total = int(total)
        self.done = 0
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and self.total > 0
        self.width = width
        self.t0 = time.perf_counter()
        self._last = -1.0
        self._last_pct = -1
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def line(self) -> str:
        elapsed = time.perf_counter() - self.t0
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        frac = self.done / self.total if self.total else 1.0
        fill = int(round(self.width * frac))
        bar = "#" * fill + "." * (self.width - fill)
        return (
            f"[{bar}] {self.done}/{self.total} runs  {rate:.1f} runs/s  "
            f"elapsed {_hms(elapsed)}  ETA {_hms(eta)}"
        )

    def update(self, n: int = 1) -> None:
        self.done += n
        if not self.enabled:
            return
        now = time.perf_counter()
        if self.tty:
            if now - self._last >= 0.1 or self.done >= self.total:
                self.stream.write("\r" + self.line())
                self.stream.flush()
                self._last = now
        else:
            pct = int(10 * self.done / self.total)
            if pct != self._last_pct or now - self._last >= 15.0 or self.done >= self.total:
                self.stream.write(self.line() + "\n")
                self.stream.flush()
                self._last, self._last_pct = now, pct

    def close(self) -> None:
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()


# --------------------------------------------------------------------------------------------------
# environment
# --------------------------------------------------------------------------------------------------


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _git_commit() -> str | None:
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return None
    commit = out.stdout.strip()
    return commit if out.returncode == 0 and len(commit) >= 7 else None


def environment_info() -> dict[str, Any]:
    """Host, CPU, Python and package versions and the git commit, for the ``experiments`` table."""
    versions: dict[str, str | None] = {}
    for pkg in ("bcaco", "numpy", "numba", "scipy", "matplotlib", "distributed"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    return {
        "host": socket.gethostname(),
        "cpu": _cpu_model(),
        "cpu_count": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "versions": versions,
        "git_commit": _git_commit(),
    }


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


# --------------------------------------------------------------------------------------------------
# the bench
# --------------------------------------------------------------------------------------------------


@dataclass
class BenchSummary:
    db: Path
    experiment_id: int | None
    pairs: int
    total: int  # runs the selection asks for
    skipped: int  # already stored
    new: int  # stored by this bench
    elapsed_s: float
    executor: str
    interrupted: bool = False
    others: int = 0  # taken by other benches on the same database while this one ran
    computed: int = 0  # runs this bench planned (= new, unless another bench stored one of them first)
    taken_over: int = 0  # runs claimed by a bench that is gone, claimed (and run) by this one

    @property
    def accounted(self) -> int:
        """new + already stored + taken by others: ``total`` unless interrupted."""
        return self.new + self.skipped + self.others


def exact_length(case: Case) -> float | None:
    """The "exact" optimum of a case (None when there is no path or it cannot be computed)."""
    return exact_reference(case)[0]


def exact_reference(case: Case) -> tuple[float | None, float | None]:
    """``(length, cost)`` of the "exact" optimum of a case under its cost weight and node set (its cost
    optimum; the cost is the length without costs; in corner mode the Euclidean optimum); ``(None, None)``
    when there is no path or it cannot be computed."""
    try:
        r = plan(
            case.grid, case.start, case.goal, planner="exact", collision=case.collision,
            cost_weight=case.cost_weight, vertices=case.vertices,
        )  # fmt: skip
    except InputError:
        return None, None
    if not r or not math.isfinite(r.length):
        return None, None
    return float(r.length), float(r.cost)


def warm_up(planners: Iterable[str], corners: Iterable[str] = ()) -> None:
    """Compile (or load) the kernels of these planners in this process, filling numba's disk cache (and
    their corner-mode kernels for the planners in ``corners``)."""
    for name in dict.fromkeys(planners):
        get_planner(name).warmup()
    for name in dict.fromkeys(corners):
        get_planner(name).warmup_corners()


def make_tasks(
    store: Store,
    selection: Selection,
    runs: int,
    chunk: int,
    trace_memory: bool = False,
    time_limit: float | None = None,
) -> tuple[list[Task], int, int]:
    """Register maps/configs in the store and build the tasks of the missing runs.

    Returns ``(tasks, total runs asked for, runs already stored)``.
    """
    per_pair: list[list[Task]] = []
    total = skipped = 0
    exact: dict[tuple, tuple[float | None, float | None]] = {}
    packed: dict[str, bytes] = {}
    for case, config in selection.pairs:
        ck = (
            case.name,
            case.grid.key,
            case.collision,
            case.start,
            case.goal,
            case.cost_weight,
            case.vertices,
        )
        if ck not in exact:
            exact[ck] = (None, None) if store.has_map(case) else exact_reference(case)
        map_id = store.map_id(case, *exact[ck])
        config_id = store.config_id(config)
        done = store.done_seeds(map_id, config_id)
        seeds = [s for s in range(runs) if s not in done]
        total += runs
        skipped += runs - len(seeds)
        if case.grid.key not in packed:
            packed[case.grid.key] = np.packbits(np.asarray(case.grid.occupancy, dtype=bool)).tobytes()
        per_pair.append([])
        for k in range(0, len(seeds), chunk):
            per_pair[-1].append(
                Task(
                    map_id,
                    config_id,
                    case.grid.name or case.name,
                    case.grid.shape,
                    packed[case.grid.key],
                    case.grid.key,
                    case.start_cell,
                    case.goal_cell,
                    case.collision,
                    config.planner,
                    config.params,
                    tuple(seeds[k : k + chunk]),
                    trace_memory,
                    time_limit,
                    cost_bytes(case.grid),
                    case.cost_weight,
                    case.vertices,
                    tuple(case.start_point) if case.corners else None,
                    tuple(case.goal_point) if case.corners else None,
                )
            )
    store.commit()
    # round-robin over the pairs: every config's runs are spread over the whole bench, so a change of
    # machine load while it runs affects all planners alike (and the ETA is honest from the start)
    tasks = [t for group in itertools.zip_longest(*per_pair) for t in group if t is not None]
    return tasks, total, skipped


def run_bench(
    selection: Selection,
    db: str | os.PathLike,
    runs: int = DEFAULT_RUNS,
    jobs: int = 1,
    scheduler: str | None = None,
    chunk: int = DEFAULT_CHUNK,
    trace_memory: bool = False,
    progress: bool = True,
    stream: TextIO | None = None,
    command: str = "",
    executor: Callable[[Iterable[Task]], Iterable[tuple[int, int, list[RunRecord]]]] | None = None,
    time_limit: float | None = None,
) -> BenchSummary:
    """Run every missing (case, config, seed) of ``selection`` and store it in ``db``.

    ``executor`` (tests) replaces the built-in ones; it gets the tasks as a lazy iterable (each task is
    claimed when pulled) and must not pull far ahead of what it runs. A KeyboardInterrupt stops the bench
    after committing what was finished and releasing its claims; the summary then has ``interrupted=True``.
    """
    if runs < 1:
        raise InputError(f"--runs must be at least 1, got {runs}")
    if jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {jobs}")
    if chunk < 1:
        raise InputError(f"chunk must be at least 1, got {chunk}")
    if scheduler and jobs > 1:
        raise InputError("use either --jobs or --scheduler, not both")
    if executor is not None:
        label, run = "custom", executor
    elif scheduler:
        label, run = f"dask {scheduler}", lambda ts: execute_dask(ts, scheduler)
    elif jobs > 1:
        label, run = f"jobs={jobs}", lambda ts: execute_processes(ts, jobs)
    else:
        label, run = "serial", execute_serial
    t0 = time.perf_counter()
    with Store(db) as store:
        tasks, total, skipped = make_tasks(store, selection, runs, chunk, trace_memory, time_limit)
        pending = sum(len(t.seeds) for t in tasks)
        summary = BenchSummary(Path(db), None, len(selection.pairs), total, skipped, 0, 0.0, label)
        out = stream if stream is not None else sys.stderr
        if progress:
            note = f", {skipped} already stored (resuming)" if skipped else ""
            out.write(
                f"bench: {len(selection.pairs)} (map, planner) pairs x {runs} runs = {total} runs{note}; "
                f"{pending} to run, {label}\n"
            )
            out.flush()
        if not tasks:
            summary.elapsed_s = time.perf_counter() - t0
            return summary
        if executor is None and (jobs > 1 or scheduler):
            # compile once here; the workers load numba's cache
            warm_up((t.planner for t in tasks), (t.planner for t in tasks if t.vertices == "corners"))
        info = environment_info()
        names = [n for n, _ in selection.suites]
        info.update(
            name=" ".join(names) if names else "maps",
            suites=[list(s) for s in selection.suites],
            started=_now(),
            executor=label,
            runs_requested=runs,
            command=command,
        )
        eid = store.start_experiment(info)
        summary.experiment_id = eid
        token = store.register_claimer(eid)
        bar = ProgressBar(pending, out, enabled=progress)
        unsaved: list[tuple[int, int, list[RunRecord]]] = []

        def save() -> None:
            while unsaved:
                map_id, config_id, records = unsaved[0]
                new = store.add_runs(eid, map_id, config_id, records, token)
                summary.new += new
                summary.others += len(records) - new  # another bench stored them first
                unsaved.pop(0)

        gen = iter(run(claimed_tasks(store, token, tasks, summary, bar)))
        completed = False
        try:
            with Lease(db, token):
                for map_id, config_id, records in gen:
                    summary.computed += len(records)
                    unsaved.append((map_id, config_id, records))
                    save()
                    bar.update(len(records))
            completed = True
        except KeyboardInterrupt:
            summary.interrupted = True
        finally:
            close = getattr(gen, "close", None)
            if close is not None:
                try:
                    close()
                except KeyboardInterrupt:  # pragma: no cover - a second Ctrl-C while shutting down
                    summary.interrupted = True
            save()
            store.release(token)
            bar.close()
            finished = _now() if completed and not summary.interrupted else None  # NULL: interrupted/failed
            store.finish_experiment(eid, finished, summary.new)
        summary.elapsed_s = time.perf_counter() - t0
    return summary


def claimed_tasks(
    store: Store, token: str, tasks: Iterable[Task], summary: BenchSummary, bar: ProgressBar | None = None
) -> Iterator[Task]:
    """``tasks`` cut down to the seeds this bench could claim, claimed one task at a time as pulled.

    Seeds another bench stored meanwhile count in ``summary.others``; seeds a live bench holds are
    tried once more at the end (that bench may have died meanwhile) and otherwise left to it.
    """
    deferred: list[Task] = []
    for last_pass, source in ((False, tasks), (True, deferred)):
        for t in source:
            c = store.claim(token, t.map_id, t.config_id, t.seeds)
            gone = len(c.stored) + (len(c.busy) if last_pass else 0)
            summary.others += gone
            summary.taken_over += len(c.taken_over)
            if bar is not None and gone:
                bar.update(gone)
            if c.busy and not last_pass:
                deferred.append(replace(t, seeds=c.busy))
            if c.claimed:
                yield replace(t, seeds=c.claimed)
