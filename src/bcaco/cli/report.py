"""``bcaco report``: Table II, figures and an HTML page from a results database (:mod:`bcaco.bench.report`).

::

    bcaco report results.sqlite [--out DIR] [--plannerarena ARENA.db]
"""

from __future__ import annotations

import argparse

from ..bench.plannerarena import write_plannerarena
from ..bench.report import write_report
from .common import EXIT_OK


def add_parser(subparsers) -> None:
    """Register ``bcaco report`` on ``subparsers``."""
    p = subparsers.add_parser(
        "report",
        help="write Table II, figures and an HTML page from a results database",
        description="Read a results database written by 'bcaco bench' and write table.md, figures/*.png "
        "and index.html into DIR. Nothing is run.",
    )
    p.add_argument("db", metavar="DB", help="results database (SQLite)")
    p.add_argument(
        "--out", default=None, metavar="DIR", help="output folder (default: report; none with --plannerarena)"
    )
    add_export_options(p)
    p.set_defaults(func=run)


def add_export_options(p: argparse.ArgumentParser) -> None:
    """``--plannerarena`` (issue 14)."""
    p.add_argument(
        "--plannerarena",
        metavar="ARENA.db",
        default=None,
        help="also (or, without --out, only) export the runs in OMPL's benchmark database schema for "
        "Planner Arena (plannerarena.org): one experiment per problem; replaces ARENA.db",
    )


def run(args: argparse.Namespace) -> int:
    """``bcaco report``: returns the exit code (0)."""
    if args.plannerarena:
        counts = write_plannerarena(args.db, args.plannerarena)
        print(
            f"{args.plannerarena}: Planner Arena database, {counts['experiments']} experiments, "
            f"{counts['plannerConfigs']} planner configs, {counts['runs']} runs, {counts['progress']} "
            "progress samples"
        )
        if args.out is None:
            return EXIT_OK
    out = write_report(args.db, args.out or "report")
    print(
        f"{out['table']}\n{out['index']}\n{len(out['figures'])} figures in {out['index'].parent / 'figures'}"
    )
    return EXIT_OK
