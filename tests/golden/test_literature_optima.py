"""Golden test: reference optima of the bundled literature maps (TL→BR, both collision rules).

The values are the table of ``src/bcaco/maps/data/literature/README.md`` (held by
``bcaco.maps.literature_info(name).astar_tlbr`` / ``.exact_tlbr``): the 8-neighbour optimum ("astar")
and the visibility-graph optimum ("exact") from ``(0, 0)`` to ``(N-1, N-1)``. For ``g30_pso`` these are
also TL→BR, not its source's bottom-left start.
"""

from __future__ import annotations

import re
from importlib import resources

import pytest

import bcaco
from bcaco.maps import LITERATURE, literature, literature_info

TOL = 1e-4
RULES = ["touch", "strict"]


def tlbr(name: str) -> tuple[tuple[int, int], tuple[int, int]]:
    grid = literature(name)
    return (0, 0), (grid.height - 1, grid.width - 1)


@pytest.mark.parametrize(
    "planner, collision, expected",
    [
        ("exact", "touch", 34.0285),
        ("exact", "strict", 36.8518),
        ("astar", "touch", 34.3848),
        ("astar", "strict", 37.8995),
    ],
)
def test_g20_classic(planner, collision, expected):
    grid = literature("g20_classic")
    res = bcaco.plan(grid, (0, 0), (19, 19), planner=planner, collision=collision)
    assert res.length == pytest.approx(expected, abs=TOL)
    assert bcaco.path_is_free(grid.occupancy, res.path, collision)
    assert res.path[0] == (0, 0) and res.path[-1] == (19, 19)


@pytest.mark.parametrize("collision", RULES)
@pytest.mark.parametrize("name", list(LITERATURE))
def test_bundled_map_optima(name, collision):
    grid, info = literature(name), literature_info(name)
    start, goal = tlbr(name)
    astar = bcaco.plan(grid, start, goal, planner="astar", collision=collision)
    exact = bcaco.plan(grid, start, goal, planner="exact", collision=collision)
    theta = bcaco.plan(grid, start, goal, planner="theta-star", collision=collision)
    assert astar.length == pytest.approx(info.astar_tlbr[collision], abs=TOL)
    assert exact.length == pytest.approx(info.exact_tlbr[collision], abs=TOL)
    assert exact.length - 1e-9 <= theta.length <= astar.length + 1e-9
    for res in (astar, exact, theta):
        assert bcaco.path_is_free(grid.occupancy, res.path, collision), res.planner


def readme_table() -> dict[str, list[float]]:
    """Rows ``| name | a touch | a strict | e touch | e strict |`` of the bundled maps' README."""
    text = resources.files("bcaco.maps").joinpath("data", "literature", "README.md").read_text("utf-8")
    rows = {}
    for m in re.finditer(r"^\|\s*(\w+)\s*\|((?:\s*[\d.]+\s*\|){4})\s*$", text, re.M):
        rows[m.group(1)] = [float(v) for v in m.group(2).strip(" |").split("|")]
    return rows


def test_literature_info_matches_readme_table():
    table = readme_table()
    assert set(table) == set(LITERATURE)
    for name, (a_touch, a_strict, e_touch, e_strict) in table.items():
        info = literature_info(name)
        assert info.astar_tlbr == {"touch": a_touch, "strict": a_strict}
        assert info.exact_tlbr == {"touch": e_touch, "strict": e_strict}
