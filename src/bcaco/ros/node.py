"""The ROS 2 planner node: ``bcaco ros-node`` / ``bcaco-ros-node`` (needs ``pip install 'bcaco[ros]'``).

Interfaces (relative names, so ``--ros-args -r __ns:=/robot1`` and remappings apply):

* subscribes ``map`` (``nav_msgs/OccupancyGrid``; QoS reliable + transient local, depth 1: map_server's), or
  with ``--costmap`` ``global_costmap/costmap`` (Nav2's costmap publisher, same QoS);
* serves ``plan_path`` (``nav_msgs/srv/GetPlan``): ``start`` and ``goal`` poses in the map's frame,
  ``tolerance`` in metres (see :mod:`bcaco.ros.planning` for the rule), answered with a ``nav_msgs/Path``
  in the map frame, stamped now;
* publishes every plan found on ``plan`` (``nav_msgs/Path``).

ROS parameters (``--ros-args -p planner:=theta-star -p robot_radius:=0.1`` or ``--params-file x.yaml``;
changeable at run time with ``ros2 param set``, checked first): ``planner`` (``bc-aco``), ``params`` (the
planner's parameters as ``key=value`` strings, ``"['iterations=100', 'patience=20']"``; the planner's
``Params`` parses them, as the CLI's ``--param``), ``collision`` (``strict`` | ``touch``; ``gppc`` with
corners; empty = ``strict`` with centres, ``gppc`` with corners), ``vertices`` (``centres`` | ``corners``:
with corners the start and goal poses are planned as points without snapping to a cell, through the cells'
corners, and the Path's poses are the path's points; see :mod:`bcaco.ros.planning`), ``cell_size`` (metres,
0 = the map's cells), ``robot_radius`` (metres, 0 = no inflation), ``unknown`` (``obstacle`` | ``free``),
``lethal_threshold`` (65; 99 with ``--costmap``), ``smooth`` (``none`` | ``lqs`` | ``bspline``), ``x_safe``
(LQ-S safety distance, grid units, 0.5), ``memory_limit`` (MiB, 0 = none), ``seed`` (-1 = a fresh seed per
plan), ``cost_weight`` (0; > 0 reads the map's values 1..99 as costs ``v / 100`` and minimises ``∫ (1 +
w·cost) ds``). The names and defaults are in :mod:`bcaco.ros.planning`, which checks the values
(:func:`~bcaco.ros.planning.config_from_values`).

Threads: a map callback only stores the newest message; a map worker thread converts it (newest map wins:
older pending messages are dropped); a warm-up thread compiles the planner's kernels at start and whenever
``planner`` changes (so the first request does not pay for it); the service runs in its own callback group
of a multi-threaded executor, so a long plan never delays map updates. A request waits (up to
:data:`MAP_WAIT_S`) for a map that arrived but is still being prepared. A bad request — no map yet, a pose
off the map, in an obstacle beyond the tolerance, in another frame, no path — is answered with an empty
path and logged as ONE error line; the node keeps running. SIGINT and SIGTERM shut it down cleanly
(exit code 0): the node handles them itself, not through rclpy's signal handler, and its main loop spins
the executor in waits of :data:`SPIN_POLL_S` and stops at the first one after the signal.

This module is the entry point (:func:`main`) and imports without ROS; the rclpy node itself,
:class:`bcaco.ros.planner_node.PlannerNode`, is imported by :func:`main` once rclpy is known to import.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Sequence

from ..errors import InputError
from .planning import (
    COSTMAP_TOPIC,
    MAP_TOPIC,
    MAP_WAIT_S,
    NODE_NAME,
    PARAMETERS,
    PLAN_TOPIC,
    SERVICE,
    warm_up,
)

__all__ = [
    "COSTMAP_TOPIC",
    "MAP_TOPIC",
    "MAP_WAIT_S",
    "NODE_NAME",
    "PARAMETERS",
    "PLAN_TOPIC",
    "SERVICE",
    "SPIN_POLL_S",
    "build_parser",
    "main",
    "warm_up",
]

#: How often the main loop looks for SIGINT / SIGTERM between the executor's waits (seconds): the
#: longest a signal waits before the shutdown starts.
SPIN_POLL_S = 0.1


class _ArgParser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2 (not argparse's usage block)
        raise InputError(f"bcaco ros-node: {message}")


def build_parser() -> argparse.ArgumentParser:
    p = _ArgParser(
        prog="bcaco ros-node",
        description="ROS 2 planner node: GetPlan on plan_path, plans on plan; parameters via --ros-args -p.",
    )
    p.add_argument(
        "--costmap",
        action="store_true",
        help=f"plan on Nav2's {COSTMAP_TOPIC} instead of {MAP_TOPIC} (lethal_threshold 99 by default)",
    )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the node until SIGINT/SIGTERM; ``argv`` without the program name (default ``sys.argv[1:]``).

    Returns 0 after a clean shutdown, 2 (with one ``error:`` line on stderr) for bad arguments or parameters
    or when ROS is not installed.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        from rclpy.utilities import remove_ros_args

        from .planner_node import PlannerNode  # here: it imports rclpy and the ROS messages at its top
    except ImportError as exc:
        print(
            f"error: the ROS node needs rclpy and the nav_msgs wheels: pip install 'bcaco[ros]' ({exc})",
            file=sys.stderr,
        )
        return 2
    prog = "bcaco-ros-node"
    try:
        own = build_parser().parse_args(remove_ros_args([prog, *args])[1:])
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    # SIGINT and SIGTERM only ask the main loop to stop; the shutdown then runs in order (executor, node,
    # context). rclpy's own handler shuts the context down from its signal thread instead, and that can be
    # lost: when it lands while the executor builds its next wait set, the executor either raises RCLError
    # ("the given context is not valid") or waits on without the wake-up, and the node never exits (CI hit
    # the first, a loop of the ROS tests the second, about one run in twenty).
    stop = threading.Event()
    handlers = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _run(PlannerNode, own.costmap, [prog, *args], stop)
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)


def _run(node_class, costmap: bool, argv: list[str], stop: threading.Event) -> int:
    """:func:`main`'s node: init (without rclpy's signal handlers), spin until ``stop`` is set or the
    context ends, shut down in order."""
    import rclpy
    from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    try:
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # rclpy's RCLError for malformed --ros-args
        print(f"error: bcaco ros-node: bad ROS arguments ({str(exc).splitlines()[0]})", file=sys.stderr)
        return 2
    node = executor = None
    code = 0
    try:
        node = node_class(costmap=costmap)
        executor = MultiThreadedExecutor(num_threads=3)
        executor.add_node(node)
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_POLL_S)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        code = 2
    except RuntimeError:  # rclpy's RCLError is one
        # the context was shut down by someone else (e.g. a library calling rclpy.shutdown) while the
        # executor built its wait set: the same end as ExternalShutdownException. Anything raised while
        # the context is still valid is a real failure.
        if rclpy.ok():
            raise
    finally:
        if executor is not None:
            executor.shutdown(timeout_sec=5.0)
        if node is not None:
            node.close()
        rclpy.try_shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())
