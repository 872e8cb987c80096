"""Figures of a path: the length of a path of cells, and of a polyline of real points."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def path_length(path: Sequence[tuple[int, int]] | np.ndarray) -> float:
    """Sum of Euclidean distances between consecutive cell centres.

    Summed in path order with ``sqrt(dr² + dc²)`` per segment — exactly as the numba kernels accumulate
    a walk's length — so a planner's recorded best length and its path's length are the same float.

    >>> path_length([(0, 0), (3, 4), (3, 5)])
    6.0
    """
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) < 2:
        return 0.0
    d = np.diff(p, axis=0)
    return float(np.add.accumulate(np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]))[-1])


def polyline_length(points: Sequence[tuple[float, float]] | np.ndarray) -> float:
    """Sum of Euclidean distances between consecutive points ``(x, y)``, in path order (as the corner-mode
    kernels accumulate it).

    >>> polyline_length([(0.0, 0.0), (3.0, 4.0), (3.0, 5.5)])
    6.5
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) < 2:
        return 0.0
    d = np.diff(p, axis=0)
    return float(np.add.accumulate(np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]))[-1])
