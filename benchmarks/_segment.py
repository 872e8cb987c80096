"""Segments between arbitrary points against the obstacle squares, for planners that do not move between
cell centres (OMPL's sampling planners in ``peers.py``).

bcaco's own test (:func:`bcaco.geometry.segment_free_kernel`) is exact but only takes segments between cell
centres. Here a segment joins two points ``(x, y)`` in grid units; cell ``(r, c)`` is the square
``[c, c+1] x [r, r+1]`` (SPEC §1). The rules are bcaco's:

* ``strict`` (1): the segment must not meet any obstacle square, squares closed;
* ``touch`` (0): it must not enter the open interior of any obstacle square.

Squares outside the map are not obstacles (OMPL's state space is the map's box). Two implementations:

* :func:`segment_free_xy` — bcaco's float polyline test (:mod:`bcaco.geometry.polyline`) with this
  validator's rules: ``eps=0``, ``outside="free"``, ``graze="free"`` (plain float Liang–Barsky clipping,
  squares closed for ``strict`` and open for ``touch``); this is the motion validator OMPL calls millions
  of times when bcaco's default test does not agree with the centre kernel (``peers.float_segment_tests``);
* :func:`segment_free_exact` — the same in exact rational arithmetic (every float is a rational); used to
  re-validate returned paths and to check the fast one (:func:`self_check`).

    .venv/bin/python benchmarks/_segment.py      # runs the self-check
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from numba import njit

from bcaco.geometry.polyline import segment_collides_kernel

#: ``allowed`` lattice points: unused under these rules (``graze="free"``; ``strict`` ignores them).
_NO_ALLOWED = np.zeros((0, 0), dtype=np.bool_)


@njit(cache=True, nogil=True)
def segment_free_xy(occ, x0, y0, x1, y1, strict):
    """True iff the segment ``(x0, y0)–(x1, y1)`` (grid units) is free of the obstacles of ``occ``.

    A degenerate segment (one point) tests the point. Squares outside the map are not obstacles.
    """
    return not segment_collides_kernel(occ, _NO_ALLOWED, x0, y0, x1, y1, strict, 0.0, True, True)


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
