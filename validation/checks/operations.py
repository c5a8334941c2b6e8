"""Knot insertion and degree elevation vs OCCT (same poles), and the STEP round trip."""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from splinecad import BSplineCurve
from splinecad import knots as _knots
from splinecad._scale import vector_norm
from splinecad.errors import SplineError

from .. import occt
from .base import TOL, CheckResult, Context, FloatArray, not_applicable, result, skipped
from .exact import exact_derivatives


def _data(c: BSplineCurve) -> tuple[FloatArray, FloatArray, FloatArray | None]:
    if c.is_periodic:
        assert c.periodic_knots is not None
        return c.periodic_control_points, c.periodic_knots, c.periodic_weights
    return c.control_points, c.knots, c.weights


def representation_difference(ctx: Context, mine: BSplineCurve, ref: BSplineCurve) -> float:
    """Max relative difference of poles, knots and weights (inf when the shapes differ)."""
    pm, km, wm = _data(mine)
    pr, kr, wr = _data(ref)
    if (pm.shape != pr.shape or km.shape != kr.shape or (wm is None) != (wr is None)
            or mine.degree != ref.degree or mine.is_periodic != ref.is_periodic):
        return float("inf")
    d = max(float(np.abs(pm - pr[:, : pm.shape[1]]).max()) / ctx.scale,
            float(np.abs(km - kr).max()) / max(ctx.length, float(np.abs(km).max())))
    if wm is not None and wr is not None:
        d = max(d, float(np.abs(wm - wr).max() / np.abs(wr).max()))
    return d


def geometry_difference(ctx: Context, a: BSplineCurve, b: BSplineCurve) -> float:
    """Max relative distance between two curves at random parameters and the knots."""
    u = np.concatenate([ctx.random_parameters("geometry", 60), ctx.knot_values()])
    u = u[u < ctx.b]
    pa = a(u)
    pb = b(u)[:, : pa.shape[1]]
    return float(vector_norm(pa - pb, axis=-1).max() / ctx.scale)


def _describe(c: BSplineCurve) -> str:
    flat = c.periodic_knots if c.is_periodic else c.knots
    assert flat is not None
    _, m = _knots.multiplicities(flat)
    return f"degree {c.degree}, {len(_data(c)[0])} poles, mults {m.tolist()}"


def _compare_with_occt(ctx: Context, name: str, what: str, mine: BSplineCurve, handle: Any,
                       moved: float, detail: str) -> CheckResult:
    """splinecad's result vs OCCT's: the same poles/knots/weights, else the geometry.

    When the representations differ, OCCT's own geometry change (its curve
    before vs after the operation, both evaluated by OCCT) is measured: where
    OCCT changed its own curve, that is an OCCT discrepancy and splinecad is
    judged on its own geometry change only.
    """
    d = ctx.curve.dim
    try:
        ref = occt.back(handle, d)
    except SplineError as exc:  # e.g. NaN poles: OCCT's operation broke its own curve
        res = result(name, moved, "max relative geometry change of splinecad's result",
                     count=1, detail=detail + f"; OCCT's result is unusable: {exc}")
        res.occt_discrepancy = (f"OCCT's {what} returned an invalid curve ({exc});"
                                f" input {_describe(ctx.curve)}")
        return res
    rep = representation_difference(ctx, mine, ref)
    quantity = f"max relative difference of poles/knots/weights vs OCCT {what}"
    if rep <= TOL:
        return result(name, max(rep, moved), quantity, count=len(_data(mine)[0]),
                      detail=detail + f"; same poles as OCCT ({rep:.1e}), own change {moved:.1e}")
    # the poles differ: which result keeps the geometry?  Decide in exact arithmetic.
    t = ctx.random_parameters("exact-geometry", 5)
    exact_in = np.stack([exact_derivatives(ctx.curve, x, 0)[0] for x in t])
    err_mine = max(float(vector_norm(exact_derivatives(mine, x, 0)[0] - e))
                   for x, e in zip(t, exact_in)) / ctx.scale
    err_occt = max(float(vector_norm(exact_derivatives(ref, x, 0)[0][:d] - e))
                   for x, e in zip(t, exact_in)) / ctx.scale
    note = (f"exact geometry change: splinecad {err_mine:.1e}, OCCT {err_occt:.1e}")
    if err_mine <= TOL < err_occt:
        u = np.concatenate([ctx.random_parameters("geometry", 60), ctx.knot_values()])
        u = u[u < ctx.b]
        after = occt.derivatives(handle, u)[:, 0, :d]
        before = occt.derivatives(ctx.occ, u)[:, 0, :d]
        occ_self = float(vector_norm(after - before, axis=-1).max() / ctx.scale)
        if occ_self <= TOL:  # OCCT kept its curve: the bridge read OCCT's result wrongly
            return result(name, err_occt, "max relative exact geometry change of OCCT's result"
                          " as read by splinecad.occ.from_occ", count=t.size,
                          detail=detail + f"; OCCT itself kept the curve ({occ_self:.1e}) but"
                          f" from_occ reads other poles; {note}")
        res = result(name, err_mine, "max relative exact geometry change of splinecad's result",
                     count=t.size, detail=detail + f"; poles differ from OCCT's by {rep:.1e};"
                     f" {note}")
        res.occt_discrepancy = (f"OCCT's {what} moved the curve by {err_occt:.3e} of the size"
                                f" (exact arithmetic; OCCT's own evaluation: {occ_self:.1e});"
                                f" input {_describe(ctx.curve)}")
        res.occt_figure = err_occt
        return res
    if err_mine <= TOL and err_occt <= TOL:
        return result(name, rep, quantity, count=len(_data(mine)[0]),
                      detail=detail + f"; both keep the geometry but the poles differ; {note}")
    u = np.concatenate([ctx.random_parameters("geometry", 60), ctx.knot_values()])
    u = u[u < ctx.b]
    after = occt.derivatives(handle, u)[:, 0, :d]
    detail += f"; {note}"
    geo = float(vector_norm(mine(u) - after, axis=-1).max() / ctx.scale)
    if not np.isfinite(rep):
        detail += f"; OCCT {_describe(ref)}"
    elif geo <= TOL:
        detail += "; same geometry as OCCT but splinecad.occ.from_occ reads other poles"
    return result(name, max(rep, geo, moved), quantity, count=len(_data(mine)[0]),
                  detail=detail + f"; vs OCCT geometry {geo:.1e}, poles {rep:.1e},"
                                  f" own change {moved:.1e}")


def insert_knot(ctx: Context) -> CheckResult:
    """splinecad insert_knot vs OCCT InsertKnot: the same knots, poles and weights."""
    name = "insert-knot"
    c = ctx.curve
    rng = ctx.rng(name)
    p = c.degree
    inner, mults = ctx.interior_knots()
    limit = p  # what OCCT can hold at an interior knot (and at a closed curve's seam)
    choices = [(float(u), int(m)) for u, m in zip(inner, mults) if m < limit]
    if choices and rng.random() < 0.5:
        u, current = choices[int(rng.integers(0, len(choices)))]
    else:
        u, current = float(rng.uniform(ctx.a + 0.1 * ctx.length, ctx.b - 0.1 * ctx.length)), 0
    times = int(rng.integers(1, max(limit - current, 1) + 1))
    mine = c.insert_knot(u, times)
    moved = geometry_difference(ctx, c, mine)
    detail = f"u = {u:.6g} x{times}; splinecad {_describe(mine)}"
    if ctx.occ is None:
        return result(name, moved, "max relative geometry change after insertion",
                      count=1, detail=f"{detail}; OCCT n/a ({ctx.occ_reason})")
    try:
        handle = occt.insert_knot(c, u, times)
    except SplineError as exc:  # an OCCT limit the bridge reports before calling OCCT
        return result(name, moved, "max relative geometry change after insertion", count=1,
                      detail=f"{detail}; OCCT n/a: {exc}")
    return _compare_with_occt(ctx, name, "InsertKnot", mine, handle, moved, detail)


def elevate_degree(ctx: Context) -> CheckResult:
    """splinecad elevate_degree vs OCCT IncreaseDegree (same poles).

    splinecad clamps an unclamped curve first; OCCT is given the same clamped
    curve, since its IncreaseDegree fails on unclamped non-periodic curves
    (Standard_OutOfRange, or poles inconsistent with the knots; probed on 7.9.3).
    """
    name = "elevate-degree"
    c = ctx.curve
    mine = c.elevate_degree(1)
    moved = geometry_difference(ctx, c, mine)
    detail = f"splinecad {_describe(mine)}"
    if ctx.occ is None or c.degree + 1 > occt.OCCT_MAX_DEGREE:
        why = ctx.occ_reason or f"degree {c.degree + 1} > OCCT's maximum 25"
        return result(name, moved, "max relative geometry change after elevation", count=1,
                      detail=f"{detail}; OCCT n/a ({why})")
    base = c if (c.is_clamped or c.is_periodic) else c.clamped()
    handle = occt.increase_degree(base, c.degree + 1)
    if base is not c:
        detail += "; OCCT given the clamped form"
    return _compare_with_occt(ctx, name, "IncreaseDegree", mine, handle, moved, detail)


def step_roundtrip(ctx: Context) -> CheckResult:
    """write_step, then read_step and OCCT's plain STEPControl_Reader: bit-identical knots,
    poles and weights (periodic curves come back periodic from read_step)."""
    name = "step-roundtrip"
    fns = occt.step_functions()
    if fns is None:
        return skipped(name, "not available yet: splinecad.step.write_step/read_step")
    if ctx.occ is None:
        return not_applicable(name, str(ctx.occ_reason))
    write_step, read_step = fns
    c = ctx.curve
    with tempfile.TemporaryDirectory(prefix="splinecad-step-") as tmp:
        path = Path(tmp) / "case.step"
        write_step([c], path)
        try:  # a non-periodic curve must come back as written, never re-periodized
            items = read_step(path, periodic=c.is_periodic)
        except TypeError:
            items = read_step(path)
        plain = _plain_occt_read(path)
    curves = [occt.curve_of(it) for it in items]
    if len(curves) != 1 or len(plain) != 1:
        res = result(name, float("inf"), "curves read back", count=len(curves))
        res.detail = f"wrote 1 curve, read {len(curves)} (OCCT's reader: {len(plain)})"
        return res
    back = curves[0]
    if back.dim != c.dim:
        back = _trim_dim(back, c.dim)
    quantity = "max relative difference of poles/knots/weights after STEP (both readers)"
    count = len(_data(c)[0])
    if back.is_periodic != c.is_periodic:
        geo = geometry_difference(ctx, c, back)
        return result(name, float("inf"), quantity, tol=0.0, count=count,
                      detail=f"written {_describe(c)}, read_step gave {_describe(back)};"
                             f" geometry difference {geo:.1e}")
    rep = representation_difference(ctx, c, back)
    # OCCT's reader alone: the arrays written (unwrapped ones for a closed curve, which it
    # re-periodizes unless its degree is 1 or its ends meet only to more than 1e-8)
    raw = _raw_difference(ctx, c, plain[0])
    if plain[0].is_periodic and not c.is_periodic:
        raw = float("inf")
    detail = ("periodic: STEP holds it un-periodized, read back periodic" if c.is_periodic
              else "bit-exact expected")
    if raw != 0.0:
        detail += f"; OCCT's plain reader gave {_describe(plain[0])} (difference {raw:.1e})"
    return result(name, max(rep, raw), quantity, tol=0.0, count=count, detail=detail)


def _plain_occt_read(path: Path) -> list[BSplineCurve]:
    """The B-spline edge curves of a STEP file read by OCCT's STEPControl_Reader alone."""
    from OCP.STEPControl import STEPControl_Reader

    from splinecad.occ import bspline_edges

    reader = STEPControl_Reader()
    reader.ReadFile(str(path))
    if reader.TransferRoots() == 0 or reader.OneShape().IsNull():
        return []
    return [rec.curve for rec in bspline_edges(reader.OneShape())]


def _raw_difference(ctx: Context, mine: BSplineCurve, ref: BSplineCurve) -> float:
    """Like representation_difference, on the (unwrapped) arrays, whatever the periodicity."""
    pm, km, wm = mine.control_points, mine.knots, mine.weights
    pr, kr, wr = ref.control_points, ref.knots, ref.weights
    if (pm.shape[0] != pr.shape[0] or km.shape != kr.shape or (wm is None) != (wr is None)
            or mine.degree != ref.degree):
        return float("inf")
    d = max(float(np.abs(pm - pr[:, : pm.shape[1]]).max()) / ctx.scale,
            float(np.abs(km - kr).max()) / max(ctx.length, float(np.abs(km).max())))
    if wm is not None and wr is not None:
        d = max(d, float(np.abs(wm - wr).max() / np.abs(wr).max()))
    return d


def _trim_dim(c: BSplineCurve, dim: int) -> BSplineCurve:
    if c.is_periodic:
        return BSplineCurve.closed(c.periodic_control_points[:, :dim], c.degree,
                                   knots=c.periodic_knots, weights=c.periodic_weights)
    return BSplineCurve(c.control_points[:, :dim], c.knots, c.degree, weights=c.weights)
