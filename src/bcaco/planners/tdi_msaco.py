"""``"tdi-msaco"``: multi-step ACO with a terminal distance index, after Li et al., IEEE Transactions on
Automation Science and Engineering (2022/23) (the paper's reference [30]).

**Partly reconstructed.** The publication's text was not available; SPEC §2 fixes the form used here:

* *Multi-step candidates*: an ant may jump to any free cell within Chebyshev distance ``step``
  (default 3, the paper also runs 2) whose centre it sees through a free segment
  (:func:`bcaco.geometry.build_graph` with ``radius=step``); in corner mode (``vertices="corners"``) to
  any lattice point within that distance that it reaches by a valid segment (:mod:`.corner_lattice`).
  Visited nodes are tabu, an ant with no candidate left is lost.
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

from .base import register
from .colony import ColonyParams, ColonyPlanner
from .params import MAX_STEP, param
from .problem import Problem
from .result import PlanResult, RunInfo
from .termination import Termination


@dataclass(frozen=True)
class TDIMSACOParams(ColonyParams):
    """Defaults of SPEC §2 (alpha weighs the TDI term 1/(d_ij + TDI[j]))."""

    step: int = param(3, low=1, high=MAX_STEP, help="largest jump, in cells (Chebyshev distance)")
    tdi_factor: float = param(10.0, low=0, low_open=True, help="initial TDI = tdi_factor x d(S, E)")


@register
class TDIMSACO(ColonyPlanner):
    """Terminal-distance-index multi-step ACO (see the module docstring)."""

    name = "tdi-msaco"
    Params = TDIMSACOParams
    params: TDIMSACOParams
    summary = "multi-step ACO with a terminal distance index, after Li et al. (step 3 by default)"
    moves = "multi-step"
    per_edge_bytes = 8  # edge lengths only: no pheromone

    def radius(self) -> int:
        return self.params.step

    def solve(
        self,
        problem: Problem,
        rng: np.random.Generator,
        stop: Termination | None = None,
        run: RunInfo | None = None,
    ) -> PlanResult:
        return self.search(problem, rng, stop, run=run)

    def search(
        self,
        problem: Problem,
        rng: np.random.Generator,
        stop: Termination | None = None,
        trace: list[np.ndarray] | None = None,
        run: RunInfo | None = None,
    ) -> PlanResult:
        """:meth:`solve`, optionally appending a copy of TDI (indexed by graph node: in centre mode the
        nodes of ``build_graph(..., radius=step, seed_cell=start)``) to ``trace`` — the initial index first,
        then one after every iteration."""
        # here: numba kernels, loaded by the first run (`import bcaco` and `bcaco planners` load none)
        from .aco_core import TDI, ColonyRule, int_exponent

        stop = stop or Termination()
        p = self.params
        graph = self.move_graph(problem, stop, run)
        if isinstance(graph, PlanResult):
            return graph
        x, y, s, e = graph.x, graph.y, graph.src, graph.dst
        tdi = np.full(graph.n, p.tdi_factor * math.hypot(y[s] - y[e], x[s] - x[e]))
        tdi[e] = 0.0
        colony = self.colony(graph, problem, rng, tdi=tdi)
        rule = ColonyRule(TDI, p.alpha, int_exponent(p.alpha), 0.0, False, 1.0)
        if trace is not None:
            trace.append(tdi.copy())

        def update(k, edges, n_edges, lengths):
            if trace is not None:
                trace.append(tdi.copy())

        return self.iterate(
            problem, graph, colony, stop, lambda k, improved: rule, update, True, result_run=run
        )
