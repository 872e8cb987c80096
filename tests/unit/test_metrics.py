"""Metrics of SPEC §4 (issue 11): the stable iteration within a relative 1e-9 of the final best."""

from __future__ import annotations

import math

from bcaco.planners.result import STABLE_RTOL, stable_index, stable_point


def test_stable_iteration_ignores_rounding_improvements():
    final = 34.02848514110362
    history = [40.0, 36.5, final * (1 + 0.5e-9), final * (1 + 1e-13), final]
    times = [0.1, 0.2, 0.3, 0.4, 0.5]
    assert stable_point(history, times) == (3, 0.3)  # the 3rd is within 1e-9 relative: no later improvement
    assert stable_index(history) == 2


def test_a_real_improvement_moves_the_stable_iteration():
    history = [40.0, 34.0 * (1 + 3 * STABLE_RTOL), 34.0]
    assert stable_point(history, [1.0, 2.0, 3.0]) == (3, 3.0)


def test_empty_and_infinite_histories():
    assert stable_point([], []) == (0, 0.0)
    assert stable_point([math.inf, math.inf, 5.0], [1, 2, 3]) == (3, 3.0)
    assert stable_point([math.inf, math.inf], [1, 2]) == (1, 1.0)
