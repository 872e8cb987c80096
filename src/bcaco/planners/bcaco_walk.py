"""BC-ACO's ant walks: the walk and population kernels and the state they read and write (see
:mod:`.bcaco` for the algorithm; its planner class imports this module when a run starts, so that
``import bcaco`` and ``bcaco planners`` load no numba).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..geometry.candidates import Candidates, ensure_row
from ..geometry.cost import segment_cost_kernel
from .aco_core import next_double, node_dist, power, rng_state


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
    """One population's view of the colony: where its ants start and end, the index they read (the other
    population's) and the index they write (their own), and the straight-line distance to their target."""

    src: int
    dst: int
    read_idx: np.ndarray  # float64[n]: ES for forward ants, SE for reverse ants
    write_idx: np.ndarray  # float64[n]: SE for forward ants, ES for reverse ants
    h_dst: np.ndarray  # float64[n]: ‖j − dst‖


class WalkState(NamedTuple):
    """The scratch state of one run's walks (allocated per run, never kept)."""

    rng: np.ndarray  # uint64[4], xoshiro256** state
    stamp: np.ndarray  # int64[n], tabu list: stamp[j] == the ant's id once visited
    stamp_ctr: np.ndarray  # int64[1], last ant id
    path: np.ndarray  # int32[n + 1], the current walk
    walked: np.ndarray  # float64[n + 1], length walked up to each node of it (walked[0] = 0)
    cand: np.ndarray  # int32[degree], unvisited candidates at the current node
    dist: np.ndarray  # float64[degree], their distances d_ij
    weight: np.ndarray  # float64[degree], their weights ε^α
    best: np.ndarray  # int32[n + 1], the population's best walk in this call
    scans: np.ndarray  # int64[1], candidate entries scanned so far (the walk's unit of work, for benchmarks)


def walk_state(rng: np.random.Generator, n: int, max_deg: int) -> WalkState:
    """Fresh scratch state for the walks on ``n`` nodes with rows of at most ``max_deg`` candidates."""
    return WalkState(
        rng=rng_state(rng),
        stamp=np.zeros(n, dtype=np.int64),
        stamp_ctr=np.zeros(1, dtype=np.int64),
        path=np.empty(n + 1, dtype=np.int32),
        walked=np.empty(n + 1, dtype=np.float64),
        cand=np.empty(max_deg, dtype=np.int32),
        dist=np.empty(max_deg, dtype=np.float64),
        weight=np.empty(max_deg, dtype=np.float64),
        best=np.empty(n + 1, dtype=np.int32),
        scans=np.zeros(1, dtype=np.int64),
    )


@njit(cache=True, nogil=True)
def _walk(side, cs, rule, st, stamp_id, backtrack):
    """One ant from ``side.src`` towards ``side.dst``; returns (nodes in walk or 0 if it died, length,
    whether an index changed).

    ``cs`` is the candidate set (:class:`bcaco.geometry.candidates.Candidates`, dense or lazy). One pass
    over the edges gathers the unvisited candidates with a finite index, their weights ``ε^α`` and the
    favoured key; the roulette pass applies the extension (``rule.boost_w``) to the favoured candidates.
    """
    pool_idx, pool_d = cs.pool_idx, cs.pool_d
    read_idx, write_idx, h_dst, stamp = side.read_idx, side.write_idx, side.h_dst, st.stamp
    path_buf, cbuf, dbuf, wbuf = st.path, st.cand, st.dist, st.weight
    prelim, boost_w, boost_estimate = rule.prelim, rule.boost_w, rule.boost_estimate
    alpha, alpha_i = rule.alpha, rule.alpha_i
    cur = side.src
    length = 0.0
    npath = 1
    path_buf[0] = cur
    stamp[cur] = stamp_id
    walked = st.walked
    walked[0] = 0.0
    changed = False
    while cur != side.dst:
        m = 0  # candidates kept in the buffers
        seen = 0  # unvisited candidates, finite index or not
        total = 0.0
        best_key = np.inf
        fav = -1  # buffer position of the favoured candidate; none under the preliminary rule or the fallback
        fav_d = 0.0
        row, deg = ensure_row(cs, cur)
        st.scans[0] += deg
        relax = rule.relax
        w_cur = write_idx[cur]
        min_est = np.inf
        for e in range(row, row + deg):
            j = pool_idx[e]
            if stamp[j] == stamp_id:
                continue
            seen += 1
            d = pool_d[e]
            if relax and w_cur + d < write_idx[j]:
                write_idx[j] = w_cur + d
                changed = True
            idx = read_idx[j]
            est = idx + d
            if est < min_est:
                min_est = est
            if prelim:
                w = power(1.0 / (d + h_dst[j]), rule.prelim_beta, rule.prelim_beta_i)
                key = 0.0
            else:
                if not idx < np.inf:
                    continue
                w = power(1.0 / est, alpha, alpha_i)
                key = est if boost_estimate else idx
                # the favoured candidate: smallest key; among keys equal up to rounding (candidates in a
                # line on one shortest route) the farthest, so that a walk takes the long straight step
                if key < best_key * (1.0 - TIE_RTOL):
                    best_key = key
                    fav = m
                    fav_d = d
                elif key <= best_key * (1.0 + TIE_RTOL) and d > fav_d:
                    fav = m
                    fav_d = d
            cbuf[m] = j
            dbuf[m] = d
            wbuf[m] = w
            total += w
            m += 1
        if relax and min_est < read_idx[cur]:
            read_idx[cur] = min_est
            changed = True
        if seen == 0:  # a dead end
            if backtrack and npath > 1:  # step back; the dead node stays visited (tabu)
                npath -= 1
                cur = path_buf[npath - 1]
                length = walked[npath - 1]
                continue
            return 0, length, changed
        if m == 0:  # no candidate has a finite index: distance fallback, no extension
            for e in range(row, row + deg):
                j = pool_idx[e]
                if stamp[j] == stamp_id:
                    continue
                d = pool_d[e]
                w = power(1.0 / (d + h_dst[j]), alpha, alpha_i)
                cbuf[m] = j
                dbuf[m] = d
                wbuf[m] = w
                total += w
                m += 1
        elif not prelim:
            total += (boost_w - 1.0) * wbuf[fav]  # every kept candidate has a key here, so fav >= 0
        # roulette wheel, eqs. (4)-(6): first candidate whose cumulative weight reaches r * total
        r = next_double(st.rng) * total
        acc = 0.0
        pick = -1
        for q in range(m):
            w = wbuf[q]
            if q == fav:
                w *= boost_w
            if w > 0.0:
                acc += w
                pick = q
                if r < acc:
                    break
        if pick < 0:
            return 0, length, changed
        nxt = cbuf[pick]
        length += dbuf[pick]
        if length < write_idx[nxt]:  # eq. (7)
            write_idx[nxt] = length
            changed = True
        stamp[nxt] = stamp_id
        path_buf[npath] = nxt
        walked[npath] = length
        npath += 1
        cur = nxt
    return npath, length, changed


#: Keys within this relative distance of the smallest are ties (see :func:`_walk`).
TIE_RTOL = 1e-9

#: Backward passes over a complete walk (the ``backward`` argument of :func:`_population`).
NO_PASS = 0
#: ``bidirectional=False, walkback=False``: the read index is lowered to the distance left along the walk.
WALK_PASS = 1
#: Walkback: ``read[p_t] = min(read[p_t], d(p_t, p_t+1) + read[p_t+1])`` from the target back to the start.
WALKBACK_PASS = 2


@njit(cache=True, nogil=True, inline="always")
def _step_cost(cs, a, b):
    """d_ab as the walks measure it: the distance between the two nodes' centres, or with graded costs
    (``cs.field``) the cost integral along the segment."""
    if cs.field.shape[0] > 0:
        return segment_cost_kernel(cs.field, cs.rows[a], cs.cols[a], cs.rows[b], cs.cols[b])
    return node_dist(cs.rows, cs.cols, a, b)


@njit(cache=True, nogil=True)
def _population(n_ants, side, cs, rule, backward, until_complete, st):
    """Walk ``n_ants`` ants of one ``side`` (see :func:`_walk`); the best complete walk goes to ``st.best``.
    With ``until_complete`` the ants backtrack (``rule.backtrack``) only until one walk is complete.

    Returns (best length or inf, nodes in best walk, ants lost, whether any index changed). ``backward``
    (:data:`NO_PASS`, :data:`WALK_PASS`, :data:`WALKBACK_PASS`) says how each complete walk also lowers
    ``side.read_idx`` along it.
    """
    path_buf, read_idx = st.path, side.read_idx
    best_len = np.inf
    best_n = 0
    lost = 0
    changed = False
    backtrack = rule.backtrack
    for _ in range(n_ants):
        st.stamp_ctr[0] += 1
        npath, length, ch = _walk(side, cs, rule, st, st.stamp_ctr[0], backtrack)
        changed = changed or ch
        if npath == 0:
            lost += 1
            continue
        if until_complete:
            backtrack = False
        if backward == WALK_PASS:
            acc = 0.0
            for t in range(npath - 2, -1, -1):
                acc += _step_cost(cs, path_buf[t], path_buf[t + 1])
                if acc < read_idx[path_buf[t]]:
                    read_idx[path_buf[t]] = acc
                    changed = True
        elif backward == WALKBACK_PASS:
            for t in range(npath - 2, -1, -1):
                v = read_idx[path_buf[t + 1]] + _step_cost(cs, path_buf[t], path_buf[t + 1])
                if v < read_idx[path_buf[t]]:
                    read_idx[path_buf[t]] = v
                    changed = True
        if length < best_len:
            best_len = length
            best_n = npath
            for t in range(npath):
                st.best[t] = path_buf[t]
    return best_len, best_n, lost, changed


def _population_args(side: Side, cs: Candidates, rule: WalkRule, backward: int, first: bool, st: WalkState):
    """The arguments of :func:`_population` after ``n_ants`` for one ant at a time (a recording run),
    given whether a walk of this population call is already complete: with ``first`` (backtrack until the
    first complete walk) the later ants walk without backtracking, as in one call."""
    after = rule._replace(backtrack=False) if first else rule
    return lambda done: (side, cs, after if done else rule, backward, first, st)
