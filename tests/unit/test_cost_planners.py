"""Cost-aware planners (issue 16): "exact" is the cost optimum, the ACO family minimises cost."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import bcaco
from bcaco.geometry import path_cost, path_is_free, segment_cost
from bcaco.maps import GridMap
from bcaco.planners import PLANNERS
from bcaco.planners.problem import Problem
from tests.helpers import free_cells, random_grid, reference_segment_free

COLONIES = ("aco", "iaco", "tdi-msaco")


def reference_cost_optimum(occ: np.ndarray, field: np.ndarray, a, b, collision: str) -> float:
    """scipy's Dijkstra over every visible pair of free centres, each edge its segment cost."""
    nodes = free_cells(occ)
    index = {cell: k for k, cell in enumerate(nodes)}
    rows, cols, data = [], [], []
    for i, p in enumerate(nodes):
        for j, q in enumerate(nodes):
            if i != j and reference_segment_free(occ, p, q, collision):
                rows.append(i)
                cols.append(j)
                data.append(segment_cost(field, p, q))
    m = csr_matrix((data, (rows, cols)), shape=(len(nodes), len(nodes)))
    return float(dijkstra(m, indices=index[a])[index[b]])


def random_case(seed: int, h: int = 9, w: int = 11):
    rng = np.random.default_rng(seed)
    occ = random_grid(rng, h, w, 0.2)
    occ[0, 0] = occ[h - 1, w - 1] = False
    cost = np.where(rng.random((h, w)) < 0.5, rng.random((h, w)), 0.0)
    return occ, cost


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("collision", ["strict", "touch"])
def test_exact_equals_an_independent_dijkstra_over_costed_visibility(seed, collision):
    occ, cost = random_case(seed)
    grid = GridMap(occ, cost=cost)
    w = 3.0
    field = 1.0 + w * cost
    goal = (occ.shape[0] - 1, occ.shape[1] - 1)
    want = reference_cost_optimum(occ, field, (0, 0), goal, collision)
    r = bcaco.plan(grid, (0, 0), goal, planner="exact", collision=collision, cost_weight=w)
    if not math.isfinite(want):
        assert r.status == "no_path"
        return
    assert r.cost == pytest.approx(want, rel=1e-12)
    assert r.cost == path_cost(field, r.path) and r.history == (r.cost,)
    assert path_is_free(occ, r.path, collision)
    blind = bcaco.plan(grid, (0, 0), goal, planner="exact", collision=collision)
    assert r.cost <= path_cost(field, blind.path) * (1 + 1e-12) and r.length >= blind.length * (1 - 1e-12)


def test_exact_detours_around_a_costly_band():
    occ = np.zeros((5, 9), dtype=bool)
    cost = np.zeros((5, 9))
    cost[1:4, 3:6] = 1.0  # an expensive block between start and goal
    grid = GridMap(occ, cost=cost)
    blind = bcaco.plan(grid, (2, 0), (2, 8), planner="exact")
    aware = bcaco.plan(grid, (2, 0), (2, 8), planner="exact", cost_weight=3.0)
    assert blind.path == ((2, 0), (2, 8)) and blind.cost == blind.length == 8.0
    assert aware.length > 8.0 and aware.cost < 3 * 4 + 5  # the straight line costs 3 cells x 4 + 5 x 1
    assert all(cost[r, c] == 0.0 for r, c in aware.path)
    assert aware.cost == pytest.approx(reference_cost_optimum(occ, 1 + 3 * cost, (2, 0), (2, 8), "strict"))


@pytest.mark.parametrize("planner", COLONIES)
def test_colonies_report_their_path_cost_and_never_beat_exact(planner):
    occ, cost = random_case(3)
    grid = GridMap(occ, cost=cost)
    goal = (occ.shape[0] - 1, occ.shape[1] - 1)
    field = 1.0 + 3.0 * cost
    best = bcaco.plan(grid, (0, 0), goal, planner="exact", cost_weight=3.0, collision="touch")
    for seed in range(3):
        r = bcaco.plan(
            grid, (0, 0), goal, planner=planner, seed=seed, cost_weight=3.0, collision="touch",
            iterations=15, ants=15,
        )  # fmt: skip
        assert r, r.message
        assert r.cost == path_cost(field, r.path)  # the same float the colony compared
        assert r.history[-1] == r.cost and min(r.history) == r.cost
        assert r.cost >= best.cost * (1 - 1e-12)
        assert path_is_free(occ, r.path, "touch")


@pytest.mark.parametrize("planner", COLONIES)
def test_colonies_prefer_cheap_cells(planner):
    # A free 7x12 room whose middle rows are expensive: the cost-aware colony goes round them.
    occ = np.zeros((7, 12), dtype=bool)
    cost = np.zeros((7, 12))
    cost[1:6, 3:9] = 1.0
    grid = GridMap(occ, cost=cost)
    field = 1.0 + 3.0 * cost
    kw = dict(planner=planner, seed=0, collision="touch", iterations=20, ants=20)
    blind = bcaco.plan(grid, (3, 0), (3, 11), **kw)
    aware = bcaco.plan(grid, (3, 0), (3, 11), cost_weight=3.0, **kw)
    assert aware.cost < path_cost(field, blind.path)


@pytest.mark.parametrize("planner", (*COLONIES, "exact"))
def test_cost_weight_zero_is_the_cost_blind_run(planner):
    occ, cost = random_case(5)
    goal = (occ.shape[0] - 1, occ.shape[1] - 1)
    kw = dict(planner=planner, seed=4, iterations=5, ants=6) if planner != "exact" else dict(planner=planner)
    plain = bcaco.plan(GridMap(occ), (0, 0), goal, **kw)
    zero = bcaco.plan(GridMap(occ, cost=cost), (0, 0), goal, cost_weight=0.0, **kw)
    assert zero.path == plain.path and zero.history == plain.history and zero.cost == zero.length


def test_memory_estimates_count_the_costs():
    occ, cost = random_case(1)
    grid = GridMap(occ, cost=cost)
    plain = Problem(grid, (0, 0), (8, 10))
    costed = Problem(grid, (0, 0), (8, 10), cost_weight=1.0)
    n = plain.component_size
    assert costed.cost_bytes() == 8 * occ.size and plain.cost_bytes() == 0
    for name in (*COLONIES, "exact"):
        planner = PLANNERS[name]()
        extra = planner.estimate_memory(costed) - planner.estimate_memory(plain)
        radius = 3 if name == "tdi-msaco" else 1
        assert extra == (16 * n * ((2 * radius + 1) ** 2 - 1) if name != "exact" else 0), name
    r = bcaco.plan(grid, (0, 0), (0, 1), planner="aco", seed=0, cost_weight=1.0, iterations=1, ants=1)
    want = PLANNERS["aco"](iterations=1, ants=1).estimate_memory(costed) + 8 * occ.size
    assert r.stats["memory_bytes"] == want  # bcaco.solve adds the cost field


def reference_grid_graph(occ: np.ndarray, field: np.ndarray, collision: str):
    """``(csr, index)``: the 8-neighbour moves the rule allows between free cells, each move its segment
    cost, and each free cell's node."""
    nodes = free_cells(occ)
    index = {cell: k for k, cell in enumerate(nodes)}
    rows, cols, data = [], [], []
    for i, (r, c) in enumerate(nodes):
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                q = (r + dr, c + dc)
                if (dr, dc) != (0, 0) and q in index and reference_segment_free(occ, (r, c), q, collision):
                    rows.append(i)
                    cols.append(index[q])
                    data.append(segment_cost(field, (r, c), q))
    return csr_matrix((data, (rows, cols)), shape=(len(nodes), len(nodes))), index


def reference_grid_cost_optimum(occ: np.ndarray, field: np.ndarray, a, b, collision: str) -> float:
    """scipy's Dijkstra over the 8-neighbour moves the rule allows, each move its segment cost."""
    m, index = reference_grid_graph(occ, field, collision)
    return float(dijkstra(m, indices=index[a])[index[b]])


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("collision", ["strict", "touch"])
def test_astar_equals_the_cost_weighted_8_neighbour_optimum(seed, collision):
    occ, cost = random_case(seed, 13, 15)
    goal = (occ.shape[0] - 1, occ.shape[1] - 1)
    want = reference_grid_cost_optimum(occ, 1.0 + 3.0 * cost, (0, 0), goal, collision)
    grid = GridMap(occ, cost=cost)
    r = bcaco.plan(grid, (0, 0), goal, planner="astar", collision=collision, cost_weight=3.0)
    assert r.status == ("ok" if math.isfinite(want) else "no_path")
    if r:
        assert r.cost == pytest.approx(want, rel=1e-12) and r.history == (r.cost,)
        steps = zip(r.path[:-1], r.path[1:], strict=True)
        assert all(max(abs(p[0] - q[0]), abs(p[1] - q[1])) == 1 for p, q in steps)  # 8-neighbour moves


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("collision", ["strict", "touch"])
def test_theta_star_minimises_cost_between_exact_and_astar(seed, collision):
    occ, cost = random_case(seed, 13, 15)
    grid = GridMap(occ, cost=cost)
    w = 3.0
    field = 1.0 + w * cost
    goal = (occ.shape[0] - 1, occ.shape[1] - 1)
    r = bcaco.plan(grid, (0, 0), goal, planner="theta-star", collision=collision, cost_weight=w)
    exact = bcaco.plan(grid, (0, 0), goal, planner="exact", collision=collision, cost_weight=w)
    if not exact:
        assert r.status == "no_path"
        return
    assert path_is_free(occ, r.path, collision)
    assert r.cost == path_cost(field, r.path) and r.history == (r.cost,)
    assert r.cost >= exact.cost - 1e-9
    # on these maps it is never costlier than the 8-neighbour optimum (not a theorem: Theta* keeps one
    # parent a cell, but every 8-neighbour move is among its offers)
    astar = bcaco.plan(grid, (0, 0), goal, planner="astar", collision=collision, cost_weight=w)
    assert r.cost <= astar.cost + 1e-9


def test_cost_weight_zero_keeps_the_searches_cost_blind():
    occ, cost = random_case(3, 13, 15)
    for planner in ("astar", "theta-star", "exact"):
        plain = bcaco.plan(occ, (0, 0), (12, 14), planner=planner)
        zero = bcaco.plan(GridMap(occ, cost=cost), (0, 0), (12, 14), planner=planner, cost_weight=0.0)
        assert (zero.path, zero.length, zero.cost) == (plain.path, plain.length, plain.length)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("candidates", ["dense", "lazy"])
def test_bc_aco_minimises_the_cost_of_its_walks(seed, candidates):
    occ, cost = random_case(seed, 12, 14)
    grid = GridMap(occ, cost=cost)
    w = 3.0
    field = 1.0 + w * cost
    goal = (occ.shape[0] - 1, occ.shape[1] - 1)
    exact = bcaco.plan(grid, (0, 0), goal, planner="exact", cost_weight=w)
    params = {"candidates": candidates, "max_step": 4} if candidates == "lazy" else {}
    r = bcaco.plan(grid, (0, 0), goal, planner="bc-aco", seed=seed, cost_weight=w, iterations=30, **params)
    if not exact:
        assert r.status == "no_path"
        return
    assert r.status == "ok" and path_is_free(occ, r.path, "strict")
    # the walks sum the same segment integrals (reverse ants' walks summed in the other direction)
    assert r.history[-1] == pytest.approx(r.cost, rel=1e-12) and r.cost == path_cost(field, r.path)
    assert r.cost >= exact.cost * (1 - 1e-12)
    blind = bcaco.plan(grid, (0, 0), goal, planner="bc-aco", seed=seed, iterations=30, **params)
    assert r.cost <= path_cost(field, blind.path) * (1 + 1e-12)  # it pays off on these maps


def test_bc_aco_reaches_the_cost_optimum_on_the_classic_map_with_inflation():
    grid = bcaco.maps.literature("g20_classic").with_(resolution=0.1)
    grid = grid.with_cost(bcaco.maps.inflation_costs(grid, 0.0, 0.55, 10.0))
    exact = bcaco.plan(grid, (0, 0), (19, 19), planner="exact", collision="touch", cost_weight=3)
    r = bcaco.plan(grid, (0, 0), (19, 19), planner="bc-aco", collision="touch", cost_weight=3, seed=1)
    assert r.cost == pytest.approx(exact.cost, rel=1e-9)
    assert r.cost < path_cost(
        1 + 3 * grid.cost,
        bcaco.plan(grid, (0, 0), (19, 19), planner="bc-aco", collision="touch", seed=1).path,
    )
