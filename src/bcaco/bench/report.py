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

Definitions (SPEC §4; where SPEC is silent the choice is stated here and in the table's notes):

* statistics of lengths (mean, variance, sd) are over the runs that found a path; the variance is the
  sample variance (``n − 1``, MATLAB's ``var``);
* the best run is the successful run with the shortest length, ties going to the lowest seed; its path
  gives "Nodes" and its stable iteration "Iterations (best run)";
* "Iterations (mean)" is the mean stable iteration over the successful runs;
* run time is the mean ``time_s`` (planning time of a whole run) over all runs;
* Improvement = the mean over (best length, mean stable iteration, nodes, mean run time) of the relative
  reduction ``(aco − x) / aco`` against "aco" on the same map (the default-parameter "aco" config if
  present); shown for stochastic planners only (the references have no iterations);
* the reference of the ratio is the map's "exact" optimum, except for 8-neighbour planners on maps with a
  known 8-neighbour optimum (MovingAI ``.scen``), which are scored against that.
"""

from __future__ import annotations

import html
import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError
from .store import Store, grid_from_text
from .suites import is_ablation_variant

#: The four Table II metrics the improvement averages, as :class:`Row` attributes.
IMPROVEMENT_METRICS = ("best_length", "stable_mean", "nodes", "time_mean_s")

#: Box colours of Fig. 3 (the paper: brown = conventional, light green = adaptive).
FIG3_COLORS = {"conventional": "#a0522d", "adaptive": "#90ee90"}
PALETTE = (
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
    "#17becf", "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173",
)  # fmt: skip


def improvement(values: Sequence[float], baseline: Sequence[float]) -> float:
    """SPEC §4's improvement: the mean relative reduction of each metric against the baseline (a fraction).

    ``values`` and ``baseline`` are (best length, stable iteration, nodes, run time). With the paper's own
    Table II rows, IACO on 20×20 gives ``improvement((34.3848, 32, 30, 2.94), (35.2132, 35, 30, 7.61))``
    = 0.1807.
    """
    if len(values) != len(baseline) or not values:
        raise ValueError("improvement needs the same metrics for the row and the baseline")
    terms = []
    for v, b in zip(values, baseline, strict=True):
        if b is None or v is None or not math.isfinite(b) or not math.isfinite(v) or b == 0:
            return math.nan
        terms.append((b - v) / b)
    return sum(terms) / len(terms)


@dataclass
class Row:
    """The Table II numbers of one (map, planner config)."""

    map_id: int
    map_name: str
    config_id: int
    label: str
    planner: str
    moves: str
    stochastic: bool
    params: dict
    ablation: bool
    runs: int
    successes: int
    best_length: float | None = None
    mean_length: float | None = None
    variance: float | None = None
    sd: float | None = None
    stable_mean: float | None = None
    stable_best: int | None = None
    nodes: int | None = None
    best_seed: int | None = None
    best_run_id: int | None = None
    time_mean_s: float | None = None
    time_sd_s: float | None = None
    time_to_stable_mean_s: float | None = None
    lost_ants_mean: float | None = None
    memory_bytes: int | None = None
    reference: float | None = None
    reference_kind: str = ""
    ratio_best: float | None = None
    ratio_mean: float | None = None
    improvement: float | None = None
    stable_iterations: list = field(default_factory=list, repr=False)
    times_s: list = field(default_factory=list, repr=False)

    @property
    def success_rate(self) -> float:
        return self.successes / self.runs if self.runs else 0.0


@dataclass
class ReportData:
    """Everything the report needs, read from the database once."""

    db: Path
    experiments: list[dict]
    maps: list[dict]
    configs: list[dict]
    runs: list[dict]
    progress: dict[int, list]
    rows: list[Row]

    def map(self, map_id: int) -> dict:
        return next(m for m in self.maps if m["id"] == map_id)

    def runs_of(self, map_id: int, config_id: int) -> list[dict]:
        return [r for r in self.runs if r["map_id"] == map_id and r["config_id"] == config_id]


def _mean(xs: Sequence[float]) -> float | None:
    return sum(xs) / len(xs) if xs else None


def _sample_var(xs: Sequence[float]) -> float | None:
    n = len(xs)
    if n == 0:
        return None
    if n == 1:
        return 0.0
    m = sum(xs) / n
    return sum((x - m) ** 2 for x in xs) / (n - 1)


def _baseline(rows: list[Row], defaults: Mapping[str, Any]) -> Row | None:
    acos = [r for r in rows if r.planner == "aco"]
    if not acos:
        return None
    for r in acos:
        if r.params == defaults:
            return r
    return min(acos, key=lambda r: r.config_id)


def summarize(store: Store) -> list[Row]:
    """One :class:`Row` per (map, config) present in the runs table, in map order, main configs first."""
    return load(store).rows


def load(store: Store) -> ReportData:
    from ..planners.base import PLANNERS

    maps = store.maps()
    configs = {c["id"]: c for c in store.configs()}
    runs = store.runs()
    by_pair: dict[tuple[int, int], list[dict]] = {}
    for r in runs:
        by_pair.setdefault((r["map_id"], r["config_id"]), []).append(r)
    rows: list[Row] = []
    for m in maps:
        map_rows = []
        for cid in sorted({c for (mid, c) in by_pair if mid == m["id"]}):
            c = configs[cid]
            rs = by_pair[(m["id"], cid)]
            ok = [r for r in rs if r["status"] == "ok" and r["length"] is not None]
            row = Row(
                map_id=m["id"],
                map_name=m["name"],
                config_id=cid,
                label=c["label"],
                planner=c["planner"],
                moves=c["moves"] or "",
                stochastic=bool(c["stochastic"]),
                params=c["params"],
                ablation=is_ablation_variant(c["planner"], c["params"]),
                runs=len(rs),
                successes=len(ok),
            )
            lengths = [r["length"] for r in ok]
            if ok:
                best = min(ok, key=lambda r: (r["length"], r["seed"]))
                row.best_length = best["length"]
                row.best_seed = best["seed"]
                row.best_run_id = best["id"]
                row.nodes = best["nodes"]
                row.stable_best = best["stable_iteration"]
                row.mean_length = _mean(lengths)
                row.variance = _sample_var(lengths)
                row.sd = math.sqrt(row.variance) if row.variance is not None else None
                row.stable_iterations = [r["stable_iteration"] for r in ok]
                row.stable_mean = _mean(row.stable_iterations)
                row.time_to_stable_mean_s = _mean([r["time_to_stable_s"] for r in ok])
            row.times_s = [r["time_s"] for r in rs if r["time_s"] is not None]
            row.time_mean_s = _mean(row.times_s)
            tv = _sample_var(row.times_s)
            row.time_sd_s = math.sqrt(tv) if tv is not None else None
            lost = [r["lost_ants"] for r in rs if r["lost_ants"] is not None]
            row.lost_ants_mean = _mean(lost)
            mem = [r["memory_bytes"] for r in rs if r["memory_bytes"] is not None]
            row.memory_bytes = max(mem) if mem else None
            if m["optimum"] is not None and row.moves == "8-neighbour":
                row.reference, row.reference_kind = m["optimum"], "8-neighbour optimum (.scen)"
            elif m["exact_length"] is not None:
                row.reference, row.reference_kind = m["exact_length"], "exact"
            if row.reference and row.best_length is not None:
                row.ratio_best = row.best_length / row.reference
                row.ratio_mean = row.mean_length / row.reference
            map_rows.append(row)
        aco_defaults = PLANNERS["aco"].Params().to_dict() if "aco" in PLANNERS else {}
        base = _baseline(map_rows, aco_defaults)
        for row in map_rows:
            if base is None or not row.stochastic or row is base or row.best_length is None:
                continue
            values = [getattr(row, k) for k in IMPROVEMENT_METRICS]
            ref = [getattr(base, k) for k in IMPROVEMENT_METRICS]
            imp = improvement(values, ref)
            row.improvement = None if math.isnan(imp) else imp
        map_rows.sort(key=lambda r: (r.ablation, r.config_id))
        rows += map_rows
    return ReportData(
        db=store.path,
        experiments=store.experiments(),
        maps=maps,
        configs=list(configs.values()),
        runs=runs,
        progress=store.progress(),
        rows=rows,
    )


# --------------------------------------------------------------------------------------------------
# formatting
# --------------------------------------------------------------------------------------------------

COLUMNS = (
    "Map",
    "Algorithm",
    "Optimal path length",
    "Mean length",
    "Variance",
    "Standard deviation",
    "Iterations (mean)",
    "Iterations (best run)",
    "Nodes",
    "Run time (ms)",
    "Time to stable (ms)",
    "Improvement",
    "Success",
    "Best / ref.",
    "Mean / ref.",
)


def _f(x: float | None, digits: int) -> str:
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{digits}f}"


def _ms(x: float | None) -> str:
    if x is None:
        return "—"
    ms = 1000.0 * x
    return f"{ms:.3f}" if ms < 1 else f"{ms:.2f}" if ms < 100 else f"{ms:.1f}"


def map_title(m: Mapping[str, Any]) -> str:
    return f"{m['name']} {m['height']}×{m['width']}"


def row_cells(row: Row, first_of_map: bool, m: Mapping[str, Any]) -> list[str]:
    """The formatted cells of one table row (in :data:`COLUMNS` order)."""
    det = not row.stochastic
    return [
        map_title(m) if first_of_map else "",
        row.label,
        _f(row.best_length, 4),
        _f(row.mean_length, 4),
        _f(row.variance, 4),
        _f(row.sd, 4),
        "—" if det else _f(row.stable_mean, 1),
        "—" if det or row.stable_best is None else str(row.stable_best),
        "—" if row.nodes is None else str(row.nodes),
        _ms(row.time_mean_s),
        "—" if det else _ms(row.time_to_stable_mean_s),
        "—" if row.improvement is None else f"{100 * row.improvement:.2f}%",
        f"{row.successes}/{row.runs}",
        _f(row.ratio_best, 4),
        _f(row.ratio_mean, 4),
    ]


def _table_rows(data: ReportData, ablation: bool) -> list[list[str]]:
    out = []
    for m in data.maps:
        rows = [r for r in data.rows if r.map_id == m["id"]]
        if ablation:
            variants = [r for r in rows if r.ablation]
            if not variants:
                continue
            # the full BC-ACO configs they are ablations of, for comparison
            base = [r for r in rows if r.planner == "bc-aco" and not r.ablation]
            rows = base + variants
        else:
            rows = [r for r in rows if not r.ablation]
        for k, r in enumerate(rows):
            out.append(row_cells(r, k == 0, m))
    return out


def markdown_table(cells: list[list[str]]) -> str:
    head = "| " + " | ".join(COLUMNS) + " |"
    align = "|" + "|".join(["---", "---"] + ["---:"] * (len(COLUMNS) - 2)) + "|"
    return "\n".join([head, align, *("| " + " | ".join(c) + " |" for c in cells)])


def _problem_line(m: Mapping[str, Any]) -> str:
    parts = [
        f"**{map_title(m)}**: collision={m['rule']}, start ({m['start_row']},{m['start_col']}) → goal "
        f"({m['goal_row']},{m['goal_col']})"
    ]
    if m["exact_length"] is not None:
        parts.append(f"exact optimum {m['exact_length']:.4f}")
    if m["optimum"] is not None:
        parts.append(f"8-neighbour optimum (.scen) {m['optimum']:.4f}")
    if m["source"]:
        parts.append(f"source `{m['source']}`")
    return "; ".join(parts)


NOTES = (
    "Optimal path length = best of the runs; mean, variance (sample, n − 1) and standard deviation over "
    "the runs that found a path. Iterations = stable iteration (first iteration whose best-so-far equals "
    "the run's final best): mean over successful runs, and that of the best run (shortest, ties to the "
    "lowest seed), whose path also gives Nodes. Run time = mean planning time of a whole run "
    "(`time_s`, no map loading, no JIT); time to stable = mean time to the stable iteration. "
    "Improvement (SPEC §4) = mean over best length, mean stable iteration, nodes and run time of the "
    "relative reduction against `aco` on the same map (stochastic planners only). Ratios are to the "
    "map's `exact` optimum (8-neighbour planners on MovingAI maps: to the .scen optimum). "
    "Success = runs that found a path / runs."
)


def _experiment_lines(data: ReportData) -> list[str]:
    lines = []
    for e in data.experiments:
        v = e.get("versions") or {}
        vers = ", ".join(f"{k} {val}" for k, val in v.items() if val)
        commit = (e.get("git_commit") or "unknown")[:12]
        lines.append(
            f"experiment {e['id']} ({e.get('name') or ''}): {e.get('started')} on {e.get('host')} "
            f"({e.get('cpu')}, {e.get('cpu_count')} CPUs), Python {e.get('python')}, {vers}; git {commit}; "
            f"executor {e.get('executor')}; {e.get('runs_done') or 0} runs"
            + ("" if e.get("finished") else " (interrupted)")
        )
    return lines


def render_markdown(data: ReportData, figures: Mapping[str, Sequence[tuple[str, str]]] | None = None) -> str:
    seeds = sorted({r["seed"] for r in data.runs})
    runs_text = f"seeds {seeds[0]}–{seeds[-1]}" if seeds else "no runs"
    out = [
        "# Benchmark report: Table II",
        "",
        f"Generated by `bcaco report` from `{data.db.name}` ({len(data.runs)} runs, {runs_text}). "
        "The report only reads the database.",
        "",
    ]
    out += [f"- {m}" for m in (_problem_line(m) for m in data.maps)]
    out += ["", markdown_table(_table_rows(data, ablation=False)), ""]
    abl = _table_rows(data, ablation=True)
    if abl:
        out += ["## Ablation (BC-ACO switches, Fig. 3)", "", markdown_table(abl), ""]
    out += ["## Notes", "", NOTES, ""]
    if figures:
        out += ["## Figures", ""]
        for section, items in figures.items():
            for rel, caption in items:
                out.append(f"- [{caption}]({rel})" + ("" if section == "" else ""))
        out.append("")
    out += ["## Experiments", ""] + [f"- {x}" for x in _experiment_lines(data)] + [""]
    return "\n".join(out)


# --------------------------------------------------------------------------------------------------
# figures
# --------------------------------------------------------------------------------------------------


def _figure(figsize):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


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


def fig_convergence(data: ReportData, m: dict, rows: list[Row], path: Path, title: str) -> bool:
    """Fig. 6: mean best-so-far per iteration (solid; best run dashed) and stable-iteration box plots."""
    rows = [r for r in rows if r.stochastic and r.successes]
    if not rows:
        return False
    colors = _colors(data)
    fig = _figure((11, 4.2))
    ax, bx = fig.subplots(1, 2, width_ratios=(1.35, 1))
    lo, hi = math.inf, -math.inf
    for r in rows:
        runs = data.runs_of(m["id"], r.config_id)
        its, curve = _mean_curve(runs, data.progress)
        ax.plot(its, curve, color=colors[r.config_id], lw=1.6, label=f"{r.label} (mean)")
        if curve:
            lo, hi = min(lo, min(curve)), max(hi, max(curve))
        best = data.progress.get(r.best_run_id, [])
        pts = [(i, b) for i, b, _t in best if b is not None]
        if pts:
            ax.plot(*zip(*pts, strict=True), color=colors[r.config_id], lw=0.9, ls="--")
    if m["exact_length"] is not None:
        ax.axhline(m["exact_length"], color="black", lw=0.8, ls=":", label=f"exact {m['exact_length']:.4f}")
    if math.isfinite(lo) and hi > lo:  # the mean curves set the scale (a best run's first value may not)
        if m["exact_length"] is not None:
            lo = min(lo, m["exact_length"])
        pad = 0.04 * (hi - lo)
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlabel("iteration")
    ax.set_ylabel("best-so-far path length")
    ax.set_title(f"(a) {title}: convergence (mean of runs; dashed: best run)", fontsize=9)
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
    from ..viz.plotting import plot_result

    rows = [r for r in rows if r.best_run_id is not None]
    if not rows:
        return False
    grid = grid_from_text(m["occupancy"], m["name"])
    n = len(rows)
    cols = min(3, n)
    nrows = math.ceil(n / cols)
    side = 3.6 if max(grid.shape) <= 40 else 4.2
    fig = _figure((cols * side, nrows * (side + 0.25)))
    axes = fig.subplots(nrows, cols, squeeze=False)
    run_by_id = {r["id"]: r for r in data.runs}
    start = (m["start_row"], m["start_col"])
    goal = (m["goal_row"], m["goal_col"])
    for k, r in enumerate(rows):
        ax = axes[k // cols][k % cols]
        run = run_by_id[r.best_run_id]
        item = {"path": [list(c) for c in run["path"]], "planner": r.label, "length": run["length"],
                "nodes": run["nodes"], "start": start, "goal": goal}  # fmt: skip
        plot_result(grid, [item], ax=ax, title=f"({chr(97 + k)}) {r.label}\n{run['length']:.4f}, "
                    f"{run['nodes']} nodes", legend=False, start=start, goal=goal)  # fmt: skip
        ax.title.set_fontsize(8)
        ax.set_xlabel("")
        ax.set_ylabel("")
        ax.tick_params(labelsize=6)
    for k in range(n, nrows * cols):
        axes[k // cols][k % cols].set_axis_off()
    fig.suptitle(f"{map_title(m)}: best path of each planner", fontsize=10)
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
    fig = _figure((3.4 * len(panels) + 0.6, 4.0))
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
        ax.set_title(map_title(m), fontsize=9)
        ax.set_ylabel("stable iteration")
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle("Stable iterations of BC-ACO (boost estimate / index): conventional ant count (M/2 per "
                 "population, brown) vs adaptive, eq. (1) (green); triangle = mean", fontsize=9)  # fmt: skip
    fig.savefig(path)
    return True


def fig_runtime(data: ReportData, path: Path) -> bool:
    """Fig. 13: mean run time (ms, log scale, ± sd) of every main planner config on each map."""
    panels = [
        (m, [r for r in data.rows if r.map_id == m["id"] and not r.ablation and r.time_mean_s])
        for m in data.maps
    ]
    panels = [(m, rs) for m, rs in panels if rs]
    if not panels:
        return False
    colors = _colors(data)
    ncols = min(3, len(panels))
    nrows = math.ceil(len(panels) / ncols)
    fig = _figure((4.3 * ncols, 3.8 * nrows))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for k, (m, rs) in enumerate(panels):
        ax = axes[k // ncols][k % ncols]
        y = list(range(len(rs)))
        ms = [1000 * r.time_mean_s for r in rs]
        err = [1000 * (r.time_sd_s or 0.0) for r in rs]
        lower = [min(e, 0.9 * v) for e, v in zip(err, ms, strict=True)]  # keep the bars on the log axis
        ax.barh(y, ms, xerr=[lower, err], color=[colors[r.config_id] for r in rs], alpha=0.85, capsize=2)
        ax.set_yticks(y, [r.label for r in rs], fontsize=7)
        ax.invert_yaxis()
        ax.set_xscale("log")
        ax.set_xlabel("mean run time (ms, log scale)")
        ax.set_title(map_title(m), fontsize=9)
        ax.grid(alpha=0.3, axis="x")
        for yy, v, e in zip(y, ms, err, strict=True):
            ax.text((v + e) * 1.08, yy, f"{v:.3g}", va="center", fontsize=6.5)
        ax.set_xlim(right=max(v + e for v, e in zip(ms, err, strict=True)) * 4)
    for k in range(len(panels), nrows * ncols):
        axes[k // ncols][k % ncols].set_axis_off()
    fig.suptitle("Planning time per run (time_s, mean ± sd over runs)", fontsize=10)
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
        if not rows:
            continue
        name = slug(m["name"])
        while name in used:
            name += f"_{m['id']}"
        used.add(name)
        title = map_title(m)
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
    if overall:
        sections["All maps"] = overall
    return sections


# --------------------------------------------------------------------------------------------------
# the page
# --------------------------------------------------------------------------------------------------

CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 1.5em auto; max-width: 1500px;
       padding: 0 1em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; } h3 { font-size: 1.05em; }
table { border-collapse: collapse; font-size: 0.82em; margin: 0.6em 0 1.2em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; }
th { background: #f0f0f0; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
td:nth-child(1), td:nth-child(2) { white-space: nowrap; }
tr.first td { border-top: 2px solid #888; }
figure { margin: 1em 0 2em; } figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; margin-top: 0.3em; }
.notes, .meta { font-size: 0.85em; color: #444; max-width: 70em; }
"""


def _html_table(cells: list[list[str]], table_id: str) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in COLUMNS)
    body = []
    for row in cells:
        cls = ' class="first"' if row[0] else ""
        tds = []
        for k, c in enumerate(row):
            num = ' class="num"' if k >= 2 else ""
            tds.append(f"<td{num}>{html.escape(c)}</td>")
        body.append(f"<tr{cls}>{''.join(tds)}</tr>")
    return f'<table id="{table_id}"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'


def render_html(data: ReportData, figures: Mapping[str, Sequence[tuple[str, str]]]) -> str:
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        "<title>bcaco benchmark report</title>",
        f"<style>{CSS}</style></head><body>",
        "<h1>bcaco benchmark report: Table II</h1>",
        f'<p class="meta">From <code>{html.escape(data.db.name)}</code>: {len(data.runs)} runs. '
        'Tables: <a href="table.md">table.md</a>.</p>',
        '<ul class="meta">'
        + "".join(
            f"<li>{html.escape(_problem_line(m).replace('**', '').replace('`', ''))}</li>" for m in data.maps
        )
        + "</ul>",
        "<h2>Table II (reproduced)</h2>",
        _html_table(_table_rows(data, ablation=False), "table-ii"),
    ]
    abl = _table_rows(data, ablation=True)
    if abl:
        parts += ["<h2>Ablation (BC-ACO switches, Fig. 3)</h2>", _html_table(abl, "table-ablation")]
    parts.append(f'<p class="notes">{html.escape(NOTES)}</p>')
    parts.append("<h2>Figures</h2>")
    for section, items in figures.items():
        parts.append(f"<h3>{html.escape(section)}</h3>")
        for rel, caption in items:
            parts.append(
                f'<figure><img src="{html.escape(rel)}" alt="{html.escape(caption)}">'
                f"<figcaption>{html.escape(caption)}</figcaption></figure>"
            )
    parts.append('<h2>Experiments</h2><ul class="meta">')
    parts += [f"<li>{html.escape(x)}</li>" for x in _experiment_lines(data)]
    parts.append("</ul></body></html>")
    return "\n".join(parts) + "\n"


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
