"""Seeded golden results of the paper's peers on the classic 20x20 map (touch, (0,0) -> (19,19)).

They pin the shared ACO core's behaviour (RNG stream, candidate order, roulette, pheromone and TDI
updates, TDI-MSACO's pointer answer) so that refactors cannot silently change it. Regenerate deliberately,
and say so, when a change is meant to alter behaviour.
"""

from __future__ import annotations

import pytest

import bcaco

G20 = bcaco.maps.literature("g20_classic")

ACO_PATH = (
    (0, 0), (1, 0), (2, 0), (3, 1), (4, 2), (4, 3), (5, 4), (6, 5), (7, 5), (8, 6), (9, 7), (9, 8), (9, 9),
    (8, 9), (7, 9), (6, 10), (6, 11), (6, 12), (6, 13), (7, 14), (8, 15), (9, 16), (10, 17), (11, 18),
    (12, 19), (13, 19), (14, 19), (15, 19), (16, 19), (17, 19), (18, 19), (19, 19),
)  # fmt: skip
GOLDEN = [
    # planner, params, seed, length, stable iteration, lost ants, path
    ("aco", {}, 0, 36.384776310850235, 38, 1777, ACO_PATH),
    ("aco", {}, 1, 36.384776310850235, 43, 1692, ACO_PATH),
    ("iaco", {}, 0, 35.21320343559643, 37, 0, (
        (0, 0), (1, 0), (2, 0), (3, 1), (4, 2), (4, 3), (5, 4), (6, 5), (7, 5), (8, 6), (9, 7), (8, 8),
        (7, 9), (6, 10), (6, 11), (6, 12), (6, 13), (7, 14), (8, 15), (9, 16), (10, 17), (11, 18), (12, 19),
        (13, 19), (14, 19), (15, 19), (16, 19), (17, 19), (18, 19), (19, 19))),
    ("iaco", {}, 1, 34.384776310850235, 46, 0, (
        (0, 0), (1, 0), (2, 0), (3, 1), (4, 2), (4, 3), (5, 4), (6, 5), (7, 5), (8, 6), (8, 7), (8, 8),
        (7, 9), (6, 10), (6, 11), (6, 12), (6, 13), (7, 14), (8, 15), (9, 16), (10, 17), (11, 18), (12, 19),
        (13, 19), (14, 19), (15, 19), (16, 19), (17, 19), (18, 19), (19, 19))),
    ("tdi-msaco", {}, 0, 34.02848514110362, 2, 979, (
        (0, 0), (2, 0), (3, 1), (4, 3), (5, 4), (7, 5), (8, 6), (8, 7), (8, 8), (6, 10), (6, 13), (9, 16),
        (12, 19), (15, 19), (18, 19), (19, 19))),
    ("tdi-msaco", {"step": 2}, 0, 34.02848514110363, 4, 1506, (
        (0, 0), (2, 0), (3, 1), (4, 3), (5, 4), (7, 5), (8, 6), (8, 8), (6, 10), (6, 12), (6, 13), (8, 15),
        (10, 17), (12, 19), (14, 19), (16, 19), (18, 19), (19, 19))),
    ("tdi-msaco", {"weight": "sum", "tabu": False}, 0, 34.02848514110362, 5, 40, (
        (0, 0), (2, 0), (3, 1), (4, 3), (5, 4), (7, 5), (8, 6), (8, 8), (6, 10), (6, 11), (6, 13), (9, 16),
        (12, 19), (13, 19), (15, 19), (18, 19), (19, 19))),
    ("tdi-msaco", {"update": "ant"}, 0, 34.02848514110362, 7, 916, (
        (0, 0), (2, 0), (3, 1), (4, 3), (5, 4), (7, 5), (8, 6), (8, 8), (6, 10), (6, 11), (6, 12), (6, 13),
        (9, 16), (12, 19), (14, 19), (17, 19), (19, 19))),
]  # fmt: skip


@pytest.mark.parametrize("case", GOLDEN, ids=lambda c: f"{c[0]}-seed{c[2]}-{c[1] or 'default'}")
def test_peer_golden(case):
    planner, params, seed, length, stable, lost, path = case
    res = bcaco.plan(G20, (0, 0), (19, 19), planner=planner, seed=seed, collision="touch", **params)
    assert res.path == path
    assert res.length == pytest.approx(length, abs=1e-12)
    assert res.stable_iteration == stable
    assert res.stats["lost_ants"] == lost
