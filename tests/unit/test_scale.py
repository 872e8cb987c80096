"""Memory discipline, automatic candidate sets and pruning (issue 7)."""

from __future__ import annotations

import numpy as np
import pytest

import bcaco
from bcaco import GridMap, MemoryLimitError
from bcaco.errors import format_bytes
from bcaco.geometry import path_is_free
from bcaco.planners import PLANNERS
from bcaco.planners.bcaco import AUTO_MAX_STEP
from tests.helpers import shared_data

G20 = bcaco.maps.literature("g20_classic")


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_every_planner_estimates_memory_and_refuses_above_the_limit(name):
    problem = bcaco.make_problem(G20, (0, 0), (19, 19), "touch", memory_limit=1000)
    estimate = PLANNERS[name]().estimate_memory(problem)
    assert estimate > 1000
    with pytest.raises(MemoryLimitError) as err:
        bcaco.plan(G20, (0, 0), (19, 19), planner=name, seed=0, collision="touch", memory_limit=1000)
    assert err.value.estimate_bytes == estimate and err.value.limit_bytes == 1000
    assert f"{name} on this 20x20 map would need about {format_bytes(estimate)}" in str(err.value)
    ok = bcaco.plan(G20, (0, 0), (19, 19), planner=name, seed=0, collision="touch")
    assert ok.stats["memory_bytes"] == estimate


def test_dense_candidates_on_small_maps_lazy_and_bounded_on_large_ones():
    small = bcaco.plan(G20, (0, 0), (19, 19), seed=0, collision="touch")
    assert (small.params["candidates"], small.params["max_step"]) == ("dense", None)
    occ = np.zeros((70, 70), dtype=bool)  # 4900 nodes: the dense graph would need ~120 MB
    occ[10:60, 35] = True
    big = bcaco.plan(GridMap(occ), (35, 0), (35, 69), seed=0, iterations=5, ants=10)
    assert (big.params["candidates"], big.params["max_step"]) == ("lazy", AUTO_MAX_STEP)
    assert big and path_is_free(occ, big.path, "strict")
    assert np.abs(np.diff(np.array(big.path), axis=0)).max() <= AUTO_MAX_STEP
    assert big.stats["rows_computed"] < 4900, "rows are computed only where ants go"
    replay = bcaco.plan(GridMap(occ), (35, 0), (35, 69), seed=0, **big.params)
    assert replay.path == big.path


def test_prune_shortens_bcaco_node_count_on_the_paper_map():
    # 8-neighbour moves: many collinear cell centres and corners that a straight segment cuts
    raw = bcaco.plan(G20, (0, 0), (19, 19), seed=0, collision="touch", adaptive_step=False)
    pruned = bcaco.plan(G20, (0, 0), (19, 19), seed=0, collision="touch", adaptive_step=False, prune=True)
    assert raw.nodes == 30 and pruned.nodes == 12
    assert pruned.length < raw.length - 0.3
    assert pruned.stats["unpruned_nodes"] == 30 and pruned.history == raw.history


def test_bcaco_on_a_256_city_map():
    """Berlin_1_256 (47k free cells): lazy, radius-bounded candidates; a valid path, memory well bounded."""
    folder = shared_data("movingai", "mapf", "Berlin_1_256")
    grid = bcaco.load_map(folder / "Berlin_1_256.map")
    scen = bcaco.maps.read_scen(folder / "Berlin_1_256-even-1.scen")
    queries = sorted(scen, key=lambda q: q.optimal_length)
    query = queries[500]  # optimum ~200 cells
    res = bcaco.plan(grid, query.start, query.goal, seed=1)
    theta = bcaco.plan(grid, query.start, query.goal, planner="theta-star")
    assert res and path_is_free(grid.occupancy, res.path, "strict")
    assert res.params["candidates"] == "lazy"
    assert res.stats["memory_bytes"] < 2**30
    # theta-star is no lower bound (not optimal: walkback lets bc-aco beat it here); the straight line is
    straight = float(np.hypot(*np.subtract(query.start, query.goal)))
    assert straight <= res.length <= 1.15 * theta.length


def test_cli_prune_and_memory_limit(capsys):
    import json

    from bcaco.cli import main

    args = ["plan", "literature:g20_classic", "--start", "0,0", "--goal", "19,19", "--collision", "touch"]
    assert main([*args, "--seed", "0", "--param", "adaptive_step=false", "--prune", "--json", "-"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["nodes"] == 12 and data["stats"]["unpruned_nodes"] == 30 and data["stats"]["pruned"]
    assert main([*args, "--planner", "exact", "--memory-limit", "0.1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: exact on this 20x20 map would need about ")
    assert "memory limit of 102.4 KiB" in err
