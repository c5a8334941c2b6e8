"""Curve editing vs OCCT: segment, reversal, seam, join, degree reduction.

Each check measures splinecad's result against the input curve itself (the
geometry an editing operation must keep) and compares it with OCCT's routine;
where the two differ beyond rounding, exact arithmetic (the same double data
evaluated in mpmath at 40 digits, :func:`validation.tolerance.exact_derivatives`)
decides which one moved the curve, and OCCT's misses are OCCT discrepancies.

Tolerances come from the conditioning of what is compared, never the curve's
size alone: a point evaluated in float64 is off by at most
:func:`~validation.tolerance.derivative_bounds` (order 0, per parameter, from
the span's data); a control point made by knot insertion (``segment``,
``with_seam_at``) is a de Boor intermediate and carries at most
``GROWTH * gamma_(3 p + 3)`` of the coordinates' magnitude on its span; a
parameter moved by a knot shift or reflection (``reversed``, seams, joins)
moves the point by ``|C'|`` times its rounding.

* ``segment``: ``curve.segment(t0, t1)`` (across the seam of closed curves,
  sometimes exactly at a knot, sometimes 1e-11 of the domain from one) vs
  ``Geom_BSplineCurve::Segment``.
* ``reversed``: ``curve.reversed()`` vs ``Reverse()``; ``ReversedParameter``
  vs ``a + b - u``.
* ``seam``: ``closed.with_seam_at(u)`` vs ``InsertKnot`` + ``SetOrigin``.
* ``join``: the curve split into three pieces (one reversed back, one
  elevated, one made rational) and joined again, vs
  ``GeomConvert_CompCurveToBSplineCurve``.
* ``reduce-degree``: ``curve.elevate_degree().reduce_degree()`` gives the
  curve back (same poles), and a refined curve reduced piece by piece stays
  within its error bound (dense sampling, exact arithmetic at the knots); vs
  OCCT's Bezier decomposition (``GeomConvert_BSplineCurveToBezierCurve``, the
  first stage) and ``GeomConvert_ApproxCurve`` at degree p - 1 (its deviation
  and pole count beside splinecad's).
"""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np

from splinecad import BSplineCurve
from splinecad.errors import SplineError

from .. import occt
from ..tolerance import GROWTH, UNIT_ROUNDOFF, derivative_bounds, exact_derivatives
from .base import TOL, CheckResult, Context, FloatArray, not_applicable, result

_U = UNIT_ROUNDOFF


def edit_ops() -> Any:
    """:mod:`splinecad.occ_ops_edit`, or None without OCCT."""
    if not occt.available():
        return None
    try:
        return importlib.import_module("splinecad.occ_ops_edit")
    except ImportError:
        return None


def _arrays(c: BSplineCurve) -> tuple[FloatArray, FloatArray, FloatArray | None]:
    if c.is_periodic:
        assert c.periodic_knots is not None
        return c.periodic_control_points, c.periodic_knots, c.periodic_weights
    return c.control_points, c.knots, c.weights


def _insertion_bound(c: BSplineCurve) -> float:
    """How far a control point made by knot insertion may be off (absolute)."""
    p = c.degree
    g = (3 * p + 3) * _U / (1 - (3 * p + 3) * _U)
    mag = float(np.abs(c.control_points).max())
    w = c.weights
    if w is not None:  # homogeneous arithmetic: the weights' spread scales the rounding
        mag *= float(w.max() / w.min())
    return GROWTH * g * mag


def _pole_difference(mine: BSplineCurve, ref: BSplineCurve) -> tuple[float, float, float]:
    """(max pole difference, max knot difference, max weight difference); inf if shapes differ."""
    pm, km, wm = _arrays(mine)
    pr, kr, wr = _arrays(ref)
    if (pm.shape[0] != pr.shape[0] or km.shape != kr.shape or mine.degree != ref.degree
            or (wm is None) != (wr is None) or mine.is_periodic != ref.is_periodic):
        return float("inf"), float("inf"), float("inf")
    dp = float(np.abs(pm - pr[:, : pm.shape[1]]).max())
    dk = float(np.abs(km - kr).max())
    dw = 0.0 if wm is None or wr is None else float(np.abs(wm / wm[0] - wr / wr[0]).max())
    return dp, dk, dw


def _describe(c: BSplineCurve) -> str:
    pm, km, _ = _arrays(c)
    return (f"degree {c.degree}, {pm.shape[0]} poles, domain [{c.domain[0]:.6g},"
            f" {c.domain[1]:.6g}]{', rational' if c.is_rational else ''}")


def _samples(rng: np.random.Generator, lo: float, hi: float, knots: FloatArray,
             count: int = 40) -> FloatArray:
    inside = knots[(knots >= lo) & (knots <= hi)]
    return np.unique(np.concatenate([[lo, hi], rng.uniform(lo, hi, count), inside]))


def _geometry_ratio(curve: BSplineCurve, other: BSplineCurve, u: FloatArray, v: FloatArray,
                    extra: FloatArray | float, side: str = "right",
                    last_left: bool = False) -> tuple[float, float]:
    """max |other(v) - curve(u)| over its bound (both evaluations' + ``extra``), and the max.

    ``curve`` is evaluated from ``side`` (at a jump the other curve's right
    limit may be this one's left limit); ``last_left``: the last sample from
    the left (the end of a piece is its left limit).
    """
    sides = np.full(u.size, side)
    if last_left:
        sides[-1] = "left"
    ref = np.empty((u.size, curve.dim))
    bnd = np.empty(u.size)
    for sd in ("right", "left"):
        sel = sides == sd
        if sel.any():
            ref[sel] = curve.derivatives(u[sel], 0, side=sd)[:, 0]  # type: ignore[arg-type]
            bnd[sel] = derivative_bounds(curve, u[sel], 0, sd)[:, 0]  # type: ignore[arg-type]
    diff = np.linalg.norm(other(v)[:, : curve.dim] - ref, axis=-1)
    bound = bnd + derivative_bounds(other, v, 0)[:, 0] + extra
    return float(np.max(diff / bound)), float(diff.max())


def _exact_moved(curve: BSplineCurve, other: BSplineCurve, u: FloatArray,
                 v: FloatArray, side: str = "right") -> float:
    """max |other(v) - curve(u)| with both curves evaluated exactly (mpmath, 40 digits)."""
    worst = 0.0
    for x, y in zip(u.tolist(), v.tolist()):
        a = exact_derivatives(curve, x, 0, side, dps=40)[0]  # type: ignore[arg-type]
        b = exact_derivatives(other, y, 0, dps=40)[0][: curve.dim]
        worst = max(worst, float(np.linalg.norm(a - b)))
    return worst


def _speed(ctx: Context) -> float:
    return float(ctx.magnitudes(1)[1])


def _judge(ctx: Context, name: str, quantity: str, own_ratio: float, detail: str,
           mine: BSplineCurve, ref: BSplineCurve | None, pole_tol: float, knot_tol: float,
           what: str, u: FloatArray, v_mine: FloatArray, v_ref: FloatArray,
           exact_tol: float, side: str = "right") -> CheckResult:
    """The verdict: splinecad's own geometry, then the same poles as OCCT or exact referee."""
    res = result(name, own_ratio * TOL, quantity, count=u.size, detail=detail)
    if ref is None:
        return res
    dp, dk, dw = _pole_difference(mine, ref)
    if dp <= pole_tol and dk <= knot_tol and dw <= 64 * _U * max(1.0, pole_tol):
        res.detail += (f"; same poles/knots as OCCT's {what} (poles {dp:.1e}, knots {dk:.1e},"
                       f" allowed {pole_tol:.1e}/{knot_tol:.1e})")
        return res
    # they differ: exact arithmetic decides which one moved the curve
    k = min(u.size - 1, 6)
    pick = np.unique(np.linspace(0, u.size - 2, k).astype(int))  # not the end (a left limit)
    try:
        e_mine = _exact_moved(ctx.curve, mine, u[pick], v_mine[pick], side)
        e_ref = _exact_moved(ctx.curve, ref, u[pick], v_ref[pick], side)
    except SplineError as exc:
        e_mine, e_ref = 0.0, float("inf")
        res.detail += f"; OCCT's result cannot be evaluated at the parameters ({exc})"
    res.detail += (f"; poles differ from OCCT's {what} (poles {dp:.1e}, knots {dk:.1e});"
                   f" exact geometry change: splinecad {e_mine:.1e}, OCCT {e_ref:.1e}"
                   f" (allowed {exact_tol:.1e}); OCCT {_describe(ref)}")
    if e_mine > exact_tol:
        res.status = "fail"
        res.measured = max(res.measured or 0.0, e_mine / exact_tol * TOL)
        return res
    if e_ref > exact_tol:
        res.occt_discrepancy = (f"OCCT's {what} moved the curve by {e_ref:.3e} (exact"
                                f" arithmetic, {e_ref / ctx.scale:.1e} of the scale); input"
                                f" {_describe(ctx.curve)}")
        res.occt_figure = e_ref / ctx.scale
        res.discrepancy_of = "OCCT"
        res.discrepancy_kind = "geometry"
    return res


# -- segment -----------------------------------------------------------------------------
def _segment_ends(ctx: Context, rng: np.random.Generator) -> tuple[float, float, str]:
    c = ctx.curve
    a, b, length = ctx.a, ctx.b, ctx.length
    knots = ctx.knot_values()
    inner = knots[(knots > a) & (knots < b)]
    roll = rng.random()
    if c.is_periodic:
        t0 = float(rng.uniform(a, b))
        if inner.size and roll < 0.3:
            t0 = float(rng.choice(inner))
        t1 = t0 + float(rng.uniform(0.2, 1.0)) * length
        return t0, t1, "across the seam" if t1 > b else "inside one period"
    t0 = float(rng.uniform(a, a + 0.5 * length))
    t1 = float(rng.uniform(t0 + 0.1 * length, b))
    how = "random"
    if inner.size and roll < 0.25:
        t0 = float(rng.choice(inner))
        t1 = float(rng.uniform(t0 + 0.05 * (b - t0), b))
        how = "t0 at a knot"
    elif inner.size and roll < 0.4:
        k = float(rng.choice(inner))
        t0 = k + 1e-11 * length
        t1 = float(rng.uniform(t0 + 0.05 * (b - t0), b))
        how = "t0 1e-11 of the domain after a knot"
    elif roll < 0.5:
        t0, t1, how = a, b, "the whole domain"
    return t0, t1, how


def segment(ctx: Context) -> CheckResult:
    """curve.segment(t0, t1) keeps the curve on [t0, t1]; vs OCCT's Segment (same poles)."""
    name = "segment"
    c = ctx.curve
    rng = ctx.rng(name)
    t0, t1, how = _segment_ends(ctx, rng)
    if t1 - t0 <= 1e-9 * ctx.length:
        return not_applicable(name, "the drawn segment is too short")
    mine = c.segment(t0, t1)
    u = _samples(rng, t0, t1, mine.knots)
    ins = _insertion_bound(c)
    ratio, diff = _geometry_ratio(c, mine, u, u, ins, last_left=True)
    detail = (f"[{t0:.9g}, {t1:.9g}] ({how}); splinecad {_describe(mine)}; max |piece(u) -"
              f" curve(u)| {diff:.1e} ({ratio:.2f} of its bound)")
    quantity = "max |segment(u) - curve(u)| in units of its condition-aware bound x TOL"
    ops = edit_ops()
    if ctx.occ is None or ops is None:
        return result(name, ratio * TOL, quantity, count=u.size,
                      detail=detail + f"; OCCT n/a ({ctx.occ_reason})")
    try:
        ref = ops.occ_segment(ctx.occ, t0, t1)
    except SplineError as exc:
        res = result(name, ratio * TOL, quantity, count=u.size, detail=detail)
        res.occt_discrepancy = f"OCCT's Segment({t0:.17g}, {t1:.17g}) failed: {exc}"
        res.discrepancy_of, res.discrepancy_kind = "OCCT", "invalid-result"
        return res
    if ref.domain != mine.domain:
        ra, rb = ref.domain
        moved = max(abs(ra - t0), abs(rb - t1))
        res = result(name, ratio * TOL, quantity, count=u.size,
                     detail=detail + f"; OCCT's piece is on [{ra:.17g}, {rb:.17g}]")
        res.occt_discrepancy = (
            f"OCCT's Segment({t0:.17g}, {t1:.17g}) returned the piece on [{ra:.17g},"
            f" {rb:.17g}]: an end moved by {moved:.2e} ({moved / ctx.length:.1e} of the"
            f" domain, onto a knot); {how}")
        res.occt_figure = moved / ctx.length
        res.discrepancy_of, res.discrepancy_kind = "OCCT", "geometry"
        return res
    knot_tol = 4 * float(np.spacing(max(abs(t0), abs(t1), ctx.length)))
    return _judge(ctx, name, quantity, ratio, detail, mine, ref, 2 * ins, knot_tol,
                  "Segment", u, u, u, 2 * ins)


# -- reversal ----------------------------------------------------------------------------
def reversed_check(ctx: Context) -> CheckResult:
    """curve.reversed() traverses the curve backwards; vs OCCT's Reverse/ReversedParameter."""
    name = "reversed"
    c = ctx.curve
    rng = ctx.rng(name)
    a, b = ctx.a, ctx.b
    mine = c.reversed()
    u = _samples(rng, a, b, ctx.knot_values())
    v = np.clip((a + b) - u, a, b)
    # the reflected knots and parameter round by an ulp of the domain's magnitude each: the
    # point moves by |C'| times that
    shift = 4 * float(np.spacing(max(abs(a), abs(b)))) * _speed(ctx)
    # reversed's right limit at a + b - u is the curve's left limit at u
    ratio, diff = _geometry_ratio(c, mine, u, v, shift, side="left")
    detail = (f"max |reversed(a + b - u) - curve(u)| {diff:.1e} ({ratio:.2f} of its bound)"
              f"; {_describe(mine)}")
    quantity = "max |reversed(a + b - u) - curve(u)| in units of its bound x TOL"
    ops = edit_ops()
    if ctx.occ is None or ops is None:
        return result(name, ratio * TOL, quantity, count=u.size,
                      detail=detail + f"; OCCT n/a ({ctx.occ_reason})")
    ref = ops.occ_reversed(ctx.occ)
    v_ref = ops.occ_reversed_parameter(ctx.occ, u)
    par = float(np.abs(v_ref - v).max())
    knot_tol = 4 * float(np.spacing(max(abs(a), abs(b))))
    res = _judge(ctx, name, quantity, ratio, detail, mine, ref, 0.0, knot_tol, "Reverse",
                 u, v, np.clip(v_ref, a, b), shift + 2 * _insertion_bound(c), side="left")
    if ref.domain != mine.domain:
        res.detail += (f"; OCCT's reversed curve has the domain [{ref.domain[0]:.9g},"
                       f" {ref.domain[1]:.9g}], not [{a:.9g}, {b:.9g}]: Reverse reflects the"
                       " whole knot vector, ReversedParameter the domain")
    res.detail += f"; ReversedParameter vs a + b - u {par:.1e}"
    if par > knot_tol:
        res.occt_discrepancy = (f"OCCT's ReversedParameter differs from a + b - u by {par:.2e}"
                                f" (allowed {knot_tol:.1e})")
        res.occt_figure = par / ctx.length
        res.discrepancy_of, res.discrepancy_kind = "OCCT", "geometry"
    return res


# -- seam ----------------------------------------------------------------------------------
def seam(ctx: Context) -> CheckResult:
    """closed.with_seam_at(u) is the same closed curve; vs OCCT's InsertKnot + SetOrigin."""
    name = "seam"
    c = ctx.curve
    if not c.is_periodic:
        return not_applicable(name, "open curve (with_seam_at is for closed curves)")
    rng = ctx.rng(name)
    a, b = ctx.a, ctx.b
    inner, _ = ctx.interior_knots()
    inner = inner[inner > a]
    if inner.size and rng.random() < 0.4:
        x, how = float(rng.choice(inner)), "at a knot"
    else:
        x, how = float(rng.uniform(a, b)), "between knots (inserted)"
    mine = c.with_seam_at(x)
    lo, hi = mine.domain
    v = _samples(rng, lo, hi, mine.knots)
    v = v[v < hi]
    period = b - a
    u = np.where(v >= b, v - period, v)
    ins = _insertion_bound(c)
    shift = 4 * float(np.spacing(max(abs(a), abs(b), abs(hi)))) * _speed(ctx)
    ratio, diff = _geometry_ratio(c, mine, u, v, ins + shift)
    detail = (f"seam at {x:.9g} ({how}); new domain [{lo:.9g}, {hi:.9g}]; max |new(v) -"
              f" curve(v)| {diff:.1e} ({ratio:.2f} of its bound)")
    quantity = "max |with_seam_at(u)(v) - curve(v)| in units of its bound x TOL"
    ops = edit_ops()
    if ctx.occ is None or ops is None:
        return result(name, ratio * TOL, quantity, count=v.size,
                      detail=detail + f"; OCCT n/a ({ctx.occ_reason})")
    try:
        ref = ops.occ_set_origin(ctx.occ, x)
    except SplineError as exc:
        res = result(name, ratio * TOL, quantity, count=v.size, detail=detail)
        res.occt_discrepancy = f"OCCT's InsertKnot + SetOrigin failed: {exc}"
        res.discrepancy_of, res.discrepancy_kind = "OCCT", "invalid-result"
        return res
    knot_tol = 4 * float(np.spacing(max(abs(hi), period)))
    return _judge(ctx, name, quantity, ratio, detail, mine, ref, 2 * ins, knot_tol,
                  "InsertKnot + SetOrigin", u, v, v, 2 * ins + shift)
