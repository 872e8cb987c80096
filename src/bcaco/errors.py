"""Errors raised for bad input, and the interrupt that carries a run's best result.

Every problem with what a user gave us (a map file, a start cell, a parameter) raises
:class:`InputError` with one line that says what is wrong and where. The CLI turns it into
``error: <message>`` on stderr and exit code 2; Python callers can catch it (it is a
``ValueError``).
"""

from __future__ import annotations

from typing import Any


class InputError(ValueError):
    """Bad input: a one-line message naming the problem and where it is."""


class MemoryLimitError(InputError):
    """A data structure would need more memory than the configured limit.

    Raised *before* allocating, with the estimate in the message.
    """

    def __init__(self, what: str, estimate_bytes: int, limit_bytes: int, hint: str = "") -> None:
        self.what = what
        self.estimate_bytes = int(estimate_bytes)
        self.limit_bytes = int(limit_bytes)
        msg = (
            f"{what} would need about {format_bytes(estimate_bytes)}, above the memory limit of "
            f"{format_bytes(limit_bytes)}"
        )
        if hint:
            msg += f"; {hint}"
        super().__init__(msg)


class Interrupted(KeyboardInterrupt):
    """Ctrl-C (a KeyboardInterrupt) reached a planning run: the run stopped and built its answer from the
    best path found so far (``result.stats["stopped"] == "interrupt"``), which this carries on as
    :attr:`result`. It is a KeyboardInterrupt, so a loop of runs still stops; catch it to keep the result.
    """

    def __init__(self, result: Any) -> None:
        super().__init__("interrupted")
        #: The :class:`~bcaco.planners.result.PlanResult` of the interrupted run.
        self.result = result


def format_bytes(n: float) -> str:
    """Human-readable byte count: ``format_bytes(3 * 2**30) == '3.0 GiB'``."""
    n = float(n)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if abs(n) < 1024.0 or unit == "TiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024.0
    raise AssertionError("unreachable")
