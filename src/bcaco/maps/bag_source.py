"""ROS 2 bags as map sources: the registry's entry for a bag, and :func:`is_bag`.

A ``.mcap`` or ``.db3`` file, or a directory whose name has no other registered extension (a rosbag2
directory; ``grid.txt/`` stays a map path and gets the text reader's error), is read by :func:`read_bag`,
which :mod:`.registry` holds under those keys. The bag code itself (:mod:`.bags`, and ``rosbags`` under it)
is imported only when a bag is read, so that ``import bcaco`` and plans on other maps do not load it.
"""

from __future__ import annotations

import os

from .grid import GridMap
from .registry import DIRECTORY, find_reader, register_reader

#: Suffixes of a ROS 2 bag file (MCAP, or the sqlite3 storage of a rosbag2 directory).
BAG_SUFFIXES = (".mcap", ".db3")


def read_bag(path: str | os.PathLike, **options) -> GridMap:
    """The map of a bag (:func:`bcaco.maps.bags.read_map_bag`; ``load_map``'s ``bag_index=`` is its
    ``index=``)."""
    # here: the bag code loads when a bag is read, not with `import bcaco` (cold start)
    from .bags import read_map_bag

    if "bag_index" in options:
        options["index"] = options.pop("bag_index")
    return read_map_bag(path, **options)


def is_bag(path: str | os.PathLike) -> bool:
    """True for what :func:`~bcaco.maps.registry.load_map` reads as a ROS 2 bag."""
    return find_reader(path) is read_bag


for _key in (*BAG_SUFFIXES, DIRECTORY):
    register_reader(_key, read_bag)
