"""Evaluation and derivatives 0..3 against OCCT and against scipy's BSpline."""

from __future__ import annotations

from math import comb
from typing import Any

import numpy as np

from .. import occt
from .base import TOL, CheckResult, Context, FloatArray, not_applicable, relative_errors, result
from .exact import exact_derivatives

ORDERS = 3


def _per_sample(ctx: Context, mine: FloatArray, ref: FloatArray) -> FloatArray:
    """Per sample: the worst relative error over the orders."""
    d = mine.shape[2]
    diff = np.linalg.norm(mine - ref[..., :d], axis=-1) / ctx.magnitudes(mine.shape[1] - 1)
    return np.asarray(diff.max(axis=1))


def exact_arbiter(ctx: Context, u: FloatArray, side: str, mine: FloatArray,
                  other: FloatArray, n_points: int = 3) -> tuple[float, float]:
    """At the worst disagreements: (splinecad vs exact, other vs exact), relative."""
    worst = np.argsort(_per_sample(ctx, mine, other))[::-1][:n_points]
    exact = np.stack([exact_derivatives(ctx.curve, float(u[i]), ORDERS, side) for i in worst])
    e_mine = relative_errors(ctx, mine[worst], exact)
    e_other = relative_errors(ctx, other[worst][..., : ctx.curve.dim], exact)
    return float(e_mine.max()), float(e_other.max())


def _versus_occt(ctx: Context, name: str, quantity: str, groups: list[tuple[FloatArray, str]]
                 ) -> CheckResult:
    """Compare D0..D3 with OCCT on each (parameters, side) group.

    Where OCCT disagrees beyond the tolerance, exact rational arithmetic
    (:mod:`validation.checks.exact`) at the worst parameters decides: if
    splinecad agrees with the exact values and OCCT does not, OCCT's error is
    reported as an OCCT discrepancy and the figure is splinecad's error vs
    the exact values; otherwise the check fails with both figures.
    """
    c = ctx.curve
    worst_occ = np.zeros(ORDERS + 1)
    exact_mine, exact_occ = 0.0, 0.0
    arbitrated = False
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
            em, eo = exact_arbiter(ctx, u, side, mine, ref)
            exact_mine, exact_occ = max(exact_mine, em), max(exact_occ, eo)
            arbitrated = True
    k = int(np.argmax(worst_occ))
    per = ", ".join(f"{x:.1e}" for x in worst_occ)
    if not arbitrated:
        return result(name, float(worst_occ.max()), quantity, count=count,
                      detail=f"worst order D{k}; per order {per}")
    exact_note = (f"exact arithmetic at the worst points: splinecad {exact_mine:.1e},"
                  f" OCCT {exact_occ:.1e}")
    if exact_mine <= TOL < exact_occ:
        res = result(name, exact_mine, quantity.replace("vs OCCT", "vs exact (OCCT off)"),
                     count=count, detail=f"vs OCCT per order {per}; {exact_note}")
        res.occt_discrepancy = (f"OCCT's D{k} is off by {worst_occ[k]:.3e} (relative) at"
                                f" degree {c.degree}; {exact_note}")
        res.occt_figure = float(worst_occ.max())
        return res
    if exact_mine <= TOL:
        # both are within the tolerance of the exact values, so they may differ from
        # each other by up to twice it: splinecad is judged against the exact oracle
        return result(name, exact_mine, quantity.replace("vs OCCT", "vs exact"), count=count,
                      detail=f"vs OCCT per order {per} (both within tolerance of exact);"
                             f" {exact_note}")
    res = result(name, float(worst_occ.max()), quantity, count=count,
                 detail=f"worst order D{k}; per order {per}; {exact_note}")
    return res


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
    em, es = 0.0, 0.0
    arbitrated = False
    for u, side in ((np.concatenate([right, ctx.random_parameters(name)]), "right"),
                    (left, "left")):
        if u.size == 0:
            continue
        mine = ctx.curve.derivatives(u, ORDERS, side=side)  # type: ignore[arg-type]
        ref = scipy_derivatives(ctx, u, side)
        e = relative_errors(ctx, mine, ref)
        if e.max() > TOL:
            m1, m2 = exact_arbiter(ctx, u, side, mine, ref)
            em, es, arbitrated = max(em, m1), max(es, m2), True
        errs = np.maximum(errs, e)
        count += u.size
    quantity = "max relative error of D0..D3 vs scipy BSpline (random, knots both sides)"
    if arbitrated:
        note = f"exact arithmetic at the worst points: splinecad {em:.1e}, scipy {es:.1e}"
        if em <= TOL:  # splinecad agrees with the exact values (scipy may or may not)
            off = " (scipy off)" if es > TOL else ""
            return result(name, em, quantity.replace("vs scipy BSpline", f"vs exact{off}"),
                          count=count, detail=f"scipy differs by {errs.max():.1e}; {note}")
        return result(name, float(errs.max()), quantity, count=count,
                      detail=f"worst order D{int(np.argmax(errs))}; {note}")
    return result(name, float(errs.max()), quantity, count=count,
                  detail=f"worst order D{int(np.argmax(errs))}")
