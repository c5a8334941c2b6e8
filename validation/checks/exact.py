"""An exact oracle: derivatives of a B-spline or NURBS curve in rational arithmetic.

The float64 knots, control points and weights are taken as exact rationals
(``fractions.Fraction``); derivatives come from the exact hodographs (The NURBS
Book, eq. 3.8) evaluated with de Boor's algorithm, and for NURBS from the
homogeneous curve and the quotient rule.  Only the final rounding to float64
is inexact, so this decides between two float implementations that disagree.
It is slow: use it at a few parameters.

Examples
--------
>>> from splinecad import BSplineCurve
>>> c = BSplineCurve([[0.0], [1.0], [3.0]], [0, 0, 0, 1, 1, 1], 2)
>>> exact_derivatives(c, 0.5, 2)[:, 0].tolist()
[1.25, 3.0, 2.0]
"""

from __future__ import annotations

from fractions import Fraction
from math import comb

import numpy as np

from splinecad import BSplineCurve

from .base import FloatArray

Vec = list[Fraction]


def _de_boor(knots: list[Fraction], pts: list[Vec], q: int, u: Fraction, side: str) -> Vec:
    n = len(pts)
    if side == "right":
        cand = [i for i in range(q, n) if knots[i] <= u and knots[i] < knots[i + 1]]
        s = max(cand) if cand else q
    else:
        cand = [i for i in range(q, n) if u <= knots[i + 1] and knots[i] < knots[i + 1]]
        s = min(cand) if cand else n - 1
    d = [pts[j][:] for j in range(s - q, s + 1)]
    for r in range(1, q + 1):
        for j in range(q, r - 1, -1):
            i = j + s - q
            den = knots[i + q - r + 1] - knots[i]
            al = (u - knots[i]) / den if den else den  # (0 of the field: den == 0)
            d[j] = [(1 - al) * a + al * b for a, b in zip(d[j - 1], d[j])]
    return d[q]


def _polynomial_derivatives(knots: list[Fraction], pts: list[Vec], p: int, u: Fraction,
                            n: int, side: str) -> list[Vec]:
    out: list[Vec] = []
    kk, pp, q = knots, pts, p
    dim = len(pts[0])
    for _ in range(n + 1):
        if q < 0:
            out.append([u - u] * dim)
            continue
        out.append(_de_boor(kk, pp, q, u, side))
        if q == 0:
            q = -1
            continue
        nxt = []
        for i in range(len(pp) - 1):
            den = kk[i + q + 1] - kk[i + 1]
            nxt.append([q * (b - a) / den if den else den
                        for a, b in zip(pp[i], pp[i + 1])])
        pp, kk, q = nxt, kk[1:-1], q - 1
    return out


def exact_derivatives(curve: BSplineCurve, u: float, n: int, side: str = "right") -> FloatArray:
    """D0..Dn of ``curve`` at ``u`` computed exactly, rounded once: shape ``(n + 1, dim)``."""
    knots = [Fraction(float(x)) for x in curve.knots]
    ctrl = np.asarray(curve.control_points)
    w = curve.weights
    uf = Fraction(float(u))
    p = curve.degree
    if w is None:
        pts = [[Fraction(float(x)) for x in row] for row in ctrl]
        ders = _polynomial_derivatives(knots, pts, p, uf, n, side)
    else:
        hom = [[Fraction(float(x)) * Fraction(float(wi)) for x in row] + [Fraction(float(wi))]
               for row, wi in zip(ctrl, w)]
        a = _polynomial_derivatives(knots, hom, p, uf, n, side)
        ders = []
        for k in range(n + 1):
            acc = a[k][:-1]
            for i in range(1, k + 1):
                acc = [x - comb(k, i) * a[i][-1] * y for x, y in zip(acc, ders[k - i])]
            ders.append([x / a[0][-1] for x in acc])
    return np.array([[float(x) for x in row] for row in ders], dtype=np.float64)


def exact_removal(curve: BSplineCurve, u: float, num: int) -> list[float]:
    """The deviations of removing the knot ``u`` up to ``num`` times, in exact arithmetic.

    The same algorithm as :meth:`BSplineCurve.remove_knot` (The NURBS Book A5.8
    on the centred homogeneous points, :mod:`splinecad._removal`) run on
    ``Fraction`` copies of the double data, without a tolerance: one relative
    deviation per step (each rounded once at the end).  A float verdict
    ``deviation <= tol`` that this contradicts is wrong beyond rounding.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0.0], [1.0], [3.0]], [0, 0, 0, 1, 1, 1], 2).insert_knot(0.5)
    >>> exact_removal(c, 0.5, 1)
    [0.0]
    """
    from splinecad import _removal

    kn, hom, _, r, s = _removal.removal_arrays(curve, float(u))
    knots = np.array([Fraction(float(x)) for x in kn], dtype=object)
    pts = np.array([[Fraction(float(x)) for x in row] for row in hom], dtype=object)
    measure = _removal._measure(curve)
    _, devs, _, _, _ = _removal.tiller(knots, pts, curve.degree, r, s, min(num, s),
                                       float("inf"), measure)
    return devs
