"""The sections of ``peers.py`` that run and print on their own: bcaco's grid A* against libtcod and
pyastar2d (:func:`grid_astar_section`), and the large any-angle maps (:func:`large_maps`)."""

from __future__ import annotations

import math
import statistics
import time
from pathlib import Path

import numpy as np

import bcaco
from _child import Worker
from _maps import DATA, spread_queries
from _peers_adapters import bcaco_row, child_run, pyastar2d_solver, tcod_solver
from _peers_cases import Case, Query
from _peers_report import fmt_bytes, fmt_ms, median_time, verdict

# ---------------------------------------------------------------------------------------------------------
# Grid A*: bcaco's astar and theta-star against libtcod and pyastar2d, interleaved per query
# ---------------------------------------------------------------------------------------------------------


def agreement(lengths: list[float], optima: list[float]) -> str:
    same = sum(1 for a, b in zip(lengths, optima, strict=True) if abs(a - b) <= 1e-6 * max(b, 1.0))
    return f"{same}/{len(optima)}"


def grid_astar_section(
    grid, queries: list[Query], collision: str, repeats: int = 5
) -> list[tuple[str, bool]]:
    """bcaco astar / theta-star against libtcod (and pyastar2d), every query timed interleaved (one query:
    each library in turn, the fastest of ``repeats``); medians over the queries. bcaco: ``time_s`` (search)
    and the wall time of ``bcaco.plan`` (validation, search, result); libtcod: wall time of the whole
    call (cost array, graph, search, path)."""
    occ = grid.occupancy
    try:
        tcod_solve, tcod_name = tcod_solver(occ, collision)
    except ImportError:
        print("  libtcod not installed (pip install -e '.[bench]'): skipped")
        return []
    try:
        pya = pyastar2d_solver(occ)
    except ImportError:
        pya = None
    ref = [bcaco.plan(grid, q.start, q.goal, planner="astar", collision=collision) for q in queries]
    optima = [
        q.optimum if collision == "strict" and q.optimum is not None else r.length
        for q, r in zip(queries, ref, strict=True)
    ]
    cols = {k: [] for k in ("astar time_s", "astar wall", "theta time_s", "theta wall", "tcod", "pyastar2d")}
    lens = {k: [] for k in ("astar", "theta", "tcod", "pyastar2d")}
    for q in queries:
        best = {k: math.inf for k in cols}
        for _ in range(repeats):
            for planner, key in (("astar", "astar"), ("theta-star", "theta")):
                t0 = time.perf_counter()
                r = bcaco.plan(grid, q.start, q.goal, planner=planner, collision=collision)
                wall = time.perf_counter() - t0
                best[f"{key} time_s"] = min(best[f"{key} time_s"], r.time_s)
                best[f"{key} wall"] = min(best[f"{key} wall"], wall)
                length = r.length
            t0 = time.perf_counter()
            cells = tcod_solve(q.start, q.goal)
            best["tcod"] = min(best["tcod"], time.perf_counter() - t0)
            if pya is not None:
                t0 = time.perf_counter()
                pcells = pya(q.start, q.goal)
                best["pyastar2d"] = min(best["pyastar2d"], time.perf_counter() - t0)
        for k in cols:
            cols[k].append(best[k])
        lens["astar"].append(bcaco.plan(grid, q.start, q.goal, planner="astar", collision=collision).length)
        lens["theta"].append(length)
        ok = (
            bool(cells)
            and cells[0] == q.start
            and cells[-1] == q.goal
            and bcaco.path_is_free(occ, cells, collision)
        )
        lens["tcod"].append(bcaco.planners.path_length(cells) if ok else math.inf)
        if pya is not None:
            ok = bool(pcells) and bcaco.path_is_free(occ, pcells, "touch")
            lens["pyastar2d"].append(bcaco.planners.path_length(pcells) if ok else math.inf)
    med = {k: statistics.median(v) if v and not math.isinf(v[0]) else math.nan for k, v in cols.items()}
    print(f"  {'planner':<58}{'median ms':>10}{'= optimum':>11}")
    rows = [
        ("bcaco astar, time_s", med["astar time_s"], agreement(lens["astar"], optima)),
        ("bcaco astar, bcaco.plan wall", med["astar wall"], ""),
        ("bcaco theta-star, time_s (any-angle; not compared with the optimum)", med["theta time_s"], ""),
        (f"libtcod {tcod_name}, wall", med["tcod"], agreement(lens["tcod"], optima)),
    ]
    if pya is not None:
        rows.append(
            (
                "pyastar2d (non-octile: diagonal cost 1, corner cutting), wall",
                med["pyastar2d"],
                agreement(lens["pyastar2d"], optima),
            )
        )
    for label, t, agree in rows:
        print(f"  {label:<58}{fmt_ms(t):>10}{agree:>11}")
    n = len(queries)
    out = [
        (
            f"astar time_s <= 1.0 x libtcod wall: {med['astar time_s'] / med['tcod']:.2f} x",
            med["astar time_s"] <= med["tcod"],
        ),
        (
            f"bcaco.plan astar wall <= 1.3 x libtcod wall: {med['astar wall'] / med['tcod']:.2f} x",
            med["astar wall"] <= 1.3 * med["tcod"],
        ),
        (
            f"theta-star time_s <= 1.5 x astar's: {med['theta time_s'] / med['astar time_s']:.2f} x",
            med["theta time_s"] <= 1.5 * med["astar time_s"],
        ),
        (
            f"astar = optimum of the rule on every query: {agreement(lens['astar'], optima)}",
            agreement(lens["astar"], optima) == f"{n}/{n}",
        ),
    ]
    for text, ok in out:
        print(f"  target  {text:<96} {verdict(ok)}")
    return out


# ---------------------------------------------------------------------------------------------------------
# Large maps
# ---------------------------------------------------------------------------------------------------------


def anya_lengths(folder: Path, name: str) -> list[float] | None:
    path = folder / "results" / f"anya_{name}_result.csv"
    if not path.exists():
        return None
    lines = path.read_text().splitlines()
    head = lines[0].split(";")
    k = head.index("length")
    return [float(line.split(";")[k]) for line in lines[1:] if line.strip()]


def large_maps(n_queries: int, bc_queries: int, cap_s: float) -> list[tuple[str, bool]]:
    folder = DATA / "movingai" / "anyangle"
    verdicts: list[tuple[str, bool]] = []
    print(
        "\n== Large maps: ../shared/data/movingai/anyangle (strict; queries spread over the .scen lengths) =="
    )
    if not (folder / "maps").is_dir():
        print(f"skipped: {folder / 'maps'} not found")
        return verdicts
    names = sorted(p.stem for p in (folder / "maps").glob("*.map"))
    print(
        f"{'map':<16}{'size':>10}{'load s':>8}  {'queries':>7}{'astar ms':>10}{'=scen':>7}{'theta ms':>10}"
        f"{'theta<=astar':>13}{'theta/ANYA':>11}"
    )
    grids = {}
    for name in names:
        t0 = time.perf_counter()
        grid = bcaco.load_map(folder / "maps" / f"{name}.map")
        load = time.perf_counter() - t0
        grids[name] = grid
        scen = bcaco.maps.read_scen(folder / "scen" / f"{name}.map.scen")
        anya = anya_lengths(folder, name)
        picks = spread_queries(scen, n_queries)
        index = {id(q): i for i, q in enumerate(scen)}
        case = Case(name, grid, "strict", [Query(q.start, q.goal, q.optimal_length) for q in picks], 1, "")
        astar, theta = bcaco_row(case, "astar"), bcaco_row(case, "theta-star")
        same = sum(
            1
            for r in astar.runs
            if r.valid and abs(r.length - case.queries[r.query].optimum) < 1e-6 * r.length
        )
        never = sum(
            1 for a, t in zip(astar.runs, theta.runs, strict=True) if t.valid and t.length <= a.length + 1e-9
        )
        ratio = "—"
        if anya is not None:
            opt = [anya[index[id(p)]] for p in picks]
            ratio = f"{np.mean([t.length / a for t, a in zip(theta.runs, opt, strict=True)]):.4f}"
        size = f"{grid.width}x{grid.height}"
        print(
            f"{name:<16}{size:>10}{load:>8.3f}  {len(picks):>7}{fmt_ms(median_time(astar)):>10}"
            f"{f'{same}/{len(picks)}':>7}{fmt_ms(median_time(theta)):>10}"
            f"{f'{never}/{len(picks)}':>13}{ratio:>11}"
        )
        verdicts.append((f"{name}: loads in <= 2 s ({load:.3f} s)", load <= 2.0))
        ok = all(r.valid for r in astar.runs + theta.runs)
        verdicts.append((f"{name}: astar and theta-star plan every query ({len(picks)} queries)", ok))
    print("  (theta/ANYA: ANYA's optimum uses corner-point endpoints, a close reference, not a bound)")
    for text, ok in verdicts:
        print(f"  target  {text:<96} {verdict(ok)}")
    # bc-aco on the 512x512 maps
    print(
        f"\nbc-aco (default parameters) on the 512x512 maps, {bc_queries} queries each, "
        f"cap {cap_s:g} s a run:"
    )
    for name, grid in grids.items():
        if grid.shape != (512, 512):
            continue
        scen = bcaco.maps.read_scen(folder / "scen" / f"{name}.map.scen")
        picks = spread_queries(scen, bc_queries + 1)[1:]  # the longest, and evenly below it
        spec = {"kind": "file", "path": str(folder / "maps" / f"{name}.map")}
        with Worker() as worker:
            for q in picks:
                job = {
                    "map": spec,
                    "start": list(q.start),
                    "goal": list(q.goal),
                    "planner": "bc-aco",
                    "collision": "strict",
                    "seed": 0,
                }
                out = worker.run(job, cap_s)
                run = child_run(out, 0, 0, Query(q.start, q.goal), grid.occupancy, "strict")
                theta = bcaco.plan(grid, q.start, q.goal, planner="theta-star")
                chosen = out.get("params", {})
                lengths = f"octile {q.optimal_length:.1f}, theta-star {theta.length:.1f}"
                print(f"  {name} {q.start}->{q.goal} ({lengths}):")
                detail = (
                    f"{run.time_s:.2f} s, memory estimate {fmt_bytes(run.mem_estimate)}, peak RSS "
                    f"{fmt_bytes(run.peak_rss)}, candidates={chosen.get('candidates')}, "
                    f"max_step={chosen.get('max_step')}"
                )
                if run.valid:
                    ratio = run.length / theta.length
                    print(f"    ok, length {run.length:.2f} = {ratio:.3f} x theta-star; {detail}")
                elif run.status == "failed":
                    print(f"    no path ({run.note}); {detail}")
                else:
                    print(f"    {run.status}: {run.note}")
                within = run.status in ("ok", "failed", "invalid")  # it ran, and was not refused or killed
                verdicts.append(
                    (f"{name}: bc-aco runs within the memory limit ({q.start}->{q.goal})", within)
                )
                print(f"  target  {verdicts[-1][0]:<96} {verdict(within)}")
                print(f"  info    bc-aco found a valid path: {'yes' if run.valid else 'no'}")
    return verdicts
