"""From a map source to the grid a planner runs on: load (ROS YAML, image, grid file), fill, inflate.

:func:`prepare` is what ``bcaco plan`` and ``bcaco convert`` run (paper §V-C, Figs. 9–10):

1. **load** the source at full resolution (:func:`load_source`): a ROS map with map_server's rule and the
   ``unknown`` policy, an image with its grey-level ``threshold``/``invert``, or any grid file;
2. **fill** it to a coarser planning grid (``cell_size`` metres or ``cells`` along the longer side;
   :func:`~bcaco.maps.convert.fill_grid`);
3. **inflate** the planning grid by the robot's radius (:func:`~bcaco.maps.convert.inflate`);
4. **costs** (optional): the source's own values as costs (``costs=True``: a ROS map or bag,
   :func:`~bcaco.maps.occupancy.value_costs`; max-pooled by the filling) and / or Nav2-style inflation costs
   (``inflation_radius``; :func:`~bcaco.maps.costs.inflation_costs` of the filled grid, with the robot's
   radius as the inscribed radius unless ``inscribed_radius`` is given), combined cell-wise by the maximum.

The :class:`Scene` keeps every stage (for figures and checks); ``scene.grid`` is the planning grid.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..geometry.base import DEFAULT_MEMORY_LIMIT
from ..geometry.points import Point
from .convert import block_size, clearance, fill_grid, inflate
from .costs import NAV2_COST_SCALING_FACTOR, combine_costs, inflation_costs
from .grid import Cell, GridMap
from .image import IMAGE_EXTENSIONS, Pixels, image_occupancy, read_pixels
from .map_server import RosOccupancy, read_ros_occupancy, ros_map_path
from .occupancy import check_unknown
from .registry import load_map


@dataclass(frozen=True, eq=False)
class Scene:
    """Every stage from a source to a planning grid."""

    source: str
    kind: str  # "ros", "image" or "grid"
    fine: GridMap  # full resolution, unknown cells resolved by the policy
    filled: GridMap  # after grid filling (the fine grid when no cell size was asked for)
    grid: GridMap  # the planning grid: filled, then inflated
    block: int  # fine pixels per planning cell side
    ros: RosOccupancy | None = None
    pixels: Pixels | None = None
    threshold: float | None = None  # grey-level cut used for an image
    robot_radius: float | None = None  # metres (cells when the map has no resolution)
    unknown: str | None = None
    #: Where the planning grid's costs come from, for the summary (None: the grid has no costs).
    costs: str | None = None

    @property
    def cell_size(self) -> float | None:
        return self.grid.resolution

    def describe(self) -> str:
        """One line per stage, for the CLI summaries."""
        f = self.fine
        res = f" at {f.resolution:g} m/px" if f.resolution is not None else ""
        if self.ros is not None:
            c = self.ros.counts()
            what = (
                f"ROS map, {c['occupied']} occupied / {c['free']} free / {c['unknown']} unknown px "
                f"(unknown = {self.unknown})"
            )
        elif self.pixels is not None:
            what = f"image, obstacle = grey {'>=' if self.kind == 'image-inv' else '<'} {self.threshold:g}"
        else:
            what = "grid"
        lines = [f"source            {self.source}: {f.size_text} px{res}, {what}"]
        g, fl = self.grid, self.filled
        if self.block > 1:
            size = f"{fl.resolution:g} m" if fl.resolution is not None else f"{self.block} px"
            lines.append(
                f"planning grid     {fl.size_text} cells of {size} ({self.block}x{self.block} px), "
                f"{fl.obstacle_count} obstacle cells after filling"
            )
        if self.robot_radius is not None:
            unit = "m" if fl.resolution is not None else "cells"
            added = g.obstacle_count - fl.obstacle_count
            note = ""
            if added == 0 and fl.obstacle_count and fl.free_count:
                note = " (no free centre is within the radius: it is under half a cell)"
            lines.append(
                f"inflation         robot radius {self.robot_radius:g} {unit}: "
                f"{added} more obstacle cells, {g.free_count} free{note}"
            )
        if self.costs is not None and g.cost is not None:
            graded = int(((g.cost > 0) & ~g.occupancy).sum())
            lines.append(f"costs             {self.costs}: {graded} free cells with a cost > 0")
        if g.origin is not None and g.resolution is not None:
            x0, y0 = g.origin[0], g.origin[1]
            lines.append(
                f"world frame       origin ({x0:g}, {y0:g}), x in [{x0:g}, {x0 + g.width * g.resolution:g}], "
                f"y in [{y0:g}, {y0 + g.height * g.resolution:g}] m"
            )
        return "\n".join(lines)


def _is_ros(source: str) -> bool:
    return source.startswith("ros:") or Path(source).suffix.lower() in (".yaml", ".yml")


def load_source(
    source: str | os.PathLike | GridMap,
    unknown: str | None = None,
    threshold: float | str | None = None,
    invert: bool = False,
    resolution: float | None = None,
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT,
    costs: bool = False,
) -> Scene:
    """Load ``source`` at full resolution (a :class:`Scene` with no filling or inflation yet).

    ``unknown`` applies to ROS maps, ``threshold``/``invert`` to images, ``resolution`` to sources without
    one (images, grid files); an option that does not apply raises :class:`InputError`. An image (also a
    ROS map's) whose loading would need more than ``memory_limit`` bytes is refused from its header.
    ``costs`` (ROS maps) keeps the free cells' values 1..99 as costs ``v / 100``; a :class:`GridMap`
    source keeps its own costs.
    """
    if isinstance(source, GridMap):
        src, grid = source.name or "<map>", source
        kind, ros, pixels, t = "grid", None, None, None
    else:
        src = os.fspath(source)
        ros = pixels = t = None
        if _is_ros(src):
            if threshold is not None or invert:
                raise InputError(
                    f"{src}: --threshold/--invert apply to images; a ROS map's thresholds are in its YAML"
                )
            if resolution is not None:
                raise InputError(f"{src}: a ROS map's resolution is in its YAML; drop --resolution")
            path = ros_map_path(src.split(":", 1)[1]) if src.startswith("ros:") else Path(src)
            ros = read_ros_occupancy(path, memory_limit=memory_limit)
            unknown = check_unknown(unknown or "obstacle")
            grid = ros.to_grid(unknown, name=Path(path).stem, costs=costs)
            kind = "ros"
        elif Path(src).suffix.lower() in IMAGE_EXTENSIONS:
            if unknown is not None:
                raise InputError(
                    f"{src}: --unknown applies to ROS maps (.yaml); an image has no unknown cells"
                )
            pixels = read_pixels(src, memory_limit=memory_limit)
            occ, t = image_occupancy(pixels, 128.0 if threshold is None else threshold, invert)
            grid = GridMap(occ, name=Path(src).stem)
            kind = "image-inv" if invert else "image"
        else:
            given = [
                n
                for n, v in (("--unknown", unknown), ("--threshold", threshold), ("--invert", invert or None))
                if v is not None
            ]
            if given:
                raise InputError(f"{src}: {', '.join(given)} apply only to ROS maps and images")
            grid = load_map(src)
            kind = "grid"
    if costs and kind != "ros" and not isinstance(source, GridMap):
        raise InputError(f"{src}: --costs applies to ROS maps (.yaml) and ROS 2 bags (their 1..99 values)")
    if resolution is not None:
        if grid.resolution is not None:
            raise InputError(
                f"{src}: the map already has a resolution ({grid.resolution:g} m); drop --resolution"
            )
        r = float(resolution)
        if not (math.isfinite(r) and r > 0):
            raise InputError(f"--resolution must be positive, got {resolution!r}")
        grid = grid.with_(resolution=r, origin=(0.0, 0.0, 0.0))
    return Scene(src, kind, grid, grid, grid, 1, ros, pixels, t, None, unknown if kind == "ros" else None)


def prepare(
    source: str | os.PathLike | GridMap,
    cell_size: float | None = None,
    cells: int | None = None,
    fraction: float | None = None,
    robot_radius: float | None = None,
    pad: str = "obstacle",
    unknown: str | None = None,
    threshold: float | str | None = None,
    invert: bool = False,
    resolution: float | None = None,
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT,
    costs: bool = False,
    inflation_radius: float | None = None,
    cost_scaling: float | None = None,
    inscribed_radius: float | None = None,
) -> Scene:
    """Load, fill and inflate (see the module docstring). ``robot_radius`` is in metres (in cells for a
    map without resolution); ``None`` leaves the obstacles as they are. ``memory_limit`` (bytes, ``None``
    = no limit) bounds what loading an image may take (:func:`load_source`).

    Costs: ``costs`` reads a ROS map's values as costs; ``inflation_radius`` (metres) adds Nav2-style
    inflation costs with ``cost_scaling`` (1/m, default Nav2's 10) and ``inscribed_radius`` (metres,
    default ``robot_radius``, else 0)."""
    if inflation_radius is None and (cost_scaling is not None or inscribed_radius is not None):
        raise InputError(
            "--cost-scaling and --inscribed-radius shape inflation costs: give --inflation-radius"
        )
    scene = load_source(source, unknown, threshold, invert, resolution, memory_limit, costs)
    fine = scene.fine
    if cell_size is not None or cells is not None:
        k = block_size(fine, cell_size, cells)
        filled = fill_grid(fine, cell_size, cells, fraction, pad)
    else:
        if fraction is not None:
            raise InputError("--fraction needs --cell-size or --cells (it is a grid-filling option)")
        k, filled = 1, fine
    grid = filled
    if robot_radius is not None:
        if filled.resolution is not None:
            grid = inflate(filled, robot_radius)
        else:
            grid = inflate(filled, radius_cells=robot_radius)
    what = None
    if costs:
        what = "the source's values 1..99 / 100"
        if grid.cost is None:  # a source without values (e.g. a bag read elsewhere): no costs from it
            grid = grid.with_cost(np.zeros(grid.shape))
    if inflation_radius is not None:
        if filled.resolution is None:
            raise InputError(
                f"{scene.source}: --inflation-radius is in metres, but the map has no resolution "
                "(give --resolution)"
            )
        r_in = inscribed_radius if inscribed_radius is not None else (robot_radius or 0.0)
        f = NAV2_COST_SCALING_FACTOR if cost_scaling is None else cost_scaling
        infl = inflation_costs(filled, r_in, inflation_radius, f)
        grid = grid.with_cost(combine_costs(grid.cost, infl))
        note = f"inflation {float(inflation_radius):g} m, scaling {float(f):g}/m, inscribed {float(r_in):g} m"
        what = note if what is None else f"{what} and {note}"
    return Scene(
        scene.source,
        scene.kind,
        fine,
        filled,
        grid,
        k,
        scene.ros,
        scene.pixels,
        scene.threshold,
        None if robot_radius is None else float(robot_radius),
        scene.unknown,
        what,
    )


def world_to_cell(scene: Scene, xy: tuple[float, float], what: str) -> Cell:
    """The planning-grid cell under world point ``xy`` (metres); :class:`InputError` outside the map."""
    g = scene.grid
    if g.resolution is None:
        raise InputError(f"{what} in world coordinates needs a map with a resolution")
    cell = g.world_to_cell(xy)
    if not g.in_bounds(cell):
        raise _outside(g, xy, what)
    return cell


def world_to_point(scene: Scene, xy: tuple[float, float], what: str) -> Point:
    """World point ``xy`` (metres) as a :class:`~bcaco.geometry.points.Point` of the planning grid (grid
    units, not snapped to a cell: corner mode's endpoints); :class:`InputError` outside the map's box
    ``[0, W] × [0, H]`` (its border included)."""
    g = scene.grid
    if g.resolution is None:
        raise InputError(f"{what} in world coordinates needs a map with a resolution")
    x, y = g.world_to_point(xy)
    point = Point(x, y)  # held to 2^-16 grid units, which also drops the float noise of the division
    if not (0 <= point.x <= g.width and 0 <= point.y <= g.height):
        raise _outside(g, xy, what)
    return point


def _outside(g: GridMap, xy: tuple[float, float], what: str) -> InputError:
    x0, x1, y0, y1 = g.world_extent()
    return InputError(
        f"{what} ({xy[0]:g}, {xy[1]:g}) m is outside the map: x in [{x0:g}, {x1:g}], y in [{y0:g}, {y1:g}] m"
    )


def check_endpoint(scene: Scene, end: Cell | Point, what: str) -> None:
    """Raise :class:`InputError` when ``end`` (a cell, or a :class:`~bcaco.geometry.points.Point` inside a
    cell) is free before inflation but inside an inflated obstacle, giving the clearance available there
    (other problems are left to the planner's own checks; a point on a grid line is left to them too)."""
    if scene.robot_radius is None:
        return
    if isinstance(end, Point):
        if end.x.is_integer() or end.y.is_integer():
            return
        cell = (math.floor(end.y), math.floor(end.x))
        where = f"{end.x:.10g},{end.y:.10g} (in cell {cell[0]},{cell[1]})"
    else:
        cell, where = end, f"{end[0]},{end[1]}"
    if not scene.filled.in_bounds(cell):
        return
    if scene.filled.is_free(cell) and not scene.grid.is_free(cell):
        c = clearance(scene.filled, cell)
        unit = "m" if scene.filled.resolution is not None else "cells"
        raise InputError(
            f"{what} {where} lies inside an inflated obstacle: its centre is {c:.3f} {unit} from "
            f"the nearest obstacle, within --robot-radius {scene.robot_radius:g} {unit} "
            f"(clearance available there: {c:.3f} {unit}); move it or use a smaller radius"
        )
