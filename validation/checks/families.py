"""Checks of the seed's families: Hermite data, Bezier joins, cardinal tangents, C2 interpolation.

The C2 interpolants are compared with OCCT's ``GeomAPI_Interpolate`` given the
same parameters and, as end tangents, the interpolant's own end derivatives:
the clamped C2 cubic through given points with given end derivatives is unique,
so the two curves must coincide whatever the end condition was.  scipy's
``CubicSpline`` is a second oracle for the natural, clamped, not-a-knot and
periodic ends.  OCCT's periodic interpolation is only C1 at its seam: the
comparison is reported as an OCCT discrepancy with OCCT's measured jump.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from splinecad import BSplineCurve
from splinecad._scale import vector_norm

from .. import occt
from .base import CheckResult, Context, FloatArray, not_applicable, result, skipped


def family(ctx: Context) -> CheckResult:
    """The defining property of the case's family (n/a for the knot-structure categories)."""
    cat = ctx.case.category
    if cat == "hermite":
        return _hermite(ctx)
    if cat == "bezier-join":
        return _join(ctx)
    if cat == "cardinal":
        return _cardinal(ctx)
    if cat.startswith("c2-"):
        return _points_and_end(ctx)
    return not_applicable("family", "not a family case")


def _through(ctx: Context, params: FloatArray, points: FloatArray) -> float:
    c = ctx.curve
    right = c.derivatives(np.minimum(params, ctx.b), 0)[:, 0]
    return float(vector_norm(right - points, axis=-1).max() / ctx.scale)


def _hermite(ctx: Context) -> CheckResult:
    d = ctx.case.data
    t, pts, tans = d["parameters"], d["points"], d["tangents"]
    c = ctx.curve
    pos = _through(ctx, t, pts)
    mag = max(float(vector_norm(tans, axis=-1).max()), ctx.magnitudes(1)[1])
    right = c.derivatives(t[:-1], 1)[:, 1]
    left = c.derivatives(t[1:], 1, side="left")[:, 1]
    tan = max(float(vector_norm(right - tans[:-1], axis=-1).max()),
              float(vector_norm(left - tans[1:], axis=-1).max())) / mag
    return result("family", max(pos, tan), "max relative error of points and tangents",
                  count=2 * len(t), detail=f"points {pos:.1e}, tangents (both limits) {tan:.1e}")


def _join(ctx: Context) -> CheckResult:
    d = ctx.case.data
    kind = d["join"]
    a: BSplineCurve = d["a"]
    b: BSplineCurve = d["b"]
    c = ctx.curve
    u = np.linspace(0, 1, 21)
    err = max(float(vector_norm(a(u) - c(u), axis=-1).max()),
              float(vector_norm(b(u) - c.derivatives(1 + u, 0, side="left")[:, 0],
                                   axis=-1).max())) / ctx.scale
    res = result("family", err, "max relative difference of the Bezier pieces and the join",
                 count=42, detail=f"{kind} join")
    try:
        from splinecad.continuity import join_continuity
    except ImportError:
        res.detail += "; classification skipped (splinecad.continuity not available yet)"
        return res
    jc = join_continuity(a, b)
    par, geo = jc.parametric, jc.geometric
    want = {"G0": (0, 0), "G1": (0, 1), "C1": (1, 1)}[kind]
    ok = (par == want[0] or (kind == "C1" and par >= 1)) and (
        geo == want[1] or (kind != "G0" and geo >= 1))
    res.detail += f"; join_continuity: C{par} G{geo} (expected C{want[0]} G{want[1]})"
    if not ok:
        res.status = "fail"
    return res


def _cardinal(ctx: Context) -> CheckResult:
    d = ctx.case.data
    pts, tension = d["points"], d["tension"]
    c = ctx.curve
    k = len(pts)
    t = np.linspace(ctx.a, ctx.b, k)  # uniform parameters: the knots are equally spaced
    pos = _through(ctx, t, pts)
    h = (ctx.b - ctx.a) / (k - 1)
    want = (1 - tension) / 2 * (pts[2:] - pts[:-2]) / h
    got = c.derivatives(t[1:-1], 1)[:, 1]
    got_l = c.derivatives(t[1:-1], 1, side="left")[:, 1]
    mag = max(float(vector_norm(want, axis=-1).max()), ctx.magnitudes(1)[1])
    tan = max(float(vector_norm(got - want, axis=-1).max()),
              float(vector_norm(got_l - want, axis=-1).max())) / mag
    return result("family", max(pos, tan),
                  "max relative error of points and tangents (1-c)/2 (P[i+1]-P[i-1])",
                  count=2 * k, detail=f"points {pos:.1e}, tangents {tan:.1e}")


def interpolation_parameters(ctx: Context) -> FloatArray:
    """The parameter of each point (periodic: one more, where the curve closes)."""
    d = ctx.case.data
    pts: FloatArray = d["points"]
    style = d["parameters"]
    closed = d["end"] == "periodic"
    if not isinstance(style, str):
        return np.asarray(style, dtype=np.float64)
    q = np.vstack([pts, pts[:1]]) if closed else pts
    chords = vector_norm(np.diff(q, axis=0), axis=-1)
    steps = {"uniform": np.ones_like(chords), "chord": chords,
             "centripetal": np.sqrt(chords)}[style]
    cum = np.concatenate([[0.0], np.cumsum(steps)])
    t = ctx.a + (ctx.b - ctx.a) * cum / cum[-1]
    t[-1] = ctx.b
    return np.asarray(t)


def _points_and_end(ctx: Context) -> CheckResult:
    d = ctx.case.data
    end = d["end"]
    pts = d["points"]
    t = interpolation_parameters(ctx)
    c = ctx.curve
    pos = _through(ctx, t[: len(pts)], pts)
    mags = ctx.magnitudes(3)
    da = c.derivatives(ctx.a, 3)
    db = c.derivatives(ctx.b, 3, side="left")
    parts = {"points": pos}
    if end == "natural":
        parts["D2 at ends"] = max(vector_norm(da[2]), vector_norm(db[2])) / mags[2]
    elif end == "clamped":
        t0, t1 = d["tangents"]
        parts["tangents"] = max(vector_norm(da[1] - t0), vector_norm(db[1] - t1)) / max(
            mags[1], float(vector_norm(t0)), float(vector_norm(t1)))
    elif end == "chord":  # the end tangents are the first and last chords' slopes
        t0 = (pts[1] - pts[0]) / (t[1] - t[0])
        t1 = (pts[-1] - pts[-2]) / (t[-1] - t[-2])
        parts["tangents"] = max(vector_norm(da[1] - t0), vector_norm(db[1] - t1)) / mags[1]
    elif end == "parabolic":  # the tangents of the parabolas through the end triples
        t0 = _parabola_slope(t[:3], pts[:3], 0)
        t1 = _parabola_slope(t[-3:], pts[-3:], 2)
        parts["tangents"] = max(vector_norm(da[1] - t0), vector_norm(db[1] - t1)) / mags[1]
    elif end == "not-a-knot" and len(pts) >= 4:
        j = []
        for u in (t[1], t[-2]):
            j.append(vector_norm(c.derivatives(u, 3)[3] - c.derivatives(u, 3, side="left")[3]))
        parts["D3 jump at t1, t[n-1]"] = max(j) / mags[3]
    elif end == "periodic":
        jump = vector_norm(da[:3] - db[:3], axis=-1) / mags[:3]
        parts["C2 seam jump"] = float(jump.max())
    worst = max(parts.values())
    return result("family", float(worst), f"max relative error: points and the {end!r} end",
                  count=len(pts), detail=", ".join(f"{k} {v:.1e}" for k, v in parts.items()))


def _parabola_slope(t: FloatArray, p: FloatArray, at: int) -> FloatArray:
    """Derivative at t[at] of the quadratic (Lagrange) through three points."""
    x = t[at]
    d0 = ((x - t[1]) + (x - t[2])) / ((t[0] - t[1]) * (t[0] - t[2]))
    d1 = ((x - t[0]) + (x - t[2])) / ((t[1] - t[0]) * (t[1] - t[2]))
    d2 = ((x - t[0]) + (x - t[1])) / ((t[2] - t[0]) * (t[2] - t[1]))
    return np.asarray(d0 * p[0] + d1 * p[1] + d2 * p[2])


def interpolation(ctx: Context) -> CheckResult:
    """C2 interpolant vs OCCT GeomAPI_Interpolate (same parameters, tangents) and scipy."""
    name = "interpolation"
    cat = ctx.case.category
    if not cat.startswith("c2-"):
        return not_applicable(name, "not an interpolation case")
    d = ctx.case.data
    end = d["end"]
    pts = d["points"]
    t = interpolation_parameters(ctx)
    c = ctx.curve
    figures: dict[str, float] = {}
    res_extra: dict[str, Any] = {}
    oracle = _scipy_oracle(end, t, pts, d.get("tangents"))
    u = np.concatenate([ctx.random_parameters(name, 60), t[:-1]])
    mags = ctx.magnitudes(2)
    mine = c.derivatives(u, 2)
    if oracle is not None:
        ref = np.stack([oracle(u, k) for k in range(3)], axis=1)
        figures["scipy"] = float((vector_norm(mine - ref, axis=-1).max(axis=0) / mags).max())
    discrepancy = None
    figure = None
    if not occt.available():
        res_extra["occt"] = "OCP not installed"
    elif end == "periodic":
        ref_c = occt.interpolate(pts, t, periodic=True)
        geo = vector_norm(ref_c(u)[:, : c.dim] - mine[:, 0], axis=-1).max() / ctx.scale
        da = ref_c.derivatives(ctx.a, 2)
        db = ref_c.derivatives(ctx.b, 2, side="left")
        figure = float(vector_norm(da[2] - db[2]) / mags[2])
        discrepancy = (f"OCCT's periodic GeomAPI_Interpolate is C1 only: D2 jumps by"
                       f" {figure:.3e} (relative) at its seam; it differs from the C2 periodic"
                       f" interpolant by {geo:.1e} of the size")
    else:
        da = c.derivatives(ctx.a, 1)[1]
        db = c.derivatives(ctx.b, 1, side="left")[1]
        ref_c = occt.interpolate(pts, t, tangents=(da, db))
        ref = ref_c.derivatives(u, 2)[..., : c.dim]
        figures["OCCT"] = float((vector_norm(mine - ref, axis=-1).max(axis=0) / mags).max())
    if not figures:
        return skipped(name, "no oracle available for this end condition")
    worst = max(figures.values())
    res = result(name, worst, "max relative error of D0..D2 vs the oracles", count=u.size,
                 detail=", ".join(f"vs {k} {v:.1e}" for k, v in figures.items()),
                 occt_discrepancy=discrepancy, occt_figure=figure)
    res.extra.update(res_extra)
    return res


def _scipy_oracle(end: str, t: FloatArray, pts: FloatArray,
                  tangents: Any) -> Any:
    from scipy.interpolate import CubicSpline

    if end == "natural":
        cs = CubicSpline(t, pts, bc_type="natural")
    elif end == "not-a-knot":
        if len(pts) < 4:
            return None
        cs = CubicSpline(t, pts, bc_type="not-a-knot")
    elif end == "clamped":
        cs = CubicSpline(t, pts, bc_type=((1, tangents[0]), (1, tangents[1])))
    elif end == "periodic":
        cs = CubicSpline(t, np.vstack([pts, pts[:1]]), bc_type="periodic")
    else:
        return None

    def evaluate(u: FloatArray, k: int) -> FloatArray:
        return np.asarray(cs(u, k))
    return evaluate


_ = (math, skipped)
