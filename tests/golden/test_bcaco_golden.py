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

#: The one-way reading of the indices (no walkback, no backtracking, no row relaxation; issue 11): still
#: available. Its values are those of before issue 11 except where the favoured candidate's tie rule (one
#: favoured candidate, the farthest among equal estimates) changed a choice.
ONE_WAY = {"walkback": False, "backtrack": "none", "relax": False}

GOLDEN = [  # fmt: skip
    # (map, start, goal, collision, params, seed, length, stable_iteration, path)
    # -- the defaults (walkback, backtrack="first", relax) --
    (
        G20,
        (0, 0),
        (19, 19),
        "touch",
        {},
        0,
        34.02848514110362,
        2,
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
            (6, 13),
            (12, 19),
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
        2,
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
        45.20534011464494,
        14,
        (
            (29, 0),
            (21, 2),
            (20, 3),
            (20, 5),
            (19, 8),
            (16, 14),
            (14, 20),
            (13, 21),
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
        38.69667136346651,
        9,
        ((0, 0), (0, 3), (8, 4), (8, 9), (6, 9), (6, 14), (14, 14), (18, 16), (19, 19)),
    ),
    (
        G20,
        (0, 0),
        (19, 19),
        "touch",
        {"bidirectional": False},
        5,
        34.02848514110362,
        2,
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
            (6, 13),
            (12, 19),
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
        2,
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
            (6, 13),
            (12, 19),
            (19, 19),
        ),
    ),
    (
        G30,
        (0, 0),
        (29, 29),
        "touch",
        {"max_step": 4},
        1,
        42.72301545152371,
        2,
        (
            (0, 0),
            (4, 2),
            (5, 3),
            (6, 6),
            (7, 7),
            (9, 8),
            (13, 10),
            (15, 12),
            (19, 16),
            (20, 18),
            (22, 22),
            (24, 26),
            (25, 27),
            (29, 29),
        ),
    ),  # bounded moves: α = 6
    (
        G20,
        (0, 0),
        (19, 19),
        "strict",
        {"relax": False},
        2,
        36.85176252669931,
        2,
        ((0, 0), (0, 3), (8, 5), (8, 9), (6, 9), (6, 13), (8, 16), (12, 19), (19, 19)),
    ),
    # -- the one-way reading (ONE_WAY) --
    (
        G20,
        (0, 0),
        (19, 19),
        "touch",
        ONE_WAY,
        0,
        34.35345344277171,
        19,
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
            (6, 14),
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
        ONE_WAY,
        1,
        36.07496472499763,
        29,
        (
            (0, 0),
            (2, 0),
            (3, 1),
            (3, 2),
            (5, 4),
            (8, 5),
            (8, 9),
            (6, 9),
            (6, 13),
            (7, 14),
            (12, 14),
            (14, 14),
            (17, 16),
            (18, 17),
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
        34.65536869969683,
        34,
        ((0, 0), (0, 2), (1, 3), (6, 4), (8, 6), (8, 8), (6, 10), (6, 13), (12, 19), (19, 19)),
    ),
    (
        G30,
        (29, 0),
        (0, 29),
        "touch",
        ONE_WAY,
        3,
        46.49062651692326,
        20,
        ((29, 0), (20, 2), (20, 6), (19, 7), (12, 9), (5, 14), (4, 15), (0, 29)),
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
