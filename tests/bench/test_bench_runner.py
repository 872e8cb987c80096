"""The runner: resuming an interrupted bench, no duplicates on rerun, identical rows on every executor."""

from __future__ import annotations

import io
import sqlite3

import pytest

from bcaco.bench import runner
from bcaco.bench.cases import literature_case
from bcaco.bench.selection import Selection
from bcaco.bench.store import run_rows_for_comparison
from bcaco.bench.suites import Config
from tests.bench.conftest import SMALL_RUNS, small_selection


def _tiny_selection() -> Selection:
    case = literature_case("g20_classic", "touch")
    configs = [Config.make("aco", {"iterations": 3, "ants": 5}), Config.make("astar")]
    return Selection(tuple((case, k) for k in configs), ())


def _count(db) -> tuple[int, int]:
    con = sqlite3.connect(db)
    try:
        n = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        distinct = con.execute(
            "SELECT COUNT(*) FROM (SELECT DISTINCT map_id, config_id, seed FROM runs)"
        ).fetchone()[0]
    finally:
        con.close()
    return n, distinct


def test_interrupted_bench_resumes_where_it_stopped(tmp_path):
    db = tmp_path / "r.sqlite"
    sel = _tiny_selection()
    executed: list[tuple[str, int]] = []

    def interrupting(tasks):
        for k, t in enumerate(tasks):
            if k == 3:
                raise KeyboardInterrupt
            result = runner.run_task(t)
            executed.extend((t.planner, s) for s in t.seeds)
            yield result

    s1 = runner.run_bench(sel, db, runs=6, chunk=2, progress=False, executor=interrupting)
    assert s1.interrupted and s1.new == 6 == len(executed)
    assert _count(db) == (6, 6)
    done_first = set(executed)

    executed.clear()

    def counting(tasks):
        for t in tasks:
            executed.extend((t.planner, s) for s in t.seeds)
            yield runner.run_task(t)

    s2 = runner.run_bench(sel, db, runs=6, chunk=2, progress=False, executor=counting)
    assert not s2.interrupted and s2.skipped == 6 and s2.new == 6
    assert done_first.isdisjoint(executed) and len(executed) == 6  # only the missing runs ran
    assert _count(db) == (12, 12)
    con = sqlite3.connect(db)
    rows = con.execute("SELECT id, finished, runs_done FROM experiments ORDER BY id").fetchall()
    con.close()
    assert rows[0][1] is None and rows[0][2] == 6  # the interrupted experiment is marked as such
    assert rows[1][1] is not None and rows[1][2] == 6


def test_rerun_adds_nothing_and_more_runs_add_only_the_new_seeds(tmp_path):
    db = tmp_path / "r.sqlite"
    sel = _tiny_selection()
    assert runner.run_bench(sel, db, runs=3, progress=False).new == 6
    before = run_rows_for_comparison(db, timing=True)
    again = runner.run_bench(sel, db, runs=3, progress=False)
    assert (again.new, again.skipped) == (0, 6)
    assert run_rows_for_comparison(db, timing=True) == before  # untouched, timings included
    more = runner.run_bench(sel, db, runs=5, progress=False)
    assert (more.new, more.skipped) == (4, 6)
    assert _count(db) == (10, 10)
    con = sqlite3.connect(db)
    assert con.execute("SELECT COUNT(*) FROM experiments").fetchone()[0] == 2  # no-op rerun: no experiment
    assert con.execute("SELECT COUNT(*) FROM maps").fetchone()[0] == 1
    assert con.execute("SELECT COUNT(*) FROM plannerConfigs").fetchone()[0] == 2
    con.close()


def test_progress_bar_reports_runs_rate_and_eta():
    out = io.StringIO()
    bar = runner.ProgressBar(40, out)
    for _ in range(40):
        bar.update()
    bar.close()
    lines = out.getvalue().splitlines()
    assert lines[-1].startswith("[" + "#" * 28 + "] 40/40 runs")
    assert "runs/s" in lines[-1] and "ETA 0:00" in lines[-1]
    assert 2 <= len(lines) <= 12  # not a tty: a line per 10 %, not one per run


def test_small_suite_serial_processes_and_dask_give_identical_rows(small_db, tmp_path):
    distributed = pytest.importorskip("distributed")
    expected = len(small_selection().pairs) * SMALL_RUNS
    serial = run_rows_for_comparison(small_db)
    assert len(serial) == expected
    assert {r[0] for r in serial} == {"g20_classic", "random-12-0.2-s4"}
    assert all(r[10] == "ok" for r in serial), [r[:10] for r in serial if r[10] != "ok"]

    db_jobs = tmp_path / "jobs.sqlite"
    s = runner.run_bench(small_selection(), db_jobs, runs=SMALL_RUNS, jobs=2, chunk=2, progress=False)
    assert s.new == expected
    assert run_rows_for_comparison(db_jobs) == serial

    db_dask = tmp_path / "dask.sqlite"
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        s = runner.run_bench(
            small_selection(),
            db_dask,
            runs=SMALL_RUNS,
            scheduler=cluster.scheduler_address,
            chunk=2,
            progress=False,
        )
    assert s.new == expected and s.executor.startswith("dask ")
    assert run_rows_for_comparison(db_dask) == serial


def test_bad_runner_arguments(tmp_path):
    from bcaco import InputError

    with pytest.raises(InputError, match="--runs"):
        runner.run_bench(_tiny_selection(), tmp_path / "r.sqlite", runs=0, progress=False)
    with pytest.raises(InputError, match="either --jobs or --scheduler"):
        runner.run_bench(
            _tiny_selection(), tmp_path / "r.sqlite", jobs=2, scheduler="tcp://x:1", progress=False
        )
