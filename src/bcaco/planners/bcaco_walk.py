"""BC-ACO's ant walks: the walk, population and iteration kernels and the state they read and write (the row
scans they inline are in :mod:`.bcaco_scan`; see :mod:`.bcaco` for the algorithm; its planner class imports
this module when a run starts, so that ``import bcaco`` and ``bcaco planners`` load no numba).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..geometry.candidates import ensure_row
from ._native import poll, spent, tick
from .aco_core import next_double, rng_state
from .bcaco_scan import (
    BC_A3_EST_SE,
    BC_A3_IDX_SE,
    BC_A6_EST_SE,
    BC_ANY,
    PRELIM_7,
    PRELIM_ANY,
    PRELIM_KEPT,
    _bc_scan,
    _prelim_scan,
    _scan_classic,
    _spin,
)
from .result import STABLE_RTOL
from .termination import ANTS, ANTS_TOTAL, AT, INTERRUPT, ITERATION, PATIENCE, ROWS, STAGE, STEPS, WALKING


class WalkRule(NamedTuple):
    """How an ant of this iteration weighs its candidates (eqs. 2–3; see :func:`_walk`)."""

    #: Iteration 1, the preliminary planning: the classic rule ``(1/(d_ij + ‖j − T‖))^prelim_beta``.
    prelim: bool
    #: The probability extension of eq. (3a), ``β1 + β2·k + β3·M_f``, raised to ``alpha``.
    boost_w: float
    #: ``α`` of ``P ∝ ε^α``, and the same as an int (or -1) for :func:`power`.
    alpha: float
    alpha_i: int
    #: Exponent of the preliminary classic rule, likewise.
    prelim_beta: float
    prelim_beta_i: int
    #: Favour the smallest ``ES[j] + d_ij`` (``boost="estimate"``) instead of the smallest ``ES[j]``.
    boost_estimate: bool
    #: At a dead end step back along the walk instead of dying (``backtrack``).
    backtrack: bool
    #: Relax both indices over every scanned row (``relax``): ``read[cur] = min(read[cur], read[j] + d_ij)``
    #: and ``write[j] = min(write[j], write[cur] + d_ij)`` for every unvisited candidate ``j``.
    relax: bool


class Side(NamedTuple):
    """One population's view of the colony: where its ants start and end, which of the two node distance
    indices they write (their own; they read the other population's), and the straight-line distance to
    their target.

    ``indices`` holds SE and ES side by side, ``[SE[0], ES[0], SE[1], ES[1], ...]``: a candidate's two
    indices share a cache line (a scan reads one and relaxes the other for every candidate).
    """

    src: int
    dst: int
    col: int  # the index the ants write: 0 = SE (forward ants), 1 = ES (reverse ants)
    indices: np.ndarray  # float64[2n]: SE[j] at 2j, ES[j] at 2j + 1
    h_dst: np.ndarray  # float64[n]: ‖j − dst‖
    #: The preliminary planning's weights ``(1/(d_ij + ‖j − dst‖))^prelim_beta`` by pool entry, each row's
    #: computed when an ant of this side first scans it (then ``pre_row[i]``): they depend on the row and
    #: the target only, not on the ant. Empty when a scan weighs its row itself: dense sets above
    #: ``bcaco.PRELIM_WEIGHTS_MAX`` entries, and lazy sets, whose rows an iteration 1 on a large map scans
    #: about once each (kept weights made Berlin_1_256's iteration 1 1.5 × slower).
    pre_w: np.ndarray = np.empty(0)  # float64[pool entries]
    pre_row: np.ndarray = np.zeros(0, dtype=np.bool_)  # bool[n]
    #: The scans this side's walks use, resolved once for the run (:func:`scan_kinds`): iteration 1's
    #: (the classic rule) and the BC rule's of the later iterations.
    prelim_scan: int = PRELIM_ANY
    bc_scan: int = BC_ANY

    @property
    def write_idx(self) -> np.ndarray:
        """The index the ants write, as a view (SE for forward ants, ES for reverse ants)."""
        return self.indices[self.col :: 2]

    @property
    def read_idx(self) -> np.ndarray:
        """The index they read, as a view (ES for forward ants, SE for reverse ants)."""
        return self.indices[1 - self.col :: 2]


class WalkState(NamedTuple):
    """The scratch state of one run's walks (allocated per run, never kept)."""

    rng: np.ndarray  # uint64[4], xoshiro256** state
    stamp: np.ndarray  # int64[n], tabu list: stamp[j] == the ant's id once visited
    stamp_ctr: np.ndarray  # int64[1], last ant id
    path: np.ndarray  # int32[n + 1], the current walk
    walked: np.ndarray  # float64[n + 1], length walked up to each node of it (walked[0] = 0)
    step: np.ndarray  # float64[n + 1], length of the step into each node of it (for the backward passes)
    weight: np.ndarray  # float64[degree], weight of each entry of the current row (0: not a candidate)
    cum: np.ndarray  # float64[degree], running sums of the weights (the roulette wheel)
    keys: np.ndarray  # float64[degree], each entry's key for the favoured candidate (NaN: not kept)
    best: np.ndarray  # int32[n + 1], the population's best walk in this call
    scans: np.ndarray  # int64[1], candidate entries scanned so far (the walk's unit of work, for benchmarks)
    #: The scans of the population's last walk (see :func:`_walk`): scan ``s`` was of node ``m_node[s]``
    #: with ``m_wcur[s]`` its written index, when the read index had had ``m_ver[s]`` changes; it left
    #: ``m_seen[s]`` unvisited entries, total weight ``m_total[s]`` (the extension included), favoured
    #: entry ``m_fav[s]`` and the row's weights and running sums in ``m_w[s]``, ``m_c[s]``. ``m_len[0]``
    #: scans are kept (at most ``m_w.shape[0]``: ``bcaco.MEMO_BYTES``), ``ver[0]`` counts the changes
    #: of the read index.
    m_node: np.ndarray  # int32[memo]
    m_ver: np.ndarray  # int64[memo]
    m_wcur: np.ndarray  # float64[memo]
    m_total: np.ndarray  # float64[memo]
    m_seen: np.ndarray  # int64[memo]
    m_fav: np.ndarray  # int64[memo]
    m_w: np.ndarray  # float64[memo, degree]
    m_c: np.ndarray  # float64[memo, degree]
    m_len: np.ndarray  # int64[1]
    ver: np.ndarray  # int64[1]


def walk_state(rng: np.random.Generator, n: int, max_deg: int, memo: int | None = None) -> WalkState:
    """Fresh scratch state for the walks on ``n`` nodes with rows of at most ``max_deg`` candidates, keeping
    up to ``memo`` scans of a walk for the next (default: as many as a walk can make, ``2n + 1``)."""
    memo = 2 * n + 1 if memo is None else max(int(memo), 1)
    return WalkState(
        rng=rng_state(rng),
        stamp=np.zeros(n, dtype=np.int64),
        stamp_ctr=np.zeros(1, dtype=np.int64),
        path=np.empty(n + 1, dtype=np.int32),
        walked=np.empty(n + 1, dtype=np.float64),
        step=np.empty(n + 1, dtype=np.float64),
        weight=np.empty(max_deg, dtype=np.float64),
        cum=np.empty(max_deg, dtype=np.float64),
        keys=np.empty(max_deg, dtype=np.float64),
        best=np.empty(n + 1, dtype=np.int32),
        scans=np.zeros(1, dtype=np.int64),
        m_node=np.empty(memo, dtype=np.int32),
        m_ver=np.empty(memo, dtype=np.int64),
        m_wcur=np.empty(memo, dtype=np.float64),
        m_total=np.empty(memo, dtype=np.float64),
        m_seen=np.empty(memo, dtype=np.int64),
        m_fav=np.empty(memo, dtype=np.int64),
        m_w=np.empty((memo, max_deg), dtype=np.float64),
        m_c=np.empty((memo, max_deg), dtype=np.float64),
        m_len=np.zeros(1, dtype=np.int64),
        ver=np.zeros(1, dtype=np.int64),
    )


#: Keys within this relative distance of the smallest are ties (see :func:`_walk`).


def scan_kinds(rule: WalkRule, col: int, kept: bool) -> tuple[int, int]:
    """(iteration 1's scan, the BC rule's scan) for the side that writes index ``col`` (0 SE, 1 ES) under
    ``rule``; ``kept``: the side keeps iteration 1's weights per row (:attr:`Side.pre_w`)."""
    prelim = PRELIM_KEPT if kept else PRELIM_7 if rule.prelim_beta_i == 7 else PRELIM_ANY
    bc = BC_ANY
    if rule.relax and rule.boost_estimate and rule.alpha_i in (3, 6):
        bc = (BC_A3_EST_SE if rule.alpha_i == 3 else BC_A6_EST_SE) + col
    elif rule.relax and not rule.boost_estimate and rule.alpha_i == 3:
        bc = BC_A3_IDX_SE + col
    return prelim, bc


@njit(cache=True, nogil=True, inline="always")
def _walk(side, cs, rule, st, sid, backtrack, stop):
    """One ant (id ``sid``, its tabu stamp) from ``side.src`` towards ``side.dst``; returns (nodes in walk,
    0 if it died or -1 if the termination condition ``stop`` cut it; length; whether an index changed).
    The walk is left in ``st.path``, ``st.walked`` and ``st.step``. ``stop`` is polled as rows are
    scanned (:func:`._native.spent`), so a cut lands inside long walks too.

    ``cs`` is the candidate set (:class:`bcaco.geometry.candidates.Candidates`, dense or lazy). At each node
    one scan of its row (:func:`.bcaco_scan._scan_bc`, or :func:`.bcaco_scan._scan_classic` in the preliminary
    planning) weighs every entry in place, 0 for those that are no candidate, and relaxes the indices; the
    roulette wheel (:func:`.bcaco_scan._spin`) then picks an entry of that row. With no finite index among the
    unvisited candidates the row is weighed again by the distance fallback, without the extension.

    A scan is taken from the population's last walks instead (``st``'s kept scans, :class:`WalkState`)
    where it would come out the same: the walk has scanned the kept walk's nodes in its order so far (so
    it has visited the same nodes), its written index at the node is the kept one, and the read index has
    not changed since (``st.ver``). Its relaxations then change nothing (the kept scan made them; the
    written index only falls), and its weights, total and favoured entry are the kept ones; the random
    draw and everything after it are as for a scan. A walk keeps its scans while it follows the kept walk
    and, where it leaves it, if it left by the favoured entry (or in the preliminary planning), so that
    the kept walk tends to the most likely one. The scans are counted (``st.scans``, ``stop``'s budget)
    either way.
    """
    pool_idx, pool_d, row_start, row_len = cs.pool_idx, cs.pool_d, cs.row_start, cs.row_len
    idx, wc, h_dst = side.indices, side.col, side.h_dst
    stamp, path, walked, step, weight, cum = st.stamp, st.path, st.walked, st.step, st.weight, st.cum
    prelim, boost_w, relax = rule.prelim, rule.boost_w, rule.relax
    a, ai = rule.alpha, rule.alpha_i
    prelim_kind, bc_kind = side.prelim_scan, side.bc_scan
    rc = 1 - wc
    cur = side.src
    length = 0.0
    npath = 1
    path[0] = cur
    walked[0] = 0.0
    step[0] = 0.0
    stamp[cur] = sid
    changed = False
    scans = 0
    memo = st.m_w.shape[0]
    n_scan = 0  # scans of this walk
    same = True  # so far the walk scanned the nodes of the kept walk (st.m_node), in its order
    rec = True
    while cur != side.dst:
        row = row_start[cur]
        if row >= 0:
            deg = row_len[cur]
        else:
            row, deg = ensure_row(cs, cur)
            stop.flag[AT + ROWS] += 1
        scans += deg
        if spent(stop, deg):
            st.scans[0] += scans
            return -1, length, changed
        w_cur = idx[2 * cur + wc]
        s = n_scan
        n_scan += 1
        same = same and s < st.m_len[0] and st.m_node[s] == cur  # the walk so far is the kept one's
        kept = rec and s < memo
        weight, cum = (st.m_w[s], st.m_c[s]) if kept else (st.weight, st.cum)  # (kept: for the next walk)
        if same and st.m_ver[s] == st.ver[0] and st.m_wcur[s] == w_cur:  # the kept scan, as it would be
            seen, total, fav = st.m_seen[s], st.m_total[s], st.m_fav[s]
        else:
            fav = -1
            if prelim:
                seen, total, min_est, ch = _prelim_scan(
                    prelim_kind, row, deg, cur, sid, w_cur, pool_idx, pool_d, stamp, idx, side, rule, weight,
                    cum,
                )  # fmt: skip
            else:
                seen, total, fav, min_est, ch = _bc_scan(
                    bc_kind, row, deg, sid, w_cur, pool_idx, pool_d, st, idx, side, rule, weight, cum
                )  # fmt: skip
            changed = changed or ch
            if relax and min_est < idx[2 * cur + rc]:
                idx[2 * cur + rc] = min_est
                changed = True
                st.ver[0] += 1
            if seen > 0 and not prelim and fav < 0:  # no finite index: distance fallback, no extension
                _, total, _, _ = _scan_classic(
                    row, deg, sid, w_cur, pool_idx, pool_d, stamp, idx, wc, False, h_dst, a, ai, weight, cum,
                    h_dst, False,
                )  # fmt: skip
            elif seen > 0 and not prelim:
                total += (boost_w - 1.0) * weight[fav]
            if kept:
                st.m_node[s], st.m_ver[s], st.m_wcur[s] = cur, st.ver[0], w_cur
                st.m_seen[s], st.m_total[s], st.m_fav[s] = seen, total, fav
                if not same:  # the kept scans after this one were another walk's
                    st.m_len[0] = s + 1
        if seen == 0:  # a dead end
            if backtrack and npath > 1:  # step back; the dead node stays visited (tabu)
                npath -= 1
                cur = path[npath - 1]
                length = walked[npath - 1]
                continue
            st.scans[0] += scans
            return 0, length, changed
        pick = _spin(weight, cum, deg, fav, boost_w, next_double(st.rng) * total)
        if pick < 0:
            st.scans[0] += scans
            return 0, length, changed
        nxt = pool_idx[row + pick]
        if same and s + 1 < st.m_len[0] and st.m_node[s + 1] != nxt:  # the walk leaves the kept one
            rec = fav < 0 or pick == fav
        d = pool_d[row + pick]
        length += d
        if length < idx[2 * nxt + wc]:  # eq. (7)
            idx[2 * nxt + wc] = length
            changed = True
        stamp[nxt] = sid
        stop.flag[AT + STEPS] += 1
        path[npath] = nxt
        walked[npath] = length
        step[npath] = d
        npath += 1
        cur = nxt
    st.scans[0] += scans
    return npath, length, changed


#: Backward passes over a complete walk (the ``backward`` argument of :func:`_population`).
NO_PASS = 0
#: ``bidirectional=False, walkback=False``: the read index is lowered to the distance left along the walk.
WALK_PASS = 1
#: Walkback: ``read[p_t] = min(read[p_t], d(p_t, p_t+1) + read[p_t+1])`` from the target back to the start.
WALKBACK_PASS = 2


class WalkLog(NamedTuple):
    """The complete walks of one iteration, for a recording of the walks (``record="walks"``): walk ``w``
    is ``nodes[ends[w - 1]:ends[w]]`` (``ends[-1]`` read as 0), as walked (reverse walks from E), of
    population ``pops[w]``; ``n[0]`` walks. Empty arrays: nothing is logged (every other run)."""

    nodes: np.ndarray  # int32[capacity]
    ends: np.ndarray  # int64[most walks an iteration]
    pops: np.ndarray  # int8[most walks an iteration]
    n: np.ndarray  # int64[1]


def walk_log(walks: int, n: int) -> WalkLog:
    """A :class:`WalkLog` for up to ``walks`` walks an iteration on ``n`` nodes (0: the empty log)."""
    return WalkLog(
        np.empty(walks * (n + 1) if walks else 0, dtype=np.int32), np.empty(walks, dtype=np.int64),
        np.empty(walks, dtype=np.int8), np.zeros(1, dtype=np.int64),
    )  # fmt: skip


#: The log of a run that records no walks.
NO_LOG = walk_log(0, 0)


@njit(cache=True, nogil=True, error_model="numpy", _nrt=False)
def _population(n_ants, side, cs, rule, backward, until_complete, st, stop, log, pop):
    """Walk ``n_ants`` ants of one ``side`` (see :func:`_walk`); the best complete walk goes to ``st.best``.
    With ``until_complete`` the ants backtrack (``rule.backtrack``) only until one walk is complete. The
    termination condition ``stop`` may cut the call (``stop.state[0]`` then says why); the ants walked
    until then count. With a non-empty ``log`` (:class:`WalkLog`) every complete walk is logged as
    population ``pop``'s.

    Returns (best length or inf, nodes in best walk, ants lost, whether any index changed). ``backward``
    (:data:`NO_PASS`, :data:`WALK_PASS`, :data:`WALKBACK_PASS`) says how each complete walk also lowers
    the index the side reads along it.
    """
    idx, rc = side.indices, 1 - side.col
    path, step = st.path, st.step
    best_len = np.inf
    best_n = 0
    lost = 0
    changed = False
    backtrack = rule.backtrack
    logging = log.ends.shape[0] > 0
    st.m_len[0] = 0  # (the scans kept were another population's)
    for _ in range(n_ants):
        st.stamp_ctr[0] += 1
        npath, length, ch = _walk(side, cs, rule, st, st.stamp_ctr[0], backtrack, stop)
        changed = changed or ch
        if npath < 0:  # cut by the termination condition
            break
        stop.flag[AT + ANTS] += 1
        if npath == 0:
            lost += 1
            continue
        if until_complete:
            backtrack = False
        if logging:
            w = log.n[0]
            start = log.ends[w - 1] if w > 0 else 0
            for t in range(npath):
                log.nodes[start + t] = path[t]
            log.ends[w] = start + npath
            log.pops[w] = pop
            log.n[0] = w + 1
        if backward == WALK_PASS:
            acc = 0.0
            for t in range(npath - 2, -1, -1):
                acc += step[t + 1]  # the length of the step p_t -> p_t+1
                if acc < idx[2 * path[t] + rc]:
                    idx[2 * path[t] + rc] = acc
                    changed = True
                    st.ver[0] += 1
        elif backward == WALKBACK_PASS:
            for t in range(npath - 2, -1, -1):
                v = idx[2 * path[t + 1] + rc] + step[t + 1]
                if v < idx[2 * path[t] + rc]:
                    idx[2 * path[t] + rc] = v
                    changed = True
                    st.ver[0] += 1
        if length < best_len:
            best_len = length
            best_n = npath
            for t in range(npath):
                st.best[t] = path[t]
    return best_len, best_n, lost, changed


class RunPlan(NamedTuple):
    """The run's settings as the iteration kernel :func:`_iterations` reads them."""

    #: Forward and reverse populations (§III-B); without, ``2 M_f`` forward ants.
    bidirectional: bool
    #: The backward pass over each complete walk (the ``backward`` argument of :func:`_population`).
    passes: int
    #: ``backtrack="all"`` (every iteration) and ``"first"`` (until a population's first complete walk).
    backtrack_all: bool
    backtrack_first: bool
    #: Record each iteration's end time on the run clock (a chunked run: the caller sees the iterations
    #: only after the call).
    timed: bool
    #: Iteration 1 is the preliminary planning (false: a warm start, whose indices are already seeded).
    prelim: bool


class RunState(NamedTuple):
    """What the iterations carry from one call of :func:`_iterations` to the next, and report."""

    lengths: np.ndarray  # float64[chunk], best-so-far length after each iteration of the call
    times: np.ndarray  # float64[chunk], its end on the run clock (with RunPlan.timed)
    done: np.ndarray  # int64[1], iterations the call completed (one cut by the condition included)
    walk: np.ndarray  # int32[n + 1], the best-so-far walk, from S to E
    best_len: np.ndarray  # float64[1], its length (inf: none yet)
    best_n: np.ndarray  # int64[1], its nodes (0: none yet)
    pending: np.ndarray  # bool[2], forward / reverse population: still backtracking until a walk completes
    ants: np.ndarray  # int64[2], ants walked by the forward / reverse population
    lost: np.ndarray  # int64[1], ants that died
    ref: np.ndarray  # float64[1], the best length at its last improvement (patience)
    quiet: np.ndarray  # int64[1], iterations since then
    first_complete: np.ndarray  # int64[1], first iteration with a complete walk (0: none yet)


def run_state(n: int, chunk: int, backtrack_first: bool) -> RunState:
    """A fresh :class:`RunState` for a colony on ``n`` nodes, ``chunk`` iterations per kernel call."""
    one = lambda dtype: np.zeros(1, dtype=dtype)  # noqa: E731
    return RunState(
        np.empty(chunk), np.empty(chunk), one(np.int64), np.empty(n + 1, dtype=np.int32),
        np.full(1, np.inf), one(np.int64), np.full(2, backtrack_first), np.zeros(2, dtype=np.int64),
        one(np.int64), np.full(1, np.inf), one(np.int64), one(np.int64),
    )  # fmt: skip


@njit(cache=True, nogil=True, error_model="numpy", _nrt=False)
def _generation(ants, side, p, k, boost_w, cs, rule, plan, st, run, stop, log):
    """The ``ants`` ants of population ``p`` (0: forward, 1: reverse, whose walks are stored reversed) in
    iteration ``k`` (:func:`_population`); their best walk is offered to ``run`` (kept if strictly shorter,
    as :meth:`BestSoFar.offer`)."""
    first = run.pending[p]
    walk_rule = WalkRule(
        k == 1 and plan.prelim, boost_w, rule.alpha, rule.alpha_i, rule.prelim_beta, rule.prelim_beta_i,
        rule.boost_estimate, plan.backtrack_all or first, rule.relax,
    )  # fmt: skip
    length, nb, lost, _ = _population(ants, side, cs, walk_rule, plan.passes, first, st, stop, log, p)
    run.lost[0] += lost
    run.ants[p] += ants
    if nb:
        run.pending[p] = False
        if length < run.best_len[0]:
            run.best_len[0] = length
            run.best_n[0] = nb
            for t in range(nb):
                run.walk[t] = st.best[nb - 1 - t] if p == 1 else st.best[t]


@njit(cache=True, nogil=True, error_model="numpy", _nrt=False)
def _iterations(k0, counts, boosts, forward, reverse, cs, rule, plan, st, run, stop, log):
    """Iterations ``k0, k0 + 1, ...`` of §III-E, one per entry of ``counts`` (ants per population, eq. 1)
    and ``boosts`` (the extension of eq. 3a raised to α): the forward population walks, then the reverse
    one (:func:`_generation`). ``rule`` gives the exponents, ``boost_estimate`` and ``relax`` (its other
    fields are set per population). Each iteration's best-so-far length goes to ``run.lengths``, with
    ``plan.timed`` also its end time. The call returns early when the termination condition ``stop`` says
    so (:class:`~.termination.KernelStop`: polled inside the walks, at each iteration's end, and counting
    ``stop.patience``); the iteration it cut counts as done, with the walks it completed. The kernels
    count what they do (the iteration under way, its ants, steps and rows built) in the counters that
    follow ``stop.flag``'s stop word (``stop.flag[AT + X]``, see :mod:`.termination`) for a progress
    display.
    """
    run.done[0] = 0
    for i in range(counts.shape[0]):
        k = k0 + i
        m = counts[i]
        stop.flag[AT + STAGE], stop.flag[AT + ITERATION], stop.flag[AT + ANTS] = WALKING, k, 0
        stop.flag[AT + ANTS_TOTAL] = 2 * m
        if plan.bidirectional:
            _generation(m, forward, 0, k, boosts[i], cs, rule, plan, st, run, stop, log)
            if stop.state[0] == 0:
                _generation(m, reverse, 1, k, boosts[i], cs, rule, plan, st, run, stop, log)
        else:
            _generation(2 * m, forward, 0, k, boosts[i], cs, rule, plan, st, run, stop, log)
        if run.first_complete[0] == 0 and run.best_n[0] > 0:
            run.first_complete[0] = k
        run.lengths[i] = run.best_len[0]
        run.done[0] = i + 1
        if plan.timed:
            t, raised = tick()  # (it runs Python's pending signal handlers: a Ctrl-C must not be lost)
            run.times[i] = t - stop.t0
            if raised:
                stop.state[1] = 1
                if stop.state[0] == 0:
                    stop.state[0] = INTERRUPT
        if stop.state[0] != 0 or poll(stop) != 0:
            return
        if stop.patience > 0:  # Termination.improved's rule
            if run.best_len[0] < run.ref[0] * (1.0 - STABLE_RTOL):
                run.ref[0] = run.best_len[0]
                run.quiet[0] = 0
            else:
                run.quiet[0] += 1
            if run.quiet[0] >= stop.patience:
                stop.state[0] = PATIENCE
                return


#: Iterations per call of :func:`_iterations` (their ant counts are computed when the call starts).
CHUNK = 64
