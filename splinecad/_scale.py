"""Overflow- and underflow-free magnitudes: norms, box diagonals, power-of-two scales.

Squares of coordinates above about 1e154 overflow and below about 1e-154
underflow, so ``sqrt(sum(x**2))`` (and ``np.linalg.norm``) is inf or 0 for
perfectly good data far from 1.  Everything here scales by an exact power of
two first (``np.ldexp``), which changes no significant bit of a normal
number, computes, and scales back.

Examples
--------
>>> from splinecad._scale import norm, box_diagonal
>>> float(norm([3 * 2.0**600, 4 * 2.0**600])) == 5 * 2.0**600
True
>>> float(norm([3 * 2.0**-600, 4 * 2.0**-600])) == 5 * 2.0**-600
True
>>> box_diagonal([[0.0, 0.0], [2e200, 1e200]])
2.2360679774997897e+200
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["norm", "vector_norm", "box_diagonal", "rescaled", "magnitude", "exponent", "MAX_FLOAT"]

FloatArray = NDArray[np.float64]

#: The largest finite float64; magnitudes saturate here instead of becoming inf.
MAX_FLOAT = float(np.finfo(np.float64).max)


def exponent(x: ArrayLike) -> int:
    """The integer e with ``2**(e-1) <= max|x| < 2**e`` (0 for all-zero or empty input).

    ``np.ldexp(x, -exponent(x))`` then lies in ``[-1, 1]``, exactly scaled.

    Examples
    --------
    >>> exponent([3.0, -5.0]), exponent([0.0]), exponent([1e-320]) < -1000
    (3, 0, True)
    """
    a = np.abs(np.asarray(x, dtype=np.float64))
    if a.size == 0:
        return 0
    m = float(a.max())
    if not np.isfinite(m) or m == 0.0:
        return 0
    return int(np.frexp(m)[1])


def norm(x: ArrayLike, axis: int = -1) -> Any:
    """The Euclidean norm along ``axis``; the squares neither over- nor underflow.

    The result is inf only when the true norm exceeds the float range (or
    the data hold inf), NaN when they hold NaN.
    """
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 0:
        return np.abs(arr)
    if arr.shape[axis] == 0:
        return np.sum(arr, axis=axis)
    # hypot scales internally (no overflow or underflow in the squares) and rounds each
    # step correctly, which a scaled sum of squares does not
    return np.hypot.reduce(arr, axis=axis)


def vector_norm(x: ArrayLike, axis: int | None = None, keepdims: bool = False) -> Any:
    """``np.linalg.norm(x, axis, keepdims=keepdims)`` for vectors, without over- or underflow.

    With ``axis=None`` the norm of all entries (as NumPy's for 1-D input and
    Frobenius for 2-D); otherwise the Euclidean norm along ``axis``.

    Examples
    --------
    >>> big, small = 2.0 ** 600, 2.0 ** -600
    >>> float(vector_norm([3 * big, 4 * big])) == 5 * big, float(vector_norm([[3e-200], [4e-200]]))
    (True, 5e-200)
    >>> n = vector_norm([[3 * big, 4 * big], [0.0, 1.0]], axis=1, keepdims=True)
    >>> n.shape, (n / [[big], [1.0]]).tolist()
    ((2, 1), [[5.0], [1.0]])
    """
    arr = np.asarray(x, dtype=np.float64)
    if axis is None:
        out = norm(arr.reshape(-1))
        return np.reshape(out, (1,) * arr.ndim) if keepdims else out
    out = norm(arr, axis=axis)
    return np.expand_dims(out, axis) if keepdims else out


def box_diagonal(points: ArrayLike) -> float:
    """Diagonal of the bounding box of ``points`` (n, dim), saturating at :data:`MAX_FLOAT`.

    Neither the extents (``max - min`` of opposite-signed huge coordinates)
    nor their squares overflow; a diagonal beyond the float range is
    reported as the largest float so that tolerances derived from it stay finite.
    """
    c = np.asarray(points, dtype=np.float64)
    if c.size == 0:
        return 0.0
    hi = c.max(axis=0)
    lo = c.min(axis=0)
    with np.errstate(over="ignore", invalid="ignore"):
        ext = hi - lo
        if np.isfinite(ext).all():
            d = float(norm(ext))
        else:  # halves are exact for normal numbers and their difference cannot overflow
            d = 2.0 * float(norm(hi * 0.5 - lo * 0.5))
    if np.isnan(d):
        return d
    return min(d, MAX_FLOAT)


#: Curves whose control points reach beyond 2**RESCALE_EXPONENT (about 1e77) or stay
#: below 2**-RESCALE_EXPONENT are measured (length, closest point) on a rescaled copy.
RESCALE_EXPONENT = 256


def rescaled(curve: Any) -> tuple[Any, int]:
    """``(copy, e)``: the curve with its control points times ``2**-e``, exactly.

    ``e`` is 0 (and the copy the curve itself) for control points between
    ``2**-RESCALE_EXPONENT`` and ``2**RESCALE_EXPONENT``; otherwise the copy's
    largest coordinate is about 1, so squares of its coordinates, distances and
    speeds neither overflow nor underflow.  Lengths and distances of the copy
    times ``2**e`` are the curve's (the weights and knots are unchanged).

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> c = BSplineCurve([[0.0, 0.0], [3 * 2.0**700, 4 * 2.0**700]], [0, 0, 1, 1], 1)
    >>> small, e = rescaled(c)
    >>> e, float(np.ldexp(small.length(), e)) == c.length() == 5 * 2.0**700
    (703, True)
    """
    ctrl = curve.periodic_control_points if curve.is_periodic else curve.control_points
    e = exponent(ctrl)
    if -RESCALE_EXPONENT <= e <= RESCALE_EXPONENT:
        return curve, 0
    got = curve._cache.get("rescaled")
    if got is None:
        from .bspline import BSplineCurve

        small = np.ldexp(ctrl, -e)
        if curve.is_periodic:
            copy = BSplineCurve.closed(small, curve.degree, knots=curve.periodic_knots,
                                       weights=curve.periodic_weights)
        else:
            copy = BSplineCurve(small, curve.knots, curve.degree, weights=curve.weights)
        got = (copy, e)
        curve._cache["rescaled"] = got
    return got[0], int(got[1])


def magnitude(points: ArrayLike) -> float:
    """The largest absolute coordinate (0 for empty input): the scale of rounding in the data."""
    c = np.asarray(points, dtype=np.float64)
    return float(np.abs(c).max()) if c.size else 0.0
