"""Global interpolation of any degree: ``interpolate_curve`` (The NURBS Book, 9.2).

Open curves: with parameters ``u_0 < ... < u_n`` (chord length by default) and
``m`` tangent constraints at any subset of the points, the clamped curve of
degree p has ``n + 1 + m`` control points; its knots average the parameter
sequence in which each constrained parameter appears twice (the averaging
technique of The NURBS Book, eq. 9.8, extended as in 9.2.2), which keeps the
collocation matrix totally positive and banded.  Rows are ``N_i(u_k)`` for the
points and ``N_i'(u_k)`` for the tangents; the sparse system is solved by LU.

Closed curves: ``closed=True`` builds the periodic curve of degree p through
the n points (the last parameter closes the loop at ``points[0]``), C^(p-1)
everywhere, seam included: knots at the parameters for odd degrees and at the
midpoints for even ones (Schoenberg-Whitney), and the cyclic collocation
system.  With ``m`` tangents as well the curve has ``n + m`` control points
and its period knots are the periodic averages of the parameter sequence in
which each constrained parameter appears twice (``p`` consecutive values,
centred on each entry for odd p and between two for even p: without tangents
the same rule gives the parameters and the midpoints of uniform data); the
seam is then the first of those knots, not ``points[0]``'s parameter.
Degree 1 with tangents is refused: a closed polyline's tangent at a point is
either side's chord, not a free vector.

``knots=`` (open curves) replaces the averaged knots by a given clamped
vector of ``n + m + p + 1`` knots -- e.g. OCCT's ``GeomAPI_Interpolate``
knots, which sit at the parameters with a double knot at every interior
point with a tangent -- so that two implementations can be compared on the
same spline space.

Tangents are derivatives with respect to the curve's parameter (as scipy's
``make_interp_spline`` boundary derivatives and OCCT's ``Load(..., False)``):
with chord-length parameters a unit tangent is a unit-speed derivative.

Examples
--------
>>> import numpy as np
>>> from splinecad import interpolate_curve
>>> pts = np.array([[0, 0], [1, 2], [3, 2], [4, 0], [5, 1]], dtype=float)
>>> c = interpolate_curve(pts, degree=4, parameters="uniform")
>>> c.degree, c.n_control, bool(np.allclose(c([0, 1, 2, 3, 4]), pts))
(4, 5, True)
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_degree, as_float_array, fmt
from ._scale import exponent
from .bspline import BSplineCurve
from .errors import (
    DimensionError,
    InterpolationError,
    KnotVectorError,
    ParameterError,
    TangentError,
)

__all__ = ["interpolate_curve"]

FloatArray = NDArray[np.float64]


def _tangent_rows(tangents: Any, n_points: int, dim: int) -> tuple[NDArray[np.intp], FloatArray]:
    """Indices and vectors of the tangent constraints."""
    if tangents is None:
        return np.zeros(0, dtype=np.intp), np.zeros((0, dim))
    if isinstance(tangents, dict):
        idx = []
        vec = []
        for k, v in sorted(tangents.items()):
            if isinstance(k, bool) or not isinstance(k, (int, np.integer)):
                raise TangentError(f"tangents keys must be point indices, got {k!r}")
            i = int(k) + (n_points if int(k) < 0 else 0)
            if not 0 <= i < n_points:
                raise TangentError(f"tangents index {k} is outside 0..{n_points - 1}")
            row = as_float_array(v, f"tangents[{k}]", ndim=1)
            if row.size != dim:
                raise TangentError(f"tangents[{k}] must have {dim} components, got {row.size}")
            idx.append(i)
            vec.append(row)
        if len(set(idx)) != len(idx):
            raise TangentError("tangents names the same point twice")
        return np.array(idx, dtype=np.intp), np.array(vec, dtype=np.float64).reshape(-1, dim)
    tan = as_float_array(tangents, "tangents", finite=False)
    if tan.ndim != 2 or tan.shape[1] != dim or tan.shape[0] not in (2, n_points):
        raise TangentError(
            f"tangents must have shape (2, {dim}) (the ends) or ({n_points}, {dim}) (rows of"
            f" NaN for points without one), or be a dict {{index: vector}}; got {tan.shape}"
        )
    if tan.shape[0] == 2 and n_points != 2:
        return np.array([0, n_points - 1], dtype=np.intp), tan.copy()
    given = ~np.isnan(tan).all(axis=1)
    if not np.isfinite(tan[given]).all():
        raise TangentError("tangents rows must be all finite or all NaN (no tangent there)")
    return np.flatnonzero(given).astype(np.intp), tan[given]


def interpolate_curve(points: ArrayLike, *, degree: int = 3,
                      parameters: str | ArrayLike = "chord", tangents: Any = None,
                      closed: bool = False, knots: ArrayLike | None = None) -> BSplineCurve:
    """The B-spline of ``degree`` through ``points`` (global interpolation).

    Parameters
    ----------
    points : (n, dim) array_like
        At least ``degree + 1`` points (open), or ``degree + 1`` distinct ones
        (closed; do not repeat the first point at the end).
    degree : int
        Any degree >= 1 (cubic by default).
    parameters : {"chord", "centripetal", "uniform"} or array_like
        The parameter of each point (``n + 1`` values when ``closed``: the last
        one is where the loop closes), strictly increasing.
    tangents : dict {index: (dim,)}, (2, dim) or (n, dim) array_like, optional
        Derivatives ``C'(u_k)`` at any subset of the points: a dict by point
        index, the two end tangents (open curves), or one row per point with
        NaN rows where there is none.
    closed : bool
        A periodic curve, C^(degree - 1) at the seam too (degree >= 2 when
        there are tangents).
    knots : array_like, optional
        Open curves: a clamped knot vector from the first to the last
        parameter with ``n + m + degree + 1`` entries (m tangents) instead of
        the averaged one; the system must satisfy Schoenberg-Whitney.

    Raises
    ------
    InterpolationError, ParameterError, TangentError, DimensionError, DegreeError

    Examples
    --------
    >>> import numpy as np
    >>> from splinecad import interpolate_curve
    >>> sq = interpolate_curve([[1, 0], [0, 1], [-1, 0], [0, -1]], closed=True)
    >>> sq.is_periodic, bool(np.allclose(sq(sq.domain[0]), [1, 0]))
    (True, True)
    >>> c = interpolate_curve([[0, 0], [1, 1], [2, 0]], degree=2, tangents={1: [1.0, 0.0]})
    >>> c.n_control, bool(np.allclose(c.derivatives(c.domain[1] / 2, 1)[1], [1, 0]))
    (4, True)
    >>> loop = interpolate_curve([[1, 0], [0, 1], [-1, 0], [0, -1]], closed=True,
    ...                          parameters="uniform", tangents={0: [0.0, 1.5]})
    >>> len(loop.periodic_control_points), bool(np.allclose(loop.derivatives(0.0, 1)[1],
    ...                                                         [0, 1.5]))
    (5, True)
    """

    p = as_degree(degree)
    pts = as_float_array(points, "points")
    if pts.ndim != 2 or pts.shape[1] < 1:
        raise DimensionError(f"points must have shape (n, dim), got {pts.shape}")
    n, dim = pts.shape
    if n < p + 1:
        raise InterpolationError(f"degree {p} needs at least degree + 1 = {p + 1} points,"
                                 f" got {n}")
    u = checked_parameters(pts, parameters, bool(closed))
    if closed:
        if knots is not None:
            raise InterpolationError("knots= is for open curves (closed=False)")
        if isinstance(tangents, (list, tuple, np.ndarray)) and np.shape(tangents)[:1] == (2,) \
                and n != 2:
            raise TangentError("a closed curve has no end tangents: give a dict {index:"
                               " vector} or one row per point (NaN rows where none)")
        idx, tan = _tangent_rows(tangents, n, dim)
        if idx.size == 0:
            return _closed(pts, u, p)
        if p == 1:
            raise TangentError("degree 1 closed curves cannot take tangents (a polyline's"
                               " tangent at a point is a chord's); use degree >= 2")
        return _closed_tangents(pts, u, p, idx, tan)
    idx, tan = _tangent_rows(tangents, n, dim)
    return _open(pts, u, p, idx, tan, None if knots is None else _given_knots(knots, u, p,
                                                                              n + idx.size))


def _given_knots(knots: ArrayLike, u: FloatArray, p: int, count: int) -> FloatArray:
    from .errors import KnotVectorError

    k = as_float_array(knots, "knots", ndim=1)
    if k.size != count + p + 1:
        raise KnotVectorError(f"knots must have n + m + degree + 1 = {count + p + 1} entries"
                              f" ({count} control points), got {k.size}")
    if (np.diff(k) < 0).any():
        raise KnotVectorError("knots must be non-decreasing")
    if not ((k[: p + 1] == u[0]).all() and (k[-p - 1:] == u[-1]).all()):
        raise KnotVectorError(f"knots must be clamped at the first and last parameter"
                              f" ({u[0]!r}, {u[-1]!r}) with multiplicity degree + 1 = {p + 1}")
    return k


def _open(pts: FloatArray, u: FloatArray, p: int, idx: NDArray[np.intp],
          tan: FloatArray, given: FloatArray | None = None) -> BSplineCurve:
    from scipy.sparse import vstack
    from scipy.sparse.linalg import splu

    from .basis import design_matrix

    n = pts.shape[0]
    seq = np.sort(np.concatenate([u, u[idx]]))
    big_n = seq.size  # control points
    inner = np.array([seq[j: j + p].mean() for j in range(1, big_n - p)])
    knots = np.concatenate([np.full(p + 1, u[0]), inner, np.full(p + 1, u[-1])]) \
        if given is None else given
    rows = design_matrix(knots, p, u)
    if idx.size:
        rows = vstack([rows, design_matrix(knots, p, u[idx], nu=1)])
    rhs = np.vstack([pts, tan]) if idx.size else pts
    try:
        lu = splu(rows.tocsc())
        ctrl = lu.solve(rhs)
        # one step of iterative refinement: a componentwise backward-stable solve (Skeel),
        # which rows of very different scales (points and tangents) need
        ctrl = ctrl + lu.solve(rhs - rows @ ctrl)
    except RuntimeError as exc:  # singular: Schoenberg-Whitney fails for these constraints
        raise InterpolationError(f"the interpolation system is singular ({exc}); tangents at"
                                 " neighbouring points may conflict") from None
    if not np.isfinite(ctrl).all():
        raise InterpolationError("the interpolation system is singular for these data")
    del n
    return BSplineCurve(ctrl, knots, p)


def _closed(pts: FloatArray, u: FloatArray, p: int) -> BSplineCurve:
    from scipy.linalg import solve

    from .knots import check_extension

    n = pts.shape[0]
    with np.errstate(over="ignore"):  # beyond the float range: refused below
        period = u[-1] - u[0]
    if p % 2 == 1:
        tau = u.copy()
    else:
        mid = 0.5 * u[:-1] + 0.5 * u[1:]  # halves first: no overflow near 1e308
        with np.errstate(over="ignore"):
            tau = np.append(mid, mid[0] + period)
    try:  # the closed curve's knots one period away must exist and repeat the period's
        check_extension(tau, p, n, name="parameters")
    except KnotVectorError as exc:
        raise ParameterError(str(exc)) from None
    # the cyclic collocation matrix: the closed curve with the identity as control points
    unit = BSplineCurve.closed(np.eye(n), p, knots=tau)
    a, b = unit.domain
    x = a + np.mod(u[:-1] - a, period)
    x[x >= b] = a
    mat = unit(x)
    # solved for the points times an exact power of two (the system is linear in them):
    # coordinates near 1e308 or 1e-308 neither overflow nor lose bits on the way
    f = exponent(pts)
    try:
        ctrl = solve(mat, np.ldexp(pts, -f))
    except np.linalg.LinAlgError as exc:
        raise InterpolationError(f"the closed interpolation system is singular ({exc})") from None
    with np.errstate(over="ignore"):
        ctrl = np.ldexp(ctrl, f)
    if not np.isfinite(ctrl).all():
        i = np.unravel_index(int(np.argmax(~np.isfinite(ctrl))), ctrl.shape)
        raise InterpolationError(
            f"the closed curve through these points needs control points beyond the float"
            f" range (control_points[{i[0]}, {i[1]}] = {ctrl[i]!r}, the points reach"
            f" {fmt(float(np.abs(pts).max()))}): it cannot be represented; scale the points down"
        )
    return BSplineCurve.closed(ctrl, p, knots=tau)


def _closed_tangents(pts: FloatArray, u: FloatArray, p: int, idx: NDArray[np.intp],
                     tan: FloatArray) -> BSplineCurve:
    """The periodic interpolant with tangents: n + m control points, averaged knots."""
    from scipy.linalg import solve

    n = pts.shape[0]
    period = u[-1] - u[0]
    seq = np.sort(np.concatenate([u[:-1], u[idx]]))
    big = seq.size
    # periodic averages of p consecutive entries, centred on entry j (odd p) or between
    # entries j and j + 1 (even p)
    ext = np.concatenate([seq[-p:] - period, seq, seq[:p] + period])
    start = p - (p - 1) // 2
    tau = np.array([ext[start + j: start + j + p].mean() for j in range(big)])
    tau = np.append(tau, tau[0] + period)
    if (np.diff(tau) <= 0).any():
        raise InterpolationError("the tangent constraints leave an empty knot span")
    unit = BSplineCurve.closed(np.eye(big), p, knots=tau)
    a, b = unit.domain

    def wrap(x: FloatArray) -> FloatArray:
        w = a + np.mod(x - a, period)
        w[w >= b] = a
        return np.asarray(w)
    rows = unit(wrap(u[:-1]))
    drows = unit.derivatives(wrap(u[idx]), 1)[:, 1]
    # rows equilibrated by exact powers of two: derivative rows scale as 1/period (a
    # period near 1e270 made them 1e-270 next to rows of one), and the right-hand side
    # is solved scaled into [-1, 1] (neither overflows nor loses bits)
    e = exponent([period])
    rhs = np.vstack([pts, np.ldexp(tan, e)])
    f = exponent(rhs)
    mat = np.vstack([rows, np.ldexp(drows, e)])
    try:
        ctrl = solve(mat, np.ldexp(rhs, -f))
    except np.linalg.LinAlgError as exc:
        raise InterpolationError(f"the closed interpolation system with tangents is singular"
                                 f" ({exc}); tangents at neighbouring points may conflict"
                                 ) from None
    if not np.isfinite(ctrl).all():
        raise InterpolationError("the closed interpolation system with tangents is singular")
    with np.errstate(over="ignore"):
        ctrl = np.ldexp(ctrl, f)
    if not np.isfinite(ctrl).all():
        raise InterpolationError(
            "the closed curve through these points and tangents needs control points"
            f" beyond the float range (the points reach {fmt(float(np.abs(pts).max()))});"
            " scale the points down")
    del n
    return BSplineCurve.closed(ctrl, p, knots=tau)


def checked_parameters(pts: FloatArray, parameters: str | ArrayLike, closed: bool
                       ) -> FloatArray:
    """The points' parameters (a named kind or given), checked: one per point, increasing.

    A closed curve's have one more value, where the loop closes.  Shared by
    :func:`interpolate_curve` and :func:`splinecad.approximate_curve`.

    Raises
    ------
    ParameterError
        An unknown kind, the wrong number of values, or values that do not
        strictly increase (naming the first pair).
    """
    from .interpolate import point_parameters

    if isinstance(parameters, str) and parameters not in ("chord", "centripetal", "uniform"):
        raise ParameterError(f"parameters must be 'chord', 'centripetal', 'uniform' or an"
                             f" array, got {parameters!r}")
    n = pts.shape[0]
    u = point_parameters(pts, parameters, closed=closed)  # type: ignore[arg-type]
    want = n + 1 if closed else n
    if u.shape != (want,):
        raise ParameterError(f"parameters must have {want} values for {n} points"
                             f"{' (closed: one more, where the loop closes)' if closed else ''},"
                             f" got shape {u.shape}")
    d = np.diff(u)
    if not (d > 0).all():
        i = int(np.argmax(~(d > 0)))
        raise ParameterError(f"parameters must be strictly increasing: parameters[{i + 1}] ="
                             f" {u[i + 1]!r} <= parameters[{i}] = {u[i]!r}"
                             " (coincident consecutive points?)")
    return np.asarray(u, dtype=np.float64)
