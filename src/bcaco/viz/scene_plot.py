"""Real-scene figures in the style of the paper's Figs. 9 and 12: from the map image to the planned path.

Four panels side by side, all in world metres (pixels when the map has no resolution), cropped to the
known part of the map:

(a) the original image as read; (b) the obstacles and free space identified in it (map_server's
occupied / free / unknown, or the image's threshold); (c) the planning grid after grid filling (Fig. 10),
with the robot-radius inflation in grey; (d) the planned path through its points (cell centres, or corner
mode's real points) and, when there is one, the smoothed trajectory, on the planning grid — over the cell
costs as a heat map when the run used them.

Built on a bare :class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot state), like
:mod:`bcaco.viz.plotting`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..maps.grid import GridMap
from ..maps.pipeline import Scene
from ..maps.world import result_points, smoothed_points
from .plotting import COST_ALPHA, COST_CMAP, check_plot_path, new_figure, write_figure


def _frame(scene: Scene) -> tuple[GridMap, GridMap, GridMap, str]:
    """(fine, filled, grid) with a metric frame (1 px = 1 unit when there is none) and the axis unit."""
    fine, filled, grid = scene.fine, scene.filled, scene.grid
    if fine.resolution is not None:
        return fine, filled, grid, "m"
    k = float(scene.block)
    fine = fine.with_(resolution=1.0, origin=(0.0, 0.0, 0.0))
    # the filled grid is anchored at the lower-left corner of the image (see maps.convert)
    filled = filled.with_(resolution=k, origin=(0.0, 0.0, 0.0))
    grid = grid.with_(resolution=k, origin=(0.0, 0.0, 0.0))
    return fine, filled, grid, "px"


def _crop(scene: Scene, fine: GridMap, margin: float = 0.06) -> tuple[float, float, float, float]:
    """Bounding box (world) of the known area: cells that are not unknown (ROS) or free cells (else)."""
    known = ~scene.ros.unknown if scene.ros is not None else ~fine.occupancy
    if not known.any():
        return fine.world_extent()
    rows, cols = np.nonzero(known)
    (x0, y0), (x1, y1) = fine.points_to_world(
        np.array([[cols.min(), rows.max() + 1.0], [cols.max() + 1.0, rows.min()]])
    )
    m = margin * max(x1 - x0, y1 - y0)
    ex = fine.world_extent()
    return (max(ex[0], x0 - m), min(ex[1], x1 + m), max(ex[2], y0 - m), min(ex[3], y1 + m))


def _original(scene: Scene) -> np.ndarray | None:
    px = scene.pixels if scene.pixels is not None else (scene.ros.pixels if scene.ros is not None else None)
    if px is None:
        return None
    img = px.colour
    if img.shape[2] == 1:
        return img[:, :, 0] / 255.0
    return np.clip(img / 255.0, 0.0, 1.0)


#: Grey levels of panel (b)'s classes, as drawn.
CLASS_GREYS = {"occupied": 0.0, "obstacle": 0.0, "free": 1.0, "unknown": 0.62}


def _class_key(ax, classes) -> None:
    """A legend of panel (b)'s grey levels."""
    from matplotlib.patches import Patch

    handles = [
        Patch(facecolor=str(CLASS_GREYS[c]), edgecolor="black", linewidth=0.6, label=c) for c in classes
    ]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=len(handles), fontsize=7,
              frameon=False, handlelength=1.2)  # fmt: skip


def plot_scene(
    scene: Scene,
    result: Any = None,
    smoothed: Any = None,
    *,
    title: str | None = None,
    panel_size: float = 3.6,
    dpi: float = 100,
):
    """The four-panel figure (see the module docstring); returns the matplotlib ``Figure``."""
    fine, filled, grid, unit = _frame(scene)
    crop = _crop(scene, fine)
    aspect = (crop[3] - crop[2]) / max(1e-9, crop[1] - crop[0])
    h = float(np.clip(panel_size * aspect, 2.0, 2.2 * panel_size))
    fig = new_figure((4 * panel_size + 0.4, h + 1.3), dpi)  # + the key under panel (b)
    axes = fig.subplots(1, 4, sharex=True, sharey=True)
    ext_f, ext_c = fine.world_extent(), filled.world_extent()
    show = dict(origin="upper", interpolation="nearest", zorder=0)

    ax = axes[0]
    orig = _original(scene)
    if orig is None:
        orig = np.where(fine.occupancy, 0.0, 1.0)
    ax.imshow(orig, cmap="gray", vmin=0.0, vmax=1.0, extent=ext_f, **show)
    ax.set_title("(a) original map image", fontsize=9)

    ax = axes[1]
    if scene.ros is not None:
        cls = np.full(fine.shape, 1.0)
        cls[scene.ros.unknown] = 0.62
        cls[scene.ros.occupied] = 0.0
        sub = f"occupied / free / unknown (unknown = {scene.unknown})"
    else:
        cls = np.where(fine.occupancy, 0.0, 1.0)
        sub = "obstacles / free" + (f" (grey < {scene.threshold:g})" if scene.threshold is not None else "")
    ax.imshow(cls, cmap="gray", vmin=0.0, vmax=1.0, extent=ext_f, **show)
    ax.set_title(f"(b) {sub}", fontsize=9)
    _class_key(ax, ("occupied", "free", "unknown") if scene.ros is not None else ("obstacle", "free"))

    def planning(ax):
        img = np.ones(grid.shape)
        img[grid.occupancy] = 0.55  # inflation zone
        img[filled.occupancy] = 0.0
        ax.imshow(img, cmap="gray", vmin=0.0, vmax=1.0, extent=ext_c, **show)

    ax = axes[2]
    planning(ax)
    size = f"{scene.filled.resolution:g} m" if scene.filled.resolution is not None else f"{scene.block} px"
    infl = (
        f", inflated {scene.robot_radius:g} {'m' if unit == 'm' else 'cells'}" if scene.robot_radius else ""
    )
    ax.set_title(f"(c) grid {grid.size_text} of {size}{infl}", fontsize=9)

    ax = axes[3]
    planning(ax)
    label = "(d) path"
    weight = 0.0 if result is None else float(getattr(result, "cost_weight", 0.0))
    if weight and grid.cost is not None:
        shown = np.ma.masked_where(grid.occupancy | (grid.cost <= 0), grid.cost)
        im = ax.imshow(
            shown, cmap=COST_CMAP, vmin=0.0, vmax=1.0, alpha=COST_ALPHA, extent=ext_c, origin="upper",
            interpolation="nearest", zorder=0.5, gid="costs",
        )  # fmt: skip
        fig.colorbar(im, ax=ax, shrink=0.7, label="cell cost")
        label = f"(d) path on the costs (w = {weight:g})"
    if result is not None and len(result.points):
        w = grid.points_to_world(result_points(result))
        length = f"{result.length * grid.resolution:.2f} {unit}"
        if weight:
            length += f", cost {result.cost * grid.resolution:.2f}"
        ax.plot(
            w[:, 0], w[:, 1], color="#1f77b4", lw=1.6, marker="o", ms=2.5, label=f"{result.planner} {length}"
        )
        pts = smoothed_points(smoothed)
        if pts is not None:
            ws = grid.points_to_world(pts)
            method = (
                smoothed.get("method") if isinstance(smoothed, dict) else getattr(smoothed, "method", None)
            ) or ""
            ax.plot(ws[:, 0], ws[:, 1], color="#ff7f0e", lw=1.4, ls="--", label=f"smoothed {method}".strip())
            label += " and smoothed trajectory"
        for end, col, mk, name in (
            (result.start_point, "tab:green", "o", "start"),
            (result.goal_point, "tab:red", "s", "goal"),
        ):
            if end is not None:
                (x, y) = grid.points_to_world(np.array([tuple(end)], dtype=float))[0]
                ax.plot([x], [y], ls="none", marker=mk, ms=7, mfc=col, mec="black", mew=0.8, label=name)
        ax.legend(loc="best", fontsize=7, framealpha=0.9)
    ax.set_title(label, fontsize=9)

    for ax in axes:
        ax.set_xlim(crop[0], crop[1])
        ax.set_ylim(crop[2], crop[3])
        ax.set_aspect("equal")
        ax.set_xlabel(f"x ({unit})", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].set_ylabel(f"y ({unit})", fontsize=8)
    fig.suptitle(title or f"{Path(scene.source).name}: from map image to path", fontsize=10)
    return fig


def save_scene_plot(
    path: str | os.PathLike, scene: Scene, result: Any = None, smoothed: Any = None, **kw
) -> Path:
    """Draw :func:`plot_scene` and write it (format from the extension)."""
    p = check_plot_path(path)
    fig = plot_scene(scene, result, smoothed, **kw)
    return write_figure(fig, p, kw.get("dpi", 150))
