"""The per-span power-basis (Horner) form that splinecad used for degree <= 5, for measurement.

Benchmark-only: ``bench_core`` times it beside the current kernels and
``bench_accuracy`` measures its error against exact arithmetic, to show why it
was replaced (``splinecad/_kernels.py`` explains).  Each span's polynomial in
``s = (u - u_i) / h`` with coefficients ``h^k / k! C^(k)(u_i+)``.
"""

from __future__ import annotations

from math import comb

import numba as nb
import numpy as np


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
def _local_points(ctrl, wts, p, span, rational, lh):
    """The span's p + 1 control points; for a rational curve in homogeneous
    form about the span's first control point (a local origin, so that
    rational derivatives do not lose accuracy far from the global origin)."""
    dim = ctrl.shape[1]
    o = span - p
    for r in range(p + 1):
        if rational:
            w = wts[o + r]
            for c in range(dim):
                lh[r, c] = (ctrl[o + r, c] - ctrl[o, c]) * w
            lh[r, dim] = w
        else:
            for c in range(dim):
                lh[r, c] = ctrl[o + r, c]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _local_derivatives(knots, p, span, x, ndp, lh, ndu, lft, rgt, nvals, pk, hd):
    """hd[k] = k-th derivative (k <= ndp <= p) at x of sum_r N_{span-p+r} lh[r].

    Orders >= 1 use derivative control points built from differences
    (The NURBS Book eq. 3.8, A3.3), evaluated with the lower-degree basis
    functions of the A2.2 triangle: no cancellation of large coordinates.
    """
    D = lh.shape[1]
    if ndp == 0:
        _basis0(knots, p, span, x, lft, rgt, nvals)
        for c in range(D):
            acc = 0.0
            for r in range(p + 1):
                acc += nvals[r] * lh[r, c]
            hd[0, c] = acc
        return
    _basis_triangle(knots, p, span, x, ndu, lft, rgt)
    for r in range(p + 1):
        for c in range(D):
            pk[0, r, c] = lh[r, c]
    for k in range(1, ndp + 1):
        for r in range(p - k + 1):
            f = (p - k + 1) / (knots[span + r + 1] - knots[span - p + r + k])
            for c in range(D):
                pk[k, r, c] = f * (pk[k - 1, r + 1, c] - pk[k - 1, r, c])
    for k in range(ndp + 1):
        q = p - k
        for c in range(D):
            acc = 0.0
            for r in range(q + 1):
                acc += ndu[r, q] * pk[k, r, c]
            hd[k, c] = acc


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _finish(hd, nd, rational, origin, binom, out, j):
    """out[j, 0..nd] from homogeneous derivatives hd (A4.2 for rational curves)."""
    dim = out.shape[2]
    if rational:
        w0 = hd[0, dim]
        for k in range(nd + 1):
            for c in range(dim):
                v = hd[k, c]
                for i in range(1, k + 1):
                    v -= binom[k, i] * hd[i, dim] * out[j, k - i, c]
                out[j, k, c] = v / w0
        for c in range(dim):
            out[j, 0, c] += origin[c]
    else:
        for k in range(nd + 1):
            for c in range(dim):
                out[j, k, c] = hd[k, c]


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
def _horner_chunk(bp, invh, coef, origin, u, nd, left_side, rational, binom, out, start, stop):
    """Power-basis kernel: coef[i, k, c] is the s^k coefficient of span i
    (homogeneous about origin[i] for rational curves)."""
    p = coef.shape[1] - 1
    D = coef.shape[2]
    hd = np.zeros((nd + 1, D))
    hint = 0
    for j in range(start, stop):
        x = u[j]
        hint = _span_search(bp, x, hint, left_side)
        ih = invh[hint]
        s = (x - bp[hint]) * ih
        if nd == 0 and not rational:  # the hot path: points of a polynomial curve
            for c in range(D):
                acc = coef[hint, p, c]
                for k in range(p - 1, -1, -1):
                    acc = acc * s + coef[hint, k, c]
                out[j, 0, c] = acc
            continue
        if nd == 0:
            for c in range(D):
                acc = coef[hint, p, c]
                for k in range(p - 1, -1, -1):
                    acc = acc * s + coef[hint, k, c]
                hd[0, c] = acc
            w0 = hd[0, D - 1]
            for c in range(D - 1):
                out[j, 0, c] = hd[0, c] / w0 + origin[hint, c]
            continue
        # derivatives by repeated synthetic division (Horner's scheme), straight
        # into out for a polynomial curve, into hd and then A4.2 for a rational one
        res = hd if rational else out[j]
        for c in range(D):
            for k in range(nd + 1):
                res[k, c] = 0.0
            for k in range(p, -1, -1):
                kmax = min(nd, p - k)
                for q in range(kmax, 0, -1):
                    res[q, c] = res[q, c] * s + res[q - 1, c]
                res[0, c] = res[0, c] * s + coef[hint, k, c]
            fac = 1.0
            scale = 1.0
            for q in range(1, nd + 1):
                fac *= q
                scale *= ih
                res[q, c] *= fac * scale
        if rational:
            _finish(hd, nd, rational, origin[hint], binom, out, j)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _span_coefficients(knots, bp, bpidx, ctrl, wts, p, coef, origin):
    """coef[i, k] = h_i^k / k! * (k-th homogeneous derivative at bp[i]+)."""
    dim = ctrl.shape[1]
    rational = wts.shape[0] > 0
    D = coef.shape[2]
    ndu = np.empty((p + 1, p + 1))
    lft = np.empty(p + 1)
    rgt = np.empty(p + 1)
    nvals = np.empty(p + 1)
    lh = np.empty((p + 1, D))
    pk = np.empty((p + 1, p + 1, D))
    hd = np.zeros((p + 1, D))
    for i in range(bp.shape[0] - 1):
        span = bpidx[i]
        _local_points(ctrl, wts, p, span, rational, lh)
        _local_derivatives(knots, p, span, bp[i], p, lh, ndu, lft, rgt, nvals, pk, hd)
        h = bp[i + 1] - bp[i]
        f = 1.0
        for k in range(p + 1):
            if k > 0:
                f *= h / k
            for c in range(D):
                coef[i, k, c] = hd[k, c] * f
        for c in range(dim):
            origin[i, c] = ctrl[span - p, c] if rational else 0.0


class PowerBasis:
    """A curve's power-basis form: ``derivatives(t, n, side)`` like BSplineCurve's."""

    def __init__(self, curve) -> None:
        data = curve._eval_data()
        self.bp, bpidx = data["bp"], data["bpidx"]
        w = curve.weights
        self.rational = w is not None
        D = curve.dim + (1 if self.rational else 0)
        n_sp = self.bp.shape[0] - 1
        p = curve.degree
        self.coef = np.empty((n_sp, p + 1, D))
        self.origin = np.empty((n_sp, curve.dim))
        with np.errstate(all="ignore"):
            _span_coefficients(np.asarray(curve.knots), self.bp, np.asarray(bpidx),
                               np.asarray(curve.control_points),
                               np.empty(0) if w is None else np.asarray(w), p, self.coef,
                               self.origin)
            self.invh = 1.0 / np.diff(self.bp)
        self.dim = curve.dim

    def derivatives(self, t, n, side="right"):
        """Derivatives 0..n; large calls in chunks on splinecad's thread pool, as the
        library ran this kernel."""
        from splinecad import _kernels

        u = np.ascontiguousarray(np.asarray(t, dtype=float).reshape(-1))
        out = np.empty((u.size, n + 1, self.dim))
        binom = np.array([[comb(k, i) for i in range(n + 1)] for k in range(n + 1)], float)

        def run(a, b):
            _horner_chunk(self.bp, self.invh, self.coef, self.origin, u, n, side == "left",
                          self.rational, binom, out, a, b)

        threads = _kernels._threads()
        if u.size < _kernels.PARALLEL_THRESHOLD or threads == 1:
            run(0, u.size)
            return out
        bounds = np.linspace(0, u.size, 2 * threads + 1).astype(np.int64)
        futures = [_kernels._pool().submit(run, int(a), int(b))
                   for a, b in zip(bounds[:-1], bounds[1:])]
        for f in futures:
            f.result()
        return out
