"""The planner node's corner mode without ROS (``bcaco.ros.planning`` with ``vertices=corners``).

The map is tb3_sandbox at 0.1 m cells and a 0.1 m robot radius, as in :mod:`tests.unit.test_ros_planning`;
every answer is compared with ``bcaco.plan`` between the same points of the planning grid.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import bcaco
from bcaco.errors import InputError
from bcaco.geometry.points import Point
from bcaco.maps import read_ros_occupancy
from bcaco.maps.map_server import ros_map_path
from bcaco.maps.ros_messages import MessageKit, msg_from_grid
from bcaco.maps.world import headings, points_to_world
from bcaco.ros.node import PARAMETERS
from bcaco.ros.planning import NodeConfig, config_from_values, plan_poses, prepare_map, warm_up

KIT = MessageKit(lambda t: lambda **f: SimpleNamespace(**f), np.asarray, "ns")
START, GOAL = (-2.03, -0.47, 0.0), (1.52, 0.51, 1.0)
BASE = {"planner": "theta-star", "cell_size": 0.1, "robot_radius": 0.1, "vertices": "corners"}


@pytest.fixture(scope="module")
def tb3_msg():
    ros = read_ros_occupancy(ros_map_path("tb3_sandbox"))
    return msg_from_grid(ros.to_grid(), (1, 2), "map", KIT, unknown=ros.unknown)


def config(**changes):
    return config_from_values({**BASE, "collision": "gppc", **changes})


@pytest.fixture(scope="module")
def prepared(tb3_msg):
    return prepare_map(tb3_msg, config(), seq=1)


def as_point(grid, xy) -> Point:
    return Point(*grid.world_to_point(xy))


def test_vertices_is_a_parameter_defaulting_to_centres():
    assert PARAMETERS["vertices"] == "centres" and NodeConfig().vertices == "centres"
    c = config()
    assert (c.vertices, c.collision) == ("corners", "gppc")
    assert "collision gppc, vertices corners, cell_size 0.1 m" in c.describe()
    assert "vertices" not in config_from_values({}).describe()  # centre mode's line as before


def test_collision_defaults_to_the_node_sets_rule():
    assert PARAMETERS["collision"] == ""
    assert config_from_values({}).collision == "strict"
    assert config_from_values({"vertices": "corners"}).collision == "gppc"
    assert config_from_values({"vertices": "corners", "collision": "touch"}).collision == "touch"
    assert config_from_values({"collision": "touch"}).collision == "touch"


@pytest.mark.parametrize(
    ("values", "needle"),
    [
        ({"vertices": "edges"}, "parameter vertices must be centres or corners, got 'edges'"),
        (
            {"vertices": "corners", "collision": "strict"},
            "parameter collision: collision=strict does not apply to vertices=corners",
        ),
        ({"collision": "gppc"}, "parameter collision: collision=gppc applies to vertices=corners only"),
        (
            {"collision": "loose"},
            "parameter collision must be strict or touch (or gppc with vertices corners)",
        ),
    ],
)
def test_bad_corner_parameters(values, needle):
    with pytest.raises(InputError) as exc:
        config_from_values(values)
    assert needle in str(exc.value) and "\n" not in str(exc.value)


@pytest.mark.parametrize("rule", ["gppc", "touch"])
def test_the_poses_are_the_points_between_the_requested_points(prepared, rule):
    c = config(collision=rule)
    out = plan_poses(prepared, c, START, GOAL)
    g = prepared.scene.grid
    s, e = as_point(g, START[:2]), as_point(g, GOAL[:2])
    r = bcaco.plan(g, s, e, planner="theta-star", vertices="corners", collision=rule)
    assert out.result.points == r.points and (out.start_point, out.goal_point) == (s, e)
    assert np.array_equal(out.xy, points_to_world(r.points_array(), g))
    assert np.allclose(out.xy[0], START[:2], atol=1e-5) and not np.array_equal(out.xy[0], START[:2])
    yaw = headings(out.xy)
    assert np.array_equal(out.yaw[:-1], yaw[:-1]) and out.yaw[-1] == GOAL[2]
    assert bcaco.validate_points(g.occupancy, r.points, rule) is None and not out.goal_moved


def test_smoothed_poses_are_the_smoothed_points(prepared):
    out = plan_poses(prepared, config(smooth="lqs"), START, GOAL)
    t = bcaco.smooth(out.result, prepared.scene.grid, "lqs")
    assert np.array_equal(out.xy, points_to_world(t.points, prepared.scene.grid)) and t.collision_free


def test_tolerance_moves_a_blocked_goal_to_the_nearest_free_point(prepared):
    g = prepared.scene.grid
    goal = (-9.95, -9.95, 0.0)  # deep in the unknown (obstacle) corner of the map
    with pytest.raises(InputError, match=r"goal \(-9.950, -9.950\) lies in an obstacle and no reachable"):
        plan_poses(prepared, config(), START, goal)
    near = (-2.98, -0.03, 0.0)  # just outside the free hexagon's western tip, on an inflated cell
    p = as_point(g, near[:2])
    free = np.argwhere(~g.occupancy)
    gaps = [np.hypot(np.clip(p.x, c, c + 1) - p.x, np.clip(p.y, r, r + 1) - p.y) for r, c in free]
    k = int(np.argmin(gaps))
    r, c = free[k]
    nearest = Point(float(np.clip(p.x, c, c + 1)), float(np.clip(p.y, r, r + 1)))
    out = plan_poses(prepared, config(), START, near, tolerance=0.5)
    assert out.goal_moved and out.goal_point == nearest and out.result.goal_point == nearest
    assert gaps[k] > 0 and np.array_equal(out.xy[-1], points_to_world([tuple(nearest)], g)[0])
    with pytest.raises(InputError, match="no reachable free point is within the tolerance of 0.01 m"):
        plan_poses(prepared, config(), START, near, tolerance=0.01)


def test_a_start_in_the_inflation_or_an_obstacle_is_refused(prepared):
    g, filled = prepared.scene.grid, prepared.scene.filled
    inflated = np.argwhere(g.occupancy & ~filled.occupancy)[0]  # a cell blocked only by the inflation
    xy = tuple(g.points_to_world(np.array([[inflated[1] + 0.5, inflated[0] + 0.5]]))[0])
    with pytest.raises(InputError, match="lies within robot_radius of an obstacle"):
        plan_poses(prepared, config(), (*xy, 0.0), GOAL)
    with pytest.raises(InputError, match=r"start \(-9.950, -9.950\) lies in an obstacle"):
        plan_poses(prepared, config(), (-9.95, -9.95, 0.0), GOAL)
    with pytest.raises(InputError, match=r"start \(50.000, 0.000\) is off the map"):
        plan_poses(prepared, config(), (50.0, 0.0, 0.0), GOAL)


def test_the_same_point_is_one_pose(prepared):
    out = plan_poses(prepared, config(), START, START)
    assert len(out.xy) == 1 and out.yaw[0] == START[2]


def test_warm_up_plans_in_corner_mode():
    warm_up(config())  # a corner-mode run on the small map: no error
    warm_up(config(collision="touch", smooth="lqs"))
