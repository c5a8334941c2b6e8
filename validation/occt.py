"""The validation suite's view of OpenCASCADE: everything goes through :mod:`splinecad.occ`.

Every check that compares with OCCT calls this module, and this module calls
only the public functions of :mod:`splinecad.occ` and :mod:`splinecad.step`
(``to_occ``, ``from_occ``, ``occ_derivatives``, ``occ_continuity``,
``occ_is_cn``, ``occ_interpolate``, ``write_step``, ``read_step``), plus
``InsertKnot`` / ``IncreaseDegree`` called on the ``Geom_BSplineCurve`` that
``to_occ`` returned, because the checks need OCCT's curve *before and after*
the operation to tell an OCCT error from a splinecad one.  No OCP import here.

Inputs OCCT cannot hold are reported by :func:`limitation` before any OCCT
call.
"""

from __future__ import annotations

import importlib
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from splinecad import BSplineCurve
from splinecad import knots as _knots
from splinecad._scale import vector_norm

FloatArray = NDArray[np.float64]

#: OCCT's largest degree (``Geom_BSplineCurve::MaxDegree()``).
OCCT_MAX_DEGREE = 25


def _occ() -> Any:
    return importlib.import_module("splinecad.occ")


def missing_from_occ() -> list[str]:
    """Functions of the contract that :mod:`splinecad.occ` / ``step`` lack in this process."""
    want = ["to_occ", "from_occ", "occ_derivatives", "occ_continuity", "occ_is_cn",
            "occ_interpolate"]
    try:
        mod = _occ()
    except ImportError:
        return want
    gone = [n for n in want if not hasattr(mod, n)]
    if step_functions() is None:
        gone.append("step.write_step/read_step")
    return gone


def available() -> bool:
    """True when OCP and :mod:`splinecad.occ` can be imported."""
    try:
        importlib.import_module("OCP.Geom")
        _occ()
    except ImportError:
        return False
    return True


def limitation(curve: BSplineCurve) -> str | None:
    """Why OCCT cannot hold ``curve`` (None when it can)."""
    p = curve.degree
    if p > OCCT_MAX_DEGREE:
        return f"degree {p} > OCCT's maximum {OCCT_MAX_DEGREE}"
    if curve.dim not in (2, 3):
        return f"dimension {curve.dim} is not 2 or 3"
    flat = curve.periodic_knots if curve.is_periodic else curve.knots
    assert flat is not None
    _, mults = _knots.multiplicities(flat)
    inner = mults[1:-1]
    if inner.size and int(inner.max()) > p:
        return f"interior knot multiplicity {int(inner.max())} = degree + 1 > OCCT's limit {p}"
    return None


def to_occ(curve: BSplineCurve) -> Any:
    """A new ``Geom_BSplineCurve`` for ``curve`` (2D curves lie in z = 0)."""
    reason = limitation(curve)
    if reason is not None:
        raise ValueError(f"OCCT cannot hold this curve: {reason}")
    return _occ().to_occ(curve)


def back(handle: Any, dim: int) -> BSplineCurve:
    """The splinecad curve of an OCCT curve, in ``dim`` dimensions."""
    return _occ().from_occ(handle, dim=dim)  # type: ignore[no-any-return]


def derivatives(handle: Any, u: FloatArray, *, side: str = "right") -> FloatArray:
    """OCCT's D0..D3 at ``u``: shape ``(len(u), 4, 3)`` (left limits through ``LocalDN``)."""
    return np.asarray(_occ().occ_derivatives(handle, np.asarray(u, dtype=np.float64), 3,
                                             side=side), dtype=np.float64)


def continuity(handle: Any) -> float:
    """OCCT's ``Continuity()`` as a number: 0, 1, 2, 3 (meaning "C3 or more") or inf (CN)."""
    name = str(_occ().occ_continuity(handle))
    return math.inf if name == "CN" else float(name.lstrip("CG"))


def is_cn(handle: Any, n: int) -> bool:
    """OCCT's ``IsCN(n)``."""
    return bool(_occ().occ_is_cn(handle, int(n)))


def insert_knot(curve: BSplineCurve, u: float, times: int) -> Any:
    """A new OCCT curve: ``curve`` after OCCT's ``InsertKnot(u, times)``.

    Raises :class:`~splinecad.errors.OCCTLimitError` for a closed curve's seam,
    which OCCT cannot raise (the rule of :func:`splinecad.occ.occ_insert_knot`).
    """
    from splinecad.errors import OCCTLimitError

    if curve.is_periodic and u == curve.domain[0]:
        raise OCCTLimitError("OpenCASCADE cannot raise the multiplicity of a periodic"
                             " curve's seam knot with InsertKnot")
    h = to_occ(curve)
    h.InsertKnot(float(u), int(times), 0.0, True)
    return h


def removal_tolerance(curve: BSplineCurve, tol: float) -> float:
    """OCCT's absolute ``RemoveKnot`` tolerance equivalent to splinecad's relative ``tol``.

    splinecad's deviation is the distance of the centred homogeneous points in
    units of the size, times The NURBS Book's weight factor ``(1 + max |P - c|
    / L) / w_min`` for a rational curve; OCCT compares each coordinate of its
    homogeneous poles with an absolute tolerance.  Both are the same test up
    to a factor sqrt(dim + 1) (and, for a rational curve far from the origin,
    OCCT's un-centred coordinates).
    """
    size = curve.size if curve.size > 0 else 1.0
    if curve.weights is None:
        return float(tol * size)
    whole = curve.periodic_control_points
    center = 0.5 * (whole.min(axis=0) + whole.max(axis=0))
    spread = float(vector_norm((whole - center) / size, axis=1).max())
    w = curve.periodic_weights
    assert w is not None
    return float(tol * size * float(w.min()) / (1.0 + spread))


def remove_knot(curve: BSplineCurve, u: float, times: int, tol: float) -> BSplineCurve | None:
    """OCCT's ``RemoveKnot`` taking ``times`` copies of ``u`` out (None when it refuses);
    ``tol`` relative to the size as in :meth:`BSplineCurve.remove_knot`."""
    return _occ().occ_remove_knot(  # type: ignore[no-any-return]
        curve, float(u), int(times), tolerance=removal_tolerance(curve, tol))


def increase_degree(curve: BSplineCurve, degree: int) -> Any:
    """A new OCCT curve: ``curve`` after OCCT's ``IncreaseDegree(degree)``."""
    if degree > OCCT_MAX_DEGREE:
        raise ValueError(f"degree {degree} > OCCT's maximum {OCCT_MAX_DEGREE}")
    h = to_occ(curve)
    h.IncreaseDegree(int(degree))
    return h


def interpolate(points: FloatArray, parameters: FloatArray, *,
                tangents: tuple[FloatArray, FloatArray] | None = None,
                periodic: bool = False) -> BSplineCurve:
    """OCCT's ``GeomAPI_Interpolate`` through ``points`` at ``parameters``.

    End ``tangents`` are used as given (``scale=False``); a periodic curve
    takes one parameter more than points (where it closes).
    """
    tans = None if tangents is None else np.vstack(tangents)
    return _occ().occ_interpolate(points, parameters,  # type: ignore[no-any-return]
                                  periodic=periodic, tangents=tans, scale=False,
                                  tolerance=1e-12)


# -- STEP -------------------------------------------------------------------------------
def step_functions() -> tuple[Any, Any] | None:
    """``(write_step, read_step)`` of :mod:`splinecad.step`, or None when not available."""
    try:
        mod = importlib.import_module("splinecad.step")
    except ImportError:
        return None
    if not hasattr(mod, "write_step") or not hasattr(mod, "read_step"):
        return None
    return mod.write_step, mod.read_step


def curve_of(item: Any) -> BSplineCurve:
    """The :class:`BSplineCurve` in an item returned by ``read_step``."""
    if isinstance(item, BSplineCurve):
        return item
    c = getattr(item, "curve", None)
    if isinstance(c, BSplineCurve):
        return c
    raise TypeError(f"read_step returned an item without a BSplineCurve: {type(item).__name__}")


def read_step_curves(path: str) -> list[BSplineCurve]:
    """Every B-spline edge curve of a STEP file, as stored (not re-periodized).

    Raises
    ------
    splinecad.errors.StepFileError
        For a missing, empty or malformed file (from :func:`splinecad.step.read_step`).
    RuntimeError
        When :mod:`splinecad.step` is not available.
    """
    fns = step_functions()
    if fns is None:
        raise RuntimeError("not available yet: splinecad.step.read_step")
    try:
        items = fns[1](path, periodic=False)
    except TypeError:
        items = fns[1](path)
    return [curve_of(it) for it in items]


# -- the curve toolkit's OCCT references ---------------------------------------------------
def toolkit_ops() -> Any:
    """:mod:`splinecad.occ_ops_geometry` (GCPnts, GeomLProp, projection, conics), or None."""
    if not available():
        return None
    try:
        return importlib.import_module("splinecad.occ_ops_geometry")
    except ImportError:
        return None


def fit_ops() -> Any:
    """:mod:`splinecad.occ_ops_fit` (GeomAPI_PointsToBSpline), or None."""
    if not available():
        return None
    try:
        return importlib.import_module("splinecad.occ_ops_fit")
    except ImportError:
        return None
