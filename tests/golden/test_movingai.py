"""Golden test: "astar" (collision="strict") reproduces the MovingAI ``.scen`` optimal lengths.

The MAPF-benchmark scenario files list, per query, the optimal 8-neighbour length without corner cutting
(field 9). Every query of ``empty-8-8`` and of the four 32x32 maps is checked, and a deterministic
sample of 25 (spread over the length range, the longest included) of each larger map. "theta-star" is
checked against the same queries: never longer than the 8-neighbour optimum, never shorter than
"exact" (the visibility-graph optimum).

The data live outside the project, in ``../shared/data/movingai/mapf``; without them the tests skip.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import pytest

import bcaco
from bcaco.maps import ScenarioQuery, read_scen
from tests.helpers import missing_data_reason

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data"
MAPF = DATA / "movingai" / "mapf"

#: Maps whose every query is checked.
FULL = ["empty-8-8", "random-32-32-10", "random-32-32-20", "room-32-32-4", "maze-32-32-2"]
#: Larger maps: a sample of their queries.
SAMPLED = ["random-64-64-20", "room-64-64-8", "den312d", "lak303d", "Berlin_1_256"]
SAMPLE_SIZE = 25
TOL = 1e-4


@cache
def load(name: str) -> tuple[bcaco.GridMap, tuple[ScenarioQuery, ...]]:
    """The map and the queries of both scenario files (random-1 then even-1)."""
    folder = MAPF / name
    if not folder.is_dir():
        pytest.skip(missing_data_reason(folder))
    grid = bcaco.load_map(folder / f"{name}.map")
    queries: list[ScenarioQuery] = []
    for kind in ("random", "even"):
        queries += read_scen(folder / f"{name}-{kind}-1.scen")
    assert queries, f"no queries in {folder}"
    return grid, tuple(queries)


def sample(queries: tuple[ScenarioQuery, ...], k: int = SAMPLE_SIZE) -> list[ScenarioQuery]:
    """``k`` queries evenly spaced in the order of their optimal length; the longest is always in."""
    order = sorted(range(len(queries)), key=lambda i: (queries[i].optimal_length, i))
    picks = np.unique(np.linspace(0, len(order) - 1, min(k, len(order))).round().astype(int))
    return [queries[order[i]] for i in picks]


def check_path(grid: bcaco.GridMap, q: ScenarioQuery, res: bcaco.PlanResult, collision: str) -> None:
    """The path joins start and goal, every segment is free, and its length is its segments' sum."""
    assert res, f"{q}: {res.status} {res.message}"
    assert res.path[0] == q.start and res.path[-1] == q.goal
    assert bcaco.path_is_free(grid.occupancy, res.path, collision), f"{q}: path collides"
    p = np.array(res.path, dtype=float)
    assert res.length == pytest.approx(float(np.hypot(*np.diff(p, axis=0).T).sum()), abs=1e-9)


def check_astar(name: str, queries) -> None:
    grid, _ = load(name)
    bad = []
    for q in queries:
        res = bcaco.plan(grid, q.start, q.goal, planner="astar", collision="strict")
        check_path(grid, q, res, "strict")
        if abs(res.length - q.optimal_length) > TOL:
            bad.append((q.start, q.goal, q.optimal_length, res.length))
    assert not bad, f"{name}: {len(bad)} of {len(queries)} lengths differ, e.g. {bad[:3]}"


@pytest.mark.parametrize("name", FULL)
def test_astar_reproduces_every_query(name):
    _, queries = load(name)
    check_astar(name, queries)


@pytest.mark.parametrize("name", SAMPLED)
def test_astar_reproduces_sampled_queries(name):
    _, queries = load(name)
    picked = sample(queries)
    assert picked[-1].optimal_length == max(q.optimal_length for q in queries)
    check_astar(name, picked)


def test_sample_is_deterministic_and_spread():
    _, queries = load("Berlin_1_256")
    a, b = sample(queries), sample(queries)
    assert a == b and len(a) == SAMPLE_SIZE
    assert len({q.bucket for q in a}) >= SAMPLE_SIZE // 2


@pytest.mark.parametrize("name", FULL[1:] + SAMPLED)
def test_theta_star_never_longer_than_astar(name):
    grid, queries = load(name)
    for q in sample(queries, SAMPLE_SIZE):
        res = bcaco.plan(grid, q.start, q.goal, planner="theta-star", collision="strict")
        check_path(grid, q, res, "strict")
        astar = bcaco.plan(grid, q.start, q.goal, planner="astar", collision="strict")
        assert res.length <= astar.length + 1e-9, f"{q}: theta-star {res.length} > astar {astar.length}"


@pytest.mark.parametrize("collision", ["strict", "touch"])
@pytest.mark.parametrize("name", FULL[1:])
def test_theta_star_never_shorter_than_exact(name, collision):
    grid, queries = load(name)
    for q in sample(queries, 8):
        theta = bcaco.plan(grid, q.start, q.goal, planner="theta-star", collision=collision)
        exact = bcaco.plan(grid, q.start, q.goal, planner="exact", collision=collision)
        astar = bcaco.plan(grid, q.start, q.goal, planner="astar", collision=collision)
        check_path(grid, q, theta, collision)
        check_path(grid, q, exact, collision)
        assert exact.length <= theta.length + 1e-9 <= astar.length + 2e-9
