"""The rclpy node of ``bcaco ros-node``: :class:`PlannerNode` (interfaces, parameters and threads: see
:mod:`bcaco.ros.node`).

This module imports rclpy and the ROS messages (the ``ros`` extra) when it is imported;
:func:`bcaco.ros.node.main` imports it only once rclpy is known to import, so ``import bcaco``,
``bcaco planners`` and ``bcaco --help`` never load ROS.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from typing import Any

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from nav_msgs.srv import GetPlan
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from ..errors import InputError
from ..maps.ros_messages import path_msg, pose_xy_yaw, rclpy_kit
from .loop import ReplanLoop
from .planning import (
    COSTMAP_LETHAL_THRESHOLD,
    COSTMAP_TOPIC,
    MAP_TOPIC,
    MAP_WAIT_S,
    NODE_NAME,
    PARAMETERS,
    PLAN_TOPIC,
    SERVICE,
    NodeConfig,
    PreparedMap,
    config_from_values,
    plan_poses,
    prepare_map,
    warm_up,
)
from .replan import (
    AMCL_TOPIC,
    GOAL_TOPIC,
    LOOP_PARAMETERS,
    MARKERS_TOPIC,
    ODOM_TOPIC,
    STATUS_TOPIC,
    LoopConfig,
    loop_config_from_values,
)


class PlannerNode(ReplanLoop, Node):
    """The planner node: the map (or costmap) subscription, the ``plan_path`` service, the ``plan``
    publisher, the replanning loop's goal and pose subscriptions and its ``plan_markers`` and
    ``planner_status`` publishers (:class:`~bcaco.ros.loop.ReplanLoop`), and the node's parameters, as
    :mod:`bcaco.ros.node` describes them."""

    def __init__(self, costmap: bool = False, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.costmap = bool(costmap)
        self.kit = rclpy_kit()
        dynamic = ParameterDescriptor(dynamic_typing=True)  # checked by config_from_values instead
        for name, default in {**PARAMETERS, **LOOP_PARAMETERS}.items():
            if name == "lethal_threshold" and self.costmap:
                default = COSTMAP_LETHAL_THRESHOLD
            self.declare_parameter(name, default, dynamic)
        self.config: NodeConfig = config_from_values(self._values(), self.costmap)  # InputError: exit 2
        self.loop: LoopConfig = loop_config_from_values(self._values())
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
        self.create_service(GetPlan, SERVICE, self._on_plan, callback_group=MutuallyExclusiveCallbackGroup())
        inputs = MutuallyExclusiveCallbackGroup()
        self.create_subscription(PoseStamped, GOAL_TOPIC, self.on_goal, 10, callback_group=inputs)
        if self.loop.pose_topic == ODOM_TOPIC:
            self.create_subscription(Odometry, ODOM_TOPIC, self.on_odom, 10, callback_group=inputs)
        else:
            pose_type = PoseWithCovarianceStamped
            self.create_subscription(pose_type, AMCL_TOPIC, self.on_amcl, 10, callback_group=inputs)
        self.markers_publisher = self.create_publisher(MarkerArray, MARKERS_TOPIC, 10)
        self.status_publisher = self.create_publisher(String, STATUS_TOPIC, 10)
        self._string_type = String
        self._worker = threading.Thread(target=self._map_loop, name="bcaco-map", daemon=True)
        self._worker.start()
        self.start_loop()
        self._start_warm_up(self.config)
        self.get_logger().info(
            f"ready: map from '{self.map_topic}', GetPlan on '{SERVICE}', plans on '{PLAN_TOPIC}', goals on "
            f"'{GOAL_TOPIC}'; {self.config.describe()}; {self.loop.describe()}"
        )

    # -- parameters ---------------------------------------------------------------------------
    def _values(self, changes: Sequence | None = None) -> dict[str, Any]:
        values = {name: self.get_parameter(name).value for name in {**PARAMETERS, **LOOP_PARAMETERS}}
        for p in changes or ():
            values[p.name] = p.value
        return values

    def _on_set_parameters(self, params):
        try:
            config = config_from_values(self._values(params), self.costmap)
            loop = loop_config_from_values(self._values(params))
        except InputError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if loop.pose_topic != self.loop.pose_topic:
            reason = "parameter pose_topic is read at start only (restart the node to change it)"
            return SetParametersResult(successful=False, reason=reason)
        with self._cond:
            if self._latest is not None and (self._prepared is None or self._prepared.key != config.map_key):
                self._pending = self._latest  # re-prepare the newest map with the new settings
                self._cond.notify_all()
            new_planner = config.planner != self.config.planner
            self.config, self.loop = config, loop
            self._cond.notify_all()  # the loop's period may have changed
        if new_planner:
            self._start_warm_up(config)
        self.get_logger().info(f"parameters: {config.describe()}; {loop.describe()}")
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
                self.get_logger().warning(f"warm-up of {config.planner} failed: {type(exc).__name__}: {exc}")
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
            if prepared is not None:
                self.post("map", prepared)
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
            where = f"cell {out.goal[0]},{out.goal[1]}"
            if out.goal_point is not None:  # corner mode: the point planned to, in metres
                gx, gy = out.xy[-1]
                where = f"({gx:.3f}, {gy:.3f})"
            moved = f", goal moved to {where} (tolerance)" if out.goal_moved else ""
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
        # the worker may be preparing a map (well under a second) and the loop planning; neither may touch
        # the node after destroy_node, so wait for them rather than giving up after a few seconds
        self._worker.join(timeout=60.0)
        self.join_loop(timeout=60.0)
        self.destroy_node()
