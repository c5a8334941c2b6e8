"""The curve toolkit vs OCCT: arc length, local properties, closest point, conics.

Each check measures splinecad against an independent referee and compares
OCCT's routine with the same referee; where OCCT misses, that is reported as
an OCCT discrepancy (with its figure), never as a splinecad failure.

* ``length``: :meth:`~splinecad.BSplineCurve.length` and
  :meth:`~splinecad.BSplineCurve.parameter_at_length` against an adaptive
  Gauss-Kronrod 7/15 of scipy's speed (:mod:`validation.quadrature`, each
  span in its own parameter); OCCT's ``GCPnts_AbscissaPoint`` (asked for
  1e-12) on the same.  The bound: the promised ``1e-13`` of the length, the
  referee's error bound (``|K15 - G7|``, its integrand's rounding, its
  nodes) and the integral of splinecad's D1 rounding bound
  (:func:`validation.tolerance.derivative_bounds`); for ``s(t)`` also
  ``|C'(t)| ulp(t)``, the resolution of a float parameter.  Each figure is
  printed with the check.
* ``geometry``: tangent, curvature and torsion at random parameters against
  the formulas on derivatives computed in exact rational arithmetic; OCCT's
  ``GeomLProp_CLProps`` tangent and curvature on the same.  Bounds by
  first-order propagation of the D1..D3 rounding bounds at each parameter
  (:func:`validation.tolerance.derivative_bounds`: the span's differenced
  control points), plus the formulas' own rounding; figures in units of them.
* ``closest-point``: :meth:`~splinecad.BSplineCurve.closest_point` never
  farther than a dense sampling of the curve nor than OCCT's
  ``GeomAPI_ProjectPointOnCurve``, and stationary where the minimum is
  inside, each over its rounding bound (D0 of both points, the difference
  and norm; for ``C'.(C - q)`` D1's bound times the distance).
* ``conics``: a circle, arc or ellipse from the case's random generator
  against OCCT's ``GC_Make*`` + ``GeomConvert::CurveToBSplineCurve``: the same
  poles, weights and knots to twice the construction's rounding, and the
  radius error within the rational curve's D0 bound plus the construction's.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from fractions import Fraction
from typing import Any

import numpy as np

from splinecad import BSplineCurve
from splinecad._scale import rescaled, vector_norm
from splinecad.errors import SplineError

from .. import occt
from ..quadrature import Quadrature, exact_length, gk_length
from ..tolerance import GROWTH, UNIT_ROUNDOFF, derivative_bounds
from .base import TOL, CheckResult, Context, FloatArray, not_applicable, result
from .exact import exact_derivatives

EPS = float(np.finfo(float).eps)
#: Above this degree OCCT's GCPnts_AbscissaPoint (parameter at length) takes seconds.
_OCC_PARAMETER_MAX_DEGREE = 12


#: The accuracy splinecad's length promises (relative to the length; see splinecad.length).
LENGTH_REL = 1e-13


def _length_bound(q: Quadrature, total: float) -> float:
    """What a correct length may differ from the referee's: the promise, the referee's
    bound, and the rounding of splinecad's own integrand (the D1 bound's integral)."""
    return LENGTH_REL * total + q.error + q.integrand


def length(ctx: Context) -> CheckResult:
    """length and parameter_at_length vs a Gauss-Kronrod referee; OCCT's GCPnts_AbscissaPoint."""
    name = "length"
    c = ctx.curve
    a, b = ctx.a, ctx.b
    mine = float(c.length())
    q = gk_length(c, a, b)
    ref = q.value
    if not ref > 0:
        return result(name, abs(mine), "length of a curve that stands still", tol=0.0)
    bound_len = _length_bound(q, ref)
    err_len = abs(mine - ref)
    frac = float(ctx.rng(name).uniform(0.2, 0.8))
    s = frac * ref
    t = float(c.parameter_at_length(s))
    qt = gk_length(c, a, t)
    # t is a float: s(t) is resolved to |C'(t)| ulp(t) at best
    speed_t = float(vector_norm(c.derivatives(t, 1)[1]))
    bound_par = _length_bound(qt, ref) + speed_t * float(np.spacing(abs(t)))
    err_par = abs(qt.value - s)
    measured = max(err_len / bound_len, err_par / bound_par)
    detail = (f"L = {ref:.6g}; length off by {err_len / ref:.1e} L, bound {bound_len / ref:.1e} L"
              f" (promise {LENGTH_REL:.0e}, referee: quadrature {q.quadrature / ref:.1e}, integrand"
              f" {q.integrand / ref:.1e}, nodes {q.nodes / ref:.1e} over {q.intervals} intervals);"
              f" parameter_at_length({frac:.2f} L) {err_par / ref:.1e} L, bound"
              f" {bound_par / ref:.1e} L")
    if measured > 1.0:
        # splinecad and the Gauss-Kronrod referee differ beyond its bound: exact arithmetic
        # decides (mpmath, each span on its own). It clears splinecad only where it is
        # trustworthy (mpmath's own error estimate far below the bound: not at a cusp)
        # and splinecad is within the promise and its integrand's rounding of it;
        # otherwise the referee's verdict stands, with the exact figures added
        ex_len, ex_err = exact_length(c, a, b)
        ex_s, ex_s_err = exact_length(c, a, t)
        own_len = LENGTH_REL * ex_len + q.integrand
        own_par = LENGTH_REL * ex_len + qt.integrand + speed_t * float(np.spacing(abs(t)))
        e_len, e_par = abs(mine - ex_len), abs(ex_s - s)
        trusted = max(ex_err, ex_s_err) <= 0.1 * min(own_len, own_par)
        detail += (f"; exact arithmetic (mpmath): length off by {e_len / ex_len:.1e} L,"
                   f" parameter_at_length {e_par / ex_len:.1e} L, Gauss-Kronrod referee off"
                   f" by {abs(ref - ex_len) / ex_len:.1e} L")
        if trusted and e_len <= own_len and e_par <= own_par:
            measured = max(e_len / own_len, e_par / own_par)
            detail += " (the referee's error: exact arithmetic decides)"
            ref = ex_len
    quantity = "max error of length and s(t(s)) / its bound (Gauss-Kronrod referee)"
    ops = occt.toolkit_ops()
    if ctx.occ is None or ops is None:
        return result(name, measured, quantity, tol=1.0, count=2,
                      detail=detail + f"; OCCT n/a ({ctx.occ_reason})")
    res = result(name, measured, quantity, tol=1.0, count=2, detail=detail)
    try:
        occ_len = float(ops.occ_length(ctx.occ, a, b, tolerance=1e-12))
        occ_default = float(ops.occ_length(ctx.occ, a, b))
        if c.degree <= _OCC_PARAMETER_MAX_DEGREE:
            t_occ = min(max(float(ops.occ_parameter_at_length(ctx.occ, [s],
                                                              tolerance=1e-12)[0]), a), b)
            occ_par = abs(gk_length(c, a, t_occ).value - s) / ref
        else:
            occ_par = 0.0
            res.detail += (f"; OCCT's parameter at length not asked (degree {c.degree}:"
                           " GCPnts_AbscissaPoint takes 8-13 s per call at degree 25)")
    except SplineError as exc:
        res.occt_discrepancy = f"OCCT's GCPnts_AbscissaPoint failed: {exc}"
        return res
    occ_err = abs(occ_len - ref) / ref
    occ_def = abs(occ_default - ref) / ref
    res.detail += (f"; OCCT (tol 1e-12): length {occ_err:.1e}, parameter {occ_par:.1e},"
                   f" default Length {occ_def:.1e}")
    worst = max(occ_err, occ_par)
    # OCCT asked for 1e-12: off by more than that plus the referee's bound (never below
    # 1e-10 of the length, the listing's floor) is OCCT's error
    if worst > max(1e-12 + bound_len / ref, 1e-10):
        res.occt_discrepancy = (f"OCCT's GCPnts_AbscissaPoint asked for 1e-12 is off by"
                                f" {worst:.2e} of the length (length {occ_err:.1e}, parameter"
                                f" at length {occ_par:.1e}; default call {occ_def:.1e})")
        res.occt_figure = worst
    return res


def _exact_props(c: BSplineCurve, u: float) -> tuple[FloatArray, FloatArray]:
    """D1..D3 in exact arithmetic (3-vectors) and the exact curvature squared parts."""
    d = exact_derivatives(c, u, 3)
    full = np.zeros((4, 3))
    full[:, : c.dim] = d
    return full, d


def _on_rescaled(ctx: Context, check: Callable[[Context], CheckResult]) -> CheckResult | None:
    """The check on the curve times an exact power of two when its coordinates are far from 1.

    The toolkit checks square coordinates (distances, |C'|^2, dot products), which
    overflow near 1e200 and underflow near 1e-200; their measures are relative
    (scale-invariant), so they are taken on the copy that
    :func:`splinecad._scale.rescaled` gives, which the library itself uses there.
    """
    small, e = rescaled(ctx.curve)
    if not e:
        return None
    res = check(Context(dataclasses.replace(ctx.case, curve=small)))
    res.detail += f" (measured on the curve times 2^{-e}, an exact rescaling)"
    return res


def geometry(ctx: Context) -> CheckResult:
    """tangent, curvature, torsion vs exact derivatives; OCCT's GeomLProp_CLProps vs the same."""
    name = "geometry"
    res = _on_rescaled(ctx, geometry)
    if res is not None:
        return res
    c = ctx.curve
    u = ctx.random_parameters(name, 5)
    m = ctx.magnitudes(3)
    m1 = float(m[1])
    # the rounding bounds of D1..D3 at each parameter (the span's differenced control
    # points), and the rounding of the formulas on top (GROWTH ulps per operation count)
    e_all = derivative_bounds(c, u, 3)
    r = GROWTH * UNIT_ROUNDOFF
    T = c.tangent(u)
    k = c.curvature(u)
    tau = c.torsion(u) if c.dim in (2, 3) else np.zeros(u.size)
    worst = 0.0
    used = 0
    ref_t = np.zeros((u.size, 3))
    ref_k = np.full(u.size, np.nan)
    bounds_t = np.full(u.size, np.nan)
    bounds_k = np.full(u.size, np.nan)
    parts = {"tangent": 0.0, "curvature": 0.0, "torsion": 0.0}
    figures = {"tangent": 0.0, "curvature": 0.0, "torsion": 0.0}
    for i, x in enumerate(u.tolist()):
        d = exact_derivatives(c, x, 3)
        d1, d2, d3 = d[1], d[2], d[3]
        n1 = float(vector_norm(d1))
        if not n1 > 1e-6 * m1:  # (nearly) singular: the limits are tested elsewhere
            continue
        used += 1
        e1, e2, e3 = (float(v) for v in e_all[i, 1:4])
        n2, n3 = float(vector_norm(d2)), float(vector_norm(d3))
        te = d1 / n1
        perp = d2 - (d2 @ te) * te
        ke = float(vector_norm(perp)) / n1 ** 2
        # first order: dT <= |dD1| / |D1|; kappa = |D1 x D2| / |D1|^3
        bt = e1 / n1 + 4 * r
        bk = e2 / n1 ** 2 + e1 * n2 / n1 ** 3 + 3 * ke * e1 / n1 + r * (4 * n2 / n1 ** 2 + 8 * ke)
        et = _ratio(float(vector_norm(T[i] - te)), bt)
        ek = _ratio(abs(float(k[i]) - ke), bk)
        parts["tangent"] = max(parts["tangent"], et)
        parts["curvature"] = max(parts["curvature"], ek)
        figures["tangent"] = max(figures["tangent"], bt)
        figures["curvature"] = max(figures["curvature"], bk / max(ke, 1e-300))
        worst = max(worst, et, ek)
        ref_t[i, : c.dim] = te
        ref_k[i] = ke
        bounds_t[i], bounds_k[i] = bt, bk
        if c.dim == 3:
            fr = [[Fraction(float(v)) for v in row] for row in (d1, d2, d3)]
            x_ = _cross(fr[0], fr[1])
            xx = sum(v * v for v in x_)
            if xx == 0:
                continue
            taue = float(sum(p * q for p, q in zip(x_, fr[2])) / xx)
            nx = math.sqrt(float(xx))
            # tau = (D1 x D2) . D3 / |D1 x D2|^2, first order in dD1..dD3, and its rounding
            btau = ((n1 * n2 * e3 + n1 * e2 * n3 + e1 * n2 * n3) / nx ** 2
                    + 2 * abs(taue) * (e1 * n2 + n1 * e2) / nx
                    + r * (6 * n1 * n2 * n3 / nx ** 2 + 8 * abs(taue) * n1 * n2 / nx))
            if nx <= 1e-6 * m1 * float(m[2]):  # no osculating plane: torsion 0 by definition
                continue
            etau = _ratio(abs(float(tau[i]) - taue), btau)
            parts["torsion"] = max(parts["torsion"], etau)
            figures["torsion"] = max(figures["torsion"], btau / max(abs(taue), 1e-300))
            worst = max(worst, etau)
    detail = ", ".join(f"{key} {v:.2f}" for key, v in parts.items()) + " of their bounds"
    detail += " (bounds: tangent {tangent:.1e}, curvature {curvature:.1e} relative, torsion" \
              " {torsion:.1e} relative, from the D1..D3 rounding bounds)".format(**figures)
    if used == 0:
        return not_applicable(name, "every sampled parameter is (nearly) singular")
    res = result(name, worst, "max error of tangent/curvature/torsion vs exact / its bound"
                 " (propagated from derivative_bounds D1..D3)", tol=1.0, count=used,
                 detail=detail)
    ops = occt.toolkit_ops()
    if ctx.occ is None or ops is None:
        res.detail += f"; OCCT n/a ({ctx.occ_reason})"
        return res
    ok = np.isfinite(ref_k)
    try:
        ot, okap, _ = ops.occ_local_properties(ctx.occ, u[ok])
    except SplineError as exc:
        res.occt_discrepancy = f"OCCT's GeomLProp_CLProps failed: {exc}"
        return res
    occ_et = _ratios(vector_norm(ot - ref_t[ok], axis=1), bounds_t[ok])
    occ_ek = _ratios(np.abs(okap - ref_k[ok]), bounds_k[ok])
    occ_worst = float(np.nan_to_num(np.maximum(occ_et, occ_ek), nan=np.inf).max())
    res.detail += f"; OCCT CLProps {occ_worst:.2f} of the bounds"
    if occ_worst > 100:
        res.occt_discrepancy = (f"OCCT's GeomLProp_CLProps tangent/curvature off by"
                                f" {occ_worst:.1f} x the propagated bound (curvature"
                                f" {float(np.nanmax(occ_ek)):.1e}, tangent"
                                f" {float(np.nanmax(occ_et)):.1e} units)")
        res.occt_figure = occ_worst
    return res


def _ratio(err: float, bound: float) -> float:
    """err / bound, 0 for an exact result (where the bound may be 0: a straight span)."""
    return 0.0 if err == 0 else (err / bound if bound > 0 else float("inf"))


def _ratios(err: FloatArray, bound: FloatArray) -> FloatArray:
    """:func:`_ratio` on arrays (NaN, OCCT's answer at a singular point, stays NaN)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(np.where(err == 0, 0.0, err / bound))


def _cross(a: list[Fraction], b: list[Fraction]) -> list[Fraction]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def closest_point(ctx: Context) -> CheckResult:
    """closest_point vs a dense sampling (never farther) and OCCT's ProjectPointOnCurve."""
    name = "closest-point"
    res = _on_rescaled(ctx, closest_point)
    if res is not None:
        return res
    c = ctx.curve
    rng = ctx.rng(name)
    size = max(c.size, np.finfo(float).tiny)
    on = c(rng.uniform(ctx.a, ctx.b, 6))
    q = on + rng.normal(0.0, 0.3 * size, on.shape)
    lo, hi = c.control_points.min(axis=0), c.control_points.max(axis=0)
    q = np.vstack([q, rng.uniform(lo, hi, (2, c.dim))])
    u, p, d = c.closest_point(q)
    bp = c._eval_data()["bp"]
    per = max(20, min(400, 20000 // max(bp.size - 1, 1)))
    dense_u = np.unique(np.concatenate([np.linspace(x, y, per + 1) for x, y in
                                        zip(bp[:-1], bp[1:])]))
    dense = c(dense_u)
    all_d = np.sqrt(((q[:, None, :] - dense[None]) ** 2).sum(-1))
    near = all_d.argmin(axis=1)
    dd = all_d[np.arange(q.shape[0]), near]
    scale = max(ctx.scale, float(np.abs(q).max()))
    # a distance |C(u) - q| is off by C's rounding bound at u (D0) plus the rounding of the
    # difference and the norm (GROWTH ulps of |q| + |C| + the distance)
    r = GROWTH * UNIT_ROUNDOFF
    e0 = derivative_bounds(c, u, 1)
    qn = vector_norm(q, axis=1)
    round_d = e0[:, 0] + 4 * r * (qn + vector_norm(p, axis=1) + d)
    round_dd = derivative_bounds(c, dense_u[near], 0)[:, 0] \
        + 4 * r * (qn + vector_norm(dense[near], axis=1) + dd)
    over_dense = float(np.max((d - dd) / (round_d + round_dd)))
    # first-order optimality: f = C'.(C - P) vanishes inside a span; at a knot (a kink
    # when C' jumps) and at the ends, f(left) <= 0 <= f(right) as far as the domain goes
    right = c.derivatives(u, 2)
    left = c.derivatives(u, 2, side="left")
    f_r = np.einsum("ij,ij->i", right[:, 1], right[:, 0] - q)
    f_l = np.einsum("ij,ij->i", left[:, 1], left[:, 0] - q)
    f_l[u <= ctx.a] = -np.inf
    f_r[u >= ctx.b] = np.inf
    # at a jump (a knot of multiplicity degree + 1) the left limit is another point
    f_l[np.any(left[:, 0] != right[:, 0], axis=1)] = -np.inf
    # f changes by f' per ulp of u: a float parameter cannot make it smaller than that
    fp = max(float(np.abs(np.einsum("ij,ij->i", side[:, 2], side[:, 0] - q)
                          + np.einsum("ij,ij->i", side[:, 1], side[:, 1])).max())
             for side in (left, right))
    resid = np.maximum(np.maximum(f_l, 0.0), np.maximum(-f_r, 0.0))
    resid = np.maximum(resid - 4 * np.spacing(np.abs(u)) * fp, 0.0)
    # f may change sign within a few ulps of u (next to a cluster of nearly coincident
    # knots C'' grows like 1/h^2 there): the parameter is then as resolved as a float
    # parameter can be resolved, the distance at rounding level from the minimum
    for sign in (1.0, -1.0):
        nxt = np.clip(u + sign * 8 * np.spacing(np.abs(u)), ctx.a, ctx.b)
        dn = c.derivatives(nxt, 1, side="right" if sign > 0 else "left")
        f_n = np.einsum("ij,ij->i", dn[:, 1], dn[:, 0] - q)
        flips = (f_r < 0) & (f_n >= 0) if sign > 0 else (f_l > 0) & (f_n <= 0)
        resid[flips & (nxt != u)] = 0.0
    # next to a jump the infimum over the piece before it is not attained: the result
    # approaches the jump from inside (its distance is then checked against the samples)
    inner, mults = ctx.interior_knots()
    jumps = inner[mults >= c.degree + 1]
    if jumps.size:
        near = np.abs(u[:, None] - jumps[None, :]).min(axis=1) <= 1e-9 * ctx.length
        resid[near] = 0.0
    # f = C'.(C - q) carries D1's bound times |C - q|, |C'| times the point's, and the dot
    # product's rounding
    speed = np.maximum(vector_norm(right[:, 1], axis=1), vector_norm(left[:, 1], axis=1))
    bound_f = e0[:, 1] * d + speed * round_d + 2 * c.dim * r * speed * d
    stat = float(np.max(_ratios(resid, bound_f), initial=0.0))
    measured = max(over_dense, stat, 0.0)
    detail = (f"{q.shape[0]} points; excess over {dense_u.size} samples {over_dense:.2f},"
              f" stationarity {stat:.2f} of their rounding bounds (largest distance bound"
              f" {float(round_d.max()) / scale:.1e} of the size)")
    ops = occt.toolkit_ops()
    quantity = ("max excess over the sampled minimum / stationarity residual, over their"
                " rounding bounds")
    if ctx.occ is None or ops is None:
        return result(name, measured, quantity, tol=1.0, count=q.shape[0],
                      detail=detail + f"; OCCT n/a ({ctx.occ_reason})")
    try:
        ou, _, od = ops.occ_closest_point(ctx.occ, np.hstack(
            [q, np.zeros((q.shape[0], 3 - c.dim))]) if c.dim < 3 else q)
    except SplineError as exc:
        res = result(name, measured, quantity, tol=1.0, count=q.shape[0], detail=detail)
        res.occt_discrepancy = f"OCCT's GeomAPI_ProjectPointOnCurve failed: {exc}"
        return res
    found = np.isfinite(od)
    # OCCT's parameter evaluated by splinecad (evaluation is cross-checked elsewhere): OCCT's
    # own distance carries its evaluation error, which is large at high degrees
    od_reported = od
    od = np.where(found, vector_norm(c(np.clip(np.nan_to_num(ou), ctx.a, ctx.b)) - q,
                                        axis=-1), np.nan)
    round_od = derivative_bounds(c, np.clip(np.nan_to_num(ou), ctx.a, ctx.b), 0)[:, 0] \
        + 4 * r * (qn + np.nan_to_num(od))
    over_occt = float(np.max((d[found] - od[found]) / (round_d[found] + round_od[found]),
                             initial=-np.inf))
    occ_eval = float(np.nanmax(np.abs(od_reported - od), initial=0.0)) / scale
    detail += f"; OCCT's distances vs its own parameters {occ_eval:.1e}"
    measured = max(measured, over_occt)
    occ_excess = np.where(found, od - d, np.inf) / scale
    res = result(name, measured, quantity + " / excess over OCCT's nearest point",
                 tol=1.0, count=q.shape[0], detail=detail + f"; vs OCCT {over_occt:.2f}")
    missing = int((~found).sum())
    if missing:
        res.detail += f"; OCCT found no projection for {missing} point(s)"
    bad = found & (occ_excess > max(TOL, 1e-9))
    if bad.any():
        worst = float(np.max(occ_excess[bad]))
        res.occt_discrepancy = (
            f"OCCT's GeomAPI_ProjectPointOnCurve is farther than the nearest point by up to"
            f" {worst:.2e} of the size on {int(bad.sum())} of {q.shape[0]} points")
        res.occt_figure = worst
    return res


def conics(ctx: Context) -> CheckResult:
    """A random circle/arc/ellipse vs OCCT's GC_Make* + CurveToBSplineCurve."""
    from splinecad import conics as cn

    name = "conics"
    rng = ctx.rng(name)
    kind = ("circle", "arc", "ellipse")[ctx.case.index % 3]
    mag = 10.0 ** rng.integers(-3, 4)
    center = rng.uniform(-1, 1, 3) * mag
    r = float(rng.uniform(0.1, 2.0) * mag)
    normal = rng.normal(size=3)
    x_axis = np.cross(normal, rng.normal(size=3))
    kw: dict[str, Any] = {"normal": normal, "x_axis": x_axis}
    if kind == "circle":
        mine = cn.circle(center, r, **kw)
        args: tuple[Any, ...] = (center, r)
    elif kind == "arc":
        a0 = float(rng.uniform(0, 2 * math.pi))
        sweep = float(rng.uniform(0.05, 2 * math.pi))
        mine = cn.arc(center, r, a0, a0 + sweep, **kw)
        args = (center, r, a0, a0 + sweep)
    else:
        r2 = float(r * rng.uniform(0.1, 1.0))
        mine = cn.ellipse(center, r, r2, **kw)
        args = (center, r, r2)
    scale = r + float(vector_norm(center))
    uu = np.linspace(*mine.domain, 501)
    pts = mine(uu) - center
    # the bound: the evaluation's (D0 of the rational curve's data), the subtraction of the
    # centre and the norm (GROWTH ulps of |C| + |center|), and the construction's: each
    # pole is the centre plus radii times unit axes and sines/cosines, a few roundings of
    # |center| + 2 radius (unit axes, sine and cosine, product, sums: 8 roundings),
    # weights (cos of the half sweep) a few ulps
    rr = GROWTH * UNIT_ROUNDOFF
    cen = float(vector_norm(center))
    build = 8 * UNIT_ROUNDOFF * (cen + 2 * r)
    e0 = derivative_bounds(mine, uu, 0)[:, 0] + 4 * rr * (vector_norm(mine(uu), axis=1) + cen) \
        + build
    if kind == "ellipse":
        xa = x_axis / vector_norm(x_axis)
        ya = np.cross(normal / vector_norm(normal), xa)
        # hypot(x / r, y / r2) - 1, times r: y's error counts r / r2 times
        err = np.abs(np.hypot(pts @ xa / r, pts @ ya / args[2]) - 1) * r
        bound = e0 * (r / args[2]) + 4 * rr * r
    else:
        err = np.abs(vector_norm(pts, axis=1) - r)
        bound = e0 + 4 * rr * r
    rad = float(np.max(err / bound))
    detail = (f"{kind}, radius {r:.3g} at |center| {cen:.3g}; radius error {rad:.2f} of its"
              f" bound ({float(bound.max()) / scale:.1e} of |center| + radius)")
    tol = 1.0
    ops = occt.toolkit_ops()
    if ops is None:
        return result(name, rad, "max radius error / its rounding bound", tol=tol,
                      count=uu.size, detail=detail + "; OCCT n/a")
    ref = getattr(ops, f"occ_{kind}")(*args, **kw)
    pm, pr = mine.periodic_control_points, ref.periodic_control_points
    if pm.shape != pr.shape or mine.is_periodic != ref.is_periodic:
        res = result(name, rad, "max radius error / its rounding bound", tol=tol,
                     count=uu.size, detail=detail + f"; OCCT {ref!r}, splinecad {mine!r}")
        res.occt_discrepancy = f"OCCT's conversion has another layout: {ref!r} vs {mine!r}"
        return res
    km = mine.periodic_knots if mine.is_periodic else mine.knots
    kr = ref.periodic_knots if ref.is_periodic else ref.knots
    assert km is not None and kr is not None
    # both constructions round: twice the construction's bound for poles, a few ulps of
    # the weights (<= 1) and of the knots (angles up to 2 pi)
    rep = max(float(np.abs(pm - pr).max()) / (2 * build),
              float(np.abs(mine.periodic_weights - ref.periodic_weights).max()) / (16 * rr),
              float(np.abs(km - kr).max()) / (16 * rr * 2 * math.pi))
    return result(name, max(rad, rep), "max radius error / pole, weight, knot difference vs"
                  " OCCT, over their rounding bounds", tol=tol, count=uu.size,
                  detail=detail + f"; poles/weights/knots vs OCCT {rep:.2f} of their bounds")
