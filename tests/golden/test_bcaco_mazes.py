"""BC-ACO solves mazes (issue 11): with backtracking in the preliminary iteration every query of the
32x32 maze is solved (the whole .scen is checked by ``benchmarks/peers.py``; here every 5th query)."""

from __future__ import annotations

import bcaco
from bcaco.geometry import path_is_free
from tests.helpers import shared_data


def test_every_sampled_maze_query_is_solved_with_seed_0():
    folder = shared_data("movingai", "mapf", "maze-32-32-2")
    grid = bcaco.load_map(folder / "maze-32-32-2.map")
    queries = bcaco.maps.read_scen(folder / "maze-32-32-2-even-1.scen")[::5]
    assert len(queries) >= 40
    for q in queries:
        res = bcaco.plan(grid, q.start, q.goal, seed=0, collision="strict")
        assert res, f"query {q.start}->{q.goal} (bucket {q.bucket}): {res.message}"
        assert path_is_free(grid.occupancy, res.path, "strict")
        # any-angle: never longer than the 8-neighbour optimum by much, never shorter than straight
        assert res.length <= 1.2 * q.optimal_length + 1e-9
        assert res.length >= ((q.start[0] - q.goal[0]) ** 2 + (q.start[1] - q.goal[1]) ** 2) ** 0.5 - 1e-9
