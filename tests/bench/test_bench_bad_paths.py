"""Issue 15 items 7 and 8: bad database and report paths, and damaged rows, are bad input (exit 2, one
``error:`` line) or a named, counted warning — never an internal error."""

from __future__ import annotations

import sqlite3

import pytest

from bcaco.bench.records import DamagedRowWarning
from bcaco.bench.store import Store
from bcaco.errors import InputError
from tests.helpers import assert_input_error
from tests.helpers import run_cli as run

OPEN = "0 0 0\n0 0 0\n0 0 0\n"


def bench(capsys, tmp_path, db, *extra):
    m = tmp_path / "open.txt"
    m.write_text(OPEN)
    return run(
        capsys, "bench", m, "--planners", "astar,theta-star", "--runs", "1", "--db", db, "--quiet", *extra
    )


def test_bench_db_where_no_file_can_be_made(capsys, tmp_path):
    code, _, err = bench(capsys, tmp_path, "/proc/x.sqlite")
    assert_input_error(code, err, "results database /proc/x.sqlite", "cannot create or write it there")


@pytest.mark.parametrize("name", ["adir/", "existing"])
def test_bench_db_naming_a_directory_is_refused(capsys, tmp_path, name):
    (tmp_path / "existing").mkdir()
    db = str(tmp_path / name) if name != "adir/" else str(tmp_path / "adir") + "/"
    code, _, err = bench(capsys, tmp_path, db)
    assert_input_error(code, err, f"results database {db} is a directory", "results.sqlite")
    assert not (tmp_path / "adir").exists(), "no file named like the directory was created"


def test_report_of_a_directory_says_so(capsys, tmp_path):
    code, _, err = run(capsys, "report", tmp_path)
    assert_input_error(code, err, f"results database {tmp_path} is a directory, not a database file")


def test_report_of_a_missing_file_says_it_does_not_exist(capsys, tmp_path):
    code, _, err = run(capsys, "report", tmp_path / "none.sqlite")
    assert_input_error(code, err, "none.sqlite does not exist")


@pytest.fixture
def db(capsys, tmp_path):
    path = tmp_path / "r.sqlite"
    code, _, err = bench(capsys, tmp_path, path)
    assert code == 0, err
    return path


def test_report_out_where_no_folder_can_be_made(capsys, tmp_path, db):
    code, _, err = run(capsys, "report", db, "--out", "/proc/rep")
    assert_input_error(code, err, "report folder /proc/rep: cannot write")


def test_a_damaged_run_row_is_named_skipped_and_counted(capsys, tmp_path, db):
    con = sqlite3.connect(db)
    ((run_id, seed),) = con.execute(
        "SELECT r.id, r.seed FROM runs r JOIN plannerConfigs c ON c.id = r.config_id WHERE c.planner='astar'"
    ).fetchall()
    con.execute("UPDATE runs SET path='[[0,0],[1' WHERE id=?", (run_id,))
    con.commit()
    con.close()
    code, out, err = run(capsys, "report", db, "--out", tmp_path / "rep")
    assert code == 0, err
    lines = err.splitlines()
    assert (
        lines[0].startswith("warning: ")
        and f"run {run_id} (map open, astar, seed {seed}) is damaged" in lines[0]
    )
    assert lines[1] == "1 warning: 1 damaged run row skipped (the report is of the others)"
    table = (tmp_path / "rep" / "table.md").read_text(encoding="utf-8")
    assert "| theta-star |" in table and "| astar |" not in table, "the damaged run is not in the report"
    with Store(db, readonly=True) as st, pytest.warns(DamagedRowWarning, match=f"run {run_id} "):
        assert [r["id"] for r in st.runs()] != [] and run_id not in [r["id"] for r in st.runs()]


@pytest.mark.parametrize("stats", ["[1, 2]", "{oops"])
def test_damaged_stats_json_is_skipped_too(tmp_path, db, stats):
    con = sqlite3.connect(db)
    con.execute("UPDATE runs SET stats=? WHERE id=1", (stats,))
    con.commit()
    con.close()
    with Store(db, readonly=True) as st, pytest.warns(DamagedRowWarning, match="run 1 "):
        rows = st.runs()
    assert [r["id"] for r in rows] == [2]


def test_store_refuses_a_directory_name_through_the_api(tmp_path):
    with pytest.raises(InputError, match="is a directory name"):
        Store(str(tmp_path / "sub") + "/")
