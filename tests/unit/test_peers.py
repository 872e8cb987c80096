"""The paper's peers: "aco", "iaco", "tdi-msaco" — their mechanisms and the checks of issue 3."""

from __future__ import annotations

import math

import numpy as np
import pytest

import bcaco
from bcaco import GridMap, InputError
from bcaco.cli import main
from bcaco.planners.iaco import IACOParams, initial_pheromone, q0_schedule
from bcaco.planners.move_graph import centre_graph

G20 = bcaco.maps.literature("g20_classic")
OPT8_TOUCH = 34.3848  # 8-neighbour optimum (astar, touch) = IACO's Table II length


def plan20(planner, seed, **kw):
    return bcaco.plan(G20, (0, 0), (19, 19), planner=planner, seed=seed, collision="touch", **kw)


@pytest.mark.parametrize("planner", ["aco", "iaco"])
@pytest.mark.parametrize("collision", ["touch", "strict"])
def test_8_neighbour_peers_never_beat_astar(planner, collision):
    astar = bcaco.plan(G20, (0, 0), (19, 19), planner="astar", collision=collision).length
    for seed in range(5):
        res = bcaco.plan(G20, (0, 0), (19, 19), planner=planner, seed=seed, collision=collision)
        assert res and res.length >= astar - 1e-9
        assert (np.abs(np.diff(np.array(res.path), axis=0)).max(axis=1) == 1).all()


def test_iaco_reaches_the_8_neighbour_optimum_in_most_runs():
    """Issue 3: measured 14 of 20 (seeds 0-19) with the reconstructed defaults; "aco" reaches it in 0."""
    iaco = [plan20("iaco", s).length for s in range(20)]
    aco = [plan20("aco", s).length for s in range(20)]
    hits = sum(abs(x - OPT8_TOUCH) < 1e-4 for x in iaco)
    assert hits > 10, f"iaco reached the optimum in {hits}/20 runs"
    assert min(iaco) == pytest.approx(OPT8_TOUCH, abs=1e-4)
    assert np.mean(iaco) < np.mean(aco)


def pockets() -> GridMap:
    """A wall in front of the goal, open at the bottom, with three dead-end pockets facing the start."""
    occ = np.zeros((20, 20), dtype=bool)
    occ[0:17, 14] = True
    for r0 in (1, 6, 11):
        occ[r0, 8:14] = True
        occ[r0 + 3, 8:14] = True
    return GridMap(occ, name="pockets")


def test_dead_end_punishment_lowers_lost_ants():
    """Measured over seeds 0-9: "aco" loses 1895 of 2500 ants a run on average, "iaco" 0 (ratio 0)."""
    grid = pockets()
    lost = {}
    for planner in ("aco", "iaco"):
        runs = [
            bcaco.plan(grid, (8, 0), (8, 19), planner=planner, seed=s, collision="touch") for s in range(10)
        ]
        assert all(runs)
        lost[planner] = sum(r.stats["lost_ants"] for r in runs)
    assert lost["aco"] > 1000 * 10  # the pockets trap most standard ants
    assert lost["iaco"] < lost["aco"] / 10  # the publication reports under a tenth


def test_iaco_backtracks_instead_of_dying():
    res = bcaco.plan(pockets(), (8, 0), (8, 19), planner="iaco", seed=0, collision="touch")
    assert res.stats["backtracks"] > 0 and res.stats["lost_ants"] == 0


def test_iaco_initial_pheromone_is_highest_on_the_straight_line():
    problem = bcaco.make_problem(GridMap(np.zeros((5, 5), dtype=bool)), (0, 0), (4, 4))
    graph = bcaco.build_graph(problem.map.occupancy, radius=1, seed_cell=(0, 0))
    tau = initial_pheromone(centre_graph(graph, problem), 8.0)
    into = {graph.cell(int(j)): t for j, t in zip(graph.indices, tau, strict=True)}
    assert into[(2, 2)] == pytest.approx(8.0)  # on the line S-E: d_SE / (d_Sj + d_jE) = 1
    assert into[(0, 4)] == pytest.approx(8.0 * math.hypot(4, 4) / 8.0)
    assert into[(0, 4)] < into[(1, 1)]


def test_iaco_q0_schedule():
    p = IACOParams(iterations=11, q0_start=0.5, q0_end=0.9, q0_drop=0.2)
    assert q0_schedule(p, 1, False) == pytest.approx(0.5)
    assert q0_schedule(p, 6, False) == pytest.approx(0.7)
    assert q0_schedule(p, 11, False) == pytest.approx(0.9)
    assert q0_schedule(p, 11, True) == pytest.approx(0.7)
    assert q0_schedule(IACOParams(iterations=1, q0_start=0.3), 1, False) == pytest.approx(0.3)


def test_tdi_step_bounds_the_jumps():
    for step in (2, 3):
        res = plan20("tdi-msaco", 0, step=step)
        jumps = np.abs(np.diff(np.array(res.path), axis=0)).max(axis=1)
        assert res and jumps.max() <= step and jumps.max() == step
        assert bcaco.path_is_free(G20.occupancy, res.path, "touch")


@pytest.mark.parametrize("planner", ["aco", "iaco", "tdi-msaco"])
def test_runs_record_lost_ants_history_and_stability(planner):
    res = plan20(planner, 3)
    assert res.stats["lost_ants"] >= 0 and res.stats["ants"] == 50 * 50
    assert len(res.history) == 50 and res.history[-1] == res.length
    assert 1 <= res.stable_iteration <= 50 and 0 < res.time_to_stable_s <= res.time_s


@pytest.mark.parametrize(
    "planner, param, value, valid",
    [
        ("aco", "rho", 1.0, "(0, 1)"),
        ("aco", "rho", 0, "(0, 1)"),
        ("iaco", "rho", -0.1, "(0, 1)"),
        ("tdi-msaco", "step", 0, "[1, 10000]"),
        ("iaco", "q0_end", 1.5, "[0, 1]"),
        ("iaco", "q0_start", -0.5, "[0, 1]"),
        ("aco", "alpha", -1, "[0, inf)"),
        ("iaco", "beta", -2, "[0, inf)"),
        ("tdi-msaco", "beta", -0.5, "[0, inf)"),
    ],
)
def test_out_of_range_parameters_refused(planner, param, value, valid, capsys):
    with pytest.raises(InputError) as err:
        plan20(planner, 0, **{param: value})
    msg = str(err.value)
    assert f"parameter {param}={value!r}" in msg and valid in msg and planner in msg
    code = main(
        [
            "plan",
            "literature:g20_classic",
            "--start",
            "0,0",
            "--goal",
            "19,19",
            "--planner",
            planner,
            "--param",
            f"{param}={value}",
        ]
    )
    assert code == 2
    err_lines = capsys.readouterr().err.strip().splitlines()
    assert len(err_lines) == 1 and err_lines[0].startswith("error: ") and param in err_lines[0]


def test_iaco_tau_bounds_consistent():
    with pytest.raises(InputError, match="tau_min=5.0 must not exceed tau_max=1.0"):
        plan20("iaco", 0, tau_min=5.0, tau_max=1.0)


@pytest.mark.parametrize("seed", [0, 1, 7, 2**40 + 3])
def test_rng_state_takes_the_generators_next_four_64_bit_outputs(seed):
    """The walks' xoshiro state: the same values, and the generator left in the same state, as the
    ``rng.integers(0, 2**64, 4, dtype=uint64)`` it replaced (so seeded runs are unchanged)."""
    from bcaco.planners.aco_core import rng_state

    a, b = np.random.default_rng(seed), np.random.default_rng(seed)
    got = rng_state(a)
    assert got.dtype == np.uint64 and got.shape == (4,)
    assert got.tolist() == b.integers(0, 2**64, size=4, dtype=np.uint64, endpoint=False).tolist()
    assert a.random() == b.random()
