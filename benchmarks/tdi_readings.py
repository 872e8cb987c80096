"""TDI-MSACO's readings side by side (weight, update, tabu), beside aco, iaco and bc-aco.

    .venv/bin/python benchmarks/tdi_readings.py [--runs 10] [--maps g20_classic,g30_pso] [--repeats 1]

Default runs (50 iterations x 50 ants) on the paper's bundled maps, touch rule, the source's start and
goal, seeds 0..runs-1. For each config: mean and worst best length and their ratio to bc-aco's mean, the
mean stable iteration, the median planning time (``time_s``, the fastest of ``--repeats`` identical runs),
lost ants and walk steps per run, and in how many runs the answer is the pointer path.
"""

from __future__ import annotations

import argparse
import itertools

import numpy as np

import bcaco
from _timing import median_ms, seeded_runs
from bcaco.maps import literature_info

READINGS = [
    {"weight": w, "update": u, "tabu": t}
    for w, u, t in itertools.product(("sum", "product"), ("iteration", "ant"), (False, True))
]
PEERS = [("bc-aco", {}), ("aco", {}), ("iaco", {})]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--maps", default="g20_classic,g30_pso", help="bundled literature maps, comma-separated")
    ap.add_argument("--repeats", type=int, default=1, help="identical runs per seed; the fastest is timed")
    args = ap.parse_args(argv)
    configs = PEERS + [("tdi-msaco", r) for r in READINGS]
    for name in args.maps.split(","):
        info = literature_info(name)
        grid = bcaco.maps.literature(name)
        exact = bcaco.plan(grid, info.start, info.goal, planner="exact", collision="touch").length
        print(f"{name} {grid.height}x{grid.width}, touch, {info.start} -> {info.goal}, {args.runs} runs "
              f"each; exact {exact:.4f}")  # fmt: skip
        print(f"{'config':<44}{'mean':>9}{'worst':>9}{'/bc-aco':>9}{'stable':>8}{'ms':>8}{'lost':>7}"
              f"{'steps':>9}{'ptr':>5}")  # fmt: skip
        reference = None
        for planner, params in configs:
            runs, times = seeded_runs(grid, info.start, info.goal, planner, args.runs, args.repeats, **params)
            lengths = np.array([r.length for r in runs])
            if planner == "bc-aco":
                reference = lengths.mean()
            ratio = lengths.mean() / reference if reference else float("nan")
            label = planner + "".join(f" {k}={v}" for k, v in params.items())
            pointers = sum(r.stats.get("answer") == "pointers" for r in runs)
            print(
                f"{label:<44}{lengths.mean():>9.4f}{lengths.max():>9.4f}{ratio:>9.4f}"
                f"{np.mean([r.stable_iteration for r in runs]):>8.1f}{median_ms(times):>8.1f}"
                f"{np.mean([r.stats.get('lost_ants', 0) for r in runs]):>7.0f}"
                f"{np.mean([r.stats.get('steps', 0) for r in runs]):>9.0f}"
                f"{pointers if planner == 'tdi-msaco' else '':>5}",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
