"""Hand-made checks of the deterministic reference planners "astar", "theta-star" and "exact"."""

from __future__ import annotations

import dataclasses
import heapq
import math

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import bcaco
from bcaco import GridMap, IterationInfo, MemoryLimitError, Problem, Status
from bcaco.errors import format_bytes
from bcaco.geometry import build_graph, components, segment_free, visibility_memory_estimate
from bcaco.planners import PLANNERS, get_planner
from bcaco.planners._search import BYTES_PER_NODE
from bcaco.planners.termination import Termination

REFERENCES = ["astar", "theta-star", "exact"]
RULES = ["strict", "touch"]
SEEDS = [0, 1, 2, 3, 4, 5]


def random_map(seed: int, shape=(11, 13), density=0.3) -> GridMap:
    """Seeded random obstacles; the start (0, 0) is moved into the largest strict component."""
    rng = np.random.default_rng(seed)
    occ = rng.random(shape) < density
    labels = components(occ, "strict")
    biggest = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    r, c = np.argwhere(labels == biggest)[0]
    occ = np.roll(occ, (-r, -c), axis=(0, 1))  # moves (r, c) to (0, 0)
    return GridMap(occ, name=f"random-{seed}")


def dijkstra_8(grid: GridMap, start, collision: str) -> dict:
    """Plain Python Dijkstra on the 8-neighbour graph, each move checked with ``segment_free``."""
    occ = grid.occupancy
    h, w = occ.shape
    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if d > dist[(r, c)]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                v = (r + dr, c + dc)
                if (dr or dc) and segment_free(occ, (r, c), v, collision):
                    nd = d + math.hypot(dr, dc)
                    if nd < dist.get(v, math.inf):
                        dist[v] = nd
                        heapq.heappush(heap, (nd, v))
    return dist


def goals(grid: GridMap, step: int = 2) -> list[tuple[int, int]]:
    return [(int(r), int(c)) for r, c in np.argwhere(~grid.occupancy)[::step] if (r, c) != (0, 0)]


def segment_sum(path) -> float:
    p = np.asarray(path, dtype=float)
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


# -- registry and result shape -------------------------------------------------------------------


@pytest.mark.parametrize("name", REFERENCES)
def test_registered_as_deterministic_references(name):
    cls = get_planner(name)
    assert PLANNERS[name] is cls and cls.name == name and cls.stochastic is False
    assert cls.moves == ("8-neighbour" if name == "astar" else "any-angle")
    assert cls.summary and cls.__doc__
    assert cls.Params().to_dict() == ({} if name == "exact" else {"landmarks": 0})  # (landmarks: off)


@pytest.mark.parametrize("name", REFERENCES)
def test_result_fields_and_callback(name):
    grid = bcaco.maps.literature("g20_classic")
    seen: list[IterationInfo] = []
    res = bcaco.plan(grid, (0, 0), (19, 19), planner=name, collision="touch", callback=seen.append)
    assert res.status is Status.OK and res
    assert res.iterations == 1 and res.history == (res.length,) and res.stable_iteration == 1
    assert res.nodes == len(res.path) and res.stats["expanded"] > 0
    assert res.length == pytest.approx(segment_sum(res.path), abs=1e-12)
    assert len(seen) == 1 and seen[0].iteration == 1 and seen[0].best_length == res.length


@pytest.mark.parametrize("name", REFERENCES)
def test_same_call_twice_same_path(name):
    grid = random_map(7, (16, 16), 0.25)
    dist = dijkstra_8(grid, (0, 0), "strict")
    target = max(dist, key=dist.get)
    a = bcaco.plan(grid, (0, 0), target, planner=name, collision="strict")
    b = bcaco.plan(grid, (0, 0), target, planner=name, collision="strict")
    assert a.status is Status.OK and a.path == b.path and a.length == b.length
    assert dataclasses.replace(a, time_s=0, time_to_stable_s=0) == dataclasses.replace(
        b, time_s=0, time_to_stable_s=0
    )


# -- astar ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("collision", RULES)
@pytest.mark.parametrize("seed", SEEDS)
def test_astar_equals_python_dijkstra(seed, collision):
    grid = random_map(seed)
    dist = dijkstra_8(grid, (0, 0), collision)
    for goal in goals(grid):
        res = bcaco.plan(grid, (0, 0), goal, planner="astar", collision=collision)
        if goal not in dist:
            assert res.status is Status.NO_PATH
            continue
        assert res.length == pytest.approx(dist[goal], abs=1e-9), goal
        steps = np.abs(np.diff(np.array(res.path), axis=0))
        assert steps.max() == 1 and steps.sum(axis=1).min() >= 1  # 8-neighbour moves only
        assert bcaco.path_is_free(grid.occupancy, res.path, collision)


def diagonal_wall() -> GridMap:
    """A 5x5 map with a diagonal wall (1,3)-(2,2)-(3,1): diagonal squeezes through it, a detour round it."""
    occ = np.zeros((5, 5), dtype=bool)
    for r, c in [(1, 3), (2, 2), (3, 1)]:
        occ[r, c] = True
    return GridMap(occ)


def test_diagonal_squeeze_only_with_touch():
    grid = diagonal_wall()
    touch = bcaco.plan(grid, (0, 0), (4, 4), planner="astar", collision="touch")
    strict = bcaco.plan(grid, (0, 0), (4, 4), planner="astar", collision="strict")
    squeezes = {((1, 2), (2, 3)), ((2, 1), (3, 2))}
    assert touch.length == pytest.approx(2 + 3 * math.sqrt(2))
    assert squeezes & set(zip(touch.path, touch.path[1:], strict=False))
    assert not squeezes & set(zip(strict.path, strict.path[1:], strict=False))
    assert strict.length > touch.length + 1
    assert strict.length == pytest.approx(dijkstra_8(grid, (0, 0), "strict")[(4, 4)])


def test_two_diagonal_obstacles_block_strict_only():
    grid = GridMap([[0, 1], [1, 0]])
    assert bcaco.plan(grid, (0, 0), (1, 1), planner="astar", collision="touch").length == pytest.approx(
        math.sqrt(2)
    )
    assert bcaco.plan(grid, (0, 0), (1, 1), planner="astar", collision="strict").status is Status.NO_PATH


@pytest.mark.parametrize("name", REFERENCES)
def test_direct_solve_of_unreachable_goal_is_no_path(name):
    """api.plan proves disconnection first; a direct ``solve`` must still end cleanly."""
    grid = GridMap([[0, 1, 0], [1, 1, 0], [0, 0, 0]])
    problem = Problem(grid, (0, 0), (2, 2), "strict")
    assert components(grid.occupancy, "strict")[0, 0] != components(grid.occupancy, "strict")[2, 2]
    seen: list[IterationInfo] = []
    res = get_planner(name)().solve(problem, np.random.default_rng(0), Termination(callback=seen.append))
    assert res.status is Status.NO_PATH and not res
    assert res.path == () and res.length == math.inf and res.history == (math.inf,)
    assert [(i.iteration, i.best_length) for i in seen] == [(1, math.inf)]


@pytest.mark.parametrize("name", ["astar", "theta-star"])
def test_grid_search_respects_memory_limit(name):
    est = BYTES_PER_NODE * 7 * 7 + 16 * 10  # the search runs on the grid padded by a frame of obstacles
    expected = f"{name} on this 5x5 map would need about {format_bytes(est)}"
    with pytest.raises(MemoryLimitError, match=expected):
        bcaco.plan(diagonal_wall(), (0, 0), (4, 4), planner=name, memory_limit=100)


# -- theta-star ----------------------------------------------------------------------------------


@pytest.mark.parametrize("goal", [(7, 5), (9, 0), (0, 9), (3, 8), (9, 9)])
def test_theta_star_straight_line_on_empty_map(goal):
    grid = GridMap(np.zeros((10, 10), dtype=bool))
    res = bcaco.plan(grid, (0, 0), goal, planner="theta-star")
    assert res.path == ((0, 0), goal)
    assert res.length == pytest.approx(math.hypot(*goal))


@pytest.mark.parametrize("collision", RULES)
@pytest.mark.parametrize("seed", SEEDS[:3])
def test_theta_star_between_exact_and_astar(seed, collision):
    grid = random_map(seed, (12, 12), 0.25)
    reachable = components(grid.occupancy, collision)
    for goal in goals(grid, 3):
        if reachable[goal] != reachable[0, 0]:
            continue
        lengths = {
            name: bcaco.plan(grid, (0, 0), goal, planner=name, collision=collision) for name in REFERENCES
        }
        theta = lengths["theta-star"]
        assert bcaco.path_is_free(grid.occupancy, theta.path, collision)
        assert lengths["exact"].length - 1e-9 <= theta.length <= lengths["astar"].length + 1e-9, goal


# -- exact ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("collision", RULES)
@pytest.mark.parametrize("seed", SEEDS)
def test_exact_equals_scipy_dijkstra_on_visibility_graph(seed, collision):
    grid = random_map(seed, (9, 10), 0.3)
    g = build_graph(grid.occupancy, collision, radius=None, seed_cell=(0, 0))
    src, dst = np.repeat(np.arange(g.n), np.diff(g.indptr)), g.indices
    weights = np.hypot(g.rows[src] - g.rows[dst], g.cols[src] - g.cols[dst])
    dist = dijkstra(csr_matrix((weights, g.indices, g.indptr), shape=(g.n, g.n)), indices=g.node((0, 0)))
    assert g.n > 10
    for node in range(0, g.n, 2):
        goal = g.cell(node)
        if goal == (0, 0):
            continue
        res = bcaco.plan(grid, (0, 0), goal, planner="exact", collision=collision)
        assert res.length == pytest.approx(dist[node], abs=1e-9), goal
        assert bcaco.path_is_free(grid.occupancy, res.path, collision)
        assert res.stats["graph_nodes"] == g.n and res.stats["graph_edges"] == g.n_edges


def test_exact_refuses_above_memory_limit():
    grid = bcaco.maps.literature("g20_classic")
    n = int((components(grid.occupancy, "touch") == components(grid.occupancy, "touch")[0, 0]).sum())
    est = visibility_memory_estimate(n) + BYTES_PER_NODE * n  # graph + search arrays
    with pytest.raises(MemoryLimitError) as info:
        bcaco.plan(grid, (0, 0), (19, 19), planner="exact", collision="touch", memory_limit=1000)
    assert isinstance(info.value, bcaco.InputError)
    assert info.value.estimate_bytes == est and info.value.limit_bytes == 1000
    assert format_bytes(est) in str(info.value) and "exact on this 20x20 map" in str(info.value)
    # the graph builder refuses on its own too, naming the graph
    with pytest.raises(MemoryLimitError, match=f"dense visibility graph of {n} free cells"):
        bcaco.build_graph(grid.occupancy, "touch", seed_cell=(0, 0), memory_limit=1000)
