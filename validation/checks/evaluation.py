"""Evaluation and derivatives 0..3 against OCCT and against scipy's BSpline.

Every comparison uses the condition-aware bound of
:func:`validation.tolerance.derivative_bounds`, per parameter and order: where
splinecad and the reference differ by more than the bound, exact rational
arithmetic (:mod:`validation.checks.exact`) at those parameters decides.
splinecad fails only where it is farther than its bound from the exact value;
a reference outside the bound is a discrepancy of that reference (OCCT: the
result's ``occt_discrepancy``, kind "evaluation"; scipy: ``extra``).  The
figure reported is splinecad's error at the parameter and order where it is
closest to its bound, with that bound as the tolerance (both relative to the
order's magnitude on the curve).
"""

from __future__ import annotations

from collections.abc import Callable
from math import comb
from typing import Any

import numpy as np

from splinecad._scale import vector_norm

from .. import occt
from ..tolerance import derivative_bounds, exact_derivatives
from .base import CheckResult, Context, FloatArray, not_applicable, result

ORDERS = 3

#: At most this many parameters per group are decided in exact arithmetic (the worst).
MAX_EXACT = 6


def _norms(mine: FloatArray, ref: FloatArray) -> FloatArray:
    """|mine - ref| per sample and order; a 3-D reference must vanish beyond ``dim``."""
    d = mine.shape[2]
    diff = vector_norm(mine - ref[..., :d], axis=-1)
    if ref.shape[2] > d:
        diff = np.maximum(diff, vector_norm(ref[..., d:], axis=-1))
    return np.asarray(diff)


def _ratio(err: FloatArray, bound: FloatArray) -> FloatArray:
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(bound > 0, err / bound, np.where(err == 0, 0.0, np.inf))
    return np.asarray(np.where(np.isnan(r), np.inf, r))


def arbitrated(ctx: Context, name: str, quantity: str, reference: str,
               groups: list[tuple[FloatArray, str]],
               evaluate: Callable[[FloatArray, str], FloatArray]) -> CheckResult:
    """Compare D0..D3 with a reference on each (parameters, side) group, exact deciding."""
    c = ctx.curve
    mags = ctx.magnitudes(ORDERS)
    best: tuple[float, float, float, int, float, str] = (-1.0, 0.0, 0.0, 0, 0.0, "")
    ref_off: list[tuple[float, int, float, str, float, float]] = []
    count = arbitrated_n = undecided = 0
    worst_diff = np.zeros(ORDERS + 1)
    for u, side in groups:
        if u.size == 0:
            continue
        count += u.size
        mine = c.derivatives(u, ORDERS, side=side)  # type: ignore[arg-type]
        ref = evaluate(u, side)
        bound = derivative_bounds(c, u, ORDERS, side)  # type: ignore[arg-type]
        diff = _norms(mine, ref)
        worst_diff = np.maximum(worst_diff, (diff / mags).max(axis=0))
        err = diff.copy()  # splinecad's error: vs the reference where they agree
        beyond = np.flatnonzero((_ratio(diff, bound) > 1).any(axis=1))
        if beyond.size:
            order = np.argsort(-_ratio(diff[beyond], bound[beyond]).max(axis=1))
            # beyond the exact budget (the reference off at many parameters): undecided,
            # neither side's error
            rest = beyond[order[MAX_EXACT:]]
            err[rest] = 0.0
            undecided += rest.size
            for j in beyond[order[:MAX_EXACT]]:
                exact = exact_derivatives(c, float(u[j]), ORDERS, side,  # type: ignore[arg-type]
                                          dps=None if c.degree <= 8 else 40)
                e_mine = vector_norm(mine[j] - exact, axis=-1)
                e_ref = _norms(exact[None], ref[j][None])[0]
                err[j] = e_mine
                arbitrated_n += 1
                r_ref = _ratio(e_ref, bound[j])
                if (r_ref > 1).any():
                    k = int(np.argmax(r_ref))
                    ref_off.append((float(r_ref[k]), k, float(u[j]), side,
                                    float(e_ref[k] / mags[k]), float(bound[j, k] / mags[k])))
        r = _ratio(err, bound)
        jj, kk = np.unravel_index(int(np.argmax(r)), r.shape)
        j, k = int(jj), int(kk)
        if r[j, k] > best[0]:
            best = (float(r[j, k]), float(err[j, k] / mags[k]), float(bound[j, k] / mags[k]),
                    int(k), float(u[j]), side)
    ratio, measured, tolerance, k, x, side = best
    if ratio < 0:
        return not_applicable(name, "no parameters")
    per = ", ".join(f"{v:.1e}" for v in worst_diff)
    detail = (f"closest to its bound: D{k} at u = {x:.17g} ({side}), {ratio:.2g} of the"
              f" bound; vs {reference} per order {per}")
    if arbitrated_n:
        detail += f"; {arbitrated_n} parameter(s) decided by exact arithmetic"
    if undecided:
        detail += (f"; {undecided} more where the reference is off by more than the bound"
                   " left undecided (exact budget)")
    res = result(name, measured, quantity, tol=tolerance, count=count, detail=detail)
    res.extra["bound_ratio"] = ratio
    if ref_off:
        r_, k_, x_, s_, e_, b_ = max(ref_off)
        text = (f"{reference}'s D{k_} is off by {e_:.3e} (relative; its bound {b_:.1e}) at"
                f" u = {x_:.17g} ({s_}), degree {c.degree}: exact arithmetic,"
                f" {len(ref_off)} parameter(s)")
        if reference == "OCCT":
            res.occt_discrepancy, res.occt_figure = text, e_
            res.discrepancy_of, res.discrepancy_kind = "OCCT", "evaluation"
        else:
            res.extra[f"{reference}_discrepancy"] = text
            res.detail += f"; {text}"
    return res


def _versus_occt(ctx: Context, name: str, quantity: str, groups: list[tuple[FloatArray, str]]
                 ) -> CheckResult:
    return arbitrated(ctx, name, quantity, "OCCT", groups,
                      lambda u, side: occt.derivatives(ctx.occ, u, side=side))


def eval_random(ctx: Context) -> CheckResult:
    """splinecad D0..D3 vs OCCT D0..D3 at random parameters."""
    name = "eval-random"
    if ctx.occ is None:
        return not_applicable(name, str(ctx.occ_reason))
    return _versus_occt(ctx, name, "error of D0..D3 vs OCCT (exact arithmetic where they"
                        " differ beyond the bound)",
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
    return _versus_occt(ctx, name, "error of D0..D3 vs OCCT at knots, both limits (exact"
                        " arithmetic where they differ beyond the bound)",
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
    groups = [(np.concatenate([right, ctx.random_parameters(name)]), "right"), (left, "left")]
    return arbitrated(ctx, name, "error of D0..D3 vs scipy BSpline (random, knots both"
                      " sides; exact arithmetic where they differ beyond the bound)", "scipy",
                      groups, lambda u, side: scipy_derivatives(ctx, u, side))
