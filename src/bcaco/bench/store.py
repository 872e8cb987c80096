"""The benchmark results store: one SQLite file, after OMPL's benchmark database.

Tables (:data:`~bcaco.bench.schema.SCHEMA` is the authority)::

    experiments     one row per ``bcaco bench`` invocation: suites, host, CPU, Python and package
                    versions, git commit, executor, start/finish time, command line
    grids           one row per occupancy grid (hash = GridMap.key): its size, the occupancy itself
                    (rows of 0/1) and the cell costs (float64 bytes, or NULL), so reports can draw
                    paths without the map files; every problem on it shares the row
    maps            one row per problem: name, hash (GridMap.key), size, collision rule, node set
                    (vertices: centres or corners), start and goal (their cells, and as points),
                    cost weight, source, the exact optimum under the rule and node set (length, and
                    cost) and the known 8-neighbour (.scen) optimum
    published       what others published for a problem: per method (ANYA, Polyanya, the paper) its
                    length and time, and which one the report scores the planners against
    plannerConfigs  one row per planner configuration: planner, label, moves, every parameter as JSON
    runs            one row per (map, config, seed) — UNIQUE, so reruns never duplicate — with status,
                    length, cost (= length without costs), nodes, iterations, stable iteration, time_s,
                    time to stable, lost ants, memory (the planner's estimate; tracemalloc peak when
                    asked), path JSON, stats JSON, and a corner-mode run's polyline (points JSON)
    progress        per run and iteration: best-so-far length and elapsed seconds
    claimers        one row per running bench: token, host, pid, heartbeat (a lease renewed while it runs)
    claims          one row per (map, config, seed) a running bench has claimed and not yet stored

:class:`Store` is the one class to open a database with; its parts live by concern:

* this module: opening a file (the checks below) and the writes (experiments, maps, configs, runs);
* :mod:`~bcaco.bench.schema`: the tables, the schema versions and the migration of an older database
  (migrated in place when a bench opens it for writing; a report reads it as it is);
* :mod:`~bcaco.bench.claims`: the claim queue that concurrent benches share, and the :class:`Lease` that
  keeps a bench's claims alive;
* :mod:`~bcaco.bench.queries`: the reads;
* :mod:`~bcaco.bench.records`: :class:`RunRecord` (what a worker returns) and the conversions of values
  to and from rows;
* :mod:`~bcaco.bench.connection`: what they share — the connection, lock retries and transactions.

Non-finite numbers (the length of a run that found no path, a best-so-far before the first complete
walk) are stored as NULL. Writing happens in the main process of a bench only; workers return
:class:`RunRecord`.

Several benches may share one database (on one machine or, on a file system with working locks, several):
the journal is WAL, every write is one ``BEGIN IMMEDIATE`` transaction retried while another process holds
the lock (``busy_timeout`` plus a backoff, :data:`~bcaco.bench.connection.RETRY_S` in all), maps and
configs are upserted, and a bench *claims* runs before it computes them (:meth:`Store.claim`), so
concurrent benches share the work.

Opening a database runs ``PRAGMA quick_check``; a damaged file is refused with an
:class:`~bcaco.errors.InputError` before anything is written. A path naming a directory (or ending in
``/``), or a place where SQLite cannot make or open the file, is an ``InputError`` too. A run row whose
JSON cannot be decoded is skipped by :meth:`Store.runs` with a
:class:`~bcaco.bench.records.DamagedRowWarning` naming it.
"""

from __future__ import annotations

import os
import sqlite3
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..planners.base import get_planner
from .claims import ClaimQueue
from .connection import BUSY_TIMEOUT_S, RETRY_S, is_busy
from .queries import Queries
from .records import RUN_COLUMNS, RunRecord, cost_bytes, finite, json_text, occupancy_text
from .schema import check_schema, create_schema


def _unwritable(exc: sqlite3.OperationalError) -> bool:
    """An error of the place (no file can be made or written there), not of the database's content."""
    msg = str(exc).lower()
    return any(k in msg for k in ("unable to open", "readonly", "read-only", "disk i/o", "permission"))


def _damaged(path: Path, detail: str) -> InputError:
    return InputError(f"database is damaged (integrity check failed): {path}: {' '.join(detail.split())}")


class Store(ClaimQueue, Queries):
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
                check_schema(self.con, self.path, readonly=True)
            else:
                self._retry(lambda: self.con.execute("PRAGMA journal_mode=WAL"))
                self.con.execute("PRAGMA synchronous=NORMAL")
                self._transaction(lambda: create_schema(self.con, self.path))
        except InputError:
            self.con.close()
            raise
        except sqlite3.DatabaseError as exc:
            self.con.close()
            if isinstance(exc, sqlite3.OperationalError) and is_busy(exc):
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
            if "not a database" in str(exc) or (isinstance(exc, sqlite3.OperationalError) and is_busy(exc)):
                raise  # not SQLite at all / locked: the caller words it
            raise _damaged(self.path, str(exc)) from None
        problems = [str(r[0]) for r in rows if str(r[0]) != "ok"]
        if problems:
            more = f" (and {len(problems) - 1} more problems)" if len(problems) > 1 else ""
            raise _damaged(self.path, problems[0] + more)

    # -- writing --------------------------------------------------------------------------------------
    def start_experiment(self, info: Mapping[str, Any]) -> int:
        cols = (
            "name suites started host cpu cpu_count platform python versions git_commit executor "
            "runs_requested command"
        ).split()
        values = [json_text(info.get(c)) if c in ("suites", "versions") else info.get(c) for c in cols]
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
        "AND cost_weight=? AND vertices=? AND start_x=? AND start_y=? AND goal_x=? AND goal_y=?"
    )

    @staticmethod
    def _map_key(case) -> tuple:
        """The problem's identity (the columns of :attr:`_MAP_WHERE`)."""
        g = case.grid
        w = float(getattr(case, "cost_weight", 0.0))
        (sr, sc), (gr, gc) = case.start_cell, case.goal_cell
        s, t = case.start_point, case.goal_point
        return (case.name, g.key, case.collision, sr, sc, gr, gc, w, case.vertices, s.x, s.y, t.x, t.y)

    def map_id(self, case, exact_length: float | None = None, exact_cost: float | None = None) -> int:
        """The id of ``case``'s row in ``maps`` (upserted when new; a known exact length (and cost, which
        defaults to it) fills a NULL)."""
        key = self._map_key(case)
        exact = finite(exact_length)
        exact_c = finite(exact_cost) if exact_cost is not None else exact
        select = f"SELECT id, exact_length FROM maps WHERE {self._MAP_WHERE}"
        row = self.con.execute(select, key).fetchone()
        if row is not None and (row["exact_length"] is not None or exact is None):
            return int(row["id"])

        def upsert() -> int:
            if row is None:
                g = case.grid
                self._add_grid(g)
                self.con.execute(
                    "INSERT INTO maps (name, hash, height, width, obstacles, rule, start_row, start_col, "
                    "goal_row, goal_col, cost_weight, vertices, start_x, start_y, goal_x, goal_y, source, "
                    "exact_length, optimum, exact_cost) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?) "
                    "ON CONFLICT DO NOTHING",
                    (
                        *key[:2],
                        g.height,
                        g.width,
                        g.obstacle_count,
                        *key[2:],
                        case.source,
                        exact,
                        finite(case.optimum),
                        exact_c,
                    ),
                )
            map_id = int(self.con.execute(select, key).fetchone()["id"])
            self.con.executemany(
                "INSERT OR IGNORE INTO published (map_id, method, length, time_s, reference) "
                "VALUES (?,?,?,?,?)",
                [
                    (map_id, p.method, finite(p.length), finite(p.time_s), int(bool(p.reference)))
                    for p in getattr(case, "published", ())
                ],
            )
            if exact is not None:
                self.con.execute(
                    "UPDATE maps SET exact_length=?, exact_cost=? WHERE id=? AND exact_length IS NULL",
                    (exact, exact_c, map_id),
                )
            return map_id

        return self._transaction(upsert)

    def _add_grid(self, grid) -> None:
        """Store ``grid``'s occupancy and costs in ``grids`` unless its hash is there."""
        if self.con.execute("SELECT 1 FROM grids WHERE hash=?", (grid.key,)).fetchone() is None:
            self.con.execute(
                "INSERT OR IGNORE INTO grids (hash, height, width, occupancy, cost) VALUES (?,?,?,?,?)",
                (grid.key, grid.height, grid.width, occupancy_text(grid), cost_bytes(grid)),
            )

    def has_map(self, case) -> bool:
        """Whether ``case`` is stored with its exact length."""
        sql = f"SELECT exact_length FROM maps WHERE {self._MAP_WHERE}"
        row = self.con.execute(sql, self._map_key(case)).fetchone()
        return row is not None and row[0] is not None

    def config_id(self, config) -> int:
        """The id of ``config``'s row in ``plannerConfigs`` (upserted when new)."""
        params = json_text(config.full_params())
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
                [(run_id, i, finite(b), finite(t)) for i, b, t in record.progress],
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


def run_rows_for_comparison(path: str | os.PathLike, timing: bool = False) -> list[tuple]:
    """Every run as a plain tuple keyed by (map name, hash, rule, start, goal, planner, params, seed).

    Timing columns (and row ids, experiment ids) are left out unless ``timing``: what must be identical
    between a serial and a parallel bench of the same selection. The map's cost weight and the run's cost
    come last (:meth:`~bcaco.bench.queries.Queries.comparison_rows`).
    """
    with Store(path, readonly=True) as st:
        return st.comparison_rows(timing)
