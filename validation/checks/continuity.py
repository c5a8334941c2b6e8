"""Continuity at every knot: one definition (knot removal), confirmed by OCCT and exact arithmetic.

splinecad's ``continuity_at`` reports C^(p - m + t) at a knot of multiplicity
m that can be removed t times within its tolerance (see
:mod:`splinecad.continuity`).  Two checks confirm it:

``continuity``
    The orders the multiplicity guarantees (D^0..D^(p-m)) must agree from
    both sides to within the sum of the two limits' condition-aware rounding
    bounds (:func:`validation.tolerance.derivative_bounds`); the jumps of all
    orders are reported as figures.  OCCT's ``Continuity()`` and ``IsCN(n)``
    are compared with the continuity found knot by knot: where OCCT claims
    more (its ``Continuity()`` ignores a periodic curve's seam) that is an
    OCCT discrepancy, not a splinecad failure.

``continuity-api``
    ``continuity_at`` at every knot against OCCT's ``RemoveKnot``: the knot
    must come out t times and not t + 1 times (the same tolerance, converted
    to OCCT's absolute one).  Where they disagree, the removal is redone in
    exact rational arithmetic (:func:`validation.checks.exact.exact_removal`):
    if it confirms splinecad's verdict OCCT's is a discrepancy of OCCT's,
    otherwise ``continuity_at`` is wrong and the check fails.  Curves OCCT
    cannot hold are checked against exact arithmetic alone.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from splinecad._scale import vector_norm
from splinecad.continuity import DEFAULT_TOL, Continuity, continuity_at

from .. import occt
from ..tolerance import derivative_bounds
from .base import CheckResult, Context, FloatArray, not_applicable, result
from .exact import exact_removal

#: At most this many knots per case are arbitrated in exact arithmetic.
MAX_EXACT = 6

#: A removal whose exact deviation is this close to tol (relative) may go either way in
#: floating point (the extrapolations amplify the arithmetic's rounding too).
BORDERLINE = 1e-2


def knot_continuity(ctx: Context) -> tuple[FloatArray, Any, list[Continuity]]:
    """(knots, multiplicities, continuity_at at each), a closed curve's seam first
    (computed once per case)."""
    cached = getattr(ctx, "_knot_continuity", None)
    if cached is None:
        u, m = ctx.interior_knots()
        cached = (u, m, [continuity_at(ctx.curve, float(x)) for x in u])
        ctx._knot_continuity = cached  # type: ignore[attr-defined]
    return cached  # type: ignore[no-any-return]


def _left_parameter(ctx: Context, x: float, i: int) -> float:
    return ctx.b if (ctx.curve.is_periodic and i == 0) else x


def _occ_expected(p: int, mults: FloatArray, periodic: bool) -> float:
    """What OCCT's Continuity() returns by its documented rule (seam ignored)."""
    inner = mults[1:] if periodic else mults
    if inner.size == 0:
        return math.inf
    return float(min(p - int(inner.max()), 3))


def continuity(ctx: Context) -> CheckResult:
    """Guaranteed orders continuous within their rounding bounds; OCCT's claims vs the knots."""
    name = "continuity"
    c = ctx.curve
    p = c.degree
    u, m, found = knot_continuity(ctx)
    if u.size == 0:
        return not_applicable(name, "no interior knots (a single polynomial piece)")
    mags = ctx.magnitudes(p)
    left_u = np.array([_left_parameter(ctx, float(x), i) for i, x in enumerate(u)])
    left = c.derivatives(left_u, p, side="left")
    right = c.derivatives(u, p, side="right")
    bound = derivative_bounds(c, left_u, p, "left") + derivative_bounds(c, u, p, "right")
    jump = vector_norm(left - right, axis=-1)              # (knots, p + 1)
    guaranteed = p - m
    worst_ratio, worst = -1.0, (0, 0)
    for i in range(u.size):
        for k in range(int(guaranteed[i]) + 1):
            r = jump[i, k] / bound[i, k] if bound[i, k] > 0 else (0.0 if jump[i, k] == 0
                                                                   else math.inf)
            if not r <= worst_ratio:
                worst_ratio, worst = r, (i, k)
    i, k = worst
    rel = jump / mags
    quantity = ("relative jump of the guaranteed orders D0..D(p-m) (tolerance: the two"
                " limits' rounding bounds)")
    if worst_ratio < 0:  # every knot a break (multiplicity p + 1): nothing is guaranteed
        res = result(name, 0.0, quantity, tol=0.0, count=u.size)
    else:
        res = result(name, float(rel[i, k]), quantity, tol=float(bound[i, k] / mags[k]),
                     count=u.size)
        if not worst_ratio <= 1.0:
            res.status = "fail"
    counts: dict[str, int] = {}
    for f in found:
        key = "C-inf" if f.parametric == math.inf else f"C{int(f.parametric)}"
        counts[key] = counts.get(key, 0) + 1
    res.detail = (f"{u.size} knots ({', '.join(f'{v} {k_}' for k_, v in sorted(counts.items()))}"
                  " by knot removal)")
    if worst_ratio >= 0:
        res.detail += (f"; worst guaranteed jump D{k} at u = {u[i]:.17g} (multiplicity"
                       f" {int(m[i])}): {jump[i, k]:.2e}, bound {bound[i, k]:.2e}")
    res.extra["jumps"] = [[float(x) for x in row] for row in rel]
    res.extra["continuity"] = [str(f) for f in found]
    _occt_claims(ctx, res, u, m, found, rel)
    return res


def _occt_claims(ctx: Context, res: CheckResult, u: FloatArray, m: Any,
                 found: list[Continuity], rel: FloatArray) -> None:
    if ctx.occ is None:
        res.detail += f"; OCCT comparison n/a ({ctx.occ_reason})"
        return
    c = ctx.curve
    p = c.degree
    reported = occt.continuity(ctx.occ)
    true_global = float(min(min(f.parametric, p) for f in found))
    guaranteed = float((p - m).min())
    res.extra["occt_continuity"] = str(reported)
    res.extra["measured_global"] = true_global
    problems = []
    expected_rule = _occ_expected(p, m, c.is_periodic)
    claims = reported if reported < 3 else (math.inf if reported == math.inf else 3.0)
    if claims > true_global and not (claims == 3.0 and true_global >= 3):
        k = int(true_global) + 1
        i = int(np.argmin([min(f.parametric, p) for f in found]))
        label = "CN" if reported == math.inf else f"C{int(reported)}"
        seam = " (the seam)" if c.is_periodic and i == 0 else ""
        problems.append(f"Continuity() = {label} but the knot at u = {u[i]:.17g}{seam} is"
                        f" C{int(true_global)} (D{k} jumps by {rel[i, min(k, p)]:.3e}, relative)")
        res.occt_figure = float(rel[i, min(k, p)])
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
        problems.append(", ".join(bad_cn) + f" (knot removal: C{int(true_global)})")
        if res.occt_figure is None:
            k = int(true_global) + 1
            res.occt_figure = float(rel[:, k].max()) if k <= p else 0.0
    if problems:
        res.occt_discrepancy = "; ".join(problems)
        res.discrepancy_of, res.discrepancy_kind = "OCCT", "continuity-claim"


def continuity_api(ctx: Context) -> CheckResult:
    """continuity_at at every knot vs OCCT's RemoveKnot, exact arithmetic deciding."""
    name = "continuity-api"
    c = ctx.curve
    u, m, found = knot_continuity(ctx)
    if u.size == 0:
        return not_applicable(name, "no interior knots")
    tol = DEFAULT_TOL
    wrong: list[str] = []
    occ_off: list[str] = []
    notes: list[str] = []
    agree = 0
    exact_done = 0
    use_occ = ctx.occ is not None
    for i, (x, f) in enumerate(zip(u, found)):
        s, t = int(m[i]), int(f.removable)
        if use_occ:
            ok_t = t == 0 or occt.remove_knot(c, float(x), t, tol) is not None
            ok_more = t < s and occt.remove_knot(c, float(x), t + 1, tol) is not None
            if ok_t and not ok_more:
                agree += 1
                continue
            occ_says = f"at least {t + 1}" if ok_more else f"fewer than {t}"
        elif exact_done >= MAX_EXACT:
            continue
        else:
            occ_says = ""
        exact_done += 1
        devs = exact_removal(c, float(x), s)
        te = next((j for j, d in enumerate(devs) if not d <= tol), len(devs))
        where = f"u = {x:.6g} (multiplicity {s})"
        step = min(t, te)
        borderline = step < len(devs) and abs(devs[step] - tol) <= BORDERLINE * tol
        if te != t and not borderline:
            wrong.append(f"{where}: continuity_at removes it {t} time(s), exact arithmetic {te}")
        elif te != t:
            notes.append(f"{where}: borderline, exact deviation {devs[step]:.6e} vs tol {tol:g}")
        elif occ_says:
            occ_off.append(f"{where}: RemoveKnot removes it {occ_says} time(s), exact"
                           f" arithmetic {te} within {tol:g} of the size")
    n = u.size
    how = (f"OCCT RemoveKnot agrees at {agree}/{n} knots" if use_occ
           else f"OCCT n/a ({ctx.occ_reason}); exact arithmetic at {exact_done} knot(s)")
    detail = "; ".join(wrong[:3]) if wrong else how
    if occ_off and not wrong:
        detail += f"; {len(occ_off)} OCCT verdict(s) overruled by exact arithmetic"
    if notes:
        detail += "; " + "; ".join(notes[:2])
    res = result(name, float(len(wrong)), "knots where continuity_at's knot removal is wrong"
                 " (exact arithmetic)", tol=0, count=n, detail=detail)
    res.extra.update({"occt_agree": agree, "knots": n, "exact_checked": exact_done,
                      "occt_overruled": len(occ_off)})
    if occ_off:
        res.occt_discrepancy = "; ".join(occ_off[:3])
        res.occt_figure = float(len(occ_off))
        res.discrepancy_of, res.discrepancy_kind = "OCCT", "remove-knot"
    return res


def knot_jumps(ctx: Context) -> tuple[FloatArray, Any, FloatArray, FloatArray]:
    """(knots, multiplicities, relative jumps (n_knots, p + 1), C^k per knot by knot removal,
    at most p) -- for the STEP audit."""
    c = ctx.curve
    p = c.degree
    u, m, found = knot_continuity(ctx)
    if u.size == 0:
        return u, m, np.zeros((0, p + 1)), np.zeros(0)
    rel = np.array([f.jumps[: p + 1] for f in found], dtype=np.float64)
    measured = np.array([min(f.parametric, p) for f in found], dtype=np.float64)
    return u, m, rel, measured
