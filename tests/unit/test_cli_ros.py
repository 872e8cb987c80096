"""The ROS 2 parts of the command line (issue 13): a bag as the map (``--topic``, ``--bag-index``), the
planned path into a bag (``--path-bag``), and ``bcaco ros-node`` handing its arguments to the node."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bcaco.cli import main
from bcaco.maps.map_server import read_ros_occupancy, ros_map_path
from tests.helpers import assert_input_error, run_cli

pytest.importorskip("rosbags", reason="rosbags (the 'bags' extra) is not installed")

from bcaco.maps.bags import bag_topics, read_path_bag  # noqa: E402
from bcaco.maps.ros_messages import msg_from_grid  # noqa: E402
from tests.unit.test_bags import KIT, OG, write_bag  # noqa: E402

PLAN = ["--cell-size", "0.1", "--robot-radius", "0.1", "--start-world=-2.0,-0.5", "--goal-world=2.0,0.5"]


@pytest.fixture(scope="module")
def map_bag(tmp_path_factory):
    ros = read_ros_occupancy(ros_map_path("tb3_sandbox"))
    small = ros.to_grid().with_(name="other")
    msgs = [
        ("/map", OG, msg_from_grid(ros.to_grid(), (1, 0), "map", KIT, unknown=ros.unknown), 10**9),
        ("/other", OG, msg_from_grid(small, (2, 0), "map", KIT, unknown=ros.unknown), 2 * 10**9),
    ]
    return write_bag(tmp_path_factory.mktemp("cli_bags") / "tb3", msgs, "mcap")


@pytest.mark.parametrize("smooth", ["none", "lqs"])
def test_plan_on_a_bag_writes_the_path_into_a_bag(capsys, tmp_path, map_bag, smooth):
    out = tmp_path / "plan.mcap"
    code, stdout, err = run_cli(
        capsys, "plan", str(map_bag), "--topic", "/map", *PLAN, "--planner", "theta-star", "--smooth", smooth,
        "--path-bag", str(out), "--json", "-",
    )  # fmt: skip
    assert code == 0, err
    data = json.loads(stdout)
    plan = read_path_bag(out, "/plan")
    assert plan.frame_id == "map"
    np.testing.assert_allclose(plan.xy, np.array(data["path_world"]), atol=1e-9)
    assert bag_topics(out) == (
        {"/plan": "nav_msgs/msg/Path"}
        if smooth == "none"
        else {"/plan": "nav_msgs/msg/Path", "/plan_smoothed": "nav_msgs/msg/Path"}
    )
    if smooth == "lqs":
        sm = read_path_bag(out, "/plan_smoothed")
        assert len(sm) == len(data["smoothed"]["points"])


def test_plan_on_a_bag_is_the_same_as_on_the_map_file(capsys, map_bag):
    args = [*PLAN, "--planner", "theta-star", "--json", "-"]
    code, from_bag, err = run_cli(capsys, "plan", str(map_bag), "--topic", "/map", "--bag-index", "0", *args)
    assert code == 0, err
    code, from_yaml, err = run_cli(capsys, "plan", "ros:tb3_sandbox", *args)
    assert code == 0, err
    a, b = json.loads(from_bag), json.loads(from_yaml)
    assert a["path"] == b["path"] and a["length"] == b["length"]


def test_bag_options_errors(capsys, map_bag, tmp_path):
    code, _, err = run_cli(capsys, "plan", str(map_bag), *PLAN)  # two OccupancyGrid topics: name one
    assert_input_error(code, err, "/map", "/other")
    code, _, err = run_cli(
        capsys, "plan", "literature:g20_classic", "--start", "0,0", "--goal", "1,1", "--topic", "/m"
    )
    assert_input_error(code, err, "--topic and --bag-index apply to ROS 2 bags")
    code, _, err = run_cli(
        capsys, "plan", "literature:g20_classic", "--start", "0,0", "--goal", "19,19", "--path-bag",
        str(tmp_path / "p.mcap"),
    )  # fmt: skip
    assert_input_error(code, err, "--path-bag needs world coordinates")


def test_ros_node_subcommand_hands_its_arguments_to_the_node(capsys):
    pytest.importorskip("rclpy", reason="rclpy (the 'ros' extra) is not installed")
    assert main(["ros-node", "--bogus"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: bcaco ros-node: unrecognized arguments: --bogus") and err.count("\n") == 1
