"""Per-call overhead (issue 12, item 1): what a call used to recompute is computed once — parameter
metadata per Params class, component labels per (map, rule) — and the result is the same as before."""

from __future__ import annotations

import typing

import numpy as np
import pytest

import bcaco
from bcaco.geometry import components
from bcaco.planners import base, cache, path_length
from bcaco.planners import problem as problem_module
from bcaco.planners.cache import LABEL_CACHE_MAPS, component_labels
from bcaco.planners.result import as_cells


def test_params_validate_without_resolving_annotations_per_call(monkeypatch):
    cls = bcaco.get_planner("bc-aco").Params
    cls()  # the class's field metadata is resolved once

    def fail(*a, **k):
        raise AssertionError("get_type_hints called on a validation")

    monkeypatch.setattr(typing, "get_type_hints", fail)
    p = cls.from_mapping({"ants": "12", "alpha": 2, "patience": "none", "boost": "index"})
    assert (p.ants, p.alpha, p.patience, p.boost) == (12, 2.0, None, "index")
    assert type(p.alpha) is float
    with pytest.raises(
        bcaco.InputError, match=r"bc-aco: parameter ants=0 is out of range \(valid: \[1, 100000\]\)"
    ):
        cls(ants=0)
    assert [s.name for s in cls.specs()][:2] == ["iterations", "ants"]


def test_component_labels_are_computed_once_per_map_and_rule():
    grid = bcaco.maps.literature("g20_classic")
    a, sizes = component_labels(grid, "touch")
    b, _ = component_labels(grid, "touch")
    assert a is b, "the second query on the same map reuses the labels"
    assert not a.flags.writeable and not sizes.flags.writeable
    assert np.array_equal(a, components(grid.occupancy, "touch"))
    assert sizes[0] == 0 and sizes.sum() == grid.free_count
    strict, _ = component_labels(grid, "strict")
    assert np.array_equal(strict, components(grid.occupancy, "strict"))
    p1 = bcaco.make_problem(grid, (0, 0), (19, 19), "touch")
    p2 = bcaco.make_problem(grid, (0, 0), (19, 19), "touch")
    assert p1.labels is p2.labels
    assert p1.component_size == int((a == a[0, 0]).sum())


def test_label_cache_is_bounded_and_never_confuses_maps():
    grids = [
        bcaco.GridMap(np.eye(6, dtype=bool)[:, ::-1] if k % 2 else np.eye(6, dtype=bool)) for k in range(12)
    ]
    for g in grids:
        labels, _ = component_labels(g, "strict")
        assert np.array_equal(labels, components(g.occupancy, "strict"))
    assert len(cache._labels_cache) <= LABEL_CACHE_MAPS


@pytest.mark.parametrize("planner", ["astar", "theta-star", "exact"])
def test_the_length_is_computed_once_and_is_path_length(planner):
    grid = bcaco.maps.literature("g30_pso")
    r = bcaco.plan(grid, (29, 0), (0, 29), planner=planner, collision="touch")
    assert r.length == path_length(r.path) and r.history == (r.length,)
    assert all(type(c) is tuple and type(c[0]) is int and type(c[1]) is int for c in r.path)


def test_as_cells_converts_once():
    path = ((0, 0), (1, 1))
    assert as_cells(path) is path
    assert as_cells(np.array([[0, 0], [1, 1]], dtype=np.int32)) == path
    assert as_cells([(np.int64(0), 0), (1, np.int32(1))]) == path
    for mixed in (((0, 0), (1, np.int64(1))), ((np.int64(0), 0), (1, 1))):
        cells = as_cells(mixed)
        assert cells == path and all(type(v) is int for cell in cells for v in cell)


def test_a_default_parameter_call_reuses_one_planner_instance_and_gives_the_same_results(monkeypatch):
    """``bcaco.solve`` keeps one default instance per planner class: a call without parameters does not
    validate them again, and results, seeded or not, are those of a fresh instance."""
    from bcaco import api

    grid = bcaco.maps.literature("g20_classic")
    cls = bcaco.get_planner("astar")
    bcaco.plan(grid, (0, 0), (19, 19), planner="astar")
    assert isinstance(api._DEFAULT[cls], cls)
    monkeypatch.setattr(cls.Params, "from_mapping", classmethod(lambda c, v=None: pytest.fail("validated")))
    kept = bcaco.plan(grid, (0, 0), (19, 19), planner="astar")
    monkeypatch.undo()
    fresh = cls().solve(bcaco.make_problem(grid, (0, 0), (19, 19)), np.random.default_rng(0))
    assert (kept.path, kept.length, kept.params) == (fresh.path, fresh.length, fresh.params)
    with_params = bcaco.plan(grid, (0, 0), (19, 19), planner="bc-aco", seed=3, iterations=4, ants=6)
    assert with_params.params["iterations"] == 4
    default = bcaco.plan(grid, (0, 0), (19, 19), planner="bc-aco", seed=3)
    assert default.params["iterations"] == bcaco.get_planner("bc-aco").Params().iterations


def test_default_instances_are_shared_by_threads_without_sharing_state():
    """Two threads planning with the shared default instances at once get the sequential results."""
    from concurrent.futures import ThreadPoolExecutor

    grid = bcaco.maps.literature("g30_pso")
    jobs = [("astar", None), ("bc-aco", 1), ("theta-star", None), ("bc-aco", 2)]

    def run(job):
        r = bcaco.plan(grid, (29, 0), (0, 29), planner=job[0], seed=job[1], collision="touch")
        return r.path, r.history

    want = [run(j) for j in jobs]
    with ThreadPoolExecutor(2) as pool:
        assert list(pool.map(run, jobs * 2)) == want * 2


def test_params_to_dict_is_a_fresh_dict_each_time():
    p = bcaco.get_planner("bc-aco").Params(ants=7)
    d = p.to_dict()
    d["ants"] = 99
    assert p.to_dict()["ants"] == 7 and p.to_dict() is not p.to_dict()
    assert p == bcaco.get_planner("bc-aco").Params(ants=7), "the kept dict is not a field"


def test_problem_labels_and_cost_field_are_computed_once_per_problem(monkeypatch):
    grid = bcaco.maps.literature("g20_classic")
    problem = bcaco.make_problem(grid, (0, 0), (19, 19), "touch")
    calls = []
    real = problem_module.component_labels
    monkeypatch.setattr(problem_module, "component_labels", lambda g, c: calls.append(c) or real(g, c))
    first = problem.labels
    assert problem.labels is first and calls == ["touch"]
    assert np.array_equal(first, components(grid.occupancy, "touch"))
    assert problem.cost_field is None and "cost_field" in problem.__dict__


def test_search_module_is_the_search_module():
    from bcaco.planners import search

    assert base.search_module() is search
