"""Corner mode's "aco", "iaco" and "tdi-msaco" on random maps and endpoints (lattice points, cell centres,
points on grid lines, anywhere): every path valid by the exact validator and no shorter than the optimum
of the colonies' lattice graph, that optimum the independent reference's (and for one step the
corner-mode A*'s), a path exactly when the component labels join start and goal — also when the planner
runs without ``bcaco.solve``'s component check before it — and seeded runs repeat."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import bcaco
from bcaco.planners import PLANNERS
from bcaco.planners.result import Status
from tests.property.test_corner_searches_property import corner_problems
from tests.unit.test_corner_colonies import graph_optimum, reference_multistep
from tests.unit.test_corner_searches import assert_valid


@settings(max_examples=200, deadline=None)
@given(
    problem=corner_problems(),
    planner=st.sampled_from(["aco", "iaco", "tdi-msaco"]),
    step=st.integers(1, 3),
    seed=st.integers(0, 2**32 - 1),
)
def test_corner_colonies_on_random_maps(problem, planner, step, seed):
    assume(problem.start_point != problem.goal_point)
    params: dict = {"iterations": 4, "ants": 6}
    if planner == "tdi-msaco":
        params["step"] = step
    radius = step if planner == "tdi-msaco" else 1
    occ = problem.map.occupancy
    connected = problem.labels[problem.start] == problem.labels[problem.goal]
    optimum = graph_optimum(problem, radius)
    ref = reference_multistep(occ, problem.start_point, problem.goal_point, problem.collision, radius)
    assert optimum == pytest.approx(ref, rel=1e-12, abs=1e-12)
    assert connected == math.isfinite(optimum), "the components decide whether the lattice joins them"
    r = bcaco.solve(problem, planner, seed=seed, **params)
    direct = PLANNERS[planner](**params).solve(problem, np.random.default_rng(seed))  # no component check
    if not connected:
        assert r.status is Status.NO_PATH and direct.status is Status.NO_PATH
        return
    assert r.status in (Status.OK, Status.FAILED)
    assert direct.points == r.points and direct.history == r.history
    again = bcaco.solve(problem, planner, seed=seed, **params)
    assert again.points == r.points and again.history == r.history, "seeded runs repeat"
    if radius == 1:
        assert optimum == pytest.approx(bcaco.solve(problem, "astar").length, rel=1e-12, abs=1e-12)
    if r.status is Status.OK:
        assert_valid(occ, r, problem.collision)
        assert r.length >= optimum - 1e-9
        if planner == "tdi-msaco":
            jumps = np.abs(np.diff(np.array(r.points[1:-1]), axis=0))
            assert jumps.size == 0 or jumps.max() <= step
