"""Exact conics as rational quadratic B-splines: circles, arcs and ellipses.

Each circular span of angle ``2 theta`` is the rational quadratic Bezier with
control points ``P0 = C + r u(a)``, ``P1 = C + r / cos(theta) u(a + theta)``,
``P2 = C + r u(a + 2 theta)`` and weights ``1, cos(theta), 1`` (The NURBS Book,
section 7.3 and A7.1), where ``u(phi) = cos(phi) x + sin(phi) y`` in the plane
of the conic.  Spans join with a double knot (C1 in this parametrization).  The
span count and the knots are OpenCASCADE's (``GeomConvert::CurveToBSplineCurve``
with its default ``Convert_TgtThetaOver2``): ``floor(1.2 sweep / pi) + 1`` equal
spans, knots at the angles, so the poles, weights and knots agree with OCCT's
conversion of ``GC_MakeCircle`` / ``GC_MakeArcOfCircle`` / ``GC_MakeEllipse``.
A full circle or ellipse is a closed (periodic) curve on ``[0, 2 pi]``.  The
parametrization is not by angle (a rational quadratic cannot be), but the curve
passes through ``u(phi)`` exactly at every knot ``phi``.

The plane: ``normal`` is the axis (right-handed: the conic runs
counter-clockwise seen from its tip); ``x_axis`` is the direction of angle 0
(made perpendicular to ``normal``), by default the coordinate axis most
perpendicular to the normal.  A 2-D ``center`` gives a 2-D curve (then the
normal must be +-z).

Examples
--------
>>> import numpy as np
>>> from splinecad.conics import circle
>>> c = circle([1.0, 2.0], 3.0)
>>> c.is_periodic, c.degree, c.domain == (0.0, 2 * np.pi)
(True, 2, True)
>>> bool(np.allclose(np.linalg.norm(c(np.linspace(0, 6, 7)) - [1, 2], axis=1), 3.0))
True
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_float_array, fmt
from .bspline import BSplineCurve
from .errors import DimensionError, DomainError, SplineError

__all__ = ["circle", "arc", "ellipse"]

FloatArray = NDArray[np.float64]


def _unit(v: FloatArray, name: str) -> FloatArray:
    n = float(np.linalg.norm(v))
    if not n > 0 or not math.isfinite(n):
        raise SplineError(f"{name} must be a non-zero finite vector, got {v.tolist()}")
    return v / n


def _frame(center: ArrayLike, normal: ArrayLike,
           x_axis: ArrayLike | None) -> tuple[FloatArray, FloatArray, FloatArray, int]:
    """The 3-D center, unit normal and unit x axis of a conic, and its dimension."""
    c = as_float_array(center, "center", ndim=1)
    if c.size not in (2, 3):
        raise DimensionError(f"center must have 2 or 3 coordinates, got {c.size}")
    dim = c.size
    n = _unit(as_float_array(normal, "normal", ndim=1), "normal")
    if n.size != 3:
        raise DimensionError(f"normal must have 3 components, got {n.size}")
    if dim == 2:
        if abs(abs(n[2]) - 1.0) > 1e-15:
            raise DimensionError(
                f"a 2-D center gives a plane conic: normal must be (0, 0, +-1), got {n.tolist()}"
            )
        c = np.append(c, 0.0)
    if x_axis is None:
        e = np.zeros(3)
        e[int(np.argmin(np.abs(n)))] = 1.0
    else:
        e = as_float_array(x_axis, "x_axis", ndim=1)
        if e.size == 2 and dim == 2:
            e = np.append(e, 0.0)
        if e.size != 3:
            raise DimensionError(f"x_axis must have {dim} components, got {e.size}")
        e = _unit(e, "x_axis")
    x = e - float(e @ n) * n
    if not float(np.linalg.norm(x)) > 1e-12:
        raise SplineError(f"x_axis {e.tolist()} is parallel to the normal {n.tolist()}")
    return c, n, x / float(np.linalg.norm(x)), dim


def _positive(value: float, name: str) -> float:
    x = float(as_float_array(value, name, ndim=0))
    if not x > 0:
        raise SplineError(f"{name} must be > 0, got {fmt(x)}")
    return x


def _spans(sweep: float) -> int:
    return int(math.floor(1.2 * sweep / math.pi)) + 1


def _poles(c: FloatArray, x: FloatArray, y: FloatArray, r1: float, r2: float, a0: float,
           sweep: float, spans: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Poles, weights and distinct knots (angles) of ``spans`` equal conic spans."""
    half = sweep / (2 * spans)
    cw = math.cos(half)
    angles = a0 + (sweep / spans) * np.arange(spans + 1)
    angles[-1] = a0 + sweep
    pts = []
    wts = []
    for i in range(spans):
        a = float(angles[i])
        m = a + half
        pts.append(c + r1 * math.cos(a) * x + r2 * math.sin(a) * y)
        wts.append(1.0)
        pts.append(c + (r1 * math.cos(m) * x + r2 * math.sin(m) * y) / cw)
        wts.append(cw)
    e = float(angles[-1])
    pts.append(c + r1 * math.cos(e) * x + r2 * math.sin(e) * y)
    wts.append(1.0)
    return (np.array(pts, dtype=np.float64), np.array(wts, dtype=np.float64),
            angles.astype(np.float64))


def _closed(center: ArrayLike, r1: float, r2: float, normal: ArrayLike,
            x_axis: ArrayLike | None) -> BSplineCurve:
    c, n, x, dim = _frame(center, normal, x_axis)
    y = np.cross(n, x)
    spans = 3
    pts, w, angles = _poles(c, x, y, r1, r2, 0.0, 2 * math.pi, spans)
    pts, w = pts[:-1], w[:-1]  # the last pole is the first one
    tau = np.repeat(angles, 2)
    # BSplineCurve.closed pairs a double seam knot with control_points[1] at the seam
    pts = np.roll(pts, 1, axis=0)
    w = np.roll(w, 1)
    return BSplineCurve.closed(pts[:, :dim], 2, knots=tau, weights=w)


def circle(center: ArrayLike, radius: float, *, normal: ArrayLike = (0.0, 0.0, 1.0),
           x_axis: ArrayLike | None = None) -> BSplineCurve:
    """The circle of ``radius`` about ``center``, exact: a closed rational quadratic.

    Parameters
    ----------
    center : (2,) or (3,) array_like
    radius : float
        ``> 0``.
    normal : (3,) array_like
        The circle's axis (counter-clockwise seen from its tip).
    x_axis : (3,) array_like, optional
        The direction of the start point (parameter 0) from the center.

    Examples
    --------
    >>> from splinecad.conics import circle
    >>> c = circle([0, 0, 0], 2.0, normal=[0, 0, 1])
    >>> c(0.0).tolist(), c.periodic_weights.round(15).tolist()
    ([2.0, 0.0, 0.0], [0.5, 1.0, 0.5, 1.0, 0.5, 1.0])
    """
    r = _positive(radius, "radius")
    return _closed(center, r, r, normal, x_axis)


def ellipse(center: ArrayLike, major_radius: float, minor_radius: float, *,
            normal: ArrayLike = (0.0, 0.0, 1.0), x_axis: ArrayLike | None = None,
            ) -> BSplineCurve:
    """The ellipse with semi-axes ``major_radius`` (along ``x_axis``) and ``minor_radius``.

    An affine image of :func:`circle`'s control points (same weights), exact.

    Examples
    --------
    >>> import numpy as np
    >>> from splinecad.conics import ellipse
    >>> e = ellipse([0, 0], 3.0, 1.0)
    >>> x, y = e(np.linspace(0, 6, 13)).T
    >>> bool(np.allclose((x / 3) ** 2 + y ** 2, 1))
    True
    """
    r1 = _positive(major_radius, "major_radius")
    r2 = _positive(minor_radius, "minor_radius")
    if r2 > r1:
        raise SplineError(f"minor_radius = {fmt(r2)} exceeds major_radius = {fmt(r1)};"
                          " swap them and turn x_axis by 90 degrees")
    return _closed(center, r1, r2, normal, x_axis)


def arc(center: ArrayLike, radius: float, start_angle: float, end_angle: float, *,
        normal: ArrayLike = (0.0, 0.0, 1.0), x_axis: ArrayLike | None = None,
        ) -> BSplineCurve:
    """The arc from ``start_angle`` to ``end_angle`` (radians, counter-clockwise), exact.

    A clamped rational quadratic on the domain ``[start_angle, end_angle]``,
    passing through the circle's point at each knot angle.

    Parameters
    ----------
    center, radius, normal, x_axis
        As in :func:`circle`.
    start_angle, end_angle : float
        ``start_angle < end_angle <= start_angle + 2 pi``.

    Raises
    ------
    DomainError
        For an empty or more than full sweep.

    Examples
    --------
    >>> import math
    >>> from splinecad.conics import arc
    >>> a = arc([0, 0], 1.0, 0.0, math.pi / 2)
    >>> a.control_points.round(12).tolist(), a.weights.round(12).tolist()
    ([[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], [1.0, 0.707106781187, 1.0])
    """
    r = _positive(radius, "radius")
    a0 = float(as_float_array(start_angle, "start_angle", ndim=0))
    a1 = float(as_float_array(end_angle, "end_angle", ndim=0))
    sweep = a1 - a0
    if not 0 < sweep <= 2 * math.pi * (1 + 4 * np.finfo(float).eps):
        raise DomainError(
            f"an arc needs start_angle < end_angle <= start_angle + 2 pi; got start_angle ="
            f" {fmt(a0)}, end_angle = {fmt(a1)} (sweep {fmt(sweep)})"
        )
    c, n, x, dim = _frame(center, normal, x_axis)
    y = np.cross(n, x)
    spans = _spans(sweep)
    pts, w, angles = _poles(c, x, y, r, r, a0, sweep, spans)
    angles[0], angles[-1] = a0, a1
    inner = np.repeat(angles[1:-1], 2)
    knots = np.concatenate([[a0] * 3, inner, [a1] * 3])
    return BSplineCurve(pts[:, :dim], knots, 2, weights=w)
