"""Bezier curves: de Casteljau evaluation, subdivision, degree elevation and joins.

A :class:`BezierCurve` of degree p has p + 1 control points and lives on a
parameter interval ``[a, b]`` (``(0, 1)`` unless given), so that a piece cut
out of a longer curve keeps its parameters: ``left(u) == curve(u)``.  With
weights it is a rational Bezier curve, evaluated in homogeneous coordinates.

Joins (the seed's "join up Bezier curves"): :func:`join` moves the first
control points of a second curve so that it continues a first one with G0
(shared end point), G1 (collinear end legs, any length ratio) or C1 (equal
derivative vectors); :func:`classify_join` measures an existing join.

Examples
--------
>>> from splinecad import BezierCurve
>>> b = BezierCurve([[0, 0], [1, 2], [3, 2], [4, 0]])
>>> b(0.5)
array([2. , 1.5])
>>> left, right = b.subdivide(0.5)
>>> left.interval, right.interval
((0.0, 0.5), (0.5, 1.0))
>>> bool(np.allclose(right(0.75), b(0.75)))
True
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_count, as_float_array, as_real, check_finite, fmt, readonly
from ._scale import exponent
from ._scale import norm as _norm
from .bspline import BSplineCurve
from .errors import (
    DegreeError,
    DimensionError,
    DomainError,
    InputTypeError,
    NonFiniteError,
    SplineError,
    TangentError,
    WeightsError,
)

if TYPE_CHECKING:
    from .continuity import Continuity

__all__ = ["BezierCurve", "join", "classify_join"]

FloatArray = NDArray[np.float64]
JoinKind = Literal["G0", "G1", "C1"]


def _de_casteljau(ctrl: FloatArray, s: FloatArray) -> FloatArray:
    """Points of the Bezier polygon ``ctrl`` (q + 1, d) at local parameters ``s`` (m,)."""
    q = ctrl.shape[0] - 1
    if q == 0:
        return np.broadcast_to(ctrl[0], (s.size, ctrl.shape[1])).copy()
    s2 = s[:, None, None]
    pts = (1.0 - s2) * ctrl[None, :-1, :] + s2 * ctrl[None, 1:, :]
    for _ in range(q - 1):
        pts = (1.0 - s2) * pts[:, :-1, :] + s2 * pts[:, 1:, :]
    return pts[:, 0, :]


def _split_polygon(ctrl: FloatArray, s: float) -> tuple[FloatArray, FloatArray]:
    """de Casteljau's triangle at ``s``: the left and right control polygons."""
    q = ctrl.shape[0] - 1
    left = [ctrl[0]]
    right = [ctrl[-1]]
    pts = ctrl
    for _ in range(q):
        pts = (1.0 - s) * pts[:-1] + s * pts[1:]
        left.append(pts[0])
        right.append(pts[-1])
    return np.array(left), np.array(right[::-1])


class BezierCurve:
    """An immutable (rational) Bezier curve of degree ``len(control_points) - 1``.

    Parameters
    ----------
    control_points : (p + 1, dim) array_like
        At least two control points (degree >= 1).
    weights : (p + 1,) array_like, optional
        Positive weights: a rational Bezier curve.
    interval : (float, float)
        The parameter interval ``[a, b]``, ``a < b``; default ``(0, 1)``.

    Notes
    -----
    Evaluation is de Casteljau's algorithm on the homogeneous control points;
    derivatives are de Casteljau on the hodographs (forward differences scaled
    by ``p / (b - a)``), and for rational curves the quotient rule (The NURBS
    Book, A4.2).  Rational curves inside their interval are evaluated by the
    B-spline kernels instead (their single-span :meth:`to_bspline`), which
    scale coordinates, weights and parameter exactly: no overflow or underflow
    for weights and coordinates anywhere in the float range (``P w`` of
    7e239 x 9e77 gave -inf).  Homogeneous points that would leave the normal
    range are kept exactly scaled by powers of two for subdivision and
    elevation.  Shapes follow :class:`~splinecad.BSplineCurve`: ``curve(t)``
    is ``t.shape + (dim,)``, ``derivatives(t, n)`` is ``t.shape + (n + 1, dim)``.

    Examples
    --------
    >>> q = BezierCurve([[1, 0], [1, 1], [0, 1]], weights=[1, 2 ** -0.5, 1])
    >>> bool(np.isclose(np.linalg.norm(q(0.3)), 1.0))
    True
    >>> q.derivatives(0.0, 1)
    array([[1.        , 0.        ],
           [0.        , 1.41421356]])
    """

    __slots__ = ("_ctrl", "_weights", "_a", "_b", "_hom", "_hexp", "_bs")
    _ctrl: FloatArray
    _weights: FloatArray | None
    _a: float
    _b: float
    _hom: FloatArray
    _hexp: int  # the homogeneous coordinates are the control points times 2^-_hexp
    _bs: BSplineCurve | None  # the curve as a B-spline, made on first rational evaluation

    def __init__(self, control_points: ArrayLike, *, weights: ArrayLike | None = None,
                 interval: tuple[float, float] = (0.0, 1.0)) -> None:
        ctrl = as_float_array(control_points, "control_points", finite=False)
        if ctrl.ndim != 2 or ctrl.shape[1] < 1:
            raise DimensionError(
                "control_points must have shape (degree + 1, dim), e.g. [[x0, y0], [x1, y1]];"
                f" got shape {ctrl.shape}"
            )
        if ctrl.shape[0] < 2:
            raise DegreeError(
                f"a Bezier curve needs at least 2 control points (degree >= 1), got {ctrl.shape[0]}"
            )
        check_finite(ctrl, "control_points")
        w = None
        if weights is not None:
            w = as_float_array(weights, "weights", finite=False)
            if w.shape != (ctrl.shape[0],):
                raise WeightsError(
                    f"weights must have shape ({ctrl.shape[0]},), one per control point;"
                    f" got shape {w.shape}"
                )
            check_finite(w, "weights")
            if (w <= 0).any():
                i = int(np.argmax(w <= 0))
                raise WeightsError(f"weights must be positive; weights[{i}] = {fmt(w[i])}")
        iv = as_float_array(interval, "interval", ndim=1)
        if iv.size != 2 or not iv[0] < iv[1]:
            raise DomainError(f"interval must be (a, b) with a < b, got {iv.tolist()}")
        self._init(ctrl, w, float(iv[0]), float(iv[1]))

    def _init(self, ctrl: FloatArray, w: FloatArray | None, a: float, b: float) -> None:
        set_ = object.__setattr__
        set_(self, "_ctrl", readonly(ctrl))
        set_(self, "_weights", None if w is None else readonly(w))
        set_(self, "_a", a)
        set_(self, "_b", b)
        hexp = 0
        if w is None:
            hom = ctrl
        else:
            with np.errstate(over="ignore", under="ignore"):
                hom = np.hstack([ctrl * w[:, None], w[:, None]])
            if not np.isfinite(hom).all() or (
                    (np.abs(hom[:, :-1]) < np.finfo(float).tiny) & (ctrl != 0)).any():
                # P w overflows (7e239 x 9e77) or leaves the normal range: both
                # scaled by exact powers of two (the weights' common factor is free,
                # the coordinates' is undone by _from_homogeneous and evaluate)
                hexp = exponent(ctrl)
                ws = np.ldexp(w, -exponent(w))
                hom = np.hstack([np.ldexp(ctrl, -hexp) * ws[:, None], ws[:, None]])
        set_(self, "_hom", readonly(np.ascontiguousarray(hom)))
        set_(self, "_hexp", hexp)
        set_(self, "_bs", None)

    @classmethod
    def _fast(cls, ctrl: FloatArray, w: FloatArray | None, a: float, b: float) -> BezierCurve:
        obj = cls.__new__(cls)
        obj._init(np.array(ctrl, dtype=np.float64),
                  None if w is None else np.array(w, dtype=np.float64), a, b)
        return obj

    @classmethod
    def _from_homogeneous(cls, hom: FloatArray, rational: bool, a: float,
                          b: float, hexp: int = 0) -> BezierCurve:
        if not rational:
            return cls._fast(hom, None, a, b)
        w = hom[:, -1]
        pts = hom[:, :-1] / w[:, None]
        if hexp:
            with np.errstate(over="ignore"):
                pts = np.ldexp(pts, hexp)
        if not np.isfinite(pts).all():
            raise NonFiniteError("the result's control points leave the float range")
        return cls._fast(pts, w, a, b)

    def _bspline(self) -> BSplineCurve:
        """The same curve as a B-spline (cached): rational evaluation by the kernels,
        which scale coordinates, weights and parameters exactly (splinecad._kernels)."""
        bs = self._bs
        if bs is None:
            bs = self.to_bspline()
            object.__setattr__(self, "_bs", bs)
        return bs

    def _inside(self, t: ArrayLike) -> bool:
        u = np.asarray(t)
        if u.dtype.kind not in "iuf" or u.size == 0:
            return False
        with np.errstate(invalid="ignore"):
            return bool(np.all((u >= self._a) & (u <= self._b)))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"BezierCurve is immutable; cannot set {name!r}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (self._ctrl, self._weights, (self._a, self._b)))

    # -- attributes -------------------------------------------------------------------
    @property
    def control_points(self) -> FloatArray:
        """(degree + 1, dim) read-only control points."""
        return self._ctrl

    @property
    def weights(self) -> FloatArray | None:
        return self._weights

    @property
    def degree(self) -> int:
        return int(self._ctrl.shape[0] - 1)

    @property
    def dim(self) -> int:
        return int(self._ctrl.shape[1])

    @property
    def interval(self) -> tuple[float, float]:
        """The parameter interval ``(a, b)``."""
        return self._a, self._b

    @property
    def domain(self) -> tuple[float, float]:
        """Same as :attr:`interval` (the name :class:`~splinecad.BSplineCurve` uses)."""
        return self._a, self._b

    @property
    def is_rational(self) -> bool:
        return self._weights is not None

    @property
    def size(self) -> float:
        """Diagonal of the control polygon's bounding box (scale for tolerances).

        Computed without overflow or underflow at any magnitude; a diagonal beyond
        the float range saturates at the largest float.
        """
        from ._scale import box_diagonal

        return box_diagonal(self._ctrl)

    def __repr__(self) -> str:
        rat = "rational " if self.is_rational else ""
        return (f"<{rat}BezierCurve degree={self.degree} dim={self.dim}"
                f" interval=[{self._a:g}, {self._b:g}]>")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, BezierCurve):
            return NotImplemented
        same_w = (self._weights is None and other._weights is None) or (
            self._weights is not None and other._weights is not None
            and np.array_equal(self._weights, other._weights))
        return (self.interval == other.interval and np.array_equal(self._ctrl, other._ctrl)
                and same_w)

    def __hash__(self) -> int:
        # + 0.0 turns -0.0 into 0.0: equal curves (==) hash equally
        w = b"" if self._weights is None else (self._weights + 0.0).tobytes()
        return hash((self._a + 0.0, self._b + 0.0, self._ctrl.shape,
                     (self._ctrl + 0.0).tobytes(), w))

    # -- evaluation -------------------------------------------------------------------
    def _local(self, t: ArrayLike, extrapolate: bool) -> tuple[FloatArray, tuple[int, ...]]:
        u = as_float_array(t, "t", finite=False)
        check_finite(u, "t")
        shape = u.shape
        flat = u.reshape(-1)
        if not extrapolate and flat.size and (flat.min() < self._a or flat.max() > self._b):
            bad = flat.min() if flat.min() < self._a else flat.max()
            raise DomainError(
                f"t = {fmt(bad)} lies outside the interval [{fmt(self._a)}, {fmt(self._b)}];"
                " pass extrapolate=True to evaluate beyond it"
            )
        return (flat - self._a) / (self._b - self._a), shape

    def __call__(self, t: ArrayLike, *, extrapolate: bool = False) -> FloatArray:
        return self.evaluate(t, extrapolate=extrapolate)

    def evaluate(self, t: ArrayLike, *, extrapolate: bool = False) -> FloatArray:
        """Points by de Casteljau's algorithm, shape ``t.shape + (dim,)``.

        Examples
        --------
        >>> BezierCurve([[0.0], [1.0], [4.0]], interval=(0, 2))([0.0, 1.0, 2.0])
        array([[0. ],
               [1.5],
               [4. ]])
        """
        if self._weights is not None and self._inside(t):
            return self._bspline()(t)
        s, shape = self._local(t, extrapolate)
        h = _de_casteljau(self._hom, s)
        if self._weights is not None:
            h = h[:, :-1] / h[:, -1:]
            if self._hexp:
                h = np.ldexp(h, self._hexp)
        return h.reshape(shape + (self.dim,))

    def _hom_derivatives(self, s: FloatArray, n: int) -> FloatArray:
        """Homogeneous derivatives of orders 0..n at local parameters: (m, n + 1, d)."""
        q = self.degree
        inv_h = 1.0 / (self._b - self._a)
        out = np.zeros((s.size, n + 1, self._hom.shape[1]))
        diff = np.array(self._hom)
        factor = 1.0
        for k in range(min(n, q) + 1):
            if k:
                factor *= (q - k + 1) * inv_h
                diff = diff[1:] - diff[:-1]
            out[:, k, :] = factor * _de_casteljau(diff, s)
        return out

    def derivatives(self, t: ArrayLike, n: int = 1, *, side: Literal["right", "left"] = "right",
                    extrapolate: bool = False) -> FloatArray:
        """Derivatives of orders 0..n, shape ``t.shape + (n + 1, dim)``.

        ``side`` is accepted for symmetry with :class:`~splinecad.BSplineCurve`;
        a Bezier curve is a single polynomial (or rational) piece, so both
        limits agree.

        Examples
        --------
        >>> BezierCurve([[0.0], [1.0], [4.0]]).derivatives(0.5, 2)
        array([[1.5],
               [4. ],
               [4. ]])
        """
        n = as_count(n, "n")
        if side not in ("right", "left"):
            raise SplineError(f"side must be 'right' or 'left', got {side!r}")
        if self._weights is not None and self._inside(t):
            return self._bspline().derivatives(t, n)
        s, shape = self._local(t, extrapolate)
        hd = self._hom_derivatives(s, n)
        if self._weights is None:
            return hd.reshape(shape + (n + 1, self.dim))
        a = hd[:, :, :-1]
        w = hd[:, :, -1]
        out = np.empty_like(a)
        for k in range(n + 1):  # The NURBS Book, A4.2
            v = a[:, k, :].copy()
            for i in range(1, k + 1):
                v -= math.comb(k, i) * w[:, i, None] * out[:, k - i, :]
            out[:, k, :] = v / w[:, 0, None]
        if self._hexp:
            out = np.ldexp(out, self._hexp)
        return out.reshape(shape + (n + 1, self.dim))

    # -- operations -------------------------------------------------------------------
    def subdivide(self, t: float) -> tuple[BezierCurve, BezierCurve]:
        """Split at ``a < t < b`` by de Casteljau: pieces on ``[a, t]`` and ``[t, b]``.

        Each piece keeps its parameters (``left(u) == curve(u)``); see
        :meth:`reparametrized` to put a piece on another interval.

        Examples
        --------
        >>> left, right = BezierCurve([[0.0, 0.0], [2.0, 2.0], [4.0, 0.0]]).subdivide(0.5)
        >>> left.control_points
        array([[0., 0.],
               [1., 1.],
               [2., 1.]])
        """
        x = as_real(t, "t")
        if not self._a < x < self._b:
            raise DomainError(
                f"subdivide needs a < t < b; t = {fmt(x)}, interval [{fmt(self._a)},"
                f" {fmt(self._b)}]"
            )
        s = (x - self._a) / (self._b - self._a)
        left, right = _split_polygon(self._hom, s)
        rat = self.is_rational
        return (BezierCurve._from_homogeneous(left, rat, self._a, x, self._hexp),
                BezierCurve._from_homogeneous(right, rat, x, self._b, self._hexp))

    def reparametrized(self, interval: tuple[float, float]) -> BezierCurve:
        """The same control points on another interval (same shape, new speed).

        Examples
        --------
        >>> BezierCurve([[0.0], [1.0]]).reparametrized((0, 2))(1.0)
        array([0.5])
        """
        iv = as_float_array(interval, "interval", ndim=1)
        if iv.size != 2 or not iv[0] < iv[1]:
            raise DomainError(f"interval must be (a, b) with a < b, got {iv.tolist()}")
        return BezierCurve._fast(self._ctrl, self._weights, float(iv[0]), float(iv[1]))

    def elevate_degree(self) -> BezierCurve:
        """The same curve with degree + 1: ``Q_i = i/(p+1) P_(i-1) + (1 - i/(p+1)) P_i``.

        Examples
        --------
        >>> BezierCurve([[0.0], [3.0]]).elevate_degree().control_points
        array([[0. ],
               [1.5],
               [3. ]])
        """
        hom = self._hom
        p = self.degree
        alpha = np.arange(p + 2)[:, None] / (p + 1)
        new = np.zeros((p + 2, hom.shape[1]))
        new[1:] += alpha[1:] * hom
        new[:-1] += (1.0 - alpha[:-1]) * hom
        return BezierCurve._from_homogeneous(new, self.is_rational, self._a, self._b,
                                             self._hexp)

    def reversed(self) -> BezierCurve:
        """The same curve traversed backwards on the same interval."""
        w = None if self._weights is None else self._weights[::-1]
        return BezierCurve._fast(self._ctrl[::-1], w, self._a, self._b)

    def to_bspline(self) -> BSplineCurve:
        """The exact clamped single-span :class:`~splinecad.BSplineCurve` on the same interval.

        Examples
        --------
        >>> BezierCurve([[0.0], [1.0], [4.0]]).to_bspline().knots
        array([0., 0., 0., 1., 1., 1.])
        """
        p = self.degree
        knots = np.concatenate([np.full(p + 1, self._a), np.full(p + 1, self._b)])
        return BSplineCurve._fast(self._ctrl, knots, p, self._weights)

    @classmethod
    def from_bspline(cls, curve: BSplineCurve) -> BezierCurve:
        """The Bezier form of a single-span B-spline curve (e.g. a ``bezier_segments`` piece)."""
        if not isinstance(curve, BSplineCurve):
            raise InputTypeError(
                f"curve: from_bspline needs a BSplineCurve, got {type(curve).__name__}"
            )
        pieces = curve.bezier_segments()
        if len(pieces) != 1:
            raise DomainError(
                f"from_bspline needs a curve with one non-empty knot span, got {len(pieces)}"
            )
        piece = pieces[0]
        a, b = piece.domain
        return cls._fast(piece.control_points, piece.weights, a, b)


def _rebuild(ctrl: FloatArray, weights: FloatArray | None,
             interval: tuple[float, float]) -> BezierCurve:
    return BezierCurve(ctrl, weights=weights, interval=interval)


def _end_derivative_leg(curve: BezierCurve, at_end: bool) -> tuple[FloatArray, float]:
    """End leg vector and the factor with ``C'(end) = factor * leg``."""
    c = curve.control_points
    w = curve.weights
    h = curve.interval[1] - curve.interval[0]
    p = curve.degree
    if at_end:
        with np.errstate(over="ignore", invalid="ignore"):
            leg = c[-1] - c[-2]
        ratio = 1.0 if w is None else float(w[-2] / w[-1])
    else:
        with np.errstate(over="ignore", invalid="ignore"):
            leg = c[1] - c[0]
        ratio = 1.0 if w is None else float(w[1] / w[0])
    return leg, p * ratio / h


def join(first: BezierCurve, second: BezierCurve, continuity: JoinKind = "G1", *,
         ratio: float | None = None) -> BezierCurve:
    """``second`` with its first control point(s) moved to continue ``first``.

    Parameters
    ----------
    first, second : BezierCurve
        ``second`` is to start where ``first`` ends.
    continuity : {"G0", "G1", "C1"}
        ``"G0"``: second's first control point becomes first's last one.
        ``"G1"``: in addition second's first leg is made collinear with first's
        last leg and points the same way, with length ``ratio`` times first's
        last leg (default: keep second's leg length).  ``"C1"``: the derivative
        vectors at the join are equal (this fixes the leg length from the
        degrees, intervals and weights).
    ratio : float, optional
        Only for ``"G1"``: the positive length ratio of the legs.

    Examples
    --------
    >>> a = BezierCurve([[0, 0], [1, 1], [2, 1], [3, 0]])
    >>> b = BezierCurve([[5, 5], [4, 0], [5, -1], [6, 0]])
    >>> join(a, b, "C1").control_points[:2]
    array([[ 3.,  0.],
           [ 4., -1.]])
    >>> classify_join(a, join(a, b, "C1")).parametric
    1
    """
    if not isinstance(first, BezierCurve) or not isinstance(second, BezierCurve):
        raise SplineError(
            f"join needs two BezierCurve objects, got {type(first).__name__} and"
            f" {type(second).__name__}"
        )
    if continuity not in ("G0", "G1", "C1"):
        raise SplineError(f"continuity must be 'G0', 'G1' or 'C1', got {continuity!r}")
    if ratio is not None and continuity != "G1":
        raise SplineError(f"ratio applies to a G1 join only, got continuity={continuity!r}")
    if first.dim != second.dim:
        raise DimensionError(f"the curves have dims {first.dim} and {second.dim}")
    ctrl = np.array(second.control_points)
    end = first.control_points[-1]
    ctrl[0] = end
    if continuity != "G0":
        # legs and their lengths without overflow or underflow: exact halves where the
        # difference overflows, hypot for the lengths
        leg, f_first = _end_derivative_leg(first, at_end=True)
        half = not np.isfinite(leg).all()
        if half:
            c = first.control_points
            leg = c[-1] * 0.5 - c[-2] * 0.5
        norm = float(_norm(leg)) * (2.0 if half else 1.0)
        if norm == 0.0:
            raise TangentError(
                "first's last leg has zero length (its last two control points coincide);"
                " its end tangent is not given by the leg, so a G1/C1 join is undefined"
            )
        unit = leg / float(_norm(leg))
        with np.errstate(over="ignore", invalid="ignore"):
            if continuity == "G1":
                if ratio is None:
                    q = second.control_points
                    old = float(_norm(q[1] * 0.5 - q[0] * 0.5)) * 2.0
                    length = old if old > 0 else norm
                else:
                    r = as_real(ratio, "ratio", finite=False)
                    if not (math.isfinite(r) and r > 0):
                        raise SplineError(f"ratio must be a positive finite number, got {ratio!r}")
                    length = r * norm
                ctrl[1] = end + unit * length
            else:
                _, f_second = _end_derivative_leg(second, at_end=False)
                ctrl[1] = end + leg * (f_first / f_second) * (2.0 if half else 1.0)
        if not np.isfinite(ctrl[1]).all():
            raise NonFiniteError(
                f"the joined curve's control_points[1] = {ctrl[1].tolist()} leaves the float"
                " range; scale the curves down or pass a smaller ratio"
            )
        if np.array_equal(ctrl[1], end):
            # the leg is below the resolution of the join point's coordinates: the new
            # control point rounds onto the join point and the join would not be G1
            moved = length if continuity == "G1" else norm * abs(f_first / f_second)
            raise TangentError(
                f"a {continuity} join needs second's first leg of length {fmt(moved)}, which"
                f" vanishes next to the join point's coordinates (up to"
                f" {fmt(float(np.abs(end).max()))}): control_points[1] would round onto"
                " control_points[0]; pass a larger ratio (G1) or scale the curves alike"
            )
    return BezierCurve._fast(ctrl, second.weights, *second.interval)


def classify_join(first: BezierCurve, second: BezierCurve, *,
                  tol: float | None = None) -> Continuity:
    """Measured continuity of ``first``'s end against ``second``'s start.

    The same object as :func:`splinecad.continuity.join_continuity`.

    Examples
    --------
    >>> a = BezierCurve([[0, 0], [1, 1], [2, 0]])
    >>> b = BezierCurve([[2, 0], [4, -2], [5, 0]])
    >>> c = classify_join(a, b)
    >>> c.parametric, c.geometric
    (0, 1)
    """
    from .continuity import join_continuity

    if tol is None:
        return join_continuity(first, second)
    return join_continuity(first, second, tol=tol)
