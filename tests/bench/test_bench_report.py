"""The report: the improvement formula against the paper's own Table II, and every number of table.md
recomputed from the stored rows by an independent SQL query."""

from __future__ import annotations

import math
import re
import sqlite3

import pytest

from bcaco.bench.render import COLUMNS
from bcaco.bench.store import Store
from bcaco.bench.summary import improvement, load

#: The paper's Table II rows: (best length, iterations, nodes, run time s), and its Improvement column.
PAPER_TABLE_II = {
    "20x20": {
        "ACO": ((35.2132, 35, 30, 7.61), None),
        "IACO": ((34.3848, 32, 30, 2.94), 18.07),
        "TDI-MSACO": ((31.2163, 12, 18, 3.15), 43.93),
        "BC-ACO": ((30.9300, 6, 9, 1.69), 60.71),
    },
    "30x30": {
        "ACO": ((59.6985, 33, 48, 17.78), None),
        "IACO": ((50.6274, 30, 45, 12.37), 15.22),
        "TDI-MSACO": ((47.6054, 18, 23, 7.08), 44.50),
        "BC-ACO": ((47.2496, 12, 14, 4.61), 57.35),
    },
}


@pytest.mark.parametrize(
    "scale,algorithm",
    [(s, a) for s, rows in PAPER_TABLE_II.items() for a, (_, imp) in rows.items() if imp is not None],
)
def test_improvement_reproduces_the_papers_percentages(scale, algorithm):
    rows = PAPER_TABLE_II[scale]
    values, paper = rows[algorithm]
    ours = 100 * improvement(values, rows["ACO"][0])
    # Printed to two decimals like the paper: equal within one unit of the last digit. The one exception
    # is IACO on 30x30, where the paper's printed inputs give 15.24 (15.2408) against its 15.22: the
    # paper must have averaged unrounded inputs (its Iterations/Nodes are integers, maybe rounded means).
    tolerance = 0.02 if (scale, algorithm) == ("30x30", "IACO") else 0.01
    assert abs(round(ours, 2) - paper) <= tolerance + 1e-9, (ours, paper)


def test_improvement_is_exactly_the_spec_formula():
    # SPEC §4's own check: 18.07 % for IACO on 20x20 follows from its row
    assert round(100 * improvement((34.3848, 32, 30, 2.94), (35.2132, 35, 30, 7.61)), 2) == 18.07
    # a planner equal to the baseline improves by nothing; one twice as good on every metric by 50 %
    assert improvement((2, 4, 6, 8), (2, 4, 6, 8)) == 0
    assert improvement((1, 2, 3, 4), (2, 4, 6, 8)) == pytest.approx(0.5)
    # the relative *increase* (another plausible reading) does not give the paper's numbers
    inc = sum(b / v - 1 for v, b in zip((34.3848, 32, 30, 2.94), (35.2132, 35, 30, 7.61), strict=True)) / 4
    assert abs(100 * inc - 18.07) > 1
    assert math.isnan(improvement((1, 2, 3, 4), (0, 4, 6, 8)))


# -- every number of the report, recomputed by SQL ------------------------------------------------------

SQL = """
WITH ok AS (SELECT * FROM runs WHERE status = 'ok' AND length IS NOT NULL),
best AS (
    SELECT map_id, config_id, id, seed, length, nodes, stable_iteration,
           ROW_NUMBER() OVER (PARTITION BY map_id, config_id ORDER BY length, seed) AS k
    FROM ok
),
agg AS (
    SELECT map_id, config_id, COUNT(*) AS n, AVG(length) AS mean, AVG(stable_iteration) AS stable,
           AVG(time_to_stable_s) AS tts,
           CASE WHEN COUNT(*) > 1
                THEN (SUM(length * length) - SUM(length) * SUM(length) / COUNT(*)) / (COUNT(*) - 1)
                ELSE 0.0 END AS var
    FROM ok GROUP BY map_id, config_id
),
alls AS (SELECT map_id, config_id, COUNT(*) AS runs, AVG(time_s) AS t FROM runs GROUP BY map_id, config_id)
SELECT m.name AS map, c.label, c.planner, c.stochastic, alls.runs, agg.n, b.length AS best, agg.mean, agg.var,
       agg.stable, b.stable_iteration AS stable_best, b.nodes, alls.t, agg.tts, m.exact_length
FROM alls JOIN maps m ON m.id = alls.map_id JOIN plannerConfigs c ON c.id = alls.config_id
LEFT JOIN agg ON agg.map_id = alls.map_id AND agg.config_id = alls.config_id
LEFT JOIN best b ON b.map_id = alls.map_id AND b.config_id = alls.config_id AND b.k = 1
ORDER BY m.id, c.id
"""


def _sql_rows(db):
    con = sqlite3.connect(db)
    con.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in con.execute(SQL)]
    finally:
        con.close()


def test_report_numbers_equal_an_independent_sql_query(small_db, small_report):
    expected = {(r["map"], r["label"]): r for r in _sql_rows(small_db)}
    with Store(small_db, readonly=True) as st:
        rows = load(st).rows
    assert len(rows) == len(expected) > 0
    for row in rows:
        e = expected[(row.map_name, row.label)]
        assert row.runs == e["runs"] and row.successes == e["n"]
        assert row.best_length == pytest.approx(e["best"], abs=1e-12)
        assert row.mean_length == pytest.approx(e["mean"], rel=1e-9)
        assert row.variance == pytest.approx(e["var"], rel=1e-6, abs=1e-9)
        assert row.sd == pytest.approx(math.sqrt(max(e["var"], 0.0)), rel=1e-6, abs=1e-6)
        assert row.stable_mean == pytest.approx(e["stable"])
        assert row.stable_best == e["stable_best"] and row.nodes == e["nodes"]
        assert row.time_mean_s == pytest.approx(e["t"], rel=1e-9)
        assert row.ratio_best == pytest.approx(e["best"] / e["exact_length"])
    # the improvement, from the same query's numbers (baseline: "aco" on the same map)
    for (map_name, label), e in expected.items():
        if not e["stochastic"] or e["planner"] == "aco":
            continue
        base = next(x for (m, _), x in expected.items() if m == map_name and x["planner"] == "aco")
        # SPEC §4: run time = the time to the stable iteration (the paper's); whole-run variant beside it
        want = improvement(
            (e["best"], e["stable"], e["nodes"], e["tts"]),
            (base["best"], base["stable"], base["nodes"], base["tts"]),
        )
        whole = improvement(
            (e["best"], e["stable"], e["nodes"], e["t"]),
            (base["best"], base["stable"], base["nodes"], base["t"]),
        )
        row = next(r for r in rows if r.map_name == map_name and r.label == label)
        assert row.improvement == pytest.approx(want)
        assert row.improvement_whole_run == pytest.approx(whole)


def _md_rows(text: str) -> list[list[str]]:
    lines = [ln for ln in text.splitlines() if ln.startswith("| ") and "---" not in ln]
    return [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in lines]


def test_table_md_shows_the_sql_numbers_in_table_ii_layout(small_db, small_report):
    text = small_report["table"].read_text(encoding="utf-8")
    rows = _md_rows(text.split("\n## ")[0])  # Table II (the time-to-target table follows it)
    assert rows[0] == list(COLUMNS)
    body = [r for r in rows if r != list(COLUMNS)]
    expected = _sql_rows(small_db)
    assert len(body) == len(expected)  # no ablation variants in the small suite: one table
    current_map = None
    for cells, e in zip(body, expected, strict=True):
        if cells[0]:
            current_map = cells[0]
        assert current_map.startswith(e["map"] + " ")
        assert cells[1] == e["label"]
        assert cells[2] == f"{e['best']:.4f}" and cells[3] == f"{e['mean']:.4f}"
        assert cells[4] == f"{e['var']:.4f}".replace("-0.0000", "0.0000")
        assert cells[8] == str(e["nodes"])
        assert cells[13] == f"{e['n']}/{e['runs']}"  # after Improvement and Improvement (whole run)
        assert cells[14] == f"{e['best'] / e['exact_length']:.4f}"
        if e["stochastic"]:
            assert cells[6] == f"{e['stable']:.1f}" and cells[7] == str(e["stable_best"])
        else:
            assert cells[6] == cells[7] == cells[11] == cells[12] == "—"
        ms = 1000 * e["t"]
        assert float(cells[9]) == pytest.approx(ms, rel=0.01, abs=0.001)
        if e["planner"] == "aco":
            assert cells[11] == cells[12] == "—"
        elif e["stochastic"]:
            assert re.fullmatch(r"-?\d+\.\d\d%", cells[11]) and re.fullmatch(r"-?\d+\.\d\d%", cells[12])


def test_report_writes_every_figure_and_the_page(small_report):
    figs = small_report["figures"]
    names = sorted(p.name for p in figs)
    for m in ("g20_classic", "random-12-0.2-s4"):
        assert f"convergence_{m}.png" in names and f"paths_{m}.png" in names
    assert "runtime.png" in names
    for p in figs:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 5000
    page = small_report["index"].read_text(encoding="utf-8")
    for p in figs:
        assert f'src="figures/{p.name}"' in page
    assert "http://" not in page and "https://" not in page and "<script" not in page  # offline
    assert 'id="table-ii"' in page


def test_report_of_missing_or_empty_database(tmp_path):
    from bcaco import InputError
    from bcaco.bench.report import write_report

    with pytest.raises(InputError, match="does not exist"):
        write_report(tmp_path / "nope.sqlite", tmp_path / "out")
    Store(tmp_path / "empty.sqlite").close()
    with pytest.raises(InputError, match="no runs"):
        write_report(tmp_path / "empty.sqlite", tmp_path / "out")
