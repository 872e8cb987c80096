"""The exact segment cost integral (issue 16) against an independent rational reference.

:func:`reference_segment_cost` does not use the lattice traversal: it collects every parameter ``t`` at
which the segment meets a grid line as an exact :class:`fractions.Fraction`, sorts them, and gives each
piece between consecutive crossings the field of the cell that contains the piece's midpoint.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from bcaco.errors import InputError
from bcaco.geometry import cost_field, edge_costs, path_cost, prune_path_cost, segment_cost
from bcaco.geometry.cost import segment_cost_kernel, segment_free_cost_kernel
from bcaco.geometry.segment import segment_free, segment_free_kernel
from tests.helpers import cells, grids

MORE = settings(max_examples=4 * settings().max_examples)


def reference_segment_cost(field: np.ndarray, a, b) -> float:
    """``∫ field ds`` from the centre of ``a`` to that of ``b``, crossings in exact rationals."""
    (r0, c0), (r1, c1) = a, b
    x0, y0 = Fraction(2 * c0 + 1, 2), Fraction(2 * r0 + 1, 2)
    dx, dy = c1 - c0, r1 - r0
    ts = {Fraction(0), Fraction(1)}
    for k in range(min(c0, c1) + 1, max(c0, c1) + 1):  # vertical grid lines x = k between the centres
        ts.add((k - x0) / dx)
    for k in range(min(r0, r1) + 1, max(r0, r1) + 1):
        ts.add((k - y0) / dy)
    order = sorted(ts)
    total = Fraction(0)
    for t0, t1 in zip(order, order[1:], strict=False):
        mid = (t0 + t1) / 2
        x, y = x0 + mid * dx, y0 + mid * dy
        total += (t1 - t0) * Fraction(float(field[math.floor(y), math.floor(x)]))
    return float(total) * math.hypot(dx, dy)


@st.composite
def field_and_pairs(draw, n_pairs: int = 8):
    """A field of values in [1, 6] (sides 1..14) and cell pairs inside it."""
    h = draw(st.integers(1, 14))
    w = draw(st.integers(1, 14))
    field = draw(hnp.arrays(np.float64, (h, w), elements=st.floats(1.0, 6.0, allow_nan=False)))
    pairs = draw(st.lists(st.tuples(cells((h, w)), cells((h, w))), min_size=1, max_size=n_pairs))
    return field, pairs


@MORE
@given(field_and_pairs())
def test_segment_cost_matches_the_rational_reference(case):
    field, pairs = case
    for a, b in pairs:
        ref = reference_segment_cost(field, a, b)
        got = segment_cost(field, a, b)
        assert got == pytest.approx(ref, rel=1e-9, abs=1e-9), (a, b)


@MORE
@given(field_and_pairs(), st.data())
def test_the_one_pass_free_cost_test_is_the_free_test_then_the_integral(case, data):
    """Theta*'s shortcut kernel equals ``segment_free_kernel`` followed by ``segment_cost_kernel`` (bit for
    bit, under both rules), cut to inf where the sum would not be below the bound."""
    field, pairs = case
    occ = data.draw(hnp.arrays(np.bool_, field.shape, elements=st.booleans()))
    base = data.draw(st.sampled_from([0.0, 0.5, 3.25]))
    for a, b in pairs:
        for strict in (0, 1):
            free = segment_free_kernel(occ, a[0], a[1], b[0], b[1], strict)
            full = base + segment_cost_kernel(field, a[0], a[1], b[0], b[1])
            for bound in (math.inf, full, math.nextafter(full, math.inf), full * 0.7 + 0.1):
                got = segment_free_cost_kernel(occ, field, a[0], a[1], b[0], b[1], strict, base, bound)
                assert got == (full if free and full < bound else math.inf), (a, b, strict, bound)


@given(field_and_pairs())
def test_segment_cost_is_symmetric_and_bounded_by_the_field(case):
    field, pairs = case
    for a, b in pairs:
        d = math.dist(a, b)
        got = segment_cost(field, a, b)
        assert got == pytest.approx(segment_cost(field, b, a), rel=1e-12, abs=1e-12)
        assert field.min() * d * (1 - 1e-12) <= got <= field.max() * d * (1 + 1e-12)


@given(st.integers(1, 30), st.integers(1, 30), st.data())
def test_a_field_of_ones_gives_the_euclidean_length(h, w, data):
    ones = np.ones((h, w))
    a = data.draw(cells((h, w)))
    b = data.draw(cells((h, w)))
    assert segment_cost(ones, a, b) == pytest.approx(math.dist(a, b), rel=1e-12, abs=1e-12)


@given(field_and_pairs(n_pairs=6))
def test_path_cost_is_the_sum_of_its_segments_in_order(case):
    field, pairs = case
    path = [p for pair in pairs for p in pair]
    want = 0.0
    for a, b in zip(path, path[1:], strict=False):
        want += segment_cost(field, a, b)
    assert path_cost(field, path) == want  # the same floats, added in the same order


@given(field_and_pairs(n_pairs=3))
def test_edge_costs_are_the_directed_segment_costs(case):
    field, pairs = case
    rows = np.array([p[0] for pair in pairs for p in pair], dtype=np.int32)
    cols = np.array([p[1] for pair in pairs for p in pair], dtype=np.int32)
    n = len(rows)
    indptr = np.arange(0, n * n + 1, n, dtype=np.int64)
    indices = np.tile(np.arange(n, dtype=np.int32), n)
    got = edge_costs(indptr, indices, rows, cols, field)
    for i in range(n):
        for j in range(n):
            assert got[i * n + j] == segment_cost_kernel(field, rows[i], cols[i], rows[j], cols[j])


def test_exact_values_of_small_cases():
    row = np.array([[1.0, 2.0, 3.0]])
    assert segment_cost(row, (0, 0), (0, 2)) == 0.5 * 1 + 2 + 0.5 * 3
    # Through the lattice point between four cells: the two side cells are touched at a point only.
    corner = np.array([[1.0, 50.0], [70.0, 3.0]])
    assert segment_cost(corner, (0, 0), (1, 1)) == pytest.approx(math.sqrt(2) * (0.5 + 1.5), rel=1e-15)
    # (0,0) -> (1,2): crosses x=1 at t=1/4, y=1 at t=1/2, x=2 at t=3/4: cells (0,0) (0,1) (1,1) (1,2).
    f = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    assert segment_cost(f, (0, 0), (1, 2)) == pytest.approx(math.sqrt(5) * (1 + 2 + 5 + 6) / 4, rel=1e-15)
    assert segment_cost(f, (1, 1), (1, 1)) == 0.0
    assert path_cost(f, [(0, 0)]) == 0.0


def test_cost_field_and_bad_input():
    c = np.array([[0.0, 0.5], [1.0, 0.25]])
    field = cost_field(c, 3.0)
    assert field.tolist() == [[1.0, 2.5], [4.0, 1.75]] and not field.flags.writeable
    with pytest.raises(InputError, match="outside the 2x2 cost field"):
        segment_cost(field, (0, 0), (2, 0))
    with pytest.raises(InputError, match="2-D"):
        path_cost(np.ones(3), [(0, 0), (0, 1)])


@given(grids(2, 10, 0.35), st.data())
def test_cost_pruning_never_raises_length_or_cost_and_stays_free(occ, data):
    free = [tuple(map(int, c)) for c in np.argwhere(~occ)]
    if len(free) < 3:
        return
    h, w = occ.shape
    field = data.draw(hnp.arrays(np.float64, (h, w), elements=st.floats(1.0, 6.0, allow_nan=False)))
    # A random walk of 8-neighbour steps between free cells (touch rule): a free path to prune.
    start = data.draw(st.sampled_from(free))
    path = [start]
    for _ in range(data.draw(st.integers(2, 12))):
        r, c = path[-1]
        steps = [
            (r + dr, c + dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)
            if (dr or dc) and segment_free(occ, (r, c), (r + dr, c + dc), "touch")
        ]  # fmt: skip
        if not steps:
            break
        path.append(data.draw(st.sampled_from(steps)))
    pruned = prune_path_cost(occ, field, path, "touch")
    assert pruned[0] == path[0] and pruned[-1] == path[-1]
    assert all(segment_free(occ, a, b, "touch") for a, b in zip(pruned, pruned[1:], strict=False))
    assert path_cost(field, pruned) <= path_cost(field, path) * (1 + 1e-12)
    length = sum(math.dist(a, b) for a, b in zip(pruned, pruned[1:], strict=False))
    assert length <= sum(math.dist(a, b) for a, b in zip(path, path[1:], strict=False)) + 1e-9
