"""C2 cubic interpolation: the seed's tridiagonal system for the tangents.

With parameters ``t_0 < ... < t_N``, ``dt_i = t_i+1 - t_i`` and chord slopes
``s_i = (P_i+1 - P_i) / dt_i``, C2 continuity of the Hermite segments at every
interior ``t_i`` gives the seed's system for the tangents ``P'_i``::

    dt_i P'_i-1 + 2 (dt_i-1 + dt_i) P'_i + dt_i-1 P'_i+1 = 3 (dt_i s_i-1 + dt_i-1 s_i)

(``d (N - 1)`` equations for ``d (N + 1)`` unknowns).  One end condition at each
end closes it; "periodic" closes it cyclically instead.  The system is solved in
O(N) with a banded LU (:func:`scipy.linalg.solve_banded`), and for "periodic"
with the Sherman–Morrison correction of the cyclic corners.

The result is an exact clamped cubic :class:`~splinecad.BSplineCurve` with a
simple knot at every interior parameter (C2), whose parameter is the
interpolation parameter: ``curve(t_i) == P_i``.  The de Boor points are the
blossoms ``f(t_i-1, t_i, t_i+1) = P_i + (dt_i - dt_i-1)/3 P'_i - dt_i-1 dt_i/6 P''_i``
of the Hermite data.

Examples
--------
>>> import numpy as np
>>> from splinecad import interpolate_cubic
>>> pts = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0]])
>>> c = interpolate_cubic(pts, parameters="uniform")
>>> c.knots
array([0., 0., 0., 0., 1., 2., 3., 3., 3., 3.])
>>> bool(np.allclose(c([0.0, 1.0, 2.0, 3.0]), pts))
True
>>> bool(np.abs(c.derivatives(0.0, 2)[2]).max() < 1e-12)   # natural end
True
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_float_array, check_finite, check_increasing
from ._scale import exponent, norm
from .bspline import BSplineCurve
from .errors import (
    DimensionError,
    InterpolationError,
    KnotVectorError,
    ParameterError,
    TangentError,
)
from .hermite import check_finite_result, check_parameter_gaps
from .knots import MIN_GAP, check_extension

__all__ = ["interpolate_cubic", "point_parameters", "END_CONDITIONS", "MIN_POINTS"]

FloatArray = NDArray[np.float64]
EndCondition = Literal["clamped", "natural", "chord", "parabolic", "not-a-knot", "periodic"]
ParameterMethod = Literal["uniform", "chord", "centripetal"]
EndSpec = EndCondition | tuple[EndCondition, EndCondition]

END_CONDITIONS = ("clamped", "natural", "chord", "parabolic", "not-a-knot", "periodic")
#: The fewest points each end condition needs.
MIN_POINTS = {"clamped": 2, "natural": 2, "chord": 2, "parabolic": 3, "not-a-knot": 4,
              "periodic": 3}


def _as_points(points: ArrayLike) -> FloatArray:
    pts = as_float_array(points, "points", finite=False)
    if pts.ndim != 2 or pts.shape[1] < 1:
        raise DimensionError(
            f"points must have shape (n, dim), e.g. [[x0, y0], [x1, y1], ...]; got shape"
            f" {pts.shape}"
        )
    n, dim = pts.shape
    if dim > n and dim > 3:
        raise DimensionError(
            f"points has shape {pts.shape}: {n} points in {dim} dimensions (more dimensions"
            f" than points) looks transposed, e.g. scipy splprep's (dim, n) layout; pass"
            f" points.T, an array of shape ({dim}, {n})"
        )
    check_finite(pts, "points")
    return pts


def _differences(ptsT: FloatArray, closed: bool) -> FloatArray:
    """(dim, N) chord vectors of the (dim, N + 1) points (closing chord last if ``closed``)."""
    n = ptsT.shape[1]
    diffs = np.empty((ptsT.shape[0], n if closed else n - 1))
    np.subtract(ptsT[:, 1:], ptsT[:, :-1], out=diffs[:, : n - 1])
    if closed:
        np.subtract(ptsT[:, 0], ptsT[:, -1], out=diffs[:, -1])
    return diffs


def _chord_lengths(diffs: FloatArray, pts: FloatArray, closed: bool) -> FloatArray:
    """Chord lengths; zero chords refused.

    The squares overflow above about 1e154 and underflow below 1e-154: such
    chords are measured again with ``hypot`` (no squares).
    """
    with np.errstate(over="ignore", under="ignore"):
        lengths = np.sqrt(np.einsum("ij,ij->j", diffs, diffs))
    odd = ~((lengths > 1e-150) & (lengths < 1e150))
    if odd.any():
        lengths[odd] = norm(diffs[:, odd], axis=0)
    zero = lengths == 0.0
    if zero.any():
        i = int(np.argmax(zero))
        if closed and i == pts.shape[0] - 1:
            raise InterpolationError(
                f"points[{i}] repeats points[0] (a zero closing chord); a closed curve closes"
                " by itself, so give each point once and do not repeat the first at the end"
            )
        raise InterpolationError(
            f"consecutive points must differ: points[{i + 1}] = points[{i}] ="
            f" {pts[i].tolist()} (a zero chord)"
        )
    return lengths


def point_parameters(points: ArrayLike, method: ParameterMethod | ArrayLike = "chord", *,
                     closed: bool = False) -> FloatArray:
    """Parameters for interpolating ``points``: uniform, chord length or centripetal.

    ``"uniform"`` gives ``0, 1, ..., N``; ``"chord"`` the cumulative chord
    lengths from 0; ``"centripetal"`` the cumulative square roots of the chord
    lengths.  With ``closed`` the closing chord back to ``points[0]`` adds one
    more value (the parameter where the curve closes).  An array is validated
    and returned as float64.

    Examples
    --------
    >>> point_parameters([[0, 0], [3, 4], [3, 5]])
    array([0., 5., 6.])
    >>> point_parameters([[0, 0], [4, 0], [4, 1]], "centripetal", closed=True)
    array([0.        , 2.        , 3.        , 5.03054318])
    """
    pts = _as_points(points)
    diffs = _differences(np.ascontiguousarray(pts.T), closed)
    return _parameters(pts, diffs, method, closed)


def _parameters(pts: FloatArray, diffs: FloatArray, method: ParameterMethod | ArrayLike,
                closed: bool) -> FloatArray:
    count = pts.shape[0] + (1 if closed else 0)
    with np.errstate(over="ignore", invalid="ignore"):
        chords = _chord_lengths(diffs, pts, closed)
    if not np.isfinite(chords).all() and np.isfinite(pts).all():
        # chords of finite points beyond the float range (coordinates near 1e308): the
        # chords of the points times an exact power of two, which scales every chord
        # alike (as the parameters are scaled where their sum overflows)
        shrink = 2 + int(np.ceil(0.5 * np.log2(max(pts.shape[1], 1))))
        diffs = _differences(np.ldexp(np.ascontiguousarray(pts.T), -shrink), closed)
        chords = _chord_lengths(diffs, pts, closed)
    if isinstance(method, str):
        if method == "uniform":
            return np.arange(count, dtype=np.float64)
        if method == "chord":
            steps = chords
        elif method == "centripetal":
            steps = np.sqrt(chords)
        else:
            raise ParameterError(
                "parameters must be 'uniform', 'chord', 'centripetal' or an increasing array;"
                f" got {method!r}"
            )
        out = np.empty(count)
        out[0] = 0.0
        with np.errstate(over="ignore"):
            np.cumsum(steps, out=out[1:])
        if not (np.isfinite(out[-1]) and steps.min() >= MIN_GAP):
            # lengths beyond the float range (or below MIN_GAP): one exact power of two
            np.cumsum(np.ldexp(steps, -exponent(steps)), out=out[1:])
        if closed and out[-1] > 0.25 * np.finfo(float).max:
            # a closed curve needs knots up to two periods away: parameters this close to
            # the float range are scaled by 1/4 (exactly) so that they exist
            out = np.ldexp(out, -2)
        flat = np.flatnonzero(np.diff(out) <= 0)
        if flat.size:
            i = int(flat[0])
            raise ParameterError(
                f"{method} parameters do not increase from points[{i}] to points[{i + 1}]:"
                f" the step {steps[i]!r} vanishes next to the accumulated {out[i]!r} in"
                " floating point; pass parameters explicitly (e.g. 'uniform')"
            )
        check_parameter_gaps(out)
        return out
    t = as_float_array(method, "parameters")
    if t.ndim != 1 or t.size != count:
        what = "one per point plus the closing parameter" if closed else "one per point"
        raise ParameterError(
            f"parameters must have {count} values ({what}; {pts.shape[0]} points), got shape"
            f" {t.shape}"
        )
    check_increasing(t, "parameters", ParameterError, strict=True)
    check_parameter_gaps(t)
    return t


def unit_parameters(t: FloatArray) -> tuple[FloatArray, int]:
    """Public-internal: ``(t * 2**-e, e)``, the parameters exactly scaled to steps of at most 1.

    The fitting formulas are homogeneous in the steps, so computing with these
    gives the same control points bit for bit, without products of steps that
    overflow (steps near 1e160 and above) or steps that overflow themselves.
    Tangents with respect to the scaled parameter are ``2**e`` times the true ones.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        dt = t[1:] - t[:-1]
        e = exponent(dt) if np.isfinite(dt).all() else exponent(t[1:] * 0.5 - t[:-1] * 0.5) + 1
    return np.ldexp(t, -e), e


def _data_exponent(pts: FloatArray) -> int:
    """An exact scale 2**f for coordinates far outside +-2**1000 (0 in between)."""
    f = exponent(pts)
    return f if not -1000 <= f <= 1000 else 0


def _parse_end(end: object) -> tuple[str, str]:
    if isinstance(end, str):
        pair: tuple[object, object] = (end, end)
    elif isinstance(end, Sequence) and len(end) == 2:
        pair = (end[0], end[1])
    else:
        raise InterpolationError(
            f"end must be one of {', '.join(END_CONDITIONS)} or a (start, end) pair; got {end!r}"
        )
    for e in pair:
        if e not in END_CONDITIONS:
            raise InterpolationError(
                f"end must be one of {', '.join(END_CONDITIONS)}; got {e!r}"
            )
    start, stop = str(pair[0]), str(pair[1])
    if (start == "periodic") != (stop == "periodic"):
        raise InterpolationError(f"'periodic' applies to both ends at once; got end={end!r}")
    return start, stop


def _parse_tangents(tangents: Any, ends: tuple[str, str],
                    dim: int) -> list[FloatArray | None]:
    clamped = [e == "clamped" for e in ends]
    if tangents is None:
        if any(clamped):
            raise TangentError(
                "end='clamped' needs tangents=(start, end), the derivatives with respect to the"
                " parameter at the first and last point"
            )
        return [None, None]
    if not any(clamped):
        raise TangentError(
            f"tangents are used only with end='clamped', but end={ends[0]!r}/{ends[1]!r};"
            " pass end='clamped' to prescribe the end tangents"
        )
    if isinstance(tangents, np.ndarray) or not isinstance(tangents, Sequence):
        pair = as_float_array(tangents, "tangents")
        if pair.ndim != 2 or pair.shape[0] != 2:
            raise TangentError(
                f"tangents must be a (start, end) pair of shape (2, {dim}), got shape {pair.shape}"
            )
        items: list[Any] = [pair[0], pair[1]]
    else:
        if len(tangents) != 2:
            raise TangentError(
                f"tangents must be a (start, end) pair, got {len(tangents)} entries"
            )
        items = [tangents[0], tangents[1]]
    out: list[FloatArray | None] = []
    for k, (item, is_clamped) in enumerate(zip(items, clamped)):
        which = ("start", "end")[k]
        if item is None:
            if is_clamped:
                raise TangentError(f"the {which} is clamped but tangents[{k}] is None")
            out.append(None)
            continue
        if not is_clamped:
            raise TangentError(
                f"tangents[{k}] is given but the {which} condition is {ends[k]!r}, not"
                " 'clamped'; pass None there"
            )
        v = as_float_array(item, f"tangents[{k}]")
        if v.shape != (dim,):
            raise TangentError(
                f"tangents[{k}] must have shape ({dim},) like the points, got shape {v.shape}"
            )
        out.append(v)
    return out


def _end_row(cond: str, dt0: float, dt1: float, s0: FloatArray, s1: FloatArray,
             tangent: FloatArray | None) -> tuple[float, float, FloatArray]:
    """(coefficient of the end tangent, of its neighbour, right-hand side) at the start.

    ``dt0``/``s0`` belong to the end span, ``dt1``/``s1`` to the next one.  The
    end of the curve uses the same rows on the reversed data.
    """
    if cond == "clamped":
        assert tangent is not None
        return 1.0, 0.0, tangent
    if cond == "chord":
        return 1.0, 0.0, s0
    if cond == "parabolic":  # the parabola through the first three points (Bessel)
        return 1.0, 0.0, s0 - (s1 - s0) * (dt0 / (dt0 + dt1))
    if cond == "natural":  # X''(t_0) = 0
        return 2.0, 1.0, 3.0 * s0
    # not-a-knot: X''' continuous at t_1, with the t_1 equation eliminated
    d = dt0 + dt1
    return dt1, d, ((3.0 * dt0 + 2.0 * dt1) * dt1 * s0 + dt0 * dt0 * s1) / d


def _solve(ab: FloatArray, rhs: FloatArray) -> FloatArray:
    """The banded LU solve; a singular system is an InterpolationError."""
    from scipy.linalg import solve_banded

    try:
        with np.errstate(all="ignore"):
            return np.asarray(solve_banded((1, 1), ab, rhs.T, overwrite_ab=True,
                                           overwrite_b=True, check_finite=False))
    except np.linalg.LinAlgError as exc:
        raise InterpolationError(
            f"the interpolation system is singular ({exc}): the parameters or points are"
            " degenerate; try other parameters"
        ) from None


def _solve_open(dt: FloatArray, slopes: FloatArray, ends: tuple[str, str],
                tans: list[FloatArray | None]) -> FloatArray:
    """The tangents, (dim, N + 1), from the (dim, N) chord slopes (banded LU)."""

    n = dt.size + 1
    ab = np.empty((3, n))
    rhs = np.empty((slopes.shape[0], n))
    ab[0, 0] = 0.0
    ab[2, -1] = 0.0
    if n > 2:
        ab[0, 2:] = dt[:-1]                   # coefficient of P'_i+1 in row i
        np.add(dt[:-1], dt[1:], out=ab[1, 1:-1])
        ab[1, 1:-1] *= 2.0
        ab[2, :-2] = dt[1:]                   # coefficient of P'_i-1 in row i
        inner = rhs[:, 1:-1]
        np.multiply(slopes[:, :-1], dt[1:], out=inner)
        inner += slopes[:, 1:] * dt[:-1]
        inner *= 3.0
    one = n == 2  # a single span: the "next" span is the same one
    i1, j1 = (0, -1) if one else (1, -2)
    d0, e0, r0 = _end_row(ends[0], dt[0], dt[i1], slopes[:, 0], slopes[:, i1], tans[0])
    d1, e1, r1 = _end_row(ends[1], dt[-1], dt[j1], slopes[:, -1], slopes[:, j1], tans[1])
    ab[1, 0], ab[0, 1], rhs[:, 0] = d0, e0, r0
    ab[1, -1], ab[2, -2], rhs[:, -1] = d1, e1, r1
    # rhs.T is Fortran-ordered (N + 1, dim): LAPACK solves it in place
    sol = _solve(ab, rhs)
    return np.asarray(sol).T


def _solve_periodic(dt: FloatArray, slopes: FloatArray) -> FloatArray:
    """Tangents (dim, N) of the closed C2 spline: cyclic tridiagonal, Sherman–Morrison."""

    n = dt.size
    dim = slopes.shape[0]
    dt_prev = np.roll(dt, 1)
    diag = 2.0 * (dt_prev + dt)
    # row i: dt_i P'_i-1 + diag_i P'_i + dt_i-1 P'_i+1 = 3 (dt_i s_i-1 + dt_i-1 s_i)
    rhs = np.empty((dim + 1, n))
    np.multiply(np.roll(slopes, 1, axis=1), dt, out=rhs[:dim])
    rhs[:dim] += slopes * dt_prev
    rhs[:dim] *= 3.0
    alpha = dt[0]            # row 0, column n-1
    beta = dt_prev[-1]       # row n-1, column 0
    gamma = -diag[0]
    ab = np.empty((3, n))
    ab[0, 0] = 0.0
    ab[0, 1:] = dt_prev[:-1]
    ab[1] = diag
    ab[2, :-1] = dt[1:]
    ab[2, -1] = 0.0
    ab[1, 0] -= gamma
    ab[1, -1] -= alpha * beta / gamma
    rhs[dim] = 0.0
    rhs[dim, 0] = gamma
    rhs[dim, -1] = beta
    sol = np.asarray(_solve(ab, rhs)).T
    y, z = sol[:dim], sol[dim]
    factor = (y[:, 0] + (alpha / gamma) * y[:, -1]) / (1.0 + z[0] + (alpha / gamma) * z[-1])
    return y - factor[:, None] * z[None, :]


def _de_boor_points(ptsT: FloatArray, m: FloatArray, dt: FloatArray, dt_prev: FloatArray,
                    slopes: FloatArray, out: FloatArray) -> None:
    """``f(t_i-1, t_i, t_i+1)`` for each span i, from its Hermite data, into ``out``.

    All arrays are (dim, ...) with one column per span; ``m`` has one more.
    """
    q = m[:, :-1] + m[:, 1:]
    q *= 1.0 / 3.0
    q -= slopes
    q *= dt_prev
    np.multiply(m[:, :-1], dt / 3.0, out=out)
    out += q
    out += ptsT[:, : dt.size]


def interpolate_cubic(points: ArrayLike, *,
                      parameters: ParameterMethod | ArrayLike = "chord",
                      end: EndSpec = "natural",
                      tangents: Sequence[ArrayLike | None] | ArrayLike | None = None
                      ) -> BSplineCurve:
    """The C2 cubic spline through ``points`` (the seed's tridiagonal system).

    Parameters
    ----------
    points : (N + 1, dim) array_like
        The points, consecutive ones distinct.  For ``end="periodic"`` the
        first point is not repeated at the end.
    parameters : {"chord", "uniform", "centripetal"} or array_like
        The curve's parameter at each point (see :func:`point_parameters`);
        an explicit array must be strictly increasing, with one more entry
        than the points for "periodic" (the parameter where the curve closes).
    end : str or (str, str)
        The end condition, one for both ends or a (start, end) pair:

        - ``"clamped"``: the end tangents are ``tangents``;
        - ``"natural"``: the second derivative vanishes;
        - ``"chord"``: the end tangent is the first (last) chord's slope
          ``(P_1 - P_0) / dt_0``;
        - ``"parabolic"``: the end tangent is that of the parabola through the
          first (last) three points (Bessel's condition);
        - ``"not-a-knot"``: the third derivative is continuous at ``t_1``
          (``t_N-1``);
        - ``"periodic"``: a closed curve, C2 at the seam as everywhere.
    tangents : (start, end), optional
        For "clamped" ends only: derivatives with respect to the parameter,
        each of shape ``(dim,)`` (``None`` at an end that is not clamped).

    Returns
    -------
    BSplineCurve
        A clamped cubic with knots ``t_0`` (x4), ``t_1, ..., t_N-1``, ``t_N``
        (x4), or for "periodic" a closed cubic (``BSplineCurve.closed``) whose
        period knots are the parameters, with a simple seam knot (for three
        points one more knot, mid-way along the first span, gives the four
        control points a closed cubic needs).

    Raises
    ------
    InterpolationError
        Too few points for the end condition, a zero chord, an unknown end.
    ParameterError
        Parameters not strictly increasing, of the wrong length, unknown method.
    TangentError
        Tangents missing, superfluous or of the wrong shape.
    NonFiniteError, DimensionError, InputTypeError

    Examples
    --------
    >>> sq = interpolate_cubic([[1, 0], [0, 1], [-1, 0], [0, -1]], end="periodic")
    >>> sq.is_periodic, round(sq.period, 6)
    (True, 5.656854)
    >>> d = sq.derivatives(0.0, 2, side="left") - sq.derivatives(0.0, 2)
    >>> bool(np.abs(d).max() < 1e-12)
    True
    """
    ends = _parse_end(end)
    pts = _as_points(points)
    n = pts.shape[0]
    periodic = ends[0] == "periodic"
    need = max(MIN_POINTS[ends[0]], MIN_POINTS[ends[1]])
    if n < need:
        which = ends[0] if MIN_POINTS[ends[0]] >= MIN_POINTS[ends[1]] else ends[1]
        raise InterpolationError(
            f"end={which!r} needs at least {need} points, got {n}"
        )
    tans = _parse_tangents(tangents, ends, pts.shape[1])
    ptsT = np.ascontiguousarray(pts.T)
    with np.errstate(over="ignore", invalid="ignore"):
        diffs = _differences(ptsT, periodic)
    t = _parameters(pts, diffs, parameters, periodic)
    # computed with the steps (and, far from 1, the coordinates) exactly scaled by
    # powers of two: the same control points without intermediate overflow
    ts, e = unit_parameters(t)
    dt = ts[1:] - ts[:-1]
    f = _data_exponent(pts)
    if f:
        ptsT = np.ldexp(ptsT, -f)
        diffs = _differences(ptsT, periodic)
    tans = [None if v is None else np.ldexp(v, e - f) for v in tans]
    with np.errstate(over="ignore", invalid="ignore"):
        slopes = diffs
        slopes /= dt
        if periodic:
            return _periodic_curve(ptsT, t, dt, slopes, f)
        m = _solve_open(dt, slopes, ends, tans)
        return _open_curve(ptsT, t, dt, slopes, m, f)


def _open_curve(ptsT: FloatArray, t: FloatArray, dt: FloatArray, slopes: FloatArray,
                m: FloatArray, f: int) -> BSplineCurve:
    n = ptsT.shape[1]
    ctrlT = np.empty((ptsT.shape[0], n + 2))
    ctrlT[:, 0] = ptsT[:, 0]
    dt_prev = np.empty_like(dt)
    dt_prev[0] = 0.0
    dt_prev[1:] = dt[:-1]
    _de_boor_points(ptsT, m, dt, dt_prev, slopes, ctrlT[:, 1:-2])
    ctrlT[:, -2] = ptsT[:, -1] - (dt[-1] / 3.0) * m[:, -1]
    ctrlT[:, -1] = ptsT[:, -1]
    knots = np.empty(n + 6)
    knots[:4] = t[0]
    knots[4:-4] = t[1:-1]
    knots[-4:] = t[-1]
    ctrl = np.ascontiguousarray(ctrlT.T)
    if f:
        ctrl = np.ldexp(ctrl, f)
    check_finite_result(ctrl)
    curve = BSplineCurve.__new__(BSplineCurve)
    curve._init(ctrl, knots, 3, None)  # arrays are fresh: no copy
    return curve


def _periodic_curve(ptsT: FloatArray, t: FloatArray, dt: FloatArray,
                    slopes: FloatArray, f: int = 0) -> BSplineCurve:
    n = ptsT.shape[1]
    try:
        check_extension(t, 3, n, name="parameters")
    except KnotVectorError as exc:
        raise ParameterError(str(exc)) from None
    m = _solve_periodic(dt, slopes)
    d = np.empty_like(ptsT)
    _de_boor_points(ptsT, np.hstack([m, m[:, :1]]), dt, np.roll(dt, 1), slopes, d)
    if f:
        d = np.ldexp(d, f)
    check_finite_result(d.T)
    poles = np.roll(d, 1, axis=1).T   # pole j is f(t_j-2, t_j-1, t_j) in OCCT's pairing
    curve = BSplineCurve._closed_fast(poles, t, 3, None)
    if n >= 4:
        return curve
    # three points: a closed cubic needs four poles; insert a knot mid-span
    return curve.insert_knot(0.5 * (t[0] + t[1]))
