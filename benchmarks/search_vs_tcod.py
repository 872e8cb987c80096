"""bcaco's grid A* and Theta* against libtcod's A*, query by query, in one process.

    .venv/bin/python benchmarks/search_vs_tcod.py [--queries 25] [--repeats 5] [--no-replica]
        [--json out.json]

**Map and queries.** Berlin_1_256 (``../shared/data/movingai/mapf/Berlin_1_256/``) and its
``Berlin_1_256-random-1.scen``: the scen's 1000 queries sorted by their optimal length (ties: file order)
and ``--queries`` of them taken at evenly spaced ranks, the first and the longest included
(``_maps.spread_queries``).

**The graph compared.** libtcod's ``tcod.path.AStar(cost, diagonal=sqrt 2)`` on the free-cell array (cost 1
free, 0 blocked) moves to the 8 neighbours; its cost callback reads the destination cell only, so a
diagonal step is allowed whenever the target cell is free, even between two blocked side cells: corner
cutting, which is bcaco's ``touch`` rule between centres (a diagonal step's segment only touches the two
side cells at a corner point). Straight steps cost 1, diagonal ones sqrt 2 (float32 in libtcod). The two
searches therefore run on the same 8-connected graph with the same costs, and their path lengths are
asserted equal on every query. (Under ``strict`` libtcod's ``AStar`` has no way to forbid corner cutting;
``benchmarks/peers.py`` uses a ``CustomGraph`` for that.)

**What is timed**, every query interleaved (each in turn, the fastest of ``--repeats``):

* ``astar time_s``: ``bcaco.plan(..., planner="astar", collision="touch").time_s`` — the search (buffer,
  padded grid, search, path), no validation or result building;
* ``plan wall``: the wall time of that whole ``bcaco.plan`` call (problem, checks, search, result);
* ``tcod search``: ``AStar.get_path`` on an ``AStar`` built beforehand (libtcod's ``TCOD_path_compute``:
  clearing its grids, the search, the path; and reading the path back);
* ``tcod wall``: building the ``AStar`` (cost array copy, its grids) and ``get_path``, the whole call;
* ``theta time_s``: ``bcaco.plan(..., planner="theta-star")``'s ``time_s`` beside it (libtcod has no
  Theta*, and the python-pathfinding in the bench extra has none either).

``astar time_s`` is compared with ``tcod search`` (search against search) and ``plan wall`` with ``tcod
wall`` (whole call against whole call).

**Expansions.** bcaco's come from ``result.stats["expanded"]``. libtcod does not count them, so a
pure-Python replica of its ``path_c.c`` search replays them (:func:`tcod_replica`: its binary heap keyed on
the float32 ``f`` only, its neighbour order, its Euclidean heuristic, its in-place re-keying of open
cells, and its stop as soon as the goal is first reached); the replica's path is asserted to be libtcod's
own, cell for cell, so the count is that of libtcod's search (``--no-replica`` skips it).
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import statistics
import sys
import time
from array import array

import numpy as np

import bcaco
from _maps import DATA, spread_queries

MAP = DATA / "movingai" / "mapf" / "Berlin_1_256"
SQRT2 = math.sqrt(2.0)


def f32(x: float) -> float:
    """``x`` rounded to float32 (libtcod computes its costs in float32)."""
    return float(np.float32(x))


def tcod_replica(free: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> tuple[list, int]:
    """``(cells, expanded)``: libtcod's old A* (``TCOD_path_compute`` of ``path_c.c``) replayed in Python
    on the int8 cost array ``free`` (1 free, 0 blocked), called as ``get_path(start[0], start[1], ...)``:
    ``x`` is the array's first index. ``expanded`` counts the cells taken from its heap.

    Its order: a binary min-heap of cells keyed on ``f = g + h`` (float32) alone, so equal keys come out
    in whatever order the heap's sift steps leave them; ``h`` is the Euclidean distance to the goal; a
    better path to an open cell lowers its key in place (a linear search of the heap, then a sift); a
    closed cell may get a better ``g`` but is not opened again; the search stops as soon as the goal gets
    a cost (when it is first generated, not when it is expanded).
    """
    xs, ys = free.shape  # libtcod's w and h
    cost = free.ravel(order="F").tolist()  # offset x + y * w
    n = xs * ys
    grid = array("f", bytes(4 * n))
    heur = array("f", bytes(4 * n))
    prev = [-1] * n
    diag = f32(SQRT2)
    ox, oy = start
    dx, dy = goal
    if start == goal:
        return [tuple(start)], 0
    dest = dx + dy * xs
    heap: list[int] = []

    def sift_up() -> None:
        child = len(heap) - 1
        while child > 0:
            parent = (child - 1) // 2
            if heur[heap[parent]] > heur[heap[child]]:
                heap[child], heap[parent] = heap[parent], heap[child]
                child = parent
            else:
                return

    def sift_down() -> None:
        cur, end, child = 0, len(heap) - 1, 1
        while child <= end:
            swap = cur
            value = heur[heap[cur]]
            cd = heur[heap[child]]
            if cd < value:
                swap, value = child, cd
            if child < end:
                c2 = heur[heap[child + 1]]
                if value > c2:
                    swap = child + 1
            if swap == cur:
                return
            heap[swap], heap[cur] = heap[cur], heap[swap]
            cur = swap
            child = 2 * cur + 1

    def reorder(offset: int) -> None:
        try:
            idx = heap.index(offset)
        except ValueError:
            return  # a closed cell: its cost changes, it is not opened again
        size = len(heap)
        value = heur[offset]
        if idx > 0:
            parent = (idx - 1) // 2
            pv = heur[heap[parent]]
            if value < pv:
                while idx > 0 and value < pv:
                    heap[parent], heap[idx] = offset, heap[parent]
                    idx = parent
                    if idx > 0:
                        parent = (idx - 1) // 2
                        pv = heur[heap[parent]]
                return
        while idx * 2 + 1 < size:
            child = idx * 2 + 1
            swap, sv = idx, value
            if heur[heap[child]] < value:
                swap, sv = child, heur[heap[child]]
            if child + 1 < size and heur[heap[child + 1]] < sv:
                swap = child + 1
            if swap == idx:
                return
            heap[swap], heap[idx] = heap[idx], heap[swap]
            idx = swap

    # i = 0..7: N, W, E, S, NW, NE, SW, SE in libtcod's (x, y)
    ddx = (0, -1, 1, 0, -1, 1, -1, 1)
    ddy = (-1, 0, 0, 1, -1, -1, 1, 1)
    heur[ox + oy * xs] = 1.0
    heap.append(ox + oy * xs)
    expanded = 0
    while grid[dest] == 0 and heap:
        off = heap[0]
        heap[0] = heap[-1]
        heap.pop()
        sift_down()
        expanded += 1
        x, y = off % xs, off // xs
        distance = grid[off]
        for i in range(8):
            cx, cy = x + ddx[i], y + ddy[i]
            if not (0 <= cx < xs and 0 <= cy < ys):
                continue
            o2 = cx + cy * xs
            walk = cost[o2]
            if walk <= 0:
                continue
            covered = f32(distance + f32(walk * (diag if i >= 4 else 1.0)))
            before = grid[o2]
            if before == 0:
                remaining = f32(math.sqrt((cx - dx) * (cx - dx) + (cy - dy) * (cy - dy)))
                grid[o2] = covered
                heur[o2] = covered + remaining
                prev[o2] = off
                heap.append(o2)
                sift_up()
            elif before > covered:
                grid[o2] = covered
                heur[o2] = heur[o2] - f32(before - covered)
                prev[o2] = off
                reorder(o2)
    if grid[dest] == 0:
        return [], expanded
    cells = []
    v = dest
    while v != ox + oy * xs:
        cells.append((v % xs, v // xs))
        v = prev[v]
    cells.append((ox, oy))
    return cells[::-1], expanded


def tcod_search(free: np.ndarray):
    """``(search, wall)``: libtcod's A* on ``free``, each ``(start, goal) -> cells`` (start included; empty
    when there is no path); ``search`` reuses one ``AStar``, ``wall`` builds it inside the call."""
    import tcod.path

    def cells_of(path: list, start) -> list:
        return [tuple(start), *(tuple(c) for c in path)] if path else []

    prepared = tcod.path.AStar(free, diagonal=SQRT2)

    def search(start, goal):
        return cells_of(prepared.get_path(start[0], start[1], goal[0], goal[1]), start)

    def wall(start, goal):
        astar = tcod.path.AStar(free.copy(), diagonal=SQRT2)
        return cells_of(astar.get_path(start[0], start[1], goal[0], goal[1]), start)

    return search, wall


def timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return time.perf_counter() - t0, out


def measure(queries, grid, repeats: int, replica: bool) -> list[dict]:
    occ = grid.occupancy
    free = np.ascontiguousarray(~occ).astype(np.int8)
    search, wall = tcod_search(free)
    for planner in ("astar", "theta-star"):  # kernels compiled / loaded, labels built
        bcaco.plan(grid, queries[0].start, queries[0].goal, planner=planner, collision="touch")
    rows = []
    for q in queries:
        gc.collect()
        best = dict.fromkeys(("astar", "wall", "theta", "tcod", "tcod_wall"), math.inf)
        for _ in range(repeats):
            t, r = timed(bcaco.plan, grid, q.start, q.goal, "astar", None, "touch")
            best["astar"] = min(best["astar"], r.time_s)
            best["wall"] = min(best["wall"], t)
            th = bcaco.plan(grid, q.start, q.goal, planner="theta-star", collision="touch")
            best["theta"] = min(best["theta"], th.time_s)
            t, cells = timed(search, q.start, q.goal)
            best["tcod"] = min(best["tcod"], t)
            t, _ = timed(wall, q.start, q.goal)
            best["tcod_wall"] = min(best["tcod_wall"], t)
        tcod_length = bcaco.planners.path_length(cells)
        if not (cells and bcaco.path_is_free(occ, cells, "touch")):
            raise AssertionError(f"libtcod's path for {q.start} -> {q.goal} is not a valid touch path")
        if abs(tcod_length - r.length) > 1e-6 * max(1.0, r.length):
            raise AssertionError(f"{q.start} -> {q.goal}: astar {r.length!r}, libtcod {tcod_length!r}")
        row = {
            "start": list(q.start), "goal": list(q.goal), "scen_length": q.optimal_length,
            "length": r.length, "expanded": int(r.stats["expanded"]),
            "theta_length": th.length, "theta_expanded": int(th.stats["expanded"]),
            "astar_ms": 1e3 * best["astar"], "wall_ms": 1e3 * best["wall"], "theta_ms": 1e3 * best["theta"],
            "tcod_ms": 1e3 * best["tcod"], "tcod_wall_ms": 1e3 * best["tcod_wall"],
        }  # fmt: skip
        if replica:
            rcells, expanded = tcod_replica(free, tuple(q.start), tuple(q.goal))
            if rcells != cells:
                raise AssertionError(f"{q.start} -> {q.goal}: the replica's path is not libtcod's")
            row["tcod_expanded"] = expanded
        rows.append(row)
    return rows


def report(rows: list[dict], argv: list[str]) -> dict:
    """Print the table and the summary; returns the summary."""
    replica = "tcod_expanded" in rows[0]
    head = "| # | start → goal | length | exp. astar | exp. tcod | astar time_s | tcod search | ratio |"
    head += " plan wall | tcod wall | ratio | theta time_s | exp. theta |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for i, r in enumerate(rows):
        texp = r["tcod_expanded"] if replica else "–"
        print(
            f"| {i + 1} | {tuple(r['start'])} → {tuple(r['goal'])} | {r['length']:.2f} | {r['expanded']} "
            f"| {texp} | {r['astar_ms']:.3f} ms | {r['tcod_ms']:.3f} ms | {r['astar_ms'] / r['tcod_ms']:.2f} "
            f"| {r['wall_ms']:.3f} ms | {r['tcod_wall_ms']:.3f} ms | {r['wall_ms'] / r['tcod_wall_ms']:.2f} "
            f"| {r['theta_ms']:.3f} ms | {r['theta_expanded']} |"
        )
    search = [r["astar_ms"] / r["tcod_ms"] for r in rows]
    whole = [r["wall_ms"] / r["tcod_wall_ms"] for r in rows]
    cross = [r["wall_ms"] / r["tcod_ms"] for r in rows]
    summary = {
        "time_s / tcod search": (statistics.median(search), min(search), max(search)),
        "plan wall / tcod wall": (statistics.median(whole), min(whole), max(whole)),
        "plan wall / tcod search": (statistics.median(cross), min(cross), max(cross)),
        "theta time_s / astar time_s": tuple(
            f([r["theta_ms"] / r["astar_ms"] for r in rows]) for f in (statistics.median, min, max)
        ),
    }
    print()
    print("| ratio | median | min | max |\n|---|---|---|---|")
    for k, (med, lo, hi) in summary.items():
        print(f"| {k} | {med:.2f} × | {lo:.2f} × | {hi:.2f} × |")
    exp = [r["expanded"] for r in rows]
    line = f"\nexpansions, median: astar {statistics.median(exp):.0f}"
    if replica:
        texp = [r["tcod_expanded"] for r in rows]
        ratio = [a / b for a, b in zip(exp, texp, strict=True)]
        line += (
            f", libtcod {statistics.median(texp):.0f}; astar / libtcod median {statistics.median(ratio):.2f}"
        )
        line += f", max {max(ratio):.2f}"
    print(line)
    med_ms = {
        k: statistics.median(r[k] for r in rows)
        for k in ("astar_ms", "wall_ms", "tcod_ms", "tcod_wall_ms", "theta_ms")
    }
    print("median ms: " + ", ".join(f"{k[:-3]} {v:.3f}" for k, v in med_ms.items()))
    s, w = summary["time_s / tcod search"], summary["plan wall / tcod wall"]
    print(f"target time_s median <= 0.7 x tcod search: {s[0]:.2f} x {'met' if s[0] <= 0.7 else 'NOT met'}")
    print(f"target no query above 1.5 x: max {s[2]:.2f} x {'met' if s[2] <= 1.5 else 'NOT met'}")
    print(f"target plan wall median <= 0.9 x tcod wall: {w[0]:.2f} x {'met' if w[0] <= 0.9 else 'NOT met'}")
    print("\ncommand: " + " ".join([".venv/bin/python", "benchmarks/search_vs_tcod.py", *argv]))
    return {"summary": summary, "median_ms": med_ms}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--queries", type=int, default=25)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--no-replica", action="store_true", help="do not count libtcod's expansions")
    ap.add_argument("--json", help="write the rows and the summary here")
    args = ap.parse_args(argv)
    try:
        import tcod.path  # noqa: F401  (the bench extra)
    except ImportError:
        print("libtcod is not installed (pip install -e '.[bench]')")
        return 1
    map_path, scen_path = MAP / "Berlin_1_256.map", MAP / "Berlin_1_256-random-1.scen"
    if not map_path.exists():
        print(f"no {map_path}")
        return 1
    grid = bcaco.load_map(map_path)
    queries = spread_queries(bcaco.maps.read_scen(scen_path), args.queries)
    rows = measure(queries, grid, args.repeats, not args.no_replica)
    out = report(rows, argv)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"rows": rows, **out}, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
