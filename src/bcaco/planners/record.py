"""What a run records for an animation (``record="best"`` or ``"walks"``).

A planner given ``RunInfo(record=...)`` fills a :class:`Recorder` during the run and hands the finished
:class:`Recording` to its :class:`~bcaco.planners.base.PlanResult` (``result.recording``):

* ``record="best"``: the best-so-far path at each recorded iteration (a search planner: the order in
  which it expanded its nodes);
* ``record="walks"``: also every recorded iteration's complete walks (forward population 0, reverse 1)
  and snapshots of what the colony learns, per graph node: ``SE`` and ``ES`` for BC-ACO, the pheromone
  (mean over a node's outgoing edges) for "aco" and "iaco", ``TDI`` for "tdi-msaco".

The graph's nodes are cells in centre mode (node ``i`` = cell ``(rows[i], cols[i])``) and real points in
corner mode (``vertices="corners"``: node ``i`` = point ``(xs[i], ys[i])`` in grid units, ``rows`` and
``cols`` None); :meth:`Recording.points` gives a node sequence as points ``(x, y)`` in both modes.

Memory is bounded: at most :data:`RECORD_FRAMES` iterations are kept, sampled evenly over the run's
``iterations`` (and always the last one run), a path shared between frames is stored once, the walks of
all frames together take at most :data:`RECORD_WALK_BYTES`, and snapshots are float32.
:func:`record_memory` is the upper bound the planners add to their memory estimate.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError

#: The values of ``record=``.
RECORD_MODES = ("best", "walks")
#: Most iterations a recording keeps (the animation's frames).
RECORD_FRAMES = 200
#: Most bytes of walks a recording keeps, over all its frames.
RECORD_WALK_BYTES = 64 * 2**20


def check_record(value: object) -> str | None:
    """``value`` as a record mode (None, ``"best"``, ``"walks"``); anything else is an InputError."""
    if value is None:
        return None
    if isinstance(value, str) and value in RECORD_MODES:
        return value
    raise InputError(f"record must be one of none, {', '.join(RECORD_MODES)}; got {value!r}")


def sampled_iterations(iterations: int, frames: int = RECORD_FRAMES) -> np.ndarray:
    """The iterations (1-based) a recording of a run of ``iterations`` keeps: all of them up to ``frames``,
    else ``frames`` evenly spaced ones, first and last included."""
    if iterations <= frames:
        return np.arange(1, iterations + 1)
    return np.unique(np.rint(np.linspace(1, iterations, frames)).astype(np.int64))


def record_memory(mode: str | None, iterations: int, nodes: int, fields: int) -> int:
    """Upper bound of the bytes a recording of ``mode`` needs for a run of ``iterations`` on ``nodes`` graph
    nodes with ``fields`` snapshot arrays per frame (0 without recording)."""
    if mode is None:
        return 0
    frames = min(int(iterations), RECORD_FRAMES) + 1
    paths = frames * 4 * (int(nodes) + 1)  # at worst a different best path every frame
    if mode == "best":
        return paths
    return paths + RECORD_WALK_BYTES + frames * int(fields) * 4 * int(nodes)


@dataclass(frozen=True, eq=False)
class Frame:
    """One recorded iteration."""

    #: The iteration (1-based).
    iteration: int
    #: Best-so-far length after it (inf before the first complete walk).
    best_length: float
    #: Index into :attr:`Recording.paths` of the best-so-far path after it (-1: none yet).
    best: int
    #: The iteration's complete walks: (population, graph nodes) — 0 forward, 1 reverse (``"walks"`` only).
    walks: tuple[tuple[int, np.ndarray], ...] = ()
    #: Snapshot per name of :attr:`Recording.field_names`, per graph node (``"walks"`` only).
    fields: tuple[np.ndarray, ...] = ()


@dataclass(frozen=True, eq=False)
class Recording:
    """A run's recorded frames, on the planner's graph: node ``i`` is cell ``(rows[i], cols[i])`` in centre
    mode, point ``(xs[i], ys[i])`` in corner mode (then ``rows`` and ``cols`` are None).

    ``kind`` is ``"colony"`` (an ACO planner: :attr:`frames`) or ``"search"`` (A*, Theta*, exact:
    :attr:`order`, the expanded nodes in expansion order, and one frame with the final path).
    """

    mode: str
    kind: str
    planner: str
    rows: np.ndarray | None
    cols: np.ndarray | None
    shape: tuple[int, int]
    #: Iterations the run was asked for (frames sample them).
    iterations: int
    frames: tuple[Frame, ...]
    #: The distinct best-so-far paths, as graph nodes (frames point into it).
    paths: tuple[np.ndarray, ...]
    field_names: tuple[str, ...] = ()
    order: np.ndarray | None = None
    #: Corner mode: each node's point ``(xs[i], ys[i])`` in grid units (float64); None in centre mode.
    xs: np.ndarray | None = None
    ys: np.ndarray | None = None

    @property
    def corners(self) -> bool:
        """True when the nodes are points (corner mode), False when they are cells."""
        return self.xs is not None

    def _cell_arrays(self, what: str) -> tuple[np.ndarray, np.ndarray]:
        if self.rows is None or self.cols is None:
            tip = f"; {what}" if what else ""
            raise InputError(f"{self.planner}: a corner-mode recording has points, not cells{tip}")
        return self.rows, self.cols

    def cells(self, nodes: np.ndarray) -> tuple[tuple[int, int], ...]:
        """Graph nodes as cells ``(row, col)`` (centre mode; a corner-mode recording: :meth:`points`)."""
        rows, cols = self._cell_arrays("use points()")
        return tuple(zip(rows[nodes].tolist(), cols[nodes].tolist(), strict=True))

    def cell_array(self, nodes: np.ndarray) -> np.ndarray:
        """Graph nodes as an ``(N, 2)`` array of cells ``(row, col)`` (centre mode)."""
        rows, cols = self._cell_arrays("use points()")
        return np.column_stack([rows[nodes], cols[nodes]])

    def points(self, nodes: np.ndarray) -> np.ndarray:
        """Graph nodes as an ``(N, 2)`` float array of points ``(x, y)``: corner mode's points, or the cells'
        centres ``(col + 0.5, row + 0.5)``."""
        if self.xs is not None and self.ys is not None:
            return np.column_stack([self.xs[nodes], self.ys[nodes]])
        rows, cols = self._cell_arrays("")  # (never raises: a recording has cells when it has no points)
        return np.column_stack([cols[nodes] + 0.5, rows[nodes] + 0.5]).astype(np.float64)

    @property
    def n_nodes(self) -> int:
        """Number of graph nodes."""
        a = self.xs if self.xs is not None else self.rows
        return 0 if a is None else int(a.shape[0])

    def best_path(self, frame: int | Frame = -1) -> tuple[tuple[Any, Any], ...] | None:
        """The best-so-far path after ``frame`` (an index into :attr:`frames`, or a frame): cells
        ``(row, col)`` in centre mode, points ``(x, y)`` (floats) in corner mode — then the final frame's
        is the result's :attr:`~bcaco.PlanResult.points` (unpruned)."""
        f = self.frames[frame] if isinstance(frame, int) else frame
        if f.best < 0:
            return None
        nodes = self.paths[f.best]
        if self.corners:
            return tuple((float(x), float(y)) for x, y in self.points(nodes).tolist())
        return self.cells(nodes)

    def _values(self, f: Frame, name: str) -> np.ndarray:
        values = np.asarray(f.fields[self.field_names.index(name)], dtype=float)
        return np.where(np.isfinite(values), values, np.nan)

    def field_grid(self, frame: int | Frame, name: str) -> np.ndarray:
        """Snapshot ``name`` of ``frame`` as an ``(H, W)`` float array, NaN where no node is or the value is
        infinite (a cell never reached). Centre mode only: a corner-mode snapshot is per point
        (:meth:`field_points`)."""
        f = self.frames[frame] if isinstance(frame, int) else frame
        rows, cols = self._cell_arrays("use field_points()")
        out = np.full(self.shape, np.nan)
        out[rows, cols] = self._values(f, name)
        return out

    def field_points(self, frame: int | Frame, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Snapshot ``name`` of ``frame`` per graph node, for a scatter: ``(points, values)``, the nodes'
        ``(N, 2)`` points ``(x, y)`` (:meth:`points`) and their float values, NaN where infinite (a node
        never reached). Both modes."""
        f = self.frames[frame] if isinstance(frame, int) else frame
        return self.points(np.arange(self.n_nodes)), self._values(f, name)

    def order_cells(self) -> np.ndarray:
        """A search's expanded cells in expansion order, ``(N, 2)`` of ``(row, col)`` (centre mode)."""
        if self.order is None:
            return np.empty((0, 2), dtype=np.int64)
        self._cell_arrays("use order_points()")
        return self.cell_array(self.order).astype(np.int64)

    def order_points(self) -> np.ndarray:
        """A search's expanded nodes in expansion order as points ``(x, y)``, ``(N, 2)`` float: corner
        mode's lattice points, corners and end points, or the expanded cells' centres."""
        if self.order is None:
            return np.empty((0, 2), dtype=np.float64)
        return self.points(self.order)

    @property
    def nbytes(self) -> int:
        """Bytes of the arrays kept for the frames and the order (not the nodes' cells or points)."""
        total = sum(p.nbytes for p in self.paths)
        total += sum(w.nbytes for f in self.frames for _, w in f.walks)
        total += sum(a.nbytes for f in self.frames for a in f.fields)
        return int(total + (0 if self.order is None else self.order.nbytes))


class Recorder:
    """Collects a :class:`Recording` during one run (see the module docstring)."""

    def __init__(
        self,
        mode: str,
        planner: str,
        iterations: int,
        rows: np.ndarray | None,
        cols: np.ndarray | None,
        shape: tuple[int, int],
        field_names: Sequence[str] = (),
        kind: str = "colony",
        points: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """The nodes are cells ``(rows[i], cols[i])``, or in corner mode (``rows``, ``cols`` None) the
        ``points`` ``(xs[i], ys[i])``."""
        if (rows is None or cols is None) and points is None:
            raise ValueError("a recording needs the nodes' cells or their points")
        self.mode = mode
        self.planner = planner
        self.kind = kind
        self.iterations = int(iterations)
        self.rows, self.cols, self.shape = rows, cols, (int(shape[0]), int(shape[1]))
        self.points = None if rows is not None and cols is not None else points
        self.field_names = tuple(field_names)
        self.keep = {int(k) for k in sampled_iterations(self.iterations)}
        #: (frame without its path, the best path array): frames keep their path array until
        #: :meth:`finish`, so a path no kept frame uses is freed.
        self.frames: list[tuple[Frame, np.ndarray | None]] = []
        self._pending: tuple[Frame, np.ndarray | None] | None = None  # the last iteration if not sampled
        self._walks: list[tuple[int, np.ndarray]] = []
        self._walk_budget = RECORD_WALK_BYTES // (min(self.iterations, RECORD_FRAMES) + 1)
        self._walk_bytes = 0

    @property
    def walks(self) -> bool:
        """True when walks and snapshots are recorded."""
        return self.mode == "walks"

    def walk(self, population: int, nodes: np.ndarray) -> None:
        """One complete walk of this iteration (copied; beyond the frame's share of the budget: dropped)."""
        size = 4 * len(nodes)
        if self._walk_bytes + size <= self._walk_budget:
            self._walks.append((int(population), np.array(nodes, dtype=np.int32)))
            self._walk_bytes += size

    def end_iteration(self, k: int, best_length: float, best: np.ndarray | None, fields=None) -> None:
        """Close iteration ``k``: its best-so-far path (the array object, shared while unchanged: a path is
        stored once) and, with walks, ``fields()`` giving the snapshots."""
        snap: tuple[np.ndarray, ...] = ()
        if self.walks and fields is not None:
            snap = tuple(np.array(a, dtype=np.float32) for a in fields())
        frame = (Frame(int(k), float(best_length), -1, tuple(self._walks), snap), best)
        self._walks = []
        self._walk_bytes = 0
        if k in self.keep:
            self.frames.append(frame)
            self._pending = None
        else:
            self._pending = frame

    def finish(self) -> Recording:
        """The recording (the last iteration run is always a frame)."""
        kept = list(self.frames)
        if self._pending is not None:
            kept.append(self._pending)
        paths: list[np.ndarray] = []
        index: dict[int, int] = {}  # id(path array) -> index in paths (the arrays are alive here)
        frames = []
        for f, best in kept:
            idx = -1
            if best is not None:
                idx = index.setdefault(id(best), len(paths))
                if idx == len(paths):
                    paths.append(best)
            frames.append(Frame(f.iteration, f.best_length, idx, f.walks, f.fields))
        xs, ys = _node_points(self.points)
        return Recording(
            mode=self.mode,
            kind=self.kind,
            planner=self.planner,
            rows=self.rows,
            cols=self.cols,
            shape=self.shape,
            iterations=self.iterations,
            frames=tuple(frames),
            paths=tuple(paths),
            field_names=self.field_names,
            xs=xs,
            ys=ys,
        )


def _node_points(points: tuple[np.ndarray, np.ndarray] | None) -> tuple[np.ndarray | None, np.ndarray | None]:
    """A :class:`Recording`'s ``xs``, ``ys`` for corner mode's node ``points`` (None, None for cells)."""
    if points is None:
        return None, None
    return np.asarray(points[0], dtype=np.float64), np.asarray(points[1], dtype=np.float64)


def search_recording(
    mode: str,
    planner: str,
    rows: np.ndarray | None,
    cols: np.ndarray | None,
    shape,
    order: np.ndarray,
    path: np.ndarray,
    points: tuple[np.ndarray, np.ndarray] | None = None,
    length: float | None = None,
) -> Recording:
    """The recording of a deterministic search: expansion ``order`` and the final ``path`` (graph nodes),
    the nodes being cells ``(rows[i], cols[i])`` or, in corner mode (``rows``, ``cols`` None), the
    ``points`` ``(xs[i], ys[i])``; ``length`` is the path's as the result has it (default: summed here)."""
    found = len(path) > 0
    cells = rows is not None and cols is not None
    if rows is not None and cols is not None:
        a, b = rows, cols
    elif points is not None:
        a, b = points
    else:
        raise ValueError("a recording needs the nodes' cells or their points")
    if not found:
        length = math.inf
    elif length is None:
        d = np.diff(np.column_stack([a[path], b[path]]).astype(float), axis=0)
        length = float(np.add.accumulate(np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2))[-1]) if len(d) else 0.0
    xs, ys = _node_points(None if cells else points)
    return Recording(
        mode=mode,
        kind="search",
        planner=planner,
        rows=rows if cells else None,
        cols=cols if cells else None,
        shape=(int(shape[0]), int(shape[1])),
        iterations=1,
        frames=(Frame(1, float(length), 0 if found else -1),),
        paths=(np.asarray(path, dtype=np.int64),) if found else (),
        order=np.asarray(order, dtype=np.int64),
        xs=xs,
        ys=ys,
    )
