"""What every ``bcaco`` subcommand shares: exit codes, the parser class, argument types, ``--param`` parsing,
the output-path check, the result formatting helpers and the real-map source options.

A bad value of an argument type becomes argparse's usage error, which :func:`bcaco.cli.main` turns into
one ``error:`` line and exit 2.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, NoReturn

from .. import _jit_cache
from ..errors import InputError
from ..geometry.base import DEFAULT_MEMORY_LIMIT
from ..maps.bag_source import is_bag
from ..maps.costs import DEFAULT_COST_WEIGHT
from ..maps.grid import GridMap
from ..maps.pipeline import Scene, prepare
from ..maps.registry import load_map
from ..planners.base import get_planner
from ..planners.params import parse_param_items

# exit codes (SPEC §5)
EXIT_OK = 0
EXIT_FAILED = 1
EXIT_INPUT = 2
EXIT_NO_PATH = 3
#: ``bcaco validate``: the path is invalid.
EXIT_INVALID = 4
#: The run was cut (time limit, callback, patience) before it found a path: one may exist.
EXIT_STOPPED = 5
EXIT_INTERRUPTED = 130


class UsageError(Exception):
    """An argparse usage error, turned into one ``error:`` line and exit code 2."""


_EXPECTED_ONE = re.compile(r"^argument (?:\S+/)?(?P<opt>--[\w-]+): expected one argument$")
_NEGATIVE = re.compile(r"^-\d")


class Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one ``error: ...`` line (no usage block) and exit code 2.

    An option whose value starts with ``-`` (a negative cell or coordinate, ``--start -1,0``) looks like
    another option to argparse; the error then says to write ``--start=-1,0``.
    """

    _argv: list[str] = []

    def parse_known_args(self, args=None, namespace=None):
        self._argv = list(sys.argv[1:] if args is None else args)
        return super().parse_known_args(args, namespace)

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{message}{self._negative_hint(message)} (see '{self.prog} --help')")

    def _negative_hint(self, message: str) -> str:
        m = _EXPECTED_ONE.match(message)
        if m is None:
            return ""
        opt, argv = m["opt"], self._argv
        for k, token in enumerate(argv[:-1]):
            if token == opt and _NEGATIVE.match(argv[k + 1]):
                return f"; a value starting with '-' needs '=': {opt}={argv[k + 1]}"
        return ""


def one_line(text: object) -> str:
    return " ".join(str(text).split())


#: The library's parameters that the command line spells as flags: a library error names the parameter
#: (``memory_limit=``), the command line's error line names its flag (``--memory-limit``).
FLAG_OF = {
    "memory_limit": "--memory-limit",
    "resolution": "--resolution",
    "cells": "--cells",
    "topic": "--topic",
}
_PARAMETER = re.compile(r"\b(" + "|".join(FLAG_OF) + r")=(?![\w.+-])")


def error_line(exc: BaseException) -> str:
    """The ``error:`` line of a library error as the command line prints it: one line, with the library
    parameters it names (``memory_limit=``) spelled as this command line's flags (:data:`FLAG_OF`)."""
    return _PARAMETER.sub(lambda m: FLAG_OF[m.group(1)], one_line(exc))


# --------------------------------------------------------------------------------------------------
# argument types
# --------------------------------------------------------------------------------------------------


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


def positive(what: str) -> Callable[[str], float]:
    """A positive finite number of ``what`` (e.g. ``"metres"``)."""
    return number(float, expected=f"a positive number of {what}", low=0, low_open=True)


def metres(what: str) -> Callable[[str], float]:
    """A positive length in metres for option ``what`` (``--resolution`` is metres per cell)."""
    return positive(f"metres ({what})" if what != "--resolution" else "metres per cell")


#: ``--start`` / ``--goal``: a cell ``ROW,COL``.
cell = pair(int, "a cell ROW,COL of two integers, e.g. 0,0")
#: ``--start-world`` / ``--goal-world``: a world point ``X,Y`` in metres.
world_point = pair(float, "a world point X,Y in metres, e.g. -2.0,0.5")
#: ``--start-point`` / ``--goal-point``: a point ``X,Y`` in grid units (x along columns, y down rows).
grid_point = pair(float, "a point X,Y in grid units (x along the columns, y down the rows), e.g. 3.5,2")
#: ``--seed``.
seed = number(int, expected="a non-negative integer", low=0)
#: Counts such as ``--runs`` or ``--cells``.
positive_int = number(int, expected="a positive integer", low=1)
#: ``--x-safe``: LQ-S safety distance in grid units.
x_safe = positive("grid units")
#: ``--memory-limit``: MiB, or no limit.
mebibytes = number(
    float, expected="a positive number of MiB or 'none'", low=0, low_open=True,
    words={"none": math.inf, "inf": math.inf, "unlimited": math.inf},
)  # fmt: skip
#: ``--time-limit``: seconds a run may take.
seconds = number(float, expected="a positive number of seconds", low=0, low_open=True)
#: ``--fraction`` of grid filling.
fraction = number(float, expected="a fraction in [0, 1)", low=0, high=1, high_open=True)
#: ``--threshold`` of images.
threshold = number(float, expected="a grey level 0..256 or 'otsu'", low=0, high=256, words={"otsu": "otsu"})
#: ``--cost-weight``: the weight ``w`` of the cell costs (a path costs ``∫ (1 + w·cost) ds``).
cost_weight = number(float, expected="a number >= 0", low=0)
#: ``--cost-scaling``: Nav2's cost_scaling_factor, 1/m.
cost_scaling = number(float, expected="a number >= 0 (1/m)", low=0)
#: ``--inscribed-radius``: metres, 0 allowed.
non_negative_metres = number(float, expected="a number of metres >= 0", low=0)


def parse_params(items: Sequence[str] | None) -> dict[str, str]:
    """``--param K=V ...`` → ``{K: V}`` (strings; the planner's ``Params`` parses them); a key may not
    repeat (:func:`bcaco.planners.params.parse_param_items`)."""
    return parse_param_items(items or (), where="--param", example="--param iterations=100")


# --------------------------------------------------------------------------------------------------
# output files and formatting
# --------------------------------------------------------------------------------------------------


#: ``BCACO_PROGRESS``: ``0`` hides the notes on stderr (progress lines, the compilation note), ``1`` shows
#: them also when stderr is no terminal (one line per update), ``every`` shows every iteration at once.
PROGRESS_ENV = "BCACO_PROGRESS"


def notes_mode(quiet: bool = False) -> str | None:
    """How to show notes on stderr: ``"tty"`` (redrawn in place), ``"lines"``, ``"every"`` (every
    iteration, as lines) or None (``quiet``, ``BCACO_PROGRESS=0``, or stderr is no terminal)."""
    mode = os.environ.get(PROGRESS_ENV, "").strip().lower()
    if quiet or mode == "0":
        return None
    if mode == "every":
        return "every"
    if sys.stderr.isatty():
        return "tty"
    return "lines" if mode == "1" else None


def warm_kernels(planners: Iterable[str], quiet: bool = False, corners: bool = False) -> list[str]:
    """Compile (or load) the kernels of ``planners`` before they run (``corners``: their corner-mode
    kernels, ``Planner.warmup_corners``). When bcaco's numba cache does not hold some of them yet
    (:func:`bcaco._jit_cache.is_warm`, recorded as ``NAME+corners`` for corner mode), say so on stderr
    first — "compiling bcaco's kernels once (about N s)…" — when notes are shown (:func:`notes_mode`);
    returns the planners that were cold."""

    def key(name: str) -> str:
        return f"{name}+corners" if corners else name

    cold = [n for n in dict.fromkeys(planners) if _jit_cache.is_warm(key(n)) is False]
    if cold and notes_mode(quiet) is not None:
        est = _jit_cache.compile_estimate([key(n) for n in cold])
        print(f"compiling bcaco's kernels once (about {est:.0f} s)…", file=sys.stderr, flush=True)
    for name in cold:
        t0 = time.perf_counter()
        cls = get_planner(name)
        if corners:
            cls.warmup_corners()
        else:
            cls.warmup()
        _jit_cache.mark_warm(key(name), time.perf_counter() - t0)
    return cold


def fmt_cell(cell) -> str:
    return f"{cell[0]},{cell[1]}"


def fmt_point(point) -> str:
    """A point ``(x, y)`` as ``(x, y)`` with a space after the comma (a cell is ``r,c``), each coordinate to 4
    decimals without trailing zeros (like the lengths; a point held to 2^-16 grid units, 79.7 as
    79.69999695, shows as 79.7)."""
    return f"({_decimals(point[0])}, {_decimals(point[1])})"


def _decimals(v: float) -> str:
    return f"{float(v):.4f}".rstrip("0").rstrip(".")


def reason(message: str, default: str) -> str:
    """A planner message without a leading ``no path:`` (the caller says that already)."""
    text = one_line(message or "")
    if text.lower().startswith("no path:"):
        text = text[len("no path:") :].strip()
    return text or default


# --------------------------------------------------------------------------------------------------
# real-map source options (``plan`` and ``convert``)
# --------------------------------------------------------------------------------------------------


def add_source_options(p: argparse.ArgumentParser) -> None:
    """Options that turn a source into a planning grid (shared by ``plan`` and ``convert``)."""
    g = p.add_argument_group("real maps (ROS map_server YAML, images)")
    g.add_argument(
        "--unknown",
        choices=("obstacle", "free"),
        default=None,
        help="ROS maps: unknown cells are obstacles (default) or free",
    )
    g.add_argument(
        "--threshold",
        type=threshold,
        default=None,
        metavar="T|otsu",
        help="images: a pixel with grey level < T (0..255) is an obstacle (default 128); 'otsu' picks T",
    )
    g.add_argument("--invert", action="store_true", default=False, help="images: light pixels are obstacles")
    g.add_argument(
        "--resolution",
        type=metres("--resolution"),
        default=None,
        metavar="METRES",
        help="metres per pixel of a source without one (images, grid files); origin (0, 0)",
    )
    size = g.add_mutually_exclusive_group()
    size.add_argument(
        "--cell-size",
        type=metres("--cell-size"),
        default=None,
        metavar="METRES",
        help="grid filling: planning cells of this size (a whole number of pixels); a cell is an obstacle "
        "if any obstacle pixel falls in it",
    )
    size.add_argument(
        "--cells",
        type=positive_int,
        default=None,
        metavar="N",
        help="grid filling: about N planning cells along the longer side",
    )
    g.add_argument(
        "--fraction",
        type=fraction,
        default=None,
        metavar="F",
        help="grid filling: a cell is an obstacle only if more than this share of its pixels are",
    )
    g.add_argument(
        "--robot-radius",
        type=metres("--robot-radius"),
        default=None,
        metavar="METRES",
        help="inflate obstacles by this radius (a disc, exact on the grid) before planning",
    )
    b = p.add_argument_group("ROS 2 bags (a rosbag2 directory, .mcap or .db3 as the map)")
    b.add_argument(
        "--topic",
        default=None,
        metavar="TOPIC",
        help="the OccupancyGrid topic to read (default: the bag's only OccupancyGrid topic)",
    )
    b.add_argument(
        "--bag-index",
        type=int,
        default=None,
        metavar="N",
        help="which message on the topic (0 = first, -1 = last; default the last)",
    )


def add_cost_source_options(p: argparse.ArgumentParser, inflation_only: bool = False) -> None:
    """The options that give a map cell costs: ``--costs`` (a ROS map's or bag's values) and
    Nav2-style inflation (``--inflation-radius``, ``--cost-scaling``, ``--inscribed-radius``)."""
    g = p.add_argument_group(
        "graded costs (a path then costs the integral of 1 + w*cost along it; w = --cost-weight)"
    )
    if not inflation_only:
        g.add_argument(
            "--costs",
            action="store_true",
            default=False,
            help="ROS maps and bags: read the free cells' values 1..99 (a Nav2 costmap's inflation, a "
            "scale-mode map) as costs value/100 instead of plain free",
        )
    g.add_argument(
        "--inflation-radius",
        type=non_negative_metres,
        default=None,
        metavar="METRES",
        help="give every free cell within this distance of an obstacle (centre to centre) Nav2's "
        "inflation cost exp(-F*(d - inscribed)), 1 within the inscribed radius; needs a resolution",
    )
    g.add_argument(
        "--cost-scaling",
        type=cost_scaling,
        default=None,
        metavar="F",
        help="Nav2's cost_scaling_factor F of the inflation, 1/m (default 10)",
    )
    g.add_argument(
        "--inscribed-radius",
        type=non_negative_metres,
        default=None,
        metavar="METRES",
        help="cells this close to an obstacle cost 1 (default: --robot-radius, else 0)",
    )


def add_cost_weight_option(p: argparse.ArgumentParser) -> None:
    """``--cost-weight W`` (``plan`` and ``bench``)."""
    p.add_argument(
        "--cost-weight",
        type=cost_weight,
        default=None,
        metavar="W",
        help="weight of the cell costs: planners minimise the integral of 1 + W*cost along the path "
        f"(default {DEFAULT_COST_WEIGHT:g} when the map has costs, else 0 = plain length)",
    )


def resolve_cost_weight(given: float | None, has_costs: bool, what: str = "the map") -> float:
    """The cost weight of a run: ``given``, or :data:`DEFAULT_COST_WEIGHT` when the map has costs (0 when
    it has none); ``--cost-weight W > 0`` without costs is an :class:`InputError`."""
    if given is None:
        return DEFAULT_COST_WEIGHT if has_costs else 0.0
    if given > 0 and not has_costs:
        raise InputError(
            f"--cost-weight {given:g}: {what} has no costs; give them with --inflation-radius (or --costs "
            "for a ROS map or bag with cost values)"
        )
    return float(given)


def memory_limit_bytes(mebibytes: float | None) -> int | None:
    """``--memory-limit`` (MiB, ``inf`` = none, unset = the default) as the bytes the library takes."""
    if mebibytes is None:
        return DEFAULT_MEMORY_LIMIT
    if math.isinf(mebibytes):
        return None
    return max(1, int(mebibytes * 2**20))


def prepare_from_args(
    args: argparse.Namespace, source: str, memory_limit: int | None = DEFAULT_MEMORY_LIMIT
) -> Scene:
    """:func:`bcaco.maps.pipeline.prepare` of ``source`` with the options of :func:`add_source_options`.

    A ROS 2 bag is read first (``--topic``, ``--bag-index``, ``--unknown``), then filled and inflated.
    ``memory_limit`` bounds what loading an image may take (bytes; ``None`` = no limit).
    """
    unknown = args.unknown
    costs = bool(getattr(args, "costs", False))
    map_source: str | GridMap = source
    if is_bag(source):
        index = -1 if args.bag_index is None else args.bag_index
        grid = load_map(source, topic=args.topic, bag_index=index, unknown=unknown or "obstacle", costs=costs)
        map_source, unknown = grid, None
    elif args.topic is not None or args.bag_index is not None:
        raise InputError(
            f"{source}: --topic and --bag-index apply to ROS 2 bags (a directory, .mcap or .db3)"
        )
    return prepare(
        map_source,
        cell_size=args.cell_size,
        cells=args.cells,
        fraction=args.fraction,
        robot_radius=args.robot_radius,
        unknown=unknown,
        threshold=args.threshold,
        invert=args.invert,
        resolution=args.resolution,
        memory_limit=memory_limit,
        costs=costs,
        inflation_radius=getattr(args, "inflation_radius", None),
        cost_scaling=getattr(args, "cost_scaling", None),
        inscribed_radius=getattr(args, "inscribed_radius", None),
    )
