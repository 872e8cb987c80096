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
    One self-contained page (inline CSS, relative image links) with the tables and figures, and for each
    map up to :data:`ANIMATION_MAX_SIDE` cells a side the convergence animation of its best BC-ACO run
    (matplotlib's JavaScript player with its frames embedded, in an ``<iframe srcdoc>``: it plays offline;
    centre mode only). The database holds no walks, so that run is planned again from its seed with
    ``record="walks"`` (:func:`replay`); the replay is used only when its path is the stored one.

The statistics are :mod:`.summary` (its docstring has the definitions), the figures
:mod:`bcaco.viz.report_figures`, the markdown and HTML :mod:`.render`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ..api import plan
from ..errors import InputError
from ..planners.base import get_planner
from ..planners.result import PlanResult
from ..viz.animate import animate, to_jshtml
from ..viz.report_figures import make_figures
from .render import render_html, render_markdown
from .store import Store
from .summary import ReportData, Row, load

#: Largest map side (cells) whose best BC-ACO run the page animates, the animation's frames (sampled
#: evenly over the iterations) and its resolution: together they keep a page of three maps near 3-4 MB
#: (50 frames at 72 dpi made it 17 MB).
ANIMATION_MAX_SIDE = 64
ANIMATION_FRAMES = 16
ANIMATION_DPI = 48


def replay(data: ReportData, m: dict, row: Row) -> PlanResult | None:
    """The best run of ``row`` on map ``m`` planned again from its seed with ``record="walks"``; None when
    it does not reproduce the stored path (another bcaco version made it)."""
    run = next(r for r in data.runs if r["id"] == row.best_run_id)
    grid = data.grid(m)
    params = {
        k: v for k, v in row.params.items() if k in {s.name for s in get_planner(row.planner).Params.specs()}
    }
    res = plan(
        grid, (m["start_row"], m["start_col"]), (m["goal_row"], m["goal_col"]), planner=row.planner,
        seed=run["seed"], collision=m["rule"], record="walks", memory_limit=None, **params,
    )  # fmt: skip
    return res if [tuple(c) for c in res.path] == [tuple(c) for c in run["path"]] else None


def make_animations(data: ReportData) -> dict[str, tuple[str, str]]:
    """``{map title: (player HTML, caption)}``: the best BC-ACO run of every centre-mode map of at most
    :data:`ANIMATION_MAX_SIDE` cells a side (see :func:`replay`)."""
    out: dict[str, tuple[str, str]] = {}
    for m in data.maps:
        if data.is_scenario(m) or max(m["height"], m["width"]) > ANIMATION_MAX_SIDE:
            continue
        if m.get("vertices", "centres") != "centres":  # replay plans between the map's cells, in centre mode
            continue
        rows = [r for r in data.rows if r.map_id == m["id"] and r.planner == "bc-aco" and not r.ablation]
        rows = [r for r in rows if r.best_run_id is not None and r.best_length is not None]
        if not rows:
            continue
        best = min(rows, key=lambda r: (r.best_length, r.config_id))
        run = next(r for r in data.runs if r["id"] == best.best_run_id)
        if (run.get("stats") or {}).get("stopped"):  # cut by a time limit: a replay would not stop there
            continue
        res = replay(data, m, best)
        if res is None:
            continue
        anim = animate(res, data.grid(m), max_frames=ANIMATION_FRAMES, dpi=ANIMATION_DPI)
        caption = (
            f"{data.title(m)}: {best.label}, seed {res.seed} (its best run, length {res.length:.4f}), "
            f"{len(anim.frames)} iterations"
        )
        out[data.title(m)] = (to_jshtml(anim), caption)
    return out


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
    animations = make_animations(data)
    (out / "table.md").write_text(render_markdown(data, figures), encoding="utf-8")
    (out / "index.html").write_text(render_html(data, figures, animations), encoding="utf-8")
    return {
        "table": out / "table.md",
        "index": out / "index.html",
        "figures": [out / rel for items in figures.values() for rel, _ in items],
        "rows": data.rows,
        "animations": list(animations),
    }
