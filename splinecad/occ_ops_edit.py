"""OpenCASCADE's curve-editing routines, the reference side of the editing cross-checks.

The companions of :mod:`splinecad.occ_ops` for
:meth:`~splinecad.BSplineCurve.segment` (``Geom_BSplineCurve::Segment``),
:meth:`~splinecad.BSplineCurve.reversed` (``Reverse`` and
``ReversedParameter``), :meth:`~splinecad.BSplineCurve.with_seam_at`
(``InsertKnot`` + ``SetOrigin``), :func:`splinecad.join`
(``GeomConvert_CompCurveToBSplineCurve``) and
:meth:`~splinecad.BSplineCurve.reduce_degree`, for which OCCT has no B-spline
routine: its Bezier decomposition (``GeomConvert_BSplineCurveToBezierCurve``,
the first stage of The NURBS Book A5.11) and its approximation at one degree
less (``GeomConvert_ApproxCurve``) are the references.  Each call is guarded
first as in :mod:`splinecad.occ`: finite parameters inside the range OCCT
handles without looping (a closed curve's parameters within one period of
its domain), OCCT's exceptions raised as :class:`~splinecad.errors.OCCTError`.
Every function works on a copy: the caller's ``Geom_BSplineCurve`` is never
modified.

Examples
--------
>>> from splinecad import BSplineCurve
>>> from splinecad.occ_ops_edit import occ_segment
>>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2)
>>> occ_segment(c, 0.25, 0.75).domain
(0.25, 0.75)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_count, as_float_array, as_real, fmt
from .bspline import BSplineCurve
from .errors import DimensionError, DomainError, OCCTError, SplineError
from .occ import _construction, _from_geom
from .occ_ops import _as_geom

__all__ = [
    "occ_segment",
    "occ_reversed",
    "occ_reversed_parameter",
    "occ_set_origin",
    "occ_join",
    "occ_bezier_pieces",
    "occ_approximate",
]

FloatArray = NDArray[np.float64]


def _dim(curve: Any, twin: BSplineCurve) -> int | None:
    return twin.dim if isinstance(curve, BSplineCurve) else None


def _copy(curve: Any, geom: Any) -> Any:
    """A Geom_BSplineCurve to modify: ``to_occ``'s fresh one, or a copy of the caller's."""
    return geom if isinstance(curve, BSplineCurve) else geom.Copy()


def occ_segment(curve: Any, t0: float, t1: float, *, tolerance: float | None = None
                ) -> BSplineCurve:
    """OCCT's ``Segment(t0, t1)``: the piece of the curve on ``[t0, t1]``.

    Parameters
    ----------
    curve : BSplineCurve or Geom_BSplineCurve
    t0, t1 : float
        An open curve: inside its domain, ``t0 < t1``.  A closed curve:
        ``t0`` within one period of the domain (OCCT's parameter location
        loops by periods) and ``t0 < t1 <= t0 + period``.
    tolerance : float, optional
        OCCT's ``theTolerance`` (default ``Precision::PConfusion()``, 1e-9).

    Notes
    -----
    OCCT moves an end that lies close to a knot onto that knot (measured on
    7.9.3: 1e-11 from a knot, also with ``theTolerance = 1e-14``), so its
    piece can start or end elsewhere than asked; the battery reports that.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> loop = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1]], 2)
    >>> occ_segment(loop, 3.5, 4.5).domain
    (3.5, 4.5)
    """
    geom, twin = _as_geom(curve)
    x0, x1 = as_real(t0, "t0"), as_real(t1, "t1")
    a, b = twin.domain
    if not x0 < x1:
        raise DomainError(f"segment needs t0 < t1; got t0 = {fmt(x0)}, t1 = {fmt(x1)}")
    if twin.is_periodic:
        period = b - a
        if not (a - period <= x0 <= b) or x1 - x0 > period:
            raise DomainError(
                f"OCCT's Segment of a closed curve needs t0 within one period of the domain"
                f" [{fmt(a)}, {fmt(b)}] and t1 - t0 <= the period {fmt(period)}; got"
                f" t0 = {fmt(x0)}, t1 = {fmt(x1)}"
            )
    elif not (a <= x0 and x1 <= b):
        raise DomainError(
            f"t0 = {fmt(x0)}, t1 = {fmt(x1)}: not inside the domain [{fmt(a)}, {fmt(b)}]"
        )
    work = _copy(curve, geom)
    if tolerance is None:
        _construction(lambda: work.Segment(x0, x1), "segment")
    else:
        tol = as_real(tolerance, "tolerance")
        if not tol >= 0:
            raise SplineError(f"tolerance must be >= 0, got {fmt(tol)}")
        _construction(lambda: work.Segment(x0, x1, tol), "segment")
    return _from_geom(work, _dim(curve, twin))


def occ_reversed(curve: Any) -> BSplineCurve:
    """OCCT's ``Reverse()``: the curve traversed backwards on the same domain.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> occ_reversed(BSplineCurve([[0.0, 0.0], [1.0, 0.0], [3.0, 1.0]], [0, 0, 0, 1, 1, 1],
    ...                           2)).control_points.tolist()
    [[3.0, 1.0], [1.0, 0.0], [0.0, 0.0]]
    """
    geom, twin = _as_geom(curve)
    work = _copy(curve, geom)
    _construction(work.Reverse, "reversal")
    return _from_geom(work, _dim(curve, twin))


def occ_reversed_parameter(curve: Any, t: ArrayLike) -> FloatArray:
    """OCCT's ``ReversedParameter(t)``: the reversed curve's parameter of the point at ``t``.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0.0, 0.0], [1.0, 0.0], [3.0, 1.0]], [1, 1, 1, 3, 3, 3], 2)
    >>> occ_reversed_parameter(c, [1.5, 3.0]).tolist()
    [2.5, 1.0]
    """
    geom, _ = _as_geom(curve)
    u = as_float_array(t, "t")
    out = np.array([geom.ReversedParameter(x) for x in u.reshape(-1).tolist()], dtype=np.float64)
    return out.reshape(u.shape)


def occ_set_origin(curve: Any, u: float) -> BSplineCurve:
    """OCCT's ``SetOrigin``: a closed curve's seam moved to ``u`` (a knot inserted first).

    ``u`` is wrapped into the domain here (OCCT's parameter location would
    loop by periods on huge values).  When ``u`` is not a knot it is inserted
    once with ``InsertKnot`` and the seam set with ``SetOrigin(index)``.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> loop = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1]], 2)
    >>> occ_set_origin(loop, 1.5).periodic_knots.tolist()
    [1.5, 2.0, 3.0, 4.0, 5.0, 5.5]
    """
    geom, twin = _as_geom(curve)
    x = as_real(u, "u")
    if not twin.is_periodic:
        raise DomainError("SetOrigin needs a closed (periodic) curve; this one is open")
    a, b = twin.domain
    x = float(twin._wrap(np.array([x]), "right")[0])
    work = _copy(curve, geom)
    knots = [work.Knot(i) for i in range(1, work.NbKnots() + 1)]
    if x not in knots:
        _construction(lambda: work.InsertKnot(x, 1, 0.0, True), "knot insertion")
        knots = [work.Knot(i) for i in range(1, work.NbKnots() + 1)]
        if x not in knots:
            raise OCCTError(f"OCCT's InsertKnot did not insert u = {fmt(x)} (knots {knots})")
    index = knots.index(x) + 1
    if index > 1:
        _construction(lambda: work.SetOrigin(index), "new origin")
    return _from_geom(work, _dim(curve, twin))


def occ_join(curves: Sequence[Any], *, tolerance: float = 1e-7) -> BSplineCurve:
    """OCCT's ``GeomConvert_CompCurveToBSplineCurve``: the curves joined end to start.

    Each curve is added after the previous one with ``Add(curve, tolerance,
    After=True, WithRatio=False)``: its parameters are shifted to start where
    the previous curve ends (the parametrization of :func:`splinecad.join`).

    Notes
    -----
    OCCT matches either end of the curve it adds: a closed piece (both its
    ends at the chain's end) is added reversed (measured on 7.9.3), where
    :func:`splinecad.join` keeps every curve's direction.

    Raises
    ------
    splinecad.errors.OCCTError
        When OCCT refuses to add a curve (its ends do not meet within
        ``tolerance``); the message names its index.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> first = BSplineCurve([[0.0, 0.0], [1.0, 0.0]], [0, 0, 1, 1], 1)
    >>> second = BSplineCurve([[1.0, 0.0], [1.0, 1.0], [2.0, 1.0]], [0, 0, 0, 2, 2, 2], 2)
    >>> occ_join([first, second]).domain
    (0.0, 3.0)
    """
    from OCP.GeomConvert import GeomConvert_CompCurveToBSplineCurve

    items = list(curves) if not isinstance(curves, (str, bytes)) else None
    if not items:
        raise SplineError("curves must be a non-empty sequence of curves")
    tol = as_real(tolerance, "tolerance")
    if not tol > 0:
        raise SplineError(f"tolerance must be > 0, got {fmt(tol)}")
    pairs = [_as_geom(c) for c in items]
    dims = {_dim(c, twin) for c, (_, twin) in zip(items, pairs)}
    if len(dims) > 1:
        raise DimensionError(f"curves must have one dimension, got {sorted(map(str, dims))}")
    comp = _construction(lambda: GeomConvert_CompCurveToBSplineCurve(pairs[0][0].Copy()),
                         "composite curve")
    for i, (geom, _) in enumerate(pairs[1:], start=1):
        ok = _construction(lambda g=geom: comp.Add(g.Copy(), tol, True, False, 0),
                           "composite curve")
        if not ok:
            raise OCCTError(
                f"OCCT's CompCurveToBSplineCurve refused curves[{i}]: its start does not meet"
                f" the end of curves[{i - 1}] within tolerance {fmt(tol)}"
            )
    return _from_geom(comp.BSplineCurve(), dims.pop())


def occ_bezier_pieces(curve: Any) -> list[BSplineCurve]:
    """OCCT's Bezier decomposition (``GeomConvert_BSplineCurveToBezierCurve``).

    Each arc comes back as a clamped single-span curve on its own parameter
    interval (as :meth:`~splinecad.BSplineCurve.bezier_segments` gives them).

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0], [3, 1]], [0, 0, 0, 0.5, 1, 1, 1], 2)
    >>> [p.domain for p in occ_bezier_pieces(c)]
    [(0.0, 0.5), (0.5, 1.0)]
    """
    from OCP.GeomConvert import GeomConvert_BSplineCurveToBezierCurve
    from OCP.TColStd import TColStd_Array1OfReal

    geom, twin = _as_geom(curve)
    conv = _construction(lambda: GeomConvert_BSplineCurveToBezierCurve(geom),
                         "Bezier decomposition")
    count = int(conv.NbArcs())
    breaks = TColStd_Array1OfReal(1, count + 1)
    conv.Knots(breaks)
    dim = _dim(curve, twin) or 3
    out = []
    for i in range(1, count + 1):
        arc = conv.Arc(i)
        n = arc.NbPoles()
        pts = np.array([(q.X(), q.Y(), q.Z()) for q in (arc.Pole(j) for j in range(1, n + 1))])
        w = (np.array([arc.Weight(j) for j in range(1, n + 1)]) if arc.IsRational() else None)
        k = [breaks.Value(i)] * n + [breaks.Value(i + 1)] * n
        out.append(BSplineCurve(pts[:, :dim], k, n - 1, weights=w))
    return out


def occ_approximate(curve: Any, degree: int, *, tolerance: float, continuity: int = 1,
                    max_segments: int = 1000) -> tuple[BSplineCurve, float]:
    """OCCT's ``GeomConvert_ApproxCurve`` at the given degree: (curve, OCCT's MaxError()).

    OCCT's approximation of the curve by a B-spline of at most ``degree``
    within ``tolerance`` (absolute, 3-D), ``C^continuity`` (0, 1 or 2).
    It is the OCCT reference of :meth:`~splinecad.BSplineCurve.reduce_degree`
    (OCCT has no B-spline degree reduction).

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2).elevate_degree()
    >>> approx, err = occ_approximate(c, 2, tolerance=1e-9)
    >>> approx.degree, err < 1e-12
    (2, True)
    """
    from OCP.GeomAbs import GeomAbs_C0, GeomAbs_C1, GeomAbs_C2
    from OCP.GeomConvert import GeomConvert_ApproxCurve

    geom, twin = _as_geom(curve)
    q = as_count(degree, "degree", minimum=1)
    if q > 14:
        raise SplineError(f"degree = {q}: GeomConvert_ApproxCurve approximates up to degree 14")
    tol = as_real(tolerance, "tolerance")
    if not (tol > 0 and math.isfinite(tol)):
        raise SplineError(f"tolerance must be a finite number > 0, got {fmt(tol)}")
    cont = as_count(continuity, "continuity")
    if cont > 2:
        raise SplineError(f"continuity must be 0, 1 or 2, got {cont}")
    segs = as_count(max_segments, "max_segments", minimum=1)
    shape = (GeomAbs_C0, GeomAbs_C1, GeomAbs_C2)[cont]
    approx = _construction(lambda: GeomConvert_ApproxCurve(geom, tol, shape, segs, q),
                           "approximation")
    if not approx.HasResult():
        raise OCCTError(f"GeomConvert_ApproxCurve found no degree-{q} result within {fmt(tol)}")
    return _from_geom(approx.Curve(), _dim(curve, twin)), float(approx.MaxError())
