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

import math
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _ops
from . import knots as _knots
from ._inputs import as_count, as_float_array, fmt
from .errors import (
    DegreeError,
    DimensionError,
    DomainError,
    KnotVectorError,
    NonFiniteError,
    RationalError,
    SplineError,
)

if TYPE_CHECKING:
    from .bspline import BSplineCurve

FloatArray = NDArray[np.float64]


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
    def _check_inside(self, u: float, name: str = "u") -> float:
        try:
            x = float(u)
        except (TypeError, ValueError):
            raise SplineError(f"{name} must be a number, got {u!r}") from None
        if not math.isfinite(x):
            raise NonFiniteError(f"{name} must be finite, got {x!r}")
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
        times = as_count(times, "times", minimum=0)
        x = self._check_inside(u)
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
                f"inserting u = {fmt(x)} {times} time(s) would give multiplicity"
                f" {current + times}, more than {'degree' if self._periodic else 'degree + 1'}"
                f" = {limit}"
            )
        if times == 0:
            return self._self()
        if current == 0:
            _knots.check_gaps(np.sort(np.append(self._knots, x)), "knots after inserting u")
        if self._periodic:
            return self._periodic_insert(x, times)
        hom, k = _ops.insert_knot(self._hom, self._knots, p, x, times)
        return self._from_hom(hom, k, p)

    def _periodic_insert(self, x: float, times: int) -> BSplineCurve:
        p = self._degree
        n = self._n_cyclic
        hom = self._hom[:n]
        tau = np.array(self._period_knots)
        for _ in range(times):
            ext = _knots.periodic_extension(tau, p, n)
            hom = _ops.periodic_insert_once(hom, ext, p, n, x)
            tau = np.sort(np.append(tau, x))
            if x == tau[0]:
                tau = np.append(tau, tau[-1])
            n += 1
        return self._closed_from_hom(hom, tau, p)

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
        values, counts = np.unique(extra, return_counts=True)
        curve = self._self()
        for v, c in zip(values, counts):
            curve = curve.insert_knot(float(v), int(c))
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
        curve = self._self() if (self._periodic or self.is_clamped) else self.clamped()
        for _ in range(times):
            curve = curve._elevate_once()
        return curve

    def _elevate_once(self) -> BSplineCurve:
        from . import _kernels

        p = self._degree
        data = self._eval_data()
        if self._periodic:
            tau = self._period_knots
            assert tau is not None
            d, m = _knots.multiplicities(tau)
            tau2 = np.repeat(d, m + 1)
            n2 = tau2.size - int(m[0] + 1)
            ext2 = _knots.periodic_extension(tau2, p + 1, n2)
            hom = _kernels.elevate_once(self._hom, self._knots, p, data["bp"], data["bpidx"],
                                        ext2, n2, self.period or 0.0)
            return self._closed_from_hom(hom, tau2, p + 1)
        d, m = _knots.multiplicities(self._knots)
        k2 = np.repeat(d, m + 1)
        n2 = k2.size - p - 2
        hom = _kernels.elevate_once(self._hom, self._knots, p, data["bp"], data["bpidx"], k2, n2)
        return self._from_hom(hom, k2, p + 1)

    def split(self, u: float) -> tuple[BSplineCurve, BSplineCurve]:
        """Split at an interior parameter into two clamped curves on [a, u] and [u, b].

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], knots.clamped_uniform(3, 2), 2)
        >>> left, right = c.split(0.5)
        >>> left.domain, right.domain
        ((0.0, 0.5), (0.5, 1.0))
        """
        base = self.clamped()
        x = float(u)
        if not math.isfinite(x):
            raise NonFiniteError(f"u must be finite, got {x!r}")
        a, b = base.domain
        if not a < x < b:
            raise DomainError(f"split needs a < u < b; u = {fmt(x)}, domain [{fmt(a)}, {fmt(b)}]")
        p = base._degree
        s = int(np.count_nonzero(base._knots == x))
        hom, k = _ops.insert_knot(base._hom, base._knots, p, x, p + 1 - s) if s < p + 1 else (
            base._hom, base._knots)
        first = int(np.searchsorted(k, x, side="left"))
        left_hom, left_k = hom[:first], k[: first + p + 1]
        right_hom, right_k = hom[first:], k[first:]
        return base._from_hom(left_hom, left_k, p), base._from_hom(right_hom, right_k, p)

    def bezier_segments(self) -> list[BSplineCurve]:
        """One clamped single-span curve (a Bezier piece) per non-empty knot span.

        Each piece keeps its parameter interval, so ``piece(u) == curve(u)``.

        Examples
        --------
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve(np.eye(4, 2), knots.clamped_uniform(4, 2), 2)
        >>> [s.domain for s in c.bezier_segments()]
        [(0.0, 0.5), (0.5, 1.0)]
        """
        base = self.clamped()
        p = base._degree
        pieces, breaks = _ops.bezier_control_points(base._hom, base._knots, p)
        out = []
        for hom, a, b in zip(pieces, breaks[:-1], breaks[1:]):
            k = np.concatenate([np.full(p + 1, a), np.full(p + 1, b)])
            out.append(base._from_hom(hom, k, p))
        return out

    def reversed(self) -> BSplineCurve:
        """The same curve traversed backwards on the same domain: ``r(u) = c(a + b - u)``.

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
            return self._closed_fast(self._ctrl[:n][idx], tau_r, p, w)
        k = _reflect(self._knots, a, b)
        w = None if self._weights is None else self._weights[::-1]
        return self._fast(self._ctrl[::-1], k, p, w)

    def derivative_curve(self) -> BSplineCurve:
        """The hodograph C'(u) as a B-spline of degree p - 1 (non-rational curves only).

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
            if int(np.count_nonzero(tau == tau[0])) > p - 1:
                raise KnotVectorError(
                    "the hodograph of this closed curve is discontinuous at the seam"
                    f" (seam multiplicity {int(np.count_nonzero(tau == tau[0]))} = degree);"
                    " use clamped().derivative_curve()"
                )
            return self._closed_fast(q[:n], tau, p - 1, None)
        k = self._knots[1:-1]
        return self._fast(q, k, p - 1)

    def transformed(self, matrix: ArrayLike) -> BSplineCurve:
        """Apply an affine map to the control points (curves are affinely invariant).

        ``matrix`` is (dim, dim) linear, (dim, dim + 1) ``[A | b]``, or the
        (dim + 1, dim + 1) homogeneous form whose last row is ``[0, ..., 0, 1]``.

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
        if self._periodic:
            n = self._n_cyclic
            c = self._ctrl[:n] @ lin.T + off
            assert self._period_knots is not None
            w = None if self._weights is None else self._weights[:n]
            return self._closed_fast(c, self._period_knots, self._degree, w)
        return self._fast(self._ctrl @ lin.T + off, self._knots, self._degree,
                                  self._weights)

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
        hom, k = self._hom, self._knots
        s = int(np.count_nonzero(k == a))
        if s < p:
            hom, k = _ops.insert_knot(hom, k, p, a, p - s)
        first = int(np.searchsorted(k, a, side="left"))
        hom, k = hom[first - 1:] if first >= 1 else hom, k[max(first - 1, 0):]
        k = k.copy()
        k[0] = a
        s = int(np.count_nonzero(k == b))
        if s < p:
            hom, k = _ops.insert_knot(hom, k, p, b, p - s)
        last = int(np.searchsorted(k, b, side="right"))  # one past the last b
        n_keep = last - p  # control points up to the one at the last b
        hom, k = hom[:n_keep], k[: n_keep + p + 1].copy()
        k[-1] = b
        return self._from_hom(np.array(hom), k, p)


def _reflect(knots: FloatArray, a: float, b: float) -> FloatArray:
    """``a + b - knots`` reversed, with the domain ends mapped exactly onto each other."""
    src = knots[::-1]
    out = (a + b) - src
    out[src == a] = b
    out[src == b] = a
    return np.maximum.accumulate(out)
