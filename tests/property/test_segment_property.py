"""The numba segment kernel agrees with the independent Fraction reference (tests/helpers.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bcaco.geometry import first_collision, segment_free
from tests.helpers import cells, free_cells, grids, random_grid, reference_segment_free

RULES = ("strict", "touch")
#: These examples are cheap (a few ms): run more of them than the loaded profile's default.
MORE = settings(max_examples=4 * settings().max_examples)


@st.composite
def grid_and_pairs(draw, n_pairs: int = 8):
    """A map (sides 1..12, density 0..0.5) and cell pairs, most of them between free cells."""
    occ = draw(grids(1, 12, 0.5))
    free = free_cells(occ)
    any_cell = cells(occ.shape)
    one = st.one_of(st.sampled_from(free), any_cell) if free else any_cell
    pairs = draw(st.lists(st.tuples(one, one), min_size=1, max_size=n_pairs))
    return occ, pairs


@MORE
@given(grid_and_pairs())
def test_kernel_matches_reference(case):
    occ, pairs = case
    for a, b in pairs:
        for rule in RULES:
            assert segment_free(occ, a, b, rule) == reference_segment_free(occ, a, b, rule), (a, b, rule)


@given(grid_and_pairs())
def test_strict_free_implies_touch_free_and_symmetry(case):
    occ, pairs = case
    for a, b in pairs:
        strict = segment_free(occ, a, b, "strict")
        touch = segment_free(occ, a, b, "touch")
        assert not strict or touch
        assert strict == segment_free(occ, b, a, "strict")
        assert touch == segment_free(occ, b, a, "touch")


@given(grid_and_pairs())
def test_two_point_path_agrees_with_segment(case):
    occ, pairs = case
    for a, b in pairs:
        for rule in RULES:
            assert (first_collision(occ, [a, b], rule) == -1) == segment_free(occ, a, b, rule)


@MORE
@given(
    st.integers(1, 6).flatmap(
        lambda k: st.tuples(st.just(k), st.integers(1, 12 // k), st.integers(1, 12 // k))
    ),
    st.data(),
)
def test_segments_through_grid_points(shape_case, data):
    """Segments whose direction has a common factor pass through grid points: the hard cases.

    The endpoint b = a + k·(dr, dc) with odd dr, dc (k ≥ 2) passes through lattice points; obstacles are
    drawn dense around the segment's bounding box.
    """
    k, dr, dc = shape_case
    dr = dr if dr % 2 else dr - 1
    dc = dc if dc % 2 else dc - 1
    dr, dc = max(dr, 1), max(dc, 1)
    h, w = k * dr + 1, k * dc + 1
    occ = data.draw(
        st.lists(st.booleans(), min_size=h * w, max_size=h * w).map(lambda v: np.array(v).reshape(h, w))
    )
    flip_r, flip_c = data.draw(st.booleans()), data.draw(st.booleans())
    a = (h - 1 if flip_r else 0, w - 1 if flip_c else 0)
    b = (0 if flip_r else h - 1, 0 if flip_c else w - 1)
    occ[a] = occ[b] = False
    for rule in RULES:
        assert segment_free(occ, a, b, rule) == reference_segment_free(occ, a, b, rule), (a, b, rule)


@pytest.mark.parametrize("seed", range(6))
def test_exhaustive_small_maps(seed):
    """Every cell pair of a few seeded 6x7 maps, both rules (deterministic, complements hypothesis)."""
    rng = np.random.default_rng(seed)
    occ = random_grid(rng, 6, 7, density=0.1 + 0.08 * seed)
    all_cells = [(r, c) for r in range(6) for c in range(7)]
    for i, a in enumerate(all_cells):
        for b in all_cells[i:]:
            for rule in RULES:
                want = reference_segment_free(occ, a, b, rule)
                assert segment_free(occ, a, b, rule) == want, (a, b, rule)
