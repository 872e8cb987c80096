"""BC-ACO's candidate scan against the floor of its per-candidate work.

    .venv/bin/python benchmarks/scanfloor.py [--rows 20000]

On the dense candidate sets of g20_classic and g30_pso (collision touch, the paper's maps), over the same
random sequence of rows, with random indices (20 % infinite) and 5 % of the nodes visited:

* ``floor``: the minimal loop doing the scan's per-candidate work — the candidate's id and step, the tabu
  test, the relaxation of the written index, ``(1/(read + d))^3``, the running sum and the two stores —
  and nothing else;
* ``scan``: :func:`bcaco.planners.bcaco_scan._scan_bc` itself (α = 3, forward ants, ``relax``,
  ``boost="estimate"``): that work plus the favoured candidate (ties within ``TIE_RTOL``), the unvisited
  count and the changed flag.

A run's ``time_s`` per scan (``benchmarks/foundation.py``) adds the roulette and the walk's bookkeeping.
Prints nanoseconds per candidate, the best of 5 passes.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from numba import njit

import bcaco
from bcaco.planners import PLANNERS
from bcaco.planners.bcaco_scan import _scan_bc
from bcaco.planners.bcaco_walk import walk_state
from bcaco.planners.problem import Problem

MAPS = (("g20_classic", (0, 0), (19, 19)), ("g30_pso", (29, 0), (0, 29)))


@njit(cache=True, nogil=True, error_model="numpy")
def floor_loop(order, row_start, row_len, pool_idx, pool_d, stamp, idx, weight, cum):
    """The scan's per-candidate work and nothing else, over the rows of ``order``."""
    acc = 0.0
    n = 0
    for cur in order:
        row, deg = row_start[cur], row_len[cur]
        total = 0.0
        low = np.inf
        w_cur = idx[2 * cur]
        for q in range(deg):
            e = np.uint64(row + q)
            j = pool_idx[e]
            w = 0.0
            if stamp[np.uint64(j)] != 7:
                d = pool_d[e]
                b = np.uint64(2 * j)
                if w_cur + d < idx[b]:
                    idx[b] = w_cur + d
                est = idx[b + np.uint64(1)] + d
                low = min(low, est)
                x = 1.0 / est
                w = x * x * x
            total += w
            weight[np.uint64(q)] = w
            cum[np.uint64(q)] = total
        acc += total + low
        n += deg
    return acc, n


@njit(cache=True, nogil=True, error_model="numpy")
def scan_loop(order, row_start, row_len, pool_idx, pool_d, st, idx):
    """:func:`_scan_bc` over the rows of ``order`` (ant id 7, forward ants, α = 3)."""
    acc = 0.0
    n = 0
    for cur in order:
        row, deg = row_start[cur], row_len[cur]
        seen, total, fav, low, changed = _scan_bc(
            row, deg, 7, idx[2 * cur], pool_idx, pool_d, st, idx, 0, True, True, 3.0, 3, st.weight, st.cum
        )  # fmt: skip
        acc += total + low + fav
        n += deg
    return acc, n


def best_ns(kernel, head: tuple, idx: np.ndarray, tail: tuple, passes: int = 5) -> float:
    """Nanoseconds per candidate of ``kernel(*head, idx, *tail)``, each pass on a fresh copy of ``idx``."""
    kernel(*head, idx.copy(), *tail)  # JIT
    best = np.inf
    for _ in range(passes):
        fresh = idx.copy()
        t = time.perf_counter()
        _, n = kernel(*head, fresh, *tail)
        best = min(best, (time.perf_counter() - t) / n * 1e9)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=20000, help="rows scanned per pass (default 20000)")
    args = ap.parse_args(argv)
    print(f"bcaco {bcaco.__version__}: ns per candidate, best of 5 passes; load {os.getloadavg()[0]:.2f}")
    for name, start, goal in MAPS:
        grid = bcaco.maps.literature(name)
        cs, rows, _, _ = PLANNERS["bc-aco"]().build_candidates(Problem(grid, start, goal, collision="touch"))
        n = rows.shape[0]
        rng = np.random.default_rng(0)
        idx = rng.random(2 * n) * 50 + 1.0
        idx[rng.random(2 * n) < 0.2] = np.inf
        st = walk_state(rng, n, int(cs.row_len.max()))
        st.stamp[:] = np.where(rng.random(n) < 0.05, 7, 0)
        order = rng.integers(0, n, args.rows).astype(np.int64)
        a = (order, cs.row_start, cs.row_len, cs.pool_idx, cs.pool_d)
        floor = best_ns(floor_loop, (*a, st.stamp), idx, (st.weight, st.cum))
        scan = best_ns(scan_loop, (*a, st), idx, ())
        total = int(cs.row_len[order].sum())
        print(f"{name:<12} floor {floor:5.2f} ns   scan {scan:5.2f} ns   ({total} candidates a pass)")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
