"""The exact segment test between cell centres, for both collision rules (SPEC §1).

A segment joins the centres of two cells. Scaled by two, every centre has odd integer coordinates and
every grid line an even one, so the parameter at which the segment crosses the n-th vertical grid line,
``t = (2n+1) / (2|dc|)``, and the m-th horizontal one, ``t = (2m+1) / (2|dr|)``, compare exactly as the
integers ``(2n+1)·|dr|`` and ``(2m+1)·|dc|``. Walking the crossings in order visits every cell whose open
interior the segment enters (a supercover traversal). Where both crossings coincide the segment passes
exactly through a lattice point, touching the two cells beside the diagonal step at that single point:

* ``touch``: free iff no visited cell is an obstacle (the corner point may be passed);
* ``strict``: additionally the two side cells at every lattice point must be free (closed squares).

Between centres a segment never runs *along* a grid line (centres are at half-integers), so these are
the only ways it can meet a square. Nothing is sampled; the result is exact.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .base import RULES, STRICT, TOUCH, rule_code  # noqa: F401  (numba-free, in .base; also named here)


@njit(inline="always")
def _step(r, c, n, m, sr, sc, adr, adc):
    """One step of the traversal: the cell after the next grid-line crossing(s).

    The walk from the centre of ``(r0, c0)`` by ``(sr·adr, sc·adc)`` has crossed ``n`` vertical and ``m``
    horizontal grid lines and stands in cell ``(r, c)``. Returns ``(r, c, n, m, corner)`` after the next
    crossing; ``corner`` is True when both crossings coincide, i.e. the segment passes exactly through the
    lattice point shared by the old cell, the new one and the two side cells ``(r_old, c_new)`` and
    ``(r_new, c_old)``. Call it while ``n < adc or m < adr``. This is the only place that orders the
    crossings; every kernel that walks a centre-to-centre segment uses it (inlined, so it costs nothing).
    """
    if n < adc and m < adr:
        lhs = (2 * n + 1) * adr  # ~ time of next vertical crossing
        rhs = (2 * m + 1) * adc  # ~ time of next horizontal crossing
    elif n < adc:
        lhs = 0
        rhs = 1
    else:
        lhs = 1
        rhs = 0
    if lhs < rhs:
        return r, c + sc, n + 1, m, False
    if lhs > rhs:
        return r + sr, c, n, m + 1, False
    return r + sr, c + sc, n + 1, m + 1, True


@njit(inline="always")
def _direction(r0, c0, r1, c1):
    """``(sr, sc, adr, adc)``: the signs and sizes of the row and column steps from ``(r0, c0)``."""
    dr = r1 - r0
    dc = c1 - c0
    sr = 1 if dr > 0 else (-1 if dr < 0 else 0)
    sc = 1 if dc > 0 else (-1 if dc < 0 else 0)
    return sr, sc, abs(dr), abs(dc)


@njit(cache=True, nogil=True)
def segment_free_kernel(occ, r0, c0, r1, c1, strict):
    """True iff the segment between the centres of ``(r0, c0)`` and ``(r1, c1)`` is free.

    ``occ`` is a 2-D boolean (or 0/1) array, True = obstacle; both cells must be inside it.
    """
    if occ[r0, c0] or occ[r1, c1]:
        return False
    sr, sc, adr, adc = _direction(r0, c0, r1, c1)
    r = r0
    c = c0
    n = 0  # vertical grid lines crossed
    m = 0  # horizontal grid lines crossed
    while n < adc or m < adr:
        rn, cn, n, m, corner = _step(r, c, n, m, sr, sc, adr, adc)
        if corner and strict and (occ[r, cn] or occ[rn, c]):
            return False  # a side cell at the lattice point (closed squares)
        r = rn
        c = cn
        if occ[r, c]:
            return False
    return True


def segment_free(occupancy: np.ndarray, a, b, collision: str = "strict") -> bool:
    """Exact test: is the straight segment between the centres of cells ``a`` and ``b`` free?

    ``a`` and ``b`` are ``(row, col)``. Cells outside the map or on obstacles give False.

    >>> import numpy as np
    >>> occ = np.array([[0, 1], [1, 0]], dtype=bool)
    >>> segment_free(occ, (0, 0), (1, 1), "touch"), segment_free(occ, (0, 0), (1, 1), "strict")
    (True, False)
    """
    occ = np.asarray(occupancy, dtype=bool)
    h, w = occ.shape
    (r0, c0), (r1, c1) = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
    if not (0 <= r0 < h and 0 <= c0 < w and 0 <= r1 < h and 0 <= c1 < w):
        return False
    return bool(segment_free_kernel(occ, r0, c0, r1, c1, rule_code(collision)))


@njit(cache=True, nogil=True)
def path_free_kernel(occ, rows, cols, strict):
    """Index of the first colliding segment of a path (``-1`` if every segment is free)."""
    for k in range(rows.shape[0] - 1):
        if not segment_free_kernel(occ, rows[k], cols[k], rows[k + 1], cols[k + 1], strict):
            return k
    return -1


def first_collision(occupancy: np.ndarray, path, collision: str = "strict") -> int:
    """Index ``k`` of the first segment ``path[k] → path[k+1]`` that collides, or ``-1``.

    A cell outside the map (or on an obstacle) makes every segment touching it collide; a one-cell path
    collides at 0 when its cell is not free.
    """
    occ = np.asarray(occupancy, dtype=bool)
    strict = rule_code(collision)
    p = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    h, w = occ.shape
    inside = (p[:, 0] >= 0) & (p[:, 0] < h) & (p[:, 1] >= 0) & (p[:, 1] < w)
    if len(p) == 1:
        return -1 if inside[0] and not occ[p[0, 0], p[0, 1]] else 0
    bad = len(p) if inside.all() else int(np.argmin(inside))  # first cell outside the map
    if bad == 0:
        return 0
    k = int(path_free_kernel(occ, p[:bad, 0].copy(), p[:bad, 1].copy(), strict))
    if k >= 0:
        return k
    return -1 if bad == len(p) else bad - 1


def path_is_free(occupancy: np.ndarray, path, collision: str = "strict") -> bool:
    """True iff every segment between consecutive path cells is free under ``collision``."""
    return first_collision(occupancy, path, collision) < 0


@njit(cache=True, nogil=True)
def mark_path_lattice_points(rows, cols, h, w):
    """(H+1, W+1) booleans ``[y, x]``: the lattice points that the centre-to-centre path passes exactly.

    The same traversal as :func:`segment_free_kernel`: where the next vertical and horizontal grid-line
    crossings coincide, the segment passes the lattice point between four cells.
    """
    out = np.zeros((h + 1, w + 1), dtype=np.bool_)
    for k in range(rows.shape[0] - 1):
        r = rows[k]
        c = cols[k]
        sr, sc, adr, adc = _direction(r, c, rows[k + 1], cols[k + 1])
        n = 0
        m = 0
        while n < adc or m < adr:
            rn, cn, n, m, corner = _step(r, c, n, m, sr, sc, adr, adc)
            if corner:
                px = max(c, cn)  # the grid line between columns c and cn
                py = max(r, rn)
                if 0 <= py <= h and 0 <= px <= w:
                    out[py, px] = True
            r = rn
            c = cn
    return out


def lattice_points(path, shape: tuple[int, int]) -> np.ndarray:
    """The lattice points the centre-to-centre ``path`` (cells ``(row, col)``) passes, as a boolean
    ``(H+1, W+1)`` array indexed ``[y, x]``."""
    p = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    h, w = shape
    return mark_path_lattice_points(p[:, 0].copy(), p[:, 1].copy(), int(h), int(w))


@njit(cache=True, nogil=True)
def prune_kernel(occ, rows, cols, strict):
    """Keep-mask of a path after one pass of vertex pruning (see :func:`prune_path`)."""
    n = rows.shape[0]
    keep = np.ones(n, dtype=np.bool_)
    last = 0
    for k in range(1, n - 1):
        if segment_free_kernel(occ, rows[last], cols[last], rows[k + 1], cols[k + 1], strict):
            keep[k] = False
        else:
            last = k
    return keep


def prune_path(occupancy: np.ndarray, path, collision: str = "strict") -> list[tuple[int, int]]:
    """Remove vertices until none is left whose neighbours see each other (a fixpoint).

    One pass walks along the path and keeps a vertex only when the segment from the last kept vertex to
    the next one collides. A pass can leave a prunable vertex (its new neighbours were not neighbours
    during the pass), so passes repeat until one removes nothing: afterwards, for every inner vertex the
    segment joining its neighbours collides. Each removal replaces two segments by one free segment
    between the same points, so the path never gets longer (triangle inequality) and stays collision-free
    under ``collision``; each pass but the last removes a vertex, so there are fewer passes than vertices.

    >>> import numpy as np
    >>> prune_path(np.zeros((3, 3), dtype=bool), [(0, 0), (0, 1), (1, 2), (2, 2)])
    [(0, 0), (2, 2)]
    """
    p = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    if len(p) < 3:
        return [(int(r), int(c)) for r, c in p]
    occ = np.asarray(occupancy, dtype=bool)
    strict = rule_code(collision)
    while len(p) >= 3:
        keep = prune_kernel(occ, p[:, 0].copy(), p[:, 1].copy(), strict)
        if keep.all():
            break
        p = p[keep]
    return [(int(r), int(c)) for r, c in p]
