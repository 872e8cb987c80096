"""Where cell costs come from (issue 16): Nav2 inflation, OccupancyGrid values, the command line, JSON."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import bcaco
from bcaco.errors import InputError
from bcaco.geometry import path_cost
from bcaco.maps import GridMap, inflation_costs
from bcaco.maps.convert import fill_grid
from bcaco.maps.map_server import read_ros_occupancy, read_ros_yaml
from bcaco.maps.occupancy import grid_from_occupancy
from bcaco.maps.pipeline import prepare
from bcaco.results import read_json, result_from_dict, result_to_dict
from tests.helpers import assert_input_error, random_grid, run_cli
from tests.unit.test_ros_maps import ros_pgm


def reference_inflation(occ: np.ndarray, res: float, r_in: float, r_out: float, f: float) -> np.ndarray:
    """Brute force: every cell against every obstacle cell, centre to centre."""
    obstacles = np.argwhere(occ)
    out = np.zeros(occ.shape)
    for r in range(occ.shape[0]):
        for c in range(occ.shape[1]):
            if occ[r, c]:
                out[r, c] = 1.0
                continue
            d = res * min(math.hypot(r - a, c - b) for a, b in obstacles) if len(obstacles) else math.inf
            out[r, c] = 1.0 if d <= r_in else (math.exp(-f * (d - r_in)) if d <= r_out else 0.0)
    return out


@pytest.mark.parametrize("seed", range(5))
def test_inflation_costs_match_a_brute_force_distance(seed):
    rng = np.random.default_rng(seed)
    occ = random_grid(rng, 13, 17, 0.08)
    occ[0, 0] = True
    res, r_in, r_out, f = 0.05, [0.0, 0.1, 0.07, 0.3, 0.0][seed], 0.55, [10.0, 3.0, 25.0, 1.0, 0.0][seed]
    got = inflation_costs(GridMap(occ, resolution=res), r_in, r_out, f)
    assert np.allclose(got, reference_inflation(occ, res, r_in, r_out, f), rtol=0, atol=1e-12)
    assert got.min() >= 0.0 and got.max() <= 1.0


def test_inflation_costs_edges_and_errors():
    empty = GridMap(np.zeros((3, 4), bool), resolution=0.1)
    assert inflation_costs(empty, 0.0, 0.55, 10.0).tolist() == np.zeros((3, 4)).tolist()
    with pytest.raises(InputError, match="has no resolution"):
        inflation_costs(GridMap(np.zeros((2, 2), bool)), 0.0, 0.5, 10.0)
    for bad in (-0.1, math.inf, "x"):
        with pytest.raises(InputError, match="inflation_radius must be"):
            inflation_costs(empty, 0.0, bad, 10.0)
    assert inflation_costs(GridMap([[1, 0, 0]], resolution=1.0), 1.0, 0.5, 10.0).tolist() == [[1, 1, 0]]


def test_occupancy_grid_values_become_costs():
    # bottom row first: values 0, 30, 98, 99 (lethal 100), 100, -1
    data = [0, 30, 98, 99, 100, -1]
    plain = grid_from_occupancy(data, 6, 1, 0.05, lethal_threshold=100)
    assert plain.cost is None
    g = grid_from_occupancy(data, 6, 1, 0.05, lethal_threshold=100, costs=True)
    assert g.occupancy.tolist() == [[False, False, False, False, True, True]]
    assert g.cost.tolist() == [[0.0, 0.3, 0.98, 0.99, 0.0, 0.0]]
    costmap = grid_from_occupancy(data, 6, 1, 0.05, lethal_threshold=99, costs=True)  # Nav2's costmap
    assert costmap.occupancy.tolist() == [[False, False, False, True, True, True]]
    assert costmap.cost.tolist() == [[0.0, 0.3, 0.98, 0.0, 0.0, 0.0]]


def test_scale_mode_map_values_become_costs(tmp_path):
    path = ros_pgm(tmp_path, [[0, 150, 254, 200]], mode="scale")
    data = read_ros_occupancy(path).data.astype(int).tolist()  # [[100, 47, 0, v]]
    g = read_ros_yaml(path, costs=True)
    assert g.occupancy.tolist() == [[True, False, False, False]]
    assert g.cost.tolist() == [[0.0, data[0][1] / 100, 0.0, data[0][3] / 100]]
    assert read_ros_yaml(path).cost is None


def test_filling_keeps_the_largest_cost_of_a_cell():
    g = GridMap(np.zeros((4, 4), bool), resolution=0.05, cost=np.arange(16).reshape(4, 4) / 16)
    coarse = fill_grid(g, cell_size=0.1)
    assert coarse.cost.tolist() == [[5 / 16, 7 / 16], [13 / 16, 15 / 16]]


def test_prepare_inflation_uses_the_robot_radius_as_inscribed_radius():
    occ = np.zeros((1, 12), bool)
    occ[0, 0] = True
    g = GridMap(occ, resolution=0.1)
    scene = prepare(g, robot_radius=0.15, inflation_radius=0.5, cost_scaling=10.0)
    d = 0.1 * np.arange(12)
    want = np.where(d <= 0.15, 1.0, np.where(d <= 0.5, np.exp(-10 * (d - 0.15)), 0.0))
    assert np.allclose(scene.grid.cost[0], want, atol=1e-12)
    # the robot radius inflates (centre to the obstacle square: cell 2 is 0.15 m from it)
    assert scene.grid.occupancy[0].tolist() == [True, True, True] + [False] * 9
    assert "inflation 0.5 m, scaling 10/m, inscribed 0.15 m" in scene.describe()
    with pytest.raises(InputError, match="give --inflation-radius"):
        prepare(g, cost_scaling=3.0)


def test_json_round_trip_with_costs(tmp_path):
    g = GridMap(np.zeros((3, 5), bool), cost=np.full((3, 5), 0.5))
    r = bcaco.plan(g, (0, 0), (2, 4), planner="exact", cost_weight=2.0)
    d = result_to_dict(r)
    assert d["cost"] == pytest.approx(2 * r.length) and d["cost_weight"] == 2.0
    back = result_from_dict(json.loads(json.dumps(d)))
    assert back.cost == r.cost and back.cost_weight == 2.0
    old = {k: v for k, v in d.items() if k not in ("cost", "cost_weight")}  # a result from before issue 16
    assert result_from_dict(old).cost == r.length


# -- the command line ---------------------------------------------------------------------------------


def test_cli_plan_with_inflation_costs(capsys, tmp_path):
    out = tmp_path / "r.json"
    code, stdout, err = run_cli(
        capsys, "plan literature:g20_classic --start 0,0 --goal 19,19 --collision touch --planner exact",
        "--resolution 0.1 --inflation-radius 0.3 --json", out,
    )  # fmt: skip
    assert code == 0, err
    data = json.loads(out.read_text())
    assert data["cost_weight"] == 3.0  # the default with costs
    assert "cost              " in stdout and "costs             inflation 0.3 m" in stdout
    grid = bcaco.maps.literature("g20_classic").with_(resolution=0.1)
    field = 1.0 + 3.0 * inflation_costs(grid, 0.0, 0.3, 10.0)
    assert data["cost"] == pytest.approx(path_cost(field, data["path"]), rel=1e-12)
    plain = bcaco.plan(grid, (0, 0), (19, 19), planner="exact", collision="touch")
    assert data["cost"] < path_cost(field, plain.path)
    code, _, err = run_cli(
        capsys, "plan literature:g20_classic --start 0,0 --goal 19,19 --collision touch --planner exact",
        "--resolution 0.1 --inflation-radius 0.3 --cost-weight 0 --json", out,
    )  # fmt: skip
    assert code == 0 and json.loads(out.read_text())["cost"] == plain.length


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        ("--cost-weight 2", ("--cost-weight 2", "has no costs", "--inflation-radius")),
        ("--inflation-radius 0.5", ("--inflation-radius is in metres", "has no resolution")),
        ("--cost-scaling 3", ("give --inflation-radius",)),
        ("--costs", ("--costs applies to ROS maps",)),
        ("--cost-weight -1", ("--cost-weight", "expected a number >= 0")),
    ],
)
def test_cli_cost_options_refuse_bad_input(capsys, args, fragments):
    code, _, err = run_cli(
        capsys, "plan literature:g20_classic --start 0,0 --goal 19,19 --planner astar", args
    )
    assert_input_error(code, err, *fragments)


def test_cli_plot_draws_the_cost_heat_map(capsys, tmp_path):
    from bcaco.viz.plotting import plot_result

    g = GridMap(np.zeros((6, 8), bool), resolution=0.1, cost=np.linspace(0, 1, 48).reshape(6, 8))
    r = bcaco.plan(g, (0, 0), (5, 7), planner="exact", cost_weight=1.0)
    ax = plot_result(g, r, costs=g.cost)
    assert [im.get_gid() for im in ax.images] == [None, "costs"]
    assert "cost" in ax.get_title()
    assert [im.get_gid() for im in plot_result(g, r).images] == [None]
    png = tmp_path / "p.png"
    code, _, err = run_cli(
        capsys, "plan literature:g20_classic --start 0,0 --goal 19,19 --collision touch --planner astar",
        "--resolution 0.1 --inflation-radius 0.3 --plot", png, "--scene-plot", tmp_path / "s.png",
    )  # fmt: skip
    assert code == 0, err
    assert png.stat().st_size > 0 and (tmp_path / "s.png").stat().st_size > 0


def test_cli_json_reads_back(capsys, tmp_path):
    out = tmp_path / "r.json"
    code, _, err = run_cli(
        capsys, "plan ros:tb3_sandbox --start-world=-2,-0.5 --goal-world 2,0.5 --planner theta-star",
        "--inflation-radius 0.55 --cost-weight 3 --json", out,
    )  # fmt: skip
    assert code == 0, err
    r = read_json(out)
    assert r.cost_weight == 3.0 and r.cost > r.length
