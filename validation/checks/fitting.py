"""Fitting vs OCCT: approximation within a tolerance (``GeomAPI_PointsToBSpline``).

* ``approximation`` (on the even case indices): points sampled from the case's curve (40 at equally
  spaced parameters, consecutive coincident ones dropped) are approximated by
  :func:`splinecad.approximate_curve` at ``tol = 1e-3`` of the curve's size,
  degree ``min(case degree, 5)``, closed for a closed case.  The referee is
  the global :meth:`~splinecad.BSplineCurve.closest_point` of every point on
  the result: the largest distance must be within ``tol`` plus the rounding
  of the distance itself (:func:`validation.tolerance.derivative_bounds` of
  the point, D0).  OCCT's ``GeomAPI_PointsToBSpline`` at the same degree and
  ``Tol3D = tol`` on the same points: both control-point counts are listed
  (``extra["control_points"]``).  OCCT is asked for continuity
  C^min(3, degree - 1): up to degree 4 that is splinecad's space (simple
  knots); there, using more control points than OCCT's result (when that
  one is within ``tol`` by the same referee) is a FAIL, the
  excess in ``extra["more_control_points_than_occt"]``: the contract of
  :func:`splinecad.approximate_curve`.  OCCT's own largest distance above
  ``tol`` is an OCCT discrepancy.  OCCT has no periodic approximation: closed
  cases compare with OCCT's open approximation of the points with the first
  one repeated at the end (counts listed, not judged), and the closed result's
  seam must be C^(degree - 1) to the derivative bounds.
"""

from __future__ import annotations

import numpy as np

from splinecad._scale import vector_norm
from splinecad.errors import SplineError

from .. import occt
from ..tolerance import derivative_bounds
from .base import CheckResult, Context, FloatArray, not_applicable, result

#: Points sampled from each case's curve.
N_POINTS = 40
#: The tolerance, relative to the curve's size.
REL_TOL = 1e-3
#: OCCT's approximation is asked only up to this degree (AppDef's limit is 14).
MAX_DEGREE = 5


def _samples(ctx: Context) -> FloatArray:
    c = ctx.curve
    closed = c.is_periodic
    u = np.linspace(ctx.a, ctx.b, N_POINTS + (1 if closed else 0))
    if closed:
        u = u[:-1]
    pts = np.asarray(c(u))
    keep = np.r_[True, vector_norm(np.diff(pts, axis=0), axis=1) > 1e-9 * ctx.scale]
    pts = pts[keep]
    if closed and len(pts) > 1 and vector_norm(pts[-1] - pts[0]) <= 1e-9 * ctx.scale:
        pts = pts[:-1]
    return pts


def approximation(ctx: Context) -> CheckResult:
    """approximate_curve within tol (global closest point); no more poles than OCCT."""
    from splinecad import approximate_curve

    name = "approximation"
    if ctx.case.index % 2:
        return not_applicable(name, "run on the even case indices only (each approximation"
                              " is a search over fits: it bounds the battery's time)")
    c = ctx.curve
    degree = min(c.degree, MAX_DEGREE)
    pts = _samples(ctx)
    closed = c.is_periodic
    if len(pts) < degree + 2 or not c.size > 0:
        return not_applicable(name, f"only {len(pts)} distinct sampled points")
    tol = REL_TOL * c.size
    fit = approximate_curve(pts, tol=tol, degree=degree, closed=closed)
    u_ref, _, dist = fit.closest_point(pts)
    rounding = float(derivative_bounds(fit, u_ref, 0)[..., 0].max())
    dev = float(dist.max())
    measured = dev / tol
    allowed = 1.0 + rounding / tol
    detail = (f"{len(pts)} points, degree {degree}, tol {tol:.3g}: {fit.n_control} control"
              f" points, max distance {measured:.3f} tol (rounding {rounding:.1e})")
    seam = 0.0
    if closed:
        a, b = fit.domain
        right = fit.derivatives(a, degree - 1)
        left = fit.derivatives(b, degree - 1, side="left")
        bounds = derivative_bounds(fit, a, degree - 1) + derivative_bounds(fit, b, degree - 1,
                                                                           side="left")
        seam = float((vector_norm(right - left, axis=-1) / bounds).max())
        detail += f"; seam jump {seam:.2f} of its derivative bounds"
    quantity = "max distance of a point to the approximation / tol"
    ops = occt.fit_ops()
    if ops is None or c.dim not in (2, 3):
        res = result(name, measured, quantity, tol=allowed, count=len(pts),
                     detail=detail + "; OCCT n/a")
        return _seam(res, seam)
    ref_pts = np.vstack([pts, pts[:1]]) if closed else pts
    try:
        ref = ops.occ_approximate_points(ref_pts, tol=tol, degree=degree,
                                         continuity=min(3, degree - 1))
    except SplineError as exc:
        res = result(name, measured, quantity, tol=allowed, count=len(pts),
                     detail=detail + f"; OCCT refused: {exc}")
        return _seam(res, seam)
    occ_dev = float(ref.closest_point(ref_pts)[2].max()) / tol
    detail += f"; OCCT {ref.n_control} control points, max distance {occ_dev:.3f} tol"
    res = result(name, measured, quantity, tol=allowed, count=len(pts), detail=detail)
    res.extra["control_points"] = {"splinecad": fit.n_control, "occt": ref.n_control}
    same_space = degree - 1 <= 3   # OCCT's continuity goes up to C3
    if not same_space:
        res.detail += (f" (counts not judged: OCCT's C3 spline of degree {degree} has"
                       " multiple knots, splinecad's is C^(degree-1))")
    if not closed and same_space and fit.n_control > ref.n_control and occ_dev <= 1.0:
        # the contract: within tol with no more control points than OCCT's result that
        # is itself within tol (an OCCT result off its own tolerance is no bar to meet)
        res.extra["more_control_points_than_occt"] = fit.n_control - ref.n_control
        res.status = "fail"
        res.detail += (f" (splinecad uses {fit.n_control - ref.n_control} more control"
                       " points than OCCT: a failure of the contract)")
    if occ_dev > 1.0 + 1e-6:
        res.occt_discrepancy = (f"OCCT's GeomAPI_PointsToBSpline at Tol3D = {tol:.3g} is"
                                f" {occ_dev:.3f} tol from the farthest point (its own"
                                " tolerance is not met)")
        res.occt_figure = occ_dev
        res.discrepancy_kind = "approximation"
    return _seam(res, seam)


def _seam(res: CheckResult, seam: float) -> CheckResult:
    if seam > 1.0:
        res.status = "fail"
        res.detail += " (the closed approximation is not C^(degree-1) at its seam)"
    return res


def _cond_inf(mat: FloatArray) -> float:
    """The infinity-norm condition number of a small square matrix."""
    try:
        inv = np.linalg.inv(mat)
    except np.linalg.LinAlgError:
        return float("inf")
    return float(np.abs(mat).sum(axis=1).max() * np.abs(inv).sum(axis=1).max())


def interpolate_occt(ctx: Context) -> CheckResult:
    """interpolate_curve vs GeomAPI_Interpolate: same parameters, tangents and knots."""
    from splinecad import interpolate_curve
    from splinecad.basis import design_matrix

    name = "interpolate-occt"
    c = ctx.curve
    if c.dim not in (2, 3):
        return not_applicable(name, f"dimension {c.dim}: OCCT interpolates in 2-D/3-D")
    rng = ctx.rng(name)
    n = int(rng.integers(6, 13))
    closed = c.is_periodic
    u = np.sort(rng.uniform(ctx.a, ctx.b, n + (1 if closed else 0)))
    if closed:
        u = u[:-1]
    pts = np.asarray(c(u))
    chords = vector_norm(np.diff(np.vstack([pts, pts[:1]]) if closed else pts, axis=0),
                            axis=1)
    if not (chords > 1e-6 * ctx.scale).all():
        return not_applicable(name, "sampled points (nearly) coincide")
    prm = np.concatenate([[0.0], np.cumsum(chords)])
    if not closed:
        prm = prm[:n]
    # tangents at both ends (open) and at a random subset of interior points, taken from the
    # case's curve and scaled to the chord parametrization
    sub = sorted({0, n - 1} | set(rng.choice(np.arange(1, n - 1), int(rng.integers(0, 3)),
                                              replace=False).tolist())) if not closed else \
        sorted(set(rng.choice(np.arange(n), int(rng.integers(1, 3)), replace=False).tolist()))
    speed = float(chords.sum() / (ctx.b - ctx.a))
    d1 = c.derivatives(u[sub], 1)[:, 1]
    tans = {i: d1[j] / max(speed, np.finfo(float).tiny) for j, i in enumerate(sub)}
    if not all(vector_norm(t) > 1e-6 * ctx.scale / max(prm[-1], 1e-300)
               for t in tans.values()):
        return not_applicable(name, "a tangent (nearly) vanishes at a sampled point")
    ops = occt.fit_ops()
    mine = interpolate_curve(pts, parameters=prm, tangents=tans, closed=closed)
    # splinecad's own result: through the points, the tangents met, to the bounds of a
    # backward-stable solve (residual gamma |A| |x|, Higham 9.1) plus evaluation rounding
    a0, b0 = mine.domain
    x = prm[:n] if not closed else a0 + np.mod(prm[:n] - a0, b0 - a0)
    if closed:
        x[x >= b0] = a0
    got = mine.derivatives(x, 1)
    bnd = derivative_bounds(mine, x, 1)
    size = vector_norm(np.asarray(mine.control_points), axis=1)
    rows0 = np.abs(design_matrix(mine.knots, mine.degree, x).toarray()) @ size
    rows1 = np.abs(design_matrix(mine.knots, mine.degree, x, nu=1).toarray()) @ size
    from ..tolerance import GROWTH, UNIT_ROUNDOFF

    gam = GROWTH * 4 * (mine.degree + 1) * UNIT_ROUNDOFF
    pos = float((vector_norm(got[:, 0] - pts, axis=1) / (bnd[:, 0] + gam * rows0)).max())
    tan_err = float(max(vector_norm(got[i, 1] - tans[i]) / (bnd[i, 1] + gam * rows1[i])
                        for i in sub))
    detail = (f"{n} points, tangents at {sub}; splinecad through the points {pos:.2f} and the"
              f" tangents {tan_err:.2f} of the rounding bounds")
    if ops is None:
        return result(name, max(pos, tan_err), "errors / their rounding bounds", tol=1.0,
                      count=n, detail=detail + "; OCCT n/a")
    tan_rows = np.full((n, c.dim), np.nan)
    for i, t in tans.items():
        tan_rows[i] = t
    try:
        ref = ops.occ_interpolate_tangents(pts, prm, tan_rows, periodic=closed)
    except SplineError as exc:
        return result(name, max(pos, tan_err), "errors / their rounding bounds", tol=1.0,
                      count=n, detail=detail + f"; OCCT refused: {exc}")
    if closed:
        # OCCT's periodic interpolation is C1 at the seam and at tangent points: another space
        far = float(np.abs(ref(prm[:n]) - pts).max()) / ctx.scale
        res = result(name, max(pos, tan_err), "errors / their rounding bounds", tol=1.0,
                     count=n, detail=detail + f"; OCCT periodic through the points {far:.1e}"
                     " (its space differs: C1 at the seam)")
        return res
    # the same system on OCCT's knots: the two solutions differ by the conditioning
    same = interpolate_curve(pts, parameters=prm, tangents=tans, knots=ref.knots)
    k = np.asarray(ref.knots)
    idx = np.array(sub)
    mat = np.vstack([design_matrix(k, 3, prm).toarray(),
                     design_matrix(k, 3, prm[idx], nu=1).toarray()])
    cond = _cond_inf(mat)
    mag = max(float(np.abs(same.control_points).max()), float(np.abs(ref.control_points).max()))
    bound = GROWTH * cond * 2 * (3 + 1) * UNIT_ROUNDOFF * mag
    diff = float(np.abs(same.control_points - ref.control_points).max())
    detail += (f"; on OCCT's knots: poles differ by {diff:.2e}, bound {bound:.2e} (cond_inf"
               f" {cond:.2e}); default knots: {mine.n_control} poles, OCCT {ref.n_control}")
    measured = max(pos, tan_err, diff / bound if bound > 0 else np.inf)
    res = result(name, measured, "max of errors / their bounds (points, tangents, poles on"
                 " OCCT's knots)", tol=1.0, count=n, detail=detail)
    return res

