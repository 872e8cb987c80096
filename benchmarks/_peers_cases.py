"""The cases and results of ``peers.py``: the maps and queries every peer runs, and one row of runs per
planner.

A :class:`Case` is one map with its queries (MovingAI ``-even-1.scen`` queries spread over the lengths, the
longest included, or the literature ``g20_classic`` at the paper's setting); a :class:`Row` is one
planner's :class:`Run` s on it, which the report prints as one table row.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import bcaco
from _maps import DATA, movingai_map, spread_queries

#: python-pathfinding's A*, timed again right next to each query's bc-aco runs (``_peers_adapters``).
PF_NEXT = "pathfinding A*, interleaved"
#: BC-ACO with the lazy rows of earlier runs dropped before each run (LAZY_CACHE cleared): a first run.
FRESH_ROW = "bc-aco, rows not kept"


@dataclass
class Query:
    start: tuple[int, int]
    goal: tuple[int, int]
    optimum: float | None = None  # the .scen octile optimum (strict 8-neighbour), when known


@dataclass
class Case:
    name: str
    grid: bcaco.GridMap
    collision: str
    queries: list[Query]
    seeds: int  # runs per query of the stochastic planners
    source: str


@dataclass
class Run:
    query: int
    seed: int
    status: str  # ok / failed / invalid / refused / timeout / error
    length: float = math.inf
    time_s: float = math.nan
    peak_rss: int | None = None
    mem_estimate: int | None = None
    note: str = ""

    @property
    def valid(self) -> bool:
        return self.status == "ok"


@dataclass
class Row:
    label: str
    runs: list[Run] = field(default_factory=list)
    skipped: str = ""
    info: set[str] = field(default_factory=set)  # e.g. the candidate sets a planner chose


def movingai_case(name: str, n_queries: int) -> Case | None:
    found = movingai_map(name)
    if found is None:
        print(f"skipped {name}: not found under {DATA / 'movingai' / 'mapf' / name}")
        return None
    map_path, scen_path = found
    grid = bcaco.load_map(map_path)
    queries = [
        Query(q.start, q.goal, q.optimal_length)
        for q in spread_queries(bcaco.maps.read_scen(scen_path), n_queries)
    ]
    return Case(name, grid, "strict", queries, 1, scen_path.name)


def literature_case(n_seeds: int) -> Case:
    grid = bcaco.maps.literature("g20_classic")
    return Case(
        "g20_classic", grid, "touch", [Query((0, 0), (19, 19))], n_seeds, "literature, paper's setting"
    )


def centre(cell) -> tuple[float, float]:
    return (cell[1] + 0.5, cell[0] + 0.5)
