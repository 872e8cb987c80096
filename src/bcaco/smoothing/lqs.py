"""The LQ-S corner of the paper's §IV (eqs. 12–14, Fig. 4), as SPEC §3 fixes it.

At a turning point ``F`` with neighbours ``P`` (before) and ``N`` (after)::

    u1 = unit(P − F),  u2 = unit(N − F),  θ = half the angle between u1 and u2
    Q2 = F + X·u1,  Q4 = F + X·u2,  Q3 = (Q2 + Q4)/2           (eq. 14a; |Q2Q3| = X·sin θ, eq. 14c)
    Q1 = Q2 + X·sin θ·u1,  Q5 = Q4 + X·sin θ·u2                 (eq. 14b: |Q1Q2| = |Q2Q3|)

and the corner is replaced by the clamped quadratic B-spline on Q1..Q5 with knots
``(0, 0, 0, 1/3, 2/3, 1, 1, 1)`` (eqs. 12–13), evaluated with :class:`scipy.interpolate.BSpline`. The
curve starts at Q1 heading along ``Q2 − Q1 = −u1`` (the incoming segment's direction) and ends at Q5
heading along ``u2`` (the outgoing one), so it joins the straight segments with a continuous tangent;
it lies in the triangle ``Q1 F Q5`` (convex hull of its control polygon). At ``u = 1/2`` it passes
through Q3 (``B(1/2) = (1/8, 3/4, 1/8)`` on Q2, Q3, Q4 and Q3 is their midpoint); being convex and
turning by less than 180°, its distance from each leg grows monotonically towards Q3, so its largest
distance from the path is that of Q3, ``X·sin θ·cos θ ≤ X/2``. It reaches ``X·(1 + sin θ)`` along each
segment from ``F``: :func:`corner_reach`. Its length is at most that of its control polygon, ``4X·sin θ``,
which is at most ``2X·(1 + sin θ)``, the stretch of path it replaces.

The curve is linear in its control points, ``C(u) = B(u)·Q``; the basis matrices ``B``, ``B'`` and
``B''`` at the sample parameters come from scipy once per sample count (:func:`basis`).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

#: Knot vector of the clamped quadratic B-spline on five control points (SPEC §3).
KNOTS = (0.0, 0.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0, 1.0, 1.0)
DEGREE = 2


def corner_frame(p, f, n) -> tuple[np.ndarray, np.ndarray, float]:
    """``(u1, u2, θ)`` at the turning point ``f`` between ``p`` and ``n`` (points ``(x, y)``).

    θ is half the angle between ``u1 = unit(p − f)`` and ``u2 = unit(n − f)``: 90° on a straight line,
    45° at a right-angle corner, → 0 at a reversal.
    """
    p, f, n = (np.asarray(v, dtype=float) for v in (p, f, n))
    a = p - f
    b = n - f
    u1 = a / math.hypot(a[0], a[1])
    u2 = b / math.hypot(b[0], b[1])
    # the angle from atan2 of cross and dot is accurate at every angle (acos is not near 0 and 180°)
    angle = math.atan2(abs(u1[0] * u2[1] - u1[1] * u2[0]), float(u1 @ u2))
    return u1, u2, 0.5 * angle


def corner_reach(theta: float) -> float:
    """How far along each segment from ``F`` the corner's curve reaches, per unit of ``X``: ``1 + sin θ``."""
    return 1.0 + math.sin(theta)


def control_points(p, f, n, x_safe: float) -> np.ndarray:
    """The five control points ``Q1..Q5`` of eq. (14) as a ``(5, 2)`` array of ``(x, y)``."""
    u1, u2, theta = corner_frame(p, f, n)
    f = np.asarray(f, dtype=float)
    s = math.sin(theta)
    q2 = f + x_safe * u1
    q4 = f + x_safe * u2
    q3 = 0.5 * (q2 + q4)
    q1 = q2 + x_safe * s * u1
    q5 = q4 + x_safe * s * u2
    return np.array([q1, q2, q3, q4, q5])


@lru_cache(maxsize=16)
def basis(samples: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(u, B, B', B'')`` for ``samples`` parameters ``u`` evenly spaced on [0, 1] (read-only arrays).

    ``B[i, j]`` is the j-th quadratic basis function (eq. 13, knots :data:`KNOTS`) at ``u[i]``, so the
    curve at the samples is ``B @ Q``. Computed by :class:`scipy.interpolate.BSpline` with identity
    coefficients.
    """
    from scipy.interpolate import BSpline  # here: scipy.interpolate costs cold start; only smoothing needs it

    u = np.linspace(0.0, 1.0, int(samples))
    spline = BSpline(np.asarray(KNOTS), np.eye(5), DEGREE, extrapolate=False)
    b0, b1, b2 = (np.asarray(m) for m in (spline(u), spline.derivative(1)(u), spline.derivative(2)(u)))
    for a in (u, b0, b1, b2):
        a.setflags(write=False)
    return u, b0, b1, b2


def corner_curve(q: np.ndarray, samples: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Samples of the corner's B-spline on control points ``q`` (5, 2): ``(points, d1, d2)``, each
    ``(samples, 2)``: positions and first and second derivatives with respect to ``u``. The first point
    is exactly ``Q1`` and the last exactly ``Q5`` (clamped knots)."""
    _u, b0, b1, b2 = basis(samples)
    pts = b0 @ q
    pts[0] = q[0]  # the clamped spline interpolates its end control points; make it exact
    pts[-1] = q[-1]
    return pts, b1 @ q, b2 @ q


def spans(q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The curve's three knot spans as quadratic Bézier control points ``(A, B, C)``.

    For knots ``(0, 0, 0, 1/3, 2/3, 1, 1, 1)`` the spans meet at ``(Q2 + Q3)/2`` (u = 1/3) and
    ``(Q3 + Q4)/2`` (u = 2/3). Because eq. (14) puts Q3 on the segment Q2Q4, the middle span is the
    straight piece between those two points (curvature 0): the LQ-S curve is two parabolic arcs joined
    by a short straight stretch through Q3, and its curvature jumps at the knots (the spline is C¹).
    """
    q = np.asarray(q, dtype=float)
    m23 = 0.5 * (q[1] + q[2])
    m34 = 0.5 * (q[2] + q[3])
    return [(q[0], q[1], m23), (m23, q[2], m34), (m34, q[3], q[4])]


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _bezier_curvature(a, b, c, s: float) -> float:
    """Signed curvature of the quadratic Bézier ``(a, b, c)`` at ``s ∈ [0, 1]`` (independent of the
    parameter's scale, so the same as with respect to u)."""
    d = a - 2.0 * b + c
    v = (b - a) + s * d  # B'(s) / 2
    speed = math.hypot(v[0], v[1])
    cross = _cross(b - a, c - b)  # B' x B'' / 4, the same for every s
    if speed == 0.0:
        return math.inf if cross != 0.0 else 0.0
    return cross / (2.0 * speed**3)


def knot_curvature(q: np.ndarray) -> tuple[tuple[float, float], tuple[float, float]]:
    """One-sided curvatures ``((left, right) at u = 1/3, (left, right) at u = 2/3)``."""
    sp = spans(q)
    return (
        (_bezier_curvature(*sp[0], 1.0), _bezier_curvature(*sp[1], 0.0)),
        (_bezier_curvature(*sp[1], 1.0), _bezier_curvature(*sp[2], 0.0)),
    )


def max_curvature(q: np.ndarray) -> float:
    """The exact maximum of |curvature| over the curve, one-sided limits at the knots included.

    On a quadratic Bézier span ``B' × B''`` is constant, so |curvature| peaks where ``|B'|`` is smallest,
    at ``s* = clamp(−(B − A)·D / |D|², 0, 1)`` with ``D = A − 2B + C``.
    """
    best = 0.0
    for a, b, c in spans(q):
        d = a - 2.0 * b + c
        dd = float(d @ d)
        s = 0.0 if dd == 0.0 else min(max(-float((b - a) @ d) / dd, 0.0), 1.0)
        best = max(best, abs(_bezier_curvature(a, b, c, s)))
    return best


def fix_knot_samples(q: np.ndarray, samples: int, kappa: np.ndarray) -> np.ndarray:
    """``kappa`` (curvature at the :func:`basis` samples) with the samples that fall on a knot given the
    one-sided value of larger magnitude (scipy evaluates a knot on its right-hand span)."""
    u = basis(samples)[0]
    out = np.array(kappa, dtype=float)
    for knot, (left, right) in zip((1.0 / 3.0, 2.0 / 3.0), knot_curvature(q), strict=True):
        hit = np.flatnonzero(np.abs(u - knot) <= 1e-12)
        out[hit] = left if abs(left) >= abs(right) else right
    return out


def lqs_spline(q: np.ndarray):
    """The corner's :class:`scipy.interpolate.BSpline` on control points ``q`` (for plots and checks)."""
    from scipy.interpolate import BSpline  # here: scipy.interpolate costs cold start; only smoothing needs it

    return BSpline(np.asarray(KNOTS), np.asarray(q, dtype=float), DEGREE)
