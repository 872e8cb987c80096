"""Two revisions of bcaco side by side: the paper suite's planners, run for run, in alternating processes.

    .venv/bin/python benchmarks/compare_revisions.py OLD [NEW] [--rounds 6] [--runs 10]

``OLD`` and ``NEW`` (default: the work tree) are git revisions; each is checked out into a temporary
worktree and imported from there (``PYTHONPATH``), so both run in this venv with their own numba cache
(bcaco keys it on its sources). One round runs one child process per revision, in turn (old, new, then
new, old in the next round: a VM's speed drifts over seconds, which two blocks timed apart would carry
into their ratio); a child times, for each planner of the paper suite with the paper's defaults and on
both paper maps (``g20_classic`` 0,0 → 19,19; ``g30_pso`` corner to corner; ``touch``), seeds
``0..runs-1``, each run the fastest of 3 repeats, and reports the sum of those times. The figure per
planner is the median over rounds of new / old.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PLANNERS = ["aco", "iaco", "tdi-msaco", "bc-aco", "theta-star", "astar"]

CHILD = r"""
import json, sys
import bcaco
from bcaco.maps import literature_info
runs = int(sys.argv[1])
out = {}
for name in sys.argv[2:]:
    total = 0.0
    for m in ("g20_classic", "g30_pso"):
        info = literature_info(m)
        grid = bcaco.maps.literature(m)
        start, goal = info.start, info.goal
        bcaco.plan(grid, start, goal, planner=name, seed=0, collision="touch")  # warm-up
        for seed in range(runs):
            total += min(bcaco.plan(grid, start, goal, planner=name, seed=seed, collision="touch").time_s
                         for _ in range(3))
    out[name] = total
print(json.dumps(out))
"""


def checkout(rev: str, where: Path) -> Path:
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(where), rev], check=True)
    return where


def child(src: Path, runs: int) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=str(src / "src"), BCACO_PROGRESS="0")
    res = subprocess.run([sys.executable, "-c", CHILD, str(runs), *PLANNERS], env=env, check=True,
                         capture_output=True, text=True)  # fmt: skip
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new", nargs="?", help="a revision (default: this work tree)")
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--runs", type=int, default=10)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="bcaco-revisions-") as tmp:
        trees = {"old": checkout(args.old, Path(tmp) / "old")}
        trees["new"] = checkout(args.new, Path(tmp) / "new") if args.new else ROOT
        try:
            for tree in trees.values():
                child(tree, 1)  # compiles each revision's kernels into its own cache
            ratios: dict[str, list[float]] = {p: [] for p in PLANNERS}
            for r in range(args.rounds):
                order = ["old", "new"] if r % 2 == 0 else ["new", "old"]
                got = {side: child(trees[side], args.runs) for side in order}
                for p in PLANNERS:
                    ratios[p].append(got["new"][p] / got["old"][p])
                line = ", ".join(f"{p} {ratios[p][-1]:.3f}" for p in PLANNERS)
                print(f"round {r + 1}/{args.rounds}: {line}", file=sys.stderr, flush=True)
        finally:
            for tree in trees.values():
                if tree != ROOT:
                    subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)])
    new = args.new or "the work tree"
    print(
        f"`.venv/bin/python benchmarks/compare_revisions.py {args.old}{' ' + args.new if args.new else ''} "
        f"--rounds {args.rounds} --runs {args.runs}`: {new} / {args.old}, paper maps, touch, paper defaults"
    )
    print()
    print("| planner | new / old, median of rounds | min | max |")
    print("|---|---:|---:|---:|")
    for p in PLANNERS:
        v = ratios[p]
        print(f"| {p} | {statistics.median(v):.3f} × | {min(v):.3f} × | {max(v):.3f} × |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
