"""TDI-MSACO's terminal distance index with its successor pointers (``planners/tdi_core.py``), its answer
read from the pointers, its readings as parameters (weight, update, tabu) in both node sets."""

from __future__ import annotations

import math

import numpy as np
import pytest

import bcaco
from bcaco import InputError
from bcaco.bench.suites import Config
from bcaco.cli import main
from bcaco.geometry import path_is_free
from bcaco.geometry.points import Point
from bcaco.planners.aco_core import BestSoFar, goal_heuristic
from bcaco.planners.move_graph import MoveGraph
from bcaco.planners.tdi_core import SUM, TDIRule, TDIRun, TDIState, lower_along, pointer_path
from bcaco.planners.tdi_msaco import TDIMSACO, TDIMSACOParams
from bcaco.planners.termination import Termination
from tests.unit.test_corner_searches import assert_valid

G20 = bcaco.maps.literature("g20_classic")
SMALL = {"iterations": 12, "ants": 15}
READINGS = [
    {"weight": w, "update": u, "tabu": t}
    for w in ("sum", "product")
    for u in ("iteration", "ant")
    for t in (False, True)
]


def csr(n: int, edges: dict[tuple[int, int], float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSR rows (sorted) of the undirected weighted ``edges``: (indptr, indices, lengths)."""
    rows: list[list[tuple[int, float]]] = [[] for _ in range(n)]
    for (a, b), d in edges.items():
        rows[a].append((b, d))
        rows[b].append((a, d))
    indptr = np.zeros(n + 1, dtype=np.int64)
    indices, lengths = [], []
    for i, row in enumerate(rows):
        row.sort()
        indices += [j for j, _ in row]
        lengths += [d for _, d in row]
        indptr[i + 1] = len(indices)
    return indptr, np.array(indices, dtype=np.int32), np.array(lengths)


def edge_of(indptr, indices, a: int, b: int) -> int:
    row = indices[indptr[a] : indptr[a + 1]].tolist()
    return int(indptr[a] + row.index(b))


def test_the_recurrence_and_the_pointers_on_two_walks_sharing_a_node():
    """S = 0, E = 4. Walk A 0-1-2-3-4 (length 4), then walk B 0-5-2-4 (5.5), which shares node 2 and
    reaches E from it by a shorter tail (1.5 instead of 2)."""
    n, init = 6, 100.0
    indptr, indices, edist = csr(
        n, {(0, 1): 1.0, (1, 2): 1.0, (2, 3): 1.0, (3, 4): 1.0, (2, 4): 1.5, (0, 5): 3.0, (5, 2): 1.0}
    )
    tdi = np.full(n, init)
    tdi[4] = 0.0
    state = TDIState(
        tdi,
        np.ones(n),
        np.full(n, -1, dtype=np.int64),
        np.zeros(n, dtype=np.int64),
        np.empty(0),
        np.zeros(1, dtype=np.int64),
    )

    def walk(*nodes):
        row = np.array(
            [edge_of(indptr, indices, a, b) for a, b in zip(nodes[:-1], nodes[1:], strict=True)],
            dtype=np.int64,
        )
        lower_along(nodes[0], row, len(row), indices, edist, state, True, 1.0, 1, 7.0)

    def succ():
        return {p: int(indices[e]) for p, e in enumerate(state.succ) if e >= 0}

    walk(0, 1, 2, 3, 4)
    assert tdi.tolist() == [4.0, 3.0, 2.0, 1.0, 0.0, init]
    assert succ() == {0: 1, 1: 2, 2: 3, 3: 4}
    assert state.tpow.tolist() == [1 / 4, 1 / 3, 1 / 2, 1.0, 1.0, 1.0]  # (1/TDI)^1 where lowered
    walk(0, 5, 2, 4)
    # 2 takes B's tail (1.5 < 2) and its pointer; 5 learns 1 + 1.5; 0 keeps A's 4 (3 + 2.5 is not lower)
    assert tdi.tolist() == [4.0, 3.0, 1.5, 1.0, 0.0, 2.5]
    assert succ() == {0: 1, 1: 2, 2: 4, 3: 4, 5: 2}
    out = np.empty(n + 1, dtype=np.int64)
    count, length = pointer_path(0, 4, indices, edist, state.succ, out)
    # the pointers combine A's head with B's tail: 3.5, shorter than either walk and than TDI[0] itself
    assert out[:count].tolist() == [0, 1, 2, 4] and length == 3.5 < tdi[0]
    # walking A again carries B's tail back to 1 and 0 (the pointers stay): TDI[0] = the pointer path
    walk(0, 1, 2, 3, 4)
    assert tdi.tolist() == [3.5, 2.5, 1.5, 1.0, 0.0, 2.5]
    assert succ() == {0: 1, 1: 2, 2: 4, 3: 4, 5: 2}
    # a walk no part of which is shorter leaves the index alone
    before = (tdi.copy(), state.succ.copy())
    walk(0, 5, 2, 4)
    assert (tdi == before[0]).all() and (state.succ == before[1]).all()


def test_pointer_path_without_pointers():
    indptr, indices, edist = csr(3, {(0, 1): 1.0, (1, 2): 1.0})
    succ = np.full(3, -1, dtype=np.int64)
    assert pointer_path(0, 2, indices, edist, succ, np.empty(4, dtype=np.int64)) == (0, math.inf)


@pytest.mark.parametrize("reading", READINGS, ids=lambda r: "-".join(map(str, r.values())))
def test_every_reading_answers_by_pointers_no_longer_than_its_best_walk(reading):
    for seed in range(3):
        res = bcaco.plan(G20, (0, 0), (19, 19), "tdi-msaco", collision="touch", seed=seed, **SMALL, **reading)
        assert res and path_is_free(G20.occupancy, res.path, "touch")
        assert res.stats["answer"] == "pointers"
        assert res.length <= res.stats["walk_length"] + 1e-9
        assert list(res.history) == sorted(res.history, reverse=True) and res.history[-1] == res.length
        jumps = np.abs(np.diff(np.array(res.path), axis=0)).max(axis=1)
        assert jumps.max() <= 3
        assert res.params["weight"] == reading["weight"] and res.params["tabu"] is reading["tabu"]


@pytest.mark.parametrize("weight, alpha, beta", [("sum", 1.5, 0.8), ("product", 1.0, 7.0)])
def test_the_weights_default_exponents_are_reported(weight, alpha, beta):
    res = bcaco.plan(G20, (0, 0), (19, 19), "tdi-msaco", collision="touch", seed=0, weight=weight, **SMALL)
    assert (res.params["alpha"], res.params["beta"]) == (alpha, beta)
    given = bcaco.plan(
        G20, (0, 0), (19, 19), "tdi-msaco", collision="touch", seed=0, weight=weight, alpha=2.0, **SMALL
    )
    assert (given.params["alpha"], given.params["beta"]) == (2.0, beta)
    assert TDIMSACOParams(weight=weight).exponents() == (alpha, beta)


def test_the_pointers_fall_strictly_and_the_index_bounds_them():
    """After a run: TDI falls along every pointer by at least the pointer's length (so following them
    ends), the answer is the pointer path from S, and it is no longer than TDI[S]."""
    problem = bcaco.make_problem(G20, (0, 0), (19, 19), "touch")
    for reading in READINGS:
        runs: list = []
        res = TDIMSACO(**SMALL, **reading).search(problem, np.random.default_rng(1), runs=runs)
        colony = runs[0]
        tdi, succ, indices, edist = colony.tdi, colony.succ, colony.graph.indices, colony.csr.edist
        has = np.flatnonzero(succ >= 0)
        assert has.size and (tdi[has] >= edist[succ[has]] + tdi[indices[succ[has]]]).all()
        assert (tdi[indices[succ[has]]] < tdi[has]).all()
        assert res.length <= tdi[colony.src] + 1e-9


@pytest.mark.parametrize("tabu", [False, True])
def test_the_walks_kept_are_loop_free_and_their_lengths_add_up(tabu):
    problem = bcaco.make_problem(G20, (0, 0), (19, 19), "touch")
    runs: list = []
    TDIMSACO(**SMALL, tabu=tabu).search(problem, np.random.default_rng(2), runs=runs)
    colony = runs[0]
    indices, edist, st = colony.graph.indices, colony.csr.edist, colony.state
    done = 0
    for a in np.flatnonzero(np.isfinite(st.lengths)).tolist():
        row = st.edges[a]
        m = 1
        while indices[row[m - 1]] != colony.dst:  # the row holds the walk's edges, then stale values
            m += 1
        nodes = [colony.src, *indices[row[:m]].tolist()]
        assert len(set(nodes)) == len(nodes)
        assert sum(edist[row[:m]]) == pytest.approx(st.lengths[a], abs=1e-9)
        done += 1
    assert done > 0


@pytest.mark.parametrize("reading", READINGS[::3], ids=lambda r: "-".join(map(str, r.values())))
def test_a_seed_repeats_and_seeds_differ(reading):
    a, b = (
        bcaco.plan(G20, (0, 0), (19, 19), "tdi-msaco", collision="touch", seed=7, **SMALL, **reading)
        for _ in "ab"
    )
    assert a.path == b.path and a.history == b.history and a.stats == b.stats
    others = [
        bcaco.plan(G20, (0, 0), (19, 19), "tdi-msaco", collision="touch", seed=s, **SMALL, **reading)
        for s in (8, 9)
    ]
    assert any(o.stats["steps"] != a.stats["steps"] for o in others)


@pytest.mark.parametrize("reading", READINGS[::2], ids=lambda r: "-".join(map(str, r.values())))
@pytest.mark.parametrize("collision", ["touch", "gppc"])
def test_corner_mode_takes_every_reading(reading, collision):
    occ = G20.occupancy
    res = bcaco.plan(
        occ,
        Point(0.5, 0.5),
        Point(19.5, 19.5),
        "tdi-msaco",
        collision=collision,
        seed=0,
        vertices="corners",
        **SMALL,
        **reading,
    )
    assert res and res.vertices == "corners" and res.stats["answer"] == "pointers"
    assert_valid(occ, res, collision)
    assert res.length <= res.stats["walk_length"] + 1e-9
    again = bcaco.plan(
        occ,
        Point(0.5, 0.5),
        Point(19.5, 19.5),
        "tdi-msaco",
        collision=collision,
        seed=0,
        vertices="corners",
        **SMALL,
        **reading,
    )
    assert again.points == res.points


@pytest.mark.parametrize(
    "name, value, valid",
    [("weight", "pheromone", "sum | product"), ("update", "walk", "iteration | ant"), ("tabu", "maybe", "")],
)
def test_readings_are_refused_outside_their_choices(name, value, valid, capsys):
    with pytest.raises(InputError) as err:
        bcaco.plan(G20, (0, 0), (19, 19), "tdi-msaco", collision="touch", seed=0, **{name: value})
    assert f"parameter {name}" in str(err.value) and valid in str(err.value)
    code = main(
        [
            "plan",
            "literature:g20_classic",
            "--start",
            "0,0",
            "--goal",
            "19,19",
            "--planner",
            "tdi-msaco",
            "--param",
            f"{name}={value}",
        ]
    )
    assert code == 2 and f"parameter {name}" in capsys.readouterr().err


def test_readings_parse_from_text():
    p = TDIMSACOParams.from_mapping({"weight": "product", "update": "ant", "tabu": "true", "alpha": "none"})
    assert (p.weight, p.update, p.tabu, p.alpha) == ("product", "ant", True, None)
    config = Config.parse("tdi-msaco:weight=sum:tabu=false")
    assert config.label == "tdi-msaco tabu=off weight=sum"
    assert Config.parse(config.spec) == config
    assert Config.make("tdi-msaco", {"weight": TDIMSACOParams().weight}).params == ()


def test_the_cli_passes_the_readings(capsys):
    code = main(
        [
            "plan",
            "literature:g20_classic",
            "--start",
            "0,0",
            "--goal",
            "19,19",
            "--planner",
            "tdi-msaco",
            "--seed",
            "0",
            "--param",
            "weight=product",
            "--param",
            "tabu=true",
            "--param",
            "iterations=5",
            "--json",
            "-",
        ]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert '"weight": "product"' in out and '"tabu": true' in out and '"answer": "pointers"' in out


def chain_run(cap: int, tabu: bool = False):
    """A :class:`TDIRun` on the chain 0 - 1 - 2 - 3 - 4 (S = 0, E = 4), 10 ants, walks capped at ``cap``."""
    indptr, indices, _ = csr(5, {(i, i + 1): 1.0 for i in range(4)})
    x = np.arange(5, dtype=np.float64)
    graph = MoveGraph(indptr, indices, x, np.zeros(5), 0, 4, "chain")
    tdi = np.full(5, 40.0)
    tdi[4] = 0.0
    rule = TDIRule(SUM, 0.8, -1, tabu, cap)
    eta = goal_heuristic(graph, 1.5, 100.0)
    return rule, TDIRun(
        graph,
        np.random.default_rng(0),
        ants=10,
        tdi=tdi,
        eta_pow=eta,
        rule=rule,
        per_ant=False,
        goal_tpow=100.0**0.8,
    )


def test_a_walk_without_tabu_is_capped():
    rule, run = chain_run(3)
    stop = Termination()
    n_edges, _, improved, walked = run.iteration(1, rule, BestSoFar(stop), stop.kernel())
    assert walked == 10 and not improved and (n_edges == 0).all()
    assert run.index.steps[0] == 3 * 10 and (run.succ == -1).all()
    rule, run = chain_run(40)
    n_edges, _, improved, walked = run.iteration(1, rule, BestSoFar(stop), stop.kernel())
    assert improved and (n_edges == 4).all()  # every walk reaches E, loops cut: 0-1-2-3-4
    assert run.index.steps[0] > 4 * 10  # some walked back and forth
    assert run.tdi.tolist() == [4.0, 3.0, 2.0, 1.0, 0.0]
    assert [int(run.graph.indices[e]) for e in run.succ[:4]] == [1, 2, 3, 4]
