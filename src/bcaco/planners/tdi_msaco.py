"""``"tdi-msaco"``: multi-step ACO with a terminal distance index, after Li et al., IEEE Transactions on
Automation Science and Engineering (2022/23) (the paper's reference [30]).

**Partly reconstructed.** The publication's text was not available; SPEC §2 fixes the form used here:

* *Multi-step candidates*: an ant may jump to any free cell within Chebyshev distance ``step``
  (default 3, the paper also runs 2) whose centre it sees through a free segment
  (:func:`bcaco.geometry.build_graph` with ``radius=step``); visited cells are tabu, an ant with no
  candidate left is lost.
* *Terminal distance index*: ``TDI[j]`` starts at ``tdi_factor · d(S, E)`` (10 × the straight-line
  distance), ``TDI[E] = 0``. After each ant reaches E its path is walked backwards,
  ``TDI[p_i] = min(TDI[p_i], d(p_i, p_i+1) + TDI[p_i+1])``, so TDI never increases, and wherever it has
  been lowered it is the length of a real walk to E, an upper bound of the true distance.
* *Transition*: ``p_j ∝ (1/(d_ij + TDI[j]))^alpha · (1/‖j − E‖)^beta`` (alpha = 1, beta = 7;
  ``eta_E = 100`` as in "aco"), roulette wheel; 50 iterations × 50 ants.

The index plays the role pheromone plays in "aco" (it is the only thing that is learned), which is the
publication's idea as the BC-ACO paper summarises it: a one-directional precursor of BC-ACO's SE/ES.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.graph import build_graph
from ..maps.grid import GridMap
from .aco import goal_heuristic
from .aco_core import TDI, BestSoFar, ColonyRun, int_exponent
from .base import Clock, Params, Planner, Problem, make_result, param, register


@dataclass(frozen=True)
class TDIMSACOParams(Params):
    """Defaults of SPEC §2."""

    iterations: int = param(50, low=1, help="number of iterations K")
    ants: int = param(50, low=1, help="ants per iteration M")
    step: int = param(3, low=1, help="largest jump, in cells (Chebyshev distance)")
    alpha: float = param(1.0, low=0, help="weight of the TDI term 1/(d_ij + TDI[j])")
    beta: float = param(7.0, low=0, help="weight of the goal heuristic 1/|j - E|")
    tdi_factor: float = param(10.0, low=0, low_open=True, help="initial TDI = tdi_factor x d(S, E)")
    eta_goal: float = param(100.0, low=0, low_open=True, help="heuristic value of the goal cell itself")


@register
class TDIMSACO(Planner):
    """Terminal-distance-index multi-step ACO (see the module docstring)."""

    name = "tdi-msaco"
    Params = TDIMSACOParams
    summary = "multi-step ACO with a terminal distance index, after Li et al. (step 3 by default)"
    stochastic = True
    moves = "multi-step"

    def solve(self, problem: Problem, rng: np.random.Generator, callback=None):
        return self.search(problem, rng, callback)

    def search(self, problem: Problem, rng: np.random.Generator, callback=None, trace: list | None = None):
        """:meth:`solve`, optionally appending a copy of TDI (indexed by graph node) to ``trace`` after
        every iteration (``trace[0]`` is the initial index; the graph is ``trace`` owner's business: the
        returned result's ``stats["graph_nodes"]`` and :func:`build_graph` with ``radius=step`` give it)."""
        clock = Clock()
        p = self.params
        graph = build_graph(
            problem.map.occupancy,
            problem.collision,
            radius=p.step,
            seed_cell=problem.start,
            memory_limit=problem.memory_limit,
        )
        (sr, sc), (gr, gc) = problem.start, problem.goal
        tdi = np.full(graph.n, p.tdi_factor * math.hypot(sr - gr, sc - gc))
        tdi[graph.node(problem.goal)] = 0.0
        eta_pow = goal_heuristic(graph, problem.goal, p.beta, p.eta_goal)
        run = ColonyRun(graph, problem, rng, ants=p.ants, tdi=tdi, eta_pow=eta_pow)
        rule = (TDI, p.alpha, int_exponent(p.alpha), 0.0, False, 1.0)
        if trace is not None:
            trace.append(tdi.copy())

        def update(k, edges, n_edges, lengths):
            if trace is not None:
                trace.append(tdi.copy())

        best = BestSoFar(clock, callback)
        stats = run.run(p.iterations, best, lambda k, improved: rule, update, tdi_update=True)
        stats.update(graph_nodes=graph.n, graph_edges=graph.n_edges)
        path = None if best.path is None else [graph.cell(int(v)) for v in best.path]
        return make_result(self, problem, path, best.history, best.times, clock(), stats)

    @classmethod
    def warmup(cls) -> None:
        grid = GridMap(np.zeros((3, 3), dtype=bool))
        cls(iterations=2, ants=2).solve(Problem(grid, (0, 0), (2, 2)), np.random.default_rng(0))
