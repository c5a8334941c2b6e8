"""The seed's B-spline properties, measured on each case.

- clamped ends: the curve interpolates the first and last control points and
  is tangent to the first and last legs (exact end derivative, NURBS Book eq. 4.9);
- convex hull: each span lies in the hull of its d = degree + 1 control points
  (2D and 3D; affinely degenerate hulls are handled in their own subspace);
- local control: moving one control point changes the curve only on that
  point's at most d knot intervals;
- collinear: d - 1 collinear control points make the curve tangent to their
  line, d collinear points give a span lying on it;
- coincident: d - 1 coincident control points are interpolated, and the
  two adjacent legs are tangent to the curve (both neighbouring spans lie on them).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from splinecad import BSplineCurve
from splinecad._scale import exponent, vector_norm

from .base import (
    TOL,
    CheckResult,
    Context,
    FloatArray,
    line_distance,
    not_applicable,
    result,
)


def clamped_ends(ctx: Context) -> CheckResult:
    """Endpoint interpolation and exact end tangents of a clamped curve."""
    name = "clamped-ends"
    c = ctx.curve
    if not c.is_clamped:
        return not_applicable(name, "the knots are not clamped")
    p, k, pts = c.degree, c.knots, c.control_points
    n = c.n_control
    w = c.weights if c.weights is not None else np.ones(n)
    d0 = c.derivatives(ctx.a, 1)
    d1 = c.derivatives(ctx.b, 1, side="left")
    pos = max(vector_norm(d0[0] - pts[0]), vector_norm(d1[0] - pts[-1])) / ctx.scale
    t0 = p / (k[p + 1] - k[1]) * w[1] / w[0] * (pts[1] - pts[0])
    t1 = p / (k[n + p - 1] - k[n - 1]) * w[n - 2] / w[n - 1] * (pts[-1] - pts[-2])
    mag = ctx.magnitudes(1)[1]
    tan = max(vector_norm(d0[1] - t0), vector_norm(d1[1] - t1)) / mag
    return result(name, float(max(pos, tan)),
                  "max relative error of end points and end derivatives", count=4,
                  detail=f"points {pos:.1e}, tangents {tan:.1e}")


def hull_violation(vertices: FloatArray, queries: FloatArray, scale: float) -> tuple[float, int]:
    """Largest distance of ``queries`` outside the convex hull of ``vertices``; hull rank.

    The vertices are reduced to their affine hull (rank by SVD with a tolerance
    relative to ``scale``): a point, a segment, a polygon or a polyhedron.  The
    distance from that subspace is added to the in-subspace violation.
    """
    # an exact power-of-two scaling first: the SVD and Qhull square coordinates (inf
    # beyond 1e154, 0 below 1e-154); distances scale back exactly
    e = exponent(np.concatenate([np.ravel(vertices), np.ravel(queries)]))
    if e > 500 or e < -500:
        v, rank = hull_violation(np.ldexp(vertices, -e), np.ldexp(queries, -e),
                                 float(np.ldexp(scale, -e)))
        return float(np.ldexp(v, e)), rank
    from scipy.spatial import ConvexHull, QhullError

    c = vertices.mean(axis=0)
    x = vertices - c
    _, s, vt = np.linalg.svd(x, full_matrices=False)
    rank = int(np.count_nonzero(s > 1e-13 * scale * max(1, len(vertices))))
    while True:
        basis = vt[:rank]
        y = x @ basis.T
        q = queries - c
        yq = q @ basis.T
        off = float(vector_norm(q - yq @ basis, axis=-1).max()) if rank < x.shape[1] else 0.0
        if rank == 0:
            return float(vector_norm(q, axis=-1).max()), 0
        if rank == 1:
            lo, hi = y[:, 0].min(), y[:, 0].max()
            inside = float(np.maximum(np.maximum(yq[:, 0] - hi, lo - yq[:, 0]), 0).max())
            return max(off, inside), 1
        try:
            hull = ConvexHull(y)
        except QhullError:
            rank -= 1  # numerically flatter than the SVD said: treat as lower-dimensional
            continue
        eq = hull.equations  # unit normals: n.y + offset <= 0 inside
        dist = (yq @ eq[:, :-1].T + eq[:, -1]).max(axis=1)
        return max(off, float(np.maximum(dist, 0).max())), rank


def convex_hull(ctx: Context) -> CheckResult:
    """Each non-empty span of the curve lies in the convex hull of its d control points."""
    name = "convex-hull"
    c = ctx.curve
    p, k, pts = c.degree, c.knots, c.control_points
    worst = 0.0
    spans = 0
    degenerate = 0
    t = np.linspace(0.0, 1.0, 17)
    for j in range(p, c.n_control):
        lo, hi = k[j], k[j + 1]
        if not lo < hi:
            continue
        u = lo + (hi - lo) * t
        u[-1] = hi
        right = c.derivatives(u[:-1], 0)[:, 0]
        end = c.derivatives(u[-1:], 0, side="left")[:, 0]
        v, rank = hull_violation(pts[j - p: j + 1], np.vstack([right, end]), ctx.scale)
        degenerate += rank < min(c.dim, p)
        worst = max(worst, v / ctx.scale)
        spans += 1
    return result(name, worst, "max relative distance outside the span's hull", count=spans,
                  detail=f"{spans} spans in {c.dim}D, {degenerate} with a degenerate hull")


def _support_mask(c: BSplineCurve, j: int, u: FloatArray) -> NDArray[np.bool_]:
    """Parameters influenced by control point j (every periodic copy of it)."""
    p = c.degree
    ext = c.knots
    n_cyc = c.periodic_control_points.shape[0]
    mask = np.zeros(u.shape, dtype=bool)
    for e in range(c.n_control):
        if (e % n_cyc if c.is_periodic else e) == j:
            mask |= (u >= ext[e]) & (u <= ext[e + p + 1])
    return mask


def _moved(c: BSplineCurve, j: int, delta: FloatArray) -> BSplineCurve:
    if c.is_periodic:
        pts = np.array(c.periodic_control_points)
        pts[j] += delta
        return BSplineCurve.closed(pts, c.degree, knots=c.periodic_knots,
                                   weights=c.periodic_weights)
    pts = np.array(c.control_points)
    pts[j] += delta
    return BSplineCurve(pts, c.knots, c.degree, weights=c.weights)


def local_control(ctx: Context) -> CheckResult:
    """Moving control point j changes the curve on its support only (<= d intervals)."""
    name = "local-control"
    c = ctx.curve
    rng = ctx.rng(name)
    n_cyc = c.periodic_control_points.shape[0]
    j = int(rng.integers(0, n_cyc))
    moved = _moved(c, j, rng.normal(size=c.dim) * ctx.scale)
    u = np.concatenate([ctx.random_parameters(name, 300), ctx.knot_values()])
    u = u[u < ctx.b]
    diff = vector_norm(moved(u) - c(u), axis=-1)
    inside = _support_mask(c, j, u)
    outside = float(diff[~inside].max() / ctx.scale) if (~inside).any() else 0.0
    # knot intervals where the curve changed
    bp = ctx.knot_values()
    span_of = np.searchsorted(bp, u, side="right") - 1
    changed = np.unique(span_of[diff > 0])
    limit = c.degree + 1
    res = result(name, outside, "max relative change outside the moved point's support",
                 count=int(changed.size),
                 detail=f"moved P{j}: changed on {changed.size} knot interval(s) (limit d ="
                        f" {limit}); {int((~inside).sum())} samples outside its support")
    if changed.size > limit:
        res.status = "fail"
        res.detail += "; more intervals changed than d"
    return res


def _spans(c: BSplineCurve, *, need_left: bool = False) -> list[int]:
    """Indices s of non-empty spans [knots[s], knots[s+1]] (and of a non-empty left span)."""
    p, k = c.degree, c.knots
    out = []
    for s in range(p, c.n_control):
        if not k[s] < k[s + 1]:
            continue
        if need_left and not (s - 1 >= p and k[s - 1] < k[s] and s - p - 1 >= 0):
            continue
        out.append(s)
    return out


def _open(ctx: Context) -> BSplineCurve | None:
    c = ctx.curve
    return c.clamped() if c.is_periodic else c


def _rebuild(c: BSplineCurve, pts: FloatArray) -> BSplineCurve:
    return BSplineCurve(pts, c.knots, c.degree, weights=c.weights)


def collinear(ctx: Context) -> CheckResult:
    """d - 1 collinear control points: tangent; d collinear: a common segment."""
    name = "collinear"
    c = _open(ctx)
    assert c is not None
    p = c.degree
    spans = _spans(c)
    if p < 2 or not spans:
        return not_applicable(name, "needs degree >= 2")
    rng = ctx.rng(name)
    s = int(rng.choice(spans))
    pts = np.array(c.control_points)
    origin = pts[s - p]
    direction = rng.normal(size=c.dim)
    direction /= vector_norm(direction)
    lam = rng.uniform(-1, 1, size=p + 1) * ctx.scale
    line = origin + lam[:, None] * direction
    # d - 1 = p collinear points P[s-p .. s-1]: at u = knots[s] the right limit and its
    # tangent depend on them only (N_s vanishes to order p there)
    tan_pts = pts.copy()
    tan_pts[s - p: s] = line[:p]
    ct = _rebuild(c, tan_pts)
    d = ct.derivatives(float(c.knots[s]), 1)
    pos = float(line_distance(d[0], origin, direction)) / ctx.scale
    perp = float(line_distance(d[1] + origin, origin, direction))
    tan = perp / max(float(vector_norm(d[1])), ctx.scale / ctx.length)
    # d = p + 1 collinear points P[s-p .. s]: span s lies on the line
    seg_pts = pts.copy()
    seg_pts[s - p: s + 1] = line
    cs = _rebuild(c, seg_pts)
    u = np.linspace(c.knots[s], c.knots[s + 1], 33)[:-1]
    seg = float(line_distance(cs(u), origin, direction).max()) / ctx.scale
    worst = max(pos, tan, seg)
    return result(name, worst, "max relative distance from the control points' line",
                  count=u.size + 2,
                  detail=f"span {s}: point {pos:.1e}, tangent {tan:.1e}, segment {seg:.1e}")


def coincident(ctx: Context) -> CheckResult:
    """d - 1 coincident control points: interpolated, adjacent legs tangent."""
    name = "coincident"
    c = _open(ctx)
    assert c is not None
    p, k = c.degree, c.knots
    spans = [s for s in _spans(c, need_left=True) if np.count_nonzero(k == k[s]) == 1]
    if not spans:
        return not_applicable(name, "no simple interior knot between two non-empty spans")
    rng = ctx.rng(name)
    s = int(rng.choice(spans))
    pts = np.array(c.control_points)
    q = pts[s - 1].copy()
    pts[s - p: s] = q
    cc = _rebuild(c, pts)
    t = float(k[s])
    hit = float(vector_norm(cc(t) - q)) / ctx.scale
    hit = max(hit, float(vector_norm(cc.derivatives(t, 0, side="left")[0] - q)) / ctx.scale)
    worst_leg = 0.0
    for lo, hi, other in ((k[s - 1], t, pts[s - p - 1]), (t, k[s + 1], pts[s])):
        leg = other - q
        norm = float(vector_norm(leg))
        u = np.linspace(lo, hi, 33)[1:-1]
        if norm == 0:
            dist = float(vector_norm(cc(u) - q, axis=-1).max())
        else:
            dist = float(line_distance(cc(u), q, leg / norm).max())
        worst_leg = max(worst_leg, dist / ctx.scale)
    return result(name, max(hit, worst_leg),
                  "max relative distance from the common point and its two legs", count=64,
                  detail=f"knot u = {t:.6g}: point {hit:.1e}, legs {worst_leg:.1e}")


_ = TOL
