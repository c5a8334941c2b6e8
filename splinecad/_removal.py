"""Knot removal (Tiller's algorithm, The NURBS Book A5.8) and the removability of a knot.

A knot ``u`` of multiplicity ``s`` can be removed ``t`` times when the curve
is, within a tolerance, a spline on the knot vector with ``t`` fewer copies of
``u``; mathematically that is the case exactly when the curve is
``C^(p - s + t)`` at ``u`` (for ``t = s``: the two adjacent pieces are one
polynomial).  So the number of removable copies is also the definition of
parametric continuity that :mod:`splinecad.continuity` reports.

The algorithm works on the homogeneous control points ``(w (P - c), w)``
(``w = 1`` for a non-rational curve), re-centred on the control polygon's
bounding-box centre c, and measures in units of the curve's size ``L`` (the
box's diagonal), so the verdict does not depend on where the curve lies, how
large it is, how its parameter is scaled, or a common factor of the weights.
Each removal step solves for the new control points from both ends of the
affected range and compares the two solutions where they meet (A5.8); the
*deviation* of a step is their distance over ``L``, for a rational curve
times The NURBS Book's weight factor ``(1 + max |P - c| / L) / w_min`` (its
weighted tolerance ``TOL = d w_min / (1 + max |P|)`` read the other way): a
bound of how far the removal moves the curve, relative to its size.

The test is strict: each step's deviation against ``tol``, computed in
extended precision (``numpy.longdouble``, 64-bit significands on x86: the
extrapolations amplify the arithmetic's rounding as much as the data's, and
the verdict should be the data's, as exact arithmetic gives it).  So the
verdict flips where the deviation crosses ``tol``, it is exactly the same for
a curve moved, scaled or reparametrised by factors that keep its data exact
(powers of two), and it agrees with OpenCASCADE's ``RemoveKnot`` (which tests
the same reverse de Boor scheme) except within a few ulps of ``tol``.  The
deviation is that of the double data: a knot inserted by float arithmetic
carries the insertion's rounding, about ``u max |P|`` (relative to the size:
ulps of how far the curve lies from the origin), which the extrapolations
``(P_i - (1 - alpha) T) / alpha`` amplify by up to ``1 / alpha`` per step.
Next to a much shorter span, at degree 10 close to a span's end, or a million
sizes from the origin, that can exceed 1e-12 of the size; such a knot is
then, correctly for its data, not removable at that ``tol`` (``deviation``
says by how much).

A closed curve is handled on a window of its periodically extended
(bi-infinite) knots and control points around the knot.

Examples
--------
>>> import numpy as np
>>> from splinecad import BSplineCurve, knots
>>> c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], knots.clamped_uniform(4, 3), 3)
>>> r = c.insert_knot(0.3, 2).remove_knot(0.3, 2)
>>> bool(np.allclose(r.control_points, c.control_points, rtol=0, atol=1e-14))
True
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ._inputs import fmt
from .errors import DomainError, KnotRemovalError, NonFiniteError, SplineError

if TYPE_CHECKING:
    from .bspline import BSplineCurve

FloatArray = NDArray[np.float64]

#: Default tolerance of knot removal, relative to the curve's size.
DEFAULT_TOL = 1e-12

_U = float(np.finfo(float).eps) / 2


@dataclass(frozen=True)
class Removal:
    """What removing a knot achieved: ``removed`` copies and the deviation of each step.

    ``deviations[k]`` is the relative deviation (see the module docstring) of
    removal step k; when ``removed < len(deviations)`` the last entry is the
    step that failed.  ``allowed`` is what each step may reach (``tol``).
    """

    removed: int
    deviations: tuple[float, ...]
    allowed: float
    knots: FloatArray
    hom: FloatArray  # homogeneous control points after the removal (of the window)


def check_tol(tol: float | None) -> float:
    """The removal tolerance: ``None`` gives :data:`DEFAULT_TOL`."""
    if tol is None:
        return DEFAULT_TOL
    try:
        t = float(tol)
    except (TypeError, ValueError):
        raise SplineError(f"tol must be a number, got {tol!r}") from None
    if not (math.isfinite(t) and t >= 0):
        raise SplineError(f"tol must be a finite number >= 0, got {tol!r}")
    return t


def _centred(curve: BSplineCurve, idx: NDArray[np.intp] | None) -> FloatArray:
    """Homogeneous control points ``(w (P - c), w)`` about the polygon's centre c."""
    whole = curve.periodic_control_points
    center = 0.5 * (whole.min(axis=0) + whole.max(axis=0))
    ctrl = whole if idx is None else whole[idx]
    q = ctrl - center
    w = curve.periodic_weights
    if w is None:
        return np.asarray(q, dtype=np.float64)
    ww = (w if idx is None else w[idx])[:, None]
    return np.hstack([q * ww, ww])


def _uncentred(curve: BSplineCurve, hom: FloatArray) -> FloatArray:
    """Back from :func:`_centred` to the curve's own homogeneous form ``(w P, w)``."""
    whole = curve.periodic_control_points
    center = 0.5 * (whole.min(axis=0) + whole.max(axis=0))
    if curve.weights is None:
        return np.asarray(hom + center)
    w = hom[:, -1:]
    return np.hstack([hom[:, :-1] + center * w, w])


def _measure(curve: BSplineCurve) -> Callable[[FloatArray], float]:
    """The deviation of a mismatch of centred homogeneous points, relative to the size."""
    size = curve.size
    length = size if size > 0 and math.isfinite(size) else 1.0
    if curve.weights is None:
        # scaled before squaring: a mismatch of 1e-190 must not underflow to 0
        return lambda v: float(np.linalg.norm(np.asarray(v, dtype=np.float64) / length))
    whole = curve.periodic_control_points
    center = 0.5 * (whole.min(axis=0) + whole.max(axis=0))
    wts = curve.periodic_weights
    assert wts is not None
    # The NURBS Book's weighted tolerance in units of the size: a mismatch d of the
    # homogeneous points moves the curve by at most d (1 + max |P - c|) / w_min
    spread = float(np.linalg.norm((whole - center) / length, axis=1).max(initial=0.0))
    factor = (1.0 + spread) / float(wts.min())

    def weighted(v: FloatArray) -> float:
        x = np.asarray(v, dtype=np.float64)
        return float(np.linalg.norm(np.append(x[:-1] / length, x[-1]))) * factor

    return weighted


def tiller(knots: FloatArray, hom: FloatArray, p: int, r: int, s: int, num: int,
           tol: float, measure: Callable[[FloatArray], float]
           ) -> tuple[int, list[float], FloatArray, FloatArray, NDArray[np.intp]]:
    """The NURBS Book A5.8 on open arrays: remove ``knots[r]`` (last copy, multiplicity s)
    up to ``num`` times while each step's mismatch ``measure`` is at most ``tol``.

    Works over any field numpy can hold (float64, or ``Fraction`` objects for an
    exact referee).  Returns ``(removed, deviations, new_knots, new_points,
    source)``: ``source[k]`` is the index of the input point that new point k
    is, unchanged, or -1 where the algorithm computed it.
    """
    u = knots[r]
    pw = np.array(hom)
    changed = np.zeros(pw.shape[0], dtype=bool)
    uk = knots
    order = p + 1
    fout = (2 * r - s - p) // 2
    last = r - s
    first = r - p
    devs: list[float] = []
    t = 0
    width = pw.shape[1]
    while t < num:
        off = first - 1
        temp = np.zeros((2 * p + 2 * num + 3, width), dtype=pw.dtype)
        temp[0] = pw[off]
        temp[last + 1 - off] = pw[last + 1]
        i, j = first, last
        ii, jj = 1, last - off
        while j - i > t:
            alfi = (u - uk[i]) / (uk[i + order + t] - uk[i])
            alfj = (u - uk[j - t]) / (uk[j + order] - uk[j - t])
            temp[ii] = (pw[i] - (1 - alfi) * temp[ii - 1]) / alfi
            temp[jj] = (pw[j] - alfj * temp[jj + 1]) / (1 - alfj)
            i += 1
            ii += 1
            j -= 1
            jj -= 1
        if j - i < t:
            dev = measure(temp[ii - 1] - temp[jj + 1])
        else:
            alfi = (u - uk[i]) / (uk[i + order + t] - uk[i])
            dev = measure(pw[i] - (alfi * temp[ii + t + 1] + (1 - alfi) * temp[ii - 1]))
        devs.append(dev)
        if not dev <= tol:
            break
        i, j = first, last
        while j - i > t:
            pw[i] = temp[i - off]
            pw[j] = temp[j - off]
            changed[i] = changed[j] = True
            i += 1
            j -= 1
        first -= 1
        last += 1
        t += 1
    if t == 0:
        return 0, devs, np.array(knots), pw, np.arange(pw.shape[0])
    new_knots = np.concatenate([knots[: r - t + 1], knots[r + 1:]])
    j = fout
    i = j
    for k in range(1, t):
        if k % 2 == 1:
            i += 1
        else:
            j -= 1
    # (the new points are the old ones before j and from i + 1 = j + t on)
    keep = np.concatenate([np.arange(j), np.arange(i + 1, pw.shape[0])])
    return t, devs, new_knots, pw[keep], np.where(changed[keep], -1, keep)


def _periodic_window(curve: BSplineCurve, x: float
                     ) -> tuple[FloatArray, NDArray[np.intp], int, int, int, int]:
    """Knots and control-point indices of a closed curve's bi-infinite extension near ``x``.

    Bi-infinite index j: knot ``t_j = tau[j mod n] + (j div n) T`` and control
    point ``Q_j = P[(j + p) mod n]`` (the pairing of :meth:`BSplineCurve.closed`).
    Returns ``(knots, point_indices, jlo, r, s, m0)``: the window's knots and
    cyclic point indices from bi-infinite index ``jlo`` on, the index r of the
    last copy of ``x`` in the first period, its multiplicity and the seam's.
    """
    tau = curve.periodic_knots
    assert tau is not None
    p = curve.degree
    n = curve.periodic_control_points.shape[0]
    period = float(tau[-1] - tau[0])
    m0 = int(np.count_nonzero(tau == tau[0]))
    head = tau[:n]
    s = int(np.count_nonzero(head == x))
    r = int(np.flatnonzero(head == x)[-1])
    jlo = r - (p + s + 3)
    jhi = r + p + s + 4
    j = np.arange(jlo, jhi)
    q, rr = np.divmod(j, n)
    kn = tau[rr] + q * period
    kn[(q == 1) & (rr < m0)] = tau[-1]   # the seam one period on, exactly (as the curve has it)
    kn[q == 0] = tau[rr[q == 0]]
    kn = np.maximum.accumulate(kn)
    idx = (j[: jhi - jlo - p - 1] + p) % n
    return kn, np.asarray(idx, dtype=np.intp), jlo, r, s, m0


def removal_arrays(curve: BSplineCurve, x: float
                   ) -> tuple[FloatArray, FloatArray, FloatArray, int, int]:
    """(knots, centred homogeneous points, the curve's own homogeneous points, r, s) on
    which A5.8 removes ``x`` (a window of a closed curve's extension)."""
    if curve.is_periodic:
        kn, idx, jlo, r, s, _ = _periodic_window(curve, x)
        own = curve._hom[: curve.periodic_control_points.shape[0]][idx]
        return kn, _centred(curve, idx), own, r - jlo, s
    kn = np.asarray(curve.knots)
    s = int(np.count_nonzero(kn == x))
    return kn, _centred(curve, None), curve._hom, int(np.flatnonzero(kn == x)[-1]), s


def removal(curve: BSplineCurve, x: float, num: int, tol: float) -> Removal:
    """Remove the knot ``x`` of ``curve`` up to ``num`` times within ``tol`` (no errors)."""
    kn, hom, own, r, s = removal_arrays(curve, x)
    allowed = tol
    # in extended precision where the platform has it (x86: 64-bit significands): the
    # extrapolations amplify the arithmetic's rounding as much as the data's, and the
    # verdict should be the data's, as exact arithmetic gives it
    wide = np.longdouble
    t, devs, new_k, new_h, source = tiller(kn.astype(wide), hom.astype(wide), curve.degree, r,
                                           s, min(num, s), allowed, _measure(curve))
    # the points the removal did not touch stay bit for bit those of the curve
    out = np.asarray(_uncentred(curve, new_h), dtype=np.float64)
    new_k = np.asarray(new_k, dtype=np.float64)
    same = source >= 0
    out[same] = own[source[same]]
    return Removal(t, tuple(devs), allowed, new_k, out)


def removable_count(curve: BSplineCurve, x: float, tol: float) -> tuple[int, int, Removal]:
    """(copies of the knot ``x``, how many are removable within ``tol``, the removal)."""
    res = removal(curve, x, curve.degree + 1, tol)
    s = _multiplicity(curve, x)
    return s, res.removed, res


def _multiplicity(curve: BSplineCurve, x: float) -> int:
    if curve.is_periodic:
        tau = curve.periodic_knots
        assert tau is not None
        return int(np.count_nonzero(tau[: curve.periodic_control_points.shape[0]] == x))
    return int(np.count_nonzero(curve.knots == x))


def interior_parameter(curve: BSplineCurve, x: float) -> float | None:
    """``x`` where a knot can stand inside the curve: wrapped onto ``[a, b)`` on a closed
    curve (as evaluation wraps it; the seam is ``a``), itself strictly inside an open
    curve's domain, else None."""
    if curve.is_periodic:
        return float(curve._wrap(np.array([x]), "right")[0])
    a, b = curve.domain
    return x if a < x < b else None


def locate_knot(curve: BSplineCurve, u: float, name: str = "u") -> float:
    """``u`` as a knot of the curve where a knot can be removed (interior or a closed seam)."""
    try:
        x = float(u)
    except (TypeError, ValueError):
        raise SplineError(f"{name} must be a number, got {u!r}") from None
    if not math.isfinite(x):
        raise NonFiniteError(f"{name} must be finite, got {x!r}")
    a, b = curve.domain
    inner = interior_parameter(curve, x)
    if inner is None:
        raise DomainError(
            f"{name} = {fmt(x)} is not an interior knot: only knots inside the domain"
            f" ({fmt(a)}, {fmt(b)}) can be removed"
        )
    x = inner
    if _multiplicity(curve, x) == 0:
        raise SplineError(f"{name} = {fmt(x)} is not a knot of the curve")
    return x


def remove_knot(curve: BSplineCurve, u: float, times: int, tol: float | None) -> BSplineCurve:
    """The curve with ``times`` copies of the knot ``u`` removed; see
    :meth:`BSplineCurve.remove_knot`."""
    from ._inputs import as_count

    times = as_count(times, "times", minimum=0)
    t = check_tol(tol)
    x = locate_knot(curve, u)
    s = _multiplicity(curve, x)
    if times > s:
        raise KnotRemovalError(
            f"u = {fmt(x)} has multiplicity {s}; it cannot be removed {times} times",
            deviation=math.inf, removed=s)
    if times == 0:
        return curve
    res = removal(curve, x, times, t)
    if res.removed < times:
        dev = res.deviations[-1] if res.deviations else math.inf
        raise KnotRemovalError(
            f"knot u = {fmt(x)} (multiplicity {s}) can be removed only {res.removed} of"
            f" {times} time(s) within tol = {fmt(t)}: removal {res.removed + 1} would move"
            f" the curve by up to {dev:.3e} of its size (allowed: tol); pass a larger tol"
            " to force it",
            deviation=dev, removed=res.removed)
    return _rebuild(curve, x, res, times)


def _rebuild(curve: BSplineCurve, x: float, res: Removal, t: int) -> BSplineCurve:
    p = curve.degree
    if not curve.is_periodic:
        return curve._from_hom(res.hom, res.knots, p)
    tau = curve.periodic_knots
    assert tau is not None
    n = curve.periodic_control_points.shape[0]
    n2 = n - t
    _, _, jlo, r, s, m0 = _periodic_window(curve, x)
    head = tau[:n]
    if x == tau[0] and t == m0:
        # every copy of the seam goes: the period starts at the next knot v instead,
        # which after the removal has bi-infinite index 0
        v = float(head[m0])
        m_v = int(np.count_nonzero(head == v))
        tau2 = np.concatenate([head[m0:], np.full(m_v, v + float(tau[-1] - tau[0]))])
    elif x == tau[0]:
        tau2 = tau[t:-t]
    else:
        tau2 = np.delete(tau, np.flatnonzero(head == x)[-t:])
    new_len = res.hom.shape[0]
    old = curve._hom[:n]
    # the copies of x one period away are removed the same way; the new points are right
    # between their modified ranges: from j_start on, n2 of them when the ranges do not
    # overlap (new bi-infinite point j pairs with cyclic point (j + p) mod n2)
    j_start = r - n - s + t
    if n2 > 2 * n - p + s - 3 * t + 1:
        raise SplineError(
            f"removing u = {fmt(x)} {t} times from a closed curve with only {n} control points"
            f" (degree {p}, multiplicity {s}) would remove overlapping copies one period"
            " apart; use curve.clamped().remove_knot(...)"
        )
    cyc = np.empty((n2, old.shape[1]))
    for i in range(n2):
        j = j_start + ((i - p - j_start) % n2)
        k = j - jlo
        if 0 <= k < new_len:
            cyc[i] = res.hom[k]
        else:
            cyc[i] = old[(j + p) % n] if k < 0 else old[(j + t + p) % n]
    return curve._closed_from_hom(cyc, tau2, p)
