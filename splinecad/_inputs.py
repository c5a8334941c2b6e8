"""Shared coercion and validation of user input.

Every public entry point validates through these helpers once; the result is a
fresh float64 array (never a view of the caller's data) so that callers' arrays
are never modified and read-only arrays are accepted.
"""

from __future__ import annotations

import numbers
import operator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import DegreeError, InputTypeError, NonFiniteError

FloatArray = NDArray[np.float64]


def fmt(x: Any) -> str:
    """Public-internal: a number as it appears in error messages."""
    try:
        xf = float(x)
    except (TypeError, ValueError):
        return repr(x)
    if not np.isfinite(xf):
        return repr(xf)
    return repr(xf) if xf != round(xf) or abs(xf) >= 1e15 else str(int(round(xf)))


def as_float_array(value: ArrayLike, name: str, *, ndim: int | None = None,
                   finite: bool = True, copy: bool = True) -> FloatArray:
    """Convert ``value`` to a float64 array, checking type, shape and finiteness.

    Raises
    ------
    InputTypeError
        For non-numeric, complex, ragged or object input.
    DimensionError
        Never here; shape checks beyond ``ndim`` are the caller's.
    NonFiniteError
        When ``finite`` and the array holds NaN or infinity.
    """
    if isinstance(value, (str, bytes)):
        raise InputTypeError(f"{name} must be numeric, got a {type(value).__name__}")
    try:
        raw = np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise InputTypeError(f"{name} must be a rectangular numeric array: {exc}") from None
    if raw.dtype == object:
        raise InputTypeError(
            f"{name} must be a rectangular numeric array; got ragged or non-numeric data"
        )
    if raw.dtype.kind == "c":
        raise InputTypeError(f"{name} must be real, got complex values")
    if raw.dtype.kind not in "biuf":
        raise InputTypeError(f"{name} must be numeric, got dtype {raw.dtype}")
    arr = np.array(raw, dtype=np.float64, copy=True) if copy else raw.astype(np.float64, copy=False)
    if ndim is not None and arr.ndim != ndim:
        from .errors import DimensionError

        raise DimensionError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    if finite:
        check_finite(arr, name)
    return arr


def check_finite(arr: FloatArray, name: str) -> None:
    """Raise :class:`NonFiniteError` naming the first non-finite entry of ``arr``."""
    if arr.size and not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        index = ", ".join(str(int(i)) for i in bad)
        raise NonFiniteError(
            f"{name} must be finite; {name}[{index}] = {float(arr[tuple(bad)])!r}"
        )


def as_degree(value: Any, name: str = "degree") -> int:
    """Validate a degree: an integer >= 1 (bools and floats with fractions refused)."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        if isinstance(value, (float, np.floating)) and float(value).is_integer():
            value = int(value)
        else:
            raise DegreeError(f"{name} must be an integer >= 1, got {value!r}")
    deg = operator.index(value)
    if deg < 1:
        raise DegreeError(f"{name} must be >= 1, got {deg}")
    return deg


def as_count(value: Any, name: str, minimum: int = 0) -> int:
    """Validate a non-negative integer count such as a derivative order."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        raise InputTypeError(f"{name} must be an integer, got {value!r}")
    count = operator.index(value)
    if count < minimum:
        from .errors import SplineError

        raise SplineError(f"{name} must be >= {minimum}, got {count}")
    return count


def readonly(arr: FloatArray) -> FloatArray:
    """Mark ``arr`` read-only and return it."""
    arr.flags.writeable = False
    return arr


def check_increasing(values: FloatArray, name: str, error: type[Exception], *,
                     strict: bool) -> None:
    """Raise ``error`` naming the first pair of ``values`` out of order.

    ``strict`` asks for strictly increasing values, otherwise non-decreasing.
    """
    d = np.diff(values)
    bad = d <= 0 if strict else d < 0
    if bad.any():
        i = int(np.argmax(bad))
        rule, op = ("strictly increasing", "<=") if strict else ("non-decreasing", "<")
        raise error(
            f"{name} must be {rule}: {name}[{i + 1}] = {fmt(values[i + 1])}"
            f" {op} {name}[{i}] = {fmt(values[i])}"
        )


def as_real(value: Any, name: str, *, finite: bool = True) -> float:
    """A real scalar: a Python or NumPy int/float, or a 0-d real array.

    Strings, None, bools, complex numbers and arrays of more than one value
    raise :class:`InputTypeError` naming ``name``; NaN and infinity raise
    :class:`NonFiniteError` when ``finite``.
    """
    if isinstance(value, (bool, np.bool_)) or value is None or isinstance(value, (str, bytes)):
        raise InputTypeError(f"{name} must be a real number, got {value!r}")
    if isinstance(value, (numbers.Integral, np.integer, float, np.floating)):
        x = float(value)
    else:
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError):
            arr = np.asarray(None, dtype=object)
        if arr.ndim != 0 or arr.dtype.kind not in "iuf":
            what = f"an array of shape {arr.shape}" if arr.ndim else type(value).__name__
            raise InputTypeError(f"{name} must be a real number, got {what}: {value!r}"[:200])
        x = float(arr)
    if finite and not np.isfinite(x):
        raise NonFiniteError(f"{name} must be finite, got {x!r}")
    return x
