"""Planning runs in a child process: a per-run time cap, and peak memory measured from outside numba.

numba's allocations are invisible to ``tracemalloc``, so memory is measured as the kernel sees it: before
a run the child returns freed heap to the system (``malloc_trim``), records its resident size and resets
its high-water mark (``/proc/self/clear_refs``); after the run, ``VmHWM − VmRSS(before)`` is the run's
peak memory above what the process already held after import and warm-up.

    with Worker() as w:
        out = w.run({"map": {...}, "start": [r, c], "goal": [r, c], "planner": "bc-aco"}, timeout_s=60)

``out`` is a dict: ``status`` (``ok`` / ``no_path`` / ``failed`` / ``refused`` / ``error`` / ``timeout``),
``length``, ``path``, ``time_s`` (fastest of ``repeats``), ``peak_rss_bytes``, ``memory_estimate``
(``stats["memory_bytes"]``), ``params`` (as the planner chose them), ``message``. A run that exceeds its
time cap kills the child; the next run starts a fresh one. A job with ``fresh_rows`` drops the lazy
candidate rows that earlier runs on the map left in ``bcaco.planners.bcaco.LAZY_CACHE`` before each run
(and before its memory baseline): the cost of a first run on the map.
"""

from __future__ import annotations

import ctypes
import gc
import json
import os
import select
import subprocess
import sys
import time
from pathlib import Path

_STATUS = Path("/proc/self/status")


def _status_kib(field: str) -> int | None:
    try:
        for line in _STATUS.read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1])
    except OSError:
        pass
    return None


def _trim_heap() -> None:
    gc.collect()
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def _reset_peak() -> bool:
    try:
        Path("/proc/self/clear_refs").write_text("5")
        return True
    except OSError:
        return False


def measure_peak(fn):
    """``(fn(), peak_bytes)``: the resident-memory peak of the call above the resident size before it.

    ``peak_bytes`` is None where ``/proc`` gives no high-water mark that can be reset.
    """
    _trim_heap()
    base = _status_kib("VmRSS")
    can_reset = _reset_peak()
    value = fn()
    hwm = _status_kib("VmHWM")
    if base is None or hwm is None or not can_reset:
        return value, None
    return value, max(0, hwm - base) * 1024


# ---------------------------------------------------------------------------------------------------------
# Child side
# ---------------------------------------------------------------------------------------------------------


def _load(spec: dict, cache: dict):
    import bcaco

    key = json.dumps(spec, sort_keys=True)
    if key not in cache:
        kind = spec["kind"]
        if kind == "file":
            grid = bcaco.load_map(spec["path"])
        elif kind == "literature":
            grid = bcaco.maps.literature(spec["name"])
        elif kind == "random":
            from _maps import random_grid

            grid = random_grid(spec["side"], spec["density"], spec["seed"], spec["collision"])
        else:
            raise ValueError(f"unknown map kind {kind!r}")
        cache.clear()  # one map at a time: keep the child's baseline small
        cache[key] = grid
    return cache[key]


def _warm(planner: str, collision: str, params: dict, done: set) -> None:
    """Load (or compile) the planner's kernels on a tiny map, so neither time nor memory includes JIT."""
    import bcaco

    key = (planner, collision, json.dumps(params, sort_keys=True))  # e.g. prune=True has kernels of its own
    if key in done:
        return
    grid = bcaco.maps.literature("g20_classic")
    try:
        bcaco.plan(grid, (0, 0), (19, 19), planner=planner, seed=0, collision=collision, **params)
    except (bcaco.InputError, TypeError):
        bcaco.plan(grid, (0, 0), (19, 19), planner=planner, seed=0, collision=collision)
    done.add(key)


def _run_job(job: dict, cache: dict, warmed: set) -> dict:
    import bcaco

    grid = _load(job["map"], cache)
    planner, collision = job["planner"], job.get("collision", "strict")
    params = job.get("params", {})
    start, goal = tuple(job["start"]), tuple(job["goal"])
    _warm(planner, collision, params, warmed)

    def fresh():
        if job.get("fresh_rows"):  # no lazy rows kept from earlier runs: the run's full cost and memory
            from bcaco.planners.bcaco import LAZY_CACHE

            LAZY_CACHE.clear()

    def once():
        return bcaco.plan(
            grid, start, goal, planner=planner, seed=job.get("seed", 0), collision=collision, **params
        )

    out: dict = {"status": "error", "message": "", "peak_rss_bytes": None}
    try:
        fresh()
        res, peak = measure_peak(once)
    except bcaco.MemoryLimitError as e:
        return {**out, "status": "refused", "message": str(e), "memory_estimate": e.estimate_bytes}
    except (bcaco.InputError, TypeError) as e:
        return {**out, "status": "error", "message": f"{type(e).__name__}: {e}"}
    times = [res.time_s]
    for _ in range(job.get("repeats", 1) - 1):
        if res.time_s > job.get("repeat_below_s", 0.5):
            break
        fresh()
        times.append(once().time_s)
    return {
        "status": str(res.status),
        "message": res.message,
        "length": res.length if res.path else None,
        "path": [list(c) for c in res.path],
        "time_s": min(times),
        "peak_rss_bytes": peak,
        "memory_estimate": res.stats.get("memory_bytes"),
        "params": {k: v for k, v in res.params.items() if isinstance(v, (int, float, str, bool, type(None)))},
        "iterations": res.iterations,
    }


def serve() -> None:
    """Read one JSON job per line on stdin, answer one JSON line each on stdout."""
    sys.path.insert(0, str(Path(__file__).parent))
    cache: dict = {}
    warmed: set = set()
    for line in sys.stdin:
        if not line.strip():
            continue
        try:
            out = _run_job(json.loads(line), cache, warmed)
        except Exception as e:  # noqa: BLE001  (reported to the parent, which decides)
            out = {"status": "error", "message": f"{type(e).__name__}: {e}"}
        sys.stdout.write(json.dumps(out) + "\n")
        sys.stdout.flush()


# ---------------------------------------------------------------------------------------------------------
# Parent side
# ---------------------------------------------------------------------------------------------------------


class Worker:
    """A child Python process that runs planning jobs, one at a time, each with a time cap."""

    def __init__(self) -> None:
        self._proc: subprocess.Popen | None = None
        self._buf = b""

    def _start(self) -> subprocess.Popen:
        if self._proc is None or self._proc.poll() is not None:
            env = dict(os.environ, PYTHONUNBUFFERED="1")
            self._proc = subprocess.Popen(
                [
                    sys.executable,
                    "-c",
                    f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
                    "import _child; _child.serve()",
                ],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                env=env,
            )
            self._buf = b""
        return self._proc

    def run(self, job: dict, timeout_s: float) -> dict:
        proc = self._start()
        assert proc.stdin is not None and proc.stdout is not None
        proc.stdin.write((json.dumps(job) + "\n").encode())
        proc.stdin.flush()
        deadline = time.monotonic() + timeout_s
        fd = proc.stdout.fileno()
        while b"\n" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                self.close(grace_s=0.0)
                return {"status": "timeout", "message": f"no answer within {timeout_s:g} s (killed)"}
            ready, _, _ = select.select([fd], [], [], left)
            if ready:
                chunk = os.read(fd, 1 << 20)
                if not chunk:
                    code = proc.wait()
                    self._proc = None
                    return {"status": "error", "message": f"child exited with code {code}"}
                self._buf += chunk
        line, self._buf = self._buf.split(b"\n", 1)
        return json.loads(line)

    def close(self, grace_s: float = 5.0) -> None:
        """End the child: close its input and let it exit; kill it if it does not within ``grace_s``."""
        if self._proc is not None:
            try:
                if self._proc.stdin is not None:
                    self._proc.stdin.close()
                self._proc.wait(timeout=grace_s)
            except (subprocess.TimeoutExpired, BrokenPipeError):
                self._proc.kill()
                self._proc.wait()
            self._proc = None

    def __enter__(self) -> Worker:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
