"""Suites and generated maps: what the paper/ablation/movingai suites contain, planner specs, user maps."""

from __future__ import annotations

import numpy as np
import pytest

import bcaco
from bcaco import InputError
from bcaco.bench.selection import corner_cells, select, user_cases
from bcaco.bench.suites import Config, get_suite, is_ablation_variant, movingai_cases
from bcaco.geometry.graph import components
from bcaco.maps.synthetic import random_map, u_trap, u_trap_endpoints
from tests.helpers import shared_data


def test_paper_suite_is_the_papers_setting():
    s = get_suite("paper")
    assert s.version == "5"  # v2: walkback and backtracking, v3: row relaxation, v4: corner mode, v5: TDI
    cases = {c.name: c for c in s.cases if not c.corners}
    assert set(cases) == {"g20_classic", "g30_pso", "u_trap"}
    assert (cases["g20_classic"].start, cases["g20_classic"].goal) == ((0, 0), (19, 19))
    assert (cases["g30_pso"].start, cases["g30_pso"].goal) == ((29, 0), (0, 29))
    assert {c.collision for c in s.cases} == {"touch"}
    assert [k.label for k in s.configs] == [
        "aco", "iaco", "tdi-msaco", "tdi-msaco step=2", "tdi-msaco weight=sum", "tdi-msaco update=ant",
        "tdi-msaco tabu=off", "bc-aco", "bc-aco boost=index", "astar", "theta-star", "exact",
    ]  # fmt: skip


def test_ablation_suite_switches_each_off_and_compares_ant_counts():
    s = get_suite("ablation")
    labels = [k.label for k in s.configs]
    for switch in ("adaptive_step", "bidirectional", "adaptive_ants", "walkback", "relax"):
        assert f"bc-aco {switch}=off" in labels
    assert "bc-aco adaptive_ants=off boost=index" in labels and "bc-aco boost=index" in labels
    # issue 11: bidirectional off also under the one-way reading, and the one-way reading itself
    assert "bc-aco bidirectional=off relax=off walkback=off" in labels
    assert "bc-aco backtrack=none relax=off walkback=off" in labels
    assert sum(is_ablation_variant(k.planner, k.full_params()) for k in s.configs) == 8
    # shares its problems with the paper suite (centre mode), so the default bc-aco runs are stored once
    assert s.cases == tuple(c for c in get_suite("paper").cases if not c.corners)


def test_movingai_suite_sample_and_its_optima():
    root = shared_data("movingai")
    cases = movingai_cases(root)
    assert len(cases) == 8 and {c.collision for c in cases} == {"strict"}
    for c in cases:
        r = bcaco.plan(c.grid, c.start, c.goal, planner="astar", collision="strict")
        assert r.length == pytest.approx(c.optimum, abs=1e-6), c.name  # .scen optima are strict octile


def test_config_specs_and_labels():
    k = Config.parse("bc-aco:boost=index:adaptive_ants=false")
    assert k.label == "bc-aco adaptive_ants=off boost=index"
    assert Config.parse(k.spec) == k
    assert Config.parse("aco:rho=0.3") == Config.make("aco")  # defaults are dropped
    assert Config.make("aco").with_overrides({"iterations": 5, "step": 2}).label == "aco iterations=5"
    with pytest.raises(InputError, match="unknown parameter 'speed'"):
        Config.parse("aco:speed=3")
    with pytest.raises(InputError, match="unknown planner"):
        Config.parse("nope")
    with pytest.raises(InputError, match="KEY=VALUE"):
        Config.parse("aco:rho")


def test_user_maps_default_to_the_corner_free_cells(tmp_path):
    (tmp_path / "a.txt").write_text("1 0 0\n0 0 0\n0 0 1\n")
    (tmp_path / "b.txt").write_text("0 0\n0 0\n")
    (tmp_path / "notes.md").write_text("not a map")
    cases = user_cases([str(tmp_path)])
    assert [c.name for c in cases] == ["a", "b"]
    assert (cases[0].start, cases[0].goal, cases[0].collision) == ((0, 1), (1, 2), "strict")
    assert (cases[1].start, cases[1].goal) == ((0, 0), (1, 1))
    (c,) = user_cases([str(tmp_path / "b.txt")], start=(1, 0), goal=(0, 1), collision="touch")
    assert (c.start, c.goal, c.collision) == ((1, 0), (0, 1), "touch")
    (lit,) = user_cases(["literature:g30_pso"])
    assert (lit.start, lit.goal, lit.collision) == ((29, 0), (0, 29), "touch")
    with pytest.raises(InputError, match="not a suite"):
        user_cases([str(tmp_path / "missing.txt")])
    grid = bcaco.GridMap(np.array([[1, 1, 0], [0, 1, 1]]))
    assert corner_cells(grid) == ((1, 0), (0, 2))


def test_select_replaces_planners_applies_params_and_deduplicates():
    sel = select(["paper", "ablation"], overrides={"iterations": 7})
    labels = {k.label for _, k in sel.pairs}
    assert "bc-aco iterations=7" in labels and "astar" in labels
    # bc-aco and bc-aco boost=index are in both suites; the paper's two corner-mode problems have its 12
    # planners (every one plans with corners)
    assert len(sel.pairs) == 3 * (12 + 8) + 2 * 12
    assert sel.suites == (("paper", "5"), ("ablation", "3"))
    # strict is no corner-mode rule: it applies to the suite's centre-mode problems
    sel = select(["paper"], planners=[Config.make("astar")], collision="strict")
    assert [(c.collision, k.label) for c, k in sel.pairs] == [("strict", "astar")] * 3
    with pytest.raises(InputError, match="--start/--goal"):
        select(["paper"], start=(0, 0), goal=(1, 1))
    with pytest.raises(InputError, match="nothing to run"):
        select([])


def test_u_trap_is_a_cup_across_the_straight_line():
    g = u_trap()
    start, goal = u_trap_endpoints()
    assert g.shape == (20, 20) and g.is_free(start) and g.is_free(goal)
    assert bool(g.occupancy[start[0], start[1] : goal[1]].any())  # the straight way is walled off
    labels = components(g.occupancy, "strict")
    assert labels[start] == labels[goal]
    # a cup (rows 4-16, columns 6-14): walls on three sides, open towards the start, empty inside
    cup = g.occupancy[4:17, 6:15]
    assert cup[0].all() and cup[-1].all() and cup[:, -1].all() and not cup[1:-1, :-1].any()
    assert not g.occupancy[5:16, 5].any()  # open on the start's side
    exact = bcaco.plan(g, start, goal, planner="exact", collision="touch").length
    astar = bcaco.plan(g, start, goal, planner="astar", collision="touch").length
    assert exact < astar < 1.2 * exact
    with pytest.raises(InputError):
        u_trap(5)


def test_random_map_is_seeded_and_connected():
    a = random_map(24, 0.3, seed=9)
    assert a == random_map(24, 0.3, seed=9) and a != random_map(24, 0.3, seed=10)
    assert a.name == "random-24-0.3-s9"
    for seed in range(10):
        g = random_map(16, 0.35, seed=seed, collision="strict")
        labels = components(g.occupancy, "strict")
        assert g.is_free((0, 0)) and labels[0, 0] == labels[15, 15]
    dens = np.mean([random_map(40, 0.2, seed=s).occupancy.mean() for s in range(5)])
    assert 0.17 < dens < 0.23
    assert random_map(10, 0.2, seed=1, height=4).shape == (4, 10)
    with pytest.raises(InputError, match="density"):
        random_map(10, 1.0, seed=1)
    with pytest.raises(InputError, match="lower density"):
        random_map(30, 0.9, seed=1)
    with pytest.raises(InputError, match="seed"):
        random_map(10, 0.1, seed=-1)
