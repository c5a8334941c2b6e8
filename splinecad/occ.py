"""The OpenCASCADE bridge: the only module of splinecad that talks to OCP.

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
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_count, as_float_array, check_finite, fmt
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
    TangentError,
)

__all__ = [
    "MAX_DEGREE",
    "EdgeCurve",
    "to_occ",
    "to_occ2d",
    "from_occ",
    "to_edge",
    "bspline_edges",
    "occ_derivatives",
    "occ_continuity",
    "occ_is_cn",
    "occ_insert_knot",
    "occ_increase_degree",
    "occ_interpolate",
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
        work.SetNotPeriodic()
        return _from_geom(work, dim)
    if geom.IsPeriodic():
        shift = int(mults[0]) - 1  # see _occ_data
        if shift:
            poles = np.roll(poles, shift, axis=0)
            weights = None if weights is None else np.roll(weights, shift)
        return BSplineCurve.closed(poles, degree, knots=flat, weights=weights)
    return BSplineCurve(poles, flat, degree, weights=weights)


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


# -- evaluation and operations (oracles for the validation suite) -------------------------
def _as_geom(curve: Any) -> tuple[Any, BSplineCurve]:
    """The OCCT curve and its splinecad twin, from either."""
    from OCP.Geom import Geom_BSplineCurve

    if isinstance(curve, BSplineCurve):
        return to_occ(curve), curve
    if isinstance(curve, Geom_BSplineCurve):
        return curve, _from_geom(curve, None)
    raise InputTypeError(
        f"curve must be a BSplineCurve or a Geom_BSplineCurve, got {type(curve).__name__}"
    )


def occ_derivatives(curve: Any, t: ArrayLike, n: int = 0, *,
                    side: Literal["right", "left"] = "right",
                    extrapolate: bool = False) -> FloatArray:
    """OCCT's point and derivatives ``D0..Dn`` of a curve, shaped like splinecad's.

    Parameters
    ----------
    curve : BSplineCurve or Geom_BSplineCurve
    t : array_like
        Parameters.  Closed curves wrap them into one period here (OCCT's own
        period loop would hang on huge values); open curves raise
        :class:`~splinecad.errors.DomainError` outside the domain unless
        ``extrapolate``.
    n : int
        Highest derivative order (>= 0).  Orders up to 3 use ``D0``..``D3``,
        higher ones ``DN``.
    side : {"right", "left"}
        Which limit at a knot: OCCT's default is the right one; the left one
        is evaluated with ``LocalDN`` on the span ending at the knot.  As in
        splinecad, the end of an open curve's domain gives the left limit;
        on a closed curve the seam ``u = b`` is ``u = a`` (as OCCT wraps it).

    Returns
    -------
    ndarray, shape ``t.shape + (n + 1, dim)``
        ``dim`` is that of the splinecad curve (3 for an OCCT curve).

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2)
    >>> occ_derivatives(c, 0.5, 1)
    array([[1. , 0.5],
           [2. , 0. ]])
    """
    geom, twin = _as_geom(curve)
    nd = as_count(n, "n")
    if side not in ("right", "left"):
        raise SplineError(f"side must be 'right' or 'left', got {side!r}")
    u = as_float_array(t, "t")
    shape = u.shape
    flat = u.reshape(-1)
    a, b = twin.domain
    if twin.is_periodic:  # wrap like splinecad: the seam u = b is u = a (right limits)
        period = b - a
        out_r = (flat < a) | (flat >= b)
        if side == "right" and out_r.any():
            w = a + np.mod(flat[out_r] - a, period)
            w[w >= b] = a
            flat[out_r] = w
        out_l = (flat <= a) | (flat > b)
        if side == "left" and out_l.any():
            w = b - np.mod(b - flat[out_l], period)
            w[w <= a] = b
            flat[out_l] = w
    elif not extrapolate and flat.size and (flat.min() < a or flat.max() > b):
        bad = flat.min() if flat.min() < a else flat.max()
        raise DomainError(f"t = {fmt(bad)} lies outside the domain [{fmt(a)}, {fmt(b)}]")
    dim = twin.dim if isinstance(curve, BSplineCurve) else 3
    out = np.empty((flat.size, nd + 1, 3))
    knots = np.array([geom.Knot(i) for i in range(1, geom.NbKnots() + 1)])
    for j, x in enumerate(flat.tolist()):
        # the left limit (and the domain end, as in splinecad) through LocalD* on the span
        # ending at x; OCCT's plain D* would wrap the end of a periodic curve to its start
        left = side == "left" or (x == b and not twin.is_periodic)
        out[j] = _occ_eval_one(geom, x, nd, knots if left else None)
    return np.ascontiguousarray(out[..., :dim]).reshape(shape + (nd + 1, dim))


def _occ_eval_one(geom: Any, u: float, nd: int, knots: FloatArray | None) -> FloatArray:
    from OCP.gp import gp_Pnt, gp_Vec

    res = np.empty((nd + 1, 3))
    if knots is not None:
        # left limit: the span (K[k1], K[k2]] holding u, 1-based for OCCT
        j = int(np.searchsorted(knots, u, side="left"))
        k2 = min(max(j, 1), knots.size - 1) + 1
        k1 = k2 - 1
        if nd >= 1:
            for order in range(1, nd + 1):
                v = geom.LocalDN(u, k1, k2, order)
                res[order] = (v.X(), v.Y(), v.Z())
        q = geom.LocalValue(u, k1, k2)
        res[0] = (q.X(), q.Y(), q.Z())
        return res
    p = gp_Pnt()
    vecs = [gp_Vec() for _ in range(min(nd, 3))]
    if nd == 0:
        geom.D0(u, p)
    elif nd == 1:
        geom.D1(u, p, *vecs)
    elif nd == 2:
        geom.D2(u, p, *vecs)
    else:
        geom.D3(u, p, *vecs)
    res[0] = (p.X(), p.Y(), p.Z())
    for order, v in enumerate(vecs, start=1):
        res[order] = (v.X(), v.Y(), v.Z())
    for order in range(4, nd + 1):
        v = geom.DN(u, order)
        res[order] = (v.X(), v.Y(), v.Z())
    return res


def occ_continuity(curve: Any) -> str:
    """OCCT's global continuity of a curve: ``"C0"``, ``"C1"``, ``"C2"``, ``"C3"`` or ``"CN"``.

    ``Continuity()`` is the degree minus the largest *interior* multiplicity;
    for periodic curves OCCT ignores the seam (see REFERENCE.md).

    Examples
    --------
    >>> from splinecad import BSplineCurve, knots
    >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0], [3, 1], [4, 0]],
    ...                  [0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3)
    >>> occ_continuity(c)
    'C2'
    """
    geom, _ = _as_geom(curve)
    return str(geom.Continuity().name).removeprefix("GeomAbs_")


def occ_is_cn(curve: Any, n: int) -> bool:
    """OCCT's ``IsCN(n)``: is the curve at least C^n everywhere (n >= 0)?

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2)
    >>> occ_is_cn(c, 7)
    True
    """
    geom, _ = _as_geom(curve)
    return bool(geom.IsCN(as_count(n, "n")))


def occ_insert_knot(curve: Any, u: float, times: int = 1) -> BSplineCurve:
    """Insert a knot with OCCT's ``InsertKnot(u, times)``; the result as a splinecad curve.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2)
    >>> occ_insert_knot(c, 0.5).knots.tolist()
    [0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]
    """
    geom, twin = _as_geom(curve)
    x = float(as_float_array(u, "u", ndim=0))
    m = as_count(times, "times", minimum=1)
    a, b = twin.domain
    if not a <= x <= b:
        raise DomainError(f"u = {fmt(x)} lies outside the domain [{fmt(a)}, {fmt(b)}]")
    knots = np.array([geom.Knot(i) for i in range(1, geom.NbKnots() + 1)])
    mults = np.array([geom.Multiplicity(i) for i in range(1, geom.NbKnots() + 1)])
    hit = np.flatnonzero(knots == x)
    end = bool(hit.size) and hit[0] in (0, knots.size - 1)
    have = int(mults[hit[0]]) if hit.size else 0
    limit = twin.degree if not end else twin.degree + (0 if twin.is_periodic else 1)
    if have + m > limit:
        raise OCCTLimitError(
            f"inserting u = {fmt(x)} {m} times gives multiplicity {have + m}; OpenCASCADE"
            f" allows at most {limit} there"
        )
    if geom.IsPeriodic() and end:
        raise OCCTLimitError(
            "OpenCASCADE cannot raise the multiplicity of a periodic curve's seam knot"
            f" u = {fmt(x)} with InsertKnot"
        )
    work = geom.Copy() if not isinstance(curve, BSplineCurve) else geom
    _construction(lambda: work.InsertKnot(x, m, 0.0, True), "knot insertion")
    return _checked_same(twin, _from_geom(work, twin.dim if isinstance(curve, BSplineCurve)
                                          else None), "InsertKnot")


def occ_increase_degree(curve: Any, degree: int) -> BSplineCurve:
    """Raise the degree with OCCT's ``IncreaseDegree``; the result as a splinecad curve.

    Only clamped and closed curves: on unclamped open curves OCCT's result is
    wrong or it fails, so those raise :class:`~splinecad.errors.OCCTLimitError`.
    The result is checked against the input; where OCCT changes the geometry
    (closed curves with a repeated seam and a repeated interior knot) an
    :class:`~splinecad.errors.OCCTError` is raised instead of a wrong curve.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2)
    >>> occ_increase_degree(c, 3).control_points.tolist()[1]
    [0.6666666666666666, 0.6666666666666666]
    """
    from ._inputs import as_degree

    geom, twin = _as_geom(curve)
    q = as_degree(degree)
    if q > MAX_DEGREE:
        raise OCCTLimitError(f"degree = {q} exceeds OpenCASCADE's MaxDegree = {MAX_DEGREE}")
    if q < twin.degree:
        raise SplineError(f"degree = {q} is below the curve's degree {twin.degree}")
    if not (twin.is_clamped or twin.is_periodic):
        raise OCCTLimitError(
            "OpenCASCADE's IncreaseDegree gives wrong results (or fails) on an unclamped open"
            " curve; elevate curve.clamped() instead"
        )
    work = geom.Copy() if not isinstance(curve, BSplineCurve) else geom
    _construction(lambda: work.IncreaseDegree(q), "degree elevation")
    try:
        after = _from_geom(work, twin.dim if isinstance(curve, BSplineCurve) else None)
    except SplineError as exc:  # seen: NaN poles on closed rational curves (OCCT 7.9.3)
        raise OCCTError(
            f"OpenCASCADE's IncreaseDegree changed the curve into an invalid one ({exc})"
        ) from None
    return _checked_same(twin, after, "IncreaseDegree")


def _checked_same(before: BSplineCurve, after: BSplineCurve, what: str) -> BSplineCurve:
    """Raise OCCTError when an OCCT operation that must keep the geometry changed it."""
    a, b = before.domain
    t = np.unique(np.concatenate([np.linspace(a, b, 33), before.knots[
        (before.knots >= a) & (before.knots <= b)]]))
    pa = before(t)
    pb = after(t)[..., : before.dim]
    dev = float(np.abs(pa - pb).max())
    if not dev <= 1e-9 * max(before.size, 1e-300):
        raise OCCTError(
            f"OpenCASCADE's {what} changed the curve by {fmt(dev)} (curve size"
            f" {fmt(before.size)}); OCCT 7.9.3 does this e.g. on periodic curves whose seam"
            " and an interior knot are both repeated"
        )
    return after


def occ_interpolate(points: ArrayLike, parameters: ArrayLike | None = None,
                    periodic: bool = False, tangents: ArrayLike | None = None,
                    scale: bool = False, *, tolerance: float = 1e-7) -> BSplineCurve:
    """OCCT's cubic interpolation (``GeomAPI_Interpolate``) as a splinecad curve.

    This is what cadquery and build123d users get from ``spline``/``make_spline``:
    chord-length parameters from 0 by default, end tangents estimated from a
    Lagrange cubic when none are given, and a periodic result that is only C1
    at the seam.  It is the reference the validation suite compares against.

    Parameters
    ----------
    points : (n, dim) array_like
        n >= 2 points in 2-D (placed in z = 0, result 2-D) or 3-D.
    parameters : (n,) array_like, optional
        Strictly increasing parameters (``n + 1`` of them when ``periodic``:
        the last one closes the loop).
    periodic : bool
        A closed, periodic interpolant.
    tangents : (2, dim) or (n, dim) array_like, optional
        The start and end tangents, or one tangent per point.
    scale : bool
        OCCT's ``Scale`` flag of ``Load``: rescale the tangents (see REFERENCE.md).
    tolerance : float
        Points closer than this are refused (OCCT's confusion check).

    Raises
    ------
    InterpolationError, ParameterError, TangentError
        On bad data, before OCCT sees it.

    Examples
    --------
    >>> c = occ_interpolate([[0, 0], [1, 1], [2, 0], [3, 1]])
    >>> c.degree, c.n_control, bool(abs(c(c.domain[1])[0] - 3) < 1e-12)
    (3, 6, True)
    """
    from OCP.GeomAPI import GeomAPI_Interpolate
    from OCP.gp import gp_Pnt, gp_Vec
    from OCP.TColgp import TColgp_Array1OfVec, TColgp_HArray1OfPnt
    from OCP.TColStd import TColStd_HArray1OfBoolean, TColStd_HArray1OfReal

    pts = as_float_array(points, "points", ndim=2)
    n, dim = pts.shape
    if dim not in (2, 3):
        raise DimensionError(f"points must be 2-D or 3-D, got shape {pts.shape}")
    if n < 2:
        raise InterpolationError(f"points must hold at least 2 points, got {n}")
    tol = float(as_float_array(tolerance, "tolerance", ndim=0))
    if not tol > 0:
        raise InterpolationError(f"tolerance must be > 0, got {fmt(tol)}")
    pts3 = np.hstack([pts, np.zeros((n, 1))]) if dim == 2 else pts
    chords = np.linalg.norm(np.diff(pts3, axis=0), axis=1)
    if (chords <= tol).any():
        i = int(np.argmax(chords <= tol))
        raise InterpolationError(
            f"points[{i}] and points[{i + 1}] are {fmt(chords[i])} apart, not more than"
            f" tolerance = {fmt(tol)}"
        )
    if periodic and np.linalg.norm(pts3[-1] - pts3[0]) <= tol:
        raise InterpolationError(
            "periodic interpolation closes the loop itself: do not repeat the first point"
            " at the end"
        )
    harr = TColgp_HArray1OfPnt(1, n)
    for i, (x, y, z) in enumerate(pts3.tolist()):
        harr.SetValue(i + 1, gp_Pnt(x, y, z))
    if parameters is None:
        interp = _construction(lambda: GeomAPI_Interpolate(harr, bool(periodic), tol),
                               "interpolation")
    else:
        prm = as_float_array(parameters, "parameters", ndim=1)
        want = n + 1 if periodic else n
        if prm.size != want:
            raise ParameterError(
                f"parameters must have {want} entries for {n} points"
                f"{' (periodic: one more to close the loop)' if periodic else ''},"
                f" got {prm.size}"
            )
        d = np.diff(prm)
        if (d <= np.spacing(np.abs(prm[:-1])) * 4).any():
            i = int(np.argmax(d <= np.spacing(np.abs(prm[:-1])) * 4))
            raise ParameterError(
                f"parameters must be strictly increasing: parameters[{i}] = {fmt(prm[i])},"
                f" parameters[{i + 1}] = {fmt(prm[i + 1])}"
            )
        hprm = TColStd_HArray1OfReal(1, prm.size)
        for i, x in enumerate(prm.tolist()):
            hprm.SetValue(i + 1, x)
        interp = _construction(lambda: GeomAPI_Interpolate(harr, hprm, bool(periodic), tol),
                               "interpolation")
    if tangents is not None:
        tan = as_float_array(tangents, "tangents", ndim=2)
        if tan.shape[1] != dim or tan.shape[0] not in (2, n):
            raise TangentError(
                f"tangents must have shape (2, {dim}) or ({n}, {dim}), got {tan.shape}"
            )
        norms = np.linalg.norm(tan, axis=1)
        if (norms <= tol).any():
            i = int(np.argmax(norms <= tol))
            raise TangentError(f"tangents[{i}] has length {fmt(norms[i])}; it must be > {tol}")
        tan3 = np.hstack([tan, np.zeros((tan.shape[0], 1))]) if dim == 2 else tan
        if tan.shape[0] == 2 and n != 2:
            t0, t1 = (gp_Vec(*row) for row in tan3.tolist())
            interp.Load(t0, t1, bool(scale))
        else:
            vecs = TColgp_Array1OfVec(1, n)
            flags = TColStd_HArray1OfBoolean(1, n)
            for i, row in enumerate(tan3.tolist()):
                vecs.SetValue(i + 1, gp_Vec(*row))
                flags.SetValue(i + 1, True)
            interp.Load(vecs, flags, bool(scale))
    _construction(interp.Perform, "interpolation")
    if not interp.IsDone():
        raise InterpolationError("GeomAPI_Interpolate failed on these points")
    return _from_geom(interp.Curve(), dim)
