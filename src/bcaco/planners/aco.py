"""``"aco"``: the standard ant colony optimisation the paper compares against (MATLAB ``G2D`` family).

As in the public MATLAB grid code the paper's ACO column comes from (``G2D`` + ``Tau = 8``; see
``src/bcaco/maps/data/literature/README.md``) and SPEC §2:

* moves to the free 8-neighbours, diagonals allowed by the collision rule (``touch`` = G2D's corner
  cutting), with a tabu list of visited cells; an ant with no move left is lost and deposits nothing;
* pheromone on directed edges, ``tau0 = 8`` everywhere; heuristic ``eta_j = 1/‖j − E‖`` with
  ``eta_E = 100``; transition ``p_j ∝ tau_ij^alpha · eta_j^beta`` by roulette wheel (alpha = 1, beta = 7);
* after each iteration ``tau ← (1 − rho)·tau + Σ_k Q/L_k`` on both directions of every edge of each
  finished ant (rho = 0.3, Q = 1); 50 iterations × 50 ants.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.graph import build_graph, radius_memory_estimate
from ..maps.grid import GridMap
from .aco_core import PHEROMONE, BestSoFar, ColonyRun, evaporate_and_deposit, int_exponent, reverse_edges
from .base import Clock, Params, Planner, Problem, make_result, param, register


def goal_heuristic(graph, goal, beta: float, eta_goal: float) -> np.ndarray:
    """``eta_j^beta`` with ``eta_j = 1/‖j − E‖`` and ``eta_E = eta_goal`` (G2D's ``Eta``)."""
    d = np.hypot(graph.rows - goal[0], graph.cols - goal[1])
    with np.errstate(divide="ignore"):
        eta = np.where(d > 0, 1.0 / np.where(d > 0, d, 1.0), eta_goal)
    return eta**beta


def colony_memory_estimate(problem: Problem, radius: int, ants: int, per_edge: int) -> int:
    """Bytes of a colony run on the radius-``radius`` graph of the start's component: the graph, ``per_edge``
    bytes of per-edge arrays (pheromone, lengths, reverse index), every ant's walk and per-node arrays."""
    n = problem.component_size
    degree = (2 * radius + 1) ** 2 - 1
    return radius_memory_estimate(n, radius) + per_edge * n * degree + 8 * ants * n + 48 * n


@dataclass(frozen=True)
class ColonyParams(Params):
    """Parameters every ant colony of the ACO family has (defaults of the MATLAB G2D code, SPEC §2)."""

    iterations: int = param(50, low=1, help="number of iterations K")
    ants: int = param(50, low=1, help="ants per iteration M")
    alpha: float = param(1.0, low=0, help="weight alpha of the learned term (pheromone, or TDI)")
    beta: float = param(7.0, low=0, help="weight beta of the goal heuristic 1/|j - E|")
    eta_goal: float = param(100.0, low=0, low_open=True, help="heuristic value of the goal cell itself")


@dataclass(frozen=True)
class ACOParams(ColonyParams):
    """Defaults of the MATLAB G2D code and SPEC §2."""

    tau0: float = param(8.0, low=0, low_open=True, help="initial pheromone on every edge")
    rho: float = param(0.3, low=0, high=1, low_open=True, high_open=True, help="evaporation rate rho")
    Q: float = param(1.0, low=0, low_open=True, help="deposit constant: an ant adds Q/L to its edges")


class ColonyPlanner(Planner):
    """What "aco", "iaco" and "tdi-msaco" share: their graph, memory estimate, loop and result."""

    stochastic = True
    #: Bytes of per-edge arrays a run keeps besides the graph (pheromone, reverse index, lengths).
    per_edge_bytes = 24

    def radius(self) -> int:
        """Chebyshev radius of the candidate set (1 = 8-neighbour)."""
        return 1

    def estimate_memory(self, problem: Problem) -> int:
        return colony_memory_estimate(problem, self.radius(), self.params.ants, self.per_edge_bytes)

    def colony(self, problem: Problem, rng: np.random.Generator, tau=None, tdi=None):
        """The move graph of the start's component and a :class:`ColonyRun` on it."""
        p = self.params
        graph = build_graph(
            problem.map.occupancy, problem.collision, radius=self.radius(), seed_cell=problem.start,
            memory_limit=problem.memory_limit, labels=problem.labels,
        )  # fmt: skip
        eta_pow = goal_heuristic(graph, problem.goal, p.beta, p.eta_goal)
        tau = tau(graph) if callable(tau) else tau
        return graph, ColonyRun(graph, problem, rng, ants=p.ants, tau=tau, tdi=tdi, eta_pow=eta_pow)

    def iterate(self, problem, graph, run, clock, callback, rule, update, tdi_update=False):
        """Run the iterations and assemble the result."""
        best = BestSoFar(clock, callback)
        stats = run.run(self.params.iterations, best, rule, update, tdi_update)
        stats.update(graph_nodes=graph.n, graph_edges=graph.n_edges)
        path = None if best.path is None else [graph.cell(int(v)) for v in best.path]
        return make_result(self, problem, path, best.history, best.times, clock(), stats)

    @classmethod
    def warmup(cls) -> None:
        grid = GridMap(np.zeros((3, 3), dtype=bool))
        cls(iterations=2, ants=2).solve(Problem(grid, (0, 0), (2, 2)), np.random.default_rng(0))


@register
class ACO(ColonyPlanner):
    """Standard 8-neighbour ACO (see the module docstring)."""

    name = "aco"
    Params = ACOParams
    summary = "standard 8-neighbour ACO of the MATLAB G2D code (the paper's ACO baseline)"
    moves = "8-neighbour"

    def solve(self, problem: Problem, rng: np.random.Generator, callback=None):
        clock = Clock()
        p = self.params
        graph, run = self.colony(problem, rng, tau=lambda g: np.full(g.n_edges, p.tau0))
        rev = reverse_edges(graph.indptr, graph.indices)
        rule = (PHEROMONE, p.alpha, int_exponent(p.alpha), 0.0, False, 1.0)

        def update(k, edges, n_edges, lengths):
            evaporate_and_deposit(run.tau, rev, edges, n_edges, lengths, p.rho, p.Q)

        return self.iterate(problem, graph, run, clock, callback, lambda k, improved: rule, update)
