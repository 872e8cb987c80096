"""The planner side of the ACO family ("aco", "iaco", "tdi-msaco"): the parameters every colony has, the
pheromone colonies' constants, and the base class :class:`ColonyPlanner` (graph, memory estimate, loop,
result).

One planner serves both node sets: the colony walks the :class:`~.move_graph.MoveGraph` it is given — in
centre mode the start component's free cells (:func:`bcaco.geometry.build_graph`), in corner mode
(``vertices="corners"``) the lattice of the cells' corners with the lattice moves
(:mod:`.corner_lattice`) — and its answer is that graph's: cells, or the polyline of real points.

Nothing here loads numba: the kernels and the run loop (:mod:`.aco_core`) are imported when a run starts,
so that listing the planners (``bcaco planners``) and ``import bcaco`` stay free of them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..geometry.base import radius_memory_estimate
from ..maps.grid import GridMap
from .base import Planner, kernel_module
from .move_graph import MoveGraph, centre_graph
from .params import MAX_ANTS, MAX_ITERATIONS, Params, param
from .problem import Problem
from .result import PlanResult, RunInfo, Status, make_result
from .termination import Termination

if TYPE_CHECKING:
    from .aco_core import ColonyRun, RuleHook, UpdateHook


def colony_memory_estimate(problem: Problem, radius: int, ants: int, per_edge: int) -> int:
    """Bytes of a colony run on the radius-``radius`` graph of the start's component: the graph, ``per_edge``
    bytes of per-edge arrays (pheromone, lengths, reverse index), every ant's walk and per-node arrays; with
    graded costs 16 bytes more an edge (the edge lengths beside their costs, and the heuristic's factor)."""
    n = problem.component_size
    degree = (2 * radius + 1) ** 2 - 1
    if problem.cost_field is not None:
        per_edge += 16
    return radius_memory_estimate(n, radius) + per_edge * n * degree + 8 * ants * n + 48 * n


def corner_colony_memory_estimate(problem: Problem, radius: int, ants: int, per_edge: int) -> int:
    """:func:`colony_memory_estimate` in corner mode: the lattice graph of :mod:`.corner_lattice` over at
    most every lattice point (under ``gppc`` a double corner twice) and the two endpoints."""
    from .corner_lattice import lattice_memory  # here: numba kernels, loaded by corner-mode runs only

    doubles = double_corners(problem)
    h, w = problem.map.shape
    n = (h + 1) * (w + 1) + doubles + 2
    degree = (2 * radius + 1) ** 2 - 1
    return lattice_memory((h, w), radius, doubles) + per_edge * n * degree + 8 * ants * n + 48 * n


def double_corners(problem: Problem) -> int:
    """The double corners of ``problem``'s map under ``gppc`` (each two nodes of the corner lattice graph);
    0 under ``touch``."""
    if problem.collision != "gppc":
        return 0
    from ..geometry.corners import GPPC, corner_masks  # here: numba kernels, loaded by corner-mode runs only

    masks = corner_masks(problem.map.occupancy, GPPC)
    return int(np.count_nonzero((masks == 6) | (masks == 9)))  # NE + SW, NW + SE blocked


@dataclass(frozen=True)
class ColonyParams(Params):
    """Parameters every ant colony of the ACO family has (defaults of the MATLAB G2D code, SPEC §2)."""

    iterations: int = param(50, low=1, high=MAX_ITERATIONS, help="number of iterations K")
    ants: int = param(50, low=1, high=MAX_ANTS, help="ants per iteration M")
    alpha: float = param(1.0, low=0, help="weight alpha of the learned term (pheromone, or TDI)")
    beta: float = param(7.0, low=0, help="weight beta of the goal heuristic 1/|j - E|")
    eta_goal: float = param(100.0, low=0, low_open=True, help="heuristic value of the goal cell itself")
    patience: int | None = param(
        None, low=1, high=MAX_ITERATIONS, help="stop once the best length has not improved for this many "
        "iterations (none: run all iterations)",
    )  # fmt: skip


@dataclass(frozen=True)
class PheromoneParams(ColonyParams):
    """The pheromone colonies' constants ("aco", "iaco"; defaults of the MATLAB G2D code, SPEC §2)."""

    tau0: float = param(8.0, low=0, low_open=True, help="initial pheromone on every edge")
    rho: float = param(0.3, low=0, high=1, low_open=True, high_open=True, help="evaporation rate rho")
    Q: float = param(1.0, low=0, low_open=True, help="deposit constant: an ant adds Q/L to its edges")


class ColonyPlanner(Planner):
    """What "aco", "iaco" and "tdi-msaco" share: their graph, memory estimate, loop and result."""

    params: ColonyParams
    stochastic = True
    corners = True
    #: Bytes of per-edge arrays a run keeps besides the graph (pheromone, reverse index, lengths).
    per_edge_bytes = 24

    def radius(self) -> int:
        """Chebyshev radius of the candidate set (1 = 8-neighbour), in cells or lattice steps."""
        return 1

    def estimate_memory(self, problem: Problem) -> int:
        estimate = corner_colony_memory_estimate if problem.corners else colony_memory_estimate
        return estimate(problem, self.radius(), self.params.ants, self.per_edge_bytes)

    def record_nodes(self, problem: Problem) -> int:
        """In corner mode the nodes of the corner lattice graph (at most every lattice point, a double
        corner twice, and the two end points)."""
        if not problem.corners:
            return problem.component_size
        h, w = problem.map.shape
        return (h + 1) * (w + 1) + double_corners(problem) + 2

    def move_graph(self, problem: Problem, stop: Termination, run: RunInfo | None) -> MoveGraph | PlanResult:
        """The move graph of the start's component, or the answer when there is nothing to walk: start
        equals goal (corner mode), the termination condition cut building the graph, or the start does not
        reach the goal (``no_path``). In corner mode graded costs are integrated between the points."""
        graph: MoveGraph | None
        if problem.corners:
            if problem.start_point == problem.goal_point:
                t = stop.clock()
                return make_result(
                    self, problem, [tuple(problem.start_point)], history=[0.0], times=[t], time_s=t,
                    message="start equals goal", run=run, length=0.0, stop=stop,
                )  # fmt: skip
            graph = kernel_module(__package__ + ".corner_lattice").lattice_graph(problem, self.radius(), stop)
            if graph is None:  # cut while building it
                stop.where = stop.where or "while building the corner lattice graph"
                return make_result(self, problem, None, time_s=stop.clock(), run=run, stop=stop)
        else:
            from ..geometry.graph import build_graph  # here: numba kernels, as above

            cells = build_graph(
                problem.map.occupancy, problem.collision, radius=self.radius(), seed_cell=problem.start,
                memory_limit=problem.memory_limit, labels=problem.labels,
            )  # fmt: skip
            graph = centre_graph(cells, problem)
        if graph.dst < 0:
            return make_result(
                self, problem, None, time_s=stop.clock(), status=Status.NO_PATH, run=run, stop=stop,
                message="no path: the goal is not in the start's component of the move graph",
            )  # fmt: skip
        return graph

    def colony(
        self,
        graph: MoveGraph,
        problem: Problem,
        rng: np.random.Generator,
        tau: np.ndarray | Callable[[MoveGraph], np.ndarray] | None = None,
        tdi: np.ndarray | Callable[[MoveGraph], np.ndarray] | None = None,
        *,
        beta: float | None = None,
        factory: Callable[..., ColonyRun] | None = None,
        **extra: Any,
    ) -> ColonyRun:
        """A :class:`~.aco_core.ColonyRun` on ``graph`` (from :meth:`move_graph`), its goal heuristic
        ``eta_j^beta`` (``beta``: the parameter's unless given); ``factory`` builds another kind of run
        (called like :class:`~.aco_core.ColonyRun`, with ``extra`` besides)."""
        from .aco_core import ColonyRun, cost_heuristic, goal_heuristic  # here: as in move_graph

        p = self.params
        beta = p.beta if beta is None else beta
        eta_pow = goal_heuristic(graph, beta, p.eta_goal)
        tau = tau(graph) if callable(tau) else tau
        tdi = tdi(graph) if callable(tdi) else tdi
        edist = eta_edge = None
        field = problem.cost_field
        if field is not None:
            edist, eta_edge = cost_heuristic(graph, field, beta, problem.map.occupancy)
        make = factory or ColonyRun
        return make(
            graph, rng, ants=p.ants, tau=tau, tdi=tdi, eta_pow=eta_pow, edist=edist, eta_edge=eta_edge,
            **extra,
        )  # fmt: skip

    def iterate(
        self,
        problem: Problem,
        graph: MoveGraph,
        run: ColonyRun,
        stop: Termination,
        rule: RuleHook,
        update: UpdateHook,
        tdi_update: bool = False,
        result_run: RunInfo | None = None,
        params: Mapping[str, Any] | None = None,
    ) -> PlanResult:
        """Run the iterations and assemble the result (a recording's snapshot is the TDI with
        ``tdi_update``, else the pheromone per node: the mean over its outgoing edges); ``params`` are the
        resolved parameters when the planner made choices (default: its own)."""
        from .aco_core import BestSoFar, node_pheromone, tdi_field  # here: as in move_graph

        if tdi_update:
            names, fields = ("TDI",), lambda: (tdi_field(run.tdi, run.tdi0),)
        else:
            names, fields = ("pheromone",), lambda: (node_pheromone(graph, run.tau),)
        best = BestSoFar(
            stop, problem, result_run, graph.rows, graph.cols, planner=self.name,
            iterations=self.params.iterations, field_names=names, fields=fields, points=(graph.x, graph.y),
        )  # fmt: skip
        stats = run.run(self.params.iterations, best, rule, update)
        stats.update(graph_nodes=graph.n, graph_edges=graph.n_edges)
        path = None if best.path is None else graph.path(best.path)
        return make_result(
            self, problem, path, best.history, best.times, stop.clock(), stats, run=result_run, stop=stop,
            recording=best.recording(), params=params,
        )  # fmt: skip

    @classmethod
    def warmup(cls, costs: bool = False) -> None:
        grid = GridMap(np.zeros((3, 3), dtype=bool))
        problem = Problem(grid, (0, 0), (2, 2))
        if costs:
            problem = Problem(grid.with_cost(np.zeros((3, 3))), (0, 0), (2, 2), cost_weight=1.0)
        cls(iterations=2, ants=2).solve(problem, np.random.default_rng(0))

    @classmethod
    def warmup_corners(cls) -> None:
        problem = kernel_module(__package__ + ".lattice").warmup_problem()
        cls(iterations=2, ants=2).solve(problem, np.random.default_rng(0))
