"""``bcaco bench`` and ``bcaco report`` on the command line (in-process; one subprocess for -m)."""

from __future__ import annotations

import sqlite3
import subprocess
import sys

from tests.helpers import run_cli as _run


def test_bench_a_map_file_then_report(tmp_path, capsys):
    m = tmp_path / "room.txt"
    m.write_text("0 0 0 0 0\n0 1 1 1 0\n0 0 0 1 0\n1 1 0 0 0\n")
    db = tmp_path / "r.sqlite"
    code, out, err = _run(capsys, "bench", str(m), "--runs", "2", "--planners", "astar,aco:ants=4",
                          "exact", "--param", "iterations=3", "--db", str(db))  # fmt: skip
    assert code == 0, err
    assert "6 new runs" in out and "0 already stored" in out
    assert "runs/s" in err and "ETA" in err  # the progress bar
    con = sqlite3.connect(db)
    assert con.execute("SELECT start_row, start_col, goal_row, goal_col, rule FROM maps").fetchall() == [
        (0, 0, 3, 4, "strict")
    ]
    labels = {r[0] for r in con.execute("SELECT label FROM plannerConfigs")}
    assert labels == {"astar", "aco ants=4 iterations=3", "exact"}
    con.close()
    code, out, err = _run(capsys, "bench", str(m), "--runs", "2", "--planners", "astar,aco:ants=4", "exact",
                          "--param", "iterations=3", "--db", str(db), "--quiet")  # fmt: skip
    assert code == 0 and "0 new runs, 6 already stored" in out and err == ""
    code, out, err = _run(capsys, "report", str(db), "--out", str(tmp_path / "rep"))
    assert code == 0, err
    assert (tmp_path / "rep" / "table.md").is_file() and (tmp_path / "rep" / "index.html").is_file()
    assert "| room 5×4 | astar |" in (tmp_path / "rep" / "table.md").read_text(encoding="utf-8")


def test_bench_with_start_and_goal(tmp_path, capsys):
    m = tmp_path / "open.txt"
    m.write_text("0 0 0\n0 0 0\n0 0 0\n")
    db = tmp_path / "r.sqlite"
    code, _, err = _run(capsys, "bench", str(m), "--start", "2,0", "--goal", "0,2", "--collision", "touch",
                        "--planners", "theta-star", "--runs", "1", "--db", str(db), "--quiet")  # fmt: skip
    assert code == 0, err
    con = sqlite3.connect(db)
    assert con.execute("SELECT start_row, start_col, goal_row, goal_col, rule FROM maps").fetchone() == (
        2, 0, 0, 2, "touch",
    )  # fmt: skip
    assert con.execute("SELECT length FROM runs").fetchone()[0] == 2 * 2**0.5
    con.close()


def test_bench_bad_input_is_one_error_line(tmp_path, capsys):
    m = tmp_path / "open.txt"
    m.write_text("0 0\n0 0\n")
    db = str(tmp_path / "r.sqlite")
    cases = [
        (["bench", "nosuchsuite", "--db", db], "not a suite"),
        (["bench", str(m), "--start", "0,0", "--db", db], "both --start and --goal"),
        (["bench", "paper", "--start", "0,0", "--goal", "1,1", "--db", db], "--start/--goal"),
        (["bench", str(m), "--planners", "aco:speed=1", "--db", db], "unknown parameter 'speed'"),
        (["bench", str(m), "--runs", "0", "--db", db], "positive integer"),
        (["bench", str(m), "--db", str(tmp_path / "no" / "r.sqlite")], "does not exist"),
        (["bench", str(m), "--start", "5,5", "--goal", "0,0", "--planners", "astar", "--db", db], "outside"),
        (["report", str(tmp_path / "missing.sqlite")], "does not exist"),
    ]
    for argv, msg in cases:
        code, _, err = _run(capsys, *argv)
        assert code == 2, (argv, err)
        assert err.startswith("error:") and err.count("\n") == 1 and msg in err, (argv, err)


def test_python_m_bcaco_bench_help():
    out = subprocess.run([sys.executable, "-m", "bcaco", "bench", "--help"], capture_output=True, text=True,
                         timeout=60)  # fmt: skip
    assert out.returncode == 0 and "--scheduler" in out.stdout and "paper" in out.stdout
