"""bcaco: robot path planning on grid maps with bi-directional collaborative ant colony optimisation.

Quick start::

    import bcaco
    grid = bcaco.maps.literature("g20_classic")
    result = bcaco.plan(grid, (0, 0), (19, 19), planner="bc-aco", seed=1, collision="touch")
    print(result.length, result.path)

See :func:`plan`, :func:`load_map` and the registry :data:`PLANNERS`.

Smoothing (:func:`smooth`, :class:`Trajectory`), the geometry functions (:func:`build_graph`,
:func:`segment_free`, :func:`path_is_free`) and the subpackages ``bcaco.viz``, ``bcaco.bench``,
``bcaco.ros`` and ``bcaco.cli`` are imported on first use (PEP 562), so ``import bcaco`` loads only what
planning needs — not numba: each planner's kernels load when it first runs — and
``bcaco.viz.scene_plot.plot_scene`` works after it all the same.
"""

import sys
from typing import TYPE_CHECKING

from . import (
    _jit_cache,  # noqa: F401  (first: numba's cache folder, set when numba is first imported)
    maps,
    planners,
)
from ._version import __version__
from .api import make_problem, plan, solve
from .errors import InputError, Interrupted, MemoryLimitError
from .geometry.points import Point
from .maps import GridMap, load_map
from .planners import PLANNERS, IterationInfo, Planner, PlanResult, Problem, Status, get_planner
from .planners.termination import StopFlag

if TYPE_CHECKING:  # the geometry names of _LAZY, for type checkers
    from .geometry import build_graph, path_is_free, segment_free, validate_points


def _display_method(what: str, kind: str):
    """``_repr_png_`` / ``_repr_html_`` that import :mod:`bcaco.viz.display` when a notebook first asks
    (``import bcaco`` stays free of the figure modules); ``what`` is grid, result or trajectory."""

    def method(self):
        from .viz import display  # here: figures only when a notebook shows an object (cold start)

        return getattr(display, f"{what}_{kind}")(self)

    method.__name__ = f"_repr_{kind}_"
    return method


def _install_display(cls: type, what: str) -> None:
    cls._repr_png_ = _display_method(what, "png")  # type: ignore[attr-defined]
    cls._repr_html_ = _display_method(what, "html")  # type: ignore[attr-defined]


def _register_trajectory_display() -> None:
    """Inside IPython, the trajectory's display registered by class name, so that a ``Trajectory`` shows
    itself however :mod:`bcaco.smoothing` gets imported (it may not import viz, nor bcaco it eagerly)."""
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None and hasattr(ipython, "get_ipython") else None
    if shell is None:
        return
    formatters = shell.display_formatter.formatters
    for mime, kind in (("image/png", "png"), ("text/html", "html")):
        method = _display_method("trajectory", kind)
        formatters[mime].for_type_by_name("bcaco.smoothing.trajectory", "Trajectory", method)


_install_display(GridMap, "grid")
_install_display(PlanResult, "result")
_register_trajectory_display()


#: Attributes imported on first use: name -> (module, attribute or None for the module itself).
_LAZY = {
    "build_graph": ("geometry", "build_graph"),
    "path_is_free": ("geometry", "path_is_free"),
    "segment_free": ("geometry", "segment_free"),
    "validate_points": ("geometry", "validate_points"),
    "Trajectory": ("smoothing", "Trajectory"),
    "smooth": ("smoothing", "smooth"),
    "smoothing": ("smoothing", None),
    "viz": ("viz", None),
    "bench": ("bench", None),
    "ros": ("ros", None),
    "cli": ("cli", None),
    "results": ("results", None),
}


def __getattr__(name: str):
    """The names of :data:`_LAZY` (``bcaco.smooth``, ``bcaco.viz``, ...), imported when first used."""
    if name not in _LAZY:
        raise AttributeError(f"module 'bcaco' has no attribute {name!r}")
    import importlib  # here: the lazy attribute hook, so that `import bcaco` does not load scipy.interpolate

    module_name, attr = _LAZY[name]
    module = importlib.import_module(f".{module_name}", __name__)
    value = module if attr is None else getattr(module, attr)
    if module_name == "smoothing":  # now Trajectory exists: give it its notebook display too
        _install_display(module.Trajectory, "trajectory")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "PLANNERS",
    "__version__",
    "GridMap",
    "InputError",
    "Interrupted",
    "IterationInfo",
    "MemoryLimitError",
    "PlanResult",
    "Point",
    "Planner",
    "Problem",
    "Status",
    "StopFlag",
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
    "validate_points",
]
