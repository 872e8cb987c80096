"""BC-ACO on MovingAI maps: quality against theta-star, success, time per query.

::

    .venv/bin/python benchmarks/bcaco_maps.py                     # Berlin_1_256, lak303d, 20 queries each
    .venv/bin/python benchmarks/bcaco_maps.py --maps maze512-2-5,random512-20-0 --queries 20
    .venv/bin/python benchmarks/bcaco_maps.py --maps maze-32-32-2 --all   # every query of the .scen

MAPF maps (``mapf/NAME``): ``spread_queries`` of the ``-even-1.scen`` (the longest included); any-angle maps
(``anyangle/maps/NAME.map``): one query from each of ``--queries`` buckets spread over the buckets. Rule
``strict``, seed 0, default parameters (``--param KEY=VALUE`` to change). Prints one line per query and a
summary per map: solved, mean / worst length over theta-star's, median and max ``time_s``.
"""

from __future__ import annotations

import argparse
import functools
import os
import statistics
import sys

import numpy as np

import bcaco
from _maps import DATA, spread_queries
from bcaco.geometry import path_is_free

print = functools.partial(print, flush=True)  # noqa: A001  (progress lines as they come)


def queries_of(name: str, n: int, every: bool):
    mapf = DATA / "movingai" / "mapf" / name
    if mapf.is_dir():
        grid = bcaco.load_map(mapf / f"{name}.map")
        qs = bcaco.maps.read_scen(mapf / f"{name}-even-1.scen")
        return grid, qs if every else spread_queries(qs, n)
    any_angle = DATA / "movingai" / "anyangle"
    grid = bcaco.load_map(any_angle / "maps" / f"{name}.map")
    qs = bcaco.maps.read_scen(any_angle / "scen" / f"{name}.map.scen")
    if every:
        return grid, qs
    buckets = sorted({q.bucket for q in qs})
    picks = np.unique(np.round(np.linspace(0, len(buckets) - 1, n)).astype(int))
    return grid, [next(q for q in qs if q.bucket == buckets[i]) for i in picks]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", default="Berlin_1_256,lak303d")
    ap.add_argument("--queries", type=int, default=20)
    ap.add_argument("--all", action="store_true", help="every query of the .scen")
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument(
        "--baseline",
        action="append",
        default=None,
        metavar="KEY=VALUE",
        help="also run this configuration on every query, interleaved (e.g. the one-way reading: "
        "--baseline walkback=false --baseline backtrack=none)",
    )
    args = ap.parse_args(argv)
    configs = {"bc-aco": dict(p.split("=", 1) for p in args.param)}
    if args.baseline is not None:
        configs["baseline"] = dict(p.split("=", 1) for p in args.baseline)
    print(f"load average {os.getloadavg()[0]:.2f}, configs {configs}", flush=True)
    for name in args.maps.split(","):
        grid, qs = queries_of(name, args.queries, args.all)
        stats = {k: ([], [], 0) for k in configs}
        for q in qs:
            theta = bcaco.plan(grid, q.start, q.goal, planner="theta-star", collision="strict")
            for label, params in configs.items():
                ratios, times, _ = stats[label]
                r = bcaco.plan(grid, q.start, q.goal, seed=0, collision="strict", **params)
                ok = bool(r) and path_is_free(grid.occupancy, r.path, "strict")
                stats[label] = (ratios, times, stats[label][2] + (not ok))
                times.append(r.time_s)
                if ok:
                    ratios.append(r.length / theta.length)
                ratio = ratios[-1] if ok else float("nan")
                print(f"  {name} bucket {q.bucket:>4} {label}: {r.status} {ratio:.4f}, {r.time_s:.2f} s")
        for label, (ratios, times, bad) in stats.items():
            print(
                f"{name} {label}: {len(qs) - bad}/{len(qs)} solved and valid; length / theta-star mean "
                f"{statistics.fmean(ratios):.4f}, worst {max(ratios):.4f}; time_s median "
                f"{statistics.median(times):.3f} s, max {max(times):.2f} s; load {os.getloadavg()[0]:.2f}",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
