"""``"tdi-msaco"``: multi-step ACO with a terminal distance index, after Li et al., IEEE Transactions on
Automation Science and Engineering (2022/23) (the paper's reference [30]).

The publication's text was not available; the sources are its abstract (the index *replaces* pheromone)
and its one public implementation (GitHub ``RajeevlochanP/TDI-MSACO``, ``MainT.java``), SPEC §2 and
``docs/tdi-msaco.md`` (which reading each default follows, and the measurements behind them):

* *Multi-step candidates*: an ant may jump to any free cell within Chebyshev distance ``step`` (default 3,
  the reference's; the BC-ACO paper names steps of 2 or 3 for it, §V) whose centre it sees by the
  problem's exact collision rule (:func:`bcaco.geometry.build_graph` with ``radius=step``; the
  reference's sampled segment test lets segments touch obstacle corners under every rule); in corner mode
  (``vertices="corners"``) any lattice point within that distance that it reaches by a valid segment
  (:mod:`.corner_lattice`).
* *Terminal distance index* and its *successor pointers* (:mod:`.tdi_core`): ``TDI[j]`` starts at
  ``tdi_factor · d(S, E)`` (10 × the straight-line distance), ``TDI[E] = 0``; a walk that reaches E lowers
  it backwards, ``TDI[p_i] = d(p_i, p_i+1) + TDI[p_i+1]`` wherever that is lower, and then points ``p_i`` at
  ``p_i+1``; after every iteration (``update="iteration"``, the reference and the default) or after
  every ant (``"ant"``).
* *The answer*: the path read by following the pointers from S, which combines pieces of different walks
  and is never longer than any completed walk; the best walk where that is strictly shorter (only when the
  run was cut before an iteration's update). ``stats["answer"]`` says which (``"pointers"`` or ``"walk"``),
  ``stats["walk_length"]`` is the best walk's length.
* *Transition*, roulette wheel: ``weight="product"`` (the default)
  ``p_j ∝ (1/(d_ij + TDI_j))^alpha · (1/‖j − E‖)^beta``, alpha = 1, beta = 7; ``weight="sum"`` (the
  reference) ``p_j ∝ (1/‖j − E‖)^alpha + (1/TDI_j)^beta``, alpha = 1.5, beta = 0.8; ``eta_goal`` (100)
  stands for ``1/0`` at the goal in either term.
* *Dead ends*: ``tabu=True`` (the default): visited nodes are tabu and an ant with no candidate left is
  lost. ``tabu=False`` (the reference) lets walks revisit nodes; a walk is capped at 4 × the map's cells
  and its loops are cut out before the update.

The run is 50 iterations × 50 ants (the reference: 30 ants), the budget of "aco".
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

#: The exponents ``(alpha, beta)`` of each transition weight when they are not given.
WEIGHT_EXPONENTS = {"sum": (1.5, 0.8), "product": (1.0, 7.0)}
#: A walk without tabu list is lost after this many steps per cell of the map.
CAP_PER_CELL = 4


@dataclass(frozen=True)
class TDIMSACOParams(ColonyParams):
    """The readings of SPEC §2 as parameters (defaults: docs/tdi-msaco.md). ``alpha`` and ``beta`` may be
    None, the weight's own (:meth:`exponents`; the colony code never reads them otherwise)."""

    alpha: float | None = param(  # type: ignore[assignment]  # optional here: None = the weight's
        None, low=0, help="alpha: exponent of 1/|j - E| in the sum, of 1/(d_ij + TDI_j) in the product; none "
        "= the weight's (sum 1.5, product 1)",
    )  # fmt: skip
    beta: float | None = param(  # type: ignore[assignment]  # likewise
        None, low=0, help="beta: exponent of 1/TDI_j in the sum, of 1/|j - E| in the product; none = the "
        "weight's (sum 0.8, product 7)",
    )  # fmt: skip
    step: int = param(
        3, low=1, high=MAX_STEP, help="largest jump, in cells (Chebyshev distance); 2 or 3 in the BC-ACO "
        "paper's account",
    )  # fmt: skip
    tdi_factor: float = param(10.0, low=0, low_open=True, help="initial TDI = tdi_factor x d(S, E)")
    weight: str = param(
        "product", choices=("sum", "product"), help="transition weight: (1/|j-E|)^alpha + (1/TDI_j)^beta "
        "(sum, the reference) or (1/(d_ij + TDI_j))^alpha * (1/|j-E|)^beta (product)",
    )  # fmt: skip
    update: str = param(
        "iteration", choices=("iteration", "ant"), help="the index learns from the walks after all ants of "
        "an iteration (the reference) or after each ant",
    )  # fmt: skip
    tabu: bool = param(
        True, help="visited nodes are tabu and ants at dead ends are lost; false: walks may revisit (capped "
        "at 4 x the map's cells, loops cut before the update), as the reference",
    )  # fmt: skip

    def exponents(self) -> tuple[float, float]:
        """``(alpha, beta)``, the weight's defaults where none is given."""
        a, b = WEIGHT_EXPONENTS[self.weight]
        return (a if self.alpha is None else float(self.alpha), b if self.beta is None else float(self.beta))


@register
class TDIMSACO(ColonyPlanner):
    """Terminal-distance-index multi-step ACO (see the module docstring)."""

    name = "tdi-msaco"
    Params = TDIMSACOParams
    params: TDIMSACOParams
    summary = "multi-step ACO with a terminal distance index and its pointer tree, after Li et al. (step 3)"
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
        runs: list | None = None,
    ) -> PlanResult:
        """:meth:`solve`, optionally appending a copy of TDI (indexed by graph node: in centre mode the
        nodes of ``build_graph(..., radius=step, seed_cell=start)``) to ``trace`` — the initial index first,
        then one after every iteration — and the :class:`~.tdi_core.TDIRun` to ``runs`` (its pointers)."""
        # here: numba kernels, loaded by the first run (`import bcaco` and `bcaco planners` load none)
        from .aco_core import int_exponent
        from .tdi_core import PRODUCT, SUM, TDIRule, TDIRun  # here: likewise

        stop = stop or Termination()
        p = self.params
        alpha, beta = p.exponents()
        graph = self.move_graph(problem, stop, run)
        if isinstance(graph, PlanResult):
            return graph
        x, y, s, e = graph.x, graph.y, graph.src, graph.dst
        tdi = np.full(graph.n, p.tdi_factor * math.hypot(y[s] - y[e], x[s] - x[e]))
        tdi[e] = 0.0
        summed = p.weight == "sum"
        h_exp, t_exp = (alpha, beta) if summed else (beta, alpha)
        cap = CAP_PER_CELL * problem.map.occupancy.size
        rule = TDIRule(SUM if summed else PRODUCT, t_exp, int_exponent(t_exp), p.tabu, cap)
        colony = self.colony(
            graph, problem, rng, tdi=tdi, beta=h_exp, factory=TDIRun, rule=rule, per_ant=p.update == "ant",
            goal_tpow=p.eta_goal**t_exp,
        )  # fmt: skip
        if runs is not None:
            runs.append(colony)
        if trace is not None:
            trace.append(tdi.copy())

        def update(k, edges, n_edges, lengths):
            if trace is not None:
                trace.append(tdi.copy())

        return self.iterate(
            problem, graph, colony, stop, lambda k, improved: rule, update, True, result_run=run,
            params=dict(p.to_dict(), alpha=alpha, beta=beta),
        )  # fmt: skip
