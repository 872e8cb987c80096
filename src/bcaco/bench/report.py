"""The report: reads a results database (never runs anything) and writes Table II, figures and a page.

``write_report(db, out)`` writes into ``out``:

``table.md``
    Table II's layout (SPEC §4), one row per (map, planner config): best ("optimal") length, mean,
    variance and standard deviation of the final lengths, stable iteration (mean over runs, and that of
    the best run), nodes of the best path, mean run time and time to the stable iteration, the
    improvement over ACO, the success rate and the length ratio to the reference. BC-ACO ablation
    variants get a second table.
``figures/*.png``
    ``convergence_<map>.png`` (Fig. 6: mean best-so-far per iteration and stable-iteration box plots),
    ``paths_<map>.png`` (Figs. 7–8: the best path of every planner), ``ablation_<map>.png`` (convergence
    of the BC-ACO variants), ``stable_adaptive_vs_conventional.png`` (Fig. 3) and ``runtime.png``
    (Fig. 13: mean run time per planner and map).
``index.html``
    One self-contained page (inline CSS, no scripts, relative image links) with the tables and figures.

The statistics are :mod:`.summary` (its docstring has the definitions), the figures
:mod:`bcaco.viz.report_figures`, the markdown and HTML :mod:`.render`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..viz.report_figures import make_figures
from .render import render_html, render_markdown
from .store import Store
from .summary import load


def write_report(db: str | os.PathLike, out: str | os.PathLike) -> dict[str, Any]:
    """Write ``table.md``, ``figures/*.png`` and ``index.html`` for the database ``db`` into ``out``."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"report folder {out} is a file")
    with Store(db, readonly=True) as store:
        data = load(store)
    if not data.runs:
        raise InputError(f"{db}: no runs stored; run 'bcaco bench' first")
    out.mkdir(parents=True, exist_ok=True)
    figures = make_figures(data, out)
    (out / "table.md").write_text(render_markdown(data, figures), encoding="utf-8")
    (out / "index.html").write_text(render_html(data, figures), encoding="utf-8")
    return {
        "table": out / "table.md",
        "index": out / "index.html",
        "figures": [out / rel for items in figures.values() for rel, _ in items],
        "rows": data.rows,
    }
