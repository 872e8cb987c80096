"""The benchmark results store: one SQLite file, after OMPL's benchmark database.

Tables (``SCHEMA`` below is the authority)::

    experiments     one row per ``bcaco bench`` invocation: suites, host, CPU, Python and package
                    versions, git commit, executor, start/finish time, command line
    maps            one row per problem: name, hash (GridMap.key), size, collision rule, start, goal,
                    cost weight, source, the exact any-angle optimum (length, and cost) and the known
                    8-neighbour (.scen) optimum, and the occupancy itself (rows of 0/1) and the cell
                    costs (float64 bytes, or NULL), so reports can draw paths without the map files
    plannerConfigs  one row per planner configuration: planner, label, moves, every parameter as JSON
    runs            one row per (map, config, seed) — UNIQUE, so reruns never duplicate — with status,
                    length, cost (issue 16; = length without costs), nodes, iterations, stable
                    iteration, time_s, time to stable, lost ants, memory (the planner's estimate;
                    tracemalloc peak when asked), path JSON, stats JSON
    progress        per run and iteration: best-so-far length and elapsed seconds
    claimers        one row per running bench: token, host, pid, heartbeat (a lease renewed while it runs)
    claims          one row per (map, config, seed) a running bench has claimed and not yet stored

Schema versions: 2 added graded costs (``maps.cost_weight`` in the problem's identity, ``maps.exact_cost``,
``maps.cost``, ``runs.cost``). A version-1 database is migrated in place when a bench opens it for writing
(its maps get cost weight 0 and exact cost = exact length, its runs cost = length); a report reads it as
it is, with those same values.

Non-finite numbers (the length of a run that found no path, a best-so-far before the first complete
walk) are stored as NULL. Writing happens in the main process of a bench only; workers return
:class:`RunRecord`.

Several benches may share one database (on one machine or, on a file system with working locks, several):
the journal is WAL, every write is one ``BEGIN IMMEDIATE`` transaction retried while another process holds
the lock (``busy_timeout`` plus a backoff, :data:`RETRY_S` in all), maps and configs are upserted, and a
bench *claims* runs before it computes them (:meth:`Store.claim`), so concurrent benches share the work. A
claim is taken over when its claimer is gone: a dead pid on this host, or a heartbeat older than
:data:`LEASE_S` (any host). A wrong takeover only costs a repeated computation: ``runs`` stays unique.

Opening a database runs ``PRAGMA quick_check``; a damaged file is refused with an
:class:`~bcaco.errors.InputError` before anything is written. A path naming a directory (or ending in
``/``), or a place where SQLite cannot make or open the file, is an ``InputError`` too. A run row whose
JSON cannot be decoded is skipped by :meth:`Store.runs` with a :class:`DamagedRowWarning` naming it.
"""

from __future__ import annotations

import json
import math
import os
import random
import re
import socket
import sqlite3
import threading
import time
import uuid
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..maps.grid import GridMap
from ..planners.base import get_planner
from ..results import jsonable

SCHEMA_VERSION = 2
#: Older versions this bcaco reads (read-only) or migrates (when writing).
READABLE_VERSIONS = (1, 2)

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
    cost_weight  REAL NOT NULL DEFAULT 0,  -- w: a path costs the integral of 1 + w*cost (0: its length)
    exact_cost   REAL,        -- the cost of "exact"'s path (the cost optimum; = exact_length when w = 0)
    cost         BLOB,        -- the cell costs, float64 row-major (NULL: the map has none)
    UNIQUE (name, hash, rule, start_row, start_col, goal_row, goal_col, cost_weight)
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
    cost              REAL,     -- the path's cost integral (= length when the map's cost_weight is 0)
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
CREATE TABLE IF NOT EXISTS claimers (
    token         TEXT PRIMARY KEY,  -- random, one per bench invocation
    experiment_id INTEGER,
    host          TEXT NOT NULL,
    pid           INTEGER NOT NULL,
    heartbeat     REAL NOT NULL      -- Unix time of the last renewal of the lease
);
CREATE TABLE IF NOT EXISTS claims (
    map_id    INTEGER NOT NULL,
    config_id INTEGER NOT NULL,
    seed      INTEGER NOT NULL,
    token     TEXT NOT NULL,         -- claimers.token
    PRIMARY KEY (map_id, config_id, seed)
);
CREATE INDEX IF NOT EXISTS claims_by_token ON claims (token);
"""

#: Seconds SQLite itself waits for a lock (``busy_timeout``) before a statement reports "locked".
BUSY_TIMEOUT_S = 10.0
#: Seconds a write keeps retrying (with a jittered backoff) while other processes hold the lock.
RETRY_S = 300.0
#: A claim whose claimer has not renewed its heartbeat for this long is taken over (any host).
LEASE_S = 300.0
#: How often a running bench renews its lease.
HEARTBEAT_S = 15.0

_JITTER = random.Random()  # retry backoff only; never touches a planner's results
_sleep = time.sleep  # (tests count the retries)

#: Columns of ``runs`` written from a :class:`RunRecord` (in this order).
RUN_COLUMNS = (
    "seed",
    "status",
    "length",
    "cost",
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
    #: ``(iteration, best_length or None, elapsed_s or None)`` per iteration (the best-so-far objective:
    #: the cost, with costs).
    progress: tuple[tuple[int, float | None, float | None], ...] = ()
    #: The path's cost integral (None: the length, e.g. a record made before costs; no path: None).
    cost: float | None = None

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
            cost=_finite(getattr(result, "cost", result.length)),
        )

    def row(self) -> tuple:
        return (
            self.seed,
            self.status,
            _finite(self.length),
            _finite(self.length if self.cost is None else self.cost),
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


def grid_from_text(text: str, name: str = "", cost: bytes | None = None):
    """Inverse of :func:`occupancy_text`: a :class:`~bcaco.maps.grid.GridMap` (with the cell costs stored
    as float64 bytes, when given)."""
    rows = [line for line in text.split("\n") if line]
    occ = np.array([[ch == "1" for ch in line] for line in rows], dtype=bool)
    costs = None if cost is None else np.frombuffer(cost, dtype="<f8").reshape(occ.shape)
    return GridMap(occ, name=name, cost=costs)


def cost_bytes(grid) -> bytes | None:
    """The grid's cell costs as little-endian float64 bytes, row-major (None without costs)."""
    return None if grid.cost is None else np.ascontiguousarray(grid.cost, dtype="<f8").tobytes()


class DamagedRowWarning(UserWarning):
    """A stored row that cannot be decoded (its JSON is damaged): readers skip it and say which."""


def _decode_path(text: str | None) -> list[tuple[int, int]]:
    cells = json.loads(text or "[]")
    if not isinstance(cells, list) or not all(
        isinstance(c, list) and len(c) == 2 and all(type(v) is int for v in c) for c in cells
    ):
        raise ValueError("path is not a list of [row, col] cells")
    return [(c[0], c[1]) for c in cells]


def _decode_stats(text: str | None) -> dict[str, Any]:
    stats = json.loads(text or "{}")
    if not isinstance(stats, dict):
        raise ValueError("stats is not a JSON object")
    return stats


def _busy(exc: sqlite3.OperationalError) -> bool:
    msg = str(exc).lower()
    return "locked" in msg or "busy" in msg


def _unwritable(exc: sqlite3.OperationalError) -> bool:
    """An error of the place (no file can be made or written there), not of the database's content."""
    msg = str(exc).lower()
    return any(k in msg for k in ("unable to open", "readonly", "read-only", "disk i/o", "permission"))


def _pid_alive(pid: int) -> bool:
    """Whether process ``pid`` of this host still runs (a zombie counts as dead)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # someone else's process: alive
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return True  # no /proc (or it vanished just now): trust kill(0)
    return stat.rpartition(")")[2].split()[:1] != ["Z"]


def _damaged(path: Path, detail: str) -> InputError:
    return InputError(f"database is damaged (integrity check failed): {path}: {' '.join(detail.split())}")


@dataclass(frozen=True)
class Claim:
    """What :meth:`Store.claim` did with some seeds of one (map, config) pair."""

    claimed: tuple[int, ...]  # now ours (including ``taken_over``)
    stored: tuple[int, ...]  # already in ``runs``
    busy: tuple[int, ...]  # claimed by another bench that is still alive
    taken_over: tuple[int, ...]  # were claimed by a bench that is gone


class Store:
    """A results database (created on first use). Use as a context manager; ``readonly`` for reports.

    ``timeout`` is SQLite's busy timeout, ``retry_s`` how long a write keeps retrying in all while other
    processes hold the lock (then :class:`~bcaco.errors.InputError`).
    """

    def __init__(
        self,
        path: str | os.PathLike,
        readonly: bool = False,
        timeout: float = BUSY_TIMEOUT_S,
        retry_s: float = RETRY_S,
    ) -> None:
        text = os.fspath(path)
        self.path = Path(path)
        self.readonly = readonly
        self.timeout = float(timeout)
        self.retry_s = float(retry_s)
        self.closed = False
        if self.path.is_dir() or text.endswith(("/", os.sep)):
            raise InputError(
                f"results database {text} is a directory{'' if self.path.is_dir() else ' name'}, not a "
                f"database file (give a file, e.g. {self.path / 'results.sqlite'})"
            )
        try:
            if readonly:
                if not self.path.is_file():
                    raise InputError(f"results database {self.path} does not exist")
                uri = f"file:{self.path.resolve()}?mode=ro"
                self.con = sqlite3.connect(uri, uri=True, timeout=self.timeout, isolation_level=None)
            else:
                parent = self.path.parent if str(self.path.parent) else Path(".")
                if not parent.is_dir():
                    raise InputError(f"results database {self.path}: directory {parent} does not exist")
                self.con = sqlite3.connect(self.path, timeout=self.timeout, isolation_level=None)
        except sqlite3.OperationalError as exc:  # e.g. a folder where no file can be created (/proc)
            raise self._unopenable(exc) from None
        self.con.row_factory = sqlite3.Row
        try:
            self._quick_check()
            if readonly:
                self._check_schema()
            else:
                self._retry(lambda: self.con.execute("PRAGMA journal_mode=WAL"))
                self.con.execute("PRAGMA synchronous=NORMAL")
                self._transaction(self._create_schema)
        except InputError:
            self.con.close()
            raise
        except sqlite3.DatabaseError as exc:
            self.con.close()
            if isinstance(exc, sqlite3.OperationalError) and _busy(exc):
                raise self._locked(exc) from None
            if isinstance(exc, sqlite3.OperationalError) and _unwritable(exc):
                raise self._unopenable(exc) from None
            raise InputError(f"{self.path}: not a bcaco results database ({exc})") from None

    def _unopenable(self, exc: sqlite3.Error) -> InputError:
        where = "read" if self.readonly else "create or write"
        return InputError(f"results database {self.path}: cannot {where} it there ({exc})")

    def _quick_check(self) -> None:
        """``PRAGMA quick_check`` (reads every page, writes nothing): a damaged file is an InputError."""
        try:
            rows = self._retry(lambda: self.con.execute("PRAGMA quick_check").fetchall())
        except sqlite3.DatabaseError as exc:
            if "not a database" in str(exc) or (isinstance(exc, sqlite3.OperationalError) and _busy(exc)):
                raise  # not SQLite at all / locked: the caller words it
            raise _damaged(self.path, str(exc)) from None
        problems = [str(r[0]) for r in rows if str(r[0]) != "ok"]
        if problems:
            more = f" (and {len(problems) - 1} more problems)" if len(problems) > 1 else ""
            raise _damaged(self.path, problems[0] + more)

    def _stored_version(self) -> int | None:
        """The database's schema version (None: a new database)."""
        try:
            row = self.con.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()
        except sqlite3.OperationalError as exc:
            if _busy(exc) or "no such table" not in str(exc):
                raise
            return None
        return None if row is None else int(row[0])

    def _migrate_v1(self) -> None:
        """Version 1 → 2 (graded costs), in the open transaction: ``runs.cost`` (= length), and ``maps``
        rebuilt with ``cost_weight`` (0) in its UNIQUE key, ``exact_cost`` (= exact_length) and ``cost``."""
        self.con.execute("ALTER TABLE runs ADD COLUMN cost REAL")
        self.con.execute("UPDATE runs SET cost = length")
        maps_sql = re.search(r"CREATE TABLE IF NOT EXISTS maps \((.*?)\n\);", SCHEMA, re.S)
        assert maps_sql is not None
        body = re.sub(r"--[^\n]*", "", maps_sql.group(1))
        self.con.execute(f"CREATE TABLE maps_v2 ({body})")
        old = (
            "id, name, hash, height, width, obstacles, rule, start_row, start_col, goal_row, goal_col, "
            "source, exact_length, optimum, occupancy"
        )
        self.con.execute(
            f"INSERT INTO maps_v2 ({old}, cost_weight, exact_cost, cost) "
            f"SELECT {old}, 0, exact_length, NULL FROM maps"
        )
        self.con.execute("DROP TABLE maps")
        self.con.execute("ALTER TABLE maps_v2 RENAME TO maps")
        self.con.execute("UPDATE meta SET value=? WHERE key='schema_version'", (str(SCHEMA_VERSION),))

    def _create_schema(self) -> None:
        if self._stored_version() == 1:
            self._migrate_v1()
        for statement in re.sub(r"--[^\n]*", "", SCHEMA).split(";"):  # comments hold ";"
            if statement.strip():
                self.con.execute(statement)
        self.con.execute(
            "INSERT OR IGNORE INTO meta (key, value) VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),)
        )
        self._check_schema()

    def _check_schema(self) -> None:
        try:
            row = self.con.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()
        except sqlite3.OperationalError as exc:
            if _busy(exc):
                raise
            row = None
        if row is None:
            raise InputError(f"{self.path}: not a bcaco results database (no schema_version)")
        version = int(row[0])
        if version != SCHEMA_VERSION and not (self.readonly and version in READABLE_VERSIONS):
            raise InputError(f"{self.path}: schema version {row[0]}, this bcaco reads {SCHEMA_VERSION}")

    # -- locking --------------------------------------------------------------------------------------
    def _locked(self, exc: Exception) -> InputError:
        return InputError(
            f"results database {self.path} stayed locked by other processes for more than "
            f"{self.retry_s:g} s ({exc})"
        )

    def _retry(self, fn):
        """``fn()``, retried with a jittered exponential backoff while the database is busy."""
        deadline = time.monotonic() + self.retry_s
        delay = 0.02
        while True:
            try:
                return fn()
            except sqlite3.OperationalError as exc:
                if not _busy(exc):
                    raise
                if time.monotonic() >= deadline:
                    raise self._locked(exc) from None
                _sleep(delay * (0.5 + _JITTER.random()))
                delay = min(2 * delay, 1.0)

    def _transaction(self, fn):
        """``fn()`` inside one ``BEGIN IMMEDIATE … COMMIT`` (rolled back on any error, retried while busy);
        inside an open transaction, just ``fn()``."""
        if self.con.in_transaction:
            return fn()

        def attempt():
            self.con.execute("BEGIN IMMEDIATE")
            try:
                result = fn()
                self.con.execute("COMMIT")
            except BaseException:
                if self.con.in_transaction:
                    self.con.rollback()
                raise
            return result

        return self._retry(attempt)

    # -- context manager ------------------------------------------------------------------------------
    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if not self.closed:
            if self.con.in_transaction:
                self.con.commit()
            self.con.close()
            self.closed = True

    def commit(self) -> None:
        """Commit an open transaction (every write method commits its own; kept for callers)."""
        if self.con.in_transaction:
            self.con.commit()

    # -- writing --------------------------------------------------------------------------------------
    def start_experiment(self, info: Mapping[str, Any]) -> int:
        cols = (
            "name suites started host cpu cpu_count platform python versions git_commit executor "
            "runs_requested command"
        ).split()
        values = [_dumps(info.get(c)) if c in ("suites", "versions") else info.get(c) for c in cols]
        sql = f"INSERT INTO experiments ({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))})"
        return int(self._transaction(lambda: self.con.execute(sql, values).lastrowid))

    def finish_experiment(self, experiment_id: int, finished: str | None, runs_done: int) -> None:
        self._transaction(
            lambda: self.con.execute(
                "UPDATE experiments SET finished = ?, runs_done = ? WHERE id = ?",
                (finished, int(runs_done), int(experiment_id)),
            )
        )

    _MAP_WHERE = (
        "name=? AND hash=? AND rule=? AND start_row=? AND start_col=? AND goal_row=? AND goal_col=? "
        "AND cost_weight=?"
    )

    @staticmethod
    def _map_key(case) -> tuple:
        g = case.grid
        w = float(getattr(case, "cost_weight", 0.0))
        return (case.name, g.key, case.collision, case.start[0], case.start[1], case.goal[0], case.goal[1], w)

    def map_id(self, case, exact_length: float | None = None, exact_cost: float | None = None) -> int:
        """The id of ``case``'s row in ``maps`` (upserted when new; a known exact length (and cost, which
        defaults to it) fills a NULL)."""
        key = self._map_key(case)
        exact = _finite(exact_length)
        exact_c = _finite(exact_cost) if exact_cost is not None else exact
        select = f"SELECT id, exact_length FROM maps WHERE {self._MAP_WHERE}"
        row = self.con.execute(select, key).fetchone()
        if row is not None and (row["exact_length"] is not None or exact is None):
            return int(row["id"])

        def upsert() -> int:
            if row is None:
                g = case.grid
                self.con.execute(
                    "INSERT INTO maps (name, hash, height, width, obstacles, rule, start_row, start_col, "
                    "goal_row, goal_col, cost_weight, source, exact_length, optimum, occupancy, exact_cost, "
                    "cost) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?) ON CONFLICT DO NOTHING",
                    (
                        *key[:2],
                        g.height,
                        g.width,
                        g.obstacle_count,
                        *key[2:],
                        case.source,
                        exact,
                        _finite(case.optimum),
                        occupancy_text(g),
                        exact_c,
                        cost_bytes(g),
                    ),
                )
            map_id = int(self.con.execute(select, key).fetchone()["id"])
            if exact is not None:
                self.con.execute(
                    "UPDATE maps SET exact_length=?, exact_cost=? WHERE id=? AND exact_length IS NULL",
                    (exact, exact_c, map_id),
                )
            return map_id

        return self._transaction(upsert)

    def has_map(self, case) -> bool:
        """Whether ``case`` is stored with its exact length."""
        sql = f"SELECT exact_length FROM maps WHERE {self._MAP_WHERE}"
        row = self.con.execute(sql, self._map_key(case)).fetchone()
        return row is not None and row[0] is not None

    def config_id(self, config) -> int:
        """The id of ``config``'s row in ``plannerConfigs`` (upserted when new)."""
        params = _dumps(config.full_params())
        select = "SELECT id FROM plannerConfigs WHERE planner=? AND params=?"
        row = self.con.execute(select, (config.planner, params)).fetchone()
        if row is not None:
            return int(row["id"])
        cls = get_planner(config.planner)

        def upsert() -> int:
            self.con.execute(
                "INSERT INTO plannerConfigs (planner, label, moves, stochastic, params) VALUES (?,?,?,?,?) "
                "ON CONFLICT DO NOTHING",
                (config.planner, config.label, cls.moves, int(bool(cls.stochastic)), params),
            )
            return int(self.con.execute(select, (config.planner, params)).fetchone()["id"])

        return self._transaction(upsert)

    def done_seeds(self, map_id: int, config_id: int) -> set[int]:
        rows = self.con.execute(
            "SELECT seed FROM runs WHERE map_id=? AND config_id=?", (int(map_id), int(config_id))
        )
        return {int(r[0]) for r in rows}

    def _insert_run(self, experiment_id: int | None, map_id: int, config_id: int, record: RunRecord) -> bool:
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

    def add_run(self, experiment_id: int | None, map_id: int, config_id: int, record: RunRecord) -> bool:
        """Insert one run and its progress; False (nothing written) when that (map, config, seed) exists."""
        return self._transaction(lambda: self._insert_run(experiment_id, map_id, config_id, record))

    def add_runs(
        self,
        experiment_id: int | None,
        map_id: int,
        config_id: int,
        records: Sequence[RunRecord],
        token: str | None = None,
    ) -> int:
        """Insert runs of one (map, config) in one transaction and drop ``token``'s claims on them;
        returns how many were new (the others were stored already, by another bench)."""

        def write() -> int:
            new = sum(self._insert_run(experiment_id, map_id, config_id, rec) for rec in records)
            if token is not None:
                self.con.executemany(
                    "DELETE FROM claims WHERE map_id=? AND config_id=? AND seed=? AND token=?",
                    [(int(map_id), int(config_id), int(rec.seed), token) for rec in records],
                )
            return new

        return self._transaction(write)

    # -- claims ---------------------------------------------------------------------------------------
    def register_claimer(self, experiment_id: int | None = None) -> str:
        """A new claimer (this process) with a fresh lease; returns its token for :meth:`claim`."""
        token = uuid.uuid4().hex
        self._transaction(
            lambda: self.con.execute(
                "INSERT INTO claimers (token, experiment_id, host, pid, heartbeat) VALUES (?,?,?,?,?)",
                (token, experiment_id, socket.gethostname(), os.getpid(), time.time()),
            )
        )
        return token

    def _stale_tokens(self, tokens: Iterable[str]) -> set[str]:
        """Which of ``tokens`` belong to benches that are gone (or whose claimer row is missing)."""
        host, now, stale = socket.gethostname(), time.time(), set()
        for t in set(tokens):
            row = self.con.execute("SELECT host, pid, heartbeat FROM claimers WHERE token=?", (t,)).fetchone()
            if (
                row is None
                or row["heartbeat"] < now - LEASE_S
                or (row["host"] == host and not _pid_alive(int(row["pid"])))
            ):
                stale.add(t)
        return stale

    def claim(self, token: str, map_id: int, config_id: int, seeds: Iterable[int]) -> Claim:
        """Claim the ``seeds`` of (map, config) that are neither stored nor claimed by a live bench.

        One transaction: claims of benches that are gone are taken over, the others left alone.
        """
        seeds = sorted({int(s) for s in seeds})
        key = (int(map_id), int(config_id))

        def work() -> Claim:
            if not seeds:
                return Claim((), (), (), ())
            done = self.done_seeds(*key)
            held = {
                int(r["seed"]): r["token"]
                for r in self.con.execute(
                    "SELECT seed, token FROM claims WHERE map_id=? AND config_id=?", key
                )
            }
            stale = self._stale_tokens(t for s, t in held.items() if s in seeds and t != token)
            claimed, stored, busy, taken = [], [], [], []
            for s in seeds:
                holder = held.get(s)
                if s in done:
                    stored.append(s)
                elif holder is None or holder == token or holder in stale:
                    claimed.append(s)
                    if holder is not None and holder != token:
                        taken.append(s)
                else:
                    busy.append(s)
            self.con.executemany(
                "INSERT INTO claims (map_id, config_id, seed, token) VALUES (?,?,?,?) "
                "ON CONFLICT (map_id, config_id, seed) DO UPDATE SET token=excluded.token",
                [(*key, s, token) for s in claimed],
            )
            return Claim(tuple(claimed), tuple(stored), tuple(busy), tuple(taken))

        return self._transaction(work)

    def release(self, token: str) -> None:
        """Drop ``token``'s claims and claimer row (and claimer rows of gone benches with no claims left)."""

        def work() -> None:
            self.con.execute("DELETE FROM claims WHERE token=?", (token,))
            self.con.execute("DELETE FROM claimers WHERE token=?", (token,))
            idle = [
                r[0]
                for r in self.con.execute(
                    "SELECT token FROM claimers c WHERE NOT EXISTS (SELECT 1 FROM claims WHERE token=c.token)"
                )
            ]
            for t in self._stale_tokens(idle):
                self.con.execute("DELETE FROM claimers WHERE token=?", (t,))

        self._transaction(work)

    def claims(self) -> list[dict]:
        """Every open claim with its claimer's host, pid and heartbeat (a claimer row may be missing)."""
        sql = (
            "SELECT k.map_id, k.config_id, k.seed, k.token, c.host, c.pid, c.heartbeat FROM claims k "
            "LEFT JOIN claimers c ON c.token = k.token ORDER BY k.map_id, k.config_id, k.seed"
        )
        try:
            return [dict(r) for r in self.con.execute(sql)]
        except sqlite3.OperationalError as exc:  # a read-only database from before claims existed
            if "no such table" in str(exc):
                return []
            raise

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
        """Map rows (a version-1 database's with cost weight 0, exact cost = exact length, no costs)."""
        out = []
        for r in self.con.execute("SELECT * FROM maps ORDER BY id"):
            d = dict(r)
            d.setdefault("cost_weight", 0.0)
            d.setdefault("exact_cost", d["exact_length"])
            d.setdefault("cost", None)
            out.append(d)
        return out

    def grid(self, map_row: Mapping[str, Any]):
        return grid_from_text(map_row["occupancy"], map_row["name"], map_row.get("cost"))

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
            d.setdefault("cost", d["length"])  # a version-1 database: no costs
            try:
                d["path"] = _decode_path(d["path"])
                d["stats"] = _decode_stats(d["stats"])
            except (ValueError, TypeError) as exc:  # damaged JSON (a bit flip, a hand edit): skip the row
                warnings.warn(
                    f"{self.path}: run {d['id']} ({self._run_name(d)}) is damaged and was skipped: {exc}",
                    DamagedRowWarning,
                    stacklevel=2,
                )
                continue
            out.append(d)
        return out

    def _run_name(self, run: Mapping[str, Any]) -> str:
        """``map NAME, LABEL, seed S`` of a run row (ids where those rows are missing)."""
        m = self.con.execute("SELECT name FROM maps WHERE id=?", (run["map_id"],)).fetchone()
        c = self.con.execute("SELECT label FROM plannerConfigs WHERE id=?", (run["config_id"],)).fetchone()
        map_name = m[0] if m is not None else f"#{run['map_id']}"
        label = c[0] if c is not None else f"config #{run['config_id']}"
        return f"map {map_name}, {label}, seed {run['seed']}"

    def progress(
        self, run_ids: Iterable[int] | None = None
    ) -> dict[int, list[tuple[int, float | None, float | None]]]:
        """``{run_id: [(iteration, best_length, elapsed_s), ...]}`` (all runs, or those given)."""
        out: dict[int, list] = {}
        rows: Iterable[sqlite3.Row]
        if run_ids is None:
            rows = self.con.execute("SELECT * FROM progress ORDER BY run_id, iteration")
        else:
            ids = [int(i) for i in run_ids]
            if not ids:
                return out
            fetched: list[sqlite3.Row] = []
            for k in range(0, len(ids), 500):
                chunk = ids[k : k + 500]
                fetched += self.con.execute(
                    f"SELECT * FROM progress WHERE run_id IN ({','.join('?' * len(chunk))}) "
                    "ORDER BY run_id, iteration",
                    chunk,
                ).fetchall()
            rows = fetched
        for r in rows:
            out.setdefault(int(r["run_id"]), []).append(
                (int(r["iteration"]), r["best_length"], r["elapsed_s"])
            )
        return out

    def count_runs(self) -> int:
        return int(self.con.execute("SELECT COUNT(*) FROM runs").fetchone()[0])


class Lease:
    """Renews a claimer's heartbeat every ``every`` seconds from a daemon thread, on its own connection.

    Use as a context manager around the computation of the claimed runs. A renewal that finds the
    database busy is simply tried again next time (the lease is many heartbeats long).
    """

    def __init__(self, path: str | os.PathLike, token: str, every: float = HEARTBEAT_S) -> None:
        self.path, self.token, self.every = Path(path), token, float(every)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="bcaco-lease", daemon=True)

    def __enter__(self) -> Lease:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()

    def _run(self) -> None:
        try:
            con = sqlite3.connect(self.path, timeout=BUSY_TIMEOUT_S, isolation_level=None)
        except sqlite3.Error:  # pragma: no cover - the store itself opened it a moment ago
            return
        try:
            while not self._stop.wait(self.every):
                try:
                    con.execute("UPDATE claimers SET heartbeat=? WHERE token=?", (time.time(), self.token))
                except sqlite3.Error:
                    pass
        finally:
            con.close()


def run_rows_for_comparison(path: str | os.PathLike, timing: bool = False) -> list[tuple]:
    """Every run as a plain tuple keyed by (map name, hash, rule, start, goal, planner, params, seed).

    Timing columns (and row ids, experiment ids) are left out unless ``timing``: what must be identical
    between a serial and a parallel bench of the same selection. The map's cost weight and the run's cost
    come last (issue 16).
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
            "(SELECT * FROM progress p WHERE p.run_id = r.id ORDER BY iteration)), m.cost_weight, r.cost "
            "FROM runs r JOIN maps m ON m.id = r.map_id JOIN plannerConfigs c ON c.id = r.config_id "
            "ORDER BY m.name, m.hash, m.cost_weight, c.planner, c.params, r.seed"
        ).fetchall()
    return [tuple(r) for r in rows]
