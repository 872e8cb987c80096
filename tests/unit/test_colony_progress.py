"""The pheromone colonies (aco, iaco, tdi-msaco) count their progress inside an iteration as bc-aco does:
the iteration under way, its ants walked of how many, and the steps taken, in the run's counters
(:attr:`bcaco.StopFlag.counts`) that a progress display reads from another thread."""

from __future__ import annotations

import pytest

import bcaco
from bcaco.planners.termination import ANTS, ANTS_TOTAL, ITERATION, STAGE, STEPS, WALKING, StopFlag


@pytest.mark.parametrize("planner", ["aco", "iaco", "tdi-msaco"])
def test_a_colony_counts_its_iteration_ants_and_steps(planner):
    grid = bcaco.maps.literature("g20_classic")
    flag = StopFlag()
    seen = []

    def callback(info):
        c = flag.counts
        seen.append(
            (
                info.iteration,
                int(c[STAGE]),
                int(c[ITERATION]),
                int(c[ANTS]),
                int(c[ANTS_TOTAL]),
                int(c[STEPS]),
            )
        )

    res = bcaco.plan(
        grid, (0, 0), (19, 19), planner=planner, seed=3, stop_flag=flag, callback=callback, iterations=3
    )
    assert res.status == "ok"
    assert [s[0] for s in seen] == [1, 2, 3]
    steps = [s[5] for s in seen]
    for iteration, stage, counted, ants, total, _ in seen:
        assert (stage, counted) == (WALKING, iteration)  # at an iteration's end: that iteration's counts
        assert ants == total == res.params["ants"]  # every ant of it walked (lost ones included)
    assert 0 < steps[0] < steps[1] < steps[2]  # steps add up over the run
    assert steps[0] >= res.params["ants"]  # every ant takes a step at least
