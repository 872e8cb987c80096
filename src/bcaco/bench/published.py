"""What others published for the benchmark problems, as :class:`~bcaco.bench.cases.Published` records.

* The paper's Table II (:data:`PAPER_TABLE_II`): the optimal path lengths its BC-ACO and TDI-MSACO
  report on the 20×20 and 30×30 maps (any-angle moves, so they are set beside our corner-mode lengths).
* The MovingAI any-angle maps (:func:`anyangle_published`): per scen query, in scen order, the length and
  run time of ANYA (``results/anya_<map>_result.csv``, Harabor & Oz's Java ANYA: ``length`` is the
  any-angle optimum, ``runt_micro`` its run time in µs) and of Polyanya
  (``results/polyanya_<map>_result.csv``, C++: ``length``, ``time`` in µs). Both take the scen's
  ``(x, y)`` as lattice points (the GPPC convention; the README of the data folder explains the files).
  Their times were measured on another machine, in another language: the report says so wherever it
  shows them.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Sequence
from pathlib import Path

from ..errors import InputError
from ..geometry.points import Point
from .cases import Published

#: The MovingAI any-angle maps whose published results the ``anyangle`` suite reads.
ANYANGLE_MAPS = ("AR0500SR", "random512-20-0", "maze512-2-5", "Milan_1_1024")

#: The paper's Table II: optimal path length (m = grid units) per literature map and algorithm, for the
#: algorithms whose paths turn anywhere (BC-ACO's adaptive steps, TDI-MSACO's multi-step moves).
PAPER_TABLE_II: dict[str, dict[str, float]] = {
    "g20_classic": {"BC-ACO": 30.9300, "TDI-MSACO": 31.2163},
    "g30_pso": {"BC-ACO": 47.2496, "TDI-MSACO": 47.6054},
}

_POINT = re.compile(r"^\((-?\d+),(-?\d+)\)$")


def paper_published(map_name: str) -> tuple[Published, ...]:
    """The paper's Table II lengths on ``map_name`` (none for a map it does not report)."""
    return tuple(
        Published(f"paper {alg}", length) for alg, length in PAPER_TABLE_II.get(map_name, {}).items()
    )


def _rows(path: Path) -> list[dict[str, str]]:
    if not path.is_file():
        raise InputError(f"{path}: not found (the published any-angle results)")
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f, delimiter=";"))


def _number(row: dict[str, str], key: str, path: Path, k: int) -> float:
    try:
        return float(row[key])
    except (KeyError, TypeError, ValueError):
        raise InputError(f"{path}, row {k}: no number in column {key!r}") from None


def anyangle_published(
    results: Path, name: str, endpoints: Sequence[tuple[Point, Point]]
) -> list[tuple[Published, ...]]:
    """Per query of map ``name``, in scen order: ANYA's length (the reference) and run time, and
    Polyanya's. ``endpoints`` are the queries' lattice points ``(start, goal)``: every ANYA row must name
    the same ones (its ``start`` and ``target`` columns, ``(x,y)``), and each file must have a row per
    query, else an :class:`InputError`."""
    anya_path = results / f"anya_{name}_result.csv"
    poly_path = results / f"polyanya_{name}_result.csv"
    anya, poly = _rows(anya_path), _rows(poly_path)
    for path, rows in ((anya_path, anya), (poly_path, poly)):
        if len(rows) != len(endpoints):
            raise InputError(f"{path}: {len(rows)} rows, but the scen has {len(endpoints)} queries")
    out: list[tuple[Published, ...]] = []
    for k, (a, p, (start, goal)) in enumerate(zip(anya, poly, endpoints, strict=True)):
        for col, point in (("start", start), ("target", goal)):
            m = _POINT.match((a.get(col) or "").strip())
            if m is None or (float(m[1]), float(m[2])) != (point.x, point.y):
                raise InputError(
                    f"{anya_path}, row {k}: {col} {a.get(col)!r} is not the scen's query {k} point {point}"
                )
        if int(_number(p, "index", poly_path, k)) != k:
            raise InputError(f"{poly_path}, row {k}: index {p.get('index')!r}, expected {k}")
        out.append(
            (
                Published(
                    "ANYA",
                    _number(a, "length", anya_path, k),
                    1e-6 * _number(a, "runt_micro", anya_path, k),
                    reference=True,
                ),
                Published(
                    "Polyanya", _number(p, "length", poly_path, k), 1e-6 * _number(p, "time", poly_path, k)
                ),
            )
        )
    return out
