"""The planner contract: :class:`Planner` and the registry.

After OMPL's ``Planner``: a planner is a class with a ``name``, a frozen ``Params`` dataclass
(:mod:`.params`) and one method, ``solve(problem, rng, stop, run) -> PlanResult`` (:mod:`.problem`,
:mod:`.termination`, :mod:`.result`). Everything else (parameter listing and validation, the CLI,
benchmarks, the shared contract test) works through that interface. A planner keeps no search state on
itself or on the map: all of it is local to one ``solve`` call.
"""

from __future__ import annotations

import dataclasses
import importlib
import sys
import types
from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np

from ..errors import InputError
from .params import Params
from .problem import Problem
from .record import record_memory
from .result import PlanResult, RunInfo
from .termination import Termination


def kernel_module(name: str) -> types.ModuleType:
    """The module ``name`` (absolute), imported on first use: the planners reach their numba kernel modules
    through this, so that ``import bcaco`` and ``bcaco planners`` load no numba. After the first call it
    costs a dict lookup: an import statement in a function runs the import machinery each time (about
    1 µs, twice in a small query's overhead). A module that another thread is still importing (it is in
    ``sys.modules`` from the start of its import) goes through :func:`importlib.import_module`, which waits
    for that import to finish: the ROS 2 node's warm-up thread imports the kernel modules while a request
    may already be planning."""
    module = sys.modules.get(name)
    if module is None or getattr(module.__spec__, "_initializing", False):
        module = importlib.import_module(name)
    return module


def search_module() -> types.ModuleType:
    """:mod:`bcaco.planners.search`, the searches' Python side with their numba kernels."""
    return kernel_module(_SEARCH_MODULE)


_SEARCH_MODULE = __package__ + ".search"


# --------------------------------------------------------------------------------------------------
# Planner protocol and registry
# --------------------------------------------------------------------------------------------------


#: The parameter base class under a name the :class:`Planner` body does not shadow (its ``Params``).
ParamsBase = Params


class Planner(ABC):
    """Base of every planner. Subclasses set the class attributes and implement :meth:`solve`.

    An instance holds its frozen :attr:`params` and nothing else: every run's state lives in the run
    (:meth:`solve` may be called from several threads at once on one instance, and ``bcaco.solve`` keeps one
    default instance per class).
    """

    #: Registry name, e.g. ``"bc-aco"``.
    name: ClassVar[str]
    #: The frozen parameter dataclass (defaults = SPEC §2).
    Params: ClassVar[type[Params]]
    #: One line for listings.
    summary: ClassVar[str] = ""
    #: True when results depend on the seed.
    stochastic: ClassVar[bool] = False
    #: ``"8-neighbour"``, ``"multi-step"`` or ``"any-angle"``: which graph its paths live on.
    moves: ClassVar[str] = "8-neighbour"
    #: True when it also plans with ``vertices="corners"`` (real points through the cells' corners).
    corners: ClassVar[bool] = False

    #: This planner's parameters (subclasses narrow the type to their own ``Params``).
    params: ParamsBase

    def __init__(self, params: ParamsBase | None = None, **kwargs: Any) -> None:
        if params is None:
            params = self.Params.from_mapping(kwargs)
        elif kwargs:
            params = dataclasses.replace(params, **kwargs)
        if not isinstance(params, self.Params):
            raise InputError(f"{self.name}: params must be {self.Params.__qualname__}")
        self.params = params

    @abstractmethod
    def solve(
        self,
        problem: Problem,
        rng: np.random.Generator,
        stop: Termination | None = None,
        run: RunInfo | None = None,
    ) -> PlanResult:
        """Plan on ``problem``; all randomness from ``rng``; ``stop`` is the run's termination condition
        (time limit, callback after each iteration, patience, interrupts; None: a fresh one without
        limits): look at it where the planner loops and build the answer from the best path so far
        when it says stop.

        Build the answer with :func:`~.result.make_result`, handing it ``run`` (what the caller knows:
        seed, memory estimate, pruning) unchanged and ``stop`` (its reason goes to ``stats["stopped"]``).
        """

    def estimate_memory(self, problem: Problem) -> int:
        """Upper bound of the bytes this run's data structures need (checked before solving)."""
        h, w = problem.map.shape
        return 16 * h * w

    def record_memory(self, problem: Problem, record: str | None) -> int:
        """Upper bound of the bytes a recording (``record=``) adds to :meth:`estimate_memory`: for the
        graph's nodes (:meth:`record_nodes`), the frames of :func:`bcaco.planners.record.record_memory` (at
        most two snapshot arrays); a search: its expansion order and node cells (24 bytes a cell), or in
        corner mode its expansion order and the nodes' points (28 bytes a node), and the path."""
        if record is None:
            return 0
        n = self.record_nodes(problem)
        if not self.stochastic:  # a search: the expansion order, node cells or points, and the path
            h, w = problem.map.shape
            nodes = 28 * n if problem.corners else 24 * h * w
            return nodes + record_memory("best", 1, n, 0)
        iterations = int(getattr(self.params, "iterations", 1))
        return record_memory(record, iterations, n, 2)

    def record_nodes(self, problem: Problem) -> int:
        """Most nodes of this planner's graph a recording holds: the start's component in centre mode; in
        corner mode the lattice points (with the padding column of the lattice searches' node ids, so a
        bound for every corner planner whose nodes are lattice points or corners) and the two end points."""
        if not problem.corners:
            return problem.component_size
        h, w = problem.map.shape
        return (h + 1) * (w + 2) + 2

    @classmethod
    def warmup(cls, costs: bool = False) -> None:
        """Compile (or load from numba's cache) the planner's kernels, so timings exclude JIT: those of
        cost-blind runs, or with ``costs`` those of runs with graded costs (another specialisation, only
        compiled when a run uses costs)."""
        return None

    @classmethod
    def warmup_corners(cls) -> None:
        """:meth:`warmup` for corner mode's kernels (planners with :attr:`corners`)."""
        return None

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.params})"


PLANNERS: dict[str, type[Planner]] = {}


def register(cls: type[Planner]) -> type[Planner]:
    """Class decorator: add a planner to the registry under ``cls.name``."""
    if not getattr(cls, "name", None):
        raise TypeError("a planner needs a name")
    if cls.name in PLANNERS:
        raise ValueError(f"planner {cls.name!r} registered twice")
    cls.Params._planner = cls.name
    PLANNERS[cls.name] = cls
    return cls


def get_planner(name: str | type[Planner]) -> type[Planner]:
    """The planner class registered as ``name`` (a Planner subclass is returned as is)."""
    if isinstance(name, type) and issubclass(name, Planner):
        return name
    try:
        return PLANNERS[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown planner {name!r}; valid planners: {', '.join(PLANNERS)}") from None
