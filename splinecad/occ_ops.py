"""OpenCASCADE's own operations, the reference side of splinecad's cross-checks.

:mod:`splinecad.occ` converts curves to and from OCCT; this module runs OCCT's
implementation of an operation on a curve (evaluation ``DN``, ``Continuity``,
``IsCN``, ``InsertKnot``, ``IncreaseDegree``, ``GeomAPI_Interpolate``, ...) and
returns the result as a splinecad object, so that the validation suite can
compare it with splinecad's own.  Every call is guarded first, as in
:mod:`splinecad.occ`: inputs that would crash or hang OCCT raise a
:class:`~splinecad.errors.SplineError`, and an OCCT result that is not a valid
curve raises :class:`~splinecad.errors.OCCTError`.

Examples
--------
>>> from splinecad import BSplineCurve, knots
>>> from splinecad.occ_ops import occ_continuity, occ_insert_knot
>>> c = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0], [5, 1, 0]],
...                  knots.clamped_uniform(5, 3), 3)
>>> occ_continuity(c)
'C2'
>>> occ_insert_knot(c, 0.25).n_control
6
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_count, as_float_array, fmt
from ._scale import magnitude, norm
from .bspline import BSplineCurve
from .errors import (
    DomainError,
    InputTypeError,
    InterpolationError,
    OCCTError,
    OCCTLimitError,
    ParameterError,
    SplineError,
    TangentError,
)
from .occ import MAX_DEGREE, _construction, _from_geom, _points_3d, to_occ

__all__ = [
    "occ_derivatives",
    "occ_continuity",
    "occ_is_cn",
    "occ_insert_knot",
    "occ_remove_knot",
    "occ_increase_degree",
    "occ_interpolate",
]

FloatArray = NDArray[np.float64]

_EPS = float(np.finfo(np.float64).eps)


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


def occ_remove_knot(curve: Any, u: float, times: int = 1, *,
                    tolerance: float) -> BSplineCurve | None:
    """Remove a knot with OCCT's ``RemoveKnot(index, M, tolerance)``; None when OCCT refuses.

    The multiplicity of the knot ``u`` goes down by ``times`` (to ``M``).
    OCCT's ``tolerance`` is absolute and compared with each coordinate of its
    homogeneous poles ``(w x, w y, w z, w)`` at every pole the reverse de Boor
    scheme solves twice (``BSplCLib::AntiBoorScheme``); splinecad's
    :meth:`~splinecad.BSplineCurve.remove_knot` compares the Euclidean distance
    at the meeting pole (The NURBS Book A5.8), so the two agree except where the
    deviation lies within a small factor of the tolerance.

    Raises
    ------
    DomainError
        When ``u`` is not an interior knot (or a closed curve's seam).
    OCCTLimitError
        When ``times`` exceeds the multiplicity.
    OCCTError
        When OCCT reports success but its result is not a curve within
        ``tolerance`` of the input.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2).insert_knot(0.5)
    >>> occ_remove_knot(c, 0.5, tolerance=1e-9).knots.tolist()
    [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]
    >>> occ_remove_knot(c.insert_knot(0.25).transformed([[1, 0], [0, 2]]), 0.25,
    ...                 tolerance=1e-9) is not None
    True
    """
    import math

    geom, twin = _as_geom(curve)
    x = float(as_float_array(u, "u", ndim=0))
    m = as_count(times, "times", minimum=0)
    tol = float(as_float_array(tolerance, "tolerance", ndim=0))
    if not (math.isfinite(tol) and tol >= 0):
        raise SplineError(f"tolerance must be a finite number >= 0, got {fmt(tol)}")
    knots = np.array([geom.Knot(i) for i in range(1, geom.NbKnots() + 1)])
    mults = np.array([geom.Multiplicity(i) for i in range(1, geom.NbKnots() + 1)])
    hit = np.flatnonzero(knots == x)
    periodic = bool(geom.IsPeriodic())
    if periodic and hit.size and hit[0] == knots.size - 1:
        hit = np.array([0])
    end = bool(hit.size) and hit[0] in (0, knots.size - 1)
    if not hit.size or (end and not periodic):
        a, b = twin.domain
        raise DomainError(
            f"u = {fmt(x)} is not an interior knot of the curve (domain [{fmt(a)}, {fmt(b)}])"
        )
    have = int(mults[hit[0]])
    if m > have:
        raise OCCTLimitError(f"u = {fmt(x)} has multiplicity {have}; cannot remove it {m} times")
    if m == 0:
        return twin if isinstance(curve, BSplineCurve) else _from_geom(geom, None)
    work = geom.Copy() if not isinstance(curve, BSplineCurve) else geom
    index = int(hit[0]) + 1
    ok = _construction(lambda: work.RemoveKnot(index, have - m, tol), "knot removal")
    if not ok:
        return None
    after = _from_geom(work, twin.dim if isinstance(curve, BSplineCurve) else None)
    a, b = twin.domain
    t = np.linspace(a, b, 33)
    with np.errstate(all="ignore"):
        dev = float(np.abs(twin(t) - after(t)[..., : twin.dim]).max())
    if not dev <= 1e3 * tol + 1e-9 * max(twin.size, 1e-300):
        raise OCCTError(
            f"OpenCASCADE's RemoveKnot moved the curve by {fmt(dev)} (tolerance {fmt(tol)})"
        )
    return after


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
    with np.errstate(over="ignore", invalid="ignore"):
        diff = np.abs(pa - pb)
        if np.isfinite(pa).all() and np.isfinite(pb).all() and not np.isfinite(diff).all():
            diff = 2.0 * np.abs(pa * 0.5 - pb * 0.5)  # opposite huge values: no overflow
    dev = float(diff.max())
    # 1e-9 of the curve's size (overflow-free, see BSplineCurve.size), plus the rounding
    # of coordinates far from the origin (a curve of size 0 still rounds)
    size = before.size
    tol = 1e-9 * size + 64 * _EPS * magnitude(before.control_points)
    if not dev <= tol:
        raise OCCTError(
            f"OpenCASCADE's {what} changed the curve by {fmt(dev)} (curve size"
            f" {fmt(size)}, tolerance {fmt(tol)}); OCCT 7.9.3 does this e.g. on periodic"
            " curves whose seam and an interior knot are both repeated"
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

    pts3, dim = _points_3d(points)
    n = pts3.shape[0]
    tol = float(as_float_array(tolerance, "tolerance", ndim=0))
    if not tol > 0:
        raise InterpolationError(f"tolerance must be > 0, got {fmt(tol)}")
    chords = norm(np.diff(pts3, axis=0), axis=1)
    if (chords <= tol).any():
        i = int(np.argmax(chords <= tol))
        raise InterpolationError(
            f"points[{i}] and points[{i + 1}] are {fmt(chords[i])} apart, not more than"
            f" tolerance = {fmt(tol)}"
        )
    if periodic and norm(pts3[-1] - pts3[0]) <= tol:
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
        norms = norm(tan, axis=1)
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
