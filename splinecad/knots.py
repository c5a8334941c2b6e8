"""Knot vectors: constructors, validation, multiplicities, spans, Greville points.

splinecad always stores the *flat* knot vector (each knot repeated by its
multiplicity), of length ``n + degree + 1`` for ``n`` control points.  The
curve's domain is ``(knots[degree], knots[n])``.  OpenCASCADE's distinct knots
with multiplicities appear only at the OCCT boundary (:mod:`splinecad.occ`);
:func:`multiplicities` converts.

Examples
--------
>>> from splinecad import knots
>>> knots.clamped_uniform(5, 2)
array([0.        , 0.        , 0.        , 0.33333333, 0.66666667,
       1.        , 1.        , 1.        ])
>>> knots.multiplicities([0, 0, 0, 0.5, 1, 1, 1])
(array([0. , 0.5, 1. ]), array([3, 1, 3]))
"""

from __future__ import annotations

import numbers
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_degree, as_float_array, check_increasing, fmt
from .errors import (
    DegreeError,
    DimensionError,
    DomainError,
    InputTypeError,
    KnotVectorError,
    SplineError,
)

__all__ = [
    "uniform",
    "clamped_uniform",
    "clamped_from_parameters",
    "multiplicities",
    "from_multiplicities",
    "find_span",
    "greville",
    "validate",
    "periodic_extension",
    "validate_periodic",
    "check_extension",
]

FloatArray = NDArray[np.float64]


def _check_count(n_control: int, degree: int) -> tuple[int, int]:
    degree = as_degree(degree)
    ok = isinstance(n_control, (numbers.Integral, np.integer)) and not isinstance(
        n_control, (bool, np.bool_))
    if isinstance(n_control, (float, np.floating)) and float(n_control).is_integer():
        n_control, ok = int(n_control), True
    if not ok:
        raise InputTypeError(f"n_control must be an integer, got {n_control!r}")
    if n_control < degree + 1:
        raise DimensionError(
            f"n_control must be an integer >= degree + 1 = {degree + 1}, got {n_control}"
        )
    return int(n_control), degree


def _check_domain(domain: tuple[float, float]) -> tuple[float, float]:
    d = as_float_array(domain, "domain", finite=False)
    if d.shape != (2,):
        raise DomainError(f"domain must be a (start, end) pair, got {domain!r}")
    a, b = float(d[0]), float(d[1])
    if not (np.isfinite(a) and np.isfinite(b)):
        raise DomainError(f"domain must be finite, got ({fmt(a)}, {fmt(b)})")
    if not a < b:
        raise DomainError(f"domain must satisfy start < end, got ({fmt(a)}, {fmt(b)})")
    return a, b


def _spread(a: float, b: float, count: int) -> FloatArray:
    """``count`` equally spaced values from a to b (ends exact), even when b - a overflows."""
    with np.errstate(over="ignore"):
        if np.isfinite(b - a):
            return np.linspace(a, b, count)
    frac = np.arange(count) / (count - 1)
    out = (a * 0.5 + (b * 0.5 - a * 0.5) * frac) * 2.0  # exact halving and doubling
    out[0], out[-1] = a, b
    return out


def _check_distinct(k: FloatArray, a: float, b: float, spans: int) -> None:
    """Refuse equally spaced knots that the floats near the domain cannot hold apart."""
    d = np.diff(k)
    if not (d >= MIN_GAP).all():
        raise DomainError(
            f"domain ({fmt(a)}, {fmt(b)}) is too narrow for {spans} knot spans: neighbouring"
            f" knots would round to the same float (or closer than {MIN_GAP!r}); widen the"
            " domain or use fewer control points"
        )


def uniform(n_control: int, degree: int, domain: tuple[float, float] = (0.0, 1.0)) -> FloatArray:
    """Unclamped uniform knots whose curve domain is exactly ``domain``.

    The ``n_control + degree + 1`` knots are equally spaced; ``knots[degree]``
    and ``knots[n_control]`` are the ends of ``domain``.

    Examples
    --------
    >>> uniform(4, 2, (0, 2))
    array([-2., -1.,  0.,  1.,  2.,  3.,  4.])
    """
    n, p = _check_count(n_control, degree)
    a, b = _check_domain(domain)
    steps = np.arange(n + p + 1) - p
    with np.errstate(over="ignore", invalid="ignore"):
        if np.isfinite(b - a):
            k = np.asarray(a + (b - a) / (n - p) * steps, dtype=np.float64)
        else:  # b - a overflows: the same in halves (exact), doubled
            k = np.asarray((a * 0.5 + (b * 0.5 - a * 0.5) / (n - p) * steps) * 2.0,
                           dtype=np.float64)
    k[p], k[n] = a, b
    if not np.isfinite(k).all():
        raise DomainError(
            f"domain ({fmt(a)}, {fmt(b)}): the {p} uniform knots beyond each end leave the"
            " float range; use clamped_uniform or a smaller domain"
        )
    _check_distinct(k, a, b, n - p)
    return k


def clamped_uniform(n_control: int, degree: int,
                    domain: tuple[float, float] = (0.0, 1.0)) -> FloatArray:
    """Clamped (open) uniform knots: ``degree + 1`` copies of each end.

    Examples
    --------
    >>> clamped_uniform(4, 3)
    array([0., 0., 0., 0., 1., 1., 1., 1.])
    """
    n, p = _check_count(n_control, degree)
    a, b = _check_domain(domain)
    inner = _spread(a, b, n - p + 1)
    _check_distinct(inner, a, b, n - p)
    return np.concatenate([np.full(p, a), inner, np.full(p, b)])


def clamped_from_parameters(parameters: ArrayLike, degree: int) -> FloatArray:
    """Clamped knots by averaging parameters (The NURBS Book, eq. 9.8).

    For interpolation of ``m + 1`` points at ``parameters`` u_0 < ... < u_m
    with a curve of degree p, the interior knots are
    ``u_j+1 + ... + u_j+p`` divided by p, for j = 1 .. m - p.

    Examples
    --------
    >>> clamped_from_parameters([0, 1, 2, 3, 4], 3)
    array([0., 0., 0., 0., 2., 4., 4., 4., 4.])
    """
    p = as_degree(degree)
    u = as_float_array(parameters, "parameters", ndim=1)
    if u.size < p + 1:
        raise DimensionError(
            f"parameters must have at least degree + 1 = {p + 1} entries, got {u.size}"
        )
    check_increasing(u, "parameters", KnotVectorError, strict=True)
    m = u.size - 1
    if m > p:
        # each window summed on its own (a running sum's differences lose the
        # parameters' bits and need not increase): float sums are monotone in
        # their terms, so the averages never decrease; halved first near the
        # float range, clipped to [u_0, u_m] against the last rounding
        win = np.lib.stride_tricks.sliding_window_view(u[1:m], p)
        big = float(np.abs(u).max()) > 2.0 ** 1000
        inner = (win / p).sum(axis=1) if big else win.sum(axis=1) / p
        inner = np.clip(inner, u[0], u[-1])
    else:
        inner = np.empty(0)
    out = np.concatenate([np.full(p + 1, u[0]), inner, np.full(p + 1, u[-1])])
    gaps = np.diff(out)
    bad = (gaps > 0) & (gaps < MIN_GAP)
    if bad.any():
        i = int(np.argmax(bad))
        raise KnotVectorError(
            f"parameters {u.tolist() if u.size <= 8 else '(' + str(u.size) + ' values)'} give"
            f" knots[{i}] = {float(out[i])!r} and knots[{i + 1}] = {float(out[i + 1])!r},"
            f" distinct but closer than the smallest normal float MIN_GAP = {MIN_GAP!r}, which"
            " no curve can have;"
            " the parameters must be further apart"
        )
    return out


def multiplicities(knots: ArrayLike) -> tuple[FloatArray, NDArray[np.intp]]:
    """Distinct knot values and their multiplicities (exact equality).

    Examples
    --------
    >>> multiplicities([0, 0, 1, 2, 2, 2])
    (array([0., 1., 2.]), array([2, 1, 3]))
    """
    k = as_float_array(knots, "knots", ndim=1)
    if k.size == 0:
        return k, np.zeros(0, dtype=np.intp)
    starts = np.concatenate([[True], k[1:] != k[:-1]])
    idx = np.flatnonzero(starts)
    mults = np.diff(np.concatenate([idx, [k.size]])).astype(np.intp)
    return k[idx], mults


def from_multiplicities(distinct: ArrayLike, mults: ArrayLike) -> FloatArray:
    """The flat knot vector: each distinct knot repeated by its multiplicity."""
    d = as_float_array(distinct, "distinct", ndim=1)
    check_increasing(d, "distinct", KnotVectorError, strict=True)
    m = as_float_array(mults, "mults")
    if m.shape != d.shape:
        raise KnotVectorError(
            f"mults must match distinct: {m.shape[0] if m.ndim else 0} mults for {d.size} knots"
        )
    if (m != np.round(m)).any():
        i = int(np.argmax(m != np.round(m)))
        raise KnotVectorError(f"mults must be whole numbers; mults[{i}] = {fmt(m[i])}")
    if (m < 1).any():
        raise KnotVectorError(f"mults must be >= 1, got {m.tolist()}")
    return np.repeat(d, m.astype(np.intp))


def validate(knots: FloatArray, degree: int, n_control: int, *, name: str = "knots") -> None:
    """Check a float64 knot vector for a curve of ``n_control`` points of ``degree``.

    Raises :class:`KnotVectorError` for a wrong length, decreasing knots, a
    multiplicity above ``degree + 1`` or an empty domain (the latter a
    :class:`DomainError`).
    """
    knots = as_float_array(knots, name, finite=False, copy=False)
    p = degree
    n = n_control
    expected = n + p + 1
    if knots.ndim != 1:
        raise KnotVectorError(f"{name} must be a flat 1-D vector, got shape {knots.shape}")
    if knots.size != expected:
        raise KnotVectorError(
            f"{name} must have len(control_points) + degree + 1 = {n} + {p} + 1 = {expected}"
            f" entries, got {knots.size}"
        )
    check_increasing(knots, name, KnotVectorError, strict=False)
    check_gaps(knots, name)
    distinct, mults = multiplicities(knots)
    if (mults > p + 1).any():
        j = int(np.argmax(mults > p + 1))
        raise KnotVectorError(
            f"{name}: knot {fmt(distinct[j])} has multiplicity {int(mults[j])}, more than"
            f" degree + 1 = {p + 1}"
        )
    if not knots[p] < knots[n]:
        raise DomainError(
            f"{name} give an empty domain: {name}[degree] = {name}[{p}] = {fmt(knots[p])}"
            f" and {name}[n] = {name}[{n}] = {fmt(knots[n])}"
        )


#: Distinct knots closer than this (the smallest normal float) are refused:
#: the span's 1/h overflows in every evaluation scheme.
MIN_GAP = float(np.finfo(np.float64).tiny)


def check_gaps(knots: FloatArray, name: str = "knots") -> None:
    """Raise :class:`KnotVectorError` when two distinct knots are closer than :data:`MIN_GAP`."""
    d = np.diff(knots)
    bad = (d > 0) & (d < MIN_GAP)
    if bad.any():
        i = int(np.argmax(bad))
        raise KnotVectorError(
            f"{name}[{i}] = {knots[i]!r} and {name}[{i + 1}] = {knots[i + 1]!r} are distinct but"
            f" closer than the smallest normal float {MIN_GAP!r}; make them equal (a repeated"
            " knot) or move them apart"
        )


def find_span(knots: ArrayLike, degree: int, u: ArrayLike, *,
              side: Literal["right", "left"] = "right",
              n_control: int | None = None) -> NDArray[np.intp]:
    """Knot span index of each parameter (vectorized; The NURBS Book A2.1).

    Returns ``i`` with ``knots[i] <= u < knots[i + 1]`` (``side="right"``) or
    ``knots[i] < u <= knots[i + 1]`` (``side="left"``), restricted to the
    non-empty spans of the domain: ``degree <= i <= n - 1``.  Parameters at
    or beyond the domain end use the last span; parameters before the start use
    the first, so extrapolation takes the end polynomial pieces.

    Examples
    --------
    >>> find_span([0, 0, 0, 1, 2, 2, 2], 2, [0.0, 0.5, 1.0, 2.0])
    array([2, 2, 3, 3])
    >>> find_span([0, 0, 0, 1, 2, 2, 2], 2, [1.0], side="left")
    array([2])
    """
    k = as_float_array(knots, "knots", ndim=1)
    p = as_degree(degree)
    check_increasing(k, "knots", KnotVectorError, strict=False)
    n = k.size - p - 1 if n_control is None else int(n_control)
    if not p + 1 <= n <= k.size - p - 1:
        raise KnotVectorError(
            f"knots too short for degree {p}" + ("" if n_control is None else
                                                f" and n_control = {n}") + f": {k.size} entries"
        )
    if side not in ("right", "left"):
        raise SplineError(f"side must be 'right' or 'left', got {side!r}")
    t = as_float_array(u, "u", copy=False)
    # Search the interior breakpoints knots[p+1 .. n-1].  Clipping to the
    # domain makes the ends (and extrapolation) use the end pieces; at the
    # domain end the left rule and at the start the right rule always land on a
    # non-empty span, even when the end knots are repeated.
    a, b = k[p], k[n]
    inner = k[p + 1: n]
    tc = np.clip(t, a, b)
    if side == "right":
        pos = np.where(tc >= b, np.searchsorted(inner, tc, side="left"),
                       np.searchsorted(inner, tc, side="right"))
    else:
        pos = np.where(tc <= a, np.searchsorted(inner, tc, side="right"),
                       np.searchsorted(inner, tc, side="left"))
    span = (np.asarray(pos) + p).astype(np.intp)
    return span


def greville(knots: ArrayLike, degree: int) -> FloatArray:
    """Greville abscissae: averages of ``degree`` consecutive knots.

    Averages of equal knots are that knot exactly, and each average lies
    within its knots' range (so a Greville point never leaves the support of
    its basis function by rounding).

    Examples
    --------
    >>> greville([0, 0, 0, 1, 1, 1], 2)
    array([0. , 0.5, 1. ])
    """
    k = as_float_array(knots, "knots", ndim=1)
    p = as_degree(degree)
    n = k.size - p - 1
    if n < 1:
        raise KnotVectorError(f"knots too short for degree {p}: {k.size} entries")
    check_increasing(k, "knots", KnotVectorError, strict=False)
    window = np.lib.stride_tricks.sliding_window_view(k[1: n + p], p)
    first = window[:, 0]
    g = first + (window - first[:, None]).sum(axis=1) / p
    return np.clip(g, first, window[:, -1])


def periodic_extension(period_knots: FloatArray, degree: int, n_control: int) -> FloatArray:
    """Flat knots of a closed B-spline, extended periodically (the seed's closed B-spline).

    ``period_knots`` covers one period: ``n_control + m`` non-decreasing values
    where ``m`` is the multiplicity of the first knot (which must equal that of
    the last), and ``period = period_knots[-1] - period_knots[0]``.  The result
    has ``n_control + 2 * degree + 1`` knots for the ``n_control + degree``
    control points ``P[j % n_control]``, and its domain
    ``(ext[degree], ext[n_control + degree])`` is exactly one period.
    """
    p = degree
    n = n_control
    tau = period_knots
    period = tau[-1] - tau[0]
    j = np.arange(n + 2 * p + 1) - p
    q, r = np.divmod(j, n)
    ext = tau[r] + q * period
    # a + (b - a) need not be b: the wrapped copies of the seam are b exactly, and the
    # wrapped knots stay on their side of the seam (ext non-decreasing)
    ext[n + p: n + p + int(np.count_nonzero(tau == tau[0]))] = tau[-1]
    ext[: p + 1] = np.minimum(ext[: p + 1], tau[0])
    ext[n + p:] = np.maximum(ext[n + p:], tau[-1])
    return ext


def validate_periodic(period_knots: FloatArray, degree: int, n_control: int,
                      *, name: str = "knots") -> None:
    """Check one period of a closed curve's knots (see :func:`periodic_extension`)."""
    period_knots = as_float_array(period_knots, name, finite=False, copy=False)
    p = degree
    n = n_control
    if period_knots.ndim != 1:
        raise KnotVectorError(f"{name} must be a flat 1-D vector, got shape {period_knots.shape}")
    if period_knots.size < 2:
        raise KnotVectorError(
            f"{name} of a closed curve must hold one period, n + m values from the seam to the"
            f" seam (m the seam multiplicity); got {period_knots.size}"
        )
    check_increasing(period_knots, name, KnotVectorError, strict=False)
    check_gaps(period_knots, name)
    distinct, mults = multiplicities(period_knots)
    if distinct.size < 2:
        raise DomainError(f"{name} give an empty period: all knots equal {fmt(distinct[0])}")
    m = int(mults[0])
    if mults[-1] != m:
        raise KnotVectorError(
            f"{name} of a closed curve must start and end with the same multiplicity;"
            f" got {m} at {fmt(distinct[0])} and {int(mults[-1])} at {fmt(distinct[-1])}"
        )
    if m > p:
        raise KnotVectorError(
            f"{name}: the seam knot {fmt(distinct[0])} has multiplicity {m}, more than"
            f" degree = {p}"
        )
    if (mults[1:-1] > p).any():
        j = 1 + int(np.argmax(mults[1:-1] > p))
        raise KnotVectorError(
            f"{name}: knot {fmt(distinct[j])} has multiplicity {int(mults[j])}; a closed"
            f" curve allows at most degree = {p}"
        )
    if period_knots.size != n + m:
        raise KnotVectorError(
            f"{name} of a closed curve with {n} control points and seam multiplicity {m}"
            f" must have n + m = {n + m} entries (one period, both ends), got {period_knots.size}"
        )
    if n < p + 1 and n < 2:
        raise DimensionError(f"a closed curve needs at least 2 control points, got {n}")


def check_extension(period_knots: FloatArray, degree: int, n_control: int, *,
                    name: str = "knots") -> None:
    """Refuse period knots whose copies one period away round onto each other.

    The extended knots ``tau[r] + q * period`` (see :func:`periodic_extension`)
    must repeat the period's pattern: equal where the period's knots are equal,
    distinct (and at least MIN_GAP apart) where they differ.  A period much longer
    than the knot spacing near the seam (knots 0, 1, 2 with a period of 1e20)
    breaks that, and the curve would not be the one described.
    """
    p, n, tau = degree, n_control, period_knots
    with np.errstate(over="ignore", invalid="ignore"):
        period = tau[-1] - tau[0]
        ext = periodic_extension(tau, p, n)
    if not (np.isfinite(period) and np.isfinite(ext).all()):
        where = "the period itself" if not np.isfinite(period) else (
            f"the knots one period beyond the seam (e.g. {fmt(tau[-1])} + {fmt(period)})")
        raise KnotVectorError(
            f"{name}: a closed curve on [{fmt(tau[0])}, {fmt(tau[-1])}] needs knots a period"
            f" beyond each end, and {where} exceeds the largest float"
            f" {fmt(float(np.finfo(float).max))}: the closed curve cannot be represented in"
            " floating point; scale the knots (parameters) down, e.g. to [0, 1]"
        )
    r = np.mod(np.arange(n + 2 * p) - p, n)
    want = np.diff(tau)[r] > 0
    got = np.diff(ext)
    bad = (got > 0) != want
    bad |= want & (got < MIN_GAP)
    if bad.any():
        i = int(np.argmax(bad))
        raise KnotVectorError(
            f"{name}: the period {fmt(tau[-1] - tau[0])} is too long for the knot spacing near"
            f" the seam: one period away, the knots {fmt(tau[r[i]])} and"
            f" {fmt(tau[r[i] + 1])} round to {fmt(ext[i])} and {fmt(ext[i + 1])}, so the closed"
            " curve cannot be represented in floating point; shift the knots so the seam is"
            " near 0 or scale them"
        )
    _ = DegreeError  # documented in validate()
