"""``bcaco ros-node``: the ROS 2 planner node (:mod:`bcaco.ros.node`; needs the ``ros`` extra).

::

    bcaco ros-node [--costmap] [--ros-args -p planner:=theta-star -p robot_radius:=0.1 ...]

Everything after ``ros-node`` goes to the node as it is (ROS's own ``--ros-args`` syntax).
"""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> None:
    """Register ``bcaco ros-node`` on ``subparsers``."""
    p = subparsers.add_parser(
        "ros-node",
        help="run the ROS 2 planner node (GetPlan on plan_path, plans on plan; needs bcaco[ros])",
        description="A ROS 2 node: subscribes map (or, with --costmap, global_costmap/costmap), serves "
        "nav_msgs/srv/GetPlan on plan_path and publishes every plan on plan. Parameters the ROS way: "
        "--ros-args -p planner:=theta-star -p robot_radius:=0.1 (or --params-file FILE).",
        add_help=False,
    )
    p.add_argument("node_args", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Start the node with the arguments argparse collected (``bcaco.cli.main`` calls :func:`run_node`
    directly, since argparse does not pass on a first argument that looks like an option)."""
    return run_node(list(args.node_args))


def run_node(argv: list[str]) -> int:
    """Start the node (it runs until SIGINT/SIGTERM); returns its exit code."""
    from ..ros.node import main  # here: rclpy is an optional, heavy dependency

    return int(main(argv))
