"""The OpenCASCADE bridge: conversion of curves and edges to and from OCP.

splinecad curves go to OCCT's ``Geom_BSplineCurve`` and come back bit for bit:
knots, poles and weights are copied, never recomputed.  The flat knot vector
becomes OCCT's distinct knots plus multiplicities; a closed (periodic)
splinecad curve becomes a periodic OCCT curve with the same poles and knots.
When the seam knot has multiplicity m > 1, OCCT's first pole is splinecad's
``periodic_control_points[m - 1]``: the poles are rotated by m - 1 on the way
in and back on the way out (a permutation, so still bit for bit).

Every call into OCCT is guarded first (no None handle, finite values, degree
and multiplicity limits, parameters wrapped into one period, derivative orders
>= 0), so nothing passed through splinecad's public API can crash or hang the
process: bad input raises a :class:`~splinecad.errors.SplineError`.

Conventions
-----------
* 2-D curves: :func:`to_occ` gives a 3-D ``Geom_BSplineCurve`` in the plane
  ``z = 0`` (what edges, wires and STEP need); :func:`to_occ2d` gives a
  ``Geom2d_BSplineCurve``.  :func:`from_occ` returns a 3-D curve for a
  ``Geom_BSplineCurve`` unless ``dim=2`` is asked for (then every z must be 0).
* OCCT stores a rational curve whose weights are all equal as a non-rational
  one (its ``IsRational()`` is False); such a curve comes back non-rational,
  with the same geometry.
* Edges: :func:`bspline_edges` returns every edge of a shape whose 3-D curve
  is a ``Geom_BSplineCurve`` (also when wrapped in a ``Geom_TrimmedCurve``),
  with the full, untrimmed curve in the edge's location, the edge's parameter
  range and its orientation.  Edges on other curve types (lines, circles, ...)
  are skipped unless ``convert=True``, which converts their trimmed curve with
  ``GeomConvert.CurveToBSplineCurve``.

Examples
--------
>>> from splinecad import BSplineCurve, knots
>>> from splinecad.occ import to_occ, from_occ
>>> c = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]],
...                  knots.clamped_uniform(4, 3), 3)
>>> g = to_occ(c)
>>> g.NbPoles(), g.NbKnots(), g.Degree()
(4, 2, 3)
>>> from_occ(g) == c
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._inputs import as_float_array, check_finite, fmt
from .bspline import BSplineCurve
from .errors import (
    DimensionError,
    DomainError,
    InputTypeError,
    InterpolationError,
    OCCTError,
    OCCTLimitError,
    ParameterError,
    SplineError,
)

__all__ = [
    "MAX_DEGREE",
    "EdgeCurve",
    "to_occ",
    "to_occ2d",
    "from_occ",
    "to_edge",
    "bspline_edges",
    "occ_derivatives",  # noqa: F822 (lazy, see __getattr__)
    "occ_continuity",  # noqa: F822 (lazy, see __getattr__)
    "occ_is_cn",  # noqa: F822 (lazy, see __getattr__)
    "occ_insert_knot",  # noqa: F822 (lazy, see __getattr__)
    "occ_increase_degree",  # noqa: F822 (lazy, see __getattr__)
    "occ_interpolate",  # noqa: F822 (lazy, see __getattr__)
    "occ_remove_knot",  # noqa: F822 (lazy, see __getattr__)
    "occ_segment",  # noqa: F822 (lazy, see __getattr__)
    "occ_reversed",  # noqa: F822 (lazy, see __getattr__)
    "occ_reversed_parameter",  # noqa: F822 (lazy, see __getattr__)
    "occ_set_origin",  # noqa: F822 (lazy, see __getattr__)
    "occ_join",  # noqa: F822 (lazy, see __getattr__)
    "occ_bezier_pieces",  # noqa: F822 (lazy, see __getattr__)
    "occ_approximate",  # noqa: F822 (lazy, see __getattr__)
    "occ_approximate_points",  # noqa: F822 (lazy, see __getattr__)
    "occ_interpolate_tangents",  # noqa: F822 (lazy, see __getattr__)
]

FloatArray = NDArray[np.float64]

#: OCCT's ``Geom_BSplineCurve::MaxDegree()``.
MAX_DEGREE = 25


# -- low-level array helpers -------------------------------------------------------------
def _real_array(values: FloatArray) -> Any:
    from OCP.TColStd import TColStd_Array1OfReal

    arr = TColStd_Array1OfReal(1, int(values.size))
    for i, x in enumerate(values.tolist()):
        arr.SetValue(i + 1, x)
    return arr


def _int_array(values: NDArray[np.intp]) -> Any:
    from OCP.TColStd import TColStd_Array1OfInteger

    arr = TColStd_Array1OfInteger(1, int(values.size))
    for i, x in enumerate(values.tolist()):
        arr.SetValue(i + 1, int(x))
    return arr


def _points_3d(points: Any) -> tuple[FloatArray, int]:
    """At least two finite 2-D or 3-D points for OCCT: as 3-D rows (z = 0 for 2-D), and dim.

    Raises
    ------
    DimensionError, InterpolationError
    """
    pts = as_float_array(points, "points", ndim=2)
    n, dim = pts.shape
    if dim not in (2, 3):
        raise DimensionError(f"points must be 2-D or 3-D, got shape {pts.shape}")
    if n < 2:
        raise InterpolationError(f"points must hold at least 2 points, got {n}")
    return (np.hstack([pts, np.zeros((n, 1))]) if dim == 2 else pts), dim


def _pnt_array(points: FloatArray) -> Any:
    from OCP.gp import gp_Pnt
    from OCP.TColgp import TColgp_Array1OfPnt

    arr = TColgp_Array1OfPnt(1, int(points.shape[0]))
    for i, (x, y, z) in enumerate(points.tolist()):
        arr.SetValue(i + 1, gp_Pnt(x, y, z))
    return arr


def _pnt2d_array(points: FloatArray) -> Any:
    from OCP.gp import gp_Pnt2d
    from OCP.TColgp import TColgp_Array1OfPnt2d

    arr = TColgp_Array1OfPnt2d(1, int(points.shape[0]))
    for i, (x, y) in enumerate(points.tolist()):
        arr.SetValue(i + 1, gp_Pnt2d(x, y))
    return arr


def _as_curve(curve: Any, name: str = "curve") -> BSplineCurve:
    if not isinstance(curve, BSplineCurve):
        raise InputTypeError(f"{name} must be a splinecad BSplineCurve, got {type(curve).__name__}")
    return curve


def _occ_data(curve: BSplineCurve) -> tuple[FloatArray, FloatArray, NDArray[np.intp],
                                            FloatArray | None]:
    """Poles, distinct knots, multiplicities and weights in OCCT's form, checked."""
    from . import knots as _knots

    p = curve.degree
    if p > MAX_DEGREE:
        raise OCCTLimitError(
            f"curve has degree {p}; OpenCASCADE's Geom_BSplineCurve allows at most"
            f" MaxDegree = {MAX_DEGREE}"
        )
    if curve.is_periodic:
        flat = curve.periodic_knots
        poles = curve.periodic_control_points
        weights = curve.periodic_weights
    else:
        flat = curve.knots
        poles = curve.control_points
        weights = curve.weights
    assert flat is not None
    distinct, mults = _knots.multiplicities(flat)
    if curve.is_periodic and mults[0] > 1:
        # OCCT's first pole of a periodic curve with seam multiplicity m is splinecad's
        # P[m - 1] (measured on OCCT 7.9.3 for degrees 2..4 and every m)
        shift = int(mults[0]) - 1
        poles = np.roll(poles, -shift, axis=0)
        weights = None if weights is None else np.roll(weights, -shift)
    inner = mults[1:-1]
    if inner.size and (inner > p).any():
        j = 1 + int(np.argmax(inner > p))
        raise OCCTLimitError(
            f"knot {fmt(distinct[j])} has multiplicity {int(mults[j])}; OpenCASCADE allows an"
            f" interior knot at most degree = {p} times (split the curve there instead)"
        )
    gaps = np.diff(distinct)
    tight = gaps <= np.spacing(np.abs(distinct[:-1]))
    if tight.any():
        j = int(np.argmax(tight))
        raise OCCTLimitError(
            f"knots {fmt(distinct[j])} and {fmt(distinct[j + 1])} are adjacent floating-point"
            " numbers; OpenCASCADE needs distinct knots more than one ulp apart"
        )
    if weights is not None and (weights <= 1e-290).any():
        i = int(np.argmax(weights <= 1e-290))
        raise OCCTLimitError(
            f"weights[{i}] = {fmt(weights[i])} is below OpenCASCADE's gp::Resolution()"
        )
    if not (distinct.size >= 2 and math.isfinite(float(distinct[-1] - distinct[0]))):
        raise OCCTLimitError(
            f"knot span {fmt(distinct[0])}..{fmt(distinct[-1])} overflows a double"
        )
    return poles, distinct, mults, weights


def _construction(fn: Any, what: str) -> Any:
    try:
        return fn()
    except Exception as exc:  # OCP maps each Standard_* exception to its own class
        if not type(exc).__module__.startswith("OCP"):
            raise
        raise OCCTError(
            f"OpenCASCADE refused the {what}: {type(exc).__name__}: {exc}"
        ) from None


# -- curves ------------------------------------------------------------------------------
def to_occ(curve: BSplineCurve) -> Any:
    """A splinecad curve as an OCCT ``Geom_BSplineCurve``, bit for bit.

    Parameters
    ----------
    curve : BSplineCurve
        A curve of dimension 2 or 3 (2-D curves go to the plane z = 0; use
        :func:`to_occ2d` for a ``Geom2d_BSplineCurve``).  Closed curves become
        periodic OCCT curves.

    Returns
    -------
    OCP.Geom.Geom_BSplineCurve

    Raises
    ------
    OCCTLimitError
        Degree above 25, an interior knot of multiplicity ``degree + 1``,
        knots one ulp apart, a dimension other than 2 or 3.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1]], 3)
    >>> g = to_occ(c)
    >>> g.IsPeriodic(), g.NbPoles(), g.Period()
    (True, 4, 4.0)
    """
    from OCP.Geom import Geom_BSplineCurve

    c = _as_curve(curve)
    if c.dim not in (2, 3):
        raise OCCTLimitError(
            f"curve has dimension {c.dim}; OpenCASCADE curves live in 2-D or 3-D"
        )
    poles, distinct, mults, weights = _occ_data(c)
    if c.dim == 2:
        poles = np.hstack([poles, np.zeros((poles.shape[0], 1))])
    args: list[Any] = [_pnt_array(poles)]
    if weights is not None:
        args.append(_real_array(weights))
    args += [_real_array(distinct), _int_array(mults), c.degree, c.is_periodic]
    return _construction(lambda: Geom_BSplineCurve(*args), "B-spline curve")


def to_occ2d(curve: BSplineCurve) -> Any:
    """A 2-D splinecad curve as an OCCT ``Geom2d_BSplineCurve``, bit for bit.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> g = to_occ2d(BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2))
    >>> g.Value(0.5).Y()
    0.5
    """
    from OCP.Geom2d import Geom2d_BSplineCurve

    c = _as_curve(curve)
    if c.dim != 2:
        raise OCCTLimitError(f"to_occ2d needs a 2-D curve, got dimension {c.dim}")
    poles, distinct, mults, weights = _occ_data(c)
    args: list[Any] = [_pnt2d_array(poles)]
    if weights is not None:
        args.append(_real_array(weights))
    args += [_real_array(distinct), _int_array(mults), c.degree, c.is_periodic]
    return _construction(lambda: Geom2d_BSplineCurve(*args), "2-D B-spline curve")


def _edge_of(obj: Any) -> Any:
    """The TopoDS_Edge in ``obj`` (an edge, or a cadquery/build123d wrapper), or None."""
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopoDS import TopoDS, TopoDS_Shape

    wrapped = getattr(obj, "wrapped", None)
    if isinstance(wrapped, TopoDS_Shape):
        obj = wrapped
    if isinstance(obj, TopoDS_Shape):
        if obj.IsNull() or obj.ShapeType() != TopAbs_EDGE:
            return None
        return TopoDS.Edge_s(obj)
    return None


def _edge_curve(edge: Any) -> tuple[Any, float, float]:
    """The 3-D curve of an edge (location applied), unwrapped from trims, and its range."""
    from OCP.BRep import BRep_Tool
    from OCP.Geom import Geom_TrimmedCurve

    if BRep_Tool.Degenerated_s(edge):
        return None, 0.0, 0.0
    first, last = BRep_Tool.Range_s(edge)
    geom = BRep_Tool.Curve_s(edge, first, last)
    while isinstance(geom, Geom_TrimmedCurve):
        geom = geom.BasisCurve()
    return geom, float(first), float(last)


def from_occ(curve_or_edge: Any, *, dim: int | None = None) -> BSplineCurve:
    """An OCCT B-spline curve (or an edge carrying one) as a splinecad curve, bit for bit.

    Parameters
    ----------
    curve_or_edge : Geom_BSplineCurve, Geom2d_BSplineCurve or TopoDS_Edge
        An edge (also a cadquery or build123d ``Edge``) gives its full,
        untrimmed 3-D curve in the edge's location; see :func:`bspline_edges`
        for the edge's range and orientation.
    dim : {None, 2, 3}
        Dimension of the result.  None: 3 for 3-D curves, 2 for 2-D ones.
        ``dim=2`` on a 3-D curve drops z, which must be exactly 0.

    Returns
    -------
    BSplineCurve
        Closed (periodic) when the OCCT curve is periodic, except for periodic
        OCCT curves with fewer than ``degree + 1`` poles (which splinecad's
        closed curves cannot hold): those come back open, as OCCT's
        ``SetNotPeriodic`` gives them (same geometry, different arrays).

    Examples
    --------
    >>> from splinecad import BSplineCurve, knots
    >>> c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], knots.clamped_uniform(4, 3), 3,
    ...                  weights=[1, 2, 2, 1])
    >>> from_occ(to_occ(c), dim=2) == c
    True
    """
    from OCP.Geom import Geom_BSplineCurve
    from OCP.Geom2d import Geom2d_BSplineCurve

    if dim is not None and dim not in (2, 3):
        raise DimensionError(f"dim must be None, 2 or 3, got {dim!r}")
    geom = curve_or_edge
    if not isinstance(geom, (Geom_BSplineCurve, Geom2d_BSplineCurve)):
        edge = _edge_of(curve_or_edge)
        if edge is None:
            raise InputTypeError(
                "curve_or_edge must be a Geom_BSplineCurve, a Geom2d_BSplineCurve or an edge"
                f" on one, got {type(curve_or_edge).__name__}"
            )
        geom, _, _ = _edge_curve(edge)
        if not isinstance(geom, Geom_BSplineCurve):
            raise OCCTError(
                "the edge's 3-D curve is not a B-spline curve but a"
                f" {type(geom).__name__ if geom is not None else 'null curve'}"
            )
    return _from_geom(geom, dim)


def _from_geom(geom: Any, dim: int | None) -> BSplineCurve:
    from OCP.Geom2d import Geom2d_BSplineCurve

    two_d = isinstance(geom, Geom2d_BSplineCurve)
    n = geom.NbPoles()
    if two_d:
        poles = np.array([(q.X(), q.Y()) for q in (geom.Pole(i) for i in range(1, n + 1))],
                         dtype=np.float64)
    else:
        poles = np.array([(q.X(), q.Y(), q.Z())
                          for q in (geom.Pole(i) for i in range(1, n + 1))], dtype=np.float64)
    if dim == 3 and two_d:
        poles = np.hstack([poles, np.zeros((n, 1))])
    elif dim == 2 and not two_d:
        z = poles[:, 2]
        if (z != 0).any():
            i = int(np.argmax(z != 0))
            raise DimensionError(
                f"dim=2 needs a planar curve in z = 0; pole {i} has z = {fmt(z[i])}"
            )
        poles = np.ascontiguousarray(poles[:, :2])
    nk = geom.NbKnots()
    distinct = np.array([geom.Knot(i) for i in range(1, nk + 1)], dtype=np.float64)
    mults = np.array([geom.Multiplicity(i) for i in range(1, nk + 1)], dtype=np.intp)
    weights = (np.array([geom.Weight(i) for i in range(1, n + 1)], dtype=np.float64)
               if geom.IsRational() else None)
    flat = np.repeat(distinct, mults)
    degree = int(geom.Degree())
    check_finite(poles, "poles of the OCCT curve")
    check_finite(flat, "knots of the OCCT curve")
    if weights is not None:
        check_finite(weights, "weights of the OCCT curve")
    if geom.IsPeriodic() and n < degree + 1:
        # OCCT allows periodic curves with fewer poles than degree + 1 (sweeps make
        # them); splinecad's closed curves need degree + 1: return the open form
        work = geom.Copy()
        try:
            work.SetNotPeriodic()
        except Exception as exc:  # OCCT's own Standard_OutOfRange on some of them
            if not type(exc).__module__.startswith("OCP"):
                raise
            return _unwrapped(poles, flat, degree, weights, int(mults[0]))
        return _from_geom(work, dim)
    if geom.IsPeriodic():
        shift = int(mults[0]) - 1  # see _occ_data
        if shift:
            poles = np.roll(poles, shift, axis=0)
            weights = None if weights is None else np.roll(weights, shift)
        return BSplineCurve.closed(poles, degree, knots=flat, weights=weights)
    return BSplineCurve(poles, flat, degree, weights=weights)


def _unwrapped(poles: FloatArray, flat: FloatArray, degree: int, weights: FloatArray | None,
               seam: int) -> BSplineCurve:
    """The open form of a periodic OCCT curve with fewer poles than degree + 1.

    Its poles repeat cyclically over the periodically extended knots (what
    ``SetNotPeriodic`` computes, where OCCT fails); clamped on one period.
    """
    from .knots import periodic_extension

    n = poles.shape[0]
    shift = seam - 1  # OCCT's first pole pairs with the seam's last copy (see _occ_data)
    if shift:
        poles = np.roll(poles, shift, axis=0)
        weights = None if weights is None else np.roll(weights, shift)
    ext = periodic_extension(flat, degree, n)
    idx = np.arange(n + degree) % n
    try:
        open_ = BSplineCurve(poles[idx], ext, degree,
                             weights=None if weights is None else weights[idx])
    except SplineError as exc:
        raise OCCTError(f"the periodic OCCT curve cannot be opened: {exc}") from None
    return open_.clamped()


# -- edges -------------------------------------------------------------------------------
@dataclass(frozen=True)
class EdgeCurve:
    """A B-spline curve together with the OCCT edge it came from.

    Attributes
    ----------
    curve : BSplineCurve
        The edge's full (untrimmed) 3-D curve, in the edge's location.
    edge : TopoDS_Edge
    first, last : float
        The edge's parameter range on ``curve``.
    reversed : bool
        True when the edge is oriented against the curve's direction.
    converted : bool
        True when the edge's curve was not a B-spline and was converted.
    """

    curve: BSplineCurve
    edge: Any
    first: float
    last: float
    reversed: bool = False
    converted: bool = False


def _as_shape(shape: Any, name: str = "shape") -> Any:
    from OCP.TopoDS import TopoDS_Shape

    wrapped = getattr(shape, "wrapped", None)
    if isinstance(wrapped, TopoDS_Shape):
        shape = wrapped
    if not isinstance(shape, TopoDS_Shape):
        raise InputTypeError(
            f"{name} must be an OCCT TopoDS_Shape (or a cadquery/build123d shape),"
            f" got {type(shape).__name__}"
        )
    if shape.IsNull():
        raise InputTypeError(f"{name} is a null OCCT shape")
    return shape


def bspline_edges(shape: Any, *, convert: bool = False) -> list[EdgeCurve]:
    """Every B-spline edge of an OCCT shape, as splinecad curves.

    Parameters
    ----------
    shape : TopoDS_Shape or a cadquery / build123d shape
    convert : bool
        Also convert edges on other curve types (lines, circles, ...) with
        ``GeomConvert.CurveToBSplineCurve`` over the edge's range (such
        records have ``converted=True``).  Degenerate edges are always skipped.

    Returns
    -------
    list of EdgeCurve
        One per distinct edge, in ``TopExp`` map order.

    Examples
    --------
    >>> from splinecad import BSplineCurve, knots
    >>> c = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]],
    ...                  knots.clamped_uniform(4, 3), 3)
    >>> [rec.curve == c for rec in bspline_edges(to_edge(c))]
    [True]
    """
    from OCP.Geom import Geom_BSplineCurve, Geom_TrimmedCurve
    from OCP.GeomConvert import GeomConvert
    from OCP.TopAbs import TopAbs_EDGE, TopAbs_REVERSED
    from OCP.TopExp import TopExp
    from OCP.TopoDS import TopoDS
    from OCP.TopTools import TopTools_IndexedMapOfShape

    s = _as_shape(shape)
    emap = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(s, TopAbs_EDGE, emap)
    out: list[EdgeCurve] = []
    for i in range(1, emap.Extent() + 1):
        edge = TopoDS.Edge_s(emap.FindKey(i))
        geom, first, last = _edge_curve(edge)
        if geom is None:
            continue
        converted = False
        if not isinstance(geom, Geom_BSplineCurve):
            if not convert or not (math.isfinite(first) and math.isfinite(last)
                                   and first < last):
                continue
            trimmed = Geom_TrimmedCurve(geom, first, last)
            geom = _construction(lambda t=trimmed: GeomConvert.CurveToBSplineCurve_s(t),
                                 "conversion to a B-spline")
            first, last = geom.FirstParameter(), geom.LastParameter()
            converted = True
        out.append(EdgeCurve(_from_geom(geom, None), edge, first, last,
                             edge.Orientation() == TopAbs_REVERSED, converted))
    return out


def _check_range(curve: BSplineCurve, first: float | None,
                 last: float | None) -> tuple[float, float]:
    a, b = curve.domain
    u0 = a if first is None else float(as_float_array(first, "first", ndim=0))
    u1 = b if last is None else float(as_float_array(last, "last", ndim=0))
    if not u0 < u1:
        raise ParameterError(f"first = {fmt(u0)} must be less than last = {fmt(u1)}")
    if curve.is_periodic:
        period = b - a
        if not (a <= u0 <= b) or u1 - u0 > period:
            raise DomainError(
                f"the range first = {fmt(u0)}, last = {fmt(u1)} must start inside the period"
                f" [{fmt(a)}, {fmt(b)}] and be at most one period ({fmt(period)}) long"
            )
    elif u0 < a or u1 > b:
        raise DomainError(
            f"the range first = {fmt(u0)}, last = {fmt(u1)} lies outside the domain"
            f" [{fmt(a)}, {fmt(b)}]"
        )
    return u0, u1


def to_edge(curve: BSplineCurve, first: float | None = None,
            last: float | None = None) -> Any:
    """A ``TopoDS_Edge`` on a splinecad curve (over its domain, or ``[first, last]``).

    Parameters
    ----------
    curve : BSplineCurve
        2-D curves are placed in the plane z = 0.
    first, last : float, optional
        A sub-range of the domain (of at most one period for closed curves).

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> e = to_edge(BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2))
    >>> e.ShapeType().name
    'TopAbs_EDGE'
    """
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge

    c = _as_curve(curve)
    u0, u1 = _check_range(c, first, last)
    geom = to_occ(c)
    if first is None and last is None:
        maker = _construction(lambda: BRepBuilderAPI_MakeEdge(geom), "edge")
    else:
        maker = _construction(lambda: BRepBuilderAPI_MakeEdge(geom, u0, u1), "edge")
    if not maker.IsDone():
        raise OCCTError(f"BRepBuilderAPI_MakeEdge failed: {maker.Error()}")
    return maker.Edge()


# OCCT's reference operations live in occ_ops; re-exported here for compatibility, on
# first access (occ_ops imports this module, so importing it here would be circular when
# occ_ops is imported first).
_OPS = frozenset({"occ_continuity", "occ_derivatives", "occ_increase_degree", "occ_insert_knot",
                  "occ_interpolate", "occ_is_cn", "occ_remove_knot"})


#: The editing references (segment, reversal, seam, join, degree reduction) in occ_ops_edit.
_EDIT_OPS = frozenset({"occ_segment", "occ_reversed", "occ_reversed_parameter",
                       "occ_set_origin", "occ_join", "occ_bezier_pieces", "occ_approximate"})
#: OCCT's approximation of points (GeomAPI_PointsToBSpline), in occ_ops_fit.
_FIT_OPS = frozenset({"occ_approximate_points", "occ_interpolate_tangents"})


def __getattr__(name: str) -> Any:
    if name in _OPS:
        from . import occ_ops

        return getattr(occ_ops, name)
    if name in _EDIT_OPS:
        from . import occ_ops_edit

        return getattr(occ_ops_edit, name)
    if name in _FIT_OPS:
        from . import occ_ops_fit

        return getattr(occ_ops_fit, name)
    raise AttributeError(f"module 'splinecad.occ' has no attribute {name!r}")
