"""Small shared helpers for the test suite: random maps, an independent reference segment test, data paths.

Import it as ``from tests.helpers import ...``. This works because ``tests/`` is a regular package
(``tests/__init__.py``) and ``tests/conftest.py`` puts the project root at the front of ``sys.path``, so it
works in every pytest import mode and from any working directory. Subfolders of ``tests/`` may or may not
have their own ``__init__.py``; either way the import above works.

API (keep it small; other test files rely on it):

* :func:`random_grid` — a random occupancy array from a numpy ``Generator``.
* :func:`free_cells` — the free cells of an occupancy array, row-major.
* :func:`segment_meets_box` — exact ``fractions.Fraction`` Liang–Barsky clipping of a segment against a
  closed or open box: the suite's one exact clipping reference.
* :func:`reference_segment_free` — the exact reference segment test (:func:`segment_meets_box` against
  each obstacle square), written independently of :mod:`bcaco.geometry.segment`.
* :func:`reference_edges` — brute-force set of directed visibility edges (optionally radius-bounded).
* :func:`reference_point_segment_free` — the exact reference of corner mode's ``touch`` and ``gppc`` rules
  for segments between real points (rationals), independent of :mod:`bcaco.geometry.corners`.
* Hypothesis strategies: :func:`grids`, :func:`cells`, :func:`free_cells_pair`, :func:`grid_with_free_pair`.
* :data:`PROJECT_ROOT`, :data:`SHARED_DATA` and :func:`shared_data` (returns a path or skips the test).
* :func:`run_cli` and :func:`assert_input_error` — the CLI in-process, and its one-line bad-input contract.

Conventions are SPEC §1: occupancy ``(H, W)``, True = obstacle, cells ``(row, col)``, cell ``(r, c)`` is the
square ``x ∈ [c, c+1], y ∈ [r, r+1]`` with centre ``(c + 0.5, r + 0.5)``.
"""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

Cell = tuple[int, int]

#: The project root (the folder holding ``pyproject.toml``).
PROJECT_ROOT = Path(__file__).resolve().parent.parent
#: The shared data folder, ``project_root/../shared/data`` (may be absent on a bare checkout).
SHARED_DATA = PROJECT_ROOT.parent / "shared" / "data"

__all__ = [
    "PROJECT_ROOT",
    "SHARED_DATA",
    "cells",
    "free_cells",
    "free_cells_pair",
    "grid_with_free_pair",
    "grids",
    "random_grid",
    "reference_edges",
    "reference_point_segment_free",
    "reference_segment_free",
    "segment_meets_box",
    "run_cli",
    "assert_input_error",
    "shared_data",
    "missing_data_reason",
]


def missing_data_reason(path: Path) -> str:
    """The skip reason of a test whose data file or folder ``path`` is absent: where it is looked for and
    how to get it (docs/data.md)."""
    return (
        f"shared data not available: {path} (these tests read the data folder ../shared/data beside the "
        "checkout: MovingAI maps, literature grids, ROS maps; docs/data.md says where each comes from and "
        "how to get it)"
    )


def shared_data(*parts: str) -> Path:
    """``SHARED_DATA / parts``; calls ``pytest.skip`` when that file or folder does not exist."""
    p = SHARED_DATA.joinpath(*parts)
    if not p.exists():
        pytest.skip(missing_data_reason(p))
    return p


# -- random maps -------------------------------------------------------------------------------


def random_grid(rng: np.random.Generator, h: int, w: int, density: float) -> np.ndarray:
    """A ``(h, w)`` boolean occupancy array, each cell an obstacle with probability ``density``."""
    return rng.random((h, w)) < density


def free_cells(occ: np.ndarray) -> list[Cell]:
    """The free cells ``(row, col)`` of ``occ`` in row-major order."""
    return [(int(r), int(c)) for r, c in np.argwhere(~np.asarray(occ, dtype=bool))]


# -- the reference segment test ----------------------------------------------------------------


def segment_meets_box(p0, d, lo, hi, closed: bool) -> bool:
    """Exact Liang–Barsky: does ``p0 + t·d``, ``t ∈ [0, 1]``, meet the box ``lo ≤ p ≤ hi`` (closed) or
    ``lo < p < hi`` (open)? Points are ``(x, y)`` of integers or :class:`Fraction` values; the parameters
    are exact :class:`Fraction` values. The one exact clipping reference of the test suite."""
    lows = [Fraction(0)]
    highs = [Fraction(1)]
    for k in range(2):
        # constraints  -d·t <= p0 - lo  and  d·t <= hi - p0  (strict for the open box)
        for p, q in ((-d[k], p0[k] - lo[k]), (d[k], hi[k] - p0[k])):
            if p == 0:
                if q < 0 or (not closed and q == 0):
                    return False  # parallel to this boundary and outside it
                continue
            t = Fraction(q, p)
            if p < 0:
                lows.append(t)
            else:
                highs.append(t)
    if closed:
        return max(lows) <= min(highs)
    # Open box: t > every box low, t < every box high, 0 <= t <= 1. The set is non-empty iff the largest
    # lower bound is below the smallest upper one ("<" is right also when 0 or 1 is the binding bound).
    return max(lows) < min(highs)


def reference_segment_free(occ: np.ndarray, a: Cell, b: Cell, collision: str = "strict") -> bool:
    """Exact reference: is the segment between the centres of cells ``a`` and ``b`` free?

    For every obstacle square the segment is clipped (exact rationals, coordinates doubled so centres are
    odd integers): under ``"strict"`` it collides iff it meets the *closed* square, under ``"touch"`` iff
    it meets the *open* square. Cells outside the map give False. Slow (pure Python); use on small maps.
    """
    if collision not in ("strict", "touch"):
        raise ValueError(f"unknown collision rule {collision!r}")
    occ = np.asarray(occ, dtype=bool)
    h, w = occ.shape
    (r0, c0), (r1, c1) = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
    if not (0 <= r0 < h and 0 <= c0 < w and 0 <= r1 < h and 0 <= c1 < w):
        return False
    p0 = (2 * c0 + 1, 2 * r0 + 1)  # (x, y) doubled
    d = (2 * (c1 - c0), 2 * (r1 - r0))
    closed = collision == "strict"
    # Only squares inside the cells' bounding box can meet the segment (it lies within the box of the
    # two centres, half a cell away from every square outside it): a speed-up, not a change of answer.
    rlo, rhi = min(r0, r1), max(r0, r1)
    clo, chi = min(c0, c1), max(c0, c1)
    for r, c in np.argwhere(occ[rlo : rhi + 1, clo : chi + 1]):
        r, c = int(r) + rlo, int(c) + clo
        if segment_meets_box(p0, d, (2 * c, 2 * r), (2 * c + 2, 2 * r + 2), closed):
            return False
    return True


def reference_edges(
    occ: np.ndarray, collision: str = "strict", radius: int | None = None, nodes: list[Cell] | None = None
) -> set[tuple[Cell, Cell]]:
    """All directed pairs ``(a, b)``, ``a != b``, of ``nodes`` (default: every free cell) with a free
    reference segment, restricted to Chebyshev distance ``<= radius`` when given."""
    nodes = free_cells(occ) if nodes is None else [tuple(n) for n in nodes]
    out: set[tuple[Cell, Cell]] = set()
    for i, a in enumerate(nodes):
        for b in nodes[i + 1 :]:
            if radius is not None and max(abs(a[0] - b[0]), abs(a[1] - b[1])) > radius:
                continue
            if reference_segment_free(occ, a, b, collision):
                out.add((a, b))
                out.add((b, a))
    return out


# -- the reference segment test between real points (corner mode) ------------------------------


def _cell_blocked(occ: np.ndarray, r: int, c: int) -> bool:
    h, w = occ.shape
    return not (0 <= r < h and 0 <= c < w) or bool(occ[r, c])


def reference_point_segment_free(occ: np.ndarray, p, q, rule: str) -> bool:
    """Exact reference of corner mode's rules for the segment between the real points ``p`` and ``q``
    (``(x, y)`` of :class:`Fraction` or int; distinct, inside the map), written independently of
    :mod:`bcaco.geometry.corners`: every parameter where the segment meets a grid line is found as a
    rational and sorted, and the midpoint of each piece between two of them tested. ``touch``: no midpoint
    inside a blocked cell's open interior (a midpoint on a grid line is free). ``gppc``: every midpoint in
    some free cell taken as a closed square (outside the map blocked), and no double corner (two diagonal
    cells blocked, the other two free) strictly inside the segment."""
    if rule not in ("touch", "gppc"):
        raise ValueError(f"unknown corner rule {rule!r}")
    occ = np.asarray(occ, dtype=bool)
    p = (Fraction(p[0]), Fraction(p[1]))
    q = (Fraction(q[0]), Fraction(q[1]))
    d = (q[0] - p[0], q[1] - p[1])
    ts = {Fraction(0), Fraction(1)}
    for k in range(2):
        if d[k] != 0:
            lo, hi = sorted((p[k], q[k]))
            for line in range(int(math.floor(lo)), int(math.ceil(hi)) + 1):
                t = (line - p[k]) / d[k]
                if 0 < t < 1:
                    ts.add(t)
    ts_sorted = sorted(ts)

    def at(t):
        return (p[0] + t * d[0], p[1] + t * d[1])

    def cells_of(pt):
        xs = [int(pt[0]) - 1, int(pt[0])] if pt[0].denominator == 1 else [int(math.floor(pt[0]))]
        ys = [int(pt[1]) - 1, int(pt[1])] if pt[1].denominator == 1 else [int(math.floor(pt[1]))]
        return [(r, c) for r in ys for c in xs]

    for a, b in zip(ts_sorted[:-1], ts_sorted[1:], strict=True):
        mid = at((a + b) / 2)
        on_line = mid[0].denominator == 1 or mid[1].denominator == 1
        if rule == "touch" and on_line:
            continue
        if all(_cell_blocked(occ, r, c) for r, c in cells_of(mid)):
            return False
    if rule == "gppc":
        for t in ts_sorted[1:-1]:
            pt = at(t)
            if pt[0].denominator == 1 and pt[1].denominator == 1:
                x, y = int(pt[0]), int(pt[1])
                nw, ne = _cell_blocked(occ, y - 1, x - 1), _cell_blocked(occ, y - 1, x)
                sw, se = _cell_blocked(occ, y, x - 1), _cell_blocked(occ, y, x)
                if (nw and se and not ne and not sw) or (ne and sw and not nw and not se):
                    return False
    return True


# -- hypothesis strategies ---------------------------------------------------------------------


@st.composite
def grids(draw, min_side: int = 1, max_side: int = 12, max_density: float = 0.5) -> np.ndarray:
    """Boolean occupancy arrays with sides in ``[min_side, max_side]`` and obstacle density up to
    ``max_density``. Shrinks towards small, obstacle-free maps."""
    h = draw(st.integers(min_side, max_side))
    w = draw(st.integers(min_side, max_side))
    k = draw(st.integers(0, int(round(max_density * 1000))))
    vals = draw(hnp.arrays(np.int16, (h, w), elements=st.integers(0, 999)))
    return vals >= 1000 - k


def cells(shape: tuple[int, int]) -> st.SearchStrategy[Cell]:
    """Any cell ``(row, col)`` of a map of this shape."""
    return st.tuples(st.integers(0, shape[0] - 1), st.integers(0, shape[1] - 1))


def free_cells_pair(occ: np.ndarray) -> st.SearchStrategy[tuple[Cell, Cell]]:
    """Two free cells of ``occ`` (possibly equal); ``st.nothing()`` when the map has no free cell."""
    free = free_cells(occ)
    if not free:
        return st.nothing()
    one = st.sampled_from(free)
    return st.tuples(one, one)


@st.composite
def grid_with_free_pair(
    draw, min_side: int = 1, max_side: int = 12, max_density: float = 0.5
) -> tuple[np.ndarray, Cell, Cell]:
    """``(occ, a, b)``: a map from :func:`grids` with two cells drawn anywhere and then made free."""
    occ = draw(grids(min_side, max_side, max_density)).copy()
    a = draw(cells(occ.shape))
    b = draw(cells(occ.shape))
    occ[a] = False
    occ[b] = False
    return occ, a, b


# -- the command line, in-process ---------------------------------------------------------------


def run_cli(capsys, *parts):
    """``bcaco.cli.main`` on the arguments; string parts are split as a shell would, paths kept whole.

    Returns ``(exit code, stdout, stderr)``.
    """
    import shlex

    from bcaco import cli

    argv: list[str] = []
    for part in parts:
        argv += shlex.split(part) if isinstance(part, str) else [str(part)]
    code = cli.main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def assert_input_error(code: int, err: str, *fragments: str) -> None:
    """Bad input: exit 2 and exactly one stderr line ``error: ...`` containing every fragment."""
    assert code == 2, err
    assert err.startswith("error: "), err
    assert err.count("\n") == 1 and err.endswith("\n"), f"not one line: {err!r}"
    assert "Traceback" not in err
    for f in fragments:
        assert f in err, f"{f!r} not in {err!r}"
