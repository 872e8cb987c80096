"""Corner mode against the published any-angle optima: "exact" and "bc-aco" on the MovingAI any-angle maps.

    .venv/bin/python benchmarks/anyangle.py [--maps AR0500SR,...] [--bcaco-queries 30] [--seeds 5]
                                            [--no-exact] [--no-bcaco] [--growth]

Data: ``../shared/data/movingai/anyangle`` (its README: four maps, 200 queries each; ANYA's and Polyanya's
published lengths and times). The GPPC convention: a scen's ``(x, y)`` is the lattice point ``(x, y)``,
``bcaco.Point(x, y)``; rule ``gppc``. Every path is checked with the exact validator
(``bcaco.validate_points``).

* **exact** on every query: how many lengths equal ANYA's and Polyanya's within 1e-6 relative, the rows where
  they differ with all three lengths, the median query time (``time_s``, the graph kept from the first
  query) beside Polyanya's published median × 10 (the target), and the graph's preprocessing time.
* **bc-aco**, default parameters, seeds ``0..S-1`` on ``Q`` queries per map spread evenly over the range
  of published lengths: mean and max ratio to ANYA's length, invalid paths, median time.
* **the paper's 20×20 map**, (0,0)→(19,19) from centre to centre under ``touch``: exact's length (SPEC §6:
  28.5173) and how many of bc-aco's seeds reach it within 1e-6.
* ``--growth``: exact's median query time and preprocessing time on seeded random maps of density 0.2 at
  sides 256, 512 and 1024 (20 queries each between random free lattice points).

Timings are of this 2-core machine and vary with its load; the published ones are of another machine and
another language (Java ANYA, C++ Polyanya).
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import bcaco
from bcaco import Point
from bcaco.maps import read_movingai_map
from bcaco.maps.synthetic import random_map

ROOT = Path(__file__).resolve().parents[2] / "shared" / "data" / "movingai" / "anyangle"
MAPS = ("AR0500SR", "maze512-2-5", "random512-20-0", "Milan_1_1024")
BCACO_MAPS = ("AR0500SR", "maze512-2-5", "random512-20-0")


def load(name: str):
    """(grid, queries [(sx, sy, gx, gy)], ANYA lengths, Polyanya lengths, Polyanya times µs)."""
    grid = read_movingai_map(ROOT / "maps" / f"{name}.map")
    rows = (ROOT / "scen" / f"{name}.map.scen").read_text().splitlines()[1:]
    queries = [tuple(int(v) for v in r.split("\t")[4:8]) for r in rows]
    with open(ROOT / "results" / f"anya_{name}_result.csv", newline="") as f:
        anya = [float(r["length"]) for r in csv.DictReader(f, delimiter=";")]
    with open(ROOT / "results" / f"polyanya_{name}_result.csv", newline="") as f:
        poly_rows = list(csv.DictReader(f, delimiter=";"))
    poly = [float(r["length"]) for r in poly_rows]
    poly_t = [float(r["time"]) for r in poly_rows]
    return grid, queries, anya, poly, poly_t


def plan(grid, q, planner: str = "exact", seed: int | None = None):
    sx, sy, gx, gy = q
    return bcaco.plan(
        grid, Point(sx, sy), Point(gx, gy), planner=planner, collision="gppc", vertices="corners", seed=seed,
        memory_limit=None,
    )  # fmt: skip


def valid(grid, r) -> bool:
    return bool(r) and bcaco.validate_points(grid.occupancy, r.points, "gppc") is None


def exact_section(names) -> None:
    print("== exact, corner mode, gppc: every query against the published optima ==")
    print(f"{'map':<16} {'queries':>7} {'=ANYA':>6} {'=Polyanya':>9} {'invalid':>7} {'median ms':>9} "
          f"{'target ms':>9} {'preprocess s':>12}")  # fmt: skip
    for name in names:
        grid, queries, anya, poly, poly_t = load(name)
        first = plan(grid, queries[0])  # builds and keeps the map's corner graph
        pre = first.stats["preprocess_s"]
        times, eq_a, eq_p, bad, differ = [], 0, 0, 0, []
        for i, q in enumerate(queries):
            r = first if i == 0 else plan(grid, q)
            times.append(r.time_s)
            ok_a = abs(r.length / anya[i] - 1) <= 1e-6
            ok_p = abs(r.length / poly[i] - 1) <= 1e-6
            eq_a += ok_a
            eq_p += ok_p
            bad += not valid(grid, r)
            if not (ok_a and ok_p):
                differ.append((i, r.length, anya[i], poly[i]))
        target = 10 * statistics.median(poly_t) / 1000
        median_ms = 1000 * statistics.median(times)
        print(f"{name:<16} {len(queries):>7} {eq_a:>6} {eq_p:>9} {bad:>7} {median_ms:>9.3f} {target:>9.2f} "
              f"{pre:>12.3f}", flush=True)  # fmt: skip
        for i, ours, a, p in differ:
            print(f"    row {i}: ours {ours:.6f}, ANYA {a:.6f}, Polyanya {p:.6f}")


def spread(anya: list[float], k: int) -> list[int]:
    order = sorted(range(len(anya)), key=lambda i: anya[i])
    return [order[round(j * (len(order) - 1) / max(k - 1, 1))] for j in range(k)]


def bcaco_section(names, k: int, seeds: int) -> None:
    print(f"\n== bc-aco, default parameters, corner mode, gppc: {k} queries a map, seeds 0..{seeds - 1} ==")
    print(f"{'map':<16} {'runs':>5} {'mean x ANYA':>11} {'max x ANYA':>10} {'invalid':>7} {'median s':>9}")
    for name in names:
        grid, queries, anya, _, _ = load(name)
        plan(grid, queries[0])  # the corner graph, built once (its time is not a bc-aco run's)
        ratios, times, bad = [], [], 0
        for i in spread(anya, k):
            for seed in range(seeds):
                r = plan(grid, queries[i], "bc-aco", seed)
                ratios.append(r.length / anya[i])
                times.append(r.time_s)
                bad += not valid(grid, r)
        print(f"{name:<16} {len(ratios):>5} {np.mean(ratios):>11.5f} {max(ratios):>10.5f} {bad:>7} "
              f"{statistics.median(times):>9.3f}", flush=True)  # fmt: skip


def paper_map_section(seeds: int) -> None:
    g20 = bcaco.maps.literature("g20_classic")
    ex = bcaco.plan(g20, (0, 0), (19, 19), planner="exact", collision="touch", vertices="corners")
    hits = 0
    lengths = []
    for seed in range(seeds):
        r = bcaco.plan(g20, (0, 0), (19, 19), seed=seed, collision="touch", vertices="corners")
        lengths.append(r.length)
        hits += abs(r.length - ex.length) <= 1e-6 * ex.length
    print("\n== the paper's 20x20 map, (0,0) -> (19,19), centre to centre, touch, corner mode ==")
    print(f"exact {ex.length:.4f} (SPEC: 28.5173; the paper's BC-ACO 30.93, TDI-MSACO 31.22); bc-aco reaches "
          f"it in {hits}/{seeds} seeds (lengths {', '.join(f'{v:.4f}' for v in lengths)})")  # fmt: skip


def growth_section() -> None:
    print("\n== exact in corner mode: cost against map size (random maps, density 0.2, gppc) ==")
    print(f"{'side':>5} {'corners':>8} {'edges':>9} {'preprocess s':>12} {'median query ms':>15}")
    rng = np.random.default_rng(0)
    for side in (256, 512, 1024):
        grid = random_map(side, 0.2, 1, collision="strict")
        occ = grid.occupancy
        free = np.argwhere(~occ)
        picks = free[rng.integers(0, len(free), size=(20, 2))]
        times, pre, r = [], None, None
        for (r0, c0), (r1, c1) in picks:
            r = bcaco.plan(grid, Point(int(c0), int(r0)), Point(int(c1), int(r1)), planner="exact",
                           collision="gppc", vertices="corners", memory_limit=None)  # fmt: skip
            pre = r.stats["preprocess_s"] if pre is None else pre
            times.append(r.time_s)
        print(f"{side:>5} {r.stats['graph_nodes']:>8} {r.stats['graph_edges']:>9} {pre:>12.3f} "
              f"{1000 * statistics.median(times[1:]):>15.3f}", flush=True)  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--maps", default=",".join(MAPS))
    ap.add_argument("--bcaco-queries", type=int, default=30)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--no-exact", action="store_true")
    ap.add_argument("--no-bcaco", action="store_true")
    ap.add_argument("--growth", action="store_true")
    args = ap.parse_args()
    if not ROOT.is_dir():
        sys.exit(
            f"the any-angle data is not at {ROOT} (../shared/data/movingai/anyangle beside the checkout)"
        )
    names = args.maps.split(",")
    for p in ("exact", "bc-aco"):
        bcaco.get_planner(p).warmup_corners()
    t0 = time.perf_counter()
    if not args.no_exact:
        exact_section(names)
    if not args.no_bcaco:
        bcaco_section([n for n in names if n in BCACO_MAPS], args.bcaco_queries, args.seeds)
    paper_map_section(args.seeds)
    if args.growth:
        growth_section()
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
