"""The traditional global B-spline of the paper's Fig. 5 (SPEC §3 ``"bspline"``).

Every path vertex is a control point of one clamped B-spline of degree ``min(3, n − 1)`` with uniform
interior knots: it starts at the first vertex, ends at the last, and is pulled towards — not through —
the vertices in between, so it cuts corners more the further apart the vertices are. This is the
comparison the paper draws against LQ-S; it is not repaired when it collides.
"""

from __future__ import annotations

import numpy as np


def clamped_knots(n: int, degree: int) -> np.ndarray:
    """Knot vector of a clamped B-spline on ``n`` control points: ``degree + 1`` zeros, uniform interior
    knots, ``degree + 1`` ones."""
    inner = np.linspace(0.0, 1.0, n - degree + 1)[1:-1]
    return np.concatenate([np.zeros(degree + 1), inner, np.ones(degree + 1)])


def global_bspline(control: np.ndarray, degree: int = 3):
    """The clamped :class:`scipy.interpolate.BSpline` on ``control`` (``(n, 2)`` points, ``n ≥ 2``);
    the degree is lowered to ``n − 1`` when there are too few points."""
    from scipy.interpolate import BSpline  # here: scipy.interpolate costs cold start; only smoothing needs it

    q = np.asarray(control, dtype=float).reshape(-1, 2)
    k = int(min(degree, len(q) - 1))
    return BSpline(clamped_knots(len(q), k), q, k)


def sample_global(control: np.ndarray, samples_per_span: int = 24, degree: int = 3):
    """Samples of :func:`global_bspline`: ``(points, d1, d2)`` at ``samples_per_span`` parameters per
    control-polygon leg, ends exactly at the first and last control points."""
    q = np.asarray(control, dtype=float).reshape(-1, 2)
    spline = global_bspline(q, degree)
    m = max(2, samples_per_span * (len(q) - 1) + 1)
    u = np.linspace(0.0, 1.0, m)
    pts = spline(u)
    pts[0] = q[0]
    pts[-1] = q[-1]
    return pts, spline.derivative(1)(u), spline.derivative(2)(u) if spline.k >= 2 else np.zeros_like(pts)
