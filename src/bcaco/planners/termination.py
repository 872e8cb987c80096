"""When a run stops: one termination condition per run, after OMPL's ``PlannerTerminationCondition``.

:func:`bcaco.solve` makes a :class:`Termination` for every run from four sources and hands it to the
planner (``Planner.solve(problem, rng, stop, run)``):

* the problem's ``time_limit`` (seconds from the start of the run) → reason ``"time_limit"``;
* the caller's ``callback``, called after every iteration, returning True → ``"callback"``;
* the planner's ``patience`` N: the best length has not improved for N iterations in a row (an
  improvement is a drop by more than a relative :data:`~.result.STABLE_RTOL`, as for the stable
  iteration of SPEC §4) → ``"patience"``;
* an interrupt → ``"interrupt"``: a :class:`StopFlag` set by a signal handler or another thread (the
  ``stop_flag`` of :func:`bcaco.solve`; ``bcaco plan`` sets one on Ctrl-C), or a KeyboardInterrupt that
  reached the run (Ctrl-C under Python's own handler).

The planner looks at it where it loops: :meth:`Termination.check` between batches of work in Python,
:meth:`Termination.end_iteration` after each iteration, and inside its numba kernels through
:meth:`Termination.kernel`, a :class:`KernelStop` they poll every :data:`POLL_WORK` units of work (a
candidate scanned, a node expanded) — between ant walks and inside long ones, so a cut run stops within
milliseconds of its limit on any map. The first reason that fires is kept (:attr:`Termination.reason`,
``stats["stopped"]`` of the result); a run that finishes has none. The best path found so far is the
answer of a cut run, whatever cut it. A KeyboardInterrupt taken this way is not lost: :func:`bcaco.solve`
raises :class:`~bcaco.errors.Interrupted` (a KeyboardInterrupt) carrying that result.

Nothing here is module-level state: every run has its own condition, and a flag is the caller's.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from .result import STABLE_RTOL, IterationInfo

if TYPE_CHECKING:
    from ..maps.grid import Cell
    from .result import Callback

#: Why a run was cut: the code a kernel writes, and the name in ``stats["stopped"]`` (code 0: not cut).
TIME_LIMIT, CALLBACK, INTERRUPT, PATIENCE = 1, 2, 3, 4
REASONS = {TIME_LIMIT: "time_limit", CALLBACK: "callback", INTERRUPT: "interrupt", PATIENCE: "patience"}
#: Units of kernel work (candidates scanned, nodes expanded, cells traversed) between two polls of the
#: clock, the flag and Python's pending signals: ~0.1-1 ms of work, a poll costs well under a microsecond.
POLL_WORK = 2**16

#: What a run has done so far, as its kernels count it in :attr:`Termination.counts` (int64 each) for a
#: progress display to read from another thread while they run: the set-up stage (:data:`SETTING_UP`
#: until the first iteration starts, then :data:`WALKING`), the iteration under way (1-based; 0 before
#: the first), its ants walked and its ants in all, walk steps taken and candidate rows built in the run;
#: a search's nodes expanded so far (set between its batches, :class:`~.search.Batches`). They follow
#: the stop request in the flag array the kernels already hold (:attr:`KernelStop.flag`), entry
#: ``AT + X`` for counter ``X``, so that counting adds no field to :class:`KernelStop`.
STAGE, ITERATION, ANTS, ANTS_TOTAL, STEPS, ROWS, EXPANDED = range(7)
COUNTS = 7
AT = 1
SETTING_UP, WALKING = 1, 2

#: Whether kernels read ``CLOCK_MONOTONIC`` directly (:mod:`._native`; POSIX), else ``time.perf_counter``.
NATIVE_CLOCK = hasattr(time, "clock_gettime") and hasattr(time, "CLOCK_MONOTONIC")
CLOCK_ID = int(getattr(time, "CLOCK_MONOTONIC", 1))


def kernel_time(perf_t: float) -> float:
    """The kernels' clock (:func:`._native.monotonic`) at the moment ``time.perf_counter()`` read
    ``perf_t`` (on Linux the two are one clock; elsewhere this converts)."""
    if not NATIVE_CLOCK:
        return perf_t
    return perf_t + (time.clock_gettime(CLOCK_ID) - time.perf_counter())


#: A new condition's :attr:`Termination.state`: no reason, no KeyboardInterrupt, a full poll's work left.
_STATE = np.array([0, 0, POLL_WORK], dtype=np.int64)
_STATE.setflags(write=False)


class Clock:
    """Elapsed time since construction (``time.perf_counter``)."""

    __slots__ = ("t0",)

    def __init__(self) -> None:
        self.t0 = time.perf_counter()

    def __call__(self) -> float:
        return time.perf_counter() - self.t0


class StopFlag:
    """A request to stop, for a signal handler or another thread to set and a running planner to see at
    its next poll (its kernels read the first int64 of :attr:`array`). Pass it as ``stop_flag`` to
    :func:`bcaco.plan`; a run that sees it set stops with ``stats["stopped"] = "interrupt"`` and returns
    its best path so far. One flag may serve several runs (clear it between them).

    :attr:`counts` (the rest of :attr:`array`) are the progress counters of the run that has the flag
    (:attr:`Termination.counts`, zeroed when the run starts), so that whoever holds the flag can watch a
    run from another thread."""

    __slots__ = ("array", "counts")

    def __init__(self) -> None:
        self.array = np.zeros(AT + COUNTS, dtype=np.int64)
        self.counts = self.array[AT:]

    def set(self) -> None:
        self.array[0] = 1

    def clear(self) -> None:
        self.array[0] = 0

    def is_set(self) -> bool:
        return bool(self.array[0])


class KernelStop(NamedTuple):
    """A :class:`Termination` as numba kernels read it (:func:`._native.poll`, :func:`._native.spent`)."""

    #: The run clock's origin on the kernels' clock (:func:`kernel_time`), and the time limit (inf: none).
    t0: float
    limit: float
    #: int64[AT + COUNTS]: the :class:`StopFlag`'s value (a private zero without one), then the run's
    #: progress counters, which the kernels bump where they are (an ant walked, a step, a row built:
    #: ``flag[AT + STEPS] += 1``) for a display to read.
    flag: np.ndarray
    #: int64[3], the condition's own state, shared with :class:`Termination`: the reason code (0: none
    #: yet), 1 when a kernel took a KeyboardInterrupt (Python's pending signal handler raised), and the
    #: work left until the next poll.
    state: np.ndarray
    #: Iterations without improvement that stop an iteration kernel (0: the caller checks, or none).
    patience: int


class Termination:
    """One run's stopping rule (see the module docstring): ``time_limit`` (s), ``callback``,
    ``patience`` (iterations) and ``flag``, all optional; ``clock`` is the run's clock (default: now)."""

    __slots__ = (
        "clock", "time_limit", "callback", "patience", "flag", "where", "_ref", "_quiet", "_state", "_array",
        "_counts",
    )  # fmt: skip

    def __init__(
        self,
        time_limit: float | None = None,
        callback: Callback | None = None,
        patience: int | None = None,
        flag: StopFlag | None = None,
        clock: Clock | None = None,
    ) -> None:
        self.clock = clock if clock is not None else Clock()
        self.time_limit = time_limit
        self.callback = callback
        self.patience = patience
        self.flag = flag
        self._state: np.ndarray | None = None  # (made on first use: :attr:`state`)
        #: The kernels' flag array: the StopFlag's, else a private zero made on first use (:meth:`kernel`,
        #: :attr:`counts`: a search that ends in its first batch needs neither); its counters follow.
        self._array = flag.array if flag is not None else None
        self._counts = flag.counts if flag is not None else None
        if flag is not None:
            flag.counts[:] = 0  # (the run starts)
        #: Where the run was cut, for messages (e.g. "after 1200 expansions"); set by the planner.
        self.where = ""
        self._ref = math.inf  # the best length at the last improvement
        self._quiet = 0  # iterations since then

    @property
    def counts(self) -> np.ndarray:
        """What the run has done so far (:data:`STAGE`, :data:`ITERATION`, ...): the flag's counters, so
        that its holder can watch them, else the run's own; zero when the run starts."""
        if self._counts is None:
            self._counts = self._flags()[AT:]
        return self._counts

    def _flags(self) -> np.ndarray:
        if self._array is None:
            self._array = np.zeros(AT + COUNTS, dtype=np.int64)
        return self._array

    @property
    def state(self) -> np.ndarray:
        """int64[3], the condition's own state, shared with its :class:`KernelStop`: the reason code (0:
        none yet), 1 when a kernel took a KeyboardInterrupt, the work left until the next poll (made on
        first use: a search that ends in its first batch never needs it)."""
        if self._state is None:
            self._state = _STATE.copy()
        return self._state

    @property
    def reason(self) -> str | None:
        """Why the run was cut (``"time_limit"``, ``"callback"``, ``"interrupt"``, ``"patience"``), or
        None while it runs on / when it finished."""
        return None if self._state is None else REASONS.get(int(self._state[0]))

    @property
    def raised(self) -> bool:
        """True when the interrupt came as a KeyboardInterrupt that the run took (see :meth:`catching`
        and :func:`._native.poll`): :func:`bcaco.solve` raises it again, with the result."""
        return self._state is not None and bool(self._state[1])

    def stop(self, code: int, where: str = "") -> bool:
        """Cut the run for reason ``code`` (the first reason given is kept); returns True."""
        if not self.state[0]:
            self.state[0] = code
            if where:
                self.where = where
        return True

    def check(self, where: Callable[[], str] | None = None) -> bool:
        """True when the run must stop now: already cut, the flag is set or the time limit has passed
        (``where()`` says where, for the message)."""
        if self._state is not None and self._state[0]:
            return True
        code = 0
        if self.flag is not None and self.flag.array[0]:
            code = INTERRUPT
        elif self.time_limit is not None and self.clock() >= self.time_limit:
            code = TIME_LIMIT
        if code:
            return self.stop(code, where() if where is not None else "")
        return False

    def improved(self, best_length: float) -> bool:
        """Count one iteration for ``patience`` (see the module docstring); True when it improved."""
        if best_length < self._ref * (1.0 - STABLE_RTOL):
            self._ref = best_length
            self._quiet = 0
            return True
        self._quiet += 1
        return False

    def end_iteration(
        self, iteration: int, best_length: float, cells: Callable[[], tuple[Cell, ...] | None] = lambda: None
    ) -> bool:
        """After iteration ``iteration`` (1-based) with the best length so far: call the callback (with
        the best path, ``cells()``), count patience, check the flag and the clock. True: stop the run."""
        self.improved(best_length)
        if self.notify(iteration, best_length, cells):
            return self.stop(CALLBACK, f"after {iteration} iterations")
        if self.patience is not None and self._quiet >= self.patience:
            return self.stop(PATIENCE, f"after {iteration} iterations")
        return self.check(lambda: f"after {iteration} iterations")

    def notify(
        self, iteration: int, best_length: float, cells: Callable[[], tuple[Cell, ...] | None] = lambda: None
    ) -> bool:
        """Call the callback (if any) with iteration ``iteration``'s :class:`~.result.IterationInfo`;
        returns what it asked: True to stop."""
        if self.callback is None:
            return False
        return bool(self.callback(IterationInfo(iteration, best_length, self.clock(), cells())))

    @contextmanager
    def catching(self) -> Iterator[None]:
        """Run a planner's loop, turning a KeyboardInterrupt that reaches it into the reason
        ``"interrupt"`` (:attr:`raised`), so that the planner still returns its best path so far."""
        try:
            yield
        except KeyboardInterrupt:
            self.interrupted()

    def interrupted(self) -> None:
        """Take a KeyboardInterrupt that reached the run: the reason ``"interrupt"``, :attr:`raised`."""
        self.state[1] = 1
        self.stop(INTERRUPT)

    def kernel(self, patience: bool = False) -> KernelStop:
        """The condition for numba kernels; with ``patience`` the iteration kernel counts it (a caller that
        calls :meth:`end_iteration` itself leaves it False)."""
        limit = math.inf if self.time_limit is None else float(self.time_limit)
        count = int(self.patience or 0) if patience else 0
        return KernelStop(kernel_time(self.clock.t0), limit, self._flags(), self.state, count)

    def stats(self) -> dict[str, Any]:
        """What the result records: ``{"stopped": reason}`` when the run was cut, else nothing."""
        reason = self.reason
        return {"stopped": reason} if reason else {}
