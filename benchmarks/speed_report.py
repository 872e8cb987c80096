"""Regenerate the measured-speed section of docs/performance.md from the side-by-side benchmarks.

    .venv/bin/python benchmarks/speed_report.py [--against REV] [--quick] [--check]

Runs, each in its own process and each timing bcaco and its peer in one process, alternated:

* ``search_vs_tcod.py``: A* and Theta* against libtcod's A* on the 25 spread Berlin_1_256 queries;
* ``colony_vs_astar.py --vertices both``: BC-ACO with the paper's defaults against python-pathfinding's A*;
* ``cold_start.py``: a fresh ``bcaco plan`` process against a fresh ``import numba``;
* with ``--against REV``, ``compare_revisions.py REV HEAD``: the paper suite's planners, this revision
  against ``REV``, in alternating processes;

and writes their tables, with the command that made each, between the markers
``<!-- speed-report:begin -->`` and ``<!-- speed-report:end -->`` of docs/performance.md (``--check``
prints the section instead of writing it). ``--quick`` runs fewer repeats (for a smoke test, not for
figures). The Berlin parts need ../shared/data (docs/data.md); without it they are left out, saying so.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
PAGE = HERE.parent / "docs" / "performance.md"
BEGIN, END = "<!-- speed-report:begin -->", "<!-- speed-report:end -->"


def run(script: str, *args: str) -> str:
    """The markdown a benchmark script prints (its stdout), or a line saying why it is missing."""
    res = subprocess.run([sys.executable, str(HERE / script), *args], capture_output=True, text=True,
                         cwd=HERE.parent, env=dict(os.environ, BCACO_PROGRESS="0"))  # fmt: skip
    if res.returncode != 0:
        last = (res.stderr.strip().splitlines() or ["(no message)"])[-1]
        return f"`{script}` did not run here: {last}"
    return res.stdout.strip()


def load() -> str:
    try:
        return f"{os.getloadavg()[0]:.2f}"
    except OSError:
        return "unknown"


def section(args: argparse.Namespace) -> str:
    rep = ["--repeats", "2"] if args.quick else []
    parts = [
        BEGIN,
        "",
        "## Measured side by side (`benchmarks/speed_report.py`)",
        "",
        "Every figure here is a ratio of two things timed in one process, alternated, on this 2-core VM "
        f"(load average {load()} when the report started); the command that made each table is above it. "
        "Regenerate with `.venv/bin/python benchmarks/speed_report.py`.",
        "",
        "### A* and Theta* against libtcod",
        "",
        run("search_vs_tcod.py", *rep),
        "",
        "### BC-ACO against python-pathfinding's A*",
        "",
        run("colony_vs_astar.py", "--vertices", "both", *rep),
        "",
        "### Cold start",
        "",
        run("cold_start.py", *(["--rounds", "2"] if args.quick else [])),
    ]
    if args.against:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=HERE.parent, check=True).stdout.strip()  # fmt: skip
        runs = ["--rounds", "2", "--runs", "2"] if args.quick else []
        table = run("compare_revisions.py", args.against, head, *runs)
        parts += ["", "### Nothing slower elsewhere", "", table]
    parts += ["", END]
    return "\n".join(parts)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", help="a git revision to compare the paper suite's planners with")
    ap.add_argument("--quick", action="store_true", help="fewer repeats: a smoke test, not figures")
    ap.add_argument("--check", action="store_true", help="print the section, do not write the page")
    args = ap.parse_args(argv)
    text = section(args)
    if args.check:
        print(text)
        return 0
    page = PAGE.read_text(encoding="utf-8")
    if BEGIN not in page or END not in page:
        print(f"error: {PAGE} has no {BEGIN} ... {END} markers", file=sys.stderr)
        return 2
    before, rest = page.split(BEGIN, 1)
    after = rest.split(END, 1)[1]
    PAGE.write_text(before + text + after, encoding="utf-8")
    print(f"wrote the measured section of {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
