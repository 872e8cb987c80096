"""``"aco"``: the standard ant colony optimisation the paper compares against (MATLAB ``G2D`` family).

As in the public MATLAB grid code the paper's ACO column comes from (``G2D`` + ``Tau = 8``; see
``src/bcaco/maps/data/literature/README.md``) and SPEC §2:

* moves to the free 8-neighbours, diagonals allowed by the collision rule (``touch`` = G2D's corner
  cutting), with a tabu list of visited cells; an ant with no move left is lost and deposits nothing (in
  corner mode, ``vertices="corners"``: the 8 lattice moves between the cells' corners,
  :mod:`.corner_lattice`);
* pheromone on directed edges, ``tau0 = 8`` everywhere; heuristic ``eta_j = 1/‖j − E‖`` with
  ``eta_E = 100``; transition ``p_j ∝ tau_ij^alpha · eta_j^beta`` by roulette wheel (alpha = 1, beta = 7);
* after each iteration ``tau ← (1 − rho)·tau + Σ_k Q/L_k`` on both directions of every edge of each
  finished ant (rho = 0.3, Q = 1); 50 iterations × 50 ants.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import register
from .colony import ColonyPlanner, PheromoneParams
from .problem import Problem
from .result import PlanResult, RunInfo
from .termination import Termination


@dataclass(frozen=True)
class ACOParams(PheromoneParams):
    """Defaults of the MATLAB G2D code and SPEC §2."""


@register
class ACO(ColonyPlanner):
    """Standard 8-neighbour ACO (see the module docstring)."""

    name = "aco"
    Params = ACOParams
    params: ACOParams
    summary = "standard 8-neighbour ACO of the MATLAB G2D code (the paper's ACO baseline)"
    moves = "8-neighbour"

    def solve(
        self,
        problem: Problem,
        rng: np.random.Generator,
        stop: Termination | None = None,
        run: RunInfo | None = None,
    ) -> PlanResult:
        # here: numba kernels, loaded by the first run (`import bcaco` and `bcaco planners` load none)
        from .aco_core import ColonyRule, evaporate_and_deposit, int_exponent, reverse_edges

        stop = stop or Termination()
        p = self.params
        graph = self.move_graph(problem, stop, run)
        if isinstance(graph, PlanResult):
            return graph
        colony = self.colony(graph, problem, rng, tau=lambda g: np.full(g.n_edges, p.tau0))
        rev = reverse_edges(graph.indptr, graph.indices)
        rule = ColonyRule(p.alpha, int_exponent(p.alpha), 0.0, False, 1.0)

        def update(k, edges, n_edges, lengths):
            evaporate_and_deposit(colony.tau, rev, edges, n_edges, lengths, p.rho, p.Q)

        return self.iterate(problem, graph, colony, stop, lambda k, improved: rule, update, result_run=run)
