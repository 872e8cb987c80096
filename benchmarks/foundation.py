"""Foundation speed benchmark: BC-ACO planning time and its cost per candidate scan, the
visibility graph, ``bcaco.plan``'s per-call overhead, cold CLI processes, and python-pathfinding's A* on
the same maps, measured in one run.

    .venv/bin/python benchmarks/foundation.py [--runs 30] [--json out.json]

Planning time is ``PlanResult.time_s``: graph construction and search, no map loading, no JIT (the
kernels are warmed up first). Figures are medians over the runs (seeds 0..runs-1), each run timed as the
fastest of 3 identical repeats (see ``_timing.py``); process and graph timings are medians of repeats.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import bcaco
from _timing import median_ms, pathfinding_search, seeded_runs
from bcaco.geometry import build_graph

CASES = [
    # name, start, goal, collision, target median for a default bc-aco run (ms)
    ("g20_classic", (0, 0), (19, 19), "touch", 20.0),
    ("g30_pso", (29, 0), (0, 29), "touch", 40.0),
]


def bench_planner(grid, start, goal, collision, planner, runs, **params) -> dict:
    results, times = seeded_runs(grid, start, goal, planner, runs, collision=collision, **params)
    lengths = [r.length for r in results]
    out = {"median_ms": median_ms(times), "mean_length": float(np.mean(lengths)), "best": min(lengths)}
    scans = [r.stats.get("candidate_scans") for r in results]
    if all(scans):  # bc-aco counts the candidate entries its walks scan
        out["median_scans"] = float(statistics.median(scans))
        out["ns_per_scan"] = float(statistics.median(1e9 * t / n for t, n in zip(times, scans, strict=True)))
    return out


#: Calls a block of the per-call overhead figure (:func:`bench_overhead`).
OVERHEAD_CALLS = 200


def bench_overhead(
    grid, queries, collision, planner="astar", repeats=OVERHEAD_CALLS, blocks=5
) -> list[float]:
    """Medians (µs) of ``bcaco.plan`` wall time minus ``time_s`` over ``blocks`` blocks of ``repeats`` calls
    (cycling through ``queries``), after a first query on the map (which labels its components once).
    The best block is the figure, as the fastest of 3 runs is everywhere here: a VM's speed drifts over
    seconds, and a slow phase slows a whole block. The others show the spread."""
    bcaco.plan(grid, queries[0][0], queries[0][1], planner=planner, collision=collision)
    medians = []
    for _ in range(blocks):
        over = []
        for k in range(repeats):
            start, goal = queries[k % len(queries)]
            t = time.perf_counter()
            r = bcaco.plan(grid, start, goal, planner=planner, collision=collision)
            over.append(time.perf_counter() - t - r.time_s)
        medians.append(1e6 * statistics.median(over))
    return medians


def berlin_queries(n: int = 20):
    """``(grid, [(start, goal)])`` of Berlin_1_256's spread ``.scen`` queries, or None without the data."""
    from _maps import movingai_map, spread_queries

    found = movingai_map("Berlin_1_256")
    if found is None:
        return None
    grid = bcaco.load_map(found[0])
    return grid, [(q.start, q.goal) for q in spread_queries(bcaco.maps.read_scen(found[1]), n)]


def bench_rows(n_rows: int = 4000, repeats: int = 5) -> dict:
    """Lazy candidate rows (radius 16) by the visibility sweep against one segment test per cell, on
    ``n_rows`` consecutive nodes (an ant's neighbourhood, not random memory) of Berlin_1_256 and
    maze512-2-5, both rules, timed interleaved: µs a row, medians of ``repeats``."""
    from numba import njit

    from _maps import DATA, movingai_map
    from bcaco.geometry.candidates import NO_SWEEP, ensure_row, lazy_candidates
    from bcaco.geometry.graph import component_nodes

    @njit
    def rows_of(cs, idx):
        total = 0
        for i in idx:
            total += ensure_row(cs, i)[1]
        return total

    found = movingai_map("Berlin_1_256")
    maze = DATA / "movingai" / "anyangle" / "maps" / "maze512-2-5.map"
    maps = [("Berlin_1_256", found[0] if found else None), ("maze512-2-5", maze if maze.exists() else None)]
    out = {}
    for name, path in maps:
        if path is None:
            continue
        occ = bcaco.load_map(path).occupancy
        free = np.argwhere(~occ)
        for collision in ("strict", "touch"):
            rows, cols, node_of = component_nodes(occ, collision, tuple(free[len(free) // 2]))
            swept = lazy_candidates(occ, rows, cols, node_of, int(collision == "strict"), 16, 0)
            tested = swept._replace(sweep=NO_SWEEP)
            first = rows.shape[0] // 3
            idx = np.arange(first, min(first + n_rows, rows.shape[0]), dtype=np.int64)
            rows_of(swept, idx[:2]), rows_of(tested, idx[:2])
            ts, tt = [], []
            for _ in range(repeats):
                t = time.perf_counter()
                rows_of(tested, idx)
                tt.append(time.perf_counter() - t)
                t = time.perf_counter()
                rows_of(swept, idx)
                ts.append(time.perf_counter() - t)
            out[f"{name} {collision}"] = {
                "segment_tests_us": 1e6 * statistics.median(tt) / len(idx),
                "sweep_us": 1e6 * statistics.median(ts) / len(idx),
            }
    return out


def cold_command_ms(cmd: list[str], repeats: int) -> float:
    """Median wall time (ms) of ``repeats`` fresh processes running ``cmd``, after one run that fills
    numba's cache if it is cold."""
    subprocess.run(cmd, check=True, capture_output=True)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def bench_cold_planners(repeats=5) -> float:
    return cold_command_ms([sys.executable, "-m", "bcaco", "planners"], repeats)


def bench_graph(grid, start, collision, repeats=50) -> float:
    build_graph(grid.occupancy, collision, seed_cell=start)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        build_graph(grid.occupancy, collision, seed_cell=start)
        times.append(time.perf_counter() - t)
    return median_ms(times)


def pathfinding_seconds(search, start, goal) -> float:
    """One timed python-pathfinding search (:func:`_timing.pathfinding_search`), which must find a path."""
    seconds, cells = search(start, goal)
    assert cells, "python-pathfinding found no path"
    return seconds


def bench_pathfinding(grid, start, goal, collision, repeats=30) -> float | None:
    search = pathfinding_search(grid.occupancy, collision)
    if search is None:
        return None
    return median_ms([pathfinding_seconds(search, start, goal) for _ in range(repeats)])


def bench_ratio(grid, start, goal, collision, runs) -> dict | None:
    """bc-aco's default seeded runs and python-pathfinding's A* alternated, one of each in turn, each the
    fastest of 3 as everywhere here (a VM's speed drifts over seconds, which two blocks timed apart
    would carry into their ratio): each one's median (ms) and the ratio of the medians."""
    search = pathfinding_search(grid.occupancy, collision)
    if search is None:
        return None
    bc, pf, ns = [], [], []
    for seed in range(runs):
        kw = dict(planner="bc-aco", seed=seed, collision=collision)
        rep = [bcaco.plan(grid, start, goal, **kw) for _ in range(3)]
        bc.append(min(r.time_s for r in rep))
        ns.append(1e9 * bc[-1] / rep[0].stats["candidate_scans"])
        pf.append(min(pathfinding_seconds(search, start, goal) for _ in range(3)))
    bc_ms, pf_ms = median_ms(bc), median_ms(pf)
    return {
        "bc_aco_ms": bc_ms,
        "pathfinding_ms": pf_ms,
        "ratio": bc_ms / pf_ms,
        "ns_per_scan": statistics.median(ns),
    }


def bench_cold_cli(name, start, goal, collision, repeats=5) -> float:
    cmd = [
        sys.executable,
        "-m",
        "bcaco",
        "plan",
        f"literature:{name}",
        "--start",
        f"{start[0]},{start[1]}",
        "--goal",
        f"{goal[0]},{goal[1]}",
        "--collision",
        collision,
        "--seed",
        "0",
        "--json",
        os.devnull,
    ]
    return cold_command_ms(cmd, repeats)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=30, help="seeded runs per planner and map (default 30)")
    ap.add_argument("--json", help="also write the figures to this JSON file")
    args = ap.parse_args(argv)
    out: dict = {"runs": args.runs, "maps": {}}
    print(f"bcaco {bcaco.__version__} foundation benchmark, {args.runs} runs per figure, medians")
    print(f"{'map':<12} {'figure':<44} {'value':>10}  target")
    for name, start, goal, collision, target in CASES:
        grid = bcaco.maps.literature(name)
        row: dict = {}
        bc = bench_planner(grid, start, goal, collision, "bc-aco", args.runs)
        bc_index = bench_planner(grid, start, goal, collision, "bc-aco", args.runs, boost="index")
        row["bc-aco"] = bc
        row["bc-aco[index]"] = bc_index
        for ref in ("astar", "theta-star", "exact"):
            row[ref] = bench_planner(grid, start, goal, collision, ref, max(5, args.runs // 3))
        row["visibility_graph_ms"] = bench_graph(grid, start, collision)
        row["pathfinding_astar_ms"] = bench_pathfinding(grid, start, goal, collision)
        row["ratio_interleaved"] = bench_ratio(grid, start, goal, collision, args.runs)
        row["cold_cli_ms"] = bench_cold_cli(name, start, goal, collision)
        out["maps"][name] = row
        lines = [
            ("bc-aco run (default, boost=estimate)", bc["median_ms"], f"<= {target:.0f} ms"),
            ("bc-aco run (boost=index)", bc_index["median_ms"], ""),
            (
                "  mean length estimate / index",
                None,
                f"{bc['mean_length']:.4f} / {bc_index['mean_length']:.4f}",
            ),
            ("  exact optimum", None, f"{row['exact']['best']:.4f}"),
            ("astar", row["astar"]["median_ms"], ""),
            ("theta-star", row["theta-star"]["median_ms"], ""),
            ("exact (visibility graph + A*)", row["exact"]["median_ms"], ""),
            ("visibility graph (Algorithm 1)", row["visibility_graph_ms"], "<= 10 ms (30x30)"),
            ("cold `bcaco plan` process, warm numba cache", row["cold_cli_ms"], "<= 800 ms (idle machine)"),
        ]
        if "ns_per_scan" in bc:
            alt = row["ratio_interleaved"]
            alternated_scan = f"; in the alternated runs {alt['ns_per_scan']:.2f} ns" if alt else ""
            lines.append(
                (
                    "  bc-aco time_s per candidate scan",
                    None,
                    f"{bc['ns_per_scan']:.2f} ns ({bc['median_scans'] / 1e6:.2f} M a run; target <= 4.5 ns)"
                    + alternated_scan,
                )
            )
        pf = row["pathfinding_astar_ms"]
        if pf is not None:
            lines.append(("python-pathfinding A* (same map)", pf, ""))
            goal_x = "8" if name == "g20_classic" else "10"
            lines.append(("  ratio bc-aco run / python-pathfinding A*", None, f"{bc['median_ms'] / pf:.2f}x"))
            mix = row["ratio_interleaved"]
            pair = f"{mix['bc_aco_ms']:.2f} / {mix['pathfinding_ms']:.2f} ms"
            text = f"{mix['ratio']:.2f}x (<= {goal_x}x; {pair})"
            lines.append(("  the same, the two alternated run by run", None, text))
            lines.append(
                (
                    "  ratio python-pathfinding A* / bcaco astar",
                    None,
                    f"{pf / row['astar']['median_ms']:.1f}x",
                )
            )
        else:
            lines.append(("python-pathfinding A*", None, "not installed (pip install -e '.[bench]')"))
        for label, value, note in lines:
            v = f"{value:8.2f} ms" if value is not None else ""
            print(f"{name:<12} {label:<44} {v:>11}  {note}")
    g20 = bcaco.maps.literature("g20_classic")
    blocks = {"g20_classic astar": bench_overhead(g20, [((0, 0), (19, 19))], "touch")}
    berlin = berlin_queries()
    if berlin is not None:
        blocks["Berlin_1_256 astar"] = bench_overhead(berlin[0], berlin[1], "strict")
    out["plan_overhead_us"] = {label: min(b) for label, b in blocks.items()}
    out["plan_overhead_blocks_us"] = blocks
    out["cold_planners_ms"] = bench_cold_planners()
    out["rows"] = bench_rows()
    for label, r in out["rows"].items():
        ratio = r["segment_tests_us"] / r["sweep_us"]
        text = f"{r['segment_tests_us']:.1f} -> {r['sweep_us']:.1f} us ({ratio:.1f}x; >= 5x)"
        print(f"{'lazy rows':<12} {'segment tests -> sweep, ' + label:<44} {text}")
    targets = {"g20_classic astar": "<= 50 us", "Berlin_1_256 astar": "<= 100 us (after the first query)"}
    for label, b in blocks.items():
        spread = f"(best of {len(b)} blocks of {OVERHEAD_CALLS} calls; all {min(b):.1f}-{max(b):.1f})"
        text = f"{min(b):8.1f} us  {targets[label]} {spread}"
        print(f"{'overhead':<12} {'bcaco.plan wall - time_s, ' + label:<44} {text}")
    print(
        f"{'cold CLI':<12} {'`bcaco planners` process':<44} {out['cold_planners_ms']:8.1f} ms  <= 400 ms idle"
    )
    print(f"load average at the end: {', '.join(f'{v:.2f}' for v in os.getloadavg())}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
