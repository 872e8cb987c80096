"""Seeded golden results of "bc-aco" on the bundled literature maps.

These pin the algorithm's exact behaviour (RNG stream, candidate order, roulette, index updates), so that
refactors — e.g. moving BC-ACO onto the shared ACO core — cannot silently change it. If a change is
*meant* to alter behaviour, regenerate the values and say so in the commit message.
"""

from __future__ import annotations

import pytest

import bcaco

G20 = bcaco.maps.literature("g20_classic")
G30 = bcaco.maps.literature("g30_pso")

GOLDEN = [
    # (map, start, goal, collision, params, seed, length, stable_iteration, path)
    (
        G20,
        (0, 0),
        (19, 19),
        "touch",
        {},
        0,
        34.02848514110362,
        30,
        (
            (0, 0),
            (1, 0),
            (2, 0),
            (3, 1),
            (4, 3),
            (5, 4),
            (7, 5),
            (8, 6),
            (8, 8),
            (6, 10),
            (6, 11),
            (6, 13),
            (12, 19),
            (18, 19),
            (19, 19),
        ),
    ),
    (
        G20,
        (0, 0),
        (19, 19),
        "touch",
        {},
        1,
        34.46669094406771,
        6,
        (
            (0, 0),
            (2, 0),
            (3, 1),
            (4, 4),
            (7, 5),
            (8, 6),
            (8, 8),
            (6, 10),
            (6, 11),
            (6, 13),
            (12, 19),
            (18, 19),
            (19, 19),
        ),
    ),
    (
        G20,
        (0, 0),
        (19, 19),
        "touch",
        {},
        2,
        34.46669094406771,
        29,
        (
            (0, 0),
            (0, 2),
            (1, 3),
            (4, 4),
            (7, 5),
            (8, 6),
            (8, 8),
            (7, 9),
            (6, 10),
            (6, 13),
            (12, 19),
            (19, 19),
        ),
    ),
    (
        G30,
        (29, 0),
        (0, 29),
        "touch",
        {},
        3,
        47.75500614358397,
        8,
        ((29, 0), (7, 5), (6, 6), (4, 15), (0, 29)),
    ),
    (
        G20,
        (0, 0),
        (19, 19),
        "strict",
        {"boost": "index"},
        0,
        39.18597070324495,
        6,
        ((0, 0), (0, 2), (0, 3), (8, 5), (8, 9), (4, 10), (10, 19), (19, 19)),
    ),
]


@pytest.mark.parametrize("case", GOLDEN, ids=lambda c: f"{c[0].name}-{c[3]}-seed{c[5]}-{c[4] or 'default'}")
def test_bcaco_golden(case):
    grid, start, goal, collision, params, seed, length, stable, path = case
    res = bcaco.plan(grid, start, goal, planner="bc-aco", seed=seed, collision=collision, **params)
    assert res.path == path
    assert res.length == pytest.approx(length, abs=1e-12)
    assert res.stable_iteration == stable
    assert res.iterations == 50
