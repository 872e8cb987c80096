"""``"astar"``: optimal 8-neighbour A* on the occupancy grid.

Hart, Nilsson & Raphael, "A Formal Basis for the Heuristic Determination of Minimum Cost Paths",
IEEE Trans. Systems Science and Cybernetics 4(2), 1968.

Every free cell is a node; a move to one of the 8 neighbours (cost 1 straight, sqrt 2 diagonal) is
allowed iff the segment between the two centres is free under the problem's collision rule: with
``collision="strict"`` a diagonal needs both cells beside it free (no corner cutting, the MovingAI
benchmark convention, so the ``.scen`` optimal lengths are reproduced), with ``"touch"`` it may pass
between two diagonal obstacles (corner cutting, the MATLAB ACO literature's ``G2D`` convention). The
octile heuristic is consistent, so the first time the goal is expanded its path is a shortest
8-neighbour path. The search runs in a numba kernel directly on the grid (node ``r * W + c``, an
indexed binary heap, deterministic tie-breaking: smaller f, larger g, earlier offer; costs formed from
the step counts, so equally long paths tie exactly; see :mod:`._search`), so it is fast on 1024x1024
maps and builds no graph. The kernel is resumable and runs
in batches of 2^16 expansions, so a time limit or an interrupt stops it within milliseconds.

With ``landmarks=K`` the heuristic is the larger of the octile distance and the ALT bound of K landmarks
(:mod:`.landmarks`), still consistent: the same optimal cost with fewer expansions, for repeated queries on
one map (the table is built once per map, rule and cost weight).

The path is the full cell sequence (every step is one 8-neighbour move).

**Corner mode** (``vertices="corners"``, rules ``touch`` and ``gppc``): the same search on the lattice of
the cells' corners — nodes are the lattice points and the start and goal, a lattice point moves to its 8
lattice neighbours along valid segments, a non-lattice endpoint to the corners of its free cells; under
``gppc`` a path bends at a double corner only within one free quadrant (:mod:`._lattice` has the details).
The heuristic is the octile distance (to a non-lattice goal: through one of its corners), so the path is a
shortest valid lattice path: every lattice point it steps through, as ``result.points``. Graded costs
and recordings (the expanded lattice points in expansion order) work as in centre mode; landmarks are
refused there (:mod:`.lattice`).
"""

from __future__ import annotations

import types
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import landmarks
from .base import ParamsBase, Planner, kernel_module, register, search_module
from .params import param
from .problem import Problem
from .result import PlanResult, RunInfo
from .termination import Termination


@register
class AStar(Planner):
    """8-neighbour A* with the octile heuristic (optimal on the 8-neighbour move graph)."""

    name = "astar"
    summary = "8-neighbour A*, octile heuristic: the optimal grid path (MovingAI .scen lengths)"
    moves = "8-neighbour"
    stochastic = False
    corners = True
    #: Theta* (:class:`~bcaco.planners.theta_star.ThetaStar`) is this class with line-of-sight shortcuts.
    any_angle: ClassVar[bool] = False

    @dataclass(frozen=True)
    class Params(ParamsBase):
        """A* takes one parameter, the landmarks of its heuristic (:mod:`.landmarks`)."""

        landmarks: int = param(
            0,
            low=0,
            high=landmarks.MAX_LANDMARKS,
            help="ALT landmarks of the heuristic, built once per map, rule and cost weight and kept: they "
            "pay off for repeated queries on one map, above all with graded costs (0: off)",
        )

    def estimate_memory(self, problem: Problem) -> int:
        """Search arrays over every cell of the padded grid (see :data:`._search.BYTES_PER_NODE`), and the
        landmark table (and its builder's distances) when it is still to be built; in corner mode the
        search buffer over the lattice (:func:`.lattice.lattice_memory`)."""
        h, w = problem.map.shape
        if problem.corners:
            return lattice_module().lattice_memory((h, w))
        k = int(getattr(self.params, "landmarks", 0))
        arrays = search_module().BYTES_PER_NODE * (h + 2) * (w + 2) + 16 * (h + w)
        return arrays + landmarks.build_bytes(problem, k)

    @classmethod
    def warmup(cls, costs: bool = False) -> None:
        cls().solve(search_module().warmup_problem(costs), np.random.default_rng(0))

    @classmethod
    def warmup_corners(cls) -> None:
        """Corner mode's kernels (a module of their own, which a centre-mode run never loads)."""
        cls().solve(lattice_module().warmup_problem(), np.random.default_rng(0))

    def solve(
        self,
        problem: Problem,
        rng: np.random.Generator,
        stop: Termination | None = None,
        run: RunInfo | None = None,
    ) -> PlanResult:
        """Search once (``rng`` is unused); ``stats["expanded"]`` counts expanded cells (in corner mode:
        expanded nodes)."""
        if problem.corners:
            return lattice_module().solve_on_lattice(
                self, problem, self.any_angle, stop or Termination(), run
            )
        return search_module().solve_on_grid(self, problem, self.any_angle, stop or Termination(), run)


def lattice_module() -> types.ModuleType:
    """:mod:`bcaco.planners.lattice`, the corner-mode searches' Python side with their numba kernels."""
    return kernel_module(__package__ + ".lattice")
