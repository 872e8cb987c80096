"""BC-ACO with the paper's defaults against python-pathfinding's A*, timed side by side in one process.

    .venv/bin/python benchmarks/colony_vs_astar.py [--repeats 5] [--vertices centres|corners|both]

Queries, all under ``touch`` (the paper suite's rule):

* ``g20_classic`` (the paper's 20×20 map), the paper's start (0, 0) and goal (19, 19);
* three long Berlin_1_256 queries: ``Berlin_1_256-random-1.scen`` sorted by optimal length and 25 queries
  taken evenly over it (``_maps.spread_queries``, as the A* comparison with libtcod takes them); the three
  longest of those 25.

Each query is timed ``--repeats`` times alternately: one python-pathfinding A* search (8-connected,
``DiagonalMovement.always``, the same map), then one seeded bc-aco run (seed 0, default parameters;
``time_s``, and ``bcaco.plan``'s wall time). A figure is the best of the repeats of each; the ratio is
bc-aco's best over A*'s best. On Berlin the lazy candidate rows of a run are kept for the next run on the
map (``LAZY_CACHE``), as in any repeated use; the column "fresh" clears them before every run (a first
run on the map). The kernels are compiled and warmed up before any timing.
"""

from __future__ import annotations

import argparse
import sys
import time

import bcaco
from _maps import DATA, spread_queries
from _timing import pathfinding_search
from bcaco.planners import bcaco as bcaco_planner

BERLIN = DATA / "movingai" / "mapf" / "Berlin_1_256"


def queries() -> list[tuple[str, bcaco.GridMap, tuple, tuple]]:
    """``(label, grid, start, goal)`` of every query (the Berlin ones only where the data is)."""
    out = [("g20_classic", bcaco.maps.literature("g20_classic"), (0, 0), (19, 19))]
    scen = BERLIN / "Berlin_1_256-random-1.scen"
    if scen.exists():
        grid = bcaco.load_map(BERLIN / "Berlin_1_256.map")
        for q in spread_queries(bcaco.maps.read_scen(scen), 25)[-3:]:
            out.append((f"Berlin_1_256 {q.start}->{q.goal} ({q.optimal_length:.1f})", grid, q.start, q.goal))
    return out


def time_query(grid, start, goal, vertices: str, repeats: int, fresh: bool) -> dict:
    """Best times (s) of A*, bc-aco ``time_s`` and bc-aco wall over ``repeats`` alternated repeats."""
    search = pathfinding_search(grid.occupancy, "touch")
    if search is None:
        raise SystemExit("colony_vs_astar: python-pathfinding is not installed (make .venv/.installed-bench)")

    def colony():
        if fresh:
            bcaco_planner.LAZY_CACHE.clear()
        t = time.perf_counter()
        r = bcaco.plan(grid, start, goal, planner="bc-aco", seed=0, collision="touch", vertices=vertices)
        return r, time.perf_counter() - t

    colony()  # compiles / loads the kernels and (kept rows) fills the pool as every later run finds it
    search(start, goal)
    a_best = c_best = w_best = float("inf")
    length = 0.0
    for _ in range(repeats):
        a_best = min(a_best, search(start, goal)[0])
        r, wall = colony()
        c_best, w_best, length = min(c_best, r.time_s), min(w_best, wall), r.length
    return {"astar": a_best, "colony": c_best, "wall": w_best, "length": length}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="alternated repeats per query (best kept)")
    ap.add_argument("--vertices", default="centres", choices=("centres", "corners", "both"))
    args = ap.parse_args(argv)
    modes = ("centres", "corners") if args.vertices == "both" else (args.vertices,)
    print(f"`{' '.join(['benchmarks/colony_vs_astar.py', *(argv if argv is not None else sys.argv[1:])])}`"
          f" — bcaco {bcaco.__version__}, best of {args.repeats}\n")  # fmt: skip
    print("| query | vertices | pathfinding A* ms | bc-aco time_s ms | ratio | wall ms | wall ratio | "
          "fresh ms | fresh ratio | length |")  # fmt: skip
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for label, grid, start, goal in queries():
        for mode in modes:
            kept = time_query(grid, start, goal, mode, args.repeats, fresh=False)
            fresh_ms = fresh_ratio = "–"
            if label.startswith("Berlin") and mode == "centres":  # (the only lazy rows)
                fr = time_query(grid, start, goal, mode, args.repeats, fresh=True)
                fresh_ms, fresh_ratio = f"{1e3 * fr['colony']:.2f}", f"{fr['colony'] / fr['astar']:.2f} ×"
            a = kept["astar"]
            print(
                f"| {label} | {mode} | {1e3 * a:.2f} | {1e3 * kept['colony']:.2f} | "
                f"{kept['colony'] / a:.2f} × | {1e3 * kept['wall']:.2f} | {kept['wall'] / a:.2f} × | "
                f"{fresh_ms} | {fresh_ratio} | {kept['length']:.4f} |",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
