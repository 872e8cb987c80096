"""What ``bcaco plan`` says about a run besides its result: the progress line on stderr (:class:`Progress`),
whether the run will need its kernels compiled first (:func:`needs_kernels`), and the comparison with a
fast deterministic reference (:func:`reference_planner`, :func:`warn_if_far_above`)."""

from __future__ import annotations

import argparse
import math
import os
import sys
import threading
import time
from typing import Any, TextIO

from .. import api
from ..errors import InputError, Interrupted
from ..planners.base import PLANNERS
from ..planners.result import Status
from ..planners.termination import ANTS, ANTS_TOTAL, EXPANDED, ITERATION, ROWS, SETTING_UP, STAGE, STEPS
from .common import notes_mode

#: The progress line appears once a run has taken this long (seconds), and is redrawn at most this often.
PROGRESS_AFTER_S = 2.0
PROGRESS_EVERY_S = 0.25
#: ``BCACO_PROGRESS_AFTER_S`` (seconds) overrides :data:`PROGRESS_AFTER_S` for the line shown within an
#: iteration (:meth:`Progress.watch`), e.g. for a test to see it on a run of a second.
PROGRESS_AFTER_ENV = "BCACO_PROGRESS_AFTER_S"
#: A stochastic run whose length exceeds this multiple of a fast reference's gets a warning.
FAR_ABOVE = 1.25


class Progress:
    """The planner callback behind ``bcaco plan``'s progress line on stderr: iteration, best so far,
    elapsed time and ETA, once a run has taken :data:`PROGRESS_AFTER_S`. On a terminal the line is
    redrawn in place (``\\r``) and ended by one newline; elsewhere (``BCACO_PROGRESS=1``) each update is
    a line of its own. It never stops the run (returns None).

    Within an iteration (a first iteration on a huge map takes many seconds) the line comes from the run's
    counters instead (:meth:`watch`: a daemon thread reads them every :data:`PROGRESS_EVERY_S`): the
    iteration, its ants walked so far, the walk steps and candidate rows of the run."""

    def __init__(
        self,
        stream: TextIO,
        total: int | None,
        after_s: float = PROGRESS_AFTER_S,
        every_s: float = PROGRESS_EVERY_S,
        tty: bool = True,
    ) -> None:
        self.stream, self.total, self.after_s, self.every_s, self.tty = stream, total, after_s, every_s, tty
        self.shown = 0  # updates written
        self._last = -math.inf  # the last update of the callback, on the run's clock
        self._wrote = -math.inf  # the last update of either, on time.perf_counter
        self._width = 0
        self._lock = threading.Lock()  # the callback and the watching thread both write
        self._done = threading.Event()
        self._thread: threading.Thread | None = None

    @classmethod
    def for_run(cls, args: argparse.Namespace, planner, params: dict[str, Any]) -> Progress | None:
        """The progress callback of this ``bcaco plan`` run, or None: with ``--quiet`` or
        ``BCACO_PROGRESS=0``, and when stderr is no terminal (unless ``BCACO_PROGRESS`` is ``1`` or
        ``every``). It watches the run's counters (those of ``args.stop_flag``, the run's
        :class:`~bcaco.planners.termination.StopFlag`) from the moment it is made."""
        mode = notes_mode(args.quiet)
        if mode is None:
            return None
        total = None
        if any(s.name == "iterations" for s in planner.Params.specs()):
            total = int(planner.Params.from_mapping(params).iterations)
        if mode == "every":
            progress = cls(sys.stderr, total, after_s=0.0, every_s=0.0, tty=sys.stderr.isatty())
        else:
            progress = cls(sys.stderr, total, tty=mode == "tty")
        flag = getattr(args, "stop_flag", None)
        if flag is not None:
            progress.watch(flag.counts, _after_s())
        return progress

    def __call__(self, info) -> None:
        t = float(info.elapsed_s)
        last = self.total is not None and info.iteration >= self.total
        if t < self.after_s or (t - self._last < self.every_s and not last):
            return None
        self._last = t
        self.write(self.line(info.iteration, info.best_length, t))
        return None

    def line(self, iteration: int, best: float, elapsed_s: float) -> str:
        of = f"/{self.total}" if self.total is not None else ""
        best_s = f"{best:.4f}" if math.isfinite(best) else "none yet"
        text = f"iteration {iteration}{of}  best {best_s}  elapsed {_clock(elapsed_s)}"
        if self.total is not None and iteration > 0:
            text += f"  ETA {_clock(elapsed_s / iteration * (self.total - iteration))}"
        return text

    def inner_line(self, counts, elapsed_s: float) -> str | None:
        """The line within an iteration from a run's counters (see
        :mod:`bcaco.planners.termination`), or None when they say nothing yet (a planner that counts
        nothing): ``iteration 0/100  ants 37/84  steps 1.2M  rows 52.1k  elapsed 0:03`` (iterations
        done, the ants of the one under way), ``setting up  elapsed 0:03`` before the first; a search's
        ``expanded 1.2M nodes  elapsed 0:03``."""
        k = int(counts[ITERATION])
        if k <= 0 and counts[EXPANDED]:  # a search, between two of its batches
            return f"expanded {_count(int(counts[EXPANDED]))} nodes  elapsed {_clock(elapsed_s)}"
        if k <= 0:
            return f"setting up  elapsed {_clock(elapsed_s)}" if counts[STAGE] == SETTING_UP else None
        of = f"/{self.total}" if self.total is not None else ""
        text = f"iteration {k - 1}{of}  ants {int(counts[ANTS])}/{int(counts[ANTS_TOTAL])}"
        text += f"  steps {_count(int(counts[STEPS]))}"
        if counts[ROWS]:
            text += f"  rows {_count(int(counts[ROWS]))}"
        return f"{text}  elapsed {_clock(elapsed_s)}"

    def watch(self, counts, after_s: float = PROGRESS_AFTER_S) -> None:
        """Show :meth:`inner_line` from a daemon thread every :data:`PROGRESS_EVERY_S` once ``after_s``
        have passed (from now: the run starts next) and no other update came for that long, until
        :meth:`close`."""
        t0 = time.perf_counter()
        every = max(self.every_s, PROGRESS_EVERY_S)

        def run() -> None:
            while not self._done.wait(every):
                now = time.perf_counter()
                if now - t0 < after_s or now - self._wrote < every:
                    continue
                text = self.inner_line(counts, now - t0)
                if text is not None:
                    self.write(text)

        self._thread = threading.Thread(target=run, name="bcaco-progress", daemon=True)
        self._thread.start()

    def write(self, text: str) -> None:
        with self._lock:
            if self._done.is_set() and threading.current_thread() is self._thread:
                return  # (closed while the line was made)
            if self.tty:
                pad = " " * max(self._width - len(text), 0)
                self.stream.write(f"\r{text}{pad}")
                self._width = len(text)
            else:
                self.stream.write(text + "\n")
            self.stream.flush()
            self.shown += 1
            self._wrote = time.perf_counter()

    def close(self) -> None:
        """Stop watching, and end the redrawn line with its one newline (nothing when no line was shown)."""
        self._done.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        with self._lock:
            if self.tty and self.shown:
                self.stream.write("\n")
                self.stream.flush()


def _after_s() -> float:
    """:data:`PROGRESS_AFTER_S`, or ``BCACO_PROGRESS_AFTER_S`` when it is a number of seconds."""
    try:
        return max(float(os.environ.get(PROGRESS_AFTER_ENV, "")), 0.0)
    except ValueError:
        return PROGRESS_AFTER_S


def _count(n: int) -> str:
    """``n`` in three significant figures: 37, 1.2k, 12.3M."""
    for size, unit in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if n >= size:
            return f"{n / size:.3g}{unit}"
    return str(n)


def _clock(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


def needs_kernels(problem, planner, params: dict[str, Any]) -> bool:
    """Whether solving ``problem`` will run ``planner``'s kernels: not for start = goal, a goal in another
    component, or a run its memory estimate refuses (:func:`bcaco.solve` answers those before any); in
    corner mode start = goal means the same point, and a planner without corner mode runs nothing."""
    same = problem.start_point == problem.goal_point if problem.corners else problem.start == problem.goal
    if same or problem.labels[problem.start] != problem.labels[problem.goal]:
        return False
    if problem.corners and not planner.corners:
        return False
    memory = planner(planner.Params.from_mapping(params)).estimate_memory(problem)
    return problem.memory_limit is None or memory <= problem.memory_limit


def reference_planner(planner, corners: bool = False) -> str | None:
    """The fast deterministic planner a stochastic ``planner``'s result is compared with: ``astar`` (the
    8-neighbour optimum: a lower bound of every 8-neighbour path) for 8-neighbour planners, ``theta-star``
    (any-angle, near the optimum) for the others; None for deterministic planners, and in corner mode
    (``corners``) when that planner has none."""
    if not planner.stochastic:
        return None
    name = "astar" if planner.moves == "8-neighbour" else "theta-star"
    if name not in PLANNERS or (corners and not PLANNERS[name].corners):
        return None
    return name


def warn_if_far_above(
    result, grid, reference: str, memory_limit: int | None, cost_weight: float = 0.0,
    time_limit: float | None = None, stop_flag=None,
) -> float | None:  # fmt: skip
    """Plan with ``reference`` (when its memory estimate fits ``memory_limit``, within ``time_limit``
    seconds and until ``stop_flag`` is set) and warn on stderr when ``result`` is more than
    :data:`FAR_ABOVE` × its length (its cost, with ``cost_weight``), naming the faster planner; returns
    the ratio (None when there is nothing to compare). The reference plans as ``result`` did: the same
    rule, node set (``vertices``) and end points (corner mode's points)."""
    if result.status is not Status.OK or not math.isfinite(result.length):
        return None
    corners = result.vertices == "corners"
    start, goal = (result.start_point, result.goal_point) if corners else (result.start, result.goal)
    t0 = time.perf_counter()
    try:
        ref = api.plan(
            grid, start, goal, planner=reference, collision=result.collision, memory_limit=memory_limit,
            cost_weight=cost_weight, time_limit=time_limit, stop_flag=stop_flag, vertices=result.vertices,
        )  # fmt: skip
    except (InputError, Interrupted):  # e.g. MemoryLimitError: the reference is not affordable here
        return None
    wall = time.perf_counter() - t0
    if ref.status is not Status.OK or ref.length <= 0:
        return None
    ratio = result.cost / ref.cost
    what = "costly" if cost_weight else "long"
    if ratio > FAR_ABOVE:
        print(
            f"warning: {result.planner}'s path ({result.cost:.4f}) is {ratio:.2f} x as {what} as "
            f"{reference}'s ({ref.cost:.4f}, found in {wall:.2f} s; {result.planner} took "
            f"{result.time_s:.2f} s): try --planner {reference}, or more iterations",
            file=sys.stderr,
        )
    return ratio
