"""``bcaco demo``: BC-ACO on the classic 20×20 map, next to the exact optima and the paper's Table II.

Uses only data bundled with the package (``literature:g20_classic``, start (0,0), goal (19,19),
``collision="touch"`` as in the paper's MATLAB setting), so it runs from an installed wheel anywhere.
Writes ``bcaco_g20_classic.png`` and ``bcaco_g20_classic.json`` into the output directory.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any, TextIO

from .. import api
from ..errors import InputError
from ..maps.bundled import literature, literature_info
from ..planners.base import PLANNERS, get_planner
from ..results import result_to_dict, write_json
from ..viz.plotting import save_plot
from . import common

MAP_NAME = "g20_classic"
#: Paper Table II, 20x20 rows: (method, best length, variance, sd, stable iteration, nodes, time_s).
PAPER_TABLE2_20 = (
    ("ACO", 35.2132, 0.5917, 0.7692, 35, 30, 7.61),
    ("IACO", 34.3848, 1.3271, 1.1520, 32, 30, 2.94),
    ("TDI-MSACO", 31.2163, 0.1145, 0.3384, 12, 18, 3.15),
    ("BC-ACO", 30.9300, 0.0009, 0.0301, 6, 9, 1.69),
)
WHY_BELOW_EXACT = (
    "note: the paper's any-angle lengths (BC-ACO 30.93, TDI-MSACO 31.22) are below the exact "
    "centre-to-centre optimum {exact:.4f}, which no path between cell centres can beat under exact "
    "collision checking on this map: its line-of-sight test was presumably looser (SPEC §6). "
    "Compare relative claims, not absolute lengths."
)


def run_demo(
    out_dir: str | os.PathLike = "out/demo",
    seed: int = 0,
    planner: str = "bc-aco",
    stream: TextIO | None = None,
) -> dict[str, Any]:
    """Run the demo, print its table to ``stream`` (stdout) and write the figure and JSON into ``out_dir``.

    Returns ``{"ok", "result", "references", "json", "plot"}``. ``planner`` exists so the demo can be
    exercised with another planner; the demo proper is BC-ACO.
    """
    out = stream or sys.stdout
    info = literature_info(MAP_NAME)
    grid = literature(MAP_NAME)
    collision = info.collision
    get_planner(planner)  # unknown planner: InputError before any work
    out_path = Path(out_dir)
    try:
        out_path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create output directory {out_path}: {exc.strerror or exc}") from None

    def run(name: str, s: int | None):
        return api.plan(grid, info.start, info.goal, planner=name, seed=s, collision=collision)

    common.warm_kernels([planner, *(n for n in ("exact", "astar") if n in PLANNERS)])  # says so when cold

    result = run(planner, seed)
    refs = {}
    for name in ("exact", "astar"):
        if name in PLANNERS and name != planner:
            refs[name] = run(name, None)
    exact = refs["exact"].length if "exact" in refs else info.exact_tlbr[collision]
    octile = refs["astar"].length if "astar" in refs else info.astar_tlbr[collision]

    p = print
    p(
        f"BC-ACO demo: literature:{MAP_NAME} ({grid.size_text}), start {info.start}, "
        f"goal {info.goal}, collision={collision}",
        file=out,
    )
    p("", file=out)
    p(f"{'run':<26} {'length':>9} {'/exact':>7} {'nodes':>6} {'stable':>7} {'time_s':>8}", file=out)
    rows = [(f"{result.planner} (seed {result.seed})" if result.seed is not None else result.planner, result)]
    rows += [(f"{n} (reference)", r) for n, r in refs.items()]
    for label, r in rows:
        ratio = r.length / exact if r.success else float("nan")
        cols = f"{r.length:>9.4f} {ratio:>7.4f} {r.nodes:>6} {r.stable_iteration:>7} {r.time_s:>8.4f}"
        p(f"{label:<26} {cols}", file=out)
    p("", file=out)
    how = {n: "computed" if n in refs else "bundled reference" for n in ("exact", "astar")}
    lines = [
        ("exact any-angle optimum (centre to centre)", f"{exact:.4f} ({how['exact']})"),
        ("8-neighbour optimum", f"{octile:.4f} ({how['astar']})"),
        ("ratio exact / 8-neighbour", f"{exact / octile:.4f}"),
    ]
    if result.success:
        lines.append((f"ratio {result.planner} / exact", f"{result.length / exact:.4f}"))
        lines.append((f"ratio {result.planner} / 8-neighbour", f"{result.length / octile:.4f}"))
    for label, value in lines:
        p(f"{label:<44}{value}", file=out)
    if not result.success:
        p(f"{result.planner} found no path: {result.message}", file=out)
    p("", file=out)
    p("Paper, Table II, 20x20 map (its own collision test):", file=out)
    p(f"{'method':<10} {'length':>8} {'var':>7} {'sd':>7} {'iters':>6} {'nodes':>6} {'time_s':>7}", file=out)
    for m, length, var, sd, iters, nodes, t in PAPER_TABLE2_20:
        p(f"{m:<10} {length:>8.4f} {var:>7.4f} {sd:>7.4f} {iters:>6} {nodes:>6} {t:>7.2f}", file=out)
    p(WHY_BELOW_EXACT.format(exact=exact), file=out)
    p("", file=out)

    stem = f"bcaco_{MAP_NAME}"
    json_path = out_path / f"{stem}.json"
    write_json(json_path, result_to_dict(result, grid))
    overlay = [result, *refs.values()]
    title = (
        f"{result.planner} on {MAP_NAME}: length {result.length:.4f}, {result.nodes} nodes"
        if result.success
        else f"{result.planner} on {MAP_NAME}: no path"
    )
    plot_path = save_plot(out_path / f"{stem}.png", grid, overlay, title=title)
    p(f"wrote {plot_path}", file=out)
    p(f"wrote {json_path}", file=out)
    return {"ok": result.success, "result": result, "references": refs, "json": json_path, "plot": plot_path}


def add_parser(subparsers) -> None:
    """Register ``bcaco demo`` on ``subparsers``."""
    p = subparsers.add_parser(
        "demo",
        help="run BC-ACO on the classic 20x20 map and compare with the paper",
        description="Run BC-ACO on the bundled 20x20 literature map (literature:g20_classic), "
        "compare with the exact and 8-neighbour optima and the paper's Table II, and write a "
        "figure and the JSON result.",
    )
    p.add_argument("--out", default="out/demo", metavar="DIR", help="output directory (default: out/demo)")
    p.add_argument(
        "--seed", type=common.seed, default=0, metavar="N", help="seed of the BC-ACO run (default: 0)"
    )
    p.add_argument("--planner", default="bc-aco", metavar="NAME", help=argparse.SUPPRESS)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``bcaco demo``: returns the exit code (0 when the run found a path)."""
    summary = run_demo(args.out, seed=args.seed, planner=args.planner)
    return common.EXIT_OK if summary["ok"] else common.EXIT_FAILED
