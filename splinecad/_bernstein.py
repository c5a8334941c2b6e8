"""Points of rational curves in the Bernstein form of each span (private, numba).

The general kernel (:mod:`splinecad._kernels`) evaluates a rational point by
the A2.2 basis triangle with the span's tabulated reciprocals and the
homogeneous control points; for points only (no derivatives) this form does
the same job with about a third of the work:

* **Per span, once per curve** (:func:`bezier_points`): the span's Bezier
  control points of the homogeneous curve ``((P - P_o) w, w)`` (the general
  kernel's scaled units: exact powers of two per coordinate and for the
  weights), as blossom values ``f(t_s^(p-k), t_{s+1}^k)`` by de Boor's
  algorithm.  Every argument lies in the span, so every step is a convex
  combination: a Bezier coordinate is off by a few roundings of the
  combination of the span's control points that forms it, and a Bezier weight
  is positive and relatively accurate whatever the ratio of the weights.
* **Per parameter** (:func:`rational_points`): ``s = (u - t_s) / h`` and
  ``1 - s = (t_{s+1} - u) / h`` each formed from ``u`` (so both are
  relatively accurate, also next to either end), the Bernstein polynomials by
  the de Casteljau triangle of products (non-negative on the span), and one
  non-negative combination for the weight and each coordinate: no
  cancellation however far apart the weights are, and at the span's ends the
  basis is exactly (1, 0, ..., 0) or (0, ..., 0, 1), so the limit at a knot of
  full multiplicity is the control point itself.

Points this form does not cover -- spans flagged ``slow`` (factors beyond a
double's exponent range, spans narrower than 2^-1000), weights so far below
the span's largest that their sum falls under
:data:`splinecad._kernels.TINY_WEIGHT`, sums that overflow next to the largest
float -- are marked and evaluated again by the general kernel.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ._kernels import TINY_WEIGHT, _span_search

#: Rational curves up to this degree evaluate points in the Bernstein form (the
#: per-span set-up is O(p^3); above it the general kernel's A2.2 form is used).
BERNSTEIN_MAX_DEGREE = 9

#: Spans narrower than this (in evaluation units) are left to the general kernel
#: (1 / h would leave the exponent range).
NARROW_SPAN = 2.0 ** -1000


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _bezier_points(knots, bpidx, p, loc, big, bez, ih, slow):
    """bez[i, k, :] = the span's homogeneous Bezier point k (scaled units),
    ih[i] = 1 / h, slow[i] = 1 where :func:`_rational_chunk` must not be used."""
    D = loc.shape[3]
    d = np.empty((p + 1, D))
    for i in range(bpidx.shape[0]):
        s = bpidx[i]
        o = s - p
        a = knots[s]
        b = knots[s + 1]
        h = b - a
        slow[i] = big[i]
        if not h >= NARROW_SPAN:
            slow[i] = 1
            ih[i] = 0.0
        else:
            ih[i] = 1.0 / h
        for k in range(p + 1):
            for r in range(p + 1):
                for c in range(D):
                    d[r, c] = loc[i, 0, r, c]
            for lev in range(1, p + 1):
                x = b if lev <= k else a
                for r in range(p, lev - 1, -1):
                    t0 = knots[o + r]
                    t1 = knots[o + r + p + 1 - lev]
                    den = t1 - t0
                    al = (x - t0) / den
                    be = (t1 - x) / den
                    for c in range(D):
                        d[r, c] = be * d[r - 1, c] + al * d[r, c]
            for c in range(D):
                bez[i, k, c] = d[p, c]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _rational_chunk(bp, knots, bpidx, bez, ih, slow, fac, origin, u, left_side, out, redo,
                    start, stop):
    """Points at u[start:stop] into out[j, 0, :]; returns how many were marked in
    ``redo`` for the general kernel."""
    p = bez.shape[1] - 1
    dim = out.shape[2]
    B = np.empty(p + 1)
    hint = 0
    marked = 0
    for j in range(start, stop):
        x = u[j]
        hint = _span_search(bp, x, hint, left_side)
        if slow[hint]:
            redo[j] = 1
            marked += 1
            continue
        sp = bpidx[hint]
        s = (x - knots[sp]) * ih[hint]
        t = (knots[sp + 1] - x) * ih[hint]
        B[0] = 1.0
        for q in range(1, p + 1):
            saved = 0.0
            for r in range(q):
                v = B[r]
                B[r] = saved + t * v
                saved = s * v
            B[q] = saved
        accw = 0.0
        for r in range(p + 1):
            accw += B[r] * bez[hint, r, dim]
        if not accw >= TINY_WEIGHT:
            redo[j] = 1
            marked += 1
            continue
        iw = 1.0 / accw
        for c in range(dim):
            acc = 0.0
            for r in range(p + 1):
                acc += B[r] * bez[hint, r, c]
            v = acc * iw * fac[hint, 0, c] + origin[hint, c]
            if not abs(v) < np.inf:
                redo[j] = 1
                marked += 1
                break
            out[j, 0, c] = v
    return marked


def bezier_points(knots, bpidx, degree, loc, big):
    """(bez, ih, slow) of every span for :func:`rational_points`."""
    n_sp = bpidx.shape[0]
    p = int(degree)
    bez = np.empty((n_sp, p + 1, loc.shape[3]))
    ih = np.empty(n_sp)
    slow = np.zeros(n_sp, dtype=np.uint8)
    _bezier_points(knots, bpidx, p, loc, big, bez, ih, slow)
    return bez, ih, slow


def rational_points(data, bern, u, left_side, out, start, stop, general):
    """Points u[start:stop] into out; ``general(index_array)`` evaluates the
    marked ones with the general kernel."""
    bez, ih, slow = bern
    redo = np.zeros(stop - start, dtype=np.uint8)
    uu = u[start:stop]
    view = out[start:stop]
    if _rational_chunk(data.bp, data.knots, data.bpidx, bez, ih, slow, data.fac, data.origin,
                       uu, left_side, view, redo, 0, stop - start):
        general(start + np.flatnonzero(redo))

