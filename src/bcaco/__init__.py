"""bcaco: robot path planning on grid maps with bi-directional collaborative ant colony optimisation.

Quick start::

    import bcaco
    grid = bcaco.maps.literature("g20_classic")
    result = bcaco.plan(grid, (0, 0), (19, 19), planner="bc-aco", seed=1, collision="touch")
    print(result.length, result.path)

See :func:`plan`, :func:`load_map` and the registry :data:`PLANNERS`.
"""

from . import (
    _jit_cache,  # noqa: F401  (first: numba cache folder keyed by the source)
    maps,
    planners,
)
from .api import make_problem, plan, solve
from .errors import InputError, MemoryLimitError
from .geometry import build_graph, path_is_free, segment_free
from .maps import GridMap, load_map
from .planners import PLANNERS, IterationInfo, Planner, PlanResult, Problem, Status, get_planner
from .smoothing import Trajectory, smooth

__version__ = "0.1.0"

__all__ = [
    "PLANNERS",
    "GridMap",
    "InputError",
    "IterationInfo",
    "MemoryLimitError",
    "PlanResult",
    "Planner",
    "Problem",
    "Status",
    "Trajectory",
    "build_graph",
    "get_planner",
    "load_map",
    "make_problem",
    "maps",
    "path_is_free",
    "plan",
    "planners",
    "segment_free",
    "smooth",
    "solve",
]
