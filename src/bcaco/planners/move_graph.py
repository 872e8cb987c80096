"""The graph a colony of the ACO family walks, as data: :class:`MoveGraph` (CSR adjacency over nodes that are
points, in either node set) and :func:`centre_graph`, centre mode's from :func:`bcaco.geometry.build_graph`
(corner mode's is :func:`.corner_lattice.lattice_graph`). No numba here: the planners' modules name it at
import."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..maps.grid import Cell
from .problem import Problem

if TYPE_CHECKING:
    from ..geometry.graph import Graph


@dataclass(frozen=True, eq=False)
class MoveGraph:
    """The graph a colony walks, as data (the same colony code serves both node sets): CSR adjacency over
    nodes that are points ``(x[i], y[i])`` in grid units, the start node ``src`` and the goal node ``dst``
    (-1: the start does not reach the goal). In centre mode each node also keeps its cell
    (``rows[i], cols[i]``; its point is the cell's centre): the answer is then the cells, graded costs and
    recordings read them. In corner mode (``rows`` None) the answer is the polyline of the points."""

    indptr: np.ndarray  # int64[n + 1]
    indices: np.ndarray  # int32[edges], target node of each edge, each row in increasing order
    x: np.ndarray  # float64[n]
    y: np.ndarray  # float64[n]
    src: int
    dst: int
    #: What the edges are, e.g. ``"8-neighbour"`` or ``"corner radius-3 lattice"``.
    kind: str
    rows: np.ndarray | None = None
    cols: np.ndarray | None = None

    @property
    def n(self) -> int:
        return int(self.x.shape[0])

    @property
    def n_edges(self) -> int:
        """Number of directed edges (each undirected pair counts twice)."""
        return int(self.indices.shape[0])

    def path(self, nodes: np.ndarray) -> list[Cell] | np.ndarray:
        """A walk as the answer :func:`~.result.make_result` takes: its cells, or its ``(N, 2)`` points."""
        if self.rows is not None and self.cols is not None:
            return list(zip(self.rows[nodes].tolist(), self.cols[nodes].tolist(), strict=True))
        return np.column_stack([self.x[nodes], self.y[nodes]])


def centre_graph(graph: Graph, problem: Problem) -> MoveGraph:
    """Centre mode's :class:`MoveGraph`: the cells of ``graph`` (:func:`bcaco.geometry.build_graph`, its
    node order kept) at their centres, from the start's cell to the goal's."""
    x = graph.cols.astype(np.float64) + 0.5
    y = graph.rows.astype(np.float64) + 0.5
    return MoveGraph(
        graph.indptr, graph.indices, x, y, graph.node(problem.start), graph.node(problem.goal), graph.kind,
        graph.rows, graph.cols,
    )  # fmt: skip
