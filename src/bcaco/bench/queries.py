"""The reads of the results store: experiments, maps, planner configs, runs and their progress.

:class:`Queries` holds the read methods of :class:`~bcaco.bench.store.Store` (what the report, the
Planner Arena export and the runner's resume read). Rows come back as dicts; an older database's rows get
the values a migration would give them (cost weight 0, exact cost = exact length, cost = length; vertices
``centres`` with the cells' centres as the endpoints, no points, nothing published). A run row whose JSON
cannot be decoded is skipped by :meth:`Queries.runs` with a
:class:`~bcaco.bench.records.DamagedRowWarning` naming it.
"""

from __future__ import annotations

import json
import sqlite3
import warnings
from collections.abc import Iterable, Mapping
from typing import Any

from .connection import Connection
from .records import DamagedRowWarning, decode_path, decode_points, decode_stats, grid_from_text


def stored_seeds(con: sqlite3.Connection, map_id: int, config_id: int) -> set[int]:
    """The seeds of (map, config) that are in ``runs``."""
    rows = con.execute("SELECT seed FROM runs WHERE map_id=? AND config_id=?", (int(map_id), int(config_id)))
    return {int(r[0]) for r in rows}


class Queries(Connection):
    """The read methods of :class:`~bcaco.bench.store.Store`."""

    def done_seeds(self, map_id: int, config_id: int) -> set[int]:
        """The seeds of (map, config) already stored."""
        return stored_seeds(self.con, map_id, config_id)

    def experiments(self) -> list[dict]:
        out = []
        for r in self.con.execute("SELECT * FROM experiments ORDER BY id"):
            d = dict(r)
            for k in ("suites", "versions"):
                d[k] = json.loads(d[k]) if d[k] else None
            out.append(d)
        return out

    def maps(self) -> list[dict]:
        """Map rows (an older database's with cost weight 0, exact cost = exact length, vertices
        ``centres`` and the cells' centres as the endpoints; a version 1 or 2 row also holds its occupancy,
        which :meth:`grid` reads)."""
        out = []
        for r in self.con.execute("SELECT * FROM maps ORDER BY id"):
            d = dict(r)
            d.setdefault("cost_weight", 0.0)
            d.setdefault("exact_cost", d["exact_length"])
            if "occupancy" in d:  # version 1: no costs
                d.setdefault("cost", None)
            d.setdefault("vertices", "centres")
            for axis, row, col in (("start", "start_row", "start_col"), ("goal", "goal_row", "goal_col")):
                d.setdefault(f"{axis}_x", d[col] + 0.5)
                d.setdefault(f"{axis}_y", d[row] + 0.5)
            out.append(d)
        return out

    def grids(self) -> dict[str, tuple[str, bytes | None]]:
        """``{hash: (occupancy text, cost bytes or None)}`` of every stored grid (an older database's
        from its map rows)."""
        if not self._has_table("grids"):
            cols = "hash, occupancy, " + ("cost" if self._has_column("maps", "cost") else "NULL")
            rows = self.con.execute(f"SELECT {cols} FROM maps ORDER BY id DESC").fetchall()
        else:
            rows = self.con.execute("SELECT hash, occupancy, cost FROM grids").fetchall()
        return {r[0]: (r[1], r[2]) for r in rows}

    def grid(self, map_row: Mapping[str, Any]):
        """The occupancy grid (with its cell costs) of a map row."""
        if "occupancy" in map_row:  # a version 1 or 2 database: the row holds it
            return grid_from_text(map_row["occupancy"], map_row["name"], map_row.get("cost"))
        r = self.con.execute("SELECT occupancy, cost FROM grids WHERE hash=?", (map_row["hash"],)).fetchone()
        if r is None:
            raise ValueError(f"{self.path}: map {map_row['name']}: no grid {map_row['hash']} stored")
        return grid_from_text(r[0], map_row["name"], r[1])

    def published(self) -> dict[int, list[dict]]:
        """``{map id: [{"method", "length", "time_s", "reference"}, ...]}`` (none in an older database)."""
        out: dict[int, list[dict]] = {}
        if not self._has_table("published"):
            return out
        for r in self.con.execute("SELECT * FROM published ORDER BY map_id, reference DESC, method"):
            d = dict(r)
            d["reference"] = bool(d["reference"])
            out.setdefault(int(d.pop("map_id")), []).append(d)
        return out

    def _has_table(self, name: str) -> bool:
        sql = "SELECT 1 FROM sqlite_master WHERE type='table' AND name=?"
        return self.con.execute(sql, (name,)).fetchone() is not None

    def _has_column(self, table: str, column: str) -> bool:
        return any(r[1] == column for r in self.con.execute(f"PRAGMA table_info({table})"))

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
                d["path"] = decode_path(d["path"])
                d["stats"] = decode_stats(d["stats"])
                d["points"] = decode_points(d.get("points"))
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

    def comparison_rows(self, timing: bool = False) -> list[tuple]:
        """Every run as a plain tuple keyed by (map name, hash, rule, start, goal, planner, params, seed).

        Timing columns (and row ids, experiment ids) are left out unless ``timing``: what must be identical
        between a serial and a parallel bench of the same selection. The map's cost weight and the run's
        cost come next to last, the map's node set, its endpoints as points and the run's points last.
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
        rows = self.con.execute(
            "SELECT m.name, m.hash, m.rule, m.start_row, m.start_col, m.goal_row, m.goal_col, "
            "c.planner, c.params, r.seed, "
            + ", ".join(f"r.{c}" for c in cols)
            + ", (SELECT group_concat(iteration || ':' || IFNULL(best_length, 'inf'), ' ') FROM "
            "(SELECT * FROM progress p WHERE p.run_id = r.id ORDER BY iteration)), m.cost_weight, r.cost, "
            "m.vertices, m.start_x, m.start_y, m.goal_x, m.goal_y, r.points "
            "FROM runs r JOIN maps m ON m.id = r.map_id JOIN plannerConfigs c ON c.id = r.config_id "
            "ORDER BY m.name, m.hash, m.cost_weight, m.vertices, m.start_x, m.start_y, m.goal_x, m.goal_y, "
            "c.planner, c.params, r.seed"
        ).fetchall()
        return [tuple(r) for r in rows]
