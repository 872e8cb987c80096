"""The planner node's replanning loop without ROS: when to plan, when to keep the current path.

The node (:mod:`bcaco.ros.planner_node`) feeds a :class:`Replanner` its events — a new goal, a new robot
pose, a newly prepared map, a periodic tick — and asks it after each one whether to plan
(:meth:`Replanner.reason`). The rules:

* with a goal, a pose and a map, a goal not planned for yet is planned at once (``"goal"``);
* a current path is kept while, from the robot's projection on it (:func:`project`) to its end, it is free
  on the newest map by the exact test the planners use (:func:`remaining_free`:
  :func:`bcaco.geometry.validate_points` between cell centres or corner-mode points; a smoothed path by the
  conservative float test of :func:`bcaco.geometry.polyline_free`); otherwise it is replanned from the pose
  (``"blocked"``);
* with ``improve_ratio > 0``, each new map and each periodic tick also plans from the pose, and the new
  plan replaces a free current path only when it is at least that fraction shorter than what is left of
  the current one (:meth:`Replanner.improves`; the reason ``"improved"``);
* a goal that could not be planned for (an error, no path) is tried again on a new map (``"map"``) or on a
  periodic tick after a new pose came (``"periodic"``); the same failure (the same message up to its
  numbers) is reported once (:meth:`Replanner.failed` says whether to log it);
* a pose within ``goal_tolerance`` metres of the goal clears the goal (:meth:`Replanner.reached`).

Nothing here touches ROS or a clock: the node serialises the calls (one replanning thread).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..geometry.points import Point
from .planning import NodeConfig, PlannedPoses, PreparedMap

#: Why the node planned (``planner_status``'s ``reason``).
REASONS = ("goal", "blocked", "map", "periodic", "improved")
#: The topics of the replanning loop (relative names, as the node's others).
GOAL_TOPIC = "goal_pose"
AMCL_TOPIC = "amcl_pose"
ODOM_TOPIC = "odom"
MARKERS_TOPIC = "plan_markers"
STATUS_TOPIC = "planner_status"
#: The replanning loop's ROS parameters and their defaults (beside :data:`bcaco.ros.planning.PARAMETERS`).
LOOP_PARAMETERS: dict[str, Any] = {
    "replan_hz": 1.0,
    "improve_ratio": 0.0,
    "goal_tolerance": 0.25,
    "warm_start": True,
    "markers": "path",
    "pose_topic": AMCL_TOPIC,
    "odom_frame_is_map": False,
}
#: How far (metres) the start of a bc-aco replan may be from the previous run's for a warm start.
WARM_START_DISTANCE_M = 1.0


@dataclass(frozen=True)
class LoopConfig:
    """The replanning loop's parameters, validated (:func:`loop_config_from_values`)."""

    replan_hz: float = 1.0
    improve_ratio: float = 0.0
    goal_tolerance: float = 0.25
    warm_start: bool = True
    markers: str = "path"
    pose_topic: str = AMCL_TOPIC
    odom_frame_is_map: bool = False

    def describe(self) -> str:
        return (
            f"replan_hz {self.replan_hz:g}, improve_ratio {self.improve_ratio:g}, goal_tolerance "
            f"{self.goal_tolerance:g} m, warm_start {str(self.warm_start).lower()}, markers {self.markers}, "
            f"pose from '{self.pose_topic}'"
        )


def _number(values: Mapping[str, Any], name: str, low: float, high: float = math.inf) -> float:
    v = values.get(name, LOOP_PARAMETERS[name])
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not low <= v <= high:
        bound = f"in [{low:g}, {high:g}]" if math.isfinite(high) else f">= {low:g}"
        raise InputError(f"parameter {name} must be a number {bound}, got {v!r}")
    return float(v)


def _flag(values: Mapping[str, Any], name: str) -> bool:
    v = values.get(name, LOOP_PARAMETERS[name])
    if not isinstance(v, bool):
        raise InputError(f"parameter {name} must be true or false, got {v!r}")
    return v


def loop_config_from_values(values: Mapping[str, Any]) -> LoopConfig:
    """Validate the loop's parameter values (missing ones take their defaults); one :class:`InputError`
    per problem."""
    markers = str(values.get("markers", "path")).strip().lower()
    if markers not in ("path", "walks"):
        raise InputError(f"parameter markers must be path or walks, got {markers!r}")
    pose_topic = str(values.get("pose_topic", AMCL_TOPIC)).strip()
    if pose_topic not in (AMCL_TOPIC, ODOM_TOPIC):
        raise InputError(f"parameter pose_topic must be {AMCL_TOPIC} or {ODOM_TOPIC}, got {pose_topic!r}")
    return LoopConfig(
        replan_hz=_number(values, "replan_hz", 0.0, 1000.0),
        improve_ratio=_number(values, "improve_ratio", 0.0, 1.0),
        goal_tolerance=_number(values, "goal_tolerance", 0.0),
        warm_start=_flag(values, "warm_start"),
        markers=markers,
        pose_topic=pose_topic,
        odom_frame_is_map=_flag(values, "odom_frame_is_map"),
    )


def status_json(planned: PlannedPoses, reason: str, time_ms: float, xy: np.ndarray) -> str:
    """``planner_status``'s JSON for a published plan: ``planner``, ``length`` (metres, of the published
    poses), ``time`` (the run's planning time, seconds), ``latency`` (seconds from the event's handling to
    the publication, ``time_ms`` given in ms), ``iterations``, ``reason`` (:data:`REASONS`), ``poses``,
    ``seed`` and ``warm_start`` (whether a bc-aco run started from the previous run's indices)."""
    r = planned.result
    return json.dumps(
        {
            "planner": r.planner,
            "length": round(polyline_length(xy), 6),
            "time": round(r.time_s, 6),
            "latency": round(time_ms / 1e3, 6),
            "iterations": int(r.iterations),
            "reason": reason,
            "poses": int(len(xy)),
            "seed": r.seed,
            "warm_start": bool(r.stats.get("warm_start", False)),
        }
    )


@dataclass(frozen=True)
class Pose2D:
    """A pose in the map frame: metres and radians."""

    x: float
    y: float
    yaw: float = 0.0

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)


@dataclass(frozen=True)
class Projection:
    """The nearest point of a polyline to a position: on segment ``index`` (from vertex ``index`` to
    ``index + 1``), at ``point``, ``distance`` away."""

    index: int
    point: tuple[float, float]
    distance: float


def project(xy: np.ndarray, p: tuple[float, float]) -> Projection:
    """The nearest point to ``p`` of the polyline ``xy`` (``(N, 2)``, N ≥ 1; ties: the earliest segment)."""
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    q = np.asarray(p, dtype=float)
    if len(pts) == 1:
        return Projection(0, (float(pts[0, 0]), float(pts[0, 1])), float(np.hypot(*(pts[0] - q))))
    a, b = pts[:-1], pts[1:]
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    t = np.where(dd > 0, np.einsum("ij,ij->i", q - a, d) / np.where(dd > 0, dd, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    foot = a + t[:, None] * d
    dist = np.hypot(foot[:, 0] - q[0], foot[:, 1] - q[1])
    i = int(np.argmin(dist))
    return Projection(i, (float(foot[i, 0]), float(foot[i, 1])), float(dist[i]))


def remaining(xy: np.ndarray, proj: Projection) -> np.ndarray:
    """The polyline ``xy`` from ``proj`` (its point first) to its end."""
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    rest = pts[proj.index + 1 :]
    return np.vstack([np.asarray(proj.point, dtype=float)[None, :], rest])


def polyline_length(xy: np.ndarray) -> float:
    """The length of a polyline ``(N, 2)`` (metres for world points)."""
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    return float(np.hypot(*np.diff(pts, axis=0).T).sum()) if len(pts) > 1 else 0.0


def remaining_free(prepared: PreparedMap, config: NodeConfig, world: np.ndarray) -> bool:
    """Whether the world polyline ``world`` (the part of a path still ahead) is free on ``prepared``'s
    planning grid under ``config``'s rule and node set.

    Between cell centres (``vertices=centres``, no smoothing) each point is taken as the cell it lies in
    and the cells' centres are checked with the planners' exact test
    (:func:`bcaco.geometry.validate_points` under ``strict`` / ``touch``); in corner mode the points
    themselves, as points of the grid (:func:`bcaco.geometry.validate_points` under ``gppc`` /
    ``touch``); a smoothed path (``smooth`` ≠ ``none``) by the conservative float test
    (:func:`bcaco.geometry.polyline_free`). A point off the map is not free.
    """
    from ..geometry import polyline_free, validate_points  # numba kernels: loaded on first use

    g = prepared.scene.grid
    pts = np.array([g.world_to_point((float(x), float(y))) for x, y in world], dtype=float).reshape(-1, 2)
    if len(pts) == 0:
        return True
    h, w = g.occupancy.shape
    if (pts[:, 0] < 0).any() or (pts[:, 1] < 0).any() or (pts[:, 0] > w).any() or (pts[:, 1] > h).any():
        return False
    if config.vertices == "corners":
        held = [Point(float(x), float(y)) for x, y in pts]  # the node's rounding of end points (2^-16)
        return validate_points(g.occupancy, [(p.x, p.y) for p in held], config.collision) is None
    if config.smooth != "none":
        return bool(polyline_free(g.occupancy, pts, config.collision))
    cells: list[tuple[int, int]] = []
    for x, y in pts:
        cell = (min(int(math.floor(y)), h - 1), min(int(math.floor(x)), w - 1))
        if not cells or cells[-1] != cell:
            cells.append(cell)
    centres = [(c + 0.5, r + 0.5) for r, c in cells]
    return validate_points(g.occupancy, centres, config.collision) is None


@dataclass
class CurrentPlan:
    """The plan the node last published: its poses (world ``xy``), the goal it was planned for (the
    goal's sequence number) and the planner's answer."""

    xy: np.ndarray
    goal_seq: int
    planned: PlannedPoses
    map_seq: int


def _shape(message: str) -> str:
    """A failure's message without its numbers (one failure repeating with a moving pose is one)."""
    return re.sub(r"-?\d+(\.\d+)?", "#", message)


class Replanner:
    """The replanning decisions (see the module docstring); the node holds one and calls it from one thread.

    ``goal``, ``pose`` and ``map_seq`` are the newest inputs (``pose_seq`` counts poses), ``plan`` the
    current plan (None: none for the current goal).
    """

    def __init__(self, improve_ratio: float = 0.0, goal_tolerance: float = 0.25):
        self.improve_ratio = float(improve_ratio)
        self.goal_tolerance = float(goal_tolerance)
        self.goal: Pose2D | None = None
        self.goal_seq = 0
        self.pose: Pose2D | None = None
        self.pose_seq = 0
        self.map_seq = 0
        self.plan: CurrentPlan | None = None
        #: The inputs of the last failed attempt for the current goal: (goal, map, pose) sequence numbers.
        self._failure: tuple[int, int, int] | None = None
        self._failure_shape: str | None = None

    # -- inputs ---------------------------------------------------------------------------------
    def set_goal(self, goal: Pose2D) -> None:
        """A new goal: it replaces the old one (and its plan)."""
        self.goal_seq += 1
        self.goal, self.plan, self._failure, self._failure_shape = goal, None, None, None

    def set_pose(self, pose: Pose2D) -> None:
        self.pose_seq += 1
        self.pose = pose

    def set_map(self, seq: int) -> None:
        self.map_seq = seq

    def reached(self) -> bool:
        """True (and the goal cleared) when the pose is within ``goal_tolerance`` of the goal."""
        if self.goal is None or self.pose is None:
            return False
        if math.hypot(self.pose.x - self.goal.x, self.pose.y - self.goal.y) > self.goal_tolerance:
            return False
        self.goal, self.plan, self._failure, self._failure_shape = None, None, None, None
        return True

    # -- decisions ------------------------------------------------------------------------------
    def reason(self, event: str, prepared: PreparedMap | None, config: NodeConfig) -> str | None:
        """Why to plan now after ``event`` (``"goal"``, ``"pose"``, ``"map"``, ``"periodic"``): one of
        :data:`REASONS`, ``"improve"`` (plan, and switch only if :meth:`improves`), or None (keep)."""
        if self.goal is None or self.pose is None or prepared is None:
            return None
        if self.plan is None or self.plan.goal_seq != self.goal_seq:
            if self._failure is None or self._failure[0] != self.goal_seq:
                return "goal"
            if event == "map" and prepared.seq != self._failure[1]:
                return "map"
            if event == "periodic" and self.pose_seq != self._failure[2]:
                return "periodic"
            return None
        if event not in ("map", "periodic"):
            return None
        proj = project(self.plan.xy, self.pose.xy)
        if not remaining_free(prepared, config, remaining(self.plan.xy, proj)):
            return "blocked"
        if self.improve_ratio > 0:
            return "improve"
        return None

    def improves(self, new_xy: np.ndarray) -> bool:
        """Whether ``new_xy`` (a plan from the pose) is at least ``improve_ratio`` shorter than what is
        left of the current plan (True without a current plan)."""
        if self.plan is None or self.pose is None:
            return True
        left = polyline_length(remaining(self.plan.xy, project(self.plan.xy, self.pose.xy)))
        return polyline_length(new_xy) <= (1.0 - self.improve_ratio) * left

    def planned(self, plan: CurrentPlan) -> None:
        """The plan now published."""
        self.plan, self._failure, self._failure_shape = plan, None, None

    def failed(self, message: str, map_seq: int, keep_plan: bool = False) -> bool:
        """An attempt for the current goal failed with ``message``: returns whether to log it (not when
        the previous failure for this goal had the same message up to its numbers). The current plan is
        dropped (it was blocked, or there was none) unless ``keep_plan`` (a failed attempt to improve a
        free path)."""
        shape = _shape(message)
        new = shape != self._failure_shape
        self._failure_shape = shape
        if not keep_plan:
            self.plan = None
            self._failure = (self.goal_seq, map_seq, self.pose_seq)
        return new
