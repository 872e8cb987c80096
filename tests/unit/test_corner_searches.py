"""Corner mode's "astar" and "theta-star" (``planners/_lattice.py``, ``planners/lattice.py``): hand cases with
exact lengths, the gppc rule at double corners, A* against an independent Dijkstra over the same lattice
graph, what corner mode refuses, and the termination condition between batches."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest

import bcaco
from bcaco.errors import InputError
from bcaco.geometry.corners import FREE, GPPC, MIN_GPPC_LENGTH, TOUCH, path_check, segment_check
from bcaco.geometry.points import FP_ONE, Point, to_fixed
from bcaco.maps import GridMap
from bcaco.planners import PLANNERS
from bcaco.planners.problem import Problem
from bcaco.planners.result import RunInfo, Status
from bcaco.planners.termination import StopFlag, Termination

SQRT2 = math.sqrt(2.0)
SEARCHES = ("astar", "theta-star")


def _blocked(occ: np.ndarray, r: int, c: int) -> bool:
    h, w = occ.shape
    return not (0 <= r < h and 0 <= c < w) or bool(occ[r, c])


def quadrant_cell(occ: np.ndarray, p: tuple[int, int], d: tuple[int, int]):
    """The free cell beside lattice point ``p`` whose closed quadrant holds direction ``d`` (None: none;
    several: a tuple of them) — the free quadrant of the gppc rule, written out independently."""
    x, y = p
    dx, dy = d
    quads = []
    if dx >= 0 and dy <= 0:
        quads.append((y - 1, x))  # north-east
    if dx <= 0 and dy <= 0:
        quads.append((y - 1, x - 1))
    if dx <= 0 and dy >= 0:
        quads.append((y, x - 1))
    if dx >= 0 and dy >= 0:
        quads.append((y, x))  # south-east: the cell whose top-left corner p is
    free = [c for c in quads if not _blocked(occ, *c)]
    return free[0] if len(free) == 1 else (tuple(free) if free else None)


def is_double(occ: np.ndarray, x: int, y: int) -> bool:
    nw, ne, sw, se = (_blocked(occ, y - 1, x - 1), _blocked(occ, y - 1, x), _blocked(occ, y, x - 1),
                      _blocked(occ, y, x))  # fmt: skip
    return (nw and se and not ne and not sw) or (ne and sw and not nw and not se)


def _cells_holding(occ: np.ndarray, p: tuple[int, int], every: bool = False) -> list[tuple[int, int]]:
    """The free cells whose closed square holds the fixed-point point ``p`` (``every``: blocked ones
    too, inside the map)."""
    x, y = p
    h, w = occ.shape
    cols = [x // FP_ONE] + ([x // FP_ONE - 1] if x % FP_ONE == 0 else [])
    rows = [y // FP_ONE] + ([y // FP_ONE - 1] if y % FP_ONE == 0 else [])
    if every:
        return [(r, c) for r in rows for c in cols if 0 <= r < h and 0 <= c < w]
    return [(r, c) for r in rows for c in cols if not _blocked(occ, r, c)]


def reference_lattice(occ: np.ndarray, start: Point, goal: Point, collision: str):
    """Dijkstra over (point, previous point) states of the corner-mode lattice graph, every edge checked
    by ``segment_check`` (and the gppc minimum length), the gppc bend and endpoint rules applied from
    :func:`quadrant_cell`: ``(length, points)`` of a shortest valid lattice path (``(inf, None)``)."""
    rule = GPPC if collision == "gppc" else TOUCH
    h, w = occ.shape
    s, g = start.fixed(), goal.fixed()

    def lattice(p) -> bool:
        return p[0] % FP_ONE == 0 and p[1] % FP_ONE == 0

    def valid(p, q) -> bool:
        if rule == GPPC and (q[0] - p[0]) ** 2 + (q[1] - p[1]) ** 2 < (MIN_GPPC_LENGTH * FP_ONE) ** 2:
            return False
        return segment_check(occ, p[0], p[1], q[0], q[1], rule)[0] == FREE

    def on_line(p) -> bool:  # touch: a point on a grid line reaches the corners of every cell holding it
        return rule == TOUCH and (p[0] % FP_ONE == 0 or p[1] % FP_ONE == 0)

    def corners(p):
        out = []
        for r, c in _cells_holding(occ, p, every=on_line(p)):
            for cy in (r, r + 1):
                for cx in (c, c + 1):
                    q = (cx * FP_ONE, cy * FP_ONE)
                    if q not in out:
                        out.append(q)
        return out

    goal_corners = set() if lattice(g) else set(corners(g))

    def successors(p):
        out = []
        if lattice(p):
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    q = (p[0] + dx * FP_ONE, p[1] + dy * FP_ONE)
                    if (dx, dy) != (0, 0) and 0 <= q[0] <= w * FP_ONE and 0 <= q[1] <= h * FP_ONE:
                        out.append(q)
            if p in goal_corners:
                out.append(g)
        elif p == s:
            out.extend(corners(p))
            if not lattice(g) and set(_cells_holding(occ, s, True)) & set(_cells_holding(occ, g, True)):
                out.append(g)  # one cell holds both: the segment test decides
        return [q for q in out if valid(p, q)]

    def cell_of(p, q):
        return quadrant_cell(occ, (p[0] // FP_ONE, p[1] // FP_ONE), (q[0] - p[0], q[1] - p[1]))

    def double(p) -> bool:
        return rule == GPPC and lattice(p) and is_double(occ, p[0] // FP_ONE, p[1] // FP_ONE)

    def own_cell(p):
        return (p[1] // FP_ONE, p[0] // FP_ONE)

    dist = {(s, None): 0.0}
    prev: dict = {}
    heap = [(0.0, 0, s, None)]
    tick = 1
    while heap:
        d, _, p, back = heapq.heappop(heap)
        if d > dist[(p, back)]:
            continue
        if p == g:
            pts = [p]
            state = (p, back)
            while state[1] is not None:
                pts.append(state[1])
                state = prev[state]
            return d, [(x / FP_ONE, y / FP_ONE) for x, y in reversed(pts)]
        for q in successors(p):
            if double(p):
                want = own_cell(p) if back is None else cell_of(p, back)
                if cell_of(p, q) != want:
                    continue
            if q == g and double(q) and cell_of(q, p) != own_cell(q):
                continue
            nd = d + math.hypot((q[0] - p[0]) / FP_ONE, (q[1] - p[1]) / FP_ONE)
            if nd < dist.get((q, p), math.inf):
                dist[(q, p)] = nd
                prev[(q, p)] = (p, back)
                heapq.heappush(heap, (nd, tick, q, p))
                tick += 1
    return math.inf, None


def plan(occ, start, goal, planner, collision, **kw):
    return bcaco.plan(np.asarray(occ, dtype=bool), start, goal, planner=planner, collision=collision,
                      vertices="corners", **kw)  # fmt: skip


def assert_valid(occ, result, collision):
    pts = np.asarray(result.points, dtype=float)
    xs = np.array([to_fixed(x) for x in pts[:, 0]], dtype=np.int64)
    ys = np.array([to_fixed(y) for y in pts[:, 1]], dtype=np.int64)
    rule = GPPC if collision == "gppc" else TOUCH
    assert path_check(np.asarray(occ, dtype=bool), xs, ys, rule)[0] == -1, result.points
    assert result.points[0] == tuple(result.start_point) and result.points[-1] == tuple(result.goal_point)
    assert result.path == () and result.vertices == "corners"


EMPTY3 = np.zeros((3, 3), dtype=bool)
CENTRE3 = np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool)
#: Cells (0, 0) and (1, 1) blocked: lattice point (1, 1) is a double corner (free north-east, south-west).
DOUBLE3 = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool)
#: Cells (1, 2) and (2, 1) blocked: lattice point (2, 2) is a double corner whose own cell (2, 2) is free.
DOUBLE4 = np.array([[0, 0, 0, 0], [0, 0, 1, 0], [0, 1, 0, 0], [0, 0, 0, 0]], dtype=bool)


@pytest.mark.parametrize("collision", ["gppc", "touch"])
def test_an_empty_map_corner_to_corner(collision):
    a = plan(EMPTY3, Point(0, 0), Point(3, 3), "astar", collision)
    assert a.points == ((0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0))
    assert a.length == pytest.approx(3 * SQRT2, abs=1e-12) and a.stats["expanded"] == 4
    t = plan(EMPTY3, Point(0, 0), Point(3, 3), "theta-star", collision)
    assert t.points == ((0.0, 0.0), (3.0, 3.0)) and t.length == pytest.approx(4.242640687119285, abs=1e-12)
    for r in (a, t):
        assert r.status is Status.OK and r.nodes == len(r.points)
        assert_valid(EMPTY3, r, collision)


@pytest.mark.parametrize("collision", ["gppc", "touch"])
def test_around_one_blocked_cell(collision):
    a = plan(CENTRE3, Point(0, 0), Point(3, 3), "astar", collision)
    assert a.length == pytest.approx(2 + 2 * SQRT2, abs=1e-12)
    t = plan(CENTRE3, Point(0, 0), Point(3, 3), "theta-star", collision)
    assert t.length == pytest.approx(2 * math.sqrt(5), abs=1e-12)  # by the corner (2, 1) or (1, 2)
    assert len(t.points) == 3 and t.points[1] in ((2.0, 1.0), (1.0, 2.0))
    # cell centres as endpoints: joined to their cells' corners
    c = plan(CENTRE3, (0, 0), (2, 2), "astar", collision)
    assert c.points[0] == (0.5, 0.5) and c.points[-1] == (2.5, 2.5)
    assert c.length == pytest.approx(
        reference_lattice(CENTRE3, Point(0.5, 0.5), Point(2.5, 2.5), collision)[0]
    )
    for r in (a, t, c):
        assert_valid(CENTRE3, r, collision)


def test_through_a_double_corner_touch_passes_and_gppc_goes_round():
    assert plan(DOUBLE3, Point(2, 0), Point(0, 2), "astar", "touch").points == (
        (2.0, 0.0),
        (1.0, 1.0),
        (0.0, 2.0),
    )
    assert plan(DOUBLE3, Point(2, 0), Point(0, 2), "theta-star", "touch").points == ((2.0, 0.0), (0.0, 2.0))
    for planner in SEARCHES:
        touch = plan(DOUBLE3, Point(2, 0), Point(0, 2), planner, "touch")
        assert touch.length == pytest.approx(2 * SQRT2, abs=1e-12)
        gppc = plan(DOUBLE3, Point(2, 0), Point(0, 2), planner, "gppc")
        assert gppc.length == pytest.approx(4.0, abs=1e-12) and (1.0, 1.0) not in gppc.points
        assert_valid(DOUBLE3, touch, "touch")
        assert_valid(DOUBLE3, gppc, "gppc")
    theta = plan(DOUBLE3, Point(2, 0), Point(0, 2), "theta-star", "gppc")
    assert theta.points == ((2.0, 0.0), (2.0, 2.0), (0.0, 2.0))


def test_a_double_corner_that_cuts_the_map_in_two_under_gppc():
    occ = np.array([[1, 0], [0, 1]], dtype=bool)
    for planner in SEARCHES:
        assert plan(occ, Point(2, 0), Point(0, 2), planner, "touch").length == pytest.approx(2 * SQRT2)
        r = plan(occ, Point(2, 0), Point(0, 2), planner, "gppc")
        assert r.status is Status.NO_PATH and "different connected components" in r.message
        # the search itself agrees with the components: it exhausts the start's side
        problem = Problem(GridMap(occ), Point(2, 0), Point(0, 2), collision="gppc", vertices="corners")
        direct = PLANNERS[planner]().solve(problem, np.random.default_rng(0))
        assert direct.status is Status.NO_PATH and direct.points == ()


def test_a_start_on_a_double_corner_leaves_through_its_own_cell_under_gppc():
    for planner in SEARCHES:
        touch = plan(DOUBLE4, Point(2, 2), Point(0, 0), planner, "touch")
        assert touch.length == pytest.approx(2 * SQRT2, abs=1e-12)
        gppc = plan(DOUBLE4, Point(2, 2), Point(0, 0), planner, "gppc")
        assert_valid(DOUBLE4, gppc, "gppc")
        first = (gppc.points[1][0] - 2, gppc.points[1][1] - 2)
        assert first[0] >= 0 and first[1] >= 0, "the first segment runs into cell (2, 2)"
        back = plan(DOUBLE4, Point(0, 0), Point(2, 2), planner, "gppc")  # and a goal arrives through it
        assert_valid(DOUBLE4, back, "gppc")
        assert back.length == pytest.approx(gppc.length, abs=1e-12)
    assert plan(DOUBLE4, Point(2, 2), Point(0, 0), "astar", "gppc").length == pytest.approx(4 + SQRT2)
    assert plan(DOUBLE4, Point(2, 2), Point(0, 0), "theta-star", "gppc").length == pytest.approx(
        2 + math.sqrt(10), abs=1e-12
    )


def test_endpoints_in_one_cell_are_joined_directly():
    occ = np.zeros((1, 1), dtype=bool)
    for planner in SEARCHES:
        for collision in ("gppc", "touch"):
            r = plan(occ, Point(0.25, 0.5), Point(0.75, 0.5), planner, collision)
            assert r.points == ((0.25, 0.5), (0.75, 0.5)) and r.length == 0.5


def test_gppc_joins_no_points_closer_than_the_minimum():
    occ = np.zeros((2, 2), dtype=bool)
    e = 1 / 256  # below 0.01: the start may not stop at the lattice point (1, 1) under gppc
    start = Point(1 + e, 1)
    touch = plan(occ, start, Point(0, 0), "astar", "touch")
    assert touch.points[1] == (1.0, 1.0) and touch.length == pytest.approx(e + SQRT2, abs=1e-12)
    gppc = plan(occ, start, Point(0, 0), "astar", "gppc")
    assert (1.0, 1.0) not in gppc.points
    assert gppc.length == pytest.approx(math.hypot(e, 1) + 1, abs=1e-12)
    assert_valid(occ, gppc, "gppc")
    for collision in ("gppc", "touch"):
        t = plan(occ, start, Point(0, 0), "theta-star", collision)
        assert t.points == ((1 + e, 1.0), (0.0, 0.0))


def random_point(rng: np.random.Generator, shape: tuple[int, int], kind: int) -> Point:
    """A lattice point (kind 0), a cell centre (1) or a multiple of 1/4 (2) of a map of ``shape``."""
    h, w = shape
    if kind == 0:
        return Point(int(rng.integers(0, w + 1)), int(rng.integers(0, h + 1)))
    if kind == 1:
        return Point(int(rng.integers(0, w)) + 0.5, int(rng.integers(0, h)) + 0.5)
    return Point(int(rng.integers(0, 4 * w + 1)) / 4, int(rng.integers(0, 4 * h + 1)) / 4)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("collision", ["gppc", "touch"])
def test_astar_is_the_shortest_valid_lattice_path(seed, collision):
    rng = np.random.default_rng(seed)
    occ = rng.random((9, 11)) < 0.3
    done = 0
    for k in range(300):
        a, b = random_point(rng, occ.shape, k % 3), random_point(rng, occ.shape, (k // 3) % 3)
        try:
            problem = Problem(GridMap(occ), a, b, collision=collision, vertices="corners")
        except InputError:  # an endpoint in an obstacle
            continue
        if a == b:
            continue
        ref, ref_points = reference_lattice(occ, a, b, collision)
        r = bcaco.solve(problem, "astar")
        if ref_points is None:
            assert r.status is Status.NO_PATH
            continue
        assert r.status is Status.OK and r.length == pytest.approx(ref, rel=1e-12, abs=1e-12)
        assert_valid(occ, r, collision)
        t = bcaco.solve(problem, "theta-star")
        assert_valid(occ, t, collision)
        assert math.dist(tuple(a), tuple(b)) - 1e-9 <= t.length <= r.length + 1e-9
        done += 1
        if done >= 15:
            break
    assert done >= 6


def test_the_reference_reproduces_the_hand_cases():
    assert reference_lattice(DOUBLE3, Point(2, 0), Point(0, 2), "touch")[0] == pytest.approx(2 * SQRT2)
    assert reference_lattice(DOUBLE3, Point(2, 0), Point(0, 2), "gppc")[0] == pytest.approx(4.0)
    assert reference_lattice(DOUBLE4, Point(2, 2), Point(0, 0), "gppc")[0] == pytest.approx(4 + SQRT2)


@pytest.mark.parametrize("planner", SEARCHES)
def test_corner_mode_refuses_landmarks(planner):
    # a cost weight on a map without costs is plain length, as in centre mode
    assert plan(CENTRE3, (0, 0), (2, 2), planner, "gppc", cost_weight=1.0).status is Status.OK
    with pytest.raises(InputError, match="landmarks"):
        plan(CENTRE3, (0, 0), (2, 2), planner, "gppc", landmarks=2)


@pytest.mark.parametrize("collision", ["gppc", "touch"])
def test_corner_searches_weigh_graded_costs(collision):
    """With costs each move costs its exact integral (point_segment_cost): astar's cost is the least of
    every lattice path's, so at most the cost-blind path's cost; the result's cost is its points'."""
    from bcaco.geometry.corners import point_segment_cost

    rng = np.random.default_rng(3)
    occ = rng.random((12, 14)) < 0.2
    occ[0, 0] = occ[11, 13] = False
    costs = rng.random(occ.shape) * 0.9
    grid = GridMap(occ).with_cost(costs)
    field = 1.0 + 2.0 * costs

    def integral(r):
        f = [(round(x * FP_ONE), round(y * FP_ONE)) for x, y in r.points]
        return sum(point_segment_cost(occ, field, *f[k], *f[k + 1]) for k in range(len(f) - 1))

    for planner in SEARCHES:
        blind = bcaco.plan(grid, Point(0, 0), Point(14, 12), planner=planner, collision=collision,
                           vertices="corners")  # fmt: skip
        r = bcaco.plan(grid, Point(0, 0), Point(14, 12), planner=planner, collision=collision,
                       vertices="corners", cost_weight=2.0)  # fmt: skip
        if not blind:
            assert not r
            continue
        assert r.cost == pytest.approx(integral(r), rel=1e-12) and r.history == (r.cost,)
        assert r.cost >= r.length - 1e-12
        assert_valid(occ, r, collision)
        if planner == "astar":
            assert r.cost <= integral(blind) + 1e-9


def _two_rooms(side: int = 300) -> np.ndarray:
    """A map cut in two by a wall: a search from one side exhausts over 2^16 lattice points."""
    occ = np.zeros((side, side), dtype=bool)
    occ[:, side - 2] = True
    return occ


@pytest.mark.parametrize("planner", SEARCHES)
def test_the_termination_condition_is_honoured_between_batches(planner):
    occ = _two_rooms()
    cls = PLANNERS[planner]
    problem = Problem(GridMap(occ), Point(0, 0), Point(300, 300), collision="gppc", vertices="corners")
    flag = StopFlag()
    flag.set()
    r = cls().solve(problem, np.random.default_rng(0), Termination(flag=flag), RunInfo())
    assert r.status is Status.FAILED and r.stats["stopped"] == "interrupt"
    assert 0 < r.stats["expanded"] < 2 * 2**16 and "before any path" in r.message
    timed = Problem(GridMap(occ), Point(0, 0), Point(300, 300), collision="gppc", vertices="corners",
                    time_limit=1e-6)  # fmt: skip
    r = cls().solve(timed, np.random.default_rng(0), Termination(time_limit=1e-6), RunInfo())
    assert r.status is Status.FAILED and r.stats["stopped"] == "time_limit"
    done = cls().solve(problem, np.random.default_rng(0))  # uncut: the whole side, no path
    assert done.status is Status.NO_PATH and done.stats["expanded"] > 2**16


@pytest.mark.parametrize("planner", SEARCHES)
def test_the_memory_estimate_covers_the_lattice_and_the_limit_is_enforced(planner):
    problem = Problem(GridMap(np.zeros((50, 40), dtype=bool)), (0, 0), (49, 39), collision="touch",
                      vertices="corners")  # fmt: skip
    est = PLANNERS[planner]().estimate_memory(problem)
    assert est >= 41 * 51 * 42
    with pytest.raises(bcaco.MemoryLimitError):
        bcaco.solve(Problem(problem.map, (0, 0), (49, 39), collision="touch", vertices="corners",
                            memory_limit=est // 2), planner)  # fmt: skip
    r = bcaco.solve(problem, planner)
    assert r.stats["memory_bytes"] >= est


@pytest.mark.parametrize("any_angle", [False, True])
def test_a_search_resumed_in_small_batches_is_the_uninterrupted_one(any_angle):
    from bcaco.planners import _lattice, _search

    RUN = _search.RUNNING
    occ = np.random.default_rng(3).random((40, 50)) < 0.2
    occ[0, 0] = occ[-1, -1] = False
    s, g = Point(0.5, 0.5).fixed(), Point(49.25, 40).fixed()
    xs, ys, expanded = _lattice.lattice_search(occ, *s, *g, GPPC, any_angle)
    assert len(xs) > 2
    buf = _lattice.lattice_buffer(occ.shape)
    ends = np.empty(_lattice.ENDS, np.int64)
    _lattice.lattice_begin(occ, buf, ends, *s, *g, GPPC)
    calls = 1
    no_order = np.empty(0, np.int32)  # (no recording)
    while _lattice.lattice_expand(occ, buf, ends, GPPC, any_angle, 5, _search.NO_FIELD, no_order) == RUN:
        calls += 1
    meta = _search.search_meta(buf)
    bx, by = _lattice.lattice_path(buf, ends)
    assert calls > 10 and int(meta[2]) == expanded
    assert bx.tolist() == xs.tolist() and by.tolist() == ys.tolist()
