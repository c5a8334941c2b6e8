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
* ``join``: the curve split into three pieces (one elevated; the weights of
  the other two scaled by 3 and 0.37, or made rational with those weights, so
  the end weights disagree at both junctions) and joined again, vs
  ``GeomConvert_CompCurveToBSplineCurve``.
* ``reduce-degree``: ``curve.elevate_degree().reduce_degree()`` gives the
  curve back (same poles), and a refined curve reduced piece by piece stays
  within its error bound (dense sampling, exact arithmetic at the knots); a
  closed curve both as a closed curve (same periodic knots and poles back; the
  refined closed curve within the bound with its seam removal) and opened at
  the seam; vs
  OCCT's Bezier decomposition (``GeomConvert_BSplineCurveToBezierCurve``, the
  first stage) and ``GeomConvert_ApproxCurve`` at degree p - 1 (its deviation
  and pole count beside splinecad's).
"""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np

from splinecad import BSplineCurve
from splinecad._scale import vector_norm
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
    diff = vector_norm(other(v)[:, : curve.dim] - ref, axis=-1)
    bound = bnd + derivative_bounds(other, v, 0)[:, 0] + extra
    return float(np.max(diff / bound)), float(diff.max())


def _exact_moved(curve: BSplineCurve, other: BSplineCurve, u: FloatArray,
                 v: FloatArray, side: str = "right") -> float:
    """max |other(v) - curve(u)| with both curves evaluated exactly (mpmath, 40 digits)."""
    worst = 0.0
    if curve.is_periodic:  # a segment across the seam samples past the period's end
        u = curve._wrap(np.asarray(u, dtype=np.float64).copy(), side)  # type: ignore[arg-type]
    for x, y in zip(u.tolist(), v.tolist()):
        a = exact_derivatives(curve, x, 0, side, dps=40)[0]  # type: ignore[arg-type]
        b = exact_derivatives(other, y, 0, dps=40)[0][: curve.dim]
        worst = max(worst, float(vector_norm(a - b)))
    return worst


def _end_weights(c: BSplineCurve) -> tuple[float, float]:
    w = c.weights
    return (1.0, 1.0) if w is None else (float(w[0]), float(w[-1]))


def _speed(ctx: Context) -> float:
    return float(ctx.magnitudes(1)[1])


def _occt_or_result(ctx: Context, name: str, ratio: float, quantity: str, count: int,
                    detail: str) -> tuple[Any, CheckResult]:
    """(OCCT's editing operations or None, the result from splinecad's own ratio).

    Without OCCT the result says why (``OCCT n/a``) and is the verdict.
    """
    ops = edit_ops()
    if ctx.occ is None or ops is None:
        return None, result(name, ratio * TOL, quantity, count=count,
                            detail=detail + f"; OCCT n/a ({ctx.occ_reason})")
    return ops, result(name, ratio * TOL, quantity, count=count, detail=detail)


def _occt_failed(res: CheckResult, what: str, exc: Exception) -> CheckResult:
    """``res`` with OCCT's failure to compute its reference listed as OCCT's discrepancy."""
    res.occt_discrepancy = f"{what} failed: {exc}"
    res.discrepancy_of, res.discrepancy_kind = "OCCT", "invalid-result"
    return res


def _judge(ctx: Context, name: str, quantity: str, own_ratio: float, detail: str,
           mine: BSplineCurve, ref: BSplineCurve | None, pole_tol: float, knot_tol: float,
           what: str, u: FloatArray, v_mine: FloatArray, v_ref: FloatArray,
           exact_tol: float, side: str = "right", kind: str = "geometry") -> CheckResult:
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
        res.discrepancy_kind = kind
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
    ops, res = _occt_or_result(ctx, name, ratio, quantity, u.size, detail)
    if ops is None:
        return res
    try:
        ref = ops.occ_segment(ctx.occ, t0, t1)
    except SplineError as exc:
        return _occt_failed(res, f"OCCT's Segment({t0:.17g}, {t1:.17g})", exc)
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
        res.discrepancy_of, res.discrepancy_kind = "OCCT", "segment-snap"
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
    ops, res = _occt_or_result(ctx, name, ratio, quantity, u.size, detail)
    if ops is None:
        return res
    ref = ops.occ_reversed(ctx.occ)
    v_ref = ops.occ_reversed_parameter(ctx.occ, u)
    par = float(np.abs(v_ref - v).max())
    knot_tol = 4 * float(np.spacing(max(abs(a), abs(b))))
    res = _judge(ctx, name, quantity, ratio, detail, mine, ref, 0.0, knot_tol, "Reverse",
                 u, v, np.clip(v_ref, a, b), shift + 2 * _insertion_bound(c), side="left",
                 kind="reverse-domain")
    if ref.domain != mine.domain:
        res.detail += (f"; OCCT's reversed curve has the domain [{ref.domain[0]:.9g},"
                       f" {ref.domain[1]:.9g}], not [{a:.9g}, {b:.9g}]: Reverse reflects the"
                       " whole knot vector, ReversedParameter the domain")
    res.detail += f"; ReversedParameter vs a + b - u {par:.1e}"
    if par > knot_tol:
        res.occt_discrepancy = (f"OCCT's ReversedParameter differs from a + b - u by {par:.2e}"
                                f" (allowed {knot_tol:.1e})")
        res.occt_figure = par / ctx.length
        res.discrepancy_of, res.discrepancy_kind = "OCCT", "reverse-domain"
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
    ops, res = _occt_or_result(ctx, name, ratio, quantity, v.size, detail)
    if ops is None:
        return res
    try:
        ref = ops.occ_set_origin(ctx.occ, x)
    except SplineError as exc:
        return _occt_failed(res, "OCCT's InsertKnot + SetOrigin", exc)
    knot_tol = 4 * float(np.spacing(max(abs(hi), period)))
    return _judge(ctx, name, quantity, ratio, detail, mine, ref, 2 * ins, knot_tol,
                  "InsertKnot + SetOrigin", u, v, v, 2 * ins + shift)


# -- join ----------------------------------------------------------------------------------
def join(ctx: Context) -> CheckResult:
    """The curve cut in three (one piece elevated, one rational) and joined: the curve again."""
    import splinecad

    name = "join"
    c = ctx.curve
    rng = ctx.rng(name)
    a, b = ctx.a, ctx.b
    base = c.clamped() if c.is_periodic else c
    u1, u2 = np.sort(rng.uniform(a + 0.1 * ctx.length, b - 0.1 * ctx.length, 2))
    if u2 - u1 < 0.05 * ctx.length:
        u2 = min(u1 + 0.05 * ctx.length, b - 0.01 * ctx.length)
    pieces = [base.segment(a, float(u1)), base.segment(float(u1), float(u2)),
              base.segment(float(u2), b)]
    notes = []
    if c.degree < 12:
        pieces[1] = pieces[1].elevate_degree()
        notes.append("middle piece elevated")
    # unequal weights at both junctions: the middle and last pieces' weights scaled by 3
    # and 0.37 (the same curves), so join must match each piece's weights to the
    # previous end weight; a polynomial piece becomes rational with those weights
    for k, f in ((1, 3.0), (2, 0.37)):
        q = pieces[k]
        w = f * (q.weights if q.weights is not None else np.ones(q.n_control))
        pieces[k] = BSplineCurve(q.control_points, q.knots, q.degree, weights=w)
    notes.append("middle and last weights x3 and x0.37 (end weights "
                 + ", ".join(f"{_end_weights(q)[0]:.3g}..{_end_weights(q)[1]:.3g}"
                             for q in pieces) + ")")
    tol = 1e-9 * max(c.size, np.finfo(float).tiny)
    mine = splinecad.join(pieces, tol=tol)
    # a gap far above tol is refused, naming the piece
    moved = pieces[2].transformed(np.hstack([np.eye(c.dim), np.full((c.dim, 1), 1e-3 * c.size)]))
    try:
        splinecad.join([pieces[0], pieces[1], moved], tol=tol)
        refused = "NOT refused"
    except splinecad.errors.JoinError as exc:
        refused = "refused" if exc.index == 2 else f"refused naming curves[{exc.index}]"
    u = _samples(rng, a, b, base.knots)
    ins = 2 * _insertion_bound(c)
    shift = 4 * float(np.spacing(max(abs(a), abs(b)))) * _speed(ctx)
    # the joined domain's end is the sum of the pieces' widths, rounded: clip to it
    v = np.clip(u, *mine.domain)
    ratio, diff = _geometry_ratio(c, mine, u, v, ins + shift, last_left=True)
    if refused != "refused":
        ratio = max(ratio, 1.0 / TOL)
    detail = (f"cut at {u1:.6g}, {u2:.6g} ({', '.join(notes) or 'as they are'}); joined"
              f" {_describe(mine)}; max |joined(u) - curve(u)| {diff:.1e} ({ratio:.2f} of its"
              f" bound); a 1e-3 gap {refused}")
    quantity = "max |join(pieces)(u) - curve(u)| in units of its bound x TOL"
    ops, res = _occt_or_result(ctx, name, ratio, quantity, u.size, detail)
    if ops is None:
        return res
    try:
        ref = ops.occ_join(pieces, tolerance=tol)
    except SplineError as exc:
        return _occt_failed(res, "OCCT's CompCurveToBSplineCurve", exc)
    dp, dk, _ = _pole_difference(mine, ref)
    if dp <= ins and dk <= 8 * float(np.spacing(max(abs(a), abs(b), ctx.length))):
        res.detail += f"; same poles/knots as OCCT (poles {dp:.1e}, knots {dk:.1e})"
        return res
    # OCCT removes the junction knots within its tolerance: compare the geometry exactly
    pick = np.unique(np.linspace(0, u.size - 2, min(u.size - 1, 6)).astype(int))
    if ref.domain != mine.domain:
        res.detail += f"; OCCT's domain [{ref.domain[0]:.17g}, {ref.domain[1]:.17g}]"
    inside = (u[pick] >= ref.domain[0]) & (u[pick] <= ref.domain[1])
    e_mine = _exact_moved(c, mine, u[pick], v[pick])
    e_ref = (_exact_moved(c, ref, u[pick][inside], u[pick][inside]) if inside.all()
             else float("inf"))
    allowed = tol + ins + shift
    res.detail += (f"; OCCT {_describe(ref)} (its junction knots removed within tolerance"
                   f" {tol:.1e}); exact geometry change: splinecad {e_mine:.1e}, OCCT"
                   f" {e_ref:.1e} (allowed {allowed:.1e})")
    if e_mine > ins + shift:
        res.status = "fail"
        res.measured = max(res.measured or 0.0, e_mine / (ins + shift) * TOL)
    if e_ref > allowed:
        res.occt_discrepancy = (f"OCCT's CompCurveToBSplineCurve moved the curve by"
                                f" {e_ref:.3e} (exact arithmetic), more than its tolerance"
                                f" {tol:.1e}; pieces {[_describe(q) for q in pieces]}")
        res.occt_figure = e_ref / ctx.scale
        res.discrepancy_of, res.discrepancy_kind = "OCCT", "composite-curve"
    return res


# -- degree reduction -------------------------------------------------------------------
def _bezier_difference(ctx: Context, base: BSplineCurve, ops: Any) -> str:
    """splinecad's Bezier pieces (the reduction's first stage) vs OCCT's decomposition."""
    from splinecad._reduce import _pieces
    from splinecad._removal import _centred, _uncentred

    p = base.degree
    pieces, _, _ = _pieces(_centred(base, None).astype(np.longdouble),
                           np.asarray(base.knots).astype(np.longdouble), p)
    try:
        ref = ops.occ_bezier_pieces(base)
    except SplineError as exc:
        return f"OCCT's Bezier decomposition failed: {exc}"
    if len(ref) != len(pieces):
        return f"OCCT gives {len(ref)} Bezier arcs, splinecad {len(pieces)}"
    worst = 0.0
    for mine_h, r in zip(pieces, ref):
        h = np.asarray(_uncentred(base, np.asarray(mine_h, dtype=np.float64)))
        pts = h[:, :-1] / h[:, -1:] if base.weights is not None else h
        worst = max(worst, float(np.abs(pts - r.control_points[:, : base.dim]).max()))
    return f"Bezier pieces vs OCCT's {worst / ctx.scale:.1e} of the scale"


def reduce_degree(ctx: Context) -> CheckResult:
    """elevate then reduce is the curve; a refined curve reduced stays within its bound."""
    from splinecad._reduce import reduction
    from splinecad.errors import DegreeReductionError

    name = "reduce-degree"
    c = ctx.curve
    if c.degree > 14:
        return not_applicable(name, f"degree {c.degree}: the elevated curve's reduction is"
                                    " checked up to degree 15")
    base = c.clamped()  # closed curves opened at the seam, unclamped ones clamped
    rng = ctx.rng(name)
    size = max(base.size, np.finfo(float).tiny)
    # 1. elevate then reduce: the same poles back, within the reduction's own bound
    up = base.elevate_degree()
    back = reduction(up)
    again = base._from_hom(back.hom, back.knots, base.degree)
    same_knots = bool(np.array_equal(again.knots, base.knots))
    pole = float(np.abs(again.control_points - base.control_points).max())
    if again.weights is not None and base.weights is not None:
        pole = max(pole, float(np.abs(again.weights / again.weights[0]
                                      - base.weights / base.weights[0]).max()) * ctx.scale)
    u = _samples(rng, ctx.a, ctx.b, base.knots, 60)
    ins = 2 * _insertion_bound(up)
    r1, d1 = _geometry_ratio(base, again, u, u, ins + back.bound * size, last_left=True)
    # the poles: the elevation's rounding, amplified as much as the reduction's bound says
    pole_tol = ins + 4 * back.bound * size
    r_pole = pole / pole_tol
    # 2. a refined curve reduced piece by piece: the deviation never above the bound
    inner, mults = _inner_knots(base)
    refined = base.refine(inner) if inner.size else base
    res = reduction(refined) if base.degree > 1 else back
    red = refined._from_hom(res.hom, res.knots, base.degree - 1) if base.degree > 1 else None
    r2 = 0.0
    d2 = 0.0
    api = "n/a (degree 1)"
    if red is not None and np.all(res.hom[:, -1] > 0 if base.weights is not None else True):
        r2, d2 = _geometry_ratio(refined, red, u, u, ins + res.bound * size, last_left=True)
        mids = 0.5 * (res.breaks[:-1] + res.breaks[1:])
        pick = np.unique(np.concatenate([res.breaks[:-1], mids]))[:8]
        exact = _exact_moved(refined, red, pick, pick) / (res.bound * size + ins)
        r2 = max(r2, exact)
        api = _api_contract(refined, res.bound, DegreeReductionError)
    worst = max(r1, r_pole, r2, 0.0 if same_knots else 1.0 / TOL, 0.0 if api == "ok" or
                api.startswith("n/a") else 1.0 / TOL)
    closed_note = ""
    if c.is_periodic:
        r3, closed_note = _closed_reduction_ratio(ctx, u)
        worst = max(worst, r3)
    detail = (f"{closed_note}elevate+reduce: knots {'same' if same_knots else 'DIFFER'},"
              f" poles {pole:.1e}"
              f" ({r_pole:.2f} of {pole_tol:.1e}), geometry {d1:.1e} ({r1:.2f} of its bound),"
              f" reduction bound {back.bound:.1e}; refined curve reduced: bound"
              f" {res.bound:.2e}, sampled+exact deviation {d2 / size:.2e} ({r2:.2f} of the"
              " bound);"
              f" tol contract {api}")
    quantity = "max of pole/geometry errors over their bounds (elevate+reduce, refined) x TOL"
    out = result(name, worst * TOL, quantity, count=u.size, detail=detail)
    ops = edit_ops()
    if ctx.occ is None or ops is None or up.degree > 25:
        out.detail += f"; OCCT n/a ({ctx.occ_reason or 'degree above 25'})"
        return out
    out.detail += "; " + _bezier_difference(ctx, base, ops)
    sources = [("", up, again.n_control)]
    if c.is_periodic:  # OCCT's approximation of the closed curve itself, too
        sources.append(("closed curve: ", c.elevate_degree(), c.periodic_control_points.shape[0]))
    cont = int(min(2, max(0, (c.degree - 1) // 2)))
    for label, src, mine_n in sources:
        try:
            ref, max_err = ops.occ_approximate(src, c.degree,
                                               tolerance=max(1e-9 * size, 1e-12),
                                               continuity=cont)
        except SplineError as exc:
            out.detail += f"; {label}OCCT ApproxCurve failed: {exc}"
            continue
        occ_dev = float(vector_norm(ref(u)[:, : c.dim] - src(u), axis=-1).max())
        out.detail += (f"; {label}OCCT ApproxCurve at degree {c.degree} (C{cont}):"
                       f" {ref.n_control} poles{' (open)' if label and not ref.is_periodic else ''}"
                       f" (splinecad {mine_n}), deviation {occ_dev / size:.1e} of the size"
                       f" (reports {max_err / size:.1e})")
        if out.occt_discrepancy:
            continue
        if occ_dev > 10 * max(max_err, 1e-9 * size) + ins:
            out.occt_discrepancy = (f"OCCT's GeomConvert_ApproxCurve ({label or 'open curve'})"
                                    f" reports MaxError {max_err:.2e} but deviates by"
                                    f" {occ_dev:.2e}")
            out.occt_figure = occ_dev / size
            out.discrepancy_of, out.discrepancy_kind = "OCCT", "approximation"
        elif c.weights is None and occ_dev > 1e3 * 1e-9 * size:
            # the curve is exactly of degree p (it was elevated), and polynomial: OCCT's
            # polynomial approximation could reach the tolerance and does not
            out.occt_discrepancy = (
                f"OCCT's GeomConvert_ApproxCurve at degree {c.degree} (C{cont}) of the"
                f" {label[:-2] or 'open curve'}, asked for 1e-9 of the size, deviates by"
                f" {occ_dev / size:.2e} of it with {ref.n_control} poles; the curve is"
                f" exactly of that degree (splinecad's reduction: {mine_n} poles,"
                f" {d1 / size:.1e})")
            out.occt_figure = occ_dev / size
            out.discrepancy_of, out.discrepancy_kind = "OCCT", "approximation"
    return out


def _closed_reduction_ratio(ctx: Context, u: FloatArray) -> tuple[float, str]:
    """A closed curve reduced as a closed curve: elevate + reduce gives it back (same
    periodic knots and poles); refined and reduced it stays within the bound (sampled, and
    exactly at a few parameters)."""
    from splinecad._reduce import closed_reduction

    c = ctx.curve
    size = max(c.size, np.finfo(float).tiny)
    up = c.elevate_degree()
    try:
        back, bound, _, seam_dev = closed_reduction(up)
    except SplineError as exc:
        return 1.0 / TOL, f"closed elevate+reduce FAILED ({exc}); "
    kb, kc = back.periodic_knots, c.periodic_knots
    same = kb is not None and kc is not None and bool(np.array_equal(kb, kc))
    ins = 2 * _insertion_bound(up)
    pole = (float(np.abs(back.periodic_control_points - c.periodic_control_points).max())
            if same and back.periodic_control_points.shape == c.periodic_control_points.shape
            else float("inf"))
    r_pole = pole / (ins + 4 * bound * size)
    v = u[u < ctx.b]
    r1, d1 = _geometry_ratio(c, back, v, v, ins + bound * size)
    worst = max(r1, r_pole, 0.0 if same else 1.0 / TOL)
    note = (f"closed elevate+reduce: periodic knots {'same' if same else 'DIFFER'}, poles"
            f" {pole:.1e} ({r_pole:.2f} of its bound), geometry {d1:.1e} ({r1:.2f}),"
            f" seam removal {seam_dev:.1e}")
    tau = c.periodic_knots
    assert tau is not None
    d, m = _knots_mults(tau)
    inner = d[1:-1][m[1:-1] < c.degree]
    if c.degree > 1:
        f = c.refine(inner) if inner.size else c
        try:
            red, bound2, _, seam2 = closed_reduction(f)
        except SplineError as exc:  # weights <= 0, too few points: the contract's refusals
            return worst, note + f"; refined closed reduction refused ({exc}); "
        allowed = ins + bound2 * size
        r2, d2 = _geometry_ratio(f, red, v, v, allowed)
        pick = v[np.unique(np.linspace(0, v.size - 1, 6).astype(int))]
        exact = _exact_moved(f, red, pick, pick) / allowed
        worst = max(worst, r2, exact)
        note += (f"; refined closed curve reduced: bound {bound2:.2e} (seam {seam2:.1e}),"
                 f" deviation {d2 / size:.2e} ({max(r2, exact):.2f} of the bound)")
    return worst, note + "; open: "


def _knots_mults(k: FloatArray) -> tuple[FloatArray, Any]:
    from splinecad import knots as _knots

    return _knots.multiplicities(np.asarray(k))


def _inner_knots(c: BSplineCurve) -> tuple[FloatArray, Any]:
    from splinecad import knots as _knots

    d, m = _knots.multiplicities(np.asarray(c.knots))
    a, b = c.domain
    sel = (d > a) & (d < b) & (m <= c.degree)
    return d[sel], m[sel]


def _api_contract(curve: BSplineCurve, bound: float, error: Any) -> str:
    """reduce_degree succeeds at tol just above its bound and raises just below it."""
    if not bound > 0 or not np.isfinite(bound):
        return "n/a (bound 0)"
    try:
        curve.reduce_degree(tol=bound * (1 + 1e-9))
    except error:
        return "raised at tol above its bound"
    try:
        curve.reduce_degree(tol=bound * (1 - 1e-9))
    except error as exc:
        return "ok" if exc.deviation == bound else f"deviation {exc.deviation} != {bound}"
    return "did not raise at tol below its bound"
