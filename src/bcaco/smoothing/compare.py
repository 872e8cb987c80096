"""The Fig. 5 comparison in numbers: the same path smoothed by LQ-S and by the global B-spline.

:func:`compare` smooths it both ways; :func:`comparison_rows` and :func:`format_comparison` give length,
path length, max deviation, max curvature and safety of each (``bcaco smooth-figure`` prints them, and
:mod:`bcaco.viz.smoothing_figure` draws the curves).
"""

from __future__ import annotations

from typing import Any

from ..maps.grid import GridMap
from .smoother import smooth


def compare(result_or_path: Any, map: GridMap, x_safe: float = 0.5, collision: str | None = None) -> dict:
    """``{"lqs": Trajectory, "bspline": Trajectory}`` for the same path."""
    return {
        "lqs": smooth(result_or_path, map, "lqs", x_safe, collision=collision),
        "bspline": smooth(result_or_path, map, "bspline", x_safe, collision=collision),
    }


def comparison_rows(trajs: dict) -> list[dict]:
    """One row per method: length, path length, max deviation, max curvature, collision_free."""
    rows = []
    for name, t in trajs.items():
        rows.append(
            {
                "method": name,
                "length": t.length,
                "path_length": t.path_length,
                "max_deviation": t.max_deviation,
                "max_curvature": t.max_curvature,
                "collision_free": bool(t.collision_free),
            }
        )
    return rows


def format_comparison(trajs: dict) -> str:
    """The comparison as a small text table."""
    lines = [f"{'method':8s} {'length':>9s} {'path':>9s} {'max dev':>8s} {'max curv':>9s}  collision-free"]
    for r in comparison_rows(trajs):
        lines.append(
            f"{r['method']:8s} {r['length']:9.4f} {r['path_length']:9.4f} {r['max_deviation']:8.4f} "
            f"{r['max_curvature']:9.4f}  {'yes' if r['collision_free'] else 'no'}"
        )
    return "\n".join(lines)
