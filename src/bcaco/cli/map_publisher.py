"""``bcaco map-publisher``: publish a map_server map on ROS 2 (:mod:`bcaco.ros.map_publisher`; needs the
``ros`` extra).

::

    bcaco map-publisher MAP.yaml [--topic map] [--frame map] [--ros-args ...]
"""

from __future__ import annotations


def add_parser(subparsers) -> None:
    """List ``bcaco map-publisher`` in ``bcaco --help`` (:func:`bcaco.cli.main` hands its arguments to
    :func:`run_map_publisher`, ROS's ``--ros-args`` included)."""
    subparsers.add_parser(
        "map-publisher",
        help="publish a map_server .yaml on map (OccupancyGrid, transient local; needs bcaco[ros])",
        description="Publish MAP.yaml once as nav_msgs/OccupancyGrid on map, latched (transient local), "
        "and wait until Ctrl-C: bcaco map-publisher MAP.yaml [--topic map] [--frame map] [--ros-args ...].",
        add_help=False,
    )


def run_map_publisher(argv: list[str]) -> int:
    """Publish the map and wait until SIGINT/SIGTERM; returns the exit code."""
    from ..ros.map_publisher import main  # here: rclpy is an optional, heavy dependency

    return int(main(argv))
