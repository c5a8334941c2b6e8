"""The closest point of a curve to given points: the global minimum of the distance.

For every query point, the squared distance is sampled on every non-empty
knot span (``max(8, 2 degree + 4)`` samples per span, the span ends included),
and each local minimum of the samples, in every span, is refined by Newton's
method on ``f(u) = C'(u) . (C(u) - P)`` safeguarded by bisection inside the
bracket of its neighbouring samples.  The result is the best of all refined
candidates and of all samples, so it is never farther than any sampled point
nor than a span end; a minimum at the domain's ends (where ``f`` need not
vanish) is found as such.  Queries are processed in chunks, vectorized.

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
from .errors import DimensionError

if TYPE_CHECKING:
    from .bspline import BSplineCurve

__all__ = ["closest_point"]

FloatArray = NDArray[np.float64]

#: Query points per vectorized chunk (bounds the samples x points matrix).
_CHUNK_CELLS = 2_000_000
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
    shape = pts.shape[:-1]
    q = pts.reshape(-1, curve.dim)
    u = _samples(curve)
    x = curve(u)
    chunk = max(1, _CHUNK_CELLS // max(u.size, 1))
    par = np.empty(q.shape[0])
    for start in range(0, q.shape[0], chunk):
        par[start:start + chunk] = _chunk(curve, u, x, q[start:start + chunk])
    near = curve(par)
    dist = np.linalg.norm(near - q, axis=-1)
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
    order = np.lexsort((dt, rows))
    rows_s, t_s, d_s = rows[order], t[order], dt[order]
    first = np.ones(rows_s.size, dtype=bool)
    first[1:] = rows_s[1:] != rows_s[:-1]
    r1, t1, d1 = rows_s[first], t_s[first], d_s[first]
    better = d1 < best[r1]
    out[r1[better]] = t1[better]
    return out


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
        neg = f < 0
        a[i] = np.where(neg, ti, a[i])
        b[i] = np.where(neg, b[i], ti)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = ti - f / fp
        mid = 0.5 * (a[i] + b[i])
        bad = ~np.isfinite(step) | (step < a[i]) | (step > b[i]) | (fp <= 0)
        new = np.where(bad, mid, step)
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
