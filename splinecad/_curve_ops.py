"""The editing operations of a B-spline curve: knots, degree, pieces, maps.

:class:`CurveOperations` is a base class of :class:`~splinecad.BSplineCurve`
that holds its operations (knot insertion and refinement, degree elevation,
splitting, Bezier extraction, reversal, the hodograph, affine maps and
clamping), so that ``bspline.py`` stays about construction and evaluation.
Every operation returns a new curve; the geometry is kept exactly where the
operation promises it (all but :meth:`~CurveOperations.transformed` and
:meth:`~CurveOperations.derivative_curve`).

Examples
--------
>>> from splinecad import BSplineCurve, knots
>>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], knots.clamped_uniform(3, 2), 2)
>>> c.insert_knot(0.5).n_control
4
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _ops
from . import knots as _knots
from ._inputs import as_count, as_float_array, as_real, fmt
from ._scale import exponent
from .errors import (
    DegreeError,
    DimensionError,
    DomainError,
    KnotVectorError,
    NonFiniteError,
    RationalError,
    SplineError,
    WeightsError,
)

if TYPE_CHECKING:
    from .bspline import BSplineCurve

FloatArray = NDArray[np.float64]

#: The most work :meth:`CurveOperations.elevate_degree` takes on (in units of its inner
#: loop, about 2.5e8 a second here): about ten seconds.  Beyond it a SplineError says so.
ELEVATE_WORK_LIMIT = 2.5e9

#: Rational curves whose coordinates reach beyond 2^OP_SCALE_EXPONENT (or stay
#: below its inverse) are operated on with exactly scaled coordinates (see
#: ``_op_exponent``).
OP_SCALE_EXPONENT = 64


class CurveOperations:
    """The operations of :class:`~splinecad.BSplineCurve` (a base class, not used alone)."""

    __slots__ = ()

    def _self(self) -> BSplineCurve:
        return cast("BSplineCurve", self)

    if TYPE_CHECKING:
        _ctrl: FloatArray
        _knots: FloatArray
        _degree: int
        _weights: FloatArray | None
        _hom: FloatArray
        _periodic: bool
        _period_knots: FloatArray | None
        _n_cyclic: int

        @property
        def domain(self) -> tuple[float, float]: ...
        @property
        def dim(self) -> int: ...
        @property
        def is_clamped(self) -> bool: ...
        @property
        def is_rational(self) -> bool: ...
        @property
        def period(self) -> float | None: ...
        def _from_hom(self, hom: FloatArray, knots: FloatArray, degree: int) -> BSplineCurve: ...
        def _closed_from_hom(self, hom: FloatArray, tau: FloatArray,
                             degree: int) -> BSplineCurve: ...
        @classmethod
        def _fast(cls, ctrl: FloatArray, knots: FloatArray, degree: int,
                  weights: FloatArray | None = None) -> BSplineCurve: ...
        @classmethod
        def _closed_fast(cls, ctrl: FloatArray, tau: FloatArray, p: int,
                         w: FloatArray | None) -> BSplineCurve: ...
        def _wrap(self, u: FloatArray, side: Any) -> FloatArray: ...
        def _eval_data(self) -> dict[str, Any]: ...

    # -- operations -----------------------------------------------------------------------
    def _op_hom(self) -> FloatArray:
        """The homogeneous control points for an operation, finite whatever the weights.

        ``P w`` overflows for coordinates and weights near 1e200 and underflows
        (loses bits, or vanishes) for coordinates near 1e-130 with weights near
        1e-230; the weights of a rational curve can be scaled by any common factor,
        so then they are scaled by an exact power of two that brings the largest to
        about 1.
        """
        if self._weights is None:
            return self._hom
        e = self._op_exponent()
        tiny = np.finfo(float).tiny
        ctrl = np.ldexp(self._ctrl, -e) if e else self._ctrl
        hom = self._hom
        if e:
            with np.errstate(over="ignore", under="ignore"):
                hom = np.hstack([ctrl * self._weights[:, None], self._weights[:, None]])
        if np.isfinite(hom).all() and not ((np.abs(hom[:, :-1]) < tiny) & (ctrl != 0)).any():
            return hom  # the weights as they are (the results keep them)
        w = np.ldexp(self._weights, -exponent(self._weights))
        return np.hstack([ctrl * w[:, None], w[:, None]])

    def _op_exponent(self) -> int:
        """The power of two by which :meth:`_op_hom` divides a rational curve's coordinates.

        Coordinates far from 1 (beyond 2^+-OP_SCALE_EXPONENT) times weights far
        from 1 leave the normal range in ``P w`` or in the convex combinations of
        an operation (coordinates 1e-312 with weights 1e-160: insert_knot moved
        the curve by 1e-311, its own size), so the homogeneous points of such a
        curve are formed from coordinates scaled exactly to about 1; the
        operation's result is scaled back (:meth:`_op_from_hom`).  0 for
        polynomial curves and coordinates near 1 (their results are unchanged).
        """
        if self._weights is None:
            return 0
        e = exponent(self._ctrl)
        return e if abs(e) > OP_SCALE_EXPONENT else 0

    def _op_points(self, pts: FloatArray) -> FloatArray:
        """Coordinates from :meth:`_op_hom` units back to the curve's."""
        e = self._op_exponent()
        if not e:
            return pts
        with np.errstate(over="ignore"):
            return np.ldexp(pts, e)

    def _op_from_hom(self, hom: FloatArray, knots: FloatArray, degree: int) -> BSplineCurve:
        """:meth:`_from_hom` for homogeneous points made by :meth:`_op_hom`."""
        out = self._from_hom(hom, knots, degree)
        if not self._op_exponent():
            return out
        return type(out)._fast(self._op_points(out._ctrl), out._knots, degree, out._weights)

    def _op_closed_from_hom(self, hom: FloatArray, tau: FloatArray, degree: int) -> BSplineCurve:
        """:meth:`_closed_from_hom` for homogeneous points made by :meth:`_op_hom`."""
        if not self._op_exponent():
            return self._closed_from_hom(hom, tau, degree)
        w = hom[:, -1]
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            pts = self._op_points(hom[:, :-1] / w[:, None])
        return type(self)._closed_fast(pts, tau, degree, w)

    def _check_inside(self, u: float, name: str = "u") -> float:
        x = as_real(u, name)
        a, b = self.domain
        if self._periodic:
            x = float(self._wrap(np.array([x]), "right")[0])
        elif not a <= x <= b:
            raise DomainError(f"{name} = {fmt(x)} lies outside the domain [{fmt(a)}, {fmt(b)}]")
        return x

    def insert_knot(self, u: float, times: int = 1) -> BSplineCurve:
        """Insert the knot ``u`` ``times`` times (Boehm; The NURBS Book A5.1).

        The geometry is unchanged.  The resulting multiplicity may reach
        ``degree + 1`` (``degree`` for a closed curve).

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], knots.clamped_uniform(3, 2), 2)
        >>> c.insert_knot(0.5).knots
        array([0. , 0. , 0. , 0.5, 1. , 1. , 1. ])
        """
        return self._insert(self._check_inside(u), times, "u")

    def _insert(self, x: float, times: int, name: str) -> BSplineCurve:
        times = as_count(times, "times", minimum=0)
        p = self._degree
        current = int(np.count_nonzero(self._knots == x))
        if self._periodic:
            tau = self._period_knots
            assert tau is not None
            if x == tau[0]:
                current = int(np.count_nonzero(tau == x))
            limit = p
        else:
            limit = p + 1
        if current + times > limit:
            raise KnotVectorError(
                f"inserting {name} = {fmt(x)} {times} time(s) would give multiplicity"
                f" {current + times}, more than {'degree' if self._periodic else 'degree + 1'}"
                f" = {limit}"
            )
        if times == 0:
            return self._self()
        if current == 0:
            _knots.check_gaps(np.sort(np.append(self._knots, x)), f"knots after inserting {name}")
        if self._periodic:
            return _checked(self._periodic_insert(x, times), "insert_knot")
        hom, k = _ops.insert_knot(self._op_hom(), self._knots, p, x, times)
        return _checked(self._op_from_hom(hom, k, p), "insert_knot")

    def _periodic_insert(self, x: float, times: int) -> BSplineCurve:
        p = self._degree
        n = self._n_cyclic
        hom = self._op_hom()[:n]
        tau = np.array(self._period_knots)
        for _ in range(times):
            ext = _knots.periodic_extension(tau, p, n)
            hom = _ops.periodic_insert_once(hom, ext, p, n, x)
            tau = np.sort(np.append(tau, x))
            if x == tau[0]:
                tau = np.append(tau, tau[-1])
            n += 1
        return self._op_closed_from_hom(hom, tau, p)

    def remove_knot(self, u: float, times: int = 1, *, tol: float | None = None) -> BSplineCurve:
        """Remove the knot ``u`` ``times`` times (Tiller's algorithm, The NURBS Book A5.8).

        Parameters
        ----------
        u : float
            An interior knot (or a closed curve's seam; removing every copy of
            the seam moves the period's start to the next knot).
        times : int
            How many copies to remove.
        tol : float, optional
            The largest deviation allowed, relative to the curve's size
            (default :data:`splinecad._removal.DEFAULT_TOL` = 1e-12), plus the
            rounding the coordinates carry (see :mod:`splinecad._removal`).
            Rational curves are tested in homogeneous form with The NURBS
            Book's weighted tolerance.

        Raises
        ------
        splinecad.errors.KnotRemovalError
            When the knot cannot be removed ``times`` times within ``tol``;
            its ``deviation`` attribute holds the relative deviation of the
            first removal that fails.

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], knots.clamped_uniform(3, 2), 2)
        >>> c.insert_knot(0.5).remove_knot(0.5).knots
        array([0., 0., 0., 1., 1., 1.])
        """
        from ._removal import remove_knot

        return remove_knot(self._self(), u, times, tol)

    def refine(self, new_knots: ArrayLike) -> BSplineCurve:
        """Insert every value of ``new_knots`` (repeats insert repeatedly).

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], knots.clamped_uniform(3, 2), 2)
        >>> c.refine([0.25, 0.75]).n_control
        5
        """
        extra = as_float_array(new_knots, "new_knots").ravel()
        for i, v in enumerate(extra):
            self._check_inside(float(v), f"new_knots[{i}]")
        if self._periodic:
            extra = self._wrap(extra, "right")
        values, counts = np.unique(extra, return_counts=True)
        curve = self._self()
        for v, c in zip(values, counts):
            curve = curve._insert(float(v), int(c), "new_knots")
        return curve

    def elevate_degree(self, times: int = 1) -> BSplineCurve:
        """Raise the degree by ``times``, keeping the geometry (and continuity).

        Each distinct knot's multiplicity grows by ``times``.  The new control
        points are blossom values: the elevated curve's blossom is the
        symmetric average of the original one (elevation by one degree at a
        time), evaluated by de Boor's algorithm on the widest span under each
        new basis function, so the result stays accurate at high degrees.
        Unclamped open curves are clamped first (their elevated knot vector
        would not keep the domain).

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], knots.clamped_uniform(3, 2), 2)
        >>> e = c.elevate_degree()
        >>> e.degree, e.n_control
        (3, 4)
        >>> bool(np.allclose(e(0.3), c(0.3)))
        True
        """
        times = as_count(times, "times", minimum=0)
        self._check_elevation_work(times)
        curve = self._self() if (self._periodic or self.is_clamped) else self.clamped()
        for _ in range(times):
            curve = curve._elevate_once()
        if times and self._periodic and not self._exact_seam():
            self._check_same_curve(curve, "elevate_degree")
        return _checked(curve, "elevate_degree") if times else curve

    def _exact_seam(self) -> bool:
        """True when the seam knots one period apart are exactly a period apart in floats."""
        tau = self._period_knots
        assert tau is not None
        period = float(tau[-1] - tau[0])
        return bool(tau[0] + period == tau[-1] and tau[-1] - period == tau[0])

    def _check_same_curve(self, other: BSplineCurve, what: str) -> None:
        """Raise SplineError when ``other`` is not this curve (to 1e-9 of its size)."""
        from ._scale import magnitude

        a, b = self.domain
        k = self._knots
        t = np.unique(np.concatenate([k[(k >= a) & (k <= b)], np.linspace(a, b, 65)]))
        dev = float(np.abs(other(t) - self._self()(t)).max())
        tol = 1e-9 * self._self().size + 64 * np.finfo(float).eps * magnitude(self._ctrl)
        if not dev <= tol:
            raise SplineError(
                f"{what} cannot keep this closed curve: its seam knots {fmt(a)} and {fmt(b)}"
                f" are not exactly one period ({fmt(b - a)}) apart in floating point, and the"
                f" result would be off by {fmt(dev)}; use clamped().{what}(...) or shift the"
                " knots so that the seam is near 0"
            )

    def _check_elevation_work(self, times: int) -> None:
        """Refuse an elevation that would take far too long (see ELEVATE_WORK_LIMIT)."""
        p, dim = self._degree, self._hom.shape[1]
        knots = self._period_knots if self._periodic else self._knots
        assert knots is not None
        grow = int(np.unique(knots).size) - 1  # control points added per elevation
        n = self._n_cyclic if self._periodic else int(self._ctrl.shape[0])
        work = 0.0
        for k in range(times):
            q = p + 1 + k
            n += grow
            work += n * q * q * (q - 1) * dim / 2
            if work > ELEVATE_WORK_LIMIT:
                raise SplineError(
                    f"elevate_degree(times={times}) of a degree-{p} curve with {n - (k + 1) * grow}"
                    f" control points would give degree {p + times} and about"
                    f" {n + (times - k - 1) * grow} control points, more work (> {work:.1e}"
                    f" steps) than the limit ELEVATE_WORK_LIMIT = {ELEVATE_WORK_LIMIT:.1e}"
                    " (about ten seconds); elevate fewer times"
                )

    def _elevate_once(self) -> BSplineCurve:
        from . import _elevate

        p = self._degree
        data = self._eval_data()
        if self._periodic:
            tau = self._period_knots
            assert tau is not None
            d, m = _knots.multiplicities(tau)
            tau2 = np.repeat(d, m + 1)
            n2 = tau2.size - int(m[0] + 1)
            ext2 = _knots.periodic_extension(tau2, p + 1, n2)
            # the curve as an open B-spline on a wider periodic extension of its knots:
            # the new knots outside the domain are then knots of it (the same floats
            # tau[r] + q * period), so no span is shifted by a period, which need not be
            # exact in floating point (a seam at -1 with a period of 5e16)
            n = self._n_cyclic
            wide = 2 * p + 2
            big = _knots.periodic_extension(tau, wide, n)
            n_big = big.size - p - 1
            hom_big = np.ascontiguousarray(self._op_hom()[(np.arange(n_big) - wide + p) % n])
            rational = self._weights is not None
            if self._exact_seam():  # spans of the neighbouring periods shifted exactly
                hom = _elevate.elevate_once(self._op_hom(), self._knots, p, data["bp"],
                                            data["bpidx"], ext2, n2, self.period or 0.0,
                                            rational=rational, open_form=(hom_big, big))
                return self._op_closed_from_hom(hom, tau2, p + 1)
            dom = big[p: n_big + 1]
            starts = np.flatnonzero(np.diff(dom) > 0)
            bp = np.ascontiguousarray(np.concatenate([dom[starts], dom[-1:]]))
            bpidx = np.ascontiguousarray((starts + p).astype(np.int64))
            hom = _elevate.elevate_once(hom_big, big, p, bp, bpidx, ext2, n2, rational=rational)
            return self._op_closed_from_hom(hom, tau2, p + 1)
        d, m = _knots.multiplicities(self._knots)
        k2 = np.repeat(d, m + 1)
        n2 = k2.size - p - 2
        hom = _elevate.elevate_once(self._op_hom(), self._knots, p, data["bp"], data["bpidx"],
                                    k2, n2, rational=self._weights is not None)
        return self._op_from_hom(hom, k2, p + 1)

    def split(self, u: float) -> tuple[BSplineCurve, BSplineCurve]:
        """Split at an interior parameter into two clamped curves on [a, u] and [u, b].

        Each piece must be at least the smallest normal float wide (as every
        knot span), otherwise :class:`~splinecad.errors.DomainError`.

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], knots.clamped_uniform(3, 2), 2)
        >>> left, right = c.split(0.5)
        >>> left.domain, right.domain
        ((0.0, 0.5), (0.5, 1.0))
        """
        x = as_real(u, "u")
        a, b = self.domain
        if not a < x < b:
            raise DomainError(f"split needs a < u < b; u = {fmt(x)}, domain [{fmt(a)}, {fmt(b)}]")
        if x - a < _knots.MIN_GAP or b - x < _knots.MIN_GAP:
            raise DomainError(
                f"split at u = {fmt(x)} would give a piece narrower than the smallest normal"
                f" float {_knots.MIN_GAP!r} (domain [{fmt(a)}, {fmt(b)}]), which no curve can"
                " have; split further inside"
            )
        base = self.clamped()
        p = base._degree
        s = int(np.count_nonzero(base._knots == x))
        if s == 0:
            _knots.check_gaps(np.sort(np.append(base._knots, x)), "knots after inserting u")
        hom, k = _ops.insert_knot(base._op_hom(), base._knots, p, x, p + 1 - s) if s < p + 1 else (
            base._op_hom(), base._knots)
        first = int(np.searchsorted(k, x, side="left"))
        left_hom, left_k = hom[:first], k[: first + p + 1]
        right_hom, right_k = hom[first:], k[first:]
        return (_checked(base._op_from_hom(left_hom, left_k, p), "split"),
                _checked(base._op_from_hom(right_hom, right_k, p), "split"))

    def bezier_segments(self) -> list[BSplineCurve]:
        """One clamped single-span curve (a Bezier piece) per non-empty knot span.

        Each piece keeps its parameter interval, so ``piece(u) == curve(u)``.
        The pieces are computed all at once (blossoms of each span, vectorized
        over the spans), in time linear in the number of spans.

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve(np.eye(4, 2), knots.clamped_uniform(4, 2), 2)
        >>> [s.domain for s in c.bezier_segments()]
        [(0.0, 0.5), (0.5, 1.0)]
        """
        base = self.clamped()
        p = base._degree
        pieces, breaks = _ops.bezier_pieces(base._op_hom(), base._knots, p)
        rational = base._weights is not None
        if rational:
            w = np.ascontiguousarray(pieces[:, :, -1])
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                pts = base._op_points(pieces[:, :, :-1] / w[:, :, None])
            _check_weights(w, "bezier_segments")
        else:
            pts, w = pieces, None
        _check_points(pts, "bezier_segments")
        # fresh arrays, one row per piece: each piece holds read-only views of them
        pts = np.ascontiguousarray(pts)
        ks = np.repeat(np.stack([breaks[:-1], breaks[1:]], axis=1), p + 1, axis=1)
        cls = type(base)
        out = []
        for i in range(pieces.shape[0]):
            obj = cls.__new__(cls)
            obj._init(pts[i], ks[i], p, None if w is None else w[i])
            out.append(obj)
        return out

    def reversed(self) -> BSplineCurve:
        """The same curve traversed backwards on the same domain: ``r(u) = c(a + b - u)``.

        The knots are reflected, ``a + b - t``; where that rounds distinct knots
        onto each other, they are kept one float apart, so every multiplicity
        is kept.

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve([[0.0], [1.0], [3.0]], knots.clamped_uniform(3, 2), 2)
        >>> c.reversed()(0.0)
        array([3.])
        """
        a, b = self.domain
        p = self._degree
        if self._periodic:
            tau = self._period_knots
            assert tau is not None
            n = self._n_cyclic
            m = int(np.count_nonzero(tau == tau[0]))
            tau_r = _reflect(tau, a, b)
            idx = (p + m - 2 - np.arange(n)) % n
            w = None if self._weights is None else self._weights[:n][idx]
            return _checked(self._closed_fast(self._ctrl[:n][idx], tau_r, p, w), "reversed")
        k = _reflect(self._knots, a, b)
        w = None if self._weights is None else self._weights[::-1]
        return _checked(self._fast(self._ctrl[::-1], k, p, w), "reversed")

    def derivative_curve(self) -> BSplineCurve:
        """The hodograph C'(u) as a B-spline of degree p - 1 (non-rational curves only).

        At a knot of multiplicity ``degree + 1`` (where the curve jumps) the
        hodograph keeps multiplicity ``degree`` (its own maximum) and drops the
        basis function that vanishes there.

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve([[0.0], [1.0], [3.0]], knots.clamped_uniform(3, 2), 2)
        >>> d = c.derivative_curve()
        >>> d.degree, d(0.5), c.derivatives(0.5, 1)[1]
        (1, array([3.]), array([3.]))
        """
        if self.is_rational:
            raise RationalError(
                "derivative_curve is defined for non-rational curves only; the derivative of"
                " a NURBS curve is not a NURBS curve of the same kind. Use derivatives(t, n)."
            )
        p = self._degree
        if p < 2:
            raise DegreeError(
                "derivative_curve of a degree-1 curve would have degree 0, which BSplineCurve"
                " does not represent; use derivatives(t, 1) for its piecewise-constant values"
            )
        q = _ops.derivative_control_points(self._ctrl, self._knots, p)
        if self._periodic:
            n = self._n_cyclic
            tau = self._period_knots
            assert tau is not None
            d, mult = _knots.multiplicities(tau)
            if int(mult[0]) > p - 1:
                raise KnotVectorError(
                    "the hodograph of this closed curve is discontinuous at the seam"
                    f" (seam multiplicity {int(mult[0])} = degree);"
                    " use clamped().derivative_curve()"
                )
            if (mult > p - 1).any():
                j = int(np.argmax(mult > p - 1))
                raise KnotVectorError(
                    "the hodograph of this closed curve is discontinuous at the knot"
                    f" {fmt(d[j])} (multiplicity {int(mult[j])} = degree), which a closed"
                    " curve of degree - 1 cannot represent; use clamped().derivative_curve()"
                )
            return _checked(self._closed_fast(q[:n], tau, p - 1, None), "derivative_curve")
        k = self._knots[1:-1]
        # a knot of multiplicity p + 1 would have p + 1 copies in k, one above the hodograph's
        # maximum; its basis function N_{i,p-1} on p + 1 equal knots is zero: drop it
        dt = self._knots[p + 1: p + q.shape[0] + 1] - self._knots[1: q.shape[0] + 1]
        dead = np.flatnonzero(dt == 0)
        if dead.size:
            q = np.delete(q, dead, axis=0)
            k = np.delete(k, dead)
        return _checked(self._fast(q, k, p - 1), "derivative_curve")

    def transformed(self, matrix: ArrayLike) -> BSplineCurve:
        """Apply an affine map to the control points (curves are affinely invariant).

        ``matrix`` is (dim, dim) linear, (dim, dim + 1) ``[A | b]``, or the
        (dim + 1, dim + 1) homogeneous form whose last row is ``[0, ..., 0, 1]``.
        An image beyond the float range raises
        :class:`~splinecad.errors.NonFiniteError` (intermediate sums that
        overflow are avoided by an exact power-of-two scaling).

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve([[0.0, 0.0], [1.0, 0.0]], knots.clamped_uniform(2, 1), 1)
        >>> c.transformed([[0, -1, 5], [1, 0, 0]]).control_points
        array([[5., 0.],
               [5., 1.]])
        """
        d = self.dim
        mat = as_float_array(matrix, "matrix", ndim=2)
        if mat.shape == (d, d):
            lin, off = mat, np.zeros(d)
        elif mat.shape == (d, d + 1):
            lin, off = mat[:, :d], mat[:, d]
        elif mat.shape == (d + 1, d + 1):
            if not (np.all(mat[d, :d] == 0) and mat[d, d] == 1):
                raise DimensionError(
                    "a homogeneous matrix must have last row [0, ..., 0, 1] (an affine map);"
                    f" got {mat[d].tolist()}"
                )
            lin, off = mat[:d, :d], mat[:d, d]
        else:
            raise DimensionError(
                f"matrix must have shape ({d}, {d}), ({d}, {d + 1}) or ({d + 1}, {d + 1})"
                f" for a curve of dim {d}; got {mat.shape}"
            )
        src = self._ctrl[: self._n_cyclic] if self._periodic else self._ctrl
        c = _affine(src, lin, off)
        if self._periodic:
            assert self._period_knots is not None
            w = None if self._weights is None else self._weights[: self._n_cyclic]
            return _checked(self._closed_fast(c, self._period_knots, self._degree, w),
                            "transformed")
        return _checked(self._fast(c, self._knots, self._degree, self._weights), "transformed")

    def clamped(self) -> BSplineCurve:
        """The same curve on the same domain with clamped ends (returns self if clamped).

        A closed curve is opened at its seam.

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve(np.eye(4, 2), knots.uniform(4, 2), 2)
        >>> c.clamped().knots
        array([0. , 0. , 0. , 0.5, 1. , 1. , 1. ])
        """
        if self.is_clamped:
            return self._self()
        p = self._degree
        a, b = self.domain
        hom, k = self._op_hom(), self._knots
        s = int(np.count_nonzero(k == a))
        if s < p:
            hom, k = _ops.insert_knot(hom, k, p, a, p - s)
            s = p
        # keep the knots from the (p + 1)-th last copy of a: one more copy (set to a) when
        # a has multiplicity p, none when it already has p + 1
        start = int(np.searchsorted(k, a, side="left")) + s - 1 - p
        hom, k = hom[start:], k[start:].copy()
        k[0] = a
        s = int(np.count_nonzero(k == b))
        if s < p:
            hom, k = _ops.insert_knot(hom, k, p, b, p - s)
        n_keep = int(np.searchsorted(k, b, side="left"))  # control points before the first b
        hom, k = hom[:n_keep], k[: n_keep + p + 1].copy()
        k[-1] = b
        return _checked(self._op_from_hom(np.array(hom), k, p), "clamped")


def _affine(ctrl: FloatArray, lin: FloatArray, off: FloatArray) -> FloatArray:
    """``ctrl @ lin.T + off``; partial sums that overflow are redone exactly scaled."""
    with np.errstate(over="ignore", invalid="ignore"):
        out = ctrl @ lin.T + off
        if np.isfinite(out).all():
            return out
        e = max(exponent(lin), exponent(off))
        f = exponent(ctrl)
        scaled = np.ldexp(ctrl, -f) @ np.ldexp(lin, -e).T + np.ldexp(off, -e - f)
        return np.ldexp(scaled, e + f)  # inf where the image itself leaves the float range


def _check_points(ctrl: FloatArray, what: str) -> None:
    bad = ~np.isfinite(ctrl)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise NonFiniteError(
            f"{what} would give a curve with non-finite control points (control_points{list(idx)}"
            f" = {float(ctrl[idx])!r}): the result leaves the float range; scale the curve"
            " towards the origin first"
        )


def _check_weights(w: FloatArray, what: str) -> None:
    bad = ~(np.isfinite(w) & (w > 0))
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        good = np.abs(w[np.isfinite(w)])
        top = float(good.max()) if good.size else float("nan")
        if np.isfinite(w[idx]):
            why = (f"a new weight is below the rounding of the weights around it (up to"
                   f" {fmt(top)}): the weights span too many orders of magnitude for this"
                   " result to be computed in floating point")
        else:
            why = "the weights span more than the float range"
        raise WeightsError(
            f"{what} would give weights outside (0, inf) (weights{list(idx)} ="
            f" {float(w[idx])!r}): {why}"
        )


def _checked(curve: BSplineCurve, what: str) -> BSplineCurve:
    """``curve`` if it is a valid curve (what its constructor accepts), else a SplineError."""
    _check_points(curve._ctrl, what)
    if curve._weights is not None:
        _check_weights(curve._weights, what)
    try:
        if curve._periodic:
            assert curve._period_knots is not None
            _knots.validate_periodic(curve._period_knots, curve._degree, curve._n_cyclic)
        else:
            _knots.validate(curve._knots, curve._degree, int(curve._ctrl.shape[0]))
    except SplineError as exc:
        raise type(exc)(f"{what} would give an invalid curve: {exc}") from None
    return curve


def _reflect(knots: FloatArray, a: float, b: float) -> FloatArray:
    """``a + b - knots`` reversed, with every multiplicity kept.

    The domain ends map exactly onto each other; distinct knots that the
    reflection rounds onto each other are moved apart to the neighbouring floats.
    """
    distinct, mults = _knots.multiplicities(knots[::-1])
    out = (a + b) - distinct
    fixed = (distinct == a) | (distinct == b)
    out[distinct == a] = b
    out[distinct == b] = a
    if out.size > 1 and not (np.diff(out) > 0).all():
        out = _strictly_increasing(out, fixed)
    return np.repeat(out, mults)


def _strictly_increasing(v: FloatArray, fixed: NDArray[np.bool_]) -> FloatArray:
    """Move entries that are not ``fixed`` to the nearest floats that make ``v`` increase."""
    v = v.copy()
    for i in range(1, v.size):
        if v[i] <= v[i - 1] and not fixed[i]:
            v[i] = np.nextafter(v[i - 1], np.inf)
    for i in range(v.size - 2, -1, -1):
        if v[i] >= v[i + 1] and not fixed[i]:
            v[i] = np.nextafter(v[i + 1], -np.inf)
    return v
