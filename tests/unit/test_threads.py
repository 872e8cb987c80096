"""No thread oversubscription (issue 12, item 5): one thread by default on small machines, and the graph is
the same whatever the thread count."""

from __future__ import annotations

import subprocess
import sys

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


POOL_PROBE = """
import os
os.cpu_count = lambda: 2  # a 2-core machine, whatever this one has
import bcaco
g20 = bcaco.maps.literature("g20_classic")
for planner in ("bc-aco", "exact", "astar", "aco"):
    assert bcaco.plan(g20, (0, 0), (19, 19), planner=planner, seed=1, collision="touch")
from numba.np.ufunc import parallel
print(parallel._is_initialized)
"""


def test_planning_on_two_cores_starts_no_thread_pool():
    out = subprocess.run([sys.executable, "-c", POOL_PROBE], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False"]  # numba's workers were never launched
