"""``bcaco map-publisher MAP``: publish a map as ROS 2 map_server does, for a robot without Nav2.

The map (a map_server ``.yaml``, or any map :func:`bcaco.load_map` reads that has a resolution) goes out
once as a ``nav_msgs/OccupancyGrid`` on ``map`` (``--topic``) in frame ``map`` (``--frame``), with
map_server's QoS (reliable, transient local, depth 1: a node that starts later still gets it). The values
are map_server's trinary ones: 100 obstacle, 0 free, -1 unknown (from the yaml's thresholds). The process
then waits until SIGINT / SIGTERM (exit 0); ``--ros-args`` after the options go to ROS (a namespace,
remappings). Needs the ``ros`` extra.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Sequence

from ..errors import InputError
from ..maps.ros_messages import msg_from_grid

#: How often the waiting loop looks for a signal (seconds).
POLL_S = 0.1


class _ArgParser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2
        raise InputError(f"bcaco map-publisher: {message}")


def build_parser() -> argparse.ArgumentParser:
    p = _ArgParser(prog="bcaco map-publisher", description=__doc__.split("\n\n")[0])
    p.add_argument("map", help="a map_server .yaml (or any map with a resolution)")
    p.add_argument("--topic", default="map", help="topic (default map)")
    p.add_argument("--frame", default="map", help="frame_id of the message (default map)")
    return p


def load_message_grid(path: str):
    """``(GridMap, unknown mask or None)`` of ``path``: a map_server yaml with its unknown cells, else
    :func:`bcaco.load_map`'s grid (which needs a resolution)."""
    from ..maps import load_map, read_ros_occupancy  # (the readers' registry: only when publishing)

    if str(path).lower().endswith((".yaml", ".yml")):
        ros = read_ros_occupancy(path)
        return ros.to_grid(), ros.unknown
    grid = load_map(path)
    if grid.resolution is None:
        raise InputError(f"{path}: the map has no resolution (metres per cell); use a map_server .yaml")
    return grid, None


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        import rclpy
        from nav_msgs.msg import OccupancyGrid
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from rclpy.utilities import remove_ros_args
    except ImportError as exc:
        print(
            f"error: map-publisher needs rclpy and nav_msgs: pip install 'bcaco[ros]' ({exc})",
            file=sys.stderr,
        )
        return 2

    prog = "bcaco-map-publisher"
    try:
        own = build_parser().parse_args(remove_ros_args([prog, *args])[1:])
        grid, unknown = load_message_grid(own.map)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    stop = threading.Event()
    handlers = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        rclpy.init(args=[prog, *args], signal_handler_options=SignalHandlerOptions.NO)
        node = rclpy.create_node("bcaco_map_publisher")
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=1,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
        pub = node.create_publisher(OccupancyGrid, own.topic, qos)
        pub.publish(msg_from_grid(grid, node.get_clock().now().to_msg(), own.frame, unknown=unknown))
        node.get_logger().info(
            f"published {own.map} ({grid.size_text} at {grid.resolution:g} m) on '{own.topic}' in frame "
            f"'{own.frame}' (transient local)"
        )
        while not stop.is_set() and rclpy.ok():
            rclpy.spin_once(node, timeout_sec=POLL_S)
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
    return 0


if __name__ == "__main__":
    sys.exit(main())
