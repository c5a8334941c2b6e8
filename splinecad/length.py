"""Arc length: ``length``, ``parameter_at_length`` and ``equal_length_parameters``.

The length ``s(t) = integral_a^t |C'(u)| du`` is integrated by adaptive
16-point Gauss-Legendre quadrature on every non-empty knot span.  Before
integrating, each span is also split where the speed ``|C'|`` has a local
minimum (a sign change of ``C' . C''`` from negative to positive, located by
bisection): at a cusp, where ``C'`` vanishes, the speed has a kink, and a kink
at an interval's end costs Gauss-Legendre nothing, while a kink inside it
limits the convergence to O(h^2).  Every minimum is found (by Bernstein root
isolation, :mod:`splinecad._speed_features`), and where one is sharp, a near
cusp whose rounded corner is narrower than the Gauss nodes' spacing, a graded
mesh around it keeps the quadrature from missing it.  Each interval is then bisected until its
estimate agrees with the sum of its halves to ``1e-14`` of the curve's length
(weighted by the interval's share of the domain), so the result is accurate to
about ``1e-13`` relative, at cusps and on rational curves too.

Every span is integrated in its own parameter ``x`` in [0, 1]
(:mod:`splinecad._span_forms`: its Bezier form, ``t = t_s + h x``), so the
Gauss nodes keep their places to 1e-16 of the span however narrow it is and
wherever it lies (in the curve's parameter a node rounds by ``ulp(t) / h`` of
the span: 1.5e-7 for a span 3e-9 wide at ``t = 2.9``).  The partition and the
running sums are computed once per curve and cached; ``parameter_at_length``
solves ``s(x) = s`` in the local parameter of the interval holding ``s`` by
Newton's method safeguarded by bisection, and returns ``t_s + h x``.

Examples
--------
>>> from splinecad import BSplineCurve
>>> cusp = BSplineCurve([[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 0, 0]], [0] * 4 + [1] * 4, 3)
>>> abs(cusp.length() - 8 / 9) < 1e-15       # out to x = 4/9 and back
True
>>> round(float(cusp.parameter_at_length(4 / 9)), 15)   # the cusp, where it turns
0.333333333333333
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._inputs import as_count, as_float_array, fmt
from ._newton import newton_step
from ._scale import rescaled
from ._span_forms import SpanForms, span_forms
from ._speed_features import speed_breakpoints
from .errors import DomainError, SplineError

if TYPE_CHECKING:
    from .bspline import BSplineCurve

__all__ = ["curve_length", "parameter_at_length", "equal_length_parameters"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: Gauss-Legendre nodes and weights on [0, 1].
_GL_N = 16
_x, _w = np.polynomial.legendre.leggauss(_GL_N)
_GL_X = (_x + 1.0) / 2.0
_GL_W = _w / 2.0
#: Relative accuracy asked of every interval (weighted by its share of the domain).
_RTOL = 1e-14
#: The most bisections of one interval (reached only at unresolved singularities).
_MAX_DEPTH = 60
#: Active intervals beyond which every interval is accepted (a noise guard).
_MAX_INTERVALS = 200_000


#: (span, local start, local end, length, running sums rounded, running sums' high and
#: low parts) of every interval, sorted by span and start; the sums have one more entry
Partition = tuple[IntArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray,
                  FloatArray]


def _speed(forms: SpanForms, span: IntArray, s: FloatArray) -> FloatArray:
    """``|C'|`` at local parameters ``s`` (N, m) of the spans ``span`` (N,)."""
    return forms.speeds(span, s)


def _gauss(forms: SpanForms, span: IntArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """16-point Gauss-Legendre estimates of the length over each local [lo, hi]."""
    return _gauss_max(forms, span, lo, hi)[0]


def _gauss_max(forms: SpanForms, span: IntArray, lo: FloatArray,
               hi: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Gauss-Legendre estimates over each local [lo, hi] and the largest speed at its nodes
    (``|dC/ds| = h |C'|``, in the local parameter)."""
    if lo.size == 0:
        return np.zeros(0), np.zeros(0)
    h = (hi - lo) * forms.h[span]  # the interval's width in the curve's parameter
    u = lo[:, None] + (hi - lo)[:, None] * _GL_X[None, :]
    v = _speed(forms, span, u)
    return np.asarray((v @ _GL_W) * h, dtype=np.float64), v.max(axis=1) * forms.h[span]


def _partition(curve: BSplineCurve) -> Partition:
    """The cached adaptive partition: span, local starts and ends, lengths, running sums.

    Sorted by span and then by start; the running sums have one more entry.
    """
    cache = curve._cache
    got = cache.get("arclength")
    if got is not None:
        return got  # type: ignore[no-any-return]
    forms = span_forms(curve)
    a, b = curve.domain
    ms, mu = speed_breakpoints(forms)
    sp = np.concatenate([np.arange(forms.n), ms])
    st = np.concatenate([np.zeros(forms.n), mu])
    order = np.lexsort((st, sp))
    sp, lo = sp[order], st[order]
    last = np.r_[sp[1:] != sp[:-1], True]
    hi = np.where(last, 1.0, np.r_[lo[1:], 1.0])
    whole = _gauss(forms, sp, lo, hi)
    total = float(whole.sum())
    width = b - a
    # the rounding floor of the speed: C' carries errors of a few ulps of its span's
    # scale (from differences of neighbouring control points, so relative to the
    # derivative itself, not to how far the curve lies from the origin): no interval is
    # refined below that
    noise = curve.degree * forms.speed_scale
    done_sp: list[IntArray] = []
    done_lo: list[FloatArray] = []
    done_hi: list[FloatArray] = []
    done_v: list[FloatArray] = []
    depth = 0
    eps = float(np.finfo(float).eps)
    while lo.size:
        mid = 0.5 * (lo + hi)
        left, vl = _gauss_max(forms, sp, lo, mid)
        right, vr = _gauss_max(forms, sp, mid, hi)
        err = np.abs(whole - (left + right))
        h = hi - lo
        with np.errstate(over="ignore", invalid="ignore"):
            floor = 64 * eps * h * (np.maximum(vl, vr) + noise[sp] * forms.h[sp])
        share = h * forms.h[sp] / width
        tol = np.maximum(_RTOL * max(total, 0.0) * share, np.nan_to_num(floor))
        ok = (err <= tol) | (depth >= _MAX_DEPTH) | ~((mid > lo) & (mid < hi))
        if lo.size > _MAX_INTERVALS:
            ok[:] = True
        if ok.any():
            done_sp += [sp[ok], sp[ok]]
            done_lo += [lo[ok], mid[ok]]
            done_hi += [mid[ok], hi[ok]]
            done_v += [left[ok], right[ok]]
        keep = ~ok
        sp = np.concatenate([sp[keep], sp[keep]])
        lo = np.concatenate([lo[keep], mid[keep]])
        hi = np.concatenate([mid[keep], hi[keep]])
        whole = np.concatenate([left[keep], right[keep]])
        depth += 1
    los = np.concatenate(done_lo)
    sps = np.concatenate(done_sp)
    order = np.lexsort((los, sps))
    vals = np.concatenate(done_v)[order]
    cum_hi, cum_lo = _compensated_cumsum(vals)
    out = (sps[order], los[order], np.concatenate(done_hi)[order], vals, cum_hi + cum_lo,
           cum_hi, cum_lo)
    cache["arclength"] = out
    return out


def _check_parameters(curve: BSplineCurve, t: ArrayLike, name: str) -> FloatArray:
    u = as_float_array(t, name)
    a, b = curve.domain
    if u.size and (u.min() < a or u.max() > b):
        bad = u.min() if u.min() < a else u.max()
        raise DomainError(f"{name} = {fmt(bad)} lies outside the domain [{fmt(a)}, {fmt(b)}]")
    return u


def _compensated_cumsum(values: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``[0, v0, v0 + v1, ...]`` as high and low parts (Kahan-Babuska-Neumaier).

    The difference of two sums, ``(hi_j - hi_i) + (lo_j - lo_i)``, is then as accurate
    as the piece between them (the high parts of nearby sums subtract exactly), not
    to an ulp of the sums: a span 1e-9 long after a length of 7 keeps its digits.
    """
    hi = np.empty(values.size + 1)
    lo = np.empty(values.size + 1)
    hi[0] = lo[0] = 0.0
    s = 0.0
    comp = 0.0
    for i, v in enumerate(values.tolist()):
        t = s + v
        if abs(s) >= abs(v):
            comp += (s - t) + v
        else:
            comp += (v - t) + s
        s = t
        hi[i + 1] = s
        lo[i + 1] = comp
    return hi, lo


def _locate(forms: SpanForms, part: Partition,
            u: FloatArray) -> tuple[IntArray, FloatArray, IntArray]:
    """Per global parameter: its span, its local parameter there and its interval.

    A knot between two spans belongs to the right one (the domain's end to the last).
    """
    sps, los = part[0], part[1]
    i = np.clip(np.searchsorted(forms.bp, u, side="right") - 1, 0, forms.n - 1)
    s = np.clip((u - forms.bp[i]) / forms.h[i], 0.0, 1.0)
    first = np.searchsorted(sps, np.arange(forms.n + 1), side="left")
    # the last interval of span i starting at or before s: a vectorized bisection
    j = first[i]
    k = first[i + 1]
    while True:
        wide = k - j > 1
        if not wide.any():
            break
        m = (j + k) // 2
        below = wide & (los[np.minimum(m, los.size - 1)] <= s)
        j = np.where(below, m, j)
        k = np.where(wide & ~below, m, k)
    return i, s, j


def curve_length(curve: BSplineCurve, t0: ArrayLike | None = None,
                 t1: ArrayLike | None = None) -> Any:
    """The arc length of ``curve`` from ``t0`` to ``t1`` (default: the whole domain).

    Parameters
    ----------
    curve : BSplineCurve
    t0, t1 : float or array_like, optional
        Parameters inside the domain with ``t0 <= t1`` (broadcast together).

    Returns
    -------
    float or ndarray
        A float for scalar (or omitted) parameters, else the broadcast shape.

    Raises
    ------
    DomainError
        A parameter outside the domain, or ``t0 > t1``.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> line = BSplineCurve([[0.0, 0.0], [3.0, 4.0]], [0, 0, 1, 1], 1)
    >>> line.length(), line.length(0.5), line.length([0.0, 0.2], 0.6)
    (5.0, 2.5, array([3., 2.]))
    """
    small, e = rescaled(curve)  # coordinates near 1e200 or 1e-200: an exact rescaling
    if e:
        out = curve_length(small, t0, t1)
        return np.ldexp(out, e) if isinstance(out, np.ndarray) else float(np.ldexp(out, e))
    a, b = curve.domain
    u0 = _check_parameters(curve, a if t0 is None else t0, "t0")
    u1 = _check_parameters(curve, b if t1 is None else t1, "t1")
    try:
        u0, u1 = np.broadcast_arrays(u0, u1)
    except ValueError:
        raise SplineError(
            f"t0 and t1 must broadcast together; got shapes {u0.shape} and {u1.shape}"
        ) from None
    if (u0 > u1).any():
        k = int(np.argmax((u0 > u1).ravel()))
        raise DomainError(
            f"length needs t0 <= t1; got t0 = {fmt(u0.ravel()[k])} > t1 = {fmt(u1.ravel()[k])}"
        )
    shape = u0.shape
    f0 = np.ascontiguousarray(u0.ravel())
    f1 = np.ascontiguousarray(u1.ravel())
    forms = span_forms(curve)
    part = _partition(curve)
    sps, los, his, vals, _, cum_hi, cum_lo = part
    k0, s0, i0 = _locate(forms, part, f0)
    k1, s1, i1 = _locate(forms, part, f1)
    same = i0 == i1
    out = np.empty(f0.size)
    out[same] = _gauss(forms, k0[same], s0[same], s1[same])
    diff = ~same
    if diff.any():
        j0, j1 = i0[diff], i1[diff]
        head = _gauss(forms, k0[diff], s0[diff], his[j0])
        tail = _gauss(forms, k1[diff], los[j1], s1[diff])
        between = (cum_hi[j1] - cum_hi[j0 + 1]) + (cum_lo[j1] - cum_lo[j0 + 1])
        out[diff] = head + between + tail
    out = np.maximum(out, 0.0)
    if not shape:
        return float(out[0])
    return out.reshape(shape)


def parameter_at_length(curve: BSplineCurve, s: ArrayLike) -> Any:
    """The parameter at arc length ``s`` from the start of the domain (vectorized over ``s``).

    Parameters
    ----------
    curve : BSplineCurve
    s : float or array_like
        Lengths in ``[0, curve.length()]``.

    Returns
    -------
    float or ndarray
        ``t`` with ``curve.length(a, t) == s`` (shape of ``s``).  Where the
        curve stands still (a run of coincident control points), the first
        such parameter.

    Raises
    ------
    DomainError
        For ``s`` outside ``[0, length]``.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> line = BSplineCurve([[0.0, 0.0], [3.0, 4.0]], [0, 0, 2, 2], 1)
    >>> line.parameter_at_length([0.0, 2.5, 5.0])
    array([0., 1., 2.])
    """
    small, e = rescaled(curve)  # coordinates near 1e200 or 1e-200: an exact rescaling
    if e:
        sv = as_float_array(s, "s")
        try:
            return parameter_at_length(small, np.ldexp(sv, -e))
        except DomainError:
            total = curve_length(curve)
            bad = sv.min() if sv.min() < 0 else sv.max()
            raise DomainError(
                f"s = {fmt(bad)} lies outside [0, {fmt(total)}] (the curve's length)"
            ) from None
    forms = span_forms(curve)
    sps, los, his, vals, cum, _, _ = _partition(curve)
    total = float(cum[-1])
    sv = as_float_array(s, "s")
    shape = sv.shape
    flat = sv.ravel()
    slack = 8 * np.finfo(float).eps * max(total, np.finfo(float).tiny)
    if flat.size and (flat.min() < -slack or flat.max() > total + slack):
        bad = flat.min() if flat.min() < -slack else flat.max()
        raise DomainError(
            f"s = {fmt(bad)} lies outside [0, {fmt(total)}] (the curve's length)"
        )
    flat = np.clip(flat, 0.0, total)
    a, b = curve.domain
    # the interval holding s: the first whose running sum reaches s
    i = np.clip(np.searchsorted(cum[1:], flat, side="left"), 0, los.size - 1)
    span = sps[i]
    r = np.clip(flat - cum[i], 0.0, vals[i])
    lo_b = los[i].copy()
    hi_b = his[i].copy()
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where(vals[i] > 0, r / vals[i], 0.0)
    x = lo_b + (hi_b - lo_b) * frac  # the local parameter
    start = los[i]
    goal = 4 * np.finfo(float).eps * np.maximum(total, np.finfo(float).tiny)
    active = np.ones(flat.size, dtype=bool)
    for _ in range(100):
        if not active.any():
            break
        idx = np.flatnonzero(active)
        xi = x[idx]
        f = _gauss(forms, span[idx], start[idx], xi) - r[idx]
        v = _speed(forms, span[idx], xi[:, None])[:, 0] * forms.h[span[idx]]  # ds/dx
        new, bis, _ = newton_step(xi, f, v, lo_b, hi_b, idx)
        conv = (np.abs(f) <= goal) | ~((bis > lo_b[idx]) & (bis < hi_b[idx]))
        x[idx] = np.where(conv, xi, new)
        active[idx[conv]] = False
    t = np.where(x >= 1.0, forms.bp[span + 1], forms.bp[span] + forms.h[span] * x)
    t = np.clip(t, forms.bp[span], forms.bp[span + 1])
    t = np.clip(t, a, b)
    t[flat == 0.0] = a
    t[(flat == total) & (total > 0)] = b
    if not shape:
        return float(t[0])
    return t.reshape(shape)


def equal_length_parameters(curve: BSplineCurve, n: int) -> FloatArray:
    """``n`` parameters (both ends included) splitting the curve into equal lengths.

    Parameters
    ----------
    curve : BSplineCurve
    n : int
        Number of parameters, ``n >= 2``.

    Examples
    --------
    >>> from splinecad import BSplineCurve
    >>> line = BSplineCurve([[0.0], [1.0], [4.0]], [0, 0, 1, 2, 2], 1)
    >>> line.equal_length_parameters(5)
    array([0.        , 1.        , 1.33333333, 1.66666667, 2.        ])
    """
    count = as_count(n, "n", minimum=2)
    total = curve_length(curve)
    s = total * (np.arange(count) / (count - 1))
    t = np.asarray(parameter_at_length(curve, s), dtype=np.float64)
    a, b = curve.domain
    t[0], t[-1] = a, b
    return np.maximum.accumulate(t)
