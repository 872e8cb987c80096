"""BC-ACO's row scans: an ant's weighing of one candidate row (the preliminary classic rule of iteration 1
and the BC rule of eqs. 2–3), the favoured candidate of the probability extension (eq. 3a) and the
roulette wheel, each inlined into :func:`.bcaco_walk._walk` (see :mod:`.bcaco` for the algorithm).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .aco_core import power

#: The scans a walk may use, resolved once per run and side from the rule (:func:`scan_kinds`): constants
#: in the inlined scan where they are the defaults — Table I's α and the bounded rows' (no pow call),
#: ``relax`` and ``boost`` (no flag tested per candidate, and registers to spare: 8-15 % of a run), the
#: written index (forward ants SE, reverse ants ES) — and the general scan for every other setting.
#: Iteration 1's classic rule: weights kept per row (a dense set, :attr:`.bcaco_walk.Side.pre_w`), the paper's
#: exponent 7, or any exponent.
PRELIM_KEPT, PRELIM_7, PRELIM_ANY = 0, 1, 2
#: The BC rule: α 3 or 6 with ``relax`` and ``boost="estimate"``, α 3 with ``relax`` and ``boost="index"``
#: (which the paper suite runs too), each for SE or ES; or the general scan.
BC_A3_EST_SE, BC_A3_EST_ES, BC_A6_EST_SE, BC_A6_EST_ES, BC_A3_IDX_SE, BC_A3_IDX_ES, BC_ANY = range(7)

TIE_RTOL = 1e-9


#: Array indices are cast to this unsigned type in the scans: numba adds no negative-index wraparound to
#: them (two instructions and a register per access otherwise, in the hottest loops of the planner).
UINT = np.uint64


@njit(cache=True, nogil=True, inline="always")
def _scan_bc(row, deg, sid, w_cur, pool_idx, pool_d, st, idx, wc, relax, estimate, a, ai, weight, cum):
    """One row under the BC rule (eqs. 2–3; see :func:`.bcaco_walk._walk`), for an ant with id ``sid`` that
    writes index ``wc`` and has ``w_cur`` there at its node. Entry ``q`` of an unvisited candidate ``j`` with
    a finite read index gets ``weight[q] = (1/(read[j] + d))^α``, every other entry 0; ``cum[q]`` is the
    running sum (the buffers ``weight`` and ``cum``; ``keys`` and the stamps are ``st``'s). Returns (unvisited
    entries, total, favoured entry or -1 if no entry was kept, smallest ``read[j] + d`` over the unvisited
    entries, whether an index changed).

    Two passes: the first weighs the entries, relaxes the indices and leaves each kept entry's key in
    ``keys`` (NaN for the others, which no comparison picks); the second finds the favoured entry among
    them (:func:`_favoured`). Split, the first pass has no branch on its running minimum and runs ~1.6 ×
    faster. With ``boost="estimate"`` the smallest key is the smallest ``read[j] + d`` the first
    pass finds anyway, and the second looks at the keys near it only (:func:`_favoured_near`)."""
    stamp, keys = st.stamp, st.keys
    uw, ur = UINT(wc), UINT(1 - wc)
    seen = 0
    total = 0.0
    changed = False
    min_est = np.inf
    for q in range(deg):
        e, uq = UINT(row + q), UINT(q)
        j = pool_idx[e]
        w = 0.0
        key = np.nan
        if stamp[UINT(j)] != sid:
            seen += 1
            d = pool_d[e]
            b = UINT(2 * j)
            if relax and w_cur + d < idx[b + uw]:
                idx[b + uw] = w_cur + d
                changed = True
            r = idx[b + ur]
            est = r + d
            min_est = min(min_est, est)
            if r < np.inf:
                w = power(1.0 / est, a, ai)
                key = est if estimate else r
        total += w
        weight[uq] = w
        cum[uq] = total
        keys[uq] = key
    if estimate:  # the keys are the estimates: the smallest is min_est (see _favoured_near)
        return seen, total, _favoured_near(keys, deg, row, pool_d, min_est), min_est, changed
    return seen, total, _favoured(keys, deg, row, pool_d), min_est, changed


@njit(cache=True, nogil=True, inline="always")
def _favoured(keys, deg, row, pool_d):
    """The favoured entry of a row (see :func:`_scan_bc`; -1 if no key is kept, NaN keys are not): the
    smallest key, ties within :data:`TIE_RTOL` to the longer step, in one pass in row order — a key below
    the current one's ``1 - TIE_RTOL`` takes over, one up to its ``1 + TIE_RTOL`` is a tie."""
    lo_key = np.inf  # key of the favoured entry * (1 -+ TIE_RTOL)
    hi_key = np.inf
    fav = -1
    fav_d = 0.0
    for q in range(deg):
        lo_key, hi_key, fav, fav_d = _take(keys[UINT(q)], q, row, pool_d, lo_key, hi_key, fav, fav_d)
    return fav


@njit(cache=True, nogil=True, inline="always")
def _take(key, q, row, pool_d, lo_key, hi_key, fav, fav_d):
    """One key of :func:`_favoured`'s pass: ``(lo_key, hi_key, fav, fav_d)`` after entry ``q``."""
    if key < lo_key:
        return key * (1.0 - TIE_RTOL), key * (1.0 + TIE_RTOL), q, pool_d[UINT(row + q)]
    if key <= hi_key:
        d = pool_d[UINT(row + q)]
        if d > fav_d:
            return lo_key, hi_key, q, d
    return lo_key, hi_key, fav, fav_d


@njit(cache=True, nogil=True, inline="always")
def _favoured_near(keys, deg, row, pool_d, low):
    """:func:`_favoured`'s entry, given the smallest key ``low`` (inf: none kept), from the keys up to
    ``low·(1 + 4·TIE_RTOL)`` alone: the same passes over them only, one predictable branch a key.

    The same entry: the last key to take over in :func:`_favoured`'s pass lies within ``low/(1 -
    TIE_RTOL)`` and its ties within ``1 + TIE_RTOL`` of that, so both are among these keys; a key above
    ``low·(1 + 8·TIE_RTOL)`` is no tie of any of them, and any of them takes over from it, so leaving it
    out changes nothing. A key between the two bounds could be either: if there is one, the whole row
    is passed over (:func:`_favoured`). (Exact in floating point: the bounds are 3·TIE_RTOL ≫ 2⁻⁵² apart
    from the ones the argument needs.)"""
    inner = low * (1.0 + 4.0 * TIE_RTOL)
    outer = low * (1.0 + 8.0 * TIE_RTOL)
    lo_key = np.inf
    hi_key = np.inf
    fav = -1
    fav_d = 0.0
    for q in range(deg):
        key = keys[UINT(q)]
        if key <= outer:
            if key > inner:
                return _favoured(keys, deg, row, pool_d)
            lo_key, hi_key, fav, fav_d = _take(key, q, row, pool_d, lo_key, hi_key, fav, fav_d)
    return fav


@njit(cache=True, nogil=True, inline="always")
def _scan_classic(
    row, deg, sid, w_cur, pool_idx, pool_d, stamp, idx, wc, relax, h_dst, a, ai, weight, cum, pre_w, given
):  # fmt: skip
    """One row under the distance rule ``(1/(d + ‖j − T‖))^a`` (the preliminary planning, and the fallback
    of :func:`.bcaco_walk._walk`), laid out as by :func:`_scan_bc`; every unvisited candidate is kept. Returns
    (unvisited entries, total, smallest ``read[j] + d`` over them, whether an index changed). With
    ``given`` (a constant) the weights are read from ``pre_w`` (:func:`_prelim_row`'s), which is read
    only then."""
    uw, ur = UINT(wc), UINT(1 - wc)
    seen = 0
    total = 0.0
    changed = False
    min_est = np.inf
    for q in range(deg):
        e, uq = UINT(row + q), UINT(q)
        j = pool_idx[e]
        w = 0.0
        if stamp[UINT(j)] != sid:
            seen += 1
            d = pool_d[e]
            b = UINT(2 * j)
            if relax and w_cur + d < idx[b + uw]:
                idx[b + uw] = w_cur + d
                changed = True
            min_est = min(min_est, idx[b + ur] + d)
            w = pre_w[e] if given else _classic_weight(d, h_dst[UINT(j)], a, ai)
        total += w
        weight[uq] = w
        cum[uq] = total
    return seen, total, min_est, changed


@njit(cache=True, nogil=True, inline="always")
def _prelim_row(row, deg, pool_idx, pool_d, h_dst, a, ai, pre_w):
    """The preliminary weights of one row (see :attr:`.bcaco_walk.Side.pre_w`), as :func:`_scan_classic`
    weighs it."""
    for q in range(deg):
        e = UINT(row + q)
        pre_w[e] = _classic_weight(pool_d[e], h_dst[UINT(pool_idx[e])], a, ai)


@njit(cache=True, nogil=True, inline="always")
def _classic_weight(d, h, a, ai):
    """``(1/(d + h))^a``: the distance rule's weight of a step of length ``d`` to a node ``h`` from the
    target (one expression for :func:`_scan_classic` and :func:`_prelim_row`, which agree bit for bit)."""
    return power(1.0 / (d + h), a, ai)


@njit(cache=True, nogil=True, inline="always")
def _last_positive(weight, deg, fav, boost_w):
    """The last entry of positive weight (the favoured one's times ``boost_w``), or -1."""
    for q in range(deg - 1, -1, -1):
        if (weight[q] * boost_w if q == fav else weight[q]) > 0.0:
            return q
    return -1


@njit(cache=True, nogil=True, inline="always")
def _spin(weight, cum, deg, fav, boost_w, r):
    """The roulette wheel of eqs. (4)–(6) over ``weight[:deg]``, the favoured entry's weight (``fav``, -1 for
    none) times ``boost_w``: the first entry of positive weight whose cumulative weight exceeds ``r``, or the
    last one of positive weight when rounding left ``r`` at the very top (-1 if there is none).

    Up to the favoured entry the cumulative weights are ``cum``'s, which rise monotonically, so the pick
    among them is the count of those not above ``r`` (no sums redone); past it the sums go on one by one
    exactly as a single pass over the boosted weights would add them.
    """
    end = deg if fav < 0 else fav
    if end > 0 and r < cum[end - 1]:
        q = 0
        for t in range(end):
            q += cum[t] <= r
        return q
    if fav < 0:
        return _last_positive(weight, deg, fav, boost_w)
    acc = cum[fav - 1] if fav > 0 else 0.0
    w = weight[fav] * boost_w
    if w > 0.0:
        acc += w
        if r < acc:
            return fav
    for q in range(fav + 1, deg):
        w = weight[q]
        if w > 0.0:
            acc += w
            if r < acc:
                return q
    return _last_positive(weight, deg, fav, boost_w)


@njit(cache=True, nogil=True, inline="always")
def _prelim_scan(kind, row, deg, cur, sid, w_cur, pool_idx, pool_d, stamp, idx, side, rule, weight, cum):
    """Iteration 1's scan of node ``cur``'s row (:func:`_scan_classic`), by the resolved ``kind``."""
    wc, h_dst, relax = side.col, side.h_dst, rule.relax
    if kind == PRELIM_KEPT:  # a dense set: the row's weights computed once a run
        if not side.pre_row[cur]:
            beta, beta_i = rule.prelim_beta, rule.prelim_beta_i
            _prelim_row(row, deg, pool_idx, pool_d, h_dst, beta, beta_i, side.pre_w)
            side.pre_row[cur] = True
        return _scan_classic(
            row, deg, sid, w_cur, pool_idx, pool_d, stamp, idx, wc, relax, h_dst, 1.0, 1, weight, cum,
            side.pre_w, True,
        )  # fmt: skip
    if kind == PRELIM_7:
        return _scan_classic(
            row, deg, sid, w_cur, pool_idx, pool_d, stamp, idx, wc, relax, h_dst, 7.0, 7, weight, cum,
            h_dst, False,
        )  # fmt: skip
    return _scan_classic(
        row, deg, sid, w_cur, pool_idx, pool_d, stamp, idx, wc, relax, h_dst,
        rule.prelim_beta, rule.prelim_beta_i, weight, cum, h_dst, False,
    )  # fmt: skip


@njit(cache=True, nogil=True, inline="always")
def _bc_scan(kind, row, deg, sid, w_cur, pool_idx, pool_d, st, idx, side, rule, weight, cum):
    """A later iteration's scan of a row (:func:`_scan_bc`), by the resolved ``kind``: the constants of
    its case, or the rule's values."""
    if kind == BC_A3_EST_SE:
        return _scan_bc(row, deg, sid, w_cur, pool_idx, pool_d, st, idx, 0, True, True, 3.0, 3, weight, cum)
    if kind == BC_A3_EST_ES:
        return _scan_bc(row, deg, sid, w_cur, pool_idx, pool_d, st, idx, 1, True, True, 3.0, 3, weight, cum)
    if kind == BC_A6_EST_SE:
        return _scan_bc(row, deg, sid, w_cur, pool_idx, pool_d, st, idx, 0, True, True, 6.0, 6, weight, cum)
    if kind == BC_A6_EST_ES:
        return _scan_bc(row, deg, sid, w_cur, pool_idx, pool_d, st, idx, 1, True, True, 6.0, 6, weight, cum)
    if kind == BC_A3_IDX_SE:
        return _scan_bc(row, deg, sid, w_cur, pool_idx, pool_d, st, idx, 0, True, False, 3.0, 3, weight, cum)
    if kind == BC_A3_IDX_ES:
        return _scan_bc(row, deg, sid, w_cur, pool_idx, pool_d, st, idx, 1, True, False, 3.0, 3, weight, cum)
    return _scan_bc(
        row, deg, sid, w_cur, pool_idx, pool_d, st, idx, side.col, rule.relax, rule.boost_estimate,
        rule.alpha, rule.alpha_i, weight, cum,
    )  # fmt: skip
