"""``bcaco report``: Table II, figures and an HTML page from a results database (:mod:`bcaco.bench.report`).

::

    bcaco report results.sqlite [--out DIR] [--plannerarena ARENA.db]
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

from ..bench.plannerarena import write_plannerarena
from ..bench.records import DamagedRowWarning
from ..bench.report import write_report
from ..errors import InputError
from ..files import check_output_folder
from .common import EXIT_OK, one_line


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
    """``--plannerarena``."""
    p.add_argument(
        "--plannerarena",
        metavar="ARENA.db",
        default=None,
        help="also (or, without --out, only) export the runs in OMPL's benchmark database schema for "
        "Planner Arena (plannerarena.org): one experiment per problem; replaces ARENA.db",
    )


def run(args: argparse.Namespace) -> int:
    """``bcaco report``: returns the exit code (0). Damaged run rows are skipped, each named in a
    ``warning:`` line on stderr, and counted."""
    if args.out is not None or not args.plannerarena:
        check_output_folder(args.out or "report", "report folder")
    if args.plannerarena:
        counts = write_plannerarena(args.db, args.plannerarena)
        print(
            f"{args.plannerarena}: Planner Arena database, {counts['experiments']} experiments, "
            f"{counts['plannerConfigs']} planner configs, {counts['runs']} runs, {counts['progress']} "
            "progress samples"
        )
        if args.out is None:
            return EXIT_OK
    folder = args.out or "report"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DamagedRowWarning)
        try:
            out = write_report(args.db, folder)
        except OSError as exc:
            if exc.filename is None or not _inside(exc.filename, folder):
                raise
            raise InputError(
                f"report folder {folder}: cannot write {exc.filename} ({exc.strerror or exc})"
            ) from None
    damaged = [w for w in caught if issubclass(w.category, DamagedRowWarning)]
    for w in damaged:
        print(f"warning: {one_line(w.message)}", file=sys.stderr)
    for w in caught:
        if w not in damaged:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    if damaged:
        n = len(damaged)
        print(f"{n} warning{'s' if n != 1 else ''}: {n} damaged run row{'s' if n != 1 else ''} skipped "
              "(the report is of the others)", file=sys.stderr)  # fmt: skip
    print(
        f"{out['table']}\n{out['index']}\n{len(out['figures'])} figures in {out['index'].parent / 'figures'}"
    )
    return EXIT_OK


def _inside(filename: str | bytes | os.PathLike, folder: str) -> bool:
    """Whether ``filename`` is ``folder`` or below it (an error of the output folder, not of the input)."""
    f, d = Path(os.fsdecode(filename)).absolute(), Path(folder).absolute()
    return f == d or d in f.parents
