"""Continuity at every knot: measured jumps vs C^(p - m), and OCCT's Continuity()/IsCN.

At each interior knot (and at a closed curve's seam) the jumps between the
left and right limits of the derivatives of orders 0..p are measured,
relative to each order's magnitude on the curve.  The measured continuity is
the largest k whose jumps of orders 0..k are all within the tolerance; the
seed's rule guarantees at least C^(p - m) at a knot of multiplicity m.

OCCT reports one continuity for the whole curve.  Where OCCT claims more than
was measured (its ``Continuity()`` ignores a periodic curve's seam), or its
``IsCN(n)`` disagrees with the multiplicities, that is an OCCT discrepancy,
reported with the measured jump, not a splinecad failure.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import occt
from .base import TOL, CheckResult, Context, FloatArray, not_applicable, result, skipped


def knot_jumps(ctx: Context) -> tuple[FloatArray, Any, Any, FloatArray]:
    """(knots, multiplicities, jumps (n_knots, p + 1), measured C^k per knot)."""
    c = ctx.curve
    p = c.degree
    u, m = ctx.interior_knots()
    mags = ctx.magnitudes(p)
    if u.size == 0:
        return u, m, np.zeros((0, p + 1)), np.zeros(0)
    left_u = u.copy()
    if c.is_periodic:
        left_u[0] = ctx.b  # the seam from the left is the end of the period
    left = c.derivatives(left_u, p, side="left")
    right = c.derivatives(u, p, side="right")
    jumps = np.linalg.norm(left - right, axis=-1) / mags
    ok = jumps <= TOL
    measured = np.where(ok.all(axis=1), p, np.argmin(ok, axis=1) - 1).astype(np.float64)
    return u, m, jumps, measured


def _occ_expected(p: int, mults: FloatArray, periodic: bool) -> float:
    """What OCCT's Continuity() returns by its documented rule (seam ignored)."""
    inner = mults[1:] if periodic else mults
    if inner.size == 0:
        return math.inf
    return float(min(p - int(inner.max()), 3))


def continuity(ctx: Context) -> CheckResult:
    """Measured continuity at each knot >= C^(p - m); OCCT's claims vs the measurement."""
    name = "continuity"
    c = ctx.curve
    p = c.degree
    u, m, jumps, measured = knot_jumps(ctx)
    if u.size == 0:
        return not_applicable(name, "no interior knots (a single polynomial piece)")
    expected = p - m
    # worst jump among the orders that must be continuous at each knot
    worst = 0.0
    where = ""
    for i in range(u.size):
        e = int(expected[i])
        if e >= 0:
            j = float(jumps[i, : e + 1].max())
            if j > worst:
                worst, where = j, f"u = {u[i]:.17g} (multiplicity {int(m[i])})"
    low = [i for i in range(u.size) if measured[i] < expected[i]]
    detail = (f"{u.size} knots; measured C^k = expected everywhere" if not low else
              f"{len(low)} knot(s) below C^(p-m), first at u = {u[low[0]]:.17g}")
    if where:
        detail += f"; worst jump at {where}"
    res = result(name, worst, "max relative jump of the derivatives that must be continuous",
                 count=u.size, detail=detail)
    if low:
        res.status = "fail"
    _occt_continuity(ctx, res, u, m, jumps, measured)
    return res


def _occt_continuity(ctx: Context, res: CheckResult, u: FloatArray, m: FloatArray,
                     jumps: FloatArray, measured: FloatArray) -> None:
    if ctx.occ is None:
        res.detail += f"; OCCT comparison n/a ({ctx.occ_reason})"
        return
    c = ctx.curve
    p = c.degree
    reported = occt.continuity(ctx.occ)
    # what the curve is, knot by knot: the measured order, but never below C^(p-m), which
    # holds mathematically (a measurement below it is splinecad's failure, reported above,
    # not OCCT's); the seam of a closed curve is included
    true_global = float(np.maximum(measured, p - m).min())
    guaranteed = float((p - m).min())
    res.extra["occt_continuity"] = str(reported)
    res.extra["measured_global"] = true_global
    problems = []
    expected_rule = _occ_expected(p, m, c.is_periodic)
    claims = reported if reported < 3 else (math.inf if reported == math.inf else 3.0)
    if claims > true_global and not (claims == 3.0 and true_global >= 3):
        k = int(true_global) + 1  # first order that jumps
        i = int(np.argmax(jumps[:, k])) if k <= p else 0
        jump = float(jumps[i, k]) if k <= p else 0.0
        label = "CN" if reported == math.inf else f"C{int(reported)}"
        problems.append(f"Continuity() = {label} but D{k} jumps by {jump:.3e} (relative)"
                        f" at u = {u[i]:.17g}" + (" (the seam)" if c.is_periodic and i == 0
                                                  else ""))
        res.occt_figure = jump
    elif reported != expected_rule:
        problems.append(f"Continuity() = {reported} differs from its rule ({expected_rule})")
    bad_cn = []
    for n in range(0, p + 2):
        says = occt.is_cn(ctx.occ, n)
        if says and n > true_global and true_global < p:
            bad_cn.append(f"IsCN({n}) = True")
        elif not says and n <= guaranteed:
            bad_cn.append(f"IsCN({n}) = False")
    if bad_cn:
        problems.append(", ".join(bad_cn) + f" (measured C{int(true_global)})")
        if res.occt_figure is None:
            k = int(true_global) + 1
            res.occt_figure = float(jumps[:, k].max()) if k <= p else 0.0
    if problems:
        res.occt_discrepancy = "; ".join(problems)


def continuity_api(ctx: Context) -> CheckResult:
    """splinecad.continuity.continuity_at at every knot vs the measured jumps."""
    name = "continuity-api"
    try:
        from splinecad.continuity import continuity_at
    except ImportError:
        return skipped(name, "not available yet: splinecad.continuity")
    c = ctx.curve
    p = c.degree
    u, m, jumps, measured = knot_jumps(ctx)
    if u.size == 0:
        return not_applicable(name, "no interior knots")
    wrong = []
    worst = 0.0
    for i in range(u.size):
        got = continuity_at(c, float(u[i])).parametric
        got_k = p if got == math.inf or got > p else int(got)
        expect = p - int(m[i])
        if got_k < expect:
            wrong.append(f"u = {u[i]:.6g}: C{got_k} < guaranteed C{expect}")
        elif got_k > measured[i] and got_k <= p:
            # claims continuity of an order whose measured jump is clearly not rounding
            j = float(jumps[i, int(measured[i]) + 1])
            if j > 1e-6:
                wrong.append(f"u = {u[i]:.6g}: C{got_k} but D{int(measured[i]) + 1} jumps {j:.1e}")
        worst = max(worst, float(jumps[i, : max(expect, 0) + 1].max()) if expect >= 0 else 0.0)
    res = result(name, float(len(wrong)), "knots where continuity_at disagrees", tol=0,
                 count=u.size, detail="; ".join(wrong[:3]) or f"agrees at all {u.size} knots")
    return res
