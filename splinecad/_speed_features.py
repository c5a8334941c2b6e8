"""Where the speed ``|C'|`` of a span has features the length quadrature must see (private).

Gauss-Legendre quadrature converges fast on a smooth integrand, and the
adaptive bisection of :mod:`splinecad.length` trusts an interval when its
estimate agrees with the sum of its halves.  Both fail silently at a *near
cusp*: a point ``x0`` where the speed has a sharp local minimum, ``|C'(x0)|``
far below the speed around it.  There the speed is close to
``sqrt(s0^2 + (k (x - x0))^2)``: a corner rounded over a width
``delta = s0 / k``, and when ``delta`` is far below the spacing of the Gauss
nodes the whole interval and its two halves miss the rounded corner alike,
agree, and are accepted with an error of about ``s0 delta log(1 / delta)``
(a curve of the battery, two spans 3.6e-10 wide with a minimum 2.6e-4 into
one and 1e-4 before the end of the other, lost 3.5e-12 of its length this
way, where OCCT lost 3.4e-13).

Two things are done about it, per span, in its local parameter ``x`` in
[0, 1] (:mod:`splinecad._span_forms`):

* **Every local minimum of the speed is found**, not only those a sampling
  sees: they are the roots of ``d|C'|^2/dx``, where ``G = C' . C''`` changes
  sign from negative to positive.  ``G`` is a polynomial on the span (for a
  rational curve the numerator ``(N . N') w - 2 (N . N) w'`` with
  ``N = A' w - A w'``, which has the sign of ``C' . C''``), and its Bernstein
  coefficients on [0, 1] are formed exactly from the span's Bezier points by
  Bernstein products.  By the variation-diminishing property, a piece whose
  coefficients do not change sign has no root; pieces are halved by de
  Casteljau's algorithm until each has at most one sign change, and each root
  is then located by bisection on the sign of ``C' . C''`` itself.
* **A graded mesh around each feature**: at each minimum and at both ends of
  the span, where ``delta = |C'| / |d C' / dx|`` is below 1/32 of the span
  (and above 1e-8 of it: a narrower corner costs nothing once ``x0`` is a breakpoint),
  breakpoints are put at ``x0 +- delta 2^j``, so that every interval lies at
  least its own width from the rounded corner and the Gauss nodes see it.

Examples
--------
>>> import numpy as np
>>> from splinecad import BSplineCurve
>>> from splinecad._span_forms import span_forms
>>> cusp = BSplineCurve([[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 0, 0]], [0] * 4 + [1] * 4, 3)
>>> span, x = speed_minima(span_forms(cusp))
>>> span.tolist(), np.round(x, 12).tolist()          # the speed vanishes at t = 1/3
([0], [0.333333333333])
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from numpy.typing import NDArray

from ._span_forms import SpanForms

__all__ = ["speed_minima", "speed_breakpoints"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: Halvings of a piece of [0, 1] before a cluster of sign changes is taken as one point.
_MAX_DEPTH = 48
#: Bisection steps locating a root (from a piece at least 2^-48 wide: to the ulp).
_BISECTIONS = 64
#: A feature narrower than this fraction of the span gets a graded mesh.
_GRADE_BELOW = 1.0 / 32
#: The narrowest feature graded.  Below it the rounded corner is a corner to the
#: quadrature: missing it costs about ``delta^2 log(1 / delta)`` of the span's length
#: (1e-15 at 1e-8), and the breakpoint at ``x0`` is all it needs.
_FINEST = 1e-8


@cache
def _binomials(n: int) -> FloatArray:
    """``C(n, 0..n)`` as floats, each correctly rounded."""
    return np.array([float(math.comb(n, k)) for k in range(n + 1)])


def _comb(n: int, k: FloatArray) -> FloatArray:
    """``C(n, k)`` for ``k = 0..n`` (``k`` is ``np.arange(n + 1)``)."""
    return _binomials(n)[np.asarray(k, dtype=np.intp)]


def _product(f: FloatArray, g: FloatArray) -> FloatArray:
    """Bernstein coefficients of ``f g`` from those of ``f`` (N, m+1, ...), ``g`` (N, n+1, ...)."""
    m, n = f.shape[1] - 1, g.shape[1] - 1
    cm = _comb(m, np.arange(m + 1))
    cn = _comb(n, np.arange(n + 1))
    shape = (f.shape[0], m + n + 1) + np.broadcast_shapes(f.shape[2:], g.shape[2:])
    out = np.zeros(shape)
    gw = g * cn.reshape((1, -1) + (1,) * (g.ndim - 2))
    for i in range(m + 1):
        out[:, i: i + n + 1] += (cm[i] * f[:, i: i + 1]) * gw
    cmn = _comb(m + n, np.arange(m + n + 1))
    return out / cmn.reshape((1, -1) + (1,) * (out.ndim - 2))


def _elevate(c: FloatArray, d: int) -> FloatArray:
    """Bernstein coefficients (N, k + 1) raised to degree ``d >= k`` (same polynomial)."""
    while c.shape[1] - 1 < d:
        n = c.shape[1] - 1
        i = np.arange(1, n + 1) / (n + 1)
        mid = i * c[:, :-1] + (1 - i) * c[:, 1:]
        c = np.concatenate([c[:, :1], mid, c[:, -1:]], axis=1)
    return c


def _dot(f: FloatArray, g: FloatArray) -> FloatArray:
    """Bernstein coefficients of the dot product of two vector polynomials (N, k, D)."""
    return _product(f, g).sum(axis=-1)


def _numerator(forms: SpanForms) -> FloatArray:
    """Bernstein coefficients (n, d + 1) of a polynomial with the sign of ``C' . C''``.

    Built from the span's tabulated Bezier points in the local parameter (the
    k-th derivative times ``h^k``), all scaled by one power of two per span,
    which changes no sign.
    """
    p, dim = forms.degree, forms.dim
    n = forms.n
    K = forms.table.shape[0] - 1
    hk = forms.h[:, None, None]
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        tab = [forms.table[k, :, : p + 1 - k] * hk**k for k in range(K + 1)]
        while len(tab) < 3:  # degree 1: the higher derivatives vanish
            tab.append(np.zeros((n, 1, tab[0].shape[2])))
        big = np.max([np.abs(t).max(axis=(1, 2)) for t in tab], axis=0)
        exp = np.frexp(np.where((big > 0) & np.isfinite(big), big, 1.0))[1]
        s = np.ldexp(1.0, -exp)[:, None, None]
        t0, t1, t2 = (t * s for t in tab)
        if not forms.rational:
            return _dot(t1[..., :dim], t2[..., :dim])
        A, w = t0[..., :dim], t0[..., dim:]
        A1, w1 = t1[..., :dim], t1[..., dim:]
        A2, w2 = t2[..., :dim], t2[..., dim:]
        N = _product(A1, w) - _product(A, w1)
        N1 = _product(A2, w) - _product(A, w2)
        g1 = _product(_dot(N, N1)[..., None], w)[..., 0]
        g2 = 2.0 * _product(_dot(N, N)[..., None], w1)[..., 0]
        d = max(g1.shape[1], g2.shape[1]) - 1  # unequal only at degree 1 (no A'', w'')
        return np.asarray(_elevate(g1, d) - _elevate(g2, d))


def _halves(c: FloatArray) -> tuple[FloatArray, FloatArray]:
    """De Casteljau at 1/2: the Bernstein coefficients (M, d + 1) of both halves."""
    d = c.shape[1] - 1
    left = np.empty_like(c)
    right = np.empty_like(c)
    cur = c.copy()
    left[:, 0] = cur[:, 0]
    right[:, d] = cur[:, d]
    for r in range(1, d + 1):
        cur = 0.5 * (cur[:, :-1] + cur[:, 1:])
        left[:, r] = cur[:, 0]
        right[:, d - r] = cur[:, -1]
    return left, right


def _sign_changes(c: FloatArray) -> tuple[IntArray, FloatArray, FloatArray]:
    """Sign changes of each row, zeros skipped, and its first and last nonzero signs."""
    sg = np.sign(c)
    # carry the last nonzero sign forward over zeros
    idx = np.where(sg != 0, np.arange(sg.shape[1])[None, :], 0)
    np.maximum.accumulate(idx, axis=1, out=idx)
    filled = np.take_along_axis(sg, idx, axis=1)
    changes = ((filled[:, 1:] * filled[:, :-1]) < 0).sum(axis=1)
    nz = sg != 0
    first = np.take_along_axis(sg, np.argmax(nz, axis=1)[:, None], axis=1)[:, 0]
    last = filled[:, -1]
    return changes, first, last


def _dot12(forms: SpanForms, span: IntArray, x: FloatArray) -> FloatArray:
    """``C' . C''`` at local parameters ``x`` (N,) of the spans ``span`` (N,)."""
    d = forms.derivatives(span, x[:, None], 2)[:, 0]
    return np.asarray(np.einsum("...i,...i->...", d[..., 1, :], d[..., 2, :]))


def _sampled_brackets(forms: SpanForms, spans: IntArray) -> tuple[IntArray, FloatArray,
                                                                   FloatArray]:
    """Brackets of minima by sampling: the fallback where the coefficients overflow."""
    m = max(8, 2 * forms.degree + 2)
    uu = np.linspace(0.0, 1.0, m + 1)
    sp = np.repeat(spans, m + 1)
    g = _dot12(forms, sp, np.tile(uu, spans.size)).reshape(spans.size, m + 1)
    i, j = np.nonzero((g[:, :-1] < 0) & (g[:, 1:] >= 0))
    return spans[i], uu[j], uu[j + 1]


def _brackets(forms: SpanForms) -> tuple[IntArray, FloatArray, FloatArray]:
    """(span, a, b): pieces of [0, 1] holding exactly one minimum of the speed each."""
    if forms.degree < 2 and not forms.rational:
        return np.zeros(0, np.intp), np.zeros(0), np.zeros(0)
    coef = _numerator(forms)
    good = np.isfinite(coef).all(axis=1)
    spans = np.flatnonzero(good)
    out_s = [np.zeros(0, np.intp)]
    out_a = [np.zeros(0)]
    out_b = [np.zeros(0)]
    if not good.all():
        s, a, b = _sampled_brackets(forms, np.flatnonzero(~good))
        out_s.append(s)
        out_a.append(a)
        out_b.append(b)
    c = coef[good]
    lo = np.zeros(spans.size)
    hi = np.ones(spans.size)
    for depth in range(_MAX_DEPTH + 1):
        if not spans.size:
            break
        changes, first, last = _sign_changes(c)
        one_min = (changes == 1) & (first < 0) & (last > 0)
        many = changes > 1
        if depth == _MAX_DEPTH:  # a cluster at rounding level: take it as one point
            one_min |= many
            many[:] = False
        out_s.append(spans[one_min])
        out_a.append(lo[one_min])
        out_b.append(hi[one_min])
        left, right = _halves(c[many])
        mid = 0.5 * (lo[many] + hi[many])
        spans = np.concatenate([spans[many], spans[many]])
        c = np.concatenate([left, right])
        lo, hi = np.concatenate([lo[many], mid]), np.concatenate([mid, hi[many]])
    return np.concatenate(out_s), np.concatenate(out_a), np.concatenate(out_b)


def speed_minima(forms: SpanForms) -> tuple[IntArray, FloatArray]:
    """(span, local parameter) of every local minimum of the speed strictly inside a span."""
    i, a, b = _brackets(forms)
    if not i.size:
        return i, a
    a, b = a.copy(), b.copy()
    for _ in range(_BISECTIONS):  # bisection on the sign of C' . C''
        c = 0.5 * (a + b)
        if not ((c > a) & (c < b)).any():
            break
        neg = _dot12(forms, i, c) < 0
        a = np.where(neg, c, a)
        b = np.where(neg, b, c)
    root = 0.5 * (a + b)
    inside = (root > 0.0) & (root < 1.0)
    return i[inside], np.asarray(root[inside], dtype=np.float64)


def _widths(forms: SpanForms, span: IntArray, x: FloatArray) -> FloatArray:
    """``|C'| / |dC'/dx|`` at local parameters ``x`` of ``span``: a feature's width."""
    d = forms.derivatives(span, x[:, None], 2)[:, 0]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        s1 = np.linalg.norm(d[:, 1], axis=-1)
        s2 = np.linalg.norm(d[:, 2], axis=-1) * forms.h[span]
        return np.asarray(np.nan_to_num(s1 / s2, nan=np.inf))


def speed_breakpoints(forms: SpanForms) -> tuple[IntArray, FloatArray]:
    """(span, local parameter) where the length's partition starts an interval, sorted.

    The minima of the speed and the graded meshes around them and around the
    span ends (see the module docstring), without duplicates; 0 is not listed.
    """
    ms, mx = speed_minima(forms)
    spans = np.arange(forms.n)
    if forms.degree < 2 and not forms.rational:
        return ms, mx
    # feature widths at the minima (both sides) and at the span ends (inwards)
    cs = np.concatenate([ms, spans, spans])
    cx = np.concatenate([mx, np.zeros(forms.n), np.ones(forms.n)])
    side = np.concatenate([np.zeros(ms.size), np.ones(forms.n), -np.ones(forms.n)])
    wid = _widths(forms, cs, cx)
    graded = (wid < _GRADE_BELOW) & (wid > _FINEST)
    pts_s = [ms]
    pts_x = [mx]
    if graded.any():
        gs, gx, gside = cs[graded], cx[graded], side[graded]
        w0 = wid[graded]
        steps = np.ceil(np.log2(_GRADE_BELOW / w0)).astype(int) + 1
        for j in range(int(steps.max())):
            off = w0 * 2.0**j
            for sgn in (1.0, -1.0):
                keep = (j < steps) & ((gside == 0) | (gside == sgn))
                y = gx + sgn * off
                keep &= (y > 0.0) & (y < 1.0)
                pts_s.append(gs[keep])
                pts_x.append(y[keep])
    s = np.concatenate(pts_s)
    x = np.concatenate(pts_x)
    if not s.size:
        return s, x
    order = np.lexsort((x, s))
    s, x = s[order], x[order]
    new = np.r_[True, (s[1:] != s[:-1]) | (x[1:] != x[:-1])]
    return s[new], x[new]
