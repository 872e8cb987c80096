"""The map readers' registry: one table from file extension, and one from scheme, to a reader.

:func:`load_map` looks a source up and calls what it finds; it knows no format itself. Each format's
module registers its reader when it is imported (:mod:`bcaco.maps` imports them all):

* by extension (:func:`register_reader`): ``.txt .npy .map`` (:mod:`.readers`), ``.png .pgm .bmp .jpg
  .jpeg`` (:mod:`.image`), ``.yaml .yml`` (:mod:`.map_server`), ``.mcap .db3`` and :data:`DIRECTORY`, a
  directory whose name has no registered extension (:mod:`.bag_source`: a ROS 2 bag);
* by scheme (:func:`register_scheme`), for ``"SCHEME:NAME"`` sources: ``literature`` (:mod:`.bundled`),
  ``ros`` (:mod:`.map_server`).

A reader takes the path (or, for a scheme, the ``NAME``) and :func:`load_map`'s options; a new format is
one more entry.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from ..errors import InputError
from ..files import check_input_file
from .grid import GridMap

#: A reader: ``(path or NAME, **options) -> GridMap``.
Reader = Callable[..., GridMap]

#: The key a directory is looked up by when its name has no registered extension.
DIRECTORY = "/"

#: File extension (lower case, with the dot; or :data:`DIRECTORY`) → reader ``(path, **options)``.
READERS: dict[str, Reader] = {}
#: ``"SCHEME:NAME"`` sources → loader ``(name, **options)``.
SCHEMES: dict[str, Reader] = {}


def register_reader(ext: str, reader: Reader) -> None:
    """Register a reader for a file extension (lower case, with the dot), or for :data:`DIRECTORY`."""
    READERS[ext.lower()] = reader


def register_scheme(scheme: str, loader: Reader) -> None:
    """Register a loader for ``"scheme:NAME"`` sources of :func:`load_map`."""
    SCHEMES[scheme] = loader


def _lookup(source: str) -> tuple[Reader | None, str | Path]:
    """The reader of ``source`` (None when none is registered) and what it is given: the ``NAME`` of a
    registered ``"SCHEME:NAME"``, else the path."""
    scheme, sep, name = source.partition(":")
    if sep and scheme in SCHEMES:
        return SCHEMES[scheme], name
    p = Path(source)
    key = p.suffix.lower()
    if key not in READERS and p.is_dir():
        key = DIRECTORY
    return READERS.get(key), p


def find_reader(source: str | os.PathLike) -> Reader | None:
    """The reader :func:`load_map` would call for ``source``, or None when no registered reader takes it."""
    return _lookup(os.fspath(source))[0]


def load_map(path: str | os.PathLike | GridMap, **options) -> GridMap:
    """Load a map with the reader registered for it (see the module docstring); ``options`` go to the reader.

    Accepts a file path (by extension), ``"literature:NAME"`` for the bundled literature grids (see
    :func:`bcaco.maps.literature`), ``"ros:NAME"`` for the bundled ROS maps (see :func:`bcaco.maps.ros_map`),
    a ROS 2 bag — a directory, ``.mcap`` or ``.db3`` — read by :func:`bcaco.maps.bags.read_map_bag`
    (``topic=``, ``bag_index=``, ``unknown=``, ``lethal_threshold=``), and an existing :class:`GridMap`
    (returned as is).
    """
    if isinstance(path, GridMap):
        return path
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(
            "map must be a path, a 'literature:NAME' / 'ros:NAME' name or a GridMap, got "
            f"{type(path).__name__}"
        )
    reader, target = _lookup(os.fspath(path))
    if isinstance(target, Path):
        check_input_file(target, "map file")
    if reader is None:
        ext = Path(target).suffix.lower()
        known = ", ".join(sorted(k for k in READERS if k != DIRECTORY))
        raise InputError(f"{target}: unknown map extension {ext or '(none)'!r}; known: {known}")
    return reader(target, **options)
