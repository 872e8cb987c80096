"""Cold start: a fresh ``bcaco plan`` process on the bundled map against a fresh ``import numba``.

Both commands run as new processes, alternated one of each in turn (a VM's speed drifts over seconds, which
two blocks timed apart would carry into their ratio), after one untimed run of each that fills numba's
kernel cache and Python's bytecode cache as a user's first run does. Each round keeps the fastest of
``--repeats`` runs of each command; the figure is the median over rounds of the ratio.

The children run without ``PYTHONDONTWRITEBYTECODE`` (a user's Python writes ``.pyc`` files; without them
every import compiles its module's source again, which is not what a user sees) and with
``BCACO_PROGRESS=0``.

    .venv/bin/python benchmarks/cold_start.py [--rounds 7] [--repeats 3] [--markdown]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

#: The bundled-map commands timed against a cold ``import numba``: the README's first CLI line, and the
#: same with the deterministic A* (no comparison run) and in corner mode.
COMMANDS = {
    "bc-aco (default), g20_classic": [
        "plan",
        "literature:g20_classic",
        "--start",
        "0,0",
        "--goal",
        "19,19",
        "--seed",
        "1",
        "--json",
        os.devnull,
    ],  # fmt: skip
    "astar, g20_classic": [
        "plan",
        "literature:g20_classic",
        "--start",
        "0,0",
        "--goal",
        "19,19",
        "--planner",
        "astar",
        "--json",
        os.devnull,
    ],  # fmt: skip
    "exact corners, g20_classic": [
        "plan",
        "literature:g20_classic",
        "--vertices",
        "corners",
        "--start-point",
        "0,0",
        "--goal-point",
        "20,20",
        "--planner",
        "exact",
        "--json",
        os.devnull,
    ],  # fmt: skip
}
NUMBA = [sys.executable, "-c", "import numba"]


def child_env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["BCACO_PROGRESS"] = "0"
    return env


def wall_s(cmd: list[str], env: dict[str, str]) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    return time.perf_counter() - t


def measure(rounds: int, repeats: int) -> dict[str, dict[str, float]]:
    env = child_env()
    cmds = {name: [sys.executable, "-m", "bcaco", *argv] for name, argv in COMMANDS.items()}
    for cmd in [NUMBA, *cmds.values()]:
        wall_s(cmd, env)  # fills numba's cache and the .pyc files
    out: dict[str, dict[str, float]] = {}
    for name, cmd in cmds.items():
        ratios, ours, theirs = [], [], []
        for _ in range(rounds):
            a = min(wall_s(NUMBA, env) for _ in range(repeats))
            b = min(wall_s(cmd, env) for _ in range(repeats))
            ratios.append(b / a)
            ours.append(b)
            theirs.append(a)
        out[name] = {
            "bcaco_s": statistics.median(ours),
            "numba_s": statistics.median(theirs),
            "ratio": statistics.median(ratios),
            "ratio_max": max(ratios),
        }
    return out


def markdown(rows: dict[str, dict[str, float]], rounds: int, repeats: int) -> str:
    lines = [
        f"`.venv/bin/python benchmarks/cold_start.py --rounds {rounds} --repeats {repeats}` "
        "(fresh processes, warm numba cache and .pyc files, alternated):",
        "",
        "| `bcaco plan` on the bundled map | bcaco plan | `import numba` | ratio (median) "
        "| ratio (worst round) |",
        "|---|---:|---:|---:|---:|",
    ]
    for name, r in rows.items():
        lines.append(
            f"| {name} | {1e3 * r['bcaco_s']:.0f} ms | {1e3 * r['numba_s']:.0f} ms | {r['ratio']:.2f} × | "
            f"{r['ratio_max']:.2f} × |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    print(markdown(measure(args.rounds, args.repeats), args.rounds, args.repeats))
    return 0


if __name__ == "__main__":
    sys.exit(main())
