"""Collision test for segments between arbitrary float points (a smoothed trajectory's polyline, a
sampling planner's motion).

:func:`bcaco.geometry.segment_free_kernel` decides centre-to-centre segments exactly with integers. A
smoothed trajectory's vertices are floats, so this module tests each segment of the polyline against the
obstacle squares with Liang–Barsky clipping in floating point, *conservatively* (SPEC §1 rules):

* ``strict`` (closed squares): a segment collides iff it meets an obstacle square grown by ``eps``
  (default :data:`EPS` = 1e-9 grid units) on every side. A touch within ``eps`` counts as a collision, so
  a segment reported free keeps a clearance of more than ``eps`` from every obstacle.
* ``touch`` (open interiors): a segment collides iff it meets the obstacle square grown by ``eps`` — as
  under ``strict`` — *unless* the contact is a corner passage the original path made: it enters the
  square shrunk by ``eps`` nowhere (penetration ≤ ``eps``) and passes within ``eps`` of a corner of the
  square that is a lattice point the original centre-to-centre path passes through exactly (computed
  with integers by :func:`~.segment.mark_path_lattice_points`). Grazing an obstacle's edge, or a corner
  point the original path did not pass, counts as a collision.

The exact answer can differ from this one only inside the ``eps`` band: every segment that collides
exactly is reported as colliding, except a penetration of at most ``eps`` at a corner point the original
path passes (the unavoidable float rounding of a polyline through such a point), and a segment reported
colliding comes within ``eps`` of an obstacle. Cells outside the map count as obstacles.

For centre-to-centre segments on maps of side ≤ 10⁴ the answers equal the exact ones (a centre segment
that is free under ``strict`` keeps a clearance of at least ``1/(4·length)``, far above ``eps``); the
tests prove the agreement against the exact ``fractions.Fraction`` references.

Two options change these rules, for callers that validate a planner's motions rather than a trajectory
(``benchmarks/_segment.py``, with ``eps=0`` there, so the test is plain float Liang–Barsky clipping):

* ``outside="free"``: cells outside the map are not obstacles (default ``"obstacle"``);
* ``graze="free"`` (``touch`` only; ignored under ``strict``): a segment collides iff it meets the *open*
  obstacle square shrunk by ``eps`` — grazing an edge or passing any corner is free, and ``allowed`` plays
  no part (default ``"collision"``, the rules above).

The cells a segment can meet are visited column by column (a supercover sweep, padded by one cell and
widened by at least :data:`SWEEP_PAD`), so the cost is proportional to the number of cells near the segment,
not to its bounding box.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import InputError
from .segment import rule_code

#: Tolerance in grid units: a contact within this distance counts as a collision (see the module doc).
EPS = 1e-9
#: The sweep's least widening (grid units), whatever ``eps``: it only adds squares to clip against.
SWEEP_PAD = 1e-9
OUTSIDE = ("obstacle", "free")
GRAZE = ("collision", "free")


@njit(cache=True, nogil=True)
def _clip(x0, y0, dx, dy, xmin, xmax, ymin, ymax, open_box=False):
    """Liang–Barsky: does ``(x0, y0) + t·(dx, dy)``, ``t ∈ [0, 1]``, meet the closed box (the open one if
    ``open_box``)?"""
    t0 = 0.0
    t1 = 1.0
    for k in range(4):
        if k == 0:
            p = -dx
            q = x0 - xmin
        elif k == 1:
            p = dx
            q = xmax - x0
        elif k == 2:
            p = -dy
            q = y0 - ymin
        else:
            p = dy
            q = ymax - y0
        if p == 0.0:
            if q < 0.0 or (open_box and q == 0.0):
                return False
        else:
            r = q / p
            if p < 0.0:
                if r > t0:
                    t0 = r
            elif r < t1:
                t1 = r
            if t0 > t1:
                return False
    return t0 < t1 if open_box else t0 <= t1


@njit(cache=True, nogil=True)
def _point_segment_dist(px, py, x0, y0, dx, dy):
    ll = dx * dx + dy * dy
    t = 0.0
    if ll > 0.0:
        t = ((px - x0) * dx + (py - y0) * dy) / ll
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    ex = x0 + t * dx - px
    ey = y0 + t * dy - py
    return math.sqrt(ex * ex + ey * ey)


@njit(cache=True, nogil=True)
def _square_collides(occ, allowed, r, c, x0, y0, dx, dy, strict, eps, outside_free, graze_free):
    """Does the segment collide with cell ``(r, c)`` (an obstacle, or outside the map)?"""
    h, w = occ.shape
    if 0 <= r < h and 0 <= c < w:
        if not occ[r, c]:
            return False
    elif outside_free:
        return False
    if graze_free and not strict:  # only the open interior (shrunk by eps) counts
        return _clip(x0, y0, dx, dy, c + eps, c + 1.0 - eps, r + eps, r + 1.0 - eps, True)
    if not _clip(x0, y0, dx, dy, c - eps, c + 1.0 + eps, r - eps, r + 1.0 + eps):
        return False
    if strict:
        return True
    if _clip(x0, y0, dx, dy, c + eps, c + 1.0 - eps, r + eps, r + 1.0 - eps):
        return True  # penetrates the open interior by more than eps
    for cy in range(r, r + 2):
        for cx in range(c, c + 2):
            if 0 <= cy < allowed.shape[0] and 0 <= cx < allowed.shape[1] and allowed[cy, cx]:
                if _point_segment_dist(float(cx), float(cy), x0, y0, dx, dy) <= eps:
                    return False  # a corner passage of the original path, within tolerance
    return True


@njit(cache=True, nogil=True)
def segment_collides_kernel(occ, allowed, x0, y0, x1, y1, strict, eps, outside_free=False, graze_free=False):
    """True iff the segment ``(x0, y0)–(x1, y1)`` (grid units) collides (see the module doc).

    ``occ``: (H, W) booleans, True = obstacle. ``allowed``: (H+1, W+1) booleans indexed ``[y, x]``, the
    lattice points where a ``touch`` corner passage is permitted (ignored under ``strict``).
    ``outside_free`` / ``graze_free``: the options ``outside="free"`` / ``graze="free"``.
    """
    dx = x1 - x0
    dy = y1 - y0
    xa = min(x0, x1)
    xb = max(x0, x1)
    pad = max(eps, SWEEP_PAD)
    c_lo = int(math.floor(xa - pad)) - 1
    c_hi = int(math.floor(xb + pad))
    for c in range(c_lo, c_hi + 1):
        # the part of the segment whose x lies in this column's grown extent [c - pad, c + 1 + pad]
        xl = max(xa, c - pad)
        xr = min(xb, c + 1.0 + pad)
        if xl > xr:
            continue
        if dx == 0.0:
            ya = min(y0, y1)
            yb = max(y0, y1)
        else:
            ta = min(max((xl - x0) / dx, 0.0), 1.0)
            tb = min(max((xr - x0) / dx, 0.0), 1.0)
            ya = min(y0 + ta * dy, y0 + tb * dy)
            yb = max(y0 + ta * dy, y0 + tb * dy)
        r_lo = int(math.floor(ya - 2.0 * pad)) - 1
        r_hi = int(math.floor(yb + 2.0 * pad))
        for r in range(r_lo, r_hi + 1):
            if _square_collides(occ, allowed, r, c, x0, y0, dx, dy, strict, eps, outside_free, graze_free):
                return True
    return False


@njit(cache=True, nogil=True)
def polyline_first_collision_kernel(occ, allowed, xs, ys, strict, eps, outside_free=False, graze_free=False):
    """Index ``k`` of the first colliding segment ``(xs[k], ys[k]) → (xs[k+1], ys[k+1])``, or ``-1``."""
    for k in range(xs.shape[0] - 1):
        x0, y0, x1, y1 = xs[k], ys[k], xs[k + 1], ys[k + 1]
        if segment_collides_kernel(occ, allowed, x0, y0, x1, y1, strict, eps, outside_free, graze_free):
            return k
    return -1


def _option(name: str, value, valid: tuple[str, str]) -> bool:
    """``valid[1]`` → True, ``valid[0]`` → False; anything else is an :class:`InputError`."""
    if value not in valid:
        raise InputError(f"unknown {name} {value!r}; valid: {', '.join(valid)}")
    return value == valid[1]


def _prepare(occupancy, collision: str, allowed, outside: str, graze: str):
    occ = np.ascontiguousarray(np.asarray(occupancy, dtype=bool))
    if occ.ndim != 2:
        raise InputError(f"occupancy must be 2-D, got shape {occ.shape}")
    strict = rule_code(collision)
    h, w = occ.shape
    if allowed is None:
        allowed = np.zeros((h + 1, w + 1), dtype=bool)
    else:
        allowed = np.ascontiguousarray(np.asarray(allowed, dtype=bool))
        if allowed.shape != (h + 1, w + 1):
            raise InputError(f"allowed lattice points must have shape {(h + 1, w + 1)}, got {allowed.shape}")
    return occ, strict, allowed, _option("outside", outside, OUTSIDE), _option("graze", graze, GRAZE)


def segment_collides(
    occupancy,
    p,
    q,
    collision: str = "strict",
    allowed=None,
    eps: float = EPS,
    *,
    outside: str = "obstacle",
    graze: str = "collision",
) -> bool:
    """Does the segment between the points ``p = (x, y)`` and ``q`` collide under ``collision``?

    ``allowed`` (``touch`` only): boolean ``(H+1, W+1)`` array ``[y, x]`` of lattice points where a
    corner passage is permitted, e.g. :func:`~.segment.lattice_points` of the original path; default none.
    ``outside`` and ``graze``: see the module doc.

    >>> import numpy as np
    >>> from bcaco.geometry import lattice_points
    >>> occ = np.array([[0, 1], [1, 0]], dtype=bool)
    >>> segment_collides(occ, (0.5, 0.5), (1.5, 1.5), "strict")
    True
    >>> segment_collides(occ, (0.5, 0.5), (1.5, 1.5), "touch", lattice_points([(0, 0), (1, 1)], occ.shape))
    False
    >>> segment_collides(occ, (0.5, 0.5), (1.5, 1.5), "touch", graze="free")
    False
    """
    occ, strict, allowed, outside_free, graze_free = _prepare(occupancy, collision, allowed, outside, graze)
    x0, y0, x1, y1 = float(p[0]), float(p[1]), float(q[0]), float(q[1])
    return bool(
        segment_collides_kernel(occ, allowed, x0, y0, x1, y1, strict, float(eps), outside_free, graze_free)
    )


def polyline_first_collision(
    occupancy,
    points,
    collision: str = "strict",
    allowed=None,
    eps: float = EPS,
    *,
    outside: str = "obstacle",
    graze: str = "collision",
) -> int:
    """Index ``k`` of the first segment ``points[k] → points[k+1]`` (``(x, y)`` rows) that collides, or
    ``-1``. A single point is tested as a zero-length segment (``0`` if it collides)."""
    occ, strict, allowed, outside_free, graze_free = _prepare(occupancy, collision, allowed, outside, graze)
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) == 0:
        return -1
    if len(pts) == 1:
        pts = np.vstack([pts, pts])
    xs = np.ascontiguousarray(pts[:, 0])
    ys = np.ascontiguousarray(pts[:, 1])
    return int(
        polyline_first_collision_kernel(occ, allowed, xs, ys, strict, float(eps), outside_free, graze_free)
    )


def polyline_free(
    occupancy,
    points,
    collision: str = "strict",
    allowed=None,
    eps: float = EPS,
    *,
    outside: str = "obstacle",
    graze: str = "collision",
) -> bool:
    """True iff no segment of the polyline ``points`` collides (see :func:`polyline_first_collision`)."""
    return (
        polyline_first_collision(occupancy, points, collision, allowed, eps, outside=outside, graze=graze) < 0
    )
