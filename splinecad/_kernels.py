"""Compiled evaluation kernels (numba), private.

One evaluation form for every degree, accurate to rounding of the data's own
scale (see ``benchmarks/bench_accuracy.py``) and safe over the whole float
range:

* **Per span, once per curve** (:func:`prepare_spans`): the span's ``p + 1``
  active control points (for a rational curve homogeneous, ``((P - P_o) w, w)``
  about the span's first control point ``P_o``) and their divided differences
  of every order ``k <= K``,
  ``Q^(k)_r = (Q^(k-1)_{r+1} - Q^(k-1)_r) / (t_{s+r+1} - t_{s-p+r+k})``
  (the derivative control points of The NURBS Book eq. 3.8 without the
  integer factors ``p (p - 1) ... (p - k + 1)``, which are applied last, as
  OCCT's ``BSplCLib::Bohm`` does: one rounding fewer per order), stored in
  *exactly scaled units*: each coordinate divided by a power of two
  ``2^a`` (per span and coordinate: its largest entry in [0.5, 1)), the weights
  by a power of two (the span's largest in [0.5, 1)) and the parameter by
  ``tau = 2^e >= h`` (the span's width rounded up to a power of two, so every
  knot difference above is at least tau / 2 and the differences stay within
  4^k of the points).  The k-th derivative is then
  ``p!/(p-k)! sum_r N_{r,p-k}(u) Q^(k)_r`` times ``2^(a - k e)``, a power of two applied
  last: no intermediate step overflows or underflows for coordinates, weights
  and knot gaps anywhere in the float range (knots beyond 2^1000 in magnitude
  are scaled by a power of two too).
* **Per parameter** (``_eval_chunk``): the span (searched with a hint: sorted
  parameters cost O(1) each, unsorted ones O(log n)), the basis-function
  triangle (A2.2, every degree at once) at ``u`` itself (``u - t_j`` and
  ``t_j - u`` taken directly, never through a rounded local ``s``), one
  non-negative combination per order, and for a rational curve the quotient
  rule (A4.2) in the scaled units.  Orders above the degree of a polynomial
  curve are exact zeros; every order costs O(p dim).

Points only (no derivatives) take two faster forms: polynomial curves up to
:data:`TAYLOR_MAX_DEGREE` the centred power form below, rational curves the
span's Bernstein form of the homogeneous curve (:mod:`splinecad._bernstein`:
non-negative combinations only, so no cancellation whatever the weights).

The per-span power basis (Horner in ``s = (u - u_i) / h``) that this replaced
was faster for low degrees but lost far more than rounding: ``P / h^k``
underflowed, ``s`` rounded next to short spans, and rational spans with very
different weights cancelled; ``benchmarks/_power_basis.py`` keeps it for the
side-by-side measurements.

Kernels compile lazily on first use and are cached on disk; they release the
GIL, and large calls run in contiguous chunks on a small thread pool.
"""

from __future__ import annotations

import math
import os
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Any, NamedTuple

import numba as nb
import numpy as np

#: Knot vectors reaching beyond this magnitude are evaluated with knots and
#: parameters scaled by an exact power of two (knot differences could overflow).
KNOT_SCALE_LIMIT = 2.0 ** 1000

#: Rational points whose weight sum falls below this (in the span's scaled
#: units: the active weights are far below the span's largest) are evaluated
#: again with the weights scaled for that point.
TINY_WEIGHT = 2.0 ** -900
NO_OVERRIDE = -(1 << 40)

#: Points of polynomial curves up to this degree use the centred power form
#: (Horner): as accurate as the basis-function form there and faster.
TAYLOR_MAX_DEGREE = 5


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _span_search(bp, u, hint, left):
    """Index i in [0, len(bp) - 2] of the interval of strictly increasing ``bp``
    holding u: bp[i] <= u < bp[i+1] (left=False) or bp[i] < u <= bp[i+1]
    (left=True); ends are clipped to the first/last interval."""
    last = bp.shape[0] - 2
    if left:
        if bp[hint] < u <= bp[hint + 1]:
            return hint
        if u <= bp[1]:
            return 0
        if u > bp[last]:
            return last
        lo, hi = 1, last
        # find smallest i with u <= bp[i+1]
        while lo < hi:
            mid = (lo + hi) >> 1
            if u <= bp[mid + 1]:
                hi = mid
            else:
                lo = mid + 1
        return lo
    if bp[hint] <= u < bp[hint + 1]:
        return hint
    if u < bp[1]:
        return 0
    if u >= bp[last]:
        return last
    lo, hi = 1, last - 1
    # find largest i with bp[i] <= u
    while lo < hi:
        mid = (lo + hi + 1) >> 1
        if bp[mid] <= u:
            lo = mid
        else:
            hi = mid - 1
    return lo


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _basis_triangle(knots, p, span, u, ndu, left, right):
    """The A2.2 triangle: ndu[r, j] = N_{span-j+r, j}(u) for every degree j <= p."""
    ndu[0, 0] = 1.0
    for j in range(1, p + 1):
        left[j] = u - knots[span + 1 - j]
        right[j] = knots[span + j] - u
        saved = 0.0
        for r in range(j):
            temp = ndu[r, j - 1] / (right[r + 1] + left[j - r])
            ndu[r, j] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        ndu[j, j] = saved


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _basis0(knots, p, span, u, left, right, nvals):
    """A2.2 for one parameter into nvals[0..p]."""
    nvals[0] = 1.0
    for j in range(1, p + 1):
        left[j] = u - knots[span + 1 - j]
        right[j] = knots[span + j] - u
        saved = 0.0
        for r in range(j):
            temp = nvals[r] / (right[r + 1] + left[j - r])
            nvals[r] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        nvals[j] = saved


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _reciprocals(knots, bpidx, p, inv):
    """inv[i, m] = 1 / (t_{s+r+1} - t_{s+1-j+r}), m enumerating (j = 1..p, r < j): the
    denominators of the A2.2 triangle of span i, so that evaluation multiplies."""
    for i in range(bpidx.shape[0]):
        s = bpidx[i]
        m = 0
        for j in range(1, p + 1):
            for r in range(j):
                inv[i, m] = 1.0 / (knots[s + r + 1] - knots[s + 1 - j + r])
                m += 1


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _triangle_inv(knots, p, span, u, inv, i, ndu, left, right):
    """:func:`_basis_triangle` with the span's precomputed reciprocals."""
    ndu[0, 0] = 1.0
    m = 0
    for j in range(1, p + 1):
        left[j] = u - knots[span + 1 - j]
        right[j] = knots[span + j] - u
        saved = 0.0
        for r in range(j):
            temp = ndu[r, j - 1] * inv[i, m]
            m += 1
            ndu[r, j] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        ndu[j, j] = saved


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _basis0_inv(knots, p, span, u, inv, i, left, right, nvals):
    """:func:`_basis0` with the span's precomputed reciprocals."""
    nvals[0] = 1.0
    m = 0
    for j in range(1, p + 1):
        left[j] = u - knots[span + 1 - j]
        right[j] = knots[span + j] - u
        saved = 0.0
        for r in range(j):
            temp = nvals[r] * inv[i, m]
            m += 1
            nvals[r] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        nvals[j] = saved


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _prepare_one(knots, s, ctrl, wts, p, K, kexp, loc, i, aexp, texp, origin, wexp):
    """Span ``s`` into loc[i] / aexp[i] / texp[i] / origin[i] (see :func:`_prepare_spans`).

    ``wexp`` overrides the weights' power-of-two divisor (default: the span's
    largest weight's exponent); scaled weights are capped at 2^1000 so an
    override never overflows (it is used where the active weights are so far
    below the span's largest that they would underflow).
    """
    dim = ctrl.shape[1]
    rational = wts.shape[0] > 0
    D = loc.shape[3]
    o = s - p
    e = math.frexp(knots[s + 1] - knots[s])[1]  # h = m 2^e, m in [0.5, 1)
    texp[i] = e + kexp
    if rational:
        b = wexp
        if b == NO_OVERRIDE:
            wmax = 0.0
            for r in range(p + 1):
                wmax = max(wmax, wts[o + r])
            b = math.frexp(wmax)[1]
        for r in range(p + 1):
            m, ew = math.frexp(wts[o + r])
            loc[i, 0, r, dim] = math.ldexp(m, min(ew - b, 1000))
        for c in range(dim):
            po = ctrl[o, c]
            origin[i, c] = po
            shift = 0
            dmax = 0.0
            for r in range(p + 1):
                dmax = max(dmax, abs(ctrl[o + r, c] - po))
            if not dmax < np.inf:  # the difference overflows: take halves
                shift = 1
                dmax = 0.0
                for r in range(p + 1):
                    dmax = max(dmax, abs(0.5 * ctrl[o + r, c] - 0.5 * po))
            a = math.frexp(dmax)[1] + shift
            aexp[i, c] = a
            for r in range(p + 1):
                if shift:
                    d = math.ldexp(0.5 * ctrl[o + r, c] - 0.5 * po, 1 - a)
                else:
                    d = math.ldexp(ctrl[o + r, c] - po, -a)
                loc[i, 0, r, c] = d * loc[i, 0, r, dim]
    else:
        for c in range(dim):
            origin[i, c] = 0.0
            pmax = 0.0
            for r in range(p + 1):
                pmax = max(pmax, abs(ctrl[o + r, c]))
            a = math.frexp(pmax)[1]
            aexp[i, c] = a
            for r in range(p + 1):
                loc[i, 0, r, c] = math.ldexp(ctrl[o + r, c], -a)
    for k in range(1, K + 1):
        for r in range(p - k + 1):
            # 1 / (knot difference) in tau units (<= 2), as a factor: OCCT's rounding
            inv = 1.0 / math.ldexp(knots[s + r + 1] - knots[s - p + r + k], -e)
            for c in range(D):
                loc[i, k, r, c] = (loc[i, k - 1, r + 1, c] - loc[i, k - 1, r, c]) * inv


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _prepare_spans(knots, bpidx, ctrl, wts, p, K, kexp, loc, aexp, texp, origin):
    """Fill the scaled divided differences of every span (see the module doc).

    loc[i, k, r, c]: order k, r = 0..p-k, c < dim coordinates (homogeneous
    ones for a rational curve) and c = dim the weight; aexp[i, c] the
    coordinate exponents; texp[i] = e + kexp with tau = 2^e in scaled knot units.
    """
    for i in range(bpidx.shape[0]):
        _prepare_one(knots, bpidx[i], ctrl, wts, p, K, kexp, loc, i, aexp, texp, origin,
                     NO_OVERRIDE)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _prepare_poly(knots, bpidx, ctrl, p, K, kexp, loc, aexp, texp):
    """:func:`_prepare_spans` for a polynomial curve (origin zero), compiled on its
    own: the first evaluation of a polynomial curve compiles no rational code."""
    dim = ctrl.shape[1]
    for i in range(bpidx.shape[0]):
        s = bpidx[i]
        o = s - p
        e = math.frexp(knots[s + 1] - knots[s])[1]
        texp[i] = e + kexp
        for c in range(dim):
            pmax = 0.0
            for r in range(p + 1):
                pmax = max(pmax, abs(ctrl[o + r, c]))
            a = math.frexp(pmax)[1]
            aexp[i, c] = a
            for r in range(p + 1):
                loc[i, 0, r, c] = math.ldexp(ctrl[o + r, c], -a)
        for k in range(1, K + 1):
            for r in range(p - k + 1):
                inv = 1.0 / math.ldexp(knots[s + r + 1] - knots[s - p + r + k], -e)
                for c in range(dim):
                    loc[i, k, r, c] = (loc[i, k - 1, r + 1, c] - loc[i, k - 1, r, c]) * inv


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _active_weight_exponent(wts, o, p, nvals):
    """Exponent of the largest N_r w_r among the basis functions active at the point."""
    best = -(1 << 30)
    for r in range(p + 1):
        if nvals[r] > 0.0:
            best = max(best, math.frexp(nvals[r])[1] + math.frexp(wts[o + r])[1])
    return best


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _put_ldexp(out, j, k, c, v, e):
    """out[j, k, c] = v 2^e for exponents beyond a double's (kept out of line:
    the hot loops stay a multiplication by a tabulated power of two)."""
    out[j, k, c] = math.ldexp(v, e)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _add_origin(out, j, c, v, po, a):
    """out[j, 0, c] (= v 2^a) += po; where that overflows although the point need
    not (the point and the origin on opposite sides near the largest float), the
    sum is formed in the scaled units instead (the same rounding)."""
    r = out[j, 0, c] + po
    if not abs(r) < np.inf:
        r = math.ldexp(v + math.ldexp(po, -a), a)
    out[j, 0, c] = r


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _combine(ndu, L, li, kd, p, falling, hd):
    """hd[k, c] = p!/(p-k)! sum_r N_{r,p-k} L[li, k, r, c] for k <= kd."""
    for k in range(kd + 1):
        q = p - k
        for c in range(L.shape[3]):
            acc = 0.0
            for r in range(q + 1):
                acc += ndu[r, q] * L[li, k, r, c]
            hd[k, c] = acc * falling[k]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _prepare_centred(knots, s, ctrl, wts, p, K, loc, aexp, nvals):
    """Span ``s`` into loc[0] / aexp about the curve point C(u) itself (nvals = N_r(u)).

    The quotient rule ``C' = (A' - w' C) / w`` cancels ``A'`` against ``w' C``:
    where one active weight dominates (1.5e105 next to 3.4e-186) both are
    ``w_max |P|``-sized while ``C'`` is the small weights' share, so the rounding of C
    alone (eps |C| w') swamps it (a D1 of -6.4e14 came out as -3.9e291 on knots
    1e-307 apart, and as inf one order up).  About C the homogeneous points are
    ``w_r (P_r - C)`` with ``P_r - C = sum_q N_q w_q (P_r - P_q) / w``: differences
    of the data, each rounded relative to itself, so the small weights' terms keep
    their bits; the derivatives of the centred homogeneous curve are then
    ``A^(k) - w^(k) C`` without cancellation.  The weights are scaled so that the
    largest active ``N_r w_r`` is in [0.5, 1).  Cost O(p^2 dim): only used where the
    plain form lost more than ``CANCELLED`` bits.
    """
    dim = ctrl.shape[1]
    D = loc.shape[3]
    o = s - p
    e = math.frexp(knots[s + 1] - knots[s])[1]
    b = _headroom_exponent(wts, o, p, nvals, K)
    wsum = 0.0
    for r in range(p + 1):
        m, ew = math.frexp(wts[o + r])
        loc[0, 0, r, dim] = math.ldexp(m, min(ew - b, 1000))
        wsum += nvals[r] * loc[0, 0, r, dim]
    lam = np.empty(p + 1)
    dr = np.empty(p + 1)
    for r in range(p + 1):
        lam[r] = nvals[r] * loc[0, 0, r, dim] / wsum  # convex: sums to 1
    for c in range(dim):
        top = 0.0
        for r in range(p + 1):
            top = max(top, abs(ctrl[o + r, c]))
        shift = 2 if top > 2.0 ** 1021 else 0  # quarters: no difference overflows
        sc = 0.25 if shift else 1.0
        dmax = 0.0
        for r in range(p + 1):
            acc = 0.0
            for q in range(p + 1):
                acc += lam[q] * (sc * ctrl[o + r, c] - sc * ctrl[o + q, c])
            dr[r] = acc
            dmax = max(dmax, abs(acc))
        a = (math.frexp(dmax)[1] if dmax > 0.0 else 0) + shift
        aexp[0, c] = a
        for r in range(p + 1):
            loc[0, 0, r, c] = math.ldexp(dr[r], shift - a) * loc[0, 0, r, dim]
    for k in range(1, K + 1):
        for r in range(p - k + 1):
            inv = 1.0 / math.ldexp(knots[s + r + 1] - knots[s - p + r + k], -e)
            for c in range(D):
                loc[0, k, r, c] = (loc[0, k - 1, r + 1, c] - loc[0, k - 1, r, c]) * inv


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _headroom_exponent(wts, o, p, nvals, kd):
    """The weights' divisor for derivatives where the active weights are small: the
    largest active ``N_r w_r`` near 1, unless that puts the span's largest weight so
    high that its derivatives of order <= kd (at most p!/(p-kd)! 4^kd times it)
    would overflow; but never so far that the active weight sum drops below about
    2^-900."""
    room = 1010.0
    for k in range(1, kd + 1):
        room -= 2.0 + math.log2(p - k + 1)
    act = _active_weight_exponent(wts, o, p, nvals)
    b = act
    for r in range(p + 1):
        b = max(b, math.frexp(wts[o + r])[1] - int(room))
    return min(b, act + 900)


#: Bits the plain quotient rule may lose to cancellation (|numerator| below
#: 2^-CANCELLED of its leading term) before the derivatives of that point are
#: computed again about the curve point (:func:`_prepare_centred`).
CANCELLED = 30


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _quotient(hd, binom, nd, kd, p, dim, sc, sexp):
    """A4.2 in the scaled units into sc (sexp = 0), or carried order by order with
    powers of two (:func:`_quotient_scaled`) where an intermediate order leaves the
    range; True in the latter case."""
    w0 = hd[0, dim]
    for k in range(nd + 1):
        sexp[k] = 0
        for c in range(dim):
            v = hd[k, c] if k <= kd else 0.0
            for i in range(1, min(k, p) + 1):
                v -= binom[k, i] * hd[i, dim] * sc[k - i, c]
            sc[k, c] = v / w0
            if not abs(sc[k, c]) <= QUOTIENT_LIMIT:
                _quotient_scaled(hd, binom, nd, kd, p, dim, sc, sexp)
                return True
    return False


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _cancelled(hd, sc, sexp, kd, dim):
    """True where some order's quotient-rule numerator lost more than CANCELLED bits."""
    w0 = hd[0, dim]
    for k in range(1, kd + 1):
        for c in range(dim):
            if math.ldexp(abs(sc[k, c]) * w0, sexp[k] + CANCELLED) < abs(hd[k, c]):
                return True
    return False


#: Quotient-rule values (scaled units) beyond this magnitude make the rational
#: derivatives of that point be computed again with a power of two per order.
QUOTIENT_LIMIT = 2.0 ** 960


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _quotient_scaled(hd, binom, nd, kd, p, dim, sc, sexp):
    """A4.2 with every order carried as ``sc[k, :] 2^sexp[k]`` (sc[k] in [0.5, 1)).

    The plain recurrence ``S_k = (H_k - sum_i binom(k, i) W_i S_(k-i)) / W_0``
    overflows in its intermediate orders when the weights' derivatives are far
    larger than the weight itself (``|W_i / W_0|`` near 2^900 where active
    weights differ by that much), giving inf or NaN (inf - inf) where the
    derivative is finite or overflows only at the end.  Here each product is
    formed as mantissa times an integer power of two, the terms of one order
    are added at their largest exponent (far smaller ones vanish, as they would
    in any rounding) and the order is renormalized: no intermediate overflows,
    and the final power of two (applied by the caller) overflows only when
    the derivative does, to an infinity of the computed sign.
    """
    w0 = hd[0, dim]
    for c in range(dim):  # the point itself: a convex combination, never out of range
        sc[0, c] = hd[0, c] / w0
    sexp[0] = 0
    for k in range(1, nd + 1):
        top = -(1 << 40)
        for c in range(dim):  # the largest exponent among the order's terms
            if k <= kd and hd[k, c] != 0.0:
                top = max(top, math.frexp(hd[k, c])[1])
            for i in range(1, min(k, p) + 1):
                m = binom[k, i] * hd[i, dim] * sc[k - i, c]
                if m != 0.0:
                    top = max(top, math.frexp(m)[1] + sexp[k - i])
        if top == -(1 << 40):
            top = 0
        big = 0.0
        for c in range(dim):
            v = math.ldexp(hd[k, c], -top) if k <= kd else 0.0
            for i in range(1, min(k, p) + 1):
                m = binom[k, i] * hd[i, dim] * sc[k - i, c]
                v -= math.ldexp(m, sexp[k - i] - top)
            sc[k, c] = v / w0
            big = max(big, abs(sc[k, c]))
        e = math.frexp(big)[1] if big > 0.0 else 0
        sexp[k] = top + e
        for c in range(dim):
            sc[k, c] = math.ldexp(sc[k, c], -e)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _eval_chunk(knots, bp, bpidx, p, loc, fac, big, aexp, texp, origin, uscale, ctrl, wts,
                kexp, inv, u, nd, left_side, binom, out, start, stop):
    """Derivatives 0..nd at u[start:stop] into out[j, 0..nd, :dim]."""
    dim = out.shape[2]
    rational = loc.shape[3] > dim
    K = loc.shape[1] - 1  # highest precomputed order (>= min(nd, p))
    kd = min(nd, p)
    ndu = np.empty((p + 1, p + 1))
    lft = np.empty(p + 1)
    rgt = np.empty(p + 1)
    nvals = np.empty(p + 1)
    hd = np.zeros((kd + 1, loc.shape[3]))
    sc = np.zeros((nd + 1, dim))
    sexp = np.zeros(nd + 1, dtype=np.int64)
    falling = np.ones(kd + 1)  # p (p - 1) ... (p - k + 1), applied last as OCCT does
    for k in range(1, kd + 1):
        falling[k] = falling[k - 1] * (p - k + 1)
    # scratch for the points where a rational span's weights need their own scaling
    loc1 = np.zeros((1, kd + 1, p + 1, loc.shape[3]))
    aexp1 = np.zeros((1, dim), dtype=np.int64)
    texp1 = np.zeros(1, dtype=np.int64)
    origin1 = np.zeros((1, dim))
    hint = 0
    for j in range(start, stop):
        x = u[j]
        hint = _span_search(bp, x, hint, left_side)
        span = bpidx[hint]
        b = big[hint]
        L = loc
        li = hint
        if nd == 0:  # points: A2.2 and one pass over the span's points
            _basis0_inv(knots, p, span, x, inv, hint, lft, rgt, nvals)
            if rational:
                accw = 0.0
                for r in range(p + 1):
                    accw += nvals[r] * loc[hint, 0, r, dim]
                if not accw >= TINY_WEIGHT:  # active weights far below the span's largest
                    wexp = _active_weight_exponent(wts, span - p, p, nvals)
                    _prepare_one(knots, span, ctrl, wts, p, 0, kexp, loc1, 0, aexp1, texp1,
                                 origin1, wexp)
                    L = loc1
                    li = 0
                    accw = 0.0
                    for r in range(p + 1):
                        accw += nvals[r] * L[li, 0, r, dim]
            for c in range(dim):
                acc = 0.0
                for r in range(p + 1):
                    acc += nvals[r] * L[li, 0, r, c]
                if rational:
                    acc /= accw
                if b:
                    _put_ldexp(out, j, 0, c, acc, aexp[hint, c])
                else:
                    out[j, 0, c] = acc * fac[hint, 0, c]
                if rational:
                    _add_origin(out, j, c, acc, origin[hint, c], aexp[hint, c])
            continue
        _triangle_inv(knots, p, span, x, inv, hint, ndu, lft, rgt)
        _combine(ndu, loc, hint, kd, p, falling, hd)
        if rational and not hd[0, dim] >= TINY_WEIGHT:
            for r in range(p + 1):
                nvals[r] = ndu[r, p]
            wexp = _headroom_exponent(wts, span - p, p, nvals, kd)
            _prepare_one(knots, span, ctrl, wts, p, kd, kexp, loc1, 0, aexp1, texp1, origin1,
                         wexp)
            _combine(ndu, loc1, 0, kd, p, falling, hd)
        scaled = False
        if rational:  # A4.2 in the scaled units (the weight's orders above p vanish)
            scaled = _quotient(hd, binom, nd, kd, p, dim, sc, sexp)
        for k in range(nd + 1):
            for c in range(dim):
                if scaled:
                    _put_ldexp(out, j, k, c, sc[k, c], aexp[hint, c] - k * texp[hint] + sexp[k])
                    continue
                if rational:
                    v = sc[k, c]
                elif k <= kd:
                    v = hd[k, c]
                else:  # above the degree of a polynomial: exactly zero
                    out[j, k, c] = 0.0
                    continue
                if b or k > K:
                    _put_ldexp(out, j, k, c, v, aexp[hint, c] - k * texp[hint])
                else:
                    out[j, k, c] = v * fac[hint, k, c]
        if rational:
            for c in range(dim):
                _add_origin(out, j, c, sc[0, c], origin[hint, c], aexp[hint, c])
            if nd > 0 and _cancelled(hd, sc, sexp, kd, dim):  # again about C(u) itself
                for r in range(p + 1):
                    nvals[r] = ndu[r, p]
                _prepare_centred(knots, span, ctrl, wts, p, kd, loc1, aexp1, nvals)
                _combine(ndu, loc1, 0, kd, p, falling, hd)
                _quotient(hd, binom, nd, kd, p, dim, sc, sexp)
                for k in range(1, nd + 1):
                    for c in range(dim):
                        _put_ldexp(out, j, k, c, sc[k, c], aexp1[0, c] - k * texp[hint] + sexp[k])


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _poly_chunk(knots, bp, bpidx, p, loc, fac, big, aexp, texp, inv, u, nd, left_side, out,
                start, stop):
    """:func:`_eval_chunk` for polynomial curves only: a kernel of its own, so the
    first evaluation compiles a fraction of the code (rational curves need the
    quotient rule and the weights' rescaling)."""
    dim = out.shape[2]
    kd = min(nd, p)
    ndu = np.empty((p + 1, p + 1))
    lft = np.empty(p + 1)
    rgt = np.empty(p + 1)
    falling = np.ones(kd + 1)
    for k in range(1, kd + 1):
        falling[k] = falling[k - 1] * (p - k + 1)
    hint = 0
    for j in range(start, stop):
        x = u[j]
        hint = _span_search(bp, x, hint, left_side)
        _triangle_inv(knots, p, bpidx[hint], x, inv, hint, ndu, lft, rgt)
        b = big[hint]
        for k in range(kd + 1):
            q = p - k
            for c in range(dim):
                acc = 0.0
                for r in range(q + 1):
                    acc += ndu[r, q] * loc[hint, k, r, c]
                if b:
                    _put_ldexp(out, j, k, c, acc * falling[k], aexp[hint, c] - k * texp[hint])
                else:
                    out[j, k, c] = acc * falling[k] * fac[hint, k, c]
        for k in range(kd + 1, nd + 1):  # above the degree of a polynomial: exact zeros
            for c in range(dim):
                out[j, k, c] = 0.0


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _taylor_coefficients(knots, bpidx, ctrl, p, coef, mid, ihh):
    """Points-only form of a polynomial curve: per span the Taylor coefficients
    about the span's midpoint in ``x = (u - mid) / (h / 2)`` on [-1, 1],
    ``coef[i, k, c] = C^(k)(mid) (h / 2)^k / k!`` in the span's scaled units
    (the same powers of two ``2^a`` as :func:`_prepare_spans`).

    They are computed stably (the span's differenced control points in
    tau units, the A2.2 triangle at ``mid``): every coefficient is bounded by a
    small multiple of the span's control points (a centred power basis on
    [-1, 1]), never by ``P / h^k``, so nothing underflows or cancels.
    """
    dim = ctrl.shape[1]
    pk = np.empty((p + 1, p + 1, dim))
    ndu = np.empty((p + 1, p + 1))
    lft = np.empty(p + 1)
    rgt = np.empty(p + 1)
    for i in range(bpidx.shape[0]):
        s = bpidx[i]
        o = s - p
        h = knots[s + 1] - knots[s]
        e = math.frexp(h)[1]
        m = 0.5 * (knots[s] + knots[s + 1])
        mid[i] = m
        hh = 0.5 * h
        ihh[i] = 1.0 / hh
        for c in range(dim):
            pmax = 0.0
            for r in range(p + 1):
                pmax = max(pmax, abs(ctrl[o + r, c]))
            a = math.frexp(pmax)[1]
            for r in range(p + 1):
                pk[0, r, c] = math.ldexp(ctrl[o + r, c], -a)
        for k in range(1, p + 1):
            for r in range(p - k + 1):
                inv = 1.0 / math.ldexp(knots[s + r + 1] - knots[s - p + r + k], -e)
                for c in range(dim):
                    pk[k, r, c] = (pk[k - 1, r + 1, c] - pk[k - 1, r, c]) * inv
        _basis_triangle(knots, p, s, m, ndu, lft, rgt)
        g = math.ldexp(hh, -e)  # (h / 2) / tau in [1/4, 1/2)
        fk = 1.0
        for k in range(p + 1):
            if k > 0:
                fk *= g * (p - k + 1) / k  # binom(p, k) g^k
            q = p - k
            for c in range(dim):
                acc = 0.0
                for r in range(q + 1):
                    acc += ndu[r, q] * pk[k, r, c]
                coef[i, k, c] = acc * fk


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _taylor_chunk(bp, coef, mid, ihh, scaled, aexp, u, left_side, out, start, stop):
    """Points of a polynomial curve by Horner's scheme in the centred variable.

    ``coef`` is in true units, except on spans flagged in ``scaled`` (data
    near the ends of the float range), whose coefficients stay in the span's
    scaled units and are unscaled by ldexp.
    """
    p = coef.shape[1] - 1
    dim = coef.shape[2]
    hint = 0
    for j in range(start, stop):
        x = u[j]
        hint = _span_search(bp, x, hint, left_side)
        y = (x - mid[hint]) * ihh[hint]
        b = scaled[hint]
        for c in range(dim):
            acc = coef[hint, p, c]
            for k in range(p - 1, -1, -1):
                acc = acc * y + coef[hint, k, c]
            if b:
                _put_ldexp(out, j, 0, c, acc, aexp[hint, c])
            else:
                out[j, 0, c] = acc


class SpanData(NamedTuple):
    """Everything the evaluation kernel needs about one curve (immutable once built)."""

    knots: Any  # knots in evaluation units (scaled by uscale)
    bp: Any  # distinct domain breakpoints in evaluation units
    bpidx: Any  # knot index of each non-empty span
    degree: int
    loc: Any  # (n_spans, K + 1, p + 1, D) scaled differenced control points
    fac: Any  # (n_spans, K + 1, dim) powers of two 2^(a - k e) where representable
    big: Any  # (n_spans,) 1 where some factor is not representable (use ldexp)
    aexp: Any  # (n_spans, dim)
    texp: Any  # (n_spans,)
    origin: Any  # (n_spans, dim) local origins (zeros for a polynomial curve)
    uscale: float  # parameters are multiplied by this (a power of two, usually 1)
    taylor: Any  # (coef, mid, ihh, scaled) of the points-only form, or None
    ctrl: Any  # the curve's control points and weights (empty: none), for the
    wts: Any  # points where a rational span needs its weights scaled afresh
    kexp: int  # the knots' power-of-two scale exponent
    inv: Any  # (n_spans, p (p + 1) / 2) reciprocals of the basis triangle's denominators
    bern: Any = None  # rational points' Bernstein form (splinecad._bernstein), or None

    @property
    def order(self) -> int:
        """Highest precomputed derivative order K."""
        return int(self.loc.shape[1]) - 1


def _ro(a: np.ndarray) -> np.ndarray:
    """A read-only C-contiguous float view of ``a``: every array the kernels read
    has one numba type, so a kernel compiles (or loads from the cache) once
    whether the caller's array was writable or not."""
    v = np.ascontiguousarray(a).view()
    v.flags.writeable = False
    return v


_NO_WEIGHTS = _ro(np.empty(0))


def prepare_spans(knots, bp, bpidx, ctrl, weights, degree, order) -> SpanData:
    """The per-span data for derivative orders up to ``min(order, degree)``."""
    p = int(degree)
    K = min(int(order), p)
    dim = ctrl.shape[1]
    D = dim + (0 if weights is None else 1)
    top = float(max(abs(knots[0]), abs(knots[-1])))
    kexp = 0
    uscale = 1.0
    if top >= KNOT_SCALE_LIMIT:
        kexp = math.frexp(top)[1] - 1000
        uscale = math.ldexp(1.0, -kexp)
        knots = np.ldexp(knots, -kexp)
        bp = np.ldexp(bp, -kexp)
    n_sp = bp.shape[0] - 1
    loc = np.zeros((n_sp, K + 1, p + 1, D))
    aexp = np.zeros((n_sp, dim), dtype=np.int64)
    texp = np.zeros(n_sp, dtype=np.int64)
    origin = np.zeros((n_sp, dim))
    wts = _NO_WEIGHTS if weights is None else _ro(weights)
    knots = _ro(np.asarray(knots, dtype=np.float64))
    ctrl = _ro(ctrl)
    bpidx = _ro(bpidx)
    if weights is None:
        _prepare_poly(knots, bpidx, ctrl, p, K, kexp, loc, aexp, texp)
    else:
        _prepare_spans(knots, bpidx, ctrl, wts, p, K, kexp, loc, aexp, texp, origin)
    expo = aexp[:, None, :] - np.arange(K + 1)[None, :, None] * texp[:, None, None]
    ok = (expo >= -1074) & (expo <= 1023)
    fac = np.ldexp(1.0, np.where(ok, expo, 0))
    big = (~ok).any(axis=(1, 2)).astype(np.uint8)
    inv = np.empty((n_sp, p * (p + 1) // 2))
    _reciprocals(knots, bpidx, p, inv)
    taylor = None
    if weights is None and p <= TAYLOR_MAX_DEGREE:
        coef = np.empty((n_sp, p + 1, dim))
        mid = np.empty(n_sp)
        ihh = np.empty(n_sp)
        _taylor_coefficients(knots, bpidx, ctrl, p, coef, mid, ihh)
        # spans well inside the float range take their power of two into the
        # coefficients (exact there, and the same rounding): one multiplication
        # less per coordinate on the hot path
        mag = np.abs(coef).max(axis=1)  # (n_sp, dim), scaled units: <= a few
        e0 = aexp.astype(np.float64)
        safe = ((e0 > -800) & (e0 < 800)).all(axis=1) & (mag < 2.0 ** 60).all(axis=1)
        scaled = (~safe).astype(np.uint8)
        coef = np.where(safe[:, None, None], np.ldexp(coef, np.where(safe[:, None], aexp, 0)
                                                      [:, None, :]), coef)
        taylor = (np.ascontiguousarray(coef), mid, ihh, scaled)
    bern = None
    if weights is not None:
        from . import _bernstein

        if p <= _bernstein.BERNSTEIN_MAX_DEGREE:
            bern = _bernstein.bezier_points(knots, bpidx, p, loc, big)
    return SpanData(knots, _ro(bp), bpidx, p, loc, fac, big, aexp, texp,
                    origin, uscale, taylor, ctrl, wts, kexp, inv, bern)


PARALLEL_THRESHOLD = 20000

_POOL: ThreadPoolExecutor | None = None
_POOL_LOCK = threading.Lock()


def _forget_pool_after_fork() -> None:
    # a forked child inherits the pool object but none of its threads: work
    # submitted to it would wait forever, so the child makes a fresh pool
    global _POOL, _POOL_LOCK
    _POOL = None
    _POOL_LOCK = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_pool_after_fork)


def _threads() -> int:
    cpus = os.cpu_count() or 1
    return max(1, min(cpus, int(getattr(nb.config, "NUMBA_NUM_THREADS", cpus))))


def _pool() -> ThreadPoolExecutor:
    """A shared thread pool: the kernels release the GIL (nogil), so chunks run
    in parallel without compiling separate parallel (prange) kernels."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is None:
            _POOL = ThreadPoolExecutor(max_workers=_threads(),
                                       thread_name_prefix="splinecad-eval")
        return _POOL


_NO_BINOM = np.zeros((1, 1))


def binomials(nd: int, p: int) -> np.ndarray:
    """binom(k, i) for k <= nd, i <= min(nd, p) as floats, by the additive rule.

    O(nd p); only rational curves need them (the weight's derivatives vanish
    above the degree, so i never exceeds p).
    """
    cols = min(nd, p) + 1
    out = np.zeros((nd + 1, cols))
    out[:, 0] = 1.0
    for k in range(1, nd + 1):
        out[k, 1:] = out[k - 1, 1:] + out[k - 1, :-1]
    return out


def evaluate(data: SpanData, u: np.ndarray, nd: int, left_side: bool) -> np.ndarray:
    """Points and derivatives 0..nd into a new (m, nd + 1, dim) array.

    ``data`` from :func:`prepare_spans` with ``data.order >= min(nd, degree)``.
    Large calls are split into contiguous chunks evaluated on a thread pool.
    """
    m = u.shape[0]
    dim = data.origin.shape[1]
    out = np.empty((m, nd + 1, dim))
    if m == 0:
        return out
    rational = data.loc.shape[3] > dim
    binom = binomials(nd, data.degree) if rational and nd > 0 else _NO_BINOM
    if data.uscale != 1.0:  # knots beyond 2^1000: parameters in the knots' scaled units
        u = u * data.uscale
    u = _ro(u)

    def general(idx: np.ndarray) -> None:  # points the Bernstein form leaves to this kernel
        sub = _ro(u[idx])
        tmp = np.empty((idx.size, 1, dim))
        _eval_chunk(data.knots, data.bp, data.bpidx, data.degree, data.loc, data.fac,
                    data.big, data.aexp, data.texp, data.origin, data.uscale, data.ctrl,
                    data.wts, data.kexp, data.inv, sub, 0, left_side, binom, tmp, 0, idx.size)
        out[idx] = tmp

    def run(start: int, stop: int) -> None:
        if nd == 0 and data.bern is not None:
            from . import _bernstein

            _bernstein.rational_points(data, data.bern, u, left_side, out, start, stop, general)
            return
        if nd == 0 and data.taylor is not None:
            coef, mid, ihh, scaled = data.taylor
            _taylor_chunk(data.bp, coef, mid, ihh, scaled, data.aexp, u, left_side, out,
                          start, stop)
            return
        if not rational:
            _poly_chunk(data.knots, data.bp, data.bpidx, data.degree, data.loc, data.fac,
                        data.big, data.aexp, data.texp, data.inv, u, nd, left_side, out,
                        start, stop)
            return
        _eval_chunk(data.knots, data.bp, data.bpidx, data.degree, data.loc, data.fac,
                    data.big, data.aexp, data.texp, data.origin, data.uscale, data.ctrl,
                    data.wts, data.kexp, data.inv, u, nd, left_side, binom, out, start, stop)

    threads = _threads()
    if m < PARALLEL_THRESHOLD or threads == 1:
        run(0, m)
        return out
    bounds = np.linspace(0, m, 2 * threads + 1).astype(np.int64)
    futures = [_pool().submit(run, int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]
    for f in futures:
        f.result()
    return out
