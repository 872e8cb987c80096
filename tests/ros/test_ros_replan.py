"""The planner node's replanning loop on the real ROS 2 middleware: ``goal_pose``, ``amcl_pose``, ``plan``,
``planner_status``, ``plan_markers``.

One node subprocess (theta-star, tb3_sandbox at 0.1 m cells and 0.1 m radius, ``replan_hz`` 2) for the
module, started as in :mod:`tests.ros.test_ros_node` (its :class:`~tests.ros.test_ros_node.Harness`); this
process publishes the map, the robot's pose and goals, and collects what the node publishes. Every wait is
event-driven and bounded by ``WAIT_S``; a path is checked with the exact segment test on the grid prepared
here from the map that was published. The signal test starts its own node (bc-aco, long runs) and stops it
while it plans.
"""

from __future__ import annotations

import json
import signal
import time

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="rclpy (the 'ros' extra) is not installed or does not load")
pytest.importorskip("visualization_msgs.msg", reason="visualization_msgs (the 'ros' extra) is not installed")

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

import bcaco  # noqa: E402
from bcaco.maps import read_ros_occupancy  # noqa: E402
from bcaco.maps.map_server import ros_map_path  # noqa: E402
from bcaco.maps.pipeline import prepare  # noqa: E402
from bcaco.maps.ros_messages import msg_from_grid, path_poses  # noqa: E402
from bcaco.maps.world import quaternion_from_yaw  # noqa: E402
from bcaco.ros.node import warm_up  # noqa: E402
from bcaco.ros.planning import config_from_values  # noqa: E402
from tests.ros.test_ros_node import WAIT_S, Harness  # noqa: E402

PARAMS = {"planner": "theta-star", "cell_size": 0.1, "robot_radius": 0.1, "replan_hz": 2.0}
START, GOAL = (-2.0, -0.5, 0.0), (1.5, 0.5, 1.0)


class Loop:
    """A :class:`Harness` with the loop's topics: pose and goal publishers, status and marker lists."""

    def __init__(self, h: Harness):
        self.h = h
        self.status: list = []
        self.markers: list = []
        h.node.create_subscription(String, "planner_status", self.status.append, 10)
        h.node.create_subscription(MarkerArray, "plan_markers", self.markers.append, 10)
        self.goal_pub = h.node.create_publisher(PoseStamped, "goal_pose", 10)
        self.pose_pub = h.node.create_publisher(PoseWithCovarianceStamped, "amcl_pose", 10)
        self.ros = read_ros_occupancy(ros_map_path("tb3_sandbox"))

    def publish_map(self, occupancy=None) -> None:
        grid = self.ros.to_grid()
        if occupancy is not None:
            grid = grid.with_(occupancy=occupancy)
        stamp = self.h.node.get_clock().now().to_msg()
        self.h.map_pub.publish(msg_from_grid(grid, stamp, "map", unknown=self.ros.unknown))

    def _fill(self, stamped, xyyaw, frame):
        stamped.header.frame_id = frame
        stamped.pose.position.x, stamped.pose.position.y = float(xyyaw[0]), float(xyyaw[1])
        q = quaternion_from_yaw(xyyaw[2])
        o = stamped.pose.orientation
        o.x, o.y, o.z, o.w = q["x"], q["y"], q["z"], q["w"]

    def goal(self, xyyaw, frame="map") -> None:
        msg = PoseStamped()
        self._fill(msg, xyyaw, frame)
        self.goal_pub.publish(msg)

    def pose(self, xyyaw, frame="map") -> None:
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id = frame
        p = msg.pose.pose
        p.position.x, p.position.y = float(xyyaw[0]), float(xyyaw[1])
        q = quaternion_from_yaw(xyyaw[2])
        p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = q["x"], q["y"], q["z"], q["w"]
        self.pose_pub.publish(msg)

    def spin_until(self, done, what: str) -> None:
        t_end = time.monotonic() + WAIT_S
        while not done():
            assert self.h.proc.poll() is None, f"the node exited:\n{self.h.log()}"
            assert time.monotonic() < t_end, f"{what} not within {WAIT_S:g} s:\n{self.h.log()}"
            self.h.executor.spin_once(timeout_sec=0.05)

    def spin_for(self, seconds: float) -> None:
        t_end = time.monotonic() + seconds
        while time.monotonic() < t_end:
            self.h.executor.spin_once(timeout_sec=0.05)


def grid_of(occupancy=None):
    """The planning grid the node builds from tb3_sandbox (or ``occupancy`` at its 0.05 m cells)."""
    ros = read_ros_occupancy(ros_map_path("tb3_sandbox"))
    grid = ros.to_grid() if occupancy is None else ros.to_grid().with_(occupancy=occupancy)
    return prepare(grid, cell_size=0.1, robot_radius=0.1).grid


def check(path, grid, start_xy, goal=GOAL):
    assert path.header.frame_id == "map" and len(path.poses) >= 2
    xy = path_poses(path).xy
    assert np.allclose(xy[0], start_xy) and tuple(xy[-1]) == goal[:2]
    cells = [grid.world_to_cell(tuple(p)) for p in xy]
    assert bcaco.path_is_free(grid.occupancy, cells, "strict"), "the path is blocked on the map"
    return xy


@pytest.fixture(scope="module")
def loop(tmp_path_factory):
    warm_up(config_from_values(PARAMS))  # compile the kernels here (no time limit): the node loads them
    h = Harness(tmp_path_factory.mktemp("ros_replan"), params=PARAMS)
    try:
        lp = Loop(h)
        h.wait_log("ready:")
        lp.publish_map()
        h.wait_log("map: map 384x384 at 0.05 m in frame 'map' -> planning grid 192x192 at 0.1 m")
        yield lp
    finally:
        h.close()


def test_map_pose_goal_give_a_valid_path_within_a_second(loop):
    grid = grid_of()
    loop.pose(START)
    loop.spin_for(0.3)
    sent = time.monotonic()
    loop.goal(GOAL)
    loop.spin_until(lambda: loop.h.plans and loop.status and loop.markers, "a plan, its status and markers")
    latency = time.monotonic() - sent
    check(loop.h.plans[-1], grid, START[:2])
    status = json.loads(loop.status[-1].data)
    assert status["planner"] == "theta-star" and status["reason"] == "goal" and status["iterations"] >= 1
    assert status["latency"] < 1.0 and latency < 1.0 + 0.5  # the node's own figure; the DDS round trip
    strip = [m for m in loop.markers[-1].markers if m.ns == "plan"][0]
    assert len(strip.points) == len(loop.h.plans[-1].poses)


def test_a_map_that_blocks_the_path_replans_and_one_that_does_not_keeps_it(loop):
    xy = path_poses(loop.h.plans[-1]).xy
    base = loop.ros.to_grid()
    # a map change far from the path (> 1 m from every pose) publishes nothing new
    free = np.argwhere(~base.occupancy)
    far = [tuple(c) for c in free[::97] if np.min(np.hypot(*(xy - base.cell_to_world(tuple(c))).T)) > 1.0]
    away = base.occupancy.copy()
    away[far[0]] = True
    n_plans, n_maps, n_status = len(loop.h.plans), loop.h.log().count("map: map 384x384"), len(loop.status)
    loop.publish_map(away)
    loop.h.wait_log("map: map 384x384", n_maps + 1)
    loop.spin_for(1.5)  # three periodic checks at 2 Hz
    assert len(loop.h.plans) == n_plans, "a map that does not touch the path published a new one"
    # a block across the path, ahead of the robot
    mid = xy[len(xy) // 2]
    r, c = base.world_to_cell(tuple(mid))
    blocked = away.copy()
    blocked[r - 4 : r + 5, c - 4 : c + 5] = True
    sent = time.monotonic()
    loop.publish_map(blocked)
    loop.spin_until(lambda: len(loop.h.plans) > n_plans, "a new plan on the blocking map")
    received = time.monotonic()
    loop.spin_until(lambda: len(loop.status) > n_status, "its status")
    assert received - sent < 0.5 + 1.0 + 0.5  # 1/replan_hz + planning + delivery
    check(loop.h.plans[-1], grid_of(blocked), START[:2])
    assert json.loads(loop.status[-1].data)["reason"] == "blocked"


def test_bad_goals_and_poses_log_one_error_each_and_the_node_lives(loop):
    cases = [
        (
            lambda: loop.goal(GOAL, frame="odom"),
            "goal_pose: goal is in frame 'odom', not the map frame 'map'",
        ),
        (
            lambda: (loop.pose((50.0, 0.0, 0.0)), loop.spin_for(0.3), loop.goal(GOAL)),
            "start (50.000, 0.000) is off",
        ),
        (
            lambda: (loop.pose(START), loop.spin_for(0.3), loop.goal((-9.95, -9.95, 0.0))),
            "goal (-9.950, -9.950) lies in an obstacle",
        ),
    ]
    for send, needle in cases:
        n_errors = len(loop.h.errors())
        send()
        loop.h.wait_log(needle)
        loop.spin_for(1.2)  # periodic retries must not log it again
        new = loop.h.errors()[n_errors:]
        assert len(new) == 1 and needle in new[0], new
    n_plans = len(loop.h.plans)
    loop.goal(GOAL)  # and a good goal is planned for
    loop.spin_until(lambda: len(loop.h.plans) > n_plans, "a plan after the bad inputs")
    assert loop.h.proc.poll() is None


def test_a_goal_reached_is_cleared_and_logged(loop):
    loop.pose((GOAL[0] - 0.1, GOAL[1], 0.0))
    loop.h.wait_log("goal (1.500, 0.500) reached")


def test_sigterm_ends_the_loop_node_cleanly(loop):  # keep last: it stops the module's node
    assert loop.h.stop(signal.SIGTERM) == 0, loop.h.log()
    assert "Traceback" not in loop.h.log()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_the_node_replans_is_a_clean_exit(sig, tmp_path):
    params = {"planner": "bc-aco", "params": "['iterations=100000', 'ants=10']", "cell_size": 0.1,
              "robot_radius": 0.1}  # fmt: skip
    warm_up(config_from_values({"planner": "bc-aco", "params": ["iterations=100000", "ants=10"]}))
    h = Harness(tmp_path, params=params)
    try:
        lp = Loop(h)
        h.wait_log("bc-aco warmed up")
        lp.publish_map()
        h.wait_log("map: map 384x384")
        lp.pose(START)
        lp.spin_for(0.2)
        lp.goal(GOAL)
        h.wait_log("new goal")
        lp.spin_for(0.5)  # planning now (100000 iterations take minutes)
        assert "goal: bc-aco" not in h.log(), "the plan finished before the signal"
        sent = time.monotonic()
        assert h.stop(sig) == 0, h.log()
        assert time.monotonic() - sent < 10.0, "the shutdown took long"
        assert "Traceback" not in h.log(), h.log()
    finally:
        h.close()
