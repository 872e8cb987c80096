"""Move graphs equal brute-force references on small random maps."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from bcaco.geometry import build_graph, components
from tests.helpers import free_cells, grids, reference_edges

RULES = ("strict", "touch")
rules = st.sampled_from(RULES)


def graph_edges(g) -> set[tuple[tuple[int, int], tuple[int, int]]]:
    return {(g.cell(i), g.cell(int(j))) for i in range(g.n) for j in g.neighbours(i)}


def chebyshev(a, b) -> int:
    return max(abs(a[0] - b[0]), abs(a[1] - b[1]))


@given(grids(1, 7, 0.5), rules)
def test_visibility_graph_equals_reference(occ, rule):
    g = build_graph(occ, rule)
    assert [g.cell(i) for i in range(g.n)] == free_cells(occ)
    assert graph_edges(g) == reference_edges(occ, rule)


@given(grids(1, 9, 0.5), rules, st.data())
def test_radius_graph_is_visibility_within_radius(occ, rule, data):
    radius = data.draw(st.integers(1, max(occ.shape) + 1), label="radius")
    vis = graph_edges(build_graph(occ, rule))
    g = build_graph(occ, rule, radius=radius)
    assert graph_edges(g) == {(a, b) for a, b in vis if chebyshev(a, b) <= radius}
    for i in range(g.n):
        assert np.all(np.diff(g.neighbours(i)) > 0)


@given(grids(1, 9, 0.5), rules, st.data())
def test_seeded_graph_is_the_seed_component(occ, rule, data):
    free = free_cells(occ)
    if not free:
        return
    seed = data.draw(st.sampled_from(free), label="seed")
    radius = data.draw(st.one_of(st.none(), st.integers(1, 4)), label="radius")
    labels = components(occ, rule)
    g = build_graph(occ, rule, radius=radius, seed_cell=seed)
    nodes = [g.cell(i) for i in range(g.n)]
    assert nodes == [c for c in free if labels[c] == labels[seed]]
    full = graph_edges(build_graph(occ, rule, radius=radius))
    keep = set(nodes)
    assert graph_edges(g) == {(a, b) for a, b in full if a in keep and b in keep}


@given(grids(1, 9, 0.5), rules)
def test_components_are_those_of_the_move_graphs(occ, rule):
    """Labels partition the free cells exactly like the 8-neighbour graph's components, and no visible
    pair crosses two components (the claim in ``components``' docstring)."""
    labels = components(occ, rule)
    assert np.array_equal(labels == 0, occ)
    g = build_graph(occ, rule, radius=1)
    if g.n == 0:
        return
    adj = csr_matrix((np.ones(g.n_edges), g.indices, g.indptr), shape=(g.n, g.n))
    _, comp = connected_components(adj, directed=False)
    lab = np.array([labels[g.cell(i)] for i in range(g.n)])
    # same partition: comp[i] == comp[j] iff lab[i] == lab[j]
    assert np.array_equal(comp[:, None] == comp[None, :], lab[:, None] == lab[None, :])
    vis = build_graph(occ, rule)
    for i in range(vis.n):
        for j in vis.neighbours(i):
            assert labels[vis.cell(i)] == labels[vis.cell(int(j))]
