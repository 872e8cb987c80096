"""Lazy candidate rows by one visibility sweep (issue 12, item 4): on every cell of random windows the sweep
accepts exactly the cells the segment test accepts, under both collision rules, at every window radius it
handles, in the map's interior and against its edges, on open, cluttered and maze-like maps."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from bcaco.geometry import segment_free
from bcaco.geometry.candidates import (
    MAX_SWEEP_RADIUS,
    NO_SWEEP,
    ensure_row,
    lazy_candidates,
    shadow_table,
)
from bcaco.geometry.graph import component_nodes
from tests.helpers import reference_segment_free


def row_of(cs, i):
    start, length = ensure_row(cs, i)
    return cs.pool_idx[start : start + length].tolist(), cs.pool_d[start : start + length].tolist()


def expected_row(occ, rows, cols, node_of, i, radius, collision):
    """The row by definition: every other node within ``radius`` whose segment is free, row-major."""
    h, w = occ.shape
    ri, ci = int(rows[i]), int(cols[i])
    ids, dists = [], []
    for r in range(max(0, ri - radius), min(h, ri + radius + 1)):
        for c in range(max(0, ci - radius), min(w, ci + radius + 1)):
            j = int(node_of[r * w + c])
            if j >= 0 and j != i and segment_free(occ, (ri, ci), (r, c), collision):
                ids.append(j)
                dists.append(float(np.sqrt(float((ri - r) ** 2 + (ci - c) ** 2))))
    return ids, dists


@st.composite
def maps(draw):
    """Random maps: uniform clutter, or a maze-like lattice of 1-cell walls with gaps."""
    h = draw(st.integers(1, 40))
    w = draw(st.integers(1, 40))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    if draw(st.booleans()):
        occ = rng.random((h, w)) < draw(st.sampled_from([0.0, 0.1, 0.25, 0.45, 0.6]))
    else:
        period = draw(st.integers(2, 5))
        occ = np.zeros((h, w), dtype=bool)
        occ[::period, :] = True
        occ[:, ::period] = True
        occ &= rng.random((h, w)) < 0.8  # gaps in the walls
    return occ


@settings(max_examples=60, deadline=None)
@given(
    occ=maps(),
    collision=st.sampled_from(["strict", "touch"]),
    radius=st.one_of(st.integers(1, 8), st.integers(9, MAX_SWEEP_RADIUS)),
    pick=st.integers(0, 2**32 - 1),
)
def test_sweep_rows_equal_the_segment_test_on_every_cell(occ, collision, radius, pick):
    free = np.argwhere(~occ)
    if len(free) == 0:
        return
    seed_cell = tuple(int(v) for v in free[pick % len(free)])
    rows, cols, node_of = component_nodes(occ, collision, seed_cell)
    strict = 1 if collision == "strict" else 0
    swept = lazy_candidates(occ, rows, cols, node_of, strict, radius, 1 << 20)
    assert swept.sweep.blocked.shape[0] == 2 * radius + 1, "rows of this radius are swept"
    # the same rows by one segment test per cell (the fallback of unswept radii)
    tested = lazy_candidates(occ, rows, cols, node_of, strict, radius, 1 << 20)._replace(sweep=NO_SWEEP)
    n = rows.shape[0]
    nodes = range(n) if n <= 60 else np.random.default_rng(pick).permutation(n)[:60]
    for i in nodes:
        i = int(i)
        expect = expected_row(occ, rows, cols, node_of, i, radius, collision)
        assert row_of(swept, i) == expect
        assert row_of(tested, i) == expect


@settings(max_examples=40, deadline=None)
@given(radius=st.integers(1, 6), collision=st.sampled_from(["strict", "touch"]), data=st.data())
def test_shadows_are_the_cells_each_segment_meets(radius, collision, data):
    """An obstacle at offset q shadows target t iff the segment centre → t meets q's square (closed under
    strict, open under touch), decided by the suite's independent exact clipping reference."""
    mask, lo, hi, dist = shadow_table(radius, 1 if collision == "strict" else 0)
    w = 2 * radius + 1
    offsets = st.tuples(st.integers(0, w - 1), st.integers(0, w - 1))
    t = data.draw(offsets.filter(lambda p: p != (radius, radius)))
    for q in range(w * w):
        qr, qc = divmod(q, w)
        if (qr, qc) in ((radius, radius), t):
            continue
        occ = np.zeros((w, w), dtype=bool)
        occ[qr, qc] = True
        meets = not reference_segment_free(occ, (radius, radius), t, collision)
        assert bool((mask[q, t[0]] >> t[1]) & 1) == meets
        if meets:
            assert lo[q] <= t[0] < hi[q]
    assert dist[t[0] * w + t[1]] == np.sqrt(float((t[0] - radius) ** 2 + (t[1] - radius) ** 2))


def test_unbounded_and_wide_rows_are_tested_cell_by_cell():
    occ = np.zeros((5, 70), dtype=bool)
    occ[2, 30] = True
    rows, cols, node_of = component_nodes(occ, "strict", (0, 0))
    for radius in (None, 0, MAX_SWEEP_RADIUS + 1):
        cs = lazy_candidates(occ, rows, cols, node_of, 1, radius, 1 << 20)
        assert cs.sweep.blocked.shape[0] == 0
        i = int(node_of[2 * 70 + 0])
        bound = radius if radius else 10**6
        assert row_of(cs, i) == expected_row(occ, rows, cols, node_of, i, bound, "strict")
