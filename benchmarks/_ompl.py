"""OMPL's sampling planners on a bcaco grid (the ``ompl`` wheel from PyPI, 2.x nanobind bindings).

The problem is OMPL's usual 2-D one: a :class:`RealVectorStateSpace` over ``[0, W] × [0, H]`` in grid
units (x along columns, y along rows, SPEC §1), a state validity checker (the point is in no obstacle
square) and a motion validator that tests the straight segment between two states against the obstacle
squares under bcaco's collision rule. Start and goal are the query cells' centres; the goal is a single
state (an exact solution ends exactly on it).

What the 2.x bindings need (found by reading ``help()`` and the ``.pyi`` stubs shipped in the wheel):

* states come from ``si.allocState()`` (``RealVectorStateType``, indexed ``s[0]``, ``s[1]``);
  ``ScopedState`` of the 1.x bindings does not exist;
* ``si.setStateValidityChecker(callable)`` takes a plain Python function of the state;
* a motion validator is a Python subclass of ``ob.MotionValidator`` overriding ``checkMotion(a, b)``,
  installed with ``si.setMotionValidator`` before ``si.setup()``;
* planners are built on the ``SpaceInformation`` (``og.RRTConnect(si)``, ``og.RRTstar(si)``,
  ``og.BITstar(si)``), given an ``ob.ProblemDefinition`` with ``setStartAndGoalStates`` and
  ``ob.PathLengthOptimizationObjective``, then ``setup()`` and ``solve(seconds)``;
  ``pdef.hasExactSolution()`` / ``pdef.getSolutionPath().getStates()`` give the answer;
* ``ou.setLogLevel(ou.LOG_WARN)`` silences the per-run ``Info:`` lines; ``ou.RNG.setSeed`` seeds OMPL once
  per process (before any planner exists);
* states from ``si.allocState()`` are owned by their Python objects: calling ``si.freeState`` on them as
  well ends in a segfault (a double free); :class:`OmplGrid` allocates its start and goal state once and
  reuses them;
* objects left in module globals at shutdown make nanobind report leaks; :class:`OmplGrid` is a context
  manager that drops its references.

Every call of the validators crosses from C++ into Python; that overhead (about a microsecond per call) is
part of what these figures measure, and a C++ user of OMPL would not pay it.
"""

from __future__ import annotations

import time

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

ou.setLogLevel(ou.LOG_WARN)

#: label -> (planner class, simplify the first solution within the remaining budget)
PLANNERS = {
    "RRTConnect": (og.RRTConnect, False),
    "RRTConnect+simplify": (og.RRTConnect, True),
    "RRT*": (og.RRTstar, False),
    "BIT*": (og.BITstar, False),
}


def seed(value: int) -> None:
    """Seed OMPL's random numbers (once per process, before any planner is created)."""
    ou.RNG.setSeed(int(value))


class _Motion(ob.MotionValidator):
    """``checkMotion(a, b)``: the straight segment between two states is free under the map's rule."""

    def __init__(self, si, free_xy) -> None:
        super().__init__(si)
        self.free_xy = free_xy
        self.calls = 0

    def checkMotion(self, a, b) -> bool:  # noqa: N802  (OMPL's name)
        self.calls += 1
        return self.free_xy(a[0], a[1], b[0], b[1])


class OmplGrid:
    """One map, set up once for OMPL; :meth:`solve` plans one query with one planner and budget.

    ``free_xy(x0, y0, x1, y1) -> bool`` is the segment test (a point when both ends are equal).
    """

    def __init__(self, width: int, height: int, free_xy) -> None:
        space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(0, 0.0)
        bounds.setHigh(0, float(width))
        bounds.setLow(1, 0.0)
        bounds.setHigh(1, float(height))
        space.setBounds(bounds)
        self.space = space
        self.si = ob.SpaceInformation(space)
        self.si.setStateValidityChecker(lambda s: free_xy(s[0], s[1], s[0], s[1]))
        self.motion = _Motion(self.si, free_xy)
        self.si.setMotionValidator(self.motion)
        self.si.setup()
        free_xy(0.5, 0.5, 0.5, 0.5)  # load the compiled test now, not inside the first timed solve
        self._start, self._goal = self.si.allocState(), self.si.allocState()

    def solve(self, label: str, start_xy, goal_xy, budget_s: float) -> tuple[np.ndarray | None, float, int]:
        """``(points (N, 2) of (x, y) or None, wall time s, motion checks)`` of one exact-solution attempt."""
        cls, simplify = PLANNERS[label]
        si, s, g = self.si, self._start, self._goal
        s[0], s[1] = float(start_xy[0]), float(start_xy[1])
        g[0], g[1] = float(goal_xy[0]), float(goal_xy[1])
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(s, g)
        objective = ob.PathLengthOptimizationObjective(si)
        pdef.setOptimizationObjective(objective)
        planner = cls(si)
        planner.setProblemDefinition(pdef)
        planner.setup()
        self.motion.calls = 0
        t0 = time.perf_counter()
        planner.solve(float(budget_s))
        points = None
        if pdef.hasExactSolution():
            path = pdef.getSolutionPath()
            if simplify:
                left = budget_s - (time.perf_counter() - t0)
                if left > 0:
                    simplifier = og.PathSimplifier(si, pdef.getGoal(), objective)
                    simplifier.simplify(path, left)
            points = np.array([(st[0], st[1]) for st in path.getStates()], dtype=float)
        elapsed = time.perf_counter() - t0
        calls = self.motion.calls
        planner.clear()
        return points, elapsed, calls

    def close(self) -> None:
        self._start = self._goal = None
        self.motion = None
        self.si = None
        self.space = None

    def __enter__(self) -> OmplGrid:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
