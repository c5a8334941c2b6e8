"""OpenCASCADE's approximation of points, the reference side of ``approximate_curve``.

``GeomAPI_PointsToBSpline`` (least squares with knot increase in
``AppDef_BSplineCompute``) at a fixed degree, guarded as in
:mod:`splinecad.occ`: finite 2-D/3-D points, no two consecutive points closer
than OCCT's confusion distance, a degree OCCT's approximation accepts, and
OCCT's failures raised as :class:`~splinecad.errors.OCCTError`.

Examples
--------
>>> import numpy as np
>>> from splinecad.occ_ops_fit import occ_approximate_points
>>> t = np.linspace(0, np.pi, 50)
>>> c = occ_approximate_points(np.c_[np.cos(t), np.sin(t)], tol=1e-4)
>>> c.degree, c.dim, bool(np.allclose(c(c.domain[0]), [1, 0]))
(3, 2, True)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_degree, as_float_array, fmt
from ._scale import norm
from .bspline import BSplineCurve
from .errors import DegreeError, DimensionError, InterpolationError, ParameterError, ToleranceError
from .occ import _construction, _from_geom, _points_3d

__all__ = ["occ_approximate_points", "occ_interpolate_tangents", "OCC_APPROX_MAX_DEGREE"]

FloatArray = NDArray[np.float64]

#: The highest degree OCCT's AppDef approximation accepts (AppParCurves' limit).
OCC_APPROX_MAX_DEGREE = 14


def occ_approximate_points(points: ArrayLike, *, tol: float, degree: int = 3,
                    parameters: str | ArrayLike = "chord",
                    continuity: int | None = None) -> BSplineCurve:
    """OCCT's ``GeomAPI_PointsToBSpline`` at ``degree`` (min = max) and ``Tol3D = tol``.

    The continuity asked is ``continuity`` (0 to 3, at most ``degree - 1``;
    by default C2, C``degree - 1`` below degree 3, as OCCT's default: at
    degree 5 and above OCCT's interior knots are then multiple, a larger space
    per knot than a C``degree - 1`` spline's).  ``parameters`` is OCCT's parametrization type
    (``"chord"``, ``"centripetal"``, ``"uniform"``) or an array of the points'
    parameters.

    Raises
    ------
    DimensionError, DegreeError, ToleranceError, InterpolationError, ParameterError
        On bad data, before OCCT sees it.
    OCCTError
        When OCCT's approximation fails.

    Examples
    --------
    >>> occ_approximate_points([[0, 0], [1, 1], [2, 0], [3, 1], [4, 0]], tol=1e-6).n_control
    5
    """
    from OCP.Approx import Approx_Centripetal, Approx_ChordLength, Approx_IsoParametric
    from OCP.GeomAbs import GeomAbs_C0, GeomAbs_C1, GeomAbs_C2, GeomAbs_C3
    from OCP.GeomAPI import GeomAPI_PointsToBSpline
    from OCP.gp import gp_Pnt
    from OCP.TColgp import TColgp_Array1OfPnt
    from OCP.TColStd import TColStd_Array1OfReal

    pts3, dim = _points_3d(points)
    n = pts3.shape[0]
    p = as_degree(degree)
    if p > OCC_APPROX_MAX_DEGREE:
        raise DegreeError(f"OCCT's approximation takes degrees up to {OCC_APPROX_MAX_DEGREE},"
                          f" got {p}")
    t = float(as_float_array(tol, "tol", ndim=0))
    if not t > 0:
        raise ToleranceError(f"tol must be > 0, got {fmt(t)}")
    chords = norm(np.diff(pts3, axis=0), axis=1)
    confusion = 1e-7 * max(1.0, float(np.abs(pts3).max()))
    if (chords <= confusion).any():
        i = int(np.argmax(chords <= confusion))
        raise InterpolationError(f"points[{i}] and points[{i + 1}] are {fmt(chords[i])} apart"
                                 f" (OCCT confuses points closer than {fmt(confusion)})")
    arr = TColgp_Array1OfPnt(1, n)
    for i, (x, y, z) in enumerate(pts3.tolist()):
        arr.SetValue(i + 1, gp_Pnt(x, y, z))
    if continuity is None:
        k = min(2, p - 1)
    else:
        if isinstance(continuity, bool) or not isinstance(continuity, (int, np.integer)):
            raise ParameterError(f"continuity must be an integer, got {continuity!r}")
        k = int(continuity)
        if not 0 <= k <= min(3, p - 1):
            raise ParameterError(f"continuity must be 0 to min(3, degree - 1) ="
                                 f" {min(3, p - 1)} (OCCT's GeomAbs_C0..C3), got {k}")
    cont = (GeomAbs_C0, GeomAbs_C1, GeomAbs_C2, GeomAbs_C3)[k]
    if isinstance(parameters, str):
        kinds = {"chord": Approx_ChordLength, "centripetal": Approx_Centripetal,
                 "uniform": Approx_IsoParametric}
        if parameters not in kinds:
            raise ParameterError(f"parameters must be 'chord', 'centripetal', 'uniform' or an"
                                 f" array, got {parameters!r}")
        kind = kinds[parameters]
        maker = _construction(lambda: GeomAPI_PointsToBSpline(arr, kind, p, p, cont, t),
                              "approximation")
    else:
        prm = as_float_array(parameters, "parameters", ndim=1)
        if prm.size != n or not (np.diff(prm) > 0).all():
            raise ParameterError(f"parameters must be {n} strictly increasing values, got"
                                 f" {prm.size} values")
        harr = TColStd_Array1OfReal(1, n)
        for i, x in enumerate(prm.tolist()):
            harr.SetValue(i + 1, x)
        maker = _construction(lambda: GeomAPI_PointsToBSpline(arr, harr, p, p, cont, t),
                              "approximation")
    if not maker.IsDone():
        from .errors import OCCTError

        raise OCCTError("GeomAPI_PointsToBSpline failed on these points")
    return _from_geom(maker.Curve(), dim)


def occ_interpolate_tangents(points: ArrayLike, parameters: ArrayLike, tangents: ArrayLike, *,
                             periodic: bool = False, tolerance: float = 1e-12) -> BSplineCurve:
    """OCCT's ``GeomAPI_Interpolate`` with tangents at a subset of the points.

    ``tangents`` has one row per point, NaN rows where there is none (OCCT's
    ``Load(vectors, flags, Scale=False)``: each given vector is the
    derivative with respect to the given parameters).  OCCT places its knots
    at the parameters, doubled at every interior point with a tangent.

    Raises
    ------
    DimensionError, ParameterError, InterpolationError
        On bad data, before OCCT sees it; OCCTError when OCCT fails.

    Examples
    --------
    >>> nan = float("nan")
    >>> c = occ_interpolate_tangents([[0, 0], [1, 1], [2, 0], [3, 1]], [0, 1, 2, 3],
    ...                              [[1, 0], [nan, nan], [0, -1], [nan, nan]])
    >>> c.n_control, [float(x) for x in c.knots[3:-3]]
    (7, [0.0, 1.0, 2.0, 2.0, 3.0])
    """
    from OCP.GeomAPI import GeomAPI_Interpolate
    from OCP.gp import gp_Pnt, gp_Vec
    from OCP.TColgp import TColgp_Array1OfVec, TColgp_HArray1OfPnt
    from OCP.TColStd import TColStd_HArray1OfBoolean, TColStd_HArray1OfReal

    pts3, dim = _points_3d(points)
    n = pts3.shape[0]
    prm = as_float_array(parameters, "parameters", ndim=1)
    want = n + 1 if periodic else n
    if prm.size != want or not (np.diff(prm) > 4 * np.spacing(np.abs(prm[:-1]))).all():
        raise ParameterError(f"parameters must be {want} strictly increasing values, got"
                             f" {prm.size}")
    tan = as_float_array(tangents, "tangents", ndim=2, finite=False)
    if tan.shape != (n, dim):
        raise DimensionError(f"tangents must have shape ({n}, {dim}), got {tan.shape}")
    given: NDArray[np.bool_] = np.asarray(~np.isnan(tan).all(axis=1))
    if not np.isfinite(tan[given]).all() or (norm(tan[given], axis=1) <= tolerance).any():
        raise InterpolationError("tangents rows must be finite and longer than the tolerance"
                                 " (or all NaN)")
    tan3 = np.hstack([tan, np.zeros((n, 1))]) if dim == 2 else tan
    if (norm(np.diff(pts3, axis=0), axis=1) <= tolerance).any():
        raise InterpolationError(f"consecutive points closer than tolerance = {fmt(tolerance)}")
    harr = TColgp_HArray1OfPnt(1, n)
    for i, (x, y, z) in enumerate(pts3.tolist()):
        harr.SetValue(i + 1, gp_Pnt(x, y, z))
    hprm = TColStd_HArray1OfReal(1, prm.size)
    for i, x in enumerate(prm.tolist()):
        hprm.SetValue(i + 1, x)
    interp = _construction(lambda: GeomAPI_Interpolate(harr, hprm, bool(periodic),
                                                       float(tolerance)), "interpolation")
    vecs = TColgp_Array1OfVec(1, n)
    flags = TColStd_HArray1OfBoolean(1, n)
    for i, flag in enumerate(given.tolist()):
        row = tan3[i] if flag else np.zeros(3)
        vecs.SetValue(i + 1, gp_Vec(*row.tolist()))
        flags.SetValue(i + 1, bool(flag))
    interp.Load(vecs, flags, False)
    _construction(interp.Perform, "interpolation")
    if not interp.IsDone():
        raise InterpolationError("GeomAPI_Interpolate failed on these points and tangents")
    return _from_geom(interp.Curve(), dim)
