"""Whole-scenario benchmarks and the time metrics of SPEC §4 (issue 11)."""

from __future__ import annotations

import math

import pytest

from bcaco.bench import runner
from bcaco.bench.cases import parse_scen_source, scen_cases, spread
from bcaco.bench.render import bucket_rows, target_rows
from bcaco.bench.selection import select
from bcaco.bench.store import Store
from bcaco.bench.suites import Config, get_suite
from bcaco.bench.summary import TARGETS, first_time_within, load, time_to_target
from bcaco.errors import InputError
from bcaco.maps import read_scen
from tests.helpers import assert_input_error, run_cli, shared_data


def _maze_scen():
    return shared_data("movingai", "mapf", "maze-32-32-2", "maze-32-32-2-even-1.scen")


def test_scen_cases_every_query_and_a_seeded_sample_per_bucket():
    scen = _maze_scen()
    queries = read_scen(scen)
    every = scen_cases(scen)
    assert len(every) == len(queries)
    assert [c.optimum for c in every] == [q.optimal_length for q in queries]
    assert parse_scen_source(every[7].source) == (str(scen), 7, queries[7].bucket)
    sample = scen_cases(scen, per_bucket=2)
    buckets = {}
    for q in queries:
        buckets[q.bucket] = buckets.get(q.bucket, 0) + 1
    assert len(sample) == sum(min(2, n) for n in buckets.values())
    assert sample == scen_cases(scen, per_bucket=2)  # the same seeded choice every time
    per = {}
    for c in sample:
        _, index, bucket = parse_scen_source(c.source)
        assert queries[index].start == c.start and queries[index].bucket == bucket
        per[bucket] = per.get(bucket, 0) + 1
    assert set(per) == set(buckets) and max(per.values()) == 2


def test_spread_and_total():
    assert spread(10, 5) == [0, 2, 4, 7, 9] and spread(3, 5) == [0, 1, 2] and spread(7, 1) == [3]
    five = scen_cases(_maze_scen(), total=5)
    assert len({parse_scen_source(c.source)[2] for c in five}) == 5


def test_select_scen_files_and_per_bucket_errors(tmp_path):
    sel = select([str(_maze_scen())], planners=[Config.make("astar")], per_bucket=1)
    assert 20 <= len(sel.pairs) <= 40 and all(c.collision == "strict" for c, _ in sel.pairs)
    with pytest.raises(InputError, match="--per-bucket applies to .scen files"):
        select(["literature:g20_classic"], per_bucket=1)
    with pytest.raises(InputError, match="scenario file not found"):
        select([str(tmp_path / "nope.scen")])
    with pytest.raises(InputError, match="--start/--goal apply to map files"):
        select([str(_maze_scen())], start=(0, 0), goal=(1, 1))


def test_bench_param_that_no_selected_planner_has_is_exit_2(capsys, tmp_path):
    """Issue 15 item 1: a typo in --param is bad input, not a silent default."""
    db = tmp_path / "t.sqlite"
    code, _, err = run_cli(capsys, "bench", "paper", "--runs", "1", "--param", "iteration=5", "--db", db)
    assert_input_error(code, err, "--param iteration", "iterations")
    assert not db.exists()


def test_movingai_suites_are_what_they_say():
    shared_data("movingai", "mapf")  # both suites read the MovingAI files: skip with the reason without them
    shared_data("movingai", "anyangle")
    full = get_suite("movingai-full")
    assert {c.grid.name for c in full.cases} == {"random-32-32-10", "random-32-32-20", "room-32-32-4",
                                                 "maze-32-32-2"}  # fmt: skip
    assert all(c.collision == "strict" and c.optimum for c in full.cases)
    large = get_suite("movingai-large")
    assert len(large.cases) == 10 and {k.planner for k in large.configs} == {"bc-aco", "astar", "theta-star"}


def test_first_time_within_and_time_to_target():
    prog = [(1, 40.0, 0.1), (2, 35.0, 0.2), (3, 34.1, 0.3), (4, 34.0, 0.4)]
    assert first_time_within(prog, 1.05 * 34.0) == 0.2
    assert first_time_within(prog, 1.003 * 34.0) == 0.3 and first_time_within(prog, 1.001 * 34.0) == 0.4
    assert first_time_within(prog, 33.0) is None
    runs = [{"id": 1, "status": "ok", "length": 34.0, "time_s": 0.4},
            {"id": 2, "status": "failed", "length": None, "time_s": 0.5},
            {"id": 3, "status": "ok", "length": 34.5, "time_s": 0.05}]  # fmt: skip
    progress = {1: prog, 2: [(1, math.inf, 0.5)]}  # run 3: a deterministic run, no progress stored
    out = time_to_target(runs, progress, 34.0)
    assert set(out) == set(TARGETS)
    assert out[1.05] == (pytest.approx(0.125), 2)  # runs 1 (0.2 s) and 3 (0.05 s)
    assert out[1.01] == (0.3, 1)  # 34.1 is within 1.01 x 34; run 3 (34.5) is not


def test_report_of_a_scenario_bench_has_targets_and_buckets(tmp_path):
    scen = _maze_scen()
    sel = select([str(scen)], planners=[Config.make("bc-aco", {"iterations": 4, "ants": 6}),
                                        Config.make("astar")], per_bucket=1)  # fmt: skip
    sel = type(sel)(sel.pairs[:8], sel.suites)
    db = tmp_path / "s.sqlite"
    runner.run_bench(sel, db, runs=2, progress=False)
    with Store(db, readonly=True) as st:
        data = load(st)
    rows = bucket_rows(data)
    assert [r[1] for r in rows] == ["bc-aco ants=6 iterations=4", "astar"]
    assert rows[1][3:6] == ["8", "8/8", "1.0000"]  # 4 queries x 2 runs; astar = the .scen optimum
    assert target_rows(data) == []  # scenario queries are summarised per bucket, not per query
    bc = [r for r in data.rows if r.planner == "bc-aco"]
    assert all(r.reference_kind == "exact" and r.time_to_target[1.05][1] <= 2 for r in bc)
