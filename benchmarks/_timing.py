"""Timing helpers shared by the benchmark scripts.

This is a 2-core virtual machine whose speed drifts by tens of percent from one second to the next. Each
seeded run is therefore repeated and its fastest repeat kept (the run is deterministic, so repeats only
differ in noise), and figures are medians over seeds.
"""

from __future__ import annotations

import statistics

import bcaco


def seeded_runs(grid, start, goal, planner, runs, repeats=3, collision="touch", **params):
    """``(results, best_time_s)`` for seeds ``0..runs-1``; time = fastest of ``repeats`` identical runs."""
    bcaco.plan(grid, start, goal, planner=planner, seed=0, collision=collision, **params)  # warm-up
    results, times = [], []
    for seed in range(runs):
        rep = [bcaco.plan(grid, start, goal, planner=planner, seed=seed, collision=collision, **params)
               for _ in range(repeats)]  # fmt: skip
        results.append(rep[0])
        times.append(min(r.time_s for r in rep))
    return results, times


def median_ms(values) -> float:
    return 1e3 * statistics.median(values)
