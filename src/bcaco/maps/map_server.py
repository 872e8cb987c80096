"""ROS map_server maps: a YAML file naming an image, read with map_server's rules.

``read_ros_yaml("map.yaml")`` (also ``bcaco.load_map("map.yaml")``) returns a :class:`GridMap` with the
map's ``resolution`` and ``origin``; :func:`read_ros_occupancy` returns the three-valued occupancy
(occupied / free / unknown) and the OccupancyGrid values map_server would publish.

The YAML keys (map_server's): ``image`` (path, relative to the YAML file unless absolute), ``resolution``
(m/pixel), ``origin`` ``[x, y, yaw]`` (pose of the lower-left pixel's corner; yaw is kept but, like Nav2's
costmap, not applied), ``negate`` (0/1 or a boolean), ``occupied_thresh``, ``free_thresh``, ``mode``
(``trinary`` (default), ``scale`` or ``raw``). ``image`` and ``resolution`` are required. map_server also
refuses a file without ``origin``, ``negate`` or the thresholds; bcaco then uses ``[0, 0, 0]``, ``0``,
``0.65`` and ``0.196`` (the values ROS's map_saver writes).

Pixel rule (ROS 1 map_server, ``image_loader.cpp``; ``flavor="ros1"``, the default). Per pixel, ``v`` is
the mean of its channels on 0–255 (grey: the value itself; colour: the mean of R, G, B, in ``trinary``
mode with alpha averaged in as a fourth channel, in ``scale``/``raw`` mode without it). With ``negate``,
``v = 255 − v``. Then ``p = (255 − v) / 255`` (so ``negate`` gives ``p = v / 255``), in float64, and

* ``p > occupied_thresh`` → occupied (100); ``p < free_thresh`` → free (0); otherwise:
* ``trinary``: unknown (−1);
* ``scale``: unknown (−1) if the pixel is fully transparent (alpha 0), else ``int(99 · (p − free) /
  (occupied − free))``, a value 0..98;
* ``raw``: no thresholds at all: the value is ``int(v)`` written into the int8 OccupancyGrid (so 255 reads
  as −1, unknown, and 101..254 as negative numbers, as map_server publishes them).

``flavor="nav2"`` follows ROS 2's nav2_map_server (``map_io.cpp``) instead, which differs only outside
trinary mode: ``scale`` marks *every* not fully opaque pixel unknown and uses ``rint(100 · ratio)``;
``raw`` ignores ``negate`` and keeps ``round(v)`` where it is 0..100, else unknown. (Its ``p`` is computed
as ``1 − v/255``; that differs from ROS 1's ``(255 − v)/255`` only in the last bit, which matters only for
a threshold that is exactly a multiple of 1/255.)

Planning grid (:mod:`bcaco.maps.occupancy`'s rule, the OccupancyGrid value read as costmap_2d's static
layer reads it, value as unsigned byte ``u``): ``u == 255`` (−1) is unknown, ``u >= lethal_threshold``
(default 100) is an obstacle, everything else is free. Unknown cells are obstacles with
``unknown="obstacle"`` (the default: a planner that treats unknown as free can leak through grey walls) or
free with ``unknown="free"``. With ``costs=True`` a free cell's value ``v`` in 1..99 (``scale``/``raw``
maps) becomes its cost ``v / 100`` (:func:`bcaco.maps.occupancy.value_costs`) instead of counting as plain
free. :func:`occupancy_from_ros` gives the OccupancyGrid fields map_server would publish for a map file.

The module registers ``.yaml`` / ``.yml`` and the ``ros:NAME`` scheme (the bundled ROS maps,
:func:`ros_map`) with :mod:`.registry`.

Image orientation: the first image row is the top of the map (largest y); cell ``(r, c)`` of the grid is
pixel row ``r``, column ``c``, and ``world = origin + resolution · (x, H − y)`` (SPEC §1) puts the
lower-left pixel's lower-left corner at the origin, as map_server does.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..files import check_input_file
from ..geometry.base import DEFAULT_MEMORY_LIMIT
from .grid import GridMap
from .image import Pixels, read_pixels
from .occupancy import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    OccupancyFields,
    check_fields,
    check_lethal,
    check_unknown,
    classify_values,
    planning_grid,
)
from .registry import register_reader, register_scheme

MODES = ("trinary", "scale", "raw")
FLAVORS = ("ros1", "nav2")
#: Defaults used when a YAML lacks these keys (map_server would refuse the file).
DEFAULT_OCCUPIED_THRESH = 0.65
DEFAULT_FREE_THRESH = 0.196
#: Bundled ROS maps (``src/bcaco/maps/data/ros/README.md`` gives sources and licences).
BUNDLED_ROS = {"tb3_sandbox": "tb3_sandbox.yaml"}


@dataclass(frozen=True)
class RosMapMeta:
    """The metadata of a map_server YAML, resolved (``image`` is an absolute or YAML-relative path)."""

    yaml_path: Path
    image: Path
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str

    def to_yaml_dict(self, image_name: str | None = None) -> dict:
        """The YAML mapping map_server reads (``image`` as given, or ``image_name``)."""
        return {
            "image": image_name if image_name is not None else str(self.image),
            "mode": self.mode,
            "resolution": self.resolution,
            "origin": [float(v) for v in self.origin],
            "negate": int(self.negate),
            "occupied_thresh": self.occupied_thresh,
            "free_thresh": self.free_thresh,
        }


@dataclass(frozen=True, eq=False)
class RosOccupancy:
    """Three-valued occupancy of a ROS map, in image row order (row 0 = top, as :class:`GridMap`).

    ``occupied``, ``free`` and ``unknown`` are boolean ``(H, W)`` masks that partition the map (``free``
    includes the intermediate ``scale``/``raw`` values below the lethal threshold); ``data`` holds the int8
    OccupancyGrid values map_server publishes (rows flipped back to image order); ``pixels`` the image.
    """

    occupied: np.ndarray
    free: np.ndarray
    unknown: np.ndarray
    data: np.ndarray
    meta: RosMapMeta
    pixels: Pixels

    def __iter__(self):  # occupied, free, unknown, meta = read_ros_occupancy(...)
        return iter((self.occupied, self.free, self.unknown, self.meta))

    @property
    def shape(self) -> tuple[int, int]:
        h, w = self.occupied.shape
        return h, w

    def counts(self) -> dict[str, int]:
        return {
            "occupied": int(self.occupied.sum()),
            "free": int(self.free.sum()),
            "unknown": int(self.unknown.sum()),
        }

    def to_grid(self, unknown: str = "obstacle", name: str | None = None, costs: bool = False) -> GridMap:
        """The planning grid: occupied cells, and unknown ones unless ``unknown="free"``; with ``costs``
        the free cells' values 1..99 as costs ``v / 100``."""
        return planning_grid(
            self.data,
            (self.occupied, self.free, self.unknown),
            unknown,
            costs=costs,
            resolution=self.meta.resolution,
            origin=self.meta.origin,
            name=self.meta.yaml_path.stem if name is None else name,
        )


def occupancy_from_ros(occ: RosOccupancy) -> OccupancyFields:
    """The OccupancyGrid fields map_server publishes for a map file read by :func:`read_ros_occupancy`
    (its values, rows flipped to bottom-first)."""
    m = occ.meta
    h, w = occ.shape
    return check_fields(np.asarray(occ.data)[::-1].reshape(-1), w, h, m.resolution, m.origin)


# --------------------------------------------------------------------------------------------------
# YAML
# --------------------------------------------------------------------------------------------------


def _number(doc: dict, key: str, src: Path, default=None) -> float:
    if key not in doc or doc[key] is None:
        if default is None:
            raise InputError(f"{src}: the map YAML has no '{key}'")
        return float(default)
    v = doc[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"{src}: '{key}' must be a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise InputError(f"{src}: '{key}' must be finite, got {v!r}")
    return v


def read_ros_meta(path: str | os.PathLike) -> RosMapMeta:
    """Parse and check a map_server YAML (the image is not read)."""
    import yaml  # here: PyYAML costs cold start; only ROS maps need it

    p = Path(path)
    check_input_file(p, "map file")
    try:
        text = p.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError(f"map file not found: {p}") from None
    except IsADirectoryError:
        raise InputError(f"map path is a directory, not a file: {p}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read map YAML {p}: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f", line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise InputError(f"{p}{where}: not valid YAML ({problem})") from None
    if not isinstance(doc, dict):
        raise InputError(f"{p}: a map_server YAML must be a mapping with 'image' and 'resolution' keys")
    image = doc.get("image")
    if image is None or (isinstance(image, str) and not image.strip()):
        raise InputError(f"{p}: the map YAML has no 'image' (the occupancy image file to read)")
    if not isinstance(image, str):
        raise InputError(f"{p}: 'image' must be a file name, got {image!r}")
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = p.parent / image_path
    if "resolution" not in doc or doc["resolution"] is None:
        raise InputError(f"{p}: the map YAML has no 'resolution' (metres per pixel)")
    res = _number(doc, "resolution", p)
    if res <= 0:
        raise InputError(f"{p}: 'resolution' must be positive, got {res:g}")
    origin = doc.get("origin", [0.0, 0.0, 0.0])
    if (
        not isinstance(origin, (list, tuple))
        or len(origin) != 3
        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in origin)
        or not all(math.isfinite(float(v)) for v in origin)
    ):
        raise InputError(f"{p}: 'origin' must be three numbers [x, y, yaw], got {origin!r}")
    negate = doc.get("negate", 0)
    if isinstance(negate, bool):
        neg = negate
    elif isinstance(negate, int):
        neg = negate != 0
    elif isinstance(negate, str) and negate.strip().lower() in ("true", "false", "0", "1"):
        neg = negate.strip().lower() in ("true", "1")
    else:
        raise InputError(f"{p}: 'negate' must be 0 or 1 (or true/false), got {negate!r}")
    occ_th = _number(doc, "occupied_thresh", p, DEFAULT_OCCUPIED_THRESH)
    free_th = _number(doc, "free_thresh", p, DEFAULT_FREE_THRESH)
    if not (0.0 <= free_th <= 1.0 and 0.0 <= occ_th <= 1.0):
        raise InputError(f"{p}: thresholds must be within [0, 1], got free {free_th:g}, occupied {occ_th:g}")
    if free_th > occ_th:
        raise InputError(f"{p}: free_thresh {free_th:g} is above occupied_thresh {occ_th:g}")
    mode = doc.get("mode", "trinary")
    if not isinstance(mode, str) or mode.strip().lower() not in MODES:
        raise InputError(f"{p}: 'mode' must be one of {', '.join(MODES)}, got {mode!r}")
    return RosMapMeta(
        yaml_path=p,
        image=image_path,
        resolution=res,
        origin=tuple(float(v) for v in origin),  # type: ignore[arg-type]
        negate=neg,
        occupied_thresh=occ_th,
        free_thresh=free_th,
        mode=mode.strip().lower(),
    )


# --------------------------------------------------------------------------------------------------
# pixel rule
# --------------------------------------------------------------------------------------------------


def _scale_ratio(p: np.ndarray, free_thresh: float, occupied_thresh: float) -> np.ndarray:
    """Where ``p`` lies between the thresholds (0 at free, 1 at occupied), as both loaders' scale mode."""
    if occupied_thresh > free_thresh:
        return (p - free_thresh) / (occupied_thresh - free_thresh)
    return p


def occupancy_values(
    pixels: Pixels,
    negate: bool,
    occupied_thresh: float,
    free_thresh: float,
    mode: str = "trinary",
    flavor: str = "ros1",
) -> np.ndarray:
    """The int8 OccupancyGrid values (image row order) map_server computes from ``pixels``."""
    if mode not in MODES:
        raise InputError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
    if flavor not in FLAVORS:
        raise InputError(f"flavor must be one of {', '.join(FLAVORS)}, got {flavor!r}")
    colour, alpha = pixels.colour, pixels.alpha
    if alpha is not None and mode == "trinary":  # both map_servers average alpha in, in trinary mode
        chans = np.concatenate([colour, alpha[:, :, None]], axis=2)
    else:
        chans = colour
    avg = chans.sum(axis=2) / float(chans.shape[2])
    opaque = np.ones(avg.shape, dtype=bool) if alpha is None else alpha >= 255.0
    transparent = np.zeros(avg.shape, dtype=bool) if alpha is None else alpha <= 0.0
    out = np.empty(avg.shape, dtype=np.int16)
    if flavor == "ros1":
        if negate:
            avg = 255.0 - avg
        if mode == "raw":
            u = np.clip(np.trunc(avg), 0, 255).astype(np.uint8)
            return u.view(np.int8)
        p = (255.0 - avg) / 255.0
        occupied = p > occupied_thresh
        free = p < free_thresh
        if mode == "trinary":
            out[:] = UNKNOWN
        else:
            ratio = _scale_ratio(p, free_thresh, occupied_thresh)
            out[:] = np.trunc(99.0 * np.clip(ratio, 0.0, 1.0)).astype(np.int16)
            out[transparent] = UNKNOWN
    else:  # nav2
        shade = avg / 255.0
        if mode == "raw":
            v = np.floor(shade * 255.0 + 0.5)  # std::round, half away from zero (v >= 0)
            out[:] = np.where((v >= 0) & (v <= 100), v, UNKNOWN).astype(np.int16)
            return out.astype(np.int8)
        p = shade if negate else 1.0 - shade
        occupied = occupied_thresh < p
        free = p < free_thresh
        if mode == "trinary":
            out[:] = UNKNOWN
        else:
            ratio = _scale_ratio(p, free_thresh, occupied_thresh)
            out[:] = np.rint(100.0 * np.clip(ratio, 0.0, 1.0)).astype(np.int16)
    out[free] = FREE
    out[occupied] = OCCUPIED
    if flavor == "nav2" and mode == "scale":
        out[~opaque] = UNKNOWN
    return out.astype(np.int8)


def read_ros_occupancy(
    path: str | os.PathLike,
    flavor: str = "ros1",
    lethal_threshold: int = 100,
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT,
) -> RosOccupancy:
    """The three-valued occupancy of a map_server YAML + image (see the module docstring for the rule).

    >>> occ = read_ros_occupancy(ros_map_path("tb3_sandbox"))
    >>> occ.counts()
    {'occupied': 870, 'free': 7903, 'unknown': 138683}
    """
    lethal = check_lethal(lethal_threshold)
    meta = read_ros_meta(path)
    if not meta.image.exists():
        raise InputError(f"{meta.yaml_path}: image file {meta.image} (named by 'image') not found")
    pixels = read_pixels(meta.image, what=f"image (of {meta.yaml_path.name})", memory_limit=memory_limit)
    data = occupancy_values(
        pixels, meta.negate, meta.occupied_thresh, meta.free_thresh, meta.mode, str(flavor).lower()
    )
    occupied, free, unknown = classify_values(data, lethal)
    return RosOccupancy(occupied, free, unknown, data, meta, pixels)


def read_ros_yaml(
    path: str | os.PathLike,
    unknown: str = "obstacle",
    flavor: str = "ros1",
    lethal_threshold: int = 100,
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT,
    costs: bool = False,
) -> GridMap:
    """A ROS map_server map (YAML + image) as a :class:`GridMap` with its resolution and origin.

    ``unknown="obstacle"`` (default) blocks unknown cells, ``unknown="free"`` opens them. An image too
    large for ``memory_limit`` bytes is refused from its header (:func:`~bcaco.maps.image.read_pixels`).
    ``costs=True`` keeps the free cells' values 1..99 as costs ``v / 100`` (``scale`` or ``raw`` maps).
    """
    unknown = check_unknown(unknown)
    return read_ros_occupancy(path, flavor, lethal_threshold, memory_limit).to_grid(unknown, costs=costs)


# --------------------------------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------------------------------


def write_ros_map(grid: GridMap, yaml_path: str | os.PathLike, image_name: str | None = None) -> Path:
    """Write ``grid`` as a map_server YAML + binary PGM pair (obstacle 0, free 254: map_saver's values).

    The PGM is written next to the YAML (``image_name`` defaults to the YAML's stem + ``.pgm``) and the
    YAML names it relatively, so the pair can be moved together. :func:`read_ros_yaml` reads it back equal
    to ``grid`` (same occupancy, resolution and origin). Returns the image path.
    """
    import yaml  # here: PyYAML costs cold start; only ROS maps need it

    yp = Path(yaml_path)
    if grid.resolution is None:
        raise InputError(
            f"cannot write ROS map {yp}: the map has no resolution (give the source one, e.g. resolution=)"
        )
    name = image_name or (yp.stem + ".pgm")
    ip = yp.parent / name
    h, w = grid.shape
    pixels = np.where(grid.occupancy, 0, 254).astype(np.uint8)
    header = f"P5\n# CREATOR: bcaco {grid.resolution!r} m/pix\n{w} {h}\n255\n".encode("ascii")
    origin = grid.origin or (0.0, 0.0, 0.0)
    doc = {
        "image": name,
        "mode": "trinary",
        "resolution": float(grid.resolution),
        "origin": [float(v) for v in origin],
        "negate": 0,
        "occupied_thresh": DEFAULT_OCCUPIED_THRESH,
        "free_thresh": DEFAULT_FREE_THRESH,
    }
    try:
        ip.write_bytes(header + pixels.tobytes())
        yp.write_text(yaml.safe_dump(doc, sort_keys=False, default_flow_style=None), encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write ROS map {yp}: {exc.strerror or exc}") from None
    return ip


# --------------------------------------------------------------------------------------------------
# bundled maps
# --------------------------------------------------------------------------------------------------


def _resolve_bundled(name: str) -> str:
    key = name.strip()
    for suffix in (".yaml", ".yml"):
        if key.endswith(suffix):
            key = key[: -len(suffix)]
    if key not in BUNDLED_ROS:
        raise InputError(f"unknown bundled ROS map {name!r}; bundled: {', '.join(BUNDLED_ROS)}")
    return key


def ros_map_path(name: str) -> Path:
    """Filesystem path of a bundled ROS map's YAML (its image sits next to it)."""
    from importlib import resources  # here: as in bcaco.maps.bundled (`import bcaco` stays lean)

    key = _resolve_bundled(name)
    return Path(str(resources.files("bcaco.maps").joinpath("data", "ros", BUNDLED_ROS[key])))


@cache
def _bundled(key: str, unknown: str, flavor: str, lethal: int, costs: bool = False) -> GridMap:
    return read_ros_yaml(ros_map_path(key), unknown, flavor, lethal, costs=costs).with_(name=key)


def ros_map(
    name: str,
    unknown: str = "obstacle",
    flavor: str = "ros1",
    lethal_threshold: int = 100,
    costs: bool = False,
) -> GridMap:
    """A bundled ROS map by name, e.g. ``ros_map("tb3_sandbox")`` (also ``load_map("ros:tb3_sandbox")``).

    ``tb3_sandbox``: Nav2's TurtleBot3 world, 384×384 px at 0.05 m, origin (−10, −10); Apache-2.0.
    """
    return _bundled(
        _resolve_bundled(name),
        check_unknown(unknown),
        str(flavor).lower(),
        int(lethal_threshold),
        bool(costs),
    )


register_reader(".yaml", read_ros_yaml)
register_reader(".yml", read_ros_yaml)
register_scheme("ros", ros_map)
