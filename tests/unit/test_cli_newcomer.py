"""Issue 15 items 9 and 10 on the command line: the ``--start=-1,0`` hint, a bench that leaves out a map
that does not fit instead of aborting, the note on a cold kernel cache, ``bcaco plan``'s progress line and
its warning when a stochastic run is far above a fast reference."""

from __future__ import annotations

import io
import math
import sqlite3
from dataclasses import dataclass

import numpy as np
import pytest

import bcaco
from bcaco import _jit_cache
from bcaco.cli import common
from bcaco.cli.run_notes import FAR_ABOVE, Progress, reference_planner
from bcaco.planners.base import PLANNERS, Planner
from bcaco.planners.params import Params, param
from bcaco.planners.result import IterationInfo, make_result
from tests.helpers import assert_input_error
from tests.helpers import run_cli as run

OPEN5 = "00000\n00000\n00000\n00000\n00000\n"


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


# -- negative values need '=' ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "command, opt, value",
    [
        ("plan literature:g20_classic --start -1,0 --goal 19,19", "--start", "-1,0"),
        ("plan literature:g20_classic --start 0,0 --goal -3,2", "--goal", "-3,2"),
        ("plan ros:tb3_sandbox --start-world -2.0,-0.5 --goal 1,1", "--start-world", "-2.0,-0.5"),
        ("bench literature:g20_classic --start -1,0 --goal 1,1", "--start", "-1,0"),
    ],
)
def test_a_negative_value_gets_the_equals_hint(capsys, command, opt, value):
    code, _, err = run(capsys, command)
    assert_input_error(code, err, f"argument {opt}: expected one argument", f"needs '=': {opt}={value}")


def test_a_missing_value_gets_no_hint(capsys):
    code, _, err = run(capsys, "plan literature:g20_classic --goal 19,19 --start")
    assert_input_error(code, err, "argument --start: expected one argument")
    assert "needs '='" not in err


def test_with_equals_the_negative_cell_reaches_the_bounds_check(capsys):
    code, _, err = run(capsys, "plan literature:g20_classic --start=-1,0 --goal 19,19 --planner astar")
    assert_input_error(code, err, "start -1,0 is outside")


# -- bench: a map that does not fit is left out -------------------------------------------------------------


def test_bench_leaves_out_maps_the_start_goal_do_not_fit(capsys, tmp_path):
    folder = tmp_path / "my_maps"
    folder.mkdir()
    write(folder, "big.txt", "0" * 8 + "\n" + ("0" * 8 + "\n") * 7)  # 8x8: (3,4) and (6,5) fit
    write(folder, "notes.txt", "this is no map\n")
    small = write(tmp_path, "small.txt", "000\n000\n000\n")  # 3x3: (6,5) is outside
    db = tmp_path / "r.sqlite"
    code, out, err = run(capsys, "bench", folder, small, "--start 3,4 --goal 6,5 --planners astar --runs 1",
                         "--db", db, "--quiet")  # fmt: skip
    assert code == 0, err
    warnings = [line for line in err.splitlines() if line.startswith("warning: skipping")]
    assert len(warnings) == 2
    assert any("notes.txt" in w and "not a map symbol" in w for w in warnings)
    assert any("small.txt" in w and "start 3,4 is outside" in w for w in warnings)
    assert "1 new runs" in out and "2 maps left out (see the warnings)" in out
    con = sqlite3.connect(db)
    assert [r[0] for r in con.execute("SELECT name FROM maps")] == ["big"]
    con.close()


def test_bench_of_only_misfit_maps_is_bad_input(capsys, tmp_path):
    small = write(tmp_path, "small.txt", "000\n000\n000\n")
    code, _, err = run(capsys, "bench", small, "--start 3,4 --goal 1,1 --planners astar --runs 1 --db",
                       tmp_path / "r.sqlite")  # fmt: skip
    assert_input_error(code, err, "no map to run:", "small.txt", "start 3,4 is outside")


def test_a_named_unreadable_map_file_is_still_an_error(capsys, tmp_path):
    bad = write(tmp_path, "bad.txt", "xyz\n")
    code, _, err = run(capsys, "bench", bad, "--planners astar --runs 1 --db", tmp_path / "r.sqlite")
    assert_input_error(code, err, "bad.txt", "not a map symbol")


# -- the note on a cold kernel cache ----------------------------------------------------------------------


def test_warm_records_follow_the_index_files(tmp_path):
    cache = tmp_path / "key"
    (cache / "bcaco" / "planners").mkdir(parents=True)
    index = cache / "bcaco" / "planners" / "bcaco._walk-1.py311.nbi"
    index.write_bytes(b"x")
    assert _jit_cache.is_warm("bc-aco", str(cache)) is False  # never warmed here
    _jit_cache.mark_warm("bc-aco", 7.5, str(cache))
    assert _jit_cache.is_warm("bc-aco", str(cache)) is True
    assert _jit_cache.is_warm("astar", str(cache)) is False
    index.unlink()  # numba's cache emptied: cold again
    assert _jit_cache.is_warm("bc-aco", str(cache)) is False


def test_the_estimate_is_the_last_measured_compilation(tmp_path):
    old, new = tmp_path / "old", tmp_path / "new"
    old.mkdir()
    new.mkdir()
    _jit_cache.mark_warm("bc-aco", 7.5, str(old))
    assert _jit_cache.compile_estimate(["bc-aco"], str(new)) == 7.5
    assert _jit_cache.compile_estimate(["astar"], str(new)) == _jit_cache.COMPILE_S["astar"]
    assert _jit_cache.compile_estimate(["bc-aco", "astar", "bc-aco"], str(new)) == 7.5 + 20.0
    _jit_cache.mark_warm("bc-aco", 0.3, str(new))  # a warm-up that found the kernels compiled already
    assert _jit_cache.compile_estimate(["bc-aco"], str(new)) == 7.5  # is no measure: the older record
    _jit_cache.mark_warm("astar", 0.2, str(new))
    assert _jit_cache.compile_estimate(["astar"], str(new)) == _jit_cache.COMPILE_S["astar"]


def test_no_compilation_note_in_logs_and_pipes(capsys, monkeypatch):
    monkeypatch.delenv("BCACO_PROGRESS", raising=False)  # stderr is no terminal under pytest
    monkeypatch.setattr(_jit_cache, "is_warm", lambda name, cache_dir=None: False)
    monkeypatch.setattr(_jit_cache, "mark_warm", lambda name, s, cache_dir=None: None)
    assert common.warm_kernels(["astar"]) == ["astar"] and capsys.readouterr().err == ""


def test_unmanaged_cache_is_neither_warm_nor_cold(monkeypatch):
    monkeypatch.setattr(_jit_cache, "CACHE_DIR", None)
    assert _jit_cache.is_warm("bc-aco") is None


@pytest.mark.parametrize(
    "warm, quiet, shown", [(False, False, True), (True, False, False), (False, True, False)]
)
def test_warm_kernels_says_so_only_when_cold(capsys, monkeypatch, warm, quiet, shown):
    monkeypatch.setenv("BCACO_PROGRESS", "1")  # notes also when stderr is no terminal
    marked = []
    monkeypatch.setattr(_jit_cache, "is_warm", lambda name, cache_dir=None: warm)
    monkeypatch.setattr(_jit_cache, "compile_estimate", lambda names, cache_dir=None: 12.4)
    monkeypatch.setattr(_jit_cache, "mark_warm", lambda name, s, cache_dir=None: marked.append(name))
    cold = common.warm_kernels(["astar", "astar", "theta-star"], quiet=quiet)
    err = capsys.readouterr().err
    assert (err == "compiling bcaco's kernels once (about 12 s)…\n") is shown
    assert cold == ([] if warm else ["astar", "theta-star"]) and marked == cold


# -- progress line ------------------------------------------------------------------------------------------


def test_progress_on_a_terminal_redraws_one_line_and_ends_it():
    out = io.StringIO()
    p = Progress(out, total=4, after_s=1.0, every_s=0.0, tty=True)
    for k, (best, t) in enumerate([(math.inf, 0.5), (math.inf, 1.0), (12.5, 2.0), (10.25, 4.0)], start=1):
        assert p(IterationInfo(k, best, t)) is None  # never asks the planner to stop
    p.close()
    assert out.getvalue() == (
        "\riteration 2/4  best none yet  elapsed 0:01  ETA 0:01"
        "\riteration 3/4  best 12.5000  elapsed 0:02  ETA 0:01 "  # padded over the longer line before
        "\riteration 4/4  best 10.2500  elapsed 0:04  ETA 0:00\n"
    )


def test_progress_waits_between_updates_but_shows_the_last_iteration():
    out = io.StringIO()
    p = Progress(out, total=3, after_s=0.0, every_s=10.0, tty=False)
    for k in (1, 2, 3):
        p(IterationInfo(k, 5.0, 0.1 * k))
    p.close()
    assert out.getvalue().splitlines() == [
        "iteration 1/3  best 5.0000  elapsed 0:00  ETA 0:00",
        "iteration 3/3  best 5.0000  elapsed 0:00  ETA 0:00",
    ]


def test_no_progress_line_shown_for_nothing():
    out = io.StringIO()
    p = Progress(out, total=None, after_s=2.0, tty=True)
    p(IterationInfo(1, 3.0, 0.1))
    p.close()
    assert out.getvalue() == ""


PLAN = "plan literature:g20_classic --start 0,0 --goal 19,19 --collision touch --seed 1 --param iterations=4"


def test_plan_shows_progress_when_asked(capsys, monkeypatch):
    monkeypatch.setenv("BCACO_PROGRESS", "every")
    code, out, err = run(capsys, PLAN)
    assert code == 0, err
    lines = [line for line in err.splitlines() if line.startswith("iteration")]
    assert [line.split()[1] for line in lines] == ["1/4", "2/4", "3/4", "4/4"]
    assert "best" in lines[-1] and "ETA 0:00" in lines[-1] and "status            ok" in out


@pytest.mark.parametrize("env, flag", [("every", "--quiet"), ("0", ""), ("", "")])
def test_plan_progress_hidden(capsys, monkeypatch, env, flag):
    monkeypatch.setenv("BCACO_PROGRESS", env)  # "": stderr is no terminal under pytest
    code, _, err = run(capsys, PLAN, flag)
    assert code == 0 and "iteration" not in err


def test_progress_within_an_iteration_reads_the_run_counters():
    from bcaco.planners.termination import ANTS, ANTS_TOTAL, COUNTS, ITERATION, ROWS, SETTING_UP, STAGE, STEPS

    p = Progress(io.StringIO(), total=100)
    counts = np.zeros(COUNTS, dtype=np.int64)
    assert p.inner_line(counts, 3.2) is None  # nothing counted: a planner without counters
    counts[STAGE] = SETTING_UP
    assert p.inner_line(counts, 3.2) == "setting up  elapsed 0:03"
    counts[ITERATION], counts[ANTS], counts[ANTS_TOTAL], counts[STEPS] = 1, 37, 84, 1_234_567
    assert p.inner_line(counts, 3.2) == "iteration 0/100  ants 37/84  steps 1.23M  elapsed 0:03"
    counts[ROWS] = 52_100
    assert p.inner_line(counts, 3.2) == "iteration 0/100  ants 37/84  steps 1.23M  rows 52.1k  elapsed 0:03"


def test_progress_of_a_search_reads_its_expansions():
    from bcaco.planners.termination import COUNTS, EXPANDED

    counts = np.zeros(COUNTS, dtype=np.int64)
    counts[EXPANDED] = 1_234_567
    assert Progress(io.StringIO(), total=None).inner_line(counts, 3.2) == "expanded 1.23M nodes  elapsed 0:03"


@pytest.mark.parametrize(
    "planner, kw",
    [("astar", {}), ("theta-star", {}), ("astar", {"vertices": "corners", "collision": "gppc"})],
)
def test_a_search_counts_its_expansions_between_batches(planner, kw):
    """A search of several batches leaves its expansions so far in the run's counters after each batch
    that does not finish it (what the progress line reads from its thread); the last such count is below
    the search's total."""
    from bcaco.maps.synthetic import random_map
    from bcaco.planners.termination import EXPANDED, StopFlag

    grid = random_map(900, 0.3, 3)
    flag = StopFlag()
    res = bcaco.plan(grid, (0, 0), (899, 899), planner=planner, stop_flag=flag, **kw)
    assert res.status == "ok"
    expanded = res.stats["expanded"]
    assert expanded > 2**16  # more than one batch
    assert 0 < flag.counts[EXPANDED] < expanded


def test_plan_shows_progress_within_a_long_first_iteration(capsys, monkeypatch, tmp_path):
    """On a map whose first iteration takes about a second, the line within the iteration appears (the
    watch's delay lowered from 2 s to none) with ants or steps counted, before iteration 1's line."""
    from bcaco.maps.synthetic import random_map

    occ = random_map(600, 0.2, 0).occupancy
    text = "\n".join("".join("1" if v else "0" for v in row) for row in occ) + "\n"
    path = write(tmp_path, "big.txt", text)
    monkeypatch.setenv("BCACO_PROGRESS", "every")
    monkeypatch.setenv("BCACO_PROGRESS_AFTER_S", "0")
    code, out, err = run(capsys, "plan", path, "--start 0,0 --goal 599,599 --seed 0 --param iterations=2")
    assert code == 0, err
    lines = err.splitlines()
    first = next(k for k, line in enumerate(lines) if line.startswith("iteration 1/2  best"))
    within = [line.split() for line in lines[:first] if line.startswith("iteration 0/2  ants")]
    assert within, err
    assert any(int(w[3].split("/")[0]) > 0 or w[5] != "0" for w in within), within


# -- warning against a fast reference -----------------------------------------------------------------------


@dataclass(frozen=True)
class _DetourParams(Params):
    iterations: int = param(2, low=1, high=10, help="iterations")


class _Detour(Planner):
    """Test only: a stochastic planner that walks along the map's edge (0,0) → (0,4) → (4,4)."""

    name = "test-detour"
    Params = _DetourParams
    stochastic = True
    moves = "any-angle"

    def estimate_memory(self, problem):
        return 0

    def solve(self, problem, rng, callback=None, run=None):
        path = [(0, c) for c in range(5)] + [(r, 4) for r in range(1, 5)]
        return make_result(self, problem, path, [8.0, 8.0], [0.0, 0.0], 0.0, run=run)


class _Detour8(_Detour):
    name = "test-detour8"
    moves = "8-neighbour"


@pytest.fixture
def detours(monkeypatch):
    for cls in (_Detour, _Detour8):
        cls.Params._planner = cls.name
        monkeypatch.setitem(PLANNERS, cls.name, cls)


def test_reference_planners():
    assert reference_planner(PLANNERS["bc-aco"]) == "theta-star"
    assert reference_planner(PLANNERS["tdi-msaco"]) == "theta-star"
    assert reference_planner(PLANNERS["aco"]) == "astar" == reference_planner(PLANNERS["iaco"])
    assert reference_planner(PLANNERS["astar"]) is None and reference_planner(PLANNERS["exact"]) is None


DETOUR = 8 / (4 * 2**0.5)


@pytest.mark.parametrize("planner, reference, ratio", [("test-detour", "theta-star", DETOUR),
                                                       ("test-detour8", "astar", DETOUR)])  # fmt: skip
def test_a_run_far_above_the_reference_is_warned_about(capsys, tmp_path, detours, planner, reference, ratio):
    m = write(tmp_path, "open.txt", OPEN5)
    assert ratio > FAR_ABOVE
    code, out, err = run(capsys, "plan", m, f"--start 0,0 --goal 4,4 --planner {planner}")
    assert code == 0 and "status            ok" in out
    (line,) = [e for e in err.splitlines() if e.startswith("warning:")]
    assert f"{planner}'s path (8.0000) is {ratio:.2f} x as long as {reference}'s (5.6569" in line
    assert f"try --planner {reference}" in line


def test_no_warning_when_the_run_is_near_the_reference(capsys, tmp_path, detours):
    m = write(tmp_path, "open.txt", "00000\n")  # the detour is the straight row here: (0,0) → (0,4)
    code, _, err = run(capsys, "plan", m, "--start 0,0 --goal 0,4 --planner bc-aco --seed 0")
    assert code == 0 and "warning" not in err


def test_no_warning_when_the_reference_does_not_fit_in_memory(capsys, tmp_path, detours):
    m = write(tmp_path, "open.txt", OPEN5)
    code, _, err = run(
        capsys, "plan", m, "--start 0,0 --goal 4,4 --planner test-detour --memory-limit 0.0001"
    )
    assert code == 0 and "warning" not in err


def test_the_reference_runs_under_the_same_rule(capsys, tmp_path, detours):
    grid = np.zeros((5, 5), dtype=int)
    grid[1:4, 1:4] = 1
    m = write(tmp_path, "ring.txt", "\n".join("".join(map(str, row)) for row in grid) + "\n")
    code, _, err = run(capsys, "plan", m, "--start 0,0 --goal 4,4 --planner test-detour --collision touch")
    assert code == 0 and "warning" not in err  # around the block the detour is optimal: 8 = the reference
