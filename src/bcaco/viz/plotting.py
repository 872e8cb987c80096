"""Grid-map figures in the style of the paper's Figs. 7–8.

Black obstacles, white free cells, thin grey lines at the cell boundaries, each path as a line through its
points (the cell centres, or corner mode's real points through the cells' corners) with a marker at every
vertex, the start in green and the goal in red. Row 0 is at the top (as
in the text map and the paper's figures) and the axes are in grid units, so cell ``(r, c)`` covers
``x ∈ [c, c+1]``, ``y ∈ [r, r+1]`` (SPEC §1) and a point ``(x, y)`` is drawn where it is. With graded costs
(``costs=``) the free cells' costs are drawn as a heat map (:data:`COST_CMAP`, with a colour bar)
under the paths.

Figures are built on :class:`matplotlib.figure.Figure` with the Agg canvas, never through ``pyplot``: no
global state, no display needed, safe in threads and tests. matplotlib is imported only when a function
here is called (never at module top), so ``import bcaco`` and ``bcaco plan`` without ``--plot`` stay fast.
:func:`new_figure`, :func:`check_plot_path` and :func:`write_figure` serve every module of
:mod:`bcaco.viz`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..files import check_output_file
from ..maps.grid import GridMap
from ..planners.result import PlanResult

#: Above this many cells on a side the cell-boundary grid lines are not drawn (they would be a grey blur).
GRID_LINES_MAX = 100
#: Colour map of the cost heat map (0 = white, 1 = dark red), and its opacity over the free cells.
COST_CMAP = "YlOrRd"
COST_ALPHA = 0.85
#: Line colours for overlaid paths (colour-blind safe, none of them black, green or red).
COLORS = ("#1f77b4", "#ff7f0e", "#9467bd", "#17becf", "#8c564b", "#e377c2", "#bcbd22", "#7f7f7f")


def _is_path(obj: Any) -> bool:
    """True for one path: an ``(N, 2)`` array or a sequence of ``(row, col)`` pairs."""
    if isinstance(obj, np.ndarray):
        return obj.ndim == 2 and obj.shape[1] == 2
    if isinstance(obj, (PlanResult, Mapping, str)):
        return False
    if isinstance(obj, Sequence):
        return len(obj) > 0 and all(_is_cell(c) for c in obj)
    return False


def _is_cell(obj: Any) -> bool:
    if isinstance(obj, (str, Mapping)):
        return False
    try:
        return len(obj) == 2 and all(isinstance(v, (int, np.integer)) for v in obj)
    except TypeError:
        return False


def _items(result_or_path: Any) -> list:
    """Normalise the ``result_or_path`` argument to a list of results / paths / result dicts."""
    if result_or_path is None:
        return []
    if isinstance(result_or_path, (PlanResult, Mapping)) or _is_path(result_or_path):
        return [result_or_path]
    if isinstance(result_or_path, Sequence) and not isinstance(result_or_path, str):
        if len(result_or_path) == 0:
            return [()]  # one empty path
        return list(result_or_path)
    raise InputError(f"cannot plot {type(result_or_path).__name__}: expected a PlanResult, a path or a list")


class _Item:
    """One thing to draw: its points ``(x, y)``, start/goal points, a label, an optional smoothed curve.

    A result's path is its :attr:`~bcaco.PlanResult.points` (cell centres, or corner mode's real points),
    a result dict's its ``"points"`` (else its ``"path"`` cells' centres), a bare path's its cells'
    centres."""

    def __init__(self, obj: Any) -> None:
        self.result = obj if isinstance(obj, PlanResult) else None
        self.smoothed = None
        self.planner = self.length = self.nodes = None
        self.start: tuple[float, float] | None = None  # start and goal points (x, y)
        self.goal: tuple[float, float] | None = None
        self.cost: float | None = None
        self.corners = False
        xy: Any = None
        if isinstance(obj, PlanResult):
            xy, path = obj.points, obj.path
            self.planner, self.length, self.nodes = obj.planner, obj.length, obj.nodes
            self.start, self.goal = _xy(obj.start_point), _xy(obj.goal_point)
            self.corners = obj.vertices == "corners"
            if obj.cost_weight:
                self.cost = obj.cost
        elif isinstance(obj, Mapping):  # a result_to_dict() object
            path = obj.get("path") or ()
            xy = obj.get("points") or None
            self.planner, self.nodes = obj.get("planner"), obj.get("nodes")
            self.length = obj.get("length")
            self.length = math.inf if self.length is None else float(self.length)
            self.corners = obj.get("vertices") == "corners"
            for end in ("start", "goal"):
                point, cell = obj.get(f"{end}_point"), obj.get(end)
                setattr(self, end, _xy(point) if point is not None else _centre(cell))
            if obj.get("cost_weight") and obj.get("cost") is not None:
                self.cost = float(obj["cost"])
            sm = obj.get("smoothed")
            if isinstance(sm, Mapping) and sm.get("points"):
                self.smoothed = np.asarray(sm["points"], dtype=float).reshape(-1, 2)
        else:
            path = obj
        if xy is None:
            cells = np.asarray(path, dtype=float).reshape(-1, 2)
            xy = np.column_stack([cells[:, 1] + 0.5, cells[:, 0] + 0.5])
        self.xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if self.start is None and len(self.xy):
            self.start = _xy(self.xy[0])
        if self.goal is None and len(self.xy):
            self.goal = _xy(self.xy[-1])
        if self.length is None:
            d = np.diff(self.xy, axis=0)
            self.length = float(np.hypot(d[:, 0], d[:, 1]).sum()) if len(self.xy) else math.inf
        if self.nodes is None:
            self.nodes = len(self.xy)

    def label(self) -> str:
        name = self.planner or "path"
        if not len(self.xy):
            return f"{name}: no path"
        cost = "" if self.cost is None else f", cost {self.cost:.4f}"
        return f"{name}: {self.length:.4f} ({self.nodes} {'points' if self.corners else 'nodes'}{cost})"


def _xy(point: Any) -> tuple[float, float] | None:
    return None if point is None else (float(point[0]), float(point[1]))


def _centre(cell: Any) -> tuple[float, float] | None:
    """The centre ``(x, y)`` of cell ``(row, col)`` (None for None)."""
    return None if cell is None else GridMap.cell_center((int(cell[0]), int(cell[1])))


def new_figure(figsize: tuple[float, float], dpi: float = 100):
    """A fresh :class:`matplotlib.figure.Figure` (constrained layout) on the Agg canvas, without pyplot."""
    # matplotlib here, not at module top: importing bcaco (and the CLI) must not load it
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def new_axes(grid: GridMap, figsize: tuple[float, float] | None = None, dpi: float = 100):
    """A fresh Agg-backed figure with one axes, sized to the map's aspect ratio."""
    if figsize is None:
        h, w = grid.shape
        side = 6.4
        figsize = (side, max(2.5, min(12.0, side * h / w))) if w >= h else (max(2.5, side * w / h), side)
        figsize = (figsize[0] + 0.6, figsize[1] + 0.6)  # room for ticks, title and legend
    return new_figure(figsize, dpi).add_subplot()


def draw_costs(ax, grid: GridMap, costs: np.ndarray, colorbar: bool = True):
    """The free cells' ``costs`` (``(H, W)`` in ``[0, 1]``) as a heat map on ``ax`` above the map and below
    the paths (cells of cost 0 stay white), with a colour bar; returns the image."""
    c = np.asarray(costs, dtype=float)
    h, w = grid.shape
    shown = np.ma.masked_where(grid.occupancy | (c <= 0), c)
    im = ax.imshow(
        shown, cmap=COST_CMAP, vmin=0.0, vmax=1.0, alpha=COST_ALPHA, extent=(0, w, h, 0), origin="upper",
        interpolation="nearest", zorder=0.5, gid="costs",
    )  # fmt: skip
    if colorbar:
        ax.figure.colorbar(im, ax=ax, shrink=0.8, label="cell cost")
    return im


def draw_map(ax, grid: GridMap, show_grid: bool | None = True, corners: bool = False):
    """Draw obstacles (black), free cells (white) and cell-boundary grid lines (grey) on ``ax``; with
    ``corners`` (corner-mode paths, which run through the lattice points and along the grid lines) the
    lines are darker and wider, so that a path's passages through the cells' corners show."""
    # matplotlib here, not at module top (see new_figure)
    from matplotlib.collections import LineCollection
    from matplotlib.ticker import MaxNLocator

    h, w = grid.shape
    img = np.where(grid.occupancy, 0.0, 1.0)
    ax.imshow(
        img,
        cmap="gray",
        vmin=0.0,
        vmax=1.0,
        extent=(0, w, h, 0),
        origin="upper",
        interpolation="nearest",
        zorder=0,
    )
    if show_grid is None:
        show_grid = True
    if show_grid and max(h, w) <= GRID_LINES_MAX:
        segs = [((x, 0), (x, h)) for x in range(w + 1)] + [((0, y), (w, y)) for y in range(h + 1)]
        colour, width = ("0.45", 0.6) if corners else ("0.6", 0.5)
        ax.add_collection(LineCollection(segs, colors=colour, linewidths=width, zorder=1, gid="grid"))
    ax.set_xlim(0, w)
    ax.set_ylim(h, 0)  # row 0 at the top
    ax.set_aspect("equal")
    ax.set_xlabel("x (column)")
    ax.set_ylabel("y (row)")
    ax.xaxis.set_major_locator(MaxNLocator(nbins=10, integer=True))
    ax.yaxis.set_major_locator(MaxNLocator(nbins=10, integer=True))
    return ax


def plot_result(
    grid: GridMap,
    result_or_path: Any = None,
    ax=None,
    *,
    title: str | None = None,
    show_grid: bool | None = True,
    labels: Sequence[str] | None = None,
    smoothed: Any = None,
    smoothed_label: str = "smoothed",
    colors: Sequence[str] | None = None,
    legend: bool | None = None,
    markers: bool = True,
    start=None,
    goal=None,
    figsize: tuple[float, float] | None = None,
    costs: np.ndarray | None = None,
):
    """Draw ``grid`` and one or several paths; returns the matplotlib ``Axes`` (its figure is ``ax.figure``).

    ``result_or_path`` is a :class:`PlanResult`, a path (cells ``(row, col)`` or an ``(N, 2)`` array), a
    :func:`~bcaco.results.result_to_dict` object, or a list of these to overlay (then a legend is drawn;
    ``labels`` overrides the default ``"planner: length (nodes)"``). A result is drawn through its
    :attr:`~bcaco.PlanResult.points`: the cell centres, or in corner mode the polyline of real points
    (then with darker grid lines, so that its passages through the lattice points show), its start and
    goal markers at its start and goal points. ``smoothed`` is an optional ``(N, 2)`` array of points
    ``(x, y)`` in grid units (or a list of them, one per path) drawn as a second, dashed line.
    ``start``/``goal`` (cells ``(row, col)``) override the markers (default: from the first path). The
    default title names the planner, length and nodes of a single result (and its cost, with costs).
    ``costs`` (e.g.
    ``grid.cost``) draws the cell costs as a heat map under the paths (:func:`draw_costs`).
    """
    if ax is None:
        ax = new_axes(grid, figsize)
    items = [_Item(obj) for obj in _items(result_or_path)]
    draw_map(ax, grid, show_grid, corners=any(it.corners for it in items))
    if costs is not None:
        draw_costs(ax, grid, costs)
    colors = list(colors) if colors else list(COLORS)
    curves = _smoothed_list(smoothed, len(items))
    many = len(items) > 1
    marker = "o" if markers else None
    ms = _marker_size(grid)
    for k, it in enumerate(items):
        color = colors[k % len(colors)]
        label = labels[k] if labels is not None and k < len(labels) else it.label()
        if len(it.xy):
            xy = it.xy
            # the first path on top; later (reference) paths wider underneath, so coinciding ones show
            ax.plot(
                xy[:, 0],
                xy[:, 1],
                color=color,
                lw=1.8 + 1.6 * k,
                marker=marker,
                ms=ms + 1.2 * k,
                label=label,
                zorder=3 + 0.01 * (len(items) - k),
                alpha=1.0 if k == 0 else 0.8,
                gid=f"path{k}",
            )
        else:
            ax.plot([], [], color=color, label=label)
        curve = curves[k] if k < len(curves) and curves[k] is not None else it.smoothed
        if curve is not None:
            c = np.asarray(curve, dtype=float).reshape(-1, 2)
            name = smoothed_label if not many else f"{label} ({smoothed_label})"
            ax.plot(c[:, 0], c[:, 1], color=color, lw=1.4, ls="--", label=name, zorder=4, gid=f"smoothed{k}")
    start_xy = _centre(start) if start is not None else (items[0].start if items else None)
    goal_xy = _centre(goal) if goal is not None else (items[0].goal if items else None)
    for xy0, col, name, mk in ((start_xy, "tab:green", "start", "o"), (goal_xy, "tab:red", "goal", "s")):
        if xy0 is not None:
            x, y = xy0
            ax.plot(
                [x],
                [y],
                ls="none",
                marker=mk,
                ms=max(7.0, ms * 2.2),
                mfc=col,
                mec="black",
                mew=0.8,
                label=name,
                zorder=5,
                gid=name,
                clip_on=False,  # whole also on the map's border (a corner-mode end point may lie there)
            )
    if title is None:
        name = f"{grid.name} {grid.size_text}" if grid.name else f"{grid.size_text} map"
        if len(items) == 1:
            title = f"{name} — {items[0].label()}"
        else:
            title = name
    if title:
        ax.set_title(title, fontsize=10)
    if legend is None:  # a key for the start and goal markers too, whenever anything is drawn
        legend = bool(items) or start is not None or goal is not None
    if legend:
        ax.legend(loc="best", fontsize=8, framealpha=0.9)
    return ax


def _smoothed_list(smoothed: Any, n: int) -> list:
    if smoothed is None:
        return []
    if isinstance(smoothed, np.ndarray) and smoothed.ndim == 2:
        return [smoothed]
    if isinstance(smoothed, Sequence) and smoothed and (smoothed[0] is None or np.ndim(smoothed[0]) == 2):
        return list(smoothed)
    return [np.asarray(smoothed, dtype=float)]


def _marker_size(grid: GridMap) -> float:
    side = max(grid.shape)
    return float(np.clip(80.0 / side, 1.0, 5.0))


def supported_formats() -> set[str]:
    """File extensions (without the dot) the Agg canvas can write."""
    return set(new_figure((1, 1)).canvas.get_supported_filetypes())


def check_plot_path(path: str | os.PathLike) -> Path:
    """Raise :class:`InputError` unless ``path`` has a supported extension and can be written
    (:func:`bcaco.files.check_output_file`)."""
    p = Path(path)
    ext = p.suffix.lower().lstrip(".")
    formats = supported_formats()
    if ext not in formats:
        raise InputError(
            f"plot file {p}: unknown image format {('.' + ext) if ext else '(no extension)'!r}; "
            f"use one of: {', '.join('.' + f for f in sorted(formats))}"
        )
    return check_output_file(p, "plot")


def save_plot(
    path: str | os.PathLike, grid: GridMap, result: Any = None, *, dpi: float = 150, **kwargs
) -> Path:
    """Draw with :func:`plot_result` and write the figure to ``path`` (format from the extension)."""
    p = check_plot_path(path)
    ax = plot_result(grid, result, figsize=kwargs.pop("figsize", None), **kwargs)
    return write_figure(ax.figure, p, dpi)


def write_figure(fig, path: Path, dpi: float, what: str = "plot") -> Path:
    """``fig.savefig(path)``; a failed write is an :class:`InputError` naming the ``what`` file."""
    try:
        fig.savefig(path, dpi=dpi)
    except OSError as exc:
        raise InputError(f"cannot write {what} file {path}: {exc.strerror or exc}") from None
    return path
