"""Graded costs (issue 16): GridMap.cost, Problem.cost_weight / cost_field, PlanResult.cost."""

from __future__ import annotations

import math

import numpy as np
import pytest

import bcaco
from bcaco.errors import InputError
from bcaco.geometry import path_cost
from bcaco.maps import GridMap
from bcaco.planners.problem import Problem
from bcaco.planners.result import PlanResult

OCC = np.array([[0, 0, 0, 0], [0, 1, 1, 0], [0, 0, 0, 0]], dtype=bool)
COST = np.array([[0.0, 0.5, 1.0, 0.0], [0.0, 1.0, 1.0, 0.0], [0.25, 0.0, 0.0, 0.0]])


def test_gridmap_cost_is_a_validated_read_only_copy():
    src = COST.copy()
    g = GridMap(OCC, cost=src)
    src[0, 0] = 0.9
    assert g.cost is not None and g.cost[0, 0] == 0.0 and g.cost.dtype == np.float64
    with pytest.raises(ValueError):
        g.cost[0, 0] = 1.0
    assert GridMap(OCC).cost is None
    assert "with costs" in repr(g)


@pytest.mark.parametrize(
    ("cost", "fragment"),
    [
        (np.zeros((2, 4)), "cost has shape (2, 4), the occupancy (3, 4)"),
        (np.full((3, 4), 1.5), "in [0, 1], got 1.5 at cell 0,0"),
        (np.where(OCC, np.nan, 0.0), "finite and in [0, 1], got nan at cell 1,1"),
        (-COST - 0.1, "got -0.1 at cell 0,0"),
        ([["a"] * 4] * 3, "cost must be an array of numbers"),
    ],
)
def test_gridmap_refuses_bad_costs_with_one_input_error(cost, fragment):
    with pytest.raises(InputError) as err:
        GridMap(OCC, cost=cost, name="m")
    assert fragment in str(err.value) and str(err.value).startswith("map m:")


def test_key_equality_and_with_cost():
    plain = GridMap(OCC)
    costed = plain.with_cost(COST)
    assert plain.key == GridMap(OCC.copy()).key  # unchanged without costs
    assert costed.key != plain.key and costed.key == GridMap(OCC, cost=COST.copy()).key
    assert costed.key != plain.with_cost(COST * 0.5).key
    assert costed != plain and costed == GridMap(OCC, cost=COST) and costed.with_cost(None) == plain
    assert costed.with_(name="x").cost is not None  # with_ keeps the costs
    assert np.array_equal(costed.with_(occupancy=np.zeros((3, 4), bool)).cost, COST)


def test_problem_cost_weight_and_field():
    g = GridMap(OCC, cost=COST)
    assert Problem(g, (0, 0), (2, 3)).cost_field is None  # w = 0
    assert Problem(GridMap(OCC), (0, 0), (2, 3), cost_weight=2.0).cost_field is None  # no costs
    p = Problem(g, (0, 0), (2, 3), cost_weight=3)
    assert p.cost_weight == 3.0 and isinstance(p.cost_weight, float)
    assert np.array_equal(p.cost_field, 1.0 + 3.0 * COST) and not p.cost_field.flags.writeable
    assert p.cost_field is p.cost_field  # cached
    assert p.cost_bytes() == 8 * 12 and Problem(g, (0, 0), (2, 3)).cost_bytes() == 0
    for bad in (-1.0, math.inf, math.nan, True, "2", None):
        with pytest.raises(InputError, match="cost_weight must be a finite number >= 0"):
            Problem(g, (0, 0), (2, 3), cost_weight=bad)


@pytest.mark.parametrize("planner", ["astar", "theta-star", "exact", "aco", "bc-aco"])
def test_every_result_reports_its_path_cost(planner):
    g = GridMap(OCC, cost=COST)
    kw = {"iterations": 3, "ants": 4, "seed": 1} if planner in ("aco", "bc-aco") else {}
    r = bcaco.plan(g, (0, 0), (2, 3), planner=planner, cost_weight=2.5, **kw)
    assert r and r.cost_weight == 2.5
    assert r.cost == path_cost(1.0 + 2.5 * COST, r.path)
    assert r.cost > r.length  # the path crosses costed cells
    plain = bcaco.plan(g, (0, 0), (2, 3), planner=planner, **kw)
    assert plain.cost == plain.length and plain.cost_weight == 0.0


def test_no_path_and_trivial_results():
    g = GridMap(OCC, cost=COST)
    r = bcaco.plan(g, (0, 0), (0, 0), planner="astar", cost_weight=1.0)
    assert r.cost == 0.0 == r.length
    walled = GridMap(np.array([[0, 1, 0]], bool), cost=np.zeros((1, 3)))
    r = bcaco.plan(walled, (0, 0), (0, 2), planner="astar", cost_weight=1.0)
    assert r.status == "no_path" and r.cost == math.inf


def test_pruning_with_costs_never_raises_the_cost():
    g = GridMap(np.zeros((1, 5), bool), cost=np.array([[0.0, 0.0, 1.0, 0.0, 0.0]]))
    # The 8-neighbour path along the row prunes to one segment: same cost, recorded.
    r = bcaco.plan(g, (0, 0), (0, 4), planner="astar", cost_weight=1.0, prune=True)
    assert r.path == ((0, 0), (0, 4)) and r.cost == pytest.approx(5.0)
    assert r.stats["unpruned_cost"] == pytest.approx(5.0) and r.stats["unpruned_length"] == 4.0


def test_plan_result_built_directly_defaults_cost_to_length():
    r = PlanResult(
        bcaco.Status.OK, ((0, 0), (0, 1)), 1.0, 2, 1, 1, (1.0,), 0.0, 0.0, None, {}, "astar"
    )  # fmt: skip
    assert r.cost == 1.0 and r.cost_weight == 0.0
