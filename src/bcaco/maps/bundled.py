"""Maps shipped inside the package: the small literature grids (sources in ``data/literature/README.md``)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from importlib import resources

from ..errors import InputError
from .grid import Cell, GridMap
from .readers import parse_text_grid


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


LITERATURE: dict[str, LiteratureMap] = {
    m.name: m
    for m in (
        LiteratureMap(
            "g20_classic",
            "g20_classic_xuedidi.txt",
            (0, 0),
            (19, 19),
            "touch",
            {"touch": 34.3848, "strict": 37.8995},
            {"touch": 34.0285, "strict": 36.8518},
            "the classic G2D/ACO 20x20 map, probably the paper's 20x20 map",
        ),
        LiteratureMap(
            "g20_changerc77",
            "g20_changerc77.txt",
            (0, 0),
            (19, 19),
            "touch",
            {"touch": 30.9706, "strict": 31.5563},
            {"touch": 29.6065, "strict": 30.6828},
        ),
        LiteratureMap(
            "g20_winsleo_traditional",
            "g20_winsleo_traditional.txt",
            (0, 0),
            (19, 19),
            "touch",
            {"touch": 28.6274, "strict": 29.7990},
            {"touch": 28.0565, "strict": 28.7155},
        ),
        LiteratureMap(
            "g20_winsleo_improved",
            "g20_winsleo_improved.txt",
            (0, 0),
            (19, 19),
            "touch",
            {"touch": 30.9706, "strict": 33.3137},
            {"touch": 29.4203, "strict": 30.8466},
        ),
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
