"""The report's text: Table II as markdown (``table.md``) and the self-contained HTML page (``index.html``).

Both read a :class:`~.summary.ReportData` and the figure list of
:func:`bcaco.viz.report_figures.make_figures`; the sections against published results read
:mod:`.published_stats`.
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from typing import Any

from .published_stats import PaperComparison, PublishedGroup, paper_comparisons, published_groups
from .summary import EQUAL_RTOL, TARGETS, ReportData, Row, map_title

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
    "Improvement (whole run)",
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


def _pct(x: float | None) -> str:
    return "—" if x is None else f"{100 * x:.2f}%"


#: The columns shown when some map was planned with graded costs, after "Mean length".
COST_COLUMNS = ("Least cost", "Mean cost")


def cost_cells(row: Row) -> list[str]:
    """A row's cost cells (— on a map without costs)."""
    return [_f(row.best_cost, 4), _f(row.mean_cost, 4)]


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
        _pct(row.improvement),
        _pct(row.improvement_whole_run),
        f"{row.successes}/{row.runs}",
        _f(row.ratio_best, 4),
        _f(row.ratio_mean, 4),
    ]


#: The column shown when any run had a time limit (``bcaco bench --time-limit``).
TIME_LIMIT_COLUMN = "Time limit (s)"


def limit_cell(row: Row) -> str:
    """The configured time limit(s) of a row's runs and how many it stopped, e.g. ``0.5 (3 stopped)``."""
    if not row.time_limits:
        return "—"
    text = " / ".join(f"{t:g}" for t in row.time_limits)
    return f"{text} ({row.stopped_by_limit} stopped)" if row.stopped_by_limit else text


def has_limits(data: ReportData) -> bool:
    return any(r.time_limits for r in data.rows)


def columns(data: ReportData) -> tuple[str, ...]:
    """:data:`COLUMNS`, with :data:`COST_COLUMNS` after the mean length when some map has costs, plus
    :data:`TIME_LIMIT_COLUMN` when any run had a time limit."""
    cols: tuple[str, ...] = COLUMNS
    if data.uses_costs:
        k = COLUMNS.index("Mean length") + 1
        cols = (*COLUMNS[:k], *COST_COLUMNS, *COLUMNS[k:])
    return (*cols, TIME_LIMIT_COLUMN) if has_limits(data) else cols


def _table_rows(data: ReportData, ablation: bool) -> list[list[str]]:
    limits = has_limits(data)
    costs = data.uses_costs
    k_cost = COLUMNS.index("Mean length") + 1
    out = []
    for m in table_maps(data):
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
            cells = row_cells(r, k == 0, m)
            if costs:
                cells = cells[:k_cost] + cost_cells(r) + cells[k_cost:]
            out.append(cells + ([limit_cell(r)] if limits else []))
    return out


#: Most ``.scen`` queries Table II lists row by row; a report with more (a whole scenario file holds
#: hundreds) summarises them in the per-scenario tables only.
SCENARIO_ROWS = 50


def _scenario_maps(data: ReportData) -> list[Mapping[str, Any]]:
    return [m for m in data.maps if data.is_scenario(m)]


def table_maps(data: ReportData) -> list[Mapping[str, Any]]:
    """The maps Table II lists, one block of rows each: every map, but the queries of ``.scen``
    benchmarks only while there are at most :data:`SCENARIO_ROWS` of them."""
    if len(_scenario_maps(data)) <= SCENARIO_ROWS:
        return list(data.maps)
    return [m for m in data.maps if not data.is_scenario(m)]


def scenario_line(data: ReportData) -> str | None:
    """The line that stands for the scenario queries in the list of problems when Table II leaves them
    out (None otherwise)."""
    scen = _scenario_maps(data)
    if len(scen) <= SCENARIO_ROWS:
        return None
    files = len(data.buckets())
    return (
        f"{len(scen)} queries of {files} MovingAI `.scen` file{'s' if files != 1 else ''}: summarised per "
        f"file in the scenario tables below (Table II lists them one by one up to {SCENARIO_ROWS})"
    )


def markdown_table(cells: list[list[str]], columns: Sequence[str] = COLUMNS) -> str:
    head = "| " + " | ".join(columns) + " |"
    align = "|" + "|".join(["---", "---"] + ["---:"] * (len(columns) - 2)) + "|"
    return "\n".join([head, align, *("| " + " | ".join(c) + " |" for c in cells)])


#: The time-to-target table (SPEC §4): median time to within f × the reference, and how many runs got there.
TARGET_COLUMNS = ("Map", "Algorithm", "Reference", *(f"Time to {f:g}× ref. (ms)" for f in TARGETS))


def target_rows(data: ReportData) -> list[list[str]]:
    """One row per stochastic (map, config) with a reference: the time to each target and the runs there."""
    out = []
    for m in data.maps:
        if data.is_scenario(m):  # scenario queries: see the per-bucket table
            continue
        rows = [r for r in data.rows if r.map_id == m["id"] and r.stochastic and r.time_to_target]
        for k, r in enumerate(rows):
            cells = [map_title(m) if k == 0 else "", r.label, f"{r.reference:.4f} ({r.reference_kind})"]
            for f in TARGETS:
                t, n = r.time_to_target.get(f, (None, 0))
                cells.append(f"{_ms(t)} ({n}/{r.runs})")
            out.append(cells)
    return out


#: The per-bucket table of scenario benchmarks (MovingAI ``.scen``).
BUCKET_COLUMNS = ("Scenario", "Algorithm", "Buckets", "Queries", "Solved", "Mean / ref.", "Worst / ref.")


def bucket_rows(data: ReportData) -> list[list[str]]:
    """Per scenario file and config: how many queries were solved and how far from the reference."""
    out = []
    for scen, by_config in data.buckets().items():
        for k, (label, stats) in enumerate(by_config.items()):
            ratios = [x for b in stats.values() for x in b["ratios"]]
            solved = sum(b["solved"] for b in stats.values())
            queries = sum(b["runs"] for b in stats.values())
            mean = sum(ratios) / len(ratios) if ratios else None
            out.append([
                scen if k == 0 else "", label, f"{min(stats)}–{max(stats)}", str(queries),
                f"{solved}/{queries}", _f(mean, 4), _f(max(ratios) if ratios else None, 4),
            ])  # fmt: skip
    return out


#: The table of scenario benchmarks scored against a published reference (:func:`published_rows`); the
#: columns of the published methods follow (:func:`published_columns`).
PUBLISHED_COLUMNS = (
    "Scenario", "Algorithm", "Queries", "Solved", "Valid", "Mean / ref.", "Max / ref.", "Median query (ms)",
    "Preprocessing, most (s)",
)  # fmt: skip
#: What the published times are, in their columns' headers.
PUBLISHED_TIMES_LABEL = "another machine, another language"


def _methods(groups: Sequence[PublishedGroup]) -> list[str]:
    return list(dict.fromkeys(x for g in groups for x in g.methods))


def published_columns(groups: Sequence[PublishedGroup]) -> tuple[str, ...]:
    """:data:`PUBLISHED_COLUMNS`, then per published method "= it (1e-6)" and its published median time."""
    methods = _methods(groups)
    return (
        *PUBLISHED_COLUMNS,
        *(f"= {x} ({EQUAL_RTOL:g})" for x in methods),
        *(f"{x} published median (ms; {PUBLISHED_TIMES_LABEL})" for x in methods),
    )


def published_rows(groups: Sequence[PublishedGroup]) -> list[list[str]]:
    """Per scenario file and config: the ratios to the reference, query times, equal counts, validity;
    the published median times on the file's first row."""
    methods = _methods(groups)
    out = []
    for g in groups:
        for k, c in enumerate(g.configs):
            cells = [
                f"{g.scen} (ref. {g.reference})" if k == 0 else "", c.label, str(c.queries),
                f"{c.solved}/{c.queries}", f"{c.valid}/{c.checked}", _f(c.ratio_mean, 6), _f(c.ratio_max, 6),
                _ms(c.query_median_s), _f(c.preprocess_max_s, 3),
            ]  # fmt: skip
            cells += [f"{c.equal[x]}/{c.queries}" if x in c.equal else "—" for x in methods]
            cells += [_ms(g.published_median_s.get(x)) if k == 0 else "" for x in methods]
            out.append(cells)
    return out


#: The table of our corner-mode lengths beside published figures (:func:`paper_rows`).
PAPER_COLUMNS = ("Map", "Algorithm", "Vertices", "Optimal path length", "Mean length", "Best / exact", "From")


def _ratio(x: float | None, exact: float | None) -> float | None:
    return None if x is None or not exact else x / exact


def _paper_cells(r: Row, vertices: str, exact: float | None, source: str) -> list[str]:
    ratio = _ratio(r.best_length, exact)
    return [r.label, vertices, _f(r.best_length, 4), _f(r.mean_length, 4), _f(ratio, 4), source]


def paper_rows(comparisons: Sequence[PaperComparison]) -> list[list[str]]:
    """Per map with published figures: our rows, the centre-mode "exact", then the published figures,
    each length also as a ratio to the map's exact optimum (in corner mode: the Euclidean optimum)."""
    out = []
    for pc in comparisons:
        m = pc.map
        exact, vertices = m["exact_length"], m.get("vertices", "centres")
        here = f"bcaco, {vertices}, collision={m['rule']}"
        cells = [_paper_cells(r, vertices, exact, here) for r in pc.rows]
        if pc.centre_exact is not None:
            cells.append(
                _paper_cells(pc.centre_exact, "centres", exact, f"bcaco, centres, collision={m['rule']}")
            )
        for p in pc.figures:
            method = str(p["method"])
            source = "the paper, Table II" if method.startswith("paper ") else "published"
            cells.append([method.removeprefix("paper "), "—", _f(p["length"], 4), "—",
                          _f(_ratio(p["length"], exact), 4), source])  # fmt: skip
        out += [[map_title(m) if k == 0 else "", *c] for k, c in enumerate(cells)]
    return out


def _problem_line(m: Mapping[str, Any]) -> str:
    if m.get("vertices") == "corners":
        where = (
            f"vertices=corners, start ({m['start_x']:g}, {m['start_y']:g}) → goal ({m['goal_x']:g}, "
            f"{m['goal_y']:g}) (points x, y)"
        )
    else:
        where = f"start ({m['start_row']},{m['start_col']}) → goal ({m['goal_row']},{m['goal_col']})"
    parts = [f"**{map_title(m)}**: collision={m['rule']}, {where}"]
    if m["exact_length"] is not None:
        parts.append(f"exact optimum {m['exact_length']:.4f}")
    if m.get("cost_weight") and m.get("exact_cost") is not None:
        parts.append(f"exact cost optimum {m['exact_cost']:.4f} (cost weight {m['cost_weight']:g})")
    if m["optimum"] is not None:
        parts.append(f"8-neighbour optimum (.scen) {m['optimum']:.4f}")
    if m["source"]:
        parts.append(f"source `{m['source']}`")
    return "; ".join(parts)


#: The headings of the sections against published results.
PUBLISHED_HEADING = "Scenarios against a published reference (any-angle optima)"
PAPER_HEADING = "Corner mode beside the paper's figures (Table II)"

NOTES = (
    "Optimal path length = best of the runs; mean, variance (sample, n − 1) and standard deviation over "
    "the runs that found a path. Iterations = stable iteration (the first iteration whose best-so-far is "
    "within a relative 1e-9 of the run's final best): mean over successful runs, and that of the best run "
    "(shortest, ties to the lowest seed), whose path also gives Nodes. Run time = mean planning time of a "
    "whole run (`time_s`, no map loading, no JIT); time to stable = mean time to the stable iteration. "
    "Improvement (SPEC §4, the paper's definition) = mean over best length, mean stable iteration, nodes "
    "and mean time to the stable iteration of the relative reduction against `aco` on the same map "
    "(stochastic planners only); the whole-run variant uses the mean run time instead. Ratios are to the "
    "map's `exact` optimum (8-neighbour planners on MovingAI maps: to the .scen optimum; where `exact` does "
    "not fit in memory, any-angle planners to theta-star). Success = runs that found a path / runs. Time to "
    "target = median time at which the best-so-far first came within 1.05 / 1.02 / 1.01 × the reference, "
    "over the runs that got there (their number in brackets). Time limit (shown when the runs had one, "
    "`bcaco bench --time-limit`) = the seconds each run was given; a run it stopped keeps its best path "
    "so far. Graded costs (maps marked 'costs, w = W'): the runs minimised the integral of 1 + W·cost along "
    "the path; the best run is the one of least cost, Least / Mean cost are over the successful runs, and "
    "the ratios and times to target are of costs, against `exact`'s cost optimum. Corner mode (maps marked "
    "'corners'): paths are polylines of real points through the cells' corners, endpoints points (a cell "
    "meaning its centre); `exact` is then the Euclidean optimum under the rule, the reference of the "
    "ratios, except where a published reference is stored (the any-angle scenarios: ANYA's published "
    "optimum). Median query = the median `time_s` less the one-off map preprocessing a run did "
    "(`stats.preprocess_s`: the first corner-mode query on a map in a process builds its corner graph), "
    "shown as the most any run did. '= METHOD' counts the queries whose shortest run equals that "
    f"method's published length within a relative {EQUAL_RTOL:g}; Valid counts the paths the exact "
    "validator (`bcaco validate`) passes under the map's rule. Published times are as published: "
    f"{PUBLISHED_TIMES_LABEL}."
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
    lines = [_problem_line(m) for m in table_maps(data)] + [x for x in [scenario_line(data)] if x]
    out += [f"- {m}" for m in lines]
    cols = columns(data)
    main = _table_rows(data, ablation=False)
    out += ["", markdown_table(main, cols), ""] if main else [""]
    abl = _table_rows(data, ablation=True)
    if abl:
        out += ["## Ablation (BC-ACO switches, Fig. 3)", "", markdown_table(abl, cols), ""]
    targets = target_rows(data)
    if targets:
        out += ["## Time to target (SPEC §4)", "", markdown_table(targets, TARGET_COLUMNS), ""]
    buckets = bucket_rows(data)
    if buckets:
        out += ["## Scenarios (MovingAI .scen), per bucket", "", markdown_table(buckets, BUCKET_COLUMNS), ""]
    groups = published_groups(data)
    if groups:
        out += [
            f"## {PUBLISHED_HEADING}",
            "",
            markdown_table(published_rows(groups), published_columns(groups)),
        ]
        out += [""]
    paper = paper_comparisons(data)
    if paper:
        out += [f"## {PAPER_HEADING}", "", markdown_table(paper_rows(paper), PAPER_COLUMNS), ""]
    out += ["## Notes", "", NOTES, ""]
    if figures:
        out += ["## Figures", ""]
        for section, items in figures.items():
            for rel, caption in items:
                out.append(f"- [{caption}]({rel})" + ("" if section == "" else ""))
        out.append("")
    out += ["## Experiments", ""] + [f"- {x}" for x in _experiment_lines(data)] + [""]
    return "\n".join(out)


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


def _html_table(cells: list[list[str]], table_id: str, columns: Sequence[str] = COLUMNS) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
    body = []
    for row in cells:
        cls = ' class="first"' if row[0] else ""
        tds = []
        for k, c in enumerate(row):
            num = ' class="num"' if k >= 2 else ""
            tds.append(f"<td{num}>{html.escape(c)}</td>")
        body.append(f"<tr{cls}>{''.join(tds)}</tr>")
    return f'<table id="{table_id}"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'


def render_html(
    data: ReportData,
    figures: Mapping[str, Sequence[tuple[str, str]]],
    animations: Mapping[str, tuple[str, str]] | None = None,
) -> str:
    lines = [_problem_line(m) for m in table_maps(data)] + [x for x in [scenario_line(data)] if x]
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
        + "".join(f"<li>{html.escape(line.replace('**', '').replace('`', ''))}</li>" for line in lines)
        + "</ul>",
    ]
    main = _table_rows(data, ablation=False)
    if main:
        parts += ["<h2>Table II (reproduced)</h2>", _html_table(main, "table-ii", columns(data))]
    abl = _table_rows(data, ablation=True)
    if abl:
        parts += [
            "<h2>Ablation (BC-ACO switches, Fig. 3)</h2>",
            _html_table(abl, "table-ablation", columns(data)),
        ]
    targets = target_rows(data)
    if targets:
        parts += ["<h2>Time to target (SPEC §4)</h2>", _html_table(targets, "table-targets", TARGET_COLUMNS)]
    buckets = bucket_rows(data)
    if buckets:
        parts += [
            "<h2>Scenarios (MovingAI .scen), per bucket</h2>",
            _html_table(buckets, "table-buckets", BUCKET_COLUMNS),
        ]
    groups = published_groups(data)
    if groups:
        parts += [
            f"<h2>{html.escape(PUBLISHED_HEADING)}</h2>",
            _html_table(published_rows(groups), "table-published", published_columns(groups)),
        ]
    paper = paper_comparisons(data)
    if paper:
        parts += [
            f"<h2>{html.escape(PAPER_HEADING)}</h2>",
            _html_table(paper_rows(paper), "table-paper-corners", PAPER_COLUMNS),
        ]
    parts.append(f'<p class="notes">{html.escape(NOTES)}</p>')
    parts.append("<h2>Figures</h2>")
    for section, items in figures.items():
        parts.append(f"<h3>{html.escape(section)}</h3>")
        for rel, caption in items:
            parts.append(
                f'<figure><img src="{html.escape(rel)}" alt="{html.escape(caption)}">'
                f"<figcaption>{html.escape(caption)}</figcaption></figure>"
            )
    if animations:
        parts.append("<h2>Convergence of the best BC-ACO run, animated</h2>")
        parts.append(
            '<p class="notes">Per iteration: the complete walks of the forward (blue) and reverse (orange) '
            "populations, the best-so-far path (bold), the SE and ES indices (blank: never reached) and the "
            "best-so-far length. The run is planned again from its seed to record it (the replay has the "
            "stored path). Play, pause and step with the buttons; it needs no network.</p>"
        )
        for player, caption in animations.values():
            parts.append(
                f'<figure class="animation-figure"><iframe class="animation" title="{html.escape(caption)}" '
                f'srcdoc="{html.escape(player, quote=True)}" width="780" height="640" '
                f'style="border:1px solid #ddd"></iframe><figcaption>{html.escape(caption)}</figcaption>'
                "</figure>"
            )
    parts.append('<h2>Experiments</h2><ul class="meta">')
    parts += [f"<li>{html.escape(x)}</li>" for x in _experiment_lines(data)]
    parts.append("</ul></body></html>")
    return "\n".join(parts) + "\n"
