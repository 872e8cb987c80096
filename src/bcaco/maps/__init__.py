"""Maps: the immutable :class:`GridMap`, its readers and :func:`load_map` (and :func:`inflation_costs`,
Nav2-style graded costs for a map).

:func:`load_map` finds the reader of a source in :mod:`.registry`; importing this package imports the
format modules, and each registers its reader there: :mod:`.readers` (text grids, ``.npy``, MovingAI),
:mod:`.image`, :mod:`.map_server` (ROS map_server YAML, ``ros:NAME``), :mod:`.bundled` (``literature:NAME``)
and :mod:`.bag_source` (ROS 2 bags).

The modules not imported here — :mod:`.pipeline` (load, fill, inflate), :mod:`.world` (world frames and
Path poses), :mod:`.synthetic` (random maps, the U-trap), :mod:`.bags` (ROS 2 bags), :mod:`.ros_messages`
(OccupancyGrid and Path messages) — are imported on first use (PEP 562): after ``import bcaco``,
``bcaco.maps.pipeline.prepare(...)`` just works. (:mod:`.occupancy`, OccupancyGrid values and fields,
comes with :mod:`.map_server`.)
"""

from . import bag_source  # noqa: F401  (registers the ROS 2 bag reader: .mcap, .db3, directories)
from .bundled import LITERATURE, LiteratureMap, literature, literature_info
from .convert import fill_grid, inflate
from .costs import inflation_costs
from .grid import Cell, GridMap, Point
from .image import read_image
from .map_server import read_ros_occupancy, read_ros_yaml, ros_map
from .readers import (
    ScenarioQuery,
    iter_scen,
    parse_movingai_map,
    parse_text_grid,
    read_movingai_map,
    read_npy,
    read_scen,
    read_txt,
)
from .registry import load_map, register_reader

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
    "inflation_costs",
]

#: Submodules imported on first attribute access.
_SUBMODULES = ("pipeline", "world", "synthetic", "bags", "ros_messages")


def __getattr__(name: str):
    if name not in _SUBMODULES:
        raise AttributeError(f"module 'bcaco.maps' has no attribute {name!r}")
    import importlib  # here: the lazy attribute hook (bags, world and the rest load only when used)

    module = importlib.import_module(f".{name}", __name__)
    globals()[name] = module
    return module


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES))
