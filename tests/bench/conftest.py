"""Shared fixtures of the benchmark tests: one small suite, benched once per session, and its report.

The small suite is 2 maps (the classic 20×20 literature map under ``touch`` and a seeded 12×12 random map
under ``strict``) × every registered planner × seeds 0–2, with few iterations and ants where the planner
has them, so a whole bench takes seconds.
"""

from __future__ import annotations

import pytest

from bcaco.bench import runner
from bcaco.bench.cases import Case, literature_case
from bcaco.bench.report import write_report
from bcaco.bench.selection import Selection
from bcaco.bench.suites import Config
from bcaco.maps.synthetic import random_map
from bcaco.planners.base import PLANNERS

#: The planners of the small suite: every one registered when the tests start (test-only planners that
#: other test modules register temporarily are not in the registry at import time).
SMALL_PLANNERS = tuple(PLANNERS)
SMALL_OVERRIDES = {"iterations": 5, "ants": 8}
SMALL_RUNS = 3


def small_selection() -> Selection:
    grid = random_map(12, 0.2, seed=4)
    cases = (
        literature_case("g20_classic", "touch"),
        Case(grid.name, grid, (0, 0), (11, 11), "strict", "synthetic:random_map(12, 0.2, 4)"),
    )
    configs = [Config.make(p).with_overrides(SMALL_OVERRIDES) for p in SMALL_PLANNERS]
    return Selection(tuple((c, k) for c in cases for k in configs), (("small", "test"),))


@pytest.fixture(scope="session")
def small_db(tmp_path_factory):
    """A database holding the small suite, benched serially."""
    db = tmp_path_factory.mktemp("bench") / "small.sqlite"
    summary = runner.run_bench(small_selection(), db, runs=SMALL_RUNS, chunk=2, progress=False)
    assert summary.new == len(small_selection().pairs) * SMALL_RUNS
    return db


@pytest.fixture(scope="session")
def small_report(small_db, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return write_report(small_db, out)
