"""Time limits and a prompt stop on SIGINT (see also ``test_termination.py``).

Every planner takes ``time_limit``: ACO planners poll it inside their iterations, search planners between
expansion batches; the best path so far is kept (status ok) or the run is ``failed`` with the reason, and
``stats["stopped"] == "time_limit"``. The search kernels are resumable:
running them in batches of any size expands the same nodes in the same order as one uninterrupted call.
"""

from __future__ import annotations

import json
import math
import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import bcaco
from bcaco.geometry import build_graph
from bcaco.planners import _grid, _search, exact
from bcaco.planners.search import Batches
from bcaco.planners.termination import Termination
from tests.helpers import assert_input_error, random_grid
from tests.helpers import run_cli as run

G20 = bcaco.maps.literature("g20_classic")
ACO = ("bc-aco", "aco", "iaco", "tdi-msaco")
SEARCH = ("astar", "theta-star", "exact")


def serpentine(n: int) -> np.ndarray:
    """An ``n x n`` maze of horizontal walls, each open at alternate ends: one corridor of ~n²/4 cells."""
    occ = np.zeros((n, n), dtype=bool)
    occ[1:-1:4, :-3] = True
    occ[3:-1:4, 3:] = True
    return occ


@pytest.mark.parametrize("bad", [0, -1.5, math.nan, math.inf, True, "1", [1]])
def test_time_limit_must_be_a_positive_finite_number(bad):
    with pytest.raises(bcaco.InputError, match="time_limit must be a finite number of seconds > 0"):
        bcaco.plan(G20, (0, 0), (19, 19), planner="astar", time_limit=bad)
    with pytest.raises(bcaco.InputError, match="time_limit"):
        bcaco.make_problem(G20, (0, 0), (19, 19), time_limit=bad)


@pytest.mark.parametrize("planner", ACO)
def test_an_aco_run_stops_at_the_end_of_the_iteration_past_the_limit(planner):
    seen = []

    def slow(info):  # each iteration takes at least 0.2 s: the limit of 0.5 s falls within a few (the
        seen.append(info.iteration)  # first iteration itself takes well under 0.3 s even on a loaded box)
        time.sleep(0.2)

    r = bcaco.plan(
        G20, (0, 0), (19, 19), planner=planner, seed=3, collision="touch", iterations=5000,
        time_limit=0.5, callback=slow,
    )  # fmt: skip
    assert r.stats["stopped"] == "time_limit" and r.stats["time_limit"] == 0.5
    assert 2 <= r.iterations < 5000 and seen == list(range(1, r.iterations + 1))
    assert r.time_s >= 0.5
    assert r.status == "ok" and r.length == bcaco.planners.path_length(r.path)  # the best so far is kept
    assert r.length == pytest.approx(min(r.history), rel=1e-12)  # (a reverse walk is summed the other way)


@pytest.mark.parametrize("planner", ACO + SEARCH)
def test_a_limit_not_reached_changes_nothing(planner):
    kw: dict = dict(seed=5, iterations=6) if planner in ACO else {}
    a = bcaco.plan(G20, (0, 0), (19, 19), planner=planner, collision="touch", **kw)
    b = bcaco.plan(G20, (0, 0), (19, 19), planner=planner, collision="touch", time_limit=3600, **kw)
    assert (a.path, a.history, a.status) == (b.path, b.history, b.status)
    assert "stopped" not in b.stats and b.stats["time_limit"] == 3600.0 and "time_limit" not in a.stats


@pytest.mark.parametrize("planner", ["astar", "theta-star"])
def test_a_search_cut_by_the_limit_fails_with_the_reason(planner):
    r = bcaco.plan(serpentine(600), (0, 0), (599, 599), planner=planner, time_limit=1e-6)
    assert r.status == "failed" and r.path == () and math.isinf(r.length)
    assert r.stats["stopped"] == "time_limit"
    assert 0 < r.stats["expanded"] < 600 * 600 / 4
    assert r.message.startswith("stopped by the time limit of 1e-06 s after ")
    assert "expansions, before any path" in r.message


def test_exact_cut_while_building_its_graph():
    occ = random_grid(np.random.default_rng(4), 60, 60, 0.1)
    occ[0, :] = occ[:, 59] = False  # start and goal connected
    r = bcaco.plan(occ, (0, 0), (59, 59), planner="exact", time_limit=1e-6, memory_limit=None)
    assert r.status == "failed" and r.stats["stopped"] == "time_limit"
    assert "while building the visibility graph" in r.message


def _grid_run(occ, start, goal, any_angle, batch, buf=None, fill=True):
    """The planners' grid search kernel (:func:`._grid.astar_run` / ``theta_run``) in batches of
    ``batch`` expansions: (rows, cols, length, expanded, calls after the first, expansion order)."""
    run = _grid.theta_run if any_angle else _grid.astar_run
    h, w = occ.shape
    buf = _grid.grid_buffer(occ.shape) if buf is None else buf
    order = np.empty(occ.size, np.int32)
    opts = _grid.STRICT | _grid.BEGIN | (_grid.FILL if fill else 0)
    calls = 0
    while (
        run(occ, buf, start, goal, opts, batch, order, _search.NO_FIELD, _search.NO_MARKS) == _search.RUNNING
    ):
        opts = _grid.STRICT
        calls += 1
    meta = _search.search_meta(buf)
    k = int(meta[_search.PATH_NODES])
    route = _grid.path_view(buf, (h + 2) * (w + 2))[: 2 * k]
    length = float(meta.view(np.float64)[_search.PATH_LENGTH])
    return route[:k].tolist(), route[k:].tolist(), length, int(meta[2]), calls, order[: int(meta[2])]


@pytest.mark.parametrize("any_angle", [False, True])
@pytest.mark.parametrize("batch", [1, 3, 64])
def test_the_grid_search_in_batches_is_one_uninterrupted_search(any_angle, batch):
    """Batches of any size give the one uninterrupted search's path, length and expansions; a search in a
    buffer kept from earlier searches on the map (its padded grid not written again, its flags stamped with
    a new epoch) gives the same as in a fresh buffer."""
    rng = np.random.default_rng(batch)
    for _ in range(5):
        occ = random_grid(rng, 25, 31, 0.3)
        free = np.argwhere(~occ)
        w = occ.shape[1]
        ends = [(int(r * w + c)) for r, c in free[[0, -1, len(free) // 2]]]
        start, goal = ends[0], ends[1]
        pr, pc, length, expanded, _, _ = _grid_run(occ, start, goal, any_angle, 1 << 40)
        qr, qc, qlength, qexpanded, calls, order = _grid_run(occ, start, goal, any_angle, batch)
        assert (qr, qc, qlength, qexpanded) == (pr, pc, length, expanded)
        assert calls >= (expanded - 1) // batch if not any_angle else calls >= 0
        assert len(set(order.tolist())) == expanded  # each cell expanded once
        assert not occ.ravel()[order].any()
        if pr:
            assert (pr[0] * w + pc[0], pr[-1] * w + pc[-1]) == (start, goal)
        kept = _grid.grid_buffer(occ.shape)
        _grid_run(occ, ends[2], goal, any_angle, batch, kept)  # another search first, in this buffer
        again = _grid_run(occ, start, goal, any_angle, batch, kept, fill=False)
        assert again[:4] == (pr, pc, length, expanded)


def test_exact_builds_the_graph_of_build_graph_in_any_batch_size(monkeypatch):
    occ = random_grid(np.random.default_rng(8), 18, 23, 0.25)
    occ[0, 0] = occ[17, 22] = False
    ref = build_graph(occ, "strict", radius=None, seed_cell=(0, 0))
    one = bcaco.plan(occ, (0, 0), (17, 22), planner="exact")
    for batch in (1, 50, 999):
        monkeypatch.setattr(exact, "GRAPH_BATCH", batch)
        problem = bcaco.make_problem(occ, (0, 0), (17, 22))
        loop = Batches(Termination(), None)
        g = exact.Exact.build(problem, loop)
        assert np.array_equal(g.indptr, ref.indptr) and np.array_equal(g.indices, ref.indices)
        assert np.array_equal(g.rows, ref.rows) and np.array_equal(g.cols, ref.cols)
        r = bcaco.plan(occ, (0, 0), (17, 22), planner="exact")
        assert (r.path, r.length, r.stats["expanded"]) == (one.path, one.length, one.stats["expanded"])


def test_cli_time_limit(capsys, tmp_path):
    code, out, err = run(
        capsys,
        "plan literature:g20_classic --start 0,0 --goal 19,19 --collision touch --seed 1",
        "--param iterations=100000 --time-limit 0.3 --json -",
    )
    assert code == 0, err
    data = json.loads(out)
    assert data["stats"]["stopped"] == "time_limit" and data["stats"]["time_limit"] == 0.3
    assert data["iterations"] < 100000 and data["status"] == "ok"
    code, out, err = run(
        capsys,
        "plan literature:g20_classic --start 0,0 --goal 19,19 --collision touch --seed 1",
        "--param iterations=100000 --time-limit 0.3",
    )
    assert code == 0, err
    stopped = [line for line in out.splitlines() if line.startswith("stopped ")]
    assert len(stopped) == 1, out  # the summary says the path is a cut run's best so far
    assert re.fullmatch(
        r"stopped +by the time limit of 0\.3 s in iteration \d+ of 100000: the best path so far", stopped[0]
    ), stopped
    code, out, err = run(capsys, "plan literature:g20_classic --start 0,0 --goal 19,19 --seed 1")
    assert code == 0 and not any(line.startswith("stopped ") for line in out.splitlines()), out
    for bad in ("0", "-1", "nan", "soon"):
        code, out, err = run(
            capsys, "plan literature:g20_classic --start 0,0 --goal 19,19", f"--time-limit={bad}"
        )
        assert_input_error(code, err, "--time-limit", "a positive number of seconds")


def _env():
    env = dict(os.environ)
    env.pop("BCACO_DEBUG", None)
    return env


#: A progress line of ``bcaco plan`` (``BCACO_PROGRESS=1``), read by the SIGINT test to know where the run is.
PROGRESS_LINE = re.compile(r"(expanded \S+ nodes|setting up|iteration \S+ .*)  elapsed \d+:\d\d.*")


@pytest.mark.parametrize(
    "planner, extra",
    [("theta-star", []), ("bc-aco", ["--param", "iterations=1000000"])],
)
def test_sigint_stops_bcaco_plan_promptly(tmp_path, planner, extra):
    """A real ``bcaco plan`` on a map where the run takes minutes, interrupted: it writes its JSON with the
    best path so far (``stats["stopped"] == "interrupt"``) and exits 130 with one ``error: interrupted``
    line. The bound asserted is loose, a hang check; the delay measured by ``benchmarks/stopping.py`` is
    milliseconds. Theta* on the 2500 × 2500 serpentine takes ~5 s of search on this 2-core VM (idle): the
    signal comes at its first progress line (``expanded ... nodes``), so the search is under way and has
    no path yet however long loading takes; bc-aco has a path within 4 s."""
    n = 2500 if planner == "theta-star" else 60
    path = tmp_path / "maze.npy"
    np.save(path, serpentine(n))
    out_json = tmp_path / "out.json"
    bcaco.get_planner(planner).warmup()  # the kernels in numba's cache: the child loads them at once
    argv = [sys.executable, "-m", "bcaco", "plan", str(path), "--start", "0,0", "--goal", f"{n - 1},{n - 1}"]
    argv += ["--planner", planner, "--seed", "1", "--json", str(out_json), *extra]
    env = _env()
    if planner == "theta-star":
        env.update(BCACO_PROGRESS="1", BCACO_PROGRESS_AFTER_S="0")
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    lines: queue.Queue[str] = queue.Queue()
    reader = threading.Thread(target=lambda: [lines.put(line) for line in proc.stderr], daemon=True)
    reader.start()
    before: list[str] = []
    try:
        if planner == "theta-star":
            deadline = time.monotonic() + 60  # loading, labelling, then the search's first counters
            while not (line := lines.get(timeout=max(deadline - time.monotonic(), 0.01))).startswith("exp"):
                before.append(line)  # (checked below with the rest)
        else:
            time.sleep(4.0)
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(signal.SIGINT)
        t0 = time.perf_counter()
        proc.wait(timeout=60)  # (its summary on stdout is a few lines: the pipe does not fill)
        delay = time.perf_counter() - t0
        out = proc.stdout.read()
        reader.join(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    err_lines = [x for x in before + iter_queue(lines) if not PROGRESS_LINE.fullmatch(x.rstrip("\n"))]
    err = "".join(err_lines)
    assert proc.returncode == 130, (err, out)
    assert len(err_lines) == 1 and err.startswith("error: interrupted; "), err
    assert delay < 10.0, f"exited {delay:.2f} s after SIGINT"
    data = json.loads(out_json.read_text())
    assert data["stats"]["stopped"] == "interrupt"
    if planner == "bc-aco":  # the best path so far, checked exactly
        assert data["status"] == "ok" and "best path so far" in err
        assert bcaco.path_is_free(np.load(path), [tuple(c) for c in data["path"]], "strict")
    else:
        assert data["status"] == "failed" and "no path had been found yet" in err


def iter_queue(q: queue.Queue[str]) -> list[str]:
    """What ``q`` holds, in order (its writer has finished)."""
    items = []
    while not q.empty():
        items.append(q.get_nowait())
    return items


def test_sigint_stops_a_bcaco_run_in_python_with_keyboardinterrupt(tmp_path):
    """Python's own SIGINT handler (no CLI): the kernel runs the pending handler at its next poll
    (``_native.poll``) and the run raises KeyboardInterrupt in Python — :class:`bcaco.errors.Interrupted`,
    which carries the result with the best path so far."""
    n = 60
    path = tmp_path / "maze.npy"
    np.save(path, serpentine(n))
    bcaco.get_planner("bc-aco").warmup()
    code = (
        "import sys, bcaco\n"
        "bcaco.get_planner('bc-aco').warmup()\n"  # loaded before the clock starts, however busy the machine
        "print('start', flush=True)\n"
        "try:\n"
        f"    bcaco.plan({str(path)!r}, (0, 0), ({n - 1}, {n - 1}), planner='bc-aco', seed=1,\n"
        "               iterations=1000000)\n"
        "except KeyboardInterrupt as exc:\n"
        "    r = exc.result\n"
        "    print('interrupted', r.stats['stopped'], r.status, bool(r.path), flush=True)\n"
        "    sys.exit(7)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=_env())  # fmt: skip
    try:
        assert proc.stdout is not None and proc.stdout.readline() == "start\n"
        time.sleep(4.0)
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 7, err
    assert out == "interrupted interrupt ok True\n"
