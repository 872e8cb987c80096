"""``bcaco ros-node``: the ROS 2 planner node (:mod:`bcaco.ros.node`; needs the ``ros`` extra).

::

    bcaco ros-node [--costmap] [--ros-args -p planner:=theta-star -p robot_radius:=0.1 ...]

Everything after ``ros-node`` goes to the node as it is (ROS's own ``--ros-args`` syntax).
"""

from __future__ import annotations


def add_parser(subparsers) -> None:
    """List ``bcaco ros-node`` in ``bcaco --help``; :func:`bcaco.cli.main` hands everything after
    ``ros-node`` to :func:`run_node` before argparse sees it (argparse would not pass on a first argument
    that looks like an option)."""
    subparsers.add_parser(
        "ros-node",
        help="run the ROS 2 planner node (GetPlan on plan_path, plans on plan; needs bcaco[ros])",
        description="A ROS 2 node: subscribes map (or, with --costmap, global_costmap/costmap), serves "
        "nav_msgs/srv/GetPlan on plan_path and publishes every plan on plan. Parameters the ROS way: "
        "--ros-args -p planner:=theta-star -p robot_radius:=0.1 (or --params-file FILE).",
        add_help=False,
    )


def run_node(argv: list[str]) -> int:
    """Start the node (it runs until SIGINT/SIGTERM); returns its exit code."""
    from ..ros.node import main  # here: rclpy is an optional, heavy dependency

    return int(main(argv))
