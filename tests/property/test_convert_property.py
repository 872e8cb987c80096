"""Properties of grid filling (paper Fig. 10) and robot-radius inflation (``bcaco.maps.convert``).

* Filling never turns a cell that holds an obstacle pixel free (looked up through world coordinates, so
  the coarse frame is checked too); with ``pad="free"`` and no fraction, a coarse obstacle always holds an
  obstacle pixel; coarse cell corners sit on fine pixel corners at the same world position.
* Inflating by ``r`` leaves every free cell's centre more than ``r`` from every obstacle square (exact:
  squared doubled distances are integers), and blocks only cells whose centre is within ``r``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bcaco.errors import InputError
from bcaco.maps import GridMap, fill_grid, inflate
from bcaco.maps.convert import block_size, clearance
from tests.helpers import grids


def dist4_to_squares(occ: np.ndarray) -> np.ndarray:
    """Brute force: 4·d² from every cell centre to the nearest obstacle square (int; -1 without obstacles)."""
    h, w = occ.shape
    obs = np.argwhere(occ)
    out = np.full((h, w), -1, dtype=np.int64)
    if len(obs) == 0:
        return out
    for r in range(h):
        for c in range(w):
            dr = np.abs(obs[:, 0] - r)
            dc = np.abs(obs[:, 1] - c)
            fr = np.where(dr > 0, 2 * dr - 1, 0)
            fc = np.where(dc > 0, 2 * dc - 1, 0)
            out[r, c] = int((fr * fr + fc * fc).min())
    return out


origins = st.tuples(
    st.floats(-50, 50, allow_nan=False, allow_infinity=False),
    st.floats(-50, 50, allow_nan=False, allow_infinity=False),
)


@given(
    occ=grids(1, 14, 0.4),
    k=st.integers(1, 5),
    res=st.sampled_from([0.05, 0.03, 0.1, 0.25]),
    origin=origins,
    pad=st.sampled_from(["obstacle", "free"]),
)
def test_filling_never_frees_an_obstacle_pixel(occ, k, res, origin, pad):
    fine = GridMap(occ, resolution=res, origin=origin)
    coarse = fill_grid(fine, cell_size=k * res, pad=pad)
    assert coarse.resolution == pytest.approx(k * res, rel=1e-12)
    assert coarse.origin == fine.origin
    h, w = occ.shape
    assert coarse.shape == (math.ceil(h / k), math.ceil(w / k))
    for r, c in np.argwhere(occ):
        world = fine.cell_to_world((int(r), int(c)))
        cell = coarse.world_to_cell(world)
        assert coarse.in_bounds(cell) and not coarse.is_free(cell), (r, c, cell)
    if pad == "free":  # the converse: a coarse obstacle holds an obstacle pixel
        for R, C in np.argwhere(coarse.occupancy):
            centres = [
                fine.world_to_cell(fine.cell_to_world((int(r), int(c))))
                for r in range(h)
                for c in range(w)
                if coarse.world_to_cell(fine.cell_to_world((r, c))) == (R, C)
            ]
            assert any(occ[r, c] for r, c in centres)
    # coarse cell corners are fine pixel corners at the same world position (lower-left anchoring)
    hc, wc = coarse.shape
    for R in range(hc + 1):
        for C in range(wc + 1):
            x, y = coarse.point_to_world((float(C), float(R)))
            fx, fy = fine.world_to_point((x, y))
            assert fx == pytest.approx(C * k, abs=1e-6) and fy == pytest.approx(h - (hc - R) * k, abs=1e-6)


@given(occ=grids(1, 12, 0.5), cells=st.integers(1, 12), fraction=st.sampled_from([0.0, 0.25, 0.5, 0.9]))
def test_fraction_rule_and_cells_option(occ, cells, fraction):
    fine = GridMap(occ)  # no resolution: --cells still works
    k = block_size(fine, cells=cells)
    coarse = fill_grid(fine, cells=cells, fraction=fraction, pad="free")
    assert max(coarse.shape) <= cells or k == 1
    h, w = occ.shape
    hc, wc = coarse.shape
    top = hc * k - h  # padding rows on top
    for R in range(hc):
        for C in range(wc):
            rows = [r for r in range(R * k - top, (R + 1) * k - top) if 0 <= r < h]
            cols = [c for c in range(C * k, (C + 1) * k) if 0 <= c < w]
            n = sum(bool(occ[r, c]) for r in rows for c in cols)
            assert bool(coarse.occupancy[R, C]) == (n > fraction * k * k)
    assert coarse.resolution is None and coarse.origin is None


@given(occ=grids(1, 12, 0.25), radius=st.floats(0.05, 4.0, allow_nan=False))
def test_inflation_keeps_every_free_centre_more_than_r_away(occ, radius):
    grid = GridMap(occ)
    out = inflate(grid, radius_cells=radius)
    d4 = dist4_to_squares(occ)
    r4 = (2 * radius) ** 2
    assert np.all(out.occupancy[occ])  # obstacles stay
    if not occ.any():
        assert not out.occupancy.any()
        return
    free = ~out.occupancy
    assert np.all(d4[free] > r4)  # exact: integers against the radius
    blocked = out.occupancy & ~occ
    assert np.all(d4[blocked] <= r4 * (1 + 1e-9))  # and nothing farther away was blocked


@given(occ=grids(2, 10, 0.3), k=st.sampled_from([6, 4, 3]))
def test_radius_in_metres_with_exact_ties(occ, k):
    # r = k·res in metres; a centre exactly k cells from a square (4d² = (2k)²) counts as within
    res = 0.05
    grid = GridMap(occ, resolution=res, origin=(-1.0, 2.0))
    out = inflate(grid, k * res)
    d4 = dist4_to_squares(occ)
    if occ.any():
        free = ~out.occupancy
        assert np.all(d4[free] > (2 * k) ** 2)
        assert np.all(out.occupancy[(d4 >= 0) & (d4 <= (2 * k) ** 2)])
        for r, c in np.argwhere(free)[:5]:
            assert clearance(grid, (int(r), int(c))) * (1 + 1e-12) > k * res
            assert clearance(grid, (int(r), int(c))) == pytest.approx(math.sqrt(d4[r, c]) / 2 * res)


def test_inflation_example_and_errors():
    g = GridMap([[0] * 7 for _ in range(7)], resolution=0.1)
    g = g.with_(occupancy=np.pad(np.ones((1, 1), bool), 3))
    out = inflate(g, 0.15)  # 1.5 cells: centres within 1.5 of the middle square
    d4 = dist4_to_squares(g.occupancy)
    assert out.occupancy.tolist() == (d4 <= 9).tolist()
    assert out.obstacle_count == 13  # the 3x3 block and the 4 cells two away along the axes (4d² = 9)
    for bad in (0, -0.1, float("nan")):
        with pytest.raises(InputError, match="robot radius must be positive"):
            inflate(g, bad)
    with pytest.raises(InputError, match="no resolution"):
        inflate(GridMap([[1, 0]]), 0.1)
    with pytest.raises(InputError, match="cell size must be positive"):
        fill_grid(g, cell_size=0)
    with pytest.raises(InputError, match="not a whole number"):
        fill_grid(g, cell_size=0.25)
    with pytest.raises(InputError, match="smaller than the map's resolution"):
        fill_grid(g, cell_size=0.01)
    with pytest.raises(InputError, match="fraction"):
        fill_grid(g, cell_size=0.2, fraction=1.0)
