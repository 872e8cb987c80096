"""Graded costs in the benchmarks (issue 16): the store's cost columns and migration, the paper-costs suite,
the report's cost columns, the bench command's cost options."""

from __future__ import annotations

import sqlite3

import numpy as np
import pytest

from bcaco.bench import runner
from bcaco.bench.cases import Case
from bcaco.bench.records import RunRecord
from bcaco.bench.report import write_report
from bcaco.bench.schema import SCHEMA_VERSION
from bcaco.bench.selection import select
from bcaco.bench.store import Store
from bcaco.bench.suites import PAPER_COSTS_INFLATION, Config, get_suite
from bcaco.errors import InputError
from bcaco.geometry import path_cost
from bcaco.maps import GridMap, inflation_costs
from bcaco.maps.map_server import ros_map_path
from tests.bench.old_schemas import schema_v1
from tests.helpers import assert_input_error, run_cli


def _record(seed: int, length: float, cost: float | None = None) -> RunRecord:
    return RunRecord(
        seed,
        "ok",
        length,
        2,
        1,
        1,
        0.01,
        0.01,
        path=((0, 0), (0, 3)),
        progress=((1, length, 0.01),),
        cost=cost,
    )


def test_a_version_1_database_is_read_as_is_and_migrated_when_written(tmp_path):
    db = tmp_path / "v1.sqlite"
    con = sqlite3.connect(db)
    con.executescript(schema_v1())
    con.execute("INSERT INTO meta VALUES ('schema_version', '1')")
    con.execute(
        "INSERT INTO maps (name, hash, height, width, obstacles, rule, start_row, start_col, goal_row, "
        "goal_col, source, exact_length, optimum, occupancy) VALUES ('m','h',1,4,0,'strict',0,0,0,3,'',3.0,"
        "NULL,'0000')"
    )
    con.execute("INSERT INTO plannerConfigs (planner, label, params) VALUES ('astar', 'astar', '{}')")
    con.execute(
        "INSERT INTO runs (map_id, config_id, seed, status, length, nodes, iterations, stable_iteration, "
        "time_s, time_to_stable_s, path, stats) VALUES (1, 1, 0, 'ok', 3.0, 2, 1, 1, 0.1, 0.1, "
        "'[[0,0],[0,3]]', '{}')"
    )
    con.commit()
    con.close()
    with Store(db, readonly=True) as st:  # a report reads it without changing it
        (m,) = st.maps()
        (r,) = st.runs()
    assert (m["cost_weight"], m["exact_cost"], m["cost"], r["cost"]) == (0.0, 3.0, None, 3.0)
    with Store(db) as st:  # a bench migrates it
        version = st.con.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()[0]
        (m,) = st.maps()
        (r,) = st.runs()
        cols = {row[1] for row in st.con.execute("PRAGMA table_info(maps)")}
    assert version == str(SCHEMA_VERSION) and {"cost_weight", "exact_cost"} <= cols
    assert (m["id"], m["cost_weight"], m["exact_cost"], r["cost"], r["map_id"]) == (1, 0.0, 3.0, 3.0, 1)


def test_cost_weight_is_part_of_the_problem_and_costs_round_trip(tmp_path):
    cost = np.array([[0.0, 0.5, 0.25, 0.0]])
    grid = GridMap(np.zeros((1, 4), bool), name="row", cost=cost)
    plain = Case("row", grid, (0, 0), (0, 3), "strict", "t")
    weighted = Case("row", grid, (0, 0), (0, 3), "strict", "t", cost_weight=2.0)
    cfg = Config.make("astar")
    with Store(tmp_path / "c.sqlite") as st:
        a = st.map_id(plain, 3.0)
        b = st.map_id(weighted, 3.0, 4.5)
        assert a != b and st.map_id(weighted) == b
        cid = st.config_id(cfg)
        assert st.add_run(None, b, cid, _record(0, 3.0, 4.5))
        rows = {m["id"]: m for m in st.maps()}
        assert rows[b]["cost_weight"] == 2.0 and rows[b]["exact_cost"] == 4.5 and rows[a]["exact_cost"] == 3.0
        assert np.array_equal(st.grid(rows[b]).cost, cost) and st.grid(rows[b]).key == grid.key
        assert st.runs()[0]["cost"] == 4.5


def test_paper_costs_suite():
    suite = get_suite("paper-costs")
    assert [c.name for c in suite.cases] == ["g20_classic", "g30_pso", "u_trap"]
    for c in suite.cases:
        assert c.cost_weight == 3.0 and c.grid.resolution == 0.1
        assert np.array_equal(c.grid.cost, inflation_costs(c.grid, *PAPER_COSTS_INFLATION))
    assert {k.planner for k in suite.configs} >= {"aco", "bc-aco", "exact", "theta-star"}


def test_bench_and_report_with_costs(tmp_path):
    db = tmp_path / "costs.sqlite"
    planners = [Config.make("exact"), Config.make("aco", {"iterations": 4, "ants": 6})]
    suite = get_suite("paper-costs")
    selection = select(["paper-costs"], planners=planners)
    selection = type(selection)(selection.pairs[:2], selection.suites)  # g20_classic only
    summary = runner.run_bench(selection, db, runs=2, progress=False)
    assert summary.new == 4
    case = suite.cases[0]
    field = 1.0 + 3.0 * case.grid.cost
    with Store(db, readonly=True) as st:
        (m,) = st.maps()
        runs = st.runs()
    assert m["cost_weight"] == 3.0 and m["exact_cost"] > m["exact_length"]
    for r in runs:
        assert r["cost"] == pytest.approx(path_cost(field, r["path"]), rel=1e-12)
        assert r["cost"] >= m["exact_cost"] * (1 - 1e-12)
    out = write_report(db, tmp_path / "report")
    table = out["table"].read_text()
    assert "| Least cost | Mean cost |" in table and "(costs, w = 3)" in table
    assert f"exact cost optimum {m['exact_cost']:.4f}" in table
    exact_row = next(r for r in out["rows"] if r.planner == "exact")
    assert exact_row.reference_kind == "exact (cost)" and exact_row.ratio_best == pytest.approx(1.0)
    aco_row = next(r for r in out["rows"] if r.planner == "aco")
    assert aco_row.best_cost == min(r["cost"] for r in runs if r["config_id"] == aco_row.config_id)
    assert aco_row.ratio_mean >= 1.0 - 1e-12


def test_reports_without_costs_have_no_cost_columns(small_report):
    assert "Least cost" not in small_report["table"].read_text()


def test_select_with_inflation_and_cost_weight(tmp_path):
    occ = np.zeros((6, 6), dtype=bool)
    occ[2:4, 2:4] = True
    np.save(tmp_path / "room.npy", occ)
    with pytest.raises(InputError, match="inflation radii are in metres, but it has no resolution"):
        select([str(tmp_path / "room.npy")], inflation=(0.0, 0.3, 10.0))
    tb3 = str(ros_map_path("tb3_sandbox"))
    kw = dict(planners=[Config.make("astar")], start=(194, 160), goal=(174, 240))
    (pair,) = select([tb3], inflation=(0.0, 0.55, 10.0), **kw).pairs
    case = pair[0]
    assert case.cost_weight == 3.0  # the default with costs
    assert np.array_equal(case.grid.cost, inflation_costs(case.grid, 0.0, 0.55, 10.0))
    (pair,) = select([tb3], inflation=(0.0, 0.55, 10.0), cost_weight=1.5, **kw).pairs
    assert pair[0].cost_weight == 1.5
    (pair,) = select([tb3], **kw).pairs
    assert pair[0].cost_weight == 0.0 and pair[0].grid.cost is None


def test_bench_cli_cost_options(tmp_path, capsys):
    db = tmp_path / "r.sqlite"
    code, _, err = run_cli(capsys, "bench paper --planners astar --runs 1 --cost-weight 2 --db", db)
    assert_input_error(code, err, "--cost-weight 2", "no selected map has costs")
    code, _, err = run_cli(capsys, "bench paper --planners astar --runs 1 --cost-scaling 2 --db", db)
    assert_input_error(code, err, "give --inflation-radius")
    code, _, err = run_cli(capsys, "bench paper --planners astar --runs 1 --inflation-radius 0.3 --db", db)
    assert_input_error(code, err, "inflation radii are in metres")
    code, out, err = run_cli(
        capsys, "bench paper-costs --planners astar --runs 1 --cost-weight 1 --quiet --db", db
    )
    assert code == 0, err
    with Store(db, readonly=True) as st:
        assert {m["cost_weight"] for m in st.maps()} == {1.0}
        runs = st.runs()
    assert len(runs) == 3 and all(r["cost"] > r["length"] for r in runs)
