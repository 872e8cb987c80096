"""What a bc-aco warm start buys (``bcaco.plan(..., warm_start=...)``), without ROS: on Berlin_1_256, a cold
run and a warm run from a start moved by a few cells (the previous run's indices), per seed.

    .venv/bin/python benchmarks/warm_start.py [--seeds 5] [--shift 3] [--patience 5]

The first run (seed 0) fills the candidate cache and gives the indices; then each seed runs cold from the
moved start and warm from it. Prints the medians of ``time_s`` and the lengths.
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

import bcaco

MAP = Path(__file__).resolve().parents[2] / "shared/data/movingai/mapf/Berlin_1_256/Berlin_1_256.map"
START, GOAL = (10, 10), (245, 240)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--shift", type=int, default=3, help="cells the start moves between the runs")
    ap.add_argument("--patience", type=int, default=0, help="bc-aco's patience (0: none, all iterations)")
    args = ap.parse_args()
    grid = bcaco.load_map(MAP)
    params = {"patience": args.patience} if args.patience else {}
    first = bcaco.plan(grid, START, GOAL, seed=0, warm_start=True, **params)
    moved = (START[0], START[1] + args.shift)
    cold, warm = [], []
    for seed in range(1, args.seeds + 1):
        c = bcaco.plan(grid, moved, GOAL, seed=seed, **params)
        w = bcaco.plan(grid, moved, GOAL, seed=seed, warm_start=first.warm_state, **params)
        assert w.stats["warm_start"] and bcaco.path_is_free(grid.occupancy, w.path)
        cold.append(c)
        warm.append(w)
    tc = statistics.median(r.time_s for r in cold)
    tw = statistics.median(r.time_s for r in warm)
    print(
        f"Berlin_1_256 {START} -> {GOAL}, start moved {args.shift} cells, {args.seeds} seeds, "
        f"{params or 'defaults'}"
    )
    print(
        f"cold: {tc * 1e3:.1f} ms, length {statistics.median(r.length for r in cold):.3f}, "
        f"iterations {statistics.median(r.iterations for r in cold):g}"
    )
    print(
        f"warm: {tw * 1e3:.1f} ms, length {statistics.median(r.length for r in warm):.3f}, "
        f"iterations {statistics.median(r.iterations for r in warm):g}"
    )
    print(f"warm / cold: {tw / tc:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
