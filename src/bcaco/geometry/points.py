"""Real points on the grid's plane: :class:`Point` and the fixed-point form the exact kernels take.

A point is ``(x, y)`` in grid units, x along columns and y down rows: cell ``(r, c)`` is the closed square
``[c, c+1] × [r, r+1]``, its centre ``Point(c + 0.5, r + 0.5)``, and the lattice points — the cells'
corners — are the points with integer coordinates (SPEC §1).

**Exactness.** Every collision decision about points is made in 64-bit integers: a point is held as
``(round(x · 2^16), round(y · 2^16))`` (:data:`FP_BITS` fractional bits, :func:`to_fixed`). Lattice points,
cell centres and every coordinate with at most 16 binary fractional digits are held exactly; any other
coordinate is rounded to the nearest multiple of 2^-16 grid units (about 0.8 µm on a 5 cm grid) once, when
the point is made, and every result reports the point so held (:meth:`Point.exact`). With coordinates up
to :data:`MAX_SIDE` · 2^16 < 2^31, the cross products of the segment tests stay below 2^62.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Real

import numpy as np

from ..errors import InputError

#: Fractional bits of the fixed-point coordinates the kernels take.
FP_BITS = 16
#: One grid unit in fixed point.
FP_ONE = 1 << FP_BITS
#: Largest map side (cells) on which points are handled exactly in 64-bit integers.
MAX_SIDE = (1 << (31 - FP_BITS)) - 1


@dataclass(frozen=True, order=True)
class Point:
    """A point ``(x, y)`` in grid units (x along columns, y down rows; see the module docstring). Its
    coordinates are held to 2^-16 grid units (:func:`to_fixed`): ``Point(0.1, 0.2).x`` is the multiple of
    2^-16 nearest to 0.1. Frozen and hashable; ``tuple(p)`` is ``(x, y)``."""

    x: float
    y: float

    def __post_init__(self) -> None:
        for name in ("x", "y"):
            value = getattr(self, name)
            if isinstance(value, bool) or type(value).__name__ == "bool_" or not isinstance(value, Real):
                raise InputError(f"Point {name} must be a finite number, got {value!r}")
            v = float(value)
            if not math.isfinite(v):
                raise InputError(f"Point {name} must be a finite number, got {value!r}")
            if abs(v) > MAX_SIDE + 1:
                raise InputError(f"Point {name}={v:g} is beyond every map bcaco holds ({MAX_SIDE} a side)")
            object.__setattr__(self, name, round(v * FP_ONE) / FP_ONE)

    def __iter__(self):
        yield self.x
        yield self.y

    def __getitem__(self, i: int) -> float:
        return (self.x, self.y)[i]

    def __len__(self) -> int:
        return 2

    def __repr__(self) -> str:
        return f"Point({self.x:.10g}, {self.y:.10g})"

    def fixed(self) -> tuple[int, int]:
        """``(X, Y)``: the point in fixed point (multiples of 2^-16 as integers)."""
        return round(self.x * FP_ONE), round(self.y * FP_ONE)

    @property
    def is_lattice(self) -> bool:
        """True for a lattice point (both coordinates integers: a corner of the cells)."""
        return self.x.is_integer() and self.y.is_integer()

    @classmethod
    def centre(cls, cell: tuple[int, int]) -> Point:
        """The centre of cell ``(row, col)``."""
        r, c = cell
        return cls(c + 0.5, r + 0.5)


def to_fixed(x: float) -> int:
    """``x`` grid units as fixed-point integer: ``round(x · 2^16)``."""
    return round(float(x) * FP_ONE)


def from_fixed(v: int) -> float:
    """A fixed-point integer back to grid units (exact: a multiple of 2^-16 is a float)."""
    return v / FP_ONE


def _blocked(occ: np.ndarray, r: int, c: int) -> bool:
    h, w = occ.shape
    return not (0 <= r < h and 0 <= c < w) or bool(occ[r, c])


def home_cell(occ: np.ndarray, point: Point, collision: str, label: str, size_text: str) -> tuple[int, int]:
    """The cell ``(row, col)`` a corner-mode endpoint lies in, checked: inside the map and in free space,
    else an :class:`InputError` naming ``label``. Free space: under ``gppc`` some free cell, taken as a
    closed square, holds the point; under ``touch`` no blocked cell's open interior does (every point of a
    grid line is free). The cell: of several free ones holding it the first of south-east, south-west,
    north-east, north-west (under ``touch`` a point on a grid line between blocked cells: the south-east
    one, blocked); under ``gppc`` a double corner's own cell (south-east, whose top-left corner it is), or
    an error when that is blocked (the GPPC rule admits no endpoint there)."""
    h, w = occ.shape
    x, y = point.x, point.y
    if not (0 <= x <= w and 0 <= y <= h):
        raise InputError(f"{label} {point} is outside the {size_text} map (x in 0..{w}, y in 0..{h})")
    c, r = math.floor(x), math.floor(y)
    cols = [c, c - 1] if x.is_integer() else [c]
    rows = [r, r - 1] if y.is_integer() else [r]
    around = [(rr, cc) for rr in rows for cc in cols]
    free = [cell for cell in around if not _blocked(occ, *cell)]
    on_line = x.is_integer() or y.is_integer()
    if not free and not (collision == "touch" and on_line):
        raise InputError(f"{label} {point} is inside an obstacle (no free cell holds it)")
    if collision == "gppc" and x.is_integer() and y.is_integer():
        xi, yi = int(x), int(y)
        nw, ne = _blocked(occ, yi - 1, xi - 1), _blocked(occ, yi - 1, xi)
        sw, se = _blocked(occ, yi, xi - 1), _blocked(occ, yi, xi)
        if nw and se and not ne and not sw:
            raise InputError(
                f"{label} {point} is a double corner whose own cell ({yi},{xi}) is blocked: the gppc rule "
                "admits no start or goal there"
            )
    if free:
        return free[0]
    return (min(max(r, 0), h - 1), min(max(c, 0), w - 1))
