"""Maps: the immutable :class:`GridMap` and its readers."""

from .bundled import LITERATURE, LiteratureMap, literature, literature_info
from .convert import fill_grid, inflate
from .grid import Cell, GridMap, Point
from .image import read_image  # importing image and ros registers .png .pgm .bmp .jpg .jpeg .yaml .yml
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
from .ros import read_ros_occupancy, read_ros_yaml, ros_map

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
    "read_image",
    "read_ros_occupancy",
    "read_ros_yaml",
    "ros_map",
    "fill_grid",
    "inflate",
]
