"""JSON form of a :class:`~bcaco.planners.result.PlanResult` and of a smoothed
:class:`~bcaco.smoothing.Trajectory` (SPEC §5), shared by the CLI and benchmarks.

:func:`result_to_dict` returns exactly the SPEC §5 keys, in this order::

    planner, status, collision, vertices, start, goal, start_point, goal_point, path, points, length,
    length_m, cost, nodes, iterations, stable_iteration, history, time_s, time_to_stable_s, seed, params,
    smoothed

(``vertices``: ``"centres"`` or ``"corners"``; ``start``/``goal``: the endpoints' cells ``[r, c]``, or
``null`` for a corner-mode endpoint that is no cell centre; ``start_point``/``goal_point`` and ``points``:
the endpoints and the path as real points ``[x, y]`` — in centre mode the cells' centres, in corner mode
the answer, with ``path`` empty; ``cost``: the path's cost integral ``∫ (1 + w·cost) ds``, equal to
``length`` without costs; ``null`` without a path) plus extra keys the SPEC allows us to add:
``"cost_weight"`` (the ``w`` of ``cost``), ``"message"`` (the planner's one-line note, e.g. why there is
no path), ``"stats"`` (planner-specific counters such as ``expanded`` or ``lost_ants``) and
``"path_world"`` (the path's points ``[x, y]`` in world metres, ROS frame, or ``null`` when the map has
no resolution).
``status`` is the string value (``"ok"``, ``"no_path"`` or ``"failed"``). Non-finite floats (the infinite
length of a run without a path, an infinite best-so-far in ``history`` before the first complete walk)
are written as ``null``: the output is strict JSON (``json.loads`` in any language reads it).
:func:`result_from_dict` inverts it (``null`` lengths become ``inf`` again). :func:`smoothed_to_dict` gives
the ``smoothed`` object of a :class:`~bcaco.smoothing.Trajectory` (or of a mapping with its fields).

This module sits above what it serialises: it reads a Trajectory's attributes and never imports
:mod:`bcaco.smoothing` (which would load numba), and :mod:`bcaco.smoothing` does not import it.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
from collections.abc import Mapping
from enum import Enum
from pathlib import Path
from typing import Any, overload

import numpy as np

from .errors import InputError
from .geometry.points import Point
from .maps.grid import GridMap
from .planners.result import PlanResult, Status

#: The keys of SPEC §5's JSON result, in order.
SCHEMA_KEYS: tuple[str, ...] = (
    "planner",
    "status",
    "collision",
    "vertices",
    "start",
    "goal",
    "start_point",
    "goal_point",
    "path",
    "points",
    "length",
    "length_m",
    "cost",
    "nodes",
    "iterations",
    "stable_iteration",
    "history",
    "time_s",
    "time_to_stable_s",
    "seed",
    "params",
    "smoothed",
)
#: Keys added beyond the SPEC schema.
EXTRA_KEYS: tuple[str, ...] = ("cost_weight", "message", "stats", "path_world")
#: The keys of the ``smoothed`` object (SPEC §5).
SMOOTHED_KEYS: tuple[str, ...] = (
    "method",
    "points",
    "length",
    "max_curvature",
    "max_deviation",
    "collision_free",
)


def jsonable(value: Any) -> Any:
    """``value`` as plain JSON data: numpy scalars/arrays unwrapped, tuples as lists, enums as their value,
    non-finite floats as ``None``, dataclasses as dicts, anything else unknown as ``str``."""
    if isinstance(value, Enum):
        return jsonable(value.value)
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, set, frozenset)):
        return [jsonable(v) for v in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return jsonable(dataclasses.asdict(value))
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return str(value)


def _cell(cell) -> list[int] | None:
    return None if cell is None else [int(cell[0]), int(cell[1])]


@overload
def smoothed_to_dict(smoothed: None) -> None: ...
@overload
def smoothed_to_dict(smoothed: object) -> dict: ...
def smoothed_to_dict(smoothed: Any) -> dict | None:
    """SPEC §5's ``smoothed`` object (JSON-ready; non-finite numbers become ``None``) of a
    :class:`~bcaco.smoothing.Trajectory`, a mapping or another object with those fields (None: None)."""
    if smoothed is None:
        return None
    if isinstance(smoothed, Mapping):
        get = smoothed.get
    else:

        def get(key, default=None):
            return getattr(smoothed, key, default)

    points = get("points")
    out = {
        "method": get("method"),
        "points": [] if points is None else np.asarray(points, dtype=float).reshape(-1, 2).tolist(),
        "length": get("length"),
        "max_curvature": get("max_curvature"),
        "max_deviation": get("max_deviation"),
        "collision_free": get("collision_free"),
    }
    if out["collision_free"] is not None:
        out["collision_free"] = bool(out["collision_free"])
    return jsonable(out)


def result_to_dict(result: PlanResult, map: GridMap | None = None, smoothed: Any = None) -> dict:
    """The SPEC §5 JSON object of ``result`` (plus ``message`` and ``stats``), ready for ``json.dumps``.

    ``map`` supplies the resolution for ``length_m`` when the result does not carry it already;
    ``smoothed`` is ``None`` or a smoothing result (mapping or object with the SPEC's fields).
    """
    length_m = result.length_m
    if length_m is None and map is not None and map.resolution is not None:
        length_m = result.length * map.resolution
    corners = result.vertices == "corners"
    start, goal = result.start, result.goal
    if not corners:
        start = start if start is not None else (result.path[0] if result.path else None)
        goal = goal if goal is not None else (result.path[-1] if result.path else None)
    start_point = result.start_point if corners else (None if start is None else GridMap.cell_center(start))
    goal_point = result.goal_point if corners else (None if goal is None else GridMap.cell_center(goal))
    d = {
        "planner": result.planner,
        "status": Status(result.status).value,
        "collision": result.collision,
        "vertices": result.vertices,
        "start": _cell(start),
        "goal": _cell(goal),
        "start_point": None if start_point is None else [float(start_point[0]), float(start_point[1])],
        "goal_point": None if goal_point is None else [float(goal_point[0]), float(goal_point[1])],
        "path": [_cell(c) for c in result.path],
        "points": [[float(x), float(y)] for x, y in result.points],
        "length": result.length,
        "length_m": length_m,
        "cost": result.cost,
        "nodes": result.nodes,
        "iterations": result.iterations,
        "stable_iteration": result.stable_iteration,
        "history": list(result.history),
        "time_s": result.time_s,
        "time_to_stable_s": result.time_to_stable_s,
        "seed": result.seed,
        "params": dict(result.params),
        "smoothed": smoothed_to_dict(smoothed),
        "cost_weight": result.cost_weight,
        "message": result.message,
        "stats": dict(result.stats),
        "path_world": _path_world(result, map),
    }
    return jsonable(d)


def _path_world(result: PlanResult, map: GridMap | None) -> list | None:
    """The path's points (cell centres, or corner mode's real points) in world metres (``map`` needs a
    resolution), else None."""
    if map is None or map.resolution is None:
        return None
    if not result.points:
        return []
    return map.points_to_world(result.points_array()).tolist()


def _float(value: Any, default: float = math.inf) -> float:
    return default if value is None else float(value)


def result_from_dict(d: Mapping[str, Any]) -> PlanResult:
    """Rebuild a :class:`PlanResult` from :func:`result_to_dict`'s output (``null`` floats become ``inf``)."""
    optional = ("smoothed", "cost", "vertices", "start_point", "goal_point", "points")
    missing = [k for k in SCHEMA_KEYS if k not in d and k not in optional]
    if missing:
        raise InputError(f"result JSON is missing keys: {', '.join(missing)}")
    try:
        status = Status(d["status"])
    except ValueError:
        valid = ", ".join(s.value for s in Status)
        raise InputError(f"result JSON: unknown status {d['status']!r}; valid: {valid}") from None

    def cell(v):
        return None if v is None else (int(v[0]), int(v[1]))

    vertices = str(d.get("vertices") or "centres")
    corner: dict[str, Any] = {}
    if vertices == "corners":
        pts = tuple((float(x), float(y)) for x, y in d.get("points") or ())
        ends = [None if d.get(k) is None else Point(*d[k]) for k in ("start_point", "goal_point")]
        corner = dict(vertices=vertices, corner_points=pts, endpoints=(ends[0], ends[1]))
    return PlanResult(
        status=status,
        path=tuple(cell(c) for c in d["path"]),
        length=_float(d["length"]),
        nodes=int(d["nodes"]),
        iterations=int(d["iterations"]),
        stable_iteration=int(d["stable_iteration"]),
        history=tuple(_float(h) for h in d["history"]),
        time_s=_float(d["time_s"]),
        time_to_stable_s=_float(d["time_to_stable_s"]),
        seed=None if d["seed"] is None else int(d["seed"]),
        params=dict(d["params"] or {}),
        planner=str(d["planner"]),
        collision=str(d["collision"]),
        start=cell(d["start"]),
        goal=cell(d["goal"]),
        length_m=None if d["length_m"] is None else float(d["length_m"]),
        cost=_float(d["cost"]) if "cost" in d else math.nan,  # NaN: no cost given, the length stands for it
        cost_weight=float(d.get("cost_weight") or 0.0),
        message=str(d.get("message") or ""),
        stats=dict(d.get("stats") or {}),
        **corner,
    )


def dumps(data: Any, indent: int | None = 2) -> str:
    """Strict JSON text of ``data`` (non-finite floats as ``null``).

    With ``indent``, an object is written one key per line with each value compact (a path stays one line
    of ``[r, c]`` pairs instead of three lines a cell); ``indent=None`` gives a single line.
    """
    data = jsonable(data)
    if indent is None:
        return json.dumps(data, allow_nan=False, separators=(",", ":"))
    if isinstance(data, dict) and data:
        pad = " " * indent
        body = ",\n".join(f"{pad}{json.dumps(k)}: {json.dumps(v, allow_nan=False)}" for k, v in data.items())
        return "{\n" + body + "\n}"
    return json.dumps(data, indent=indent, allow_nan=False)


def write_json(path_or_dash: str | os.PathLike, data: Any, indent: int | None = 2) -> None:
    """Write ``data`` as JSON to a file, or to stdout when ``path_or_dash`` is ``"-"``.

    A file that cannot be written raises :class:`~bcaco.errors.InputError` naming it.
    """
    text = dumps(data, indent) + "\n"
    if os.fspath(path_or_dash) == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    p = Path(path_or_dash)
    try:
        p.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write JSON file {p}: {exc.strerror or exc}") from None


def read_json(path: str | os.PathLike) -> PlanResult:
    """Read a result written by :func:`write_json`."""
    p = Path(path)
    try:
        d = json.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read JSON file {p}: {exc.strerror or exc}") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{p}, line {exc.lineno}: not valid JSON ({exc.msg})") from None
    if not isinstance(d, Mapping):
        raise InputError(f"{p}: a result must be a JSON object")
    return result_from_dict(d)
