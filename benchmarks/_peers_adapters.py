"""How ``peers.py`` runs each planner on a :class:`~_peers_cases.Case`, one :class:`~_peers_cases.Row` per
planner: bcaco's searches in this process, python-pathfinding's A*, BC-ACO in a child process
(``_child.py``), OMPL's planners (``_ompl.py``), and the libtcod and pyastar2d solvers that
``_peers_sections.grid_astar_section`` times.

Every returned path is re-validated before its run counts as a success (status ``ok``).
"""

from __future__ import annotations

import math

import numpy as np

import bcaco
from _child import Worker
from _peers_cases import FRESH_ROW, PF_NEXT, Case, Query, Row, Run, centre
from _segment import polyline_first_collision_exact, segment_free_xy
from _timing import pathfinding_search, seeded_runs
from bcaco.geometry import segment_free_kernel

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
# libtcod and pyastar2d: grid A* in C / C++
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


# ---------------------------------------------------------------------------------------------------------
# bc-aco in a child process
# ---------------------------------------------------------------------------------------------------------


def bc_aco_rows(case: Case, spec: dict, cap_s: float) -> list[Row]:
    """Default BC-ACO (also with no candidate rows kept from earlier runs on the map) and ``prune=True``,
    same seeds; the child measures time and peak memory."""
    rows = [Row("bc-aco"), Row(FRESH_ROW), Row("bc-aco prune=True")]
    occ = case.grid.occupancy
    # python-pathfinding timed again per query, right before that query's bc-aco runs: a machine's speed
    # drifts over tens of seconds, which a ratio of two blocks timed apart would carry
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
    try:  # imported here: a bcaco without the float polyline test (or with another signature) falls back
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
    """Whether ``free_xy`` gives bcaco's exact centre-to-centre answer on ``n`` random cell pairs."""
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
