"""The closest point of a curve to given points: the global minimum of the distance.

Two stages, vectorized over the query points (in chunks):

1. Candidates: the squared distance is sampled on every non-empty knot span
   (``max(8, 2 degree + 4)`` samples per span, the span ends included), and
   the smallest local minima of the samples are refined by Newton's method on
   ``f(u) = C'(u) . (C(u) - P)``, safeguarded by bisection inside the bracket
   of the neighbouring samples (a minimum at an end or at a kink, where ``f``
   need not vanish, is found as such).
2. Proof of globality (branch and bound): every span's Bezier piece lies in
   the bounding box of its control points (the convex hull property, which
   holds for NURBS too, with positive weights).  A piece whose box is closer
   to the point than the best distance found so far is split in two (de
   Casteljau) and its halves refined again, until no piece can hold a closer
   point (to ``1e-12`` of the coordinates' scale).  So the result is the global minimum,
   never farther than any point of the curve.

Examples
--------
>>> from splinecad import BSplineCurve
>>> c = BSplineCurve([[0, 0], [1, 2], [2, 0]], [0, 0, 0, 1, 1, 1], 2)    # apex (1, 1)
>>> u, p, d = c.closest_point([[1.0, 3.0], [-1.0, 0.0]])
>>> u.tolist(), p.tolist(), d.tolist()
([0.5, 0.0], [[1.0, 1.0], [0.0, 0.0]], [2.0, 1.0])
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_float_array
from ._newton import newton_step
from ._scale import rescaled, vector_norm
from .errors import DimensionError

if TYPE_CHECKING:
    from .bspline import BSplineCurve

__all__ = ["closest_point"]

FloatArray = NDArray[np.float64]

#: Query points per vectorized chunk (bounds the samples x points matrix).
_CHUNK_CELLS = 2_000_000
#: Pieces closer than the best distance by less than this (relative to the scale) are
#: not split further: the result is the global minimum to this accuracy.
_SLACK = 1e-12
#: Refined local minima per query point (the smallest sampled ones).
_CANDIDATES = 6


def _samples(curve: BSplineCurve) -> FloatArray:
    cache = curve._cache
    got = cache.get("closest_samples")
    if got is not None:
        return got  # type: ignore[no-any-return]
    bp = curve._eval_data()["bp"]
    m = max(8, 2 * curve.degree + 4)
    s = np.linspace(0.0, 1.0, m + 1)[:-1]
    u = (bp[:-1, None] + np.diff(bp)[:, None] * s[None, :]).ravel()
    u = np.unique(np.append(u, bp[-1]))
    cache["closest_samples"] = u
    return u


def closest_point(curve: BSplineCurve, points: ArrayLike,
                  ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The nearest point of the curve to each of ``points``.

    Parameters
    ----------
    curve : BSplineCurve
    points : (dim,) or (m, dim) array_like

    Returns
    -------
    parameters : ndarray, shape ``points.shape[:-1]``
    nearest : ndarray, shape of ``points``
    distances : ndarray, shape ``points.shape[:-1]``

    Raises
    ------
    DimensionError
        When the points' last axis is not the curve's dimension.

    Examples
    --------
    >>> from splinecad.conics import circle
    >>> u, p, d = circle([0, 0], 1.0).closest_point([3.0, 4.0])
    >>> p.round(12).tolist(), round(float(d), 12)
    ([0.6, 0.8], 4.0)
    """
    pts = as_float_array(points, "points")
    if pts.ndim == 0 or pts.shape[-1] != curve.dim:
        raise DimensionError(
            f"points must have shape (..., {curve.dim}) for a curve of dim {curve.dim};"
            f" got shape {pts.shape}"
        )
    small, e = rescaled(curve)  # coordinates near 1e200 or 1e-200: an exact rescaling
    if e:
        par, near, dist = closest_point(small, np.ldexp(pts, -e))
        return par, np.ldexp(near, e), np.asarray(np.ldexp(dist, e))
    shape = pts.shape[:-1]
    q = pts.reshape(-1, curve.dim)
    u = _samples(curve)
    x = curve(u)
    chunk = max(1, _CHUNK_CELLS // max(u.size, 1))
    par = np.empty(q.shape[0])
    chunk = max(1, min(chunk, _CHUNK_CELLS // max(10 * _pieces(curve)[0].shape[0], 1)))
    for start in range(0, q.shape[0], chunk):
        par[start:start + chunk] = _chunk(curve, u, x, q[start:start + chunk])
    near = curve(par)
    dist = vector_norm(near - q, axis=-1)
    return par.reshape(shape), near.reshape(pts.shape), dist.reshape(shape)


def _chunk(curve: BSplineCurve, u: FloatArray, x: FloatArray, q: FloatArray) -> FloatArray:
    # squared distances, points x samples
    d2 = ((q[:, None, :] - x[None, :, :]) ** 2).sum(axis=-1)
    ns = u.size
    best_sample = np.argmin(d2, axis=1)
    # local minima of the sampled distance (ends count when they are below their neighbour)
    left = np.concatenate([np.full((q.shape[0], 1), np.inf), d2[:, :-1]], axis=1)
    right = np.concatenate([d2[:, 1:], np.full((q.shape[0], 1), np.inf)], axis=1)
    is_min = (d2 <= left) & (d2 <= right)
    score = np.where(is_min, d2, np.inf)
    k = min(_CANDIDATES, ns)
    cand = np.argpartition(score, k - 1, axis=1)[:, :k]
    valid = np.isfinite(np.take_along_axis(score, cand, axis=1))
    rows = np.repeat(np.arange(q.shape[0]), k)[valid.ravel()]
    j = cand.ravel()[valid.ravel()]
    lo = u[np.maximum(j - 1, 0)]
    hi = u[np.minimum(j + 1, ns - 1)]
    t = _refine(curve, q[rows], u[j], lo, hi)
    dt = np.linalg.norm(curve(t) - q[rows], axis=-1)
    out = u[best_sample].copy()
    best = np.sqrt(d2[np.arange(q.shape[0]), best_sample])
    _update(out, best, rows, t, dt)
    _branch_and_bound(curve, q, out, best)
    _snap_to_knots(curve, q, out)
    return out


def _snap_to_knots(curve: BSplineCurve, q: FloatArray, out: FloatArray) -> None:
    """Move a result that lies within a hair of a knot onto the knot when that is no farther.

    At a kink (a knot where C' jumps) the minimum is the knot itself, which Newton
    approaches from one side and stops a few ulps short of; the knot is the exact
    answer (both one-sided conditions hold there).
    """
    bp = curve._eval_data()["bp"]
    if bp.size < 2:
        return
    near = 1e-9 * (bp[-1] - bp[0])
    eps = np.finfo(float).eps
    k = np.searchsorted(bp, out)
    # every knot of a cluster of nearly coincident knots around the result is a candidate
    for off in range(-4, 4):
        cand = bp[np.clip(k + off, 0, bp.size - 1)]
        close = (np.abs(cand - out) <= near) & (cand != out)
        if not close.any():
            continue
        i = np.flatnonzero(close)
        at_knot = curve(cand[i])
        now = np.linalg.norm(curve(out[i]) - q[i], axis=-1)
        there = np.linalg.norm(at_knot - q[i], axis=-1)
        slack = 4 * eps * (np.abs(q[i]).max(axis=1) + np.abs(at_knot).max(axis=1))
        take = there <= now + slack
        out[i[take]] = cand[i][take]


def _update(out: FloatArray, best: FloatArray, rows: NDArray[np.intp], t: FloatArray,
            dist: FloatArray) -> None:
    """Keep, per query row, the candidate parameter with the smallest distance."""
    if rows.size == 0:
        return
    order = np.lexsort((dist, rows))
    rows_s, t_s, d_s = rows[order], t[order], dist[order]
    first = np.ones(rows_s.size, dtype=bool)
    first[1:] = rows_s[1:] != rows_s[:-1]
    r1, t1, d1 = rows_s[first], t_s[first], d_s[first]
    better = d1 < best[r1]
    out[r1[better]] = t1[better]
    best[r1[better]] = d1[better]


def _pieces(curve: BSplineCurve) -> tuple[FloatArray, FloatArray]:
    """Homogeneous Bezier control points of every span, (spans, p + 1, D), and breakpoints."""
    cache = curve._cache
    got = cache.get("closest_pieces")
    if got is not None:
        return got  # type: ignore[no-any-return]
    from . import _ops

    base = curve.clamped()
    pieces, breaks = _ops.bezier_control_points(base._hom, base._knots, base.degree)
    out = (np.ascontiguousarray(np.stack(pieces)), np.asarray(breaks, dtype=np.float64))
    cache["closest_pieces"] = out
    return out


def _split(ctrl: FloatArray) -> tuple[FloatArray, FloatArray]:
    """de Casteljau at the middle: the control points of both halves."""
    p = ctrl.shape[1] - 1
    left = np.empty_like(ctrl)
    right = np.empty_like(ctrl)
    work = ctrl.copy()
    left[:, 0] = work[:, 0]
    right[:, p] = work[:, p]
    for r in range(1, p + 1):
        work = 0.5 * (work[:, :-1] + work[:, 1:])
        left[:, r] = work[:, 0]
        right[:, p - r] = work[:, -1]
    return left, right


def _segment_distance(x: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distances of points x (..., dim) from the segments [a, b] (broadcast)."""
    ab = b - a
    den = np.einsum("...i,...i->...", ab, ab)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(den > 0, np.einsum("...i,...i->...", x - a, ab) / den, 0.0)
    s = np.clip(s, 0.0, 1.0)
    return np.asarray(np.linalg.norm(x - a - s[..., None] * ab, axis=-1))


def _capsule_bound(cart: FloatArray, q: FloatArray) -> FloatArray:
    """A lower bound of the distance from q to each piece: the convex hull of its control
    points lies within rho of its end chord, so it is at least dist(q, chord) - rho."""
    a, b = cart[:, 0], cart[:, -1]
    rho = _segment_distance(cart, a[:, None], b[:, None]).max(axis=1)
    return np.asarray(_segment_distance(q, a, b) - rho)


def _branch_and_bound(curve: BSplineCurve, q: FloatArray, out: FloatArray,
                      best: FloatArray) -> None:
    dim = curve.dim
    rational = curve.weights is not None
    pieces, breaks = _pieces(curve)
    nq, ns = q.shape[0], pieces.shape[0]
    scale = np.maximum(float(np.abs(curve.control_points).max()), np.abs(q).max(axis=1))
    slack = _SLACK * scale
    rows = np.repeat(np.arange(nq), ns)
    which = np.tile(np.arange(ns), nq)
    lo = breaks[:-1][which]
    hi = breaks[1:][which]
    ctrl = None  # gathered lazily after the first pruning
    for _ in range(64):
        src = pieces[which] if ctrl is None else ctrl
        cart = src[..., :dim] / src[..., dim:] if rational else src
        gap = np.maximum(np.maximum(cart.min(axis=1) - q[rows], q[rows] - cart.max(axis=1)),
                         0.0)
        bound = np.maximum(np.sqrt((gap * gap).sum(axis=1)), _capsule_bound(cart, q[rows]))
        keep = bound < best[rows] - slack[rows]
        if not keep.any():
            return
        rows, lo, hi, src = rows[keep], lo[keep], hi[keep], src[keep]
        left, right = _split(src)
        mid = 0.5 * (lo + hi)
        ctrl = np.concatenate([left, right])
        rows = np.concatenate([rows, rows])
        lo, hi = np.concatenate([lo, mid]), np.concatenate([mid, hi])
        if not ((mid > lo[: mid.size]) & (mid < hi[mid.size:])).any():
            return
        # the halves' middles; Newton only from those that beat the best so far
        tm = 0.5 * (lo + hi)
        dm = np.linalg.norm(curve(tm) - q[rows], axis=-1)
        gain = dm < best[rows]
        if gain.any():
            g = np.flatnonzero(gain)
            t = _refine(curve, q[rows[g]], tm[g], lo[g], hi[g])
            dist = np.linalg.norm(curve(t) - q[rows[g]], axis=-1)
            _update(out, best, rows[g], t, dist)
        which = None  # type: ignore[assignment]


def _refine(curve: BSplineCurve, q: FloatArray, t: FloatArray, lo: FloatArray,
            hi: FloatArray) -> FloatArray:
    """Safeguarded Newton on f = C' . (C - P) in [lo, hi]; ends where f keeps one sign."""
    a = lo.copy()
    b = hi.copy()
    da = curve.derivatives(a, 1)
    db = curve.derivatives(b, 1, side="left")
    fa = np.einsum("ij,ij->i", da[:, 1], da[:, 0] - q)
    fb = np.einsum("ij,ij->i", db[:, 1], db[:, 0] - q)
    # no sign change: the minimum over the bracket is at an end (or the sample itself)
    bracket = (fa < 0) & (fb > 0)
    t = t.copy()
    active = bracket.copy()
    # parameters are resolved to a few ulps of the bracket's width
    width_tol = 8 * np.finfo(float).eps * np.maximum(hi - lo, np.abs(hi))
    for _ in range(60):
        if not active.any():
            break
        i = np.flatnonzero(active)
        ti = t[i]
        d = curve.derivatives(ti, 2)
        r = d[:, 0] - q[i]
        f = np.einsum("ij,ij->i", d[:, 1], r)
        fp = np.einsum("ij,ij->i", d[:, 2], r) + np.einsum("ij,ij->i", d[:, 1], d[:, 1])
        new, mid, bad = newton_step(ti, f, fp, a, b, i)
        # the step's own rounding: f is known to eps |C'| (|C| + |P|), so u to that / f'
        speed = np.sqrt(np.einsum("ij,ij->i", d[:, 1], d[:, 1]))
        with np.errstate(divide="ignore", invalid="ignore"):
            noise = 16 * np.finfo(float).eps * speed * (np.abs(d[:, 0]).max(axis=1)
                                                        + np.abs(q[i]).max(axis=1)) / fp
        tol_i = np.maximum(width_tol[i], np.where(np.isfinite(noise), noise, 0.0))
        done = (f == 0) | ~((mid > a[i]) & (mid < b[i])) | (np.abs(new - ti) <= tol_i)
        t[i] = np.where(done & ~bad, new, np.where(done, ti, new))
        active[i[done]] = False
    # brackets without a sign change: take the better end of the bracket
    nb = ~bracket
    if nb.any():
        ea = np.linalg.norm(da[nb, 0] - q[nb], axis=-1)
        eb = np.linalg.norm(db[nb, 0] - q[nb], axis=-1)
        t[nb] = np.where(ea <= eb, lo[nb], hi[nb])
    return t
