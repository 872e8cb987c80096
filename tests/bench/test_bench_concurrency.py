"""Several benches on one database: claims, takeover of a dead bench's runs, lock retries, damaged files.

Real processes where it matters (four ``bcaco bench --jobs 2`` at once; a bench killed with SIGKILL),
bounded in time by timeouts, never asserting on durations.
"""

from __future__ import annotations

import hashlib
import os
import re
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from bcaco import InputError
from bcaco.bench import connection, runner
from bcaco.bench.cases import Case, literature_case
from bcaco.bench.claims import LEASE_S
from bcaco.bench.records import RunRecord
from bcaco.bench.selection import Selection, select
from bcaco.bench.store import Store, run_rows_for_comparison
from bcaco.bench.suites import Config
from bcaco.maps.synthetic import random_map
from tests.helpers import PROJECT_ROOT, assert_input_error, run_cli

SUMMARY = re.compile(
    r": (\d+) new runs, (\d+) already stored, (\d+) taken by other benches, (\d+) in the selection "
    r"\((\d+) computed here"
)


def _env() -> dict[str, str]:
    env = dict(os.environ)
    src = str(PROJECT_ROOT / "src")
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def _bench_cmd(db: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "bcaco", "bench", *args, "--quiet", "--db", str(db)]


def _stored(db: Path) -> list[tuple[int, int, int]]:
    con = sqlite3.connect(db, timeout=30)
    try:
        return [tuple(r) for r in con.execute("SELECT map_id, config_id, seed FROM runs ORDER BY 1, 2, 3")]
    finally:
        con.close()


def _record(seed: int) -> RunRecord:
    return RunRecord(seed, "ok", 10.0 + seed, 3, 2, 1, 0.01, 0.005, path=((0, 0), (1, 1)))


def _dead_pid() -> int:
    """The pid of a process of this host that has exited and been reaped."""
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def _case():
    g = random_map(9, 0.25, seed=2)
    return Case(g.name, g, (0, 0), (8, 8), "strict", "synthetic")


# --------------------------------------------------------------------------------------------------
# claims, in one process (deterministic)
# --------------------------------------------------------------------------------------------------


def test_claims_are_exclusive_and_gone_claimers_are_taken_over(tmp_path):
    db = tmp_path / "c.sqlite"
    with Store(db) as a, Store(db) as b:
        m, c = a.map_id(_case()), a.config_id(Config.make("aco"))
        ta, tb = a.register_claimer(), b.register_claimer()
        got = a.claim(ta, m, c, range(4))
        assert (got.claimed, got.stored, got.busy, got.taken_over) == ((0, 1, 2, 3), (), (), ())
        got = b.claim(tb, m, c, range(6))
        assert (got.claimed, got.busy, got.taken_over) == ((4, 5), (0, 1, 2, 3), ())
        assert a.add_runs(None, m, c, [_record(0)], ta) == 1  # storing a run drops its claim
        got = b.claim(tb, m, c, range(4))
        assert (got.claimed, got.stored, got.busy) == ((), (0,), (1, 2, 3))
        assert a.claim(ta, m, c, [1]).claimed == (1,)  # a claimer may claim its own seeds again

        # a's process is gone (same host, its pid no longer runs): b takes its claims over
        a.con.execute("UPDATE claimers SET pid=? WHERE token=?", (_dead_pid(), ta))
        got = b.claim(tb, m, c, range(4))
        assert (got.claimed, got.stored, got.busy, got.taken_over) == ((1, 2, 3), (0,), (), (1, 2, 3))

        # another host's bench: alive while its lease is fresh, taken over once it expired
        tc = a.register_claimer()
        a.con.execute("UPDATE claimers SET host='elsewhere.invalid', pid=1 WHERE token=?", (tc,))
        assert a.claim(tc, m, c, [6, 7]).claimed == (6, 7)
        assert b.claim(tb, m, c, [6, 7]).busy == (6, 7)
        a.con.execute("UPDATE claimers SET heartbeat=? WHERE token=?", (time.time() - LEASE_S - 1, tc))
        assert b.claim(tb, m, c, [6, 7]).taken_over == (6, 7)

        owners = {(r["seed"], r["token"]) for r in b.claims()}
        assert owners == {(s, tb) for s in (1, 2, 3, 4, 5, 6, 7)}
        assert b.add_runs(None, m, c, [_record(s) for s in (1, 2)], tb) == 2
        assert b.add_runs(None, m, c, [_record(1)], tb) == 0  # stored already: not new, no duplicate
        b.release(tb)  # drops b's claims, and the rows of claimers that are gone and hold nothing
        assert b.claims() == []
        assert b.con.execute("SELECT COUNT(*) FROM claimers").fetchone()[0] == 0
        assert b.done_seeds(m, c) == {0, 1, 2}


def test_two_benches_interleaved_share_the_selection(tmp_path):
    """Bench A claims its first task, then (inside it) bench B runs: B leaves A's task to A and does the
    rest; A then finds everything else stored. Both summaries add up; every run is stored once."""
    db = tmp_path / "r.sqlite"
    case = literature_case("g20_classic", "touch")
    configs = [Config.make("aco", {"iterations": 3, "ants": 5}), Config.make("astar")]
    sel = Selection(tuple((case, k) for k in configs), ())
    inner: list[runner.BenchSummary] = []
    a_ran: list[int] = []

    def a_executor(tasks):
        for k, t in enumerate(tasks):
            if k == 0:
                inner.append(runner.run_bench(sel, db, runs=4, chunk=2, progress=False))
            a_ran.extend(t.seeds)
            yield runner.run_task(t)

    a = runner.run_bench(sel, db, runs=4, chunk=2, progress=False, executor=a_executor)
    (b,) = inner
    assert (a.total, b.total) == (8, 8)
    assert a.new == a.computed == len(a_ran) == 2  # A ran only the task it had claimed before B started
    assert (b.new, b.computed, b.others, b.skipped) == (6, 6, 2, 0)  # B left A's claimed task to A
    assert (a.others, a.skipped) == (6, 0)
    assert a.accounted == b.accounted == 8 and a.taken_over == b.taken_over == 0
    stored = _stored(db)
    assert len(stored) == len(set(stored)) == 8
    with Store(db, readonly=True) as st:
        assert st.claims() == []
    # the same rows as one bench alone
    solo = tmp_path / "solo.sqlite"
    runner.run_bench(sel, solo, runs=4, chunk=2, progress=False)
    assert run_rows_for_comparison(db) == run_rows_for_comparison(solo)


def test_a_write_waits_for_another_writer_and_gives_up_cleanly(tmp_path, monkeypatch):
    db = tmp_path / "r.sqlite"
    Store(db).close()
    sleeps: list[float] = []
    real_sleep = connection._sleep
    monkeypatch.setattr(connection, "_sleep", lambda s: (sleeps.append(s), real_sleep(s)))
    locked, release = threading.Event(), threading.Event()

    def holder() -> None:
        con = sqlite3.connect(db, isolation_level=None)
        con.execute("BEGIN IMMEDIATE")
        con.execute("INSERT OR REPLACE INTO meta (key, value) VALUES ('holder', 'x')")
        locked.set()
        release.wait(30)
        con.execute("COMMIT")
        con.close()

    with Store(db, timeout=0.01, retry_s=60) as st:
        mid, cid = st.map_id(_case()), st.config_id(Config.make("astar"))
        t = threading.Thread(target=holder)
        t.start()
        assert locked.wait(30)
        threading.Timer(0.5, release.set).start()
        assert st.add_run(None, mid, cid, _record(0))  # retried until the holder committed
        t.join(30)
        assert sleeps, "the write never had to retry"
        assert st.count_runs() == 1
        assert st.con.execute("SELECT value FROM meta WHERE key='holder'").fetchone()[0] == "x"

    locked.clear()
    release.clear()
    with Store(db, timeout=0.01, retry_s=0.2) as st:
        t = threading.Thread(target=holder)
        t.start()
        assert locked.wait(30)
        try:
            with pytest.raises(InputError, match="stayed locked by other processes"):
                st.add_run(None, mid, cid, _record(1))
            with pytest.raises(InputError, match="stayed locked by other processes"):
                Store(db, timeout=0.01, retry_s=0.2)  # opening (it creates the schema) gives up too
        finally:
            release.set()
            t.join(30)
        assert st.count_runs() == 1  # nothing half-written


# --------------------------------------------------------------------------------------------------
# real processes
# --------------------------------------------------------------------------------------------------


def test_four_benches_with_two_jobs_each_share_one_fresh_database(tmp_path):
    db = tmp_path / "race.sqlite"
    args = ("literature:g20_classic", "literature:g30_pso", "--planners", "aco,bc-aco,astar")
    args += ("--runs", "4", "--param", "iterations=3", "--chunk", "1", "--jobs", "2")
    procs = [
        subprocess.Popen(
            _bench_cmd(db, *args), env=_env(), cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE
        )
        for _ in range(4)
    ]
    outs = []
    try:
        for p in procs:
            out, err = p.communicate(timeout=600)
            outs.append((p.returncode, out.decode(), err.decode()))
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
    total = 2 * 3 * 4
    computed = 0
    for code, out, err in outs:
        assert code == 0, err
        assert err == ""
        new, skipped, others, selection, here = map(int, SUMMARY.search(out).groups())
        assert selection == total and new + skipped + others == total, out  # each summary adds up
        assert here == new  # nothing was computed twice
        computed += here
    assert computed == total  # four benches together did the selection once
    stored = _stored(db)
    assert len(stored) == len(set(stored)) == total  # every (map, config, seed) exactly once
    assert {s for _, _, s in stored} == {0, 1, 2, 3}
    with Store(db, readonly=True) as st:
        assert st.claims() == [] and len(st.maps()) == 2 and len(st.configs()) == 3
        assert st.con.execute("SELECT COUNT(*) FROM claimers").fetchone()[0] == 0
        assert len(st.experiments()) <= 4


def test_a_killed_bench_leaves_its_claimed_runs_to_the_next(tmp_path):
    db = tmp_path / "k.sqlite"
    proc = subprocess.Popen(
        _bench_cmd(db, "paper", "--runs", "2"),
        env=_env(),
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )

    def held() -> tuple[int, set]:
        con = sqlite3.connect(db, timeout=30)
        try:
            n = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
            rows = con.execute(
                "SELECT k.map_id, k.config_id, k.seed FROM claims k JOIN claimers c ON c.token = k.token "
                "WHERE c.pid = ?",
                (proc.pid,),
            ).fetchall()
        except sqlite3.OperationalError:  # not created yet
            return 0, set()
        finally:
            con.close()
        return n, {tuple(r) for r in rows}

    deadline = time.monotonic() + 300
    claimed: set = set()
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if db.exists() and held()[0] >= 3 and held()[1]:
                proc.send_signal(signal.SIGSTOP)  # frozen: what it holds now is what it leaves behind
                n, claimed = held()
                if claimed:
                    break
                proc.send_signal(signal.SIGCONT)
            time.sleep(0.05)
        assert claimed, "the bench finished (or never claimed) before it could be killed"
    finally:
        proc.kill()  # SIGKILL
        proc.wait(30)
    before = set(_stored(db))
    selection = select(["paper"])
    total = 2 * len(selection.pairs)
    assert before and claimed.isdisjoint(before) and len(before) + len(claimed) <= total

    summary = runner.run_bench(selection, db, runs=2, progress=False)
    assert summary.taken_over == len(claimed)  # the dead bench's claims were taken over
    assert (summary.skipped, summary.new, summary.others) == (len(before), total - len(before), 0)
    stored = _stored(db)
    assert len(stored) == len(set(stored)) == total
    con = sqlite3.connect(db)
    mine = {tuple(r) for r in con.execute("SELECT map_id, config_id, seed FROM runs WHERE experiment_id=?",
                                          (summary.experiment_id,))}  # fmt: skip
    unfinished = con.execute("SELECT COUNT(*) FROM experiments WHERE finished IS NULL").fetchone()[0]
    assert con.execute("SELECT COUNT(*) FROM claims").fetchone()[0] == 0
    assert con.execute("SELECT COUNT(*) FROM claimers").fetchone()[0] == 0  # the dead one is cleaned up
    con.close()
    assert claimed <= mine and unfinished == 1  # the killed bench's experiment stays unfinished


# --------------------------------------------------------------------------------------------------
# a damaged file
# --------------------------------------------------------------------------------------------------


def _damaged_db(path: Path) -> bytes:
    """A finished database of more than 30 pages, then pages 10–29 overwritten with (seeded) random bytes
    as ``dd if=/dev/urandom of=DB bs=4096 seek=10 count=20 conv=notrunc`` does; returns the bytes."""
    with Store(path) as st:
        page = st.con.execute("PRAGMA page_size").fetchone()[0]
        mid, cid = st.map_id(_case()), st.config_id(Config.make("aco"))
        progress = tuple((i, 20.0 - i / 10, i / 100) for i in range(1, 51))
        recs = [RunRecord(s, "ok", 12.0, 4, 50, 9, 0.1, 0.05, progress=progress) for s in range(300)]
        st.add_runs(None, mid, cid, recs)
    assert page == 4096 and path.stat().st_size > 30 * page
    rng = np.random.default_rng(15)
    with open(path, "r+b") as f:
        f.seek(10 * page)
        f.write(rng.integers(0, 256, 20 * page, dtype=np.uint8).tobytes())
    return path.read_bytes()


def test_a_damaged_database_is_refused_by_bench_and_report_touching_nothing(tmp_path, capsys):
    db = tmp_path / "r.sqlite"
    data = _damaged_db(db)
    digest = hashlib.sha256(data).hexdigest()
    code, out, err = run_cli(capsys, "bench", "literature:g20_classic", "--planners", "astar", "--runs", "1",
                             "--quiet", "--db", db)  # fmt: skip
    assert_input_error(code, err, "error: database is damaged (integrity check failed): ", str(db))
    assert out == ""
    code, out, err = run_cli(capsys, "report", db, "--out", tmp_path / "rep")
    assert_input_error(code, err, "error: database is damaged (integrity check failed): ", str(db))
    assert hashlib.sha256(db.read_bytes()).hexdigest() == digest  # not a byte changed
    assert not (tmp_path / "rep").exists()
    with pytest.raises(InputError, match=r"damaged \(integrity check failed\)"):
        Store(db, readonly=True)


def test_an_intact_database_passes_the_check_in_both_modes(tmp_path):
    db = tmp_path / "ok.sqlite"
    with Store(db) as st:
        st.add_run(None, st.map_id(_case()), st.config_id(Config.make("astar")), _record(0))
    with Store(db, readonly=True) as st:
        assert st.count_runs() == 1
    with Store(db) as st:
        assert st.count_runs() == 1
