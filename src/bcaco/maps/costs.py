"""Cell costs for graded planning: Nav2-style inflation, and how cost arrays combine.

A :class:`~bcaco.maps.grid.GridMap` may carry ``cost``, a float ``(H, W)`` array in ``[0, 1]``; a planner
given ``cost_weight=w`` minimises ``∫ (1 + w·cost) ds`` (:mod:`bcaco.geometry.cost`). Two sources:

* :func:`inflation_costs` — Nav2's inflation layer (``nav2_costmap_2d::InflationLayer``): with ``d`` the
  distance in metres between a cell's centre and the centre of the nearest obstacle cell,
  ``cost = 1`` on obstacles and where ``d ≤ inscribed_radius``,
  ``exp(−cost_scaling_factor · (d − inscribed_radius))`` where ``inscribed_radius < d ≤ inflation_radius``,
  and 0 beyond. Nav2 writes the same shape on its 0–254 scale: 254 lethal, 253 inscribed, and
  ``252 · exp(−f·(d − r))`` (rounded down) around them, so bcaco's cost is Nav2's ``cost / 252`` outside
  the inscribed radius and 1 at 253 and 254. Defaults of Nav2: ``inflation_radius`` 0.55 m,
  ``cost_scaling_factor`` 10 (1/m).
* :func:`bcaco.maps.occupancy.value_costs` — the values of a ROS ``OccupancyGrid`` (a map_server map in
  ``scale`` mode, or a Nav2 costmap, which publishes 0 free, 1–98 inflation, 99 inscribed, 100 lethal): a
  free cell with value ``v`` in 1..99 costs ``v / 100`` (``--costs`` on the command line); the lethal cells
  stay obstacles.

:func:`combine_costs` takes the cell-wise maximum of several, as Nav2's layered costmap does.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from .grid import GridMap

#: Nav2's inflation layer defaults: inflation radius (m) and cost scaling factor (1/m).
NAV2_INFLATION_RADIUS = 0.55
NAV2_COST_SCALING_FACTOR = 10.0
#: The cost weight bcaco's command line and benchmark suites use when a map has costs and no weight is
#: given (Nav2's Theta* and Smac planners weigh costs by 2; 3 keeps paths clearly off inflated walls).
DEFAULT_COST_WEIGHT = 3.0


def _non_negative(value, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a number >= 0, got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(v) or v < 0:
        raise InputError(f"{what} must be a finite number >= 0, got {value!r}")
    return v


def obstacle_distance_m(grid: GridMap) -> np.ndarray:
    """Per cell, the distance in metres from its centre to the centre of the nearest obstacle cell (0 on
    obstacles, ``inf`` everywhere on a map without obstacles); the map's resolution is required."""
    if grid.resolution is None:
        raise InputError(
            f"map {grid.name or '<array>'} has no resolution: inflation radii are in metres "
            "(give the map a resolution, e.g. resolution=)"
        )
    occ = grid.occupancy
    if not occ.any():
        return np.full(occ.shape, math.inf)
    # here: scipy.ndimage costs cold start and only inflation costs need it
    from scipy.ndimage import distance_transform_edt

    return np.asarray(distance_transform_edt(~occ, sampling=grid.resolution), dtype=np.float64)


def inflation_costs(
    grid: GridMap,
    inscribed_radius: float = 0.0,
    inflation_radius: float = NAV2_INFLATION_RADIUS,
    cost_scaling_factor: float = NAV2_COST_SCALING_FACTOR,
) -> np.ndarray:
    """Nav2's inflation as costs in ``[0, 1]`` (see the module docstring): 1 on obstacles and within
    ``inscribed_radius`` of one, ``exp(−cost_scaling_factor · (d − inscribed_radius))`` up to
    ``inflation_radius``, 0 beyond; radii in metres (the map's resolution is required), ``d`` centre to
    centre, computed with :func:`scipy.ndimage.distance_transform_edt`.

    >>> g = GridMap([[0, 0, 0, 1]], resolution=0.1)
    >>> inflation_costs(g, 0.0, 0.25, 10.0).round(4).tolist()
    [[0.0, 0.1353, 0.3679, 1.0]]
    """
    r_in = _non_negative(inscribed_radius, "inscribed_radius")
    r_out = _non_negative(inflation_radius, "inflation_radius")
    f = _non_negative(cost_scaling_factor, "cost_scaling_factor")
    d = obstacle_distance_m(grid)
    out = np.zeros(grid.shape, dtype=np.float64)
    ring = (d > r_in) & (d <= r_out)
    out[ring] = np.exp(-f * (d[ring] - r_in))
    out[d <= r_in] = 1.0
    out[grid.occupancy] = 1.0
    return out


def combine_costs(*costs: np.ndarray | None) -> np.ndarray | None:
    """The cell-wise maximum of the given cost arrays (as Nav2's layered costmap combines its layers);
    None when none is given."""
    given = [np.asarray(c, dtype=np.float64) for c in costs if c is not None]
    if not given:
        return None
    out = given[0].copy()
    for c in given[1:]:
        np.maximum(out, c, out=out)
    return out
