"""``bcaco report``: Table II, figures and an HTML page from a results database (:mod:`bcaco.bench.report`).

::

    bcaco report results.sqlite [--out DIR]
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

from ..bench.report import write_report
from ..bench.store import DamagedRowWarning
from ..errors import InputError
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
    p.add_argument("--out", default="report", metavar="DIR", help="output folder (default: report)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``bcaco report``: returns the exit code (0). Damaged run rows are skipped, each named in a
    ``warning:`` line on stderr, and counted."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DamagedRowWarning)
        try:
            out = write_report(args.db, args.out)
        except OSError as exc:
            if exc.filename is None or not _inside(exc.filename, args.out):
                raise
            raise InputError(
                f"report folder {args.out}: cannot write {exc.filename} ({exc.strerror or exc})"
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
