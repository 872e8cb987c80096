"""Corner mode's rules by hand, one case per clause (SPEC §1 ``touch`` and ``gppc``; docs/corners.md):
:func:`segment_check`, :func:`path_check`, :func:`point_free`, :func:`convex_corners`, :func:`prune_points`
and the validator's :func:`validate_points` with its messages.

Maps are written as rows of ``.`` (free) and ``#`` (blocked); points are ``(x, y)`` in grid units, cell
``(r, c)`` the square ``[c, c+1] × [r, r+1]``."""

from __future__ import annotations

import math

import numpy as np
import pytest

import bcaco
import bcaco.geometry
from bcaco.errors import InputError
from bcaco.geometry.corners import (
    BEND,
    BLOCKED_CELL,
    BLOCKED_EDGE,
    DOUBLE_CORNER,
    FREE,
    GPPC,
    OUTSIDE,
    SAME_POINT,
    TOO_CLOSE,
    TOUCH,
    convex_corners,
    path_check,
    point_free,
    prune_points,
    segment_check,
)
from bcaco.geometry.points import FP_ONE, to_fixed
from bcaco.geometry.segment import segment_free
from bcaco.geometry.validation import Violation, validate_points

RULE = {"touch": TOUCH, "gppc": GPPC}


def grid(*rows: str) -> np.ndarray:
    return np.array([[ch == "#" for ch in row] for row in rows], dtype=bool)


def seg(occ, p, q, rule):
    """:func:`segment_check` on real points, its answer as plain ints."""
    px, py, qx, qy = (to_fixed(v) for v in (*p, *q))
    return tuple(int(v) for v in segment_check(occ, px, py, qx, qy, RULE[rule]))


def path(occ, points, rule):
    xs = np.array([to_fixed(x) for x, _ in points], dtype=np.int64)
    ys = np.array([to_fixed(y) for _, y in points], dtype=np.int64)
    return tuple(int(v) for v in path_check(occ, xs, ys, RULE[rule]))


def both(occ, p, q):
    """The segment's answers under touch and gppc."""
    return seg(occ, p, q, "touch"), seg(occ, p, q, "gppc")


OK = (FREE, 0, 0, 0, 0)
PATH_OK = (-1, FREE, 0, 0, 0, 0)
CENTRE_BLOCKED = grid("...", ".#.", "...")  # cell (1, 1) blocked: the square [1, 2] x [1, 2]
#: Lattice point (2, 2) between blocked (1, 1) north-west and (2, 2) south-east: free quadrants NE, SW.
DOUBLE_NW_SE = grid("....", ".#..", "..#.", "....")
#: Lattice point (2, 2) between blocked (1, 2) north-east and (2, 1) south-west: free NW and SE (its own
#: cell, (2, 2), is free).
DOUBLE_NE_SW = grid("....", "..#.", ".#..", "....")


# -- segments: blocked interiors, corners and edges --------------------------------------------------


def test_a_segment_through_a_blocked_interior_is_refused_by_both_rules():
    hit = (BLOCKED_CELL, 1, 1, 0, 0)
    assert both(CENTRE_BLOCKED, (0.5, 1.5), (2.5, 1.5)) == (hit, hit)
    assert both(CENTRE_BLOCKED, (0.5, 1.9), (1.9, 0.5)) == (hit, hit)  # clips the cell near its corner
    assert both(CENTRE_BLOCKED, (2.5, 1.5), (0.5, 1.5)) == (hit, hit)  # and backwards


def test_touching_an_obstacle_corner_is_allowed():
    assert both(CENTRE_BLOCKED, (0.5, 1.5), (1.5, 0.5)) == (OK, OK)  # through its corner (1, 1)
    assert both(CENTRE_BLOCKED, (0, 0), (1, 1)) == (OK, OK)  # ending on it
    assert both(CENTRE_BLOCKED, (0, 3), (3, 1.5)) == (OK, OK)  # through its corner (2, 2), not diagonally


def test_running_along_an_edge_of_one_blocked_cell_is_allowed():
    assert both(CENTRE_BLOCKED, (0, 1), (3, 1)) == (OK, OK)  # its top edge, y = 1
    assert both(CENTRE_BLOCKED, (2, 3), (2, 0)) == (OK, OK)  # its right edge, x = 2, upward
    assert both(CENTRE_BLOCKED, (1, 1.25), (1, 1.75)) == (OK, OK)  # part of its left edge


def test_running_along_an_edge_shared_by_two_blocked_cells_gppc_refuses_touch_allows():
    """gppc keeps to the closed free cells; touch enters no open interior, and a grid line between two
    blocked cells enters none (a corridor of zero width)."""
    pair = grid("....", ".##.", "....")  # (1, 1) and (1, 2) share the edge x = 2, y in [1, 2]
    hit = (BLOCKED_EDGE, 1, 1, 1, 2)
    assert both(pair, (2, 0), (2, 3)) == (OK, hit)
    assert both(pair, (2, 3), (2, 0)) == (OK, hit)
    column = grid("...", ".#.", ".#.", "...")  # (1, 1) over (2, 1): the edge y = 2, x in [1, 2]
    assert both(column, (0, 2), (3, 2)) == (OK, (BLOCKED_EDGE, 1, 1, 2, 1))
    assert both(column, (0, 2), (1, 2)) == (OK, OK)  # up to the edge's end: free
    assert both(column, (1.5, 2), (1.75, 2)) == (OK, (BLOCKED_EDGE, 1, 1, 2, 1))  # inside the edge
    wall = grid(".#.", ".#.", ".#.")  # touch: straight through a wall along the grid line y = 1
    assert both(wall, (0, 1), (3, 1)) == (OK, (BLOCKED_EDGE, 0, 1, 1, 1))


def test_the_map_border_counts_as_blocked_beside_a_blocked_cell_under_gppc():
    top = grid(".#.", "...")
    assert both(top, (0, 0), (3, 0)) == (OK, (BLOCKED_EDGE, -1, 1, 0, 1))  # touch: no interior entered
    assert both(grid("...", "..."), (0, 0), (3, 0)) == (OK, OK)  # beside free cells the border is free
    left = grid("...", "#..", "...")
    assert both(left, (0, 3), (0, 0)) == (OK, (BLOCKED_EDGE, 1, -1, 1, 0))
    assert both(left, (0, 0), (0, 1)) == (OK, OK)


# -- double corners --------------------------------------------------------------------------------


def test_through_a_double_corner_diagonally_touch_allows_gppc_refuses():
    assert both(DOUBLE_NW_SE, (1.5, 2.5), (2.5, 1.5)) == (OK, (DOUBLE_CORNER, 2, 2, 0, 0))
    assert both(DOUBLE_NE_SW, (0.5, 0.5), (3.5, 3.5)) == (OK, (DOUBLE_CORNER, 2, 2, 0, 0))
    assert both(DOUBLE_NE_SW, (3.5, 3.5), (0.5, 0.5)) == (OK, (DOUBLE_CORNER, 2, 2, 0, 0))


def test_through_a_double_corner_along_a_grid_line_touch_allows_gppc_refuses():
    # y = 2 runs between (1, 1) and (2, 1) left of x = 2, between (1, 2) and (2, 2) right of it: one
    # blocked cell beside each piece, and the double corner (2, 2) between them
    assert both(DOUBLE_NW_SE, (0, 2), (4, 2)) == (OK, (DOUBLE_CORNER, 2, 2, 0, 0))
    assert both(DOUBLE_NW_SE, (2, 4), (2, 0)) == (OK, (DOUBLE_CORNER, 2, 2, 0, 0))
    assert both(DOUBLE_NW_SE, (0, 2), (2, 2)) == (OK, OK)  # ending on it passes nothing


def test_a_lattice_point_with_three_blocked_cells_is_entered_not_passed_as_a_double_corner():
    """Through the lattice point (1, 1) into the blocked cell (1, 1): the answer names that cell (the side
    cells (0, 1) and (1, 0) are blocked too, but three blocked cells make no double corner)."""
    occ = grid(".#", "##")
    assert both(occ, (0.5, 0.5), (1.5, 1.5)) == ((BLOCKED_CELL, 1, 1, 0, 0),) * 2


# -- paths: bends, endpoints, distances, the map's extent ------------------------------------------


def test_a_bend_at_a_double_corner_within_one_free_quadrant_is_allowed():
    ne = [(2.5, 0.5), (2, 2), (3.5, 1.5)]  # in and out through the north-east quadrant
    assert path(DOUBLE_NW_SE, ne, "gppc") == PATH_OK
    along = [(2, 0.5), (2, 2), (3.5, 2)]  # north and east along the free cell (1, 2)'s edges
    assert path(DOUBLE_NW_SE, along, "gppc") == PATH_OK
    sw = [(0.5, 2.5), (2, 2), (1.5, 3.5)]
    assert path(DOUBLE_NW_SE, sw, "gppc") == PATH_OK


def test_a_bend_at_a_double_corner_from_one_free_quadrant_into_the_other_is_refused():
    across = [(2.5, 0.5), (2, 2), (1.5, 3.5)]  # north-east in, south-west out
    assert path(DOUBLE_NW_SE, across, "gppc") == (1, BEND, 2, 2, 0, 0)
    assert path(DOUBLE_NW_SE, across, "touch") == PATH_OK
    along = [(2, 0.5), (2, 2), (0.5, 2)]  # north in (the NE side), west out (the SW side)
    assert path(DOUBLE_NW_SE, along, "gppc") == (1, BEND, 2, 2, 0, 0)


def test_a_start_or_goal_on_a_double_corner_uses_its_own_cells_quadrant():
    """(2, 2) is the top-left corner of its own cell (2, 2), free in DOUBLE_NE_SW: a start leaves, a goal
    arrives through the south-east quadrant (the axis rays along that cell's edges included)."""
    assert path(DOUBLE_NE_SW, [(2, 2), (3.5, 3.5)], "gppc") == PATH_OK
    assert path(DOUBLE_NE_SW, [(2, 2), (4, 2)], "gppc") == PATH_OK  # east along its top edge
    assert path(DOUBLE_NE_SW, [(3.5, 3.5), (2, 2)], "gppc") == PATH_OK
    assert path(DOUBLE_NE_SW, [(2, 2), (0.5, 0.5)], "gppc") == (0, BEND, 2, 2, 0, 0)  # north-west out
    assert path(DOUBLE_NE_SW, [(2, 2), (0, 2)], "gppc") == (0, BEND, 2, 2, 0, 0)  # west: the NW side
    around = [(3.5, 3.5), (3.5, 0.5), (0.5, 0.5), (2, 2)]  # the goal reached from the north-west
    assert path(DOUBLE_NE_SW, around, "gppc") == (3, BEND, 2, 2, 0, 0)
    assert path(DOUBLE_NE_SW, [(2, 2), (0.5, 0.5)], "touch") == PATH_OK


def test_no_start_or_goal_on_a_double_corner_whose_own_cell_is_blocked():
    assert path(DOUBLE_NW_SE, [(2, 2), (3.5, 0.5)], "gppc") == (0, BEND, 2, 2, 0, 0)  # free NE, still
    assert path(DOUBLE_NW_SE, [(0.5, 3.5), (2, 2)], "gppc") == (1, BEND, 2, 2, 0, 0)
    assert path(DOUBLE_NW_SE, [(2, 2), (3.5, 0.5)], "touch") == PATH_OK


def test_gppc_wants_consecutive_points_at_least_0_01_apart():
    free = grid("...", "...")
    assert path(free, [(1, 1), (1.01, 1)], "gppc") == PATH_OK  # held 655 units apart, 0.01 = 655.36
    assert path(free, [(1, 1), (1, 1.01)], "gppc") == PATH_OK
    d = 0.01 / math.sqrt(2)
    assert path(free, [(1, 1), (1 + d, 1 + d)], "gppc") == PATH_OK
    assert path(free, [(1, 1), (1.0099, 1)], "gppc") == (0, TOO_CLOSE, FP_ONE, FP_ONE, 0, 0)
    assert path(free, [(0, 0), (1, 1), (1.0099, 1)], "gppc") == (1, TOO_CLOSE, FP_ONE, FP_ONE, 0, 0)
    assert path(free, [(1, 1), (1.0099, 1)], "touch") == PATH_OK
    assert path(free, [(1, 1), (1, 1)], "touch") == (0, SAME_POINT, FP_ONE, FP_ONE, 0, 0)


def test_every_point_inside_the_map():
    free = grid("....", "....")  # 4 wide, 2 high
    assert path(free, [(0, 0), (4, 2)], "gppc") == PATH_OK  # corners of the map are inside
    assert path(free, [(-0.5, 1), (1, 1)], "gppc") == (0, OUTSIDE, -FP_ONE // 2, FP_ONE, 0, 0)
    assert path(free, [(1, 1), (2, 1), (4.5, 1)], "touch") == (2, OUTSIDE, 9 * FP_ONE // 2, FP_ONE, 0, 0)
    assert path(free, [(1, 1), (1, 2.25)], "gppc") == (1, OUTSIDE, FP_ONE, 9 * FP_ONE // 4, 0, 0)


def test_violations_are_reported_in_path_order():
    """A refused bend at point 1 comes before a blocked cell on segment 2."""
    pts = [(2.5, 0.5), (2, 2), (1.5, 3.5), (2.5, 2.5)]  # segment 2 enters the blocked cell (2, 2)
    assert path(DOUBLE_NW_SE, pts, "gppc") == (1, BEND, 2, 2, 0, 0)
    assert path(DOUBLE_NW_SE, pts, "touch") == (2, BLOCKED_CELL, 2, 2, 0, 0)


def test_a_point_on_a_grid_line_that_is_no_lattice_point():
    """(1, 0.5) lies on the edge between free (0, 0) and blocked (0, 1)."""
    occ = grid(".#", "..")
    assert both(occ, (1, 0.5), (0.5, 0.5)) == (OK, OK)
    assert both(occ, (1, 0.5), (1.5, 0.5)) == ((BLOCKED_CELL, 0, 1, 0, 0),) * 2
    assert both(occ, (1, 0.5), (1, 2)) == (OK, OK)  # along the edge, then between two free cells
    assert both(occ, (1, 0.5), (2, 1.5)) == ((BLOCKED_CELL, 0, 1, 0, 0),) * 2
    for rule in (TOUCH, GPPC):
        assert bool(point_free(occ, to_fixed(1), to_fixed(0.5), rule))
        assert bool(point_free(grid("##", ".."), to_fixed(1.5), to_fixed(1), rule))  # a line between rows
    assert not bool(point_free(grid("##"), to_fixed(1), to_fixed(0.5), GPPC))
    assert bool(point_free(grid("##"), to_fixed(1), to_fixed(0.5), TOUCH))  # a grid line: free under touch


def test_between_cell_centres_corner_touch_is_centre_modes_touch():
    occ = grid(".#", "#.")
    assert seg(occ, (0.5, 0.5), (1.5, 1.5), "touch") == OK
    assert segment_free(occ, (0, 0), (1, 1), "touch") and not segment_free(occ, (0, 0), (1, 1), "strict")
    assert seg(occ, (0.5, 0.5), (1.5, 1.5), "gppc") == (DOUBLE_CORNER, 1, 1, 0, 0)
    assert seg(CENTRE_BLOCKED, (0.5, 0.5), (2.5, 1.5), "touch") == (BLOCKED_CELL, 1, 1, 0, 0)
    assert not segment_free(CENTRE_BLOCKED, (0, 0), (1, 2), "touch")
    assert seg(CENTRE_BLOCKED, (0.5, 0.5), (2.5, 0.5), "touch") == OK


# -- point_free, convex_corners, prune_points ------------------------------------------------------


def test_point_free():
    occ = grid("#.", "##")
    f = to_fixed
    for rule in (TOUCH, GPPC):
        assert not bool(point_free(occ, f(0.5), f(0.5), rule))  # inside a blocked cell
        assert bool(point_free(occ, f(1.5), f(0.5), rule))
        assert bool(point_free(occ, f(1), f(1), rule))  # three of its cells blocked, (0, 1) free
        assert bool(point_free(occ, f(2), f(0), rule))
        assert not bool(point_free(occ, f(2.5), f(0.5), rule))  # outside
        assert not bool(point_free(occ, f(-0.25), f(0.5), rule))
    # gppc: a point in no free cell is blocked; touch: every point of a grid line inside the map is free
    assert not bool(point_free(grid("##", "##"), f(1), f(1), GPPC))
    assert bool(point_free(grid("##", "##"), f(1), f(1), TOUCH))
    assert not bool(point_free(occ, f(0), f(0), GPPC))  # the map's corner: its one cell is blocked
    assert bool(point_free(occ, f(0), f(0), TOUCH))


def test_convex_corners():
    xs, ys = convex_corners(CENTRE_BLOCKED, GPPC)
    assert (xs.tolist(), ys.tolist()) == ([1, 2, 1, 2], [1, 1, 2, 2])
    xs, ys = convex_corners(DOUBLE_NW_SE, GPPC)  # not the double corner (2, 2): no shortest path bends
    assert (xs.tolist(), ys.tolist()) == ([1, 2, 1, 3, 2, 3], [1, 1, 2, 2, 3, 3])
    xs, ys = convex_corners(DOUBLE_NW_SE, TOUCH)  # touch may pass it and wrap around either cell
    assert (xs.tolist(), ys.tolist()) == ([1, 2, 1, 2, 3, 2, 3], [1, 1, 2, 2, 2, 3, 3])
    xs, ys = convex_corners(grid("...", "..."), GPPC)  # the border is no corner of an obstacle
    assert (xs.tolist(), ys.tolist()) == ([], [])


def test_prune_points_drops_what_a_straight_segment_makes_unnecessary():
    free = grid("....", "....", "....", "....")
    assert prune_points(free, [(0, 0), (1, 1), (2, 2), (3.5, 3.5)], "gppc") == ((0.0, 0.0), (3.5, 3.5))
    pts = [(0, 0), (1, 0.5), (2, 1), (2.5, 2.5)]
    assert prune_points(CENTRE_BLOCKED, pts, "gppc") == ((0.0, 0.0), (2.0, 1.0), (2.5, 2.5))
    assert prune_points(CENTRE_BLOCKED, [(0.5, 0.5), (2.5, 2.5)], "touch") == ((0.5, 0.5), (2.5, 2.5))


def test_prune_points_keeps_the_quadrant_of_a_bend_at_a_double_corner():
    """A path that comes to the double corner (5, 5) from the north-west and bends there within that
    quadrant: P sees the corner directly, but from the south-east quadrant, so the shortcut P -> C -> D
    would bend from one free quadrant into the other; prune keeps B and goes B -> D instead."""
    occ = np.zeros((9, 6), dtype=bool)
    occ[4, 5] = occ[5, 4] = True  # (5, 5) between blocked NE (4, 5) and SW (5, 4)
    p, b, c, d = (5.5, 8.5), (0.5, 0.5), (5.0, 5.0), (4.5, 4.5)
    assert path(occ, [p, b, c, d], "gppc") == PATH_OK
    assert path(occ, [p, c, d], "gppc") == (1, BEND, 5, 5, 0, 0)
    assert prune_points(occ, [p, b, c, d], "gppc") == (p, b, d)


def test_prune_points_keeps_gppcs_minimum_distance():
    """The shortcut from (1, 1) to (1.005, 1) would be 0.005 long: gppc keeps the detour, touch takes it."""
    free = grid("...", "...")
    pts = [(1, 1), (2, 1), (1.005, 1)]
    held = 65864 / FP_ONE  # 1.005 held to 2^-16
    assert prune_points(free, pts, "gppc") == ((1.0, 1.0), (2.0, 1.0), (held, 1.0))
    assert prune_points(free, pts, "touch") == ((1.0, 1.0), (held, 1.0))


# -- the validator ---------------------------------------------------------------------------------


def message(occ, points, rule):
    v = validate_points(occ, points, rule)
    return None if v is None else v.message()


def test_validate_points_names_the_first_violation():
    big = np.zeros((64, 64), dtype=bool)
    big[5, 14] = big[6, 14] = True
    assert (
        message(big, [(0, 0), (12.5, 4), (14.5, 5.5)], "gppc")
        == "segment 1 (12.5, 4) -> (14.5, 5.5) enters blocked cell (row 5, col 14)"
    )
    assert message(big, [(16, 4), (15, 6), (15, 7.5)], "gppc") is None  # down the column's right edge
    assert (
        message(big, [(13, 6), (16, 6)], "gppc")
        == "segment 0 (13, 6) -> (16, 6) runs along the edge between blocked cells (5,14) and (6,14)"
    )
    assert message(big, [(13, 6), (16, 6)], "touch") is None  # a zero-width corridor under touch
    assert (
        message(big, [(1, 1), (64.5, 2)], "gppc")
        == "point 1 (64.5, 2) is outside the 64x64 map (x in 0..64, y in 0..64)"
    )
    top = grid(".#.", "...")
    assert (
        message(top, [(0, 0), (3, 0)], "gppc")
        == "segment 0 (0, 0) -> (3, 0) runs along the map border beside blocked cell (row 0, col 1)"
    )


def test_validate_points_double_corners():
    assert (
        message(DOUBLE_NW_SE, [(1.5, 2.5), (2.5, 1.5)], "gppc")
        == "segment 0 (1.5, 2.5) -> (2.5, 1.5) passes through the double corner at (2, 2)"
    )
    assert message(DOUBLE_NW_SE, [(1.5, 2.5), (2.5, 1.5)], "touch") is None
    assert (
        message(DOUBLE_NW_SE, [(2.5, 0.5), (2, 2), (1.5, 3.5)], "gppc")
        == "point 1 (2, 2) bends at the double corner (2, 2) from one free quadrant into the other"
    )
    assert message(DOUBLE_NE_SW, [(2, 2), (3.5, 3.5)], "gppc") is None
    assert message(DOUBLE_NE_SW, [(3.5, 3.5), (3.5, 0.5), (0.5, 0.5), (2, 2)], "gppc") == (
        "point 3 (2, 2), the goal, is the double corner (2, 2) and arrives through another quadrant than "
        "its own cell's (the south-east one, toward +x, +y)"
    )
    assert message(DOUBLE_NW_SE, [(2, 2), (3.5, 0.5)], "gppc") == (
        "point 0 (2, 2), the start, is the double corner (2, 2) whose own cell (row 2, col 2) is blocked: "
        "the gppc rule admits no start or goal there"
    )


def test_validate_points_distances_and_single_points():
    free = grid("...", "...")
    assert message(free, [(1, 1), (1.01, 1)], "gppc") is None
    assert (
        message(free, [(0, 0), (1, 1), (1.0099, 1)], "gppc")
        == "segment 1 (1, 1) -> (1.009902954, 1): points 1 and 2 are less than 0.01 apart"
    )
    assert (
        message(free, [(0, 0), (0, 0)], "touch")
        == "segment 0 (0, 0) -> (0, 0): points 0 and 1 are the same point"
    )
    assert message(free, [(1, 1)], "gppc") is None
    assert message(grid("#"), [(0.5, 0.5)], "touch") == "point 0 (0.5, 0.5) lies in no free cell"
    assert (
        message(free, [(1e12, 1)], "touch")
        == "point 0 (1e+12, 1) is outside the 3x2 map (x in 0..3, y in 0..2)"
    )


def test_validate_points_strict_checks_centre_paths_with_the_centre_test():
    occ = grid(".#", "..")
    assert message(occ, [(0.5, 0.5), (0.5, 1.5), (1.5, 1.5)], "strict") is None
    assert (
        message(occ, [(0.5, 1.5), (1.5, 0.5)], "strict")
        == "segment 0 (0.5, 1.5) -> (1.5, 0.5) enters blocked cell (row 0, col 1)"
    )
    assert (
        message(occ, [(0.5, 0.5), (1.5, 1.5)], "strict")
        == "segment 0 (0.5, 0.5) -> (1.5, 1.5) touches blocked cell (row 0, col 1) at its corner (1, 1) "
        "(strict)"
    )
    assert message(occ, [(0.5, 0.5), (1.5, 1.5)], "touch") is None  # the corner is allowed there
    assert message(occ, [(0.5, 0.5), (2.5, 0.5)], "strict").startswith("point 1 (2.5, 0.5) is outside")
    with pytest.raises(InputError, match=r"point 1 \(1, 1\) is no cell centre"):
        validate_points(occ, [(0.5, 0.5), (1, 1)], "strict")


def test_validate_points_refuses_bad_input():
    free = grid("..")
    with pytest.raises(InputError, match="no points"):
        validate_points(free, [], "gppc")
    with pytest.raises(InputError, match="not a finite number"):
        validate_points(free, [(0, 0), (float("nan"), 1)], "gppc")
    with pytest.raises(InputError, match="unknown collision rule"):
        validate_points(free, [(0, 0), (1, 1)], "corners")


def test_validate_points_is_reachable_from_the_package_roots():
    assert bcaco.validate_points is bcaco.geometry.validate_points is validate_points
    assert bcaco.geometry.Violation is Violation


def test_violation_is_a_frozen_value():
    v = validate_points(grid("#."), [(0.5, 0.5), (1.5, 0.5)], "touch")
    assert v == Violation("blocked_cell", 0, ((0.5, 0.5), (1.5, 0.5)), (2, 1), cells=((0, 0),))
    with pytest.raises(AttributeError):
        v.index = 1  # type: ignore[misc]
