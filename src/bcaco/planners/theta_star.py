"""``"theta-star"``: basic Theta*, any-angle paths between cell centres (in corner mode: through corners).

Nash, Daniel, Koenig & Felner, "Theta*: Any-Angle Path Planning on Grids", AAAI 2007 (and Daniel, Nash,
Koenig & Felner, JAIR 39, 2010).

Theta* is A* on the 8-neighbour grid with one change: when it expands ``u`` and offers a neighbour
``v`` a path, it first tries to skip ``u``: if ``parent(u)`` sees ``v`` (the straight segment between
their centres is free under the collision rule, checked exactly by
:func:`~bcaco.geometry.segment_free_kernel`), ``v`` gets ``g(parent(u)) + |parent(u) v|`` with parent
``parent(u)``; otherwise the ordinary edge ``u → v`` is used. Costs and the heuristic are Euclidean
distances. Closed nodes are not reopened (this is *basic* Theta*), so the result is not always the
shortest centre-to-centre path (``"exact"`` is): on the 32x32 MovingAI maps it is about 1% longer on
average (up to ~12% on short maze queries), where 8-neighbour A* is about 5% longer. Theta* has
no formal guarantee of being shorter than the 8-neighbour optimum, but on every MovingAI query we ship
(about 10 000) it is never longer than ``"astar"``'s path.

Vertices are cell centres (the original places them at cell corners). The path is the chain of parents:
its cells are the turning points, joined by free straight segments. Only the relaxation differs from
:class:`~bcaco.planners.astar.AStar`, so this class is that one with ``any_angle = True``; both run the
kernel :func:`._search.best_first` (compiled for each: :func:`._grid.theta_batch`), and both take
``landmarks``
(:mod:`.landmarks`: ALT bounds for repeated queries; Theta*'s use them scaled by cos 22.5°).

**Corner mode** (``vertices="corners"``): the same relaxation on A*'s lattice graph (:mod:`._lattice`), with
vertices at the cells' corners as in the original: the shortcut from ``parent(u)`` is checked exactly under
the problem's rule (:func:`~bcaco.geometry.corners.segment_check`), and under ``gppc`` it keeps the free
quadrant ``parent(u)`` was entered from when that is a double corner. On the MovingAI any-angle
benchmarks its paths are within a few tenths of a percent of the any-angle optimum on average
(``benchmarks/corner_searches.py``).

With graded costs a shortcut is tested and integrated in one traversal
(:func:`~bcaco.geometry.cost.segment_free_cost_kernel`), left as soon as it cannot beat the edge or the
neighbour's cost, and not tried at all when a cheap lower bound (its length, raised by its pieces in its
two end cells) already loses, or when it is the neighbour's current path.
"""

from __future__ import annotations

from dataclasses import dataclass

from .astar import AStar
from .base import register


@register
class ThetaStar(AStar):
    """Basic Theta* (Nash et al. 2007): A* with line-of-sight shortcuts to the parent's parent."""

    name = "theta-star"
    summary = "basic Theta* (Nash et al. 2007): any-angle A* with parent line-of-sight shortcuts"
    moves = "any-angle"
    stochastic = False
    corners = True
    any_angle = True

    @dataclass(frozen=True)
    class Params(AStar.Params):
        """Theta* takes A*'s one parameter, ``landmarks`` (:mod:`.landmarks`)."""
