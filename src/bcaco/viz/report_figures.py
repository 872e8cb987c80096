"""The benchmark report's figures (Figs. 3, 6–8, 13), drawn from a :class:`bcaco.bench.summary.ReportData`.

:func:`make_figures` writes every figure into ``out/figures`` and returns the sections the page and
``table.md`` list; :func:`bcaco.bench.report.write_report` calls it. Built on :func:`.plotting.new_figure`
(Agg, no pyplot, matplotlib loaded only when a figure is drawn). This module does not import
:mod:`bcaco.bench` at run time (bench calls viz, never the other way).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from .plotting import new_figure, plot_result

if TYPE_CHECKING:  # types only: viz must not import bench at run time (bench imports viz)
    from ..bench.summary import ReportData, Row

#: Box colours of Fig. 3 (the paper: brown = conventional, light green = adaptive).
FIG3_COLORS = {"conventional": "#a0522d", "adaptive": "#90ee90"}
PALETTE = (
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
    "#17becf", "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173",
)  # fmt: skip


def slug(text: str) -> str:
    s = re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_")
    return s or "map"


def _colors(data: ReportData) -> dict[int, str]:
    ids = sorted({r.config_id for r in data.rows})
    return {cid: PALETTE[k % len(PALETTE)] for k, cid in enumerate(ids)}


def _mean_curve(runs: list[dict], progress: Mapping[int, list]) -> tuple[list[int], list[float]]:
    sums: dict[int, list[float]] = {}
    for r in runs:
        for it, best, _t in progress.get(r["id"], ()):
            if best is not None:
                sums.setdefault(it, []).append(best)
    its = sorted(sums)
    return its, [sum(sums[i]) / len(sums[i]) for i in its]


#: A qualitative, colour-blind-safe palette (Okabe & Ito) for the curves of one figure, each config also
#: in its own line style, so that no two curves of a figure look alike.
CURVE_COLORS = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#D55E00", "#56B4E9", "#000000", "#F0E442")
CURVE_STYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 1)))


def curve_styles(rows: list[Row]) -> dict[int, tuple[str, object]]:
    """``{config_id: (colour, line style)}`` for the rows of one figure: distinct colours first, then line
    styles (the k-th row gets colour k mod 8 and style k mod 6)."""
    return {
        r.config_id: (CURVE_COLORS[k % len(CURVE_COLORS)], CURVE_STYLES[k % len(CURVE_STYLES)])
        for k, r in enumerate(rows)
    }


def fig_convergence(data: ReportData, m: dict, rows: list[Row], path: Path, title: str) -> bool:
    """Fig. 6: mean best-so-far per iteration (thick; the best run thin) and stable-iteration box plots."""
    rows = [r for r in rows if r.stochastic and r.successes]
    if not rows:
        return False
    styles = curve_styles(rows)
    colors = {cid: c for cid, (c, _) in styles.items()}
    fig = new_figure((11, 4.2))
    ax, bx = fig.subplots(1, 2, width_ratios=(1.35, 1))
    lo, hi = math.inf, -math.inf
    for r in rows:
        runs = data.runs_of(m["id"], r.config_id)
        its, curve = _mean_curve(runs, data.progress)
        ls = styles[r.config_id][1]
        ax.plot(its, curve, color=colors[r.config_id], ls=ls, lw=1.8, label=f"{r.label} (mean)")
        if curve:
            lo, hi = min(lo, min(curve)), max(hi, max(curve))
        best = data.progress.get(r.best_run_id, []) if r.best_run_id is not None else []
        pts = [(i, b) for i, b, _t in best if b is not None]
        if pts:
            ax.plot(*zip(*pts, strict=True), color=colors[r.config_id], lw=0.8, ls=ls, alpha=0.6)
    costs = bool(m.get("cost_weight"))
    ref = m.get("exact_cost") if costs else m["exact_length"]
    if ref is not None:
        ax.axhline(ref, color="black", lw=0.8, ls=":", label=f"exact {ref:.4f}")
    if math.isfinite(lo) and hi > lo:  # the mean curves set the scale (a best run's first value may not)
        if ref is not None:
            lo = min(lo, ref)
        pad = 0.04 * (hi - lo)
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlabel("iteration")
    ax.set_ylabel("best-so-far path cost" if costs else "best-so-far path length")
    ax.set_title(f"(a) {title}: convergence (mean of runs; thin: best run)", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    bp = bx.boxplot([r.stable_iterations for r in rows], patch_artist=True, widths=0.6)
    for patch, r in zip(bp["boxes"], rows, strict=True):
        patch.set_facecolor(colors[r.config_id])
        patch.set_alpha(0.75)
    bx.set_xticks(range(1, len(rows) + 1), [r.label for r in rows], fontsize=7, rotation=30, ha="right")
    bx.set_ylabel("stable iteration")
    bx.set_title("(b) stable iterations over runs", fontsize=9)
    bx.grid(alpha=0.3, axis="y")
    fig.savefig(path)
    return True


def fig_paths(data: ReportData, m: dict, rows: list[Row], path: Path) -> bool:
    """Figs. 7–8: the best path of every planner config on this map, one panel each."""
    rows = [r for r in rows if r.best_run_id is not None]
    if not rows:
        return False
    grid = data.grid(m)
    n = len(rows)
    cols = min(3, n)
    nrows = math.ceil(n / cols)
    side = 3.6 if max(grid.shape) <= 40 else 4.2
    fig = new_figure((cols * side, nrows * (side + 0.25)))
    axes = fig.subplots(nrows, cols, squeeze=False)
    run_by_id = {r["id"]: r for r in data.runs}
    start = (m["start_row"], m["start_col"])
    goal = (m["goal_row"], m["goal_col"])
    for k, r in enumerate(rows):
        ax = axes[k // cols][k % cols]
        run = run_by_id[r.best_run_id]
        item = {"path": [list(c) for c in run["path"]], "planner": r.label, "length": run["length"],
                "nodes": run["nodes"], "start": start, "goal": goal}  # fmt: skip
        cost = f", cost {run['cost']:.4f}" if m.get("cost_weight") and run.get("cost") is not None else ""
        costs = grid.cost if m.get("cost_weight") else None
        plot_result(grid, [item], ax=ax, title=f"({chr(97 + k)}) {r.label}\n{run['length']:.4f}{cost}, "
                    f"{run['nodes']} nodes", legend=False, start=start, goal=goal, costs=costs)  # fmt: skip
        if run.get("points"):  # corner mode: the polyline of real points (x, y), not cells
            xs, ys = zip(*run["points"], strict=True)
            ax.plot(xs, ys, "-o", color=PALETTE[0], lw=1.8, ms=3, zorder=5)
        ax.title.set_fontsize(9)
        ax.set_xlabel("")
        ax.set_ylabel("")
        ax.tick_params(labelsize=8)  # readable at the page's width
    for k in range(n, nrows * cols):
        axes[k // cols][k % cols].set_axis_off()
    fig.suptitle(f"{data.title(m)}: best path of each planner", fontsize=10)
    fig.savefig(path)
    return True


def _adaptive_pairs(rows: list[Row]) -> list[tuple[str, Row, Row]]:
    """(name, conventional, adaptive) for bc-aco configs that differ only in ``adaptive_ants``."""
    out = []
    bcs = [r for r in rows if r.planner == "bc-aco" and r.successes]
    for conv in bcs:
        if conv.params.get("adaptive_ants") is not False:
            continue
        want = dict(conv.params, adaptive_ants=True)
        ad = next((r for r in bcs if r.params == want), None)
        if ad is not None:
            out.append((f"boost={conv.params.get('boost')}", conv, ad))
    return out


def fig_adaptive(data: ReportData, path: Path) -> bool:
    """Fig. 3: stable-iteration box plots, conventional (brown) vs adaptive (light green) ant count."""
    panels = []
    for m in data.maps:
        pairs = _adaptive_pairs([r for r in data.rows if r.map_id == m["id"]])
        if pairs:
            panels.append((m, pairs))
    if not panels:
        return False
    fig = new_figure((3.4 * len(panels) + 0.6, 4.0))
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    for ax, (m, pairs) in zip(axes, panels, strict=True):
        series, colors, ticks = [], [], []
        for name, conv, ad in pairs:
            series += [conv.stable_iterations, ad.stable_iterations]
            colors += [FIG3_COLORS["conventional"], FIG3_COLORS["adaptive"]]
            short = name.replace("boost=", "")
            ticks += [
                f"{short}\nconventional\nmean {conv.stable_mean:.1f}",
                f"{short}\nadaptive\nmean {ad.stable_mean:.1f}",
            ]
        bp = ax.boxplot(series, patch_artist=True, widths=0.6, showmeans=True)
        for patch, c in zip(bp["boxes"], colors, strict=True):
            patch.set_facecolor(c)
        ax.set_xticks(range(1, len(series) + 1), ticks, fontsize=6.5)
        ax.set_title(data.title(m), fontsize=9)
        ax.set_ylabel("stable iteration")
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle("Stable iterations of BC-ACO (boost estimate / index): conventional ant count (M/2 per "
                 "population, brown) vs adaptive, eq. (1) (green); triangle = mean", fontsize=9)  # fmt: skip
    fig.savefig(path)
    return True


def fig_runtime(data: ReportData, path: Path) -> bool:
    """Fig. 13: mean run time (ms, log scale, ± sd) of every main planner config on each map (scenario
    queries left out: a panel per query does not scale to hundreds of them; the tables have their times)."""
    panels = [
        (m, [r for r in data.rows if r.map_id == m["id"] and not r.ablation and r.time_mean_s])
        for m in data.maps
        if not data.is_scenario(m)
    ]
    panels = [(m, rs) for m, rs in panels if rs]
    if not panels:
        return False
    colors = _colors(data)
    ncols = min(3, len(panels))
    nrows = math.ceil(len(panels) / ncols)
    fig = new_figure((4.3 * ncols, 3.8 * nrows))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for k, (m, rs) in enumerate(panels):
        ax = axes[k // ncols][k % ncols]
        y = list(range(len(rs)))
        ms = [1000 * (r.time_mean_s or 0.0) for r in rs]  # rows without a time are left out above
        err = [1000 * (r.time_sd_s or 0.0) for r in rs]
        lower = [min(e, 0.9 * v) for e, v in zip(err, ms, strict=True)]  # keep the bars on the log axis
        ax.barh(y, ms, xerr=[lower, err], color=[colors[r.config_id] for r in rs], alpha=0.85, capsize=2)
        ax.set_yticks(y, [r.label for r in rs], fontsize=7)
        ax.invert_yaxis()
        ax.set_xscale("log")
        ax.set_xlabel("mean run time (ms, log scale)")
        ax.set_title(data.title(m), fontsize=9)
        ax.grid(alpha=0.3, axis="x")
        for yy, v, e in zip(y, ms, err, strict=True):
            ax.text((v + e) * 1.08, yy, f"{v:.3g}", va="center", fontsize=6.5)
        ax.set_xlim(right=max(v + e for v, e in zip(ms, err, strict=True)) * 4)
    for k in range(len(panels), nrows * ncols):
        axes[k // ncols][k % ncols].set_axis_off()
    fig.suptitle("Planning time per run (time_s, mean ± sd over runs)", fontsize=10)
    fig.savefig(path)
    return True


#: Line styles cycled with the colours, so that curves stay apart in grey print too.
LINESTYLES = ("-", "--", "-.", ":")


def fig_buckets(data: ReportData, path: Path) -> bool:
    """Scenario benchmarks: per ``.scen`` file, mean length / reference and the share of queries solved,
    per bucket (bucket = the query's 8-neighbour optimum / 4, MovingAI's grouping), one line per config."""
    scens = data.buckets()
    if not scens:
        return False
    fig = new_figure((11, 3.4 * len(scens)))
    axes = fig.subplots(len(scens), 2, squeeze=False)
    for (scen, configs), (ax, bx) in zip(scens.items(), axes, strict=True):
        for k, (label, stats) in enumerate(configs.items()):
            color, style = PALETTE[k % len(PALETTE)], LINESTYLES[k % len(LINESTYLES)]
            xs = list(stats)
            ratios = [
                sum(b["ratios"]) / len(b["ratios"]) if b["ratios"] else math.nan for b in stats.values()
            ]
            solved = [b["solved"] / b["runs"] if b["runs"] else math.nan for b in stats.values()]
            ax.plot(xs, ratios, style, marker="o", ms=3, color=color, label=label)
            bx.plot(xs, solved, style, marker="o", ms=3, color=color, label=label)
        ax.set_title(f"{scen}: mean length / reference", fontsize=9)
        bx.set_title(f"{scen}: share of runs solved", fontsize=9)
        bx.set_ylim(-0.05, 1.05)
        for a in (ax, bx):
            a.set_xlabel("bucket")
            a.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.savefig(path)
    return True


def make_figures(data: ReportData, out: Path) -> dict[str, list[tuple[str, str]]]:
    """Write every figure into ``out/figures``; ``{section: [(relative path, caption), ...]}``."""
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    sections: dict[str, list[tuple[str, str]]] = {}
    used: set[str] = set()
    for m in data.maps:
        rows = [r for r in data.rows if r.map_id == m["id"]]
        if not rows or data.is_scenario(m):  # scenario queries are summarised per bucket, below
            continue
        name = slug(m["name"]) + ("_corners" if m.get("vertices") == "corners" else "")
        while name in used:
            name += f"_{m['id']}"
        used.add(name)
        title = data.title(m)
        items = []
        main = [r for r in rows if not r.ablation]
        abl = [r for r in rows if r.planner == "bc-aco"] if any(r.ablation for r in rows) else []
        jobs = [
            (f"convergence_{name}.png", "convergence", main,
             f"{title}: convergence and stable iterations (Fig. 6)"),
            (f"paths_{name}.png", "paths", main, f"{title}: best path of each planner (Figs. 7–8)"),
            (f"ablation_{name}.png", "ablation", abl, f"{title}: BC-ACO ablation variants, convergence and "
             "stable iterations"),
        ]  # fmt: skip
        for fname, kind, rs, caption in jobs:
            if kind == "paths":
                ok = fig_paths(data, m, rs, figdir / fname)
            else:
                sub = title if kind == "convergence" else f"{title} BC-ACO ablation"
                ok = fig_convergence(data, m, rs, figdir / fname, sub)
            if ok:
                items.append((f"figures/{fname}", caption))
        if items:
            sections[title] = items
    overall = []
    if fig_adaptive(data, figdir / "stable_adaptive_vs_conventional.png"):
        overall.append(("figures/stable_adaptive_vs_conventional.png",
                        "Stable iterations, conventional vs adaptive ant count (Fig. 3)"))  # fmt: skip
    if fig_runtime(data, figdir / "runtime.png"):
        overall.append(("figures/runtime.png", "Run time per planner (Fig. 13)"))
    if fig_buckets(data, figdir / "scenario_buckets.png"):
        caption = "MovingAI scenarios: mean length / reference and share solved, per bucket"
        overall.append(("figures/scenario_buckets.png", caption))
    if overall:
        sections["All maps"] = overall
    return sections
