"""The benchmark results store: one SQLite file, after OMPL's benchmark database.

Tables (``SCHEMA`` below is the authority)::

    experiments     one row per ``bcaco bench`` invocation: suites, host, CPU, Python and package
                    versions, git commit, executor, start/finish time, command line
    maps            one row per problem: name, hash (GridMap.key), size, collision rule, start, goal,
                    source, the exact any-angle optimum and the known 8-neighbour (.scen) optimum, and
                    the occupancy itself (rows of 0/1), so reports can draw paths without the map files
    plannerConfigs  one row per planner configuration: planner, label, moves, every parameter as JSON
    runs            one row per (map, config, seed) — UNIQUE, so reruns never duplicate — with status,
                    length, nodes, iterations, stable iteration, time_s, time to stable, lost ants,
                    memory (the planner's estimate; tracemalloc peak when asked), path JSON, stats JSON
    progress        per run and iteration: best-so-far length and elapsed seconds

Non-finite numbers (the length of a run that found no path, a best-so-far before the first complete
walk) are stored as NULL. Writing happens in the main process only; workers return :class:`RunRecord`.
"""

from __future__ import annotations

import json
import math
import os
import sqlite3
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..maps.grid import GridMap
from ..planners.base import get_planner
from ..results import jsonable

SCHEMA_VERSION = 1

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (
    key   TEXT PRIMARY KEY,
    value TEXT
);
CREATE TABLE IF NOT EXISTS experiments (
    id             INTEGER PRIMARY KEY,
    name           TEXT,
    suites         TEXT,      -- JSON list of [name, version]
    started        TEXT,      -- ISO 8601, UTC
    finished       TEXT,
    host           TEXT,
    cpu            TEXT,
    cpu_count      INTEGER,
    platform       TEXT,
    python         TEXT,
    versions       TEXT,      -- JSON {package: version}
    git_commit     TEXT,
    executor       TEXT,      -- serial | jobs=N | dask ADDRESS
    runs_requested INTEGER,
    runs_done      INTEGER,
    command        TEXT
);
CREATE TABLE IF NOT EXISTS maps (
    id           INTEGER PRIMARY KEY,
    name         TEXT NOT NULL,
    hash         TEXT NOT NULL,
    height       INTEGER NOT NULL,
    width        INTEGER NOT NULL,
    obstacles    INTEGER NOT NULL,
    rule         TEXT NOT NULL,
    start_row    INTEGER NOT NULL,
    start_col    INTEGER NOT NULL,
    goal_row     INTEGER NOT NULL,
    goal_col     INTEGER NOT NULL,
    source       TEXT,
    exact_length REAL,        -- "exact" (visibility-graph optimum) under rule; NULL if unknown
    optimum      REAL,        -- known 8-neighbour optimum (MovingAI .scen); NULL if none
    occupancy    TEXT NOT NULL,  -- rows of 0/1 separated by newlines
    UNIQUE (name, hash, rule, start_row, start_col, goal_row, goal_col)
);
CREATE TABLE IF NOT EXISTS plannerConfigs (
    id         INTEGER PRIMARY KEY,
    planner    TEXT NOT NULL,
    label      TEXT NOT NULL,
    moves      TEXT,
    stochastic INTEGER,
    params     TEXT NOT NULL,  -- JSON of every parameter, sorted keys
    UNIQUE (planner, params)
);
CREATE TABLE IF NOT EXISTS runs (
    id                INTEGER PRIMARY KEY,
    experiment_id     INTEGER REFERENCES experiments(id),
    map_id            INTEGER NOT NULL REFERENCES maps(id),
    config_id         INTEGER NOT NULL REFERENCES plannerConfigs(id),
    seed              INTEGER NOT NULL,
    status            TEXT NOT NULL,
    length            REAL,
    nodes             INTEGER,
    iterations        INTEGER,
    stable_iteration  INTEGER,
    time_s            REAL,
    time_to_stable_s  REAL,
    lost_ants         INTEGER,
    memory_bytes      INTEGER,  -- the planner's own estimate of its peak data structures (stats)
    peak_traced_bytes INTEGER,  -- tracemalloc peak during the run (only with --trace-memory)
    path              TEXT,     -- JSON [[r, c], ...]
    stats             TEXT,     -- JSON of the planner's counters
    message           TEXT,
    UNIQUE (map_id, config_id, seed)
);
CREATE TABLE IF NOT EXISTS progress (
    run_id      INTEGER NOT NULL REFERENCES runs(id),
    iteration   INTEGER NOT NULL,
    best_length REAL,
    elapsed_s   REAL,
    PRIMARY KEY (run_id, iteration)
);
CREATE INDEX IF NOT EXISTS runs_by_problem ON runs (map_id, config_id);
"""

#: Columns of ``runs`` written from a :class:`RunRecord` (in this order).
RUN_COLUMNS = (
    "seed",
    "status",
    "length",
    "nodes",
    "iterations",
    "stable_iteration",
    "time_s",
    "time_to_stable_s",
    "lost_ants",
    "memory_bytes",
    "peak_traced_bytes",
    "path",
    "stats",
    "message",
)


def _finite(x: Any) -> float | None:
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _dumps(value: Any) -> str:
    return json.dumps(jsonable(value), sort_keys=True, separators=(",", ":"), allow_nan=False)


@dataclass(frozen=True)
class RunRecord:
    """One finished run as the store keeps it (what a worker sends back; picklable, no numpy)."""

    seed: int
    status: str
    length: float | None
    nodes: int
    iterations: int
    stable_iteration: int
    time_s: float
    time_to_stable_s: float
    lost_ants: int | None = None
    memory_bytes: int | None = None
    peak_traced_bytes: int | None = None
    path: tuple[tuple[int, int], ...] = ()
    stats: Mapping[str, Any] = field(default_factory=dict)
    message: str = ""
    #: ``(iteration, best_length or None, elapsed_s or None)`` per iteration.
    progress: tuple[tuple[int, float | None, float | None], ...] = ()

    @classmethod
    def from_result(
        cls, result, progress=(), peak_traced_bytes: int | None = None, seed: int | None = None
    ) -> RunRecord:
        """From a :class:`~bcaco.planners.base.PlanResult` (``progress`` from the callback, if any).

        When the planner reported no per-iteration callback, ``progress`` is built from ``history`` with
        unknown elapsed times. ``seed`` overrides the result's (the bench's seed of the run).
        """
        stats = jsonable(dict(result.stats or {}))
        prog = tuple(progress)
        if not prog and result.history:
            prog = tuple((k + 1, _finite(h), None) for k, h in enumerate(result.history))
        lost = stats.get("lost_ants")
        mem = stats.get("memory_bytes")
        return cls(
            seed=int(seed if seed is not None else result.seed if result.seed is not None else -1),
            status=str(result.status.value if hasattr(result.status, "value") else result.status),
            length=_finite(result.length),
            nodes=int(result.nodes),
            iterations=int(result.iterations),
            stable_iteration=int(result.stable_iteration),
            time_s=float(result.time_s),
            time_to_stable_s=float(result.time_to_stable_s),
            lost_ants=None if lost is None else int(lost),
            memory_bytes=None if mem is None else int(mem),
            peak_traced_bytes=peak_traced_bytes,
            path=tuple((int(r), int(c)) for r, c in result.path),
            stats=stats,
            message=str(result.message or ""),
            progress=tuple((int(i), _finite(b), _finite(t)) for i, b, t in prog),
        )

    def row(self) -> tuple:
        return (
            self.seed,
            self.status,
            _finite(self.length),
            self.nodes,
            self.iterations,
            self.stable_iteration,
            self.time_s,
            self.time_to_stable_s,
            self.lost_ants,
            self.memory_bytes,
            self.peak_traced_bytes,
            _dumps([list(c) for c in self.path]),
            _dumps(dict(self.stats)),
            self.message,
        )


def occupancy_text(grid) -> str:
    """The occupancy as rows of ``0``/``1`` (what the maps table stores)."""
    occ = np.asarray(grid.occupancy, dtype=np.uint8)
    return "\n".join("".join("1" if v else "0" for v in row) for row in occ)


def grid_from_text(text: str, name: str = ""):
    """Inverse of :func:`occupancy_text`: a :class:`~bcaco.maps.grid.GridMap`."""
    rows = [line for line in text.split("\n") if line]
    occ = np.array([[ch == "1" for ch in line] for line in rows], dtype=bool)
    return GridMap(occ, name=name)


class Store:
    """A results database (created on first use). Use as a context manager; ``readonly`` for reports."""

    def __init__(self, path: str | os.PathLike, readonly: bool = False) -> None:
        self.path = Path(path)
        self.readonly = readonly
        if readonly:
            if not self.path.is_file():
                raise InputError(f"results database {self.path} does not exist")
            uri = f"file:{self.path.resolve()}?mode=ro"
            self.con = sqlite3.connect(uri, uri=True)
        else:
            parent = self.path.parent if str(self.path.parent) else Path(".")
            if not parent.is_dir():
                raise InputError(f"results database {self.path}: directory {parent} does not exist")
            if self.path.is_dir():
                raise InputError(f"results database {self.path} is a directory")
            self.con = sqlite3.connect(self.path)
        self.con.row_factory = sqlite3.Row
        try:
            if readonly:
                self._check_schema()
            else:
                self.con.execute("PRAGMA journal_mode=WAL")
                self.con.execute("PRAGMA synchronous=NORMAL")
                self.con.executescript(SCHEMA)
                self.con.execute(
                    "INSERT OR IGNORE INTO meta (key, value) VALUES ('schema_version', ?)",
                    (str(SCHEMA_VERSION),),
                )
                self._check_schema()
                self.con.commit()
        except sqlite3.DatabaseError as exc:
            self.con.close()
            raise InputError(f"{self.path}: not a bcaco results database ({exc})") from None

    def _check_schema(self) -> None:
        try:
            row = self.con.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()
        except sqlite3.OperationalError:
            row = None
        if row is None:
            raise InputError(f"{self.path}: not a bcaco results database (no schema_version)")
        if int(row[0]) != SCHEMA_VERSION:
            raise InputError(f"{self.path}: schema version {row[0]}, this bcaco reads {SCHEMA_VERSION}")

    # -- context manager ------------------------------------------------------------------------------
    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self.con is not None:
            if not self.readonly:
                self.con.commit()
            self.con.close()
            self.con = None

    def commit(self) -> None:
        self.con.commit()

    # -- writing --------------------------------------------------------------------------------------
    def start_experiment(self, info: Mapping[str, Any]) -> int:
        cols = (
            "name suites started host cpu cpu_count platform python versions git_commit executor "
            "runs_requested command"
        ).split()
        values = [_dumps(info.get(c)) if c in ("suites", "versions") else info.get(c) for c in cols]
        cur = self.con.execute(
            f"INSERT INTO experiments ({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))})", values
        )
        self.con.commit()
        return int(cur.lastrowid)

    def finish_experiment(self, experiment_id: int, finished: str | None, runs_done: int) -> None:
        self.con.execute(
            "UPDATE experiments SET finished = ?, runs_done = ? WHERE id = ?",
            (finished, int(runs_done), int(experiment_id)),
        )
        self.con.commit()

    def map_id(self, case, exact_length: float | None = None) -> int:
        """The id of ``case``'s row in ``maps`` (inserted when new; a known exact length fills a NULL)."""
        g = case.grid
        key = (case.name, g.key, case.collision, case.start[0], case.start[1], case.goal[0], case.goal[1])
        where = "name=? AND hash=? AND rule=? AND start_row=? AND start_col=? AND goal_row=? AND goal_col=?"
        row = self.con.execute(f"SELECT id, exact_length FROM maps WHERE {where}", key).fetchone()
        if row is not None:
            if row["exact_length"] is None and _finite(exact_length) is not None:
                self.con.execute(
                    "UPDATE maps SET exact_length=? WHERE id=?", (float(exact_length), row["id"])
                )
            return int(row["id"])
        cur = self.con.execute(
            "INSERT INTO maps (name, hash, height, width, obstacles, rule, start_row, start_col, goal_row, "
            "goal_col, source, exact_length, optimum, occupancy) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
            (
                case.name,
                g.key,
                g.height,
                g.width,
                g.obstacle_count,
                case.collision,
                case.start[0],
                case.start[1],
                case.goal[0],
                case.goal[1],
                case.source,
                _finite(exact_length),
                _finite(case.optimum),
                occupancy_text(g),
            ),
        )
        return int(cur.lastrowid)

    def has_map(self, case) -> bool:
        g = case.grid
        key = (case.name, g.key, case.collision, case.start[0], case.start[1], case.goal[0], case.goal[1])
        where = "name=? AND hash=? AND rule=? AND start_row=? AND start_col=? AND goal_row=? AND goal_col=?"
        row = self.con.execute(f"SELECT exact_length FROM maps WHERE {where}", key).fetchone()
        return row is not None and row[0] is not None

    def config_id(self, config) -> int:
        """The id of ``config``'s row in ``plannerConfigs`` (inserted when new)."""
        params = _dumps(config.full_params())
        row = self.con.execute(
            "SELECT id FROM plannerConfigs WHERE planner=? AND params=?", (config.planner, params)
        ).fetchone()
        if row is not None:
            return int(row["id"])
        cls = get_planner(config.planner)
        cur = self.con.execute(
            "INSERT INTO plannerConfigs (planner, label, moves, stochastic, params) VALUES (?,?,?,?,?)",
            (config.planner, config.label, cls.moves, int(bool(cls.stochastic)), params),
        )
        return int(cur.lastrowid)

    def done_seeds(self, map_id: int, config_id: int) -> set[int]:
        rows = self.con.execute(
            "SELECT seed FROM runs WHERE map_id=? AND config_id=?", (int(map_id), int(config_id))
        )
        return {int(r[0]) for r in rows}

    def add_run(self, experiment_id: int | None, map_id: int, config_id: int, record: RunRecord) -> bool:
        """Insert one run and its progress; False (nothing written) when that (map, config, seed) exists."""
        cols = ("experiment_id", "map_id", "config_id", *RUN_COLUMNS)
        cur = self.con.execute(
            f"INSERT OR IGNORE INTO runs ({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))})",
            (experiment_id, int(map_id), int(config_id), *record.row()),
        )
        if cur.rowcount != 1:
            return False
        run_id = cur.lastrowid
        if record.progress:
            self.con.executemany(
                "INSERT INTO progress (run_id, iteration, best_length, elapsed_s) VALUES (?,?,?,?)",
                [(run_id, i, _finite(b), _finite(t)) for i, b, t in record.progress],
            )
        return True

    # -- reading --------------------------------------------------------------------------------------
    def experiments(self) -> list[dict]:
        out = []
        for r in self.con.execute("SELECT * FROM experiments ORDER BY id"):
            d = dict(r)
            for k in ("suites", "versions"):
                d[k] = json.loads(d[k]) if d[k] else None
            out.append(d)
        return out

    def maps(self) -> list[dict]:
        return [dict(r) for r in self.con.execute("SELECT * FROM maps ORDER BY id")]

    def grid(self, map_row: Mapping[str, Any]):
        return grid_from_text(map_row["occupancy"], map_row["name"])

    def configs(self) -> list[dict]:
        out = []
        for r in self.con.execute("SELECT * FROM plannerConfigs ORDER BY id"):
            d = dict(r)
            d["params"] = json.loads(d["params"])
            out.append(d)
        return out

    def runs(self, map_id: int | None = None, config_id: int | None = None) -> list[dict]:
        """Run rows (``path`` and ``stats`` decoded), ordered by map, config and seed."""
        where, args = [], []
        if map_id is not None:
            where.append("map_id=?")
            args.append(int(map_id))
        if config_id is not None:
            where.append("config_id=?")
            args.append(int(config_id))
        sql = "SELECT * FROM runs" + (f" WHERE {' AND '.join(where)}" if where else "")
        out = []
        for r in self.con.execute(sql + " ORDER BY map_id, config_id, seed", args):
            d = dict(r)
            d["path"] = [tuple(c) for c in json.loads(d["path"] or "[]")]
            d["stats"] = json.loads(d["stats"] or "{}")
            out.append(d)
        return out

    def progress(
        self, run_ids: Iterable[int] | None = None
    ) -> dict[int, list[tuple[int, float | None, float | None]]]:
        """``{run_id: [(iteration, best_length, elapsed_s), ...]}`` (all runs, or those given)."""
        out: dict[int, list] = {}
        if run_ids is None:
            rows = self.con.execute("SELECT * FROM progress ORDER BY run_id, iteration")
        else:
            ids = [int(i) for i in run_ids]
            if not ids:
                return out
            rows = []
            for k in range(0, len(ids), 500):
                chunk = ids[k : k + 500]
                rows += self.con.execute(
                    f"SELECT * FROM progress WHERE run_id IN ({','.join('?' * len(chunk))}) "
                    "ORDER BY run_id, iteration",
                    chunk,
                ).fetchall()
        for r in rows:
            out.setdefault(int(r["run_id"]), []).append(
                (int(r["iteration"]), r["best_length"], r["elapsed_s"])
            )
        return out

    def count_runs(self) -> int:
        return int(self.con.execute("SELECT COUNT(*) FROM runs").fetchone()[0])


def run_rows_for_comparison(path: str | os.PathLike, timing: bool = False) -> list[tuple]:
    """Every run as a plain tuple keyed by (map name, hash, rule, start, goal, planner, params, seed).

    Timing columns (and row ids, experiment ids) are left out unless ``timing``: what must be identical
    between a serial and a parallel bench of the same selection.
    """
    cols = [
        "status",
        "length",
        "nodes",
        "iterations",
        "stable_iteration",
        "lost_ants",
        "memory_bytes",
        "path",
    ]
    if timing:
        cols += ["time_s", "time_to_stable_s"]
    with Store(path, readonly=True) as st:
        rows = st.con.execute(
            "SELECT m.name, m.hash, m.rule, m.start_row, m.start_col, m.goal_row, m.goal_col, "
            "c.planner, c.params, r.seed, "
            + ", ".join(f"r.{c}" for c in cols)
            + ", (SELECT group_concat(iteration || ':' || IFNULL(best_length, 'inf'), ' ') FROM "
            "(SELECT * FROM progress p WHERE p.run_id = r.id ORDER BY iteration)) "
            "FROM runs r JOIN maps m ON m.id = r.map_id JOIN plannerConfigs c ON c.id = r.config_id "
            "ORDER BY m.name, m.hash, c.planner, c.params, r.seed"
        ).fetchall()
    return [tuple(r) for r in rows]


def insert_many(store: Store, experiment_id: int | None, items: Sequence[tuple[int, int, RunRecord]]) -> int:
    """Insert ``(map_id, config_id, record)`` items; returns how many were new."""
    return sum(store.add_run(experiment_id, m, c, rec) for m, c, rec in items)
