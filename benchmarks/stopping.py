"""How promptly a run stops: the time limit and Ctrl-C on maps where one iteration takes seconds.

    .venv/bin/python benchmarks/stopping.py [--sides 1500,4000] [--limit 2] [--planners bc-aco,aco,theta-star]

Maps: seeded random maps of obstacle density 0.2 (``bcaco.maps.synthetic.random_map``, map seed 1),
corner to corner, ``collision="touch"``, every planner with its default parameters and seed 1. Each
measurement runs in a fresh child process that loads the map and warms the planner up first, so what is
timed is the run alone:

* **time limit**: ``bcaco.plan(..., time_limit=T)``; the overrun is ``time_s − T`` (``time_s`` is the
  run's own clock, which the limit is measured on) — how long after its limit the run returned;
* **Ctrl-C**: the parent sends SIGINT ``T`` seconds after the run began and the child, under Python's own
  handler, catches :class:`bcaco.Interrupted`; the latency is the time from the signal to the return
  (both read ``time.perf_counter``, one clock for both processes on Linux);
* **bcaco plan**: the whole command ``bcaco plan MAP --time-limit T --json …`` (bc-aco, then its
  theta-star comparison, which shares what is left of the limit): its wall time beside the JSON's
  ``time_s``, and that the comparison did not outlive the limit.

Every cut run keeps the best path so far: the table says whether it had one. Figures vary with this
VM's load; read them as "within how many milliseconds", not to the millisecond.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bcaco.maps.synthetic import random_map

DENSITY = 0.2
MAP_SEED = 1

CHILD = r"""
import json, sys, time
import numpy as np
import bcaco
path, planner, limit, mode = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4]
occ = np.load(path)
n = occ.shape[0]
bcaco.get_planner(planner).warmup()
bcaco.make_problem(occ, (0, 0), (n - 1, n - 1), "touch").labels  # labelled before the clock starts
kw = {"time_limit": limit} if mode == "limit" else {}
print("go", time.perf_counter(), flush=True)
try:
    r = bcaco.plan(occ, (0, 0), (n - 1, n - 1), planner=planner, seed=1, collision="touch", **kw)
except bcaco.Interrupted as exc:
    r = exc.result
except bcaco.InputError as exc:  # e.g. the memory estimate is above the limit: refused before any work
    print(json.dumps({"refused": str(exc)}), flush=True)
    sys.exit(0)
t = time.perf_counter()
print(json.dumps({"returned": t, "time_s": r.time_s, "stopped": r.stats.get("stopped"),
                  "status": str(r.status), "length": r.length if r else None,
                  "iterations": r.iterations}), flush=True)
"""


def child(path: Path, planner: str, limit: float, mode: str) -> dict:
    """One measurement in a fresh process (see the module docstring)."""
    argv = [sys.executable, "-c", CHILD, str(path), planner, str(limit), mode]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline().split()
        if not line or line[0] != "go":
            raise RuntimeError(proc.communicate()[1])
        began = float(line[1])
        sent = None
        if mode == "sigint":
            time.sleep(max(0.0, began + limit - time.perf_counter()))
            sent = time.perf_counter()
            proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=600)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    lines = out.strip().splitlines()
    if not lines:
        raise RuntimeError(err)
    data = json.loads(lines[-1])
    if "refused" not in data:
        data["late_s"] = data["time_s"] - limit if mode == "limit" else data["returned"] - sent
    return data


def cli(path: Path, limit: float) -> dict:
    """``bcaco plan`` with ``--time-limit``: the whole command's wall time and its JSON."""
    n = int(np.load(path).shape[0])
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "r.json"
        argv = [sys.executable, "-m", "bcaco", "plan", str(path), "--start", "0,0", "--goal",
                f"{n - 1},{n - 1}", "--collision", "touch", "--seed", "1", "--time-limit", str(limit),
                "--json", str(out), "--quiet"]  # fmt: skip
        t0 = time.perf_counter()
        proc = subprocess.run(argv, capture_output=True, text=True, timeout=900, env=dict(os.environ))
        wall = time.perf_counter() - t0
        data = json.loads(out.read_text()) if out.exists() else {}
    return {"wall_s": wall, "code": proc.returncode, "time_s": data.get("time_s"),
            "stopped": (data.get("stats") or {}).get("stopped"), "status": data.get("status")}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sides", default="1500,4000")
    ap.add_argument("--limit", type=float, default=2.0, help="time limit, and the delay before SIGINT (s)")
    ap.add_argument("--planners", default="bc-aco,aco,theta-star")
    ap.add_argument("--no-cli", action="store_true", help="leave out the whole `bcaco plan` command")
    args = ap.parse_args()
    sides = [int(s) for s in args.sides.split(",")]
    planners = args.planners.split(",")
    print(f"limit / SIGINT after {args.limit:g} s; random maps, density {DENSITY}, map seed {MAP_SEED}")
    print(f"{'side':>5} {'planner':<11} {'how':<10} {'late (ms)':>10} {'stopped':<11} {'path kept':<9}")
    with tempfile.TemporaryDirectory() as tmp:
        for side in sides:
            path = Path(tmp) / f"random{side}.npy"
            np.save(path, random_map(side, DENSITY, MAP_SEED, collision="touch").occupancy)
            for planner in planners:
                for mode in ("limit", "sigint"):
                    d = child(path, planner, args.limit, mode)
                    how = "time limit" if mode == "limit" else "Ctrl-C"
                    if "refused" in d:
                        print(f"{side:>5} {planner:<11} {how:<10} refused: {d['refused']}", flush=True)
                        break
                    kept = "yes" if d["status"] == "ok" else "no path"
                    if d["stopped"] is None:  # it ended on its own, before the limit or the signal
                        print(f"{side:>5} {planner:<11} {how:<10} {'-':>10} finished in {d['time_s']:.2f} s, "
                              f"status {d['status']}", flush=True)  # fmt: skip
                        continue
                    print(f"{side:>5} {planner:<11} {how:<10} {1000 * d['late_s']:>10.1f} "
                          f"{d['stopped']:<11} {kept:<9}", flush=True)  # fmt: skip
            if not args.no_cli:
                c = cli(path, args.limit)
                print(f"{side:>5} bcaco plan --time-limit {args.limit:g}: exit {c['code']}, wall "
                      f"{c['wall_s']:.2f} s (load, warm-up and the theta-star comparison included), "
                      f"bc-aco time_s {c['time_s']:.3f}, stopped {c['stopped']}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
