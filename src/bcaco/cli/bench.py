"""``bcaco bench``: the command-line side of :mod:`bcaco.bench` (``bcaco report`` is :mod:`.report`).

::

    bcaco bench SUITE|SCEN|MAP... [--per-bucket K] [--runs N] [--planners SPEC ...] [--db results.sqlite]
                [--jobs N] [--scheduler ADDRESS] [--start R,C --goal R,C] [--collision strict|touch|gppc]
                [--vertices centres|corners] [--param KEY=VALUE]... [--chunk N] [--trace-memory] [--quiet]
                [--time-limit S] [--cost-weight W] [--inflation-radius M [--cost-scaling F]
                [--inscribed-radius M]]

``--vertices corners`` plans every selected problem in corner mode: a ``.scen``'s ``(x, y)`` are lattice
points (the GPPC convention), cells mean their centres, the default rule is ``gppc`` (``touch`` for
literature maps), only the planners with corner mode run, and each planner is scored against "exact" in
corner mode (the Euclidean optimum). ``--runs`` defaults to the selected suites' own count (50; the
``anyangle`` suite 1).

Bad input raises :class:`~bcaco.errors.InputError` (the main CLI turns it into one ``error:`` line and exit
code 2). An interrupted bench exits with 130 after storing what it finished.
"""

from __future__ import annotations

import argparse
import shlex
import sys

from ..bench.runner import DEFAULT_CHUNK
from ..bench.runner import run_bench as bench
from ..bench.selection import select
from ..bench.suites import DEFAULT_RUNS, SUITES, Config
from ..errors import InputError
from ..geometry.base import VERTICES
from ..maps.costs import NAV2_COST_SCALING_FACTOR
from .common import (
    EXIT_INTERRUPTED,
    EXIT_OK,
    add_cost_source_options,
    add_cost_weight_option,
    cell,
    one_line,
    parse_params,
    positive_int,
    seconds,
    warm_kernels,
)


def add_parser(subparsers) -> None:
    """Register ``bcaco bench`` on ``subparsers``."""
    p = subparsers.add_parser(
        "bench",
        help="run benchmark suites or maps and store every run in SQLite",
        description="Run every (map, planner config) of the named suites and/or map files for seeds "
        "0..runs-1 and store each run in a SQLite database. Runs already stored are skipped, so an "
        "interrupted bench resumes when the same command is run again.",
        epilog=f"Suites: {', '.join(SUITES)}. Planner specs: NAME[:KEY=VALUE...], e.g. bc-aco:boost=index "
        "tdi-msaco:step=2. Exit codes: 0 done, 2 bad input, 130 interrupted (finished runs are kept).",
    )
    p.add_argument(
        "items",
        nargs="+",
        metavar="SUITE|MAP",
        help=f"a suite ({', '.join(SUITES)}), a MovingAI .scen file (or a folder of them), a map file, a "
        "folder of map files, or literature:NAME",
    )
    p.add_argument(
        "--per-bucket",
        type=positive_int,
        default=None,
        metavar="K",
        help="for .scen files: K queries per bucket (a seeded choice, the same every time); default: all",
    )
    p.add_argument(
        "--runs",
        type=positive_int,
        default=None,
        help=f"seeded runs per pair (default {DEFAULT_RUNS}, or the suite's own: anyangle 1)",
    )
    p.add_argument(
        "--planners",
        nargs="+",
        action="extend",
        default=None,
        metavar="SPEC",
        help="planner configs to run instead of the suite's (comma- or space-separated NAME[:KEY=VALUE...]; "
        "default for maps: the paper suite's planners)",
    )
    p.add_argument(
        "--db", default="results.sqlite", metavar="PATH", help="results database (default results.sqlite)"
    )
    p.add_argument(
        "--jobs", type=positive_int, default=1, metavar="N", help="local worker processes (default 1)"
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on a Dask distributed cluster, e.g. tcp://host:8786",
    )
    p.add_argument("--start", type=cell, default=None, metavar="R,C", help="start cell of map files")
    p.add_argument("--goal", type=cell, default=None, metavar="R,C", help="goal cell of map files")
    p.add_argument(
        "--collision",
        choices=("strict", "touch", "gppc"),
        default=None,
        help="collision rule (default: the suite's; strict for map files, touch for literature maps; in "
        "corner mode gppc, touch for literature maps); gppc is corner mode's only",
    )
    p.add_argument(
        "--vertices",
        choices=VERTICES,
        default=None,
        help="node set: centres (paths join cell centres) or corners (polylines through the cells' corners; "
        "a .scen's x,y are lattice points, the GPPC convention); default: the suite's, centres for maps",
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="parameter for every config whose planner has it (e.g. --param iterations=20)",
    )
    p.add_argument("--chunk", type=positive_int, default=DEFAULT_CHUNK, metavar="N", help=argparse.SUPPRESS)
    p.add_argument(
        "--trace-memory",
        action="store_true",
        help="also record each run's tracemalloc peak (slower; timings are then not comparable)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--time-limit",
        type=seconds,
        default=None,
        metavar="S",
        help="stop each run after S seconds, keeping its best path so far (recorded per run; runs already "
        "stored are kept whatever their limit)",
    )
    add_cost_weight_option(p)
    add_cost_source_options(p, inflation_only=True)
    p.set_defaults(func=run)


def parse_planner_specs(items):
    """``["aco,iaco", "bc-aco:boost=index"]`` → configs (commas and repeated values both separate)."""
    if not items:
        return None
    specs = [s for item in items for s in item.split(",") if s.strip()]
    return [Config.parse(s) for s in specs]


def run(args: argparse.Namespace) -> int:
    """``bcaco bench``: returns the exit code (0, or 130 when interrupted)."""
    if (args.start is None) != (args.goal is None):
        raise InputError("give both --start and --goal, or neither (default: the corner free cells)")
    overrides = parse_params(args.param)
    inflation = None
    if args.inflation_radius is not None:
        scaling = NAV2_COST_SCALING_FACTOR if args.cost_scaling is None else args.cost_scaling
        inflation = (args.inscribed_radius or 0.0, args.inflation_radius, scaling)
    elif args.cost_scaling is not None or args.inscribed_radius is not None:
        raise InputError(
            "--cost-scaling and --inscribed-radius shape inflation costs: give --inflation-radius"
        )
    selection = select(
        args.items,
        planners=parse_planner_specs(args.planners),
        start=args.start,
        goal=args.goal,
        collision=args.collision,
        overrides=overrides,
        per_bucket=args.per_bucket,
        cost_weight=args.cost_weight,
        inflation=inflation,
        vertices=args.vertices,
    )
    for path, why in selection.skipped:  # a map that does not fit is left out, not the whole bench
        print(f"warning: skipping {path}: {one_line(why)}", file=sys.stderr)
    names = {k.planner for _, k in selection.pairs}
    warm_kernels([*sorted(names), "exact"], quiet=args.quiet)  # "exact": each map's reference length
    command = "bcaco bench " + " ".join(shlex.quote(a) for a in (getattr(args, "argv", None) or args.items))
    summary = bench(
        selection,
        args.db,
        runs=args.runs or selection.runs,
        jobs=args.jobs,
        scheduler=args.scheduler,
        chunk=args.chunk,
        trace_memory=args.trace_memory,
        progress=not args.quiet,
        command=command,
        time_limit=args.time_limit,
    )
    if summary.interrupted:
        print(
            f"interrupted: {summary.new} new runs stored in {args.db} ({summary.accounted} of "
            f"{summary.total}); run the same command again to resume",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    n_out = len(selection.skipped)
    left_out = f"; {n_out} map{'s' if n_out != 1 else ''} left out (see the warnings)" if n_out else ""
    print(
        f"{args.db}: {summary.new} new runs, {summary.skipped} already stored, {summary.others} taken by "
        f"other benches, {summary.total} in the selection ({summary.computed} computed here, "
        f"{summary.elapsed_s:.1f} s, {summary.executor}){left_out}"
    )
    return EXIT_OK
