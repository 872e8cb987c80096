"""bcaco against the planners a user would pick instead (issues 7 and 12): the same maps and queries for
bcaco's planners, python-pathfinding's A*, libtcod's and pyastar2d's grid A* and OMPL's RRTConnect, RRT*
and BIT*.

    .venv/bin/python benchmarks/peers.py [--quick] [--queries 20] [--budgets 0.1,1] [--no-ompl] [--no-large]
    .venv/bin/python benchmarks/peers.py --grid-astar-only [--queries 20]

Maps: MovingAI ``Berlin_1_256`` and ``lak303d`` and ``room-32-32-4`` (queries spread over the lengths of the
``-even-1.scen`` file, the longest included; MovingAI rule = ``collision="strict"``), the literature
``g20_classic`` ((0,0) → (19,19), ``collision="touch"``, the paper's setting; several seeds), and a section
on the large any-angle benchmark maps (512×512, 1024×1024). Data is looked up in
``<project>/../shared/data``; a map that is absent is skipped with a message.

Who runs how:

* bcaco "astar", "theta-star" (and "exact" where its visibility graph is small): in this process, each
  query timed as the fastest of 3 identical runs (``time_s``: planning only, kernels warmed up).
* bcaco "bc-aco", default parameters, and with ``prune=True``: in a child process (``_child.py``), one seed
  per query (several on g20_classic), with a per-run time cap; its peak memory is measured there (resident
  high-water mark above the child's size after warm-up) next to the planner's own estimate
  (``stats["memory_bytes"]``).
* python-pathfinding's ``AStarFinder`` with ``DiagonalMovement.only_when_no_obstacle`` (= no corner cutting
  = ``strict``; ``always`` for ``touch``): fastest of 3, a fresh ``Grid`` each time (built outside the
  timing).
* libtcod (PyPI ``tcod``), on Berlin, both rules, interleaved with bcaco per query: ``tcod.path.AStar``
  for ``touch`` (libtcod's diagonal rule cuts corners), ``tcod.path.CustomGraph`` whose diagonal edges need
  both side cells free for ``strict``; its wall time includes building the cost array and graph. pyastar2d
  (C++) as a labelled non-octile reference (diagonal steps cost 1). Each gets an agreement column: queries
  whose length equals the optimum of the rule (the ``.scen`` optimum under strict, bcaco astar's under
  touch).
* OMPL (``_ompl.py``): a 2-D real-vector space over [0, W] × [0, H], validity and motion validators that
  test points and segments against the obstacle squares under the same rule, fixed time budgets. RRT* and
  BIT* are anytime planners and use their whole budget; RRTConnect stops at its first solution.

Every returned path is re-validated before it counts as a success: bcaco's paths with
``bcaco.path_is_free``; OMPL's (arbitrary float vertices) against the obstacle squares with bcaco's float
polyline test (``bcaco.geometry.polyline``, where present) and an exact rational test (``_segment.py``),
and its ends must be the query's centres. Lengths are reported as a ratio to the best valid length any
planner found for the same query (OMPL's vertices need not be cell centres, so its paths may be shorter
than the centre-to-centre optimum "exact"). Times are medians over the runs.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import bcaco
from _child import Worker
from _maps import DATA, movingai_map, spread_queries
from _segment import polyline_first_collision_exact, segment_free_xy, self_check
from _timing import pathfinding_search, seeded_runs
from bcaco.errors import format_bytes

GIB = 2**30
MAPS = ("Berlin_1_256", "lak303d", "room-32-32-4", "g20_classic")


# ---------------------------------------------------------------------------------------------------------
# Cases, runs
# ---------------------------------------------------------------------------------------------------------


@dataclass
class Query:
    start: tuple[int, int]
    goal: tuple[int, int]
    optimum: float | None = None  # the .scen octile optimum (strict 8-neighbour), when known


@dataclass
class Case:
    name: str
    grid: bcaco.GridMap
    collision: str
    queries: list[Query]
    seeds: int  # runs per query of the stochastic planners
    source: str


@dataclass
class Run:
    query: int
    seed: int
    status: str  # ok / failed / invalid / refused / timeout / error
    length: float = math.inf
    time_s: float = math.nan
    peak_rss: int | None = None
    mem_estimate: int | None = None
    note: str = ""

    @property
    def valid(self) -> bool:
        return self.status == "ok"


@dataclass
class Row:
    label: str
    runs: list[Run] = field(default_factory=list)
    skipped: str = ""
    info: set[str] = field(default_factory=set)  # e.g. the candidate sets a planner chose


def movingai_case(name: str, n_queries: int) -> Case | None:
    found = movingai_map(name)
    if found is None:
        print(f"skipped {name}: not found under {DATA / 'movingai' / 'mapf' / name}")
        return None
    map_path, scen_path = found
    grid = bcaco.load_map(map_path)
    queries = [
        Query(q.start, q.goal, q.optimal_length)
        for q in spread_queries(bcaco.maps.read_scen(scen_path), n_queries)
    ]
    return Case(name, grid, "strict", queries, 1, scen_path.name)


def literature_case(n_seeds: int) -> Case:
    grid = bcaco.maps.literature("g20_classic")
    return Case(
        "g20_classic", grid, "touch", [Query((0, 0), (19, 19))], n_seeds, "literature, paper's setting"
    )


def centre(cell) -> tuple[float, float]:
    return (cell[1] + 0.5, cell[0] + 0.5)


# ---------------------------------------------------------------------------------------------------------
# bcaco in process, python-pathfinding
# ---------------------------------------------------------------------------------------------------------


def bcaco_row(case: Case, planner: str, repeats: int = 3) -> Row:
    row = Row(planner)
    occ = case.grid.occupancy
    for qi, q in enumerate(case.queries):
        try:  # deterministic: one "seed", the fastest of `repeats` identical runs after a warm-up
            results, times = seeded_runs(case.grid, q.start, q.goal, planner, 1, repeats, case.collision)
        except bcaco.MemoryLimitError as e:
            row.runs.append(Run(qi, 0, "refused", note=str(e), mem_estimate=e.estimate_bytes))
            continue
        res, t = results[0], times[0]
        ok = bool(res) and res.path[0] == q.start and res.path[-1] == q.goal
        ok = ok and bcaco.path_is_free(occ, res.path, case.collision)
        status = "ok" if ok else ("invalid" if res else str(res.status))
        row.runs.append(
            Run(qi, 0, status, res.length if ok else math.inf, t, None, res.stats.get("memory_bytes"))
        )
    return row


#: python-pathfinding's A*, timed again right next to each query's bc-aco runs (see :func:`bc_aco_rows`).
PF_NEXT = "pathfinding A*, interleaved"


def pathfinding_timer(case: Case, repeats: int = 3):
    """``time(q) -> Run`` of python-pathfinding's A* on one query (the fastest of ``repeats``), or None
    when it is not installed."""
    search = pathfinding_search(case.grid.occupancy, case.collision)
    if search is None:
        return None

    def time_query(qi: int, q: Query) -> Run:
        runs = [search(q.start, q.goal) for _ in range(repeats)]
        best, cells = min(t for t, _ in runs), runs[-1][1]
        ok = bool(cells) and cells[0] == q.start and cells[-1] == q.goal
        ok = ok and bcaco.path_is_free(case.grid.occupancy, cells, case.collision)
        length = bcaco.planners.path_length(cells) if ok else math.inf
        return Run(qi, 0, "ok" if ok else "invalid", length, best)

    return time_query


def pathfinding_row(case: Case, repeats: int = 3) -> Row:
    time_query = pathfinding_timer(case, repeats)
    if time_query is None:
        return Row("python-pathfinding A*", skipped="not installed (pip install -e '.[bench]')")
    row = Row("python-pathfinding A*")
    row.runs = [time_query(qi, q) for qi, q in enumerate(case.queries)]
    return row


# ---------------------------------------------------------------------------------------------------------
# libtcod and pyastar2d: grid A* in C / C++, against bcaco's astar and theta-star, interleaved per query
# ---------------------------------------------------------------------------------------------------------

#: Integer edge costs of the libtcod strict graph: 1 and sqrt(2) to 5 digits (ties aside, the same optima).
TCOD_CARDINAL, TCOD_DIAGONAL = 100000, 141421
DIRECTIONS = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def tcod_solver(occ: np.ndarray, collision: str):
    """``solve(start, goal) -> cells`` with libtcod, building everything it needs inside the call.

    ``touch``: ``tcod.path.AStar`` on the cost array (it cuts corners between diagonal obstacles, the touch
    rule). ``strict``: ``tcod.path.CustomGraph`` whose diagonal edges carry the condition that both cells
    beside them are free (no corner cutting), costs 1 and sqrt(2) scaled to integers, octile heuristic.
    """
    import tcod.path

    free = (~occ).astype(np.int8)
    if collision == "touch":

        def solve(start, goal):
            astar = tcod.path.AStar(free.copy(), diagonal=math.sqrt(2.0))  # cost array + AStar + get_path
            path = astar.get_path(start[0], start[1], goal[0], goal[1])  # without the start
            return [tuple(start), *(tuple(c) for c in path)] if path else []

        return solve, "tcod.path.AStar"
    h, w = occ.shape
    conditions = {}
    for dr, dc in DIRECTIONS:
        if dr and dc:  # both side cells free, seen from the source node
            pad = np.zeros((h + 2, w + 2), dtype=np.int8)
            pad[1:-1, 1:-1] = free
            conditions[dr, dc] = (
                pad[1 + dr : h + 1 + dr, 1 : w + 1] & pad[1 : h + 1, 1 + dc : w + 1 + dc]
            ).copy()

    def solve(start, goal):
        graph = tcod.path.CustomGraph(occ.shape)
        cost = free.copy()
        for d in DIRECTIONS:
            diagonal = d[0] != 0 and d[1] != 0
            graph.add_edge(
                d, TCOD_DIAGONAL if diagonal else TCOD_CARDINAL, cost=cost, condition=conditions.get(d)
            )
        graph.set_heuristic(cardinal=TCOD_CARDINAL, diagonal=TCOD_DIAGONAL)
        pf = tcod.path.Pathfinder(graph)
        pf.add_root(start)
        path = pf.path_to(goal)
        return (
            [tuple(int(v) for v in c) for c in path.tolist()]
            if len(path) and tuple(path[0]) == tuple(start)
            else []
        )

    return solve, "tcod.path.CustomGraph (diagonals need both side cells)"


def pyastar2d_solver(occ: np.ndarray):
    """pyastar2d's C++ A* (8-neighbour, diagonal moves cost 1 like straight ones: not octile, and it cuts
    corners): a labelled non-octile reference."""
    import pyastar2d

    weights = np.where(occ, np.inf, 1.0).astype(np.float32)

    def solve(start, goal):
        path = pyastar2d.astar_path(weights, tuple(start), tuple(goal), allow_diagonal=True)
        return [] if path is None else [tuple(int(v) for v in c) for c in path]

    return solve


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
# bc-aco in a child process
# ---------------------------------------------------------------------------------------------------------


#: BC-ACO with the lazy rows of earlier runs dropped before each run (LAZY_CACHE cleared): a first run.
FRESH_ROW = "bc-aco, rows not kept"


def bc_aco_rows(case: Case, spec: dict, cap_s: float) -> list[Row]:
    """Default BC-ACO (also with no candidate rows kept from earlier runs on the map) and ``prune=True``,
    same seeds; the child measures time and peak memory."""
    rows = [Row("bc-aco"), Row(FRESH_ROW), Row("bc-aco prune=True")]
    occ = case.grid.occupancy
    # python-pathfinding timed again per query, right before that query's bc-aco runs: this VM's speed
    # drifts by up to 1.6 x over tens of seconds, which a ratio of two blocks timed apart would carry
    pf_time = pathfinding_timer(case)
    pf_next = Row(PF_NEXT)
    with Worker() as worker:
        for qi, q in enumerate(case.queries):
            if pf_time is not None:
                pf_next.runs.append(pf_time(qi, q))
            for seed in range(case.seeds):
                for row, params in zip(rows, ({}, {}, {"prune": True}), strict=True):
                    job = {
                        "fresh_rows": row.label == FRESH_ROW,
                        "map": spec,
                        "start": list(q.start),
                        "goal": list(q.goal),
                        "planner": "bc-aco",
                        "collision": case.collision,
                        "seed": seed,
                        "params": params,
                        "repeats": 3,
                    }
                    out = worker.run(job, cap_s)
                    row.runs.append(child_run(out, qi, seed, q, occ, case.collision))
                    chosen = out.get("params", {})
                    if "candidates" in chosen:
                        row.info.add(f"candidates={chosen['candidates']}, max_step={chosen.get('max_step')}")
    return rows + ([pf_next] if pf_next.runs else [])


def child_run(out: dict, qi: int, seed: int, q: Query, occ, collision: str) -> Run:
    status = out.get("status", "error")
    run = Run(
        qi,
        seed,
        status,
        peak_rss=out.get("peak_rss_bytes"),
        mem_estimate=out.get("memory_estimate"),
        note=out.get("message", ""),
    )
    if status == "ok":
        path = [tuple(c) for c in out["path"]]
        ok = path[0] == q.start and path[-1] == q.goal and bcaco.path_is_free(occ, path, collision)
        run.status = "ok" if ok else "invalid"
        run.length = bcaco.planners.path_length(path) if ok else math.inf
    if status in ("ok", "failed"):
        run.time_s = out["time_s"]
    elif "prune" in run.note and ("unknown" in run.note or "unexpected" in run.note):
        run.status = "n/a"
    return run


# ---------------------------------------------------------------------------------------------------------
# OMPL
# ---------------------------------------------------------------------------------------------------------


def float_segment_tests(occ: np.ndarray, collision: str):
    """``(free_xy, name, revalidate)``: the motion validator's segment test and the path re-validation.

    bcaco's float segment test (``bcaco.geometry.polyline``) is used where it exists and agrees with
    bcaco's exact centre-to-centre kernel on this map; otherwise ``_segment.segment_free_xy``.
    """
    strict = 1 if collision == "strict" else 0
    occ = np.ascontiguousarray(occ, dtype=bool)
    free_xy, name, bcaco_polyline, allowed = None, "", None, None
    try:
        from bcaco.geometry.polyline import EPS, polyline_first_collision, segment_collides_kernel

        # lattice points where a touch-rule corner passage is permitted: every one (SPEC's touch rule)
        allowed = np.full((occ.shape[0] + 1, occ.shape[1] + 1), not strict, dtype=bool)

        def free_bcaco(x0, y0, x1, y1):
            return not segment_collides_kernel(occ, allowed, x0, y0, x1, y1, strict, EPS)

        if agrees_with_centre_kernel(occ, strict, free_bcaco):
            free_xy, name = free_bcaco, "bcaco.geometry.polyline (float, conservative by 1e-9)"
            bcaco_polyline = polyline_first_collision
    except (ImportError, TypeError, AttributeError):
        pass
    if free_xy is None:

        def free_xy(x0, y0, x1, y1):
            return segment_free_xy(occ, x0, y0, x1, y1, strict)

        name = "benchmarks/_segment.py segment_free_xy (float Liang–Barsky)"

    def revalidate(points: np.ndarray) -> bool:
        if bcaco_polyline is not None and bcaco_polyline(occ, points, collision, allowed) >= 0:
            return False
        return polyline_first_collision_exact(occ, points, strict) < 0

    return free_xy, name, revalidate


def agrees_with_centre_kernel(occ, strict, free_xy, n: int = 400, seed: int = 1) -> bool:
    from bcaco.geometry import segment_free_kernel

    rng = np.random.default_rng(seed)
    h, w = occ.shape
    for _ in range(n):
        r0, r1 = (int(v) for v in rng.integers(0, h, 2))
        c0, c1 = (int(v) for v in rng.integers(0, w, 2))
        want = bool(segment_free_kernel(occ, r0, c0, r1, c1, strict))
        if bool(free_xy(c0 + 0.5, r0 + 0.5, c1 + 0.5, r1 + 0.5)) != want:
            return False
    return True


def ompl_rows(case: Case, budgets: list[float]) -> tuple[list[Row], str]:
    import _ompl

    occ = case.grid.occupancy
    free_xy, name, revalidate = float_segment_tests(occ, case.collision)
    rows = []
    with _ompl.OmplGrid(case.grid.width, case.grid.height, free_xy) as world:
        for budget in budgets:
            for label in _ompl.PLANNERS:
                if label == "RRTConnect+simplify" and budget != max(budgets):
                    continue
                row = Row(f"OMPL {label} {budget:g} s")
                for qi, q in enumerate(case.queries):
                    a, b = centre(q.start), centre(q.goal)
                    for seed in range(case.seeds):
                        pts, t, calls = world.solve(label, a, b, budget)
                        if pts is None:
                            row.runs.append(Run(qi, seed, "failed", time_s=t, note=f"{calls} motion checks"))
                            continue
                        ends = np.allclose(pts[0], a, atol=1e-9) and np.allclose(pts[-1], b, atol=1e-9)
                        ok = ends and revalidate(pts)
                        length = float(np.sum(np.hypot(*np.diff(pts, axis=0).T))) if ok else math.inf
                        row.runs.append(
                            Run(
                                qi,
                                seed,
                                "ok" if ok else "invalid",
                                length,
                                t,
                                None,
                                None,
                                f"{calls} motion checks",
                            )
                        )
                rows.append(row)
    return rows, name


# ---------------------------------------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------------------------------------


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
    """The issue-7 targets that apply to this map; returns ``(text, passed)`` for the summary."""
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
                if ref and ref.runs:  # issue 12: repeated runs on the map (its rows kept), as a map's queries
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


# ---------------------------------------------------------------------------------------------------------


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="5 queries a map, one OMPL budget, fewer seeds")
    ap.add_argument("--queries", type=int, default=None, help="queries per MovingAI map (default 20)")
    ap.add_argument("--budgets", default=None, help="OMPL time budgets in seconds (default 0.1,1)")
    ap.add_argument("--cap", type=float, default=None, help="time cap of one bc-aco run, s (default 120)")
    ap.add_argument("--no-ompl", action="store_true", help="leave out OMPL")
    ap.add_argument("--no-large", action="store_true", help="leave out the 512x512 / 1024x1024 section")
    ap.add_argument("--maps", default=",".join(MAPS), help="comma-separated subset of the maps, or none")
    ap.add_argument(
        "--grid-astar-only", action="store_true", help="only the Berlin A* vs libtcod / pyastar2d section"
    )
    args = ap.parse_args(argv)
    n_queries = args.queries or (5 if args.quick else 20)
    budgets = [float(b) for b in (args.budgets or ("0.1" if args.quick else "0.1,1")).split(",")]
    cap = args.cap or (60.0 if args.quick else 120.0)
    seeds_g20 = 3 if args.quick else 10

    ompl_ok = False
    if not args.no_ompl:
        try:
            import _ompl

            _ompl.seed(1)
            ompl_ok = True
        except ImportError as e:
            print(f"OMPL not available ({e}); pip install -e '.[bench]'")
    print(f"bcaco {bcaco.__version__} vs python-pathfinding and OMPL; python {sys.version.split()[0]}")
    print(self_check(600, 600))

    if args.grid_astar_only:
        case = movingai_case("Berlin_1_256", n_queries)
        if case is None:
            return 0
        verdicts = []
        for rule in ("touch", "strict"):
            title = f"grid A* against libtcod and pyastar2d, {rule} rule, {n_queries} queries"
            print(f"\n-- {case.name}: {title} --")
            verdicts += grid_astar_section(case.grid, case.queries, rule)
        print("\n== Issue 12 grid-A* targets measured here ==")
        for text, ok in verdicts:
            print(f"  {verdict(ok)}  {text}")
        return 0

    chosen = [m for m in args.maps.split(",") if m in MAPS]

    def make_case(name: str) -> Case | None:
        return literature_case(seeds_g20) if name == "g20_classic" else movingai_case(name, n_queries)

    cases = [make_case(m) for m in chosen]
    cases = [c for c in cases if c is not None]
    verdicts: list[tuple[str, bool]] = []
    for case in cases:
        n_free = case.grid.free_count
        opt = [q.optimum for q in case.queries if q.optimum is not None]
        span = f", octile optima {min(opt):.1f}–{max(opt):.1f}" if opt else ""
        print(
            f"\n== {case.name} {case.grid.width}x{case.grid.height}, {n_free} free cells, {case.collision}; "
            f"{len(case.queries)} queries ({case.source}{span}), {case.seeds} seed(s) a query =="
        )
        rows = [pathfinding_row(case), bcaco_row(case, "astar"), bcaco_row(case, "theta-star")]
        from bcaco.geometry import visibility_memory_estimate

        vis = visibility_memory_estimate(n_free)
        if vis <= 256 * 2**20:
            rows.append(bcaco_row(case, "exact"))
        else:
            rows.append(
                Row(
                    "exact",
                    skipped=f"visibility graph of {n_free} free cells, ~{format_bytes(vis)} "
                    "by its estimate, rebuilt per query: too slow for this benchmark",
                )
            )
        spec = {"kind": "literature", "name": "g20_classic"} if case.name == "g20_classic" else None
        if spec is None:
            spec = {"kind": "file", "path": str(movingai_map(case.name)[0])}
        rows += bc_aco_rows(case, spec, cap)
        if ompl_ok:
            ompl, validator = ompl_rows(case, budgets)
            rows += ompl
        print_table(case, rows)
        if ompl_ok:
            print(f"  (OMPL motion validator: {validator};")
            print("   every OMPL path re-validated with it and with the exact rational test of _segment.py)")
        verdicts += print_targets(case, rows)
        if case.name == "Berlin_1_256":
            for rule in ("touch", "strict"):
                print(f"\n-- {case.name}: grid A* against libtcod and pyastar2d, {rule} rule, interleaved --")
                verdicts += [
                    (f"{case.name} {rule}: {t}", ok)
                    for t, ok in grid_astar_section(case.grid, case.queries, rule)
                ]

    if not args.no_large:
        verdicts += large_maps(2 if args.quick else 5, 1 if args.quick else 2, cap)

    print("\n== Issue 7 targets measured here ==")
    for text, ok in verdicts:
        print(f"  {verdict(ok)}  {text}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
