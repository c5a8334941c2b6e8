"""Cardinal splines (Catmull–Rom for tension 0): C1 cubic interpolation with local tangents.

The seed's tangent at an interior point is ``(1 - c)/2 (P_i+1 - P_i-1)`` for
tension ``c`` and unit parameter steps.  For non-uniform parameters (chordal,
centripetal) it generalises to ``(1 - c)`` times the derivative at ``t_i`` of the
parabola through ``P_i-1, P_i, P_i+1`` at ``t_i-1, t_i, t_i+1``::

    P'_i = (1 - c) (dt_i s_i-1 + dt_i-1 s_i) / (dt_i-1 + dt_i),   s_j = (P_j+1 - P_j) / dt_j

which is the seed's formula when ``dt = 1`` and is the tangent of the
Barry–Goldman (centripetal Catmull–Rom) construction when ``c = 0``.  The
curve is the piecewise Hermite cubic through the points with these tangents,
an exact C1 :class:`~splinecad.BSplineCurve` with double interior knots.

Examples
--------
>>> import numpy as np
>>> from splinecad import cardinal_spline
>>> c = cardinal_spline([[0, 0], [1, 1], [2, 0], [3, 1]])
>>> c.derivatives(1.0, 1)[1]      # (P_2 - P_0) / 2
array([1., 0.])
>>> bool(np.allclose(c([0.0, 1.0, 2.0, 3.0]), [[0, 0], [1, 1], [2, 0], [3, 1]]))
True
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_float_array, fmt
from .bspline import BSplineCurve
from .errors import (
    InterpolationError,
    KnotVectorError,
    NonFiniteError,
    ParameterError,
    TangentError,
    TensionError,
)
from .hermite import bezier_control_points, check_finite_result, double_knot_curve
from .interpolate import ParameterMethod, _as_points, point_parameters, unit_parameters
from .knots import check_extension

__all__ = ["cardinal_spline", "cardinal_tangents", "TENSION_RANGE"]

FloatArray = NDArray[np.float64]

#: Accepted tensions: 1 gives zero tangents, -1 doubles Catmull–Rom's; beyond
#: either the tangents reverse or grow until the curve loops.
TENSION_RANGE = (-1.0, 1.0)


def _as_tension(tension: float) -> float:
    try:
        if isinstance(tension, (str, bytes, bool, np.bool_)):
            raise TypeError  # float('0.5') would accept a string
        c = float(tension)
    except (TypeError, ValueError):
        raise TensionError(f"tension must be a number, got {tension!r}") from None
    if not math.isfinite(c):
        raise NonFiniteError(f"tension must be finite, got {c!r}")
    lo, hi = TENSION_RANGE
    if not lo <= c <= hi:
        raise TensionError(
            f"tension must lie in [{fmt(lo)}, {fmt(hi)}] (0 is Catmull-Rom, 1 gives zero"
            f" tangents), got {fmt(c)}"
        )
    return c


def cardinal_tangents(points: FloatArray, parameters: FloatArray, tension: float, *,
                      closed: bool = False) -> FloatArray:
    """Public-internal: interior (all, when ``closed``) cardinal tangents, valid inputs.

    Returns (N + 1, dim) open (end rows to be filled by the caller) or (N, dim) closed.
    """
    t = parameters
    dt = np.diff(t)
    if closed:
        s = (np.roll(points, -1, axis=0) - points) / dt[:, None]
        dt_prev, s_prev = np.roll(dt, 1), np.roll(s, 1, axis=0)
        return (1.0 - tension) * (dt[:, None] * s_prev + dt_prev[:, None] * s) / (
            (dt_prev + dt)[:, None])
    s = np.diff(points, axis=0) / dt[:, None]
    m = np.empty_like(points)
    m[1:-1] = (1.0 - tension) * (dt[1:, None] * s[:-1] + dt[:-1, None] * s[1:]) / (
        (dt[:-1] + dt[1:])[:, None])
    return m


def cardinal_spline(points: ArrayLike, tension: float = 0.0, *,
                    parameters: ParameterMethod | ArrayLike | None = None,
                    end_tangents: Literal["chord", "natural"] | ArrayLike = "chord",
                    closed: bool = False) -> BSplineCurve:
    """The cardinal spline through ``points`` with ``tension`` (0: Catmull–Rom).

    Parameters
    ----------
    points : (N + 1, dim) array_like
        At least 2 points (3 when ``closed``), consecutive ones distinct; a
        closed curve does not repeat the first point at the end.
    tension : float
        ``c`` in ``[-1, 1]``: interior tangents are ``(1 - c)`` times the
        Catmull–Rom ones.
    parameters : {"uniform", "chord", "centripetal"} or array_like, optional
        The curve's parameter at each point (default ``"uniform"``, the
        seed's); for ``closed`` an array has one more entry (where it closes).
    end_tangents : {"chord", "natural"} or (2, dim) array_like
        Open curves only.  ``"chord"``: ``(1 - c)`` times the first (last)
        chord's slope; ``"natural"``: the end tangent that makes the end
        segment's second derivative vanish at the end point; an array: the
        start and end tangents themselves (derivatives with respect to the
        parameter).
    closed : bool
        A closed curve, C1 at the seam like everywhere else.

    Returns
    -------
    BSplineCurve
        The exact C1 cubic (double interior knots); for ``closed`` a
        ``BSplineCurve.closed`` with seam multiplicity 2.

    Raises
    ------
    TensionError, InterpolationError, ParameterError, TangentError, NonFiniteError

    Examples
    --------
    >>> sq = cardinal_spline([[1, 0], [0, 1], [-1, 0], [0, -1]], closed=True)
    >>> sq.is_periodic, sq.period
    (True, 4.0)
    >>> sq.derivatives(0.0, 1)[1], sq.derivatives(4.0, 1, side="left")[1]
    (array([0., 1.]), array([0., 1.]))
    """
    c = _as_tension(tension)
    pts = _as_points(points)
    n = pts.shape[0]
    need = 3 if closed else 2
    if n < need:
        raise InterpolationError(
            f"a {'closed ' if closed else ''}cardinal spline needs at least {need} points, got {n}"
        )
    method = "uniform" if parameters is None else parameters
    t = point_parameters(pts, method, closed=closed)
    # the tangents are computed with respect to an exactly scaled parameter (steps at
    # most 1: no step sum or slope overflows) and the knots are the parameters
    knots_t = t
    t, e = unit_parameters(t)
    if closed:
        if not (isinstance(end_tangents, str) and end_tangents == "chord"):
            raise TangentError(
                "end_tangents applies to open curves; a closed curve has no ends"
                f" (got end_tangents={end_tangents!r} with closed=True)"
            )
        with np.errstate(over="ignore", invalid="ignore"):
            m = cardinal_tangents(pts, t, c, closed=True)
        return _closed_curve(pts, m, t, knots_t)
    with np.errstate(over="ignore", invalid="ignore"):
        m = cardinal_tangents(pts, t, c)
        s_first = (pts[1] - pts[0]) / (t[1] - t[0])
        s_last = (pts[-1] - pts[-2]) / (t[-1] - t[-2])
    if isinstance(end_tangents, str):
        if end_tangents == "chord":
            m[0] = (1.0 - c) * s_first
            m[-1] = (1.0 - c) * s_last
        elif end_tangents == "natural":
            if n == 2:  # both ends natural on one segment: the straight line
                m[0] = m[-1] = s_first
            else:
                m[0] = 0.5 * (3.0 * s_first - m[1])
                m[-1] = 0.5 * (3.0 * s_last - m[-2])
        else:
            raise TangentError(
                "end_tangents must be 'chord', 'natural' or a (2, dim) array of start and end"
                f" tangents; got {end_tangents!r}"
            )
    else:
        ends = as_float_array(end_tangents, "end_tangents")
        if ends.shape != (2, pts.shape[1]):
            raise TangentError(
                f"end_tangents must have shape (2, {pts.shape[1]}) (start and end tangent),"
                f" got shape {ends.shape}"
            )
        m[0], m[-1] = np.ldexp(ends, e)
    return double_knot_curve(pts, m, t, knots_t)


def _closed_curve(pts: FloatArray, m: FloatArray, ts: FloatArray,
                  t: FloatArray) -> BSplineCurve:
    """The closed C1 Hermite spline: seam multiplicity 2, every knot double."""
    loop = np.vstack([pts, pts[:1]])
    tangents = np.vstack([m, m[:1]])
    with np.errstate(over="ignore", invalid="ignore"):
        bez = bezier_control_points(loop, tangents, ts)
    inner = bez[:, 1:3].reshape(-1, pts.shape[1])             # b1_0, b2_0, b1_1, ...
    check_finite_result(inner)
    poles = np.roll(inner, 2, axis=0)                         # OCCT's pole/knot pairing
    tau = np.repeat(t, 2)
    try:
        check_extension(tau, 3, poles.shape[0], name="parameters")
    except KnotVectorError as exc:
        raise ParameterError(str(exc)) from None
    return BSplineCurve._closed_fast(poles, tau, 3, None)
