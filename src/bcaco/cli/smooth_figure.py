"""``bcaco smooth-figure``: the Fig. 5 comparison from the command line.

::

    bcaco smooth-figure                                   # classic 20x20 map, (0,0) -> (19,19), touch, exact
    bcaco smooth-figure MAP --start R,C --goal R,C [--planner NAME] [--seed N] [--collision strict|touch]
                        [--param KEY=VALUE]... [--x-safe X] [--out fig5.png] [--json PATH|-]

Plans a path, smooths it with the global B-spline and with LQ-S (:mod:`bcaco.smoothing.compare`), prints
length, max deviation, max curvature and safety of both, and writes the figure
(:mod:`bcaco.viz.smoothing_figure`). Exit codes as ``bcaco plan``.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .. import api
from ..errors import InputError
from ..files import check_output_file
from ..maps.registry import load_map
from ..planners.result import Status
from ..results import write_json
from ..viz.plotting import check_plot_path
from .common import (
    EXIT_FAILED,
    EXIT_NO_PATH,
    EXIT_OK,
    cell,
    fmt_cell,
    parse_params,
    reason,
    seed,
    warm_kernels,
    x_safe,
)

#: Default map (the paper's 20x20 map; start 0,0, goal 19,19).
FIGURE_MAP = "literature:g20_classic"
FIGURE_START, FIGURE_GOAL = (0, 0), (19, 19)


def add_parser(subparsers) -> None:
    """Register ``bcaco smooth-figure`` on ``subparsers``."""
    p = subparsers.add_parser(
        "smooth-figure",
        help="Fig. 5: the original path, the global B-spline and the LQ-S B-spline on one map",
        description="Plan a path, smooth it with the global B-spline and with LQ-S (paper §IV), print "
        "their length, max deviation, max curvature and safety, and draw a figure like the paper's Fig. 5.",
    )
    p.add_argument(
        "map",
        metavar="MAP",
        nargs="?",
        default=FIGURE_MAP,
        help=f"map file or literature:NAME (default: {FIGURE_MAP}, from 0,0 to 19,19)",
    )
    p.add_argument("--start", type=cell, default=None, metavar="R,C", help="start cell row,col")
    p.add_argument("--goal", type=cell, default=None, metavar="R,C", help="goal cell row,col")
    p.add_argument("--planner", default="exact", metavar="NAME", help="planner (default: exact)")
    p.add_argument(
        "--seed", type=seed, default=0, metavar="N", help="seed of a stochastic planner (default: 0)"
    )
    p.add_argument(
        "--collision",
        choices=("strict", "touch"),
        default=None,
        help="collision rule (default: touch for literature: maps, the paper's setting; strict otherwise)",
    )
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE", help="planner parameter")
    p.add_argument(
        "--x-safe",
        type=x_safe,
        default=0.5,
        metavar="X",
        help="LQ-S safety distance, grid units (default: 0.5)",
    )
    p.add_argument("--out", default="fig5.png", metavar="PATH", help="figure file (default: fig5.png)")
    p.add_argument("--json", metavar="PATH|-", default=None, help="also write the comparison numbers as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``bcaco smooth-figure``: returns the exit code."""
    from ..smoothing.compare import compare, comparison_rows, format_comparison  # here: numba kernels
    from ..viz.smoothing_figure import save_figure  # and figures, for this command only (cold start)

    params: dict[str, Any] = parse_params(args.param)  # the planner's keyword parameters
    check_plot_path(args.out)
    if args.json and args.json != "-":
        check_output_file(args.json, "JSON")
    start, goal = args.start, args.goal
    if start is None and goal is None and args.map == FIGURE_MAP:
        start, goal = FIGURE_START, FIGURE_GOAL
    if start is None or goal is None:
        raise InputError(f"smooth-figure {args.map}: give both --start and --goal")
    collision = args.collision or ("touch" if args.map.startswith("literature:") else "strict")
    grid = load_map(args.map)
    warm_kernels([args.planner])  # says so on a cold numba cache
    result = api.plan(grid, start, goal, planner=args.planner, seed=args.seed, collision=collision, **params)
    if result.status is not Status.OK:
        print(f"no path: {reason(result.message, 'start and goal are not connected')}", file=sys.stderr)
        return EXIT_NO_PATH if result.status is Status.NO_PATH else EXIT_FAILED
    if len(result.path) < 2:
        raise InputError("smooth-figure: start equals goal, there is nothing to smooth")
    trajs = compare(result, grid, x_safe=args.x_safe)
    save_figure(args.out, grid, result, trajs)
    if args.json:
        data = {
            "map": grid.name or args.map,
            "planner": result.planner,
            "collision": collision,
            "start": list(start),
            "goal": list(goal),
            "x_safe": args.x_safe,
            "rows": comparison_rows(trajs),
        }
        write_json(args.json, data)
    if args.json != "-":
        print(
            f"{grid.name or args.map} {grid.size_text}, {result.planner}, collision={collision}, "
            f"{fmt_cell(start)} -> {fmt_cell(goal)}, {result.nodes} nodes, x_safe={args.x_safe:g}"
        )
        print(format_comparison(trajs))
        print(f"figure   {args.out}")
    return EXIT_OK
