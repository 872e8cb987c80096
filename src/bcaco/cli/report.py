"""``bcaco report``: Table II, figures and an HTML page from a results database (:mod:`bcaco.bench.report`).

::

    bcaco report results.sqlite [--out DIR]
"""

from __future__ import annotations

import argparse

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
    p.add_argument("--out", default="report", metavar="DIR", help="output folder (default: report)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``bcaco report``: returns the exit code (0)."""
    out = write_report(args.db, args.out)
    print(
        f"{out['table']}\n{out['index']}\n{len(out['figures'])} figures in {out['index'].parent / 'figures'}"
    )
    return EXIT_OK
