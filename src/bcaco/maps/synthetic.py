"""Generated maps: the U-shaped trap of the paper's Fig. 2 and seeded random maps.

Both return an ordinary immutable :class:`~bcaco.maps.grid.GridMap`; they are pure functions of their
arguments (the random map uses its own ``numpy.random.Generator``, never the global RNG), so a benchmark
that names ``u_trap()`` or ``random_map(64, 0.2, 7)`` gets the same grid on every machine.

>>> from bcaco.maps.synthetic import u_trap, random_map
>>> g = u_trap()
>>> g.shape, g.is_free(U_TRAP_START), g.is_free(U_TRAP_GOAL)
((20, 20), True, True)
>>> random_map(16, 0.2, seed=3) == random_map(16, 0.2, seed=3)
True
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .grid import Cell, GridMap

#: Start and goal of :func:`u_trap` with its default size (left and right of the cup, on its axis).
U_TRAP_START: Cell = (10, 1)
U_TRAP_GOAL: Cell = (10, 18)

#: Attempts :func:`random_map` makes to draw a map whose corners are connected.
RANDOM_MAP_ATTEMPTS = 100


def u_trap(side: int = 20) -> GridMap:
    """A ``side × side`` map with a U-shaped obstacle (a cup) between start and goal, as in Fig. 2.

    The cup opens towards the start (left) and its bottom is a wall across the straight line to the goal
    (right), so an ant that greedily follows the distance to the goal walks into the cup and has to
    back out: the situation the paper's bi-directional search is designed for. A few short walls around
    the cup make the detour non-trivial. Start and goal are ``(side // 2, 1)`` and
    ``(side // 2, side - 2)`` (:data:`U_TRAP_START`, :data:`U_TRAP_GOAL` for ``side=20``).
    """
    if int(side) != side or side < 12:
        raise InputError(f"u_trap: side must be an integer >= 12, got {side!r}")
    n = int(side)
    occ = np.zeros((n, n), dtype=bool)
    mid = n // 2
    top, bottom = mid - round(0.3 * n), mid + round(0.3 * n)  # rows of the two arms
    left, back = round(0.3 * n), round(0.7 * n)  # columns: open end and the cup's bottom
    occ[top, left : back + 1] = True  # upper arm
    occ[bottom, left : back + 1] = True  # lower arm
    occ[top : bottom + 1, back] = True  # the cup's bottom, across the line start -> goal
    # short walls outside the cup so that the way round is not a straight run along an arm
    occ[1 : top - 1, back + 3] = True
    occ[bottom + 2 : n - 1, back + 3] = True
    occ[top - 2, 2 : left - 1] = True
    occ[bottom + 2, 2 : left - 1] = True
    grid = GridMap(occ, name=f"u_trap{'' if n == 20 else f'_{n}'}")
    start, goal = (mid, 1), (mid, n - 2)
    assert grid.is_free(start) and grid.is_free(goal)
    return grid


def u_trap_endpoints(side: int = 20) -> tuple[Cell, Cell]:
    """(start, goal) of :func:`u_trap` for this ``side``."""
    n = int(side)
    return (n // 2, 1), (n // 2, n - 2)


def random_map(
    side: int,
    density: float,
    seed: int,
    *,
    collision: str = "strict",
    height: int | None = None,
) -> GridMap:
    """A seeded random map: each cell an obstacle with probability ``density``; corners connected.

    The map is ``side`` columns by ``height`` rows (default square). The top-left cell ``(0, 0)`` and the
    bottom-right cell ``(H-1, W-1)`` are always free, and they are in the same connected component under
    ``collision``: a draw whose corners are cut off from each other is discarded and the next one drawn
    from the same seed's stream (up to :data:`RANDOM_MAP_ATTEMPTS` draws; a density too high for that
    raises :class:`~bcaco.errors.InputError`). Free cells cut off from that component are kept (they are
    free space, just unreachable). The result depends only on the arguments.
    """
    if int(side) != side or side < 2:
        raise InputError(f"random_map: side must be an integer >= 2, got {side!r}")
    h = int(side) if height is None else int(height)
    w = int(side)
    if h < 1 or (h == 1 and w == 1):
        raise InputError(
            f"random_map: height must be >= 1 (and the map larger than one cell), got {height!r}"
        )
    if not (0.0 <= float(density) < 1.0):
        raise InputError(f"random_map: density must be in [0, 1), got {density!r}")
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise InputError(f"random_map: seed must be a non-negative integer, got {seed!r}")
    from ..geometry.graph import components  # here: a numba kernel module (maps import without numba)

    rng = np.random.default_rng(int(seed))
    name = f"random-{w}x{h}-{float(density):g}-s{int(seed)}" if h != w else f"random-{w}-{density:g}-s{seed}"
    for _ in range(RANDOM_MAP_ATTEMPTS):
        occ = rng.random((h, w)) < float(density)
        occ[0, 0] = occ[h - 1, w - 1] = False
        labels = components(occ, collision)
        if labels[0, 0] == labels[h - 1, w - 1]:
            return GridMap(occ, name=name)
    raise InputError(
        f"random_map: no map with connected corners in {RANDOM_MAP_ATTEMPTS} draws at density {density:g} "
        f"(side {side}, seed {seed}); use a lower density"
    )
