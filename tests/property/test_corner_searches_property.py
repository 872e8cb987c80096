"""Corner mode's "astar" and "theta-star" on random maps and endpoints (lattice points, cell centres, points
on grid lines, anywhere): every path valid by the exact validator, A* the shortest valid lattice path (an
independent Dijkstra), Theta* between the straight line and A*, and a path found exactly when the
component labels join start and goal (gppc: 4-connected free cells, touch: 8-connected) — also when the
planner runs without ``bcaco.solve``'s component check before it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import bcaco
from bcaco.errors import InputError
from bcaco.geometry.points import FP_ONE, Point
from bcaco.maps import GridMap
from bcaco.planners import PLANNERS
from bcaco.planners.problem import Problem
from bcaco.planners.result import Status
from tests.helpers import grids
from tests.unit.test_corner_searches import assert_valid, reference_lattice


@st.composite
def endpoint(draw, shape):
    """A point of the map's plane: a lattice point, a cell centre, a point on a grid line or any multiple
    of 2^-16 (coarse ones often)."""
    h, w = shape
    kind = draw(st.sampled_from(["lattice", "centre", "on_x", "on_y", "quarter", "fine"]))
    if kind == "lattice":
        return Point(draw(st.integers(0, w)), draw(st.integers(0, h)))
    if kind == "centre":
        return Point(draw(st.integers(0, w - 1)) + 0.5, draw(st.integers(0, h - 1)) + 0.5)
    fx = st.integers(0, w * FP_ONE).map(lambda v: v / FP_ONE)
    fy = st.integers(0, h * FP_ONE).map(lambda v: v / FP_ONE)
    if kind == "on_x":
        return Point(draw(st.integers(0, w)), draw(fy))
    if kind == "on_y":
        return Point(draw(fx), draw(st.integers(0, h)))
    if kind == "quarter":
        return Point(draw(st.integers(0, 4 * w)) / 4, draw(st.integers(0, 4 * h)) / 4)
    return Point(draw(fx), draw(fy))


@st.composite
def corner_problems(draw):
    occ = draw(grids(1, 8, 0.45))
    collision = draw(st.sampled_from(["gppc", "touch"]))
    start, goal = draw(endpoint(occ.shape)), draw(endpoint(occ.shape))
    try:
        return Problem(GridMap(occ), start, goal, collision=collision, vertices="corners")
    except InputError:  # an endpoint in an obstacle, or on a double corner whose own cell is blocked
        assume(False)


@settings(max_examples=250, deadline=None)
@given(problem=corner_problems())
def test_corner_searches_on_random_maps(problem):
    assume(problem.start_point != problem.goal_point)
    occ = problem.map.occupancy
    connected = problem.labels[problem.start] == problem.labels[problem.goal]
    ref, _ = reference_lattice(occ, problem.start_point, problem.goal_point, problem.collision)
    assert connected == math.isfinite(ref), "the components decide whether a valid lattice path exists"
    results = {}
    for name in ("astar", "theta-star"):
        r = bcaco.solve(problem, name)
        direct = PLANNERS[name]().solve(problem, np.random.default_rng(0))  # no component check first
        if not connected:
            assert r.status is Status.NO_PATH and direct.status is Status.NO_PATH
            continue
        assert r.status is Status.OK and direct.points == r.points
        assert_valid(occ, r, problem.collision)
        results[name] = r
    if connected:
        a, t = results["astar"], results["theta-star"]
        assert a.length == pytest.approx(ref, rel=1e-12, abs=1e-12)
        straight = math.dist(tuple(problem.start_point), tuple(problem.goal_point))
        assert straight - 1e-9 <= t.length <= a.length + 1e-9
