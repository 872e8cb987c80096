"""The float segment kernel of :mod:`bcaco.geometry.polyline` against exact references.

* Centre-to-centre segments: it agrees with ``tests/helpers.py::reference_segment_free`` (Fraction
  clipping) under both rules — under ``touch`` given the lattice points the segment itself passes.
* Random float segments (many built to hit ties: endpoints on grid lines and lattice points, segments
  along edges and through corners): compared with exact ``fractions.Fraction`` Liang–Barsky clipping
  (``tests/helpers.py::segment_meets_box``).
  Conservative: an exact collision is always reported; a reported collision comes within ``eps`` of an
  obstacle; under ``touch`` a reported-free segment penetrates no obstacle by more than ``eps`` and only
  near an allowed lattice point.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bcaco.errors import InputError
from bcaco.geometry import EPS, lattice_points, polyline_first_collision, polyline_free, segment_collides
from tests.helpers import cells, free_cells, grids, reference_segment_free, segment_meets_box

MORE = settings(max_examples=3 * settings().max_examples)


# -- exact references --------------------------------------------------------------------------------


def obstacle_boxes(occ, ring: bool = True):
    """Every obstacle square as ``(r, c)``, with a ring of out-of-map cells (obstacles for the kernel
    unless ``outside="free"``; left out when ``ring`` is false)."""
    h, w = occ.shape
    for r in range(-1, h + 1):
        for c in range(-1, w + 1):
            if (ring and not (0 <= r < h and 0 <= c < w)) or (0 <= r < h and 0 <= c < w and occ[r, c]):
                yield r, c


def exact_hits(occ, p, q, mode: str, grow: Fraction = Fraction(0), ring: bool = True):
    """The obstacle squares (grown by ``grow``, negative = shrunk) the segment meets exactly."""
    p0 = (Fraction(p[0]), Fraction(p[1]))
    p1 = (Fraction(q[0]), Fraction(q[1]))
    d = (p1[0] - p0[0], p1[1] - p0[1])
    out = []
    for r, c in obstacle_boxes(occ, ring):
        lo = (Fraction(c) - grow, Fraction(r) - grow)
        hi = (Fraction(c + 1) + grow, Fraction(r + 1) + grow)
        if segment_meets_box(p0, d, lo, hi, mode == "closed"):
            out.append((r, c))
    return out


def near_allowed_corner(p, q, r, c, allowed, tol: Fraction) -> bool:
    """Exact: does the segment pass within ``tol`` of a corner of square (r, c) marked in ``allowed``?"""
    p0 = (Fraction(p[0]), Fraction(p[1]))
    d = (Fraction(q[0]) - p0[0], Fraction(q[1]) - p0[1])
    ll = d[0] ** 2 + d[1] ** 2
    for y in (r, r + 1):
        for x in (c, c + 1):
            if not (0 <= y < allowed.shape[0] and 0 <= x < allowed.shape[1] and allowed[y, x]):
                continue
            t = Fraction(0) if ll == 0 else min(max(((x - p0[0]) * d[0] + (y - p0[1]) * d[1]) / ll, 0), 1)
            ex, ey = p0[0] + t * d[0] - x, p0[1] + t * d[1] - y
            if ex * ex + ey * ey <= tol * tol:
                return True
    return False


# -- centre-to-centre segments: the exact integer reference ---------------------------------------------


@st.composite
def grid_and_pairs(draw, n_pairs: int = 8):
    occ = draw(grids(1, 12, 0.5))
    free = free_cells(occ)
    any_cell = cells(occ.shape)
    one = st.one_of(st.sampled_from(free), any_cell) if free else any_cell
    return occ, draw(st.lists(st.tuples(one, one), min_size=1, max_size=n_pairs))


def centre(cell):
    return (cell[1] + 0.5, cell[0] + 0.5)


@MORE
@given(grid_and_pairs())
def test_centre_segments_match_the_integer_reference(case):
    occ, pairs = case
    for a, b in pairs:
        for rule in ("strict", "touch"):
            ref_free = reference_segment_free(occ, a, b, rule)
            allowed = lattice_points([a, b], occ.shape)
            assert (not segment_collides(occ, centre(a), centre(b), rule, allowed)) == ref_free, (a, b, rule)
            # without the allowance touch is conservative: free implies free
            if not segment_collides(occ, centre(a), centre(b), "touch"):
                assert ref_free
        # strict ignores the allowance
        assert segment_collides(occ, centre(a), centre(b), "strict", lattice_points([a, b], occ.shape)) == (
            not reference_segment_free(occ, a, b, "strict")
        )


@given(grid_and_pairs(4))
def test_lattice_points_are_exactly_those_on_the_segment(case):
    occ, pairs = case
    h, w = occ.shape
    for a, b in pairs:
        got = lattice_points([a, b], occ.shape)
        # doubled coordinates: centre 2c+1, lattice point 2x; on the segment iff collinear and between
        x0, y0, x1, y1 = 2 * a[1] + 1, 2 * a[0] + 1, 2 * b[1] + 1, 2 * b[0] + 1
        want = np.zeros((h + 1, w + 1), dtype=bool)
        for y in range(h + 1):
            for x in range(w + 1):
                X, Y = 2 * x, 2 * y
                on = (x1 - x0) * (Y - y0) - (y1 - y0) * (X - x0) == 0
                between = min(x0, x1) <= X <= max(x0, x1) and min(y0, y1) <= Y <= max(y0, y1)
                want[y, x] = on and between and (a != b)
        assert np.array_equal(got, want), (a, b)


def test_polyline_index_and_touch_corner_passage():
    occ = np.array([[0, 1, 0], [1, 0, 0], [0, 0, 0]], dtype=bool)
    path = [(0, 0), (1, 1), (2, 2)]
    pts = [centre(c) for c in path]
    assert polyline_first_collision(occ, pts, "strict") == 0
    assert polyline_first_collision(occ, pts, "touch") == 0  # conservative without the allowance
    assert polyline_first_collision(occ, pts, "touch", lattice_points(path, occ.shape)) == -1
    # the same passage with float endpoints that miss the lattice point (1, 1) by rounding still passes ...
    assert not segment_collides(
        occ, (0.5 + 1e-15, 0.5), (1.5, 1.5 + 1e-15), "touch", lattice_points(path, (3, 3))
    )
    # ... but a real cut into the obstacle (1e-6 deep) does not
    assert segment_collides(occ, (0.5 + 1e-6, 0.5), (1.5, 1.5 - 1e-6), "touch", lattice_points(path, (3, 3)))
    # grazing an edge: a collision under strict, and (conservatively) under touch too
    edge = np.zeros((3, 3), dtype=bool)
    edge[1, 1] = True
    assert segment_collides(edge, (0.2, 1.0), (2.8, 1.0), "strict")
    assert segment_collides(edge, (0.2, 1.0), (2.8, 1.0), "touch")
    assert not segment_collides(edge, (0.2, 1.0 - 2e-9), (2.8, 1.0 - 2e-9), "strict")
    assert segment_collides(edge, (0.2, 1.0 - 0.5e-9), (2.8, 1.0 - 0.5e-9), "strict")  # within eps
    # leaving the map collides; a single point is tested as a zero-length segment
    assert segment_collides(edge, (0.5, 0.5), (-0.5, 0.5), "touch")
    assert polyline_first_collision(edge, [(1.5, 1.5)], "touch") == 0
    assert polyline_first_collision(edge, [(0.5, 0.5)], "touch") == -1


# -- random float segments: exact Fraction clipping -----------------------------------------------------


def coord(limit: int):
    """A coordinate in [0, limit]: often an integer or a short binary fraction (ties), else any float."""
    return st.one_of(
        st.integers(0, limit).map(float),
        st.integers(0, 8 * limit).map(lambda k: k / 8),
        st.floats(0, limit, allow_nan=False),
    )


@st.composite
def float_case(draw):
    occ = draw(grids(1, 8, 0.5))
    h, w = occ.shape
    kind = draw(st.sampled_from(["any", "through_lattice", "along_line"]))
    if kind == "any":
        p = (draw(coord(w)), draw(coord(h)))
        q = (draw(coord(w)), draw(coord(h)))
    elif kind == "through_lattice":  # a segment through a lattice point, symmetric about it
        L = (draw(st.integers(0, w)), draw(st.integers(0, h)))
        d = (draw(st.integers(-8, 8)) / 8, draw(st.integers(-8, 8)) / 8)
        p, q = (L[0] - d[0], L[1] - d[1]), (L[0] + d[0], L[1] + d[1])
    elif draw(st.booleans()):  # along a horizontal grid line
        y = float(draw(st.integers(0, h)))
        p, q = (draw(coord(w)), y), (draw(coord(w)), y)
    else:  # along a vertical grid line
        x = float(draw(st.integers(0, w)))
        p, q = (x, draw(coord(h))), (x, draw(coord(h)))
    allowed = np.zeros((h + 1, w + 1), dtype=bool)
    for _ in range(draw(st.integers(0, 4))):
        allowed[draw(st.integers(0, h)), draw(st.integers(0, w))] = True
    return occ, p, q, allowed


@MORE
@given(float_case())
def test_float_segments_against_exact_clipping(case):
    occ, p, q, allowed = case
    eps = Fraction(EPS)
    slack = Fraction(1, 10**12)  # float rounding inside the kernel's own clipping
    strict = segment_collides(occ, p, q, "strict")
    # strict: exact closed contact => reported; reported => exact contact with the squares grown by eps
    if exact_hits(occ, p, q, "closed"):
        assert strict
    if strict:
        assert exact_hits(occ, p, q, "closed", eps + slack)
    # touch without allowance: exact interior entry => reported; reported => within eps (as strict)
    touch = segment_collides(occ, p, q, "touch")
    if exact_hits(occ, p, q, "open"):
        assert touch
    assert touch == strict
    # touch with allowed corners: reported free => no square entered deeper than eps, and every square whose
    # open interior is entered (or closed square met) is passed within eps of one of its allowed corners
    free = not segment_collides(occ, p, q, "touch", allowed)
    if free:
        assert not exact_hits(occ, p, q, "closed", -(eps + slack))
        for r, c in exact_hits(occ, p, q, "closed"):
            assert near_allowed_corner(p, q, r, c, allowed, eps + slack), (r, c)
    else:
        assert strict  # the allowance only ever frees segments


def test_outside_and_graze_options():
    edge = np.zeros((3, 3), dtype=bool)
    edge[1, 1] = True
    along = ((0.2, 1.0), (2.8, 1.0))  # along the top edge of the obstacle (1, 1)
    assert segment_collides(edge, *along, "touch")
    assert not segment_collides(edge, *along, "touch", graze="free")
    assert segment_collides(edge, *along, "strict", graze="free")  # ignored under strict
    # a corner passage is free under graze="free" without any allowed lattice point
    diag = np.array([[0, 1], [1, 0]], dtype=bool)
    assert not segment_collides(diag, (0.5, 0.5), (1.5, 1.5), "touch", graze="free")
    assert segment_collides(diag, (0.5, 0.5), (1.5, 1.5), "strict", graze="free")
    # a real cut is a collision; a penetration within eps is not, unless eps = 0
    assert segment_collides(edge, (0.2, 1.0 + 1e-6), (2.8, 1.0 + 1e-6), "touch", graze="free")
    assert not segment_collides(edge, (0.2, 1.0 + 0.5e-9), (2.8, 1.0 + 0.5e-9), "touch", graze="free")
    assert segment_collides(edge, (0.2, 1.0 + 0.5e-9), (2.8, 1.0 + 0.5e-9), "touch", eps=0.0, graze="free")
    # outside the map: an obstacle by default, free with outside="free" (obstacles inside still count)
    for rule in ("strict", "touch"):
        assert segment_collides(edge, (0.5, 0.5), (-0.5, 0.5), rule)
        assert not segment_collides(edge, (0.5, 0.5), (-0.5, 0.5), rule, outside="free")
        assert not segment_collides(edge, (-3.0, -2.0), (-1.0, 9.0), rule, outside="free")
        assert segment_collides(edge, (-0.5, 1.5), (3.5, 1.5), rule, outside="free")
        out_and_in = [(0.5, 0.5), (-0.5, 0.5), (1.5, 1.5)]
        assert polyline_first_collision(edge, out_and_in, rule, outside="free") == 1
    with pytest.raises(InputError, match="unknown outside"):
        segment_collides(edge, (0.5, 0.5), (1.5, 0.5), outside="nowhere")
    with pytest.raises(InputError, match="unknown graze"):
        polyline_free(edge, [(0.5, 0.5), (1.5, 0.5)], graze=True)


@MORE
@given(float_case())
def test_plain_clipping_options_against_exact_clipping(case):
    """``eps=0, outside="free", graze="free"`` (the benchmark's motion validator): plain float clipping of
    the map's obstacle squares, closed under strict and open under touch, up to float rounding."""
    occ, p, q, allowed = case
    slack = Fraction(1, 10**12)
    for rule, mode in (("strict", "closed"), ("touch", "open")):
        got = segment_collides(occ, p, q, rule, None, 0.0, outside="free", graze="free")
        assert got == segment_collides(occ, p, q, rule, allowed, 0.0, outside="free", graze="free")
        if exact_hits(occ, p, q, mode, -slack, ring=False):
            assert got, rule
        if got:
            assert exact_hits(occ, p, q, mode, slack, ring=False), rule


@pytest.mark.parametrize("n", [1, 3])
def test_sweep_covers_long_and_steep_segments(n):
    """A long shallow/steep segment past a single obstacle: the column sweep must find it wherever it is."""
    h, w = 40, 40
    for r, c in [(0, 0), (39, 39), (17, 3), (3, 17), (20, 20)]:
        occ = np.zeros((h, w), dtype=bool)
        occ[r, c] = True
        for p, q in [
            ((0.25, r + 0.5), (39.75, r + 0.5 + n * 1e-3)),
            ((c + 0.5, 0.25), (c + 0.5 + n * 1e-3, 39.75)),
        ]:
            assert segment_collides(occ, p, q, "strict")
            assert segment_collides(occ, q, p, "touch")
        occ[r, c] = False
        assert not segment_collides(occ, (0.25, 0.25), (39.75, 39.75), "strict")
