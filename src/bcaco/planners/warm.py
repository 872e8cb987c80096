"""Warm starts of the colony: a bc-aco run that starts from an earlier run's node distance indices.

``bcaco.plan(..., warm_start=True)`` plans as usual and keeps the run's final SE and ES in
``result.warm_state`` (a :class:`ColonyIndices`); ``warm_start=result.warm_state`` on a later query starts
from them when the query walks the same node set (:func:`node_key`: the same map, rule, node set, move
bound, cost weight and start component), else the run is an ordinary one. ``result.stats["warm_start"]``
says which. The result of a warm run depends only on its seed and the indices it started from, so a
sequence of warm runs is reproducible from its seeds.

Both indices stay upper bounds of the true distances on the new query: ``SE_old[j]`` bounds the distance
from the old start S' to ``j``, so ``SE_old[j] + D`` bounds the distance from the new start S, where ``D``
bounds the distance between S and S' — ``SE_old[S]`` (centre mode, where S is a node of the old run), or
in corner mode, whose end points are nodes of their own, the smallest ``d(S, j) + SE_old[j]`` over the
corners ``j`` S sees. ES is shifted the same way by the goal's. A warm run skips the preliminary planning
(iteration 1's classic rule, which exists only to seed the indices): every iteration walks by eqs. (2)-(3).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from .problem import Problem


@dataclass(frozen=True, eq=False)
class ColonyIndices:
    """A bc-aco run's final node distance indices: ``se``, ``es`` per node of its node set (``key``),
    the run's start and goal nodes, and in corner mode its end points ``(x, y)``."""

    key: tuple
    se: np.ndarray
    es: np.ndarray
    start: int
    goal: int
    start_point: tuple[float, float] | None = None
    goal_point: tuple[float, float] | None = None


def node_key(problem: Problem, mode: str, radius: int | None, n: int) -> tuple:
    """What a run's node numbering and distances depend on: the map's occupancy (a digest) and costs, the
    rule, the node set, the candidate mode and bound, the cost weight and (centre mode) the start's
    component."""
    occ = np.ascontiguousarray(problem.map.occupancy)
    digest = hashlib.blake2b(occ.tobytes(), digest_size=16)
    field = problem.cost_field
    if field is not None:
        digest.update(np.ascontiguousarray(field).tobytes())
    label = None if problem.corners else int(problem.labels[problem.start])
    return (digest.hexdigest(), occ.shape, problem.collision, problem.corners, mode, radius,
            float(problem.cost_weight), label, int(n))  # fmt: skip


def _shift(old: np.ndarray, node: int, row: tuple[np.ndarray, np.ndarray] | None, ends: int) -> float:
    """A bound of the distance from ``node`` to the old run's origin of the index ``old``: ``old[node]``,
    or with ``row`` (corner mode: the node's neighbours and distances) the best ``d + old[j]`` over them,
    leaving out the ``ends`` end-point nodes (the last ones, which were other points in the old run)."""
    if row is None:
        return float(old[node])
    nbrs, dist = row
    keep = nbrs < len(old) - ends
    if not keep.any():
        return float("inf")
    return float(np.min(dist[keep] + old[nbrs[keep]]))


def warm_indices(
    state: ColonyIndices | None,
    key: tuple,
    start: int,
    goal: int,
    points: tuple[tuple[float, float], tuple[float, float]] | None = None,
    rows: tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None,
) -> np.ndarray | None:
    """The indices a warm run starts from (SE and ES side by side, as the run stores them), or None when
    ``state`` is not of this node set. Corner mode gives the end points and their rows (neighbours,
    distances), whose nodes (the last two) are recomputed."""
    if state is None or state.key != key:
        return None
    n = state.se.shape[0]
    se, es = state.se.copy(), state.es.copy()
    same = (True, True)
    if points is not None:
        same = (points[0] == state.start_point, points[1] == state.goal_point)
        for node, end_same in ((n - 2, same[0]), (n - 1, same[1])):
            if not end_same:  # the moved end point's node is another point now
                se[node] = es[node] = np.inf
    for arr, node, k, end_same in ((se, start, 0, same[0]), (es, goal, 1, same[1])):
        if points is not None and end_same:
            shift = 0.0
        else:
            shift = _shift(arr, node, None if rows is None else rows[k], 0 if points is None else 2)
        arr += shift  # (inf stays inf; a shift of inf leaves the index as cold)
        arr[node] = 0.0
    indices = np.empty(2 * n)
    indices[0::2], indices[1::2] = se, es
    return indices
