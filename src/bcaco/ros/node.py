"""The ROS 2 planner node: ``bcaco ros-node`` / ``bcaco-ros-node`` (needs ``pip install 'bcaco[ros]'``).

Interfaces (relative names, so ``--ros-args -r __ns:=/robot1`` and remappings apply):

* subscribes ``map`` (``nav_msgs/OccupancyGrid``; QoS reliable + transient local, depth 1: map_server's), or
  with ``--costmap`` ``global_costmap/costmap`` (Nav2's costmap publisher, same QoS);
* serves ``plan_path`` (``nav_msgs/srv/GetPlan``): ``start`` and ``goal`` poses in the map's frame,
  ``tolerance`` in metres (see :mod:`bcaco.ros.planning` for the rule), answered with a ``nav_msgs/Path``
  in the map frame, stamped now;
* publishes every plan found on ``plan`` (``nav_msgs/Path``).

ROS parameters (``--ros-args -p planner:=theta-star -p robot_radius:=0.1`` or ``--params-file x.yaml``;
changeable at run time with ``ros2 param set``, checked first): ``planner`` (``bc-aco``), ``params``
(planner parameters as ``key=value`` strings, ``"['iterations=100']"``), ``collision`` (``strict`` |
``touch``), ``cell_size`` (metres, 0 = the map's cells), ``robot_radius`` (metres, 0 = no inflation),
``unknown`` (``obstacle`` | ``free``), ``lethal_threshold`` (65; 99 with ``--costmap``), ``smooth``
(``none`` | ``lqs`` | ``bspline``), ``x_safe`` (LQ-S safety distance, grid units, 0.5), ``memory_limit``
(MiB, 0 = none), ``seed`` (-1 = a fresh seed per plan), ``cost_weight`` (0; > 0 reads the map's values
1..99 as costs ``v / 100`` and minimises ``∫ (1 + w·cost) ds``, issue 16).

Threads: a map callback only stores the newest message; a map worker thread converts it (newest map wins:
older pending messages are dropped); a warm-up thread compiles the planner's kernels at start and whenever
``planner`` changes (so the first request does not pay for it); the service runs in its own callback group
of a multi-threaded executor, so a long plan never delays map updates. A request waits (up to
:data:`MAP_WAIT_S`) for a map that arrived but is still being prepared. A bad request — no map yet, a pose
off the map, in an obstacle beyond the tolerance, in another frame, no path — is answered with an empty
path and logged as ONE error line; the node keeps running. SIGINT and SIGTERM shut it down cleanly
(exit code 0): the node handles them itself, not through rclpy's signal handler, and its main loop spins
the executor in waits of :data:`SPIN_POLL_S` and stops at the first one after the signal.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import api
from ..errors import InputError
from ..maps.grid import GridMap
from ..maps.ros_messages import path_msg, pose_xy_yaw, rclpy_kit
from ..smoothing import trajectory_for
from .planning import NodeConfig, PreparedMap, config_from_values, plan_poses, prepare_map

NODE_NAME = "bcaco_planner"
MAP_TOPIC = "map"
COSTMAP_TOPIC = "global_costmap/costmap"
SERVICE = "plan_path"
PLAN_TOPIC = "plan"
#: Longest a request waits for a received map that is still being prepared.
MAP_WAIT_S = 10.0
#: How often the main loop looks for SIGINT / SIGTERM between the executor's waits (seconds): the
#: longest a signal waits before the shutdown starts.
SPIN_POLL_S = 0.1
#: The node's parameters and their defaults (``lethal_threshold`` is 99 with ``--costmap``).
PARAMETERS: dict[str, Any] = {
    "planner": "bc-aco",
    "params": [],
    "collision": "strict",
    "cell_size": 0.0,
    "robot_radius": 0.0,
    "unknown": "obstacle",
    "lethal_threshold": 65,
    "smooth": "none",
    "x_safe": 0.5,
    "memory_limit": 2048.0,
    "seed": -1,
    "cost_weight": 0.0,
}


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


def warm_up(config: NodeConfig) -> None:
    """Plan once on a small open map with ``config``'s planner and settings (compiles its kernels)."""
    grid = GridMap(np.zeros((6, 6), dtype=bool), resolution=1.0)
    grid = grid.with_(occupancy=np.pad(np.ones((1, 3), dtype=bool), ((2, 3), (1, 2))))
    params: dict[str, Any] = dict(config.params)  # the planner's keyword parameters
    result = api.plan(grid, (0, 0), (5, 5), planner=config.planner, seed=0, collision=config.collision,
                      memory_limit=config.memory_limit, **params)  # fmt: skip
    if result and config.smooth != "none":
        trajectory_for(result, grid, config.smooth, config.x_safe)


def make_node_class():
    """The rclpy ``Node`` subclass (built on demand, so importing this module needs no ROS)."""
    from nav_msgs.msg import OccupancyGrid, Path
    from nav_msgs.srv import GetPlan
    from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
    from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    class PlannerNode(Node):
        """See the module docstring."""

        def __init__(self, costmap: bool = False, **kwargs):
            super().__init__(NODE_NAME, **kwargs)
            self.costmap = bool(costmap)
            self.kit = rclpy_kit()
            dynamic = ParameterDescriptor(dynamic_typing=True)  # checked by config_from_values instead
            for name, default in PARAMETERS.items():
                if name == "lethal_threshold" and self.costmap:
                    default = 99
                self.declare_parameter(name, default, dynamic)
            self.config: NodeConfig = config_from_values(self._values(), self.costmap)  # InputError: exit 2
            self.add_on_set_parameters_callback(self._on_set_parameters)
            self._cond = threading.Condition()
            self._stop = False
            self._received = 0  # maps received
            self._pending: tuple[int, Any] | None = None  # newest unprepared map message
            self._latest: tuple[int, Any] | None = None  # newest map message
            self._done = 0  # sequence number of the newest map handled (prepared or refused)
            self._prepared: PreparedMap | None = None
            self._map_error: str | None = None
            qos = QoSProfile(
                history=HistoryPolicy.KEEP_LAST,
                depth=1,
                reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL,
            )
            self.map_topic = COSTMAP_TOPIC if self.costmap else MAP_TOPIC
            self._path_type = Path
            self.create_subscription(
                OccupancyGrid,
                self.map_topic,
                self._on_map,
                qos,
                callback_group=MutuallyExclusiveCallbackGroup(),
            )
            self.plan_publisher = self.create_publisher(Path, PLAN_TOPIC, 10)
            self.create_service(
                GetPlan, SERVICE, self._on_plan, callback_group=MutuallyExclusiveCallbackGroup()
            )
            self._worker = threading.Thread(target=self._map_loop, name="bcaco-map", daemon=True)
            self._worker.start()
            self._start_warm_up(self.config)
            self.get_logger().info(
                f"ready: map from '{self.map_topic}', GetPlan on '{SERVICE}', plans on '{PLAN_TOPIC}'; "
                f"{self.config.describe()}"
            )

        # -- parameters ---------------------------------------------------------------------------
        def _values(self, changes: Sequence | None = None) -> dict[str, Any]:
            values = {name: self.get_parameter(name).value for name in PARAMETERS}
            for p in changes or ():
                values[p.name] = p.value
            return values

        def _on_set_parameters(self, params):
            try:
                config = config_from_values(self._values(params), self.costmap)
            except InputError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            with self._cond:
                if self._latest is not None and (
                    self._prepared is None or self._prepared.key != config.map_key
                ):
                    self._pending = self._latest  # re-prepare the newest map with the new settings
                    self._cond.notify_all()
                new_planner = config.planner != self.config.planner
                self.config = config
            if new_planner:
                self._start_warm_up(config)
            self.get_logger().info(f"parameters: {config.describe()}")
            return SetParametersResult(successful=True)

        # -- maps ---------------------------------------------------------------------------------
        def _on_map(self, msg) -> None:
            with self._cond:
                self._received += 1
                self._latest = self._pending = (self._received, msg)
                self._cond.notify_all()

        def _map_loop(self) -> None:
            while True:
                with self._cond:
                    self._cond.wait_for(lambda: self._stop or self._pending is not None)
                    pending = self._pending
                    if self._stop or pending is None:  # None only when stopping (the wait's condition)
                        return
                    (seq, msg), self._pending = pending, None
                    config = self.config
                self._prepare(seq, msg, config)

        def _start_warm_up(self, config: NodeConfig) -> None:
            threading.Thread(target=self._warm_up, args=(config,), name="bcaco-warm-up", daemon=True).start()

        def _warm_up(self, config: NodeConfig) -> None:
            """Compile (or load from numba's cache) the planner's kernels before the first request."""
            t0 = time.perf_counter()
            try:
                warm_up(config)
            except Exception as exc:  # a warm-up problem shows again, clearly, on the first request
                if not self._stop:
                    self.get_logger().warning(
                        f"warm-up of {config.planner} failed: {type(exc).__name__}: {exc}"
                    )
                return
            if not self._stop:  # no logging through a node that is being destroyed
                self.get_logger().info(f"{config.planner} warmed up in {time.perf_counter() - t0:.2f} s")

        def _prepare(self, seq: int, msg, config: NodeConfig) -> None:
            try:
                prepared, error = prepare_map(msg, config, seq), None
            except InputError as exc:
                prepared, error = None, str(exc)
            except Exception as exc:  # never let the worker die
                prepared, error = None, f"internal error: {type(exc).__name__}: {exc}"
            with self._cond:
                if seq < self._done or self._stop:
                    return  # a newer map was handled meanwhile, or the node is shutting down
                self._done = seq
                self._prepared, self._map_error = prepared, error
                self._cond.notify_all()
            if prepared is not None:  # (error is None)
                self.get_logger().info(f"{self.map_topic}: {prepared.describe()}")
            else:
                self.get_logger().error(
                    f"{self.map_topic}: unusable map ({error}); plans are refused until a new one"
                )

        def _current_map(self, config: NodeConfig) -> PreparedMap:
            with self._cond:
                if self._received == 0:
                    raise InputError(f"no map received yet on '{self.map_topic}'")
                ready = lambda: self._done >= self._received and self._pending is None  # noqa: E731
                if not self._cond.wait_for(lambda: self._stop or ready(), timeout=MAP_WAIT_S):
                    raise InputError(f"the map is still being prepared after {MAP_WAIT_S:g} s")
                if self._map_error is not None:
                    raise InputError(f"no usable map: {self._map_error}")
                prepared, latest = self._prepared, self._latest
            if prepared is None:
                raise InputError(f"no map received yet on '{self.map_topic}'")
            if latest is not None and prepared.key != config.map_key:
                # parameters changed since: prepare here, in the planning thread
                self._prepare(latest[0], latest[1], config)
                with self._cond:
                    if self._map_error is not None or self._prepared is None:
                        raise InputError(f"no usable map: {self._map_error}")
                    prepared = self._prepared
            return prepared

        # -- planning -----------------------------------------------------------------------------
        def _empty(self, frame_id: str):
            return path_msg([], self.get_clock().now().to_msg(), frame_id, self.kit)

        def _on_plan(self, request, response):
            t0 = time.perf_counter()
            config = self.config
            frame = "map"
            try:
                prepared = self._current_map(config)
                frame = prepared.frame_id or "map"
                start = pose_xy_yaw(request.start.pose, "start pose")
                goal = pose_xy_yaw(request.goal.pose, "goal pose")
                out = plan_poses(
                    prepared,
                    config,
                    start,
                    goal,
                    float(request.tolerance),
                    str(request.start.header.frame_id),
                    str(request.goal.header.frame_id),
                )
                plan = path_msg(out.xy, self.get_clock().now().to_msg(), frame, self.kit, yaw=out.yaw)
                response.plan = plan
                self.plan_publisher.publish(plan)
                r = out.result
                length = f"{r.length_m:.3f} m" if r.length_m is not None else f"{r.length:.3f} cells"
                moved = (
                    f", goal moved to cell {out.goal[0]},{out.goal[1]} (tolerance)" if out.goal_moved else ""
                )
                self.get_logger().info(
                    f"{SERVICE}: {r.planner} {len(plan.poses)} poses, {length}{moved}, "
                    f"{(time.perf_counter() - t0) * 1e3:.1f} ms"
                )
            except InputError as exc:
                self.get_logger().error(f"{SERVICE}: {exc}; answering an empty path")
                response.plan = self._empty(frame)
            except Exception as exc:  # the node never dies on a request
                self.get_logger().error(f"{SERVICE}: internal error {type(exc).__name__}: {exc}; empty path")
                response.plan = self._empty(frame)
            return response

        # -- shutdown -----------------------------------------------------------------------------
        def close(self) -> None:
            with self._cond:
                self._stop = True
                self._cond.notify_all()
            # the worker may be preparing a map (well under a second); it must not touch the node after
            # destroy_node, so wait for it rather than giving up after a few seconds
            self._worker.join(timeout=60.0)
            self.destroy_node()

    return PlannerNode


def main(argv: Sequence[str] | None = None) -> int:
    """Run the node until SIGINT/SIGTERM; ``argv`` without the program name (default ``sys.argv[1:]``).

    Returns 0 after a clean shutdown, 2 (with one ``error:`` line on stderr) for bad arguments or parameters
    or when ROS is not installed.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        from rclpy.utilities import remove_ros_args

        node_class = make_node_class()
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
        return _run(node_class, own.costmap, [prog, *args], stop)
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
