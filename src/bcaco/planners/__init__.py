"""Planners: the contract (:mod:`.base`), one module per algorithm, shared ACO machinery in :mod:`.aco_core`.

Importing this package registers every planner in :data:`PLANNERS`. It loads no numba: a planner's module
holds its class and parameters (all that ``bcaco planners`` lists), and imports its kernel modules —
:mod:`._search` (A*, Theta*, exact), :mod:`.aco_core` (the ACO family, whose base class and parameters are
in :mod:`.colony`), :mod:`.bcaco_walk` (BC-ACO's walks) and :mod:`bcaco.geometry`'s — when it first runs.
"""

from ..geometry.paths import path_length
from . import aco, astar, bcaco, exact, iaco, tdi_msaco, theta_star  # noqa: F401  (registration side effect)
from .base import PLANNERS, Planner, get_planner, register
from .params import Params, ParamSpec, param
from .problem import Problem
from .result import IterationInfo, PlanResult, Status

__all__ = [
    "PLANNERS",
    "IterationInfo",
    "ParamSpec",
    "Params",
    "PlanResult",
    "Planner",
    "Problem",
    "Status",
    "get_planner",
    "param",
    "path_length",
    "register",
]
