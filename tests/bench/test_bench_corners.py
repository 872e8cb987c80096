"""Corner mode in the benchmarks: the scen reader's lattice points, the ``anyangle`` and ``paper`` suites'
corner-mode problems, a corner-mode bench into SQLite and its report, the schema migration to version 3,
and ``bcaco bench FILE.scen --vertices corners`` end to end."""

from __future__ import annotations

import csv
import sqlite3
from dataclasses import replace

import numpy as np
import pytest

import bcaco
from bcaco import InputError, Point
from bcaco.bench import render, runner
from bcaco.bench.cases import Case, Published, corner_case, literature_case, scen_cases, scen_source
from bcaco.bench.published_stats import paper_comparisons, published_groups
from bcaco.bench.report import write_report
from bcaco.bench.schema import SCHEMA_VERSION
from bcaco.bench.selection import Selection, select
from bcaco.bench.store import Store
from bcaco.bench.suites import Config, get_suite
from bcaco.bench.summary import load
from bcaco.maps import GridMap
from tests.bench.old_schemas import SCHEMA_V2
from tests.helpers import assert_input_error, run_cli, shared_data

#: A 6×5 map (W×H) with a wall and a double corner: '@' blocked.
TINY = ("......", "..@...", "..@@..", "....@.", "......")


def _tiny_scen(tmp_path, queries=((0, 0, 5, 4), (0, 4, 5, 0), (1, 1, 5, 3))):
    """A MovingAI map and a ``.scen`` beside it with ``queries`` ``(sx, sy, gx, gy)`` (cells, so inside the
    map: the lattice points are their top-left corners); the scen's optimum column is a placeholder
    (corner mode does not keep it)."""
    (tmp_path / "tiny.map").write_text(
        "type octile\nheight 5\nwidth 6\nmap\n" + "\n".join(TINY) + "\n", encoding="utf-8"
    )
    lines = ["version 1"] + [f"1\ttiny.map\t6\t5\t{sx}\t{sy}\t{gx}\t{gy}\t7.0" for sx, sy, gx, gy in queries]
    path = tmp_path / "tiny.map.scen"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_the_scen_reader_takes_lattice_points_in_corner_mode(tmp_path):
    scen = _tiny_scen(tmp_path)
    corners = scen_cases(scen, vertices="corners")
    assert [(c.start, c.goal) for c in corners] == [
        (Point(0, 0), Point(5, 4)), (Point(0, 4), Point(5, 0)), (Point(1, 1), Point(5, 3)),
    ]  # fmt: skip
    assert {c.collision for c in corners} == {"gppc"} and {c.vertices for c in corners} == {"corners"}
    assert all(c.optimum is None for c in corners)  # the octile optimum is no corner-mode length
    centres = scen_cases(scen)  # centre mode: the scen's (x, y) is cell (row, col) = (y, x)
    assert [(c.start, c.goal) for c in centres][2] == ((1, 1), (3, 5)) and centres[0].optimum == 7.0
    assert corners[2].start_cell == (1, 1) and corners[2].start_point == Point(1, 1)
    assert [c.source for c in corners] == [c.source for c in centres]
    assert len(scen_cases(scen, vertices="corners", collision="touch", indices=[2])) == 1
    with pytest.raises(InputError, match="collision=strict does not apply to vertices=corners"):
        scen_cases(scen, collision="strict", vertices="corners")
    with pytest.raises(InputError, match="no query 7"):
        scen_cases(scen, vertices="corners", indices=[7])
    assert "lattice point" in scen_cases.__doc__ and "GPPC" in scen_cases.__doc__


def test_select_scen_in_corner_mode_runs_only_corner_planners(tmp_path, monkeypatch):
    scen = _tiny_scen(tmp_path)
    sel = select([str(scen)], vertices="corners")
    with_corners = {"bc-aco", "aco", "iaco", "tdi-msaco", "astar", "theta-star", "exact"}
    assert {k.planner for _, k in sel.pairs} == with_corners
    assert all(c.corners and c.collision == "gppc" for c, _ in sel.pairs)
    monkeypatch.setattr(bcaco.PLANNERS["aco"], "corners", False)  # every planner has corner mode today
    assert {k.planner for _, k in select([str(scen)], vertices="corners").pairs} == with_corners - {"aco"}
    with pytest.raises(InputError, match="planner aco has no case to run"):
        select([str(scen)], vertices="corners", planners=[Config.make("aco"), Config.make("exact")])
    lit = select(["literature:g20_classic"], vertices="corners", planners=[Config.make("exact")])
    ((case, _),) = lit.pairs
    assert case.collision == "touch" and case.start_point == Point(0.5, 0.5)


def test_anyangle_suite_is_what_it_says():
    folder = shared_data("movingai", "anyangle")
    suite = get_suite("anyangle")
    assert suite.version == "1" and suite.runs == 1
    assert [k.label for k in suite.configs] == ["exact", "theta-star", "astar", "bc-aco"]
    assert len(suite.cases) == 800 and len(suite.pairs()) == 3200
    assert {c.collision for c in suite.cases} == {"gppc"} and all(c.corners for c in suite.cases)
    with open(folder / "results" / "anya_AR0500SR_result.csv", newline="") as f:
        anya = list(csv.DictReader(f, delimiter=";"))
    ar = [c for c in suite.cases if c.name.startswith("AR0500SR#")]
    assert len(ar) == 200
    for k in (0, 117, 199):  # rows in scen order, the reference is ANYA's length
        c = ar[k]
        assert c.name == f"AR0500SR#{k}" and c.reference is not None and c.reference.method == "ANYA"
        assert c.reference.length == float(anya[k]["length"])
        assert c.reference.time_s == pytest.approx(1e-6 * float(anya[k]["runt_micro"]))
        assert [p.method for p in c.published] == ["ANYA", "Polyanya"]
        assert f"({c.start.x:g},{c.start.y:g})" == anya[k]["start"]
    for c in ar[:2]:  # exact in corner mode is the any-angle optimum
        r = bcaco.plan(c.grid, c.start, c.goal, planner="exact", collision="gppc", vertices="corners")
        assert r.length == pytest.approx(c.reference.length, rel=1e-9)


def test_anyangle_suite_without_its_data_says_which_folder(tmp_path, monkeypatch):
    (tmp_path / "mapf").mkdir()  # a MovingAI folder without the any-angle maps
    monkeypatch.setenv("BCACO_MOVINGAI", str(tmp_path))
    with pytest.raises(InputError, match="anyangle suite: .*anyangle/scen not found"):
        get_suite("anyangle")


def test_the_paper_suite_has_corner_mode_problems_with_the_papers_figures():
    suite = get_suite("paper")
    corner = [c for c in suite.cases if c.corners]
    assert [c.name for c in corner] == ["g20_classic", "g30_pso"]
    assert {c.collision for c in corner} == {"touch"}
    assert corner[0].start_point == Point(0.5, 0.5) and corner[0].goal_point == Point(19.5, 19.5)
    figures = {c.name: {p.method: p.length for p in c.published} for c in corner}
    assert figures["g20_classic"] == {"paper BC-ACO": 30.9300, "paper TDI-MSACO": 31.2163}
    assert figures["g30_pso"] == {"paper BC-ACO": 47.2496, "paper TDI-MSACO": 47.6054}
    assert all(c.reference is None for c in corner)  # scored against exact in corner mode
    pairs = [(c.name, k.label) for c, k in suite.pairs() if c.corners]
    planners = (
        "aco", "iaco", "tdi-msaco", "tdi-msaco step=2", "tdi-msaco weight=sum", "tdi-msaco update=ant",
        "tdi-msaco tabu=off", "bc-aco", "bc-aco boost=index", "astar", "theta-star", "exact",
    )  # fmt: skip
    assert pairs == [(n, k) for n in ("g20_classic", "g30_pso") for k in planners]  # the whole comparison


# -- a small corner-mode bench and its report ----------------------------------------------------------


def _grid() -> GridMap:
    return GridMap(np.array([[c == "@" for c in row] for row in TINY]), name="tiny")


def _corner_selection(tmp_path) -> Selection:
    grid = _grid()
    exact = bcaco.plan(grid, Point(0, 0), Point(6, 5), planner="exact", collision="gppc", vertices="corners")
    published = (
        Published("ANYA", exact.length, 0.002, reference=True),
        Published("Polyanya", exact.length * 1.01, 0.0001),
    )
    scen = scen_source(tmp_path / "tiny.map.scen", 0, 1)
    g20 = corner_case(literature_case("g20_classic", "touch"))
    cases = (
        Case("tiny#0", grid, Point(0, 0), Point(6, 5), "gppc", scen, vertices="corners", published=published),
        Case("tiny-touch", grid, Point(0, 0), Point(6, 5), "touch", "synthetic", vertices="corners"),
        replace(g20, published=(Published("paper BC-ACO", 30.93),)),
    )
    configs = [Config.make(p).with_overrides({"iterations": 5}) for p in ("exact", "theta-star", "bc-aco")]
    return Selection(tuple((c, k) for c in cases for k in configs), (("corners", "test"),))


@pytest.fixture(scope="module")
def corner_db(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("corners")
    db = tmp / "corners.sqlite"
    summary = runner.run_bench(_corner_selection(tmp), db, runs=2, progress=False)
    assert summary.new == 3 * 3 * 2
    return db


def test_a_corner_mode_bench_stores_points_and_the_problem_as_points(corner_db):
    grid = _grid()
    with Store(corner_db, readonly=True) as st:
        maps = {m["name"]: m for m in st.maps()}
        runs = st.runs()
        published = st.published()
    m = maps["tiny#0"]
    assert (m["vertices"], m["rule"], m["start_x"], m["start_y"], m["goal_x"], m["goal_y"]) == (
        "corners", "gppc", 0.0, 0.0, 6.0, 5.0,
    )  # fmt: skip
    assert (m["start_row"], m["start_col"]) == (0, 0) and m["optimum"] is None
    assert maps["g20_classic"]["start_x"] == 0.5 and maps["g20_classic"]["exact_length"] == pytest.approx(
        28.5173, abs=1e-4
    )
    assert [p["method"] for p in published[m["id"]]] == ["ANYA", "Polyanya"]
    assert published[m["id"]][0]["reference"] and not published[m["id"]][1]["reference"]
    assert len(runs) == 18 and all(r["status"] == "ok" and r["path"] == [] for r in runs)
    by_id = {mm["id"]: mm for mm in maps.values()}
    for r in runs:
        mm = by_id[r["map_id"]]
        pts = r["points"]
        assert pts[0] == (mm["start_x"], mm["start_y"]) and pts[-1] == (mm["goal_x"], mm["goal_y"])
        occ = (grid if mm["name"] != "g20_classic" else bcaco.maps.literature("g20_classic")).occupancy
        assert bcaco.validate_points(occ, pts, mm["rule"]) is None
        assert r["nodes"] == len(pts)


def test_the_report_of_a_corner_bench(corner_db, tmp_path):
    with Store(corner_db, readonly=True) as st:
        data = load(st)
    exact = [r for r in data.rows if r.planner == "exact"]
    assert len(exact) == 3 and all(r.ratio_best == 1.0 and r.vertices == "corners" for r in exact)
    scored = {r.map_name: r.reference_kind for r in data.rows if r.planner == "exact"}
    assert scored == {"tiny#0": "ANYA (published)", "tiny-touch": "exact", "g20_classic": "exact"}
    (group,) = published_groups(data)
    assert group.reference == "ANYA" and group.methods == ["ANYA", "Polyanya"] and group.queries == 1
    got = {c.label: c for c in group.configs}
    assert got["exact"].equal == {"ANYA": 1, "Polyanya": 0} and got["exact"].ratio_max == 1.0
    assert all(c.valid == c.checked == 2 for c in group.configs)
    assert group.published_median_s == {"ANYA": 0.002, "Polyanya": 0.0001}
    (paper,) = paper_comparisons(data)
    assert paper.map["name"] == "g20_classic" and [f["length"] for f in paper.figures] == [30.93]
    out = write_report(corner_db, tmp_path / "report")
    table = out["table"].read_text(encoding="utf-8")
    assert "tiny#0 6×5 (corners)" in table and "vertices=corners, start (0, 0) → goal (6, 5)" in table
    line = next(ln for ln in table.splitlines() if ln.startswith("|  | exact |") or "| exact |" in ln)
    assert "| 1.0000 | 1.0000 |" in line  # exact: ratio 1 to itself
    assert "## Scenarios against a published reference (any-angle optima)" in table
    assert "ANYA published median (ms; another machine, another language)" in table
    assert "| tiny.map.scen (ref. ANYA) | exact | 1 | 1/1 | 2/2 | 1.000000 | 1.000000 |" in table
    assert "## Corner mode beside the paper's figures (Table II)" in table
    assert "| BC-ACO | — | 30.9300 | — | 1.0846 | the paper, Table II |" in table
    html = out["index"].read_text(encoding="utf-8")
    assert 'id="table-published"' in html and 'id="table-paper-corners"' in html
    assert not out["animations"]  # the walk animation is centre mode's


# -- the schema migration -----------------------------------------------------------------------------


def test_a_version_2_database_is_read_as_is_and_migrated_to_corner_mode(tmp_path):
    db = tmp_path / "v2.sqlite"
    con = sqlite3.connect(db)
    con.executescript(SCHEMA_V2)
    con.execute("INSERT INTO meta VALUES ('schema_version', '2')")
    cost = np.array([[0.0, 0.5, 0.25, 0.0]]).tobytes()
    con.execute(
        "INSERT INTO maps (name, hash, height, width, obstacles, rule, start_row, start_col, goal_row, "
        "goal_col, source, exact_length, optimum, occupancy, cost_weight, exact_cost, cost) VALUES "
        "('m','h',1,4,0,'strict',0,0,0,3,'',3.0,NULL,'0000',2.0,4.5,?)",
        (cost,),
    )
    con.execute("INSERT INTO plannerConfigs (planner, label, params) VALUES ('astar', 'astar', '{}')")
    con.execute(
        "INSERT INTO runs (map_id, config_id, seed, status, length, cost, nodes, iterations, "
        "stable_iteration, time_s, time_to_stable_s, path, stats) VALUES (1, 1, 0, 'ok', 3.0, 4.5, 2, 1, 1, "
        "0.1, 0.1, '[[0,0],[0,3]]', '{}')"
    )
    con.commit()
    con.close()
    expect = (0, 0.5, 0.5, 3.5, 0.5, "centres", 2.0, 4.5)
    with Store(db, readonly=True) as st:  # a report reads it without changing it
        (m,) = st.maps()
        (r,) = st.runs()
        assert st.published() == {} and r["points"] is None
        assert st.grid(m).cost.tolist() == [[0.0, 0.5, 0.25, 0.0]]
        keys = ("start_row", "start_x", "start_y", "goal_x", "goal_y", "vertices", "cost_weight")
        assert tuple(m[k] for k in (*keys, "exact_cost")) == expect
        data = load(st)
        assert data.grid(m).shape == (1, 4) and data.rows[0].ratio_best == 1.0  # cost 4.5 / exact cost 4.5
    with Store(db) as st:  # a bench migrates it
        version = st.con.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()[0]
        (m,) = st.maps()
        (r,) = st.runs()
        cols = {row[1] for row in st.con.execute("PRAGMA table_info(maps)")}
        grids = st.con.execute("SELECT hash, occupancy FROM grids").fetchall()
        assert st.grid(m).cost.tolist() == [[0.0, 0.5, 0.25, 0.0]]
    assert version == str(SCHEMA_VERSION) == "3"
    assert "occupancy" not in cols and {"vertices", "start_x", "goal_y"} <= cols
    assert [tuple(g) for g in grids] == [("h", "0000")]
    assert tuple(m[k] for k in (*keys, "exact_cost")) == expect
    assert (m["id"], r["map_id"], r["cost"]) == (1, 1, 4.5)
    assert r["points"] is None and r["path"] == [(0, 0), (0, 3)]
    sel = Selection(((Case("tiny", _grid(), Point(0, 0), Point(6, 5), "gppc", vertices="corners"),
                      Config.make("exact")),), ())  # fmt: skip
    assert runner.run_bench(sel, db, runs=1, progress=False).new == 1  # and takes corner-mode runs
    with Store(db, readonly=True) as st:
        assert [mm["vertices"] for mm in st.maps()] == ["centres", "corners"]


# -- the command line -----------------------------------------------------------------------------------


def test_bench_scen_in_corner_mode_end_to_end(capsys, tmp_path, monkeypatch):
    scen = _tiny_scen(tmp_path)
    db = tmp_path / "c.sqlite"
    code, out, err = run_cli(
        capsys, "bench", scen, "--vertices", "corners", "--runs", "1", "--planners", "exact,theta-star",
        "--db", db, "--quiet",
    )  # fmt: skip
    assert code == 0, err
    assert "6 new runs" in out
    with Store(db, readonly=True) as st:
        maps = st.maps()
        runs = st.runs()
    assert {m["vertices"] for m in maps} == {"corners"} and {m["rule"] for m in maps} == {"gppc"}
    assert sorted((m["start_x"], m["start_y"], m["goal_x"], m["goal_y"]) for m in maps) == [
        (0.0, 0.0, 5.0, 4.0), (0.0, 4.0, 5.0, 0.0), (1.0, 1.0, 5.0, 3.0),
    ]  # fmt: skip
    assert all(r["status"] == "ok" and r["points"] for r in runs)
    code, _, err = run_cli(capsys, "report", db, "--out", tmp_path / "rep")
    assert code == 0, err
    table = (tmp_path / "rep" / "table.md").read_text(encoding="utf-8")
    rows = [ln for ln in table.splitlines() if "6×5 (corners) | exact |" in ln]  # Table II, exact first
    assert len(rows) == 3 and all(ln.endswith("| 1.0000 | 1.0000 |") for ln in rows)
    assert "| tiny.map.scen | exact | 1–1 | 3 | 3/3 | 1.0000 | 1.0000 |" in table  # per bucket
    monkeypatch.setattr(render, "SCENARIO_ROWS", 2)  # more queries than Table II lists one by one
    code, _, err = run_cli(capsys, "report", db, "--out", tmp_path / "rep2")
    monkeypatch.undo()
    assert code == 0, err
    table = (tmp_path / "rep2" / "table.md").read_text(encoding="utf-8")
    assert "6×5 (corners) | exact |" not in table and "| tiny.map.scen | exact | 1–1 | 3 |" in table
    assert "- 3 queries of 1 MovingAI `.scen` file: summarised per file" in table
    assert "(Table II lists them one by one up to 2)" in table
    assert "| " + " | ".join(render.COLUMNS[:3]) not in table  # no Table II left to show
    monkeypatch.setattr(bcaco.PLANNERS["aco"], "corners", False)  # every planner has corner mode today
    code, _, err = run_cli(capsys, "bench", scen, "--vertices", "corners", "--planners", "aco", "--db", db)
    monkeypatch.undo()
    assert_input_error(code, err, "planner aco has no case to run", "vertices=corners")
    code, _, err = run_cli(capsys, "bench", scen, "--collision", "gppc", "--runs", "1", "--db", db)
    assert_input_error(code, err, "collision=gppc applies to vertices=corners only")
