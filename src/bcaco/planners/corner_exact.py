""" "exact" in corner mode: the Euclidean shortest path between two real points, among the blocked cells.

The shortest path of the plane bends only at convex corners of the obstacles (and, under ``touch``, at
double corners it passes), and only tautly (:mod:`bcaco.geometry.visibility`). So it is the shortest path
in the sparse visibility graph of the corners, with the start joined to the corners it sees and the goal
to those that see it: found by A* with the Euclidean heuristic (:mod:`._svg_search`). Every edge is decided
by the exact visibility scan, so the answer is exact: the any-angle optimum of ANYA and Polyanya under the
GPPC rule (``collision="gppc"``), or under ``touch``, which may also pass between two diagonal obstacles.

The graph is built once per map and rule and kept (:data:`GRAPHS`); its building time is
``stats["preprocess_s"]`` of the run that built it (0 after). Graded costs are refused: a weighted region
has no visibility-graph solution. A recording (``record=``) holds the order in which A* expanded the
corners and the end points.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from ..errors import InputError
from ..geometry.points import Point
from ..maps.grid import GridMap
from .base import kernel_module
from .cache import MapCache
from .problem import Problem
from .record import search_recording
from .result import PlanResult, RunInfo, Status, make_result
from .termination import Termination

if TYPE_CHECKING:
    from ..geometry.visibility import CornerGraph
    from .base import Planner

#: Corner graphs kept (per map and rule), and the most bytes kept in all.
GRAPHS = MapCache(4, 512 * 2**20)


def _visibility():
    """:mod:`bcaco.geometry.visibility` (numba), imported by the first corner-mode run."""
    return kernel_module("bcaco.geometry.visibility")


def _corners():
    """:mod:`bcaco.geometry.corners` (numba)."""
    return kernel_module("bcaco.geometry.corners")


def rule_of(problem: Problem) -> int:
    """The corner kernels' rule code of ``problem``."""
    c = _corners()
    return c.GPPC if problem.collision == "gppc" else c.TOUCH


def graph_for(problem: Problem, stop: Termination) -> tuple[CornerGraph | None, float]:
    """``(graph, seconds spent building it)``: the map's kept corner graph, or a new one (None when the
    termination condition cut the build)."""
    rule = rule_of(problem)
    hit = GRAPHS.peek(problem.map, rule)
    if hit is not None:
        return hit, 0.0
    t0 = time.perf_counter()
    graph = _visibility().corner_graph(problem.map.occupancy, rule, lambda: stop.check(_building))
    if graph is not None:
        GRAPHS.put(problem.map, rule, graph, graph.nbytes)
    return graph, time.perf_counter() - t0


def _building() -> str:
    return "while building the corner visibility graph"


def endpoint_rows(problem: Problem, graph: CornerGraph):
    """The end points' links: ``(s_idx, s_d, t_idx, t_d, direct)`` — the corners the start and the goal
    see (each edge taut at the corner) and the start-to-goal length when they see each other (else inf)."""
    vis, corners = _visibility(), _corners()
    occ = problem.map.occupancy
    s_pt, g_pt = problem.start_point, problem.goal_point
    s_idx, s_d = vis.endpoint_links(occ, graph, s_pt)
    t_idx, t_d = vis.endpoint_links(occ, graph, g_pt)
    (sx, sy), (tx, ty) = s_pt.fixed(), g_pt.fixed()
    xs, ys = np.array([sx, tx], dtype=np.int64), np.array([sy, ty], dtype=np.int64)
    direct = math.inf
    if corners.path_check(occ, xs, ys, rule_of(problem))[0] < 0:
        direct = math.hypot(g_pt.x - s_pt.x, g_pt.y - s_pt.y)
    return s_idx, s_d, t_idx, t_d, direct


def node_points(problem: Problem, graph: CornerGraph) -> tuple[np.ndarray, np.ndarray]:
    """``(x, y)`` float64 of the ``V + 2`` nodes: the corners, then the start and the goal."""
    s_pt, g_pt = problem.start_point, problem.goal_point
    x = np.concatenate([graph.xs.astype(np.float64), [s_pt.x, g_pt.x]])
    y = np.concatenate([graph.ys.astype(np.float64), [s_pt.y, g_pt.y]])
    return x, y


def with_endpoints(
    problem: Problem, graph: CornerGraph
) -> tuple[tuple[np.ndarray, ...], np.ndarray, np.ndarray]:
    """The corner graph with the start (node ``V``) and the goal (``V + 1``) joined in both directions:
    ``((indptr, indices, dist), x, y)`` over ``V + 2`` nodes. A corner's row keeps its graph edges first,
    then the start and the goal when it sees them."""
    s_idx, s_d, t_idx, t_d, direct = endpoint_rows(problem, graph)
    v = graph.n
    src = [np.repeat(np.arange(v, dtype=np.int64), np.diff(graph.indptr)), s_idx, t_idx]
    dst = [graph.indices.astype(np.int64), np.full(s_idx.shape[0], v), np.full(t_idx.shape[0], v + 1)]
    dist = [graph.dist, s_d, t_d]
    src += [np.full(s_idx.shape[0], v), np.full(t_idx.shape[0], v + 1)]
    dst += [s_idx, t_idx]
    dist += [s_d, t_d]
    if math.isfinite(direct):
        src.append(np.array([v, v + 1]))
        dst.append(np.array([v + 1, v]))
        dist.append(np.array([direct, direct]))
    a, b, d = np.concatenate(src), np.concatenate(dst), np.concatenate(dist)
    order = np.argsort(a, kind="stable")
    indptr = np.zeros(v + 3, dtype=np.int64)
    np.cumsum(np.bincount(a, minlength=v + 2), out=indptr[1:])
    x, y = node_points(problem, graph)
    return (indptr, b[order].astype(np.int32), d[order]), x, y


def memory_estimate(problem: Problem) -> int:
    """Bytes of the corner graph (its estimate before it is built; nothing once kept) and of the search
    over it (the kept graph's size, or the estimate's corner count)."""
    rule = rule_of(problem)
    kept = GRAPHS.peek(problem.map, rule)
    if kept is not None:
        return _search_bytes(kept.n)
    vis = _visibility()
    occ = problem.map.occupancy
    xs, _ = _corners().convex_corners(occ, rule)
    return vis.corner_graph_bytes(occ, rule) + _search_bytes(int(xs.shape[0]))


def _search_bytes(n_corners: int) -> int:
    """The search state of :class:`._svg_search.SearchState` over ``n_corners`` corners and the ends:
    g, parent, flags and a heap of four slots a node (8 bytes each, 4 arrays), and the goal's distances."""
    n = n_corners + 2
    return n * (8 + 8 + 1 + 8) + 4 * n * 32


def solve_corners(planner: Planner, problem: Problem, stop: Termination, run: RunInfo | None) -> PlanResult:
    """The shortest path from ``problem.start_point`` to ``goal_point`` (see the module docstring)."""
    if problem.cost_field is not None:
        raise InputError(
            "exact with vertices=corners plans lengths only: a cost field makes it a weighted-region "
            "problem, which no visibility graph solves (use cost_weight=0, or theta-star / bc-aco)"
        )
    search = kernel_module(__package__ + "._svg_search")
    graph, built_s = graph_for(problem, stop)
    stats: dict = {"preprocess_s": built_s}
    if graph is None:
        return make_result(planner, problem, None, history=[math.inf], times=[stop.clock()],
                           time_s=stop.clock(), stats=stats, run=run, stop=stop)  # fmt: skip
    g_pt = problem.goal_point
    s_idx, s_d, t_idx, t_d, direct = endpoint_rows(problem, graph)
    goal_d = np.full(graph.n, np.inf)
    goal_d[t_idx] = t_d
    px, py = node_points(problem, graph)
    loop = kernel_module(__package__ + ".search").Batches(stop, run)
    order = np.empty(graph.n + 2 if loop.record else 0, np.int32)
    st = search.SearchState(graph.n + 2, 4 * graph.n + s_idx.shape[0] + 1024)
    search.svg_begin(px, py, s_idx, s_d, st.g, st.parent, st.hf, st.hg, st.hq, st.hv, st.meta, g_pt.x, g_pt.y)
    args = (px, py, graph.indptr, graph.indices, graph.dist, s_idx, s_d, goal_d, direct, st.g, st.parent,
            st.closed, st.hf, st.hg, st.hq, st.hv, st.meta, search.SVG_SEARCH_BATCH, order)  # fmt: skip
    loop.run(
        lambda: search.svg_expand(*args) != search.RUNNING,
        lambda: f"after {int(st.meta[2])} expansions",
        lambda: int(st.meta[2]),
    )
    nodes = search.svg_path(st.parent, graph.n + 1) if st.meta[3] == search.FOUND else np.empty(0, np.int64)
    points = np.column_stack([px[nodes], py[nodes]]) if nodes.shape[0] else None
    stats.update(expanded=int(st.meta[2]), graph_nodes=graph.n, graph_edges=graph.n_edges,
                 start_links=int(s_idx.shape[0]), goal_links=int(t_idx.shape[0]))  # fmt: skip
    found = points is not None
    stopped = stop.reason is not None
    t = stop.clock()
    length = float(st.g[graph.n + 1]) if found else math.inf
    stop.notify(1, length)
    recording = None
    if loop.record:
        recording = search_recording(
            loop.record, planner.name, None, None, problem.map.shape, order[: int(st.meta[2])], nodes,
            points=(px, py), length=length if found else None,
        )  # fmt: skip
    return make_result(
        planner, problem, points, history=[length], times=[t], time_s=t, stats=stats,
        status=None if found or stopped else Status.NO_PATH,
        message="" if found or stopped else "no path: the corners seen from the start never reach the goal",
        run=run, stop=stop, recording=recording,
    )  # fmt: skip


def warmup_problems() -> tuple[Problem, Problem]:
    """Two tiny corner-mode problems (gppc between lattice points, touch between centres) whose runs
    compile or load the corner-mode kernels."""
    grid = GridMap(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool), name="warmup")
    a, b, c, d = (cast(Any, p) for p in (Point(0, 0), Point(3, 3), Point(0.5, 0.5), Point(2.5, 2.5)))
    return (
        Problem(grid, a, b, "gppc", vertices="corners"),  # (a Problem takes a Point for a cell)
        Problem(grid, c, d, "touch", vertices="corners"),
    )
