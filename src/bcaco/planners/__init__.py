"""Planners: the contract (:mod:`.base`), one module per algorithm, shared ACO machinery in :mod:`.aco_core`.

Importing this package registers every planner in :data:`PLANNERS`.
"""

from . import aco, astar, bcaco, exact, iaco, tdi_msaco, theta_star  # noqa: F401  (registration side effect)
from .base import (
    PLANNERS,
    IterationInfo,
    Params,
    ParamSpec,
    Planner,
    PlanResult,
    Problem,
    Status,
    get_planner,
    param,
    path_length,
    register,
)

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
