"""Array-level B-spline algorithms behind BSplineCurve's operations, private.

All functions take and return plain float64 arrays; control points are in
homogeneous form (``P * w`` with ``w`` as the last column) for rational curves,
so every algorithm here is the non-rational one.
"""

from __future__ import annotations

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
    alpha = (u - knots[i]) / (knots[i + p] - knots[i])
    new_ctrl[i] = alpha[:, None] * ctrl[i] + (1.0 - alpha)[:, None] * ctrl[i - 1]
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
            alpha = (u - t[i]) / (t[i + p] - t[i])
            q = alpha * ctrl[i % n] + (1.0 - alpha) * ctrl[(i - 1) % n]
        else:
            q = ctrl[(i - 1) % n]
        out[i % (n + 1)] = q
    return out


def derivative_control_points(ctrl: FloatArray, knots: FloatArray, p: int) -> FloatArray:
    """Control points of the hodograph: p (P_{i+1} - P_i) / (t_{i+p+1} - t_{i+1}).

    Zero-length denominators (only possible at a knot of multiplicity p + 1,
    where the derivative has a jump) give zero, the value that does not change
    the derivative curve on any non-empty span.
    """
    dt = knots[p + 1: p + ctrl.shape[0]] - knots[1: ctrl.shape[0]]
    diff = np.diff(ctrl, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = p * diff / dt[:, None]
    q[dt == 0] = 0.0
    return q


def bezier_control_points(ctrl: FloatArray, knots: FloatArray, p: int,
                          ) -> tuple[list[FloatArray], FloatArray]:
    """Bezier control points of every non-empty span of a *clamped* curve.

    Returns the list of (p + 1, dim) arrays and the breakpoints.
    """
    interior, mults = np.unique(knots[p + 1: -p - 1], return_counts=True)
    c, t = ctrl, knots
    for u, m in zip(interior, mults):
        if m < p:
            c, t = insert_knot(c, t, p, float(u), p - int(m))
    n = c.shape[0]
    breaks = np.unique(t[p: n + 1])
    pieces = []
    for a in breaks[:-1]:
        k = int(np.searchsorted(t, a, side="right")) - 1
        pieces.append(c[k - p: k + 1].copy())
    return pieces, breaks

