"""The four ACO planners side by side: planning time, length, stability and lost ants.

    .venv/bin/python benchmarks/aco_planners.py [--runs 30] [--map g20_classic]

Default runs (50 iterations x 50 ants) on a bundled literature map, touch rule, the source's start and
goal. ``time_s`` is planning time alone (kernels warmed up first), the fastest of 3 repeats of each
seeded run; medians / means over seeds 0..runs-1.
"""

from __future__ import annotations

import argparse

import numpy as np

import bcaco
from _timing import median_ms, seeded_runs
from bcaco.maps import literature_info

PLANNERS = [("aco", {}), ("iaco", {}), ("tdi-msaco", {}), ("tdi-msaco", {"step": 2}), ("bc-aco", {}),
            ("bc-aco", {"boost": "index"})]  # fmt: skip
TARGET_MS = {"aco": 30.0, "iaco": 30.0, "tdi-msaco": 30.0, "bc-aco": 20.0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=30)
    ap.add_argument("--map", default="g20_classic", help="bundled literature map (default g20_classic)")
    args = ap.parse_args(argv)
    info = literature_info(args.map)
    grid = bcaco.maps.literature(args.map)
    start, goal = info.start, info.goal
    exact = bcaco.plan(grid, start, goal, planner="exact", collision="touch").length
    astar = bcaco.plan(grid, start, goal, planner="astar", collision="touch").length
    print(
        f"{args.map} {grid.height}x{grid.width}, touch, {start} -> {goal}, {args.runs} runs each; "
        f"8-neighbour optimum {astar:.4f}, exact {exact:.4f}"
    )
    print(f"{'planner':<22}{'median ms':>10}{'target':>8}{'best':>9}{'mean':>9}{'sd':>7}{'stable':>8}"
          f"{'lost/run':>10}")  # fmt: skip
    for name, params in PLANNERS:
        runs, times = seeded_runs(grid, start, goal, name, args.runs, **params)
        lengths = np.array([r.length for r in runs])
        label = name + "".join(f" {k}={v}" for k, v in params.items())
        target = f"{TARGET_MS[name]:.0f}" if not params or name == "tdi-msaco" else ""
        print(
            f"{label:<22}{median_ms(times):>10.2f}{target:>8}"
            f"{lengths.min():>9.4f}{lengths.mean():>9.4f}{lengths.std():>7.3f}"
            f"{np.mean([r.stable_iteration for r in runs]):>8.1f}"
            f"{np.mean([r.stats.get('lost_ants', 0) for r in runs]):>10.1f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
