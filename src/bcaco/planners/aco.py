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

from ..geometry.graph import build_graph
from ..maps.grid import GridMap
from .aco_core import PHEROMONE, BestSoFar, ColonyRun, evaporate_and_deposit, int_exponent, reverse_edges
from .base import Clock, Params, Planner, Problem, make_result, param, register


def goal_heuristic(graph, goal, beta: float, eta_goal: float) -> np.ndarray:
    """``eta_j^beta`` with ``eta_j = 1/‖j − E‖`` and ``eta_E = eta_goal`` (G2D's ``Eta``)."""
    d = np.hypot(graph.rows - goal[0], graph.cols - goal[1])
    with np.errstate(divide="ignore"):
        eta = np.where(d > 0, 1.0 / np.where(d > 0, d, 1.0), eta_goal)
    return eta**beta


def neighbour_graph(problem: Problem):
    """The 8-neighbour move graph of the start's component under the problem's rule."""
    return build_graph(
        problem.map.occupancy,
        problem.collision,
        radius=1,
        seed_cell=problem.start,
        memory_limit=problem.memory_limit,
    )


@dataclass(frozen=True)
class ACOParams(Params):
    """Defaults of the MATLAB G2D code and SPEC §2."""

    iterations: int = param(50, low=1, help="number of iterations K")
    ants: int = param(50, low=1, help="ants per iteration M")
    tau0: float = param(8.0, low=0, low_open=True, help="initial pheromone on every edge")
    alpha: float = param(1.0, low=0, help="pheromone weight alpha")
    beta: float = param(7.0, low=0, help="heuristic weight beta")
    rho: float = param(0.3, low=0, high=1, low_open=True, high_open=True, help="evaporation rate rho")
    Q: float = param(1.0, low=0, low_open=True, help="deposit constant: an ant adds Q/L to its edges")
    eta_goal: float = param(100.0, low=0, low_open=True, help="heuristic value of the goal cell itself")


@register
class ACO(Planner):
    """Standard 8-neighbour ACO (see the module docstring)."""

    name = "aco"
    Params = ACOParams
    summary = "standard 8-neighbour ACO of the MATLAB G2D code (the paper's ACO baseline)"
    stochastic = True
    moves = "8-neighbour"

    def solve(self, problem: Problem, rng: np.random.Generator, callback=None):
        clock = Clock()
        p = self.params
        graph = neighbour_graph(problem)
        tau = np.full(graph.n_edges, p.tau0)
        run = ColonyRun(
            graph,
            problem,
            rng,
            ants=p.ants,
            tau=tau,
            eta_pow=goal_heuristic(graph, problem.goal, p.beta, p.eta_goal),
        )
        rev = reverse_edges(graph.indptr, graph.indices)
        rule = (PHEROMONE, p.alpha, int_exponent(p.alpha), 0.0, False, 1.0)

        def update(k, edges, n_edges, lengths):
            evaporate_and_deposit(tau, rev, edges, n_edges, lengths, p.rho, p.Q)

        best = BestSoFar(clock, callback)
        stats = run.run(p.iterations, best, lambda k, improved: rule, update)
        path = None if best.path is None else [graph.cell(int(v)) for v in best.path]
        return make_result(self, problem, path, best.history, best.times, clock(), stats)

    @classmethod
    def warmup(cls) -> None:
        cls(iterations=2, ants=2).solve(
            Problem(GridMap(np.zeros((3, 3), dtype=bool)), (0, 0), (2, 2)), np.random.default_rng(0)
        )
