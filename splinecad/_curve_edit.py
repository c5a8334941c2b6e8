"""Curve editing: a piece of a curve, a closed curve's seam moved, one degree less.

:class:`CurveEditing` is a base class of :class:`~splinecad.BSplineCurve`
holding :meth:`~CurveEditing.segment` (OpenCASCADE's ``Segment``),
:meth:`~CurveEditing.with_seam_at` (``SetOrigin``) and
:meth:`~CurveEditing.reduce_degree` (The NURBS Book A5.11, in
:mod:`splinecad._reduce`).  Reversal is :meth:`~splinecad.BSplineCurve.reversed`
and joining is :func:`splinecad.join`.  Every operation returns a new curve.

Examples
--------
>>> import numpy as np
>>> from splinecad import BSplineCurve, knots
>>> c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], knots.clamped_uniform(4, 3), 3)
>>> piece = c.segment(0.25, 0.75)
>>> piece.domain, bool(np.allclose(piece(0.5), c(0.5)))
((0.25, 0.75), True)
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, cast

import numpy as np
from numpy.typing import NDArray

from . import _ops
from . import knots as _knots
from ._inputs import as_real, fmt
from .errors import DomainError, SplineError

if TYPE_CHECKING:
    from .bspline import BSplineCurve

FloatArray = NDArray[np.float64]


class CurveEditing:
    """The editing operations of :class:`~splinecad.BSplineCurve` (a base class, not used alone)."""

    __slots__ = ()

    def _me(self) -> BSplineCurve:
        return cast("BSplineCurve", self)

    def segment(self, t0: float, t1: float) -> BSplineCurve:
        """The piece of the curve between the parameters ``t0 < t1``, a clamped curve on [t0, t1].

        The piece keeps the curve's parameters: ``piece(u) == curve(u)`` for
        ``t0 <= u <= t1`` (to rounding: the new end control points come from
        knot insertion, The NURBS Book A5.1); its interior knots are the
        curve's knots inside ``(t0, t1)``, its ends have multiplicity
        ``degree + 1``.  This is OpenCASCADE's ``Geom_BSplineCurve::Segment``
        (which, unlike this, moves an end that lies within about 1e-9 of a
        knot onto the knot).

        Parameters
        ----------
        t0, t1 : float
            An open curve needs ``a <= t0 < t1 <= b`` (its domain ``[a, b]``).
            A closed curve takes any ``t0`` and ``t0 < t1 <= t0 + period``:
            the piece may run across the seam and its domain is ``[t0, t1]``
            as given (not wrapped); its interior knots are the period's knots
            shifted by multiples of the period.

        Raises
        ------
        splinecad.errors.DomainError
            For parameters outside these ranges, or a piece narrower than
            the smallest normal float.

        Examples
        --------
        >>> import numpy as np
        >>> from splinecad import BSplineCurve
        >>> loop = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1]], 2)
        >>> arc = loop.segment(3.5, 4.5)          # across the seam at 0 = 4
        >>> arc.domain, arc.is_periodic, bool(np.allclose(arc(4.25), loop(0.25)))
        ((3.5, 4.5), False, True)
        """
        x0 = as_real(t0, "t0")
        x1 = as_real(t1, "t1")
        a, b = self._me().domain
        if not x0 < x1:
            raise DomainError(f"segment needs t0 < t1; got t0 = {fmt(x0)}, t1 = {fmt(x1)}")
        if x1 - x0 < _knots.MIN_GAP:
            raise DomainError(
                f"segment [{fmt(x0)}, {fmt(x1)}] is narrower than the smallest normal float"
                f" {_knots.MIN_GAP!r}, which no curve can have"
            )
        if self._me().is_periodic:
            period = b - a
            # t0 + period rounds: t1 - t0 may exceed the period by an ulp of the parameters
            slack = 4 * float(np.spacing(max(abs(x0), abs(x1), period)))
            if x1 - x0 > period + slack:
                raise DomainError(
                    f"a segment of a closed curve spans at most one period ({fmt(period)});"
                    f" t1 - t0 = {fmt(x1 - x0)} (t0 = {fmt(x0)}, t1 = {fmt(x1)})"
                )
            return _open_segment(unrolled(self._me(), x0), x0, x1)
        if not (a <= x0 and x1 <= b):
            bad, name = (x0, "t0") if not a <= x0 else (x1, "t1")
            raise DomainError(
                f"{name} = {fmt(bad)} lies outside the domain [{fmt(a)}, {fmt(b)}]"
            )
        return _open_segment(self._me(), x0, x1)

    def with_seam_at(self, u: float) -> BSplineCurve:
        """The same closed curve with its seam (the start of its period) moved to ``u``.

        ``u`` is wrapped into the domain ``[a, a + period)`` first; the new
        domain is ``[u, u + period]`` and ``new(t) == curve(t)`` for every
        ``t`` (to rounding: the knots before ``u`` move up by one period).
        When ``u`` is not a knot it is inserted once first (so the seam is a
        simple knot there: the curve stays as smooth as it was); an existing
        knot of multiplicity m becomes a seam of multiplicity m.  This is
        OpenCASCADE's ``Geom_BSplineCurve::SetOrigin`` (``SetOrigin(index)``
        needs a knot: OCCT users call ``InsertKnot`` first, or
        ``SetOrigin(u, tol)`` which does both).

        Raises
        ------
        splinecad.errors.DomainError
            When the curve is open (it has ends, not a seam: use
            :meth:`segment`).

        Examples
        --------
        >>> import numpy as np
        >>> from splinecad import BSplineCurve
        >>> loop = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1]], 2)
        >>> moved = loop.with_seam_at(1.5)
        >>> moved.domain, moved.periodic_knots.tolist()
        ((1.5, 5.5), [1.5, 2.0, 3.0, 4.0, 5.0, 5.5])
        >>> bool(np.allclose(moved(5.0), loop(1.0)))
        True
        """
        me = self._me()
        x = as_real(u, "u")
        if not me.is_periodic:
            a, b = me.domain
            raise DomainError(
                "with_seam_at needs a closed (periodic) curve; this one is open on"
                f" [{fmt(a)}, {fmt(b)}] (take a piece with segment(t0, t1) instead)"
            )
        a, b = me.domain
        x = float(me._wrap(np.array([x]), "right")[0])
        if x == a:
            return me
        tau = me.periodic_knots
        assert tau is not None
        if not np.any(tau == x):
            me = me.insert_knot(x)
            tau = me.periodic_knots
            assert tau is not None
        n = me.periodic_control_points.shape[0]
        head = tau[:n]
        m0 = int(np.count_nonzero(head == head[0]))
        j0 = int(np.flatnonzero(head == x)[0])
        s = int(np.count_nonzero(head == x))
        period = float(tau[-1] - tau[0])
        moved = head[:j0] + period
        moved[:m0] = tau[-1]  # the old seam one period on is exactly the period's end
        new_tau = np.concatenate([head[j0:], moved, np.full(s, x + period)])
        hom = np.roll(me._op_hom()[:n], -j0, axis=0)
        from ._curve_ops import _checked

        return _checked(me._op_closed_from_hom(hom, new_tau, me.degree), "with_seam_at")

    def reduce_degree(self, *, tol: float | None = None) -> BSplineCurve:
        """The curve as one of degree ``degree - 1``, when that is within ``tol`` of it.

        Degree reduction of B-splines through Bezier pieces (The NURBS Book
        A5.11): each Bezier piece is reduced (eqs. 5.41-5.46, with its error
        bound), the reduced pieces are joined and each interior knot is
        removed once more than degree elevation adds (Tiller's A5.8), the
        removal errors accumulated on every knot span they touch.  So each
        distinct interior knot's multiplicity goes down by one (the inverse of
        :meth:`~splinecad.BSplineCurve.elevate_degree`) and the continuity
        ``C^(p - s)`` at a knot of multiplicity s is kept.  A simple knot
        disappears: a curve with simple knots reduces only where its pieces
        are, within ``tol``, one polynomial of degree p - 1 -- refine its
        knots first (``refine(interior knots)``) to reduce piece by piece at
        one order of continuity less.

        Parameters
        ----------
        tol : float, optional
            The largest deviation allowed, relative to the curve's size, as in
            :meth:`~splinecad.BSplineCurve.remove_knot` (default 1e-12); it
            bounds the bound the algorithm accumulates (an upper bound of the
            true deviation), measured on the homogeneous control points about
            the control polygon's centre (for a rational curve with The NURBS
            Book's weighted tolerance).

        Raises
        ------
        splinecad.errors.DegreeReductionError
            When the error bound exceeds ``tol``; ``deviation`` holds it.
        splinecad.errors.DegreeError
            For a degree-1 curve (degree 0 is not a B-spline curve here).
        splinecad.errors.DomainError
            For a closed curve that would keep fewer than ``degree`` distinct
            control points (refine it first).

        Notes
        -----
        Open unclamped curves are clamped first (the result is clamped).
        A closed curve stays closed, with the same seam and domain: its
        Bezier pieces are reduced as those of ``curve.clamped()`` (opened at
        the seam), the result is closed again and its seam knot, like every
        other knot, keeps one copy less (``C^(p - m)`` at a seam of
        multiplicity m), but at least one: a simple seam knot stays (the
        seam fixes the domain; the curve is ``C^(p - 2)`` there).  The seam's
        removal error is added to the bound.
        Rational curves are reduced in homogeneous form ``(w P, w)``; a result
        with a weight <= 0 raises :class:`~splinecad.errors.WeightsError`.

        Examples
        --------
        >>> import numpy as np
        >>> from splinecad import BSplineCurve, knots
        >>> c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], [0, 0, 0, 0.5, 1, 1, 1], 2)
        >>> back = c.elevate_degree().reduce_degree(tol=1e-12)
        >>> back.degree, bool(np.allclose(back.control_points, c.control_points, atol=1e-14))
        (2, True)
        >>> from splinecad.errors import DegreeReductionError
        >>> try:
        ...     c.reduce_degree(tol=1e-6)
        ... except DegreeReductionError as exc:
        ...     print(f"{exc.deviation:.3f}")
        0.671
        >>> ring = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1], [1, 1]], 2)
        >>> same = ring.elevate_degree().reduce_degree()
        >>> same.is_periodic, same.degree, same.domain == ring.domain
        (True, 2, True)
        >>> bool(np.allclose(same.periodic_control_points, ring.periodic_control_points))
        True
        """
        from ._reduce import reduce_degree

        return reduce_degree(self._me(), tol)


def unrolled(curve: BSplineCurve, t0: float) -> BSplineCurve:
    """An open (unclamped) curve equal to the closed ``curve`` on ``[t0 - T, t0 + 2 T]``.

    Three periods of knots (the middle one is the curve's own, exactly, when
    ``t0`` lies in the domain), the control points repeated cyclically.
    """
    tau = curve.periodic_knots
    assert tau is not None
    n = curve.periodic_control_points.shape[0]
    p = curve.degree
    a, b = curve.domain
    period = b - a
    head = tau[:n]
    m0 = int(np.count_nonzero(head == head[0]))
    shift = math.floor((t0 - a) / period)
    parts = []
    for k in (-1, 0, 1, 2):
        part = head + k * period if k else head.copy()
        if k == 1:
            part[:m0] = tau[-1]
        parts.append(part)
    knots = np.concatenate(parts[:3] + [parts[3][:m0]])
    if shift:
        knots = knots + shift * period
    n3 = 3 * n
    idx = np.arange(n3 + p) % n
    flat = _knots.periodic_extension(knots, p, n3)
    hom = curve._op_hom()[:n][idx]
    return curve._op_from_hom(np.array(hom), flat, p)


def _open_segment(curve: BSplineCurve, x0: float, x1: float) -> BSplineCurve:
    """The clamped piece of an open curve on ``[x0, x1]`` (inside its domain)."""
    from ._curve_ops import _checked

    p = curve.degree
    hom, k = curve._op_hom(), np.asarray(curve.knots)
    for x, name in ((x0, "t0"), (x1, "t1")):
        s = int(np.count_nonzero(k == x))
        if s < p:
            if s == 0:
                _knots.check_gaps(np.sort(np.append(k, x)), f"knots after inserting {name}")
            hom, k = _ops.insert_knot(hom, k, p, x, p - s)
    # from the (p + 1)-th last copy of x0 on (that knot set to x0), as clamped() does
    s0 = int(np.count_nonzero(k == x0))
    start = int(np.searchsorted(k, x0, side="left")) + s0 - 1 - p
    hom, k = hom[start:], k[start:].copy()
    k[0] = x0
    n_keep = int(np.searchsorted(k, x1, side="left"))  # control points before the first x1
    hom, k = hom[:n_keep], k[: n_keep + p + 1].copy()
    k[-1] = x1
    if hom.shape[0] < p + 1:
        raise SplineError(f"segment [{fmt(x0)}, {fmt(x1)}] would have too few control points")
    return _checked(curve._op_from_hom(np.array(hom), k, p), "segment")
