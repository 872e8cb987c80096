"""Warm starts of bc-aco (``warm_start``): ordinary runs unchanged, warm runs reproducible from their seed and
the indices they start from, indices that stay upper bounds, and a refused state on another node set."""

from __future__ import annotations

import numpy as np

import bcaco
from bcaco.geometry.points import Point


def _g20():
    return bcaco.maps.literature("g20_classic")


def test_keeping_the_indices_changes_nothing_of_the_run():
    plain = bcaco.plan(_g20(), (0, 0), (19, 19), seed=3, collision="touch")
    kept = bcaco.plan(_g20(), (0, 0), (19, 19), seed=3, collision="touch", warm_start=True)
    assert kept.path == plain.path and kept.history == plain.history and kept.length == plain.length
    assert kept.stats["warm_start"] is False and "warm_start" not in plain.stats
    assert plain.warm_state is None and kept.warm_state is not None


def test_a_warm_run_is_reproducible_and_its_indices_are_upper_bounds():
    cold = bcaco.plan(_g20(), (0, 0), (19, 19), seed=1, collision="touch", warm_start=True)
    runs = [bcaco.plan(_g20(), (0, 1), (19, 19), seed=2, collision="touch", warm_start=cold.warm_state)
            for _ in range(2)]  # fmt: skip
    a, b = runs
    assert a.stats["warm_start"] and a.path == b.path and a.history == b.history
    assert bcaco.path_is_free(_g20().occupancy, a.path, "touch") and a.path[0] == (0, 1)
    exact = bcaco.plan(_g20(), (0, 1), (19, 19), planner="exact", collision="touch")
    assert a.length >= exact.length - 1e-9
    state = a.warm_state
    assert state.se[state.start] == 0.0 and state.es[state.goal] == 0.0
    # upper bounds: the start's ES and the goal's SE are at least the true shortest distance
    assert state.es[state.start] >= exact.length - 1e-9 and state.se[state.goal] >= exact.length - 1e-9
    assert np.all(state.se >= 0) and np.all(state.es >= 0)


def test_another_map_or_rule_is_a_cold_run():
    cold = bcaco.plan(_g20(), (0, 0), (19, 19), seed=1, collision="touch", warm_start=True)
    occ = _g20().occupancy.copy()
    occ[10, 0] = True
    other = bcaco.plan(bcaco.GridMap(occ), (0, 0), (19, 19), seed=1, collision="touch",
                       warm_start=cold.warm_state)  # fmt: skip
    assert other.stats["warm_start"] is False
    strict = bcaco.plan(_g20(), (0, 0), (19, 19), seed=1, warm_start=cold.warm_state)
    assert strict.stats["warm_start"] is False


def test_corner_mode_warm_runs_move_their_end_points():
    cold = bcaco.plan(_g20(), Point(0.3, 0.4), Point(19.5, 19.5), seed=1, vertices="corners", warm_start=True)
    warm = bcaco.plan(_g20(), Point(0.6, 0.4), Point(19.5, 19.5), seed=1, vertices="corners",
                      warm_start=cold.warm_state)  # fmt: skip
    assert warm.stats["warm_start"] and warm.points[0] == tuple(warm.start_point)
    assert bcaco.validate_points(_g20().occupancy, warm.points, "gppc") is None
    s = warm.warm_state
    assert s.start_point == tuple(warm.start_point) and s.se[s.start] == 0.0
