"""bcaco's exact corner mode beside the PyPI continuous shortest-path libraries extremitypathfinder and
pyvisgraph, on the same maps and queries, in one process.

    .venv/bin/python benchmarks/peers_continuous.py [--maps g20_classic,g30_pso,random-32-32-10,...]
        [--queries 10] [--repeat 3]

**The maps.** The literature maps ``g20_classic`` (the paper's (0,0) → (19,19)) and ``g30_pso``
((29,0) → (0,29)), endpoints the cells' centres; the MovingAI 32×32 MAPF maps ``random-32-32-10``,
``random-32-32-20``, ``room-32-32-4`` and ``maze-32-32-2``, ``--queries`` queries of each ``-even-1.scen``
spread over the lengths, the scen's ``(x, y)`` taken as lattice points (the GPPC convention). These are
the sizes the two libraries handle: both are Python (extremitypathfinder with numba kernels, pyvisgraph
pure Python), and pyvisgraph builds the whole visibility graph of the polygon vertices, about
O(n² log n) in Python: seconds for the ~300-500 vertices of a 32×32 map, where a 512×512 any-angle map has
tens of thousands. Data is looked up in ``<project>/../shared/data``; an absent map is skipped with a
message.

**The polygons.** The blocked cells are merged into polygons: per 4-connected component of blocked cells
its outer boundary along the grid lines (traced with the component on the right, turning toward it
where two of its cells meet only at a corner; collinear points dropped; free pockets enclosed by one
component are filled, as no query starts there). Two components that meet at a corner — a double corner —
give two polygons sharing that vertex. extremitypathfinder gets the map rectangle as its boundary polygon
(counter-clockwise) and the polygons as holes (clockwise); pyvisgraph gets the polygons (it takes no
boundary: a frame of polygons around the map makes its build fail, so its paths may leave the map).

**The rule their model matches.** Both block a segment only where it enters a polygon's interior: the
closed free space, in which grid lines between two blocked cells of one component are not free (they lie
inside its polygon) but a double corner is (two polygons touch there). That is corner mode's ``gppc``
except at double corners, which ``gppc`` refuses and ``touch`` allows; ``touch`` also frees the grid lines
between blocked cells. So every path they return is checked with bcaco's exact validator
(:func:`bcaco.validate_points`) under ``touch`` (which a path of their model passes) and under ``gppc``
(which it passes unless it goes through a double corner, or for pyvisgraph along or outside the map
border), and its length is compared with bcaco's exact optimum under both (for a path of their model
``touch`` ≤ theirs ≤ ``gppc``, equal to ``gppc`` wherever no double corner helps). A path the validator
refuses is a defect of the library's geometry (its visibility test in degenerate, collinear cases), and
the first violations of each library are printed under its map's table.

**Timing.** Our conversion: none (the grid is planned on directly); our preprocessing is
``stats["preprocess_s"]`` of the first "exact" corner-mode query on a fresh copy of the map (the corner
graph it builds and keeps), our query time ``time_s`` less that, the fastest of ``--repeat`` runs. Theirs:
the polygon conversion above (shared by both, timed once per map), their preprocessing
(``PolygonEnvironment.store``, which prepares its graph; ``VisGraph.build``) and their query
(``find_shortest_path``; ``shortest_path``), each the fastest of ``--repeat`` runs. Kernels (ours and
extremitypathfinder's numba) are warmed up first. Everything runs in this process, map by map, and the
ratios theirs / ours (preprocessing; the median over the queries of the per-query ratio) are of those
measurements.

A library that is not installed is skipped with the reason. pyvisgraph is in the ``bench`` extra (with
tqdm, which it imports without declaring); extremitypathfinder is not: every release of it pins
``numpy<2``, which would downgrade the project's numpy, so install it by hand to include it here (it runs
on numpy 2): ``pip install --no-deps extremitypathfinder 'networkx>=3,<4'``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import ndimage

import bcaco
from _maps import DATA, movingai_map, spread_queries
from bcaco import Point
from bcaco.maps import load_map, read_scen
from bcaco.maps.bundled import literature_info

MAPS = ("g20_classic", "g30_pso", "random-32-32-10", "random-32-32-20", "room-32-32-4", "maze-32-32-2")
#: Relative tolerance of "the same length".
RTOL = 1e-6

Query = tuple[Point, Point]
Polygon = list[tuple[int, int]]


# --------------------------------------------------------------------------------------------------
# the maps as polygons
# --------------------------------------------------------------------------------------------------


def boundary_loops(mask: np.ndarray) -> list[Polygon]:
    """The boundary loops of the cell set ``mask`` as lattice points ``(x, y)``: each directed edge has
    the set on its right (y down); at a lattice point with two ways on (two cells of the set meeting only
    at that corner) the loop turns right, toward its own cell, so cells that meet at a corner stay apart.
    Collinear points are dropped. Outer boundaries have a positive shoelace area, holes a negative one."""
    h, w = mask.shape
    m = np.zeros((h + 2, w + 2), dtype=bool)
    m[1:-1, 1:-1] = mask
    out: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for r, c in zip(*(a.tolist() for a in np.nonzero(mask)), strict=True):
        if not m[r, c + 1]:  # above
            out.setdefault((c, r), []).append((c + 1, r))
        if not m[r + 1, c + 2]:  # right
            out.setdefault((c + 1, r), []).append((c + 1, r + 1))
        if not m[r + 2, c + 1]:  # below
            out.setdefault((c + 1, r + 1), []).append((c, r + 1))
        if not m[r + 1, c]:  # left
            out.setdefault((c, r + 1), []).append((c, r))
    loops = []
    while out:
        v0 = next(iter(out))
        n0 = out[v0].pop()
        if not out[v0]:
            del out[v0]
        loop, prev, v = [v0], v0, n0
        while True:
            ways = list(out.get(v, []))
            if v == v0:
                ways.append(n0)
            dx, dy = v[0] - prev[0], v[1] - prev[1]
            right = (v[0] - dy, v[1] + dx)  # (dx, dy) turned right, y down
            nxt = right if right in ways else ways[0]
            if v == v0 and nxt == n0:
                break
            out[v].remove(nxt)
            if not out[v]:
                del out[v]
            loop.append(v)
            prev, v = v, nxt
        loops.append(_drop_collinear(loop))
    return loops


def _drop_collinear(loop: Polygon) -> Polygon:
    keep = []
    for i, b in enumerate(loop):
        a, c = loop[i - 1], loop[(i + 1) % len(loop)]
        if (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) != 0:
            keep.append(b)
    return keep


def area(loop: Polygon) -> float:
    """The shoelace area of a loop (positive: an outer boundary of :func:`boundary_loops`)."""
    n = len(loop)
    return 0.5 * sum(loop[i][0] * loop[(i + 1) % n][1] - loop[(i + 1) % n][0] * loop[i][1] for i in range(n))


def obstacle_polygons(occ: np.ndarray) -> list[Polygon]:
    """Per 4-connected component of blocked cells its outer boundary (enclosed free pockets filled)."""
    labels, n = ndimage.label(occ)  # the default structure: 4-connected
    return [max(boundary_loops(labels == k), key=area) for k in range(1, n + 1)]


def shared_vertices(polygons: list[Polygon]) -> int:
    """Lattice points that are vertices of two polygons (double corners between components)."""
    seen: dict[tuple[int, int], set[int]] = {}
    for i, p in enumerate(polygons):
        for v in p:
            seen.setdefault(v, set()).add(i)
    return sum(len(s) > 1 for s in seen.values())


# --------------------------------------------------------------------------------------------------
# the libraries
# --------------------------------------------------------------------------------------------------


def _fastest(fn: Callable[[], Any], repeat: int) -> tuple[Any, float]:
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return out, best


class Library:
    """One library: ``prepare(polygons, W, H)`` then ``query(start, goal)`` → points (empty: no path)."""

    name = ""
    module = ""

    def available(self) -> str | None:
        """None when importable, else why not."""
        try:
            __import__(self.module)
        except ImportError as exc:
            return f"not installed ({exc})"
        return None

    def prepare(self, polygons: list[Polygon], width: int, height: int) -> None:
        raise NotImplementedError

    def query(self, start: Point, goal: Point) -> list[tuple[float, float]]:
        raise NotImplementedError


class Extremity(Library):
    """extremitypathfinder: the map rectangle as boundary, the obstacle polygons as holes."""

    name = "extremitypathfinder"
    module = "extremitypathfinder"

    def prepare(self, polygons, width, height):
        from extremitypathfinder import PolygonEnvironment  # optional: a peer, not a dependency

        self.env = PolygonEnvironment()
        boundary = [(0, 0), (width, 0), (width, height), (0, height)]
        self.env.store(boundary, [list(reversed(p)) for p in polygons], validate=False)  # holes clockwise

    def query(self, start, goal):
        path, _length = self.env.find_shortest_path(tuple(start), tuple(goal), verify=False)
        return [(float(x), float(y)) for x, y in path]


class Pyvisgraph(Library):
    """pyvisgraph: the obstacle polygons (no boundary)."""

    name = "pyvisgraph"
    module = "pyvisgraph"

    def prepare(self, polygons, width, height):
        import pyvisgraph as vg  # optional: a peer, not a dependency

        self.vg = vg
        self.graph = vg.VisGraph()
        self.graph.build([[vg.Point(x, y) for x, y in p] for p in polygons], workers=1, status=False)

    def query(self, start, goal):
        path = self.graph.shortest_path(self.vg.Point(start.x, start.y), self.vg.Point(goal.x, goal.y))
        return [(float(p.x), float(p.y)) for p in path]


def warm_up(libraries: list[Library]) -> None:
    """Compile (or load) our corner kernels and extremitypathfinder's numba kernels on a tiny map."""
    bcaco.get_planner("exact").warmup_corners()
    occ = np.zeros((4, 4), dtype=bool)
    occ[1:3, 1:3] = True
    for lib in libraries:
        lib.prepare(obstacle_polygons(occ), 4, 4)
        lib.query(Point(0, 0), Point(4, 4))


# --------------------------------------------------------------------------------------------------
# the comparison
# --------------------------------------------------------------------------------------------------


def polyline_length(points: list[tuple[float, float]]) -> float:
    return float(sum(math.dist(points[i], points[i + 1]) for i in range(len(points) - 1)))


def load_queries(name: str, n: int) -> tuple[bcaco.GridMap, list[Query]] | None:
    """The map and its queries (see the module docstring), or None when its data is absent."""
    if name.startswith("g"):
        info = literature_info(name)
        grid = bcaco.maps.literature(name)
        return grid, [(Point.centre(info.start), Point.centre(info.goal))]
    found = movingai_map(name)
    if found is None:
        return None
    grid = load_map(found[0])
    picks = spread_queries(read_scen(found[1], grid), n)
    return grid, [(Point(q.start[1], q.start[0]), Point(q.goal[1], q.goal[0])) for q in picks]


@dataclass
class Side:
    """One planner's measurements on one map."""

    name: str
    conversion_s: float | None = None
    preprocess_s: float | None = None
    query_s: list[float] = field(default_factory=list)
    lengths: list[float] = field(default_factory=list)  # nan: no path
    valid: dict[str, int] = field(default_factory=lambda: {"touch": 0, "gppc": 0})
    #: Failed queries and paths the validator refuses under touch; paths it refuses under gppc only.
    violations: list[str] = field(default_factory=list)
    gppc_violations: list[str] = field(default_factory=list)
    failed: str = ""


def ours(grid: bcaco.GridMap, queries: list[Query], rule: str, repeat: int) -> Side:
    """exact in corner mode under ``rule`` on a fresh copy of the map (so its first query builds the
    corner graph: the preprocessing); each query's time the fastest of ``repeat`` runs."""
    fresh = bcaco.GridMap(np.array(grid.occupancy), name=grid.name)
    side = Side(f"bcaco exact ({rule})", conversion_s=0.0)
    for k, (s, g) in enumerate(queries):
        runs = [
            bcaco.plan(fresh, s, g, planner="exact", collision=rule, vertices="corners")
            for _ in range(repeat)
        ]
        r = runs[0]
        pre = float(r.stats.get("preprocess_s", 0.0))
        if k == 0:
            side.preprocess_s = pre
        side.query_s.append(min(x.time_s - float(x.stats.get("preprocess_s", 0.0)) for x in runs))
        side.lengths.append(r.length if r else math.nan)
        for check in ("touch", "gppc"):
            side.valid[check] += bool(r) and bcaco.validate_points(grid.occupancy, r.points, check) is None
    return side


def theirs(
    lib: Library, grid: bcaco.GridMap, polygons: list[Polygon], queries: list[Query], repeat: int
) -> Side:
    side = Side(lib.name)
    h, w = grid.shape
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # extremitypathfinder warns of a repeated prepare()
            _, side.preprocess_s = _fastest(lambda: lib.prepare(polygons, w, h), repeat)
    except Exception as exc:  # noqa: BLE001 - a peer's failure is a result to report, whatever it is
        side.failed = f"preprocessing failed: {type(exc).__name__}: {' '.join(str(exc).split())[:120]}"
        return side
    for s, g in queries:
        try:
            pts, t = _fastest(lambda s=s, g=g: lib.query(s, g), repeat)
        except Exception as exc:  # noqa: BLE001 - as above
            side.lengths.append(math.nan)
            side.violations.append(f"query {s} -> {g} failed: {type(exc).__name__}")
            continue
        side.query_s.append(t)
        side.lengths.append(polyline_length(pts) if len(pts) >= 2 else math.nan)
        if len(pts) < 2:
            continue
        for check in ("touch", "gppc"):
            v = bcaco.validate_points(grid.occupancy, pts, check)
            side.valid[check] += v is None
            if v is not None:
                (side.violations if check == "touch" else side.gppc_violations).append(
                    f"{s} -> {g}: {v.message()}"
                )
    return side


def _med_ms(xs: list[float]) -> str:
    return f"{1e3 * statistics.median(xs):.3f}" if xs else "—"


def report(name: str, grid: bcaco.GridMap, polygons: list[Polygon], queries: list[Query], sides: list[Side],
           gppc: Side, touch: Side) -> None:  # fmt: skip
    h, w = grid.shape
    corners = shared_vertices(polygons)
    vertices = sum(map(len, polygons))
    print(f"\n## {name} {w}×{h}: {len(queries)} queries; {len(polygons)} polygons, {vertices} vertices, "
          f"{corners} double corners between them")  # fmt: skip
    head = ("planner", "conversion ms", "preprocess ms", "median query ms", "paths", "valid touch",
            "valid gppc", "= gppc opt.", "= touch opt.", "mean / gppc opt.", "min / touch opt.",
            "preprocess / ours", "query / ours (median)")  # fmt: skip
    print("| " + " | ".join(head) + " |")
    print("|" + "|".join(["---"] + ["---:"] * (len(head) - 1)) + "|")
    for side in [gppc, touch, *sides]:
        if side.failed:
            print(f"| {side.name} | {side.failed} |" + " |" * (len(head) - 2))
            continue
        pairs = [(a, b, c) for a, b, c in zip(side.lengths, gppc.lengths, touch.lengths, strict=True)]
        found = [(a, b, c) for a, b, c in pairs if math.isfinite(a)]
        eq_g = sum(abs(a - b) <= RTOL * b for a, b, _ in found)
        eq_t = sum(abs(a - c) <= RTOL * c for a, _, c in found)
        mean_g = statistics.fmean(a / b for a, b, _ in found) if found else math.nan
        min_t = min((a / c for a, _, c in found), default=math.nan)
        mine = side in (gppc, touch)
        pre_ratio = "—" if mine or not gppc.preprocess_s else f"{side.preprocess_s / gppc.preprocess_s:.1f}"
        q_ratio = "—"
        if not mine and len(side.query_s) == len(gppc.query_s) and side.query_s:
            q_ratio = (
                f"{statistics.median(a / b for a, b in zip(side.query_s, gppc.query_s, strict=True)):.1f}"
            )
        conv = "0" if side.conversion_s == 0 else f"{1e3 * (side.conversion_s or 0):.3f}"
        n = len(found)
        cells = [
            side.name, conv, f"{1e3 * (side.preprocess_s or 0):.2f}", _med_ms(side.query_s),
            f"{n}/{len(queries)}",
            f"{side.valid['touch']}/{n}", f"{side.valid['gppc']}/{n}", f"{eq_g}/{n}", f"{eq_t}/{n}",
            f"{mean_g:.6f}", f"{min_t:.6f}", pre_ratio, q_ratio,
        ]  # fmt: skip
        print("| " + " | ".join(cells) + " |")
    for side in sides:
        for kind, found_v in (("touch", side.violations), ("gppc", side.gppc_violations)):
            for v in found_v[:2]:
                print(f"  {side.name} ({kind}): {v}")
            if len(found_v) > 2:
                print(f"  {side.name} ({kind}): ... and {len(found_v) - 2} more")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", default=",".join(MAPS), help=f"comma list (default {','.join(MAPS)})")
    ap.add_argument("--queries", type=int, default=10, help="queries per MovingAI map (default 10)")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each timed call; the fastest counts")
    args = ap.parse_args(argv)
    libraries: list[Library] = []
    for lib in (Extremity(), Pyvisgraph()):
        why = lib.available()
        if why is None:
            libraries.append(lib)
        else:
            extra = (" (every release pins numpy<2; pip install --no-deps extremitypathfinder "
                     "'networkx>=3,<4')") if lib.name == "extremitypathfinder" else ""  # fmt: skip
            print(f"skipping {lib.name}: {why}{extra}")
    warm_up(libraries)
    print(f"data: {DATA}; lengths in grid units; times: the fastest of {args.repeat} runs")
    for name in (m.strip() for m in args.maps.split(",") if m.strip()):
        loaded = load_queries(name, args.queries)
        if loaded is None:
            print(f"\nskipping {name}: its MovingAI files are not in {DATA / 'movingai' / 'mapf'}")
            continue
        grid, queries = loaded
        occ = np.asarray(grid.occupancy, dtype=bool)
        polygons, conversion_s = _fastest(lambda occ=occ: obstacle_polygons(occ), args.repeat)
        gppc, touch = ours(grid, queries, "gppc", args.repeat), ours(grid, queries, "touch", args.repeat)
        sides = []
        for lib in libraries:
            side = theirs(lib, grid, polygons, queries, args.repeat)
            side.conversion_s = conversion_s
            sides.append(side)
        report(name, grid, polygons, queries, sides, gppc, touch)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
