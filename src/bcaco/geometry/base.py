"""What the rest of bcaco needs from geometry without numba: the collision rule codes, the default memory
limit and the graph memory estimates.

The map readers, the planner contract (:mod:`bcaco.planners.base`) and the command line import these at
import time; the kernel modules (:mod:`.segment`, :mod:`.graph`, ...) load numba, so they are imported
only where a kernel runs (``import bcaco`` and ``bcaco planners`` load none of them).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

STRICT = 1
TOUCH = 0
GPPC = 2
RULES = {"strict": STRICT, "touch": TOUCH, "gppc": GPPC}
#: The node sets (``vertices=``): cell centres, or the lattice points at the cells' corners (SPEC §1).
VERTICES = ("centres", "corners")
#: The rules each node set takes: ``strict`` is no corner-mode rule (every corner of an obstacle touches
#: it), ``gppc`` no centre-mode one (it is the GPPC any-angle convention, between real points).
VERTEX_RULES = {"centres": ("strict", "touch"), "corners": ("touch", "gppc")}
#: Each node set's rule when none is given: ``strict`` between centres, the GPPC rule between real points.
DEFAULT_RULES = {"centres": "strict", "corners": "gppc"}

#: Default memory limit for any one planner's data structures (overridable per call).
DEFAULT_MEMORY_LIMIT = 2 * 2**30


def rule_code(collision: str) -> int:
    """``"strict"`` → 1, ``"touch"`` → 0, ``"gppc"`` → 2; anything else is an :class:`InputError`."""
    try:
        return RULES[collision]
    except (KeyError, TypeError):
        raise InputError(f"unknown collision rule {collision!r}; valid: strict, touch, gppc") from None


def default_rule(vertices: str, collision: str | None) -> str:
    """``collision``, or the node set's default rule (:data:`DEFAULT_RULES`) where it is None."""
    if collision is not None:
        return collision
    if vertices not in VERTICES:
        raise InputError(f"vertices must be centres or corners, got {vertices!r}")
    return DEFAULT_RULES[vertices]


def check_vertices(vertices: str, collision: str) -> str:
    """``vertices`` checked, with the collision rule it is used with (:data:`VERTEX_RULES`)."""
    if vertices not in VERTICES:
        raise InputError(f"vertices must be centres or corners, got {vertices!r}")
    rule_code(collision)
    if collision not in VERTEX_RULES[vertices]:
        if vertices == "corners":
            raise InputError(
                "collision=strict does not apply to vertices=corners: every corner of an obstacle touches "
                "it (use touch or gppc)"
            )
        raise InputError(
            "collision=gppc applies to vertices=corners only (the GPPC any-angle rule between real points); "
            "with cell centres use strict or touch"
        )
    return vertices


def visibility_memory_estimate(n_nodes: int) -> int:
    """Upper bound (bytes) of building the dense visibility graph over ``n_nodes`` nodes.

    The symmetric visibility matrix (1 byte a pair) plus the CSR indices (4 bytes a directed edge, at most
    ``n(n-1)`` edges) plus per-node arrays.
    """
    n = int(n_nodes)
    return n * n + 4 * n * max(n - 1, 0) + 32 * n


def radius_memory_estimate(n_nodes: int, radius: int) -> int:
    """Upper bound (bytes) of a Chebyshev-radius graph over ``n_nodes`` nodes."""
    per_node = (2 * int(radius) + 1) ** 2 - 1
    return 4 * int(n_nodes) * per_node + 32 * int(n_nodes)


def cost_field(cost: np.ndarray, weight: float) -> np.ndarray:
    """The multiplier ``1 + weight·cost`` as a read-only C-ordered float64 array (what the kernels take;
    re-exported by :mod:`.cost`)."""
    field = np.ascontiguousarray(1.0 + float(weight) * np.asarray(cost, dtype=np.float64))
    field.setflags(write=False)
    return field
