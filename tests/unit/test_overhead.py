"""Per-call overhead (issue 12, item 1): what a call used to recompute is computed once — parameter
metadata per Params class, component labels per (map, rule) — and the result is the same as before."""

from __future__ import annotations

import typing

import numpy as np
import pytest

import bcaco
from bcaco.geometry import components
from bcaco.planners import base, path_length
from bcaco.planners.base import LABEL_CACHE_MAPS, as_cells, component_labels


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
    assert len(base._labels_cache) <= LABEL_CACHE_MAPS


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
