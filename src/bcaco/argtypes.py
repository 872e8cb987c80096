"""argparse value types shared by every ``bcaco`` subcommand: numbers with a range, and pairs.

A bad value becomes argparse's usage error, which the CLI turns into one ``error:`` line and exit 2.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Mapping
from typing import Any


def number(
    kind: type = float,
    *,
    expected: str,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    words: Mapping[str, Any] | None = None,
) -> Callable[[str], Any]:
    """An argparse ``type=``: parse ``kind`` (``int`` or ``float``) within ``[low, high]`` (open ends by
    flag); ``words`` maps special spellings (e.g. ``"none"``) to values. Refusals say
    ``expected <expected>, got '<text>'``."""

    def parse(text: str) -> Any:
        t = text.strip()
        if words and t.lower() in words:
            return words[t.lower()]
        try:
            v = kind(t)
        except ValueError:
            v = None
        ok = v is not None and math.isfinite(v)
        if ok and low is not None:
            ok = v > low or (v == low and not low_open)
        if ok and high is not None:
            ok = v < high or (v == high and not high_open)
        if not ok:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
        return v

    parse.__name__ = f"{kind.__name__} ({expected})"
    return parse


def pair(kind: type, expected: str) -> Callable[[str], tuple]:
    """An argparse ``type=`` for ``"A,B"`` (brackets allowed): two finite ``kind`` values."""

    def parse(text: str) -> tuple:
        parts = [p.strip() for p in text.strip().strip("()[]").split(",")]
        try:
            if len(parts) != 2:
                raise ValueError
            values = tuple(kind(p) for p in parts)
            if not all(math.isfinite(v) for v in values):
                raise ValueError
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {expected}; got {text!r}") from None
        return values

    parse.__name__ = f"pair ({expected})"
    return parse


#: ``--start`` / ``--goal``: a cell ``ROW,COL``.
cell = pair(int, "a cell ROW,COL of two integers, e.g. 0,0")
#: ``--start-world`` / ``--goal-world``: a world point ``X,Y`` in metres.
world_point = pair(float, "a world point X,Y in metres, e.g. -2.0,0.5")
#: ``--seed``.
seed = number(int, expected="a non-negative integer", low=0)
#: Counts such as ``--runs`` or ``--cells``.
positive_int = number(int, expected="a positive integer", low=1)


def positive(what: str) -> Callable[[str], float]:
    """A positive finite number of ``what`` (e.g. ``"metres"``)."""
    return number(float, expected=f"a positive number of {what}", low=0, low_open=True)
