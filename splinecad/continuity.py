"""Measured parametric (C^k) and geometric (G^k) continuity at knots and joins.

The seed's two notions: C^k, the curve and its derivatives up to order k are
continuous as functions of the parameter; G^k, continuous after some
reparametrisation.  Here G1 means the unit tangent is continuous and G2 that
the curvature vector is continuous as well (G^k is reported up to 2).

Everything is measured from the left and right limits of the derivatives,
with tolerances relative to the curve's size: a jump in the k-th derivative
counts when it exceeds ``tol`` times the larger of the two one-sided
derivatives and ``size k! (rho / h)**k`` (h the shorter adjacent knot span,
``rho = p max(w) / min(w)``), the natural size of a k-th derivative there, so
that rounding in high derivatives of short spans is not taken for a jump.  Every
order up to the degree is compared (up to ``2 p + 1`` for rational curves);
when all agree the two pieces are the same polynomial (rational) function
and ``parametric`` is ``math.inf``.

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

from ._inputs import fmt
from .bspline import BSplineCurve
from .errors import DomainError, SplineError

__all__ = ["Continuity", "KnotContinuity", "ContinuityReport", "continuity_at",
           "join_continuity", "continuity_report", "DEFAULT_TOL"]

FloatArray = NDArray[np.float64]

#: Default relative tolerance for comparing one-sided derivatives.
DEFAULT_TOL = 1e-9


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
        Distance between the unit tangents (nan if a tangent vanishes).
    curvature_jump : float
        Relative distance between the curvature vectors (nan if undefined).
    tol : float
    """

    parametric: int | float
    geometric: int
    jumps: tuple[float, ...]
    tangent_jump: float
    curvature_jump: float
    tol: float

    def __str__(self) -> str:
        return f"{_c_name(self.parametric)} {_g_name(self.geometric)}"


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


def _check_tol(tol: float) -> float:
    t = float(tol)
    if not (math.isfinite(t) and t > 0):
        raise SplineError(f"tol must be a positive finite number, got {tol!r}")
    return t


def _orders(*curves: BSplineCurve) -> int:
    """Orders to compare: beyond them the pieces agree identically (at least 2, for G2)."""
    p = max(c.degree for c in curves)
    return max(2 * p + 1 if any(c.is_rational for c in curves) else p, 2)


def _unit_tangent(d: FloatArray, left: bool, scale: FloatArray,
                  tol: float) -> FloatArray | None:
    """Unit tangent from the first non-vanishing derivative (sign flipped on the left
    for even orders: near a cusp the curve arrives against ``d_k``)."""
    for k in range(1, d.shape[0]):
        norm = float(np.linalg.norm(d[k]))
        if norm > tol * scale[k]:
            sign = -1.0 if (left and k % 2 == 0) else 1.0
            return sign * d[k] / norm
    return None


def _curvature_vector(d1: FloatArray, d2: FloatArray) -> tuple[FloatArray, float]:
    """The curvature vector (d2 - (d2.T) T)/|d1|^2 and the scale |d2|/|d1|^2."""
    sq = float(d1 @ d1)
    k = (d2 - d1 * (float(d1 @ d2) / sq)) / sq
    return k, float(np.linalg.norm(d2)) / sq


def _rate(*curves: BSplineCurve) -> float:
    """``p * max(w) / min(w)``: how fast derivatives of a piece may grow per unit of h."""
    ratio = 1.0
    for c in curves:
        if c.weights is not None:
            ratio = max(ratio, float(c.weights.max() / c.weights.min()))
    return max(c.degree for c in curves) * ratio


def _size(*curves: BSplineCurve) -> tuple[float, float]:
    """The largest control-polygon size and the largest coordinate magnitude."""
    size = max(c.size for c in curves)
    magnitude = max(float(np.abs(c.control_points).max()) for c in curves)
    return size, magnitude


def _compare(dl: FloatArray, dr: FloatArray, sizes: tuple[float, float], h: float,
             tol: float, rate: float) -> Continuity:
    orders = dl.shape[0] - 1
    size, magnitude = sizes
    # a k-th derivative's natural size on a span of length h, k! (rate / h)^k times the
    # curve's size; rounding in it is about eps times that with the coordinates' magnitude,
    # which matters only when the curve is tiny compared with its distance from the origin
    growth = np.array([math.factorial(k) * (rate / h) ** k for k in range(orders + 1)])
    noise = 64 * np.finfo(float).eps * magnitude * growth
    nl = np.linalg.norm(dl, axis=1)
    nr = np.linalg.norm(dr, axis=1)
    scale = np.maximum.reduce([nl, nr, size * growth, noise / tol])
    scale[0] = max(size, noise[0] / tol)
    scale[scale == 0] = 1.0
    jumps = np.linalg.norm(dl - dr, axis=1) / scale
    bad = np.flatnonzero(jumps > tol)
    parametric: int | float = math.inf if bad.size == 0 else int(bad[0]) - 1
    tangent_jump = curvature_jump = math.nan
    geometric = -1
    if jumps[0] <= tol:
        geometric = 0
        tl = _unit_tangent(dl, True, scale, tol)
        tr = _unit_tangent(dr, False, scale, tol)
        if tl is not None and tr is not None:
            tangent_jump = float(np.linalg.norm(tl - tr))
            if tangent_jump <= tol:
                geometric = 1
                if orders >= 2 and nl[1] > tol * scale[1] and nr[1] > tol * scale[1]:
                    kl, sl = _curvature_vector(dl[1], dl[2])
                    kr, sr = _curvature_vector(dr[1], dr[2])
                    kscale = max(float(np.linalg.norm(kl)), float(np.linalg.norm(kr)),
                                 sl, sr, 1.0 / scale[0])
                    curvature_jump = float(np.linalg.norm(kl - kr)) / kscale
                    if curvature_jump <= tol:
                        geometric = 2
        if tl is not None and nl[1] > tol * scale[1] and parametric >= 1:
            geometric = max(geometric, int(min(parametric, 2)))
    return Continuity(parametric, geometric, tuple(float(j) for j in jumps), tangent_jump,
                      curvature_jump, tol)


def _span_lengths(curve: BSplineCurve, u: float) -> tuple[float, float]:
    """Lengths of the non-empty knot spans left and right of ``u``."""
    a, b = curve.domain
    distinct = np.unique(curve.knots[curve.degree: curve.n_control + 1])
    left = distinct[distinct < u]
    right = distinct[distinct > u]
    hl = u - float(left[-1]) if left.size else (b - a)
    hr = float(right[0]) - u if right.size else (b - a)
    return hl, hr


def continuity_at(curve: BSplineCurve | _CurveLike, u: float, *,
                  tol: float = DEFAULT_TOL) -> Continuity:
    """Measured C^k and G^k of ``curve`` at the interior parameter ``u``.

    For a closed curve ``u`` wraps, and the domain start (or end) is the seam.
    A parameter strictly inside a knot span gives ``C-inf``.

    Examples
    --------
    >>> import numpy as np
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve(np.eye(5, 2), [0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3)
    >>> r = continuity_at(c, 0.5)
    >>> r.parametric, r.geometric
    (2, 2)
    """
    c = _as_bspline(curve, "curve")
    tol = _check_tol(tol)
    x = float(u)
    if not math.isfinite(x):
        raise DomainError(f"u must be finite, got {x!r}")
    a, b = c.domain
    if c.is_periodic:
        x = a + (x - a) % (b - a)
        if x == b:
            x = a
    elif not a < x < b:
        raise DomainError(
            f"continuity_at needs an interior parameter, a < u < b; u = {fmt(x)}, domain"
            f" [{fmt(a)}, {fmt(b)}] (use join_continuity for two curves)"
        )
    orders = _orders(c)
    dl = c.derivatives(x if x != a else b, orders, side="left")
    dr = c.derivatives(x, orders, side="right")
    if c.is_periodic and x == a:
        hl, _ = _span_lengths(c, b)
        _, hr = _span_lengths(c, a)
    else:
        hl, hr = _span_lengths(c, x)
    return _compare(dl, dr, _size(c), min(hl, hr), tol, _rate(c))


def join_continuity(a: BSplineCurve | _CurveLike, b: BSplineCurve | _CurveLike, *,
                    tol: float = DEFAULT_TOL) -> Continuity:
    """Measured continuity of the end of ``a`` against the start of ``b``.

    Both are compared as functions of their own parameters (``a`` at its
    domain end, ``b`` at its domain start), so C^k depends on how each is
    parametrised and G^k does not.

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
    tol = _check_tol(tol)
    if ca.dim != cb.dim:
        raise SplineError(f"a and b must have the same dim, got {ca.dim} and {cb.dim}")
    orders = _orders(ca, cb)
    a0, a1 = ca.domain
    b0, b1 = cb.domain
    dl = ca.derivatives(a1, orders, side="left")
    dr = cb.derivatives(b0, orders, side="right")
    hl, _ = _span_lengths(ca, a1)
    _, hr = _span_lengths(cb, b0)
    return _compare(dl, dr, _size(ca, cb), min(hl, hr), tol, _rate(ca, cb))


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
                      tol: float = DEFAULT_TOL) -> ContinuityReport:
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
    tol = _check_tol(tol)
    p = c.degree
    a, b = c.domain
    entries = []
    if c.is_periodic:
        tau = c.periodic_knots
        assert tau is not None
        m0 = int(np.count_nonzero(tau == tau[0]))
        entries.append(KnotContinuity(a, m0, p - m0, continuity_at(c, a, tol=tol), seam=True))
        inner = tau[(tau > tau[0]) & (tau < tau[-1])]
    else:
        k = c.knots
        inner = k[(k > a) & (k < b)]
    values, counts = np.unique(inner, return_counts=True)
    for v, m in zip(values, counts):
        entries.append(KnotContinuity(float(v), int(m), p - int(m),
                                      continuity_at(c, float(v), tol=tol)))
    return ContinuityReport(p, tuple(entries))
