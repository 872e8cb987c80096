"""Corner mode's ant colonies "aco", "iaco" and "tdi-msaco" (``planners/corner_lattice.py`` and the colony
code that walks its graph): the lattice graph against an independent reference (a Dijkstra over (point,
previous point) states with every segment checked and the gppc bend rules written out), hand cases with
exact lengths, the paper's 20x20 map against the exact and the lattice optima, double corners, what corner
mode refuses, the callback's points and the termination condition."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import bcaco
from bcaco.errors import InputError
from bcaco.geometry.corners import FREE, GPPC, MIN_GPPC_LENGTH, TOUCH, point_free, segment_check
from bcaco.geometry.points import FP_ONE, Point
from bcaco.maps import GridMap
from bcaco.planners import PLANNERS
from bcaco.planners.corner_lattice import lattice_graph
from bcaco.planners.problem import Problem
from bcaco.planners.result import RunInfo, Status
from bcaco.planners.termination import StopFlag, Termination
from tests.unit.test_corner_searches import (
    DOUBLE3,
    DOUBLE4,
    _cells_holding,
    assert_valid,
    is_double,
    quadrant_cell,
    reference_lattice,
)

SQRT2 = math.sqrt(2.0)
COLONIES = ("aco", "iaco", "tdi-msaco")
#: Small runs for the hand cases (the defaults are 50 x 50).
SMALL = {"iterations": 15, "ants": 20}


def radius_of(planner: str, params: dict) -> int:
    return int(params.get("step", 3)) if planner == "tdi-msaco" else 1


def reference_multistep(occ: np.ndarray, start: Point, goal: Point, collision: str, radius: int) -> float:
    """The length of a shortest valid path whose moves join lattice points at most ``radius`` apart
    (Chebyshev), a non-lattice endpoint to the corners of the cells holding it (under ``touch`` a point
    on a grid line to those of every cell beside it), and the endpoints directly when one cell holds both:
    a Dijkstra over (point, previous point) states, every segment checked by ``segment_check`` (and the
    gppc minimum length), the gppc rules at double corners applied with ``quadrant_cell``; inf when none."""
    rule = GPPC if collision == "gppc" else TOUCH
    h, w = occ.shape
    s, g = start.fixed(), goal.fixed()

    def lattice(p) -> bool:
        return p[0] % FP_ONE == 0 and p[1] % FP_ONE == 0

    def valid(p, q) -> bool:
        if rule == GPPC and (q[0] - p[0]) ** 2 + (q[1] - p[1]) ** 2 < (MIN_GPPC_LENGTH * FP_ONE) ** 2:
            return False
        return segment_check(occ, p[0], p[1], q[0], q[1], rule)[0] == FREE

    def corners(p):
        on_line = rule == TOUCH and (p[0] % FP_ONE == 0 or p[1] % FP_ONE == 0)
        out = []
        for r, c in _cells_holding(occ, p, every=on_line):
            for cy in (r, r + 1):
                for cx in (c, c + 1):
                    if (cx * FP_ONE, cy * FP_ONE) not in out:
                        out.append((cx * FP_ONE, cy * FP_ONE))
        return out

    s_corners = set() if lattice(s) else set(corners(s))
    g_corners = set() if lattice(g) else set(corners(g))
    share = set(_cells_holding(occ, s, True)) & set(_cells_holding(occ, g, True))

    def successors(p):
        out = []
        if lattice(p):
            x, y = p[0] // FP_ONE, p[1] // FP_ONE
            for ny in range(max(0, y - radius), min(h, y + radius) + 1):
                for nx in range(max(0, x - radius), min(w, x + radius) + 1):
                    if (nx, ny) != (x, y):
                        out.append((nx * FP_ONE, ny * FP_ONE))
            if p in g_corners:
                out.append(g)
        elif p == s:
            out.extend(s_corners)
            if not lattice(g) and share:
                out.append(g)
        return [q for q in out if valid(p, q)]

    def cell_of(p, q):
        return quadrant_cell(occ, (p[0] // FP_ONE, p[1] // FP_ONE), (q[0] - p[0], q[1] - p[1]))

    def double(p) -> bool:
        return rule == GPPC and lattice(p) and is_double(occ, p[0] // FP_ONE, p[1] // FP_ONE)

    def own_cell(p):
        return (p[1] // FP_ONE, p[0] // FP_ONE)

    dist = {(s, None): 0.0}
    heap = [(0.0, 0, s, None)]
    tick = 1
    while heap:
        d, _, p, back = heapq.heappop(heap)
        if d > dist[(p, back)]:
            continue
        if p == g:
            return d
        for q in successors(p):
            if double(p) and cell_of(p, q) != (own_cell(p) if back is None else cell_of(p, back)):
                continue
            if q == g and double(q) and cell_of(q, p) != own_cell(q):
                continue
            nd = d + math.hypot((q[0] - p[0]) / FP_ONE, (q[1] - p[1]) / FP_ONE)
            if nd < dist.get((q, p), math.inf):
                dist[(q, p)] = nd
                heapq.heappush(heap, (nd, tick, q, p))
                tick += 1
    return math.inf


def graph_optimum(problem: Problem, radius: int) -> float:
    """The shortest start-goal distance over the colonies' corner graph (scipy's Dijkstra)."""
    graph = lattice_graph(problem, radius, Termination())
    assert graph is not None
    if graph.dst < 0:
        return math.inf
    src = np.repeat(np.arange(graph.n), np.diff(graph.indptr))
    w = np.hypot(graph.x[src] - graph.x[graph.indices], graph.y[src] - graph.y[graph.indices])
    d = dijkstra(csr_matrix((w, graph.indices, graph.indptr), shape=(graph.n, graph.n)), indices=graph.src)
    return float(d[graph.dst])


def assert_graph_is_sound(problem: Problem, radius: int) -> None:
    """The graph is symmetric, its rows sorted, every node a free point, every edge a valid segment within
    the radius (or an endpoint's link), and under gppc no node has edges into two quadrants of a double
    corner."""
    occ = problem.map.occupancy
    rule = GPPC if problem.collision == "gppc" else TOUCH
    graph = lattice_graph(problem, radius, Termination())
    assert graph is not None
    pts = [(to_fp(x), to_fp(y)) for x, y in zip(graph.x.tolist(), graph.y.tolist(), strict=True)]
    edges = set()
    for i in range(graph.n):
        row = graph.indices[graph.indptr[i] : graph.indptr[i + 1]]
        assert (np.diff(row) > 0).all(), "rows sorted, no duplicates"
        assert point_free(occ, *pts[i], rule)
        quadrants = set()
        for j in row.tolist():
            p, q = pts[i], pts[j]
            assert segment_check(occ, p[0], p[1], q[0], q[1], rule)[0] == FREE
            both_lattice = all(v % FP_ONE == 0 for v in (*p, *q))
            if both_lattice:
                assert max(abs(q[0] - p[0]), abs(q[1] - p[1])) <= radius * FP_ONE
            if rule == GPPC and p[0] % FP_ONE == 0 and p[1] % FP_ONE == 0:
                if is_double(occ, p[0] // FP_ONE, p[1] // FP_ONE):
                    quadrants.add(
                        quadrant_cell(occ, (p[0] // FP_ONE, p[1] // FP_ONE), (q[0] - p[0], q[1] - p[1]))
                    )
            edges.add((i, j))
        assert len(quadrants) <= 1, "a double corner's node stays in one free quadrant"
    assert all((j, i) in edges for i, j in edges), "symmetric"


def to_fp(v: float) -> int:
    return int(round(v * FP_ONE))


def plan(occ, start, goal, planner, collision, **kw):
    return bcaco.plan(np.asarray(occ, dtype=bool), start, goal, planner=planner, collision=collision,
                      vertices="corners", **kw)  # fmt: skip


def corner_problem(occ, start, goal, collision, **kw) -> Problem:
    return Problem(GridMap(np.asarray(occ, dtype=bool)), start, goal, collision=collision, vertices="corners",
                   **kw)  # fmt: skip


@pytest.mark.parametrize("collision", ["gppc", "touch"])
@pytest.mark.parametrize("planner", ["aco", "iaco"])
def test_an_empty_map_corner_to_corner_is_the_diagonal(planner, collision):
    r = plan(np.zeros((4, 4)), Point(0, 0), Point(4, 4), planner, collision, seed=0)
    assert r.status is Status.OK and r.length == pytest.approx(4 * SQRT2, rel=1e-12)
    assert r.points == ((0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0), (4.0, 4.0))
    assert r.path == () and r.nodes == 5 and r.vertices == "corners"
    assert_valid(np.zeros((4, 4), dtype=bool), r, collision)


@pytest.mark.parametrize("collision", ["gppc", "touch"])
def test_tdi_jumps_up_to_its_step_on_the_lattice(collision):
    r = plan(np.zeros((4, 4)), Point(0, 0), Point(4, 4), "tdi-msaco", collision, seed=0)
    assert r.length == pytest.approx(4 * SQRT2, rel=1e-12)
    jumps = np.abs(np.diff(np.array(r.points), axis=0)).max(axis=1)
    assert jumps.max() <= 3 and r.nodes < 5  # fewer, longer moves than the 8 neighbours
    one = plan(np.zeros((4, 4)), Point(0, 0), Point(4, 4), "tdi-msaco", collision, seed=0, step=1)
    assert np.abs(np.diff(np.array(one.points), axis=0)).max() == 1


@pytest.mark.parametrize("collision", ["touch", "gppc"])
@pytest.mark.parametrize("planner", COLONIES)
def test_the_paper_map_between_the_exact_and_the_lattice_optimum(planner, collision):
    grid = bcaco.maps.literature("g20_classic")
    exact = bcaco.plan(grid, (0, 0), (19, 19), planner="exact", vertices="corners", collision=collision)
    astar = bcaco.plan(grid, (0, 0), (19, 19), planner="astar", vertices="corners", collision=collision)
    r = bcaco.plan(grid, (0, 0), (19, 19), planner=planner, seed=0, vertices="corners", collision=collision)
    assert r.status is Status.OK and r.points[0] == (0.5, 0.5) and r.points[-1] == (19.5, 19.5)
    assert_valid(grid.occupancy, r, collision)
    assert r.length >= exact.length - 1e-9
    if planner != "tdi-msaco":
        assert r.length >= astar.length - 1e-9  # the 8-connected lattice optimum
    again = bcaco.plan(
        grid, (0, 0), (19, 19), planner=planner, seed=0, vertices="corners", collision=collision
    )
    assert again.points == r.points and again.history == r.history, "seeded runs repeat"
    assert r.stats["graph_nodes"] > 0 and r.length == r.cost and r.history[-1] == pytest.approx(r.length)


@pytest.mark.parametrize("collision", ["gppc", "touch"])
@pytest.mark.parametrize("radius", [1, 2, 3])
def test_the_graph_holds_exactly_the_valid_lattice_paths(radius, collision):
    """The corner graph's optimum is the independent reference's, on random maps and endpoints (lattice
    points, centres, quarter points); for one step also the corner-mode A*'s."""
    rng = np.random.default_rng(radius)
    done = 0
    for k in range(200):
        occ = rng.random((int(rng.integers(2, 8)), int(rng.integers(2, 8)))) < 0.35
        h, w = occ.shape
        a = Point(int(rng.integers(0, 4 * w + 1)) / 4, int(rng.integers(0, 4 * h + 1)) / 4)
        b = Point(int(rng.integers(0, w + 1)), int(rng.integers(0, h + 1))) if k % 2 else Point(
            int(rng.integers(0, w)) + 0.5, int(rng.integers(0, h)) + 0.5)  # fmt: skip
        try:
            problem = corner_problem(occ, a, b, collision)
        except InputError:  # an endpoint in an obstacle
            continue
        if a == b:
            continue
        ours = graph_optimum(problem, radius)
        ref = reference_multistep(occ, a, b, collision, radius)
        assert ours == pytest.approx(ref, rel=1e-12, abs=1e-12)
        connected = problem.labels[problem.start] == problem.labels[problem.goal]
        assert connected == math.isfinite(ours), "the components decide"
        if radius == 1:
            assert ref == pytest.approx(reference_lattice(occ, a, b, collision)[0], rel=1e-12, abs=1e-12)
            if connected:
                assert ours == pytest.approx(bcaco.solve(problem, "astar").length, rel=1e-12)
        assert_graph_is_sound(problem, radius)
        done += 1
    assert done >= 60


def test_double_corners_touch_passes_gppc_goes_round():
    for planner in COLONIES:
        touch = plan(DOUBLE3, Point(2, 0), Point(0, 2), planner, "touch", seed=1, **SMALL)
        assert touch.length == pytest.approx(2 * SQRT2, abs=1e-12)
        gppc = plan(DOUBLE3, Point(2, 0), Point(0, 2), planner, "gppc", seed=1, **SMALL)
        assert gppc.length >= 4.0 - 1e-12  # round the two cells (it may bend at (1, 1) within one quadrant)
        assert_valid(DOUBLE3, touch, "touch")
        assert_valid(DOUBLE3, gppc, "gppc")


def test_a_double_corner_that_cuts_the_map_in_two_under_gppc():
    occ = np.array([[1, 0], [0, 1]], dtype=bool)
    problem = corner_problem(occ, Point(2, 0), Point(0, 2), "gppc")
    for planner in COLONIES:
        assert plan(occ, Point(2, 0), Point(0, 2), planner, "touch", seed=0).length == pytest.approx(
            2 * SQRT2
        )
        r = plan(occ, Point(2, 0), Point(0, 2), planner, "gppc", seed=0)
        assert r.status is Status.NO_PATH and "different connected components" in r.message
        direct = PLANNERS[planner]().solve(problem, np.random.default_rng(0))  # no component check first
        assert (
            direct.status is Status.NO_PATH and direct.points == () and "start's component" in direct.message
        )


def test_a_start_on_a_double_corner_leaves_through_its_own_cell_under_gppc():
    for planner in COLONIES:
        r = plan(DOUBLE4, Point(2, 2), Point(0, 0), planner, "gppc", seed=0, **SMALL)
        assert r.status is Status.OK
        assert_valid(DOUBLE4, r, "gppc")
        assert r.points[1][0] >= 2 and r.points[1][1] >= 2, "the first segment runs into cell (2, 2)"
        back = plan(DOUBLE4, Point(0, 0), Point(2, 2), planner, "gppc", seed=0, **SMALL)
        assert_valid(DOUBLE4, back, "gppc")
        assert back.points[-2][0] >= 2 and back.points[-2][1] >= 2, "and a goal arrives through it"


def test_a_double_corner_on_the_diagonal():
    """Under touch the diagonal passes the double corner; under gppc a path may only bend there within
    one free quadrant: the graph's optimum is the reference's for every step, and the ants' paths are
    valid and no shorter."""
    occ = np.zeros((6, 6), dtype=bool)
    occ[2, 3] = occ[3, 2] = True  # lattice point (3, 3): north-east and south-west blocked
    for collision in ("gppc", "touch"):
        problem = corner_problem(occ, Point(0, 0), Point(6, 6), collision)
        for radius in (1, 2, 3):
            ref = reference_multistep(occ, Point(0, 0), Point(6, 6), collision, radius)
            assert graph_optimum(problem, radius) == pytest.approx(ref, rel=1e-12)
            assert_graph_is_sound(problem, radius)
            if collision == "touch":
                assert ref == pytest.approx(6 * SQRT2)
            else:
                assert ref > 6 * SQRT2 + 0.1
            r = plan(occ, Point(0, 0), Point(6, 6), "tdi-msaco", collision, seed=0, step=radius)
            assert_valid(occ, r, collision)
            assert r.length >= ref - 1e-9
    touch = plan(occ, Point(0, 0), Point(6, 6), "tdi-msaco", "touch", seed=0)
    assert touch.points == ((0.0, 0.0), (3.0, 3.0), (6.0, 6.0))


def test_endpoints_anywhere_are_joined_to_their_cells_corners():
    occ = np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool)
    cases = [
        (Point(0.25, 0.5), Point(2.75, 2.5)),
        (Point(1.5, 0), Point(3, 1.25)),
        (Point(0.5, 0.5), Point(0.75, 0.5)),
    ]
    for start, goal in cases:
        for collision in ("gppc", "touch"):
            for planner in COLONIES:
                r = plan(occ, start, goal, planner, collision, seed=2, **SMALL)
                assert r.status is Status.OK, (start, goal, planner, collision)
                assert_valid(occ, r, collision)
                assert r.points[0] == tuple(start) and r.points[-1] == tuple(goal)
    one = plan(occ, Point(0.5, 0.5), Point(0.75, 0.5), "aco", "gppc", seed=0)
    assert one.points == ((0.5, 0.5), (0.75, 0.5))  # one cell holds both: joined directly


def test_start_equals_goal():
    problem = corner_problem(np.zeros((2, 2)), Point(0.5, 1), Point(0.5, 1), "gppc")
    for planner in COLONIES:
        direct = PLANNERS[planner]().solve(problem, np.random.default_rng(0))
        via = bcaco.solve(problem, planner, seed=0)
        for r in (direct, via):
            assert r.status is Status.OK and r.points == ((0.5, 1.0),) and r.length == 0.0


@pytest.mark.parametrize("planner", COLONIES)
def test_a_cost_weight_without_costs_is_plain_length(planner):
    # a cost weight on a map without costs is plain length, as in centre mode
    assert plan(np.zeros((3, 3)), (0, 0), (2, 2), planner, "gppc", cost_weight=1.0).status is Status.OK


@pytest.mark.parametrize("planner", COLONIES)
def test_corner_colonies_weigh_graded_costs(planner):
    """With costs each edge weighs its exact integral between the points: the history is the cost, and
    the result's cost is its polyline's integral."""
    from bcaco.geometry.corners import point_segment_cost

    rng = np.random.default_rng(5)
    costs = rng.random((6, 6)) * 0.9
    grid = GridMap(np.zeros((6, 6), dtype=bool)).with_cost(costs)
    r = bcaco.plan(grid, Point(0, 0), Point(6, 6), planner=planner, collision="gppc", vertices="corners",
                   cost_weight=2.0, seed=1, iterations=10, ants=10)  # fmt: skip
    f = [(round(x * FP_ONE), round(y * FP_ONE)) for x, y in r.points]
    field = 1.0 + 2.0 * costs
    integral = sum(point_segment_cost(grid.occupancy, field, *f[k], *f[k + 1]) for k in range(len(f) - 1))
    assert r.cost == pytest.approx(integral, rel=1e-12) and r.history[-1] == pytest.approx(r.cost, rel=1e-12)
    assert r.cost >= r.length


@pytest.mark.parametrize("planner", COLONIES)
def test_the_callback_sees_the_points(planner):
    seen = []
    r = plan(DOUBLE4, (0, 0), Point(4, 3.5), planner, "gppc", seed=3, iterations=6, ants=10,
             callback=lambda info: seen.append(info))  # fmt: skip
    assert [i.iteration for i in seen] == list(range(1, 7))
    last = seen[-1].best_path
    assert last == r.points and seen[-1].best_length == r.length
    assert all(isinstance(v, float) for p in last for v in p)


@pytest.mark.parametrize("planner", COLONIES)
def test_the_termination_condition_is_honoured(planner):
    occ = np.zeros((120, 120), dtype=bool)
    occ[10:110, 60] = True
    problem = corner_problem(occ, Point(0, 0), Point(120, 120), "gppc")
    cls = PLANNERS[planner]
    flag = StopFlag()
    flag.set()  # set before the run: the graph's build stops at its first poll
    r = cls().solve(problem, np.random.default_rng(0), Termination(flag=flag), RunInfo())
    assert r.status is Status.FAILED and r.stats["stopped"] == "interrupt" and r.points == ()
    assert "before any path" in r.message and "lattice graph" in r.message
    # a callback that stops after the second iteration
    r = plan(
        occ, Point(0, 0), Point(120, 120), planner, "gppc", seed=0, callback=lambda info: info.iteration >= 2
    )
    assert r.iterations == 2 and r.stats["stopped"] == "callback"
    # a time limit: the ants of a long run stop within it
    limited = corner_problem(occ, Point(0, 0), Point(120, 120), "gppc", time_limit=0.3)
    r = bcaco.solve(limited, planner, seed=0, iterations=100000, ants=200)
    assert r.stats["stopped"] == "time_limit" and r.time_s < 2.0
    if r.status is Status.OK:
        assert_valid(occ, r, "gppc")


def test_flag_set_during_the_run_stops_the_ants():
    occ = np.zeros((40, 40), dtype=bool)
    flag = StopFlag()

    def callback(info):
        if info.iteration == 3:
            flag.set()

    r = plan(occ, Point(0, 0), Point(40, 40), "aco", "touch", seed=0, callback=callback, stop_flag=flag)
    assert r.stats["stopped"] == "interrupt" and r.iterations == 3 and r.status is Status.OK


@pytest.mark.parametrize("planner", COLONIES)
def test_the_memory_estimate_covers_the_lattice_graph(planner):
    occ = np.random.default_rng(0).random((30, 40)) < 0.3
    occ[0, 0] = occ[-1, -1] = False
    for collision in ("gppc", "touch"):
        problem = corner_problem(occ, (0, 0), (29, 39), collision)
        inst = PLANNERS[planner]()
        est = inst.estimate_memory(problem)
        graph = lattice_graph(problem, inst.radius(), Termination())
        assert graph is not None
        held = graph.indptr.nbytes + graph.indices.nbytes + graph.x.nbytes + graph.y.nbytes
        assert est >= held + 8 * inst.params.ants * graph.n + 8 * graph.n_edges
        with pytest.raises(bcaco.MemoryLimitError):
            bcaco.solve(corner_problem(occ, (0, 0), (29, 39), collision, memory_limit=est // 2), planner)


def test_warmup_corners():
    for planner in COLONIES:
        PLANNERS[planner].warmup_corners()


def test_centre_mode_is_unchanged_by_the_points():
    """The colony walks points in both modes; in centre mode they are the cells' centres and the answer
    the cells (the golden tests pin the seeded results)."""
    grid = bcaco.maps.literature("g20_classic")
    r = bcaco.plan(grid, (0, 0), (19, 19), planner="iaco", seed=0, collision="touch")
    assert r.vertices == "centres" and r.path[0] == (0, 0) and r.path[-1] == (19, 19)
    assert r.points == tuple((c + 0.5, r_ + 0.5) for r_, c in r.path)
