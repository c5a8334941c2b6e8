"""Array-level B-spline algorithms behind BSplineCurve's operations, private.

All functions take and return plain float64 arrays; control points are in
homogeneous form (``P * w`` with ``w`` as the last column) for rational curves,
so every algorithm here is the non-rational one.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def insert_knot(ctrl: FloatArray, knots: FloatArray, p: int, u: float,
                times: int) -> tuple[FloatArray, FloatArray]:
    """Boehm's knot insertion, ``times`` copies of ``u`` (The NURBS Book A5.1).

    The caller checks that the final multiplicity is at most ``p + 1``.
    """
    for _ in range(times):
        ctrl, knots = _insert_once(ctrl, knots, p, u)
    return ctrl, knots


def _pair(num_a: Any, num_b: Any, den: Any) -> tuple[Any, Any]:
    """``(alpha, 1 - alpha)`` with ``alpha = num_a / den`` and ``num_a + num_b = den``.

    The smaller of the two comes from its own numerator and the other is 1 minus
    it: next to a knot ``1 - alpha`` rounded relative to 1 carried 16% error
    (6.8e-16), and a weight 1e14 times the other's moved a split closed curve by
    5.9e-4; the larger one as 1 minus the smaller keeps ``alpha x + (1 - alpha) x``
    equal to x as before (a constant curve stays constant).
    """
    a = num_a / den
    b = num_b / den
    small_a = a <= b
    return np.where(small_a, a, 1.0 - b), np.where(small_a, 1.0 - a, b)


def _insert_once(ctrl: FloatArray, knots: FloatArray, p: int,
                 u: float) -> tuple[FloatArray, FloatArray]:
    n = ctrl.shape[0]
    k = int(np.searchsorted(knots, u, side="right")) - 1
    s = int(np.count_nonzero(knots == u))
    new_knots = np.insert(knots, k + 1, u)
    if s >= p:
        # the curve passes through ctrl[k - p]; duplicating it adds a C^-1 knot
        new_ctrl = np.insert(ctrl, k - p, ctrl[k - p], axis=0)
        return new_ctrl, new_knots
    new_ctrl = np.empty((n + 1, ctrl.shape[1]))
    new_ctrl[: k - p + 1] = ctrl[: k - p + 1]
    new_ctrl[k - s + 1:] = ctrl[k - s:]
    i = np.arange(k - p + 1, k - s + 1)
    alpha, beta = _pair((u - knots[i]), (knots[i + p] - u), knots[i + p] - knots[i])
    mix = alpha[:, None] * ctrl[i] + beta[:, None] * ctrl[i - 1]
    # a coordinate equal at both points stays exactly that value (alpha x + beta x can be
    # an ulp off: a constant curve became non-constant and its inserted knot not removable)
    new_ctrl[i] = np.where(ctrl[i] == ctrl[i - 1], ctrl[i], mix)
    return new_ctrl, new_knots


def periodic_insert_once(ctrl: FloatArray, ext_knots: FloatArray, p: int, n: int,
                         u: float) -> FloatArray:
    """Boehm insertion into a closed curve, one knot per period.

    ``ctrl`` holds the ``n`` cyclic control points, ``ext_knots`` the extended
    flat knots (see :func:`splinecad.knots.periodic_extension`), and ``u`` lies
    in ``[ext_knots[p], ext_knots[n + p])``.  Returns the ``n + 1`` cyclic
    control points of the same curve on the knots with ``u`` inserted, paired
    with the period knots as :meth:`BSplineCurve.closed` pairs them.
    """
    t = ext_knots
    k = int(np.searchsorted(t, u, side="right")) - 1
    s = int(np.count_nonzero(t == u))
    out = np.empty((n + 1, ctrl.shape[1]))
    for i in range(k - p, k - p + n + 1):
        if i <= k - p:
            q = ctrl[i % n]
        elif i <= k - s:
            al, be = _pair(u - t[i], t[i + p] - u, t[i + p] - t[i])  # see _pair
            q = np.where(ctrl[i % n] == ctrl[(i - 1) % n], ctrl[i % n],
                         al * ctrl[i % n] + be * ctrl[(i - 1) % n])
        else:
            q = ctrl[(i - 1) % n]
        out[i % (n + 1)] = q
    return out


def derivative_control_points(ctrl: FloatArray, knots: FloatArray, p: int) -> FloatArray:
    """Control points of the hodograph: p (P_{i+1} - P_i) / (t_{i+p+1} - t_{i+1}).

    Zero-length denominators (only possible at a knot of multiplicity p + 1,
    where the derivative has a jump) give zero, the value that does not change
    the derivative curve on any non-empty span.  Differences of opposite huge
    coordinates that overflow are taken of the halves (exact) instead; what
    remains non-finite is a hodograph beyond the float range.
    """
    dt = knots[p + 1: p + ctrl.shape[0]] - knots[1: ctrl.shape[0]]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        diff = np.diff(ctrl, axis=0)
        q = p * diff / dt[:, None]
        if not np.isfinite(q[dt > 0]).all():
            half = ctrl[1:] * 0.5 - ctrl[:-1] * 0.5
            redo = ~np.isfinite(q)
            q[redo] = ((half / dt[:, None]) * (2.0 * p))[redo]
    q[dt == 0] = 0.0
    return q


#: Spans per chunk of the vectorized Bezier extraction (bounds its temporary arrays).
_CHUNK_ELEMENTS = 1 << 21


def bezier_pieces(ctrl: FloatArray, knots: FloatArray, p: int) -> tuple[FloatArray, FloatArray]:
    """Bezier control points of every non-empty span of a *clamped* curve, vectorized.

    Point j of the piece on ``[a, b]`` is the blossom ``f(a^(p-j), b^j)``.  Two
    de Boor triangles per span give them in O(p^2): the first (argument ``a``)
    yields ``E_m = f(a^m, t_k+1, ..., t_k+p-m)``; these are the control points of
    the same piece on the knots ``a^p, t_k+1, ..., t_k+p``, and the second
    triangle (argument ``b``) on them yields ``f(b^j, a^(p-j))`` on its left
    edge.  Every step is a convex combination.  Neighbouring pieces share their
    common end point exactly where the curve is continuous.  Returns the
    (S, p + 1, dim) pieces and the S + 1 breakpoints.
    """
    n = ctrl.shape[0]
    dom = knots[p: n + 1]
    starts = np.flatnonzero(np.diff(dom) > 0) + p        # span index k, knots[k] < knots[k+1]
    breaks = np.concatenate([knots[starts], knots[[n]]])
    n_span, dim = starts.size, ctrl.shape[1]
    out = np.empty((n_span, p + 1, dim))
    loc = np.arange(p + 1)
    chunk = max(1, _CHUNK_ELEMENTS // ((p + 1) * dim))
    for lo in range(0, n_span, chunk):
        k = starts[lo: lo + chunk]
        a, b = knots[k][:, None], knots[k + 1][:, None]
        t = knots[k[:, None] - p + np.arange(2 * p + 1)]     # t[:, l] = knots[k - p + l]
        d = ctrl[k[:, None] - p + loc]                        # (S, p + 1, dim), a copy
        e = np.empty_like(d)
        e[:, p] = d[:, p]                                     # F_i' = E_(p - i'), E_0 = P_k
        for r in range(1, p + 1):
            ll = loc[r:]
            alpha, beta = _pair(a - t[:, ll], t[:, ll + p + 1 - r] - a,
                                t[:, ll + p + 1 - r] - t[:, ll])
            d[:, r:] = beta[..., None] * d[:, r - 1: p] + alpha[..., None] * d[:, r:]
            e[:, p - r] = d[:, p]
        # second triangle: knots s_1..s_p = a, s_(p+1)..s_2p = knots[k+1 .. k+p]
        s_hi = t[:, p + 1:]                                   # s_(p+1+m) = t[:, p + 1 + m]
        out_c = out[lo: lo + chunk]
        out_c[:, 0] = e[:, 0]
        for r in range(1, p + 1):
            ii = loc[r:]                                      # i' = r .. p
            alpha, beta = _pair(b - a, s_hi[:, ii - r] - b, s_hi[:, ii - r] - a)
            e[:, r:] = beta[..., None] * e[:, r - 1: p] + alpha[..., None] * e[:, r:]
            out_c[:, r] = e[:, r]
    if n_span > 1:
        # interior breakpoints of multiplicity <= p: the curve is continuous there
        mult = np.searchsorted(knots, breaks[1:-1], side="right") - np.searchsorted(
            knots, breaks[1:-1], side="left")
        joined = np.flatnonzero(mult <= p)
        out[joined + 1, 0] = out[joined, p]
    return out, breaks


def bezier_control_points(ctrl: FloatArray, knots: FloatArray, p: int,
                          ) -> tuple[list[FloatArray], FloatArray]:
    """Bezier control points of every non-empty span of a *clamped* curve, as a list.

    The list form of :func:`bezier_pieces`: the (p + 1, dim) arrays and the breakpoints.
    """
    pieces, breaks = bezier_pieces(ctrl, knots, p)
    return list(pieces), breaks
