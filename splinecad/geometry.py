"""Differential geometry of a curve: unit tangent, curvature, torsion and frames.

All functions are vectorized over the parameters ``t`` (shape rule:
``tangent(t)`` -> ``t.shape + (dim,)``, ``curvature(t)`` -> ``t.shape``).

Singular points.  Where ``C'`` vanishes (a cusp, or a run of coincident control
points at a clamped end), the values are the one-sided limits, computed from
the first derivative ``C^(k)`` that does not vanish:

* the tangent is ``C^(k) / |C^(k)|`` from the right (``(-1)^(k-1)`` times it
  from the left);
* the curvature: let ``C^(m)`` (``m > k``) be the first derivative with a
  component ``C^(m)_perp`` across the tangent.  Locally the curve is the graph
  ``y ~ x^(m/k)``, so the curvature tends to infinity when ``m < 2k``, to
  ``2 (k!)^2 / m! |C^(m)_perp| / |C^(k)|^2`` when ``m == 2k`` (the usual
  formula when ``k = 1``), and to 0 when ``m > 2k`` or there is no such ``m``;
* the torsion is 0 wherever the osculating plane is undefined
  (``C' x C''`` vanishes: straight pieces, inflections, cusps).

"Vanishes" means below the rounding level of that derivative, which scales
with the curve's k-th differenced control points (the hodograph's control
points), not with the curve's size.  Where the curve stands still (every
derivative vanishes) the tangent is the zero vector and the curvature 0.

The Frenet frame ``(T, N, B)`` uses the principal normal; where the curvature
vanishes, ``N`` comes from the first derivative with a component across ``T``
(or, on a straight piece, from a fixed perpendicular).  ``kind="rmf"`` gives a
rotation-minimizing frame by the double reflection method (Wang, Juettler,
Zheng and Liu, ACM TOG 27(1), 2008), propagated from the domain's start.

Examples
--------
>>> from splinecad import BSplineCurve
>>> c = BSplineCurve([[1, 0], [1, 1], [0, 1]], [0, 0, 0, 1, 1, 1], 2, weights=[1, 2**-0.5, 1])
>>> [round(float(k), 12) for k in c.curvature([0.0, 0.3, 1.0])]   # a unit quarter circle
[1.0, 1.0, 1.0]
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _ops
from ._inputs import as_float_array
from ._scale import rescaled
from .errors import DimensionError, SplineError

if TYPE_CHECKING:
    from .bspline import BSplineCurve

__all__ = ["tangent", "curvature", "torsion", "frame"]

FloatArray = NDArray[np.float64]
Side = Literal["right", "left"]

_EPS = float(np.finfo(float).eps)
#: A derivative vanishes below this many ulps of its hodograph's control points.
_VANISH = 256.0


def _unscaled(values: FloatArray, e: int) -> FloatArray:
    """``values * 2**e`` exactly (saturating to inf), keeping the array's shape."""
    return np.asarray(np.ldexp(values, e)).reshape(np.shape(values))


def _check_side(side: str) -> None:
    if side not in ("right", "left"):
        raise SplineError(f"side must be 'right' or 'left', got {side!r}")


def derivative_scales(curve: BSplineCurve, order: int) -> FloatArray:
    """Per order j = 0..order: the largest control point of the j-th hodograph.

    For NURBS, of the homogeneous hodograph divided by the smallest weight.
    Cached on the curve.
    """
    cache = curve._cache
    key = "derivative_scales"
    got = cache.get(key)
    if got is not None and got.size > order:
        return got[: order + 1]  # type: ignore[no-any-return]
    p = curve.degree
    w = curve.weights
    q = np.asarray(curve._hom, dtype=np.float64)
    k = np.asarray(curve.knots, dtype=np.float64)
    out = np.zeros(order + 1)
    with np.errstate(over="ignore", invalid="ignore"):
        out[0] = float(np.linalg.norm(q, axis=1).max())
        deg = p
        for j in range(1, order + 1):
            if deg < 1:
                break
            q = _ops.derivative_control_points(q, k, deg)
            k = k[1:-1]
            deg -= 1
            out[j] = float(np.linalg.norm(q, axis=1).max()) if q.size else 0.0
    if w is not None:
        out = out / float(w.min())
        # a rational curve's derivatives do not stop at the degree
        if order > p:
            out[p + 1:] = out[1: p + 1].max()
    out = np.where(np.isfinite(out), out, np.finfo(float).max)
    cache[key] = out
    return out


def _hodograph_norms(curve: BSplineCurve, order: int) -> list[FloatArray]:
    """Per order j = 0..min(order, degree): the norms of the j-th hodograph's control points.

    Of the homogeneous curve divided by the smallest weight for NURBS (as
    :func:`derivative_scales`).  Cached on the curve.
    """
    cache = curve._cache
    key = "hodograph_norms"
    got = cache.get(key)
    top = min(order, curve.degree)
    if got is not None and len(got) > top:
        return got[: top + 1]  # type: ignore[no-any-return]
    q = np.asarray(curve._hom, dtype=np.float64)
    k = np.asarray(curve.knots, dtype=np.float64)
    wmin = float(curve.weights.min()) if curve.weights is not None else 1.0
    out = []
    deg = curve.degree
    with np.errstate(over="ignore", invalid="ignore"):
        for j in range(top + 1):
            if j:
                q = _ops.derivative_control_points(q, k, deg)
                k = k[1:-1]
                deg -= 1
            norms = np.linalg.norm(q, axis=1) / wmin
            out.append(np.where(np.isfinite(norms), norms, np.finfo(float).max))
    cache[key] = out
    return out


def local_scales(curve: BSplineCurve, u: FloatArray, order: int,
                 side: Side = "right") -> FloatArray:
    """Per row of ``u`` and order j = 0..order: the largest control point of the j-th
    hodograph among those of the span that evaluates ``u`` (shape ``(u.size, order + 1)``).

    The rounding level of D^j at ``u`` scales with these, not with the whole
    curve's (:func:`derivative_scales`): a span of nearly coincident knots
    elsewhere has hodograph control points far larger.  Orders above the
    degree (rational curves) keep the whole curve's scale.
    """
    flat = np.asarray(u, dtype=np.float64).ravel()
    glob = derivative_scales(curve, order)
    out = np.broadcast_to(glob, (flat.size, order + 1)).copy()
    if flat.size == 0:
        return out
    p, n = curve.degree, curve.n_control
    k = np.asarray(curve.knots, dtype=np.float64)
    x = curve._wrap(flat, side) if curve.is_periodic else flat
    s = np.searchsorted(k, x, side="right" if side == "right" else "left") - 1
    s = np.clip(s, p, n - 1)
    for j, norms in enumerate(_hodograph_norms(curve, order)):
        if norms.size < p - j + 1:
            continue
        window = np.lib.stride_tricks.sliding_window_view(norms, p - j + 1).max(axis=1)
        out[:, j] = window[np.clip(s - p, 0, window.size - 1)]
    return out


def _max_order(curve: BSplineCurve) -> int:
    """Highest derivative order that can carry information."""
    return curve.degree if curve.weights is None else min(2 * curve.degree + 2, 12)


def _derivs(curve: BSplineCurve, t: ArrayLike, order: int,
            side: Side) -> tuple[FloatArray, tuple[int, ...]]:
    u = as_float_array(t, "t")
    shape = u.shape
    d = curve.derivatives(u.ravel(), order, side=side)
    return d, shape


def _first_nonvanishing(curve: BSplineCurve, d: FloatArray,
                        scales: FloatArray | None = None) -> NDArray[np.intp]:
    """Per row: the first order k >= 1 with |C^(k)| above its rounding level (0: none).

    ``scales``: per row and order (:func:`local_scales`); the whole curve's by default.
    """
    order = d.shape[1] - 1
    sc = derivative_scales(curve, order)[None, :] if scales is None else scales
    norms = np.linalg.norm(d[:, 1:, :], axis=-1)
    big = norms > _VANISH * _EPS * sc[:, 1:]
    k = np.where(big.any(axis=1), np.argmax(big, axis=1) + 1, 0)
    return np.asarray(k, dtype=np.intp)


def _singular_data(curve: BSplineCurve, u: FloatArray, side: Side, base: FloatArray,
                   ) -> tuple[FloatArray, NDArray[np.intp], NDArray[np.intp]]:
    """For the rows where C' vanishes: their derivatives of every order that matters,
    their row numbers and their first non-vanishing order k (0: none)."""
    k = _first_nonvanishing(curve, base, local_scales(curve, u, base.shape[1] - 1, side))
    rows = np.flatnonzero(k != 1)
    if rows.size == 0:
        return base[:0], rows, k[:0]
    top = _max_order(curve)
    if top > base.shape[1] - 1:
        full = curve.derivatives(u[rows], top, side=side)
        return full, rows, _first_nonvanishing(curve, full,
                                               local_scales(curve, u[rows], top, side))
    return base[rows], rows, k[rows]


def tangent(curve: BSplineCurve, t: ArrayLike, *, side: Side = "right") -> FloatArray:
    """The unit tangent ``C'/|C'|`` (one-sided limits where ``C'`` vanishes).

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> cusp = BSplineCurve([[0, 0], [1, 0], [0, 0], [0, 0]], [0] * 4 + [1] * 4, 3)
    >>> cusp.tangent([0.0, 1 / 3, 1.0])   # at the cusp and at the end C' vanishes
    array([[ 1.,  0.],
           [-1.,  0.],
           [ 1.,  0.]])
    """
    _check_side(side)
    small, e = rescaled(curve)  # coordinates near 1e200 or 1e-200: an exact rescaling
    if e:
        return tangent(small, t, side=side)
    u = as_float_array(t, "t")
    shape = u.shape
    flat = u.ravel()
    d = curve.derivatives(flat, 1, side=side)
    out = _tangent_rows(curve, flat, d, side)
    return out.reshape(shape + (curve.dim,))


def _tangent_rows(curve: BSplineCurve, flat: FloatArray, d: FloatArray,
                  side: Side) -> FloatArray:
    v = d[:, 1, :]
    n = np.linalg.norm(v, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = v / n[:, None]
    full, rows, k = _singular_data(curve, flat, side, d)
    if rows.size:
        vec = np.zeros((rows.size, curve.dim))
        has = k > 0
        if has.any():
            pick = full[np.flatnonzero(has), k[has], :]
            if side == "left":  # C'(t - h) ~ (-h)^(k-1) C^(k) / (k-1)!
                pick = pick * ((-1.0) ** (k[has] - 1))[:, None]
            vec[has] = pick / np.linalg.norm(pick, axis=-1)[:, None]
        out[rows] = vec
    return np.asarray(out, dtype=np.float64)


def _perp(v: FloatArray, unit: FloatArray) -> FloatArray:
    return np.asarray(v - np.einsum("...i,...i->...", v, unit)[..., None] * unit)


def curvature(curve: BSplineCurve, t: ArrayLike, *, side: Side = "right") -> FloatArray:
    """The curvature ``|C'' x C'| / |C'|^3`` in any dimension (limits at singular points).

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2)   # y = x (2 - x) / 2
    >>> float(c.curvature(0.5))
    1.0
    """
    _check_side(side)
    small, e = rescaled(curve)  # curvature scales as 1 / length
    if e:
        return _unscaled(curvature(small, t, side=side), -e)
    u = as_float_array(t, "t")
    shape = u.shape
    flat = u.ravel()
    d = curve.derivatives(flat, 2, side=side)
    kappa, _ = _curvature_rows(curve, flat, d, side)
    return kappa.reshape(shape)


def _curvature_rows(curve: BSplineCurve, flat: FloatArray, d: FloatArray,
                    side: Side) -> tuple[FloatArray, FloatArray]:
    """Curvature and the unit tangent per row."""
    tan = _tangent_rows(curve, flat, d, side)
    v1 = d[:, 1, :]
    v2 = d[:, 2, :] if d.shape[1] > 2 else np.zeros_like(v1)
    n1 = np.linalg.norm(v1, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        kappa = np.linalg.norm(_perp(v2, tan), axis=-1) / (n1 * n1)
    full, rows, k = _singular_data(curve, flat, side, d)
    if rows.size:
        kappa[rows] = _singular_curvature(curve, full, k, tan[rows],
                                          local_scales(curve, flat[rows], full.shape[1] - 1,
                                                       side))
    return np.asarray(kappa, dtype=np.float64), tan


def _first_across(curve: BSplineCurve, full: FloatArray, k: NDArray[np.intp],
                  tan: FloatArray, scales: FloatArray | None = None
                  ) -> tuple[NDArray[np.intp], FloatArray]:
    """Per row: the first order m > k with a component across the tangent, and that component.

    ``scales``: per row and order (:func:`local_scales`); the whole curve's by default.
    """
    order = full.shape[1] - 1
    sc = derivative_scales(curve, order)[None, :] if scales is None else scales
    m = np.zeros(k.size, dtype=np.intp)
    comp = np.zeros((k.size, full.shape[2]))
    for j in range(2, order + 1):
        c = _perp(full[:, j, :], tan)
        big = (np.linalg.norm(c, axis=-1) > _VANISH * _EPS * sc[:, j]) & (j > k) & (m == 0)
        m[big] = j
        comp[big] = c[big]
    return m, comp


def _singular_curvature(curve: BSplineCurve, full: FloatArray, k: NDArray[np.intp],
                        tan: FloatArray, scales: FloatArray | None = None) -> FloatArray:
    out = np.zeros(k.size)
    m, comp = _first_across(curve, full, k, tan, scales)
    for i in range(k.size):
        ki, mi = int(k[i]), int(m[i])
        if ki == 0 or mi == 0 or mi > 2 * ki:
            out[i] = 0.0
        elif mi < 2 * ki:
            out[i] = math.inf
        else:
            ck = float(np.linalg.norm(full[i, ki]))
            out[i] = (2.0 * math.factorial(ki) ** 2 / math.factorial(mi)
                      * float(np.linalg.norm(comp[i])) / ck ** 2)
    return out


def _as_3d(v: FloatArray) -> FloatArray:
    if v.shape[-1] == 3:
        return v
    return np.concatenate([v, np.zeros(v.shape[:-1] + (3 - v.shape[-1],))], axis=-1)


def _check_dim(curve: BSplineCurve, what: str) -> None:
    if curve.dim not in (2, 3):
        raise DimensionError(f"{what} is defined for 2-D and 3-D curves; this curve has"
                             f" dim {curve.dim}")


def torsion(curve: BSplineCurve, t: ArrayLike, *, side: Side = "right") -> FloatArray:
    """The torsion ``det(C', C'', C''') / |C' x C''|^2`` (0 for plane curves).

    0 where the osculating plane is undefined (see the module notes).

    Examples
    --------
    >>> import numpy as np
    >>> from splinecad import BSplineCurve
    >>> twisted = BSplineCurve([[0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 3, 1]], [0] * 4 + [1] * 4, 3)
    >>> tau = twisted.torsion(np.linspace(0, 1, 3))
    >>> bool((tau > 0).all())
    True
    """
    _check_side(side)
    _check_dim(curve, "torsion")
    small, e = rescaled(curve)  # torsion scales as 1 / length
    if e:
        return _unscaled(torsion(small, t, side=side), -e)
    u = as_float_array(t, "t")
    shape = u.shape
    flat = u.ravel()
    if curve.dim == 2:
        return np.zeros(shape)
    d = curve.derivatives(flat, 3, side=side)
    v1, v2, v3 = d[:, 1], d[:, 2], d[:, 3]
    cross = np.cross(v1, v2)
    c2 = np.einsum("ij,ij->i", cross, cross)
    scales = local_scales(curve, flat, 2, side)
    level = _VANISH * _EPS * np.linalg.norm(v1, axis=-1) * scales[:, 2]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        tau = np.einsum("ij,ij->i", cross, v3) / c2
    tau[~(np.sqrt(c2) > level) | ~np.isfinite(tau)] = 0.0
    return tau.reshape(shape)


def _fixed_perpendicular(tan: FloatArray) -> FloatArray:
    """A unit vector perpendicular to each unit 3-vector (from the axis most across it)."""
    axis = np.argmin(np.abs(tan), axis=-1)
    e = np.zeros_like(tan)
    e[np.arange(tan.shape[0]), axis] = 1.0
    n = _perp(e, tan)
    return np.asarray(n / np.linalg.norm(n, axis=-1)[:, None])


def frame(curve: BSplineCurve, t: ArrayLike, *, kind: Literal["frenet", "rmf"] = "frenet",
          side: Side = "right", initial_normal: ArrayLike | None = None,
          ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The moving frame ``(T, N, B)`` at ``t``, each of shape ``t.shape + (3,)``.

    Parameters
    ----------
    curve : BSplineCurve
        A 2-D curve (its frame lies in the plane z = 0) or a 3-D one.
    t : array_like
    kind : {"frenet", "rmf"}
        The Frenet frame (principal normal), or a rotation-minimizing frame
        propagated from the start of the domain.
    side : {"right", "left"}
        Which one-sided limit at a knot (Frenet frames only).
    initial_normal : (3,) array_like, optional
        The rotation-minimizing frame's normal at the start (made
        perpendicular to the tangent); default: the Frenet normal there.

    Examples
    --------
    >>> import numpy as np
    >>> from splinecad import BSplineCurve
    >>> helixish = BSplineCurve([[1, 0, 0], [1, 1, 0.3], [-1, 1, 0.6], [-1, 0, 1]],
    ...                         [0] * 4 + [1] * 4, 3)
    >>> T, N, B = helixish.frame(np.linspace(0, 1, 5), kind="rmf")
    >>> bool(np.allclose(np.einsum("ij,ij->i", T, N), 0))
    True
    """
    _check_side(side)
    _check_dim(curve, "frame")
    if kind not in ("frenet", "rmf"):
        raise SplineError(f"kind must be 'frenet' or 'rmf', got {kind!r}")
    small, e = rescaled(curve)  # unit vectors: the same on an exactly rescaled copy
    if e:
        return frame(small, t, kind=kind, side=side, initial_normal=initial_normal)
    u = as_float_array(t, "t")
    shape = u.shape
    flat = u.ravel()
    if kind == "rmf":
        T, N = _rmf(curve, flat, initial_normal)
    else:
        if initial_normal is not None:
            raise SplineError("initial_normal applies to kind='rmf' only")
        T, N = _frenet(curve, flat, side)
    B = np.cross(T, N)
    return (T.reshape(shape + (3,)), N.reshape(shape + (3,)), B.reshape(shape + (3,)))


def _frenet(curve: BSplineCurve, flat: FloatArray, side: Side) -> tuple[FloatArray, FloatArray]:
    top = max(2, _max_order(curve))
    d = curve.derivatives(flat, top, side=side)
    tan = _tangent_rows(curve, flat, d, side)
    # a derivative vanishes below the rounding level of its own span (not the curve's
    # largest: nearly coincident knots elsewhere flipped N, seed 0 close-knots/8)
    scales = local_scales(curve, flat, top, side)
    k = _first_nonvanishing(curve, d, scales)
    m, comp = _first_across(curve, d, np.maximum(k, 1), np.nan_to_num(tan), scales)
    T = _as_3d(tan)
    N = _as_3d(comp)
    norms = np.linalg.norm(N, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        N = N / norms[:, None]
        # a part across T near its rounding level (a rational straight piece, whose D2
        # is large) has a rounding error along T of its own size: project once more
        N = _perp(N, T)
        again = np.linalg.norm(N, axis=-1)
        N = N / again[:, None]
    none = (m == 0) | ~(norms > 0) | ~(again > 0.5)
    if none.any():
        N[none] = _fixed_perpendicular(np.where(np.linalg.norm(T[none], axis=-1)[:, None] > 0,
                                                T[none], np.array([1.0, 0.0, 0.0])))
    if curve.dim == 2:  # keep N in the plane: it is the in-plane normal or its opposite
        flat_n = np.stack([-T[:, 1], T[:, 0], np.zeros(T.shape[0])], axis=-1)
        sgn = np.sign(np.einsum("ij,ij->i", N, flat_n))
        sgn[sgn == 0] = 1.0
        N = flat_n * sgn[:, None]
    return T, N


def _rmf(curve: BSplineCurve, flat: FloatArray,
         initial_normal: ArrayLike | None) -> tuple[FloatArray, FloatArray]:
    a, b = curve.domain
    if flat.size and (flat.min() < a or flat.max() > b):
        from ._inputs import fmt
        from .errors import DomainError

        bad = flat.min() if flat.min() < a else flat.max()
        raise DomainError(f"t = {fmt(bad)} lies outside the domain [{fmt(a)}, {fmt(b)}]")
    bp = curve._eval_data()["bp"]
    per_span = 32
    grid = np.concatenate([np.linspace(x, y, per_span + 1)[:-1] for x, y in zip(bp[:-1], bp[1:])]
                          + [bp[-1:]])
    grid = np.unique(np.concatenate([grid, flat]))
    x = _as_3d(curve(grid))
    T = _as_3d(tangent(curve, grid))
    T0 = T[0]
    if initial_normal is None:
        _, N0 = _frenet(curve, grid[:1], "right")
        r = N0[0]
    else:
        r = as_float_array(initial_normal, "initial_normal", ndim=1)
        if r.size != 3:
            raise DimensionError(f"initial_normal must have 3 entries, got {r.size}")
        r = r - (r @ T0) * T0
        nr = float(np.linalg.norm(r))
        if not nr > 1e-12 * float(np.linalg.norm(as_float_array(initial_normal, "initial_normal"))):
            raise SplineError("initial_normal must not be parallel to the tangent at the start")
        r = r / nr
    R = np.empty_like(T)
    R[0] = r
    xs, ts = x.tolist(), T.tolist()
    rr = r.tolist()
    for i in range(grid.size - 1):
        v1 = [xs[i + 1][j] - xs[i][j] for j in range(3)]
        c1 = v1[0] * v1[0] + v1[1] * v1[1] + v1[2] * v1[2]
        ti = ts[i]
        if c1 > 0:
            f = 2.0 / c1 * (v1[0] * rr[0] + v1[1] * rr[1] + v1[2] * rr[2])
            rl = [rr[j] - f * v1[j] for j in range(3)]
            f = 2.0 / c1 * (v1[0] * ti[0] + v1[1] * ti[1] + v1[2] * ti[2])
            tl = [ti[j] - f * v1[j] for j in range(3)]
        else:
            rl, tl = rr, ti
        tn = ts[i + 1]
        v2 = [tn[j] - tl[j] for j in range(3)]
        c2 = v2[0] * v2[0] + v2[1] * v2[1] + v2[2] * v2[2]
        if c2 > 0:
            f = 2.0 / c2 * (v2[0] * rl[0] + v2[1] * rl[1] + v2[2] * rl[2])
            rr = [rl[j] - f * v2[j] for j in range(3)]
        else:
            rr = list(rl)
        # re-orthonormalize against rounding drift
        dot = rr[0] * tn[0] + rr[1] * tn[1] + rr[2] * tn[2]
        rr = [rr[j] - dot * tn[j] for j in range(3)]
        nrm = math.sqrt(rr[0] ** 2 + rr[1] ** 2 + rr[2] ** 2) or 1.0
        rr = [c / nrm for c in rr]
        R[i + 1] = rr
    idx = np.searchsorted(grid, flat)
    return T[idx], R[idx]
