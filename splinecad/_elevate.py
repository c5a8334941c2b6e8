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


def elevate_once(hom, knots, degree, bp, bpidx, new_knots, n_new, period=0.0):
    """Homogeneous control points on ``new_knots`` of degree ``degree + 1``."""
    out = np.empty((n_new, hom.shape[1]))
    _elevate_once(hom, knots, degree, bp, bpidx, np.ascontiguousarray(new_knots), n_new,
                  float(period), out)
    return out
