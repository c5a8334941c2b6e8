"""Cubic Hermite segments and piecewise Hermite splines (the seed's Hermite curves).

On ``[t_i, t_i+1]`` with ``dt = t_i+1 - t_i`` and ``s = t - t_i`` the segment is
the seed's sum of four blending terms::

    X(t) = P_i   (2 s^3/dt^3 - 3 s^2/dt^2 + 1)  +  P_i+1 (-2 s^3/dt^3 + 3 s^2/dt^2)
         + P'_i  (s^3/dt^2 - 2 s^2/dt + s)      +  P'_i+1 (s^3/dt^2 - s^2/dt)

with the tangents ``P'`` being derivatives with respect to ``t``.  Its exact
Bezier form has control points ``P_i, P_i + dt/3 P'_i, P_i+1 - dt/3 P'_i+1,
P_i+1``; :func:`hermite_spline` chains such segments into a C1 cubic
:class:`~splinecad.BSplineCurve` with double interior knots.

Examples
--------
>>> import numpy as np
>>> from splinecad import hermite
>>> seg = hermite.HermiteSegment([0, 0], [1, 0], [0, 3], [0, -3])
>>> seg(0.5)
array([0.5 , 0.75])
>>> seg.to_bezier().control_points
array([[0., 0.],
       [0., 1.],
       [1., 1.],
       [1., 0.]])
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import (
    as_count,
    as_float_array,
    as_real,
    check_finite,
    check_increasing,
    fmt,
    readonly,
)
from ._scale import exponent
from .bezier import BezierCurve
from .bspline import BSplineCurve
from .errors import (
    DimensionError,
    DomainError,
    InterpolationError,
    NonFiniteError,
    ParameterError,
    TangentError,
)
from .knots import MIN_GAP

__all__ = ["blending_functions", "HermiteSegment", "hermite_spline"]

FloatArray = NDArray[np.float64]


def blending_functions(t: ArrayLike, t0: float = 0.0, t1: float = 1.0,
                       n: int = 0) -> FloatArray:
    """The seed's four cubic Hermite blending terms (or their n-th derivative) on ``[t0, t1]``.

    Returns shape ``t.shape + (4,)``: the weights of ``P_i``, ``P_i+1``,
    ``P'_i`` and ``P'_i+1``.

    Examples
    --------
    >>> blending_functions([0.0, 1.0])
    array([[1., 0., 0., 0.],
           [0., 1., 0., 0.]])
    >>> blending_functions(1.0, 0.0, 2.0, n=1)
    array([-0.75,  0.75, -0.25, -0.25])
    """
    n = as_count(n, "n")
    a, b = as_real(t0, "t0"), as_real(t1, "t1")
    if not a < b:
        raise DomainError(f"the interval needs t0 < t1, got t0 = {fmt(a)}, t1 = {fmt(b)}")
    return _blending(as_float_array(t, "t"), a, b, n)


def _blending(t: FloatArray, a: float, b: float, n: int) -> FloatArray:
    """The blending terms in the unit variable ``tau = (t - a) / dt``: no power of dt overflows.

    ``d^k/dt^k`` is ``dt^-k d^k/dtau^k``; the tangent terms carry one factor dt.
    """
    terms, powers, m, e, dt = _blending_parts(t, a, b, n)
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.stack([np.ldexp(term * (1.0 / m) ** k, -k * e) if k else term
                        for term, k in zip(terms, powers)], axis=-1) + 0.0  # no -0
    if not np.isfinite(out).all():
        raise NonFiniteError(
            f"derivative {n} of the blending terms on [{fmt(a)}, {fmt(b)}] (width {fmt(dt)})"
            " lies beyond the float range"
        )
    return out


def _segment_rows(t: FloatArray, a: float, b: float, n: int, pts: FloatArray) -> FloatArray:
    """``blending(t, n) @ pts`` with the powers of two of dt and of the data applied last.

    The terms' factors dt^-k can lie beyond the float range where their products
    with the data do not (D3 on an interval 8e229 wide: 6 / dt^2 = 8e-460 underflowed
    to 0, so D3 = 6 (T0 + T1) / dt^2 = 3.5e-249 came out 0): each group of terms with
    the same power of dt is combined in scaled units and scaled once.
    """
    terms, powers, m, e, _ = _blending_parts(t, a, b, n)
    pe = exponent(pts)
    ps = np.ldexp(pts, -pe)
    out = np.zeros(np.shape(terms[0]) + (pts.shape[1],))
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        for k in sorted(set(powers)):
            w = np.stack([term * (1.0 / m) ** k if kk == k else np.zeros_like(term)
                          for term, kk in zip(terms, powers)], axis=-1)
            out = out + np.ldexp(w @ ps, -k * e + pe)
    return np.asarray(out + 0.0)


def _blending_parts(t: FloatArray, a: float, b: float,
                    n: int) -> tuple[list[FloatArray], list[int], float, int, float]:
    """The terms in tau, the power k of 1/dt each carries, and dt = m 2^e."""
    with np.errstate(over="ignore"):
        dt = b - a
        if not np.isfinite(dt):  # an interval wider than the float range: exact halves
            tau = (t * 0.5 - a * 0.5) / (b * 0.5 - a * 0.5)
        else:
            tau = (t - a) / dt
    one, zero = np.ones_like(tau), np.zeros_like(tau)
    # dt^-k as (1/m)^k 2^(-k e), dt = m 2^e: the power of two applied last, in one
    # rounding (1/dt/dt/dt rounded into the subnormal range and the factor 12 then
    # multiplied that rounding: 6 subnormal ulps off at dt = 1.5e107)
    with np.errstate(over="ignore"):
        fin = bool(np.isfinite(dt))
    m, e = np.frexp(dt if fin else b * 0.5 - a * 0.5)
    e = int(e) + (0 if fin else 1)
    if n == 0:
        h00 = (2 * tau - 3) * tau * tau + 1
        # h01 in its own Horner form: 1 - h00 cancels near tau = 0 (h01 ~ 3 tau^2 is then
        # far below 1, and 1 - h00 rounds it relative to 1)
        terms = [h00, (3 - 2 * tau) * tau * tau, ((tau - 2) * tau + 1) * tau,
                 (tau - 1) * tau * tau]
        powers = [0, 0, -1, -1]
    elif n == 1:
        d00 = 6 * (tau - 1) * tau
        terms = [d00, -d00, (3 * tau - 4) * tau + 1, (3 * tau - 2) * tau]
        powers = [1, 1, 0, 0]
    elif n == 2:
        d00 = 12 * tau - 6
        terms = [d00, -d00, 6 * tau - 4, 6 * tau - 2]
        powers = [2, 2, 1, 1]
    elif n == 3:
        terms = [12 * one, -12 * one, 6 * one, 6 * one]
        powers = [3, 3, 2, 2]
    else:
        terms, powers = [zero, zero, zero, zero], [0, 0, 0, 0]
    return terms, powers, float(m), e, float(dt)


def _as_points(value: ArrayLike, name: str, count: int | None = None) -> FloatArray:
    arr = as_float_array(value, name, finite=False)
    if arr.ndim != 2 or arr.shape[1] < 1:
        raise DimensionError(f"{name} must have shape (n, dim), got shape {arr.shape}")
    if count is not None and arr.shape[0] != count:
        raise DimensionError(f"{name} must have {count} rows, got shape {arr.shape}")
    check_finite(arr, name)
    return arr


class HermiteSegment:
    """A cubic Hermite segment from two points and two tangents on ``[t0, t1]``.

    Parameters
    ----------
    p0, p1 : (dim,) array_like
        End points ``X(t0)``, ``X(t1)``.
    d0, d1 : (dim,) array_like
        End tangents ``X'(t0)``, ``X'(t1)`` (derivatives with respect to t).
    t0, t1 : float
        The interval, ``t0 < t1``.

    Examples
    --------
    >>> seg = HermiteSegment([0.0], [1.0], [0.0], [0.0], t0=0.0, t1=2.0)
    >>> seg.derivatives(1.0, 2)
    array([[0.5 ],
           [0.75],
           [0.  ]])
    """

    __slots__ = ("_pts", "_t0", "_t1")
    _pts: FloatArray
    _t0: float
    _t1: float

    def __init__(self, p0: ArrayLike, p1: ArrayLike, d0: ArrayLike, d1: ArrayLike, *,
                 t0: float = 0.0, t1: float = 1.0) -> None:
        rows = []
        for name, value in (("p0", p0), ("p1", p1), ("d0", d0), ("d1", d1)):
            arr = as_float_array(value, name)
            if arr.ndim != 1 or arr.size < 1:
                raise DimensionError(f"{name} must be a (dim,) vector, got shape {arr.shape}")
            rows.append(arr)
        dims = {r.size for r in rows}
        if len(dims) != 1:
            raise DimensionError(
                f"p0, p1, d0, d1 must have the same dim, got {[r.size for r in rows]}"
            )
        a, b = as_real(t0, "t0", finite=False), as_real(t1, "t1", finite=False)
        if not (np.isfinite(a) and np.isfinite(b) and a < b):
            raise ParameterError(f"the interval needs finite t0 < t1, got t0 = {fmt(a)},"
                                 f" t1 = {fmt(b)}")
        object.__setattr__(self, "_pts", readonly(np.array(rows)))
        object.__setattr__(self, "_t0", a)
        object.__setattr__(self, "_t1", b)

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"HermiteSegment is immutable; cannot set {name!r}")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, HermiteSegment):
            return NotImplemented
        return (self.interval == other.interval and self._pts.shape == other._pts.shape
                and bool(np.array_equal(self._pts, other._pts)))

    def __hash__(self) -> int:
        # + 0.0 turns -0.0 into 0.0, which == treats as equal
        return hash((self._t0 + 0.0, self._t1 + 0.0, self._pts.shape,
                     (self._pts + 0.0).tobytes()))

    def __reduce__(self) -> tuple[object, ...]:
        p0, p1, d0, d1 = self._pts
        return (_rebuild_segment, (p0, p1, d0, d1, self._t0, self._t1))

    @property
    def points(self) -> FloatArray:
        """(2, dim): the end points."""
        return self._pts[:2]

    @property
    def tangents(self) -> FloatArray:
        """(2, dim): the end tangents (derivatives with respect to t)."""
        return self._pts[2:]

    @property
    def interval(self) -> tuple[float, float]:
        return self._t0, self._t1

    domain = interval

    @property
    def degree(self) -> int:
        return 3

    @property
    def dim(self) -> int:
        return int(self._pts.shape[1])

    def __repr__(self) -> str:
        return f"<HermiteSegment dim={self.dim} interval=[{self._t0:g}, {self._t1:g}]>"

    def _check(self, t: ArrayLike, extrapolate: bool) -> FloatArray:
        u = as_float_array(t, "t")
        if not extrapolate and u.size and (u.min() < self._t0 or u.max() > self._t1):
            bad = u.min() if u.min() < self._t0 else u.max()
            raise DomainError(
                f"t = {fmt(bad)} lies outside the interval [{fmt(self._t0)}, {fmt(self._t1)}];"
                " pass extrapolate=True to evaluate beyond it"
            )
        return u

    def __call__(self, t: ArrayLike, *, extrapolate: bool = False) -> FloatArray:
        return self.evaluate(t, extrapolate=extrapolate)

    def evaluate(self, t: ArrayLike, *, extrapolate: bool = False) -> FloatArray:
        """Points from the seed's blending terms, shape ``t.shape + (dim,)``."""
        u = self._check(t, extrapolate)
        return _segment_rows(u, self._t0, self._t1, 0, self._pts)

    def derivatives(self, t: ArrayLike, n: int = 1, *, side: Literal["right", "left"] = "right",
                    extrapolate: bool = False) -> FloatArray:
        """Derivatives of orders 0..n, shape ``t.shape + (n + 1, dim)`` (``side`` is moot)."""
        n = as_count(n, "n")
        u = self._check(t, extrapolate)
        rows = [_segment_rows(u, self._t0, self._t1, k, self._pts) for k in range(n + 1)]
        return np.stack(rows, axis=-2)

    def to_bezier(self) -> BezierCurve:
        """The exact cubic Bezier form on the same interval."""
        p0, p1, d0, d1 = self._pts
        h = (self._t1 - self._t0) / 3.0
        ctrl = np.array([p0, p0 + h * d0, p1 - h * d1, p1])
        return BezierCurve._fast(ctrl, None, self._t0, self._t1)

    def to_bspline(self) -> BSplineCurve:
        """The exact clamped single-span cubic :class:`~splinecad.BSplineCurve`."""
        return self.to_bezier().to_bspline()


def _rebuild_segment(p0: FloatArray, p1: FloatArray, d0: FloatArray, d1: FloatArray,
                     t0: float, t1: float) -> HermiteSegment:
    return HermiteSegment(p0, p1, d0, d1, t0=t0, t1=t1)


def _as_parameters(parameters: ArrayLike, count: int) -> FloatArray:
    t = as_float_array(parameters, "parameters")
    if t.ndim != 1 or t.size != count:
        raise ParameterError(
            f"parameters must have one value per point ({count}), got shape {t.shape}"
        )
    check_increasing(t, "parameters", ParameterError, strict=True)
    check_parameter_gaps(t)
    return t


def check_parameter_gaps(t: FloatArray, name: str = "parameters") -> None:
    """Public-internal: refuse parameters closer than MIN_GAP (they become knots)."""
    d = np.diff(t)
    bad = d < MIN_GAP
    if bad.any():
        i = int(np.argmax(bad))
        raise ParameterError(
            f"{name}[{i}] = {t[i]!r} and {name}[{i + 1}] = {t[i + 1]!r} are closer than the"
            f" smallest normal float {MIN_GAP!r}; they become knots, which must be further"
            " apart (scale the parameters up)"
        )


def bezier_control_points(points: FloatArray, tangents: FloatArray,
                          parameters: FloatArray) -> FloatArray:
    """Public-internal: (N, 4, dim) Bezier control points of each Hermite segment."""
    h = (np.diff(parameters) / 3.0)[:, None]
    out = np.empty((points.shape[0] - 1, 4, points.shape[1]))
    out[:, 0] = points[:-1]
    out[:, 1] = points[:-1] + h * tangents[:-1]
    out[:, 2] = points[1:] - h * tangents[1:]
    out[:, 3] = points[1:]
    return out


def double_knot_curve(points: FloatArray, tangents: FloatArray,
                      parameters: FloatArray, knots: FloatArray | None = None) -> BSplineCurve:
    """Public-internal: the C1 cubic with double interior knots (inputs already valid).

    ``knots`` (default ``parameters``) are the curve's parameters when the
    tangents are derivatives with respect to an exactly scaled copy, ``parameters``.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        bez = bezier_control_points(points, tangents, parameters)
    n_seg = bez.shape[0]
    ctrl = np.concatenate([bez[:1, 0], bez[:, 1:3].reshape(2 * n_seg, -1), bez[-1:, 3]])
    check_finite_result(ctrl)
    t = parameters if knots is None else knots
    flat = np.concatenate([np.full(4, t[0]), np.repeat(t[1:-1], 2), np.full(4, t[-1])])
    return BSplineCurve._fast(ctrl, flat, 3)


def check_finite_result(ctrl: FloatArray) -> None:
    """Public-internal: a NonFiniteError when a fitted curve's control points overflow."""
    bad = ~np.isfinite(ctrl)
    if bad.any():
        i, j = (int(x) for x in np.argwhere(bad)[0])
        raise NonFiniteError(
            f"the curve's control points leave the float range (control_points[{i}, {j}] ="
            f" {float(ctrl[i, j])!r}): the points, tangents or parameter steps are too large"
            " together; scale them down"
        )


def hermite_spline(points: ArrayLike, tangents: ArrayLike,
                   parameters: ArrayLike) -> BSplineCurve:
    """The piecewise cubic Hermite spline through ``points`` with ``tangents``.

    Parameters
    ----------
    points : (N + 1, dim) array_like
        At least two points.
    tangents : (N + 1, dim) array_like
        The derivative of the curve with respect to its parameter at each point.
    parameters : (N + 1,) array_like
        Strictly increasing parameter values, ``curve(parameters[i]) == points[i]``.

    Returns
    -------
    BSplineCurve
        An exact clamped cubic with every interior parameter a double knot
        (C1; the Bezier points of each segment are its control points).

    Raises
    ------
    InterpolationError, ParameterError, TangentError, DimensionError, NonFiniteError

    Examples
    --------
    >>> c = hermite_spline([[0, 0], [1, 1], [2, 0]], [[1, 1], [1, 0], [1, -1]], [0, 1, 2])
    >>> c.knots
    array([0., 0., 0., 0., 1., 1., 2., 2., 2., 2.])
    >>> c.derivatives(1.0, 1, side="left")[1], c.derivatives(1.0, 1)[1]
    (array([1., 0.]), array([1., 0.]))
    """
    pts = _as_points(points, "points")
    if pts.shape[0] < 2:
        raise InterpolationError(f"points must hold at least 2 points, got {pts.shape[0]}")
    tan = as_float_array(tangents, "tangents")
    if tan.shape != pts.shape:
        raise TangentError(
            f"tangents must have the shape of points {pts.shape}, got shape {tan.shape}"
        )
    t = _as_parameters(parameters, pts.shape[0])
    return double_knot_curve(pts, tan, t)
