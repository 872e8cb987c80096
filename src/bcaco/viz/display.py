"""Notebook display: ``_repr_png_`` and ``_repr_html_`` of :class:`~bcaco.maps.GridMap`,
:class:`~bcaco.PlanResult` and :class:`~bcaco.Trajectory`.

A Jupyter cell whose value is a map shows the map; a result (``bcaco.plan(...)``) shows its path on its
map with a short table (planner, status, length, nodes, iterations, time) — in corner mode the polyline of
its real points through the cells' corners; a trajectory shows the smoothed curve over the original path.
The HTML form is the table with the same picture embedded, so a front end that prefers HTML still draws
it.

The classes live in layers below this one (maps, planners, smoothing must not import viz), so
``bcaco/__init__.py`` attaches small ``_repr_*_`` methods to them that import this module when a front end
first asks (``import bcaco`` loads no figure module): at import for GridMap and PlanResult, when it first
loads :mod:`bcaco.smoothing` for Trajectory, and inside IPython by class name for Trajectory too, so a
``Trajectory`` displays however :mod:`bcaco.smoothing` was imported. matplotlib is imported only when a
picture is drawn.
"""

from __future__ import annotations

import base64
import html
import io
import math
from typing import Any

import numpy as np

from ..maps.grid import GridMap
from ..planners.result import PlanResult
from .plotting import new_axes, new_figure, plot_result

#: Size (inches) and resolution of the pictures.
SIZE_IN = 4.8
DPI = 80


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    return buf.getvalue()


def _figsize(shape: tuple[int, int]) -> tuple[float, float]:
    h, w = shape
    if w >= h:
        return SIZE_IN, max(2.0, SIZE_IN * h / w) + 0.5
    return max(2.0, SIZE_IN * w / h), SIZE_IN + 0.5


def grid_png(grid: GridMap) -> bytes:
    """The map as a PNG."""
    ax = new_axes(grid, _figsize(grid.shape), dpi=DPI)
    plot_result(grid, None, ax=ax, title=_grid_title(grid))
    return _png(ax.figure)


def result_png(result: PlanResult) -> bytes:
    """The result's path on its map (the path alone when the map is unknown) as a PNG."""
    grid = getattr(result, "grid", None)
    if grid is None:  # e.g. a result read back from JSON: the path's bounding box on a free map
        start = result.start_point
        pts = np.asarray(result.points or [tuple(start) if start is not None else (0.5, 0.5)], dtype=float)
        size = np.maximum(np.ceil(pts.reshape(-1, 2).max(axis=0)), 1).astype(int)  # (W, H)
        grid = GridMap(np.zeros((int(size[1]), int(size[0])), dtype=bool))
    ax = new_axes(grid, _figsize(grid.shape), dpi=DPI)
    plot_result(grid, result, ax=ax, legend=True)
    return _png(ax.figure)


def trajectory_png(traj: Any) -> bytes:
    """A trajectory over its original path (its points: cell centres or corner mode's; grid units, row 0 at
    the top) as a PNG."""
    pts = np.asarray(traj.points, dtype=float).reshape(-1, 2)
    xy = traj.path_xy if hasattr(traj, "path_xy") else _centres(traj.path)
    both = np.vstack([pts, xy]) if len(xy) else pts
    lo, hi = both.min(axis=0) - 1, both.max(axis=0) + 1
    fig = new_figure(_figsize((int(hi[1] - lo[1]) + 1, int(hi[0] - lo[0]) + 1)), dpi=DPI)
    ax = fig.add_subplot()
    if len(xy):
        ax.plot(xy[:, 0], xy[:, 1], "o--", color="0.5", lw=1.0, ms=3, label="path")
    ax.plot(pts[:, 0], pts[:, 1], color="#1f77b4", lw=2.0, label=traj.label)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(hi[1], lo[1])  # row 0 at the top, as the maps are drawn
    ax.set_aspect("equal")
    ax.set_xlabel("x (column)")
    ax.set_ylabel("y (row)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    free = "collision-free" if traj.collision_free else "NOT collision-free"
    ax.set_title(f"{traj.label}: length {traj.length:.4f}, {free}", fontsize=9)
    return _png(fig)


def _centres(path: Any) -> np.ndarray:
    cells = np.asarray(path, dtype=float).reshape(-1, 2)
    return np.column_stack([cells[:, 1] + 0.5, cells[:, 0] + 0.5])


def _grid_title(grid: GridMap) -> str:
    name = grid.name or "map"
    return f"{name} {grid.size_text}, {int(grid.occupancy.sum())} obstacle cells"


def _table(rows: list[tuple[str, str]], png: bytes, alt: str) -> str:
    cells = "".join(
        f"<tr><th style='text-align:left'>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>"
        for k, v in rows
    )
    img = base64.b64encode(png).decode("ascii")
    return (
        "<div style='display:flex;gap:1em;align-items:flex-start'>"
        f"<table>{cells}</table><img alt='{html.escape(alt)}' src='data:image/png;base64,{img}'></div>"
    )


def _num(x: float | None, digits: int = 4) -> str:
    return "—" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def grid_html(grid: GridMap) -> str:
    rows = [
        ("map", grid.name or "—"),
        ("size", f"{grid.height} rows × {grid.width} columns"),
        ("obstacles", f"{int(grid.occupancy.sum())} of {grid.height * grid.width} cells"),
        ("resolution", "—" if grid.resolution is None else f"{grid.resolution:g} m/cell"),
    ]
    return _table(rows, grid_png(grid), _grid_title(grid))


def result_html(result: PlanResult) -> str:
    length = _num(result.length)
    if result.length_m is not None:
        length += f" ({result.length_m:.3f} m)"
    rows = [
        ("planner", result.planner + ("" if result.seed is None else f" (seed {result.seed})")),
        ("status", str(result.status)),
        ("length", length),
        ("nodes", str(result.nodes)),
        ("iterations", f"{result.iterations} (stable at {result.stable_iteration})"),
        ("time", f"{result.time_s * 1000:.2f} ms"),
    ]
    if result.stats.get("stopped"):
        rows.append(("stopped", str(result.stats["stopped"])))
    if result.message:
        rows.append(("message", result.message))
    return _table(rows, result_png(result), f"{result.planner} path")


def trajectory_html(traj: Any) -> str:
    rows = [
        ("method", traj.label),
        ("length", f"{_num(traj.length)} (path {_num(traj.path_length)})"),
        ("max curvature", f"{traj.max_curvature:.4g}"),
        ("max deviation", _num(traj.max_deviation)),
        ("collision-free", "yes" if traj.collision_free else "NO"),
    ]
    return _table(rows, trajectory_png(traj), traj.label)
