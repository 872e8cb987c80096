"""Issue 15 item 3: every iteration- and ant-like parameter has a finite range (shown in the error), and
BC-ACO builds nothing of size K before its first iteration."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import bcaco
from bcaco.planners.base import PLANNERS
from bcaco.planners.params import MAX_ANTS, MAX_ITERATIONS, MAX_STEP
from bcaco.planners.problem import Problem
from bcaco.planners.termination import Termination
from tests.helpers import assert_input_error
from tests.helpers import run_cli as run

#: (parameter, its largest valid value) for the names that scale a run's time or memory.
BOUNDED = {"iterations": MAX_ITERATIONS, "ants": MAX_ANTS, "patience": MAX_ITERATIONS, "max_step": MAX_STEP,
           "step": MAX_STEP}  # fmt: skip


def test_the_limits_are_the_issues():
    assert (MAX_ITERATIONS, MAX_ANTS) == (10**6, 10**5)


@pytest.mark.parametrize("planner", sorted(PLANNERS))
def test_every_iteration_like_parameter_has_a_finite_range(planner):
    cls = PLANNERS[planner]
    specs = {s.name: s for s in cls.Params.specs()}
    for name, high in BOUNDED.items():
        if name not in specs:
            continue
        assert specs[name].range.startswith(f"[1, {high}]"), (planner, name, specs[name].range)
        assert getattr(cls.Params.from_mapping({name: high}), name) == high
        with pytest.raises(bcaco.InputError) as ei:
            cls.Params.from_mapping({name: high + 1})
        assert f"parameter {name}={high + 1} is out of range (valid: [1, {high}]" in str(ei.value)
    if planner in ("bc-aco", "aco", "iaco", "tdi-msaco"):
        assert {"iterations", "ants"} <= set(specs), "the ACO planners all have both"


def test_cache_mb_is_bounded():
    spec = {s.name: s for s in PLANNERS["bc-aco"].Params.specs()}["cache_mb"]
    assert spec.range == "[0, 1048576]"


@pytest.mark.parametrize("value", ["1e8", "100000000", "1e9"])
def test_cli_refuses_a_huge_iteration_count_before_loading(capsys, tmp_path, value):
    m = tmp_path / "free3.txt"
    m.write_text("000\n000\n000\n")
    code, _, err = run(capsys, "plan", m, "--start 0,0 --goal 2,2", f"--param iterations={value}")
    assert_input_error(code, err, "bc-aco: parameter iterations=", "out of range", "[1, 1000000]")


def test_api_refuses_a_huge_ant_count():
    grid = bcaco.GridMap(np.zeros((3, 3), dtype=bool))
    with pytest.raises(bcaco.InputError, match=r"ants=100001 is out of range \(valid: \[1, 100000\]\)"):
        bcaco.plan(grid, (0, 0), (2, 2), planner="aco", ants=100_001)


def test_bcaco_builds_no_per_iteration_list_before_iteration_1():
    """With K = 10^6 and a callback that stops after iteration 1, the run allocates next to nothing: the
    ant counts are computed per iteration (a list of K counts was 8 MB before the first ant walked)."""
    grid = bcaco.GridMap(np.zeros((3, 3), dtype=bool))
    planner = PLANNERS["bc-aco"](iterations=MAX_ITERATIONS)
    problem = Problem(grid, (0, 0), (2, 2))
    planner.solve(
        problem, np.random.default_rng(0), Termination(callback=lambda info: True)
    )  # compile, label the map
    seen = []

    def stop(info):
        seen.append(info)
        return True

    tracemalloc.start()
    try:
        res = planner.solve(problem, np.random.default_rng(0), Termination(callback=stop))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert res.iterations == 1 and [i.iteration for i in seen] == [1]
    assert peak < 1_000_000, f"{peak} bytes traced for one iteration"


def test_ant_count_per_iteration_is_the_listed_schedule():
    for adaptive in (True, False):
        p = PLANNERS["bc-aco"](iterations=7, ants=20, adaptive_ants=adaptive)
        assert [p.ant_count(k) for k in range(1, 8)] == p.ant_counts()
