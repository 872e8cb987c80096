"""Maps and queries for the benchmark scripts: where the shared data is, scenario selection, random maps."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import bcaco

#: ``<project root>/../shared/data`` (the project root holds ``benchmarks/``).
DATA = Path(__file__).resolve().parent.parent.parent / "shared" / "data"


def movingai_map(name: str) -> tuple[Path, Path] | None:
    """``(map, even-1 scen)`` paths of a MovingAI MAPF map, or None when the data is absent."""
    folder = DATA / "movingai" / "mapf" / name
    m, s = folder / f"{name}.map", folder / f"{name}-even-1.scen"
    return (m, s) if m.exists() and s.exists() else None


def spread_queries(queries: list, n: int) -> list:
    """``n`` queries spread evenly over the list sorted by optimal length, the longest always included.

    Deterministic: ties keep file order. With an ``even`` scen (10 queries per length bucket) this takes
    queries from every part of the length range, the longest bucket included.
    """
    order = sorted(range(len(queries)), key=lambda i: (queries[i].optimal_length, i))
    if n >= len(order):
        return [queries[i] for i in order]
    picks = np.unique(np.round(np.linspace(0, len(order) - 1, n)).astype(int))
    return [queries[order[i]] for i in picks]


def random_grid(side: int, density: float, seed: int, collision: str = "touch") -> bcaco.GridMap:
    """A seeded ``side × side`` map of obstacle density ``density`` whose corners are free and connected.

    Uses :func:`bcaco.maps.synthetic.random_map` where it exists; otherwise draws the same kind of map here
    (each cell an obstacle with probability ``density``; redraw until the corners are connected).
    """
    try:
        from bcaco.maps.synthetic import random_map
    except ImportError:
        random_map = None
    if random_map is not None:
        return random_map(side, density, seed, collision=collision)
    from bcaco.geometry import components

    rng = np.random.default_rng(seed)
    for _ in range(100):
        occ = rng.random((side, side)) < density
        occ[0, 0] = occ[-1, -1] = False
        labels = components(occ, collision)
        if labels[0, 0] == labels[-1, -1]:
            return bcaco.GridMap(occ, name=f"random-{side}-{density:g}-s{seed}")
    raise RuntimeError(f"no connected random map at side {side}, density {density}")
