"""Maps: the immutable :class:`GridMap` and its readers."""

from .bundled import LITERATURE, LiteratureMap, literature, literature_info
from .grid import Cell, GridMap, Point
from .readers import (
    ScenarioQuery,
    iter_scen,
    load_map,
    parse_movingai_map,
    parse_text_grid,
    read_movingai_map,
    read_npy,
    read_scen,
    read_txt,
    register_reader,
)

__all__ = [
    "Cell",
    "GridMap",
    "LITERATURE",
    "LiteratureMap",
    "Point",
    "ScenarioQuery",
    "iter_scen",
    "literature",
    "literature_info",
    "load_map",
    "parse_movingai_map",
    "parse_text_grid",
    "read_movingai_map",
    "read_npy",
    "read_scen",
    "read_txt",
    "register_reader",
]
