"""The planner node's replanning loop: :class:`ReplanLoop`, the part of
:class:`~bcaco.ros.planner_node.PlannerNode` that follows goals and the robot's pose.

Callbacks only queue events (a goal, a pose, a prepared map); one thread (``bcaco-replan``) takes them in
order, wakes every ``1/replan_hz`` seconds for the periodic check (never with ``replan_hz`` 0), and asks
the node's :class:`~bcaco.ros.replan.Replanner` whether to plan. A plan goes out on ``plan``
(``nav_msgs/Path``), ``plan_markers`` and ``planner_status``; a path kept publishes nothing. A plan that
fails logs one error line (a failure repeating with the same message, up to its numbers, is not logged
again) and, when it drops a published path (blocked, and no new one), publishes an empty path so that a
controller stops following it. This module imports no ROS itself: the node's publishers, logger and
message kit do the ROS side.
"""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np

from ..errors import InputError
from ..maps.ros_messages import path_msg, pose_xy_yaw
from ..planners.termination import StopFlag
from .markers import best_walks, marker_array
from .planning import PlannedPoses, PreparedMap, plan_poses
from .replan import (
    AMCL_TOPIC,
    GOAL_TOPIC,
    ODOM_TOPIC,
    WARM_START_DISTANCE_M,
    CurrentPlan,
    Pose2D,
    Replanner,
    status_json,
)

#: Events that decide which check runs when several are taken at once (the first present wins).
_PRIORITY = ("goal", "map", "periodic", "pose")


class ReplanLoop:
    """The replanning loop of the planner node (a mixin of :class:`~bcaco.ros.planner_node.PlannerNode`,
    which provides ``config``, ``loop``, ``_cond``, ``_stop``, ``kit``, the publishers and the logger)."""

    config: Any
    loop: Any
    kit: Any
    plan_publisher: Any
    markers_publisher: Any
    status_publisher: Any
    _string_type: Any
    _cond: threading.Condition
    _stop: bool
    get_logger: Any  # (rclpy's Node methods)
    get_clock: Any

    def start_loop(self) -> None:
        self._events: list[tuple[str, Any]] = []
        self._replanner = Replanner(self.loop.improve_ratio, self.loop.goal_tolerance)
        self._loop_map: PreparedMap | None = None
        self._warm: tuple[Any, tuple[float, float], tuple[int, int]] | None = None  # (state, start, key)
        self._refused: set[str] = set()  # topics whose refusal was logged (until a good message)
        self._abort = StopFlag()
        self._loop_thread = threading.Thread(target=self._replan_loop, name="bcaco-replan", daemon=True)
        self._loop_thread.start()

    def join_loop(self, timeout: float) -> None:
        self._abort.set()
        self._loop_thread.join(timeout=timeout)

    def post(self, kind: str, value: Any) -> None:
        """Queue an event for the loop (the caller may hold ``_cond``: it is re-entrant)."""
        with self._cond:
            self._events.append((kind, value))
            self._cond.notify_all()

    # -- inputs (executor threads) -------------------------------------------------------------
    def _map_frame(self) -> str:
        prepared = self._loop_map
        return (prepared.frame_id if prepared is not None else "") or "map"

    def _pose_in_map(self, topic: str, frame: str, pose, what: str) -> Pose2D | None:
        """``pose`` as a :class:`Pose2D` when ``frame`` is the map's (an empty one counts as it); else one
        error line per run of refusals on ``topic``."""
        try:
            if frame and frame != self._map_frame():
                raise InputError(
                    f"{what} is in frame '{frame}', not the map frame '{self._map_frame()}' (this node does "
                    "no TF lookup); ignored"
                )
            x, y, yaw = pose_xy_yaw(pose, what)
        except InputError as exc:
            self._refuse(topic, str(exc))
            return None
        self._refused.discard(topic)
        return Pose2D(x, y, yaw)

    def _refuse(self, topic: str, message: str) -> None:
        if topic not in self._refused or topic == GOAL_TOPIC:  # every refused goal is logged
            self.get_logger().error(f"{topic}: {message}")
            self._refused.add(topic)

    def on_goal(self, msg) -> None:
        goal = self._pose_in_map(GOAL_TOPIC, str(msg.header.frame_id), msg.pose, "goal")
        if goal is not None:
            self.get_logger().info(f"{GOAL_TOPIC}: new goal ({goal.x:.3f}, {goal.y:.3f})")
            self.post("goal", goal)

    def on_amcl(self, msg) -> None:
        pose = self._pose_in_map(AMCL_TOPIC, str(msg.header.frame_id), msg.pose.pose, "pose")
        if pose is not None:
            self.post("pose", pose)

    def on_odom(self, msg) -> None:
        if not self.loop.odom_frame_is_map:
            self._refuse(
                ODOM_TOPIC,
                f"odometry in frame '{msg.header.frame_id}' is not taken as a map pose (this node does no TF "
                "lookup); set odom_frame_is_map:=true if that frame is the map's, or use amcl_pose",
            )
            return
        self._refused.discard(ODOM_TOPIC)
        try:
            x, y, yaw = pose_xy_yaw(msg.pose.pose, "pose")
        except InputError as exc:
            self._refuse(ODOM_TOPIC, str(exc))
            return
        self.post("pose", Pose2D(x, y, yaw))

    # -- the loop (its own thread) -------------------------------------------------------------
    def _replan_loop(self) -> None:
        next_tick = time.monotonic()
        while True:
            with self._cond:
                hz = self.loop.replan_hz
                timeout = None if hz <= 0 else max(0.0, next_tick - time.monotonic())
                if not self._events and not self._stop:
                    self._cond.wait(timeout)
                if self._stop:
                    return
                events, self._events = self._events, []
                config, loop = self.config, self.loop
            now = time.monotonic()
            kinds = {kind for kind, _ in events}
            if hz > 0 and now >= next_tick:
                kinds.add("periodic")
                next_tick = now + 1.0 / hz
            elif hz <= 0:
                next_tick = now
            t0 = time.perf_counter()
            try:
                self._step(events, kinds, config, loop, t0)
            except Exception as exc:  # the loop never dies
                self.get_logger().error(f"replanning: internal error {type(exc).__name__}: {exc}")

    def _step(self, events: list, kinds: set, config, loop, t0: float) -> None:
        r = self._replanner
        r.improve_ratio, r.goal_tolerance = loop.improve_ratio, loop.goal_tolerance
        for kind, value in events:
            if kind == "goal":
                r.set_goal(value)
            elif kind == "pose":
                r.set_pose(value)
            elif kind == "map":
                self._loop_map = value
                r.set_map(value.seq)
        if "pose" in kinds and r.goal is not None:
            goal = r.goal
            if r.reached():
                self.get_logger().info(
                    f"goal ({goal.x:.3f}, {goal.y:.3f}) reached (within goal_tolerance "
                    f"{loop.goal_tolerance:g} m)"
                )
                return
        event = next((k for k in _PRIORITY if k in kinds), None)
        if event is None:
            return
        prepared = self._loop_map
        if prepared is not None and prepared.key != config.map_key:
            return  # the map is being prepared again with new parameters: its "map" event follows
        reason = r.reason(event, prepared, config)
        if reason is None or prepared is None:
            return
        self._plan(reason, prepared, config, loop, t0)

    def _plan(self, reason: str, prepared: PreparedMap, config, loop, t0: float) -> None:
        r = self._replanner
        assert r.goal is not None and r.pose is not None
        pose, goal = r.pose, r.goal
        improving = reason == "improve"
        options: dict[str, Any] = {"stop_flag": self._abort}
        walks = loop.markers == "walks" and config.planner == "bc-aco"
        if walks:
            options["record"] = "walks"
        warm = self._warm_state(config, loop, prepared, pose)
        if warm is not None:
            options["warm_start"] = warm
        elif loop.warm_start and config.planner == "bc-aco":
            options["warm_start"] = True  # a cold run that keeps its indices for the next replanning
        try:
            start, end = (pose.x, pose.y, pose.yaw), (goal.x, goal.y, goal.yaw)
            out = plan_poses(prepared, config, start, end, **options)
        except InputError as exc:
            if self._stop:
                return
            had = r.plan is not None
            if r.failed(str(exc), prepared.seq, keep_plan=improving):
                self.get_logger().error(f"replanning ({reason}): {exc}")
            if had and not improving:
                empty = path_msg([], self.get_clock().now().to_msg(), self._map_frame(), self.kit)
                self.plan_publisher.publish(empty)
            return
        if self._stop or out.result.stats.get("stopped") == "interrupt":
            return
        self._keep_warm(out, prepared, pose)
        if improving:
            if not r.improves(out.xy):
                return
            reason = "improved"
        self._publish(out, reason, prepared, walks, t0)

    def _warm_state(self, config, loop, prepared: PreparedMap, pose: Pose2D):
        """The previous bc-aco run's indices, when this run may start from them: ``warm_start`` on, the same
        map message, the same goal, a start within :data:`~bcaco.ros.replan.WARM_START_DISTANCE_M`."""
        if not loop.warm_start or config.planner != "bc-aco" or self._warm is None:
            return None
        state, (sx, sy), key = self._warm
        if key != (prepared.seq, self._replanner.goal_seq):
            return None
        if np.hypot(pose.x - sx, pose.y - sy) > WARM_START_DISTANCE_M:
            return None
        return state

    def _keep_warm(self, out: PlannedPoses, prepared: PreparedMap, pose: Pose2D) -> None:
        state = out.result.warm_state
        self._warm = None if state is None else (state, pose.xy, (prepared.seq, self._replanner.goal_seq))

    def _publish(self, out: PlannedPoses, reason: str, prepared: PreparedMap, walks: bool, t0: float) -> None:
        r = self._replanner
        stamp = self.get_clock().now().to_msg()
        frame = prepared.frame_id or "map"
        plan = path_msg(out.xy, stamp, frame, self.kit, yaw=out.yaw)
        self.plan_publisher.publish(plan)
        r.planned(CurrentPlan(np.asarray(out.xy, dtype=float), r.goal_seq, out, prepared.seq))
        lines = best_walks(out.result.recording, prepared.scene.grid) if walks else None
        self.markers_publisher.publish(marker_array(out.xy, stamp, frame, lines))
        ms = (time.perf_counter() - t0) * 1e3
        self.status_publisher.publish(self._string_type(data=status_json(out, reason, ms, out.xy)))
        res = out.result
        self.get_logger().info(
            f"{reason}: {res.planner} {len(plan.poses)} poses, {res.length_m or res.length:.3f} m, "
            f"{res.iterations} iterations, {ms:.1f} ms"
        )
