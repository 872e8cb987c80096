"""``bcaco plan``: plan a path on a map, print a summary (or JSON), write the optional outputs.

::

    bcaco plan MAP (--start R,C | --start-point X,Y | --start-world X,Y)
               (--goal R,C | --goal-point X,Y | --goal-world X,Y) [--planner NAME] [--seed N]
               [--vertices centres|corners] [--collision strict|touch|gppc]
               [--param KEY=VALUE]... [--smooth lqs|bspline|none] [--x-safe X] [--trajectory CSV]
               [--json PATH|-] [--plot PATH] [--prune] [--memory-limit MiB] [--animate PATH] [--time-limit S]
               [--cell-size M | --cells N] [--robot-radius M] [--unknown obstacle|free] [--threshold T|otsu]
               [--invert] [--resolution M] [--poses YAML] [--path-bag OUT] [--scene-plot PNG]
               [--cost-weight W] [--costs] [--inflation-radius M] [--cost-scaling F] [--inscribed-radius M]

Corner mode: ``--vertices corners`` plans polylines of real points through the cells' corners
(:func:`bcaco.plan` with ``vertices="corners"``) under ``--collision gppc`` (the GPPC any-angle rule, the
default there) or ``touch`` (``strict`` does not apply there, and ``gppc`` only there: the library says so
in one line). The start and goal are then points: ``--start-point X,Y`` in grid units (x along the columns,
y down the rows; cell ``(r, c)`` is the square ``[c, c+1] × [r, r+1]``), a cell ``--start R,C`` meaning its
centre, or ``--start-world X,Y`` in metres, converted to a point without snapping to a cell. In centre mode
(the default) a ``--start-point`` must be a cell's centre. Every output then takes the path's points: the
summary, ``--json`` (``points``), ``--plot``, ``--smooth`` (checked under the map's rule by the exact test),
``--trajectory``, ``--poses``, ``--path-bag``, ``--scene-plot``, ``--prune`` and ``--animate`` (walks and
paths as polylines of points, snapshots and a search's expansions as dots at the graph's points). A value
starting with ``-`` needs ``=``: ``--start-point=-0.5,2`` is no point of a map, but ``--start-world=-2,-0.5``
is.

Graded costs: ``--costs`` (a ROS map's or bag's values 1..99) and ``--inflation-radius``
(Nav2-style inflation) give the planning grid cell costs; the planner then minimises the integral of
``1 + W·cost`` along the path (``--cost-weight W``, default :data:`~.common.DEFAULT_COST_WEIGHT` when the
map has costs), and ``--plot`` / ``--scene-plot`` draw the costs as a heat map under the path.

Real maps: :func:`plan_map` loads the map with the source options (grid filling, inflation) and resolves
``--start-world``/``--goal-world``; :func:`plan_outputs` writes ``--poses``, ``--path-bag`` and
``--scene-plot``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from .. import api
from ..errors import InputError, Interrupted
from ..files import check_output_file, check_output_folder
from ..geometry.base import DEFAULT_MEMORY_LIMIT
from ..geometry.points import Point
from ..maps.pipeline import check_endpoint, world_to_cell, world_to_point
from ..planners.base import PLANNERS, get_planner
from ..planners.result import Status, stop_cause
from ..results import result_to_dict, write_json
from .common import (
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_NO_PATH,
    EXIT_OK,
    EXIT_STOPPED,
    add_cost_source_options,
    add_cost_weight_option,
    add_source_options,
    cell,
    fmt_cell,
    fmt_point,
    grid_point,
    mebibytes,
    memory_limit_bytes,
    parse_params,
    prepare_from_args,
    reason,
    resolve_cost_weight,
    seconds,
    seed,
    warm_kernels,
    world_point,
    x_safe,
)
from .run_notes import PROGRESS_AFTER_S, Progress, needs_kernels, reference_planner, warn_if_far_above

#: ``--smooth`` methods (SPEC §3; ``bcaco.smooth``): none, the paper's LQ-S B-spline, the global B-spline.
SMOOTH_METHODS = ("none", "lqs", "bspline")
#: Longest path printed in full by the human summary (longer ones are elided in the middle).
SUMMARY_PATH_MAX = 40


def add_parser(subparsers) -> None:
    """Register ``bcaco plan`` on ``subparsers``."""
    p = subparsers.add_parser(
        "plan",
        help="plan a path on a map",
        description="Plan a path from --start to --goal on MAP and print a summary (or JSON). Paths join "
        "cell centres, or with --vertices corners they are polylines of real points through the cells' "
        "corners (start and goal then points: --start-point X,Y in grid units, a cell's centre, or a world "
        "point; see docs/corners.md).",
        epilog="Exit codes: 0 path found; 1 planner found none (status failed) or internal error; "
        "2 bad input; 3 no path exists (status no_path, JSON still written).",
    )
    p.add_argument(
        "map",
        metavar="MAP",
        help="map file (.txt rows of 0/1, .npy, MovingAI .map, ROS map_server .yaml, .png/.pgm/.bmp/.jpg "
        "image) or literature:NAME / ros:NAME for a bundled map (literature:g20_classic, ros:tb3_sandbox)",
    )
    add_start_goal(p)
    p.add_argument(
        "--planner",
        default="bc-aco",
        metavar="NAME",
        help=f"planner: {', '.join(PLANNERS) or 'none registered'} (default: bc-aco; see 'bcaco planners')",
    )
    p.add_argument(
        "--seed",
        type=seed,
        default=None,
        metavar="N",
        help="random seed of stochastic planners (default: fresh, recorded in the result)",
    )
    p.add_argument(
        "--vertices",
        choices=("centres", "corners"),
        default="centres",
        help="centres: paths join cell centres (default); corners: paths are polylines of real points "
        "through the cells' corners (the any-angle convention of GPPC; --collision gppc or touch)",
    )
    p.add_argument(
        "--collision",
        choices=("strict", "touch", "gppc"),
        default=None,
        help="strict: segments may not touch obstacles, not even at a corner (default with centres); "
        "touch: they may touch obstacles but enter none (pass the corner point between two diagonal "
        "obstacles; with corners also run along any grid line); gppc (corners only): the GPPC any-angle "
        "rule, within the free cells and through no corner where two obstacles meet diagonally "
        "(default with corners)",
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
        type=x_safe,
        default=0.5,
        metavar="X",
        help="safety distance X of LQ-S smoothing, grid units (default: 0.5, Table I)",
    )
    p.add_argument(
        "--trajectory",
        metavar="CSV",
        default=None,
        help="write the trajectory as CSV: x, y (grid units), heading_rad, curvature, and x_m, y_m, yaw_rad "
        "when the map has a resolution (without --smooth: the polyline through the path's points, the "
        "cell centres or corner mode's points)",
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
        help="remove every path vertex (corner mode: point) whose neighbours see each other under the rule "
        "(never longer; off by default)",
    )
    p.add_argument(
        "--memory-limit",
        type=mebibytes,
        default=None,
        metavar="MiB",
        help="largest memory a planner's data structures may use "
        f"(default: {DEFAULT_MEMORY_LIMIT / 2**20:g}; 'none' = no limit)",
    )
    p.add_argument(
        "--quiet",
        action="store_true",
        help=f"no progress line (shown on a terminal for runs longer than {PROGRESS_AFTER_S:g} s) and no "
        "note when the kernels are compiled",
    )
    add_cost_weight_option(p)
    add_run_options(p)
    add_plan_options(p)
    p.set_defaults(func=run)


def add_run_options(p: argparse.ArgumentParser) -> None:
    """``--time-limit`` and ``--animate``."""
    p.add_argument(
        "--animate",
        metavar="PATH",
        default=None,
        help="record the run and write its animation: .gif, .html (an offline player) or .mp4 (needs "
        "ffmpeg): walks, best-so-far path, SE/ES indices or pheromone, convergence; a search's expansions "
        "(with --vertices corners: at the graph's points)",
    )
    p.add_argument(
        "--time-limit",
        type=seconds,
        default=None,
        metavar="S",
        help="stop the planner after S seconds (at the end of the iteration or expansion batch where they "
        "run out), keeping the best path so far; default: no limit",
    )


def add_plan_options(p: argparse.ArgumentParser) -> None:
    """The real-map options of ``bcaco plan`` (source options, costs, world output, scene figure)."""
    add_source_options(p)
    add_cost_source_options(p)
    g = p.add_argument_group("world output")
    g.add_argument(
        "--poses",
        metavar="PATH.yaml",
        default=None,
        help="write the trajectory (smoothed if smoothing ran, else the path's points: cell centres, or "
        "corner mode's points) as a nav_msgs/Path YAML in world metres (frame 'map')",
    )
    g.add_argument(
        "--path-bag",
        metavar="OUT.mcap|DIR",
        default=None,
        help="write the path (and the smoothed trajectory on /plan_smoothed) as nav_msgs/msg/Path on /plan "
        "into a ROS 2 bag, frame 'map': a .mcap file, or a new rosbag2 directory (sqlite3)",
    )
    g.add_argument(
        "--scene-plot",
        metavar="PATH",
        default=None,
        help="save a figure like the paper's Figs. 9/12: original image, obstacles, planning grid, path",
    )


def add_start_goal(p: argparse.ArgumentParser) -> None:
    """``--start R,C`` | ``--start-point X,Y`` | ``--start-world X,Y`` and the same for the goal (one of
    each is required)."""
    s = p.add_mutually_exclusive_group(required=True)
    s.add_argument(
        "--start",
        type=cell,
        metavar="R,C",
        help="start cell row,col of the planning grid (with --vertices corners: its centre; a value "
        "starting with '-' needs '=': --start=-1,0)",
    )
    s.add_argument(
        "--start-point",
        type=grid_point,
        metavar="X,Y",
        help="start point x,y in grid units (x along the columns, y down the rows; 0,0 is the top-left "
        "corner of cell 0,0): any free point with --vertices corners, a cell centre (c+0.5,r+0.5) else",
    )
    s.add_argument(
        "--start-world",
        type=world_point,
        metavar="X,Y",
        help="start as a world point in metres, e.g. --start-world=-2,-0.5 (write '=' before a negative X): "
        "its cell, or with --vertices corners the point itself",
    )
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--goal", type=cell, metavar="R,C", help="goal cell row,col of the planning grid")
    g.add_argument("--goal-point", type=grid_point, metavar="X,Y", help="goal point x,y in grid units")
    g.add_argument("--goal-world", type=world_point, metavar="X,Y", help="goal as a world point in metres")


def plan_map(args: argparse.Namespace, memory_limit: int | None = DEFAULT_MEMORY_LIMIT):
    """Load ``args.map`` with the real-map options; returns ``(planning grid, scene)``. ``memory_limit``
    (bytes) bounds what loading an image may take.

    Also resolves ``--start-point``/``--goal-point`` and ``--start-world``/``--goal-world`` into
    ``args.start``/``args.goal`` (a :class:`~bcaco.geometry.points.Point`, or for a world point in centre
    mode its cell) and rejects a start or goal inside an inflated obstacle.
    """
    poses = getattr(args, "poses", None)
    if poses:
        check_output_file(poses, "poses")
    if getattr(args, "scene_plot", None):
        from ..viz import plotting  # here: the figure modules only for --scene-plot (cold start)

        plotting.check_plot_path(args.scene_plot)
    path_bag = getattr(args, "path_bag", None)
    if path_bag and Path(path_bag).suffix.lower() == ".mcap":
        check_output_file(path_bag, "path bag", stream=False)
    elif path_bag:  # a rosbag2 folder: its parent must take it (whether it exists already: when written)
        check_output_folder(Path(path_bag).parent if str(Path(path_bag).parent) else ".", "path bag's folder")
    scene = prepare_from_args(args, args.map, memory_limit)
    for flag, value in (("--poses", poses), ("--path-bag", path_bag)):
        if value and scene.grid.resolution is None:
            raise InputError(
                f"{flag} needs world coordinates, but {args.map} has no resolution (give --resolution)"
            )
    corners = getattr(args, "vertices", "centres") == "corners"
    to_grid = world_to_point if corners else world_to_cell
    for end in ("start", "goal"):
        point, world = getattr(args, f"{end}_point", None), getattr(args, f"{end}_world", None)
        if point is not None:
            setattr(args, end, Point(*point))
        elif world is not None:
            setattr(args, end, to_grid(scene, world, f"--{end}-world"))
    check_endpoint(scene, args.start, "start")
    check_endpoint(scene, args.goal, "goal")
    return scene.grid, scene


def plan_outputs(args: argparse.Namespace, scene, grid, result, smoothed=None) -> list[str]:
    """Write ``--poses``, ``--path-bag`` and ``--scene-plot``; returns summary lines (``name  path``)."""
    lines = []
    shaped = scene is not None and (scene.block > 1 or scene.robot_radius is not None or scene.costs)
    if scene is not None and (shaped or scene.kind != "grid"):
        lines.append(scene.describe())
    # here, not at the top: world frames, bags and figures only for the options that ask (cold start)
    from ..maps.world import points_to_world, result_points, write_poses

    if getattr(args, "poses", None):  # also without a path: an empty poses list, like the JSON's []
        write_poses(args.poses, result, grid, smoothed)
        lines.append(f"poses             {args.poses}")
    if getattr(args, "path_bag", None) and result.points:
        from ..maps.bags import write_path_bag  # here: ROS 2 bags only for --path-bag (cold start)

        extra = {} if smoothed is None else {"/plan_smoothed": points_to_world(smoothed.points, grid)}
        write_path_bag(args.path_bag, points_to_world(result_points(result), grid), extra=extra)
        lines.append(f"path bag          {args.path_bag} (/plan{', /plan_smoothed' if extra else ''})")
    if getattr(args, "scene_plot", None):
        from ..viz.scene_plot import save_scene_plot  # here: figures only for --scene-plot (cold start)

        save_scene_plot(args.scene_plot, scene, result, smoothed)
        lines.append(f"scene plot        {args.scene_plot}")
    return lines


def animation_outputs(args: argparse.Namespace, grid, result) -> list[str]:
    """Write ``--animate``; returns its summary line."""
    if not getattr(args, "animate", None):
        return []
    from ..viz.animate import animate  # here: the figure modules only for --animate (cold start)

    anim = animate(result, grid, args.animate)
    return [f"animation         {args.animate} ({len(anim.frames)} frames)"]


def _fmt_path(path) -> str:
    return _elided([f"({fmt_cell(c)})" for c in path])


def _fmt_points(points) -> str:
    return _elided([fmt_point(p) for p in points])


def _elided(items: list[str]) -> str:
    """``items`` joined, the middle elided beyond :data:`SUMMARY_PATH_MAX`."""
    if len(items) > SUMMARY_PATH_MAX:
        half = SUMMARY_PATH_MAX // 2
        items = [*items[:half], f"... {len(items) - 2 * half} more (all in --json) ...", *items[-half:]]
    return " ".join(items)


def _cut_text(result) -> str | None:
    """How a run that has a path was cut short — by its time limit or an interrupt, before the iterations
    it would have run — in words (None for a run that was not cut): the path shown is the best so far."""
    stopped = result.stats.get("stopped")
    if stopped not in ("time_limit", "interrupt"):
        return None
    cause = stop_cause(stopped, result.stats.get("time_limit"))
    planned = result.params.get("iterations")
    of = f" of {planned}" if isinstance(planned, int) else ""
    return f"by {cause} in iteration {result.iterations}{of}: the best path so far"


def format_summary(
    result, grid, json_path: str | None = None, plot_path: str | None = None, smoothed=None
) -> str:
    """The human-readable summary printed by ``bcaco plan`` (in corner mode the start, goal and path as
    points ``(x, y)``)."""
    name = grid.name or "map"
    seeded = f" (seed {result.seed})" if result.seed is not None else ""
    corners = result.vertices == "corners"
    if corners:
        ends = f"vertices=corners, start {fmt_point(result.start_point)}, goal {fmt_point(result.goal_point)}"
    else:
        ends = f"start {fmt_cell(result.start)}, goal {fmt_cell(result.goal)}"
    lines = [
        f"map               {name} {grid.size_text}, collision={result.collision}, {ends}",
        f"planner           {result.planner}{seeded}",
        f"status            {Status(result.status).value}",
    ]
    if result.status is Status.OK:
        length = f"{result.length:.4f}"
        if result.length_m is not None:
            length += f" ({result.length_m:.3f} m)"
        lines.append(f"length            {length}")
        if result.cost_weight:
            lines.append(f"cost              {result.cost:.4f} (cost weight {result.cost_weight:g})")
        lines += [f"nodes             {result.nodes}", f"iterations        {result.iterations}"]
        cut = _cut_text(result)
        if cut:
            lines.append(f"stopped           {cut}")
        lines += [
            f"stable iteration  {result.stable_iteration}",
            f"time_s            {result.time_s:.4f} (stable after {result.time_to_stable_s:.4f})",
            f"points            {_fmt_points(result.points)}"
            if corners
            else f"path              {_fmt_path(result.path)}",
        ]
    elif result.status is Status.NO_PATH:
        lines.append(f"reason            {reason(result.message, 'start and goal are not connected')}")
    else:
        lines += [
            f"reason            {reason(result.message, 'this run found no path although one exists')}",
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


def run(args: argparse.Namespace) -> int:
    """``bcaco plan``: returns the exit code."""
    params: dict[str, Any] = parse_params(args.param)  # the planner's keyword parameters
    cls = get_planner(args.planner)
    cls.Params.from_mapping(params)  # validate before loading anything (also rejects names like 'seed')
    if args.json and args.json != "-":
        check_output_file(args.json, "JSON")
    if args.trajectory:
        check_output_file(args.trajectory, "trajectory")
    if args.plot:
        from ..viz import plotting  # here: the figure modules only for --plot (cold start)

        plotting.check_plot_path(args.plot)
    if args.animate:
        from ..viz.animate import check_animation_path  # here: the figure modules only for --animate

        check_animation_path(args.animate)
    limit = memory_limit_bytes(args.memory_limit)
    grid, scene = plan_map(args, limit)  # load, fill (--cell-size), inflate (--robot-radius), --start-world
    w = resolve_cost_weight(args.cost_weight, grid.cost is not None, args.map)
    problem = api.make_problem(
        grid, args.start, args.goal, args.collision, limit, args.time_limit, w, args.vertices
    )
    reference = reference_planner(cls, problem.corners)
    if needs_kernels(problem, cls, params):  # compile (saying so when the cache is cold) after validation
        names = [args.planner, *([reference] if reference else [])]
        warm_kernels(names, quiet=args.quiet, corners=problem.corners)
    progress = Progress.for_run(args, cls, params)
    flag = getattr(args, "stop_flag", None)
    try:
        result = api.solve(
            problem, args.planner, seed=args.seed, callback=progress, prune=args.prune,
            record="walks" if args.animate else None, stop_flag=flag, **params,
        )  # fmt: skip
    except Interrupted as exc:  # Ctrl-C: the run's best path so far, written like any result below
        result = exc.result
    finally:
        if progress is not None:
            progress.close()
    interrupted = result.stats.get("stopped") == "interrupt"
    if reference is not None and not interrupted:  # the comparison shares what is left of the time limit
        left = None if args.time_limit is None else args.time_limit - result.time_s
        if left is None or left > 0:
            warn_if_far_above(result, grid, reference, limit, problem.cost_weight, left, flag)
    traj = None  # the trajectory: smoothed, or (--trajectory without --smooth) the centres' polyline
    if result.status is Status.OK and (args.smooth != "none" or args.trajectory):
        from ..smoothing import trajectory_for  # here: smoothing only for --smooth/--trajectory (cold start)

        traj = trajectory_for(result, grid, args.smooth, args.x_safe)
    smoothed = traj if args.smooth != "none" else None
    data = result_to_dict(result, grid, smoothed=smoothed)
    if args.json:
        write_json(args.json, data)
    if args.trajectory:
        from ..smoothing import write_trajectory_csv  # here: as trajectory_for above

        write_trajectory_csv(args.trajectory, traj, grid)  # header only when there is no path
    if args.plot:
        extra: dict[str, Any] = (
            {} if smoothed is None else {"smoothed": smoothed.points, "smoothed_label": smoothed.label}
        )
        from ..viz import plotting  # here: as for the path check above

        if result.cost_weight:
            extra["costs"] = grid.cost
        plotting.save_plot(args.plot, grid, result, **extra)
    real_map_lines = plan_outputs(args, scene, grid, result, smoothed)  # --poses, --scene-plot
    real_map_lines += animation_outputs(args, grid, result)  # --animate
    if args.json != "-":
        json_path = args.json if args.json else None
        print(format_summary(result, grid, json_path, args.plot, smoothed=smoothed))
        if real_map_lines:
            print("\n".join(real_map_lines))
    if interrupted:
        print(f"error: interrupted; {_stopped_text(result)}", file=sys.stderr)
        return EXIT_INTERRUPTED
    if result.status is Status.OK:
        return EXIT_OK
    if result.status is Status.NO_PATH:
        print(f"no path: {reason(result.message, 'start and goal are not connected')}", file=sys.stderr)
        return EXIT_NO_PATH
    stopped = result.stats.get("stopped")
    if stopped in STOP_TEXT:
        expanded = result.stats.get("expanded")
        done = f"{expanded} expansions" if expanded is not None else f"{result.iterations} iterations"
        print(
            f"error: {result.planner} stopped by {STOP_TEXT[stopped]} after {done}, no path yet (one may "
            f"exist: {STOP_HINT[stopped]})",
            file=sys.stderr,
        )
        return EXIT_STOPPED
    hint = (
        "more iterations (e.g. --param iterations=200)"
        if _has_param(cls, "iterations")
        else "other parameters"
    )
    seeded = f" with seed {result.seed}" if result.seed is not None else ""
    print(
        f"error: {result.planner} found no path{seeded} although one exists; try {hint} or another --seed",
        file=sys.stderr,
    )
    return EXIT_FAILED


#: How a cut run's reason reads on stderr, and what to change (``stats["stopped"]``; an interrupt has its
#: own line and exit code).
STOP_TEXT = {"time_limit": "the time limit", "callback": "the callback", "patience": "its patience"}
STOP_HINT = {
    "time_limit": "give it a longer --time-limit",
    "callback": "let the run go on",
    "patience": "raise --param patience=N",
}


def _stopped_text(result) -> str:
    """What an interrupted run kept, for its one stderr line."""
    if result.status is Status.OK:
        return f"outputs written with the best path so far (length {result.length:.4f})"
    return "no path had been found yet"


def _has_param(cls, name: str) -> bool:
    return any(s.name == name for s in cls.Params.specs())
