"""The replanning loop's decisions without ROS (:mod:`bcaco.ros.replan`): projection onto a path, the exact
free test of what is left of it, keep / replan, improvements, failures reported once, goals reached."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

import bcaco
from bcaco.errors import InputError
from bcaco.maps.ros_messages import MessageKit, msg_from_grid
from bcaco.ros.planning import config_from_values, plan_poses, prepare_map
from bcaco.ros.replan import (
    CurrentPlan,
    Pose2D,
    Replanner,
    loop_config_from_values,
    polyline_length,
    project,
    remaining,
    remaining_free,
    status_json,
)

KIT = MessageKit(lambda t: lambda **f: SimpleNamespace(**f), np.asarray, "ns")


def _prepared(occ: np.ndarray, seq: int, config):
    """``occ`` as a ROS map message at 0.1 m from the origin, prepared by the node's rule."""
    grid = bcaco.GridMap(occ, resolution=0.1, origin=(0.0, 0.0, 0.0))
    return prepare_map(msg_from_grid(grid, (0, 0), "map", KIT), config, seq)


def test_project_finds_the_nearest_point_and_the_rest_of_the_path():
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    p = project(xy, (0.6, 0.3))
    assert p.index == 0 and p.point == (0.6, 0.0) and p.distance == pytest.approx(0.3)
    assert np.allclose(remaining(xy, p), [[0.6, 0.0], [1.0, 0.0], [1.0, 1.0]])
    assert polyline_length(remaining(xy, p)) == pytest.approx(1.4)
    assert project(xy, (1.2, 0.9)).index == 1


@pytest.mark.parametrize("vertices", ["centres", "corners"])
def test_keep_a_free_path_replan_a_blocked_one(vertices):
    config = config_from_values({"planner": "theta-star", "vertices": vertices})
    occ = np.zeros((20, 30), dtype=bool)
    first = _prepared(occ, 1, config)
    r = Replanner()
    r.set_map(1)
    assert r.reason("goal", first, config) is None  # no goal, no pose yet
    r.set_goal(Pose2D(2.55, 1.05))
    assert r.reason("goal", first, config) is None  # no pose yet
    r.set_pose(Pose2D(0.25, 1.05))
    assert r.reason("pose", first, config) == "goal"
    out = plan_poses(first, config, (0.25, 1.05, 0.0), (2.55, 1.05, 0.0))
    r.planned(CurrentPlan(out.xy, r.goal_seq, out, 1))
    assert r.reason("periodic", first, config) is None
    elsewhere = occ.copy()
    elsewhere[2:5, 2:5] = True  # far from the straight path along y = 1.05 m (row 9)
    assert r.reason("map", _prepared(elsewhere, 2, config), config) is None
    across = occ.copy()
    across[5:15, 20] = True  # across it, ahead of the robot
    assert r.reason("map", _prepared(across, 3, config), config) == "blocked"
    behind = occ.copy()
    behind[5:15, 1] = True  # behind the robot (x = 0.15 m): what is left is free
    r.set_pose(Pose2D(0.5, 1.05))
    assert r.reason("map", _prepared(behind, 4, config), config) is None
    assert remaining_free(first, config, np.array([[50.0, 0.0]])) is False  # off the map


def test_improvements_failures_and_goals_reached():
    config = config_from_values({"planner": "theta-star"})
    prepared = _prepared(np.zeros((20, 30), dtype=bool), 1, config)
    r = Replanner(improve_ratio=0.1, goal_tolerance=0.2)
    r.set_map(1)
    r.set_goal(Pose2D(2.55, 1.05))
    r.set_pose(Pose2D(0.25, 1.05))
    detour = np.array([[0.25, 1.05], [1.4, 1.85], [2.55, 1.05]])
    out = plan_poses(prepared, config, (0.25, 1.05, 0.0), (2.55, 1.05, 0.0))
    r.planned(CurrentPlan(detour, r.goal_seq, out, 1))
    assert r.reason("periodic", prepared, config) == "improve"
    assert r.improves(out.xy)  # 2.3 m against 2.8 m
    assert not r.improves(detour)
    # a failure is logged once, up to its numbers, and retried on a new map or a new pose
    r.set_goal(Pose2D(9.0, 9.0))
    assert r.reason("goal", prepared, config) == "goal"
    assert r.failed("goal (9.000, 9.000) is off the map", 1) is True
    r.set_pose(Pose2D(0.3, 1.05))
    assert r.reason("periodic", prepared, config) == "periodic"
    assert r.failed("goal (9.001, 9.000) is off the map", 1) is False
    assert r.reason("periodic", prepared, config) is None  # no new pose since
    assert r.reason("map", _prepared(np.zeros((20, 30), dtype=bool), 2, config), config) == "map"
    r.set_goal(Pose2D(0.35, 1.05))
    r.set_pose(Pose2D(0.3, 1.0))
    assert r.reached() and r.goal is None
    assert r.reason("periodic", prepared, config) is None


def test_loop_parameters_are_checked():
    assert loop_config_from_values({}).replan_hz == 1.0
    for bad, needle in [
        ({"replan_hz": -1.0}, "parameter replan_hz must be a number"),
        ({"improve_ratio": 2.0}, "parameter improve_ratio must be a number in [0, 1]"),
        ({"warm_start": 1}, "parameter warm_start must be true or false"),
        ({"markers": "all"}, "parameter markers must be path or walks"),
        ({"pose_topic": "gps"}, "parameter pose_topic must be amcl_pose or odom"),
    ]:
        with pytest.raises(InputError, match=needle.replace("[", r"\[").replace("]", r"\]")):
            loop_config_from_values(bad)


def test_status_is_json_with_the_contract_fields():
    config = config_from_values({"planner": "theta-star"})
    prepared = _prepared(np.zeros((20, 30), dtype=bool), 1, config)
    out = plan_poses(prepared, config, (0.25, 1.05, 0.0), (2.55, 1.05, 0.0))
    status = json.loads(status_json(out, "goal", 3.0, out.xy))
    assert {"planner", "length", "time", "iterations", "reason"} <= set(status)
    assert status["planner"] == "theta-star" and status["reason"] == "goal"
    assert status["length"] == pytest.approx(2.3)
