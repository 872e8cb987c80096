"""The planner contract, one parametrized test for every registered planner (OMPL's shared planner test).

On random maps (hypothesis) every returned path starts at the start, ends at the goal and steps only
through free segments under the problem's rule; its length is the sum of its segments; no planner is
shorter than "exact"; 8-neighbour planners move only between neighbours and are never shorter than
"astar"; the same seed gives the same result; a disconnected goal gives ``no_path`` before any search.
With graded costs (issue 16) every result's ``cost`` is the exact integral along its path and no planner's
cost is below "exact"'s.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import bcaco
from bcaco import GridMap, InputError, Status
from bcaco.geometry import components, path_cost, path_is_free
from bcaco.planners import PLANNERS, path_length
from bcaco.planners.result import STABLE_RTOL
from tests.helpers import grid_with_free_pair

ALL = sorted(PLANNERS)
CORE = {"bc-aco", "astar", "theta-star", "exact"}
#: The planners that minimise the cost (their history is the cost); the others report the cost of their
#: cost-blind path until they learn it.
COST_AWARE = {"exact", "astar", "theta-star", "bc-aco", "aco", "iaco", "tdi-msaco"}


def test_registry_has_the_foundation_planners():
    assert CORE <= set(PLANNERS)


def _check_result(res, grid, start, goal, collision, planner_cls):
    assert res.planner == planner_cls.name
    assert res.collision == collision
    assert res.start == start and res.goal == goal
    # the result's params are a complete, valid parameter set (automatic choices resolved)
    assert set(res.params) == {f.name for f in dataclasses.fields(planner_cls.Params)}
    planner_cls.Params.from_mapping(res.params)
    if not res:
        assert res.path == () and res.nodes == 0 and math.isinf(res.length)
        return
    path = res.path
    assert path[0] == start and path[-1] == goal
    assert all(grid.is_free(c) for c in path)
    assert path_is_free(grid.occupancy, path, collision)
    assert len(set(path)) == len(path), "a path never revisits a cell"
    assert res.nodes == len(path)
    assert res.length == pytest.approx(path_length(path), abs=1e-9)
    if planner_cls.moves == "8-neighbour":
        steps = np.abs(np.diff(np.array(path), axis=0))
        assert (steps.max(axis=1) == 1).all()
    h = res.history
    assert len(h) == res.iterations >= 1
    assert all(b <= a for a, b in zip(h, h[1:], strict=False)), "best-so-far never increases"
    assert h[-1] == pytest.approx(res.length, abs=1e-9)
    assert 1 <= res.stable_iteration <= res.iterations
    # SPEC §4: the first iteration within a relative 1e-9 of the final best (a rounding "improvement" is none)
    assert h[res.stable_iteration - 1] <= h[-1] * (1 + STABLE_RTOL)
    assert res.stable_iteration == 1 or h[res.stable_iteration - 2] > h[-1] * (1 + STABLE_RTOL)
    assert 0 <= res.time_to_stable_s <= res.time_s


@pytest.mark.parametrize("name", ALL)
@settings(max_examples=25)
@given(
    case=grid_with_free_pair(min_side=2, max_side=12, max_density=0.35),
    collision=st.sampled_from(["strict", "touch"]),
    seed=st.integers(0, 2**31 - 1),
)
def test_contract_on_random_maps(name, case, collision, seed):
    occ, start, goal = case
    grid = GridMap(occ)
    cls = PLANNERS[name]
    res = bcaco.plan(grid, start, goal, planner=name, seed=seed, collision=collision)
    labels = components(occ, collision)
    if start == goal:
        assert res.status is Status.OK and res.path == (start,) and res.length == 0.0
        return
    if labels[start] != labels[goal]:
        assert res.status is Status.NO_PATH and res.path == () and math.isinf(res.length)
        return
    if not cls.stochastic:
        assert res.status is Status.OK
    else:
        assert res.status in (Status.OK, Status.FAILED)
    _check_result(res, grid, start, goal, collision, cls)
    if not res:
        return
    exact = bcaco.plan(grid, start, goal, planner="exact", collision=collision)
    assert res.length >= exact.length - 1e-9, "no planner is shorter than the exact optimum"
    if cls.moves == "8-neighbour":
        astar = bcaco.plan(grid, start, goal, planner="astar", collision=collision)
        assert res.length >= astar.length - 1e-9
    if cls.stochastic:
        again = bcaco.plan(grid, start, goal, planner=name, seed=seed, collision=collision)
        assert again.path == res.path and again.history == res.history and again.seed == seed
        # the recorded params reproduce the run
        replay = bcaco.plan(grid, start, goal, planner=name, seed=seed, collision=collision, **res.params)
        assert replay.path == res.path and replay.history == res.history


@pytest.mark.parametrize("name", ALL)
@settings(max_examples=15)
@given(
    case=grid_with_free_pair(min_side=2, max_side=10, max_density=0.3),
    collision=st.sampled_from(["strict", "touch"]),
    seed=st.integers(0, 2**31 - 1),
    weight=st.sampled_from([0.5, 3.0, 20.0]),
)
def test_cost_contract_on_random_maps(name, case, collision, seed, weight):
    occ, start, goal = case
    cost = np.random.default_rng(seed).random(occ.shape) * (np.random.default_rng(seed + 1).random() < 0.8)
    grid = GridMap(occ, cost=cost)
    res = bcaco.plan(grid, start, goal, planner=name, seed=seed, collision=collision, cost_weight=weight)
    assert res.cost_weight == weight
    if not res:
        assert math.isinf(res.cost)
        return
    field = 1.0 + weight * cost
    assert res.cost == pytest.approx(path_cost(field, res.path), rel=1e-12, abs=1e-12)
    assert res.length == pytest.approx(path_length(res.path), abs=1e-9)
    assert path_is_free(occ, res.path, collision)
    if name in COST_AWARE and res.history:
        assert res.history[-1] == pytest.approx(res.cost, rel=1e-12, abs=1e-12)
    exact = bcaco.plan(grid, start, goal, planner="exact", collision=collision, cost_weight=weight)
    assert res.cost >= exact.cost * (1 - 1e-12), "no planner's cost is below the exact cost optimum"


@pytest.mark.parametrize("name", ALL)
def test_literature_map_solved_and_reproducible(name):
    grid = bcaco.maps.literature("g20_classic")
    a = bcaco.plan(grid, (0, 0), (19, 19), planner=name, seed=7, collision="touch")
    b = bcaco.plan(grid, (0, 0), (19, 19), planner=name, seed=7, collision="touch")
    assert a.status is Status.OK
    _check_result(a, grid, (0, 0), (19, 19), "touch", PLANNERS[name])
    assert a.length >= 34.0285 - 1e-4
    fields = ("path", "length", "history", "iterations", "stable_iteration", "seed", "params")
    assert all(getattr(a, f) == getattr(b, f) for f in fields)
    assert dataclasses.replace(a, time_s=0, time_to_stable_s=0) == dataclasses.replace(
        b, time_s=0, time_to_stable_s=0
    )


@pytest.mark.parametrize("name", ALL)
def test_bad_start_and_goal_rejected(name):
    grid = GridMap([[0, 1, 0], [0, 0, 0]])
    with pytest.raises(InputError, match=r"start 0,1 is on an obstacle"):
        bcaco.plan(grid, (0, 1), (1, 2), planner=name)
    with pytest.raises(InputError, match=r"goal 5,0 is outside the 3x2 map \(rows 0..1, columns 0..2\)"):
        bcaco.plan(grid, (0, 0), (5, 0), planner=name)
    with pytest.raises(InputError, match=r"start must be a cell"):
        bcaco.plan(grid, (0.5, 0), (1, 2), planner=name)


@pytest.mark.parametrize("name", ALL)
def test_unknown_parameter_lists_valid_ones(name):
    grid = GridMap([[0, 0], [0, 0]])
    valid = [f.name for f in dataclasses.fields(PLANNERS[name].Params)]
    with pytest.raises(InputError, match="unknown parameter 'no_such_param'") as err:
        bcaco.plan(grid, (0, 0), (1, 1), planner=name, no_such_param=1)
    if valid:
        assert "valid parameters: " + ", ".join(valid) in str(err.value)
    else:  # issue 15: no empty "valid parameters:" list
        assert str(err.value).endswith(f"{name} takes no parameters")


@pytest.mark.parametrize("name", ALL)
def test_disconnected_goal_is_no_path_without_search(name):
    grid = GridMap([[0, 0, 1, 0], [0, 0, 1, 0]])
    res = bcaco.plan(grid, (0, 0), (1, 3), planner=name, seed=0)
    assert res.status is Status.NO_PATH and not res
    assert res.iterations == 0 and res.history == ()
    assert "different connected components" in res.message


def test_diagonal_only_connection_depends_on_rule():
    grid = GridMap([[0, 1], [1, 0]])
    for name in ALL:
        assert bcaco.plan(grid, (0, 0), (1, 1), planner=name, seed=0, collision="touch").status is Status.OK
        strict = bcaco.plan(grid, (0, 0), (1, 1), planner=name, seed=0, collision="strict")
        assert strict.status is Status.NO_PATH


def test_unknown_planner_lists_valid_ones():
    with pytest.raises(InputError, match="unknown planner 'nope'; valid planners: ") as err:
        bcaco.plan(GridMap([[0, 0]]), (0, 0), (0, 1), planner="nope")
    for name in ALL:
        assert name in str(err.value)
