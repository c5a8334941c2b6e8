"""The two verdicts of the STEP audit on one curve: file quality and kernel agreement.

**Kernel agreement** -- splinecad's D0..D3 against OCCT's at random parameters
and at every knot (both limits).  Each order is compared with the sum of the two
kernels' rounding bounds (:func:`validation.tolerance.derivative_bounds`: from the
span's differenced control points, not the curve's size).  Where they differ by
more, exact rational arithmetic at the worst parameters decides (the mpmath path of
``exact_derivatives`` fails on zero knot gaps of rational curves): a
*kernel failure* is splinecad outside its own bound of the exact value; OCCT
outside its bound is an *OCCT discrepancy* (reported, not a failure).  scipy's
``BSpline`` is a third, independent column (informational).

**File quality** -- judged on the parameter range the edges use (the union of
their ranges, or the whole domain when no edge says): gaps (an error) and kinks
(tangent angle, a warning) at knots inside that range, G1/G2 at each knot and at
the seam of a closed curve (``splinecad.continuity``), nearly coincident knots,
degenerate spans (all control points of the span coincide) and tiny spans
(shorter than OCCT's confusion, 1e-7 model units), zero end legs, extreme
weight ratios.  Every figure is printed in full precision.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np

from splinecad import BSplineCurve
from splinecad import knots as _knots
from splinecad._scale import vector_norm

from . import occt
from .checks.evaluation import scipy_derivatives
from .tolerance import derivative_bounds, exact_derivatives

ORDERS = 3
Side = Literal["right", "left"]
#: Knots closer than this fraction of the domain are nearly coincident.
NEAR_KNOT = 1e-8
#: OCCT's Precision::Confusion(): shorter spans and closer points are "tiny".
CONFUSION = 1e-7
#: Weight ratios above this are reported.
WEIGHT_RATIO = 1e6
#: A tangent angle (degrees) above which a knot is a kink.
KINK_DEG = 1e-3
N_RANDOM = 24


class _Ctx:
    """What scipy_derivatives needs from a check context."""

    def __init__(self, curve: BSplineCurve) -> None:
        self.curve = curve
        self.a, self.b = curve.domain


def _parameters(curve: BSplineCurve, rng: np.random.Generator
                ) -> list[tuple[np.ndarray, Side]]:
    a, b = curve.domain
    d, _ = _knots.multiplicities(curve.knots)
    d = d[(d >= a) & (d <= b)]
    rand = np.sort(rng.uniform(a, b, N_RANDOM))
    return [(np.concatenate([rand, d[d < b]]), "right"), (d[d > a], "left")]


def _open(curve: BSplineCurve) -> BSplineCurve:
    """The curve as its own open arrays (how both kernels evaluate it)."""
    if not curve.is_periodic:
        return curve
    return BSplineCurve(curve.control_points, curve.knots, curve.degree, weights=curve.weights)


def kernel_agreement(curve: BSplineCurve, seed: int = 0) -> dict[str, Any]:
    """splinecad vs OCCT (exact arithmetic as referee) and vs scipy, in units of the bound."""
    rng = np.random.default_rng(seed)
    out: dict[str, Any] = {"status": "ok", "vs_occt": None, "vs_scipy": None,
                           "exact_splinecad": None, "exact_occt": None, "detail": ""}
    reason = occt.limitation(curve)
    groups = _parameters(curve, rng)
    ctx = _Ctx(_open(curve))
    handle = None if reason is not None else occt.to_occ(curve)
    worst_occ = worst_sci = 0.0
    worst_pts: list[tuple[float, Side, float]] = []
    per_order = np.zeros(ORDERS + 1)
    for u, side in groups:
        if u.size == 0:
            continue
        mine = curve.derivatives(u, ORDERS, side=side)  # type: ignore[arg-type]
        bound = derivative_bounds(ctx.curve, u, ORDERS, side)
        dim = curve.dim
        if handle is not None:
            ref = occt.derivatives(handle, u, side=side)[..., :dim]
            ratio = vector_norm(mine - ref, axis=-1) / (2 * bound + 1e-300)
            per_order = np.maximum(per_order, ratio.max(axis=0))
            worst_occ = max(worst_occ, float(ratio.max()))
            r = ratio.max(axis=1)
            for i in np.argsort(r)[::-1][:2]:
                if r[i] > 1:
                    worst_pts.append((float(u[i]), side, float(r[i])))
        sci = scipy_derivatives(ctx, u, side)  # type: ignore[arg-type]
        sr = vector_norm(mine - sci, axis=-1) / (2 * bound + 1e-300)
        worst_sci = max(worst_sci, float(sr.max()))
    out["vs_occt"] = None if handle is None else worst_occ
    out["vs_scipy"] = worst_sci
    out["per_order"] = per_order.tolist()
    if handle is None:
        out["detail"] = f"OCCT n/a: {reason}"
        return out
    if worst_occ <= 1:
        return out
    # exact arithmetic decides at the worst parameters
    worst_pts.sort(key=lambda x: -x[2])
    e_mine = e_occ = 0.0
    for u0, side, _ in worst_pts[:3]:
        uu = np.array([u0])
        exact = exact_derivatives(ctx.curve, u0, ORDERS, side)  # exact rationals
        bound = derivative_bounds(ctx.curve, uu, ORDERS, side)[0] + 1e-300
        mine = curve.derivatives(uu, ORDERS, side=side)[0]  # type: ignore[arg-type]
        ref = occt.derivatives(handle, uu, side=side)[0, :, : curve.dim]
        e_mine = max(e_mine, float((vector_norm(mine - exact, axis=-1) / bound).max()))
        e_occ = max(e_occ, float((vector_norm(ref - exact, axis=-1) / bound).max()))
    out["exact_splinecad"], out["exact_occt"] = e_mine, e_occ
    k = int(np.argmax(per_order))
    where = ", ".join(f"u = {u0!r} ({side})" for u0, side, _ in worst_pts[:3])
    note = (f"splinecad and OCCT differ by {worst_occ:.3g} x the bound (D{k}) at {where};"
            f" exact arithmetic: splinecad {e_mine:.3g} x its bound, OCCT {e_occ:.3g} x")
    if e_mine > 1:
        out["status"] = "fail"
    elif e_occ > 1:
        out["status"] = "occt"
    out["detail"] = note
    return out


def _used_range(curve: BSplineCurve, edges: list[dict[str, Any]]) -> tuple[float, float]:
    a, b = curve.domain
    spans = [(min(e["first"], e["last"]), max(e["first"], e["last"])) for e in edges
             if math.isfinite(e["first"]) and math.isfinite(e["last"])]
    if not spans or curve.is_periodic:
        return a, b
    return max(a, min(s[0] for s in spans)), min(b, max(s[1] for s in spans))


def _angle(c: Any) -> float | None:
    j = c.tangent_jump
    if j is None or not math.isfinite(j):
        return None
    return math.degrees(j)  # the angle between the unit tangents, in radians


def file_quality(curve: BSplineCurve, edges: list[dict[str, Any]]) -> dict[str, Any]:
    """Findings on the range the edges use: errors (gaps) and warnings, with figures."""
    from splinecad.continuity import continuity_at, join_continuity

    lo, hi = _used_range(curve, edges)
    errors: list[str] = []
    warnings: list[str] = []
    flat = curve.periodic_knots if curve.is_periodic else curve.knots
    assert flat is not None
    distinct, mults = _knots.multiplicities(flat)
    a, b = (float(x) for x in curve.domain)
    rows = []
    inner = [(float(x), int(m)) for x, m in zip(distinct, mults) if lo < x < hi]
    if curve.is_periodic:
        inner.insert(0, (a, int(mults[0])))
    for x, m in inner:
        c = continuity_at(curve, x)
        seam = curve.is_periodic and x == a
        angle = _angle(c)
        rows.append({"u": x, "multiplicity": m, "expected": curve.degree - m,
                     "parametric": "inf" if c.parametric == math.inf else int(c.parametric),
                     "geometric": int(c.geometric), "tangent_angle_deg": angle,
                     "curvature_jump": c.curvature_jump, "seam": seam})
        where = ("the seam" if seam else "knot") + f" u = {x!r} (multiplicity {m})"
        if c.geometric < 0:
            errors.append(f"gap at {where}: jump {c.jumps[0]:.3e} (relative)")
        elif c.geometric < 1 and angle is not None and angle > KINK_DEG:
            warnings.append(f"kink at {where}: tangent angle {angle:.6g} deg")
    if not curve.is_periodic and hi - lo > 0 and (lo, hi) == (a, b):
        ends = curve(np.array([a, b]))
        if vector_norm(ends[0] - ends[1]) <= CONFUSION:
            seam_c = join_continuity(curve, curve)
            angle = _angle(seam_c)
            rows.append({"u": b, "multiplicity": 0, "expected": None, "seam": True,
                         "parametric": ("inf" if seam_c.parametric == math.inf
                                        else int(seam_c.parametric)),
                         "geometric": int(seam_c.geometric), "tangent_angle_deg": angle,
                         "curvature_jump": seam_c.curvature_jump})
            if seam_c.geometric < 1 and angle is not None and angle > KINK_DEG:
                warnings.append(f"kink at the closing seam (u = {a!r} / {b!r}): tangent"
                                f" angle {angle:.6g} deg")
    sel = (distinct >= lo) & (distinct <= hi)
    d = distinct[sel]
    gaps = np.diff(d)
    length = b - a
    near = np.flatnonzero(gaps < NEAR_KNOT * length)
    if near.size:
        i = int(near[np.argmin(gaps[near])])
        warnings.append(f"{near.size} pair(s) of nearly coincident knots, closest"
                        f" {float(d[i])!r} and {float(d[i + 1])!r} (gap {gaps[i]:.3e},"
                        f" {gaps[i] / length:.2e} of the"
                        " domain)")
    p = curve.degree
    pts = np.asarray(curve.control_points)
    k = np.asarray(curve.knots)
    degenerate, tiny = [], []
    for j in range(p, curve.n_control):
        if not (k[j] < k[j + 1] and k[j + 1] > lo and k[j] < hi):
            continue
        if float(np.ptp(pts[j - p: j + 1], axis=0).max()) <= CONFUSION * 1e-5:
            degenerate.append(j)
        else:
            ends = curve(np.array([k[j], k[j + 1]]))
            mid = curve(np.array([(k[j] + k[j + 1]) / 2]))[0]
            reach = max(float(vector_norm(ends[1] - ends[0])),
                        float(vector_norm(mid - ends[0])))
            if reach < CONFUSION:
                tiny.append(j)
    if degenerate:
        j = degenerate[0]
        warnings.append(f"{len(degenerate)} degenerate span(s) (all control points coincide),"
                        f" first [{float(k[j])!r}, {float(k[j + 1])!r}]")
    if tiny:
        j = tiny[0]
        warnings.append(f"{len(tiny)} tiny span(s) (shorter than {CONFUSION:g}), first"
                        f" [{float(k[j])!r}, {float(k[j + 1])!r}]")
    if curve.weights is not None:
        ratio = float(curve.weights.max() / curve.weights.min())
        if ratio > WEIGHT_RATIO:
            warnings.append(f"weight ratio {ratio:.3e}")
    if curve.is_clamped and (lo, hi) == (a, b):
        for end, (i0, i1) in (("start", (0, 1)), ("end", (-1, -2))):
            if float(vector_norm(pts[i0] - pts[i1])) <= CONFUSION * 1e-5:
                warnings.append(f"zero leg at the {end}: the end tangent vanishes")
    status = "fail" if errors else "warn" if warnings else "ok"
    return {"status": status, "range": [lo, hi], "errors": errors, "warnings": warnings,
            "knot_continuity": rows}
