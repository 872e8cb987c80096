"""The one termination condition of a run (``bcaco.planners.termination``): time limit, callback, patience
and interrupts, checked by every planner inside its iterations, with the best path so far kept."""

from __future__ import annotations

import math
import threading
import time

import pytest

import bcaco
from bcaco.maps.synthetic import random_map
from bcaco.planners.result import STABLE_RTOL
from bcaco.planners.termination import (
    CALLBACK,
    PATIENCE,
    POLL_WORK,
    TIME_LIMIT,
    StopFlag,
    Termination,
)
from tests.helpers import run_cli
from tests.unit.test_time_limit import serpentine

G20 = bcaco.maps.literature("g20_classic")
ITERATIVE = ("bc-aco", "aco", "iaco", "tdi-msaco")


def test_the_first_reason_is_kept_and_a_finished_run_has_none():
    stop = Termination()
    assert stop.reason is None and stop.stats() == {} and not stop.check()
    assert stop.stop(PATIENCE, "after 7 iterations") and stop.reason == "patience"
    stop.stop(TIME_LIMIT, "elsewhere")
    assert stop.reason == "patience" and stop.where == "after 7 iterations" and stop.check()
    assert stop.stats() == {"stopped": "patience"} and not stop.raised


def test_check_sees_the_flag_before_the_clock():
    flag = StopFlag()
    stop = Termination(time_limit=1e-9, flag=flag)
    flag.set()
    assert stop.check(lambda: "here") and stop.reason == "interrupt" and stop.where == "here"
    late = Termination(time_limit=1e-9)
    time.sleep(0.001)
    assert late.check() and late.reason == "time_limit"


def test_patience_counts_iterations_without_an_improvement_beyond_rounding():
    stop = Termination(patience=2)
    assert not stop.end_iteration(1, math.inf)  # no path yet: not an improvement, one quiet iteration
    assert not stop.end_iteration(2, 10.0)  # the first path improves: quiet again from 0
    assert not stop.end_iteration(3, 10.0 * (1 - STABLE_RTOL / 2))  # rounding, not an improvement
    assert stop.end_iteration(4, 10.0) and stop.reason == "patience" and stop.where == "after 4 iterations"
    again = Termination(patience=2)
    for k, best in enumerate([10.0, 9.0, 8.0, 7.0], 1):
        assert not again.end_iteration(k, best)


def test_the_callback_sees_each_iteration_and_may_stop():
    seen = []
    stop = Termination(
        callback=lambda info: seen.append((info.iteration, info.best_path)) or info.iteration == 2
    )
    assert not stop.end_iteration(1, 5.0, lambda: ((0, 0), (1, 1)))
    assert stop.end_iteration(2, 5.0) and stop.reason == "callback"
    assert seen == [(1, ((0, 0), (1, 1))), (2, None)]


def test_catching_turns_a_keyboardinterrupt_into_the_reason():
    stop = Termination()
    with stop.catching():
        raise KeyboardInterrupt
    assert stop.reason == "interrupt" and stop.raised


def test_the_kernel_view_shares_the_state():
    flag = StopFlag()
    stop = Termination(time_limit=2.5, patience=4, flag=flag)
    k = stop.kernel(patience=True)
    assert k.limit == 2.5 and k.patience == 4 and k.flag is flag.array and k.state is stop.state
    assert k.state[2] == POLL_WORK and stop.kernel().patience == 0  # the caller counts patience itself
    k.state[0] = CALLBACK
    assert stop.reason == "callback"
    assert math.isinf(Termination().kernel().limit)


@pytest.mark.parametrize("planner", ITERATIVE)
def test_patience_stops_every_iterative_planner_n_iterations_after_its_last_improvement(planner):
    r = bcaco.plan(G20, (0, 0), (19, 19), planner=planner, seed=2, collision="touch", patience=4)
    assert r.stats["stopped"] == "patience" and r.params["patience"] == 4
    assert r.iterations == r.stable_iteration + 4 < 50
    full = bcaco.plan(G20, (0, 0), (19, 19), planner=planner, seed=2, collision="touch")
    assert full.history[: r.iterations] == r.history  # the same run, cut
    assert "stopped" not in full.stats and full.params["patience"] is None


def test_bcaco_counts_patience_alike_in_the_kernel_and_with_a_callback():
    """Without a callback the iteration kernel counts patience itself (chunks of iterations); with one,
    the condition does it after every iteration: the same run either way."""
    kernel = bcaco.plan(G20, (0, 0), (19, 19), seed=7, collision="touch", patience=3)
    python = bcaco.plan(G20, (0, 0), (19, 19), seed=7, collision="touch", patience=3, callback=lambda i: None)
    assert kernel.stats["stopped"] == python.stats["stopped"] == "patience"
    assert (kernel.history, kernel.path) == (python.history, python.path)


@pytest.mark.parametrize("planner", ITERATIVE + ("astar", "theta-star", "exact"))
def test_a_flag_set_before_the_run_stops_it_at_its_first_poll(planner):
    """The kernels poll the condition inside the first iteration (every POLL_WORK candidates scanned), the
    searches between their batches: a flag already set ends the run there, as a normal return. (The
    searches run on maps where they need more than one batch: a 600 x 600 serpentine for A* and Theta*,
    ~11,500 free cells, millions of visibility pairs, for exact.)"""
    flag = StopFlag()
    flag.set()
    if planner in ("astar", "theta-star"):
        occ, goal, kw = serpentine(600), (599, 599), {}
    else:
        occ, goal = random_map(120, 0.2, 1, collision="touch").occupancy, (119, 119)
        kw = {"seed": 1, "iterations": 10**6} if planner in ITERATIVE else {"memory_limit": None}
    r = bcaco.plan(occ, (0, 0), goal, planner=planner, collision="touch", stop_flag=flag, **kw)
    assert r.stats["stopped"] == "interrupt" and r.iterations <= 1
    if not r:
        assert "stopped by an interrupt" in r.message


def test_the_time_limit_cuts_inside_the_first_iteration():
    """On a 700 x 700 map the first iteration (the preliminary planning, ants backtracking through the
    map) takes seconds: a limit of 0.2 s cuts it, and the best walk it completed so far is kept."""
    occ = random_map(700, 0.2, 1, collision="touch").occupancy
    r = bcaco.plan(occ, (0, 0), (699, 699), seed=1, collision="touch", time_limit=0.2)
    assert r.stats["stopped"] == "time_limit" and r.iterations == 1
    if r:
        assert bcaco.path_is_free(occ, r.path, "touch") and r.path[0] == (0, 0) and r.path[-1] == (699, 699)


def test_a_flag_set_from_another_thread_stops_a_long_run_with_its_best_path():
    flag = StopFlag()
    timer = threading.Timer(0.5, flag.set)
    timer.start()
    try:
        r = bcaco.plan(G20, (0, 0), (19, 19), seed=1, collision="touch", iterations=10**6, stop_flag=flag)
    finally:
        timer.cancel()
    assert r.stats["stopped"] == "interrupt" and r.status == "ok" and 1 < r.iterations < 10**6
    assert bcaco.path_is_free(G20.occupancy, r.path, "touch")


def test_stop_flag_must_be_a_stop_flag():
    with pytest.raises(bcaco.InputError, match="stop_flag must be a bcaco.StopFlag"):
        bcaco.plan(G20, (0, 0), (19, 19), planner="astar", stop_flag=threading.Event())


def test_cli_patience_and_the_comparison_within_the_time_left(capsys, monkeypatch):
    from bcaco.cli import plan as plan_cli

    given = []
    real = plan_cli.warn_if_far_above
    monkeypatch.setattr(
        plan_cli, "warn_if_far_above", lambda *a: given.append(a[5:]) or real(*a)
    )  # (result, grid, reference, limit, cost_weight, time_limit, stop_flag)
    code, out, err = run_cli(
        capsys, "plan", "literature:g20_classic", "--start", "0,0", "--goal", "19,19", "--collision", "touch",
        "--seed", "1", "--param", "patience=5", "--time-limit", "30", "--json", "-",
    )  # fmt: skip
    assert code == 0, err
    data = __import__("json").loads(out)
    assert data["stats"]["stopped"] == "patience" and data["params"]["patience"] == 5
    ((left, flag),) = given
    assert 0 < left <= 30 - data["time_s"] + 1e-9 and isinstance(flag, StopFlag)
