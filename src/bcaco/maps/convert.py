"""From a fine occupancy image to a planning grid: grid filling (paper Fig. 10) and robot-size inflation.

**Grid filling** (:func:`fill_grid`). The paper's §V-C fills irregular obstacle regions so that a coarser
grid can be planned on. A coarse cell is a block of ``k × k`` fine pixels, ``k = cell_size / resolution``
(a whole number, else :class:`InputError` names the nearest valid sizes) or ``k = ceil(L / cells)`` for
``cells`` cells along the longer side ``L``. A coarse cell is an obstacle if **any** fine obstacle pixel
falls in it (default), or if the obstacle share of its pixels is above ``fraction``. Blocks are anchored at
the map's origin, the lower-left corner (ROS convention): the coarse map keeps the fine map's ``origin``,
its resolution is ``k · resolution``, and every coarse cell corner is a fine pixel corner at the same world
position. When ``k`` does not divide the image, the last blocks (top row, right column) reach beyond the
image; the missing pixels count as obstacles (``pad="obstacle"``, default: nothing outside the map is known
to be free) or as free space (``pad="free"``).

**Inflation** (:func:`inflate`). A free cell becomes an obstacle when its centre is within ``radius`` of
any obstacle square (the exact distance from a point to a square, not between centres), as a costmap's
inscribed-radius inflation keeps a disc robot's centre off the obstacles. So after inflating by ``r``,
every free cell's centre is more than ``r`` from every obstacle square (a distance that equals ``r`` to a
relative 1e-9 counts as within). The computation is exact: with coordinates doubled, the squared distance
from the centre of cell ``(r, c)`` to obstacle square ``(r', c')`` is the integer
``(max(0, 2|r − r'| − 1)² + max(0, 2|c − c'| − 1)²) / 4``, minimised by two separable passes. The map
border is not an obstacle. Along a path segment between two free centres the clearance can be smaller,
by up to ``√2/2`` cell (every point of a free segment lies in some free cell); inflate by
``r + 0.71 · cell size`` for a hard bound everywhere.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ..errors import InputError
from .grid import Cell, GridMap

#: Relative tolerance under which a distance equal to the radius counts as "within" it.
RADIUS_RTOL = 1e-9
PAD_POLICIES = ("obstacle", "free")
_INF = np.int64(1) << np.int64(50)


def _positive(value, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a positive number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"{what} must be positive, got {value!r}")
    return v


def block_size(grid: GridMap, cell_size: float | None = None, cells: int | None = None) -> int:
    """Fine pixels per coarse cell side for :func:`fill_grid` (see the module docstring)."""
    if (cell_size is None) == (cells is None):
        raise InputError("give exactly one of cell_size (metres) or cells (cells along the longer side)")
    if cells is not None:
        if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or cells <= 0:
            raise InputError(f"cells must be a positive integer, got {cells!r}")
        return max(1, math.ceil(max(grid.shape) / int(cells)))
    cs = _positive(cell_size, "cell size")
    if grid.resolution is None:
        raise InputError(
            f"map {grid.name or '<array>'} has no resolution, so a cell size in metres means nothing; "
            "give its resolution (resolution=) or a number of cells (cells=)"
        )
    res = grid.resolution
    ratio = cs / res
    k = round(ratio)
    if k < 1:
        raise InputError(f"cell size {cs:g} m is smaller than the map's resolution {res:g} m/pixel")
    if abs(ratio - k) > 1e-6 * max(1.0, ratio):
        lo, hi = max(1, math.floor(ratio)), math.ceil(ratio)
        raise InputError(
            f"cell size {cs:g} m is not a whole number of {res:g} m pixels ({ratio:.4g}); "
            f"use {lo * res:g} or {hi * res:g} m, or cells="
        )
    return int(k)


def fill_grid(
    grid: GridMap,
    cell_size: float | None = None,
    cells: int | None = None,
    fraction: float | None = None,
    pad: str = "obstacle",
) -> GridMap:
    """Downsample ``grid`` to ``cell_size`` metres (or ``cells`` along the longer side); see the module doc.

    >>> fine = GridMap([[0, 0, 0], [0, 0, 1], [0, 0, 0]], resolution=0.05, origin=(1.0, 2.0))
    >>> coarse = fill_grid(fine, cell_size=0.1)
    >>> coarse.occupancy.astype(int).tolist(), coarse.resolution, coarse.origin
    ([[1, 1], [0, 1]], 0.1, (1.0, 2.0, 0.0))
    """
    k = block_size(grid, cell_size, cells)
    if fraction is not None:
        f = float(fraction)
        if not (math.isfinite(f) and 0.0 <= f < 1.0):
            raise InputError(f"fraction must be in [0, 1), got {fraction!r}")
    p = str(pad).strip().lower()
    if p not in PAD_POLICIES:
        raise InputError(f"pad must be 'obstacle' or 'free', got {pad!r}")
    if k == 1:
        return grid.with_()
    occ = grid.occupancy
    h, w = occ.shape
    hc, wc = -(-h // k), -(-w // k)
    padded = np.full((hc * k, wc * k), p == "obstacle", dtype=bool)
    padded[hc * k - h :, :w] = occ  # anchored at the lower-left corner: padding on top and on the right
    counts = padded.reshape(hc, k, wc, k).sum(axis=(1, 3), dtype=np.int64)
    coarse = counts > 0 if fraction is None else counts > float(fraction) * k * k
    res = None if grid.resolution is None else grid.resolution * k
    cost = None
    if grid.cost is not None:  # graded costs: a planning cell costs the most of its pixels
        fine_cost = np.zeros((hc * k, wc * k))
        fine_cost[hc * k - h :, :w] = grid.cost
        cost = fine_cost.reshape(hc, k, wc, k).max(axis=(1, 3))
    return GridMap(
        coarse, resolution=res, origin=grid.origin if res is not None else None, name=grid.name, cost=cost
    )


def _f(d: int) -> int:
    """Squared doubled distance along one axis from a cell centre to a square ``d`` cells away."""
    d = abs(int(d))
    return 0 if d == 0 else (2 * d - 1) ** 2


def obstacle_distance4(occupancy: np.ndarray, max_cells: int) -> np.ndarray:
    """``4·d²`` per cell (int64), ``d`` the distance in cells from its centre to the nearest obstacle square,
    exact where ``d <= max_cells`` (larger distances are reported as a huge number)."""
    occ = np.asarray(occupancy, dtype=bool)
    h, w = occ.shape
    n = int(max_cells)
    big = _INF
    row = np.full((h, w), big, dtype=np.int64)
    for dc in range(-n, n + 1):
        lo, hi = max(0, -dc), min(w, w - dc)
        if lo >= hi:
            continue
        v = np.where(occ[:, lo + dc : hi + dc], np.int64(_f(dc)), big)
        np.minimum(row[:, lo:hi], v, out=row[:, lo:hi])
    out = np.full((h, w), big, dtype=np.int64)
    for dr in range(-n, n + 1):
        lo, hi = max(0, -dr), min(h, h - dr)
        if lo >= hi:
            continue
        np.minimum(out[lo:hi], row[lo + dr : hi + dr] + np.int64(_f(dr)), out=out[lo:hi])
    return out


def radius_in_cells(grid: GridMap, radius_m: float | None = None, radius_cells: float | None = None) -> float:
    if (radius_m is None) == (radius_cells is None):
        raise InputError("give exactly one of radius_m (metres) or radius_cells")
    if radius_cells is not None:
        return _positive(radius_cells, "radius")
    r = _positive(radius_m, "robot radius")
    if grid.resolution is None:
        raise InputError(
            f"map {grid.name or '<array>'} has no resolution, so a radius in metres means nothing; "
            "give its resolution (resolution=)"
        )
    return r / grid.resolution


def inflate(grid: GridMap, radius_m: float | None = None, *, radius_cells: float | None = None) -> GridMap:
    """Obstacles grown by a disc: a cell whose centre is within the radius of an obstacle square is blocked.

    ``radius_m`` is in metres (the map needs a resolution); ``radius_cells`` in cells.

    >>> g = inflate(GridMap([[0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 0]]), radius_cells=0.5)
    >>> g.occupancy.astype(int).tolist()
    [[0, 1, 0, 0], [1, 1, 1, 0], [0, 1, 0, 0]]
    """
    rc = radius_in_cells(grid, radius_m, radius_cells)
    n = int(math.floor(rc + 0.5 + 1e-9))
    thr = (2.0 * rc) ** 2 * (1.0 + RADIUS_RTOL)
    occ = grid.occupancy
    if not occ.any():
        return grid.with_()
    d4 = obstacle_distance4(occ, n)
    return grid.with_(occupancy=occ | (d4 <= thr))


def clearance(grid: GridMap, cell: Cell) -> float:
    """Distance from ``cell``'s centre to the nearest obstacle square: metres with a resolution, else cells.

    0 for an obstacle cell, ``inf`` on a map without obstacles.
    """
    obs = np.argwhere(grid.occupancy)
    if len(obs) == 0:
        return math.inf
    dr = np.abs(obs[:, 0] - int(cell[0]))
    dc = np.abs(obs[:, 1] - int(cell[1]))
    fr = np.where(dr > 0, 2 * dr - 1, 0).astype(np.int64)
    fc = np.where(dc > 0, 2 * dc - 1, 0).astype(np.int64)
    d = math.sqrt(float((fr * fr + fc * fc).min())) / 2.0
    return d * grid.resolution if grid.resolution is not None else d


def write_txt(grid: GridMap, path: str | os.PathLike) -> Path:
    """Write ``grid`` as rows of ``0``/``1`` (obstacle = 1), readable by :func:`bcaco.load_map`."""
    p = Path(path)
    rows = ["".join("1" if v else "0" for v in row) for row in grid.occupancy]
    try:
        p.write_text("\n".join(rows) + "\n", encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write map file {p}: {exc.strerror or exc}") from None
    return p


def largest_component_cells(grid: GridMap, collision: str = "strict") -> np.ndarray:
    """The free cells ``(row, col)`` of the largest connected component (ties: the lowest label)."""
    from ..geometry.graph import components  # here: a numba kernel module (maps import without numba)

    labels = components(grid.occupancy, collision)
    counts = np.bincount(labels.ravel())
    counts[0] = 0
    if counts.sum() == 0:
        return np.zeros((0, 2), dtype=np.int64)
    return np.argwhere(labels == int(np.argmax(counts)))


def far_apart_pair(cells: np.ndarray) -> tuple[Cell, Cell]:
    """Two far-apart cells of a set, deterministically: the cell farthest from the first one, and the cell
    farthest from that (first of equals in row-major order)."""
    pts = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    if len(pts) == 0:
        raise InputError("no free cell to choose from")
    a = pts[int(np.argmax(((pts - pts[0]) ** 2).sum(axis=1)))]
    b = pts[int(np.argmax(((pts - a) ** 2).sum(axis=1)))]
    return (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
