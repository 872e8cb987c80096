"""The results database's tables, their versions and the migration between them.

:data:`SCHEMA` is the authority on the tables (the overview is in :mod:`bcaco.bench.store`). Schema
versions:

* 2 added graded costs (``maps.cost_weight`` in the problem's identity, ``maps.exact_cost``, ``maps.cost``,
  ``runs.cost``);
* 3 added corner mode and published results: ``maps.vertices`` and the endpoints as points
  (``maps.start_x`` ... ``goal_y``) in the problem's identity, ``runs.points`` (a corner-mode run's
  polyline), the ``published`` table (lengths and times others published for a problem, e.g. ANYA's
  any-angle optima of the MovingAI queries), and the ``grids`` table, which holds each occupancy (and its
  cell costs) once for all the problems on it, instead of a copy in every ``maps`` row.

An older database is migrated in place when a bench opens it for writing (:func:`migrate`: its maps get
cost weight 0 and exact cost = exact length where they had none, vertices ``centres`` with their cells'
centres as the endpoints, their occupancies move to ``grids``; its runs get cost = length and no points); a
report reads it as it is (:data:`READABLE_VERSIONS`), and the readers fill in those same values.
"""

from __future__ import annotations

import re
import sqlite3
from pathlib import Path

from ..errors import InputError
from .connection import is_busy

SCHEMA_VERSION = 3
#: Older versions this bcaco reads (read-only) or migrates (when writing).
READABLE_VERSIONS = (1, 2, 3)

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
CREATE TABLE IF NOT EXISTS grids (
    hash      TEXT PRIMARY KEY,  -- GridMap.key
    height    INTEGER NOT NULL,
    width     INTEGER NOT NULL,
    occupancy TEXT NOT NULL,     -- rows of 0/1 separated by newlines
    cost      BLOB               -- the cell costs, float64 row-major (NULL: the map has none)
);
CREATE TABLE IF NOT EXISTS maps (
    id           INTEGER PRIMARY KEY,
    name         TEXT NOT NULL,
    hash         TEXT NOT NULL,  -- grids.hash
    height       INTEGER NOT NULL,
    width        INTEGER NOT NULL,
    obstacles    INTEGER NOT NULL,
    rule         TEXT NOT NULL,
    start_row    INTEGER NOT NULL,  -- the cell the start lies in (corner mode: its home cell)
    start_col    INTEGER NOT NULL,
    goal_row     INTEGER NOT NULL,
    goal_col     INTEGER NOT NULL,
    source       TEXT,
    exact_length REAL,        -- "exact" (visibility-graph optimum) under rule and vertices; NULL if unknown
    optimum      REAL,        -- known 8-neighbour optimum (MovingAI .scen, centre mode); NULL if none
    cost_weight  REAL NOT NULL DEFAULT 0,  -- w: a path costs the integral of 1 + w*cost (0: its length)
    exact_cost   REAL,        -- the cost of "exact"'s path (the cost optimum; = exact_length when w = 0)
    vertices     TEXT NOT NULL DEFAULT 'centres',  -- the node set: centres | corners
    start_x      REAL NOT NULL,  -- the start as a point (grid units; centre mode: its cell's centre)
    start_y      REAL NOT NULL,
    goal_x       REAL NOT NULL,
    goal_y       REAL NOT NULL,
    UNIQUE (name, hash, rule, start_row, start_col, goal_row, goal_col, cost_weight, vertices, start_x,
            start_y, goal_x, goal_y)
);
CREATE TABLE IF NOT EXISTS published (
    map_id    INTEGER NOT NULL REFERENCES maps(id),
    method    TEXT NOT NULL,     -- e.g. ANYA, Polyanya
    length    REAL,              -- the published length of the map's query
    time_s    REAL,              -- the published run time (their machine, their language)
    reference INTEGER NOT NULL DEFAULT 0,  -- 1: the length the report scores the planners against
    PRIMARY KEY (map_id, method)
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
    path              TEXT,     -- JSON [[r, c], ...] (corner mode: [])
    stats             TEXT,     -- JSON of the planner's counters
    message           TEXT,
    points            TEXT,     -- corner mode: JSON [[x, y], ...], the polyline; NULL in centre mode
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


def stored_version(con: sqlite3.Connection) -> int | None:
    """The database's schema version (None: a new database)."""
    try:
        row = con.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()
    except sqlite3.OperationalError as exc:
        if is_busy(exc) or "no such table" not in str(exc):
            raise
        return None
    return None if row is None else int(row[0])


def _table_sql(name: str) -> str:
    """The ``CREATE TABLE`` body of table ``name`` in :data:`SCHEMA`, comments removed."""
    m = re.search(rf"CREATE TABLE IF NOT EXISTS {name} \((.*?)\n\);", SCHEMA, re.S)
    assert m is not None, name
    return re.sub(r"--[^\n]*", "", m.group(1))


#: The ``maps`` columns every schema version has.
_MAP_COLUMNS = (
    "id, name, hash, height, width, obstacles, rule, start_row, start_col, goal_row, goal_col, source, "
    "exact_length, optimum"
)


def migrate(con: sqlite3.Connection, version: int) -> None:
    """Version ``version`` (1 or 2) → :data:`SCHEMA_VERSION`, in the open transaction.

    ``runs`` gains ``cost`` (= length; from version 1) and ``points`` (NULL); the occupancies (and costs)
    of ``maps`` move to ``grids``; ``maps`` is rebuilt with the current identity: cost weight 0 and exact
    cost = exact length (from version 1), vertices ``centres`` and the endpoints at their cells' centres.
    """
    if version < 2:
        con.execute("ALTER TABLE runs ADD COLUMN cost REAL")
        con.execute("UPDATE runs SET cost = length")
    con.execute("ALTER TABLE runs ADD COLUMN points TEXT")
    cost = "cost" if version >= 2 else "NULL"
    con.execute(f"CREATE TABLE IF NOT EXISTS grids ({_table_sql('grids')})")
    con.execute(
        f"INSERT OR IGNORE INTO grids (hash, height, width, occupancy, cost) "
        f"SELECT hash, height, width, occupancy, {cost} FROM maps ORDER BY id"
    )
    weight, exact_cost = ("cost_weight", "exact_cost") if version >= 2 else ("0", "exact_length")
    con.execute(f"CREATE TABLE maps_v{SCHEMA_VERSION} ({_table_sql('maps')})")
    con.execute(
        f"INSERT INTO maps_v{SCHEMA_VERSION} ({_MAP_COLUMNS}, cost_weight, exact_cost, vertices, start_x, "
        f"start_y, goal_x, goal_y) SELECT {_MAP_COLUMNS}, {weight}, {exact_cost}, 'centres', "
        "start_col + 0.5, start_row + 0.5, goal_col + 0.5, goal_row + 0.5 FROM maps"
    )
    con.execute("DROP TABLE maps")
    con.execute(f"ALTER TABLE maps_v{SCHEMA_VERSION} RENAME TO maps")
    con.execute("UPDATE meta SET value=? WHERE key='schema_version'", (str(SCHEMA_VERSION),))


def create_schema(con: sqlite3.Connection, path: Path) -> None:
    """Make the tables that are missing (migrating an older database first), in the open transaction;
    then :func:`check_schema` for writing."""
    version = stored_version(con)
    if version is not None and version in READABLE_VERSIONS and version < SCHEMA_VERSION:
        migrate(con, version)
    for statement in re.sub(r"--[^\n]*", "", SCHEMA).split(";"):  # comments hold ";"
        if statement.strip():
            con.execute(statement)
    con.execute(
        "INSERT OR IGNORE INTO meta (key, value) VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),)
    )
    check_schema(con, path, readonly=False)


def check_schema(con: sqlite3.Connection, path: Path, readonly: bool) -> None:
    """An :class:`~bcaco.errors.InputError` unless the database at ``path`` has a schema version this
    bcaco writes (or, ``readonly``, reads)."""
    try:
        row = con.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()
    except sqlite3.OperationalError as exc:
        if is_busy(exc):
            raise
        row = None
    if row is None:
        raise InputError(f"{path}: not a bcaco results database (no schema_version)")
    version = int(row[0])
    if version != SCHEMA_VERSION and not (readonly and version in READABLE_VERSIONS):
        raise InputError(f"{path}: schema version {row[0]}, this bcaco reads {SCHEMA_VERSION}")
