"""bcaco: robot path planning on grid maps with bi-directional collaborative ant colony optimisation.

Quick start::

    import bcaco
    grid = bcaco.maps.literature("g20_classic")
    result = bcaco.plan(grid, (0, 0), (19, 19), planner="bc-aco", seed=1, collision="touch")
    print(result.length, result.path)

See :func:`plan`, :func:`load_map` and the registry :data:`PLANNERS`.

Smoothing (:func:`smooth`, :class:`Trajectory`) is imported on first use, so ``import bcaco`` loads only
what planning needs.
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
from .viz import display as _display

_display.install()  # notebook display of GridMap, PlanResult (and Trajectory): _repr_png_, _repr_html_

__version__ = "0.1.0"

_LAZY = {"Trajectory": "smoothing", "smooth": "smoothing", "smoothing": None}


def __getattr__(name: str):
    """``bcaco.smooth``, ``bcaco.Trajectory`` and ``bcaco.smoothing``, imported when first used."""
    if name not in _LAZY:
        raise AttributeError(f"module 'bcaco' has no attribute {name!r}")
    import importlib  # here: the lazy attribute hook, so that `import bcaco` does not load scipy.interpolate

    module = importlib.import_module(".smoothing", __name__)
    _display.install()  # now Trajectory exists: give it its notebook display too
    value = module if _LAZY[name] is None else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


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
