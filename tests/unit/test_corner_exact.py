""" "exact" in corner mode: the Euclidean shortest path between real points (the ANYA/Polyanya optimum
under gppc), checked against hand cases, an independent brute force and the published optima."""

from __future__ import annotations

import csv
import heapq
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import bcaco
from bcaco import Point, StopFlag
from bcaco.geometry.corners import FREE, GPPC, TOUCH, is_double_corner, path_check, point_free, segment_check
from bcaco.geometry.points import FP_ONE
from bcaco.results import result_from_dict, result_to_dict
from tests.helpers import grids, shared_data

G20 = bcaco.maps.literature("g20_classic")
RULES = {"touch": TOUCH, "gppc": GPPC}


def valid(occ, result, rule: str) -> bool:
    pts = result.points_array()
    xs = np.round(pts[:, 0] * FP_ONE).astype(np.int64)
    ys = np.round(pts[:, 1] * FP_ONE).astype(np.int64)
    return path_check(np.asarray(occ, dtype=bool), xs, ys, RULES[rule])[0] == -1


def brute_force(occ, s, t, rule: str) -> float:
    """Dijkstra over every free lattice point and the two end points, an edge wherever the exact segment
    test passes (under gppc no double corner as a vertex: a bend there stays in one quadrant, and a
    shortest path never needs one). No tautness, no visibility scan: independent of the planner."""
    occ = np.asarray(occ, dtype=bool)
    h, w = occ.shape
    code = RULES[rule]

    def vertex(x: int, y: int) -> bool:
        return point_free(occ, x * FP_ONE, y * FP_ONE, code) and not (
            code == GPPC and is_double_corner(occ, x, y)
        )

    pts = [s] + [(x, y) for y in range(h + 1) for x in range(w + 1) if vertex(x, y)] + [t]
    fx = [(round(p[0] * FP_ONE), round(p[1] * FP_ONE)) for p in pts]
    n = len(pts)
    dist = [math.inf] * n
    dist[0] = 0.0
    done = [False] * n
    heap = [(0.0, 0)]
    while heap:
        d, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        if u == n - 1:
            return d
        for v in range(n):
            if done[v] or fx[u] == fx[v]:
                continue
            if u == 0 or v == n - 1:  # an end point: the whole path rule (a double corner's quadrant)
                pair = (np.array([fx[u][0], fx[v][0]]), np.array([fx[u][1], fx[v][1]]))
                ok = path_check(occ, pair[0], pair[1], code)[0] == -1 if code == GPPC else True
                ok = ok and segment_check(occ, *fx[u], *fx[v], code)[0] == FREE
            else:
                ok = segment_check(occ, *fx[u], *fx[v], code)[0] == FREE
            if ok:
                nd = d + math.hypot(pts[u][0] - pts[v][0], pts[u][1] - pts[v][1])
                if nd < dist[v]:
                    dist[v] = nd
                    heapq.heappush(heap, (nd, v))
    return math.inf


def test_the_paper_map_from_centre_to_centre():
    touch = bcaco.plan(G20, (0, 0), (19, 19), planner="exact", collision="touch", vertices="corners")
    assert touch.length == pytest.approx(28.51726198039224, abs=1e-12)  # SPEC §6: 28.5173
    assert touch.points[0] == (0.5, 0.5) and touch.points[-1] == (19.5, 19.5) and touch.path == ()
    gppc = bcaco.plan(G20, (0, 0), (19, 19), planner="exact", collision="gppc", vertices="corners")
    assert gppc.length == pytest.approx(32.75811084128265, abs=1e-12)
    assert valid(G20.occupancy, touch, "touch") and valid(G20.occupancy, gppc, "gppc")
    centres = bcaco.plan(G20, (0, 0), (19, 19), planner="exact", collision="touch")
    assert touch.length < gppc.length < centres.length  # 34.0285: corners shorten it


def test_around_one_blocked_cell():
    occ = np.zeros((3, 3), dtype=bool)
    occ[1, 1] = True
    for rule in ("touch", "gppc"):
        r = bcaco.plan(occ, Point(0, 0), Point(3, 3), planner="exact", collision=rule, vertices="corners")
        assert r.length == pytest.approx(2 * math.sqrt(5), abs=1e-12)  # via (2, 1) or (1, 2)
        assert r.nodes == 3 and valid(occ, r, rule)
    free = bcaco.plan(np.zeros((3, 3), bool), Point(0, 0), Point(3, 3), planner="exact", collision="gppc",
                      vertices="corners")  # fmt: skip
    assert free.length == pytest.approx(3 * math.sqrt(2), abs=1e-12) and free.nodes == 2


def test_a_double_corner_is_passed_under_touch_only():
    occ = np.array([[1, 0], [0, 1]], dtype=bool)  # blocked cells meet at (1, 1)
    touch = bcaco.plan(occ, Point(0, 2), Point(2, 0), planner="exact", collision="touch", vertices="corners")
    assert touch.length == pytest.approx(2 * math.sqrt(2)) and touch.nodes == 2
    gppc = bcaco.plan(occ, Point(0.5, 1.5), Point(1.5, 0.5), planner="exact", collision="gppc",
                      vertices="corners")  # fmt: skip
    assert gppc.status == "no_path" and "different connected components" in gppc.message


def test_touch_follows_grid_lines_between_blocked_cells():
    """Under touch a grid line is free even between two blocked cells: through a solid wall."""
    occ = np.zeros((3, 3), dtype=bool)
    occ[:, 1] = True  # a wall, one cell thick, top to bottom
    touch = bcaco.plan(occ, Point(0.5, 1.5), Point(2.5, 1.5), planner="exact", collision="touch",
                       vertices="corners")  # fmt: skip
    assert touch.length == pytest.approx(2 * math.hypot(0.5, 0.5) + 1.0)  # to (1,1), along y=1, down
    gppc = bcaco.plan(occ, Point(0.5, 1.5), Point(2.5, 1.5), planner="exact", collision="gppc",
                      vertices="corners")  # fmt: skip
    assert gppc.status == "no_path"


@settings(max_examples=40, deadline=None)
@given(occ=grids(1, 6, 0.45), data=st.data(), rule=st.sampled_from(["touch", "gppc"]))
def test_exact_equals_the_brute_force_optimum(occ, data, rule):
    h, w = occ.shape
    code = RULES[rule]

    def point():
        kind = data.draw(st.sampled_from(["lattice", "centre", "quarter"]))
        if kind == "lattice":
            return (data.draw(st.integers(0, w)), data.draw(st.integers(0, h)))
        if kind == "centre":
            return (data.draw(st.integers(0, w - 1)) + 0.5, data.draw(st.integers(0, h - 1)) + 0.5)
        return (data.draw(st.integers(0, 4 * w)) / 4, data.draw(st.integers(0, 4 * h)) / 4)

    s, t = point(), point()
    fs, ft = [(round(p[0] * FP_ONE), round(p[1] * FP_ONE)) for p in (s, t)]
    if s == t or not point_free(occ, *fs, code) or not point_free(occ, *ft, code):
        return
    try:
        r = bcaco.plan(occ, Point(*s), Point(*t), planner="exact", collision=rule, vertices="corners")
    except bcaco.InputError:  # e.g. a gppc end point on a double corner whose own cell is blocked
        return
    want = brute_force(occ, s, t, rule)
    if math.isinf(want):
        assert not r
        return
    assert r, r.message
    assert r.length == pytest.approx(want, rel=1e-9, abs=1e-12)
    assert valid(occ, r, rule)


@settings(max_examples=25, deadline=None)
@given(occ=grids(2, 8, 0.4), data=st.data())
def test_corners_never_longer_than_centres(occ, data):
    """From centre to centre, the corner optimum (touch) is at most the centre-to-centre one."""
    free = np.argwhere(~occ)
    if len(free) < 2:
        return
    a = tuple(int(v) for v in free[data.draw(st.integers(0, len(free) - 1))])
    b = tuple(int(v) for v in free[data.draw(st.integers(0, len(free) - 1))])
    centres = bcaco.plan(occ, a, b, planner="exact", collision="touch")
    corners = bcaco.plan(occ, a, b, planner="exact", collision="touch", vertices="corners")
    if centres:
        assert corners.length <= centres.length + 1e-9


def test_a_stop_flag_and_the_refusals():
    flag = StopFlag()
    flag.set()
    big = bcaco.maps.synthetic.random_map(300, 0.2, 1, collision="strict")
    r = bcaco.plan(big, Point(0, 0), Point(300, 300), planner="exact", collision="gppc", vertices="corners",
                   stop_flag=flag, memory_limit=None)  # fmt: skip
    assert r.stats["stopped"] == "interrupt" and not r
    with pytest.raises(bcaco.MemoryLimitError):
        bcaco.plan(big, Point(0, 0), Point(300, 300), planner="exact", collision="gppc", vertices="corners",
                   memory_limit=10_000)  # fmt: skip
    costly = G20.with_cost(np.full(G20.shape, 0.5))
    with pytest.raises(bcaco.InputError, match="weighted-region"):
        bcaco.plan(
            costly, (0, 0), (19, 19), planner="exact", collision="gppc", vertices="corners", cost_weight=1
        )
    with pytest.raises(bcaco.InputError, match="collision=strict does not apply to vertices=corners"):
        bcaco.plan(G20, (0, 0), (19, 19), planner="exact", collision="strict", vertices="corners")


def test_collision_defaults_to_the_node_sets_rule():
    corners = bcaco.plan(G20, Point(0, 0), (19, 19), planner="exact", vertices="corners")
    gppc = bcaco.plan(G20, Point(0, 0), (19, 19), planner="exact", vertices="corners", collision="gppc")
    assert corners.collision == "gppc" and corners.points == gppc.points
    assert bcaco.plan(G20, (0, 0), (19, 19), planner="exact").collision == "strict"
    assert bcaco.make_problem(G20, (0, 0), (0, 1), vertices="corners").collision == "gppc"
    assert bcaco.make_problem(G20, (0, 0), (0, 1), collision="touch").collision == "touch"


def test_json_of_a_corner_result_round_trips():
    r = bcaco.plan(G20, Point(0, 0), (19, 19), planner="exact", collision="gppc", vertices="corners")
    d = result_to_dict(r, G20)
    assert d["vertices"] == "corners" and d["path"] == [] and d["start"] is None and d["goal"] == [19, 19]
    assert d["start_point"] == [0.0, 0.0] and d["goal_point"] == [19.5, 19.5]
    assert d["points"][0] == [0.0, 0.0] and len(d["points"]) == d["nodes"]
    back = result_from_dict(d)
    assert back.points == r.points and back.vertices == "corners" and back.start_point == Point(0, 0)


@pytest.mark.parametrize("name", ["AR0500SR", "maze512-2-5", "random512-20-0", "Milan_1_1024"])
def test_the_published_any_angle_optima(name):
    """A sample of the MovingAI any-angle queries (every 25th; all 800 in benchmarks/anyangle.py): the
    GPPC convention (the scen's (x, y) is the lattice point), the published ANYA length (equal to
    Polyanya's on these rows) to 1e-6 relative, every path valid."""
    root = shared_data("movingai", "anyangle")
    grid = bcaco.maps.read_movingai_map(root / "maps" / f"{name}.map")
    rows = (root / "scen" / f"{name}.map.scen").read_text().splitlines()[1:]
    with open(root / "results" / f"anya_{name}_result.csv", newline="") as f:
        anya = list(csv.DictReader(f, delimiter=";"))
    for i in range(0, len(rows), 25):
        sx, sy, gx, gy = (int(v) for v in rows[i].split("\t")[4:8])
        r = bcaco.plan(grid, Point(sx, sy), Point(gx, gy), planner="exact", collision="gppc",
                       vertices="corners", memory_limit=None)  # fmt: skip
        assert r.length == pytest.approx(float(anya[i]["length"]), rel=1e-6), i
        assert valid(grid.occupancy, r, "gppc"), i


@settings(max_examples=30, deadline=None)
@given(occ=grids(2, 9, 0.4), data=st.data(), rule=st.sampled_from(["touch", "gppc"]))
def test_exact_is_never_longer_than_theta_star_nor_theta_star_than_astar(occ, data, rule):
    """Between lattice points: exact (the Euclidean optimum) <= theta-star (any-angle on the lattice) <=
    astar (the 8-connected lattice optimum) in corner mode; each path valid."""
    h, w = occ.shape
    s = Point(data.draw(st.integers(0, w)), data.draw(st.integers(0, h)))
    t = Point(data.draw(st.integers(0, w)), data.draw(st.integers(0, h)))
    if s == t:
        return
    try:
        runs = [bcaco.plan(occ, s, t, planner=p, collision=rule, vertices="corners")
                for p in ("exact", "theta-star", "astar")]  # fmt: skip
    except bcaco.InputError:  # an end point in no free cell (gppc) or on a refused double corner
        return
    exact, theta, astar = runs
    assert bool(exact) == bool(theta) == bool(astar)
    if exact:
        assert exact.length <= theta.length + 1e-9 and theta.length <= astar.length + 1e-9
        assert all(valid(occ, r, rule) for r in runs)


def test_bcaco_in_corner_mode_weighs_graded_costs():
    from bcaco.geometry.corners import point_segment_cost

    rng = np.random.default_rng(0)
    costly = G20.with_cost(rng.random(G20.shape) * 0.8)
    plain = bcaco.plan(costly, (0, 0), (19, 19), seed=1, collision="touch", vertices="corners")
    assert plain.cost == plain.length and plain.length == pytest.approx(28.51726198039224)
    r = bcaco.plan(costly, (0, 0), (19, 19), seed=1, collision="touch", vertices="corners", cost_weight=3.0)
    pts = [(round(x * FP_ONE), round(y * FP_ONE)) for x, y in r.points]
    field = 1.0 + 3.0 * costly.cost
    again = sum(point_segment_cost(G20.occupancy, field, *pts[k], *pts[k + 1]) for k in range(len(pts) - 1))
    assert r.cost == pytest.approx(again, rel=1e-12) and r.history[-1] == pytest.approx(r.cost, rel=1e-12)
    assert r.cost >= r.length >= plain.length and valid(G20.occupancy, r, "touch")
