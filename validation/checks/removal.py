"""Knot removal vs OCCT's RemoveKnot: the same success, the same poles, the geometry kept.

At (up to :data:`MAX_KNOTS` of) the case's knots, each removed as many times as
:func:`splinecad.continuity.continuity_at` finds removable: splinecad's
:meth:`~splinecad.BSplineCurve.remove_knot` and OCCT's ``RemoveKnot`` (the same
tolerance, converted to OCCT's absolute one) must both succeed and give the
same knots, poles and weights -- up to twice the tolerance, since each is a
removal within it (A5.8 keeps one of the two solutions where they meet, OCCT
averages them) --
and splinecad's result must stay within that deviation of the input curve
(plus both curves' condition-aware point bounds).  A case without a
removable knot gets one: a knot is inserted and removed again, which must give
the input back.  Where OCCT refuses or its poles differ, exact arithmetic
(:func:`validation.checks.exact.exact_removal`) and the geometry decide.
"""

from __future__ import annotations

import math

import numpy as np

from splinecad import BSplineCurve
from splinecad._scale import vector_norm
from splinecad.continuity import DEFAULT_TOL, continuity_at
from splinecad.errors import SplineError

from .. import occt
from ..tolerance import derivative_bounds
from .base import CheckResult, Context, result
from .continuity import BORDERLINE, knot_continuity
from .exact import exact_removal
from .operations import representation_difference

#: At most this many knots per case are removed.
MAX_KNOTS = 6

_U = float(np.finfo(float).eps) / 2


def _geometry_ratio(ctx: Context, before: BSplineCurve, after: BSplineCurve,
                    allowed: float) -> tuple[float, float, float]:
    """(ratio to its bound, relative change, relative bound) of ``after`` vs ``before``."""
    u = np.concatenate([ctx.random_parameters("remove-knot", 40), ctx.knot_values()])
    u = u[u < ctx.b]
    change = vector_norm(before(u) - after(u)[:, : before.dim], axis=-1)
    bound = (derivative_bounds(before, u, 0)[:, 0] + derivative_bounds(after, u, 0)[:, 0]
             + allowed * max(before.size, np.finfo(float).tiny))
    j = int(np.argmax(change / bound))
    return float(change[j] / bound[j]), float(change[j] / ctx.scale), float(bound[j] / ctx.scale)


def remove_knot(ctx: Context) -> CheckResult:
    """splinecad remove_knot vs OCCT RemoveKnot (same success and poles), geometry kept."""
    name = "remove-knot"
    c = ctx.curve
    tol = DEFAULT_TOL
    rng = ctx.rng(name)
    u, m, found = knot_continuity(ctx)
    tasks: list[tuple[BSplineCurve, float, int, str]] = []
    times = 0
    for i in rng.permutation(u.size):
        x, s = float(u[i]), int(m[i])
        if s > c.degree:  # a break: removable only if the pieces happen to meet
            continue
        t = found[i].removable
        if t:
            tasks.append((c, x, t, f"u = {x:.6g} x{t} (multiplicity {s})"))
        if len(tasks) >= MAX_KNOTS:
            break
    if not tasks:
        x = float(rng.uniform(ctx.a + 0.2 * ctx.length, ctx.b - 0.2 * ctx.length))
        times = int(rng.integers(1, c.degree + 1))
        try:
            refined = c.insert_knot(x, times)
        except SplineError as exc:
            return result(name, 0.0, "no knot to remove", tol=0.0, detail=f"insertion: {exc}")
        t = continuity_at(refined, x).removable
        tasks.append((refined, x, t, f"inserted u = {x:.6g} x{times}, removable {t} time(s)"))
    worst = (-1.0, 0.0, 0.0, "")
    details: list[str] = []
    off: list[str] = []
    for curve, x, t, label in tasks:
        if t == 0:  # an inserted knot whose rounding the removal amplifies past tol
            details.append(f"{label}: not removable within {tol:g} (its own rounding)")
            continue
        mine = curve.remove_knot(x, t)
        devs = exact_removal(curve, x, t) if t else []
        allowed = float(sum(devs)) + 16 * _U
        r, change, bound = _geometry_ratio(ctx, curve, mine, allowed)
        if r > worst[0]:
            worst = (r, change, bound, f"{label}: geometry change")
        if curve is not c and t == times:
            # inserted and removed again: the input is back, to the removal's tolerance
            # (the insertion's rounding, amplified by the extrapolations, is in the poles)
            back = representation_difference(ctx, mine, c)
            back_tol = tol * max(c.size, 1e-300) / ctx.scale + 64 * _U
            r = back / back_tol if math.isfinite(back) else math.inf
            if r > worst[0]:
                worst = (r, back, back_tol, f"{label}: poles vs the input")
        if ctx.occ is None or occt.limitation(curve) is not None:
            details.append(f"{label}: OCCT n/a")
            continue
        try:
            ref = occt.remove_knot(curve, x, t, tol)
        except SplineError as exc:
            off.append(f"{label}: OCCT's RemoveKnot failed ({exc})")
            continue
        if ref is None:
            ok_exact = all(d <= tol * (1 + BORDERLINE) for d in devs)
            if ok_exact:
                off.append(f"{label}: RemoveKnot refuses; exact arithmetic removes it {t}"
                           f" time(s) within {tol:g} (deviations up to {max(devs):.1e})")
            else:
                worst = (math.inf, math.inf, 0.0, f"{label}: exact arithmetic refuses")
            continue
        rep = representation_difference(ctx, mine, ref)
        # both are removals within tol of the curve: their poles may differ by 2 tol
        pole_tol = 2 * tol * max(c.size, 1e-300) / ctx.scale + 64 * _U
        r = rep / pole_tol if math.isfinite(rep) else math.inf
        if r <= 1 or not math.isfinite(rep):
            if r > worst[0] and math.isfinite(rep):
                worst = (r, rep, pole_tol, f"{label}: poles vs OCCT")
            if not math.isfinite(rep):
                details.append(f"{label}: OCCT's result has another form")
            continue
        # the poles differ: whose result keeps the curve?
        r_occ, ch_occ, b_occ = _geometry_ratio(ctx, curve, ref, tol)
        if r_occ > 1:
            off.append(f"{label}: RemoveKnot moved the curve by {ch_occ:.2e} (bound"
                       f" {b_occ:.1e}); splinecad's poles differ from OCCT's by {rep:.1e}")
        else:
            details.append(f"{label}: poles differ from OCCT's by {rep:.1e} (tolerance"
                           f" {pole_tol:.1e}), both keep the curve")
    ratio, measured, tolerance, where = worst
    if ratio < 0:
        return result(name, 0.0, "no knot removable", tol=0.0, detail="; ".join(details))
    res = result(name, measured, "knot removal: poles vs OCCT and input, geometry change"
                 " (relative; tolerance from the removal's exact deviation)",
                 tol=tolerance, count=len(tasks),
                 detail="; ".join([f"worst: {where} ({ratio:.2g} of its tolerance)"] + details))
    if not ratio <= 1:
        res.status = "fail"
    if off:
        res.occt_discrepancy = "; ".join(off[:3])
        res.occt_figure = float(len(off))
        res.discrepancy_of, res.discrepancy_kind = "OCCT", "remove-knot"
    return res
