"""Collision geometry: every segment and polyline test, move graphs, connected components, path lengths.

* :mod:`.segment` — the exact integer test between cell centres (one lattice traversal), path checks,
  the lattice points a path passes, pruning;
* :mod:`.polyline` — the conservative float test for segments between arbitrary points;
* :mod:`.graph`, :mod:`.candidates` — move graphs and candidate sets built on the segment test;
* :mod:`.paths` — :func:`path_length`;
* :mod:`.cost` — graded costs: the exact cost integral of a segment or path (:func:`segment_cost`,
  :func:`path_cost`) by the same traversal, and cost-aware pruning.
"""

from .cost import (
    cost_field,
    edge_costs,
    path_cost,
    path_cost_kernel,
    prune_path_cost,
    segment_cost,
    segment_cost_kernel,
)
from .graph import (
    DEFAULT_MEMORY_LIMIT,
    Graph,
    build_graph,
    components,
    radius_memory_estimate,
    visibility_memory_estimate,
)
from .paths import path_length
from .polyline import EPS, polyline_first_collision, polyline_free, segment_collides
from .segment import (
    RULES,
    STRICT,
    TOUCH,
    first_collision,
    lattice_points,
    path_free_kernel,
    path_is_free,
    prune_path,
    rule_code,
    segment_free,
    segment_free_kernel,
)

__all__ = [
    "DEFAULT_MEMORY_LIMIT",
    "EPS",
    "Graph",
    "RULES",
    "STRICT",
    "TOUCH",
    "build_graph",
    "components",
    "cost_field",
    "edge_costs",
    "first_collision",
    "lattice_points",
    "path_free_kernel",
    "path_cost",
    "path_cost_kernel",
    "path_is_free",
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
    "visibility_memory_estimate",
]
