"""Condition-aware bounds for the rounding error of evaluated derivatives (used by the audit).

A float64 evaluation of the k-th derivative in a knot span is wrong by about
the unit roundoff times two magnitudes of that span:

- ``B_k``: the largest k-th differenced control point of the span,
  ``Q^(k)_i = (p - k + 1) (Q^(k-1)_{i+1} - Q^(k-1)_i) / (t_{i+p+1} - t_{i+k})``
  (The NURBS Book, eq. 3.8): what the derivative itself is made of;
- ``A_k``: the same recursion applied to the control points' absolute
  magnitudes, differences replaced by sums: a kernel that sums basis-function
  derivatives times control points (as OCCT's ``BSplCLib`` does) carries each
  control point's magnitude through ``k`` divisions by knot gaps, so a curve far
  from the origin, or with short spans, loses that many digits in D^k.

``bound_k = c u (A_k + B_k)`` with ``c = 8 (p + 1)`` (a few roundings per
de Boor step).  Rational curves are bounded in homogeneous form and through
the quotient rule ``C^(k) = (A^(k) - sum_i binom(k, i) w^(i) C^(k-i)) / w``,
evaluated at the parameters.  Two correct kernels may differ by up to the sum
of their bounds; beyond that exact arithmetic decides which one is off.

This is the audit's local form of the rule; :func:`derivative_bounds` is the
one function to swap for a shared implementation.

Examples
--------
>>> import numpy as np
>>> from splinecad import BSplineCurve, knots
>>> c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], knots.clamped_uniform(4, 3), 3)
>>> far = BSplineCurve(c.control_points + 1e6, c.knots, 3)
>>> b0 = derivative_bounds(c, np.array([0.5]), 3)
>>> b1 = derivative_bounds(far, np.array([0.5]), 3)
>>> bool((b1[0] > 1e5 * b0[0]).all())   # far from the origin: fewer correct digits
True
"""

from __future__ import annotations

from math import comb
from typing import Any

import numpy as np
from numpy.typing import NDArray

from splinecad import BSplineCurve

FloatArray = NDArray[np.float64]

_U = float(np.finfo(float).eps) / 2


def _levels(pts: FloatArray, t: FloatArray, p: int, k_max: int
            ) -> tuple[list[FloatArray], list[FloatArray]]:
    """Differenced control points Q^(r) and magnitude recursion E^(r), r = 0..k_max."""
    q = [pts]
    e = [np.abs(pts).max(axis=1)]
    n = pts.shape[0]
    for r in range(1, k_max + 1):
        if r > p:
            q.append(np.zeros((max(n - r, 0), pts.shape[1])))
            e.append(np.zeros(max(n - r, 0)))
            continue
        i = np.arange(n - r)
        den = t[i + p + 1] - t[i + r]
        with np.errstate(divide="ignore", invalid="ignore"):
            f = np.where(den > 0, (p - r + 1) / np.where(den > 0, den, 1.0), 0.0)
        q.append((q[-1][1:] - q[-1][:-1]) * f[:, None])
        e.append((e[-1][1:] + e[-1][:-1]) * f)
    return q, e


def _span_bounds(pts: FloatArray, t: FloatArray, p: int, k_max: int) -> FloatArray:
    """Per span index j (p <= j < n) and order k: c u (A_k + B_k); shape (n, k_max + 1)."""
    n = pts.shape[0]
    q, e = _levels(pts, t, p, k_max)
    out = np.zeros((n, k_max + 1))
    c = 8.0 * (p + 1)
    for k in range(k_max + 1):
        if k > p:
            continue
        qn = np.linalg.norm(q[k], axis=1) if q[k].size else np.zeros(0)
        ek = e[k]
        for j in range(p, n):
            lo, hi = j - p, j - k + 1  # the span's active k-th differenced points
            if hi > lo and hi <= qn.size:
                out[j, k] = c * _U * (float(ek[lo:hi].max()) * np.sqrt(pts.shape[1])
                                      + float(qn[lo:hi].max()))
    return out


def _spans(curve: BSplineCurve, u: FloatArray, side: str) -> NDArray[np.intp]:
    t = curve.knots
    p = curve.degree
    n = curve.n_control
    j = np.searchsorted(t, u, side="right" if side == "right" else "left") - 1
    return np.clip(j, p, n - 1)


def derivative_bounds(curve: BSplineCurve, u: FloatArray, orders: int,
                      side: str = "right") -> FloatArray:
    """Absolute bounds on the rounding error of D^0..D^orders at ``u``: (len(u), orders+1).

    ``curve`` is evaluated from its own (open, unwrapped) arrays; ``side`` picks
    the span at a knot as the evaluation does.
    """
    u = np.asarray(u, dtype=np.float64)
    t = np.asarray(curve.knots)
    p = curve.degree
    pts = np.asarray(curve.control_points)
    w = curve.weights
    j = _spans(curve, u, side)
    if w is None:
        return _span_bounds(pts, t, p, orders)[j]
    hom = np.hstack([pts * w[:, None], w[:, None]])
    hb = _span_bounds(hom, t, p, orders)[j]            # bounds on A^(k) and w^(k)
    hcurve = BSplineCurve(hom, t, p)
    sd: Any = side
    hd = hcurve.derivatives(u, orders, side=sd)         # (m, K+1, dim+1)
    cd = curve.derivatives(u, orders, side=sd)          # (m, K+1, dim)
    wv = np.abs(hd[:, :, -1])                            # |w^(i)|
    cn = np.linalg.norm(cd, axis=-1)                     # |C^(i)|
    w0 = wv[:, 0]
    err = np.zeros((u.size, orders + 1))
    for k in range(orders + 1):
        acc = hb[:, k].copy()
        for i in range(1, k + 1):
            acc += comb(k, i) * (wv[:, i] * err[:, k - i] + hb[:, i] * cn[:, k - i])
        err[:, k] = acc / w0 + 4 * (k + 1) * _U * cn[:, k]
    return err
