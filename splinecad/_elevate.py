"""Degree elevation by blossoming, compiled (numba), private.

Used by :meth:`splinecad.BSplineCurve.elevate_degree` (``_curve_ops``): the
control points of the degree ``p + 1`` form of a curve on its new knot
vector, each a symmetric average of the original piece's blossom.  Rational
curves whose weights span more than the float blossom resolves are elevated
by knot insertion instead (:func:`elevate_once_convex`), whose steps are all
convex combinations.
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _elevate_once(hom, knots, p, bp, bpidx, new_knots, n_new, period, out):
    """Control points of the degree p + 1 form of a curve, by blossoming.

    The elevated curve's blossom is the symmetric average
    F(v_1..v_q) = (1/q) sum_r f(v_1..v_r-1, v_r+1..v_q), q = p + 1, and its
    control point j is F at the new knots new_knots[j+1 .. j+q].  f is the
    original piece's blossom (de Boor's algorithm with one argument per
    level) on the original span inside the new basis function's support
    that the arguments reach least beyond (in units of its width): every step
    is a convex combination or a mild extrapolation, never a division by a
    small knot difference.  For a closed curve (period > 0) spans of neighbouring
    periods count too, with the arguments shifted back.
    """
    q = p + 1
    dim = hom.shape[1]
    d = np.empty((p + 1, dim))
    sub = np.empty(p)
    args = np.empty(q)
    nspan = bp.shape[0] - 1
    for j in range(n_new):
        lo = new_knots[j]
        hi = new_knots[j + q + 1]
        best = -1
        best_score = np.inf
        best_shift = 0.0
        kmin = -1 if period > 0 else 0
        kmax = 1 if period > 0 else 0
        for k in range(kmin, kmax + 1):
            sh = k * period
            i0 = np.searchsorted(bp, lo - sh)
            for i in range(max(i0 - 1, 0), nspan):
                a0 = bp[i] + sh
                a1 = bp[i + 1] + sh
                if a0 > hi:
                    break
                if a0 >= lo and a1 <= hi:
                    # how far the arguments reach beyond the span, in span widths:
                    # the blossom's extrapolation (and error) grows with it
                    mid = 0.5 * (a0 + a1)
                    reach = 0.0
                    for r in range(q):
                        reach = max(reach, abs(new_knots[j + 1 + r] - mid))
                    score = reach / (a1 - a0)
                    if score < best_score:
                        best = i
                        best_score = score
                        best_shift = sh
        span = bpidx[best]
        for r in range(q):
            args[r] = new_knots[j + 1 + r] - best_shift
        for c in range(dim):
            out[j, c] = 0.0
        for omit in range(q):
            m = 0
            for r in range(q):
                if r != omit:
                    sub[m] = args[r]
                    m += 1
            for i in range(p + 1):
                for c in range(dim):
                    d[i, c] = hom[span - p + i, c]
            for r in range(1, p + 1):
                for i in range(p, r - 1, -1):
                    ii = span - p + i
                    alpha = (sub[r - 1] - knots[ii]) / (knots[ii + p + 1 - r] - knots[ii])
                    for c in range(dim):
                        d[i, c] = (1.0 - alpha) * d[i - 1, c] + alpha * d[i, c]
            for c in range(dim):
                out[j, c] += d[p, c]
        for c in range(dim):
            out[j, c] /= q


def elevate_once(hom, knots, degree, bp, bpidx, new_knots, n_new, period=0.0, rational=False,
                 open_form=None):
    """Homogeneous control points on ``new_knots`` of degree ``degree + 1``.

    For a rational curve (``rational``: weights in the last column) whose float
    result lost its small weights to the blossom's rounding (see
    :func:`lost_weights`), the elevation is redone by knot insertion only
    (:func:`elevate_once_convex`: every step a convex combination).  For a
    closed curve ``open_form`` is ``(hom, knots)`` of the curve as an open
    B-spline whose knots cover ``new_knots`` with ``degree`` knots to spare on
    each side; an open curve's ``hom`` and ``knots`` are used as they are.
    """
    out = np.empty((n_new, hom.shape[1]))
    new_knots = np.ascontiguousarray(new_knots)
    _elevate_once(hom, knots, degree, bp, bpidx, new_knots, n_new, float(period), out)
    if rational and lost_weights(out, hom):
        h, k = open_form if open_form is not None else (hom, knots)
        out = elevate_once_convex(h, k, degree, new_knots, n_new)
    return out


def elevate_once_convex(hom, knots, degree, new_knots, n_new):
    """:func:`elevate_once` by knot insertion: non-negative combinations, computed as such.

    The elevated control point ``j`` is (1/q) sum_r f(W without W_r) for the
    window W = new_knots[j+1 .. j+q] (q = degree + 1) and the original blossom
    f.  Each new knot vector is the old one with every multiplicity one
    higher, so each such set of ``degree`` arguments is a run of consecutive
    knots of the old knot vector with at most one copy of each of its values
    inserted: f there is a control point of that refined curve, which Boehm's
    insertion computes with weights alpha, 1 - alpha in [0, 1], each from its
    own numerator.  So every step is a convex combination and the new weights
    are sums of positive terms, accurate to a few ulps relative to themselves
    however widely the weights range (1e-206 next to 1e288), where the
    blossom's extrapolating de Boor steps leave the small ones as rounding
    noise of the large ones.  The same amount of work as :func:`_elevate_once`.
    """
    out = np.empty((n_new, hom.shape[1]))
    _elevate_convex(np.ascontiguousarray(hom, dtype=float), np.ascontiguousarray(knots,
                    dtype=float), int(degree), np.ascontiguousarray(new_knots, dtype=float),
                    int(n_new), out)
    return out


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _elevate_convex(hom, knots, p, new_knots, n_new, out):
    """The loop of :func:`elevate_once_convex` (results in ``out``)."""
    q = p + 1
    dim = hom.shape[1]
    tl = np.empty(knots.shape[0] + p)
    cl = np.empty((knots.shape[0] + p, dim))
    sub = np.empty(p)
    row = np.zeros(dim)
    for j in range(n_new):
        for c in range(dim):
            out[j, c] = 0.0
        for omit in range(q):
            # omitting a copy of the value omitted before gives the same arguments
            if omit == 0 or new_knots[j + 1 + omit] != new_knots[j + omit]:
                m = 0
                for r in range(q):
                    if r != omit:
                        sub[m] = new_knots[j + 1 + r]
                        m += 1
                left = new_knots[j] != sub[0]
                _blossom_by_insertion(hom, knots, p, sub, left, tl, cl, row)
            for c in range(dim):
                out[j, c] += row[c]
        for c in range(dim):
            out[j, c] /= q


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _blossom_by_insertion(hom, knots, p, sub, left, tl, cl, row):
    """The blossom at the sorted arguments ``sub`` (into ``row``), by knot insertion.

    ``sub`` must be consecutive knots of ``knots`` refined by inserting some of
    its values (see :func:`elevate_once_convex`); the work is done on a local
    copy of the knots and control points around them (``tl``, ``cl``).
    """
    nk = knots.shape[0]
    dim = hom.shape[1]
    a = np.searchsorted(knots, sub[0], side="left") - 1
    b = np.searchsorted(knots, sub[p - 1], side="right")
    k0 = max(a - p, 0)
    k1 = min(b + p, nk - 1)
    n_t = k1 - k0 + 1
    for i in range(n_t):
        tl[i] = knots[k0 + i]
    n_c = n_t - p - 1
    for i in range(n_c):
        for c in range(dim):
            cl[i, c] = hom[k0 + i, c]
    r = 0
    while r < p:
        x = sub[r]
        s = r
        while s < p and sub[s] == x:
            s += 1
        have = (np.searchsorted(tl[:n_t], x, side="right")
                - np.searchsorted(tl[:n_t], x, side="left"))
        for _ in range(s - r - have):
            # Boehm: one copy of x into span k (tl[k] <= x < tl[k + 1])
            k = np.searchsorted(tl[:n_t], x, side="right") - 1
            for i in range(n_c - 1, k - 1, -1):
                for c in range(dim):
                    cl[i + 1, c] = cl[i, c]
            for i in range(k, k - p, -1):
                den = tl[i + p] - tl[i]
                alpha = (x - tl[i]) / den
                beta = (tl[i + p] - x) / den
                for c in range(dim):
                    cl[i, c] = alpha * cl[i, c] + beta * cl[i - 1, c]
            for i in range(n_t - 1, k, -1):
                tl[i + 1] = tl[i]
            tl[k + 1] = x
            n_t += 1
            n_c += 1
        r = s
    # the control point k whose inner knots tl[k+1 .. k+p] are sub: its first argument
    # is the first of the last m0 copies of sub[0].  When all are equal (m0 = p) next to
    # p + 1 copies (a clamped end, or a break), two control points have them: the left
    # piece's last (the first p copies) when the new control point's window started at
    # or before the first copy (``left``), else the right piece's first
    m0 = 1
    while m0 < p and sub[m0] == sub[0]:
        m0 += 1
    if m0 < p or not left:
        k = np.searchsorted(tl[:n_t], sub[0], side="right") - m0 - 1
    else:
        k = max(np.searchsorted(tl[:n_t], sub[0], side="left") - 1, 0)
    for c in range(dim):
        row[c] = cl[k, c]


def lost_weights(out, hom):
    """True when a rational elevation ``out`` (weights last) lost the small weights' bits:
    a weight not finite and positive, or below WEIGHT_RATIO of the largest."""
    w = out[:, -1]
    if not (np.isfinite(out).all() and (w > 0).all()):
        return True
    top = float(np.abs(hom[:, -1]).max())
    return bool((w < WEIGHT_RATIO * top).any())


#: A new weight below this fraction of the largest weight has lost that many
#: bits to the float blossom's extrapolation: the elevation is redone by knot
#: insertion (:func:`elevate_once_convex`).
WEIGHT_RATIO = 2.0 ** -10
