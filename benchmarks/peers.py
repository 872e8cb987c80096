"""bcaco against the planners a user would pick instead, on the same maps and queries.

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

This file is the command line; the parts: ``_peers_cases.py`` (maps, queries, rows of runs),
``_peers_adapters.py`` (how each peer is run and its paths re-validated), ``_peers_report.py`` (the table
and the targets of each map), ``_peers_sections.py`` (the libtcod / pyastar2d section and the large maps).
"""

from __future__ import annotations

import argparse
import sys

import bcaco
from _maps import movingai_map
from _peers_adapters import bc_aco_rows, bcaco_row, ompl_rows, pathfinding_row
from _peers_cases import Case, Row, literature_case, movingai_case
from _peers_report import print_table, print_targets, verdict
from _peers_sections import grid_astar_section, large_maps
from _segment import self_check
from bcaco.errors import format_bytes
from bcaco.geometry import visibility_memory_estimate

MAPS = ("Berlin_1_256", "lak303d", "room-32-32-4", "g20_classic")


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
        print("\n== grid A* against its targets ==")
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

    print("\n== the speed targets measured here ==")
    for text, ok in verdicts:
        print(f"  {verdict(ok)}  {text}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
