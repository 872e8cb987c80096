"""``"iaco"``: improved ACO after Luo, Wang, Zheng & Li, Neural Computing and Applications 32 (2020)
1555–1566 (the paper's reference [27]).

**Reconstructed.** The publication's text was not available to us. Its abstract and the BC-ACO paper's
summary name four mechanisms — non-uniform initial pheromone, a pseudo-random state transition rule with
adaptive adjustment, a global update using the best and worst solutions, and dynamic punishment of dead
ends. We implement them in the forms of SPEC §2; the exact formulas and constants below are ours, each
exposed as a parameter:

1. *Non-uniform initial pheromone*: the edges into cell ``j`` start at
   ``tau_j(0) = tau0 · d_SE / (d_Sj + d_jE)`` — highest on the straight line from S to E.
2. *Pseudo-random transition with adaptive q0*: with probability ``q0`` the ant takes the candidate of
   largest ``tau^alpha · eta^beta``, otherwise it draws by roulette (as "aco"). ``q0`` rises linearly from
   ``q0_start`` (iteration 1) to ``q0_end`` (iteration K): explore early, exploit late. It can also be
   lowered by ``q0_drop`` in an iteration that follows an improvement of the best path; that is off by
   default (``q0_drop = 0``) because on the literature map it made results worse (below).
3. *Best/worst global update*: ``tau ← (1 − rho)·tau + Σ_k Q/L_k`` (as "aco"), plus ``sigma·Q/L_best`` on
   the edges of the best walk so far (``elite="global"``; or this iteration's best) and minus
   ``sigma_worst·Q/L_worst`` on this iteration's worst walk, then clamped to ``[tau_min, tau_max]``.
4. *Dynamic punishment of dead ends*: an ant with no move left steps back instead of dying; the dead cell
   stays forbidden for that ant, and the pheromone of the edge into it is multiplied by ``xi < 1``, so later
   ants avoid it. An ant is lost only when it backs up to the start with nothing left.

Moves (in corner mode the 8 lattice moves between the cells' corners), heuristic (``eta_j = 1/‖j − E‖``,
``eta_E = 100``) and base parameters (tau0 = 8, alpha = 1, beta = 7, rho = 0.3, Q = 1, 50 × 50 ants) are
those of "aco".

**How the reconstructed constants were chosen.** The publication's values being unknown, we searched
(random search, ~200 settings) for constants with which IACO reaches the 8-neighbour optimum 34.3848 on
``g20_classic`` (touch, (0,0)→(19,19)) — the length the BC-ACO paper's Table II reports for IACO — and
checked them on other seeds: with the defaults it reaches it in 14 of 20 runs on seeds 0–19 and 14 of 20 on
seeds 100–119 (mean 34.66 / 34.72). With the suggested q0 from 0.5 to 0.9 it was 11/20 and 7/20; with
``q0_drop = 0.1``, 10/20. The defaults are therefore tuned to this one map and are not the paper's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from .base import register
from .colony import ColonyPlanner, PheromoneParams
from .params import param
from .problem import Problem
from .result import PlanResult, RunInfo
from .termination import Termination

if TYPE_CHECKING:
    from .move_graph import MoveGraph


@dataclass(frozen=True)
class IACOParams(PheromoneParams):
    """The "aco" parameters plus the four IACO mechanisms' constants (reconstructed defaults)."""

    q0_start: float = param(0.0, low=0, high=1, help="pseudo-random q0 in iteration 1")
    q0_end: float = param(0.9, low=0, high=1, help="pseudo-random q0 in the last iteration")
    q0_drop: float = param(0.0, low=0, high=1, help="q0 lowered by this after an improving iteration")
    sigma: float = param(80.0, low=0, help="extra deposit weight on the best walk")
    elite: str = param(
        "global", choices=("global", "iteration"), help="best walk: best so far or this iteration's"
    )
    sigma_worst: float = param(5.0, low=0, help="pheromone removed from the iteration's worst walk")
    tau_min: float = param(0.3, low=0, low_open=True, help="lower pheromone bound")
    tau_max: float = param(30.0, low=0, low_open=True, help="upper pheromone bound")
    xi: float = param(0.9, low=0, high=1, high_open=True, help="dead-end punishment: edge pheromone × xi")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.tau_min > self.tau_max:
            raise InputError(f"iaco: tau_min={self.tau_min} must not exceed tau_max={self.tau_max}")


def initial_pheromone(graph: MoveGraph, tau0: float) -> np.ndarray:
    """Mechanism 1: ``tau0 · d_SE / (d_Sj + d_jE)`` on every edge into ``j`` (distances between the nodes'
    points)."""
    x, y = graph.x, graph.y
    s, e = graph.src, graph.dst
    d_se = float(np.hypot(y[s] - y[e], x[s] - x[e]))
    d_sj = np.hypot(y - y[s], x - x[s])
    d_je = np.hypot(y - y[e], x - x[e])
    per_node = tau0 * d_se / np.maximum(d_sj + d_je, 1e-12)
    return per_node[graph.indices].astype(np.float64)


def q0_schedule(p: IACOParams, k: int, improved: bool) -> float:
    """Mechanism 2: linear from ``q0_start`` to ``q0_end``; ``q0_drop`` lower after an improvement."""
    frac = 0.0 if p.iterations == 1 else (k - 1) / (p.iterations - 1)
    q0 = p.q0_start + (p.q0_end - p.q0_start) * frac
    return max(0.0, q0 - p.q0_drop) if improved else q0


@register
class IACO(ColonyPlanner):
    """Improved ACO after Luo et al. (2020), reconstructed (see the module docstring)."""

    name = "iaco"
    Params = IACOParams
    params: IACOParams
    summary = (
        "improved ACO after Luo et al. 2020 (reconstructed): q0 rule, best/worst update, dead-end punishment"
    )
    moves = "8-neighbour"

    def solve(
        self,
        problem: Problem,
        rng: np.random.Generator,
        stop: Termination | None = None,
        run: RunInfo | None = None,
    ) -> PlanResult:
        # here: numba kernels, loaded by the first run (`import bcaco` and `bcaco planners` load none)
        from .aco_core import (
            ColonyRule,
            deposit,
            evaporate_and_deposit,
            int_exponent,
            reverse_edges,
        )

        stop = stop or Termination()
        p = self.params
        graph = self.move_graph(problem, stop, run)
        if isinstance(graph, PlanResult):
            return graph
        colony = self.colony(graph, problem, rng, tau=lambda g: initial_pheromone(g, p.tau0))
        tau = colony.tau
        rev = reverse_edges(graph.indptr, graph.indices)
        a_i = int_exponent(p.alpha)

        def rule(k, improved):
            return ColonyRule(p.alpha, a_i, q0_schedule(p, k, improved), True, p.xi)

        def update(k, edges, n_edges, lengths):
            evaporate_and_deposit(tau, rev, edges, n_edges, lengths, p.rho, p.Q)
            done = np.flatnonzero(n_edges > 0)
            if done.size:
                best_ant = int(done[np.argmin(lengths[done])])
                worst_ant = int(done[np.argmax(lengths[done])])
                if p.elite == "iteration":
                    deposit(tau, rev, edges, n_edges, best_ant, p.sigma * p.Q / lengths[best_ant])
                if worst_ant != best_ant:
                    deposit(tau, rev, edges, n_edges, worst_ant, -p.sigma_worst * p.Q / lengths[worst_ant])
            if p.elite == "global" and colony.best_edges.size:
                e = colony.best_edges
                tau[e] += p.sigma * p.Q / colony.best_length
                tau[rev[e]] += p.sigma * p.Q / colony.best_length
            np.clip(tau, p.tau_min, p.tau_max, out=tau)

        return self.iterate(problem, graph, colony, stop, rule, update, result_run=run)
