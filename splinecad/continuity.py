"""Measured parametric (C^k) and geometric (G^k) continuity at knots and joins.

The seed's two notions: C^k, the curve and its derivatives up to order k are
continuous as functions of the parameter; G^k, continuous after some
reparametrisation.  Here G1 means the unit tangent is continuous and G2 that
the curvature vector is continuous as well (G^k is reported up to 2).

**C^k by knot removal.**  At a knot of multiplicity m a degree-p curve is
C^(p - m) by construction, and it is C^(p - m + t) exactly when the knot can
be removed t times (the two adjacent pieces are then pieces of one spline on
fewer knots; t = m means one polynomial, ``C-inf``).  ``continuity_at``
reports ``C^(p - m + t)`` with t the number of removals that succeed within
``tol`` (relative to the curve's size; Tiller's algorithm, The NURBS Book
A5.8, in homogeneous form for a rational curve -- see
:mod:`splinecad._removal`, the same code as
:meth:`BSplineCurve.remove_knot <splinecad.BSplineCurve.remove_knot>`).
This is one definition for the API, the validation battery and the STEP
audit, and it agrees with OpenCASCADE's ``Geom_BSplineCurve::RemoveKnot``.
Unlike a comparison of derivative jumps it does not lose its way at high
degree next to short spans, where D^k grows like 1/h^k and jumps cannot be
told from rounding.  The jumps are still measured and reported as figures
(``jumps``: the relative jump of each derivative order).

**G1 and G2** compare the unit tangents (``tangent_jump``, the angle in
radians, with tolerance ``angular_tol``) and the curvature vectors
(``curvature_jump``, relative to the larger curvature, with tolerance
``curvature_tol``); each test also allows the running bound of the rounding in
the one-sided derivatives (see ``_limits``).  C^1 with a non-vanishing tangent
implies G1, C^2 G2, and ``C-inf`` G2.

Examples
--------
>>> from splinecad import BSplineCurve, continuity
>>> c = BSplineCurve([[0, 0], [1, 1], [2, 0], [3, 1]], [0, 0, 0, 1, 2, 2, 2], 2)
>>> continuity.continuity_at(c, 1.0).parametric
1
>>> print(c.continuity_report())
knot  u  multiplicity  expected  measured  geometric
   1  1             1        C1        C1         G1
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from . import _removal
from ._inputs import as_real, fmt
from .bspline import BSplineCurve
from .errors import DomainError, SplineError

__all__ = ["Continuity", "KnotContinuity", "ContinuityReport", "continuity_at",
           "join_continuity", "continuity_report", "DEFAULT_TOL", "ANGULAR_TOL",
           "CURVATURE_TOL"]

FloatArray = NDArray[np.float64]

#: Default tolerance of the knot removal that decides C^k, relative to the curve's size.
DEFAULT_TOL = _removal.DEFAULT_TOL

#: Default tolerance of G1: the angle between the unit tangents, in radians.
ANGULAR_TOL = 1e-10

#: Default tolerance of G2: the curvature vectors' distance relative to the larger curvature.
CURVATURE_TOL = 1e-8

#: Unit roundoff of float64 and the bound of an underflow in one operation.
_U = float(np.finfo(float).eps) / 2
_ETA = float(np.finfo(float).smallest_subnormal)

#: Rounding assumed in the data: each control-point coordinate and weight is taken to be
#: exact up to this many units of roundoff of its magnitude, what the operation that made
#: it leaves (one Boehm insertion, ``alpha P_i + (1 - alpha) P_{i-1}`` with ``alpha``
#: rounded, then the homogeneous division and re-centring of a rational curve: 8).
DATA_ULPS = 8


class _CurveLike(Protocol):
    def to_bspline(self) -> BSplineCurve: ...


@dataclass(frozen=True)
class Continuity:
    """Continuity measured at one parameter or join.

    Attributes
    ----------
    parametric : int or float
        k of C^k: -1 for a gap, ``math.inf`` when the pieces agree to every order.
    geometric : int
        k of G^k, from -1 (gap) to 2 (curvature vector continuous).
    jumps : tuple of float
        Relative jump of derivative k, for k = 0, 1, ... (as compared with ``tol``).
    tangent_jump : float
        Angle between the unit tangents in radians (nan if a tangent vanishes).
    curvature_jump : float
        Relative distance between the curvature vectors (nan if undefined).
    tol : float
        The knot-removal tolerance (relative to the curve's size).
    multiplicity : int
        Multiplicity of the knot (0 between knots; for a join, of the joined curve's knot).
    removable : int
        How many copies of the knot can be removed within ``tol``.
    deviation : float
        Relative deviation of the first removal that fails (nan when all succeed).
    """

    parametric: int | float
    geometric: int
    jumps: tuple[float, ...]
    tangent_jump: float
    curvature_jump: float
    tol: float
    multiplicity: int = 0
    removable: int = 0
    deviation: float = math.nan

    def __str__(self) -> str:
        """``"C1 G1: ..."`` with what is continuous and the first jump, in words.

        >>> from splinecad import BezierCurve, join_continuity
        >>> a = BezierCurve([[0.0, 0.0], [1.0, 0.0]])
        >>> print(join_continuity(a, BezierCurve([[1.0, 0.5], [2.0, 0.5]])))
        gap: the ends are 5.0e-01 apart (relative to the size, tolerance 1e-12)
        """
        tol = f"tolerance {self.tol:.0e}"
        if self.parametric < 0:
            return f"gap: the ends are {self.jumps[0]:.1e} apart (relative to the size, {tol})"
        head = f"{_c_name(self.parametric)} {_g_name(self.geometric)}: "
        if self.parametric == math.inf:
            par = f"every derivative continuous ({tol})"
        else:
            k = int(self.parametric) + 1
            jump = f"{self.jumps[k]:.1e}" if k < len(self.jumps) else "more than the tolerance"
            same = "D0" if k == 1 else f"D0..D{k - 1}"
            par = f"{same} continuous, D{k} jumps by {jump} (relative, {tol})"
        if self.geometric >= 2 or self.parametric >= 2:
            geo = "unit tangent and curvature continuous"
        elif self.geometric == 1:
            geo = f"unit tangent continuous, curvature jumps by {self.curvature_jump:.1e}"
        else:
            geo = f"unit tangent jumps by {self.tangent_jump:.1e}"
        return head + par + "; " + geo


def _c_name(k: int | float) -> str:
    if k == math.inf:
        return "C-inf"
    return "gap" if k < 0 else f"C{int(k)}"


def _g_name(k: int) -> str:
    return "gap" if k < 0 else f"G{k}"


def _as_bspline(curve: object, name: str) -> BSplineCurve:
    if isinstance(curve, BSplineCurve):
        return curve
    if hasattr(curve, "to_bspline"):
        out = curve.to_bspline()
        if isinstance(out, BSplineCurve):
            return out
    raise SplineError(
        f"{name} must be a BSplineCurve, BezierCurve or HermiteSegment, got {type(curve).__name__}"
    )


def _check_tol(tol: float, name: str = "tol") -> float:
    t = as_real(tol, name, finite=False)
    if not (math.isfinite(t) and t > 0):
        raise SplineError(f"{name} must be a positive finite number, got {tol!r}")
    return t


def _orders(*curves: BSplineCurve) -> int:
    """Orders to compare: beyond them the pieces agree identically (at least 2, for G2)."""
    p = max(c.degree for c in curves)
    return max(2 * p + 1 if any(c.is_rational for c in curves) else p, 2)


def _norm(x: FloatArray, axis: int = -1) -> Any:
    """Euclidean norm along ``axis`` without overflow in the squares (hypot)."""
    return np.hypot.reduce(np.asarray(x, dtype=np.float64), axis=axis)


def _gamma(n: int) -> float:
    """Higham's gamma_n = n u / (1 - n u): the bound of n accumulated roundings."""
    return n * _U / (1 - n * _U)


@dataclass(frozen=True)
class _Limits:
    """One-sided derivatives 0..K at a parameter, their error bounds and magnitudes."""

    d: FloatArray      # (K + 1, dim) the derivatives
    err: FloatArray    # (K + 1,) bound on |d - exact| (rounding here and DATA_ULPS in the data)
    scale: FloatArray  # (K + 1,) bound on |derivative k| on the span, from its control points


def _basis_triangle(knots: FloatArray, p: int, span: int, x: float) -> list[list[float]]:
    """The NURBS Book A2.2 triangle: ``ndu[q][r] = N_{span - q + r, q}(x)`` for q <= p."""
    ndu = [[1.0]]
    for j in range(1, p + 1):
        prev = ndu[-1]
        row = [0.0] * (j + 1)
        saved = 0.0
        for r in range(j):
            left = x - float(knots[span + 1 - j + r])
            right = float(knots[span + 1 + r]) - x
            temp = prev[r] / (right + left)
            row[r] = saved + right * temp
            saved = left * temp
        row[j] = saved
        ndu.append(row)
    return ndu


def _limits(curve: BSplineCurve, x: float, side: str, orders: int) -> _Limits:
    """Derivatives of orders 0..``orders`` at ``x`` from the ``side`` span, with bounds.

    Computed as the evaluation kernel computes them (The NURBS Book eq. 3.8, A2.2,
    A4.2): differenced control points ``Q^(k)_r = (p - k + 1) (Q^(k-1)_{r+1} -
    Q^(k-1)_r) / (t_{span+r+1} - t_{span-p+r+k})`` combined with the basis of
    degree ``p - k``; for a rational curve in homogeneous form about the span's
    own centre, then ``C^(k) = (A^(k) - sum_i binom(k, i) w^(i) C^(k-i)) / w``.

    Beside each value runs a first-order bound of its error (a running error
    analysis, Higham ch. 3): a difference of two values carries both their
    errors; each differencing step adds ``gamma_4`` of its value (the knot
    difference, the quotient, the difference, the product); the basis values of
    degree q are sums of positive terms built in q steps of five roundings, and
    their combination adds q + 1 more (``gamma_(6q+1)``); each Leibniz step adds
    ``gamma_(2k+1)`` of its terms.  The same recursion carries the data's own
    rounding, ``DATA_ULPS`` units of roundoff of each *absolute* coordinate and
    weight, which dominates for a curve far from the origin.

    ``scale`` is the derivative's size near ``x``: the largest derivative
    control point of the span (a bound on the derivative over the span); for
    a rational curve, whose derivatives have no control points (bounds
    through the Leibniz recursion overestimate them by many orders of
    magnitude), the sum of the magnitudes of the Leibniz terms at ``x``.
    """
    p = curve.degree
    knots = curve.knots
    i = int(np.searchsorted(knots, x, side="right" if side == "right" else "left")) - 1
    span = min(max(i, p), curve.n_control - 1)
    pts = np.asarray(curve.control_points[span - p: span + 1], dtype=np.float64)
    dim = pts.shape[1]
    delta = DATA_ULPS * _U
    # a rounded coordinate is known to delta of its magnitude; an operation that made it
    # (knot insertion: a combination of two neighbours) rounds on the neighbours' scale,
    # so the span's largest magnitude is used for all its points
    mag = np.abs(pts).max(axis=0)
    if curve.weights is None:
        center = np.zeros(dim)
        q_pts = pts
        q_err = np.broadcast_to(delta * mag + DATA_ULPS * _ETA, pts.shape)  # (underflow)
    else:
        w = np.asarray(curve.weights[span - p: span + 1], dtype=np.float64)[:, None]
        center = 0.5 * (pts.max(axis=0) + pts.min(axis=0))
        shifted = pts - center
        q_pts = np.hstack([shifted * w, w])
        # the curve is held (and its operations round) in homogeneous form about the
        # whole control polygon's centre: data rounding is relative to that, too
        whole = curve.control_points
        held = np.abs(pts - 0.5 * (whole.max(axis=0) + whole.min(axis=0))).max(axis=0)
        q_err = np.hstack([_gamma(2) * np.abs(q_pts[:, :dim])
                           + (delta * (mag + held) + DATA_ULPS * _ETA) * w, delta * w])
    ndu = _basis_triangle(knots, p, span, x)
    width = q_pts.shape[1]
    hd = np.zeros((orders + 1, width))
    herr = np.zeros((orders + 1, width))
    hscale = np.zeros(orders + 1)
    for k in range(min(orders, p) + 1):
        if k > 0:
            f = np.array([(p - k + 1) / (float(knots[span + r + 1] - knots[span - p + r + k]))
                          for r in range(p - k + 1)])[:, None]
            new = f * (q_pts[1:] - q_pts[:-1])
            q_err = np.abs(f) * (q_err[1:] + q_err[:-1]) + _gamma(4) * np.abs(new) + 2 * _ETA
            q_pts = new
        nk = np.array(ndu[p - k])[:, None]
        hd[k] = (nk * q_pts).sum(axis=0)
        herr[k] = (nk * q_err).sum(axis=0) + _gamma(6 * (p - k) + 1) * (
            nk * np.abs(q_pts)).sum(axis=0) + (p - k + 1) * _ETA
        hscale[k] = float(_norm(q_pts[:, :dim], axis=1).max())
    if curve.weights is None:
        return _Limits(hd, _norm(herr, axis=1), hscale)
    a_val, w_val = hd[:, :dim], hd[:, dim]
    a_err, w_err = _norm(herr[:, :dim], axis=1), herr[:, dim]
    w0 = float(w_val[0])
    d = np.zeros((orders + 1, dim))
    err = np.zeros(orders + 1)
    norms = np.zeros(orders + 1)
    scale = np.zeros(orders + 1)
    for k in range(orders + 1):
        v = a_val[k].copy()
        mag = float(_norm(a_val[k]))
        e = float(a_err[k])
        for j in range(1, k + 1):
            b = math.comb(k, j)
            v -= b * w_val[j] * d[k - j]
            mag += b * abs(float(w_val[j])) * norms[k - j]
            e += b * (abs(float(w_val[j])) * err[k - j] + float(w_err[j]) * norms[k - j])
        d[k] = v / w0
        norms[k] = float(_norm(d[k]))
        err[k] = (e + _gamma(2 * k + 1) * mag) / w0 + (float(w_err[0]) / w0 + _U) * norms[k]
        scale[k] = mag / w0
    d[0] += center
    err[0] += _U * float(_norm(d[0]))
    return _Limits(d, err, scale)


def _unit_tangent(lim: _Limits, base: FloatArray, left: bool,
                  tol: float) -> tuple[FloatArray, float] | None:
    """Unit tangent from the first derivative distinguishable from zero (sign flipped on
    the left for even orders: near a cusp the curve arrives against ``d_k``), and the
    bound of its error, 2 |error of d_k| / |d_k|."""
    d = lim.d
    for k in range(1, d.shape[0]):
        norm = float(_norm(d[k]))
        if norm > tol * base[k] + lim.err[k]:
            sign = -1.0 if (left and k % 2 == 0) else 1.0
            return sign * d[k] / norm, 2.0 * float(lim.err[k]) / norm
    return None


def _curvature_vector(lim: _Limits) -> tuple[FloatArray, float, float]:
    """The curvature vector (d2 - (d2.T) T)/|d1|^2, the scale |d2|/|d1|^2 and the bound
    of its error, (e2 + 4 |d2| e1 / |d1|) / |d1|^2 + 2 |kappa| e1 / |d1|."""
    d1, d2 = lim.d[1], lim.d[2]
    n1, n2 = float(_norm(d1)), float(_norm(d2))
    t = d1 / n1
    with np.errstate(over="ignore", invalid="ignore"):
        k = (d2 - t * float(t @ d2)) / n1 / n1
        rel1 = float(lim.err[1]) / n1
        bound = (float(lim.err[2]) + 4 * n2 * rel1) / n1 / n1 + 2 * float(_norm(k)) * rel1
        return k, n2 / n1 / n1, bound


def _compare(left: _Limits, right: _Limits, size: float, parametric: int | float, tol: float,
             angular_tol: float, curvature_tol: float
             ) -> tuple[tuple[float, ...], int, float, float]:
    """(jumps, geometric, tangent angle, curvature jump) from the one-sided limits."""
    dl, dr = left.d, right.d
    nl = _norm(dl, axis=1)
    nr = _norm(dr, axis=1)
    # derivative k's magnitude near the knot: the one-sided values and the bounds on both
    # spans (position: the curve's size); the jump is relative to that plus the rounding
    base = np.maximum.reduce([nl, nr, left.scale, right.scale])
    base[0] = size
    floor = left.err + right.err
    denom = np.maximum(base, floor)
    denom[denom == 0] = 1.0
    jumps = _norm(dl - dr, axis=1) / denom
    tangent_jump = curvature_jump = math.nan
    geometric = -1
    if parametric >= 0:
        geometric = 0
        # a derivative counts as zero within tol of its scale (plus its rounding)
        tl = _unit_tangent(left, base, True, tol)
        tr = _unit_tangent(right, base, False, tol)
        moving = bool(nl[1] > tol * base[1] + left.err[1] and nr[1] > tol * base[1] + right.err[1])
        if tl is not None and tr is not None:
            chord = float(_norm(tl[0] - tr[0]))
            tangent_jump = 2.0 * math.asin(min(chord / 2.0, 1.0))
            if tangent_jump <= angular_tol + tl[1] + tr[1]:
                geometric = 1
                if dl.shape[0] > 2 and moving:
                    kl, sl, el = _curvature_vector(left)
                    kr, sr, er = _curvature_vector(right)
                    kscale = max(float(_norm(kl)), float(_norm(kr)), sl, sr,
                                 1.0 / size if size > 0 else 0.0)
                    curvature_jump = float(_norm(kl - kr)) / kscale if kscale else 0.0
                    if curvature_jump <= curvature_tol + (el + er) / (kscale or 1.0):
                        geometric = 2
        if tl is not None and moving and parametric >= 1:
            geometric = max(geometric, int(min(parametric, 2)))
        if parametric == math.inf:
            # the same polynomial on both sides: the identity is the reparametrisation
            # (the seed's definition of G^k), also where the tangent vanishes
            geometric = 2
    return tuple(float(j) for j in jumps), geometric, tangent_jump, curvature_jump


def _check_all(tol: float, angular_tol: float, curvature_tol: float) -> tuple[float, float,
                                                                              float]:
    return (_check_tol(tol), _check_tol(angular_tol, "angular_tol"),
            _check_tol(curvature_tol, "curvature_tol"))


def continuity_at(curve: BSplineCurve | _CurveLike, u: float, *,
                  tol: float = DEFAULT_TOL, angular_tol: float = ANGULAR_TOL,
                  curvature_tol: float = CURVATURE_TOL) -> Continuity:
    """Measured C^k and G^k of ``curve`` at the interior parameter ``u``.

    C^k comes from knot removal (see the module docstring): at a knot of
    multiplicity m that can be removed t times within ``tol`` (relative to the
    curve's size) the result is C^(p - m + t), ``C-inf`` when t = m.  For a
    closed curve ``u`` wraps, and the domain start (or end) is the seam.  A
    parameter strictly inside a knot span gives ``C-inf``.

    Parameters
    ----------
    curve : BSplineCurve, BezierCurve or HermiteSegment
    u : float
    tol : float
        Knot-removal tolerance, relative to the curve's size.
    angular_tol : float
        G1 tolerance: the angle between the unit tangents, in radians.
    curvature_tol : float
        G2 tolerance: distance of the curvature vectors relative to the larger one.

    Examples
    --------
    >>> import numpy as np
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve(np.eye(5, 2), [0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3)
    >>> r = continuity_at(c, 0.5)
    >>> r.parametric, r.geometric, r.removable
    (2, 2, 0)
    >>> continuity_at(c.insert_knot(0.25, 2), 0.25).parametric   # inserted: removable
    inf
    """
    c = _as_bspline(curve, "curve")
    tol, angular_tol, curvature_tol = _check_all(tol, angular_tol, curvature_tol)
    x = as_real(u, "u", finite=False)
    if not math.isfinite(x):
        raise DomainError(f"u must be finite, got {x!r}")
    a, b = c.domain
    inner = _removal.interior_parameter(c, x)
    if inner is None:
        raise DomainError(
            f"continuity_at needs an interior parameter, a < u < b; u = {fmt(x)}, domain"
            f" [{fmt(a)}, {fmt(b)}] (use join_continuity for two curves)"
        )
    x = inner
    p = c.degree
    multiplicity = _removal._multiplicity(c, x)
    removable, deviation = 0, math.nan
    parametric: int | float = math.inf
    if multiplicity:
        res = _removal.removal(c, x, multiplicity, tol)
        removable = res.removed
        if removable < multiplicity:
            parametric = p - multiplicity + removable
            deviation = res.deviations[-1]
    orders = _orders(c)
    left = _limits(c, x if x != a else b, "left", orders)
    right = _limits(c, x, "right", orders)
    jumps, geometric, tj, cj = _compare(left, right, c.size, parametric, tol, angular_tol,
                                        curvature_tol)
    return Continuity(parametric, geometric, jumps, tj, cj, tol, multiplicity, removable,
                      deviation)


def _joined(ca: BSplineCurve, cb: BSplineCurve) -> tuple[BSplineCurve, float]:
    """One open curve: ``ca`` then ``cb`` (shifted to start at ``ca``'s end), with a knot
    of multiplicity degree + 1 at the join; both clamped, of one degree and kind."""
    a = ca.clamped() if not ca.is_periodic else ca.clamped()
    b = cb.clamped() if not cb.is_periodic else cb.clamped()
    if a.degree < b.degree:
        a = a.elevate_degree(b.degree - a.degree)
    elif b.degree < a.degree:
        b = b.elevate_degree(a.degree - b.degree)
    p = a.degree
    wa, wb = a.weights, b.weights
    if wa is not None or wb is not None:
        wa = np.ones(a.n_control) if wa is None else np.asarray(wa)
        wb = np.ones(b.n_control) if wb is None else np.asarray(wb)
        wb = wb * (wa[-1] / wb[0])  # the same curve b; its first weight matches a's last
    t_join = a.domain[1]
    kb = b.knots - b.domain[0] + t_join
    kb[: p + 1] = t_join
    knots = np.concatenate([a.knots, kb[p + 1:]])
    knots = np.maximum.accumulate(knots)
    ctrl = np.vstack([a.control_points, b.control_points])
    w = None if wa is None or wb is None else np.concatenate([wa, wb])
    return BSplineCurve._fast(ctrl, knots, p, w), t_join


def join_continuity(a: BSplineCurve | _CurveLike, b: BSplineCurve | _CurveLike, *,
                    tol: float = DEFAULT_TOL, angular_tol: float = ANGULAR_TOL,
                    curvature_tol: float = CURVATURE_TOL) -> Continuity:
    """Measured continuity of the end of ``a`` against the start of ``b``.

    Both are compared as functions of their own parameters (``a`` at its
    domain end, ``b`` at its domain start), so C^k depends on how each is
    parametrised and G^k does not.  C^k is decided as in :func:`continuity_at`
    on the curve that joins them (``b`` shifted in parameter to start where
    ``a`` ends, the lower degree elevated), at its join knot of multiplicity
    degree + 1: C^(t - 1) when t copies can be removed within ``tol``.

    Examples
    --------
    >>> from splinecad import BezierCurve
    >>> a = BezierCurve([[0, 0], [1, 0]])
    >>> b = BezierCurve([[1, 0], [3, 0]])
    >>> j = join_continuity(a, b)
    >>> j.parametric, j.geometric
    (0, 2)
    """
    ca = _as_bspline(a, "a")
    cb = _as_bspline(b, "b")
    tol, angular_tol, curvature_tol = _check_all(tol, angular_tol, curvature_tol)
    if ca.dim != cb.dim:
        raise SplineError(f"a and b must have the same dim, got {ca.dim} and {cb.dim}")
    joined, t_join = _joined(ca, cb)
    m = joined.degree + 1
    res = _removal.removal(joined, t_join, m, tol)
    parametric: int | float = math.inf if res.removed == m else res.removed - 1
    deviation = math.nan if res.removed == m else res.deviations[-1]
    orders = _orders(ca, cb)
    left = _limits(ca, ca.domain[1], "left", orders)
    right = _limits(cb, cb.domain[0], "right", orders)
    jumps, geometric, tj, cj = _compare(left, right, max(ca.size, cb.size), parametric, tol,
                                        angular_tol, curvature_tol)
    return Continuity(parametric, geometric, jumps, tj, cj, tol, m, res.removed, deviation)


@dataclass(frozen=True)
class KnotContinuity:
    """One row of a :class:`ContinuityReport`."""

    u: float
    multiplicity: int
    expected: int
    measured: Continuity
    seam: bool = False

    @property
    def parametric(self) -> int | float:
        return self.measured.parametric

    @property
    def geometric(self) -> int:
        return self.measured.geometric


@dataclass(frozen=True)
class ContinuityReport:
    """Continuity at every interior knot (and the seam of a closed curve).

    ``entries`` holds one :class:`KnotContinuity` per distinct knot;
    ``parametric`` and ``geometric`` are the minima over them (``math.inf`` and
    2 for a curve without interior knots).
    """

    degree: int
    entries: tuple[KnotContinuity, ...]

    @property
    def parametric(self) -> int | float:
        return min((e.parametric for e in self.entries), default=math.inf)

    @property
    def geometric(self) -> int:
        return min((e.geometric for e in self.entries), default=2)

    def __len__(self) -> int:
        return len(self.entries)

    def __iter__(self) -> Any:
        return iter(self.entries)

    def __getitem__(self, i: int) -> KnotContinuity:
        return self.entries[i]

    def __str__(self) -> str:
        if not self.entries:
            return "no interior knots: C-inf G2"
        rows = [("knot", "u", "multiplicity", "expected", "measured", "geometric")]
        for i, e in enumerate(self.entries):
            rows.append((str(i + 1) + (" (seam)" if e.seam else ""), f"{e.u:.12g}",
                         str(e.multiplicity), _c_name(e.expected), _c_name(e.parametric),
                         _g_name(e.geometric)))
        widths = [max(len(r[j]) for r in rows) for j in range(len(rows[0]))]
        lines = ["  ".join(cell.rjust(w) for cell, w in zip(r, widths)).rstrip() for r in rows]
        return "\n".join(lines)


def continuity_report(curve: BSplineCurve | _CurveLike, *,
                      tol: float = DEFAULT_TOL, angular_tol: float = ANGULAR_TOL,
                      curvature_tol: float = CURVATURE_TOL) -> ContinuityReport:
    """Every interior knot with its multiplicity m, the expected C^(p - m), and
    the measured C^k and G^k (the seam, too, for a closed curve).

    Examples
    --------
    >>> from splinecad import hermite_spline
    >>> c = hermite_spline([[0, 0], [1, 1], [2, 0]], [[1, 1], [1, 0], [2, -1]], [0, 1, 2])
    >>> r = continuity_report(c)
    >>> [(e.u, e.multiplicity, e.expected, e.parametric) for e in r]
    [(1.0, 2, 1, 1)]
    """
    c = _as_bspline(curve, "curve")
    kw = dict(zip(("tol", "angular_tol", "curvature_tol"),
                  _check_all(tol, angular_tol, curvature_tol)))
    p = c.degree
    a, b = c.domain
    entries = []
    if c.is_periodic:
        tau = c.periodic_knots
        assert tau is not None
        m0 = int(np.count_nonzero(tau == tau[0]))
        entries.append(KnotContinuity(a, m0, p - m0, continuity_at(c, a, **kw), seam=True))
        inner = tau[(tau > tau[0]) & (tau < tau[-1])]
    else:
        k = c.knots
        inner = k[(k > a) & (k < b)]
    values, counts = np.unique(inner, return_counts=True)
    for v, m in zip(values, counts):
        entries.append(KnotContinuity(float(v), int(m), p - int(m),
                                      continuity_at(c, float(v), **kw)))
    return ContinuityReport(p, tuple(entries))
