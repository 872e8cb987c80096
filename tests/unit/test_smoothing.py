"""LQ-S smoothing (paper §IV, SPEC §3): eq. (14) geometry, tangent continuity, safety rules, bad input,
the Fig. 5 comparison with the global B-spline, and the trajectory's CSV form."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

import bcaco
from bcaco.results import SMOOTHED_KEYS, smoothed_to_dict
from bcaco.smoothing import CSV_COLUMNS, CSV_WORLD_COLUMNS, lqs
from bcaco.smoothing.trajectory import SHARP, SHRUNK, SMOOTHED

EMPTY = bcaco.GridMap(np.zeros((21, 21), dtype=bool))
F_CELL = (10, 10)  # the turning point of the hand-made corners: centre (10.5, 10.5)


def centre(cell):
    return np.array([cell[1] + 0.5, cell[0] + 0.5])


def corner_path(d_in, d_out, k_in=6, k_out=None):
    """Cells P -> F -> N with F = F_CELL; ``d_in`` / ``d_out`` are (drow, dcol) directions of travel."""
    r, c = F_CELL
    k_out = k_out or (6 if max(abs(d_out[0]), abs(d_out[1])) == 1 else 1)
    p = (r - k_in * d_in[0], c - k_in * d_in[1])
    n = (r + k_out * d_out[0], c + k_out * d_out[1])
    return [p, F_CELL, n]


# interior angle P-F-N (degrees) -> (direction into F, direction out of F), as (drow, dcol)
CORNERS = {
    90.0: ((0, 1), (1, 0)),  # east, then south
    45.0: ((0, 1), (1, -1)),  # east, then back south-west
    135.0: ((0, 1), (1, 1)),  # east, then south-east
    180.0 - math.degrees(math.atan2(1, 6)): ((0, 1), (1, 6)),  # near-straight: ~170.5°
}


def interior_angle(p, f, n):
    a, b = p - f, n - f
    return math.degrees(math.atan2(abs(a[0] * b[1] - a[1] * b[0]), a @ b))


@pytest.mark.parametrize("angle", sorted(CORNERS))
@pytest.mark.parametrize("x_safe", [0.5, 0.3, 1.0])
def test_eq14_control_points(angle, x_safe):
    d_in, d_out = CORNERS[angle]
    path = corner_path(d_in, d_out)
    P, F, N = (centre(c) for c in path)
    assert interior_angle(P, F, N) == pytest.approx(angle, abs=1e-9)
    q = lqs.control_points(P, F, N, x_safe)
    q1, q2, q3, q4, q5 = q
    theta = math.radians(angle) / 2
    s = math.sin(theta)
    u1 = (P - F) / np.linalg.norm(P - F)
    u2 = (N - F) / np.linalg.norm(N - F)
    # (14a) |Q2 F| = |F Q4| = X, Q2 on F->P and Q4 on F->N
    assert np.linalg.norm(q2 - F) == pytest.approx(x_safe, abs=1e-12)
    assert np.linalg.norm(q4 - F) == pytest.approx(x_safe, abs=1e-12)
    assert np.allclose(q2, F + x_safe * u1, atol=1e-12) and np.allclose(q4, F + x_safe * u2, atol=1e-12)
    # Q3 the midpoint of Q2 Q4; (14c) |Q2 Q3| = |Q3 Q4| = X sin(theta)
    assert np.allclose(q3, (q2 + q4) / 2, atol=1e-12)
    assert np.linalg.norm(q3 - q2) == pytest.approx(x_safe * s, abs=1e-12)
    assert np.linalg.norm(q4 - q3) == pytest.approx(x_safe * s, abs=1e-12)
    # (14b) |Q1 Q2| = |Q2 Q3| and |Q4 Q5| = |Q3 Q4|: Q1 = F + X(1 + sin) u1, Q5 = F + X(1 + sin) u2
    assert np.linalg.norm(q2 - q1) == pytest.approx(x_safe * s, abs=1e-12)
    assert np.linalg.norm(q5 - q4) == pytest.approx(x_safe * s, abs=1e-12)
    assert np.allclose(q1, F + x_safe * (1 + s) * u1, atol=1e-12)
    assert np.allclose(q5, F + x_safe * (1 + s) * u2, atol=1e-12)
    assert lqs.corner_frame(P, F, N)[2] == pytest.approx(theta, abs=1e-12)


@pytest.mark.parametrize("angle", sorted(CORNERS))
def test_curve_tangent_continuity_and_triangle(angle):
    d_in, d_out = CORNERS[angle]
    path = corner_path(d_in, d_out)
    P, F, N = (centre(c) for c in path)
    q = lqs.control_points(P, F, N, 0.5)
    spl = lqs.lqs_spline(q)
    # ends: exactly Q1 and Q5 (clamped), tangents along the legs' directions of travel to 1e-9
    assert np.allclose(spl(0.0), q[0], atol=1e-12) and np.allclose(spl(1.0), q[4], atol=1e-12)
    t0, t1 = spl.derivative()(0.0), spl.derivative()(1.0)
    assert np.allclose(t0 / np.linalg.norm(t0), (F - P) / np.linalg.norm(F - P), atol=1e-9)
    assert np.allclose(t1 / np.linalg.norm(t1), (N - F) / np.linalg.norm(N - F), atol=1e-9)
    # inside the triangle Q1 F Q5 (barycentric coordinates >= 0)
    u = np.linspace(0, 1, 2001)
    pts = spl(u)
    T = np.column_stack([q[0] - F, q[4] - F])
    lam = np.linalg.solve(T, (pts - F).T).T  # pts = F + a (Q1 - F) + b (Q5 - F)
    assert (lam >= -1e-12).all() and (lam.sum(axis=1) <= 1 + 1e-12).all()
    # passes through Q3 at u = 1/2; its distance from the path is X sin(theta) cos(theta) <= X/2
    assert np.allclose(spl(0.5), q[2], atol=1e-12)
    theta = math.radians(angle) / 2
    traj = bcaco.smooth(path, EMPTY, x_safe=0.5)
    assert traj.max_deviation == pytest.approx(0.5 * math.sin(theta) * math.cos(theta), abs=1e-9)


@pytest.mark.parametrize("angle", sorted(CORNERS))
def test_trajectory_joins_the_legs_with_their_direction(angle):
    d_in, d_out = CORNERS[angle]
    path = corner_path(d_in, d_out)
    P, F, N = (centre(c) for c in path)
    traj = bcaco.smooth(path, EMPTY, x_safe=0.5)
    (corner,) = traj.corners
    assert corner.status == SMOOTHED and corner.x_safe == 0.5 and corner.index == 1
    q = corner.control_points
    pts, head = traj.points, traj.heading
    # start -> Q1 straight, curve, Q5 -> goal straight
    assert np.array_equal(pts[0], P) and np.array_equal(pts[-1], N)
    assert np.array_equal(pts[1], q[0]) and np.array_equal(pts[-2], q[4])
    leg_in = math.atan2(*(F - P)[::-1])
    leg_out = math.atan2(*(N - F)[::-1])
    assert head[0] == pytest.approx(leg_in, abs=1e-12)
    assert head[1] == pytest.approx(leg_in, abs=1e-9)  # the curve's tangent where it leaves the leg
    assert head[-2] == pytest.approx(leg_out, abs=1e-9)  # ... and where it joins the next leg
    # the curve's first chord leaves Q1 (nearly) along the leg; curvature 0 on the legs, finite on the curve
    assert traj.curvature[0] == 0.0 and traj.curvature[-1] == 0.0
    assert np.isfinite(traj.curvature).all() and traj.max_curvature > 0
    assert traj.length < traj.path_length
    assert traj.collision_free


def test_turning_direction_sets_the_curvature_sign():
    right = bcaco.smooth(corner_path((0, 1), (1, 0)), EMPTY)  # east then south: clockwise on screen
    left = bcaco.smooth(corner_path((0, 1), (-1, 0)), EMPTY)  # east then north
    assert (right.curvature >= 0).all() and (left.curvature <= 0).all()
    assert np.allclose(right.curvature, -left.curvature, rtol=1e-12, atol=1e-12)
    assert right.max_curvature == pytest.approx(left.max_curvature, rel=1e-12)


@pytest.mark.parametrize("angle", sorted(CORNERS))
@pytest.mark.parametrize("x_safe", [0.5, 0.2])
def test_max_curvature_is_exact_and_the_middle_span_straight(angle, x_safe):
    d_in, d_out = CORNERS[angle]
    P, F, N = (centre(c) for c in corner_path(d_in, d_out))
    q = lqs.control_points(P, F, N, x_safe)
    spl = lqs.lqs_spline(q)
    # dense one-sided evaluation of each knot span: the curvature never exceeds the reported maximum
    dense = []
    for a, b in ((0, 1 / 3), (1 / 3, 2 / 3), (2 / 3, 1)):
        u = np.linspace(a, b, 4001)[1:-1]
        d1, d2 = spl.derivative(1)(u), spl.derivative(2)(u)
        dense.append(np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.hypot(d1[:, 0], d1[:, 1]) ** 3)
    kmax = lqs.max_curvature(q)
    assert max(d.max() for d in dense) <= kmax * (1 + 1e-9)
    assert max(d.max() for d in dense) == pytest.approx(kmax, rel=1e-3)
    assert dense[1].max() < 1e-9  # Q2, Q3, Q4 collinear: the middle span is straight
    traj = bcaco.smooth(corner_path(d_in, d_out), EMPTY, x_safe=x_safe)
    assert traj.max_curvature == pytest.approx(kmax, rel=1e-12)
    # the samples: exact where the peak is at a knot (the knot samples carry it), close otherwise
    assert kmax * 0.98 <= np.abs(traj.curvature).max() <= kmax * (1 + 1e-12)
    # 90°: the arcs end with curvature 1 / (2 X sin^3(theta)) ... checked numerically: 4.0 at X = 0.5
    if angle == 90.0 and x_safe == 0.5:
        assert kmax == pytest.approx(4.0, rel=1e-12)


def test_straight_path_is_returned_unchanged():
    for path in ([(2, 1), (2, 2), (2, 3), (2, 7)], [(1, 1), (3, 3), (4, 4)], [(0, 0), (5, 0)]):
        for method in ("lqs", "bspline", "none"):
            traj = bcaco.smooth(path, EMPTY, method=method)
            assert np.array_equal(traj.points, [centre(c) for c in path]), (path, method)
            assert traj.length == bcaco.planners.path_length(path)
            assert traj.corners == () and traj.max_curvature == 0.0 and traj.max_deviation == 0.0
            assert traj.collision_free


def test_collinear_cells_are_not_corners():
    traj = bcaco.smooth([(0, 0), (0, 1), (0, 2), (0, 3), (1, 3), (2, 3)], EMPTY)
    assert [c.index for c in traj.corners] == [3]
    assert traj.corners[0].cell == (0, 3)


def test_neighbouring_corners_shrink_so_control_points_do_not_overlap():
    # a staircase with unit legs: at x_safe = 0.5 a 90° corner reaches 0.5 (1 + sin 45°) = 0.854 > 1/2
    path = [(0, 0), (0, 1), (1, 1), (1, 2), (2, 2), (2, 3), (3, 3)]
    traj = bcaco.smooth(path, EMPTY, x_safe=0.5)
    assert len(traj.corners) == 5
    for c in traj.corners:
        assert c.status == SHRUNK and "overlap" in c.reasons and c.x_safe < 0.5
    xy = [centre(c) for c in path]
    for a, b in zip(traj.corners, traj.corners[1:], strict=False):
        f_a, f_b = np.array(a.point), np.array(b.point)
        leg = np.linalg.norm(f_b - f_a)
        reach_a = np.linalg.norm(a.control_points[4] - f_a)  # Q5 of a
        reach_b = np.linalg.norm(b.control_points[0] - f_b)  # Q1 of b
        assert reach_a + reach_b <= leg + 1e-12
    # the first corner does not pass the start, the last not the goal
    assert np.linalg.norm(traj.corners[0].control_points[0] - traj.corners[0].point) <= 1.0 + 1e-12
    assert traj.length <= traj.path_length and traj.max_deviation <= 0.5
    assert traj.collision_free and np.array_equal(traj.points[0], xy[0])
    # a huge x_safe is shrunk the same way
    big = bcaco.smooth(path, EMPTY, x_safe=50.0)
    assert np.allclose([c.x_safe for c in big.corners], [c.x_safe for c in traj.corners])
    assert big.adjusted == tuple(c.index for c in big.corners)


def test_colliding_corner_gets_a_smaller_x_safe():
    occ = np.zeros((4, 4), dtype=bool)
    occ[1, 1] = True  # inside the corner (2,0) -> (2,2) -> (0,2)
    grid = bcaco.GridMap(occ)
    path = [(2, 0), (2, 2), (0, 2)]
    assert bcaco.smooth(path, grid, x_safe=0.5).corners[0].status == SMOOTHED
    traj = bcaco.smooth(path, grid, x_safe=1.0)
    (c,) = traj.corners
    assert c.status == SHRUNK and c.reasons == ("collision",) and c.halvings == 1 and c.x_safe == 0.5
    assert traj.collision_free and traj.adjusted == (1,) and traj.sharp == ()
    # the unrepaired curve at x_safe = 1 does collide
    q = lqs.control_points(centre(path[0]), centre(path[1]), centre(path[2]), 1.0)
    assert not bcaco.smoothing.polyline_free(occ, lqs.corner_curve(q, 31)[0], "strict")


def test_corner_left_sharp_when_no_x_safe_is_free():
    occ = np.zeros((4, 4), dtype=bool)
    occ[1, 1] = True
    traj = bcaco.smooth([(2, 0), (2, 2), (0, 2)], bcaco.GridMap(occ), x_safe=1.0, max_halvings=0)
    (c,) = traj.corners
    assert c.status == SHARP and "collides" in c.reasons and c.x_safe == 0.0 and c.control_points is None
    assert traj.sharp == (1,) and traj.collision_free
    assert np.array_equal(traj.points, [[0.5, 2.5], [2.5, 2.5], [2.5, 0.5]])
    assert traj.curvature[1] == math.inf and traj.max_curvature == math.inf


def test_reversal_is_kept_sharp():
    traj = bcaco.smooth([(0, 0), (0, 3), (0, 1)], EMPTY)
    (c,) = traj.corners
    assert c.status == SHARP and c.reasons == ("reversal",) and c.angle_deg == 0.0
    assert np.array_equal(traj.points, [[0.5, 0.5], [3.5, 0.5], [1.5, 0.5]])


def test_duplicate_cells_are_dropped_and_result_input():
    traj = bcaco.smooth([(0, 0), (0, 0), (0, 4), (0, 4), (4, 4)], EMPTY)
    assert [c.index for c in traj.corners] == [2]
    res = bcaco.plan(EMPTY, (0, 0), (20, 3), planner="astar", collision="touch")
    t = bcaco.smooth(res, EMPTY)
    assert t.collision == "touch" and t.path == res.path and t.path_length == pytest.approx(res.length)
    assert bcaco.smooth(res, EMPTY, collision="strict").collision == "strict"


# -- bad input ------------------------------------------------------------------------------------------

PATH = [(0, 0), (0, 4), (4, 4)]


@pytest.mark.parametrize("x_safe", [0, -1, 0.0, -0.5, math.nan, math.inf, "abc", "0.5", None, True, [0.5]])
def test_bad_x_safe(x_safe):
    with pytest.raises(bcaco.InputError, match="x_safe") as exc:
        bcaco.smooth(PATH, EMPTY, x_safe=x_safe)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize(
    "path, match",
    [
        ([], "empty path"),
        ([(3, 3)], "single-point"),
        ([(3, 3), (3, 3)], "all the same"),
        ([(0, 0), (0, 21)], r"path cell 1 \(0,21\) is outside the 21x21 map"),
        ([(-1, 0), (0, 5)], r"path cell 0 \(-1,0\) is outside"),
        ([(0, 0), (0.5, 3)], "not a pair of integers"),
        ([(0, 0, 0), (1, 1, 1)], "shape"),
        ("0,0 1,1", "expected a path"),
        (None, "expected a path"),
    ],
)
def test_bad_paths(path, match):
    with pytest.raises(bcaco.InputError, match=match) as exc:
        bcaco.smooth(path, EMPTY)
    assert "\n" not in str(exc.value)


def test_path_on_obstacle_unknown_method_and_failed_result():
    occ = np.zeros((5, 5), dtype=bool)
    occ[0, 2] = True
    with pytest.raises(bcaco.InputError, match=r"path cell 1 \(0,2\) is on an obstacle"):
        bcaco.smooth([(0, 0), (0, 2), (2, 2)], bcaco.GridMap(occ))
    with pytest.raises(
        bcaco.InputError, match="unknown smoothing method 'spline'; valid: lqs, bspline, none"
    ):
        bcaco.smooth(PATH, EMPTY, method="spline")
    with pytest.raises(bcaco.InputError, match="unknown collision rule"):
        bcaco.smooth(PATH, EMPTY, collision="loose")
    wall = np.zeros((3, 3), dtype=bool)
    wall[:, 1] = True
    res = bcaco.plan(bcaco.GridMap(wall), (0, 0), (0, 2), planner="astar")
    with pytest.raises(bcaco.InputError, match="has no path"):
        bcaco.smooth(res, wall)


# -- Fig. 5: the global B-spline strays further from the path than LQ-S ---------------------------------

#: The "exact" path on the classic 20x20 map, (0,0) -> (19,19), touch (frozen: the test does not re-plan).
FIG5_PATH = [
    (0, 0),
    (2, 0),
    (3, 1),
    (4, 3),
    (5, 4),
    (7, 5),
    (8, 6),
    (8, 8),
    (6, 10),
    (6, 13),
    (12, 19),
    (19, 19),
]


def test_fig5_global_bspline_deviates_more_than_lqs():
    grid = bcaco.maps.literature("g20_classic")
    assert bcaco.path_is_free(grid.occupancy, FIG5_PATH, "touch")
    lq = bcaco.smooth(FIG5_PATH, grid, "lqs", 0.5, collision="touch")
    bs = bcaco.smooth(FIG5_PATH, grid, "bspline", collision="touch")
    path_len = 34.02848514110362
    assert lq.path_length == pytest.approx(path_len) and bs.path_length == pytest.approx(path_len)
    # measured numbers (README "Smoothing (§IV)")
    assert lq.max_deviation == pytest.approx(0.1278, abs=5e-4)
    assert bs.max_deviation == pytest.approx(1.1363, abs=5e-4)
    assert lq.length == pytest.approx(33.6763, abs=5e-4)
    assert bs.length == pytest.approx(32.1757, abs=5e-4)
    assert lq.max_curvature == pytest.approx(3.3137, abs=5e-3)
    assert bs.max_curvature == pytest.approx(0.5643, abs=5e-3)
    # the paper's claim: LQ-S fits the path far more closely (here 8.9x), and stays collision-free
    assert bs.max_deviation > 5 * lq.max_deviation
    assert lq.collision_free and not bs.collision_free
    assert len(lq.corners) == 10 and lq.sharp == ()
    # both start and end at the centres; the global one too is clamped
    for t in (lq, bs):
        assert np.array_equal(t.points[0], [0.5, 0.5]) and np.array_equal(t.points[-1], [19.5, 19.5])


def test_global_bspline_degree_follows_the_number_of_points():
    from bcaco.smoothing.bspline import global_bspline

    assert global_bspline(np.array([[0, 0], [1, 0], [1, 1]])).k == 2
    assert global_bspline(np.array([[0, 0], [1, 0], [1, 1], [2, 1], [2, 2]])).k == 3
    t = bcaco.smooth([(0, 0), (0, 4), (4, 4)], EMPTY, "bspline")
    assert np.array_equal(t.points[0], [0.5, 0.5]) and np.array_equal(t.points[-1], [4.5, 4.5])
    assert t.corners == () and t.x_safe is None


# -- trajectory output -------------------------------------------------------------------------------


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


def test_csv_columns_without_and_with_resolution(tmp_path):
    traj = bcaco.smooth(PATH, EMPTY)
    header, table = read_csv(traj.write_csv(tmp_path / "t.csv"))
    assert tuple(header) == CSV_COLUMNS == ("x", "y", "heading_rad", "curvature")
    assert table.shape == (len(traj), 4)
    assert np.array_equal(table[:, :2], traj.points) and np.array_equal(table[:, 2], traj.heading)
    assert np.array_equal(table[:, 3], traj.curvature)

    grid = EMPTY.with_(resolution=0.05, origin=(-1.0, 2.0, 0.0))
    header, table = read_csv(bcaco.smooth(PATH, grid).write_csv(tmp_path / "w.csv", grid))
    assert tuple(header) == CSV_COLUMNS + CSV_WORLD_COLUMNS
    assert tuple(header[4:]) == ("x_m", "y_m", "yaw_rad")
    x, y, heading = table[:, 0], table[:, 1], table[:, 2]
    assert np.allclose(table[:, 4], -1.0 + 0.05 * x) and np.allclose(table[:, 5], 2.0 + 0.05 * (21 - y))
    assert np.allclose(np.cos(table[:, 6]), np.cos(-heading)) and np.allclose(
        np.sin(table[:, 6]), np.sin(-heading)
    )
    # first leg goes +x (east): heading 0, yaw 0; last leg goes +y in the grid (south): yaw -pi/2 in the world
    assert table[0, 2] == 0.0 and table[0, 6] == 0.0
    assert table[-1, 2] == pytest.approx(math.pi / 2) and table[-1, 6] == pytest.approx(-math.pi / 2)


def test_polyline_trajectory_marks_sharp_vertices(tmp_path):
    traj = bcaco.smooth([(0, 0), (0, 2), (0, 4), (4, 4)], EMPTY, method="none")
    assert traj.method == "none" and len(traj) == 4
    assert list(traj.curvature) == [0.0, 0.0, math.inf, 0.0]
    assert traj.length == traj.path_length == 8.0
    _, table = read_csv(traj.write_csv(tmp_path / "p.csv"))
    assert table[2, 3] == math.inf


def test_json_object_has_the_spec_keys():
    traj = bcaco.smooth(PATH, EMPTY)
    d = smoothed_to_dict(traj)
    assert tuple(d) == SMOOTHED_KEYS
    assert d["method"] == "lqs" and d["points"][0] == [0.5, 0.5] and d["collision_free"] is True
    sharp = bcaco.smooth(
        [(2, 0), (2, 2), (0, 2)], bcaco.GridMap(np.eye(4, dtype=bool)[::-1] * 0), method="none"
    )
    assert smoothed_to_dict(sharp)["max_curvature"] is None  # inf -> null
    assert "lqs" in repr(traj) and "collision_free=True" in repr(traj)
