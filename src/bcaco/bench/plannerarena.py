"""Export a results database in OMPL's benchmark database schema, for Planner Arena.

``bcaco report results.sqlite --plannerarena arena.db`` (:func:`write_plannerarena`) writes the tables
that OMPL's ``ompl_benchmark_statistics.py`` creates from benchmark logs and that Planner Arena
(plannerarena.org, ``plannerarena`` on PyPI) loads:

``experiments(id, name, totaltime, timelimit, memorylimit, runcount, version, hostname, cpuinfo, date,``
``seed, setup)``
    One experiment per problem (map, collision rule, start, goal): ``name`` is the map's title with the
    query, ``totaltime`` the planning seconds of all its runs, ``timelimit`` the runs' time limit in
    seconds (``bcaco bench --time-limit``; ``inf`` when they had none), ``memorylimit`` the default memory
    limit in MB, ``runcount`` the runs per planner config, ``version`` ``"bcaco X.Y.Z"``, ``hostname`` and
    ``cpuinfo`` from the bench that made the first run, ``date`` when it started, ``seed`` the seeds
    (``"0-49"``), ``setup`` the problem in words. No columns beyond these twelve: Planner Arena reads any
    further column as a problem parameter.
``plannerConfigs(id, name, settings)``
    One per planner config: ``name`` the config's label (``bc-aco``, ``bc-aco:boost=index``), ``settings``
    every parameter as ``name = value;`` (OMPL's form).
``enums(name, value, description)``
    The ``status`` values (:data:`STATUS`).
``runs(id, experimentid, plannerid, <attributes>)``
    One per run, attributes with OMPL's declared types (``PRAGMA table_info`` gives them, as OMPL's
    plots read them): ``time REAL`` (planning seconds), ``solved BOOLEAN``, ``solution_length REAL``
    (NULL without a path), ``status ENUM``, ``memory REAL`` (the planner's memory estimate, MB),
    ``iterations INTEGER``, ``simplified_solution_length REAL`` (the path pruned by
    :func:`bcaco.geometry.prune_path`: OMPL's "simplified"), and bcaco's ``nodes INTEGER``,
    ``stable_iteration INTEGER``, ``time_to_stable REAL``, ``seed INTEGER``.
``progress(runid, time, best_cost)``
    The best-so-far length (``best_cost``, NULL before the first path) at the end of every iteration,
    ``time`` seconds into the run (primary key ``(runid, time)`` as OMPL's).

Lengths are in grid units. The export reads the database only; the file is written whole (a temporary
file renamed into place), replacing an existing one.
"""

from __future__ import annotations

import json
import math
import os
import sqlite3
import tempfile
from pathlib import Path

from .._version import __version__
from ..errors import InputError
from ..files import check_output_file
from ..geometry.base import DEFAULT_MEMORY_LIMIT
from ..geometry.paths import path_length
from .records import finite
from .store import Store
from .summary import ReportData, load, map_title

#: The ``status`` enum: (value, description); a run's value is :func:`status_value`.
STATUS = (
    (0, "exact solution"),  # ok: a path, the run ran to its end
    (1, "solution at time limit"),  # ok, stopped by the time limit with its best path so far
    (2, "no solution found"),  # failed: the run found none although one exists
    (3, "timeout"),  # failed, stopped by the time limit before any path
    (4, "infeasible"),  # no_path: start and goal are not connected
    (5, "error"),  # refused (e.g. over the memory limit)
)
#: OMPL's experiment columns, in its order (Planner Arena takes every further column as a parameter).
EXPERIMENT_COLUMNS = (
    "id", "name", "totaltime", "timelimit", "memorylimit", "runcount", "version", "hostname", "cpuinfo",
    "date", "seed", "setup",
)  # fmt: skip
#: The run attributes and their declared types.
RUN_ATTRIBUTES = (
    ("time", "REAL"),
    ("solved", "BOOLEAN"),
    ("solution_length", "REAL"),
    ("status", "ENUM"),
    ("memory", "REAL"),
    ("iterations", "INTEGER"),
    ("simplified_solution_length", "REAL"),
    ("nodes", "INTEGER"),
    ("stable_iteration", "INTEGER"),
    ("time_to_stable", "REAL"),
    ("seed", "INTEGER"),
)

SCHEMA = f"""
PRAGMA foreign_keys = ON;
CREATE TABLE experiments (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512), totaltime REAL,
    timelimit REAL, memorylimit REAL, runcount INTEGER, version VARCHAR(128), hostname VARCHAR(1024),
    cpuinfo TEXT, date DATETIME, seed VARCHAR(24), setup TEXT);
CREATE TABLE plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);
CREATE TABLE enums (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));
CREATE TABLE runs (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,
    {", ".join(f"{name} {kind}" for name, kind in RUN_ATTRIBUTES)},
    FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
    FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
CREATE TABLE progress (runid INTEGER, time REAL, best_cost REAL, PRIMARY KEY (runid, time),
    FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);
"""


def status_value(run: dict) -> int:
    """The :data:`STATUS` value of a stored run."""
    stopped = (run.get("stats") or {}).get("stopped") == "time_limit"
    status = run["status"]
    if status == "ok":
        return 1 if stopped else 0
    if status == "failed":
        return 3 if stopped else 2
    if status == "no_path":
        return 4
    return 5


def settings_text(params: dict) -> str:
    """OMPL's settings form: ``name = value;`` per parameter, sorted."""
    return "".join(
        f"{k} = {json.dumps(v) if not isinstance(v, str) else v};" for k, v in sorted(params.items())
    )


def _seeds(runs: list[dict]) -> str:
    seeds = sorted({int(r["seed"]) for r in runs})
    if not seeds:
        return ""
    return str(seeds[0]) if len(seeds) == 1 else f"{seeds[0]}-{seeds[-1]}"


def write_plannerarena(db: str | os.PathLike, out: str | os.PathLike) -> dict[str, int]:
    """Export the results database ``db`` to the Planner Arena database ``out`` (see the module
    docstring); returns the rows written per table."""
    out = Path(out)
    if out.is_dir():
        raise InputError(f"Planner Arena database {out} is a folder")
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"Planner Arena database {out}: folder {parent} does not exist")
    check_output_file(out, "Planner Arena database", stream=False)  # writable, before the results are read
    with Store(db, readonly=True) as store:
        data = load(store)
    if not data.runs:
        raise InputError(f"{db}: no runs stored; run 'bcaco bench' first")
    fd, tmp = tempfile.mkstemp(prefix=".arena-", suffix=".db", dir=parent)
    os.close(fd)
    try:
        con = sqlite3.connect(tmp)
        try:
            counts = _fill(con, data)
            con.commit()
        finally:
            con.close()
        os.replace(tmp, out)
    except OSError as exc:
        raise InputError(f"cannot write Planner Arena database {out}: {exc.strerror or exc}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return counts


def _fill(con: sqlite3.Connection, data: ReportData) -> dict[str, int]:
    from ..geometry.segment import prune_path  # here: a numba kernel module (`bcaco --help` loads no numba)

    con.executescript(SCHEMA)
    con.executemany("INSERT INTO enums VALUES (?, ?, ?)", [("status", v, d) for v, d in STATUS])
    planner_ids: dict[int, int] = {}
    for c in data.configs:
        cur = con.execute(
            "INSERT INTO plannerConfigs (name, settings) VALUES (?, ?)",
            (c["label"], settings_text(dict(c["params"]))),
        )
        planner_ids[c["id"]] = int(cur.lastrowid or 0)
    first = data.experiments[0] if data.experiments else {}
    counts = {"experiments": 0, "plannerConfigs": len(planner_ids), "runs": 0, "progress": 0}
    for m in data.maps:
        runs = [r for r in data.runs if r["map_id"] == m["id"]]
        if not runs:
            continue
        grid = data.grid(m)
        limits = {float(r["stats"]["time_limit"]) for r in runs if (r.get("stats") or {}).get("time_limit")}
        per_config: dict[int, int] = {}
        for r in runs:
            per_config[r["config_id"]] = per_config.get(r["config_id"], 0) + 1
        setup = (
            f"map {m['name']} {m['height']}x{m['width']} (rows x columns), {m['obstacles']} obstacle cells; "
            f"collision={m['rule']}; start ({m['start_row']},{m['start_col']}); goal ({m['goal_row']},"
            f"{m['goal_col']}); source {m['source'] or 'unknown'}; lengths in grid units"
        )
        if m["exact_length"] is not None:
            setup += f"; exact optimum {m['exact_length']:.6f}"
        cur = con.execute(
            f"INSERT INTO experiments ({', '.join(EXPERIMENT_COLUMNS[1:])}) VALUES ({', '.join('?' * 11)})",
            (
                f"{map_title(m)} ({m['start_row']},{m['start_col']})->({m['goal_row']},{m['goal_col']}) "
                f"{m['rule']}",
                float(sum(r["time_s"] or 0.0 for r in runs)),
                max(limits) if limits else math.inf,
                DEFAULT_MEMORY_LIMIT / 2**20,
                max(per_config.values()),
                f"bcaco {__version__}",
                first.get("host"),
                first.get("cpu"),
                first.get("started"),
                _seeds(runs),
                setup,
            ),
        )
        eid = int(cur.lastrowid or 0)
        counts["experiments"] += 1
        for r in runs:
            path = [tuple(c) for c in r["path"]]
            simplified = None
            if path and r["status"] == "ok":
                simplified = path_length(prune_path(grid.occupancy, path, m["rule"]))
            mem = r["memory_bytes"]
            values = (
                eid, planner_ids[r["config_id"]], r["time_s"], r["status"] == "ok", finite(r["length"]),
                status_value(r), None if mem is None else mem / 2**20, r["iterations"], simplified,
                r["nodes"], r["stable_iteration"], r["time_to_stable_s"], r["seed"],
            )  # fmt: skip
            names = ", ".join(name for name, _ in RUN_ATTRIBUTES)
            marks = ", ".join("?" * len(values))
            cur = con.execute(f"INSERT INTO runs (experimentid, plannerid, {names}) VALUES ({marks})", values)
            rid = int(cur.lastrowid or 0)
            counts["runs"] += 1
            samples = [(rid, t, finite(b)) for _, b, t in data.progress.get(r["id"], ()) if t is not None]
            con.executemany("INSERT OR REPLACE INTO progress VALUES (?, ?, ?)", samples)
            counts["progress"] += len({t for _, t, _ in samples})
    return counts
