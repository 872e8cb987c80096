"""``"exact"``: the shortest path on the full visibility graph of the free cell centres.

Nodes are the free cells of the start's connected component; two are joined when the straight segment
between their centres is free under the collision rule (exact integer test,
:func:`~bcaco.geometry.segment_free_kernel`); an edge costs the Euclidean distance. This is the graph of
the paper's Algorithm 1 (adaptive step size), and its shortest path is the optimum that *any* planner
moving in straight segments between cell centres can reach (SPEC §2): benchmarks report every
planner's length as a ratio to it. (The continuous Euclidean shortest path, with vertices at obstacle
corners, can be shorter still.)

The graph is the one :func:`~bcaco.geometry.build_graph` builds (``radius=None``), made here in batches
(so that a time limit and an interrupt are honoured while it is built); it needs memory
quadratic in the number of free cells: it estimates that first and raises
:class:`~bcaco.errors.MemoryLimitError` (an :class:`~bcaco.errors.InputError`) above the problem's
``memory_limit``, so this planner is for maps up to a few thousand free cells. The search is A* over
the CSR adjacency with the Euclidean heuristic (consistent here), in numba (:func:`._search.graph_search`).
``time_s`` includes building the graph; ``stats`` records its size (``graph_nodes``, ``graph_edges``
(directed), ``graph_bytes``) and ``expanded``; everything but the times is deterministic.

**Graded costs** (``cost_weight > 0`` on a map with costs): an edge costs the exact integral of
``1 + w·cost`` along its segment (:func:`~bcaco.geometry.cost.segment_cost_kernel`, integrated when the
search scans it, so no per-edge array is kept); the Euclidean heuristic stays admissible and consistent
(a segment costs at least its length). The answer is the cost optimum of all centre-to-centre paths.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import MemoryLimitError
from ..geometry.base import visibility_memory_estimate
from .base import ParamsBase, Planner, kernel_module, register, search_module
from .problem import Problem
from .record import search_recording
from .result import PlanResult, RunInfo
from .termination import Termination

if TYPE_CHECKING:
    from ..geometry.graph import Graph
    from .search import Batches


#: Edges scanned per call of :func:`._search.graph_expand` and visibility pairs tested per call of
#: :func:`~bcaco.geometry.graph.visibility_block`, between two checks of the termination condition.
GRAPH_BATCH = 2**20


@register
class Exact(Planner):
    """Dijkstra/A* on the visibility graph of all free centres: the centre-to-centre optimum."""

    name = "exact"
    summary = "shortest path on the full visibility graph of free cell centres (the any-angle optimum)"
    moves = "any-angle"
    stochastic = False
    corners = True

    @dataclass(frozen=True)
    class Params(ParamsBase):
        """The exact reference has no parameters."""

    def estimate_memory(self, problem: Problem) -> int:
        """The dense visibility graph of the start's component plus the search arrays over it (corner
        mode: the corner graph, :mod:`.corner_exact`)."""
        if problem.corners:
            return kernel_module(__package__ + ".corner_exact").memory_estimate(problem)
        n = problem.component_size
        return visibility_memory_estimate(n) + search_module().BYTES_PER_NODE * n

    @classmethod
    def warmup(cls, costs: bool = False) -> None:
        cls().solve(search_module().warmup_problem(costs), np.random.default_rng(0))

    @classmethod
    def warmup_corners(cls) -> None:
        for problem in kernel_module(__package__ + ".corner_exact").warmup_problems():
            cls().solve(problem, np.random.default_rng(0))

    def solve(
        self,
        problem: Problem,
        rng: np.random.Generator,
        stop: Termination | None = None,
        run: RunInfo | None = None,
    ) -> PlanResult:
        """Optimal centre-to-centre path (corner mode: the Euclidean shortest path, :mod:`.corner_exact`);
        ``rng`` is unused. Raises ``MemoryLimitError`` on large maps.

        The graph is built and searched in batches (:data:`GRAPH_BATCH` pair tests or edge scans
        a kernel call), so that the time limit and an interrupt are honoured within milliseconds.
        """
        # here: numba kernels, loaded by the first search (`import bcaco` and `bcaco planners` load none)
        from ._search import (
            NO_FIELD,
            RUNNING,
            graph_begin,
            graph_buffer,
            graph_expand,
            graph_nodes,
            path_rc,
            path_rc_cost,
            search_meta,
        )

        stop = stop or Termination()
        if problem.corners:
            return kernel_module(__package__ + ".corner_exact").solve_corners(self, problem, stop, run)
        search = search_module()
        loop = search.Batches(stop, run)
        graph = self.build(problem, loop)
        none = np.empty(0, np.int64)
        if graph is None:  # the termination condition cut the build
            stats = {"expanded": 0}
            return search.search_result(self, problem, stop, none, none, np.inf, stats, run)
        stats = {"graph_nodes": graph.n, "graph_edges": graph.n_edges, "graph_bytes": graph.nbytes}
        start, goal = graph.node(problem.start), graph.node(problem.goal)
        if goal < 0:  # the goal is in another component
            stats = {"expanded": 0, **stats}
            return search.search_result(self, problem, stop, none, none, np.inf, stats, run)
        extra = 8 * graph.n if loop.record else 0
        search.check_memory(problem, graph.n, f"the search arrays over {graph.n} nodes", extra)
        order = np.empty(graph.n if loop.record else 0, np.int32)
        buf = graph_buffer(graph.n)
        meta = search_meta(buf)
        graph_begin(graph.rows, graph.cols, buf, start, goal)
        field = problem.cost_field
        kfield = NO_FIELD if field is None else field
        args = (graph.rows, graph.cols, graph.indptr, graph.indices, buf, goal, GRAPH_BATCH, order, kfield)
        loop.run(
            lambda: graph_expand(*args) != RUNNING,
            lambda: f"after {int(meta[2])} expansions",
            lambda: int(meta[2]),
        )
        rows = cols = none
        length = np.inf
        cost = None if field is None else np.inf
        nodes = graph_nodes(buf, start, goal)
        if nodes.shape[0]:
            if field is None:
                rows, cols, length = path_rc(nodes, graph.rows, graph.cols)
            else:
                rows, cols, length, cost = path_rc_cost(nodes, graph.rows, graph.cols, field)
        expanded = int(meta[2])
        recording = None
        if loop.record:
            recording = search_recording(
                loop.record, self.name, graph.rows, graph.cols, problem.map.shape, order[:expanded], nodes
            )
        stats = {"expanded": expanded, **stats}
        return search.search_result(self, problem, stop, rows, cols, length, stats, run, recording, cost)

    @staticmethod
    def build(problem: Problem, loop: Batches) -> Graph | None:
        """The dense visibility graph of the start's component — the graph
        :func:`~bcaco.geometry.build_graph` builds (``radius=None``), pair by pair in the same order —
        made in batches; None when the termination condition cut it."""
        from ..geometry.graph import Graph, component_nodes, visibility_block  # here: numba kernels, as in
        # solve

        occ = np.ascontiguousarray(problem.map.occupancy, dtype=bool)
        rows, cols, node_of = component_nodes(occ, problem.collision, problem.start, problem.labels)
        n = rows.shape[0]
        est = visibility_memory_estimate(n)
        if problem.memory_limit is not None and est > problem.memory_limit:
            raise MemoryLimitError(
                f"the dense visibility graph of {n} free cells", est, problem.memory_limit,
                "use a smaller map or a radius-bounded candidate set",
            )  # fmt: skip
        strict = problem.strict
        vis = np.zeros((n, n), dtype=np.uint8)
        indptr = np.zeros(n + 1, dtype=np.int64)
        nxt = [0]

        def step_vis() -> bool:
            nxt[0] = visibility_block(occ, rows, cols, strict, vis, nxt[0], GRAPH_BATCH)
            return nxt[0] >= n

        def where() -> str:
            return f"while building the visibility graph (row {nxt[0]} of {n})"

        if not loop.run(step_vis, where):
            return None
        nxt[0] = 0
        if not loop.run(lambda: _csr_step(vis, indptr, indptr[:0], nxt, False), where):
            return None
        indices = np.empty(int(indptr[n]), dtype=np.int32)
        nxt[0] = 0
        if not loop.run(lambda: _csr_step(vis, indptr, indices, nxt, True), where):
            return None
        return Graph(rows, cols, indptr, indices, node_of, occ.shape[1], "visibility", problem.collision)


def _csr_step(vis: np.ndarray, indptr: np.ndarray, indices: np.ndarray, nxt: list[int], fill: bool) -> bool:
    from ..geometry.graph import csr_block  # here: numba kernels, as in Exact.solve

    nxt[0] = csr_block(vis, indptr, indices, nxt[0], GRAPH_BATCH, fill)
    return nxt[0] >= vis.shape[0]
