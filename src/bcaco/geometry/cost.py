"""Graded costs: the exact integral of a cost field along centre-to-centre segments.

A planner given a map with cell costs ``c`` in ``[0, 1]`` and a ``cost_weight`` ``w`` minimises
``∫ field(p) ds`` along its path, with ``field = 1 + w·c`` (:func:`cost_field`; ``field(p)`` is the
value of the cell that contains ``p``). A segment between two cell centres never runs along a grid line
(centres are at half-integers), so the grid lines cut it into pieces that each lie inside one cell: the
integral is the finite sum of piece length × that cell's field. The pieces come from the same exact
lattice traversal as the segment test (:func:`~.segment._step`): the ``n``-th vertical grid line is
crossed at parameter ``t = (2n+1) / (2|dc|)`` along the segment, the ``m``-th horizontal one at
``t = (2m+1) / (2|dr|)`` (computed as ``(2n+1) · (1 / (2|dc|))``: a product per piece, not a division).
Where both coincide the segment passes exactly through a lattice point and goes on in the diagonal
neighbour: the two side cells are touched at that single point, a piece of length zero, and contribute
nothing. Nothing is sampled.

With ``field ≥ 1`` a segment's cost is at least its Euclidean length, so the Euclidean distance stays an
admissible (and consistent) heuristic for any search over costs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import InputError
from .base import cost_field  # noqa: F401  (re-exported: the cost API in one module)
from .segment import _direction, _step, rule_code, segment_free_kernel


@njit(inline="always")
def _halves(adr, adc):
    """``(1 / (2|dc|), 1 / (2|dr|))`` (0 for a zero step): the crossing parameters ``t = (2n+1)/(2|dc|)``
    and ``(2m+1)/(2|dr|)`` as products, the same in every cost kernel."""
    return (0.5 / adc if adc else 0.0), (0.5 / adr if adr else 0.0)


@njit(cache=True, nogil=True)
def segment_cost_kernel(field, r0, c0, r1, c1):
    """``∫ field(p) ds`` along the segment from the centre of ``(r0, c0)`` to that of ``(r1, c1)``.

    Sums, piece by piece in traversal order, (parameter span of the piece) × (field of its cell), then
    multiplies by the segment's length: exact up to floating-point rounding. Both cells must be inside
    ``field``; ``0.0`` when they are the same cell.
    """
    sr, sc, adr, adc = _direction(r0, c0, r1, c1)
    if adr == 0 and adc == 0:
        return 0.0
    r = r0
    c = c0
    n = 0  # vertical grid lines crossed
    m = 0  # horizontal grid lines crossed
    t_prev = 0.0
    acc = 0.0
    inv_c, inv_r = _halves(adr, adc)
    while n < adc or m < adr:
        rn, cn, n2, m2, _corner = _step(r, c, n, m, sr, sc, adr, adc)
        if n2 > n:  # a vertical line was crossed (both at a corner: the same parameter)
            t = (2 * n + 1) * inv_c
        else:
            t = (2 * m + 1) * inv_r
        acc += (t - t_prev) * field[r, c]
        t_prev = t
        r = rn
        c = cn
        n = n2
        m = m2
    acc += (1.0 - t_prev) * field[r, c]
    return acc * math.sqrt(float(adr * adr + adc * adc))


@njit(cache=True, nogil=True, _nrt=False)
def segment_free_cost_kernel(occ, field, r0, c0, r1, c1, strict, base, bound):
    """``base +`` :func:`segment_cost_kernel` when the segment is free (:func:`~.segment.segment_free_kernel`)
    and that sum is below ``bound``; ``inf`` otherwise — in one traversal, which stops at the first
    obstacle or as soon as the partial sum reaches ``bound`` (the pieces left add ``field ≥ 0``, and
    floating-point sums of non-negative terms only grow, so the result is exactly the two kernels' one).

    Theta*'s shortcut test with costs (``base`` = g of the parent, ``bound`` = the cost the edge offers):
    one pass instead of a free test then an integral, and a losing shortcut is left early.
    """
    if occ[r0, c0] or occ[r1, c1]:
        return math.inf
    sr, sc, adr, adc = _direction(r0, c0, r1, c1)
    if adr == 0 and adc == 0:
        return base if base < bound else math.inf
    length = math.sqrt(float(adr * adr + adc * adc))
    # the partial sum acc may stop once base + acc·length ≥ bound surely holds: a limit on acc a little
    # above (bound − base) / length (rounding), so that only sums that lose are cut; the last test is exact
    limit = (bound - base) / length * (1.0 + 1e-12)
    r = r0
    c = c0
    n = 0
    m = 0
    t_prev = 0.0
    acc = 0.0
    inv_c, inv_r = _halves(adr, adc)
    while n < adc or m < adr:
        rn, cn, n2, m2, corner = _step(r, c, n, m, sr, sc, adr, adc)
        if corner and strict and (occ[r, cn] or occ[rn, c]):
            return math.inf
        if n2 > n:
            t = (2 * n + 1) * inv_c
        else:
            t = (2 * m + 1) * inv_r
        acc += (t - t_prev) * field[r, c]
        if acc >= limit:
            return math.inf
        t_prev = t
        r = rn
        c = cn
        n = n2
        m = m2
        if occ[r, c]:
            return math.inf
    acc += (1.0 - t_prev) * field[r, c]
    total = base + acc * length
    return total if total < bound else math.inf


@njit(cache=True, nogil=True)
def path_cost_kernel(field, rows, cols):
    """Sum of :func:`segment_cost_kernel` over a path's segments, in path order (as the planners add it)."""
    total = 0.0
    for k in range(rows.shape[0] - 1):
        total += segment_cost_kernel(field, rows[k], cols[k], rows[k + 1], cols[k + 1])
    return total


@njit(cache=True, nogil=True)
def edge_costs(indptr, indices, rows, cols, field):
    """Cost of every CSR edge ``i → j``: :func:`segment_cost_kernel` from ``i``'s centre to ``j``'s."""
    out = np.empty(indices.shape[0], dtype=np.float64)
    for i in range(indptr.shape[0] - 1):
        for e in range(indptr[i], indptr[i + 1]):
            j = indices[e]
            out[e] = segment_cost_kernel(field, rows[i], cols[i], rows[j], cols[j])
    return out


def _field(field: np.ndarray) -> np.ndarray:
    f = np.asarray(field, dtype=np.float64)
    if f.ndim != 2:
        raise InputError(f"a cost field must be 2-D, got shape {f.shape}")
    return np.ascontiguousarray(f)


def _cells(path, shape: tuple[int, int]) -> np.ndarray:
    p = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    h, w = shape
    outside = (p[:, 0] < 0) | (p[:, 0] >= h) | (p[:, 1] < 0) | (p[:, 1] >= w)
    if outside.any():
        r, c = (int(v) for v in p[int(np.argmax(outside))])
        raise InputError(f"cell {r},{c} is outside the {w}x{h} cost field")
    return p


def segment_cost(field: np.ndarray, a, b) -> float:
    """The exact ``∫ field(p) ds`` between the centres of cells ``a`` and ``b`` (``(row, col)``).

    ``field`` is the ``(H, W)`` multiplier, e.g. :func:`cost_field` or ``Problem.cost_field``; a field of
    ones gives the Euclidean length.

    >>> import numpy as np
    >>> field = np.array([[1.0, 3.0], [1.0, 1.0]])
    >>> segment_cost(field, (0, 0), (0, 1))  # half a cell in each
    2.0
    """
    f = _field(field)
    p = _cells([a, b], f.shape)
    return float(segment_cost_kernel(f, p[0, 0], p[0, 1], p[1, 0], p[1, 1]))


def path_cost(field: np.ndarray, path) -> float:
    """The cost of a path of cells: its segments' :func:`segment_cost`, summed in path order (0 for one cell).

    >>> import numpy as np
    >>> path_cost(np.ones((3, 3)), [(0, 0), (0, 2), (2, 2)])
    4.0
    """
    f = _field(field)
    p = _cells(path, f.shape)
    if len(p) < 2:
        return 0.0
    return float(path_cost_kernel(f, p[:, 0].copy(), p[:, 1].copy()))


@njit(cache=True, nogil=True)
def prune_cost_kernel(occ, field, rows, cols, strict):
    """Keep-mask of one pruning pass that never raises the cost (see :func:`prune_path_cost`)."""
    n = rows.shape[0]
    keep = np.ones(n, dtype=np.bool_)
    last = 0
    for k in range(1, n - 1):
        a = rows[last]
        b = cols[last]
        if segment_free_kernel(occ, a, b, rows[k + 1], cols[k + 1], strict):
            direct = segment_cost_kernel(field, a, b, rows[k + 1], cols[k + 1])
            via = segment_cost_kernel(field, a, b, rows[k], cols[k]) + segment_cost_kernel(
                field, rows[k], cols[k], rows[k + 1], cols[k + 1]
            )
            if direct <= via:
                keep[k] = False
                continue
        last = k
    return keep


def prune_path_cost(occupancy: np.ndarray, field: np.ndarray, path, collision: str = "strict") -> list:
    """:func:`~.segment.prune_path` for costs: a vertex goes only when the segment joining its neighbours is
    free *and* costs no more than the two it replaces, so neither the length (triangle inequality) nor the
    cost ever grows; passes repeat until one removes nothing."""
    p = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    if len(p) < 3:
        return [(int(r), int(c)) for r, c in p]
    occ = np.asarray(occupancy, dtype=bool)
    f = _field(field)
    strict = rule_code(collision)
    while len(p) >= 3:
        keep = prune_cost_kernel(occ, f, p[:, 0].copy(), p[:, 1].copy(), strict)
        if keep.all():
            break
        p = p[keep]
    return [(int(r), int(c)) for r, c in p]
