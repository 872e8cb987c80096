"""Corner mode's exact segment test against the independent rational reference, on random maps and
points: lattice points, cell centres, points on grid lines and anywhere (multiples of 2^-16)."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from bcaco.geometry.corners import FREE, GPPC, TOUCH, path_check, segment_check
from bcaco.geometry.points import FP_ONE
from tests.helpers import grids, reference_point_segment_free

RULES = {"touch": TOUCH, "gppc": GPPC}


@st.composite
def points_on(draw, shape):
    """A point of the map's plane in fixed point: a lattice point, a centre, a point on a grid line or
    any multiple of 2^-16 (coarse ones often, so that lines through lattice points come up)."""
    h, w = shape
    kind = draw(st.sampled_from(["lattice", "centre", "on_x", "on_y", "quarter", "fine"]))
    if kind == "lattice":
        return draw(st.integers(0, w)) * FP_ONE, draw(st.integers(0, h)) * FP_ONE
    if kind == "centre":
        return draw(st.integers(0, w - 1)) * FP_ONE + FP_ONE // 2, draw(
            st.integers(0, h - 1)
        ) * FP_ONE + FP_ONE // 2
    fine = st.integers(0, w * FP_ONE), st.integers(0, h * FP_ONE)
    if kind == "on_x":
        return draw(st.integers(0, w)) * FP_ONE, draw(fine[1])
    if kind == "on_y":
        return draw(fine[0]), draw(st.integers(0, h)) * FP_ONE
    if kind == "quarter":
        return draw(st.integers(0, 4 * w)) * (FP_ONE // 4), draw(st.integers(0, 4 * h)) * (FP_ONE // 4)
    return draw(fine[0]), draw(fine[1])


@st.composite
def map_and_segment(draw):
    occ = draw(grids(1, 8, 0.5))
    p = draw(points_on(occ.shape))
    q = draw(points_on(occ.shape))
    return occ, p, q


@settings(max_examples=400, deadline=None)
@given(data=map_and_segment(), rule=st.sampled_from(["touch", "gppc"]))
def test_segment_check_equals_the_rational_reference(data, rule):
    occ, (px, py), (qx, qy) = data
    if (px, py) == (qx, qy):
        return
    got = segment_check(occ, px, py, qx, qy, RULES[rule])[0] == FREE
    p = (Fraction(px, FP_ONE), Fraction(py, FP_ONE))
    q = (Fraction(qx, FP_ONE), Fraction(qy, FP_ONE))
    assert got == reference_point_segment_free(occ, p, q, rule)
    back = segment_check(occ, qx, qy, px, py, RULES[rule])[0] == FREE
    assert back == got, "a segment and its reverse must agree"


@settings(max_examples=150, deadline=None)
@given(occ=grids(1, 8, 0.4), data=st.data(), rule=st.sampled_from(["touch", "gppc"]))
def test_a_path_is_free_iff_its_segments_are(occ, data, rule):
    """Without double corners at its points (the bend rules), a path is valid exactly when each of its
    segments is, under touch; gppc adds only the 0.01 distance and the bends at double corners."""
    pts = data.draw(st.lists(points_on(occ.shape), min_size=2, max_size=5))
    xs = np.array([p[0] for p in pts], dtype=np.int64)
    ys = np.array([p[1] for p in pts], dtype=np.int64)
    k, code, *_ = path_check(occ, xs, ys, RULES[rule])
    segs = [
        pts[i] == pts[i + 1] or segment_check(occ, *pts[i], *pts[i + 1], RULES[rule])[0] == FREE
        for i in range(len(pts) - 1)
    ]
    if rule == "touch":
        ok = all(segs) and all(pts[i] != pts[i + 1] for i in range(len(pts) - 1))
        assert (code == FREE) == ok
    elif code == FREE:
        assert all(segs)


@settings(max_examples=200, deadline=None)
@given(occ=grids(1, 8, 0.0), data=st.data())
def test_the_cost_integral_between_centres_is_centre_modes(occ, data):
    """Corner mode's cost integral along a real segment (:func:`point_segment_cost`) equals centre
    mode's (:func:`segment_cost_kernel`) on segments between cell centres, to rounding."""
    from bcaco.geometry.corners import point_segment_cost
    from bcaco.geometry.cost import segment_cost_kernel

    h, w = occ.shape
    field = 1.0 + np.array(data.draw(st.lists(st.floats(0, 3), min_size=h * w, max_size=h * w))).reshape(h, w)
    r0, r1 = data.draw(st.integers(0, h - 1)), data.draw(st.integers(0, h - 1))
    c0, c1 = data.draw(st.integers(0, w - 1)), data.draw(st.integers(0, w - 1))
    half = FP_ONE // 2
    got = point_segment_cost(
        occ, field, c0 * FP_ONE + half, r0 * FP_ONE + half, c1 * FP_ONE + half, r1 * FP_ONE + half
    )
    want = segment_cost_kernel(field, r0, c0, r1, c1)
    assert abs(got - want) <= 1e-12 * max(1.0, want)


def test_the_cost_along_a_grid_line_is_the_mean_of_the_free_cells_beside_it():
    from bcaco.geometry.corners import point_segment_cost

    field = np.array([[1.0, 2.0, 3.0], [5.0, 1.0, 1.0]])
    free = np.zeros((2, 3), dtype=bool)
    assert (
        point_segment_cost(free, field, 0, FP_ONE, 3 * FP_ONE, FP_ONE)
        == (1 + 5) / 2 + (2 + 1) / 2 + (3 + 1) / 2
    )
    one_blocked = free.copy()
    one_blocked[1, 0] = True  # beside the first piece only the free cell (0, 0) counts
    assert point_segment_cost(one_blocked, field, 0, FP_ONE, FP_ONE, FP_ONE) == 1.0
    assert point_segment_cost(free, field, 0, 0, 3 * FP_ONE, 0) == 1 + 2 + 3  # the border: the cells inside
