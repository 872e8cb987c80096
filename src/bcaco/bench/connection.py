"""What every part of the results store shares: one open SQLite connection, its lock retries and its
transactions.

Several processes may write one database. Every write is one ``BEGIN IMMEDIATE … COMMIT`` transaction
(:meth:`Connection._transaction`), retried with a jittered exponential backoff while another process
holds the lock: SQLite's own ``busy_timeout`` (:data:`BUSY_TIMEOUT_S`) per attempt, :data:`RETRY_S` in
all, then an :class:`~bcaco.errors.InputError`. :class:`Connection` is the base of
:class:`~bcaco.bench.store.Store`, which opens the file; the claim queue
(:class:`~bcaco.bench.claims.ClaimQueue`) and the reads (:class:`~bcaco.bench.queries.Queries`) build on
it.
"""

from __future__ import annotations

import random
import sqlite3
import time
from pathlib import Path
from typing import Self

from ..errors import InputError

#: Seconds SQLite itself waits for a lock (``busy_timeout``) before a statement reports "locked".
BUSY_TIMEOUT_S = 10.0
#: Seconds a write keeps retrying (with a jittered backoff) while other processes hold the lock.
RETRY_S = 300.0

_JITTER = random.Random()  # retry backoff only; never touches a planner's results
_sleep = time.sleep  # (tests count the retries)


def is_busy(exc: sqlite3.OperationalError) -> bool:
    """Whether ``exc`` says another connection holds the lock (worth retrying)."""
    msg = str(exc).lower()
    return "locked" in msg or "busy" in msg


class Connection:
    """An open results database: the connection (``con``, rows as :class:`sqlite3.Row`), lock retries,
    transactions and closing. Use as a context manager."""

    path: Path
    readonly: bool
    timeout: float
    retry_s: float
    closed: bool
    con: sqlite3.Connection

    def _locked(self, exc: Exception) -> InputError:
        return InputError(
            f"results database {self.path} stayed locked by other processes for more than "
            f"{self.retry_s:g} s ({exc})"
        )

    def _retry(self, fn):
        """``fn()``, retried with a jittered exponential backoff while the database is busy."""
        deadline = time.monotonic() + self.retry_s
        delay = 0.02
        while True:
            try:
                return fn()
            except sqlite3.OperationalError as exc:
                if not is_busy(exc):
                    raise
                if time.monotonic() >= deadline:
                    raise self._locked(exc) from None
                _sleep(delay * (0.5 + _JITTER.random()))
                delay = min(2 * delay, 1.0)

    def _transaction(self, fn):
        """``fn()`` inside one ``BEGIN IMMEDIATE … COMMIT`` (rolled back on any error, retried while busy);
        inside an open transaction, just ``fn()``."""
        if self.con.in_transaction:
            return fn()

        def attempt():
            self.con.execute("BEGIN IMMEDIATE")
            try:
                result = fn()
                self.con.execute("COMMIT")
            except BaseException:
                if self.con.in_transaction:
                    self.con.rollback()
                raise
            return result

        return self._retry(attempt)

    # -- context manager ------------------------------------------------------------------------------
    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if not self.closed:
            if self.con.in_transaction:
                self.con.commit()
            self.con.close()
            self.closed = True

    def commit(self) -> None:
        """Commit an open transaction (every write method commits its own; kept for callers)."""
        if self.con.in_transaction:
            self.con.commit()
