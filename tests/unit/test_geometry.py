"""Exact segment test (both collision rules), path checks, components and move graphs on hand-made cases."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from bcaco.errors import InputError, MemoryLimitError, format_bytes
from bcaco.geometry import (
    build_graph,
    components,
    first_collision,
    path_is_free,
    path_length,
    radius_memory_estimate,
    rule_code,
    segment_free,
    visibility_memory_estimate,
)
from bcaco.maps import literature
from tests.helpers import free_cells, random_grid, reference_edges, reference_segment_free

RULES = ("strict", "touch")


def grid(h: int, w: int, *obstacles: tuple[int, int]) -> np.ndarray:
    occ = np.zeros((h, w), dtype=bool)
    for cell in obstacles:
        occ[cell] = True
    return occ


def check(occ, a, b, strict: bool, touch: bool) -> None:
    """Assert the kernel's and the reference's answers, in both directions."""
    for rule, want in (("strict", strict), ("touch", touch)):
        assert segment_free(occ, a, b, rule) is want, (a, b, rule)
        assert segment_free(occ, b, a, rule) is want, (b, a, rule)
        assert reference_segment_free(occ, a, b, rule) is want, ("reference", a, b, rule)
        assert reference_segment_free(occ, b, a, rule) is want, ("reference", b, a, rule)


def graph_edges(g) -> set[tuple[tuple[int, int], tuple[int, int]]]:
    return {(g.cell(i), g.cell(int(j))) for i in range(g.n) for j in g.neighbours(i)}


# ---------------------------------------------------------------------------------------------
# segment_free: hand-made cases
# ---------------------------------------------------------------------------------------------


class TestSegmentCases:
    def test_empty_map_everything_free(self):
        occ = grid(4, 5)
        for a in free_cells(occ):
            for b in free_cells(occ):
                check(occ, a, b, True, True)

    @pytest.mark.parametrize("obstacle", [(0, 1), (1, 0)])
    def test_diagonal_step_grazing_one_corner(self, obstacle):
        # (0,0)->(1,1) passes through the grid point (x=1, y=1), a corner of both side cells.
        check(grid(2, 2, obstacle), (0, 0), (1, 1), strict=False, touch=True)

    def test_diagonal_squeeze_between_two_obstacles(self):
        occ = grid(2, 2, (0, 1), (1, 0))
        check(occ, (0, 0), (1, 1), strict=False, touch=True)
        check(grid(3, 3, (0, 1), (1, 0)), (0, 0), (2, 2), strict=False, touch=True)

    def test_long_diagonal_grazing_a_far_corner(self):
        # (0,0)->(3,3) passes through (2,2); the square of (1,2) has that point as its corner.
        check(grid(4, 4, (1, 2)), (0, 0), (3, 3), strict=False, touch=True)
        check(grid(4, 4, (2, 1)), (0, 0), (3, 3), strict=False, touch=True)
        # ... and the cells it crosses block under both rules.
        check(grid(4, 4, (2, 2)), (0, 0), (3, 3), strict=False, touch=False)

    @pytest.mark.parametrize("obstacle", [(0, 2), (1, 1)])
    def test_slope_one_third_through_a_grid_point(self, obstacle):
        # (0,0)->(1,3): centres (0.5,0.5)->(3.5,1.5) meet the grid point (x=2, y=1) halfway.
        check(grid(2, 4, obstacle), (0, 0), (1, 3), strict=False, touch=True)

    def test_long_shallow_line_through_a_grid_point(self):
        # (0,0)->(1,9): y = 0.5 + (x - 0.5)/9 meets y = 1 exactly at x = 5, a grid point.
        a, b = (0, 0), (1, 9)
        check(grid(2, 10, (0, 5)), a, b, strict=False, touch=True)  # just on the line (corner)
        check(grid(2, 10, (1, 4)), a, b, strict=False, touch=True)
        check(grid(2, 10, (0, 4)), a, b, strict=False, touch=False)  # crossed cells
        check(grid(2, 10, (1, 5)), a, b, strict=False, touch=False)
        check(grid(2, 10, (0, 6)), a, b, strict=True, touch=True)  # just off the line (by 1/9)
        check(grid(2, 10, (1, 3)), a, b, strict=True, touch=True)
        check(grid(2, 10, (1, 0), (0, 9), (1, 2), (0, 7)), a, b, strict=True, touch=True)

    def test_long_shallow_line_near_misses(self):
        # (0,0)->(1,8) crosses y = 1 at x = 4.5 (inside cell columns 4): no grid point on the way.
        a, b = (0, 0), (1, 8)
        check(grid(2, 9, (0, 5)), a, b, strict=True, touch=True)  # misses by 1/16
        check(grid(2, 9, (1, 3)), a, b, strict=True, touch=True)
        check(grid(2, 9, (0, 4)), a, b, strict=False, touch=False)
        check(grid(2, 9, (1, 4)), a, b, strict=False, touch=False)

    def test_steep_line(self):
        # The transpose of (0,0)->(1,9): same answers with rows and columns swapped.
        a, b = (0, 0), (9, 1)
        check(grid(10, 2, (5, 0)), a, b, strict=False, touch=True)
        check(grid(10, 2, (4, 0)), a, b, strict=False, touch=False)
        check(grid(10, 2, (6, 0)), a, b, strict=True, touch=True)

    def test_knight_move(self):
        # (0,0)->(1,2) crosses cells (0,0), (0,1), (1,1), (1,2) and meets no grid point.
        a, b = (0, 0), (1, 2)
        check(grid(2, 3, (0, 1)), a, b, strict=False, touch=False)
        check(grid(2, 3, (1, 1)), a, b, strict=False, touch=False)
        check(grid(2, 3, (1, 0)), a, b, strict=True, touch=True)
        check(grid(2, 3, (0, 2)), a, b, strict=True, touch=True)
        check(grid(2, 3, (1, 0), (0, 2)), a, b, strict=True, touch=True)
        # the other knight orientation
        check(grid(3, 2, (1, 0)), (0, 0), (2, 1), strict=False, touch=False)
        check(grid(3, 2, (0, 1)), (0, 0), (2, 1), strict=True, touch=True)

    def test_anti_diagonal(self):
        # (2,0)->(0,2) passes through grid points (1,2) and (2,1) in (x, y).
        check(grid(3, 3, (2, 1)), (2, 0), (0, 2), strict=False, touch=True)
        check(grid(3, 3, (0, 0)), (2, 0), (0, 2), strict=True, touch=True)
        check(grid(3, 3, (1, 1)), (2, 0), (0, 2), strict=False, touch=False)

    def test_horizontal_and_vertical(self):
        occ = grid(3, 5, (1, 2))
        check(occ, (0, 0), (0, 4), strict=True, touch=True)  # the row beside the obstacle
        check(occ, (2, 0), (2, 4), strict=True, touch=True)
        check(occ, (1, 0), (1, 4), strict=False, touch=False)  # through it
        check(occ, (0, 1), (2, 1), strict=True, touch=True)  # the column beside it
        check(occ, (0, 2), (2, 2), strict=False, touch=False)

    def test_endpoints_on_obstacles_blocked(self):
        occ = grid(3, 3, (1, 1))
        for other in [(0, 0), (2, 2), (1, 2), (1, 1)]:
            check(occ, (1, 1), other, strict=False, touch=False)

    def test_same_cell(self):
        occ = grid(2, 2, (1, 1))
        check(occ, (0, 0), (0, 0), strict=True, touch=True)

    @pytest.mark.parametrize("rule", RULES)
    @pytest.mark.parametrize("outside", [(-1, 0), (0, -1), (3, 0), (0, 4), (10, 10)])
    def test_cells_outside_are_not_free(self, rule, outside):
        occ = grid(3, 4)
        assert segment_free(occ, (0, 0), outside, rule) is False
        assert segment_free(occ, outside, (0, 0), rule) is False
        assert reference_segment_free(occ, (0, 0), outside, rule) is False

    def test_accepts_int_like_cells_and_lists(self):
        occ = grid(3, 3)
        assert segment_free(occ, np.array([0, 0]), [np.int64(2), np.int32(2)]) is True
        assert segment_free(occ.astype(np.uint8), (0, 0), (2, 2), "touch") is True

    def test_unknown_rule(self):
        with pytest.raises(InputError, match="strict, touch"):
            segment_free(grid(2, 2), (0, 0), (1, 1), "loose")
        with pytest.raises(InputError):
            rule_code(None)  # type: ignore[arg-type]
        assert rule_code("strict") == 1 and rule_code("touch") == 0

    @pytest.mark.parametrize("rule", RULES)
    def test_symmetry_on_random_map(self, rule):
        occ = random_grid(np.random.default_rng(7), 7, 8, 0.3)
        cells = [(r, c) for r in range(7) for c in range(8)]
        for a in cells:
            for b in cells:
                assert segment_free(occ, a, b, rule) == segment_free(occ, b, a, rule), (a, b)

    def test_strict_free_implies_touch_free_on_random_map(self):
        occ = random_grid(np.random.default_rng(11), 8, 8, 0.35)
        cells = free_cells(occ)
        for a in cells:
            for b in cells:
                if segment_free(occ, a, b, "strict"):
                    assert segment_free(occ, a, b, "touch"), (a, b)


# ---------------------------------------------------------------------------------------------
# first_collision / path_is_free
# ---------------------------------------------------------------------------------------------


class TestPaths:
    occ = grid(3, 3, (1, 1))

    def test_free_path(self):
        path = [(0, 0), (0, 2), (2, 2)]
        for rule in RULES:
            assert first_collision(self.occ, path, rule) == -1
            assert path_is_free(self.occ, path, rule)

    def test_first_colliding_segment(self):
        assert first_collision(self.occ, [(0, 0), (2, 2)]) == 0
        assert first_collision(self.occ, [(0, 0), (0, 2), (2, 0), (2, 2)]) == 1
        assert first_collision(self.occ, [(0, 0), (0, 2), (2, 2), (0, 0)]) == 2
        assert not path_is_free(self.occ, [(0, 0), (0, 2), (2, 0)])

    def test_rule_matters(self):
        occ = grid(2, 2, (0, 1))
        assert path_is_free(occ, [(0, 0), (1, 1)], "touch")
        assert not path_is_free(occ, [(0, 0), (1, 1)], "strict")
        assert first_collision(occ, [(0, 0), (1, 0), (1, 1), (0, 0)], "strict") == 2

    def test_numpy_path(self):
        assert first_collision(self.occ, np.array([[0, 0], [0, 2], [2, 0]])) == 1

    def test_single_cell(self):
        assert first_collision(self.occ, [(0, 0)]) == -1
        assert first_collision(self.occ, [(1, 1)]) == 0
        assert path_is_free(self.occ, [(2, 2)])

    def test_endpoint_on_obstacle(self):
        assert first_collision(self.occ, [(0, 0), (0, 1), (1, 1)]) == 1

    def test_cell_outside(self):
        assert first_collision(self.occ, [(0, 0), (0, 1), (0, 3)]) == 1
        assert first_collision(self.occ, [(-1, 0), (0, 0)]) == 0
        assert first_collision(self.occ, [(5, 5)]) == 0
        assert not path_is_free(self.occ, [(0, 0), (0, 1), (0, 2), (0, 3)])

    def test_collision_before_an_outside_cell(self):
        # Segment 0 crosses the obstacle (1,1); the path only leaves the map at its last cell.
        assert first_collision(self.occ, [(0, 0), (2, 2), (0, 2), (-1, 2)]) == 0


# ---------------------------------------------------------------------------------------------
# components
# ---------------------------------------------------------------------------------------------


def bfs_component(occ: np.ndarray, seed, diagonal: bool) -> set[tuple[int, int]]:
    h, w = occ.shape
    steps = [(-1, 0), (1, 0), (0, -1), (0, 1)]
    if diagonal:
        steps += [(-1, -1), (-1, 1), (1, -1), (1, 1)]
    seen = {tuple(seed)}
    todo = deque([tuple(seed)])
    while todo:
        r, c = todo.popleft()
        for dr, dc in steps:
            n = (r + dr, c + dc)
            if 0 <= n[0] < h and 0 <= n[1] < w and not occ[n] and n not in seen:
                seen.add(n)
                todo.append(n)
    return seen


class TestComponents:
    def test_diagonal_only_connection(self):
        occ = grid(2, 2, (0, 1), (1, 0))
        touch = components(occ, "touch")
        strict = components(occ, "strict")
        assert touch[0, 0] > 0 and touch[0, 0] == touch[1, 1]
        assert strict[0, 0] > 0 and strict[1, 1] > 0 and strict[0, 0] != strict[1, 1]
        assert touch[0, 1] == touch[1, 0] == 0 and strict[0, 1] == strict[1, 0] == 0

    def test_default_is_strict(self):
        occ = grid(2, 2, (0, 1), (1, 0))
        assert np.array_equal(components(occ), components(occ, "strict"))

    @pytest.mark.parametrize("rule", RULES)
    def test_matches_bfs_on_random_maps(self, rule):
        rng = np.random.default_rng(3)
        for _ in range(10):
            occ = random_grid(rng, 9, 11, 0.4)
            labels = components(occ, rule)
            assert np.array_equal(labels == 0, occ)
            for cell in free_cells(occ)[:5]:
                comp = bfs_component(occ, cell, diagonal=(rule == "touch"))
                assert {tuple(map(int, x)) for x in np.argwhere(labels == labels[cell])} == comp

    def test_components_agree_with_visibility(self):
        # Visible pairs always lie in one component (the visibility graph never joins two).
        rng = np.random.default_rng(5)
        for rule in RULES:
            occ = random_grid(rng, 6, 6, 0.4)
            labels = components(occ, rule)
            for a, b in reference_edges(occ, rule):
                assert labels[a] == labels[b]


# ---------------------------------------------------------------------------------------------
# build_graph
# ---------------------------------------------------------------------------------------------


class TestBuildGraph:
    @pytest.mark.parametrize("rule", RULES)
    def test_radius_one_is_eight_neighbour(self, rule):
        rng = np.random.default_rng(1)
        for _ in range(5):
            occ = random_grid(rng, 8, 9, 0.3)
            g = build_graph(occ, rule, radius=1)
            assert g.kind == "8-neighbour"
            want = set()
            for a in free_cells(occ):
                for dr in (-1, 0, 1):
                    for dc in (-1, 0, 1):
                        b = (a[0] + dr, a[1] + dc)
                        if (dr or dc) and segment_free(occ, a, b, rule):
                            want.add((a, b))
            assert graph_edges(g) == want

    def test_eight_neighbour_diagonal_rules(self):
        occ = grid(2, 2, (0, 1))
        touch = graph_edges(build_graph(occ, "touch", radius=1))
        strict = graph_edges(build_graph(occ, "strict", radius=1))
        assert ((0, 0), (1, 1)) in touch and ((0, 0), (1, 1)) not in strict
        assert strict == {((0, 0), (1, 0)), ((1, 0), (0, 0)), ((1, 0), (1, 1)), ((1, 1), (1, 0))}

    @pytest.mark.parametrize("rule", RULES)
    def test_large_radius_equals_visibility(self, rule):
        rng = np.random.default_rng(2)
        occ = random_grid(rng, 7, 9, 0.3)
        vis = build_graph(occ, rule)
        assert vis.kind == "visibility"
        for radius in (8, 9, 100):
            g = build_graph(occ, rule, radius=radius)
            assert graph_edges(g) == graph_edges(vis)
        assert graph_edges(vis) == reference_edges(occ, rule)

    @pytest.mark.parametrize("rule", RULES)
    def test_radius_graph_matches_reference(self, rule):
        occ = random_grid(np.random.default_rng(4), 8, 8, 0.3)
        g = build_graph(occ, rule, radius=3)
        assert g.kind == "radius-3"
        assert graph_edges(g) == reference_edges(occ, rule, radius=3)

    def test_csr_structure(self):
        occ = random_grid(np.random.default_rng(9), 9, 9, 0.3)
        for rule in RULES:
            for radius in (None, 1, 2, 4):
                g = build_graph(occ, rule, radius=radius)
                assert g.indptr[0] == 0 and g.indptr[-1] == g.n_edges == len(g.indices)
                assert np.all(np.diff(g.indptr) >= 0)
                assert g.indices.dtype == np.int32
                for i in range(g.n):
                    nb = g.neighbours(i)
                    assert np.all(np.diff(nb) > 0), "rows sorted, no duplicates"
                    assert i not in nb
                    assert g.node(g.cell(i)) == i
                edges = graph_edges(g)
                assert all((b, a) in edges for a, b in edges), "symmetric"
                # nodes are the free cells in row-major order
                assert [g.cell(i) for i in range(g.n)] == free_cells(occ)
                assert g.collision == rule and g.nbytes > 0

    def test_node_of_non_nodes(self):
        occ = grid(2, 3, (0, 1))
        g = build_graph(occ, "strict")
        assert g.node((0, 1)) == -1
        assert g.n == 5

    @pytest.mark.parametrize("radius", [None, 1, 2])
    def test_seed_cell_restricts_to_its_component(self, radius):
        # Under strict the right part (column 2..) is cut off by a diagonal-only connection.
        occ = np.array(
            [
                [0, 0, 1, 0, 0],
                [0, 1, 0, 0, 0],
                [1, 1, 1, 0, 0],
            ],
            dtype=bool,
        )
        strict = build_graph(occ, "strict", radius=radius, seed_cell=(0, 0))
        assert sorted(strict.cell(i) for i in range(strict.n)) == [(0, 0), (0, 1), (1, 0)]
        assert strict.node((0, 3)) == -1
        right = build_graph(occ, "strict", radius=radius, seed_cell=(2, 4))
        assert right.n == 7 and right.node((0, 0)) == -1
        touch = build_graph(occ, "touch", radius=radius, seed_cell=(0, 0))
        assert touch.n == 10 == len(free_cells(occ))
        # the restricted graph is the full graph's induced subgraph
        full = graph_edges(build_graph(occ, "strict", radius=radius))
        keep = {strict.cell(i) for i in range(strict.n)}
        assert graph_edges(strict) == {(a, b) for a, b in full if a in keep}

    def test_seed_on_obstacle_gives_empty_graph(self):
        g = build_graph(grid(2, 2, (0, 0)), "strict", seed_cell=(0, 0))
        assert g.n == 0 and g.n_edges == 0

    def test_seed_outside_map_is_not_wrapped(self):
        occ = grid(3, 3)
        try:
            g = build_graph(occ, "strict", seed_cell=(-1, 0))
        except (ValueError, IndexError):
            return
        assert g.n == 0

    def test_memory_limit_visibility(self):
        occ = grid(6, 6, (2, 2))
        n = 35
        est = visibility_memory_estimate(n)
        with pytest.raises(MemoryLimitError) as ei:
            build_graph(occ, "strict", memory_limit=1000)
        e = ei.value
        assert isinstance(e, InputError)
        assert e.estimate_bytes == est and e.limit_bytes == 1000
        assert format_bytes(est) in str(e) and "35" in str(e)
        # at exactly the estimate it is allowed; None disables the check
        assert build_graph(occ, "strict", memory_limit=est).n == n
        assert build_graph(occ, "strict", memory_limit=None).n == n

    def test_memory_limit_radius(self):
        occ = grid(6, 6)
        est = radius_memory_estimate(36, 2)
        with pytest.raises(MemoryLimitError) as ei:
            build_graph(occ, "touch", radius=2, memory_limit=est - 1)
        assert format_bytes(est) in str(ei.value) and ei.value.estimate_bytes == est

    def test_memory_estimates(self):
        assert visibility_memory_estimate(0) == 0
        assert visibility_memory_estimate(10) >= 10 * 9 * 4  # at least the CSR indices
        assert radius_memory_estimate(10, 1) >= 10 * 8 * 4
        assert radius_memory_estimate(10, 2) > radius_memory_estimate(10, 1)

    def test_bad_radius(self):
        with pytest.raises(ValueError):
            build_graph(grid(4, 4), "strict", radius=0)

    def test_unknown_rule(self):
        with pytest.raises(InputError):
            build_graph(grid(2, 2), "nope")

    def test_g20_classic_touch(self):
        m = literature("g20_classic")
        g = build_graph(m.occupancy, "touch", seed_cell=(0, 0))
        assert g.n == 282 == m.free_count
        assert g.node((19, 19)) >= 0
        g8 = build_graph(m.occupancy, "touch", radius=1, seed_cell=(0, 0))
        assert g8.n == 282 and g8.n_edges < g.n_edges

    def test_g20_classic_strict_component(self):
        m = literature("g20_classic")
        g = build_graph(m.occupancy, "strict", radius=1, seed_cell=(0, 0))
        comp = bfs_component(m.occupancy, (0, 0), diagonal=False)
        assert {g.cell(i) for i in range(g.n)} == comp


class TestPathLength:
    def test_hand_made(self):
        assert path_length([(0, 0), (3, 4), (3, 5)]) == 6.0
        assert path_length([(2, 2)]) == 0.0 == path_length(np.zeros((0, 2), dtype=int))
        assert path_length([(0, 0), (1, 1)]) == np.sqrt(2.0)

    def test_same_float_as_the_planners(self):
        """Bit-for-bit the planners' own figure (summation order and per-segment formula kept)."""
        from bcaco.planners import path_length as planners_path_length

        rng = np.random.default_rng(5)
        for n in (2, 3, 17, 200):
            for _ in range(20):
                path = [tuple(int(v) for v in rng.integers(0, 300, 2)) for _ in range(n)]
                assert path_length(path) == planners_path_length(path)
