"""``bcaco convert``: turn a ROS map or image into a planning grid (grid filling, inflation) and write it.

::

    bcaco convert SOURCE [--cell-size M | --cells N] [--fraction F] [--robot-radius M] ... --out MAP.txt|.yaml
"""

from __future__ import annotations

import argparse
import os

from ..errors import InputError
from ..files import check_output_file
from ..maps.convert import write_txt
from ..maps.map_server import write_ros_map
from .common import EXIT_OK, add_source_options, prepare_from_args


def add_parser(subparsers) -> None:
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


def run(args: argparse.Namespace) -> int:
    """``bcaco convert``: returns the exit code (0)."""
    out = args.out
    ext = os.path.splitext(out)[1].lower()
    if ext not in (".txt", ".yaml", ".yml"):
        raise InputError(f"--out {out}: unknown output format {ext or '(none)'!r}; use .txt or .yaml")
    check_output_file(out, "output map")
    scene = prepare_from_args(args, args.source)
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
    print(f"output            {g.size_text}, {g.obstacle_count} obstacle / {g.free_count} free cells")
    print(f"wrote             {wrote}")
    return EXIT_OK
