"""Landmark lower bounds (ALT) for the grid searches ``"astar"`` and ``"theta-star"``.

Goldberg & Harrelson, "Computing the Shortest Path: A* Search Meets Graph Theory", SODA 2005.

With ``landmarks=K`` a search first gets (or builds, once per map, collision rule and cost weight, then
keeps: :data:`CACHE_MAPS` tables, at most :data:`CACHE_BYTES`) the distances ``d_L`` of K landmark cells
to every cell over A*'s own 8-neighbour moves, each step costing what it costs A* (with graded costs:
its integral). By the triangle inequality ``|d_L(goal) − d_L(v)|`` is at most v's distance to the goal,
so the larger of that bound and the octile distance is still an admissible and consistent heuristic for
A* — its paths stay optimal — and a much better informed one where the octile distance is blind: with
graded costs it sees the costs, where the octile and Euclidean distances see only lengths.
On Berlin_1_256 with Nav2 inflation (w = 3), 8 landmarks cut A*'s expansions to ~0.4 × the cost-blind
search's (the octile heuristic expands ~1.9 × as many): see ``benchmarks/costs.py --berlin``.

Landmarks are chosen farthest-first in the map's largest connected component (a query elsewhere gets no
bound from them and searches as without). Building costs K + 1 Dijkstra searches over that component,
~8–10 ms each on a 256 × 256 map here, so landmarks pay off for repeated queries on one map (a ROS node, a
benchmark), not for a single query; they are off by default.

Theta* (any-angle) without costs uses the bound scaled by ``cos 22.5°``
(:data:`._search.THETA_MARK_SCALE`): an any-angle path undercuts the 8-neighbour graph by at most that
factor, so the scaled bound stays admissible. With graded costs no factor makes it admissible (an
any-angle segment can clip a costly cell that the 8-neighbour path must cross), so Theta* takes the
8-neighbour cost-to-go as it is, an estimate: the search is greedier. Basic Theta* is not optimal in any
case; measured on 100 Berlin_1_256 queries with inflation (w = 3), its cost with 8 landmarks is on average
0.45 % above its cost without (at most 3.6 %), still never above A*'s 8-neighbour optimum, for ~0.28 × the
expansions (``benchmarks/costs.py --berlin``).
"""

from __future__ import annotations

import numpy as np

from .cache import MapCache, component_labels
from .problem import Problem

#: The most landmarks a search takes (the ``landmarks`` parameter's upper bound).
MAX_LANDMARKS = 32
#: Tables kept, and the most bytes kept in all (the newest table is always kept).
CACHE_MAPS = 4
CACHE_BYTES = 256 * 2**20
_cache = MapCache(CACHE_MAPS, CACHE_BYTES)


def table_bytes(problem: Problem, k: int) -> int:
    """Bytes of the landmark table of ``k`` landmarks on ``problem``'s map (0 when ``k`` is 0)."""
    return 8 * int(k) * problem.map.height * problem.map.width


def build_bytes(problem: Problem, k: int) -> int:
    """Bytes a search with ``k`` landmarks adds to its own until the table is built: the table and its
    builder's distances to the nearest landmark (0 once cached, or without landmarks)."""
    if not k or cached(problem, k):
        return 0
    return table_bytes(problem, k) + 8 * problem.map.height * problem.map.width


def _key(problem: Problem, k: int) -> tuple:
    return (problem.collision, float(problem.cost_weight), int(k))


def cached(problem: Problem, k: int) -> bool:
    """Whether the table for ``problem`` and ``k`` landmarks is already built."""
    return (problem.map, _key(problem, k)) in _cache


def landmark_marks(problem: Problem, k: int) -> np.ndarray:
    """The read-only (H·W, ``k``) landmark distances for ``problem`` (see the module docstring)."""

    def build() -> tuple[np.ndarray]:
        from ._grid import landmark_table  # here: the search kernels (cold start)
        from ._search import NO_FIELD

        labels, sizes = component_labels(problem.map, problem.collision)
        largest = int(np.argmax(sizes))
        first = int(np.flatnonzero(labels.ravel() == largest)[0]) if sizes[largest] > 0 else 0
        field = problem.cost_field
        occ = problem.map.occupancy
        marks, _cells = landmark_table(
            occ, problem.strict, NO_FIELD if field is None else field, first, int(k)
        )
        return (marks,)

    return _cache.get(problem.map, _key(problem, k), build)[0]
