"""Condition-aware tolerances: how far a correct float64 evaluation of D^k may be off.

Every figure the validation suite compares (splinecad against OCCT, scipy or
exact arithmetic) is judged against :func:`derivative_bounds`: an absolute
bound, per parameter and per derivative order, on the rounding error of an
accurate float64 evaluation of the curve's derivatives *from the same double
data* (knots, control points and weights taken as exact).  A result farther
than its bound from the exact value (:func:`exact_derivatives`) is a real
error; one within it is rounding.

Derivation
----------
On the span ``[t_s, t_{s+1})`` that holds ``u`` (the one ending at ``u`` for
``side="left"``), the derivative of order k is a combination of the span's
k-th differenced control points (The NURBS Book eq. 3.8)::

    Q^(0)_r = P_{s-p+r} - c                                   r = 0..p
    Q^(k)_r = (p - k + 1) (Q^(k-1)_{r+1} - Q^(k-1)_r) / (t_{s+r+1} - t_{s-p+r+k})
    D^k(u)  = sum_r N_{r,p-k}(u) Q^(k)_r                      r = 0..p - k

(``c`` is the span's centre: derivatives do not depend on where the curve
lies, so neither does their bound).  Each differencing level multiplies by
the knot-difference factor ``(p - k + 1) / h`` -- over k levels
``p! / (p - k)! / h^k`` -- so a rounding made at level j reaches D^k
amplified by the factors of the levels after it.  A first-order running
error analysis (Higham, *Accuracy and Stability of Numerical Algorithms*,
ch. 3) carries beside each ``Q^(k)_r`` a bound ``e^(k)_r`` of its error::

    e^(0)_r = u |Q^(0)_r|                          (re-centring the point)
    e^(k)_r = f_r (e^(k-1)_{r+1} + e^(k-1)_r) + gamma_4 |Q^(k)_r|

(the knot difference, the subtraction, the product and the quotient: four
roundings).  The combination with the degree-(p - k) basis, whose values are
sums of positive terms built in ``p - k`` steps of at most five roundings,
adds ``gamma_(6(p-k)+1)`` of the span's scale of D^k, ``max_r |Q^(k)_r|``.
Both are taken over the whole span (``max_r e^(k)_r``), not weighted by the
basis at ``u``: the largest differenced control point is the derivative's
value somewhere on the span (at a span next to a cluster of knots D^k may
be 1e12 times larger at one end than at the other), and evaluation schemes
that do not difference the control points first (basis-function
derivatives, The NURBS Book A2.3; de Boor's triangle) round on that scale
at every parameter of the span.  So the bound of D^k is a sum over the
levels j <= k of the magnitude of the span's j-th differenced control
points times the remaining knot-difference factors: the derivative's
conditioning, not the curve's size.

For a rational curve the same recursion runs on the homogeneous points
``(w_r (P_r - c), w_r)``, giving ``A^(k)`` and ``w^(k)`` with their bounds,
followed by the quotient rule ``C^(k) = (A^(k) - sum_{j=1..k} binom(k, j)
w^(j) C^(k-j)) / w``, with the span's scales of ``A^(k)`` and ``w^(j)``; its
bound divides by ``w(u)`` (where the weights' range
enters: a span whose weights differ by 1e6 has derivative terms 1e6 times its
values) and adds ``gamma_(2k+1)`` of the magnitudes of the Leibniz terms.

D0 finally carries the absolute rounding of the coordinates' magnitude,
``u max_r |P_r|`` (adding the centre back, or evaluating about the origin,
rounds on that scale), so a curve far from the origin has a point bound of
ulps of its position but derivative bounds of its own size.

The first-order bound of one algorithm is multiplied by :data:`GROWTH` (a
degree-independent allowance for evaluation orders that are equally
accurate but round differently: de Boor's triangle, basis-function
derivatives, Boehm's differences), and the whole is
``GROWTH * (running bound)``.  Underflow adds :data:`ETA` per operation.

Examples
--------
>>> from splinecad import BSplineCurve
>>> c = BSplineCurve([[0.0], [1.0], [3.0]], [0, 0, 0, 1, 1, 1], 2)
>>> b = derivative_bounds(c, [0.25, 0.5], 2)
>>> b.shape
(2, 3)
>>> bool((b > 0).all() and (b < 1e-13).all())
True
>>> exact_derivatives(c, 0.5, 2)[:, 0].tolist()
[1.25, 3.0, 2.0]
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from splinecad import BSplineCurve

__all__ = ["derivative_bounds", "exact_derivatives", "GROWTH", "UNIT_ROUNDOFF",
           "relative_bounds", "span_index"]

FloatArray = NDArray[np.float64]
Side = Literal["right", "left"]

#: Unit roundoff of float64.
UNIT_ROUNDOFF = float(np.finfo(float).eps) / 2
_U = UNIT_ROUNDOFF

#: The smallest subnormal: the absolute error of one underflowing operation.
ETA = float(np.finfo(float).smallest_subnormal)

#: Allowance for evaluation orders that round differently from the analysed one
#: (de Boor's triangle, A2.3's basis-function derivatives, Boehm's differences of
#: poles): each has a first-order bound of the same terms with constants within a
#: factor of a few; 8 covers them (measured on the battery: ratios of splinecad's
#: and OCCT's errors against exact arithmetic to the analysed bound stay below 1).
GROWTH = 8.0


def _gamma(n: int | FloatArray) -> FloatArray:
    """Higham's gamma_n = n u / (1 - n u): the bound of n accumulated roundings."""
    n = np.asarray(n, dtype=np.float64)
    return np.asarray(n * _U / (1 - n * _U))


def _wrap(curve: BSplineCurve, u: FloatArray, side: Side) -> FloatArray:
    """Parameters of a closed curve wrapped into one period as the curve does."""
    return curve._wrap(np.asarray(u, dtype=np.float64), side)


def span_index(curve: BSplineCurve, u: ArrayLike, side: Side = "right") -> NDArray[np.intp]:
    """The index s of the non-empty span ``[t_s, t_{s+1}]`` that evaluates ``u`` from ``side``.

    As the curve evaluates: at an interior knot the span starting there
    (``"right"``) or ending there (``"left"``); at the domain's start always the
    first span and at its end the last one (a closed curve's seam wraps).

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0.0], [1.0], [3.0], [4.0]], [0, 0, 0, 1, 2, 2, 2], 2)
    >>> span_index(c, [0.0, 1.0, 2.0]).tolist(), span_index(c, [1.0], "left").tolist()
    ([2, 3, 3], [2])
    """
    x = np.asarray(u, dtype=np.float64)
    k = np.asarray(curve.knots)
    p, n = curve.degree, curve.n_control
    a, b = curve.domain
    if curve.is_periodic:
        x = _wrap(curve, x.reshape(-1), side).reshape(x.shape)
    use_left = (x >= b) if side == "right" else (x > a)
    s_right = np.searchsorted(k, x, side="right") - 1
    s_left = np.searchsorted(k, x, side="left") - 1
    s = np.where(use_left, s_left, s_right)
    return np.asarray(np.clip(s, p, n - 1), dtype=np.intp)


def _basis_rows(knots: FloatArray, p: int, s: NDArray[np.intp], x: FloatArray
                ) -> list[FloatArray]:
    """The NURBS Book A2.2 triangle, vectorized: ``rows[q][:, r] = N_{s-q+r, q}(x)``."""
    m = x.size
    rows = [np.ones((m, 1))]
    for j in range(1, p + 1):
        prev = rows[-1]
        row = np.zeros((m, j + 1))
        saved = np.zeros(m)
        for r in range(j):
            left = x - knots[s + 1 - j + r]
            right = knots[s + 1 + r] - x
            with np.errstate(divide="ignore", invalid="ignore"):
                temp = np.where(right + left != 0, prev[:, r] / (right + left), 0.0)
            row[:, r] = saved + right * temp
            saved = left * temp
        row[:, j] = saved
        rows.append(np.abs(row))  # |N| (extrapolation may give negative values)
    return rows


def _norm(x: FloatArray) -> FloatArray:
    """Euclidean norm along the last axis without overflow in the squares."""
    return np.asarray(np.hypot.reduce(x, axis=-1))


def _running(curve: BSplineCurve, x: FloatArray, s: NDArray[np.intp], n: int
             ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Per point: bounds of the errors and magnitudes of the (homogeneous) D^0..D^n.

    Returns ``(err, mag, val)`` of shape ``(m, n + 1, width)``: the running error
    bound, ``max_r |Q^(k)_r|`` and the value at ``u``, per coordinate (the last
    column is the weight of a rational curve).
    """
    p = curve.degree
    knots = np.asarray(curve.knots, dtype=np.float64)
    ctrl = np.asarray(curve.control_points, dtype=np.float64)
    idx = s[:, None] - p + np.arange(p + 1)[None, :]          # (m, p + 1)
    pts = ctrl[idx]                                           # (m, p + 1, dim)
    center = 0.5 * (pts.max(axis=1) + pts.min(axis=1))       # (m, dim)
    q = pts - center[:, None, :]
    if curve.weights is None:
        e = _U * np.abs(q)
    else:
        w = np.asarray(curve.weights, dtype=np.float64)[idx][:, :, None]
        q = np.concatenate([q * w, w], axis=2)
        e = np.concatenate([_gamma(2) * np.abs(q[:, :, :-1]), 0.0 * w], axis=2)
    rows = _basis_rows(knots, p, s, x)
    m, width = x.size, q.shape[2]
    err = np.zeros((m, n + 1, width))
    mag = np.zeros((m, n + 1, width))
    val = np.zeros((m, n + 1, width))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for k in range(min(n, p) + 1):
            if k > 0:
                r = np.arange(p - k + 1)
                h = knots[s[:, None] + r[None, :] + 1] - knots[s[:, None] - p + r[None, :] + k]
                f = np.where(h > 0, (p - k + 1) / h, 0.0)[:, :, None]
                q = f * (q[:, 1:] - q[:, :-1])
                e = f * (e[:, 1:] + e[:, :-1]) + _gamma(4) * np.abs(q) + 2 * ETA
            nk = rows[p - k][:, :, None]
            val[:, k] = (nk * q).sum(axis=1)
            # the span's natural scale of D^k: its largest differenced control point (the
            # derivative's value at some parameter of the span), not only those the basis
            # weighs at u -- evaluation schemes without differences (basis-function
            # derivatives, de Boor then differences) round on that scale everywhere
            mag[:, k] = np.abs(q).max(axis=1)
            err[:, k] = e.max(axis=1) + _gamma(6 * (p - k) + 1) * mag[:, k] + (
                p - k + 1) * ETA
    return err, mag, val


def derivative_bounds(curve: BSplineCurve, u: ArrayLike, n: int, side: Side = "right"
                      ) -> FloatArray:
    """Absolute error bounds of an accurate float64 evaluation of D0..Dn at ``u``.

    Parameters
    ----------
    curve : BSplineCurve
    u : array_like
        Parameters of any shape (a closed curve wraps them; an open curve's
        parameters outside the domain use the end spans, as extrapolation does).
    n : int
        Highest derivative order.
    side : {"right", "left"}
        Which limit at a knot, as in :meth:`BSplineCurve.derivatives`.

    Returns
    -------
    ndarray, shape ``u.shape + (n + 1,)``
        For each order k, a bound of the Euclidean distance between a correct
        float64 evaluation of D^k and its exact value (see the module
        docstring for the derivation).

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[1e6, 0.0], [1e6 + 1, 1.0], [1e6 + 2, 0.0]], [0, 0, 0, 1, 1, 1], 2)
    >>> b = derivative_bounds(c, 0.5, 2)
    >>> bool(b[0] > 1e-10 > 1e-13 > b[1])   # the point's bound is ulps of 1e6, D1's of 1
    True
    """
    if side not in ("right", "left"):
        raise ValueError(f"side must be 'right' or 'left', got {side!r}")
    n = int(n)
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    x0 = np.asarray(u, dtype=np.float64)
    shape = x0.shape
    x = x0.reshape(-1).copy()
    if curve.is_periodic:
        x = _wrap(curve, x, side)
    s = span_index(curve, x, side)
    err, mag, val = _running(curve, x, s, n)
    dim = curve.dim
    if curve.weights is None:
        out = _norm(err)
    else:
        out = _quotient_bounds(err, mag, val, dim, n)
    # D0: the absolute rounding of the coordinates' magnitude (the centre added back)
    ctrl = np.asarray(curve.control_points, dtype=np.float64)
    idx = s[:, None] - curve.degree + np.arange(curve.degree + 1)[None, :]
    absmag = _norm(np.abs(ctrl[idx]).max(axis=1))
    out[:, 0] += 2 * _U * absmag
    return np.asarray(GROWTH * out, dtype=np.float64).reshape(shape + (n + 1,))


def _quotient_bounds(err: FloatArray, mag: FloatArray, val: FloatArray, dim: int,
                     n: int) -> FloatArray:
    """Bounds of C^(k) = (A^(k) - sum_j binom(k, j) w^(j) C^(k-j)) / w from those of A, w."""
    m = err.shape[0]
    a_err, w_err = _norm(err[:, :, :dim]), err[:, :, dim]
    a_mag, w_mag = _norm(mag[:, :, :dim]), mag[:, :, dim]
    w_val = val[:, :, dim]
    w0 = np.maximum(w_val[:, 0], np.finfo(float).tiny)
    c_err = np.zeros((m, n + 1))
    c_mag = np.zeros((m, n + 1))   # bound of |C^(k)|
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(n + 1):
            terms = a_mag[:, k].copy()
            e = a_err[:, k].copy()
            for j in range(1, k + 1):
                b = math.comb(k, j)
                wj = w_mag[:, j]  # the span's scale of w^(j)
                terms += b * wj * c_mag[:, k - j]
                e += b * (wj * c_err[:, k - j] + w_err[:, j] * c_mag[:, k - j])
            c_mag[:, k] = terms / w0
            c_err[:, k] = (e + _gamma(2 * k + 1) * terms) / w0 + (
                w_err[:, 0] / w0 + _U) * c_mag[:, k]
    return c_err


def relative_bounds(curve: BSplineCurve, u: ArrayLike, n: int, scale: ArrayLike,
                    side: Side = "right") -> FloatArray:
    """:func:`derivative_bounds` divided by a per-order scale (``(n + 1,)``), for reports."""
    b = derivative_bounds(curve, u, n, side)
    return np.asarray(b / np.asarray(scale, dtype=np.float64), dtype=np.float64)


def exact_derivatives(curve: BSplineCurve, u: float, n: int, side: Side = "right",
                      dps: int | None = None) -> FloatArray:
    """D0..Dn of the same double data computed exactly, rounded once: ``(n + 1, dim)``.

    With ``dps=None`` (the default) in exact rational arithmetic
    (:mod:`validation.checks.exact`); with ``dps`` digits in mpmath (faster
    at high degree, exact to ``10**-dps`` relative).

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0.0], [1.0], [3.0]], [0, 0, 0, 1, 1, 1], 2)
    >>> exact_derivatives(c, 0.5, 1, dps=40)[:, 0].tolist()
    [1.25, 3.0]
    """
    from .checks.exact import exact_derivatives as _exact

    if dps is None:
        return _exact(curve, u, n, side)
    return _mp_derivatives(curve, u, n, side, int(dps))


def _mp_derivatives(curve: BSplineCurve, u: float, n: int, side: str, dps: int) -> FloatArray:
    import mpmath

    from .checks import exact

    ctx = mpmath.mp.clone()
    ctx.dps = dps
    conv = ctx.mpf
    # the rational algorithm is written over a field: mpmath numbers serve as well
    knots = [conv(float(x)) for x in curve.knots]
    ctrl = np.asarray(curve.control_points)
    w = curve.weights
    x = conv(float(u))
    p = curve.degree
    if w is None:
        pts = [[conv(float(v)) for v in row] for row in ctrl]
        ders = exact._polynomial_derivatives(knots, pts, p, x, n, side)  # type: ignore[arg-type]
    else:
        hom = [[conv(float(v)) * conv(float(wi)) for v in row] + [conv(float(wi))]
               for row, wi in zip(ctrl, w)]
        a = exact._polynomial_derivatives(knots, hom, p, x, n, side)  # type: ignore[arg-type]
        ders = []
        for k in range(n + 1):
            acc = a[k][:-1]
            for i in range(1, k + 1):
                acc = [y - math.comb(k, i) * a[i][-1] * z for y, z in zip(acc, ders[k - i])]
            ders.append([y / a[0][-1] for y in acc])
    return np.array([[float(v) for v in row] for row in ders], dtype=np.float64)
