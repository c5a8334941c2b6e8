"""Evaluation and derivatives 0..3 against OCCT and against scipy's BSpline."""

from __future__ import annotations

from math import comb
from typing import Any

import numpy as np

from .. import occt
from .base import TOL, CheckResult, Context, FloatArray, not_applicable, relative_errors, result

ORDERS = 3


def _versus_occt(ctx: Context, name: str, quantity: str, groups: list[tuple[FloatArray, str]]
                 ) -> CheckResult:
    """Compare D0..D3 with OCCT on each (parameters, side) group.

    Where OCCT disagrees beyond the tolerance, scipy's BSpline (an oracle
    independent of both) decides: if splinecad agrees with scipy and OCCT does
    not, the figure is splinecad's error vs scipy and OCCT's is reported as an
    OCCT discrepancy (at high degree OCCT's evaluation loses accuracy; an
    exact rational-arithmetic de Boor confirmed splinecad to 1e-17 there).
    """
    c = ctx.curve
    worst_occ = np.zeros(ORDERS + 1)
    worst_sci = np.zeros(ORDERS + 1)
    occ_vs_sci = np.zeros(ORDERS + 1)
    count = 0
    for u, side in groups:
        if u.size == 0:
            continue
        mine = c.derivatives(u, ORDERS, side=side)  # type: ignore[arg-type]
        ref = occt.derivatives(ctx.occ, u, side=side)
        e = relative_errors(ctx, mine, ref)
        worst_occ = np.maximum(worst_occ, e)
        count += u.size
        if e.max() > TOL:
            sci = scipy_derivatives(ctx, u, side)
            worst_sci = np.maximum(worst_sci, relative_errors(ctx, mine, sci))
            occ_vs_sci = np.maximum(occ_vs_sci, relative_errors(ctx, ref[..., : c.dim], sci))
    k = int(np.argmax(worst_occ))
    per = ", ".join(f"{x:.1e}" for x in worst_occ)
    if worst_occ.max() > TOL and worst_sci.max() <= TOL and occ_vs_sci.max() > TOL:
        res = result(name, float(worst_sci.max()), quantity.replace("OCCT", "scipy (OCCT off)"),
                     count=count, detail=f"vs OCCT per order {per}; vs scipy"
                     f" {worst_sci.max():.1e}")
        res.occt_discrepancy = (f"OCCT's D{k} differs from splinecad and scipy by"
                                f" {worst_occ[k]:.3e} (relative) at degree {c.degree}")
        res.occt_figure = float(worst_occ.max())
        return res
    return result(name, float(worst_occ.max()), quantity, count=count,
                  detail=f"worst order D{k}; per order {per}")


def eval_random(ctx: Context) -> CheckResult:
    """splinecad D0..D3 vs OCCT D0..D3 at random parameters."""
    name = "eval-random"
    if ctx.occ is None:
        return not_applicable(name, str(ctx.occ_reason))
    return _versus_occt(ctx, name, "max relative error of D0..D3 vs OCCT",
                        [(ctx.random_parameters(name), "right")])


def knot_parameters(ctx: Context) -> tuple[FloatArray, FloatArray]:
    """Parameters for right limits and for left limits: every knot in the domain, both ends."""
    d = ctx.knot_values()
    right = d[d < ctx.b]
    left = d[d > ctx.a]
    return right, left


def eval_knots(ctx: Context) -> CheckResult:
    """splinecad vs OCCT at every knot, right and left limits, and at both ends."""
    name = "eval-knots"
    if ctx.occ is None:
        return not_applicable(name, str(ctx.occ_reason))
    right, left = knot_parameters(ctx)
    return _versus_occt(ctx, name, "max relative error of D0..D3 vs OCCT at knots (both limits)",
                        [(right, "right"), (left, "left")])


def scipy_derivatives(ctx: Context, u: FloatArray, side: str = "right") -> FloatArray:
    """D0..D3 from scipy's BSpline; left limits from the reversed curve's right limits."""
    from scipy.interpolate import BSpline

    c = ctx.curve
    p = c.degree
    knots = np.asarray(c.knots)
    ctrl = np.asarray(c.control_points)
    w = c.weights
    x = np.asarray(u, dtype=np.float64)
    sign: Any = np.ones(ORDERS + 1)
    if side == "left":  # C(u-) = R(a + b - u) with R the reversed curve, D^k times (-1)^k
        knots = (ctx.a + ctx.b) - knots[::-1]
        ctrl = ctrl[::-1]
        w = None if w is None else w[::-1]
        x = (ctx.a + ctx.b) - x
        sign = np.asarray((-1.0) ** np.arange(ORDERS + 1), dtype=np.float64)
    x = np.clip(x, knots[p], knots[-p - 1])
    if w is None:
        spl = BSpline(knots, ctrl, p, extrapolate=False)
        out = [spl(x)] + [spl(x, nu=k) if k <= p else np.zeros((x.size, c.dim))
                          for k in range(1, ORDERS + 1)]
        return np.stack(out, axis=1) * sign[None, :, None]
    hom = np.hstack([ctrl * w[:, None], w[:, None]])
    spl = BSpline(knots, hom, p, extrapolate=False)
    u = x
    a = [spl(u, nu=k) if k <= p else np.zeros((u.size, c.dim + 1)) for k in range(ORDERS + 1)]
    # quotient rule: C^(k) = (A^(k) - sum_{i=1..k} C(k,i) w^(i) C^(k-i)) / w
    pts: list[FloatArray] = []
    for k in range(ORDERS + 1):
        acc = a[k][:, :-1].copy()
        for i in range(1, k + 1):
            acc -= comb(k, i) * a[i][:, -1:] * pts[k - i]
        pts.append(acc / a[0][:, -1:])
    return np.stack(pts, axis=1) * sign[None, :, None]


def eval_scipy(ctx: Context) -> CheckResult:
    """splinecad D0..D3 vs scipy's BSpline (homogeneous + quotient rule when rational).

    An oracle independent of OCCT, so it covers the splinecad-only curves too
    (degree above 25, interior multiplicity degree + 1).
    """
    name = "eval-scipy"
    right, left = knot_parameters(ctx)
    errs: FloatArray = np.zeros(ORDERS + 1)
    count = 0
    for u, side in ((np.concatenate([right, ctx.random_parameters(name)]), "right"),
                    (left, "left")):
        mine = ctx.curve.derivatives(u, ORDERS, side=side)  # type: ignore[arg-type]
        errs = np.maximum(errs, relative_errors(ctx, mine, scipy_derivatives(ctx, u, side)))
        count += u.size
    quantity = "max relative error of D0..D3 vs scipy BSpline (random, knots both sides)"
    if errs.max() > TOL and ctx.occ is not None:
        # a second opinion: where splinecad agrees with OCCT and scipy agrees with neither,
        # scipy is the one off (its derivatives lose accuracy at nearly coincident knots)
        u = np.concatenate([right, ctx.random_parameters(name)])
        mine = ctx.curve.derivatives(u, ORDERS)
        ref = occt.derivatives(ctx.occ, u)
        occ_err = relative_errors(ctx, mine, ref)
        sci_vs_occ = relative_errors(ctx, scipy_derivatives(ctx, u), ref)
        if occ_err.max() <= TOL and sci_vs_occ.max() > TOL:
            return result(name, float(occ_err.max()), quantity.replace(
                "vs scipy BSpline", "vs OCCT (scipy off)"), count=count,
                detail=f"scipy differs from splinecad and OCCT by {errs.max():.1e}"
                       f" (D{int(np.argmax(errs))}); splinecad vs OCCT {occ_err.max():.1e}")
    return result(name, float(errs.max()), quantity, count=count,
                  detail=f"worst order D{int(np.argmax(errs))}")
