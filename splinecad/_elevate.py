"""Degree elevation by blossoming, compiled (numba), private.

Used by :meth:`splinecad.BSplineCurve.elevate_degree` (``_curve_ops``): the
control points of the degree ``p + 1`` form of a curve on its new knot
vector, each a symmetric average of the original piece's blossom.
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


def elevate_once(hom, knots, degree, bp, bpidx, new_knots, n_new, period=0.0, rational=False):
    """Homogeneous control points on ``new_knots`` of degree ``degree + 1``.

    For a rational curve (``rational``: weights in the last column) whose float
    result lost its small weights to rounding, the elevation is redone exactly
    (:func:`elevate_once_exact`) when it is small enough.
    """
    out = np.empty((n_new, hom.shape[1]))
    new_knots = np.ascontiguousarray(new_knots)
    _elevate_once(hom, knots, degree, bp, bpidx, new_knots, n_new, float(period), out)
    if rational and needs_exact(out, hom, degree, n_new):
        out = elevate_once_exact(hom, knots, degree, bp, bpidx, new_knots, n_new, period)
    return out


#: The exact elevation (below) is used for at most this many blossom steps
#: (n_new q (p + 1)^2 dim / 2): a fraction of a second of Fraction arithmetic.
EXACT_WORK_LIMIT = 200_000

#: A new weight below this fraction of the largest weight has lost that many
#: bits to the float blossom's extrapolation: the elevation is redone exactly.
EXACT_WEIGHT_RATIO = 2.0 ** -10


def _span_choice(knots, p, bp, bpidx, new_knots, n_new, period):
    """The (span, shift) :func:`_elevate_once` uses for each new control point."""
    q = p + 1
    nspan = bp.shape[0] - 1
    out = []
    for j in range(n_new):
        lo, hi = new_knots[j], new_knots[j + q + 1]
        best, best_score, best_shift = -1, np.inf, 0.0
        ks = (-1, 0, 1) if period > 0 else (0,)
        for k in ks:
            sh = k * period
            i0 = int(np.searchsorted(bp, lo - sh))
            for i in range(max(i0 - 1, 0), nspan):
                a0, a1 = bp[i] + sh, bp[i + 1] + sh
                if a0 > hi:
                    break
                if a0 >= lo and a1 <= hi:
                    mid = 0.5 * (a0 + a1)
                    reach = max(abs(new_knots[j + 1 + r] - mid) for r in range(q))
                    score = reach / (a1 - a0)
                    if score < best_score:
                        best, best_score, best_shift = i, score, sh
        out.append((int(bpidx[best]), best_shift))
    return out


def elevate_once_exact(hom, knots, degree, bp, bpidx, new_knots, n_new, period=0.0):
    """:func:`elevate_once` in exact rational arithmetic, rounded once at the end.

    The elevated control points are non-negative combinations of the original
    ones, but the blossom that computes them extrapolates: with weights from
    1e-13 to 1e260 under one new basis function the float result's small
    weights are rounding noise of the large ones (negative, or 0.015% off the
    curve).  Exactly (Fractions, every float converted without rounding) the
    same steps give the true values; entries beyond the float range become inf.
    """
    from fractions import Fraction

    p = int(degree)
    q = p + 1
    dim = hom.shape[1]
    kn = [Fraction(float(x)) for x in knots]
    choice = _span_choice(knots, p, bp, bpidx, new_knots, n_new, float(period))
    out = np.empty((n_new, dim))
    H = [[Fraction(float(v)) for v in row] for row in hom]
    for j, (span, shift) in enumerate(choice):
        sh = Fraction(float(shift))
        args = [Fraction(float(new_knots[j + 1 + r])) - sh for r in range(q)]
        acc = [Fraction(0)] * dim
        for omit in range(q):
            sub = [a for r, a in enumerate(args) if r != omit]
            d = [list(H[span - p + i]) for i in range(p + 1)]
            for r in range(1, p + 1):
                for i in range(p, r - 1, -1):
                    ii = span - p + i
                    alpha = (sub[r - 1] - kn[ii]) / (kn[ii + p + 1 - r] - kn[ii])
                    d[i] = [(1 - alpha) * x + alpha * y for x, y in zip(d[i - 1], d[i])]
            acc = [x + y for x, y in zip(acc, d[p])]
        for c in range(dim):
            v = acc[c] / q
            try:
                out[j, c] = float(v)
            except OverflowError:
                out[j, c] = np.inf if v > 0 else -np.inf
    return out


def needs_exact(out, hom, degree, n_new):
    """True when a rational elevation ``out`` (weights last) lost the small weights'
    bits and is small enough to redo exactly (see EXACT_WEIGHT_RATIO)."""
    q = degree + 1
    if n_new * q * q * q * hom.shape[1] // 2 > EXACT_WORK_LIMIT:
        return False
    w = out[:, -1]
    if not (np.isfinite(out).all() and (w > 0).all()):
        return True
    top = float(np.abs(hom[:, -1]).max())
    return bool((w < EXACT_WEIGHT_RATIO * top).any())
