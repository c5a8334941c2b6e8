"""BSplineCurve: an immutable B-spline or NURBS curve of any degree and dimension.

The curve is ``C(u) = sum_i N_{i,p}(u) P_i`` (the seed's B-spline curve, with
the degree p = order - 1), or with weights
``C(u) = sum_i N_{i,p}(u) w_i P_i / sum_i N_{i,p}(u) w_i``.

Shape rule: ``curve(t)`` returns ``t.shape + (dim,)``;
``curve.derivatives(t, n)`` returns ``t.shape + (n + 1, dim)``.

Examples
--------
>>> import numpy as np
>>> from splinecad import BSplineCurve, knots
>>> c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], knots.clamped_uniform(4, 3), 3)
>>> c(0.5)
array([2. , 1.5])
>>> c([0.0, 1.0]).shape
(2, 2)
>>> c.derivatives(0.0, 1)
array([[0., 0.],
       [3., 6.]])
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import knots as _knots
from ._curve_edit import CurveEditing
from ._curve_geometry import CurveGeometry
from ._curve_ops import CurveOperations
from ._inputs import as_count, as_degree, as_float_array, check_finite, fmt, readonly
from .errors import (
    DimensionError,
    DomainError,
    KnotVectorError,
    SplineError,
    WeightsError,
)

__all__ = ["BSplineCurve"]

FloatArray = NDArray[np.float64]
Side = Literal["right", "left"]

def _as_control_points(control_points: ArrayLike) -> FloatArray:
    ctrl = as_float_array(control_points, "control_points", finite=False)
    if ctrl.ndim != 2:
        raise DimensionError(
            "control_points must have shape (n, dim), e.g. [[x0, y0], [x1, y1], ...];"
            f" got shape {ctrl.shape}"
        )
    if ctrl.shape[1] < 1:
        raise DimensionError(f"control_points must have dim >= 1, got shape {ctrl.shape}")
    check_finite(ctrl, "control_points")
    return ctrl


def _as_weights(weights: ArrayLike, n: int) -> FloatArray:
    w = as_float_array(weights, "weights", finite=False)
    if w.ndim != 1 or w.size != n:
        raise WeightsError(
            f"weights must have shape ({n},), one per control point; got shape {w.shape}"
        )
    check_finite(w, "weights")
    if (w <= 0).any():
        i = int(np.argmax(w <= 0))
        raise WeightsError(f"weights must be positive; weights[{i}] = {fmt(w[i])}")
    return w


class BSplineCurve(CurveOperations, CurveEditing, CurveGeometry):
    """An immutable B-spline (or NURBS) curve.

    Parameters
    ----------
    control_points : (n, dim) array_like
        The control polygon; any dimension >= 1.
    knots : (n + degree + 1,) array_like
        The flat, non-decreasing knot vector; a knot may repeat up to
        ``degree + 1`` times.  The domain is ``(knots[degree], knots[n])``.
    degree : int
        Polynomial degree p >= 1 (the seed's order d is ``degree + 1``).
    weights : (n,) array_like, optional
        Positive weights; makes the curve a NURBS curve.

    Raises
    ------
    splinecad.errors.SplineError
        A specific subclass for each kind of bad input (see :mod:`splinecad.errors`).

    Notes
    -----
    Arrays are copied in and exposed read-only; operations return new curves.
    Evaluation at an interior knot gives the right-hand limit (``side="left"``
    gives the left one); at the end of the domain the left limit is used.

    Examples
    --------
    >>> c = BSplineCurve([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], [0, 0, 0, 1, 1, 1], 2,
    ...                  weights=[1.0, 2.0, 1.0])
    >>> c.is_rational, c.order, c.domain
    (True, 3, (0.0, 1.0))
    """

    __slots__ = ("_ctrl", "_knots", "_degree", "_weights", "_hom", "_periodic",
                 "_period_knots", "_n_cyclic", "_cache", "__weakref__")
    _ctrl: FloatArray
    _knots: FloatArray
    _degree: int
    _weights: FloatArray | None
    _hom: FloatArray
    _periodic: bool
    _period_knots: FloatArray | None
    _n_cyclic: int
    _cache: dict[str, Any]

    # -- construction -------------------------------------------------------------------
    def __init__(self, control_points: ArrayLike, knots: ArrayLike, degree: int, *,
                 weights: ArrayLike | None = None) -> None:
        p = as_degree(degree)
        ctrl = _as_control_points(control_points)
        n = ctrl.shape[0]
        if n < p + 1:
            raise DimensionError(
                f"control_points: a curve of degree {p} needs at least degree + 1 = {p + 1}"
                f" control points, got {n}"
            )
        k = as_float_array(knots, "knots", finite=False)
        if k.ndim != 1:
            raise KnotVectorError(f"knots must be a flat 1-D vector, got shape {k.shape}")
        check_finite(k, "knots")
        _knots.validate(k, p, n)
        w = None if weights is None else _as_weights(weights, n)
        self._init(ctrl, k, p, w)

    def _init(self, ctrl: FloatArray, knots: FloatArray, degree: int,
              weights: FloatArray | None, period_knots: FloatArray | None = None,
              n_cyclic: int = 0) -> None:
        set_ = object.__setattr__
        set_(self, "_ctrl", readonly(ctrl))
        set_(self, "_knots", readonly(knots))
        set_(self, "_degree", degree)
        set_(self, "_weights", None if weights is None else readonly(weights))
        # homogeneous form (P w, w) for the operations; evaluation works from
        # the Cartesian points and weights, about a local origin per span
        if weights is None:
            hom = ctrl
        else:
            with np.errstate(over="ignore", invalid="ignore"):
                hom = np.hstack([ctrl * weights[:, None], weights[:, None]])
        set_(self, "_hom", np.ascontiguousarray(hom))
        set_(self, "_periodic", period_knots is not None)
        set_(self, "_period_knots", None if period_knots is None else readonly(period_knots))
        set_(self, "_n_cyclic", n_cyclic)
        set_(self, "_cache", {})

    @classmethod
    def _fast(cls, ctrl: FloatArray, knots: FloatArray, degree: int,
              weights: FloatArray | None = None) -> BSplineCurve:
        """Construct from already-valid arrays (private fast path)."""
        obj = cls.__new__(cls)
        obj._init(np.array(ctrl, dtype=np.float64), np.array(knots, dtype=np.float64),
                  degree, None if weights is None else np.array(weights, dtype=np.float64))
        return obj

    def _from_hom(self, hom: FloatArray, knots: FloatArray, degree: int) -> BSplineCurve:
        """A curve from control points in this curve's homogeneous form."""
        if self._weights is None:
            return BSplineCurve._fast(hom, knots, degree)
        w = hom[:, -1]
        return BSplineCurve._fast(hom[:, :-1] / w[:, None], knots, degree, w)

    def _closed_from_hom(self, hom: FloatArray, tau: FloatArray, degree: int) -> BSplineCurve:
        """A closed curve from cyclic control points in this curve's homogeneous form."""
        if self._weights is None:
            return BSplineCurve._closed_fast(hom, tau, degree, None)
        w = hom[:, -1]
        return BSplineCurve._closed_fast(hom[:, :-1] / w[:, None], tau, degree, w)

    @classmethod
    def closed(cls, control_points: ArrayLike, degree: int, *, knots: ArrayLike | None = None,
               weights: ArrayLike | None = None) -> BSplineCurve:
        """The seed's closed B-spline: control points and knots extended periodically.

        Parameters
        ----------
        control_points : (n, dim) array_like
            The n distinct control points; ``P[n] = P[0]`` is implied, do not
            repeat the first point.
        degree : int
        knots : (n + m,) array_like, optional
            One period of knots, from the seam to the seam:
            ``knots[-1] - knots[0]`` is the period and ``m`` is the seam's
            multiplicity (the first and last knot values repeat ``m`` times,
            ``m <= degree``).  Default: uniform ``0, 1, ..., n``.
        weights : (n,) array_like, optional

        Notes
        -----
        The curve's ``control_points`` and ``knots`` attributes hold the
        extended (unwrapped) arrays, ``n + degree`` points and
        ``n + 2 degree + 1`` knots, so that ``domain`` is one period;
        ``periodic_control_points`` and ``periodic_knots`` hold what was given.
        Parameters wrap by the period; at the seam ``u = b`` is ``u = a``
        (with ``side="left"`` the other way round).  With a simple seam knot
        (``m = 1``) the pairing of control points and knots is OpenCASCADE's
        (``Geom_BSplineCurve`` with ``Periodic=True``); with ``m > 1``
        OpenCASCADE's first pole is ``control_points[m - 1]``, and
        :mod:`splinecad.occ` rotates the poles accordingly.

        Examples
        --------
        >>> sq = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1]], 2)
        >>> sq.is_periodic, sq.domain, sq.period
        (True, (0.0, 4.0), 4.0)
        >>> bool(np.allclose(sq(0.5), sq(4.5)))
        True
        """
        p = as_degree(degree)
        ctrl = _as_control_points(control_points)
        n = ctrl.shape[0]
        if n < p + 1:
            raise DimensionError(
                f"a closed curve of degree {p} needs at least degree + 1 = {p + 1} distinct"
                f" control points, got {n}"
            )
        if knots is None:
            tau = np.arange(n + 1, dtype=np.float64)
        else:
            tau = as_float_array(knots, "knots", finite=False)
            if tau.ndim != 1:
                raise KnotVectorError(f"knots must be a flat 1-D vector, got shape {tau.shape}")
            check_finite(tau, "knots")
            _knots.validate_periodic(tau, p, n)
        w = None if weights is None else _as_weights(weights, n)
        return cls._closed_fast(ctrl, tau, p, w)

    @classmethod
    def _closed_fast(cls, ctrl: FloatArray, tau: FloatArray, p: int,
                     w: FloatArray | None) -> BSplineCurve:
        n = ctrl.shape[0]
        ext = _knots.periodic_extension(tau, p, n)
        idx = np.arange(n + p) % n
        obj = cls.__new__(cls)
        obj._init(np.array(ctrl[idx]), ext, p, None if w is None else np.array(w[idx]),
                  period_knots=np.array(tau), n_cyclic=n)
        return obj

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"BSplineCurve is immutable; cannot set {name!r}")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"BSplineCurve is immutable; cannot delete {name!r}")

    def __reduce__(self) -> tuple[Any, ...]:
        if self._periodic:
            return (_rebuild_closed, (self.periodic_control_points, self._degree,
                                      self._period_knots, self.periodic_weights))
        return (_rebuild, (self._ctrl, self._knots, self._degree, self._weights))

    # -- attributes ---------------------------------------------------------------------
    @property
    def control_points(self) -> FloatArray:
        """(n, dim) read-only control points (extended ones for a closed curve)."""
        return self._ctrl

    @property
    def knots(self) -> FloatArray:
        """The flat, read-only knot vector of length ``n + degree + 1``."""
        return self._knots

    @property
    def degree(self) -> int:
        """Polynomial degree p."""
        return self._degree

    @property
    def order(self) -> int:
        """The seed's order d = degree + 1."""
        return self._degree + 1

    @property
    def weights(self) -> FloatArray | None:
        """(n,) read-only weights, or None for a non-rational curve."""
        return self._weights

    @property
    def dim(self) -> int:
        """Dimension of the control points."""
        return int(self._ctrl.shape[1])

    @property
    def n_control(self) -> int:
        """Number of control points n (of the extended array for a closed curve)."""
        return int(self._ctrl.shape[0])

    @property
    def domain(self) -> tuple[float, float]:
        """``(knots[degree], knots[n])``."""
        return float(self._knots[self._degree]), float(self._knots[self.n_control])

    @property
    def is_rational(self) -> bool:
        return self._weights is not None

    @property
    def is_periodic(self) -> bool:
        return self._periodic

    @property
    def period(self) -> float | None:
        """The period of a closed curve, None otherwise."""
        if not self._periodic:
            return None
        a, b = self.domain
        return b - a

    @property
    def periodic_control_points(self) -> FloatArray:
        """The distinct control points of a closed curve (all of them otherwise)."""
        return self._ctrl[: self._n_cyclic] if self._periodic else self._ctrl

    @property
    def periodic_weights(self) -> FloatArray | None:
        if self._weights is None:
            return None
        return self._weights[: self._n_cyclic] if self._periodic else self._weights

    @property
    def periodic_knots(self) -> FloatArray | None:
        """One period of knots of a closed curve, as given to :meth:`closed`."""
        return self._period_knots

    @property
    def is_clamped(self) -> bool:
        """True when the first and the last ``degree + 1`` knots are equal (never when closed)."""
        if self._periodic:
            return False
        p = self._degree
        k = self._knots
        return bool(k[0] == k[p] and k[-1] == k[-p - 1])

    @property
    def size(self) -> float:
        """Diagonal of the control polygon's bounding box: the scale for tolerances.

        Computed without overflow or underflow at any magnitude; a diagonal beyond
        the float range saturates at the largest float.
        """
        from ._scale import box_diagonal

        return box_diagonal(self._ctrl)

    def __repr__(self) -> str:
        """A constructor call that rebuilds the curve exactly (``eval(repr(c)) == c``)."""
        from ._serial import curve_repr

        return curve_repr(self)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict of the curve; :meth:`from_dict` rebuilds it exactly."""
        from ._serial import curve_to_dict

        return curve_to_dict(self)

    @classmethod
    def from_dict(cls, data: Any) -> BSplineCurve:
        """The curve of a :meth:`to_dict` dict (validated like the constructor's input)."""
        from ._serial import curve_from_dict

        return curve_from_dict(cls, data)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, BSplineCurve):
            return NotImplemented
        same_w = (self._weights is None and other._weights is None) or (
            self._weights is not None and other._weights is not None
            and np.array_equal(self._weights, other._weights))
        return (self._degree == other._degree and self._periodic == other._periodic
                and np.array_equal(self._knots, other._knots)
                and np.array_equal(self._ctrl, other._ctrl) and same_w)

    def __hash__(self) -> int:
        # + 0.0 turns -0.0 into 0.0: equal curves (==) hash equally
        w = b"" if self._weights is None else (self._weights + 0.0).tobytes()
        return hash((self._degree, self._periodic, self._ctrl.shape,
                     (self._knots + 0.0).tobytes(), (self._ctrl + 0.0).tobytes(), w))

    # -- evaluation ---------------------------------------------------------------------
    def _eval_data(self, order: int = 0) -> dict[str, Any]:
        """The evaluation data: ``bp`` (distinct domain knots), ``bpidx`` (knot
        index of each non-empty span) and ``spans`` (:class:`_kernels.SpanData`
        for derivative orders up to at least ``min(order, degree)``).

        Built whole and published with one dictionary assignment, so threads
        evaluating a fresh curve at once see either nothing or a complete
        entry (never ``bp`` without ``bpidx``); a racing thread may build the
        same data twice, which is harmless.
        """
        data = self._cache.get("eval")
        need = min(int(order), self._degree)
        if data is not None and data["spans"].order >= need:
            return data
        from . import _kernels

        if data is None:
            p = self._degree
            n = self.n_control
            dom = self._knots[p: n + 1]
            starts = np.flatnonzero(np.diff(dom) > 0)  # non-empty spans
            bp = readonly(np.ascontiguousarray(np.concatenate([dom[starts], dom[-1:]])))
            bpidx = readonly(np.ascontiguousarray((starts + p).astype(np.int64)))
        else:
            bp, bpidx = data["bp"], data["bpidx"]
        # points need order 0 only; for derivatives precompute orders up to 3 at once
        ahead = need if need == 0 else max(need, min(3, self._degree))
        spans = _kernels.prepare_spans(self._knots, bp, bpidx, self._ctrl, self._weights,
                                       self._degree, ahead)
        data = {"bp": bp, "bpidx": bpidx, "spans": spans}
        self._cache["eval"] = data
        return data

    def _prepare_parameters(self, t: ArrayLike, side: Side,
                            extrapolate: bool) -> tuple[FloatArray, tuple[int, ...]]:
        u = as_float_array(t, "t", finite=False, copy=False)
        shape = u.shape
        flat = np.ascontiguousarray(u.reshape(-1))
        if flat.size == 0:
            return flat, shape
        lo = flat.min()
        hi = flat.max()
        if not (math.isfinite(lo) and math.isfinite(hi)):
            check_finite(u, "t")
        a, b = self.domain
        if self._periodic:
            # the seam is one point: u = b is u = a (right limits), and with
            # side="left", u = a is u = b
            if lo < a or hi > b or (side == "right" and hi == b) or (side == "left" and lo == a):
                flat = self._wrap(flat, side)
        elif not extrapolate and (lo < a or hi > b):
            bad = lo if lo < a else hi
            raise DomainError(
                f"t = {fmt(bad)} lies outside the domain [{fmt(a)}, {fmt(b)}];"
                " pass extrapolate=True to evaluate the end pieces beyond it"
            )
        return flat, shape

    def _wrap(self, u: FloatArray, side: Side) -> FloatArray:
        a, b = self.domain
        period = b - a
        # parameters already inside one period are kept exactly (a + mod(u - a)
        # rounds them, which moves an inserted knot onto a neighbour)
        if side == "right":
            w = a + np.mod(u - a, period)
            w[w >= b] = a
            inside = (u >= a) & (u < b)
        else:
            w = b - np.mod(b - u, period)
            w[w <= a] = b
            inside = (u > a) & (u <= b)
        return np.where(inside, u, w)

    def _evaluate(self, u: FloatArray, nd: int, side: Side) -> FloatArray:
        from . import _kernels

        spans = self._eval_data(nd)["spans"]
        return _kernels.evaluate(spans, u, nd, side == "left")

    def __call__(self, t: ArrayLike, *, extrapolate: bool = False) -> FloatArray:
        """Evaluate the curve; see :meth:`evaluate`."""
        return self.evaluate(t, extrapolate=extrapolate)

    def evaluate(self, t: ArrayLike, *, extrapolate: bool = False) -> FloatArray:
        """Points on the curve, shape ``t.shape + (dim,)``.

        Parameters
        ----------
        t : array_like
            Parameters of any shape, within the domain (closed curves wrap).
        extrapolate : bool
            Evaluate the end polynomial pieces beyond the domain instead of
            raising :class:`~splinecad.errors.DomainError`.

        Examples
        --------
        >>> from splinecad import knots
        >>> line = BSplineCurve([[0.0], [2.0]], knots.clamped_uniform(2, 1), 1)
        >>> line(np.array([[0.25, 0.5]]))
        array([[[0.5],
                [1. ]]])
        """
        u, shape = self._prepare_parameters(t, "right", extrapolate)
        out = self._evaluate(u, 0, "right")
        return out[:, 0, :].reshape(shape + (self.dim,))

    def derivatives(self, t: ArrayLike, n: int = 1, *, side: Side = "right",
                    extrapolate: bool = False) -> FloatArray:
        """Derivatives of orders 0..n, shape ``t.shape + (n + 1, dim)``.

        Parameters
        ----------
        t : array_like
        n : int
            Highest order; any n >= 0 (orders above the degree of a
            non-rational curve are zero).
        side : {"right", "left"}
            Which limit to take at a knot.  At the start of the domain the
            right limit and at the end the left limit is always used.
        extrapolate : bool
            As in :meth:`evaluate`.

        Examples
        --------
        >>> from splinecad import knots
        >>> c = BSplineCurve([[0.0], [0.0], [1.0], [1.0]], [0, 0, 0, 1, 2, 2, 2], 2)
        >>> c.derivatives(1.0, 2)[:, 0]            # right limits: C'' jumps at the knot
        array([ 0.5,  1. , -1. ])
        >>> c.derivatives(1.0, 2, side="left")[:, 0]
        array([0.5, 1. , 1. ])
        """
        n = as_count(n, "n")
        if side not in ("right", "left"):
            raise SplineError(f"side must be 'right' or 'left', got {side!r}")
        u, shape = self._prepare_parameters(t, side, extrapolate)
        out = self._evaluate(u, n, side)
        return out.reshape(shape + (n + 1, self.dim))

    def continuity_report(self, **kwargs: Any) -> Any:
        """Every interior knot with its multiplicity, expected and measured continuity.

        See :func:`splinecad.continuity.continuity_report`.
        """
        from .continuity import continuity_report

        return continuity_report(self, **kwargs)


def _rebuild(ctrl: FloatArray, knots: FloatArray, degree: int,
             weights: FloatArray | None) -> BSplineCurve:
    return BSplineCurve(ctrl, knots, degree, weights=weights)


def _rebuild_closed(ctrl: FloatArray, degree: int, knots: FloatArray,
                    weights: FloatArray | None) -> BSplineCurve:
    return BSplineCurve.closed(ctrl, degree, knots=knots, weights=weights)
