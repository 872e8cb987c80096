"""``"exact"``: the shortest path on the full visibility graph of the free cell centres.

Nodes are the free cells of the start's connected component; two are joined when the straight segment
between their centres is free under the collision rule (exact integer test,
:func:`~bcaco.geometry.segment_free_kernel`); an edge costs the Euclidean distance. This is the graph of
the paper's Algorithm 1 (adaptive step size), and its shortest path is the optimum that *any* planner
moving in straight segments between cell centres can reach (SPEC §2): benchmarks report every
planner's length as a ratio to it. (The continuous Euclidean shortest path, with vertices at obstacle
corners, can be shorter still.)

The graph is built by :func:`~bcaco.geometry.build_graph` (``radius=None``), which needs memory
quadratic in the number of free cells: it estimates that first and raises
:class:`~bcaco.errors.MemoryLimitError` (an :class:`~bcaco.errors.InputError`) above the problem's
``memory_limit``, so this planner is for maps up to a few thousand free cells. The search is A* over
the CSR adjacency with the Euclidean heuristic (consistent here), in numba (:func:`._search.graph_search`).
``time_s`` includes building the graph; ``stats`` records its size (``graph_nodes``, ``graph_edges``
(directed), ``graph_bytes``) and ``expanded``; everything but the times is deterministic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.graph import build_graph, visibility_memory_estimate
from . import base
from ._search import BYTES_PER_NODE, check_memory, graph_search, search_result, warmup_map
from .base import Callback, Clock, Planner, PlanResult, Problem, RunInfo, register


@register
class Exact(Planner):
    """Dijkstra/A* on the visibility graph of all free centres: the centre-to-centre optimum."""

    name = "exact"
    summary = "shortest path on the full visibility graph of free cell centres (the any-angle optimum)"
    moves = "any-angle"
    stochastic = False

    @dataclass(frozen=True)
    class Params(base.Params):
        """The exact reference has no parameters."""

    def estimate_memory(self, problem: Problem) -> int:
        """The dense visibility graph of the start's component plus the search arrays over it."""
        n = problem.component_size
        return visibility_memory_estimate(n) + BYTES_PER_NODE * n

    @classmethod
    def warmup(cls) -> None:
        g = build_graph(warmup_map().occupancy, "strict", radius=None, seed_cell=(0, 0))
        graph_search(g.rows, g.cols, g.indptr, g.indices, 0, g.n - 1)

    def solve(
        self,
        problem: Problem,
        rng: np.random.Generator,
        callback: Callback | None = None,
        run: RunInfo | None = None,
    ) -> PlanResult:
        """Optimal centre-to-centre path; ``rng`` is unused. Raises ``MemoryLimitError`` on large maps."""
        clock = Clock()
        graph = build_graph(
            problem.map.occupancy,
            problem.collision,
            radius=None,
            seed_cell=problem.start,
            memory_limit=problem.memory_limit,
            labels=problem.labels,
        )
        stats = {"graph_nodes": graph.n, "graph_edges": graph.n_edges, "graph_bytes": graph.nbytes}
        start, goal = graph.node(problem.start), graph.node(problem.goal)
        if goal < 0:  # the goal is in another component
            none = np.empty(0, np.int64)
            stats = {"expanded": 0, **stats}
            return search_result(self, problem, clock, none, none, np.inf, stats, callback, run)
        check_memory(problem, graph.n, f"the search arrays over {graph.n} nodes")
        rows, cols, length, expanded = graph_search(
            graph.rows, graph.cols, graph.indptr, graph.indices, start, goal
        )
        stats = {"expanded": int(expanded), **stats}
        return search_result(self, problem, clock, rows, cols, length, stats, callback, run)
