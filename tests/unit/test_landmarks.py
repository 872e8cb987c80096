"""ALT landmarks for "astar" and "theta-star" (planners/landmarks.py): exact distances, farthest-first
choice, optimal A* paths with them, the cache and the memory estimate."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra

import bcaco
from bcaco.errors import InputError
from bcaco.geometry import path_cost, path_is_free
from bcaco.maps import GridMap
from bcaco.planners import PLANNERS, _grid, _search, landmarks
from bcaco.planners.problem import Problem
from tests.helpers import free_cells_pair, grids, shared_data
from tests.unit.test_cost_planners import random_case, reference_grid_graph


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("collision", ["strict", "touch"])
@pytest.mark.parametrize("weight", [0.0, 3.0])
def test_the_table_holds_each_landmarks_8_neighbour_distances_chosen_farthest_first(seed, collision, weight):
    occ, cost = random_case(seed, 13, 15)
    field = 1.0 + weight * cost
    m, index = reference_grid_graph(occ, field, collision)
    h, w = occ.shape
    first = 0  # cell (0, 0), free in every random_case
    k = 3
    kfield = _search.NO_FIELD if weight == 0.0 else field
    marks, cells = _grid.landmark_table(occ, int(collision == "strict"), kfield, first, k)
    assert marks.shape == (h * w, k)
    cell_of = {node: r * w + c for (r, c), node in index.items()}

    def distances(cell: int) -> np.ndarray:
        d = dijkstra(m, indices=index[(cell // w, cell % w)])
        out = np.full(h * w, np.inf)
        for node, cell_id in cell_of.items():
            out[cell_id] = d[node]
        return out

    near = distances(first)
    for j in range(k):
        want = distances(int(cells[j]))
        reached = np.isfinite(want)
        assert np.array_equal(np.isfinite(marks[:, j]), reached)
        np.testing.assert_allclose(marks[reached, j], want[reached], rtol=1e-12)
        assert near[cells[j]] == np.max(near[np.isfinite(near)])  # the farthest from the ones before
        assert cells[j] == int(np.flatnonzero(near == near[cells[j]])[0])  # ties: the lowest cell
        near = want if j == 0 else np.minimum(near, want)


@st.composite
def costed_queries(draw):
    occ = draw(grids(min_side=2, max_side=12, max_density=0.35))
    a, b = draw(free_cells_pair(occ))
    cost = draw(st.lists(st.floats(0.0, 1.0), min_size=occ.size, max_size=occ.size))
    return occ, np.array(cost).reshape(occ.shape), a, b


@settings(max_examples=40, deadline=None)
@given(costed_queries(), st.sampled_from(["strict", "touch"]), st.sampled_from([0.0, 2.5]), st.integers(1, 6))
def test_astar_with_landmarks_is_as_optimal_as_without(case, collision, weight, k):
    occ, cost, a, b = case
    grid = GridMap(occ, cost=cost)
    plain = bcaco.plan(grid, a, b, planner="astar", collision=collision, cost_weight=weight)
    alt = bcaco.plan(grid, a, b, planner="astar", collision=collision, cost_weight=weight, landmarks=k)
    assert alt.status == plain.status
    if plain:
        assert alt.cost == pytest.approx(plain.cost, rel=1e-12, abs=1e-12)
        assert path_is_free(occ, alt.path, collision) and alt.path[0] == a and alt.path[-1] == b
        if a != b:  # (start = goal is answered before any search)
            assert alt.stats["landmarks"] == k and alt.stats["expanded"] <= plain.stats["expanded"]


@pytest.mark.parametrize("k", range(1, 7))
def test_landmarks_on_open_ground_expand_what_plain_astar_does(k):
    """On an empty map every landmark bound is the octile distance up to rounding: the search keeps its
    exact keys and expands exactly what A* without landmarks does (hypothesis found a landmark bound one
    rounding above the octile distance that broke an exact tie: 7 expansions against 6)."""
    grid = GridMap(np.zeros((6, 11), dtype=bool))
    for goal in [(4, 5), (5, 10), (3, 7)]:
        plain = bcaco.plan(grid, (0, 0), goal, planner="astar", collision="strict")
        alt = bcaco.plan(grid, (0, 0), goal, planner="astar", collision="strict", landmarks=k)
        assert alt.path == plain.path and alt.stats["expanded"] == plain.stats["expanded"]


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("collision", ["strict", "touch"])
def test_theta_star_with_landmarks_stays_free_and_never_beats_exact(seed, collision):
    occ, cost = random_case(seed, 13, 15)
    grid = GridMap(occ, cost=cost)
    goal = (occ.shape[0] - 1, occ.shape[1] - 1)
    for weight in (0.0, 3.0):
        r = bcaco.plan(grid, (0, 0), goal, planner="theta-star", collision=collision, cost_weight=weight,
                       landmarks=4)  # fmt: skip
        exact = bcaco.plan(grid, (0, 0), goal, planner="exact", collision=collision, cost_weight=weight)
        assert r.status == exact.status
        if exact:
            assert path_is_free(occ, r.path, collision)
            assert r.cost == path_cost(1.0 + weight * cost, r.path) and r.cost >= exact.cost - 1e-9


def test_a_table_is_built_once_per_map_rule_and_weight_and_counted_in_the_memory_estimate():
    occ, cost = random_case(1, 13, 15)
    grid = GridMap(occ, cost=cost)
    problem = Problem(grid, (0, 0), (12, 14), cost_weight=3.0)
    planner = PLANNERS["astar"](landmarks=5)
    plain = PLANNERS["astar"]().estimate_memory(problem)
    assert not landmarks.cached(problem, 5)
    assert planner.estimate_memory(problem) == plain + 8 * 5 * occ.size + 8 * occ.size
    marks = landmarks.landmark_marks(problem, 5)
    assert landmarks.cached(problem, 5) and planner.estimate_memory(problem) == plain
    again = Problem(grid, (12, 14), (0, 0), cost_weight=3.0)
    assert landmarks.landmark_marks(again, 5) is marks and not marks.flags.writeable
    other = Problem(grid, (0, 0), (12, 14), cost_weight=1.0)
    assert not landmarks.cached(other, 5)


@pytest.mark.parametrize("bad", [-1, 33, 2.5, "many"])
def test_landmarks_must_be_a_whole_number_from_0_to_32(bad):
    occ, _ = random_case(0)
    with pytest.raises(InputError, match="landmarks"):
        bcaco.plan(occ, (0, 0), (8, 10), planner="astar", landmarks=bad)


def test_landmarks_cut_expansions_on_a_real_map_with_costs():
    """Berlin_1_256 with Nav2 inflation (the costs benchmark): the same optimum, far fewer expansions."""
    folder = shared_data("movingai", "mapf", "Berlin_1_256")
    grid = bcaco.load_map(folder / "Berlin_1_256.map").with_(resolution=0.05)
    grid = grid.with_cost(bcaco.maps.inflation_costs(grid, 0.0, 0.55, 10.0))
    q = max(bcaco.maps.read_scen(next(folder.glob("*.scen"))), key=lambda q: q.optimal_length)
    plain = bcaco.plan(grid, q.start, q.goal, planner="astar", cost_weight=3.0)
    alt = bcaco.plan(grid, q.start, q.goal, planner="astar", cost_weight=3.0, landmarks=8)
    assert alt.cost == pytest.approx(plain.cost, rel=1e-12) and math.isfinite(alt.cost)
    assert alt.stats["expanded"] < 0.7 * plain.stats["expanded"]
