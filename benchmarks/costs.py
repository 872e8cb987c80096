"""Graded costs on tb3_sandbox: cost-blind vs cost-aware paths, their clearance and length.

    .venv/bin/python benchmarks/costs.py [--cell-size 0.05] [--planner theta-star] [--figure PNG]
    .venv/bin/python benchmarks/costs.py --berlin [--queries 20] [--planners astar,theta-star,bc-aco]
        [--landmarks 0,8]

The bundled TurtleBot3 world (``ros:tb3_sandbox``, 0.05 m pixels; ``--cell-size 0.1`` fills it to 0.1 m
cells first) with Nav2's inflation (radius 0.55 m, cost scaling 10/m, inscribed radius 0:
:func:`bcaco.maps.inflation_costs`), from (-2, -0.5) to (2, 0.5) m. The planner runs cost-blind
(``cost_weight=0``) and cost-aware (``cost_weight=3``); for each path the script prints its length, its cost
(at w = 3) and its minimum clearance: the smallest distance, in metres, between the path's segments and any
obstacle square of the planning grid, measured on points every 1/50 cell along the path. "exact" on the
0.1 m grid, which minimises the cost over all centre-to-centre paths, is printed as the cost optimum. The
figure draws both paths over the cost heat map.

``--berlin``: MovingAI ``Berlin_1_256`` (strict rule) read as 0.05 m cells (``--resolution``) with the same
inflation, 20
``.scen`` queries spread over the lengths; per query and planner, the cost-aware run (w = 3) against the
cost-blind one, interleaved, the fastest of 3 (``time_s``): the median of the per-query time ratios and the
ratio of the summed times (the target is ≤ 1.5 × for astar and theta-star), the summed expansions, and each
planner's mean cost over theta-star's (bc-aco: one seed a query). astar and theta-star run cost-aware
without and with ALT landmarks (``--landmarks 0,8``: :mod:`bcaco.planners.landmarks`), always against
the cost-blind default run (no landmarks); the first cost-aware query with landmarks builds their table
once (its time is printed, and left out of the ratios, as the JIT warm-up is).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

import bcaco
from bcaco.geometry import path_cost
from bcaco.maps import inflation_costs
from bcaco.maps.pipeline import prepare, world_to_cell

START_M, GOAL_M = (-2.0, -0.5), (2.0, 0.5)
INFLATION_RADIUS, COST_SCALING, WEIGHT = 0.55, 10.0, 3.0
#: Points per cell along each segment for the clearance.
SAMPLES_PER_CELL = 50


def boundary_obstacles(occ: np.ndarray) -> np.ndarray:
    """Obstacle cells with a free 8-neighbour (the nearest obstacle to a free point is one of them)."""
    padded = np.pad(occ, 1, constant_values=True)
    free_near = np.zeros_like(occ)
    h, w = occ.shape
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            free_near |= ~padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]
    return np.argwhere(occ & free_near)


def min_clearance(path, occ: np.ndarray, resolution: float) -> float:
    """Smallest distance (metres) from points along the path's segments to an obstacle square."""
    cells = np.asarray(path, dtype=float)
    pts = []
    for a, b in zip(cells[:-1], cells[1:], strict=True):
        n = max(2, int(np.ceil(np.hypot(*(b - a)) * SAMPLES_PER_CELL)) + 1)
        t = np.linspace(0.0, 1.0, n)[:, None]
        pts.append(a + t * (b - a))
    p = np.concatenate(pts)
    py, px = p[:, 0] + 0.5, p[:, 1] + 0.5  # centres: (row, col) -> (y, x)
    obs = boundary_obstacles(occ)
    best = np.inf
    for chunk in np.array_split(obs, max(1, len(obs) // 512)):
        r0, c0 = chunk[:, 0][None, :], chunk[:, 1][None, :]
        dx = np.maximum(np.maximum(c0 - px[:, None], 0.0), px[:, None] - (c0 + 1))
        dy = np.maximum(np.maximum(r0 - py[:, None], 0.0), py[:, None] - (r0 + 1))
        best = min(best, float(np.sqrt(dx * dx + dy * dy).min()))
    return best * resolution


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cell-size", type=float, default=0.05, help="planning cells in metres (default 0.05)")
    ap.add_argument("--planner", default="theta-star", help="the planner compared (default theta-star)")
    ap.add_argument("--figure", default=None, help="write the figure here, e.g. docs/costs_tb3.png")
    ap.add_argument("--berlin", action="store_true", help="the Berlin_1_256 speed and cost section instead")
    ap.add_argument("--queries", type=int, default=20, help="Berlin queries (default 20)")
    ap.add_argument("--planners", default="astar,theta-star,bc-aco", help="Berlin planners (comma list)")
    ap.add_argument("--resolution", type=float, default=0.05, help="Berlin's cell size in metres (0.05)")
    ap.add_argument("--landmarks", default="0,8", help="Berlin: astar / theta-star landmark counts (0,8)")
    args = ap.parse_args(argv)
    if args.berlin:
        marks = tuple(int(k) for k in args.landmarks.split(","))
        return berlin(args.queries, args.planners.split(","), args.resolution, marks)
    cell = None if args.cell_size == 0.05 else args.cell_size
    scene = prepare("ros:tb3_sandbox", cell_size=cell, inflation_radius=INFLATION_RADIUS,
                    cost_scaling=COST_SCALING)  # fmt: skip
    grid = scene.grid
    res = float(grid.resolution)
    start, goal = world_to_cell(scene, START_M, "start"), world_to_cell(scene, GOAL_M, "goal")
    field = 1.0 + WEIGHT * grid.cost
    print(
        f"tb3_sandbox {grid.size_text} cells of {res:g} m, inflation {INFLATION_RADIUS} m, scaling "
        f"{COST_SCALING:g}/m, w = {WEIGHT:g}, {START_M} -> {GOAL_M} m"
    )
    print(f"{'run':<28}{'length m':>10}{'cost (w=3) m':>14}{'min clearance m':>17}{'time ms':>9}")
    results = {}
    for label, w in (("cost-blind", 0.0), ("cost-aware", WEIGHT)):
        bcaco.plan(grid, start, goal, planner=args.planner, cost_weight=w)  # warm-up (JIT)
        r = bcaco.plan(grid, start, goal, planner=args.planner, cost_weight=w)
        results[label] = r
        print(
            f"{args.planner + ' ' + label:<28}{r.length * res:>10.3f}{path_cost(field, r.path) * res:>14.3f}"
            f"{min_clearance(r.path, grid.occupancy, res):>17.3f}{1000 * r.time_s:>9.1f}"
        )
    blind, aware = results["cost-blind"], results["cost-aware"]
    c0, c1 = (min_clearance(r.path, grid.occupancy, res) for r in (blind, aware))
    print(f"length {aware.length / blind.length - 1:+.1%}, clearance {c0:.3f} -> {c1:.3f} m")
    coarse = prepare(
        "ros:tb3_sandbox", cell_size=0.1, inflation_radius=INFLATION_RADIUS, cost_scaling=COST_SCALING
    )
    g1 = coarse.grid
    s1, t1 = world_to_cell(coarse, START_M, "start"), world_to_cell(coarse, GOAL_M, "goal")
    ex = bcaco.plan(g1, s1, t1, planner="exact", cost_weight=WEIGHT)
    print(
        f"{'exact cost optimum (0.1 m)':<28}{ex.length * 0.1:>10.3f}{ex.cost * 0.1:>14.3f}"
        f"{min_clearance(ex.path, g1.occupancy, 0.1):>17.3f}{1000 * ex.time_s:>9.1f}"
    )
    assert np.array_equal(g1.cost, inflation_costs(coarse.filled, 0.0, INFLATION_RADIUS, COST_SCALING))
    if args.figure:
        figure(grid, results, res, args.planner, Path(args.figure))
        print(f"figure {args.figure}")
    return 0


def berlin(n_queries: int, planners: list[str], resolution: float = 0.05, marks: tuple[int, ...] = (0, 8)):
    """Cost-aware against cost-blind runs on Berlin_1_256 (see the module docstring)."""
    import statistics
    import time

    from _maps import movingai_map, spread_queries

    found = movingai_map("Berlin_1_256")
    if found is None:
        print("Berlin_1_256 not found under ../shared/data: skipped")
        return 0
    grid = bcaco.load_map(found[0]).with_(resolution=resolution)
    grid = grid.with_cost(inflation_costs(grid, 0.0, INFLATION_RADIUS, COST_SCALING))
    queries = spread_queries(bcaco.maps.read_scen(found[1]), n_queries)
    print(
        f"Berlin_1_256 {grid.size_text} as {resolution:g} m cells, inflation {INFLATION_RADIUS} m, scaling "
        f"{COST_SCALING:g}/m, w = {WEIGHT:g}, strict, {len(queries)} queries; free cells with a cost: "
        f"{(grid.cost[~grid.occupancy] > 0).mean():.0%}; load {os.getloadavg()[0]:.2f}"
    )
    searches = {"astar", "theta-star"}
    runs = [(p, k) for p in planners for k in (marks if p in searches else (0,))]
    build: dict[tuple[str, int], float] = {}
    tiny = bcaco.GridMap(np.zeros((4, 4), dtype=bool), cost=np.full((4, 4), 0.5))
    for p, k in runs:  # warm-up (JIT, on a tiny map); then the first cost-aware run builds the landmarks
        extra = {"landmarks": k} if k else {}
        bcaco.plan(tiny, (0, 0), (3, 3), planner=p, cost_weight=WEIGHT, seed=0, **extra)
        bcaco.plan(grid, queries[0].start, queries[0].goal, planner=p, seed=0)
        t = time.perf_counter()
        bcaco.plan(grid, queries[0].start, queries[0].goal, planner=p, cost_weight=WEIGHT, seed=0, **extra)
        build[p, k] = time.perf_counter() - t
    ratios: dict[tuple[str, int], list[float]] = {r: [] for r in runs}
    totals = {r: [0.0, 0.0] for r in runs}
    expanded = {r: [0, 0] for r in runs}
    costs: dict[tuple[str, int], list[float]] = {r: [] for r in runs}
    t0 = time.perf_counter()
    for q in queries:
        for p, k in runs:
            extra = {"landmarks": k} if k else {}
            best = {0.0: np.inf, WEIGHT: np.inf}
            for _ in range(1 if p == "bc-aco" else 3):
                blind = bcaco.plan(grid, q.start, q.goal, planner=p, seed=0)  # the cost-blind default
                best[0.0] = min(best[0.0], blind.time_s)
                aware = bcaco.plan(grid, q.start, q.goal, planner=p, cost_weight=WEIGHT, seed=0, **extra)
                best[WEIGHT] = min(best[WEIGHT], aware.time_s)
            ratios[p, k].append(best[WEIGHT] / best[0.0])
            totals[p, k][0] += best[0.0]
            totals[p, k][1] += best[WEIGHT]
            expanded[p, k][0] += blind.stats.get("expanded", 0)
            expanded[p, k][1] += aware.stats.get("expanded", 0)
            costs[p, k].append(aware.cost)
    ref = costs.get(("theta-star", 0))
    print("time: w = 3 (with the landmarks) over the cost-blind default (w = 0, no landmarks), fastest of 3")
    head = f"{'planner':<12}{'landmarks':>10}{'median':>9}{'total':>8}{'expanded':>10}{'cost/theta*':>13}"
    print(head + f"{'first run':>11}")
    for r in runs:
        p, k = r
        ratio = statistics.mean(c / t for c, t in zip(costs[r], ref, strict=True)) if ref else float("nan")
        exp = expanded[r][1] / expanded[r][0] if expanded[r][0] else float("nan")
        print(
            f"{p:<12}{k:>10}{statistics.median(ratios[r]):>8.2f}x{totals[r][1] / totals[r][0]:>7.2f}x"
            f"{exp:>9.2f}x{ratio:>13.4f}{build[r] * 1e3:>8.1f} ms"
        )
    print("(median: of the per-query ratios; total: of the summed times; expanded: summed expansions;")
    print(" first run: the first cost-aware query, which builds the landmark table)")
    print(f"({time.perf_counter() - t0:.0f} s; load at the end {os.getloadavg()[0]:.2f})")
    return 0


def figure(grid, results, res: float, planner: str, path: Path) -> None:
    from bcaco.viz.plotting import new_figure, plot_result, write_figure

    fig = new_figure((11.5, 5.2))
    axes = fig.subplots(1, 2)
    for ax, (label, r) in zip(axes, results.items(), strict=True):
        clear = min_clearance(r.path, grid.occupancy, res)
        title = (
            f"{planner} {label} (w = {r.cost_weight:g}): {r.length * res:.2f} m, min clearance {clear:.3f} m"
        )
        plot_result(grid, r, ax=ax, costs=grid.cost, show_grid=False, title=title, legend=False)
        ys, xs = np.nonzero(~grid.occupancy)
        ax.set_xlim(xs.min() - 3, xs.max() + 4)
        ax.set_ylim(ys.max() + 4, ys.min() - 3)
        ax.title.set_fontsize(9)
    fig.suptitle(
        "tb3_sandbox with Nav2 inflation costs (0.55 m, scaling 10): cost-blind vs cost-aware", fontsize=10
    )
    write_figure(fig, path, 120, "figure")


if __name__ == "__main__":
    raise SystemExit(main())
