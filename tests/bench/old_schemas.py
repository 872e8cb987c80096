"""The results database's older schemas, verbatim, for the migration tests: version 2 (graded costs) is
the schema bcaco wrote before corner mode; version 1 is version 2 without the cost columns."""

from __future__ import annotations

import re

SCHEMA_V2 = """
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


def schema_v1() -> str:
    """The version-1 schema: version 2 without the columns graded costs added."""
    text = "\n".join(
        line for line in SCHEMA_V2.splitlines() if not re.match(r"\s*(cost_weight|exact_cost|cost)\s", line)
    )
    return text.replace(", goal_col, cost_weight)", ", goal_col)")
