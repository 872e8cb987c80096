"""Command-line glue for real maps: ``bcaco convert`` and the map options of ``bcaco plan``.

``bcaco/cli.py`` only wires these in: :func:`add_parser` registers ``convert``; :func:`add_plan_options`
adds the real-map options to ``plan``; :func:`plan_map` replaces loading the map there and
:func:`plan_outputs` writes ``--poses`` and ``--scene-plot`` once the result (and a smoothed trajectory,
when smoothing ran) exists.
"""

from __future__ import annotations

import argparse
import os

from .. import argtypes
from ..errors import InputError

_positive_int = argtypes.positive_int
_fraction = argtypes.number(float, expected="a fraction in [0, 1)", low=0, high=1, high_open=True)
_threshold = argtypes.number(
    float, expected="a grey level 0..256 or 'otsu'", low=0, high=256, words={"otsu": "otsu"}
)
parse_xy = argtypes.world_point  # ``"X,Y"`` (metres) for --start-world / --goal-world


def _positive_float(what: str):
    return argtypes.positive(f"metres ({what})" if what != "--resolution" else "metres per cell")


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
        type=_threshold,
        default=None,
        metavar="T|otsu",
        help="images: a pixel with grey level < T (0..255) is an obstacle (default 128); 'otsu' picks T",
    )
    g.add_argument("--invert", action="store_true", default=False, help="images: light pixels are obstacles")
    g.add_argument(
        "--resolution",
        type=_positive_float("--resolution"),
        default=None,
        metavar="METRES",
        help="metres per pixel of a source without one (images, grid files); origin (0, 0)",
    )
    size = g.add_mutually_exclusive_group()
    size.add_argument(
        "--cell-size",
        type=_positive_float("--cell-size"),
        default=None,
        metavar="METRES",
        help="grid filling: planning cells of this size (a whole number of pixels); a cell is an obstacle "
        "if any obstacle pixel falls in it",
    )
    size.add_argument(
        "--cells",
        type=_positive_int,
        default=None,
        metavar="N",
        help="grid filling: about N planning cells along the longer side",
    )
    g.add_argument(
        "--fraction",
        type=_fraction,
        default=None,
        metavar="F",
        help="grid filling: a cell is an obstacle only if more than this share of its pixels are",
    )
    g.add_argument(
        "--robot-radius",
        type=_positive_float("--robot-radius"),
        default=None,
        metavar="METRES",
        help="inflate obstacles by this radius (a disc, exact on the grid) before planning",
    )


def add_plan_options(p: argparse.ArgumentParser) -> None:
    """The real-map options of ``bcaco plan`` (source options, world output, scene figure)."""
    add_source_options(p)
    g = p.add_argument_group("world output")
    g.add_argument(
        "--poses",
        metavar="PATH.yaml",
        default=None,
        help="write the trajectory (smoothed if smoothing ran, else the path's cell centres) as a "
        "nav_msgs/Path YAML in world metres (frame 'map')",
    )
    g.add_argument(
        "--scene-plot",
        metavar="PATH",
        default=None,
        help="save a figure like the paper's Figs. 9/12: original image, obstacles, planning grid, path",
    )


def add_start_goal(p: argparse.ArgumentParser, parse_cell) -> None:
    """``--start R,C`` | ``--start-world X,Y`` and the same for the goal (one of each is required)."""
    s = p.add_mutually_exclusive_group(required=True)
    s.add_argument("--start", type=parse_cell, metavar="R,C", help="start cell row,col of the planning grid")
    s.add_argument(
        "--start-world",
        type=parse_xy,
        metavar="X,Y",
        help="start as a world point in metres, e.g. --start-world=-2,-0.5 (write '=' before a negative X)",
    )
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--goal", type=parse_cell, metavar="R,C", help="goal cell row,col of the planning grid")
    g.add_argument("--goal-world", type=parse_xy, metavar="X,Y", help="goal as a world point in metres")


def _check_out(path: str, what: str) -> None:
    parent = os.path.dirname(path) or "."
    if not os.path.isdir(parent):
        raise InputError(f"{what} file {path}: directory {parent} does not exist")
    if os.path.isdir(path):
        raise InputError(f"{what} file {path} is a directory")


def _prepare_from_args(args: argparse.Namespace, source: str):
    from .pipeline import prepare

    return prepare(
        source,
        cell_size=args.cell_size,
        cells=args.cells,
        fraction=args.fraction,
        robot_radius=args.robot_radius,
        unknown=args.unknown,
        threshold=args.threshold,
        invert=args.invert,
        resolution=args.resolution,
    )


def plan_map(args: argparse.Namespace):
    """Load ``args.map`` with the real-map options; returns ``(planning grid, scene)``.

    Also resolves ``--start-world``/``--goal-world`` into ``args.start``/``args.goal`` and rejects a start
    or goal inside an inflated obstacle.
    """
    from .pipeline import check_endpoint, world_to_cell

    poses = getattr(args, "poses", None)
    if poses:
        _check_out(poses, "poses")
    if getattr(args, "scene_plot", None):
        from ..plotting import check_plot_path

        check_plot_path(args.scene_plot)
    scene = _prepare_from_args(args, args.map)
    if poses and scene.grid.resolution is None:
        raise InputError(
            f"--poses needs world coordinates, but {args.map} has no resolution (give --resolution)"
        )
    if getattr(args, "start_world", None) is not None:
        args.start = world_to_cell(scene, args.start_world, "--start-world")
    if getattr(args, "goal_world", None) is not None:
        args.goal = world_to_cell(scene, args.goal_world, "--goal-world")
    check_endpoint(scene, args.start, "start")
    check_endpoint(scene, args.goal, "goal")
    return scene.grid, scene


def plan_outputs(args: argparse.Namespace, scene, grid, result, smoothed=None) -> list[str]:
    """Write ``--poses`` and ``--scene-plot``; returns summary lines (``name  path``)."""
    lines = []
    if scene is not None and (scene.block > 1 or scene.robot_radius is not None or scene.kind != "grid"):
        lines.append(scene.describe())
    if getattr(args, "poses", None):  # also without a path: an empty poses list, like the JSON's []
        from ..world import write_poses

        write_poses(args.poses, result, grid, smoothed)
        lines.append(f"poses             {args.poses}")
    if getattr(args, "scene_plot", None):
        from ..scene_plot import save_scene_plot

        save_scene_plot(args.scene_plot, scene, result, smoothed)
        lines.append(f"scene plot        {args.scene_plot}")
    return lines


# --------------------------------------------------------------------------------------------------
# bcaco convert
# --------------------------------------------------------------------------------------------------


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``bcaco convert`` on ``subparsers``."""
    p = subparsers.add_parser(
        "convert",
        help="turn a ROS map or image into a planning grid (grid filling, inflation)",
        description="Read SOURCE (ROS map_server .yaml, .png/.pgm/.bmp/.jpg image, or any grid file), "
        "fill it to a coarser planning grid (a cell is an obstacle if any obstacle pixel falls in it), "
        "optionally inflate it by the robot radius, and write it as rows of 0/1 (.txt) or as a "
        "map_server YAML + PGM pair (.yaml) that keeps resolution and origin.",
    )
    p.add_argument(
        "source", metavar="SOURCE", help="map file, or ros:NAME / literature:NAME for a bundled map"
    )
    add_source_options(p)
    p.add_argument("--out", required=True, metavar="MAP.txt|MAP.yaml", help="output map file")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """``bcaco convert``: returns the exit code (0)."""
    from .convert import write_txt
    from .ros import write_ros_map

    out = args.out
    ext = os.path.splitext(out)[1].lower()
    if ext not in (".txt", ".yaml", ".yml"):
        raise InputError(f"--out {out}: unknown output format {ext or '(none)'!r}; use .txt or .yaml")
    _check_out(out, "output map")
    scene = _prepare_from_args(args, args.source)
    if ext == ".txt":
        write_txt(scene.grid, out)
        wrote = out + (
            " (rows of 0/1: no resolution or origin; write .yaml to keep them)"
            if scene.grid.resolution
            else ""
        )
    else:
        image = write_ros_map(scene.grid, out)
        wrote = f"{out} (+ {image})"
    print(scene.describe())
    g = scene.grid
    print(f"output            {g.height}x{g.width}, {g.obstacle_count} obstacle / {g.free_count} free cells")
    print(f"wrote             {wrote}")
    return 0
