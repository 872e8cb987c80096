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

#: The one-way reading of the indices (before walkback and backtracking, issue 11): still available.
ONE_WAY = {"walkback": False, "backtrack": "none"}

GOLDEN = [  # fmt: skip
    # (map, start, goal, collision, params, seed, length, stable_iteration, path)
    # -- the defaults (walkback, backtrack="first") --
    (
        G20,
        (0, 0),
        (19, 19),
        "touch",
        {},
        0,
        34.02848514110362,
        3,
        (
            (0, 0),
            (2, 0),
            (3, 1),
            (4, 3),
            (5, 4),
            (7, 5),
            (8, 6),
            (8, 8),
            (6, 10),
            (6, 12),
            (6, 13),
            (12, 19),
            (13, 19),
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
        34.02848514110362,
        4,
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
            (7, 9),
            (6, 10),
            (6, 12),
            (6, 13),
            (12, 19),
            (14, 19),
            (18, 19),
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
        45.4827109322522,
        11,
        (
            (29, 0),
            (25, 1),
            (21, 2),
            (20, 3),
            (20, 4),
            (20, 5),
            (19, 8),
            (16, 14),
            (13, 22),
            (9, 24),
            (6, 25),
            (2, 26),
            (1, 27),
            (0, 29),
        ),
    ),
    (
        G20,
        (0, 0),
        (19, 19),
        "strict",
        {"boost": "index"},
        0,
        38.78353043922608,
        3,
        ((0, 0), (0, 3), (8, 5), (8, 9), (6, 9), (6, 14), (17, 14), (18, 18), (19, 19)),
    ),
    (
        G20,
        (0, 0),
        (19, 19),
        "touch",
        {"bidirectional": False},
        5,
        34.02848514110362,
        5,
        (
            (0, 0),
            (2, 0),
            (3, 1),
            (4, 3),
            (5, 4),
            (7, 5),
            (8, 6),
            (8, 7),
            (8, 8),
            (6, 10),
            (6, 11),
            (6, 12),
            (6, 13),
            (9, 16),
            (12, 19),
            (14, 19),
            (19, 19),
        ),
    ),
    (
        G20,
        (0, 0),
        (19, 19),
        "touch",
        {"backtrack": "all"},
        6,
        34.02848514110362,
        3,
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
            (7, 9),
            (6, 10),
            (6, 13),
            (9, 16),
            (12, 19),
            (19, 19),
        ),
    ),
    # -- the one-way reading (walkback=False, backtrack="none"): the values of before issue 11 --
    (
        G20,
        (0, 0),
        (19, 19),
        "touch",
        ONE_WAY,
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
        ONE_WAY,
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
        ONE_WAY,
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
        ONE_WAY,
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
        {**ONE_WAY, "boost": "index"},
        0,
        39.18597070324495,
        6,
        ((0, 0), (0, 2), (0, 3), (8, 5), (8, 9), (4, 10), (10, 19), (19, 19)),
    ),
]


def _case_id(c) -> str:
    return f"{c[0].name}-{c[3]}-seed{c[5]}-" + ("-".join(f"{k}={v}" for k, v in c[4].items()) or "default")


@pytest.mark.parametrize("case", GOLDEN, ids=_case_id)
def test_bcaco_golden(case):
    grid, start, goal, collision, params, seed, length, stable, path = case
    res = bcaco.plan(grid, start, goal, planner="bc-aco", seed=seed, collision=collision, **params)
    assert res.path == path
    assert res.length == pytest.approx(length, abs=1e-12)
    assert res.stable_iteration == stable
    assert res.iterations == 50
