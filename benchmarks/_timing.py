"""Timing helpers shared by the benchmark scripts.

This is a 2-core virtual machine whose speed drifts by tens of percent from one second to the next. Each
seeded run is therefore repeated and its fastest repeat kept (the run is deterministic, so repeats only
differ in noise), and figures are medians over seeds.
"""

from __future__ import annotations

import statistics
import time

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


def pathfinding_search(occupancy, collision):
    """``search(start, goal) -> (seconds, cells)`` of python-pathfinding's A* on ``occupancy`` (8
    neighbours, no corner cutting under ``strict``; a fresh grid each time, since its search state lives on
    it; ``cells`` empty when it found no path), or None when python-pathfinding is not installed."""
    try:
        from pathfinding.core.diagonal_movement import DiagonalMovement
        from pathfinding.core.grid import Grid
        from pathfinding.finder.a_star import AStarFinder
    except ImportError:
        return None
    matrix = (~occupancy).astype(int).tolist()
    move = DiagonalMovement.only_when_no_obstacle if collision == "strict" else DiagonalMovement.always
    finder = AStarFinder(diagonal_movement=move)

    def search(start, goal):
        grid = Grid(matrix=matrix)
        t = time.perf_counter()
        path, _ = finder.find_path(grid.node(start[1], start[0]), grid.node(goal[1], goal[0]), grid)
        elapsed = time.perf_counter() - t
        return elapsed, [(n.y, n.x) for n in path] if path else []

    return search
