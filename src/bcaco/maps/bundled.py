"""Maps shipped inside the package: the small literature grids (sources in ``data/literature/README.md``)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from ..errors import InputError
from .grid import Cell, GridMap
from .readers import parse_text_grid
from .registry import register_scheme


@dataclass(frozen=True)
class LiteratureMap:
    """A bundled literature grid with its source's start/goal convention and reference optima."""

    name: str
    filename: str
    start: Cell
    goal: Cell
    collision: str
    #: (0,0) -> (N-1,N-1) reference lengths: 8-neighbour and exact any-angle, per collision rule.
    astar_tlbr: dict
    exact_tlbr: dict
    note: str = ""


def _g20(name: str, filename: str, astar: tuple, exact: tuple, note: str = "") -> LiteratureMap:
    """A 20x20 literature grid planned from (0,0) to (19,19) under ``touch``; ``astar`` and ``exact`` are
    the (touch, strict) reference lengths."""
    return LiteratureMap(
        name,
        filename,
        (0, 0),
        (19, 19),
        "touch",
        dict(zip(("touch", "strict"), astar, strict=True)),
        dict(zip(("touch", "strict"), exact, strict=True)),
        note,
    )


LITERATURE: dict[str, LiteratureMap] = {
    m.name: m
    for m in (
        _g20(
            "g20_classic",
            "g20_classic_xuedidi.txt",
            (34.3848, 37.8995),
            (34.0285, 36.8518),
            "the classic G2D/ACO 20x20 map, probably the paper's 20x20 map",
        ),
        _g20("g20_changerc77", "g20_changerc77.txt", (30.9706, 31.5563), (29.6065, 30.6828)),
        _g20(
            "g20_winsleo_traditional", "g20_winsleo_traditional.txt", (28.6274, 29.7990), (28.0565, 28.7155)
        ),
        _g20("g20_winsleo_improved", "g20_winsleo_improved.txt", (30.9706, 33.3137), (29.4203, 30.8466)),
        LiteratureMap(
            "g30_pso",
            "g30_unverified_pso_index66989519722.txt",
            (29, 0),
            (0, 29),
            "touch",
            {"touch": 45.1127, "strict": 47.4558},
            {"touch": 42.7230, "strict": 44.1372},
            "30x30 fixture of unresolved provenance; its source starts bottom-left",
        ),
    )
}


def _resolve(name: str) -> LiteratureMap:
    key = name.strip()
    if key.endswith(".txt"):
        key = key[:-4]
    if key in LITERATURE:
        return LITERATURE[key]
    for m in LITERATURE.values():  # the full file stem works too
        if m.filename[:-4] == key:
            return m
    valid = ", ".join(LITERATURE)
    raise InputError(f"unknown literature map {name!r}; bundled maps: {valid}")


@cache
def _load(filename: str, name: str) -> GridMap:
    from importlib import resources  # here: it imports tempfile, shutil, ... (`import bcaco` stays lean)

    text = resources.files("bcaco.maps").joinpath("data", "literature", filename).read_text("utf-8")
    return GridMap(parse_text_grid(text, f"literature:{name}"), name=name)


def literature(name: str) -> GridMap:
    """A bundled literature grid by name, e.g. ``literature("g20_classic")``.

    Names: ``g20_classic``, ``g20_changerc77``, ``g20_winsleo_traditional``, ``g20_winsleo_improved``,
    ``g30_pso`` (full file stems are accepted too).
    """
    m = _resolve(name)
    return _load(m.filename, m.name)


def literature_info(name: str) -> LiteratureMap:
    """Start/goal convention and reference optima of a bundled literature map."""
    return _resolve(name)


def _literature_scheme(name: str, **_options) -> GridMap:
    """``load_map("literature:NAME")`` (reader options do not apply to the bundled grids)."""
    return literature(name)


register_scheme("literature", _literature_scheme)
