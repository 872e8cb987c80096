"""The Planner Arena export (issue 14 item 4): ``bcaco report DB --plannerarena ARENA.db``.

Checked the way its readers read it: the queries Planner Arena's loader issues (every table read whole,
runs joined to their planner config and experiment, progress joined to runs; its problem parameters are
the experiment columns after OMPL's twelve, its run attributes the run columns after the first three,
its progress attributes the progress columns after the first two), and OMPL's
``ompl_benchmark_statistics.py`` conventions (declared column types BOOLEAN / ENUM / INTEGER / REAL,
``enums`` rows 0..n-1 per name, the best-planner views over ``time AS total_time``). The numbers are
compared with the source database and the report's own statistics.
"""

from __future__ import annotations

import math
import sqlite3

import pytest

from bcaco.bench.plannerarena import EXPERIMENT_COLUMNS, STATUS, write_plannerarena
from bcaco.bench.store import Store
from bcaco.bench.summary import load
from tests.bench.conftest import SMALL_RUNS
from tests.helpers import assert_input_error
from tests.helpers import run_cli as run


@pytest.fixture(scope="module")
def arena(small_db, tmp_path_factory):
    out = tmp_path_factory.mktemp("arena") / "arena.db"
    counts = write_plannerarena(small_db, out)
    con = sqlite3.connect(out)
    yield con, counts, small_db
    con.close()


def columns(con, table):
    return [d[0] for d in con.execute(f"SELECT * FROM {table}").description]


def test_tables_read_whole_have_the_columns_planner_arena_expects(arena):
    con, counts, db = arena
    assert tuple(columns(con, "experiments")) == EXPERIMENT_COLUMNS  # no columns[12:]: no parameters
    assert columns(con, "plannerConfigs") == ["id", "name", "settings"]
    assert columns(con, "enums") == ["name", "value", "description"]
    run_cols = columns(con, "runs")
    assert run_cols[:3] == ["id", "experimentid", "plannerid"]
    attrs = run_cols[3:]  # Planner Arena's attribute list
    for a in (
        "time",
        "solved",
        "solution_length",
        "status",
        "memory",
        "iterations",
        "simplified_solution_length",
    ):
        assert a in attrs
    assert columns(con, "progress")[:2] == ["runid", "time"] and columns(con, "progress")[2:] == ["best_cost"]
    with Store(db, readonly=True) as store:
        data = load(store)
    assert counts["runs"] == len(data.runs) == con.execute("SELECT count(*) FROM runs").fetchone()[0]
    assert counts["experiments"] == len(data.maps)
    assert counts["plannerConfigs"] == len(data.configs)


def test_the_loader_joins_cover_every_run(arena):
    con, _, _ = arena
    joined = con.execute(
        "SELECT runs.id, plannerConfigs.name, experiments.name, experiments.version FROM runs "
        "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
        "JOIN experiments ON runs.experimentid = experiments.id"
    ).fetchall()
    assert len(joined) == con.execute("SELECT count(*) FROM runs").fetchone()[0]
    assert {v for *_, v in joined} == {f"bcaco {__import__('bcaco').__version__}"}
    problems = [r[0] for r in con.execute("SELECT name FROM experiments")]
    assert len(problems) == len(set(problems))  # one experiment per problem, named uniquely
    prog = con.execute(
        "SELECT progress.runid, progress.time, progress.best_cost, plannerConfigs.name FROM progress "
        "JOIN runs ON progress.runid = runs.id JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id"
    ).fetchall()
    assert len(prog) == con.execute("SELECT count(*) FROM progress").fetchone()[0] > 0


def test_ompl_statistics_conventions(arena):
    con, _, _ = arena
    types = {row[1]: row[2] for row in con.execute("PRAGMA table_info(runs)").fetchall()[3:]}
    assert set(types.values()) <= {"BOOLEAN", "ENUM", "INTEGER", "REAL"}
    assert types["solved"] == "BOOLEAN" and types["status"] == "ENUM" and types["iterations"] == "INTEGER"
    descriptions = [
        t[0] for t in con.execute("SELECT description FROM enums WHERE name IS 'status' ORDER BY value")
    ]
    assert descriptions == [d for _, d in STATUS]
    values = [t[0] for t in con.execute("SELECT status FROM runs")]
    assert set(values) <= set(range(len(descriptions)))
    # ompl_benchmark_statistics' plot query for an attribute, per planner id
    for pid, _name in con.execute("SELECT id, name FROM plannerConfigs").fetchall():
        got = con.execute("SELECT time FROM runs WHERE plannerid = ? AND time IS NOT NULL", (pid,)).fetchall()
        assert len(got) > 0
    # its experiment summary query
    for _eid, _name, timelimit, memorylimit in con.execute(
        "SELECT id, name, timelimit, memorylimit FROM experiments"
    ):
        assert f"{timelimit:g}" == "inf" and memorylimit == 2048.0
    # its views of the best planner configs (computeViews, with time as the total time)
    s0 = (
        "SELECT plannerid, plannerConfigs.name AS plannerName, experimentid, solved, time AS total_time "
        "FROM plannerConfigs INNER JOIN experiments INNER JOIN runs "
        "ON plannerConfigs.id=runs.plannerid AND experiments.id=runs.experimentid"
    )
    s1 = (
        "SELECT plannerid, plannerName, experimentid, AVG(solved) AS avg_solved, "
        f"AVG(total_time) AS avg_total_time FROM ({s0}) GROUP BY plannerid, experimentid"
    )
    s2 = (
        "SELECT plannerid, experimentid, MIN(avg_solved) AS avg_solved, avg_total_time "
        f"FROM ({s1}) GROUP BY plannerName, experimentid ORDER BY avg_solved DESC, avg_total_time ASC"
    )
    best = con.execute(s2).fetchall()
    assert best and all(0.0 <= row[2] <= 1.0 for row in best)


def test_the_numbers_are_those_of_the_store_and_the_report(arena):
    con, _, db = arena
    with Store(db, readonly=True) as store:
        data = load(store)
    arena_rows = {
        (exp, cfg): (n, solved, mean_t, best, runcount)
        for exp, cfg, n, solved, mean_t, best, runcount in con.execute(
            "SELECT experiments.name, plannerConfigs.name, count(*), sum(solved), avg(time), "
            "min(CASE WHEN solved THEN solution_length END), experiments.runcount FROM runs "
            "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
            "JOIN experiments ON runs.experimentid = experiments.id "
            "GROUP BY runs.experimentid, runs.plannerid"
        )
    }
    assert len(arena_rows) == len(data.rows)
    for row in data.rows:
        m = data.map(row.map_id)
        key = next(k for k in arena_rows if k[1] == row.label and k[0].startswith(m["name"]))
        n, solved, mean_t, best, runcount = arena_rows[key]
        assert (n, solved, runcount) == (row.runs, row.successes, SMALL_RUNS)
        assert mean_t == pytest.approx(row.time_mean_s, rel=1e-12)
        assert (best is None and row.best_length is None) or best == pytest.approx(row.best_length, rel=1e-12)
    for length, simplified in con.execute("SELECT solution_length, simplified_solution_length FROM runs"):
        assert (length is None) == (simplified is None)
        if length is not None:
            assert simplified <= length + 1e-9
    for _runid, t, cost in con.execute("SELECT runid, time, best_cost FROM progress"):
        assert t >= 0 and (cost is None or math.isfinite(cost))


def test_cli_export(small_db, tmp_path, capsys):
    out = tmp_path / "arena.db"
    code, stdout, err = run(capsys, "report", small_db, "--plannerarena", out)
    assert code == 0, err
    assert stdout.startswith(f"{out}: Planner Arena database, 2 experiments")
    assert not (tmp_path / "report").exists()  # without --out only the export
    code, _, err = run(capsys, "report", small_db, "--plannerarena", tmp_path / "nowhere" / "a.db")
    assert_input_error(code, err, "does not exist")
    code, _, err = run(capsys, "report", small_db, "--plannerarena", tmp_path)
    assert_input_error(code, err, "is a folder")
