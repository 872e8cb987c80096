"""Corner-mode theta-star (and astar) on the MovingAI any-angle maps: lengths against ANYA's optimum, times.

    .venv/bin/python benchmarks/corner_searches.py [--planners theta-star,astar] [--maps AR0500SR,...]
        [--queries 200] [--collision gppc]

For each map of ``../shared/data/movingai/anyangle/`` (AR0500SR, random512-20-0, maze512-2-5, Milan_1_1024)
every ``.scen`` query (or the first ``--queries``) is planned with ``vertices="corners"`` under ``gppc``
from the lattice point ``(x, y)`` of the scen to the goal's (the GPPC convention: the scen's ``(x, y)`` is
the top-left corner point of cell ``(x, y)``; see that folder's README). Each path is checked by the exact
validator (:func:`bcaco.geometry.corners.path_check`) and its length divided by the published any-angle
optimum, the ``length`` column of ``results/anya_<map>_result.csv`` (rows in scen order). Per map and
planner: the mean, max and min ratio, the median planning time (``result.time_s``, kernels warmed up
first), the median expansions and how many paths failed the validator. The target for theta-star is a
mean ratio ≤ 1.005 on every map.
"""

from __future__ import annotations

import argparse
import csv
import statistics

import numpy as np

import bcaco
from _maps import DATA
from bcaco.geometry.corners import GPPC, TOUCH, path_check
from bcaco.geometry.points import Point, to_fixed
from bcaco.maps import load_map, read_scen
from bcaco.planners.problem import Problem

ANYANGLE = DATA / "movingai" / "anyangle"
MAPS = ("AR0500SR", "random512-20-0", "maze512-2-5", "Milan_1_1024")
TARGET = 1.005


def anya_lengths(name: str) -> list[float]:
    """The published any-angle optima of map ``name``, in scen order."""
    with open(ANYANGLE / "results" / f"anya_{name}_result.csv", newline="") as f:
        return [float(row["length"]) for row in csv.DictReader(f, delimiter=";")]


def valid(occ: np.ndarray, points, collision: str) -> bool:
    """The polyline passes the exact validator under ``collision``."""
    xs = np.array([to_fixed(x) for x, _ in points], dtype=np.int64)
    ys = np.array([to_fixed(y) for _, y in points], dtype=np.int64)
    return path_check(occ, xs, ys, GPPC if collision == "gppc" else TOUCH)[0] == -1


def run_map(name: str, planners: list[str], queries: int | None, collision: str) -> list[dict]:
    grid = load_map(ANYANGLE / "maps" / f"{name}.map")
    scen = read_scen(ANYANGLE / "scen" / f"{name}.map.scen", grid)
    optima = anya_lengths(name)
    if len(optima) != len(scen):
        raise SystemExit(f"{name}: {len(scen)} scen queries but {len(optima)} ANYA rows")
    pairs = list(zip(scen, optima, strict=True))[:queries]
    occ = np.ascontiguousarray(grid.occupancy)
    rows = []
    for planner in planners:
        ratios, times, expanded, invalid = [], [], [], 0
        for q, optimum in pairs:
            (sr, sc), (gr, gc) = q.start, q.goal  # read_scen's cells (row, col) = (y, x): the lattice points
            problem = Problem(grid, Point(sc, sr), Point(gc, gr), collision=collision, vertices="corners")
            r = bcaco.solve(problem, planner)
            if not r or not valid(occ, r.points, collision):
                invalid += 1
                continue
            ratios.append(r.length / optimum)
            times.append(r.time_s)
            expanded.append(r.stats.get("expanded", 0))
        row = {
            "map": name, "planner": planner, "queries": len(pairs), "invalid": invalid,
            "mean": float(np.mean(ratios)) if ratios else float("nan"),
            "max": max(ratios, default=float("nan")), "min": min(ratios, default=float("nan")),
            "median_ms": 1e3 * statistics.median(times) if times else float("nan"),
            "median_expanded": statistics.median(expanded) if expanded else 0,
        }  # fmt: skip
        rows.append(row)
        print(
            f"{name:16s} {planner:11s} n={row['queries']:3d} mean {row['mean']:.5f} max {row['max']:.5f} "
            f"min {row['min']:.5f}  median {row['median_ms']:8.2f} ms  expanded {row['median_expanded']:8.0f}"
            f"  invalid {invalid}",
            flush=True,
        )
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planners", default="theta-star", help="comma list (default theta-star; also astar)")
    ap.add_argument("--maps", default=",".join(MAPS), help=f"comma list (default {','.join(MAPS)})")
    ap.add_argument("--queries", type=int, default=None, help="the first N queries of each map (default all)")
    ap.add_argument("--collision", default="gppc", choices=["gppc", "touch"], help="the rule (default gppc)")
    args = ap.parse_args(argv)
    if not ANYANGLE.exists():
        print(f"{ANYANGLE} not found: nothing to measure")
        return 0
    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    for p in planners:  # the corner-mode kernels, so that no query's time includes loading them
        bcaco.get_planner(p).warmup_corners()
    rows = []
    for name in (m.strip() for m in args.maps.split(",") if m.strip()):
        rows += run_map(name, planners, args.queries, args.collision)
    theta = [r for r in rows if r["planner"] == "theta-star"]
    if theta and args.collision == "gppc":
        ok = all(r["mean"] <= TARGET and r["invalid"] == 0 for r in theta)
        print(f"theta-star mean ≤ {TARGET} × ANYA on every map, every path valid: {'yes' if ok else 'NO'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
