"""Animations of a run: ``bcaco.viz.animate(result, grid, out)``, ``bcaco plan --animate``.

The data are the run's :class:`~bcaco.planners.record.Recording` (``bcaco.plan(..., record="walks")``;
``"best"`` draws the best path only). One frame per recorded iteration, at most :data:`MAX_FRAMES`
(sampled evenly beyond that, the last one always included):

* **ACO planners**: the map with this iteration's complete walks, thin and translucent (BC-ACO's forward
  population blue, reverse orange), the best-so-far path bold; beside it what the colony has learned —
  BC-ACO's SE and ES indices as heat maps (cells never reached blank), the pheromone per cell for "aco"
  and "iaco", TDI for "tdi-msaco" — and below, the best-so-far length per iteration with the current
  iteration marked.
* **A*, Theta*, exact**: the closed set growing in expansion order (coloured by when each cell was
  expanded), then the final path.

In corner mode (``vertices="corners"``) the frames are drawn from the graph's points, in the axes and over
the darker grid lines of the corner-mode static plot (:func:`~.plotting.draw_map` with ``corners``): the
walks and the best path as polylines of points ``(x, y)``, the start and goal at their points, the
snapshots (SE/ES, pheromone, TDI) as coloured dots at the nodes' points instead of a heat map of cells,
and a search's expansions as dots at the points it expanded (lattice points, corners, end points).

``out`` by extension: ``.gif`` (Pillow), ``.mp4`` (only when ffmpeg is on the PATH) or ``.html`` (a
self-contained JavaScript player, matplotlib's ``to_jshtml``: no network). matplotlib is imported in
the functions only (``import bcaco`` stays light).
"""

from __future__ import annotations

import base64
import io
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..files import check_output_file
from ..maps.grid import GridMap
from ..planners.record import Frame, Recording
from ..planners.result import PlanResult
from .plotting import draw_map, new_figure

#: Most frames of an animation.
MAX_FRAMES = 200
#: Frames of a search's animation (the closed set in as many steps).
SEARCH_FRAMES = 40
#: Output formats by extension.
FORMATS = (".gif", ".mp4", ".html")
#: Colours: the two populations' walks, the best-so-far path.
FORWARD_COLOR = "#1f77b4"
REVERSE_COLOR = "#ff7f0e"
BEST_COLOR = "#7b1fa2"


@dataclass
class FrameData:
    """What one animation frame shows (the data it is drawn from)."""

    #: Iteration (ACO) or the number of expanded nodes shown (search).
    iteration: int
    best_length: float
    #: Best-so-far path as cells ``(row, col)`` (corner mode: points ``(x, y)``), None before the first (a
    #: search: only the last frame).
    best_path: tuple[tuple[Any, Any], ...] | None
    #: Walks as ``(population, (N, 2) cells)`` (corner mode: ``(N, 2)`` points ``(x, y)``).
    walks: list[tuple[int, np.ndarray]] = field(default_factory=list)
    #: Heat maps ``(H, W)`` by name (NaN = never reached); in corner mode each graph node's value, at the
    #: node's point (:meth:`~bcaco.planners.record.Recording.field_points`).
    fields: dict[str, np.ndarray] = field(default_factory=dict)
    #: Search: nodes expanded so far.
    expanded: int = 0


@dataclass
class Animation:
    """A drawn animation: its frames' data, the matplotlib figure and how to render frame ``k``.

    The figure's static parts (map, axes, colour bars, the convergence curve) are drawn once; a frame
    restores that background and draws only what changes (blitting), so a frame costs milliseconds.
    """

    frames: list[FrameData]
    figure: Any
    #: ``update(k)``: set the changing artists to frame ``k``.
    update: Any
    #: The changing artists (drawn over the background).
    artists: list
    fps: int = 10
    #: The file written (None when no ``out`` was given).
    path: Path | None = None
    #: Pixel position (column, row from the top-left of the canvas) of a point ``(x, y)`` in grid units.
    to_pixel: Any = None
    _background: Any = None

    def rgba(self, k: int = -1) -> np.ndarray:
        """Frame ``k`` rendered: an ``(H, W, 4)`` uint8 array."""
        canvas = self.figure.canvas
        if self._background is None:
            for a in self.artists:
                a.set_animated(True)
            canvas.draw()  # layout and every static artist, once
            self.figure.set_layout_engine("none")  # keep that layout: the background must stay valid
            self._background = canvas.copy_from_bbox(self.figure.bbox)
        self.update(k % len(self.frames))
        canvas.restore_region(self._background)
        for a in self.artists:
            self.figure.draw_artist(a)
        return np.asarray(canvas.buffer_rgba()).copy()

    def _repr_html_(self) -> str:
        """In a notebook: the offline JavaScript player (:func:`to_jshtml`)."""
        return to_jshtml(self)

    def png(self, k: int) -> bytes:
        """Frame ``k`` as PNG bytes."""
        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(self.rgba(k)).save(buf, format="PNG", optimize=False)
        return buf.getvalue()


def check_animation_path(path: str | os.PathLike) -> Path:
    """Raise :class:`InputError` unless ``path`` ends in .gif, .mp4 (with ffmpeg) or .html and it can be
    written (:func:`bcaco.files.check_output_file`)."""
    p = Path(path)
    ext = p.suffix.lower()
    if ext not in FORMATS:
        raise InputError(
            f"animation file {p}: unknown format {ext or '(no extension)'!r}; use one of {', '.join(FORMATS)}"
        )
    if ext == ".mp4" and not ffmpeg_available():
        raise InputError(f"animation file {p}: .mp4 needs ffmpeg on the PATH; write .gif or .html instead")
    return check_output_file(p, "animation")


def ffmpeg_available() -> bool:
    from matplotlib import animation

    return bool(animation.writers.is_available("ffmpeg"))


def _frame_indices(n: int, limit: int) -> list[int]:
    if n <= limit:
        return list(range(n))
    return sorted({int(round(x)) for x in np.linspace(0, n - 1, limit)})


def frame_data(result: PlanResult, max_frames: int = MAX_FRAMES) -> list[FrameData]:
    """The frames of ``result``'s recording (see the module docstring)."""
    rec = result.recording
    if not isinstance(rec, Recording):
        raise InputError(
            f"{result.planner}: this result has no recording; plan with record='walks' (or 'best') to animate"
        )
    if rec.kind == "search":
        return _search_frames(rec, min(max_frames, SEARCH_FRAMES))
    out = []
    for k in _frame_indices(len(rec.frames), max_frames):
        f: Frame = rec.frames[k]
        if rec.corners:
            walks = [(pop, rec.points(w)) for pop, w in f.walks]
            fields = {name: rec.field_points(f, name)[1] for name in rec.field_names} if f.fields else {}
        else:
            walks = [(pop, rec.cell_array(w)) for pop, w in f.walks]
            fields = {name: rec.field_grid(f, name) for name in rec.field_names} if f.fields else {}
        out.append(FrameData(f.iteration, f.best_length, rec.best_path(f), walks, fields))
    return out


def _search_frames(rec: Recording, n_frames: int) -> list[FrameData]:
    total = 0 if rec.order is None else len(rec.order)
    n_frames = max(1, min(n_frames, total))
    steps = [int(math.ceil(total * (k + 1) / n_frames)) for k in range(n_frames)]
    final = rec.frames[0]
    out = [FrameData(k + 1, math.inf, None, expanded=s) for k, s in enumerate(steps)]
    out[-1].best_path = rec.best_path(final)
    out[-1].best_length = final.best_length
    return out


def animate(
    result: PlanResult,
    grid: GridMap,
    out: str | os.PathLike | None = None,
    *,
    max_frames: int = MAX_FRAMES,
    fps: int | None = None,
    dpi: float = 72,
) -> Animation:
    """Animate a recorded run (``bcaco.plan(..., record="walks")``) on ``grid``; write it to ``out``
    (``.gif``, ``.mp4`` with ffmpeg, ``.html``) when given. Returns the :class:`Animation` (frames' data,
    figure, frame drawer)."""
    if not 1 <= int(max_frames) <= MAX_FRAMES:
        raise InputError(f"max_frames must be 1..{MAX_FRAMES}, got {max_frames!r}")
    path = check_animation_path(out) if out is not None else None
    frames = frame_data(result, int(max_frames))
    rec: Recording = result.recording
    if fps is None:
        fps = max(4, min(20, round(len(frames) / 6)))
    anim = (_search_animation if rec.kind == "search" else _colony_animation)(result, grid, rec, frames, dpi)
    anim.fps = int(fps)
    anim.rgba(len(frames) - 1)  # lay out and draw the background once
    if path is not None:
        write_animation(anim, path)
        anim.path = path
    return anim


def write_animation(anim: Animation, path: Path) -> Path:
    """Write ``anim`` as ``.gif`` (Pillow), ``.mp4`` (ffmpeg) or ``.html`` (by ``path``'s extension)."""
    ext = path.suffix.lower()
    try:
        if ext == ".html":
            path.write_text(to_jshtml(anim), encoding="utf-8")
        elif ext == ".gif":
            _write_gif(anim, path)
        else:
            _write_mp4(anim, path)
    except OSError as exc:
        raise InputError(f"cannot write animation file {path}: {exc.strerror or exc}") from None
    return path


def _write_gif(anim: Animation, path: Path) -> None:
    from PIL import Image

    n = len(anim.frames)
    # one palette for every frame, from the last one (it has the heat maps' and the path's colours)
    palette = Image.fromarray(anim.rgba(n - 1)).convert("RGB").quantize(255, method=Image.Quantize.FASTOCTREE)
    images = []
    for k in range(n):
        rgb = Image.fromarray(anim.rgba(k)).convert("RGB")
        images.append(rgb.quantize(palette=palette, dither=Image.Dither.NONE))
    duration = int(round(1000.0 / anim.fps))
    last = max(duration, 1500)  # hold the final frame before the loop starts again
    images[0].save(
        path, save_all=True, append_images=images[1:], loop=0, optimize=True,
        duration=[duration] * (len(images) - 1) + [last],
    )  # fmt: skip


def _write_mp4(anim: Animation, path: Path) -> None:
    from matplotlib import animation

    writer: Any = animation.FFMpegWriter(fps=int(anim.fps))
    with writer.saving(anim.figure, str(path), dpi=anim.figure.dpi):
        for k in range(len(anim.frames)):
            frame = anim.rgba(k)
            writer._proc.stdin.write(frame.tobytes())  # the raw RGBA frame ffmpeg was set up for


def to_jshtml(anim: Animation) -> str:
    """``anim`` as matplotlib's JavaScript player (``HTMLWriter`` with embedded PNG frames): one piece of
    HTML with inline script and no network access, for a page or a file."""
    import tempfile  # here: only the HTML player needs a scratch file

    from matplotlib import animation

    class _Writer(animation.HTMLWriter):
        def add_png(self, data: bytes) -> None:
            frames: list[str] = self.__dict__["_saved_frames"]  # what setup() made for grab_frame
            frames.append(base64.encodebytes(data).decode("ascii"))

    writer = _Writer(fps=int(anim.fps), embed_frames=True, default_mode="loop", embed_limit=200)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "animation.html"
        writer.setup(anim.figure, out, dpi=anim.figure.dpi)
        for k in range(len(anim.frames)):
            writer.add_png(anim.png(k))
        writer.finish()
        page = out.read_text(encoding="utf-8")
    return OFFLINE_ICONS.join(page.split(_ICON_LINK, 1)) if _ICON_LINK in page else page


#: The player's stylesheet link to a CDN (its button icons), replaced by :data:`OFFLINE_ICONS`.
_ICON_LINK = '<link rel="stylesheet"\nhref="https://maxcdn.bootstrapcdn.com/font-awesome/4.4.0/css/font-awesome.min.css">'
#: The player's button icons as plain characters (no network: the page works offline).
OFFLINE_ICONS = """<style>
.anim-buttons .fa { font-style: normal; display: inline-block; }
.fa-minus:before { content: "\\2212"; } .fa-plus:before { content: "+"; }
.fa-fast-backward:before { content: "\\23EE"; } .fa-fast-forward:before { content: "\\23ED"; }
.fa-step-backward:before { content: "\\25C0\\FE0E"; } .fa-step-forward:before { content: "\\25B6\\FE0E"; }
.fa-play:before { content: "\\25B6"; } .fa-pause:before { content: "\\23F8"; }
.fa-flip-horizontal { transform: scaleX(-1); }
</style>"""


# -------------------------------------------------------------------------------------------------
# drawing
# -------------------------------------------------------------------------------------------------


def _xy(cells) -> np.ndarray:
    c = np.asarray(cells, dtype=float).reshape(-1, 2)
    return np.column_stack([c[:, 1] + 0.5, c[:, 0] + 0.5])


def _points(points) -> np.ndarray:
    return np.asarray(points, dtype=float).reshape(-1, 2)


def _endpoints(ax, result: PlanResult, ms: float, corners: bool = False) -> list:
    """The start (green) and goal (red) markers at their points, labelled for the legend; drawn last, over
    the walks (in corner mode unclipped: an end point may lie on the map's border)."""
    out = []
    for point, col, name, mk in (
        (result.start_point, "tab:green", "start", "o"),
        (result.goal_point, "tab:red", "goal", "s"),
    ):
        if point is not None:
            out += ax.plot([point.x], [point.y], ls="none", marker=mk, ms=ms, mfc=col, mec="black", mew=0.8,
                           label=name, zorder=6, clip_on=not corners)  # fmt: skip
    return out


def _marker_ms(grid: GridMap) -> float:
    return float(np.clip(160.0 / max(grid.shape), 4.0, 9.0))


def _dot_size(ax, grid: GridMap, fill: float) -> float:
    """Area (points²) of a dot ``fill`` cells wide on ``ax``, from the axes' size before the layout."""
    box = ax.get_window_extent()
    h, w = grid.shape
    cell = min(box.width / w, box.height / h) * 72.0 / ax.figure.dpi
    return float(max(1.0, (fill * cell) ** 2))


def _field_layer(fax, grid: GridMap, rec: Recording, cmap, top: float):
    """Snapshot layer of one field on ``fax``: ``(artist, set(values))`` — a heat map of the cells, or in
    corner mode coloured dots at the nodes' points (NaN: none)."""
    if not rec.corners:
        h, w = grid.shape
        im = fax.imshow(np.full(grid.shape, np.nan), cmap=cmap, vmin=0.0, vmax=top, extent=(0, w, h, 0),
                        origin="upper", interpolation="nearest", zorder=2)  # fmt: skip
        return im, im.set_data
    xy = rec.points(np.arange(rec.n_nodes))
    # every node gets a dot (NaN, a node never reached, draws as the colour map's transparent bad colour)
    dots = fax.scatter(
        xy[:, 0],
        xy[:, 1],
        c=np.full(len(xy), np.nan),
        cmap=cmap,
        vmin=0.0,
        vmax=top,
        s=_dot_size(fax, grid, 0.8),
        linewidths=0,
        zorder=2,
        clip_on=False,
        plotnonfinite=True,
    )

    def show(values: np.ndarray) -> None:
        dots.set_array(np.ma.masked_invalid(values))

    return dots, show


def _colony_animation(result, grid, rec: Recording, frames: list[FrameData], dpi: float) -> Animation:
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    names = rec.field_names
    corners = rec.corners
    to_xy = _points if corners else _xy
    fig = new_figure((10.5, 7.0), dpi=dpi)
    gs = fig.add_gridspec(3, 2, width_ratios=(1.35, 1), height_ratios=(1, 1, 0.8))
    ax = fig.add_subplot(gs[0:2, 0])
    draw_map(ax, grid, corners=corners)
    field_axes = []
    if len(names) == 2:
        field_axes = [fig.add_subplot(gs[0, 1]), fig.add_subplot(gs[1, 1])]
    elif len(names) == 1:
        field_axes = [fig.add_subplot(gs[0:2, 1])]
    cx = fig.add_subplot(gs[2, :])
    walk_lines = LineCollection([], linewidths=0.9, alpha=0.35, zorder=3)
    ax.add_collection(walk_lines)
    (best_line,) = ax.plot([], [], color=BEST_COLOR, lw=3.2, solid_capstyle="round", zorder=5, gid="best")
    ends = _endpoints(ax, result, _marker_ms(grid), corners)
    handles = [
        Line2D([], [], color=FORWARD_COLOR, lw=1.2, label="forward walks"),
        Line2D([], [], color=BEST_COLOR, lw=3.0, label="best so far"),
    ]
    if result.planner == "bc-aco":
        handles.insert(1, Line2D([], [], color=REVERSE_COLOR, lw=1.2, label="reverse walks"))
    else:
        handles[0] = Line2D([], [], color=FORWARD_COLOR, lw=1.2, label="walks")
    ax.legend(handles=[*handles, *ends], loc="upper left",
              bbox_to_anchor=(0.0, -0.07), ncol=5, fontsize=8, frameon=False)  # fmt: skip
    ax.set_xlabel("")
    images = []
    import matplotlib as mpl

    cmap = mpl.colormaps["viridis"].with_extremes(bad=(0, 0, 0, 0))
    h, w = grid.shape
    node = "node" if corners else "cell"
    for fax, name in zip(field_axes, names, strict=True):
        top = max((np.nanmax(f.fields[name]) for f in frames if name in f.fields and np.isfinite(
            f.fields[name]).any()), default=1.0)  # fmt: skip
        draw_map(fax, grid, show_grid=corners, corners=corners)  # (corner mode: the lattice under the dots)
        layer, show = _field_layer(fax, grid, rec, cmap, float(top) or 1.0)
        fig.colorbar(layer, ax=fax, shrink=0.85, pad=0.02)
        label = {
            "SE": "SE index: known distance from S",
            "ES": "ES index: known distance from E",
            "pheromone": f"pheromone (mean of a {node}'s edges)",
            "TDI": "TDI: known distance to E",
        }
        fax.set_title(label.get(name, name) + "\n(blank: never reached)", fontsize=8)  # fmt: skip
        fax.set_xlabel("")
        fax.set_ylabel("")
        fax.tick_params(labelsize=7)
        images.append((name, layer, show))
    hist = np.asarray(result.history, dtype=float)
    its = np.arange(1, len(hist) + 1)
    finite = np.isfinite(hist)
    cx.plot(its[finite], hist[finite], color=BEST_COLOR, lw=1.6)
    (marker,) = cx.plot([], [], "o", color="tab:red", ms=6, zorder=4)
    vline = cx.axvline(1, color="tab:red", lw=0.8, ls="--")
    cx.set_xlim(0.5, max(len(hist), rec.frames[-1].iteration) + 0.5)
    if finite.any():
        lo, hi = float(hist[finite].min()), float(hist[finite].max())
        pad = 0.05 * (hi - lo) if hi > lo else 0.5
        cx.set_ylim(lo - pad, hi + pad)
    cx.set_xlabel("iteration")
    cx.set_ylabel("best-so-far length")
    cx.grid(alpha=0.3)
    title = fig.suptitle("", fontsize=10)
    colors = {0: FORWARD_COLOR, 1: REVERSE_COLOR}

    def update(k: int) -> None:
        f = frames[k]
        walk_lines.set_segments([to_xy(nodes) for _, nodes in f.walks])
        walk_lines.set_color([colors.get(pop, FORWARD_COLOR) for pop, _ in f.walks])
        if f.best_path:
            xy = to_xy(f.best_path)
            best_line.set_data(xy[:, 0], xy[:, 1])
        else:
            best_line.set_data([], [])
        for name, _, show in images:
            if name in f.fields:
                show(f.fields[name])
        if math.isfinite(f.best_length):
            marker.set_data([f.iteration], [f.best_length])
        else:
            marker.set_data([], [])
        vline.set_xdata([f.iteration, f.iteration])
        best = f"{f.best_length:.4f}" if math.isfinite(f.best_length) else "none yet"
        title.set_text(f"{result.planner} on {grid.name or 'map'} {w}x{h} — iteration {f.iteration}/"
                       f"{rec.iterations}, best so far {best}, {len(f.walks)} walks shown")  # fmt: skip

    artists = [*(layer for _, layer, _ in images), walk_lines, best_line, *ends, marker, vline, title]
    update(len(frames) - 1)  # the layout is made with the longest title
    return Animation(frames, fig, update, artists, to_pixel=_pixel_mapper(fig, ax))


def _expansion_layer(ax, grid: GridMap, rec: Recording, cmap):
    """The closed set on ``ax``: ``(artist, show(n))`` drawing the first ``n`` expansions, coloured by
    rank — a heat map of the expanded cells, or in corner mode dots at the expanded points; and the
    number of expansions."""
    if rec.corners:
        order = rec.order_points()
        ranks = np.arange(len(order), dtype=float)
        dots = ax.scatter(order[:, 0], order[:, 1], c=ranks, cmap=cmap, vmin=0, vmax=max(len(order) - 1, 1),
                          s=_dot_size(ax, grid, 0.6), alpha=0.85, linewidths=0, zorder=2,
                          clip_on=False)  # fmt: skip

        def show_points(n: int) -> None:
            dots.set_offsets(order[:n])
            dots.set_array(ranks[:n])

        return dots, show_points, len(order)
    h, w = grid.shape
    cells = rec.order_cells()
    rank = np.full(grid.shape, np.nan)
    if len(cells):
        rank[cells[:, 0], cells[:, 1]] = np.arange(len(cells))
    im = ax.imshow(np.full(grid.shape, np.nan), cmap=cmap, vmin=0, vmax=max(len(cells) - 1, 1),
                   extent=(0, w, h, 0), origin="upper", interpolation="nearest", alpha=0.75)  # fmt: skip

    def show_cells(n: int) -> None:
        im.set_data(np.where(rank < n, rank, np.nan))

    return im, show_cells, len(cells)


def _search_animation(result, grid, rec: Recording, frames: list[FrameData], dpi: float) -> Animation:
    import matplotlib as mpl

    corners = rec.corners
    to_xy = _points if corners else _xy
    fig = new_figure((7.2, 7.0), dpi=dpi)
    ax = fig.add_subplot()
    draw_map(ax, grid, corners=corners)
    cmap = mpl.colormaps["plasma"].with_extremes(bad=(0, 0, 0, 0))
    layer, show, total = _expansion_layer(ax, grid, rec, cmap)
    fig.colorbar(layer, ax=ax, shrink=0.8, pad=0.02, label="expansion order (closed set)")
    (best_line,) = ax.plot([], [], color=BEST_COLOR, lw=3.2, zorder=5, gid="best", label="path")
    ends = _endpoints(ax, result, _marker_ms(grid), corners)
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.08), ncol=3, fontsize=8, frameon=False)
    title = ax.set_title("", fontsize=9)
    what = "points" if corners else "cells"

    def update(k: int) -> None:
        f = frames[k]
        show(f.expanded)
        if f.best_path:
            xy = to_xy(f.best_path)
            best_line.set_data(xy[:, 0], xy[:, 1])
        else:
            best_line.set_data([], [])
        tail = f", path {f.best_length:.4f}" if f.best_path else ""
        title.set_text(f"{result.planner}: {f.expanded} of {total} {what} expanded{tail}")

    update(len(frames) - 1)
    return Animation(frames, fig, update, [layer, best_line, *ends, title], to_pixel=_pixel_mapper(fig, ax))


def _pixel_mapper(fig, ax):
    def to_pixel(x: float, y: float) -> tuple[int, int]:
        px, py = ax.transData.transform((x, y))
        height = fig.canvas.get_width_height()[1]
        return int(round(px)), int(round(height - py))

    return to_pixel
