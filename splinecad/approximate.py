"""Least-squares approximation within a tolerance: ``approximate_curve`` (The NURBS Book, 9.4).

For a given number of control points the curve is the least-squares fit of
the points at their parameters (The NURBS Book 9.4.1: an open curve
interpolates the first and the last point, the interior control points solve
the normal equations; a closed curve is the periodic least-squares fit of
all the points).  Its knots follow the averaging idea of The NURBS Book
eq. 9.68/9.69 -- every span holds the same number of parameters -- placed at
fractional positions in the parameter sequence (``j * m / spans``), so that
evenly spread parameters give uniform knots.  Each fit is followed by
parameter correction: the squared distances of the points to the curve are
minimized over the control points and the points' parameters together, by
Gauss-Newton with the parameters eliminated (Wang, Pottmann and Liu 2006,
"tangent distance minimization": each step is the least-squares fit in which
a point's error counts across the curve's tangent at its foot point, the
error along it damped as in Levenberg-Marquardt), every point's parameter
then moved to its foot point on the new curve (Newton on
``C'(u) . (C(u) - Q) = 0``).  Plain alternation (fit, then foot points)
converges linearly and often very slowly, the points sliding along the curve
by the same small move round after round; the Gauss-Newton step takes that
slide in one go.  A fit ends within ``tol``, converged (the sum of squares
falling by less than 0.1 % twice), stalled (the largest distance not falling
by 1 % in three steps) or when its last step's rate would not reach ``tol``
within the rounds left.

The deviation of a fit is the largest distance from a point to the curve,
measured at the point's foot parameter: an upper bound of its distance to the
curve's closest point.  The number of control points is searched upwards
(one at a time below 20, then by at least 10 % and at most double, guided by
the error's decay ``h^(degree + 1)``) until the deviation is within ``tol``,
then bisected down to the smallest count in the last step that stays within
it; a second route starts from half that count and inserts knots in the
spans where the error is largest.  Finally every interior knot that can go
is removed: knots are tried from the least needed (the smallest distance in
their two spans), several non-adjacent ones at a time, each trial a fit on
the remaining knots with parameter correction started from the current foot
points, accepted when it stays within ``tol``.  The knot placement thus
follows the error, as OCCT's knot increase does, and ends with no knot that
can be removed alone; on the benchmark's 48 inputs and the battery's cases it
uses no more control points than OCCT's ``GeomAPI_PointsToBSpline`` at the
same tolerance (``benchmarks/bench_fitting.py``).

Examples
--------
>>> import numpy as np
>>> from splinecad import approximate_curve
>>> t = np.linspace(0, np.pi, 200)
>>> pts = np.c_[np.cos(t), np.sin(t)]
>>> c = approximate_curve(pts, tol=1e-4)
>>> c.degree, c.n_control
(3, 7)
>>> u, _, d = c.closest_point(pts)
>>> bool(d.max() <= 1e-4)
True
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_degree, as_float_array, fmt
from .bspline import BSplineCurve
from .errors import (
    ApproximationError,
    DimensionError,
    InputTypeError,
    InterpolationError,
    ToleranceError,
)

__all__ = ["approximate_curve"]

FloatArray = NDArray[np.float64]

#: Below this many control points the search steps by one (so knots that the
#: placement can find, e.g. uniform ones, are found exactly).
_STEP_ONE_BELOW = 20
_EPS = float(np.finfo(float).eps)
#: Fits per least-squares fit with parameter correction at most (Gauss-Newton
#: steps after the first fit).
_CORRECTIONS = 40
#: Fits of a knot-removal trial (started from the foot points).
_TRIAL_ROUNDS = 12
#: The first damping of the tangential error in a Gauss-Newton step, its floor.
_DAMPING = 1e-2
_MIN_DAMPING = 1e-6
#: A step that lowers the sum of squared distances by less than this (relative)
#: twice in a row ends the fit: it has converged.
_CONVERGED = 1e-3
#: A fit ends when its largest distance did not fall by this (relative) in so many steps.
_PROGRESS = 1e-2
_STALLED = 3
#: A fit ends when its last step's rate would need this many times the rounds left.
_HOPELESS = 1.0


@dataclass
class _Fit:
    n: int
    ctrl: FloatArray        # normalized control points
    knots: FloatArray       # flat (open) or one period (closed)
    u: FloatArray           # the points' foot parameters
    dist: FloatArray        # the points' distances (normalized)
    deviation: float        # in the caller's units


def approximate_curve(points: ArrayLike, *, tol: float, degree: int = 3,
                      parameters: str | ArrayLike = "chord", closed: bool = False,
                      max_control_points: int | None = None) -> BSplineCurve:
    """A B-spline of ``degree`` within ``tol`` of every point, with few control points.

    Parameters
    ----------
    points : (m, dim) array_like
        At least ``degree + 1`` points (closed: do not repeat the first point
        at the end).
    tol : float
        The largest distance allowed from any point to the curve (> 0, in the
        points' units).
    degree : int
        Any degree >= 1 (cubic by default).
    parameters : {"chord", "centripetal", "uniform"} or array_like
        The initial parameter of each point (``m + 1`` values when ``closed``:
        the last one is where the loop closes), strictly increasing; parameter
        correction moves them to the foot points.
    closed : bool
        A periodic curve, C^(degree - 1) at the seam too, fitted to all the
        points by periodic least squares.
    max_control_points : int, optional
        Stop the search there (at least ``degree + 1``); by default it may go
        up to one control point per point (interpolation).

    Returns
    -------
    BSplineCurve
        Clamped (open: through the first and the last point) or periodic,
        non-rational.

    Raises
    ------
    ApproximationError
        When ``max_control_points`` (or one control point per point) is
        reached and the deviation is still above ``tol``; ``tol``,
        ``deviation`` and ``n_control`` are attributes and in the message.
    ToleranceError
        ``tol`` is not a finite number > 0, or ``max_control_points`` is not
        an integer >= ``degree + 1``.
    InterpolationError, ParameterError, DimensionError, DegreeError

    Examples
    --------
    >>> import numpy as np
    >>> from splinecad import approximate_curve
    >>> from splinecad.errors import ApproximationError
    >>> t = np.linspace(0, 2 * np.pi, 100, endpoint=False)
    >>> ring = approximate_curve(np.c_[np.cos(t), np.sin(t)], tol=1e-3, closed=True)
    >>> ring.is_periodic, ring.periodic_control_points.shape[0]
    (True, 8)
    >>> try:
    ...     approximate_curve(np.c_[np.cos(t), np.sin(t)], tol=1e-9, max_control_points=8)
    ... except ApproximationError as exc:
    ...     print(exc.n_control, exc.deviation > 1e-9)
    8 True
    """
    from .fitting import checked_parameters

    p = as_degree(degree)
    pts = as_float_array(points, "points")
    if pts.ndim != 2 or pts.shape[1] < 1 or pts.shape[0] < 1:
        raise DimensionError(f"points must have shape (m, dim), got {pts.shape}")
    m, _ = pts.shape
    if m < p + 1:
        raise InterpolationError(f"degree {p} needs at least degree + 1 = {p + 1} points,"
                                 f" got {m}")
    tol_f = _tolerance(tol)
    cap = m
    if max_control_points is not None:
        if isinstance(max_control_points, bool) or not isinstance(
                max_control_points, (int, np.integer)):
            raise ToleranceError(f"max_control_points must be an integer, got"
                                 f" {max_control_points!r}")
        if int(max_control_points) < p + 1:
            raise ToleranceError(f"max_control_points must be >= degree + 1 = {p + 1},"
                                 f" got {int(max_control_points)}")
        cap = min(cap, int(max_control_points))
    u = checked_parameters(pts, parameters, bool(closed))
    if closed and m < p + 1:
        raise InterpolationError(f"a closed curve of degree {p} needs {p + 1} points, got {m}")
    fitter = _Fitter(pts, u, p, bool(closed), tol_f)
    fit = fitter.search(cap)
    ctrl = fit.ctrl * fitter.scale + fitter.center
    if closed:
        return BSplineCurve.closed(ctrl, p, knots=fit.knots)
    return BSplineCurve(ctrl, fit.knots, p)


def _tolerance(tol: Any) -> float:
    if isinstance(tol, bool) or not isinstance(tol, (int, float, np.integer, np.floating)):
        raise InputTypeError(f"tol must be a number, got {tol!r}")
    t = float(tol)
    if not (np.isfinite(t) and t > 0):
        raise ToleranceError(f"tol must be a finite number > 0, got {fmt(t)}")
    return t


class _Fitter:
    """Least-squares fits with a given number of control points, and the count search."""

    def __init__(self, pts: FloatArray, u: FloatArray, p: int, closed: bool,
                 tol: float) -> None:
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        self.center = 0.5 * (lo + hi)
        extent = float(np.abs(pts - self.center).max())
        # a power of two: scaling is exact, so the fit is scale-invariant bit for bit
        self.scale = 2.0 ** np.ceil(np.log2(extent)) if extent > 0 else 1.0
        self.pts = pts
        self.q = (pts - self.center) / self.scale
        self.u0 = u
        self.p = p
        self.closed = closed
        self.tol = tol
        self.m = pts.shape[0]

    # knots ---------------------------------------------------------------------------
    def _at_fraction(self, x: FloatArray) -> FloatArray:
        """The parameter sequence interpolated at fractional indices ``x``."""
        u = self.u0
        i = np.clip(np.floor(x).astype(np.intp), 0, u.size - 2)
        a = x - i
        return np.asarray((1 - a) * u[i] + a * u[i + 1])

    def knots(self, n: int) -> FloatArray:
        p, m = self.p, self.m
        if self.closed:
            if n == m and p % 2 == 0:  # interpolation, even degree: knots at the midpoints
                u = self.u0
                mid = 0.5 * (u[:-1] + u[1:])
                return np.append(mid, mid[0] + (u[-1] - u[0]))
            # one period, n + 1 values from the first parameter to the closing one
            x = np.arange(n + 1) * (m / n)
            tau = self._at_fraction(x)
            tau[0], tau[-1] = self.u0[0], self.u0[-1]
            return tau
        spans = n - p
        if n == m:  # interpolation: eq. 9.8 (the fractional placement is ill-conditioned)
            u = self.u0
            inner = np.array([u[j: j + p].mean() for j in range(1, n - p)])
        else:
            x = np.arange(1, spans) * ((m - 1) / spans)
            inner = self._at_fraction(x)
        return np.concatenate([np.full(p + 1, self.u0[0]), inner, np.full(p + 1, self.u0[-1])])

    def _extended(self, tau: FloatArray) -> FloatArray:
        p = self.p
        period = tau[-1] - tau[0]
        n = tau.size - 1
        return np.concatenate([tau[n - p:n] - period, tau, tau[1:p + 1] + period])

    # one least-squares fit ----------------------------------------------------------
    def _rows(self, knots: FloatArray, u: FloatArray) -> tuple[FloatArray, NDArray[np.intp]]:
        """The non-zero basis values of each parameter (m, p + 1) and its first column."""
        from scipy.interpolate import BSpline

        p = self.p
        if self.closed:
            mat = BSpline.design_matrix(self._wrap(u, knots), self._extended(knots), p)
        else:
            mat = BSpline.design_matrix(u, knots, p)
        vals = np.asarray(mat.data, dtype=np.float64).reshape(u.size, p + 1)
        first = np.asarray(mat.indices, dtype=np.intp).reshape(u.size, p + 1)[:, 0]
        return vals, first

    def _wrap(self, u: FloatArray, tau: FloatArray) -> FloatArray:
        a, b = tau[0], tau[-1]
        w = a + np.mod(u - a, b - a)
        w[w >= b] = a
        return np.asarray(w)

    def _system(self, knots: FloatArray, u: FloatArray, n: int
                ) -> tuple[FloatArray, NDArray[np.intp], FloatArray, int, NDArray[np.intp]]:
        """The least-squares rows: basis values, unknown columns, right-hand side, unknowns.

        And the unknown index of each point's first basis function (open: -1
        when that is the first control point).

        Open: the end control points are the end points (their columns go to
        the right-hand side, the unknowns are the n - 2 interior ones, a
        value of 0 where a column is not an unknown); closed: columns modulo n.
        """
        p = self.p
        q = self.q
        vals, first = self._rows(knots, u)
        cols = first[:, None] + np.arange(p + 1)[None, :]
        rhs = q.copy()
        if self.closed:
            return vals, cols % n, rhs, n, first
        for end, point in ((0, q[0]), (n - 1, q[-1])):
            rhs -= (vals * (cols == end)).sum(axis=1)[:, None] * point[None, :]
        keep = (cols > 0) & (cols < n - 1)
        vals = np.where(keep, vals, 0.0)
        cols = np.where(keep, cols - 1, 0)
        return vals, cols, rhs, n - 2, first - 1

    def _full(self, x: FloatArray) -> FloatArray:
        return x if self.closed else np.vstack([self.q[0], x, self.q[-1]])

    def _solve(self, knots: FloatArray, u: FloatArray, n: int) -> FloatArray | None:
        """The least-squares control points (normalized), None when the system is singular."""
        if not self.closed and n == 2:
            return np.vstack([self.q[0], self.q[-1]])
        vals, cols, rhs, k, _ = self._system(knots, u, n)
        x = None if self.closed else _banded_normal(vals, cols, rhs, k, self.p)
        if x is None:
            x = _general(vals, cols, rhs, k)
        if x is None or not np.isfinite(x).all():
            return None
        return self._full(np.asarray(x))

    def _solve_tangent(self, knots: FloatArray, u: FloatArray, n: int, spline: Any,
                       damping: float) -> FloatArray | None:
        """A Gauss-Newton step of the distance fit: the points' tangential error damped.

        At the foot parameters ``u`` the squared distances' Gauss-Newton step
        over control points and parameters together, the parameters
        eliminated, is the least-squares fit in which each point's error
        counts only across the curve's tangent ``t`` there (Wang, Pottmann
        and Liu 2006, "tangent distance minimization"); the error along ``t``
        weighted by ``damping`` (Levenberg-Marquardt: 1 is plain parameter
        correction, which converges linearly and often very slowly, as the
        points slide along the curve).  At the foot points the tangential
        error is zero, so the fixed point is the same for every damping.
        """
        if not self.closed and n == 2:
            return np.vstack([self.q[0], self.q[-1]])
        dim = self.q.shape[1]
        vals, cols, rhs, k, start = self._system(knots, u, n)
        d1 = np.asarray(spline(u, 1))
        speed = np.linalg.norm(d1, axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            tan = np.where(speed[:, None] > 0, d1 / speed[:, None], 0.0)
        # W_i = I - (1 - damping) t t^T, symmetric positive definite for damping > 0
        w = np.eye(dim)[None] - (1.0 - damping) * tan[:, :, None] * tan[:, None, :]
        size = k * dim
        pp = self.p + 1
        wr = np.einsum("ide,ie->id", w, rhs)                               # (m, dim)
        r = cols[:, :, None] * dim + np.arange(dim)[None, None, :]          # (m, p+1, dim)
        rhs_b = np.asarray(np.bincount(r.ravel(), (vals[:, :, None] * wr[:, None, :]).ravel(),
                                       minlength=size)[:size], dtype=np.float64)
        x = None
        if not self.closed:
            # banded (lower), unknowns interleaved (j * dim + coordinate): a point's
            # columns are consecutive, so an entry's diagonal offset depends only on
            # (a, b, d, e); zero values stand where a column is not an unknown
            aa, bb, dd, ee = _band_pattern(pp, dim)
            off = (bb - aa) * dim + (ee - dd)
            base = np.clip(start[:, None] + aa[None, :], 0, k - 1) * dim + dd[None, :]
            contrib = vals[:, aa] * vals[:, bb] * w[:, dd, ee]
            x = _banded_solve(off[None, :] * size + base, contrib, rhs_b, size, pp * dim)
        if x is None:
            from scipy.sparse import coo_array
            from scipy.sparse.linalg import splu

            val = (vals[:, :, None, None, None] * vals[:, None, :, None, None]
                   * w[:, None, None, :, :])                                # (m, a, b, d, e)
            rows = np.broadcast_to(r[:, :, None, :, None], val.shape)
            cc = np.broadcast_to(r[:, None, :, None, :], val.shape)
            mat = coo_array((val.ravel(), (rows.ravel(), cc.ravel())),
                            shape=(size, size)).tocsc()
            try:
                x = splu(mat).solve(rhs_b)
            except RuntimeError:  # exactly singular: a span without parameters
                return None
        if not np.isfinite(x).all():
            return None
        return self._full(np.asarray(x).reshape(k, dim))

    def _curve(self, ctrl: FloatArray, knots: FloatArray) -> Any:
        from scipy.interpolate import BSpline

        if self.closed:
            ext = self._extended(knots)
            return BSpline(ext, np.vstack([ctrl, ctrl[: self.p]]), self.p, extrapolate=False)
        return BSpline(knots, ctrl, self.p, extrapolate=False)

    def _project(self, spline: Any, knots: FloatArray, u: FloatArray
                 ) -> tuple[FloatArray, FloatArray]:
        """Newton steps towards each point's foot parameter; distances (normalized)."""
        q = self.q
        a, b = (knots[0], knots[-1])
        u = self._wrap(u, knots) if self.closed else u.copy()
        dist = np.linalg.norm(spline(u) - q, axis=1)
        for _ in range(4):
            c0 = spline(u)
            c1 = spline(u, 1)
            c2 = spline(u, 2)
            r = c0 - q
            f = np.einsum("ij,ij->i", c1, r)
            fp = np.einsum("ij,ij->i", c2, r) + np.einsum("ij,ij->i", c1, c1)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = np.where(fp > 0, f / fp, 0.0)
            nu = u - step
            nu = self._wrap(nu, knots) if self.closed else np.clip(nu, a, b)
            if not self.closed:  # the end points are interpolated at the ends
                nu[0], nu[-1] = a, b
            nd = np.linalg.norm(spline(nu) - q, axis=1)
            # a step that does not go farther (to rounding: at the foot point the
            # distance is flat, a strict test would stop Newton sqrt(eps) short of it)
            better = nd <= dist + 8 * _EPS
            if not better.any():
                break
            u = np.where(better, nu, u)
            dist = np.where(better, nd, dist)
            if np.abs(step).max() <= 4 * _EPS * (b - a):
                break
        return u, dist

    def fit(self, n: int, knots: FloatArray | None = None, u: FloatArray | None = None,
            rounds: int = _CORRECTIONS) -> _Fit | None:
        """The least-squares fit with n control points (on ``knots``, or placed ones).

        ``u`` starts the parameter correction (the points' initial parameters
        by default); at most ``rounds`` fits.
        """
        knots = self.knots(n) if knots is None else knots
        if u is None:
            u = self.u0[:-1].copy() if self.closed else self.u0.copy()
        ctrl = self._solve(knots, u, n)
        if ctrl is None:
            return None
        spline = self._curve(ctrl, knots)
        u, dist = self._project(spline, knots, u)
        best = _Fit(n, ctrl, knots, u, dist, float(dist.max()) * self.scale)
        sse = float(dist @ dist)
        damping = _DAMPING
        refused = slow = stalled = 0
        for step in range(rounds - 1):
            if best.deviation <= self.tol or sse == 0.0:
                break
            trial = self._solve_tangent(knots, u, n, spline, damping)
            if trial is None:
                break
            tspline = self._curve(trial, knots)
            tu, tdist = self._project(tspline, knots, u)
            tdev = float(tdist.max()) * self.scale
            # the largest distance no longer falling: another round is unlikely to matter
            stalled = stalled + 1 if tdev > (1.0 - _PROGRESS) * best.deviation else 0
            if tdev < best.deviation:
                # the rate of this step would not reach tol within the rounds left
                rate = tdev / best.deviation
                hopeless = (tdev > self.tol and step + 2 < rounds
                            and np.log(self.tol / tdev) / np.log(rate)
                            > _HOPELESS * (rounds - step - 2))
                best = _Fit(n, trial, knots, tu, tdist, tdev)
                if hopeless:
                    break
            if stalled >= _STALLED:
                break
            tsse = float(tdist @ tdist)
            if tsse < sse:  # accepted: less damping
                gain = 1.0 - tsse / sse
                spline, u, sse = tspline, tu, tsse
                damping = max(damping * 0.25, _MIN_DAMPING)
                refused = 0
                slow = slow + 1 if gain < _CONVERGED else 0
                if slow >= 2:
                    break
            else:           # refused: more damping (1 is plain parameter correction)
                damping = min(damping * 8.0, 1.0)
                refused += 1
                if refused >= 3:
                    break
        return best

    def _ok(self, fit: _Fit | None) -> bool:
        return fit is not None and fit.deviation <= self.tol

    # the count search -----------------------------------------------------------------
    def search(self, cap: int) -> _Fit:
        p = self.p
        n = p + 1
        bad = p  # the largest count known to fail
        last: _Fit | None = None
        while True:
            fit = self.fit(n)
            if self._ok(fit):
                assert fit is not None
                good = fit
                break
            last = fit if fit is not None else last
            bad = n
            if n >= cap:
                dev = last.deviation if last is not None else float("inf")
                raise ApproximationError(
                    f"no curve of degree {p} with at most {cap} control points is within"
                    f" tol = {fmt(self.tol)} of the {self.m} points: the deviation reached is"
                    f" {dev:.3e} with {n} control points"
                    + (" (one per point: tol is below what float64 resolves here)"
                       if cap == self.m else "; raise max_control_points or tol"),
                    tol=self.tol, deviation=dev, n_control=n)
            if n < _STEP_ONE_BELOW:
                step = 1
            else:
                dev = fit.deviation if fit is not None else np.inf
                guess = n * (dev / self.tol) ** (1.0 / (p + 1))
                step = int(np.clip(np.ceil(guess) - n, max(1, n // 10), n))
            n = min(n + step, cap)
        while good.n - bad > 1:
            mid = (good.n + bad) // 2
            fit = self.fit(mid)
            if self._ok(fit):
                assert fit is not None
                good = fit
            else:
                bad = mid
        if good.n >= p + 3:  # knots where the error is: often fewer control points
            start = self.fit(max(p + 1, good.n // 2))
            if start is not None:
                finer = self.refine(start, good.n - 1)
                if finer is not None:
                    good = finer
        return self.prune(good)

    def refine(self, fit: _Fit, limit: int) -> _Fit | None:
        """Insert knots in the spans where the error is largest until within tol.

        Each round inserts ``max(1, n // 20)`` knots, one in each of the worst
        spans above ``tol`` (between the two middle parameters of the span's
        points); None when ``limit`` control points would not do.
        """
        p = self.p
        while True:
            knots = fit.knots
            br = knots if self.closed else knots[p: fit.n + 1]
            span = np.clip(np.searchsorted(br, fit.u, side="right") - 1, 0, br.size - 2)
            worst = np.zeros(br.size - 1)
            np.maximum.at(worst, span, fit.dist)
            counts = np.bincount(span, minlength=br.size - 1)
            order = [int(i) for i in np.argsort(-worst)
                     if worst[i] * self.scale > self.tol and counts[i] >= 2]
            take = order[: max(1, fit.n // 20)]
            if not take or fit.n + len(take) > limit:
                return None
            new = []
            for i in take:
                inside = np.sort(fit.u[span == i])
                k = inside.size // 2
                x = 0.5 * (inside[k - 1] + inside[k])
                if br[i] < x < br[i + 1]:
                    new.append(x)
            if not new:
                return None
            grown = np.sort(np.concatenate([knots, new]))
            nxt = self.fit(fit.n + len(new), grown)
            if nxt is None:
                return None
            fit = nxt
            if self._ok(fit):
                return fit


    def prune(self, fit: _Fit) -> _Fit:
        """Remove every interior knot that can go while the fit stays within tol.

        Knots are tried in the order of the largest distance in their two
        spans (the least needed first), several non-adjacent ones at a time
        (the batch doubles after a success and halves after a failure); each
        trial is the least-squares fit on the remaining knots with parameter
        correction started from the current foot parameters.  A knot whose
        single removal fails is kept while the others are tried; when a knot
        went after one was kept, the kept ones are tried again, until a whole
        pass keeps every knot: no interior knot of the result can go alone.
        """
        p = self.p
        kept: set[float] = set()
        batch = 1
        removed = False   # since the last knot was kept: another pass tries them again
        while fit.n - 1 >= p + 1:
            knots = fit.knots
            br = knots if self.closed else knots[p: fit.n + 1]
            if br.size <= 2:
                break
            span = np.clip(np.searchsorted(br, fit.u, side="right") - 1, 0, br.size - 2)
            worst = np.zeros(br.size - 1)
            np.maximum.at(worst, span, fit.dist)
            score = np.maximum(worst[:-1], worst[1:])       # of br[1:-1]
            take: list[int] = []
            for i in np.argsort(score, kind="stable").tolist():
                if float(br[i + 1]) in kept or i - 1 in take or i + 1 in take:
                    continue
                take.append(i)
                if len(take) == batch:
                    break
            if not take:
                if not removed or not kept:
                    break
                kept.clear()
                removed = False
                continue
            first = 1 if self.closed else p + 1
            trial = self.fit(fit.n - len(take), np.delete(knots, [first + i for i in take]),
                             fit.u, _TRIAL_ROUNDS)
            if self._ok(trial):
                assert trial is not None
                fit = trial
                batch *= 2
                removed = bool(kept)
            elif len(take) > 1:
                batch = max(1, len(take) // 2)
            else:
                kept.add(float(br[take[0] + 1]))
                batch = 1
        return fit


def _banded_normal(vals: FloatArray, cols: NDArray[np.intp], rhs: FloatArray, k: int,
                   p: int) -> FloatArray | None:
    """Banded Cholesky of the normal equations (as scipy's ``make_lsq_spline``), if well posed.

    Refused (None) when the factorization fails or the band's smallest pivot is
    below ``1e-8`` of the largest diagonal entry (the normal equations square
    the conditioning: then the QR route is taken).
    """
    band = np.zeros((p + 1, k))
    for a in range(p + 1):
        ca = cols[:, a]
        for b in range(a, p + 1):
            band[b - a] += np.bincount(ca, vals[:, a] * vals[:, b], minlength=k)[:k]
    b_rhs = np.zeros((k, rhs.shape[1]))
    for a in range(p + 1):
        for j in range(rhs.shape[1]):
            b_rhs[:, j] += np.bincount(cols[:, a], vals[:, a] * rhs[:, j], minlength=k)[:k]
    return _cholesky_band(band[: min(p, k - 1) + 1], b_rhs)


def _cholesky_band(band: FloatArray, rhs: FloatArray) -> FloatArray | None:
    """Solve with the lower band of a symmetric positive definite matrix, if well posed.

    None when the factorization fails, its smallest pivot is below ``1e-8``
    of the largest diagonal entry or the solution is not finite.
    """
    from scipy.linalg import cho_solve_banded, cholesky_banded

    try:
        chol = cholesky_banded(band, lower=True)
    except np.linalg.LinAlgError:
        return None
    if not chol[0].min() ** 2 > 1e-8 * band[0].max():
        return None
    x = cho_solve_banded((chol, True), rhs)
    return np.asarray(x) if np.isfinite(x).all() else None


@cache
def _band_pattern(pp: int, dim: int) -> tuple[NDArray[np.intp], ...]:
    """The (a, b, d, e) of a point's normal-matrix entries on or below the diagonal.

    Basis functions a, b of the point (consecutive columns), coordinates d, e;
    the entry's offset below the diagonal is ``(b - a) * dim + e - d``.
    """
    a, b, d, e = (x.ravel() for x in np.meshgrid(np.arange(pp), np.arange(pp), np.arange(dim),
                                                 np.arange(dim), indexing="ij"))
    keep = (b - a) * dim + (e - d) >= 0
    return a[keep], b[keep], d[keep], e[keep]


def _banded_solve(index: NDArray[np.intp], vals: FloatArray, rhs: FloatArray, size: int,
                  width: int) -> FloatArray | None:
    """Solve the symmetric positive definite band system given by its entries.

    ``index`` is ``offset * size + column`` of each entry of the lower band
    (repeated ones summed); None when the banded Cholesky factorization fails
    or its smallest pivot is below ``1e-8`` of the largest diagonal entry.
    """
    band = np.asarray(np.bincount(index.ravel(), vals.ravel(), minlength=width * size)
                      [: width * size].reshape(width, size), dtype=np.float64)
    return _cholesky_band(band[: min(width, size)], rhs)


def _general(vals: FloatArray, cols: NDArray[np.intp], rhs: FloatArray,
             k: int) -> FloatArray | None:
    """QR least squares (dense; sparse LU of the augmented system when that is large)."""
    m = vals.shape[0]
    if m * k <= 4_000:
        a = np.zeros((m, k))
        np.add.at(a, (np.repeat(np.arange(m), vals.shape[1]), cols.ravel()), vals.ravel())
        x, _, rank, _ = np.linalg.lstsq(a, rhs, rcond=None)
        return np.asarray(x) if rank == k and np.isfinite(x).all() else None
    from scipy.sparse import coo_array
    from scipy.sparse.linalg import splu

    rows = np.repeat(np.arange(m), vals.shape[1])
    cc, vv = cols.ravel(), vals.ravel()
    big = coo_array((np.concatenate([np.ones(m), vv, vv]),
                     (np.concatenate([np.arange(m), rows, m + cc]),
                      np.concatenate([np.arange(m), m + cc, rows]))),
                    shape=(m + k, m + k)).tocsc()
    try:
        x = splu(big).solve(np.vstack([rhs, np.zeros((k, rhs.shape[1]))]))[m:]
    except RuntimeError:  # exactly singular: a span without parameters
        return None
    return np.asarray(x) if np.isfinite(x).all() else None
