"""The planner node's logic without ROS (``bcaco.ros.planning``): parameters, map preparation, requests.

Messages are namespaces built by a kit (as rclpy's or rosbags' would be); the map is tb3_sandbox at 0.1 m
cells and a 0.1 m robot radius, prepared by the node and independently by ``bcaco.maps.pipeline.prepare``.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import bcaco
from bcaco.errors import InputError
from bcaco.geometry.graph import DEFAULT_MEMORY_LIMIT, components
from bcaco.maps import read_ros_occupancy
from bcaco.maps.map_server import ros_map_path
from bcaco.maps.pipeline import prepare
from bcaco.maps.ros_messages import MessageKit, msg_from_grid
from bcaco.maps.world import cell_centres, headings, points_to_world
from bcaco.planners.base import PLANNERS, get_planner
from bcaco.ros.node import PARAMETERS, build_parser
from bcaco.ros.planning import NodeConfig, config_from_values, parse_params, plan_poses, prepare_map

KIT = MessageKit(lambda t: lambda **f: SimpleNamespace(**f), np.asarray, "ns")
START, GOAL = (-2.0, -0.5, 0.0), (1.5, 0.5, 1.0)


@pytest.fixture(scope="module")
def tb3_msg():
    ros = read_ros_occupancy(ros_map_path("tb3_sandbox"))
    return msg_from_grid(ros.to_grid(), (1, 2), "map", KIT, unknown=ros.unknown)


@pytest.fixture(scope="module")
def config():
    return config_from_values({"planner": "theta-star", "cell_size": 0.1, "robot_radius": 0.1})


@pytest.fixture(scope="module")
def prepared(tb3_msg, config):
    return prepare_map(tb3_msg, config, seq=3)


# -- parameters ---------------------------------------------------------------------------------------


def test_defaults_match_the_declared_parameters():
    assert config_from_values({}) == NodeConfig()
    assert config_from_values(PARAMETERS) == NodeConfig()
    c = NodeConfig()
    assert (c.planner, c.collision, c.smooth, c.unknown, c.lethal_threshold) == (
        "bc-aco", "strict", "none", "obstacle", 65,
    )  # fmt: skip
    assert (c.cell_size, c.robot_radius, c.seed, c.memory_limit) == (None, None, None, DEFAULT_MEMORY_LIMIT)
    assert config_from_values({}, costmap=True).lethal_threshold == 99
    assert config_from_values({"lethal_threshold": 100}, costmap=True).lethal_threshold == 100


def test_values_are_converted():
    c = config_from_values(
        {
            "params": ["iterations=7", " alpha = 2 "],
            "cell_size": 1,
            "memory_limit": 0,
            "seed": 4,
            "smooth": "LQS",
        }
    )
    assert c.params == (("iterations", "7"), ("alpha", "2"))
    assert (c.cell_size, c.memory_limit, c.seed, c.smooth) == (1.0, None, 4, "lqs")
    assert config_from_values({"memory_limit": 1.5}).memory_limit == int(1.5 * 2**20)
    assert parse_params("iterations=3") == (("iterations", "3"),)
    assert parse_params(None) == parse_params([]) == ()
    assert parse_params(("a=1", " b = x=y ")) == (("a", "1"), ("b", "x=y"))


@pytest.mark.parametrize(
    ("values", "needle"),
    [
        ({"planner": "nope"}, "parameter planner: unknown planner 'nope'; valid planners: aco,"),
        ({"params": ["iterations"]}, "parameter params: 'iterations' is not KEY=VALUE"),
        ({"params": ["a=1", "a=2"]}, "parameter params: a given twice (a=1 and a=2)"),
        ({"params": ["bogus=1"]}, "parameter params: bc-aco: unknown parameter 'bogus'"),
        (
            {"params": 5},
            "parameter params must be KEY=VALUE strings (e.g. params:=\"['iterations=100']\"), got 5",
        ),
        ({"params": True}, "parameter params must be KEY=VALUE strings"),
        ({"params": 1.5}, "parameter params must be KEY=VALUE strings"),
        ({"params": [1, 2]}, "parameter params: '1' is not KEY=VALUE"),
        ({"params": ["patience=0"]}, "parameter params: bc-aco: parameter patience=0 is out of range"),
        ({"params": ["patience=2.5"]}, "parameter params: bc-aco: parameter patience must be an integer"),
        (
            {"planner": "astar", "params": ["patience=3"]},
            "parameter params: astar: unknown parameter 'patience'",
        ),
        ({"params": ["iterations=-3"]}, "parameter params:"),
        ({"collision": "loose"}, "parameter collision must be strict or touch"),
        ({"smooth": "spline"}, "parameter smooth must be one of lqs, bspline, none"),
        ({"unknown": "maybe"}, "parameter unknown must be obstacle or free"),
        ({"lethal_threshold": 0}, "parameter lethal_threshold must be an integer 1..254"),
        ({"lethal_threshold": 65.0}, "parameter lethal_threshold must be an integer 1..254"),
        ({"cell_size": -0.1}, "parameter cell_size must be a number >= 0"),
        ({"robot_radius": "0.1"}, "parameter robot_radius must be a number >= 0"),
        ({"memory_limit": -1.0}, "parameter memory_limit must be MiB >= 0"),
        ({"seed": -2}, "parameter seed must be an integer >= 0"),
        ({"seed": 1.5}, "parameter seed must be an integer >= 0"),
        ({"x_safe": 0.0}, "parameter x_safe must be a positive"),
    ],
)
def test_bad_parameters(values, needle):
    with pytest.raises(InputError) as exc:
        config_from_values(values)
    assert needle in str(exc.value) and "\n" not in str(exc.value)


ITERATIVE = sorted(n for n in PLANNERS if "patience" in {s.name for s in get_planner(n).Params.specs()})


def test_every_iterative_planner_has_patience():
    assert {"aco", "iaco", "bc-aco", "tdi-msaco"} <= set(ITERATIVE)


@pytest.mark.parametrize("planner", ITERATIVE)
@pytest.mark.parametrize(("text", "value"), [("3", 3), ("none", None), ("None", None), (" 1e1 ", 10)])
def test_patience_is_a_planner_parameter_like_any_other(planner, text, value):
    """``params:="['patience=N']"`` (an int, or none): the string reaches the planner's ``Params``."""
    c = config_from_values({"planner": planner, "params": [f"patience={text}"]})
    assert c.params == (("patience", text.strip()),)
    assert get_planner(planner).Params.from_mapping(dict(c.params)).to_dict()["patience"] == value
    assert f"planner {planner} (patience={text.strip()})," in c.describe()


def test_patience_stops_a_plan_early(prepared):
    values = {"planner": "bc-aco", "cell_size": 0.1, "robot_radius": 0.1, "seed": 3}
    full = config_from_values({**values, "params": ["iterations=60"]})
    short = config_from_values({**values, "params": ["iterations=60", "patience=2"]})
    a, b = plan_poses(prepared, full, START, GOAL).result, plan_poses(prepared, short, START, GOAL).result
    assert b.stats.get("stopped") == "patience" and b.iterations < a.iterations == 60
    assert b.history == a.history[: b.iterations]  # the same run, cut


def test_node_arguments():
    assert build_parser().parse_args(["--costmap"]).costmap is True
    assert build_parser().parse_args([]).costmap is False
    with pytest.raises(InputError, match="unrecognized arguments: --nope"):
        build_parser().parse_args(["--nope"])


# -- the map ------------------------------------------------------------------------------------------


def test_prepared_map_is_the_pipeline_grid(prepared):
    expected = prepare(bcaco.load_map("ros:tb3_sandbox"), cell_size=0.1, robot_radius=0.1).grid
    assert prepared.scene.grid == expected
    assert prepared.scene.grid.shape == (192, 192) and prepared.scene.grid.resolution == 0.1
    assert (prepared.frame_id, prepared.stamp_ns, prepared.seq) == ("map", 10**9 + 2, 3)
    assert "192x192 at 0.1 m" in prepared.describe()


def test_unusable_maps(tb3_msg):
    with pytest.raises(InputError, match="not a whole number"):
        prepare_map(tb3_msg, config_from_values({"cell_size": 0.12}))
    with pytest.raises(InputError, match="no free cell"):
        prepare_map(tb3_msg, config_from_values({"robot_radius": 50.0}))


# -- requests -----------------------------------------------------------------------------------------


def cells_of(grid, xy):
    return [grid.world_to_cell((float(x), float(y))) for x, y in xy]


def test_plan_poses_starts_and_ends_at_the_requested_poses(prepared, config):
    g = prepared.scene.grid
    out = plan_poses(prepared, config, START, GOAL, 0.0, "map", "")
    assert tuple(out.xy[0]) == START[:2] and tuple(out.xy[-1]) == GOAL[:2]
    assert out.yaw[-1] == GOAL[2] and not out.goal_moved
    ref = bcaco.plan(g, g.world_to_cell(START[:2]), g.world_to_cell(GOAL[:2]), planner="theta-star")
    assert out.result.path == ref.path
    centres = points_to_world(cell_centres(ref.path), g)
    assert np.array_equal(out.xy[1:-1], centres[1:-1])  # the path's cell centres in between
    assert np.allclose(out.yaw[:-1], headings(out.xy)[:-1])
    cells = cells_of(g, out.xy)
    assert cells == list(ref.path)
    assert bcaco.path_is_free(g.occupancy, cells, "strict")


def test_smoothed_poses(prepared, tb3_msg):
    config = config_from_values(
        {"planner": "theta-star", "cell_size": 0.1, "robot_radius": 0.1, "smooth": "lqs"}
    )
    out = plan_poses(prepared, config, START, GOAL)
    assert len(out.xy) > len(out.result.path)
    assert tuple(out.xy[0]) == START[:2] and tuple(out.xy[-1]) == GOAL[:2]


def test_tolerance_moves_a_blocked_goal_to_the_nearest_reachable_free_cell(prepared, config):
    g = prepared.scene.grid
    start = g.world_to_cell(START[:2])
    labels = components(g.occupancy, "strict")
    reach = np.argwhere(labels == labels[start])
    centres = points_to_world(cell_centres(reach), g)
    # a blocked point just outside the reachable area: 0.25 m beyond its easternmost cell centre
    east = centres[np.argmax(centres[:, 0])]
    goal = (float(east[0]) + 0.25, float(east[1]), 0.0)
    assert not g.is_free(g.world_to_cell(goal[:2]))
    with pytest.raises(InputError) as exc:
        plan_poses(prepared, config, START, goal, 0.0)
    assert "lies in" in str(exc.value) and "tolerance of 0 m" in str(exc.value)
    with pytest.raises(InputError, match="tolerance of 0.1 m"):
        plan_poses(prepared, config, START, goal, 0.1)
    out = plan_poses(prepared, config, START, goal, 0.5)
    d = np.hypot(centres[:, 0] - goal[0], centres[:, 1] - goal[1])
    assert out.goal_moved and math.isclose(float(np.hypot(*(out.xy[-1] - goal[:2]))), float(d.min()))
    assert out.goal == g.world_to_cell(tuple(out.xy[-1])) and g.is_free(out.goal)
    assert tuple(out.xy[-1]) == g.cell_to_world(out.goal)  # the moved goal's centre, not the request


@pytest.mark.parametrize(
    ("start", "goal", "frames", "needle"),
    [
        (START, GOAL, ("odom", "map"), "start is in frame 'odom', not the map frame 'map'"),
        (START, GOAL, ("", "base_link"), "goal is in frame 'base_link'"),
        (START, (50.0, 0.0, 0.0), ("map", "map"), "goal (50.000, 0.000) is off the map: x in [-10, 9.2]"),
        ((-9.95, -9.95, 0.0), GOAL, ("map", "map"), "start (-9.950, -9.950) lies in an obstacle"),
    ],
)
def test_bad_requests(prepared, config, start, goal, frames, needle):
    with pytest.raises(InputError) as exc:
        plan_poses(prepared, config, start, goal, 0.0, *frames)
    assert needle in str(exc.value) and "\n" not in str(exc.value)


def test_start_next_to_a_wall_is_inside_the_inflation(prepared, config):
    g, filled = prepared.scene.grid, prepared.scene.filled
    inflated_only = np.argwhere(~filled.occupancy & g.occupancy)
    cell = tuple(int(v) for v in inflated_only[0])
    xy = g.cell_to_world(cell)
    with pytest.raises(InputError, match="lies within robot_radius of an obstacle"):
        plan_poses(prepared, config, (*xy, 0.0), GOAL)


def test_an_empty_frame_matches_any(tb3_msg, config):
    msg = SimpleNamespace(header=SimpleNamespace(frame_id="", stamp=tb3_msg.header.stamp), info=tb3_msg.info,
                          data=tb3_msg.data)  # fmt: skip
    unnamed = prepare_map(msg, config)
    assert unnamed.frame_id == ""
    assert len(plan_poses(unnamed, config, START, GOAL, 0.0, "odom", "odom").xy) >= 2


def test_same_cell_and_negative_tolerance(prepared, config):
    g = prepared.scene.grid
    cx, cy = g.cell_to_world(g.world_to_cell(START[:2]))
    out = plan_poses(prepared, config, (cx, cy, 0.0), (cx + 0.02, cy, 0.5))
    assert out.xy.tolist() == [[cx, cy], [cx + 0.02, cy]] and out.yaw[-1] == 0.5
    assert len(plan_poses(prepared, config, (cx, cy, 0.0), (cx, cy, 0.5)).xy) == 1
    with pytest.raises(InputError, match="tolerance must be a number >= 0"):
        plan_poses(prepared, config, START, GOAL, -1.0)


def test_cost_weight_reads_a_costmaps_values_as_costs(tb3_msg):
    # A costmap: the tb3 map with its free cells near walls given the value 50 (Nav2's inflation).
    grid = bcaco.maps.ros_map("tb3_sandbox")
    near = prepare(grid, robot_radius=0.3).grid.occupancy & ~grid.occupancy
    msg = msg_from_grid(grid, (1, 2), "map", KIT)
    rows = np.asarray(msg.data, dtype=np.int8).reshape(grid.height, grid.width)[::-1].copy()
    rows[near] = 50
    msg.data = rows[::-1].reshape(-1)
    with pytest.raises(InputError, match="parameter cost_weight must be a number >= 0"):
        config_from_values({"cost_weight": -1.0})
    plain_cfg = config_from_values({"planner": "exact", "cell_size": 0.1})
    cfg = config_from_values({"planner": "exact", "cell_size": 0.1, "cost_weight": 3.0})
    assert plain_cfg.map_key != cfg.map_key
    plain, costed = prepare_map(msg, plain_cfg), prepare_map(msg, cfg)
    assert plain.scene.grid.cost is None
    assert (
        costed.scene.grid.cost.max() == 0.5
        and costed.scene.grid.occupancy.sum() == plain.scene.grid.occupancy.sum()
    )
    a = plan_poses(plain, plain_cfg, START, GOAL).result
    b = plan_poses(costed, cfg, START, GOAL).result
    assert a.cost_weight == 0.0 and b.cost_weight == 3.0
    field = 1.0 + 3.0 * costed.scene.grid.cost
    assert b.cost == bcaco.geometry.path_cost(field, b.path) < bcaco.geometry.path_cost(field, a.path)
