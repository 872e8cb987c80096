"""What a results database row holds, and the conversions between planner results, maps and rows.

:class:`RunRecord` is one finished run as a worker sends it back (picklable, no numpy) and as the
``runs`` table keeps it (:data:`RUN_COLUMNS`, :meth:`RunRecord.row`; a corner-mode run's polyline in
``points``); the grids table keeps each occupancy as text (:func:`occupancy_text`, :func:`grid_from_text`)
and the cell costs as float64 bytes (:func:`cost_bytes`). Non-finite numbers are stored as NULL
(:func:`finite`); JSON is written with sorted keys and no NaN (:func:`json_text`) and read back by
:func:`decode_path`, :func:`decode_points` and :func:`decode_stats`, whose errors the readers turn into a
:class:`DamagedRowWarning`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..maps.grid import GridMap
from ..results import jsonable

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
    "points",
)


def finite(x: Any) -> float | None:
    """``x`` as a float, or None when it is None or not finite (what the store writes as NULL)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def json_text(value: Any) -> str:
    """``value`` as compact JSON with sorted keys (numpy values converted; NaN is an error)."""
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
    #: Corner mode: the polyline of real points ``(x, y)`` (the answer; ``path`` is empty). None in centre
    #: mode.
    points: tuple[tuple[float, float], ...] | None = None

    @classmethod
    def from_result(
        cls, result, progress=(), peak_traced_bytes: int | None = None, seed: int | None = None
    ) -> RunRecord:
        """From a :class:`~bcaco.planners.result.PlanResult` (``progress`` from the callback, if any).

        When the planner reported no per-iteration callback, ``progress`` is built from ``history`` with
        unknown elapsed times. ``seed`` overrides the result's (the bench's seed of the run).
        """
        stats = jsonable(dict(result.stats or {}))
        prog = tuple(progress)
        if not prog and result.history:
            prog = tuple((k + 1, finite(h), None) for k, h in enumerate(result.history))
        lost = stats.get("lost_ants")
        mem = stats.get("memory_bytes")
        return cls(
            seed=int(seed if seed is not None else result.seed if result.seed is not None else -1),
            status=str(result.status.value if hasattr(result.status, "value") else result.status),
            length=finite(result.length),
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
            progress=tuple((int(i), finite(b), finite(t)) for i, b, t in prog),
            cost=finite(getattr(result, "cost", result.length)),
            points=(
                tuple((float(x), float(y)) for x, y in result.points)
                if getattr(result, "vertices", "centres") == "corners"
                else None
            ),
        )

    def row(self) -> tuple:
        return (
            self.seed,
            self.status,
            finite(self.length),
            finite(self.length if self.cost is None else self.cost),
            self.nodes,
            self.iterations,
            self.stable_iteration,
            self.time_s,
            self.time_to_stable_s,
            self.lost_ants,
            self.memory_bytes,
            self.peak_traced_bytes,
            json_text([list(c) for c in self.path]),
            json_text(dict(self.stats)),
            self.message,
            None if self.points is None else json_text([list(p) for p in self.points]),
        )


def occupancy_text(grid) -> str:
    """The occupancy as rows of ``0``/``1`` (what the grids table stores)."""
    occ = np.asarray(grid.occupancy, dtype=bool)
    chars = np.where(occ, np.uint8(ord("1")), np.uint8(ord("0")))
    return "\n".join(row.tobytes().decode("ascii") for row in chars)


def grid_from_text(text: str, name: str = "", cost: bytes | None = None):
    """Inverse of :func:`occupancy_text`: a :class:`~bcaco.maps.grid.GridMap` (with the cell costs stored
    as float64 bytes, when given)."""
    rows = [line for line in text.split("\n") if line]
    if len({len(line) for line in rows}) > 1:
        raise ValueError("occupancy rows of different lengths")
    flat = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8)
    occ = (flat == ord("1")).reshape(len(rows), len(rows[0]) if rows else 0)
    costs = None if cost is None else np.frombuffer(cost, dtype="<f8").reshape(occ.shape)
    return GridMap(occ, name=name, cost=costs)


def cost_bytes(grid) -> bytes | None:
    """The grid's cell costs as little-endian float64 bytes, row-major (None without costs)."""
    return None if grid.cost is None else np.ascontiguousarray(grid.cost, dtype="<f8").tobytes()


class DamagedRowWarning(UserWarning):
    """A stored row that cannot be decoded (its JSON is damaged): readers skip it and say which."""


def decode_path(text: str | None) -> list[tuple[int, int]]:
    """A stored ``path`` (JSON ``[[r, c], ...]``) as cells; ValueError when it is not that."""
    cells = json.loads(text or "[]")
    if not isinstance(cells, list) or not all(
        isinstance(c, list) and len(c) == 2 and all(type(v) is int for v in c) for c in cells
    ):
        raise ValueError("path is not a list of [row, col] cells")
    return [(c[0], c[1]) for c in cells]


def decode_points(text: str | None) -> list[tuple[float, float]] | None:
    """A stored ``points`` (JSON ``[[x, y], ...]``, corner mode) as pairs; None for NULL (centre mode);
    ValueError when it is not that."""
    if text is None:
        return None
    pts = json.loads(text)
    if not isinstance(pts, list):
        raise ValueError("points is not a list of [x, y] pairs")
    out = []
    numbers = (int, float)
    for p in pts:  # one plain loop: a corner-mode suite stores about a million points
        if type(p) is not list or len(p) != 2 or type(p[0]) not in numbers or type(p[1]) not in numbers:
            raise ValueError("points is not a list of [x, y] pairs")
        out.append((float(p[0]), float(p[1])))
    return out


def decode_stats(text: str | None) -> dict[str, Any]:
    """A stored ``stats`` (a JSON object); ValueError when it is not one."""
    stats = json.loads(text or "{}")
    if not isinstance(stats, dict):
        raise ValueError("stats is not a JSON object")
    return stats
