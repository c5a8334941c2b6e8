"""OpenCASCADE's measuring and construction routines, the reference side of the toolkit.

The companions of :mod:`splinecad.occ_ops` for the curve toolkit: arc length
(``GCPnts_AbscissaPoint``), local properties (``GeomLProp_CLProps``), point
projection (``GeomAPI_ProjectPointOnCurve``) and conics (``GC_MakeCircle``,
``GC_MakeArcOfCircle``, ``GC_MakeEllipse`` converted by
``GeomConvert::CurveToBSplineCurve``).  Each call is guarded first as in
:mod:`splinecad.occ`: parameters inside the domain (a periodic curve's
parameter loop would hang on huge values), finite inputs, OCCT's own failures
raised as :class:`~splinecad.errors.OCCTError`.

Examples
--------
>>> from splinecad import BSplineCurve
>>> from splinecad.occ_ops_geometry import occ_length
>>> cusp = BSplineCurve([[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 0, 0]], [0] * 4 + [1] * 4, 3)
>>> round(occ_length(cusp, tolerance=1e-10), 12)   # 8/9 = 0.888888888889 exactly
0.888888888861
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_float_array, fmt
from .bspline import BSplineCurve
from .errors import DimensionError, DomainError, OCCTError, SplineError
from .occ import _construction, _from_geom
from .occ_ops import _as_geom

__all__ = [
    "occ_length",
    "occ_parameter_at_length",
    "occ_local_properties",
    "occ_closest_point",
    "occ_circle",
    "occ_arc",
    "occ_ellipse",
]

FloatArray = NDArray[np.float64]


def _positive(value: float, name: str) -> float:
    x = float(as_float_array(value, name, ndim=0))
    if not x > 0:
        raise SplineError(f"{name} must be > 0, got {fmt(x)}")
    return x


def _inside(twin: BSplineCurve, u: FloatArray, name: str) -> None:
    a, b = twin.domain
    if u.size and (u.min() < a or u.max() > b):
        bad = u.min() if u.min() < a else u.max()
        raise DomainError(f"{name} = {fmt(bad)} lies outside the domain [{fmt(a)}, {fmt(b)}]")


def occ_length(curve: Any, t0: float | None = None, t1: float | None = None, *,
               tolerance: float | None = None) -> float:
    """OCCT's arc length ``GCPnts_AbscissaPoint::Length`` from ``t0`` to ``t1``.

    ``tolerance=None`` is OCCT's default call (what cadquery's ``Edge.Length``
    style queries use); a number asks for that accuracy.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> occ_length(BSplineCurve([[0, 0], [3, 4]], [0, 0, 1, 1], 1))
    5.0
    """
    from OCP.GCPnts import GCPnts_AbscissaPoint
    from OCP.GeomAdaptor import GeomAdaptor_Curve

    geom, twin = _as_geom(curve)
    a, b = twin.domain
    u0 = float(as_float_array(a if t0 is None else t0, "t0", ndim=0))
    u1 = float(as_float_array(b if t1 is None else t1, "t1", ndim=0))
    _inside(twin, np.array([u0, u1]), "t")
    adaptor = GeomAdaptor_Curve(geom)
    if tolerance is None:
        return float(_construction(lambda: GCPnts_AbscissaPoint.Length_s(adaptor, u0, u1),
                                   "length"))
    tol = _positive(tolerance, "tolerance")
    return float(_construction(lambda: GCPnts_AbscissaPoint.Length_s(adaptor, u0, u1, tol),
                               "length"))


def occ_parameter_at_length(curve: Any, s: ArrayLike, *, tolerance: float = 1e-12) -> FloatArray:
    """OCCT's parameter at arc length ``s`` from the domain's start (``GCPnts_AbscissaPoint``).

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> occ_parameter_at_length(BSplineCurve([[0, 0], [3, 4]], [0, 0, 2, 2], 1), [2.5])
    array([1.])
    """
    from OCP.GCPnts import GCPnts_AbscissaPoint
    from OCP.GeomAdaptor import GeomAdaptor_Curve

    geom, twin = _as_geom(curve)
    tol = _positive(tolerance, "tolerance")
    sv = as_float_array(s, "s")
    a, _ = twin.domain
    adaptor = GeomAdaptor_Curve(geom)
    out = np.empty(sv.size)
    for i, x in enumerate(sv.ravel().tolist()):
        ap = _construction(lambda x=x: GCPnts_AbscissaPoint(tol, adaptor, x, a),
                           "parameter at length")
        if not ap.IsDone():
            raise OCCTError(f"GCPnts_AbscissaPoint failed at s = {fmt(x)}")
        out[i] = ap.Parameter()
    return out.reshape(sv.shape)


def occ_local_properties(curve: Any, t: ArrayLike, *, resolution: float = 1e-12,
                         ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """OCCT's unit tangent, curvature and principal normal (``GeomLProp_CLProps``).

    Returns ``(tangent, curvature, normal)`` of shapes ``(n, 3)``, ``(n,)``,
    ``(n, 3)`` for the flattened ``t``; NaN where OCCT reports the tangent or
    the normal undefined.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> T, k, N = occ_local_properties(BSplineCurve([[0, 0], [1, 1], [2, 0]],
    ...                                             [0, 0, 0, 1, 1, 1], 2), [0.5])
    >>> T[0].tolist(), float(k[0]), N[0].tolist()
    ([1.0, 0.0, 0.0], 1.0, [0.0, -1.0, 0.0])
    """
    from OCP.GeomLProp import GeomLProp_CLProps
    from OCP.gp import gp_Dir

    geom, twin = _as_geom(curve)
    u = as_float_array(t, "t").ravel()
    _inside(twin, u, "t")
    res = _positive(resolution, "resolution")
    tan = np.full((u.size, 3), np.nan)
    nor = np.full((u.size, 3), np.nan)
    kap = np.full(u.size, np.nan)
    props = GeomLProp_CLProps(geom, 2, res)
    d = gp_Dir()
    for i, x in enumerate(u.tolist()):
        props.SetParameter(x)
        if not props.IsTangentDefined():
            continue
        props.Tangent(d)
        tan[i] = (d.X(), d.Y(), d.Z())
        kap[i] = props.Curvature()
        if kap[i] > res:
            try:
                props.Normal(d)
                nor[i] = (d.X(), d.Y(), d.Z())
            except Exception as exc:  # OCCT raises when the normal is undefined
                if not type(exc).__module__.startswith("OCP"):
                    raise
    return tan, kap, nor


def occ_closest_point(curve: Any, points: ArrayLike) -> tuple[FloatArray, FloatArray,
                                                              FloatArray]:
    """OCCT's nearest orthogonal projection ``GeomAPI_ProjectPointOnCurve``.

    Returns ``(parameters, points, distances)``; NaN where OCCT finds no
    projection.  OCCT only reports orthogonal projections: an end point that
    is closer than any of them is not considered.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> u, p, d = occ_closest_point(BSplineCurve([[0, 0], [2, 0]], [0, 0, 1, 1], 1), [[1, 1]])
    >>> float(u[0]), float(d[0])
    (0.5, 1.0)
    """
    from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve
    from OCP.gp import gp_Pnt

    geom, twin = _as_geom(curve)
    dim = twin.dim if isinstance(curve, BSplineCurve) else 3
    pts = as_float_array(points, "points", ndim=2)
    if pts.shape[1] != dim:
        raise DimensionError(f"points must have shape (m, {dim}), got {pts.shape}")
    p3 = np.hstack([pts, np.zeros((pts.shape[0], 3 - dim))]) if dim < 3 else pts
    par = np.full(pts.shape[0], np.nan)
    near = np.full((pts.shape[0], 3), np.nan)
    dist = np.full(pts.shape[0], np.nan)
    for i, row in enumerate(p3.tolist()):
        proj = _construction(lambda row=row: GeomAPI_ProjectPointOnCurve(gp_Pnt(*row), geom),
                             "projection")
        if proj.NbPoints() == 0:
            continue
        par[i] = proj.LowerDistanceParameter()
        q = proj.NearestPoint()
        near[i] = (q.X(), q.Y(), q.Z())
        dist[i] = proj.LowerDistance()
    return par, near[:, :dim], dist


def _axes(center: ArrayLike, normal: ArrayLike, x_axis: ArrayLike | None) -> tuple[Any, int]:
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

    from .conics import _frame

    c, n, x, dim = _frame(center, normal, x_axis)
    return gp_Ax2(gp_Pnt(*c.tolist()), gp_Dir(*n.tolist()), gp_Dir(*x.tolist())), dim


def _converted(geom_curve: Any, dim: int) -> BSplineCurve:
    from OCP.GeomConvert import GeomConvert

    bs = _construction(lambda: GeomConvert.CurveToBSplineCurve_s(geom_curve),
                       "conversion to a B-spline")
    return _from_geom(bs, dim)


def occ_circle(center: ArrayLike, radius: float, *, normal: ArrayLike = (0.0, 0.0, 1.0),
               x_axis: ArrayLike | None = None) -> BSplineCurve:
    """OCCT's circle (``GC_MakeCircle``) converted to a periodic rational B-spline.

    Examples
    --------
    >>> c = occ_circle([0, 0], 2.0)
    >>> c.is_periodic, c.degree, c.periodic_control_points.shape
    (True, 2, (6, 2))
    """
    from OCP.GC import GC_MakeCircle

    r = _positive(radius, "radius")
    ax, dim = _axes(center, normal, x_axis)
    mk = _construction(lambda: GC_MakeCircle(ax, r), "circle")
    if not mk.IsDone():
        raise OCCTError("GC_MakeCircle failed")
    return _converted(mk.Value(), dim)


def occ_arc(center: ArrayLike, radius: float, start_angle: float, end_angle: float, *,
            normal: ArrayLike = (0.0, 0.0, 1.0),
            x_axis: ArrayLike | None = None) -> BSplineCurve:
    """OCCT's arc ``GC_MakeArcOfCircle(circle, start, end, True)`` as a rational B-spline.

    Examples
    --------
    >>> import math
    >>> a = occ_arc([0, 0], 1.0, 0.0, math.pi / 2)
    >>> a.degree, a.n_control
    (2, 3)
    """
    from OCP.GC import GC_MakeArcOfCircle
    from OCP.gp import gp_Circ

    r = _positive(radius, "radius")
    a0 = float(as_float_array(start_angle, "start_angle", ndim=0))
    a1 = float(as_float_array(end_angle, "end_angle", ndim=0))
    ax, dim = _axes(center, normal, x_axis)
    mk = _construction(lambda: GC_MakeArcOfCircle(gp_Circ(ax, r), a0, a1, True), "arc")
    if not mk.IsDone():
        raise OCCTError("GC_MakeArcOfCircle failed")
    return _converted(mk.Value(), dim)


def occ_ellipse(center: ArrayLike, major_radius: float, minor_radius: float, *,
                normal: ArrayLike = (0.0, 0.0, 1.0),
                x_axis: ArrayLike | None = None) -> BSplineCurve:
    """OCCT's ellipse (``GC_MakeEllipse``, major axis along ``x_axis``) as a rational B-spline.

    Examples
    --------
    >>> e = occ_ellipse([0, 0, 0], 3.0, 1.0)
    >>> e.is_periodic, e.dim
    (True, 3)
    """
    from OCP.GC import GC_MakeEllipse

    r1 = _positive(major_radius, "major_radius")
    r2 = _positive(minor_radius, "minor_radius")
    if r2 > r1:
        raise SplineError(f"minor_radius = {fmt(r2)} exceeds major_radius = {fmt(r1)}")
    ax, dim = _axes(center, normal, x_axis)
    mk = _construction(lambda: GC_MakeEllipse(ax, r1, r2), "ellipse")
    if not mk.IsDone():
        raise OCCTError("GC_MakeEllipse failed")
    return _converted(mk.Value(), dim)
