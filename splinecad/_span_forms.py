"""Every span of a curve in its own parameter ``s`` in [0, 1], in Bezier form (private).

Arc length (:mod:`splinecad.length`) integrates each span in its local
parameter, not in the curve's: a Gauss node ``t_s + h x`` rounded to a float
moves by up to ``ulp(t) / h`` of the span, which is 1.5e-7 of a span 3e-9 wide
at ``t = 2.9`` -- and the length with it.  A node ``s`` in [0, 1] is rounded
to ``1e-16`` of the span whatever its width or position.

The forms are built once per curve, the same way the Bernstein point
evaluation of :mod:`splinecad._bernstein` builds them: per span, the
homogeneous control points ``((P - P_o) w, w)`` (``P_o`` the span's first
control point, weights divided by the span's largest), and for derivative
order k their k-th differenced control points (The NURBS Book A3.3 / A2.3:
``(p - k + 1) (Q_(i+1) - Q_i) / (t_(i+p+1) - t_(i+k))``, each a difference of
neighbours over a knot interval at least the span's width, so as accurate as
the derivative itself however narrow the span), turned into the Bezier points
of the k-th derivative on the span as blossom values by de Boor's algorithm,
in which every step is a convex combination.  A derivative at a local ``s``
is then one Bernstein combination of those points (a numba kernel: the de
Casteljau triangle of products, each degree's polynomials applied to the
order that has that degree), and for a rational curve the quotient rule gives
those of ``C = A / w``.  The derivatives are the curve's own (in ``t``); only
where they are evaluated is local.

Examples
--------
>>> import numpy as np
>>> from splinecad import BSplineCurve
>>> c = BSplineCurve([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0]], [0, 0, 0, 2, 2, 2], 2)
>>> f = span_forms(c)
>>> f.derivatives(np.array([0]), np.array([[0.5]]), 1)[0, 0, 1].tolist()   # C'(1)
[1.5, 1.0]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numba as nb
import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from .bspline import BSplineCurve

__all__ = ["SpanForms", "span_forms"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: The highest derivative order tabulated (arc length needs C' and C'').
MAX_ORDER = 2


@dataclass(frozen=True)
class SpanForms:
    """The Bezier form of each non-empty span (see the module docstring)."""

    bp: FloatArray  #: (n + 1,) the distinct knots of the domain
    h: FloatArray  #: (n,) span widths
    degree: int
    dim: int
    rational: bool
    #: (K + 1, n, p + 1, D): [k, i, :p + 1 - k] the Bezier points of the k-th derivative
    #: (homogeneous) on span i; K = min(p, :data:`MAX_ORDER`)
    table: FloatArray
    #: (n,) the scale of the rounding of C' on each span (its largest Bezier point, for a
    #: rational curve with the quotient's terms): C' is off by a few ulps of it
    speed_scale: FloatArray

    @property
    def n(self) -> int:
        return int(self.h.size)

    def derivatives(self, span: IntArray, s: FloatArray, n: int) -> FloatArray:
        """The curve's derivatives 0..n (the 0-th relative to the span's first control
        point) at local parameters ``s`` (N, m) of the spans ``span`` (N,).

        The result has shape (N, m, n + 1, dim); ``n <= MAX_ORDER``.
        """
        if n > MAX_ORDER:
            raise ValueError(f"derivatives up to order {MAX_ORDER} are tabulated, not {n}")
        ss = np.ascontiguousarray(s, dtype=np.float64)
        sp = np.ascontiguousarray(np.broadcast_to(np.asarray(span)[:, None], ss.shape),
                                  dtype=np.int64)
        out = np.empty((ss.size, n + 1, self.dim))
        _derivatives(self.table, self.degree, self.dim, self.rational, sp.reshape(-1),
                     ss.reshape(-1), n, out)
        return out.reshape(ss.shape + (n + 1, self.dim))

    def speeds(self, span: IntArray, s: FloatArray) -> FloatArray:
        """``|C'|`` at ``s`` (N, m) of the spans ``span`` (N,), without over- or underflow."""
        d = self.derivatives(span, s, 1)
        out = np.empty(s.shape)
        _norms(d.reshape(-1, 2, self.dim), out.reshape(-1))
        return out


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _norms(d, out):  # pragma: no cover (numba)
    for j in range(d.shape[0]):
        m = 0.0
        for c in range(d.shape[2]):
            m = max(m, abs(d[j, 1, c]))
        if m == 0.0 or not m < np.inf:
            out[j] = m
            continue
        acc = 0.0
        for c in range(d.shape[2]):
            v = d[j, 1, c] / m
            acc += v * v
        out[j] = np.sqrt(acc) * m


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _derivatives(table, p, dim, rational, span, s, n, out):  # pragma: no cover (numba)
    D = table.shape[3]
    B = np.empty(p + 1)
    hom = np.zeros((n + 1, D))
    for j in range(s.shape[0]):
        x = s[j]
        y = 1.0 - x
        i = span[j]
        for k in range(n + 1):
            for c in range(D):
                hom[k, c] = 0.0
        # Bernstein polynomials of degree q = 0..p, each applied to the order p - q
        B[0] = 1.0
        for q in range(0, p + 1):
            if q > 0:
                saved = 0.0
                for r in range(q):
                    v = B[r]
                    B[r] = saved + y * v
                    saved = x * v
                B[q] = saved
            k = p - q
            if k <= n:
                for r in range(q + 1):
                    for c in range(D):
                        hom[k, c] += B[r] * table[k, i, r, c]
        if not rational:
            for k in range(n + 1):
                for c in range(dim):
                    out[j, k, c] = hom[k, c]
            continue
        w = hom[0, dim]
        for k in range(n + 1):
            for c in range(dim):
                acc = hom[k, c]
                binom = 1.0
                for q in range(1, k + 1):
                    binom = binom * (k - q + 1) / q
                    acc -= binom * hom[q, dim] * out[j, k - q, c]
                out[j, k, c] = acc / w


def span_forms(curve: BSplineCurve) -> SpanForms:
    """The cached :class:`SpanForms` of ``curve``."""
    cache = curve._cache
    got = cache.get("span_forms")
    if got is not None:
        return got  # type: ignore[no-any-return]
    p = curve.degree
    T = np.asarray(curve.knots, dtype=np.float64)
    dom = T[p: curve.n_control + 1]
    starts = np.flatnonzero(np.diff(dom) > 0)  # the non-empty spans (as _eval_data's)
    bp = np.concatenate([dom[starts], dom[-1:]])
    sidx = starts + p
    P = np.asarray(curve.control_points, dtype=np.float64)
    idx = sidx[:, None] - p + np.arange(p + 1)[None, :]
    loc = P[idx] - P[sidx - p][:, None, :]
    rational = curve.weights is not None
    if rational:
        w = np.asarray(curve.weights, dtype=np.float64)[idx]
        w = w / w.max(axis=1, keepdims=True)
        loc = np.concatenate([loc * w[..., None], w[..., None]], axis=-1)
    a = T[sidx]
    b = T[sidx + 1]
    K = min(p, MAX_ORDER)
    table = np.zeros((K + 1,) + loc.shape)
    for k in range(K + 1):
        if k:
            r = np.arange(p - k + 1)
            den = T[sidx[:, None] + r + 1] - T[sidx[:, None] - p + r + k]
            loc = (p - k + 1) * (loc[:, 1:] - loc[:, :-1]) / den[..., None]
        q = p - k
        # d[j] runs de Boor's algorithm with the first j arguments b and the others a
        d = np.broadcast_to(loc, (q + 1,) + loc.shape).copy()
        js = np.arange(q + 1)[:, None]
        for lev in range(1, q + 1):
            x = np.where(lev <= js, b[None, :], a[None, :])  # (q + 1, n)
            for r0 in range(q, lev - 1, -1):
                t0 = T[sidx - p + r0 + k]
                t1 = T[sidx + r0 + 1 - lev]
                den1 = t1 - t0
                al = ((x - t0) / den1)[..., None]
                be = ((t1 - x) / den1)[..., None]
                d[:, :, r0] = be * d[:, :, r0 - 1] + al * d[:, :, r0]
        table[k, :, : q + 1] = np.moveaxis(d[:, :, q], 0, 1)
    # how large the rounding of C' can be on each span, as a speed: the differences
    # of neighbours are exact or relative, so a few ulps of the span's largest C' Bezier
    # point; for a rational curve (A' - w' C) / w, with C about the span's origin
    dim = curve.dim
    z1 = table[1, :, :p]
    if rational:
        spread = np.abs(P[idx] - P[sidx - p][:, None, :]).max(axis=(1, 2))
        wmin = table[0, :, :, dim].min(axis=1)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            scale = (np.abs(z1[..., :dim]).max(axis=(1, 2))
                     + np.abs(z1[..., dim]).max(axis=1) * spread) / wmin
    else:
        scale = np.abs(z1).max(axis=(1, 2))
    out = SpanForms(bp, np.diff(bp), p, dim, rational, table,
                    np.nan_to_num(scale, nan=np.inf))
    cache["span_forms"] = out
    return out
