"""Collision geometry: the exact segment test, move graphs and connected components."""

from .graph import (
    DEFAULT_MEMORY_LIMIT,
    Graph,
    build_graph,
    components,
    radius_memory_estimate,
    visibility_memory_estimate,
)
from .segment import (
    RULES,
    STRICT,
    TOUCH,
    first_collision,
    path_free_kernel,
    path_is_free,
    prune_path,
    rule_code,
    segment_free,
    segment_free_kernel,
)

__all__ = [
    "DEFAULT_MEMORY_LIMIT",
    "Graph",
    "RULES",
    "STRICT",
    "TOUCH",
    "build_graph",
    "components",
    "first_collision",
    "path_free_kernel",
    "path_is_free",
    "prune_path",
    "radius_memory_estimate",
    "rule_code",
    "segment_free",
    "segment_free_kernel",
    "visibility_memory_estimate",
]
