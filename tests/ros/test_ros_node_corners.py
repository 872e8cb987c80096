"""The planner node in corner mode on the real ROS 2 middleware: ``-p vertices:=corners -p collision:=gppc``.

One ``bcaco-ros-node`` subprocess for the module, started and stopped as in :mod:`tests.ros.test_ros_node`
(its :class:`~tests.ros.test_ros_node.Harness`: a random ``ROS_DOMAIN_ID``, localhost discovery, every wait
bounded by ``WAIT_S``, the process killed by its pid in the teardown). The client publishes tb3_sandbox and
calls ``GetPlan``: the answer's poses must be the points of ``bcaco.plan`` between the requested poses taken
as points of the planning grid (no snapping to a cell) on the grid prepared independently here, in the map
frame, exactly (float64 through DDS), valid by the exact validator under ``gppc``.
"""

from __future__ import annotations

import signal
import time

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="rclpy (the 'ros' extra) is not installed or does not load")

import bcaco  # noqa: E402
from bcaco.geometry.points import Point  # noqa: E402
from bcaco.maps import read_ros_occupancy  # noqa: E402
from bcaco.maps.map_server import ros_map_path  # noqa: E402
from bcaco.maps.pipeline import prepare, world_to_point  # noqa: E402
from bcaco.maps.ros_messages import msg_from_grid, path_poses, yaw_from_quaternion  # noqa: E402
from bcaco.maps.world import points_to_world  # noqa: E402
from bcaco.ros.node import warm_up  # noqa: E402
from bcaco.ros.planning import config_from_values  # noqa: E402
from tests.ros.test_ros_node import WAIT_S, Harness  # noqa: E402

PARAMS = {"planner": "theta-star", "cell_size": 0.1, "robot_radius": 0.1, "vertices": "corners"}
PARAMS["collision"] = "gppc"
#: Neither pose is a cell centre or a lattice point of the 0.1 m grid.
START, GOAL = (-2.03, -0.47, 0.0), (1.52, 0.51, 1.0)


@pytest.fixture(scope="module")
def scene():
    """The planning grid the node should build: tb3_sandbox filled to 0.1 m, inflated by 0.1 m."""
    return prepare(bcaco.load_map("ros:tb3_sandbox"), cell_size=0.1, robot_radius=0.1)


@pytest.fixture(scope="module")
def node(tmp_path_factory):
    warm_up(config_from_values(PARAMS))  # compile the kernels here (no time limit): the node loads them
    h = Harness(tmp_path_factory.mktemp("ros_node_corners"), params=PARAMS)
    try:
        assert h.client.wait_for_service(timeout_sec=WAIT_S), f"no plan_path service:\n{h.log()}"
        ros = read_ros_occupancy(ros_map_path("tb3_sandbox"))
        msg = msg_from_grid(ros.to_grid(), h.node.get_clock().now().to_msg(), "map", unknown=ros.unknown)
        h.map_pub.publish(msg)
        h.wait_log("map: map 384x384 at 0.05 m in frame 'map' -> planning grid 192x192 at 0.1 m")
        yield h
    finally:
        h.close()


def expected(scene, start=START, goal=GOAL):
    """The library's answer: the poses as points of the planning grid, planned between as the node does."""
    s, g = (world_to_point(scene, pose[:2], "pose") for pose in (start, goal))
    return bcaco.plan(scene.grid, s, g, planner="theta-star", vertices="corners", collision="gppc")


def test_the_node_says_it_plans_through_corners(node):
    assert "collision gppc, vertices corners" in node.log()


def test_get_plan_answers_the_points_in_the_map_frame(node, scene):
    n_before = len(node.plans)
    path = node.plan(START, GOAL)
    assert path.header.frame_id == "map" and len(path.poses) >= 2, f"the node's log:\n{node.log()}"
    xy = path_poses(path).xy
    r = expected(scene)
    assert r.vertices == "corners" and r.start_point == Point(*scene.grid.world_to_point(START[:2]))
    assert np.array_equal(xy, points_to_world(r.points_array(), scene.grid))  # the points, exactly
    assert np.allclose(xy[0], START[:2], atol=1e-5) and np.allclose(xy[-1], GOAL[:2], atol=1e-5)
    assert yaw_from_quaternion(path.poses[-1].pose.orientation) == pytest.approx(GOAL[2], abs=1e-12)
    assert bcaco.validate_points(scene.grid.occupancy, r.points, "gppc") is None
    t_end = time.monotonic() + WAIT_S
    while len(node.plans) <= n_before and time.monotonic() < t_end:
        node.executor.spin_once(timeout_sec=0.1)
    assert len(node.plans) > n_before, "nothing published on 'plan'"
    assert np.array_equal(path_poses(node.plans[-1]).xy, xy)


def test_a_goal_in_a_wall_gets_an_empty_path_and_one_error_line(node, scene):
    n_errors = len(node.errors())
    path = node.plan(START, (-9.95, -9.95, 0.0))
    assert len(path.poses) == 0 and path.header.frame_id == "map"
    needle = "goal (-9.950, -9.950) lies in an obstacle and no reachable free point is within the tolerance"
    node.wait_log(needle)
    new = node.errors()[n_errors:]
    assert len(new) == 1 and needle in new[0], new
    xy = path_poses(node.plan(START, GOAL)).xy  # and the next request is answered
    assert np.array_equal(xy, points_to_world(expected(scene).points_array(), scene.grid))


def test_sigterm_ends_the_node_cleanly(node):  # keep last: it stops the module's node
    assert node.stop(signal.SIGTERM) == 0, node.log()
    assert "Traceback" not in node.log()
