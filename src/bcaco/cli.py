"""The ``bcaco`` command line (also ``python -m bcaco``).

Commands::

    bcaco plan MAP --start R,C --goal R,C [--planner NAME] [--seed N] [--collision strict|touch]
               [--param KEY=VALUE]... [--smooth lqs|bspline|none] [--x-safe X] [--trajectory CSV]
               [--json PATH|-] [--plot PATH] [--memory-limit MiB]
               [--cell-size M | --cells N] [--robot-radius M] [--unknown obstacle|free] [--threshold T|otsu]
               [--invert] [--resolution M] [--start-world X,Y] [--goal-world X,Y] [--poses YAML]
               [--scene-plot PNG]
    bcaco convert SOURCE [--cell-size M | --cells N] [--fraction F] [--robot-radius M] ... --out MAP.txt|.yaml
    bcaco planners [--json]
    bcaco smooth-figure [MAP] [--start R,C --goal R,C] [--planner NAME] [--x-safe X] [--out PNG]
    bcaco demo [--out DIR] [--seed N]

Exit codes (SPEC §5): 0 a path was found; 2 bad input (one line on stderr starting ``error:``);
3 no path exists (start and goal are not connected; the JSON is still written); 1 anything else,
including a stochastic planner that found no path in this run (``status`` ``failed``). Set
``BCACO_DEBUG=1`` to get a traceback for internal errors.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import traceback
from collections.abc import Sequence
from typing import NoReturn

from . import argtypes
from .errors import InputError

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_INPUT = 2
EXIT_NO_PATH = 3

#: ``--smooth`` methods (SPEC §3; ``bcaco.smooth``): none, the paper's LQ-S B-spline, the global B-spline.
SMOOTH_METHODS = ("none", "lqs", "bspline")
#: Longest path printed in full by the human summary (longer ones are elided in the middle).
SUMMARY_PATH_MAX = 40


class _UsageError(Exception):
    """An argparse usage error, turned into one ``error:`` line and exit code 2."""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one ``error: ...`` line (no usage block) and exit code 2."""

    def error(self, message: str) -> NoReturn:
        raise _UsageError(f"{message} (see '{self.prog} --help')")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


# --------------------------------------------------------------------------------------------------
# argument types
# --------------------------------------------------------------------------------------------------


parse_cell = argtypes.cell  # ``"R,C"`` → ``(R, C)`` for --start / --goal (also used by other commands)
_seed = argtypes.seed
_x_safe = argtypes.positive("grid units")
_mebibytes = argtypes.number(
    float, expected="a positive number of MiB or 'none'", low=0, low_open=True,
    words={"none": math.inf, "inf": math.inf, "unlimited": math.inf},
)  # fmt: skip


def parse_params(items: Sequence[str] | None) -> dict[str, str]:
    """``["K=V", ...]`` → ``{K: V}`` (strings; the planner's ``Params`` parses them). Keys may not repeat."""
    out: dict[str, str] = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(f"--param {item!r}: expected KEY=VALUE, e.g. --param iterations=100")
        if key in out:
            raise InputError(f"--param {key} given twice ({key}={out[key]} and {key}={value.strip()})")
        out[key] = value.strip()
    return out


# --------------------------------------------------------------------------------------------------
# parser
# --------------------------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="bcaco",
        description="Grid path planning with bi-directional collaborative ant colony optimisation (BC-ACO).",
        epilog="Exit codes: 0 path found, 1 other failure, 2 bad input, 3 no path exists.",
    )
    from . import __version__
    from .geometry.graph import DEFAULT_MEMORY_LIMIT
    from .planners.base import PLANNERS

    parser.add_argument("--version", action="version", version=f"bcaco {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser(
        "plan",
        help="plan a path on a map",
        description="Plan a path from --start to --goal on MAP and print a summary (or JSON).",
        epilog="Exit codes: 0 path found; 1 planner found none (status failed) or internal error; "
        "2 bad input; 3 no path exists (status no_path, JSON still written).",
    )
    p.add_argument(
        "map",
        metavar="MAP",
        help="map file (.txt rows of 0/1, .npy, MovingAI .map, ROS map_server .yaml, .png/.pgm/.bmp/.jpg "
        "image) or literature:NAME / ros:NAME for a bundled map (literature:g20_classic, ros:tb3_sandbox)",
    )
    from .maps import cli_convert  # real maps: --start-world/--goal-world, --robot-radius, ... (issue 6)

    cli_convert.add_start_goal(p, parse_cell)
    p.add_argument(
        "--planner",
        default="bc-aco",
        metavar="NAME",
        help=f"planner: {', '.join(PLANNERS) or 'none registered'} (default: bc-aco; see 'bcaco planners')",
    )
    p.add_argument(
        "--seed",
        type=_seed,
        default=None,
        metavar="N",
        help="random seed of stochastic planners (default: fresh, recorded in the result)",
    )
    p.add_argument(
        "--collision",
        choices=("strict", "touch"),
        default="strict",
        help="strict: segments may not touch obstacles, not even at a corner (default); "
        "touch: they may pass through the corner point between two diagonal obstacles",
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="planner parameter, repeatable (e.g. --param iterations=100)",
    )
    p.add_argument(
        "--smooth",
        choices=SMOOTH_METHODS,
        default="none",
        help="trajectory smoothing: lqs = the paper's LQ-S B-spline at each turning point "
        "(collision-checked), bspline = one global B-spline through all vertices (not repaired), "
        "none (default)",
    )
    p.add_argument(
        "--x-safe",
        type=_x_safe,
        default=0.5,
        metavar="X",
        help="safety distance X of LQ-S smoothing, grid units (default: 0.5, Table I)",
    )
    p.add_argument(
        "--trajectory",
        metavar="CSV",
        default=None,
        help="write the trajectory as CSV: x, y (grid units), heading_rad, curvature, and x_m, y_m, yaw_rad "
        "when the map has a resolution (without --smooth: the polyline through the cell centres)",
    )
    p.add_argument(
        "--json",
        metavar="PATH|-",
        default=None,
        help="write the result as JSON to PATH, or print only the JSON with '-'",
    )
    p.add_argument(
        "--plot", metavar="PATH", default=None, help="save a figure of the map and path (.png, .svg, ...)"
    )
    p.add_argument(
        "--prune",
        action="store_true",
        help="remove every path vertex whose neighbours see each other (never longer; off by default)",
    )
    p.add_argument(
        "--memory-limit",
        type=_mebibytes,
        default=None,
        metavar="MiB",
        help="largest memory a planner's data structures may use "
        f"(default: {DEFAULT_MEMORY_LIMIT / 2**20:g}; 'none' = no limit)",
    )
    cli_convert.add_plan_options(p)
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser(
        "planners",
        help="list planners and their parameters",
        description="List every registered planner with its parameters, defaults and ranges.",
    )
    p.add_argument("--json", action="store_true", help="print a machine-readable JSON list")
    p.set_defaults(func=cmd_planners)

    p = sub.add_parser(
        "demo",
        help="run BC-ACO on the classic 20x20 map and compare with the paper",
        description="Run BC-ACO on the bundled 20x20 literature map (literature:g20_classic), "
        "compare with the exact and 8-neighbour optima and the paper's Table II, and write a "
        "figure and the JSON result.",
    )
    p.add_argument("--out", default="out/demo", metavar="DIR", help="output directory (default: out/demo)")
    p.add_argument("--seed", type=_seed, default=0, metavar="N", help="seed of the BC-ACO run (default: 0)")
    p.add_argument("--planner", default="bc-aco", metavar="NAME", help=argparse.SUPPRESS)
    p.set_defaults(func=cmd_demo)

    from .bench import cli as bench_cli  # bcaco bench / bcaco report (issue 5)

    bench_cli.add_parser(sub)

    from .smoothing import cli as smoothing_cli  # bcaco smooth-figure (issue 4)

    smoothing_cli.add_parser(sub)

    cli_convert.add_parser(sub)  # bcaco convert (issue 6)
    return parser


# --------------------------------------------------------------------------------------------------
# commands
# --------------------------------------------------------------------------------------------------


def _fmt_cell(cell) -> str:
    return f"{cell[0]},{cell[1]}"


def _fmt_path(path) -> str:
    cells = [f"({_fmt_cell(c)})" for c in path]
    if len(cells) > SUMMARY_PATH_MAX:
        half = SUMMARY_PATH_MAX // 2
        cells = [*cells[:half], f"... {len(cells) - 2 * half} more (all in --json) ...", *cells[-half:]]
    return " ".join(cells)


def format_summary(
    result, grid, json_path: str | None = None, plot_path: str | None = None, smoothed=None
) -> str:
    """The human-readable summary printed by ``bcaco plan``."""
    from .planners.base import Status

    name = grid.name or "map"
    seed = f" (seed {result.seed})" if result.seed is not None else ""
    lines = [
        f"map               {name} {grid.height}x{grid.width}, collision={result.collision}, "
        f"start {_fmt_cell(result.start)}, goal {_fmt_cell(result.goal)}",
        f"planner           {result.planner}{seed}",
        f"status            {Status(result.status).value}",
    ]
    if result.status is Status.OK:
        length = f"{result.length:.4f}"
        if result.length_m is not None:
            length += f" ({result.length_m:.3f} m)"
        lines += [
            f"length            {length}",
            f"nodes             {result.nodes}",
            f"iterations        {result.iterations}",
            f"stable iteration  {result.stable_iteration}",
            f"time_s            {result.time_s:.4f} (stable after {result.time_to_stable_s:.4f})",
            f"path              {_fmt_path(result.path)}",
        ]
    elif result.status is Status.NO_PATH:
        lines.append(f"reason            {_reason(result.message, 'start and goal are not connected')}")
    else:
        lines += [
            f"reason            {_reason(result.message, 'this run found no path although one exists')}",
            f"iterations        {result.iterations}",
            f"time_s            {result.time_s:.4f}",
        ]
    if smoothed is not None:
        lines.append(f"smoothed          {smoothed.summary()}")
    if json_path:
        lines.append(f"json              {json_path}")
    if plot_path:
        lines.append(f"plot              {plot_path}")
    return "\n".join(lines)


def _reason(message: str, default: str) -> str:
    """A planner message without a leading ``no path:`` (the caller says that already)."""
    text = _one_line(message or "")
    if text.lower().startswith("no path:"):
        text = text[len("no path:") :].strip()
    return text or default


def _check_out_file(path: str, what: str) -> None:
    parent = os.path.dirname(path) or "."
    if not os.path.isdir(parent):
        raise InputError(f"{what} file {path}: directory {parent} does not exist")
    if os.path.isdir(path):
        raise InputError(f"{what} file {path} is a directory")


def cmd_plan(args: argparse.Namespace) -> int:
    from . import api
    from .geometry.graph import DEFAULT_MEMORY_LIMIT
    from .maps.cli_convert import plan_map, plan_outputs
    from .planners.base import Status, get_planner
    from .results import result_to_dict, write_json

    params = parse_params(args.param)
    cls = get_planner(args.planner)
    cls.Params.from_mapping(params)  # validate before loading anything (also rejects names like 'seed')
    if args.json and args.json != "-":
        _check_out_file(args.json, "JSON")
    if args.trajectory:
        _check_out_file(args.trajectory, "trajectory")
    plotting = None
    if args.plot:
        from . import plotting

        plotting.check_plot_path(args.plot)
    grid, scene = plan_map(args)  # load, fill (--cell-size), inflate (--robot-radius), --start-world
    if args.memory_limit is None:
        limit = DEFAULT_MEMORY_LIMIT
    elif math.isinf(args.memory_limit):
        limit = None
    else:
        limit = max(1, int(args.memory_limit * 2**20))
    result = api.plan(
        grid,
        args.start,
        args.goal,
        planner=args.planner,
        seed=args.seed,
        collision=args.collision,
        memory_limit=limit,
        prune=args.prune,
        **params,
    )
    traj = None  # the trajectory: smoothed, or (--trajectory without --smooth) the centres' polyline
    if result.status is Status.OK and (args.smooth != "none" or args.trajectory):
        from .smoothing import trajectory_for

        traj = trajectory_for(result, grid, args.smooth, args.x_safe)
    smoothed = traj if args.smooth != "none" else None
    data = result_to_dict(result, grid, smoothed=smoothed)
    if args.json:
        write_json(args.json, data)
    if args.trajectory:
        from .smoothing import write_trajectory_csv

        write_trajectory_csv(args.trajectory, traj, grid)  # header only when there is no path
    if plotting is not None:
        extra = {} if smoothed is None else {"smoothed": smoothed.points, "smoothed_label": smoothed.label}
        plotting.save_plot(args.plot, grid, result, **extra)
    real_map_lines = plan_outputs(args, scene, grid, result, smoothed)  # --poses, --scene-plot (issue 6)
    if args.json != "-":
        json_path = args.json if args.json else None
        print(format_summary(result, grid, json_path, args.plot, smoothed=smoothed))
        if real_map_lines:
            print("\n".join(real_map_lines))
    if result.status is Status.OK:
        return EXIT_OK
    if result.status is Status.NO_PATH:
        print(f"no path: {_reason(result.message, 'start and goal are not connected')}", file=sys.stderr)
        return EXIT_NO_PATH
    hint = (
        "more iterations (e.g. --param iterations=200)"
        if _has_param(cls, "iterations")
        else "other parameters"
    )
    seed = f" with seed {result.seed}" if result.seed is not None else ""
    print(
        f"error: {result.planner} found no path{seed} although one exists; try {hint} or another --seed",
        file=sys.stderr,
    )
    return EXIT_FAILED


def _has_param(cls, name: str) -> bool:
    return any(s.name == name for s in cls.Params.specs())


def planners_info() -> list[dict]:
    """Every registered planner as a JSON-ready dict (name, moves, stochastic, summary, parameters)."""
    from .planners.base import PLANNERS
    from .results import jsonable

    out = []
    for name, cls in PLANNERS.items():
        out.append(
            {
                "name": name,
                "moves": cls.moves,
                "stochastic": bool(cls.stochastic),
                "summary": cls.summary,
                "params": [jsonable(s.as_dict()) for s in cls.Params.specs()],
            }
        )
    return out


def format_planners(info: list[dict]) -> str:
    if not info:
        return "no planners registered"
    blocks = []
    for p in info:
        kind = "stochastic" if p["stochastic"] else "deterministic"
        lines = [f"{p['name']}  ({p['moves']}, {kind})"]
        if p["summary"]:
            lines.append(f"    {p['summary']}")
        if p["params"]:
            rows = [
                (s["name"], s["type"], _fmt_default(s["default"]), s["range"], s["help"]) for s in p["params"]
            ]
            widths = [max(len(r[i]) for r in rows) for i in range(4)]
            lines.append("    parameters:")
            for r in rows:
                cols = [r[i].ljust(widths[i]) for i in range(4)]
                lines.append(f"      {cols[0]}  {cols[1]}  default {cols[2]}  {cols[3]}  {r[4]}".rstrip())
        else:
            lines.append("    parameters: none")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


def _fmt_default(v) -> str:
    if v is None:
        return "none"
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def cmd_planners(args: argparse.Namespace) -> int:
    info = planners_info()
    if args.json:
        from .results import dumps

        print(dumps(info))
    else:
        print(format_planners(info))
    return EXIT_OK


def cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    summary = run_demo(args.out, seed=args.seed, planner=args.planner)
    return EXIT_OK if summary["ok"] else EXIT_FAILED


# --------------------------------------------------------------------------------------------------
# entry point
# --------------------------------------------------------------------------------------------------


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (the console script passes it to ``sys.exit``)."""
    parser = build_parser()
    try:
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help / --version
            return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_INPUT
        return int(args.func(args))
    except _UsageError as exc:
        print(f"error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_INPUT
    except InputError as exc:
        print(f"error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `bcaco planners | head`
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115  (silence the flush at exit)
        except OSError:
            pass
        return EXIT_FAILED
    except Exception as exc:  # noqa: BLE001  (the CLI's last line of defence)
        if os.environ.get("BCACO_DEBUG") == "1":
            traceback.print_exc()
        detail = _one_line(f"{type(exc).__name__}: {exc}")
        print(f"error: internal error: {detail} (set BCACO_DEBUG=1 for a traceback)", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
