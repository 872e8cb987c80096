"""Smoothing every planner's path on random maps (hypothesis): the LQ-S trajectory is safe and faithful.

For every registered planner (small maps, ``iterations=10, ants=10`` where it has them) and both collision
rules: the "lqs" trajectory reports ``collision_free`` (always, for a free path: a corner that cannot be
made free is left sharp) and that is confirmed twice, by the conservative float kernel on the output
points and by an independent dense point check; it starts exactly at the start centre and ends at the
goal centre, is never longer than the path and strays at most ``x_safe`` (indeed ``x_safe/2``) from it.
The global B-spline, when it says it is collision-free, passes the dense check too.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import bcaco
from bcaco.geometry import components
from bcaco.smoothing import lattice_points, polyline_free
from tests.helpers import grids

#: Length / deviation comparisons allow this much float rounding (grid units).
TOL = 1e-9
FAST = {"iterations": 10, "ants": 10}


def dense_violation(occ: np.ndarray, points: np.ndarray, rule: str, step: float = 0.01) -> bool:
    """Independent check: sample every segment every ``step`` and test each sample against the obstacles.

    ``strict``: a sample in a closed obstacle square (or outside the map) is a violation; ``touch``: a
    sample inside an open square shrunk by 1e-9 (so rounding at a corner passage is not flagged).
    """
    occ = np.asarray(occ, dtype=bool)
    h, w = occ.shape
    pts = np.asarray(points, dtype=float)
    chunks = [pts[-1:]]
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = max(2, int(math.ceil(math.dist(a, b) / step)) + 1)
        t = np.linspace(0.0, 1.0, n)[:, None]
        chunks.append(a + t * (b - a))
    s = np.vstack(chunks)
    x, y = s[:, 0], s[:, 1]
    if rule == "strict":
        cols = [np.floor(x), np.ceil(x) - 1]  # both squares when x is on a grid line
        rows = [np.floor(y), np.ceil(y) - 1]
        for cc in cols:
            for rr in rows:
                c, r = cc.astype(int), rr.astype(int)
                outside = (r < 0) | (r >= h) | (c < 0) | (c >= w)
                if outside.any():
                    return True
                if occ[r, c].any():
                    return True
        return False
    c, r = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = x - c, y - r
    inner = (fx > 1e-9) & (fx < 1 - 1e-9) & (fy > 1e-9) & (fy < 1 - 1e-9)
    inside = (r >= 0) & (r < h) & (c >= 0) & (c < w)
    if (~inside & inner).any():
        return True
    r, c, inner = r[inside], c[inside], inner[inside]
    return bool((occ[r, c] & inner).any())


def distance_to_path(points: np.ndarray, path_xy: np.ndarray) -> np.ndarray:
    """Distance of each point to the polyline ``path_xy`` (numpy, independent of the package)."""
    best = np.full(len(points), np.inf)
    for a, b in zip(path_xy[:-1], path_xy[1:], strict=True):
        d = b - a
        t = np.clip(((points - a) @ d) / (d @ d), 0.0, 1.0)
        best = np.minimum(best, np.hypot(*(a + t[:, None] * d - points).T))
    return best


def densify(points: np.ndarray, step: float = 0.01) -> np.ndarray:
    out = [points[-1:]]
    for a, b in zip(points[:-1], points[1:], strict=True):
        n = max(2, int(math.ceil(math.dist(a, b) / step)) + 1)
        out.append(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a))
    return np.vstack(out)


@st.composite
def problems(draw, rule: str):
    occ = draw(grids(3, 9, 0.45))
    labels = components(occ, rule)
    free = [tuple(int(v) for v in rc) for rc in np.argwhere(~occ)]
    if len(free) < 2:
        occ = occ.copy()
        occ[0, 0] = occ[-1, -1] = False
        labels = components(occ, rule)
        free = [tuple(int(v) for v in rc) for rc in np.argwhere(~occ)]
    start = draw(st.sampled_from(free))
    same = [c for c in free if labels[c] == labels[start] and c != start]
    goal = draw(st.sampled_from(same)) if same else start
    x_safe = draw(st.one_of(st.just(0.5), st.floats(0.05, 3.0)))
    return occ, start, goal, x_safe


def planner_params(name: str) -> dict:
    specs = {s.name for s in bcaco.get_planner(name).Params.specs()}
    return {k: v for k, v in FAST.items() if k in specs}


def check_trajectory(traj, occ, rule, path, x_safe=None):
    xy = np.array([[c + 0.5, r + 0.5] for r, c in path])
    assert np.array_equal(traj.points[0], xy[0]) and np.array_equal(traj.points[-1], xy[-1])
    if traj.collision_free:
        allowed = lattice_points(path, occ.shape)
        assert polyline_free(occ, traj.points, rule, allowed)
        assert not dense_violation(occ, traj.points, rule)
    if x_safe is not None:
        assert traj.length <= traj.path_length + TOL
        assert traj.max_deviation <= x_safe / 2 + TOL
        assert distance_to_path(densify(traj.points), xy).max() <= x_safe / 2 + TOL


def smooth_every_planner(occ, start, goal, rule, x_safe) -> list:
    """Plan with every registered planner, smooth, check; returns the LQ-S trajectories."""
    grid = bcaco.GridMap(occ)
    assert bcaco.PLANNERS, "no planner registered"
    out = []
    for name in bcaco.PLANNERS:
        res = bcaco.plan(grid, start, goal, planner=name, seed=0, collision=rule, **planner_params(name))
        if not res or len(res.path) < 2:
            continue
        traj = bcaco.smooth(res, grid, "lqs", x_safe)
        out.append(traj)
        assert traj.collision == rule and traj.path == res.path
        # the planner's path is free, so LQ-S always ends up collision-free (a corner falls back to sharp)
        assert traj.collision_free, (name, res.path)
        check_trajectory(traj, occ, rule, res.path, x_safe)
        for c in traj.corners:
            assert 0.0 <= c.x_safe <= x_safe
            assert (c.status == "smoothed") == (c.x_safe == x_safe)
        bs = bcaco.smooth(res, grid, "bspline")
        check_trajectory(bs, occ, rule, res.path)
    return out


@pytest.mark.parametrize("rule", ["strict", "touch"])
@settings(max_examples=25, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(data=st.data())
def test_lqs_trajectory_of_every_planner_is_safe_and_faithful(rule, data):
    occ, start, goal, x_safe = data.draw(problems(rule))
    smooth_every_planner(occ, start, goal, rule, x_safe)


@pytest.mark.parametrize("rule", ["strict", "touch"])
def test_seeded_maps_exercise_the_repairs(rule):
    """Seeded random 9x9 maps (density 0.3): the same checks, and proof that they reach the repair paths
    (corners shrunk for room, and under ``touch`` corners halved because their curve collided)."""
    rng = np.random.default_rng(4)
    reasons: dict[str, int] = {}
    for _ in range(12):
        occ = rng.random((9, 9)) < 0.3
        occ[0, 0] = occ[8, 8] = False
        if components(occ, rule)[0, 0] != components(occ, rule)[8, 8]:
            continue
        for traj in smooth_every_planner(occ, (0, 0), (8, 8), rule, 0.5):
            for c in traj.corners:
                for r in c.reasons:
                    reasons[r] = reasons.get(r, 0) + 1
    assert reasons.get("overlap", 0) > 0
    if rule == "touch":
        assert reasons.get("collision", 0) > 0


@settings(max_examples=30)
@given(st.data())
def test_random_walk_paths(data):
    """Arbitrary (not shortest, possibly self-crossing) 8-neighbour walks on an empty map."""
    h = w = 12
    occ = np.zeros((h, w), dtype=bool)
    cell = (data.draw(st.integers(0, h - 1)), data.draw(st.integers(0, w - 1)))
    path = [cell]
    for _ in range(data.draw(st.integers(1, 15))):
        moves = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]
        moves = [(cell[0] + dr, cell[1] + dc) for dr, dc in moves]
        moves = [m for m in moves if 0 <= m[0] < h and 0 <= m[1] < w]
        cell = data.draw(st.sampled_from(moves))
        path.append(cell)
    x_safe = data.draw(st.floats(0.05, 2.0))
    rule = data.draw(st.sampled_from(["strict", "touch"]))
    traj = bcaco.smooth(path, occ, "lqs", x_safe, collision=rule)
    assert traj.collision_free
    check_trajectory(traj, occ, rule, path, x_safe)
