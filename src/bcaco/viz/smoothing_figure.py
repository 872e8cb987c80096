"""A figure like the paper's Fig. 5: the original path, the global B-spline and the LQ-S B-spline.

Left: the whole map with the three curves; right: a close-up of the place where the global B-spline
strays furthest from the path. Colours follow Fig. 5 (black path, light brown global B-spline, light blue
LQ-S). Drawn on a bare :class:`matplotlib.figure.Figure` (Agg), like :mod:`bcaco.viz.plotting`. The numbers
(:func:`~bcaco.smoothing.compare.compare`, the comparison table) are in :mod:`bcaco.smoothing.compare`.

Command line: ``bcaco smooth-figure [MAP] --out fig5.png`` (defaults: the classic 20×20 map, (0,0)→(19,19),
``touch``, the ``exact`` planner); it prints the comparison table as well.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..maps.grid import GridMap
from ..smoothing.compare import compare
from ..smoothing.trajectory import Trajectory, max_deviation
from .plotting import check_plot_path, draw_map, new_figure, write_figure

#: Fig. 5's colours.
PATH_COLOR = "black"
BSPLINE_COLOR = "#c8965a"  # light brown
LQS_COLOR = "#4fa8e0"  # light blue
#: Half-width (cells) of the close-up window.
ZOOM_HALF = 2.5


def _worst_point(traj: Trajectory) -> np.ndarray:
    """The trajectory point farthest from the original path."""
    path_xy = np.column_stack([np.asarray(traj.path)[:, 1] + 0.5, np.asarray(traj.path)[:, 0] + 0.5])
    d = [max_deviation(p[None, :], path_xy) for p in traj.points]
    return traj.points[int(np.argmax(d))]


def _label(name: str, t: Trajectory) -> str:
    safe = "free" if t.collision_free else "collides"
    return f"{name}: dev {t.max_deviation:.3f}, κmax {t.max_curvature:.2f}, L {t.length:.2f}, {safe}"


def figure(
    map: GridMap, result_or_path: Any, trajs: dict | None = None, *, title: str | None = None, dpi=100
):
    """The Fig. 5-style figure (a :class:`matplotlib.figure.Figure`)."""
    trajs = trajs or compare(result_or_path, map)
    lqs, bsp = trajs["lqs"], trajs["bspline"]
    path_xy = np.column_stack([np.asarray(lqs.path)[:, 1] + 0.5, np.asarray(lqs.path)[:, 0] + 0.5])
    fig = new_figure((12.5, 6.4), dpi)
    axes = fig.subplots(1, 2)
    centre = _worst_point(bsp)
    for k, ax in enumerate(axes):
        draw_map(ax, map)
        ax.plot(
            path_xy[:, 0],
            path_xy[:, 1],
            color=PATH_COLOR,
            lw=1.6,
            marker="o",
            ms=3,
            label="original path",
            zorder=3,
            gid=f"path{k}",
        )
        ax.plot(
            bsp.points[:, 0],
            bsp.points[:, 1],
            color=BSPLINE_COLOR,
            lw=2.2,
            label=_label("global B-spline", bsp),
            zorder=4,
            gid=f"bspline{k}",
        )
        ax.plot(
            lqs.points[:, 0],
            lqs.points[:, 1],
            color=LQS_COLOR,
            lw=2.2,
            label=_label("LQ-S B-spline", lqs),
            zorder=5,
            gid=f"lqs{k}",
        )
        for xy, col, mk in ((path_xy[0], "tab:green", "o"), (path_xy[-1], "tab:red", "s")):
            ax.plot([xy[0]], [xy[1]], ls="none", marker=mk, ms=8, mfc=col, mec="black", zorder=6)
    h, w = map.shape
    x0, x1 = max(0.0, centre[0] - ZOOM_HALF), min(float(w), centre[0] + ZOOM_HALF)
    y0, y1 = max(0.0, centre[1] - ZOOM_HALF), min(float(h), centre[1] + ZOOM_HALF)
    axes[1].set_xlim(x0, x1)
    axes[1].set_ylim(y1, y0)
    axes[1].set_title("close-up: where the global B-spline strays furthest", fontsize=10)
    for c in lqs.corners:
        if c.control_points is not None and x0 <= c.point[0] <= x1 and y0 <= c.point[1] <= y1:
            q = c.control_points
            axes[1].plot(q[:, 0], q[:, 1], ls=":", color=LQS_COLOR, marker="x", ms=5, lw=0.8, zorder=5)
    name = f"{map.name} {w}x{h}" if map.name else f"{w}x{h} map"
    axes[0].set_title(title or f"{name}: original path, global B-spline and LQ-S B-spline", fontsize=10)
    # below the map, not on it: inside it would hide the map's bottom-left corner
    axes[0].legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=1, fontsize=8, frameon=False)
    return fig


def save_figure(
    path: str | os.PathLike, map: GridMap, result_or_path: Any, trajs: dict | None = None, **kw
) -> Path:
    """Draw :func:`figure` and write it to ``path`` (format from the extension)."""
    p = check_plot_path(path)
    fig = figure(map, result_or_path, trajs, **kw)
    return write_figure(fig, p, 150, "figure")
