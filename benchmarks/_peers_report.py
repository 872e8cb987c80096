"""The report of ``peers.py``: one table per map (:func:`print_table`) and the targets that apply to it
(:func:`print_targets`), with the formatting both use."""

from __future__ import annotations

import math
import statistics

import numpy as np

from _peers_cases import FRESH_ROW, PF_NEXT, Case, Row
from bcaco.errors import format_bytes

GIB = 2**30


def best_lengths(rows: list[Row], n_queries: int) -> list[float]:
    best = [math.inf] * n_queries
    for row in rows:
        for run in row.runs:
            if run.valid:
                best[run.query] = min(best[run.query], run.length)
    return best


def median_time(row: Row) -> float:
    times = [r.time_s for r in row.runs if not math.isnan(r.time_s)]
    return statistics.median(times) if times else math.nan


def fmt_ms(t: float) -> str:
    return "—" if math.isnan(t) else (f"{1e3 * t:.3f}" if t < 0.01 else f"{1e3 * t:.1f}")


def fmt_bytes(n: int | None) -> str:
    return "—" if n is None else format_bytes(n)


def print_table(case: Case, rows: list[Row]) -> None:
    best = best_lengths(rows, len(case.queries))
    pf = next((r for r in rows if r.label == "python-pathfinding A*" and r.runs), None)
    pf_t = median_time(pf) if pf else math.nan
    print(
        f"{'planner':<30}{'runs':>5}{'valid':>8}{'len/best':>10}{'median ms':>11}{'t/pf-A*':>9}"
        f"{'mem est. max':>14}{'peak RSS max':>14}"
    )
    for row in rows:
        if row.skipped:
            print(f"{row.label:<30}  skipped: {row.skipped}")
            continue
        valid = [r for r in row.runs if r.valid]
        ratio = np.mean([r.length / best[r.query] for r in valid]) if valid else math.nan
        t = median_time(row)
        est = max((r.mem_estimate for r in row.runs if r.mem_estimate is not None), default=None)
        peak = max((r.peak_rss for r in row.runs if r.peak_rss is not None), default=None)
        x = t / pf_t if pf_t and not math.isnan(pf_t) and not math.isnan(t) else math.nan
        print(
            f"{row.label:<30}{len(row.runs):>5}{f'{len(valid)}/{len(row.runs)}':>8}"
            f"{ratio:>10.4f}{fmt_ms(t):>11}{'—' if math.isnan(x) else f'{x:.3g}':>9}"
            f"{fmt_bytes(est):>14}{fmt_bytes(peak):>14}"
        )
        if row.info:
            print(f"{'':<30}  chose {'; '.join(sorted(row.info))}")
        notes = sorted({r.status + ": " + r.note for r in row.runs if not r.valid and r.note})
        for note in notes[:3]:
            print(f"{'':<30}  {note[:200]}")


def verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def print_targets(case: Case, rows: list[Row]) -> list[tuple[str, bool]]:
    """The targets that apply to this map; returns ``(text, passed)`` for the summary."""
    by = {r.label: r for r in rows}
    out: list[tuple[str, bool]] = []

    def add(text: str, ok: bool) -> None:
        out.append((f"{case.name}: {text}", ok))
        print(f"  target  {text:<96} {verdict(ok)}")

    astar, theta, pf = by.get("astar"), by.get("theta-star"), by.get("python-pathfinding A*")
    if case.name == "Berlin_1_256" and astar and theta:
        ta, tt = median_time(astar), median_time(theta)
        if pf and pf.runs:
            tp = median_time(pf)
            add(
                f"astar median <= 1/5 of python-pathfinding A*: {fmt_ms(ta)} ms vs {fmt_ms(tp)} ms "
                f"(1/{tp / ta:.1f})",
                ta <= tp / 5,
            )
        same = sum(
            1
            for r in astar.runs
            if r.valid and abs(r.length - case.queries[r.query].optimum) < 1e-6 * r.length
        )
        add(f"astar lengths = .scen optima: {same}/{len(case.queries)}", same == len(case.queries))
        add(f"theta-star median <= 20 ms: {fmt_ms(tt)} ms", tt <= 0.020)
        never = sum(
            1
            for a, t in zip(astar.runs, theta.runs, strict=True)
            if a.valid and t.valid and t.length <= a.length + 1e-9
        )
        add(
            f"theta-star never longer than astar: {never}/{len(case.queries)} queries",
            never == len(case.queries),
        )
    elif astar and case.queries[0].optimum is not None:
        same = sum(
            1
            for r in astar.runs
            if r.valid and abs(r.length - case.queries[r.query].optimum) < 1e-6 * r.length
        )
        print(f"  info    astar lengths = .scen optima: {same}/{len(case.queries)}")
    if case.name in ("Berlin_1_256", "lak303d") and theta:
        for label in ("bc-aco", "bc-aco prune=True"):
            row = by.get(label)
            if row is None or not row.runs:
                continue
            if all(r.status == "n/a" for r in row.runs):
                print(f"  target  {label}: prune=True not available yet ({row.runs[0].note[:80]})")
                continue
            n_valid = sum(r.valid for r in row.runs)
            if label == "bc-aco":
                add(f"bc-aco default: every run valid: {n_valid}/{len(row.runs)}", n_valid == len(row.runs))
                t = median_time(row)
                add(f"bc-aco median run <= 5 s: {t:.2f} s", t <= 5.0)
                ref = by.get(PF_NEXT) or pf  # timed next to each query's bc-aco runs (bc_aco_rows)
                if ref and ref.runs:  # repeated runs on the map (its rows kept), as a map's queries
                    tp = median_time(ref)
                    text = f"bc-aco median <= 5 x python-pathfinding A*'s (timed next to it): {t / tp:.2f} x"
                    add(text, t <= 5 * tp)
                    cold = by.get(FRESH_ROW)
                    if cold is not None and cold.runs:
                        x = median_time(cold) / tp
                        print(f"  info    {FRESH_ROW} (a first run on the map): {x:.2f} x")
                # memory: the runs with no rows kept count the whole candidate pool
                runs = row.runs + (by[FRESH_ROW].runs if FRESH_ROW in by else [])
                est = max((r.mem_estimate or 0 for r in runs), default=0)
                peak = max((r.peak_rss or 0 for r in runs), default=0)
                text = f"measured max {fmt_bytes(peak)}, estimate max {fmt_bytes(est)}"
                add(f"bc-aco peak memory <= 1 GiB: {text}", max(peak, est) <= GIB)
            ratios = []
            for qi in range(len(case.queries)):
                lens = [r.length for r in row.runs if r.query == qi and r.valid]
                th = theta.runs[qi]
                if lens and th.valid:
                    ratios.append(np.mean(lens) / th.length)
            if ratios:
                over = sum(x > 1.05 for x in ratios)
                add(
                    f"{label}: mean length <= 1.05 x theta-star's: mean ratio {np.mean(ratios):.4f}, "
                    f"worst {max(ratios):.4f}, {over}/{len(ratios)} queries above 1.05",
                    np.mean(ratios) <= 1.05,
                )
    return out
