"""``bcaco bench --time-limit``: each run gets the limit, the store records it per run (in its stats), and
the report shows the configured limit and how many runs it stopped (issue 14 item 3)."""

from __future__ import annotations

import sqlite3

from bcaco.bench import runner
from bcaco.bench.cases import literature_case
from bcaco.bench.report import write_report
from bcaco.bench.selection import Selection
from bcaco.bench.suites import Config
from tests.helpers import run_cli as run


def test_bench_records_the_limit_and_the_report_shows_it(tmp_path, capsys):
    case = literature_case("g20_classic", "touch")
    configs = [Config.make("bc-aco", {"iterations": 200000}), Config.make("astar")]
    selection = Selection(tuple((case, k) for k in configs), (("t", "test"),))
    db = tmp_path / "t.sqlite"
    summary = runner.run_bench(selection, db, runs=2, progress=False, time_limit=0.2)
    assert summary.new == 4
    with sqlite3.connect(db) as con:
        rows = con.execute(
            "SELECT c.planner, json_extract(r.stats, '$.time_limit'), json_extract(r.stats, '$.stopped'), "
            "r.iterations FROM runs r JOIN plannerConfigs c ON c.id = r.config_id ORDER BY c.planner, r.seed"
        ).fetchall()
    assert [r[:3] for r in rows] == [("astar", 0.2, None)] * 2 + [("bc-aco", 0.2, "time_limit")] * 2
    assert all(r[3] < 200000 for r in rows if r[0] == "bc-aco")
    out = write_report(db, tmp_path / "rep")
    table = out["table"].read_text()
    header = next(line for line in table.splitlines() if line.startswith("| Map"))
    assert header.endswith("| Time limit (s) |")
    assert "| 0.2 (2 stopped) |" in table and "| 0.2 |" in table
    assert "Time limit (s)" in out["index"].read_text()
    code, _, err = run(
        capsys, "bench literature:g20_classic --runs 1 --time-limit=-1 --db", tmp_path / "x.sqlite"
    )
    assert code == 2 and "--time-limit" in err


def test_report_without_limits_has_no_limit_column(small_report):
    assert "Time limit (s)" not in small_report["table"].read_text()
