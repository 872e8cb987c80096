"""How cost grows with the work (the paper's §V-D analysis, measured): planning time and
peak memory of every planner against map side, and the fitted growth exponents.

    .venv/bin/python benchmarks/scaling.py [--quick] [--sides 20,30,50,100,200,256] [--cap 60]

Maps: seeded random maps of fixed obstacle density (``bcaco.maps.synthetic.random_map``, or the same kind
drawn here while that does not exist), corner to corner ((0, 0) → (side−1, side−1), both free and
connected), ``collision="touch"``, every planner of ``bcaco.PLANNERS`` with its default parameters, seed 0.

Each (planner, side) runs in a fresh child process (``_child.py``): after import, warm-up (kernels loaded
or compiled on a 20×20 map) and loading the map, the child records its resident size; the run's peak memory
is the resident high-water mark above it (numba's allocations are invisible to ``tracemalloc``, so this is
measured from outside). The planner's own estimate (``stats["memory_bytes"]``) is printed next to it. Time
is ``time_s`` (planning only), the fastest of 3 repeats for runs under 0.5 s. A planner that refuses a size
(``MemoryLimitError``) or exceeds the per-run time cap is reported as such and not run on larger sides.

The growth exponent ``k`` is the least-squares slope of ``log(cost)`` against ``log(side)`` over the sides
a planner completed (``cost ∝ side^k``; the number of free cells grows as ``side²``, so ``k/2`` is the
exponent in cells). Outputs: tables on stdout, ``benchmarks/out/scaling.png`` (log-log, one line per
planner) and ``benchmarks/out/scaling.json``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import bcaco
from _child import Worker
from bcaco.errors import format_bytes

SIDES = (20, 30, 50, 100, 200, 256)
QUICK_SIDES = (20, 30, 50, 100)
DENSITY = 0.2
MAP_SEED = 1
OUT = Path(__file__).resolve().parent / "out"
MIB = 2**20
#: How a (planner, side) that did not complete is named in the exponent table and the figure.
WHY = {"failed": "no path", "refused": "refused", "timeout": "over the time cap", "error": "error"}


def run_one(planner: str, side: int, cap_s: float) -> dict:
    """One (planner, side) in a fresh child process."""
    spec = {"kind": "random", "side": side, "density": DENSITY, "seed": MAP_SEED, "collision": "touch"}
    job = {
        "map": spec,
        "start": [0, 0],
        "goal": [side - 1, side - 1],
        "planner": planner,
        "collision": "touch",
        "seed": 0,
        "repeats": 3,
    }
    with Worker() as worker:
        out = worker.run(job, cap_s + 30.0)  # the cap is on planning; the child also imports and warms up
    out.pop("path", None)
    if out.get("status") == "ok" and out["time_s"] > cap_s:
        out = {
            **out,
            "status": "timeout",
            "message": f"took {out['time_s']:.1f} s, above the {cap_s:g} s cap",
        }
    return out


def fit_exponent(sides, values) -> float | None:
    """Least-squares slope of log(value) on log(side); None with fewer than 3 points."""
    pts = [(s, v) for s, v in zip(sides, values, strict=True) if v is not None and v > 0]
    if len(pts) < 3:
        return None
    x = np.log([s for s, _ in pts])
    y = np.log([v for _, v in pts])
    return float(np.polyfit(x, y, 1)[0])


def stop_reason(by_side: dict, sides) -> str:
    """``"no path at 200"`` etc. for the first side a planner did not complete, or ``""``."""
    for s in sides:
        status = by_side.get(s, {}).get("status")
        if status not in ("ok", "skipped", None):
            return f"{WHY.get(status, status)} at {s}"
    return ""


def fmt_k(value: float | None) -> str:
    return "—" if value is None else f"{value:.2f}"


def cell(out: dict | None, key: str) -> str:
    if out is None:
        return "—"
    status = out.get("status")
    if status != "ok":
        return {"refused": "refused", "timeout": "> cap", "skipped": "·", "failed": "no path"}.get(
            status, status or "?"
        )
    value = out.get(key)
    if value is None:
        return "n/a"
    if key == "time_s":
        return f"{1e3 * value:.3g}" if value < 1 else f"{value:.3g} s"
    return f"{value / MIB:.3g}"


def print_table(title: str, planners, sides, results, key: str) -> None:
    print(f"\n{title}")
    print(f"{'planner':<12}" + "".join(f"{s:>10}" for s in sides))
    for p in planners:
        print(f"{p:<12}" + "".join(f"{cell(results[p].get(s), key):>10}" for s in sides))


def plot(planners, sides, results, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(11, 4.4))
    for i, p in enumerate(planners):
        color = f"C{i}"
        done = [s for s in sides if results[p].get(s, {}).get("status") == "ok"]
        if not done:
            continue
        why = stop_reason(results[p], sides)
        label = f"{p} ({why})" if why else p
        ax_t.plot(done, [results[p][s]["time_s"] for s in done], "o-", color=color, label=label)
        peak = [(s, results[p][s].get("peak_rss_bytes")) for s in done]
        peak = [(s, v / MIB) for s, v in peak if v]
        if peak:
            ax_m.plot(*zip(*peak, strict=True), "o-", color=color, label=f"{p} (peak RSS)")
        est = [(s, results[p][s].get("memory_estimate")) for s in done]
        est = [(s, v / MIB) for s, v in est if v]
        if est:
            ax_m.plot(*zip(*est, strict=True), "x--", color=color, alpha=0.6, linewidth=1)
    for ax, label in ((ax_t, "planning time (s)"), (ax_m, "peak memory (MiB; dashed: estimate)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("map side (cells)")
        ax.set_ylabel(label)
        ax.set_xticks(list(sides), [str(s) for s in sides])
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
    ax_t.legend(fontsize=8)
    ax_t.set_title(f"random maps, density {DENSITY:g}, corner to corner, touch")
    ax_m.set_title("peak RSS above the warmed-up process")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=f"sides {QUICK_SIDES} only")
    ap.add_argument("--sides", help="comma-separated map sides (default 20,30,50,100,200,256)")
    ap.add_argument("--planners", help="comma-separated subset of bcaco.PLANNERS (default: all)")
    ap.add_argument("--cap", type=float, default=60.0, help="time cap of one run, s (default 60)")
    ap.add_argument("--out", type=Path, default=OUT, help="folder for scaling.png and scaling.json")
    args = ap.parse_args(argv)
    sides = (
        [int(s) for s in args.sides.split(",")] if args.sides else list(QUICK_SIDES if args.quick else SIDES)
    )
    planners = args.planners.split(",") if args.planners else list(bcaco.PLANNERS)

    print(
        f"bcaco {bcaco.__version__} scaling: random maps of density {DENSITY:g} (map seed {MAP_SEED}), "
        f"(0,0) -> (side-1, side-1), touch, default parameters, seed 0; cap {args.cap:g} s a run"
    )
    results: dict[str, dict[int, dict]] = {p: {} for p in planners}
    for p in planners:
        stop = None
        for side in sides:
            if stop is not None:
                results[p][side] = {"status": "skipped", "message": stop}
                continue
            out = run_one(p, side, args.cap)
            results[p][side] = out
            status = out.get("status")
            line = f"  {p:<11} side {side:>4}: {status}"
            if status == "ok":
                line += (
                    f", {out['time_s'] * 1e3:.3g} ms, length {out['length']:.2f}, peak RSS "
                    f"{format_bytes(out['peak_rss_bytes'] or 0)}, estimate "
                    f"{format_bytes(out['memory_estimate'] or 0)}"
                )
                chosen = out.get("params", {})
                if "candidates" in chosen:
                    line += f" (candidates={chosen['candidates']}, max_step={chosen.get('max_step')})"
            elif status == "failed":  # the run ended without a path (e.g. every ant lost): a result, go on
                line += f" (no path found), {out['time_s'] * 1e3:.3g} ms {out.get('message', '')}"
            else:
                line += f": {out.get('message', '')}"
                stop = f"{status} at side {side}"
            print(line, flush=True)

    print_table("planning time (ms; 's' = seconds)", planners, sides, results, "time_s")
    print_table("peak RSS above the warmed-up process (MiB)", planners, sides, results, "peak_rss_bytes")
    print_table(
        "planner's own estimate, stats['memory_bytes'] (MiB)", planners, sides, results, "memory_estimate"
    )

    print("\ngrowth exponents k (cost ~ side^k; least squares on log-log over the sides with a path;")
    print("peak RSS over side >= 50)")
    print(f"{'planner':<12}{'time k':>8}{'time k (side>=50)':>19}{'peak RSS k':>12}{'estimate k':>12}  up to")
    fits: dict[str, dict] = {}
    for p in planners:
        done = [s for s in sides if results[p][s].get("status") == "ok"]
        t = [results[p][s]["time_s"] for s in done]
        big = [s for s in done if s >= 50]
        # memory over side >= 50 only, and only peaks of 64 KiB and more: below, the heap's noise dominates
        peak = [results[p][s].get("peak_rss_bytes") for s in big]
        peak = [v if v and v >= 64 * 1024 else None for v in peak]
        fits[p] = {
            "time": fit_exponent(done, t),
            "time_large": fit_exponent(big, [results[p][s]["time_s"] for s in big]),
            "peak_rss": fit_exponent(big, peak),
            "estimate": fit_exponent(done, [results[p][s].get("memory_estimate") for s in done]),
            "largest_side": max(done) if done else None,
        }
        f = fits[p]
        stopped = stop_reason(results[p], sides)
        print(
            f"{p:<12}{fmt_k(f['time']):>8}{fmt_k(f['time_large']):>19}{fmt_k(f['peak_rss']):>12}"
            f"{fmt_k(f['estimate']):>12}  {f['largest_side']}{'; ' + stopped if stopped else ''}"
        )

    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "scaling.json").write_text(
        json.dumps(
            {"density": DENSITY, "map_seed": MAP_SEED, "sides": sides, "results": results, "fits": fits},
            indent=1,
            default=str,
        )
    )
    plot(planners, sides, results, args.out / "scaling.png")
    print(f"\nwrote {args.out / 'scaling.png'} and {args.out / 'scaling.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
