"""Compiled evaluation kernels (numba), private.

Two paths, both exact to rounding:

* ``_deboor_chunk``: per parameter, find the span, build the basis functions
  (The NURBS Book A2.2) and, for derivatives, the derivative control points
  from differences (eq. 3.8), and combine the ``degree + 1`` active control
  points.  Works for any degree.  Rational curves are taken in homogeneous
  form about each span's first control point and divided by A4.2.
* ``_horner_chunk``: each non-empty span is converted once into a polynomial in the
  local variable ``s = (u - u_i) / h_i`` on [0, 1]; evaluation is then a
  Horner loop.  Used for low degrees, where the power basis on [0, 1] loses
  nothing measurable (its coefficients stay within a small factor of the
  control polygon's size).

Spans are searched with a hint (the previous parameter's span), so sorted
parameters cost O(1) each and unsorted ones O(log n).  Kernels compile lazily
on first use and are cached on disk; they release the GIL, and large calls run
in contiguous chunks on a small thread pool.
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

import numba as nb
import numpy as np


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
def _deboor_chunk(knots, bp, bpidx, ctrl, wts, p, u, nd, left_side, binom, out, start, stop):
    """General kernel on u[start:stop] -> out[j, 0..nd, :dim] (any degree)."""
    dim = ctrl.shape[1]
    rational = wts.shape[0] > 0
    D = dim + 1 if rational else dim
    ndp = min(nd, p)
    ndu = np.empty((p + 1, p + 1))
    lft = np.empty(p + 1)
    rgt = np.empty(p + 1)
    nvals = np.empty(p + 1)
    lh = np.empty((p + 1, D))
    pk = np.empty((ndp + 1, p + 1, D))
    hd = np.zeros((nd + 1, D))
    hint = 0
    for j in range(start, stop):
        x = u[j]
        hint = _span_search(bp, x, hint, left_side)
        span = bpidx[hint]
        if nd == 0:  # points: A2.2 and one pass over the active control points
            _basis0(knots, p, span, x, lft, rgt, nvals)
            o = span - p
            if rational:
                accw = 0.0
                for r in range(p + 1):
                    accw += nvals[r] * wts[o + r]
                for c in range(dim):
                    acc = 0.0
                    for r in range(p + 1):
                        acc += nvals[r] * ((ctrl[o + r, c] - ctrl[o, c]) * wts[o + r])
                    out[j, 0, c] = acc / accw + ctrl[o, c]
            else:
                for c in range(dim):
                    acc = 0.0
                    for r in range(p + 1):
                        acc += nvals[r] * ctrl[o + r, c]
                    out[j, 0, c] = acc
            continue
        _local_points(ctrl, wts, p, span, rational, lh)
        _local_derivatives(knots, p, span, x, ndp, lh, ndu, lft, rgt, nvals, pk, hd)
        _finish(hd, nd, rational, ctrl[span - p], binom, out, j)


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


PARALLEL_THRESHOLD = 20000

_NO_WEIGHTS = np.empty(0)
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


def _binomials(nd):
    from math import comb

    return np.array([[comb(k, i) for i in range(nd + 1)] for k in range(nd + 1)],
                    dtype=np.float64)


def evaluate(knots, bp, bpidx, ctrl, weights, degree, u, nd, left_side, coef=None, origin=None,
             invh=None):
    """Points and derivatives 0..nd into a new (m, nd + 1, dim) array.

    ``ctrl`` are Cartesian control points, ``weights`` None for a
    non-rational curve; ``coef``/``origin``/``invh`` from
    :func:`span_polynomials` select the Horner kernel.  Large calls are split
    into contiguous chunks evaluated on a thread pool.
    """
    m = u.shape[0]
    dim = ctrl.shape[1]
    out = np.empty((m, nd + 1, dim))
    if m == 0:
        return out
    wts = _NO_WEIGHTS if weights is None else weights
    rational = weights is not None
    binom = _binomials(nd)

    def run(start, stop):
        if coef is not None:
            _horner_chunk(bp, invh, coef, origin, u, nd, left_side, rational, binom, out,
                          start, stop)
        else:
            _deboor_chunk(knots, bp, bpidx, ctrl, wts, degree, u, nd, left_side, binom, out,
                          start, stop)

    threads = _threads()
    if m < PARALLEL_THRESHOLD or threads == 1:
        run(0, m)
        return out
    bounds = np.linspace(0, m, 2 * threads + 1).astype(np.int64)
    futures = [_pool().submit(run, int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]
    for f in futures:
        f.result()
    return out


def span_polynomials(knots, bp, bpidx, ctrl, weights, degree):
    """Per-span power coefficients (homogeneous, about a local origin, if rational)."""
    n_sp = bp.shape[0] - 1
    D = ctrl.shape[1] + (0 if weights is None else 1)
    coef = np.empty((n_sp, degree + 1, D))
    origin = np.empty((n_sp, ctrl.shape[1]))
    wts = _NO_WEIGHTS if weights is None else weights
    _span_coefficients(knots, bp, np.asarray(bpidx), ctrl, wts, degree, coef, origin)
    return coef, origin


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
