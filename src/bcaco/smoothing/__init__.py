"""Trajectory smoothing (paper §IV, SPEC §3): the LQ-S B-spline, the global B-spline, trajectories.

:func:`smooth` turns a path (or a :class:`~bcaco.PlanResult`) into a :class:`Trajectory`; see
:mod:`.smoother` for the method, :mod:`.lqs` for eq. (14), :mod:`bcaco.geometry.polyline` for the float
segment test (re-exported here) and :mod:`.compare` for the Fig. 5 comparison (its figure:
:mod:`bcaco.viz.smoothing_figure`).
"""

from ..geometry.polyline import EPS, polyline_first_collision, polyline_free, segment_collides
from ..geometry.segment import lattice_points
from .smoother import (
    DEFAULT_X_SAFE,
    METHODS,
    check_x_safe,
    polyline_trajectory,
    smooth,
    trajectory_for,
    write_trajectory_csv,
)
from .trajectory import CSV_COLUMNS, CSV_WORLD_COLUMNS, Corner, Trajectory

__all__ = [
    "CSV_COLUMNS",
    "CSV_WORLD_COLUMNS",
    "DEFAULT_X_SAFE",
    "EPS",
    "METHODS",
    "Corner",
    "Trajectory",
    "check_x_safe",
    "lattice_points",
    "polyline_first_collision",
    "polyline_free",
    "polyline_trajectory",
    "segment_collides",
    "smooth",
    "trajectory_for",
    "write_trajectory_csv",
]
