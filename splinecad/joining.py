"""Joining: a chain of curves as one B-spline curve (OpenCASCADE's CompCurveToBSplineCurve).

:func:`join` makes one clamped :class:`~splinecad.BSplineCurve` of curves
whose ends meet: each curve's end must lie within ``tol`` of the next one's
start.  Mixed degrees are elevated to the highest
(:meth:`~splinecad.BSplineCurve.elevate_degree`, exact), non-rational and
rational curves mix (the chain is then rational), closed curves are opened at
their seam.

Parametrization: each curve keeps its own parameter speed; its parameters are
shifted so that it starts where the previous one ends (OCCT's
``GeomConvert_CompCurveToBSplineCurve`` with ``WithRatio = False``).  The
joined curve's domain is ``[a_0, a_0 + sum of the domains' widths]``, and
``joined(u) == curves[i](u - offset_i)`` on piece i.  Each junction is a knot
of multiplicity ``degree`` (the chain is C0 there; it is as smooth as the
curves make it, remove the knot with
:meth:`~splinecad.BSplineCurve.remove_knot` to make that explicit), and its
control point is the midpoint of the two ends, so a gap ``g`` moves each
neighbouring curve by at most ``g / 2``.  A rational curve's weights are
scaled by a common factor (which leaves it unchanged) to meet the previous
curve's last weight.

Examples
--------
>>> import numpy as np
>>> from splinecad import BSplineCurve, join
>>> line = BSplineCurve([[0.0, 0.0], [1.0, 0.0]], [0, 0, 1, 1], 1)
>>> bend = BSplineCurve([[1.0, 0.0], [2.0, 0.0], [2.0, 1.0]], [0, 0, 0, 2, 2, 2], 2)
>>> chain = join([line, bend])
>>> chain.degree, chain.domain, chain.knots.tolist()
(2, (0.0, 3.0), [0.0, 0.0, 0.0, 1.0, 1.0, 3.0, 3.0, 3.0])
>>> bool(np.allclose(chain(2.0), bend(1.0)))
True
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from ._inputs import as_real, fmt
from ._scale import norm
from .bspline import BSplineCurve
from .errors import DimensionError, DomainError, InputTypeError, JoinError, SplineError

__all__ = ["join"]

FloatArray = NDArray[np.float64]

#: The default ``tol`` of :func:`join`, relative to the largest curve's size.
DEFAULT_RELATIVE_TOL = 1e-9


def _checked_curves(curves: Iterable[BSplineCurve]) -> list[BSplineCurve]:
    if isinstance(curves, (str, bytes, BSplineCurve)) or not isinstance(curves, Iterable):
        raise InputTypeError(
            f"curves must be a sequence of BSplineCurve, got {type(curves).__name__}"
        )
    items = list(curves)
    if not items:
        raise SplineError("curves must hold at least one curve, got an empty sequence")
    for i, c in enumerate(items):
        if not isinstance(c, BSplineCurve):
            raise InputTypeError(f"curves[{i}] must be a BSplineCurve, got {type(c).__name__}")
        if c.dim != items[0].dim:
            raise DimensionError(
                f"curves[{i}] has dimension {c.dim}, curves[0] has {items[0].dim}; every"
                " curve of a chain needs the same dimension"
            )
    return items


def _tolerance(tol: float | None, items: list[BSplineCurve]) -> float:
    if tol is None:
        return DEFAULT_RELATIVE_TOL * max(c.size for c in items)
    t = as_real(tol, "tol")
    if not t >= 0:
        raise SplineError(f"tol must be a distance >= 0, got {fmt(t)}")
    return t


def _ends(c: BSplineCurve) -> tuple[FloatArray, FloatArray]:
    pts = np.asarray(c.control_points)
    return pts[0], pts[-1]  # clamped: the curve starts and ends at its end control points


def join(curves: Iterable[BSplineCurve], *, tol: float | None = None) -> BSplineCurve:
    """One clamped B-spline curve made of a chain of curves (see the module docstring).

    Parameters
    ----------
    curves : sequence of BSplineCurve
        In order: the end of ``curves[i - 1]`` must meet the start of
        ``curves[i]``.  Every curve needs the same dimension.
    tol : float, optional
        The largest gap allowed between an end and the next start, a distance
        in the curves' units (default 1e-9 times the largest curve's size).

    Returns
    -------
    BSplineCurve
        Clamped, of the highest degree among the curves, rational when any of
        them is; a chain that closes on itself stays an open curve whose ends
        coincide.

    Raises
    ------
    splinecad.errors.JoinError
        When ``curves[i]`` starts farther than ``tol`` from where
        ``curves[i - 1]`` ends; ``index`` and ``gap`` say which and how far
        (the message says when the curve would fit reversed).
    splinecad.errors.InputTypeError, splinecad.errors.DimensionError
        For something that is not a curve, or mixed dimensions.

    Examples
    --------
    >>> from splinecad import BSplineCurve, join
    >>> from splinecad.errors import JoinError
    >>> a = BSplineCurve([[0.0, 0.0], [1.0, 0.0]], [0, 0, 1, 1], 1)
    >>> b = BSplineCurve([[2.0, 1.0], [1.0, 0.0]], [0, 0, 1, 1], 1)
    >>> try:
    ...     join([a, b])
    ... except JoinError as exc:
    ...     print(exc.index, round(exc.gap, 6))
    1 1.414214
    >>> join([a, b.reversed()]).control_points.tolist()
    [[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]]
    """
    items = _checked_curves(curves)
    t = _tolerance(tol, items)
    pieces = [c if c.is_clamped else c.clamped() for c in items]
    for i in range(1, len(pieces)):
        end = _ends(pieces[i - 1])[1]
        start, finish = _ends(pieces[i])
        gap = norm(start - end)
        if not gap <= t:
            hint = ""
            if norm(finish - end) <= t:
                hint = f"; its end meets it: pass curves[{i}].reversed()"
            raise JoinError(
                f"curves[{i}] starts {gap:.6g} away from the end of curves[{i - 1}]"
                f" (tol = {fmt(t)}): start {np.asarray(start).tolist()}, end"
                f" {np.asarray(end).tolist()}{hint}",
                index=i, gap=gap)
    p = max(c.degree for c in pieces)
    pieces = [c.elevate_degree(p - c.degree) if c.degree < p else c for c in pieces]
    rational = any(c.is_rational for c in pieces)
    if len(pieces) == 1:
        return pieces[0]
    first = pieces[0]
    pts = [np.asarray(first.control_points, dtype=np.float64)]
    wts = [_weights(first)]
    knots = [np.asarray(first.knots)[:-1]]
    end_u = first.domain[1]
    for i, c in enumerate(pieces[1:], start=1):
        a, b = c.domain
        ck = np.asarray(c.knots)
        if a == end_u:  # already in place (pieces of one curve): knots kept bit for bit
            inner = ck[p + 1:].copy()
        else:
            inner = ck[p + 1:] - a + end_u
            inner[-(p + 1):] = end_u + (b - a)
        if inner.size > p + 1 and not inner[0] > end_u:
            raise DomainError(
                f"curves[{i}]'s first knot span ({fmt(a)}, {fmt(ck[p + 1])}) is narrower than"
                f" a float step at the joined parameter {fmt(end_u)}; reparametrize it"
            )
        w = _weights(c)
        w = w * (wts[-1][-1] / w[0])  # a common factor: the same curve, matching weights
        cp = np.asarray(c.control_points, dtype=np.float64)
        pts[-1] = pts[-1].copy()
        pts[-1][-1] = 0.5 * (pts[-1][-1] + cp[0])  # the junction: the ends' midpoint
        pts.append(cp[1:])
        wts.append(w[1:])
        tail = inner if i == len(pieces) - 1 else inner[:-1]
        knots.append(tail)
        end_u = float(inner[-1])
    ctrl = np.concatenate(pts)
    flat = np.concatenate(knots)
    weights = np.concatenate(wts) if rational else None
    if not math.isfinite(float(flat[-1])):
        raise DomainError("the joined domain overflows a double")
    return BSplineCurve(ctrl, flat, p, weights=weights)


def _weights(c: BSplineCurve) -> FloatArray:
    w = c.weights
    return np.ones(c.n_control) if w is None else np.asarray(w, dtype=np.float64)
