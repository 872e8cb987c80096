"""What the ROS planner node does, without ROS: its names, parameters, map preparation, one GetPlan
request → poses, the warm-up.

:data:`PARAMETERS` are the node's ROS parameters and their defaults; :class:`NodeConfig` holds them
validated (:func:`config_from_values` checks the values a user set, one :class:`~bcaco.errors.InputError`
per problem; :func:`parse_params` reads ``params``, the planner's parameters as ``KEY=VALUE`` strings).
:func:`prepare_map` turns an ``OccupancyGrid`` message into the planning grid with
:func:`bcaco.maps.pipeline.prepare` (fill to ``cell_size``, inflate by ``robot_radius``; with
``cost_weight > 0`` the free cells' values 1..99, a Nav2 costmap's inflation, become costs ``v / 100``
that the planner weighs by ``cost_weight``). :func:`warm_up` plans once on a small map (the node runs it
in a thread at start and when ``planner`` changes). :func:`plan_poses` answers one request:

1. both poses must be in the map's frame (an empty ``frame_id``, the pose's or the map's, matches any; there
   is no TF lookup) and lie on the map;
2. the start cell must be free on the planning grid (after inflation);
3. the goal cell is used when it is free and connected to the start; otherwise, with ``tolerance > 0``
   (metres, as Nav2 uses ``GetPlan``'s field), the free cell of the start's component whose centre is
   nearest to the goal point, if that centre is within ``tolerance`` of it (ties: the first in row-major
   order);
4. ``bcaco.solve`` plans between the two cells; the poses are the path's cell centres (``smooth=none``) or
   the smoothed trajectory (``lqs``, ``bspline``), in world coordinates, with the first position replaced by
   the requested start and — when the goal cell was not moved by the tolerance — the last by the requested
   goal, which also keeps its orientation. Every other orientation faces the next pose
   (:func:`bcaco.maps.world.headings`).

With ``vertices=corners`` (corner mode: paths through the cells' corners, ``collision`` ``touch`` or
``gppc``) the start and goal poses become points of the planning grid without snapping to a cell
(:func:`bcaco.maps.pipeline.world_to_point`, held to 2^-16 grid units), each checked to lie in free space
(a goal that does not, or that the start cannot reach, moves with ``tolerance > 0`` to the nearest point
of a free cell of the start's component, if that is within ``tolerance``); ``bcaco.solve`` plans between
the two points, and the poses are the path's points (or the smoothed trajectory's) in the map frame, the
last keeping the goal's orientation when the goal was not moved (:func:`plan_corner_poses`).

Any problem is an :class:`InputError` with one line that says what is wrong (the node logs it and answers
an empty path).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import api
from ..errors import InputError
from ..geometry.base import DEFAULT_RULES, check_vertices
from ..geometry.corners import point_free
from ..geometry.graph import DEFAULT_MEMORY_LIMIT, components
from ..geometry.points import Point, home_cell
from ..geometry.segment import rule_code
from ..maps.grid import Cell, GridMap
from ..maps.occupancy import DEFAULT_LETHAL_THRESHOLD, check_unknown
from ..maps.occupancy import check_lethal as _check_lethal
from ..maps.pipeline import Scene, prepare, world_to_point
from ..maps.ros_messages import grid_from_msg, stamp_ns
from ..maps.world import cell_centres, headings, points_to_world
from ..planners.base import get_planner
from ..planners.params import parse_param_items
from ..planners.result import PlanResult
from ..smoothing import METHODS as SMOOTH_METHODS
from ..smoothing import check_x_safe, trajectory_for

#: The node's name and its interfaces (relative names: a namespace and remappings apply).
NODE_NAME = "bcaco_planner"
MAP_TOPIC = "map"
COSTMAP_TOPIC = "global_costmap/costmap"
SERVICE = "plan_path"
PLAN_TOPIC = "plan"
#: Longest a request waits for a received map that is still being prepared.
MAP_WAIT_S = 10.0
#: Default lethal threshold with ``--costmap``: Nav2 costmaps publish 99 for inscribed cells, 100 lethal.
COSTMAP_LETHAL_THRESHOLD = 99
#: The node's parameters and their defaults (``lethal_threshold`` is 99 with ``--costmap``).
PARAMETERS: dict[str, Any] = {
    "planner": "bc-aco",
    "params": [],
    "collision": "",
    "cell_size": 0.0,
    "robot_radius": 0.0,
    "unknown": "obstacle",
    "lethal_threshold": 65,
    "smooth": "none",
    "x_safe": 0.5,
    "memory_limit": 2048.0,
    "seed": -1,
    "cost_weight": 0.0,
    "vertices": "centres",
}
#: A well-formed ``params`` on the command line, for the errors.
PARAMS_EXAMPLE = "params:=\"['iterations=100']\""


@dataclass(frozen=True)
class NodeConfig:
    """The node's parameters, validated (``None``: no filling, no inflation, no limit, a fresh seed)."""

    planner: str = "bc-aco"
    params: tuple[tuple[str, str], ...] = ()
    collision: str = "strict"
    cell_size: float | None = None
    robot_radius: float | None = None
    unknown: str = "obstacle"
    lethal_threshold: int = DEFAULT_LETHAL_THRESHOLD
    smooth: str = "none"
    x_safe: float = 0.5
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT
    seed: int | None = None
    #: Weight of the map's cost values (0: values below the lethal threshold are plain free).
    cost_weight: float = 0.0
    #: The node set: ``"centres"`` (paths join cell centres) or ``"corners"`` (through the cells' corners).
    vertices: str = "centres"

    @property
    def map_key(self) -> tuple:
        """What the prepared map depends on: a change re-prepares it."""
        return (self.cell_size, self.robot_radius, self.unknown, self.lethal_threshold, self.cost_weight > 0)

    def describe(self) -> str:
        params = " ".join(f"{k}={v}" for k, v in self.params)
        vertices = ", vertices corners" if self.vertices == "corners" else ""
        return (
            f"planner {self.planner}{' (' + params + ')' if params else ''}, collision {self.collision}"
            f"{vertices}, cell_size {_opt(self.cell_size, 'm')}, "
            f"robot_radius {_opt(self.robot_radius, 'm')}, "
            f"unknown {self.unknown}, lethal_threshold {self.lethal_threshold}, smooth {self.smooth}"
        )


def _opt(v: float | None, unit: str) -> str:
    return "off" if v is None else f"{v:g} {unit}"


def parse_params(items: Any) -> tuple[tuple[str, str], ...]:
    """The ``params`` parameter — ``["key=value", ...]``, one such string, or unset — → ``(("key",
    "value"), ...)`` (:func:`bcaco.planners.params.parse_param_items`: a key may not repeat). Any string
    array is read (every planner parameter, ``patience=none`` included, is text); a number or boolean is
    refused."""
    if items is None:
        return ()
    if isinstance(items, str):
        items = [items]
    elif not isinstance(items, Iterable):
        raise InputError(f"parameter params must be KEY=VALUE strings (e.g. {PARAMS_EXAMPLE}), got {items!r}")
    parsed = parse_param_items((str(i) for i in items), where="parameter params:", example=PARAMS_EXAMPLE)
    return tuple(parsed.items())


def _nonneg_float(values: Mapping, name: str) -> float | None:
    """A metres parameter: 0 (the default) means "not used"."""
    v = values.get(name, 0.0)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
        raise InputError(f"parameter {name} must be a number >= 0 (0 = off), got {v!r}")
    return float(v) if v > 0 else None


def config_from_values(values: Mapping[str, Any], costmap: bool = False) -> NodeConfig:
    """Validate the node's parameter values (names as the ROS parameters; missing ones take defaults)."""
    planner = str(values.get("planner", "bc-aco")).strip()
    try:
        cls = get_planner(planner)
    except InputError as exc:
        raise InputError(f"parameter planner: {exc}") from None
    params = parse_params(values.get("params"))
    try:
        cls.Params.from_mapping(dict(params))
    except InputError as exc:
        raise InputError(f"parameter params: {exc}") from None
    vertices = str(values.get("vertices", "centres")).strip().lower()
    if vertices not in ("centres", "corners"):
        raise InputError(f"parameter vertices must be centres or corners, got {vertices!r}")
    collision = str(values.get("collision", "")).strip().lower() or DEFAULT_RULES[vertices]
    try:
        rule_code(collision)
    except InputError:
        raise InputError(
            f"parameter collision must be strict or touch (or gppc with vertices corners), got {collision!r}"
        ) from None
    try:
        check_vertices(vertices, collision)
    except InputError as exc:
        raise InputError(f"parameter collision: {exc}") from None
    if vertices == "corners" and not cls.corners:
        raise InputError(f"parameter planner: planner {planner} does not plan with vertices=corners")
    smooth = str(values.get("smooth", "none")).strip().lower()
    if smooth not in SMOOTH_METHODS:
        raise InputError(f"parameter smooth must be one of {', '.join(SMOOTH_METHODS)}, got {smooth!r}")
    try:
        unknown = check_unknown(values.get("unknown", "obstacle"))
    except InputError:
        raise InputError(
            f"parameter unknown must be obstacle or free, got {values.get('unknown')!r}"
        ) from None
    default_lethal = COSTMAP_LETHAL_THRESHOLD if costmap else DEFAULT_LETHAL_THRESHOLD
    lethal = values.get("lethal_threshold", default_lethal)
    try:
        lethal = _check_lethal(lethal)
    except InputError:
        raise InputError(f"parameter lethal_threshold must be an integer 1..254, got {lethal!r}") from None
    try:
        x_safe = check_x_safe(values.get("x_safe", 0.5))
    except InputError as exc:
        raise InputError(f"parameter {exc}") from None
    mem = values.get("memory_limit", DEFAULT_MEMORY_LIMIT / 2**20)
    if isinstance(mem, bool) or not isinstance(mem, (int, float)) or math.isnan(mem) or mem < 0:
        raise InputError(f"parameter memory_limit must be MiB >= 0 (0 = no limit), got {mem!r}")
    memory_limit = None if mem == 0 or math.isinf(mem) else max(1, int(mem * 2**20))
    seed = values.get("seed", -1)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < -1:
        raise InputError(f"parameter seed must be an integer >= 0 (-1 = a fresh seed per plan), got {seed!r}")
    w = values.get("cost_weight", 0.0)
    if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or w < 0:
        raise InputError(f"parameter cost_weight must be a number >= 0 (0 = no costs), got {w!r}")
    return NodeConfig(
        planner=planner,
        params=params,
        collision=collision,
        cell_size=_nonneg_float(values, "cell_size"),
        robot_radius=_nonneg_float(values, "robot_radius"),
        unknown=unknown,
        lethal_threshold=lethal,
        smooth=smooth,
        x_safe=x_safe,
        memory_limit=memory_limit,
        seed=None if seed < 0 else seed,
        cost_weight=float(w),
        vertices=vertices,
    )


def warm_up(config: NodeConfig) -> None:
    """Plan once on a small open map with ``config``'s planner and settings (compiles its kernels)."""
    grid = GridMap(np.zeros((6, 6), dtype=bool), resolution=1.0)
    grid = grid.with_(occupancy=np.pad(np.ones((1, 3), dtype=bool), ((2, 3), (1, 2))))
    params: dict[str, Any] = dict(config.params)  # the planner's keyword parameters
    result = api.plan(grid, (0, 0), (5, 5), planner=config.planner, seed=0, collision=config.collision,
                      memory_limit=config.memory_limit, vertices=config.vertices, **params)  # fmt: skip
    if result and config.smooth != "none":
        trajectory_for(result, grid, config.smooth, config.x_safe)


@dataclass(frozen=True, eq=False)
class PreparedMap:
    """A received map ready to plan on: its :class:`Scene` (``scene.grid`` the planning grid), frame,
    stamp, the message's sequence number in the node and the config key it was prepared with."""

    scene: Scene
    frame_id: str
    stamp_ns: int
    seq: int
    key: tuple

    def describe(self) -> str:
        f, g = self.scene.fine, self.scene.grid
        return (
            f"map {f.size_text} at {f.resolution:g} m in frame '{self.frame_id}' -> planning grid "
            f"{g.size_text} at {g.resolution:g} m, {g.free_count} free cells"
        )


def prepare_map(msg: Any, config: NodeConfig, seq: int = 0) -> PreparedMap:
    """An ``OccupancyGrid`` message → :class:`PreparedMap` (rule of :mod:`bcaco.maps.occupancy`, then
    :func:`bcaco.maps.pipeline.prepare`)."""
    costs = config.cost_weight > 0
    grid = grid_from_msg(msg, lethal_threshold=config.lethal_threshold, unknown=config.unknown, costs=costs)
    scene = prepare(grid, cell_size=config.cell_size, robot_radius=config.robot_radius, costs=costs)
    if scene.grid.free_count == 0:
        raise InputError(f"the map has no free cell after preparation ({config.describe()})")
    return PreparedMap(scene, str(msg.header.frame_id), stamp_ns(msg.header.stamp), seq, config.map_key)


@dataclass(frozen=True, eq=False)
class PlannedPoses:
    """The answer to one request: world ``xy`` ``(N, 2)``, ``yaw`` ``(N,)``, the result and the cells used
    (in corner mode the cells the points lie in, and the points planned between)."""

    xy: np.ndarray
    yaw: np.ndarray
    result: PlanResult
    start: Cell
    goal: Cell
    goal_moved: bool
    start_point: Point | None = None
    goal_point: Point | None = None


def _check_frame(frame: str, map_frame: str, what: str) -> None:
    if frame and map_frame and frame != map_frame:
        raise InputError(
            f"{what} is in frame '{frame}', not the map frame '{map_frame}' (this node does no TF lookup)"
        )


def _on_map(prepared: PreparedMap, xy: tuple[float, float], what: str) -> Cell:
    g = prepared.scene.grid
    cell = g.world_to_cell(xy)
    if not g.in_bounds(cell):
        x0, x1, y0, y1 = g.world_extent()
        raise InputError(
            f"{what} ({xy[0]:.3f}, {xy[1]:.3f}) is off the map: x in [{x0:g}, {x1:g}],"
            f" y in [{y0:g}, {y1:g}] m"
        )
    return cell


def relaxed_goal(prepared: PreparedMap, start: Cell, goal_xy, tolerance: float, labels: np.ndarray):
    """The free cell of ``start``'s component (``labels``: :func:`bcaco.geometry.graph.components`) whose
    centre is nearest to ``goal_xy``, if within ``tolerance`` metres; else None."""
    g = prepared.scene.grid
    if not tolerance > 0:
        return None
    cells = np.argwhere(labels == labels[start])
    centres = points_to_world(cell_centres(cells), g)
    d = np.hypot(centres[:, 0] - goal_xy[0], centres[:, 1] - goal_xy[1])
    i = int(np.argmin(d))
    if d[i] > tolerance:
        return None
    return (int(cells[i][0]), int(cells[i][1]))


def plan_poses(
    prepared: PreparedMap,
    config: NodeConfig,
    start_pose: tuple[float, float, float],
    goal_pose: tuple[float, float, float],
    tolerance: float = 0.0,
    start_frame: str = "",
    goal_frame: str = "",
    **options: Any,
) -> PlannedPoses:
    """Answer one request (see the module docstring); poses are ``(x, y, yaw)`` in the map frame.
    ``options`` go to :func:`bcaco.plan` (the replanning loop's ``record``, ``stop_flag``,
    ``warm_start``)."""
    _check_frame(start_frame, prepared.frame_id, "start")
    _check_frame(goal_frame, prepared.frame_id, "goal")
    tol = float(tolerance)
    if not math.isfinite(tol) or tol < 0:
        raise InputError(f"tolerance must be a number >= 0 m, got {tolerance!r}")
    scene, g = prepared.scene, prepared.scene.grid
    sxy, gxy = (float(start_pose[0]), float(start_pose[1])), (float(goal_pose[0]), float(goal_pose[1]))
    if config.vertices == "corners":
        return plan_corner_poses(prepared, config, sxy, gxy, float(goal_pose[2]), tol, **options)
    start = _on_map(prepared, sxy, "start")
    goal = _on_map(prepared, gxy, "goal")
    if not g.is_free(start):
        why = (
            "lies within robot_radius of an obstacle"
            if scene.filled.is_free(start)
            else "lies in an obstacle"
        )
        raise InputError(f"start ({sxy[0]:.3f}, {sxy[1]:.3f}) {why} (cell {start[0]},{start[1]})")
    labels = components(g.occupancy, config.collision)
    moved = False
    if not g.is_free(goal) or labels[goal] != labels[start]:
        relaxed = relaxed_goal(prepared, start, gxy, tol, labels)
        if relaxed is None:
            why = "is not reachable from the start"
            if not g.is_free(goal):
                why = (
                    "lies within robot_radius of an obstacle"
                    if scene.filled.is_free(goal)
                    else "lies in an obstacle"
                )
            raise InputError(
                f"goal ({gxy[0]:.3f}, {gxy[1]:.3f}) {why} and no reachable free cell is within the "
                f"tolerance of {tol:g} m"
            )
        goal, moved = relaxed, True
    params: dict[str, Any] = dict(config.params)  # the planner's keyword parameters
    result = api.plan(
        g,
        start,
        goal,
        planner=config.planner,
        seed=config.seed,
        collision=config.collision,
        memory_limit=config.memory_limit,
        cost_weight=config.cost_weight if g.cost is not None else 0.0,
        **options,
        **params,
    )
    if not result:
        seed = f" (seed {result.seed})" if result.seed is not None else ""
        raise InputError(f"{result.planner} found no path{seed}: {result.message or result.status}")
    if config.smooth != "none" and len(result.path) > 1:
        pts = trajectory_for(result, g, config.smooth, config.x_safe).points
    else:
        pts = cell_centres(result.path)
    world = points_to_world(pts, g)
    if len(world) == 1:  # start and goal in one cell: from the start to the goal
        world = np.vstack([world, world])
    world[0] = sxy
    if not moved:
        world[-1] = gxy
    yaw = headings(world)
    if not moved:
        yaw[-1] = float(goal_pose[2])
    if len(world) == 2 and np.array_equal(world[0], world[1]):
        world, yaw = world[1:], yaw[1:]
    return PlannedPoses(world, yaw, result, start, goal, moved)


# -- corner mode ----------------------------------------------------------------------------------------


def _point_on_map(prepared: PreparedMap, xy: tuple[float, float], what: str) -> Point:
    """World ``xy`` as a point of the planning grid; off the map: :class:`InputError` (as :func:`_on_map`)."""
    g = prepared.scene.grid
    try:
        return world_to_point(prepared.scene, xy, what)
    except InputError:
        x0, x1, y0, y1 = g.world_extent()
        raise InputError(
            f"{what} ({xy[0]:.3f}, {xy[1]:.3f}) is off the map: x in [{x0:g}, {x1:g}],"
            f" y in [{y0:g}, {y1:g}] m"
        ) from None


def _why_not_free(prepared: PreparedMap, point: Point, collision: str) -> str | None:
    """Why ``point`` cannot be a corner-mode end point on the planning grid (None: it can)."""
    g, filled = prepared.scene.grid, prepared.scene.filled
    x, y = point.fixed()
    rule = rule_code(collision)
    if not point_free(g.occupancy, x, y, rule):
        inflated = point_free(filled.occupancy, x, y, rule)
        return "lies within robot_radius of an obstacle" if inflated else "lies in an obstacle"
    try:
        home_cell(g.occupancy, point, collision, "it", g.size_text)
    except InputError as exc:  # gppc: a double corner whose own cell is blocked
        return str(exc).removeprefix(f"it {point} ")
    return None


def relaxed_goal_point(
    prepared: PreparedMap, labels: np.ndarray, start: Cell, goal: Point, tolerance: float
) -> Point | None:
    """The point of a free cell of ``start``'s component (``labels``, free cells only) nearest to ``goal``
    (cells as closed squares), if within ``tolerance`` metres (ties: the first cell in row-major order);
    else None."""
    g = prepared.scene.grid
    if not tolerance > 0:
        return None
    cells = np.argwhere((labels == labels[start]) & ~g.occupancy)
    if not len(cells):
        return None
    rows, cols = cells[:, 0].astype(float), cells[:, 1].astype(float)
    px, py = np.clip(goal.x, cols, cols + 1.0), np.clip(goal.y, rows, rows + 1.0)
    d = np.hypot(px - goal.x, py - goal.y) * float(g.resolution or 1.0)  # metres (a ROS map has them)
    i = int(np.argmin(d))
    return Point(float(px[i]), float(py[i])) if d[i] <= tolerance else None


def plan_corner_poses(
    prepared: PreparedMap,
    config: NodeConfig,
    sxy: tuple[float, float],
    gxy: tuple[float, float],
    goal_yaw: float,
    tolerance: float,
    **options: Any,
) -> PlannedPoses:
    """:func:`plan_poses` in corner mode (see the module docstring): the world points ``sxy`` → ``gxy``
    planned as points of the planning grid; the poses are the path's points in the map frame."""
    g, rule = prepared.scene.grid, config.collision
    start = _point_on_map(prepared, sxy, "start")
    goal = _point_on_map(prepared, gxy, "goal")
    why = _why_not_free(prepared, start, rule)
    if why is not None:
        raise InputError(f"start ({sxy[0]:.3f}, {sxy[1]:.3f}) {why}")
    here = api.make_problem(g, start, start, rule, None, vertices="corners")  # the start's cell, components
    why = _why_not_free(prepared, goal, rule)
    moved = False
    if why is not None or here.labels[_home(g, goal, rule)] != here.labels[here.start]:
        relaxed = relaxed_goal_point(prepared, here.labels, here.start, goal, tolerance)
        if relaxed is None:
            why = why or "is not reachable from the start"
            raise InputError(
                f"goal ({gxy[0]:.3f}, {gxy[1]:.3f}) {why} and no reachable free point is within the "
                f"tolerance of {tolerance:g} m"
            )
        goal, moved = relaxed, True
    params: dict[str, Any] = dict(config.params)  # the planner's keyword parameters
    result = api.plan(
        g, start, goal, planner=config.planner, seed=config.seed, collision=rule,
        memory_limit=config.memory_limit, cost_weight=config.cost_weight if g.cost is not None else 0.0,
        vertices="corners", **options, **params,
    )  # fmt: skip
    if not result:
        seed = f" (seed {result.seed})" if result.seed is not None else ""
        raise InputError(f"{result.planner} found no path{seed}: {result.message or result.status}")
    if config.smooth != "none" and len(result.points) > 1:
        pts = trajectory_for(result, g, config.smooth, config.x_safe).points
    else:
        pts = np.asarray(result.points, dtype=float).reshape(-1, 2)
    world = points_to_world(pts, g)
    yaw = headings(world)
    if not moved:
        yaw[-1] = goal_yaw
    return PlannedPoses(world, yaw, result, here.start, _home(g, goal, rule), moved, start, goal)


def _home(grid: GridMap, point: Point, collision: str) -> Cell:
    """The cell a free corner-mode end point lies in (:func:`bcaco.geometry.points.home_cell`)."""
    return home_cell(grid.occupancy, point, collision, "point", grid.size_text)
