"""RViz markers of the planner node's plans: ``plan_markers`` (``visualization_msgs/MarkerArray``).

:func:`best_walks` picks, without ROS, the last recorded iteration's shortest forward and reverse walks of a
bc-aco run recorded with ``record="walks"`` (world points); :func:`marker_array` builds the message: the
plan as a line strip (namespace ``plan``, id 0, green) and, when given, the forward walk (``walks``, id 1,
orange) and the reverse walk (``walks``, id 2, blue). Each array starts with a DELETEALL marker, so walks
of an earlier plan do not linger in RViz. ``visualization_msgs`` is imported by :func:`marker_array` only
(the ``ros`` extra).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..maps.grid import GridMap
from ..maps.world import points_to_world

#: Line width (metres) and colours (r, g, b, a) of the markers.
LINE_WIDTH = 0.05
PLAN_COLOUR = (0.1, 0.8, 0.2, 1.0)
FORWARD_COLOUR = (1.0, 0.55, 0.0, 0.8)
REVERSE_COLOUR = (0.2, 0.4, 1.0, 0.8)


def best_walks(recording: Any, grid: GridMap) -> dict[int, np.ndarray]:
    """``{population: world points (N, 2)}`` of the shortest complete walk of each population (0 forward,
    1 reverse) in the last recorded iteration that has walks; empty without a recording of walks."""
    if recording is None:
        return {}
    for frame in reversed(recording.frames):
        if not frame.walks:
            continue
        best: dict[int, tuple[float, np.ndarray]] = {}
        for population, nodes in frame.walks:
            pts = np.asarray(recording.points(nodes), dtype=float).reshape(-1, 2)
            length = float(np.hypot(*np.diff(pts, axis=0).T).sum()) if len(pts) > 1 else 0.0
            if population not in best or length < best[population][0]:
                best[population] = (length, pts)
        return {p: points_to_world(pts, grid) for p, (_, pts) in sorted(best.items())}
    return {}


def marker_array(plan_xy: np.ndarray, stamp, frame_id: str, walks: dict[int, np.ndarray] | None = None):
    """The ``MarkerArray`` of a plan (world ``(N, 2)``) and, optionally, :func:`best_walks`' walks."""
    from geometry_msgs.msg import Point as PointMsg  # the ros extra: only the node imports this module
    from visualization_msgs.msg import Marker, MarkerArray

    def strip(ns: str, mid: int, xy: np.ndarray, colour: tuple[float, float, float, float]):
        m = Marker()
        m.header.stamp, m.header.frame_id = stamp, frame_id
        m.ns, m.id, m.type, m.action = ns, mid, Marker.LINE_STRIP, Marker.ADD
        m.pose.orientation.w = 1.0
        m.scale.x = LINE_WIDTH
        m.color.r, m.color.g, m.color.b, m.color.a = colour
        m.points = [PointMsg(x=float(x), y=float(y), z=0.0) for x, y in np.asarray(xy).reshape(-1, 2)]
        return m

    clear = Marker()
    clear.header.stamp, clear.header.frame_id = stamp, frame_id
    clear.action = Marker.DELETEALL
    markers = [clear, strip("plan", 0, plan_xy, PLAN_COLOUR)]
    for population, xy in (walks or {}).items():
        colour = FORWARD_COLOUR if population == 0 else REVERSE_COLOUR
        markers.append(strip("walks", 1 + int(population), xy, colour))
    return MarkerArray(markers=markers)
