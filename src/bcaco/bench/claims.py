"""The claim queue that concurrent ``bcaco bench`` processes share: who computes which runs.

A bench registers as a *claimer* (:meth:`ClaimQueue.register_claimer`: a random token, its host and pid, a
heartbeat) and *claims* the seeds of a (map, config) pair before it computes them
(:meth:`ClaimQueue.claim`), so benches started together on one database share the work; storing the runs
drops the claims (:meth:`~bcaco.bench.store.Store.add_runs`), and :meth:`ClaimQueue.release` the rest when
the bench ends. While it runs, a :class:`Lease` renews its heartbeat every :data:`HEARTBEAT_S`.

A claim is taken over when its claimer is gone: a dead pid on this host, or a heartbeat older than
:data:`LEASE_S` (any host). A wrong takeover only costs a repeated computation: ``runs`` stays unique.
"""

from __future__ import annotations

import os
import socket
import sqlite3
import threading
import time
import uuid
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from .connection import BUSY_TIMEOUT_S, Connection
from .queries import stored_seeds

#: A claim whose claimer has not renewed its heartbeat for this long is taken over (any host).
LEASE_S = 300.0
#: How often a running bench renews its lease.
HEARTBEAT_S = 15.0


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` of this host still runs (a zombie counts as dead)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # someone else's process: alive
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return True  # no /proc (or it vanished just now): trust kill(0)
    return stat.rpartition(")")[2].split()[:1] != ["Z"]


@dataclass(frozen=True)
class Claim:
    """What :meth:`ClaimQueue.claim` did with some seeds of one (map, config) pair."""

    claimed: tuple[int, ...]  # now ours (including ``taken_over``)
    stored: tuple[int, ...]  # already in ``runs``
    busy: tuple[int, ...]  # claimed by another bench that is still alive
    taken_over: tuple[int, ...]  # were claimed by a bench that is gone


class ClaimQueue(Connection):
    """The claim methods of :class:`~bcaco.bench.store.Store` (tables ``claimers`` and ``claims``)."""

    def register_claimer(self, experiment_id: int | None = None) -> str:
        """A new claimer (this process) with a fresh lease; returns its token for :meth:`claim`."""
        token = uuid.uuid4().hex
        self._transaction(
            lambda: self.con.execute(
                "INSERT INTO claimers (token, experiment_id, host, pid, heartbeat) VALUES (?,?,?,?,?)",
                (token, experiment_id, socket.gethostname(), os.getpid(), time.time()),
            )
        )
        return token

    def _stale_tokens(self, tokens: Iterable[str]) -> set[str]:
        """Which of ``tokens`` belong to benches that are gone (or whose claimer row is missing)."""
        host, now, stale = socket.gethostname(), time.time(), set()
        for t in set(tokens):
            row = self.con.execute("SELECT host, pid, heartbeat FROM claimers WHERE token=?", (t,)).fetchone()
            if (
                row is None
                or row["heartbeat"] < now - LEASE_S
                or (row["host"] == host and not pid_alive(int(row["pid"])))
            ):
                stale.add(t)
        return stale

    def claim(self, token: str, map_id: int, config_id: int, seeds: Iterable[int]) -> Claim:
        """Claim the ``seeds`` of (map, config) that are neither stored nor claimed by a live bench.

        One transaction: claims of benches that are gone are taken over, the others left alone.
        """
        seeds = sorted({int(s) for s in seeds})
        key = (int(map_id), int(config_id))

        def work() -> Claim:
            if not seeds:
                return Claim((), (), (), ())
            done = stored_seeds(self.con, *key)
            held = {
                int(r["seed"]): r["token"]
                for r in self.con.execute(
                    "SELECT seed, token FROM claims WHERE map_id=? AND config_id=?", key
                )
            }
            stale = self._stale_tokens(t for s, t in held.items() if s in seeds and t != token)
            claimed, stored, busy, taken = [], [], [], []
            for s in seeds:
                holder = held.get(s)
                if s in done:
                    stored.append(s)
                elif holder is None or holder == token or holder in stale:
                    claimed.append(s)
                    if holder is not None and holder != token:
                        taken.append(s)
                else:
                    busy.append(s)
            self.con.executemany(
                "INSERT INTO claims (map_id, config_id, seed, token) VALUES (?,?,?,?) "
                "ON CONFLICT (map_id, config_id, seed) DO UPDATE SET token=excluded.token",
                [(*key, s, token) for s in claimed],
            )
            return Claim(tuple(claimed), tuple(stored), tuple(busy), tuple(taken))

        return self._transaction(work)

    def release(self, token: str) -> None:
        """Drop ``token``'s claims and claimer row (and claimer rows of gone benches with no claims left)."""

        def work() -> None:
            self.con.execute("DELETE FROM claims WHERE token=?", (token,))
            self.con.execute("DELETE FROM claimers WHERE token=?", (token,))
            idle = [
                r[0]
                for r in self.con.execute(
                    "SELECT token FROM claimers c WHERE NOT EXISTS (SELECT 1 FROM claims WHERE token=c.token)"
                )
            ]
            for t in self._stale_tokens(idle):
                self.con.execute("DELETE FROM claimers WHERE token=?", (t,))

        self._transaction(work)

    def claims(self) -> list[dict]:
        """Every open claim with its claimer's host, pid and heartbeat (a claimer row may be missing)."""
        sql = (
            "SELECT k.map_id, k.config_id, k.seed, k.token, c.host, c.pid, c.heartbeat FROM claims k "
            "LEFT JOIN claimers c ON c.token = k.token ORDER BY k.map_id, k.config_id, k.seed"
        )
        try:
            return [dict(r) for r in self.con.execute(sql)]
        except sqlite3.OperationalError as exc:  # a read-only database from before claims existed
            if "no such table" in str(exc):
                return []
            raise


class Lease:
    """Renews a claimer's heartbeat every ``every`` seconds from a daemon thread, on its own connection.

    Use as a context manager around the computation of the claimed runs. A renewal that finds the
    database busy is simply tried again next time (the lease is many heartbeats long).
    """

    def __init__(self, path: str | os.PathLike, token: str, every: float = HEARTBEAT_S) -> None:
        self.path, self.token, self.every = Path(path), token, float(every)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="bcaco-lease", daemon=True)

    def __enter__(self) -> Lease:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()

    def _run(self) -> None:
        try:
            con = sqlite3.connect(self.path, timeout=BUSY_TIMEOUT_S, isolation_level=None)
        except sqlite3.Error:  # pragma: no cover - the store itself opened it a moment ago
            return
        try:
            while not self._stop.wait(self.every):
                try:
                    con.execute("UPDATE claimers SET heartbeat=? WHERE token=?", (time.time(), self.token))
                except sqlite3.Error:
                    pass
        finally:
            con.close()
