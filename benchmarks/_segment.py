"""Segments between arbitrary points against the obstacle squares, for planners that do not move between
cell centres (OMPL's sampling planners in ``peers.py``).

bcaco's own test (:func:`bcaco.geometry.segment_free_kernel`) is exact but only takes segments between cell
centres. Here a segment joins two points ``(x, y)`` in grid units; cell ``(r, c)`` is the square
``[c, c+1] x [r, r+1]`` (SPEC §1). The rules are bcaco's:

* ``strict`` (1): the segment must not meet any obstacle square, squares closed;
* ``touch`` (0): it must not enter the open interior of any obstacle square.

Two implementations of the same procedure — visit the cells the segment's column strips can touch, then
clip the segment against each obstacle square among them (Liang–Barsky; closed slabs for ``strict``,
open ones for ``touch``):

* :func:`segment_free_xy` — numba, in floating point, with a slightly widened candidate set so that no
  square near the segment is skipped; this is the motion validator OMPL calls millions of times;
* :func:`segment_free_exact` — the same in exact rational arithmetic (every float is a rational), no
  widening; used to re-validate returned paths and to check the fast one (:func:`self_check`).

    .venv/bin/python benchmarks/_segment.py      # runs the self-check
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from numba import njit

#: Candidate-set widening of the float test (grid units): only adds squares to clip against.
_EPS = 1e-9


@njit(cache=True, nogil=True)
def _meets_square(x0, y0, dx, dy, c, r, strict):
    """Does ``(x0, y0) + t·(dx, dy)``, ``t ∈ [0, 1]``, meet square ``(r, c)`` (closed iff strict)?"""
    t0 = 0.0
    t1 = 1.0
    for axis in range(2):
        p0 = x0 if axis == 0 else y0
        d = dx if axis == 0 else dy
        lo = float(c) if axis == 0 else float(r)
        hi = lo + 1.0
        if d == 0.0:
            if strict:
                if p0 < lo or p0 > hi:
                    return False
            elif p0 <= lo or p0 >= hi:
                return False
        else:
            ta = (lo - p0) / d
            tb = (hi - p0) / d
            if ta > tb:
                ta, tb = tb, ta
            if ta > t0:
                t0 = ta
            if tb < t1:
                t1 = tb
    return t0 <= t1 if strict else t0 < t1


@njit(cache=True, nogil=True)
def segment_free_xy(occ, x0, y0, x1, y1, strict):
    """True iff the segment ``(x0, y0)–(x1, y1)`` (grid units) is free of the obstacles of ``occ``.

    A degenerate segment (one point) tests the point. Squares outside the map are not obstacles.
    """
    h, w = occ.shape
    dx = x1 - x0
    dy = y1 - y0
    xmin = min(x0, x1)
    xmax = max(x0, x1)
    cmin = max(0, int(math.floor(xmin - _EPS)))
    cmax = min(w - 1, int(math.floor(xmax + _EPS)))
    for c in range(cmin, cmax + 1):
        if dx == 0.0:
            ylo = min(y0, y1)
            yhi = max(y0, y1)
        else:  # the segment's y-range over the strip c <= x <= c + 1
            xa = max(xmin, float(c))
            xb = min(xmax, float(c + 1))
            ya = y0 + (xa - x0) / dx * dy
            yb = y0 + (xb - x0) / dx * dy
            ylo = min(ya, yb)
            yhi = max(ya, yb)
        rmin = max(0, int(math.floor(ylo - _EPS)))
        rmax = min(h - 1, int(math.floor(yhi + _EPS)))
        for r in range(rmin, rmax + 1):
            if occ[r, c] and _meets_square(x0, y0, dx, dy, c, r, strict):
                return False
    return True


@njit(cache=True, nogil=True)
def polyline_first_collision(occ, xs, ys, strict):
    """Index of the first colliding segment of the polyline ``(xs[k], ys[k])`` (``-1``: all free)."""
    for k in range(xs.shape[0] - 1):
        if not segment_free_xy(occ, xs[k], ys[k], xs[k + 1], ys[k + 1], strict):
            return k
    return -1


# ---------------------------------------------------------------------------------------------------------
# The same test in exact rational arithmetic (slow; for re-validation and checks)
# ---------------------------------------------------------------------------------------------------------


def _meets_square_exact(x0, y0, dx, dy, c, r, strict) -> bool:
    t0, t1 = Fraction(0), Fraction(1)
    for p0, d, lo in ((x0, dx, c), (y0, dy, r)):
        hi = lo + 1
        if d == 0:
            inside = lo <= p0 <= hi if strict else lo < p0 < hi
            if not inside:
                return False
            continue
        ta, tb = (lo - p0) / d, (hi - p0) / d
        if ta > tb:
            ta, tb = tb, ta
        t0, t1 = max(t0, ta), min(t1, tb)
    return t0 <= t1 if strict else t0 < t1


def segment_free_exact(occ: np.ndarray, a, b, strict: int) -> bool:
    """Exact (rational) version of :func:`segment_free_xy`; ``a``, ``b`` are points ``(x, y)``."""
    h, w = occ.shape
    x0, y0, x1, y1 = (Fraction(float(v)) for v in (a[0], a[1], b[0], b[1]))
    dx, dy = x1 - x0, y1 - y0
    xmin, xmax = min(x0, x1), max(x0, x1)
    for c in range(max(0, math.ceil(xmin) - 1), min(w - 1, math.floor(xmax)) + 1):
        if dx == 0:
            ylo, yhi = min(y0, y1), max(y0, y1)
        else:
            ya = y0 + (max(xmin, c) - x0) / dx * dy
            yb = y0 + (min(xmax, c + 1) - x0) / dx * dy
            ylo, yhi = min(ya, yb), max(ya, yb)
        for r in range(max(0, math.ceil(ylo) - 1), min(h - 1, math.floor(yhi)) + 1):
            if occ[r, c] and _meets_square_exact(x0, y0, dx, dy, c, r, strict):
                return False
    return True


def polyline_first_collision_exact(occ: np.ndarray, points, strict: int) -> int:
    """Index of the first colliding segment of ``points`` (``(x, y)`` rows), exactly; ``-1``: all free."""
    pts = [tuple(p) for p in np.asarray(points, dtype=float).reshape(-1, 2)]
    if len(pts) == 1:
        return -1 if segment_free_exact(occ, pts[0], pts[0], strict) else 0
    for k in range(len(pts) - 1):
        if not segment_free_exact(occ, pts[k], pts[k + 1], strict):
            return k
    return -1


# ---------------------------------------------------------------------------------------------------------
# Agreement checks
# ---------------------------------------------------------------------------------------------------------


def self_check(n_centre: int = 3000, n_free: int = 1500, seed: int = 0) -> str:
    """Check the float and exact tests; raises ``AssertionError`` on any disagreement.

    * on segments between cell centres both must agree with bcaco's exact centre kernel, for both rules;
    * on segments between random points (including points on grid lines and corners) the float test
      must agree with the exact one.
    """
    from bcaco.geometry import segment_free_kernel

    rng = np.random.default_rng(seed)
    checked = 0
    for side, density in ((12, 0.3), (25, 0.2), (40, 0.45)):
        occ = rng.random((side, side)) < density
        for _ in range(n_centre // 3):
            r0, c0, r1, c1 = (int(v) for v in rng.integers(0, side, 4))
            a, b = (c0 + 0.5, r0 + 0.5), (c1 + 0.5, r1 + 0.5)
            for strict in (0, 1):
                want = bool(segment_free_kernel(occ, r0, c0, r1, c1, strict))
                fast = bool(segment_free_xy(occ, a[0], a[1], b[0], b[1], strict))
                exact = segment_free_exact(occ, a, b, strict)
                assert fast == want == exact, ("centre", side, (r0, c0), (r1, c1), strict, want, fast, exact)
                checked += 1
        for _ in range(n_free // 3):
            # a quarter of the coordinates on grid lines, to exercise touching and grazing
            pts = rng.random(4) * side
            snap = rng.random(4) < 0.25
            pts[snap] = np.round(pts[snap])
            x0, y0, x1, y1 = (float(v) for v in pts)
            for strict in (0, 1):
                fast = bool(segment_free_xy(occ, x0, y0, x1, y1, strict))
                exact = segment_free_exact(occ, (x0, y0), (x1, y1), strict)
                assert fast == exact, ("free", side, (x0, y0), (x1, y1), strict, fast, exact)
                checked += 1
    return (
        f"float segment test = exact rational test = bcaco's centre kernel on {checked} segment/rule pairs "
        f"({n_centre} centre-to-centre, {n_free} between arbitrary points)"
    )


if __name__ == "__main__":
    print(self_check())
