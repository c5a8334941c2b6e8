"""B-spline basis functions.

Three implementations, each with its own job:

* :func:`cox_de_boor` is the seed's recursive definition, written to be read:
  ``N_{i,1}`` switches on one knot interval and ``N_{i,d} =
  (t - t_i)/(t_{i+d-1} - t_i) N_{i,d-1} + (t_{i+d} - t)/(t_{i+d} - t_{i+1}) N_{i+1,d-1}``
  with 0/0 taken as 0.  It is the reference the fast code is tested against.
* :func:`basis_functions` and :func:`basis_function_derivatives` are the
  triangular schemes of The NURBS Book (A2.2 and A2.3), vectorized over
  parameters with numpy.
* :func:`design_matrix` is the sparse collocation matrix ``B[j, i] = N_i(u_j)``.

In code the *degree* p is used; the seed's order d is ``p + 1``.

Examples
--------
>>> import numpy as np
>>> from splinecad import basis
>>> k = [0, 0, 0, 1, 2, 2, 2]
>>> basis.cox_de_boor(k, 1, 2, 0.5)
0.625
>>> span = 2
>>> basis.basis_functions(k, 2, [span], [0.5])
array([[0.25 , 0.625, 0.125]])
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_count, as_degree, as_float_array, as_real, check_increasing, fmt
from ._scale import exponent
from .errors import DimensionError, DomainError, InputTypeError, KnotVectorError, SplineError
from .knots import find_span

__all__ = [
    "cox_de_boor",
    "basis_functions",
    "basis_function_derivatives",
    "design_matrix",
]

FloatArray = NDArray[np.float64]


def cox_de_boor(knots: ArrayLike, i: int, degree: int, t: float, *,
                side: Literal["right", "left"] = "right") -> float:
    """The seed's recursive Cox–de Boor definition of ``N_{i,degree}(t)``.

    The base case switches on ``knots[i] <= t < knots[i+1]`` (``side="right"``)
    or ``knots[i] < t <= knots[i+1]`` (``side="left"``, the left limit, which a
    curve uses at the end of its domain).  Quotients 0/0 are taken as 0, which
    is what makes repeated knots work.  Exponential in the degree: a reference,
    not a tool.

    Examples
    --------
    >>> cox_de_boor([0, 1, 2, 3], 0, 2, 1.5)
    0.75
    >>> cox_de_boor([0, 0, 0, 1, 1, 1], 2, 2, 1.0, side="left")
    1.0
    """
    karr = as_float_array(knots, "knots", ndim=1)
    check_increasing(karr, "knots", KnotVectorError, strict=False)
    k = [float(x) for x in karr]
    p = as_degree(degree)
    i = as_count(i, "i", minimum=-(1 << 63))  # its range is checked below, against the knots
    x = as_real(t, "t")
    if side not in ("right", "left"):
        raise SplineError(f"side must be 'right' or 'left', got {side!r}")

    def rec(j: int, q: int) -> float:
        if q == 0:
            if side == "right":
                return 1.0 if k[j] <= x < k[j + 1] else 0.0
            return 1.0 if k[j] < x <= k[j + 1] else 0.0
        total = 0.0
        den1 = k[j + q] - k[j]
        if den1 != 0.0:
            total += (x - k[j]) / den1 * rec(j, q - 1)
        den2 = k[j + q + 1] - k[j + 1]
        if den2 != 0.0:
            total += (k[j + q + 1] - x) / den2 * rec(j + 1, q - 1)
        return total

    if not 0 <= i < len(k) - p - 1:
        raise KnotVectorError(f"basis index i must be in [0, {len(k) - p - 2}], got {i}")
    return rec(int(i), p)


def _check_spans(knots: ArrayLike, degree: int, span: ArrayLike, u: ArrayLike,
                 ) -> tuple[FloatArray, int, NDArray[np.intp], FloatArray]:
    """Validated knots, degree, spans and parameters of the triangular schemes."""
    k = as_float_array(knots, "knots", ndim=1)
    check_increasing(k, "knots", KnotVectorError, strict=False)
    p = as_degree(degree)
    sp = np.asarray(span)
    if sp.dtype.kind not in "iu":
        raise InputTypeError(
            f"span must hold integer span indices (from knots.find_span), got dtype {sp.dtype}"
        )
    s = sp.astype(np.intp).ravel()
    x = as_float_array(u, "u").ravel()
    if s.size != x.size:
        raise DimensionError(f"span and u must have one entry each, got {s.size} and {x.size}")
    last = k.size - p - 2
    if last < p:
        raise KnotVectorError(f"knots too short for degree {p}: {k.size} entries")
    bad = (s < p) | (s > last)
    if bad.any():
        j = int(np.argmax(bad))
        raise DomainError(
            f"span[{j}] = {int(s[j])} is not a span of this knot vector: span indices run from"
            f" degree = {p} to len(knots) - degree - 2 = {last}"
        )
    empty = k[s] >= k[s + 1]
    if empty.any():
        j = int(np.argmax(empty))
        raise DomainError(
            f"span[{j}] = {int(s[j])} is an empty span: knots[{int(s[j])}] = knots"
            f"[{int(s[j]) + 1}] = {fmt(k[s[j]])}; use knots.find_span"
        )
    return k, p, s, x


def basis_functions(knots: ArrayLike, degree: int, span: ArrayLike,
                    u: ArrayLike) -> FloatArray:
    """The ``degree + 1`` non-zero basis functions at each parameter (The NURBS Book A2.2).

    Parameters
    ----------
    knots : (n + degree + 1,) array_like
    degree : int
    span : (m,) array_like of int
        Span index of each parameter, from :func:`splinecad.knots.find_span`.
    u : (m,) array_like

    Returns
    -------
    (m, degree + 1) ndarray
        ``out[j, r] = N_{span_j - degree + r}(u_j)``.
    """
    k, p, s, x = _check_spans(knots, degree, span, u)
    m = x.size
    out = np.zeros((m, p + 1))
    out[:, 0] = 1.0
    left = np.empty((p + 1, m))
    right = np.empty((p + 1, m))
    for j in range(1, p + 1):
        left[j] = x - k[s + 1 - j]
        right[j] = k[s + j] - x
        saved = np.zeros(m)
        for r in range(j):
            temp = out[:, r] / (right[r + 1] + left[j - r])
            out[:, r] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        out[:, j] = saved
    return out


def basis_function_derivatives(knots: ArrayLike, degree: int, span: ArrayLike,
                               u: ArrayLike, n: int) -> FloatArray:
    """Basis functions and their derivatives 0..n (The NURBS Book A2.3), vectorized.

    Returns
    -------
    (m, n + 1, degree + 1) ndarray
        ``out[j, k, r]`` is the k-th derivative of ``N_{span_j - degree + r}`` at
        ``u_j``; orders above the degree are zero.
    """
    k, p, s, x = _check_spans(knots, degree, span, u)
    n = as_count(n, "n")
    with np.errstate(over="ignore", invalid="ignore"):
        out = _derivatives(k, p, s, x, n)
    nmax = min(n, p)
    if nmax == 0:
        return out
    # The k-th derivatives are of the size width^-k: next to spans far shorter or longer
    # than 1 they overflow on the way (inf - inf = NaN, 0 x inf) or sink into the
    # subnormal range and lose their digits (order 8 at knots 1.7e43, spans 3.9e40: values
    # near 6e-319, 11% off). Such rows are computed again on knots and parameters times
    # an exact power of two that makes their span about 1 wide; every intermediate then
    # scales by a power of two exactly, and d^k/du^k = 2^(e k) d^k/dv^k rounds once.
    widths = k[s + 1] - k[s]
    ew = np.where(widths > 0, -np.frexp(widths)[1], 0)
    risky = ~np.isfinite(out).all(axis=(1, 2)) | (np.abs(ew) * nmax > 900)
    if not risky.any():
        return out
    nonzero = np.abs(k[k != 0])
    # the scaled knots must neither overflow nor leave the normal range
    hi = 1000 - exponent(k)
    lo = -1020 - (int(np.frexp(nonzero.min())[1]) if nonzero.size else 0)
    for e0 in np.unique(ew[risky]):
        e = int(min(max(int(e0), lo), hi))
        if e == 0:
            continue
        rows = risky & (ew == e0)
        with np.errstate(over="ignore", invalid="ignore", under="ignore"):
            again = _derivatives(np.ldexp(k, e), p, s[rows], np.ldexp(x[rows], e), n)
            for kk in range(1, nmax + 1):
                again[:, kk] = np.ldexp(again[:, kk], e * kk)
        out[rows] = again
    return out


def _derivatives(k: FloatArray, p: int, s: NDArray[np.intp], x: FloatArray,
                 n: int) -> FloatArray:
    m = x.size
    ndu = np.zeros((p + 1, p + 1, m))
    ndu[0, 0] = 1.0
    left = np.empty((p + 1, m))
    right = np.empty((p + 1, m))
    for j in range(1, p + 1):
        left[j] = x - k[s + 1 - j]
        right[j] = k[s + j] - x
        saved = np.zeros(m)
        for r in range(j):
            ndu[j, r] = right[r + 1] + left[j - r]  # lower triangle: knot differences
            temp = ndu[r, j - 1] / ndu[j, r]
            ndu[r, j] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        ndu[j, j] = saved
    out = np.zeros((m, n + 1, p + 1))
    for j in range(p + 1):
        out[:, 0, j] = ndu[j, p]
    nmax = min(n, p)
    for r in range(p + 1):
        a = np.zeros((2, p + 1, m))
        a[0, 0] = 1.0
        s1, s2 = 0, 1
        for kk in range(1, nmax + 1):
            d = np.zeros(m)
            rk = r - kk
            pk = p - kk
            if r >= kk:
                a[s2, 0] = a[s1, 0] / ndu[pk + 1, rk]
                d = a[s2, 0] * ndu[rk, pk]
            j1 = 1 if rk >= -1 else -rk
            j2 = kk - 1 if r - 1 <= pk else p - r
            for j in range(j1, j2 + 1):
                a[s2, j] = (a[s1, j] - a[s1, j - 1]) / ndu[pk + 1, rk + j]
                d = d + a[s2, j] * ndu[rk + j, pk]
            if r <= pk:
                a[s2, kk] = -a[s1, kk - 1] / ndu[pk + 1, r]
                d = d + a[s2, kk] * ndu[r, pk]
            out[:, kk, r] = d
            s1, s2 = s2, s1
    factor = float(p)
    for kk in range(1, nmax + 1):
        out[:, kk, :] *= factor
        factor *= p - kk
    return out


def design_matrix(knots: ArrayLike, degree: int, u: ArrayLike, *, nu: int = 0,
                  side: Literal["right", "left"] = "right",
                  extrapolate: bool = False) -> scipy.sparse.csr_array:  # type: ignore[name-defined]  # noqa: F821
    """Sparse collocation matrix ``B[j, i] = N_i^{(nu)}(u_j)``, shape (m, n).

    Each row has at most ``degree + 1`` non-zeros.  ``B @ control_points``
    evaluates the (non-rational) curve.

    Examples
    --------
    >>> B = design_matrix([0, 0, 1, 1], 1, [0.0, 0.25, 1.0])
    >>> B.toarray()
    array([[1.  , 0.  ],
           [0.75, 0.25],
           [0.  , 1.  ]])
    """
    from scipy import sparse

    k = as_float_array(knots, "knots", ndim=1)
    p = as_degree(degree)
    nu = as_count(nu, "nu")
    x = as_float_array(u, "u").ravel()
    n = k.size - p - 1
    if n < p + 1:
        raise KnotVectorError(f"knots too short for degree {p}: {k.size} entries")
    check_increasing(k, "knots", KnotVectorError, strict=False)
    a, b = k[p], k[n]
    if not extrapolate and x.size and (x.min() < a or x.max() > b):
        bad = x[(x < a) | (x > b)][0]
        raise DomainError(f"u = {bad!r} lies outside the domain [{a!r}, {b!r}]")
    span = find_span(k, p, x, side=side)
    if nu == 0:
        vals = basis_functions(k, p, span, x)
    else:
        vals = basis_function_derivatives(k, p, span, x, nu)[:, nu, :]
    rows = np.repeat(np.arange(x.size), p + 1)
    cols = (span[:, None] - p + np.arange(p + 1)[None, :]).ravel()
    return sparse.csr_array((vals.ravel(), (rows, cols)), shape=(x.size, n))
