"""The SQLite store: schema, round trip of every stored number, uniqueness of (map, config, seed)."""

from __future__ import annotations

import math
import sqlite3

import pytest

from bcaco import InputError
from bcaco.bench.cases import Case
from bcaco.bench.records import RunRecord, grid_from_text, occupancy_text
from bcaco.bench.store import Store
from bcaco.bench.suites import Config
from bcaco.maps.synthetic import random_map

TABLES = {"experiments", "maps", "plannerConfigs", "runs", "progress"}


def _case():
    g = random_map(9, 0.25, seed=2)
    return Case(g.name, g, (0, 0), (8, 8), "strict", "synthetic", optimum=12.5)


def _record(seed: int, length: float | None = 11.3137, status: str = "ok") -> RunRecord:
    return RunRecord(
        seed=seed,
        status=status,
        length=length,
        nodes=7,
        iterations=3,
        stable_iteration=2,
        time_s=0.0123 + seed,
        time_to_stable_s=0.0061,
        lost_ants=4,
        memory_bytes=123456,
        peak_traced_bytes=None,
        path=((0, 0), (2, 1), (8, 8)),
        stats={"lost_ants": 4, "ants": 30},
        message="",
        progress=((1, None, 0.001), (2, 11.3137, 0.004), (3, 11.3137, 0.0123)),
    )


def test_schema_has_ompl_tables(tmp_path):
    with Store(tmp_path / "r.sqlite") as st:
        names = {r[0] for r in st.con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    assert TABLES <= names


def test_round_trip(tmp_path):
    db = tmp_path / "r.sqlite"
    case = _case()
    cfg = Config.make("bc-aco", {"boost": "index", "iterations": 3})
    with Store(db) as st:
        eid = st.start_experiment({"name": "t", "suites": [["x", "1"]], "host": "h", "versions": {"a": "1"}})
        mid = st.map_id(case, exact_length=11.0)
        cid = st.config_id(cfg)
        assert st.add_run(eid, mid, cid, _record(0))
        assert st.add_run(eid, mid, cid, _record(1, length=math.inf, status="failed"))
    with Store(db, readonly=True) as st:
        (m,) = st.maps()
        assert (m["name"], m["hash"], m["rule"]) == (case.name, case.grid.key, "strict")
        assert (m["start_row"], m["start_col"], m["goal_row"], m["goal_col"]) == (0, 0, 8, 8)
        assert (m["height"], m["width"], m["exact_length"], m["optimum"]) == (9, 9, 11.0, 12.5)
        assert st.grid(m) == case.grid
        (c,) = st.configs()
        assert c["planner"] == "bc-aco" and c["label"] == "bc-aco boost=index iterations=3"
        assert c["params"] == cfg.full_params() and c["moves"] == "any-angle" and c["stochastic"] == 1
        r0, r1 = st.runs()
        want = _record(0)
        keys = "seed status length nodes iterations stable_iteration time_s time_to_stable_s lost_ants"
        for k in (*keys.split(), "memory_bytes", "peak_traced_bytes", "message"):
            assert r0[k] == getattr(want, k), k
        assert r0["path"] == list(want.path) and r0["stats"] == dict(want.stats)
        assert r1["status"] == "failed" and r1["length"] is None  # inf is stored as NULL
        prog = st.progress([r0["id"]])
        assert prog[r0["id"]] == [(1, None, 0.001), (2, 11.3137, 0.004), (3, 11.3137, 0.0123)]
        (e,) = st.experiments()
        assert e["suites"] == [["x", "1"]] and e["versions"] == {"a": "1"} and e["host"] == "h"


def test_unique_map_config_seed(tmp_path):
    db = tmp_path / "r.sqlite"
    case = _case()
    with Store(db) as st:
        mid = st.map_id(case)
        assert st.map_id(case) == mid  # the same problem is one row
        cid = st.config_id(Config.make("aco"))
        assert st.config_id(Config.make("aco", {"rho": 0.3})) == cid  # explicit default = same config
        assert st.config_id(Config.make("aco", {"rho": 0.5})) != cid
        assert st.add_run(None, mid, cid, _record(0))
        assert not st.add_run(None, mid, cid, _record(0, length=99.0))  # ignored, first one kept
        assert st.count_runs() == 1
        assert st.con.execute("SELECT length FROM runs").fetchone()[0] == pytest.approx(11.3137)
        assert st.con.execute("SELECT COUNT(*) FROM progress").fetchone()[0] == 3
        with pytest.raises(sqlite3.IntegrityError):
            st.con.execute(
                "INSERT INTO runs (map_id, config_id, seed, status) VALUES (?, ?, 0, 'ok')", (mid, cid)
            )


def test_occupancy_text_round_trip():
    g = random_map(7, 0.4, seed=5, height=4)
    assert grid_from_text(occupancy_text(g)).occupancy.tolist() == g.occupancy.tolist()


def test_bad_databases(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        Store(tmp_path / "missing.sqlite", readonly=True)
    other = tmp_path / "other.sqlite"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE t (x)")
    con.commit()
    con.close()
    with pytest.raises(InputError, match="not a bcaco results database"):
        Store(other, readonly=True)
    junk = tmp_path / "junk.sqlite"
    junk.write_bytes(b"this is not sqlite at all" * 100)
    with pytest.raises(InputError, match="not a bcaco results database"):
        Store(junk)
    with pytest.raises(InputError, match="directory"):
        Store(tmp_path / "no" / "such" / "dir.sqlite")
