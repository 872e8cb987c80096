"""No thread oversubscription (issue 12, item 5): one thread by default on small machines, and the graph is
the same whatever the thread count."""

from __future__ import annotations

import numpy as np
import pytest

from bcaco.errors import InputError
from bcaco.geometry import build_graph
from bcaco.geometry import graph as graph_mod


def test_default_is_one_thread_on_two_cores(monkeypatch):
    monkeypatch.setattr(graph_mod.os, "cpu_count", lambda: 2)
    assert graph_mod.default_threads() == 1
    monkeypatch.setattr(graph_mod.os, "cpu_count", lambda: 16)
    assert graph_mod.default_threads() == graph_mod.numba.get_num_threads()


@pytest.mark.parametrize("collision", ["strict", "touch"])
def test_visibility_graph_is_the_same_on_one_or_more_threads(collision):
    occ = np.random.default_rng(3).random((14, 17)) < 0.3
    seed = tuple(int(v) for v in np.argwhere(~occ)[0])
    one = build_graph(occ, collision, seed_cell=seed, threads=1)
    two = build_graph(occ, collision, seed_cell=seed, threads=2)
    assert np.array_equal(one.indptr, two.indptr) and np.array_equal(one.indices, two.indices)
    with pytest.raises(InputError, match="threads must be"):
        build_graph(occ, collision, seed_cell=seed, threads=0)
