"""Collision geometry: every segment and polyline test, move graphs, connected components, path lengths.

* :mod:`.segment` — the exact integer test between cell centres (one lattice traversal), path checks,
  the lattice points a path passes, pruning;
* :mod:`.polyline` — the conservative float test for segments between arbitrary points;
* :mod:`.graph`, :mod:`.candidates` — move graphs and candidate sets built on the segment test;
* :mod:`.paths` — :func:`path_length`;
* :mod:`.cost` — graded costs: the exact cost integral of a segment or path (:func:`segment_cost`,
  :func:`path_cost`) by the same traversal, and cost-aware pruning;
* :mod:`.base` — the collision rule codes, the default memory limit and the graph memory estimates.

Only :mod:`.base` and :mod:`.paths` are imported with the package: the other modules define numba
kernels, so they and their names (``bcaco.geometry.build_graph``, ``from bcaco.geometry import
segment_free``, ...) are imported on first use (PEP 562), and ``import bcaco`` does not load numba.
"""

from typing import TYPE_CHECKING

from .base import (
    DEFAULT_MEMORY_LIMIT,
    RULES,
    STRICT,
    TOUCH,
    radius_memory_estimate,
    rule_code,
    visibility_memory_estimate,
)
from .paths import path_length

if TYPE_CHECKING:  # the names of _LAZY, for type checkers
    from .cost import (
        cost_field,
        edge_costs,
        path_cost,
        path_cost_kernel,
        prune_path_cost,
        segment_cost,
        segment_cost_kernel,
    )
    from .graph import Graph, build_graph, components
    from .polyline import EPS, polyline_first_collision, polyline_free, segment_collides
    from .segment import (
        first_collision,
        lattice_points,
        path_free_kernel,
        path_is_free,
        prune_path,
        segment_free,
        segment_free_kernel,
    )
    from .validation import Violation, validate_points

#: Names of the kernel modules, imported on first use: name -> module.
_LAZY = {
    "cost_field": "cost",
    "edge_costs": "cost",
    "path_cost": "cost",
    "path_cost_kernel": "cost",
    "prune_path_cost": "cost",
    "segment_cost": "cost",
    "segment_cost_kernel": "cost",
    "Graph": "graph",
    "build_graph": "graph",
    "components": "graph",
    "EPS": "polyline",
    "polyline_first_collision": "polyline",
    "polyline_free": "polyline",
    "segment_collides": "polyline",
    "first_collision": "segment",
    "lattice_points": "segment",
    "path_free_kernel": "segment",
    "path_is_free": "segment",
    "prune_path": "segment",
    "segment_free": "segment",
    "segment_free_kernel": "segment",
    "Violation": "validation",
    "validate_points": "validation",
}
#: The submodules, also imported on first use (``bcaco.geometry.graph`` after ``import bcaco``).
_SUBMODULES = ("candidates", "cost", "graph", "polyline", "segment")


def __getattr__(name: str):
    """The names of :data:`_LAZY` and the submodules, imported when first used."""
    if name not in _LAZY and name not in _SUBMODULES:
        raise AttributeError(f"module 'bcaco.geometry' has no attribute {name!r}")
    import importlib  # here: the lazy attribute hook (the kernel modules load numba only when used)

    module = importlib.import_module(f".{_LAZY.get(name, name)}", __name__)
    value = module if name in _SUBMODULES else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY) | set(_SUBMODULES))


__all__ = [
    "DEFAULT_MEMORY_LIMIT",
    "EPS",
    "Graph",
    "RULES",
    "STRICT",
    "TOUCH",
    "Violation",
    "build_graph",
    "components",
    "cost_field",
    "edge_costs",
    "first_collision",
    "lattice_points",
    "path_free_kernel",
    "path_is_free",
    "path_cost",
    "path_cost_kernel",
    "path_length",
    "polyline_first_collision",
    "polyline_free",
    "prune_path",
    "prune_path_cost",
    "radius_memory_estimate",
    "rule_code",
    "segment_collides",
    "segment_cost",
    "segment_cost_kernel",
    "segment_free",
    "segment_free_kernel",
    "validate_points",
    "visibility_memory_estimate",
]
