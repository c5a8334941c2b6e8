"""Degree reduction of B-spline curves through Bezier pieces (The NURBS Book A5.11).

The curve (clamped, degree p) is cut into its Bezier pieces (every interior
knot inserted up to multiplicity p).  Each piece is reduced to degree
``p - 1`` by the book's eqs. 5.41-5.46: with ``alpha_i = i / p``, the new
points ``Q_i`` solve the degree-elevation relations
``P_i = alpha_i Q_(i-1) + (1 - alpha_i) Q_i`` from both ends,

* p even, ``r = (p - 2) / 2``: forward for ``i <= r``, backward above; the
  relation left out gives the bound ``|P_(r+1) - (Q_r + Q_(r+1)) / 2|``;
* p odd, ``r = (p - 1) / 2``: ``Q_r`` from both sides (``Q_r^L``,
  ``Q_r^R``) averaged; bound ``(1 - alpha_r) |Q_r^L - Q_r^R| / 2``

(the difference of the two curves is that mismatch times a Bernstein
polynomial, or a difference of two, which are at most 1).  The reduced
pieces share their end points, so they form a degree ``p - 1`` curve with
every interior knot at multiplicity ``p - 1`` (``p`` where the curve jumps).
Then each interior knot of multiplicity s is removed down to ``s - 1``
(Tiller's A5.8, :func:`splinecad._removal.tiller`), and each removal step's
deviation is added to the error of every knot span the modified control
points reach, as A5.11 accumulates its error vector per knot.  The result's
error bound is the largest span error: the curve is within it of the input.

Everything is computed in extended precision (``numpy.longdouble``) on the
homogeneous control points ``(w (P - c), w)`` about the control polygon's
centre c, in units of the curve's size, with The NURBS Book's weighted
tolerance for rational curves -- the conventions of
:mod:`splinecad._removal`, so ``tol`` means the same in
:meth:`~splinecad.BSplineCurve.remove_knot` and
:meth:`~splinecad.BSplineCurve.reduce_degree`.

Examples
--------
>>> import numpy as np
>>> from splinecad import BSplineCurve, knots
>>> c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], knots.clamped_uniform(4, 3), 3)
>>> res = reduction(c.elevate_degree())
>>> bool(res.bound < 1e-14), res.knots.tolist()
(True, [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0])
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np
from numpy.typing import NDArray

from . import knots as _knots
from ._inputs import fmt
from ._removal import _centred, _measure, _uncentred, check_tol, tiller
from .errors import DegreeError, DegreeReductionError, DomainError, WeightsError

if TYPE_CHECKING:
    from .bspline import BSplineCurve

FloatArray = NDArray[np.float64]
Wide = NDArray[np.longdouble]


@dataclass(frozen=True)
class Reduction:
    """A degree reduction: the new curve's arrays and the error bound of every span.

    ``hom`` are the reduced curve's homogeneous control points in the input
    curve's own form (``(w P, w)``, float64), ``knots`` its flat knots,
    ``breaks`` the input's distinct knots and ``span_bounds[j]`` the error
    bound (relative to the size) on ``[breaks[j], breaks[j + 1]]``.
    """

    hom: FloatArray
    knots: FloatArray
    breaks: FloatArray
    span_bounds: FloatArray

    @property
    def bound(self) -> float:
        """The largest span bound: the reduced curve is within it of the input."""
        return float(self.span_bounds.max(initial=0.0))


def _insert_wide(hom: Wide, kn: Wide, p: int, x: np.longdouble, times: int) -> tuple[Wide, Wide]:
    """Boehm's insertion (A5.1) in the arrays' own precision."""
    for _ in range(times):
        n = hom.shape[0]
        k = int(np.searchsorted(kn, x, side="right")) - 1
        s = int(np.count_nonzero(kn == x))
        new = np.empty((n + 1, hom.shape[1]), dtype=hom.dtype)
        new[: k - p + 1] = hom[: k - p + 1]
        new[k - s + 1:] = hom[k - s:]
        i = np.arange(k - p + 1, k - s + 1)
        alpha = (x - kn[i]) / (kn[i + p] - kn[i])
        new[i] = alpha[:, None] * hom[i] + (1 - alpha)[:, None] * hom[i - 1]
        hom, kn = new, np.insert(kn, k + 1, x)
    return hom, kn


def _pieces(hom: Wide, kn: Wide, p: int) -> tuple[list[Wide], FloatArray, NDArray[np.intp]]:
    """The Bezier pieces of a clamped curve, its distinct knots and their multiplicities."""
    breaks, mults = _knots.multiplicities(np.asarray(kn, dtype=np.float64))
    for x, m in zip(breaks[1:-1], mults[1:-1]):
        if m < p:
            hom, kn = _insert_wide(hom, kn, p, np.longdouble(x), p - int(m))
    pieces = []
    for x in breaks[:-1]:
        last = int(np.searchsorted(kn, np.longdouble(x), side="right")) - 1
        pieces.append(hom[last - p: last + 1])
    return pieces, breaks, mults


def reduce_bezier(points: Wide, measure: Callable[[FloatArray], float]) -> tuple[Wide, float]:
    """A Bezier piece of degree p as one of degree p - 1, and the error bound (eqs. 5.41-5.46).

    Examples
    --------
    >>> import numpy as np
    >>> line = np.array([[0.0], [1.0], [2.0], [3.0]])          # a line as a cubic
    >>> q, err = reduce_bezier(line, lambda v: float(abs(v[0])))
    >>> q[:, 0].tolist(), err < 1e-15
    ([0.0, 1.5, 3.0], True)
    """
    P = points
    p = P.shape[0] - 1
    ph = p - 1
    Q = np.empty((p, P.shape[1]), dtype=P.dtype)
    Q[0] = P[0]
    Q[ph] = P[p]

    def alpha(i: int) -> float:
        return i / p

    if p % 2 == 0:
        r = (p - 2) // 2
        for i in range(1, r + 1):
            Q[i] = (P[i] - alpha(i) * Q[i - 1]) / (1 - alpha(i))
        for i in range(p - 2, r, -1):
            Q[i] = (P[i + 1] - (1 - alpha(i + 1)) * Q[i + 1]) / alpha(i + 1)
        err = measure(P[r + 1] - 0.5 * (Q[r] + Q[r + 1]))
        return Q, err
    r = (p - 1) // 2
    for i in range(1, r):
        Q[i] = (P[i] - alpha(i) * Q[i - 1]) / (1 - alpha(i))
    for i in range(p - 2, r, -1):
        Q[i] = (P[i + 1] - (1 - alpha(i + 1)) * Q[i + 1]) / alpha(i + 1)
    left = (P[r] - alpha(r) * Q[r - 1]) / (1 - alpha(r))
    right = (P[r + 1] - (1 - alpha(r + 1)) * Q[r + 1]) / alpha(r + 1)
    Q[r] = 0.5 * (left + right)
    err = measure(0.5 * (1 - alpha(r)) * (left - right))
    return Q, err


def reduction(curve: BSplineCurve) -> Reduction:
    """Reduce a clamped open curve of degree >= 2 by one degree (no tolerance test)."""
    p = curve.degree
    ph = p - 1
    wide = np.longdouble
    hom = _centred(curve, None).astype(wide)
    kn = np.asarray(curve.knots).astype(wide)
    measure = _measure(curve)
    pieces, breaks, mults = _pieces(hom, kn, p)
    span = np.zeros(breaks.size - 1)
    reduced = []
    for j, piece in enumerate(pieces):
        q, err = reduce_bezier(piece, measure)
        span[j] = err
        reduced.append(q)
    # the reduced pieces joined: multiplicity ph at a shared end, ph + 1 where the curve jumps
    rows = [reduced[0]]
    flat = [np.full(ph + 1, breaks[0])]
    for j in range(1, len(reduced)):
        jump = int(mults[j]) == p + 1
        rows.append(reduced[j] if jump else reduced[j][1:])
        flat.append(np.full(ph + 1 if jump else ph, breaks[j]))
    flat.append(np.full(ph + 1, breaks[-1]))
    pts = np.concatenate(rows).astype(wide)
    knots_w = np.concatenate(flat).astype(wide)
    # each interior knot of multiplicity s goes down to s - 1
    for j in range(1, breaks.size - 1):
        m = int(mults[j])
        times = p - m if m <= p else 0
        if times <= 0:
            continue
        x = wide(breaks[j])
        s = int(np.count_nonzero(knots_w == x))
        r = int(np.flatnonzero(knots_w == x)[-1])
        t, devs, new_k, new_p, _ = tiller(cast(FloatArray, knots_w), cast(FloatArray, pts), ph, r,
                                          s, times, math.inf, measure)
        last = knots_w.size - 1
        for step, dev in enumerate(devs):
            lo = float(knots_w[max(r - ph - step, 0)])
            hi = float(knots_w[min(r - s + step + ph + 1, last)])
            span[(breaks[:-1] < hi) & (breaks[1:] > lo)] += dev
        knots_w, pts = np.asarray(new_k), np.asarray(new_p)
    out = np.asarray(_uncentred(curve, np.asarray(pts, dtype=np.float64)), dtype=np.float64)
    return Reduction(out, np.asarray(knots_w, dtype=np.float64), breaks, span)


def reduce_degree(curve: BSplineCurve, tol: float | None) -> BSplineCurve:
    """See :meth:`splinecad.BSplineCurve.reduce_degree`."""
    from ._curve_ops import _checked

    t = check_tol(tol)
    p = curve.degree
    if p < 2:
        raise DegreeError(
            "reduce_degree of a degree-1 curve would give degree 0, which BSplineCurve does"
            " not represent"
        )
    if curve.is_periodic:
        return _reduce_closed(curve, t)
    base = curve if curve.is_clamped else curve.clamped()
    res = reduction(base)
    if not res.bound <= t:
        j = int(np.argmax(res.span_bounds))
        raise _too_far(p, t, res.bound, f"on the span [{fmt(res.breaks[j])},"
                                        f" {fmt(res.breaks[j + 1])}]")
    _check_weights(base, res.hom)
    return _checked(base._from_hom(res.hom, res.knots, p - 1), "reduce_degree")


def _too_far(p: int, t: float, bound: float, where: str) -> DegreeReductionError:
    return DegreeReductionError(
        f"reduce_degree(tol={fmt(t)}): the degree-{p} curve is not within tol of a"
        f" degree-{p - 1} curve on its knots (each interior multiplicity one less): the"
        f" error bound reaches {bound:.3e} of its size {where}; pass a larger tol, or"
        " refine() the curve at its interior knots first to reduce it piece by piece",
        deviation=bound, tol=t)


def _check_weights(base: BSplineCurve, hom: FloatArray) -> None:
    if base.weights is not None:
        w = hom[:, -1]
        if not (w > 0).all():
            i = int(np.argmax(~(w > 0)))
            raise WeightsError(
                f"reduce_degree would give weights[{i}] = {fmt(w[i])} <= 0 (the homogeneous"
                " reduction of this rational curve leaves the positive weights)"
            )


def closed_reduction(curve: BSplineCurve) -> tuple[BSplineCurve, float, float, float]:
    """A closed curve of degree p >= 2 reduced by one: (curve, bound, pieces' bound, seam's).

    The curve opened at its seam (:meth:`~splinecad.BSplineCurve.clamped`) is
    reduced as an open curve (its Bezier pieces are the closed curve's), the
    result closed again with the seam at multiplicity ``p - 1`` (C0: its two
    end points are one control point, their midpoint), and the seam removed
    once more than elevation adds, down to its multiplicity less one (Tiller's
    A5.8 on the closed curve, :func:`splinecad._removal.removal`), but never
    below one copy: the seam fixes the domain, so a simple seam knot stays.  The bound
    is the open reduction's plus the seam removals' deviations (the triangle
    inequality), relative to the size, as for an open curve.
    """
    from ._removal import _rebuild, removal

    p = curve.degree
    q = p - 1
    tau = curve.periodic_knots
    assert tau is not None
    a, b = float(tau[0]), float(tau[-1])
    m0 = int(np.count_nonzero(tau == tau[0]))  # the seam's multiplicity
    base = curve.clamped()  # opened at the seam: the same Bezier pieces
    res = reduction(base)
    _check_weights(base, res.hom)
    hom = np.array(res.hom)
    n = hom.shape[0] - 1  # the first and last control points become one
    # the seam keeps one copy less, but at least one: a closed curve's seam is a knot
    # (it fixes the domain), so a simple seam stays simple (one order less smooth there)
    times = q - max(m0 - 1, 1)
    if n - times < q + 1:
        raise DomainError(
            f"reduce_degree of this closed curve would leave {n - times} distinct control"
            f" points for"
            f" degree {q}, which needs at least {q + 1} (each knot loses one copy, a simple"
            " knot disappears): refine() the curve at its knots first, or reduce"
            " curve.clamped()"
        )
    seam = 0.5 * (hom[0] + hom[-1])
    cyc = np.roll(np.vstack([seam, hom[1:-1]]), q - 1, axis=0)  # the seam point is index q - 1
    inner = res.knots[q + 1: res.knots.size - q - 1]
    tau_c = np.concatenate([np.full(q, a), inner, np.full(q, b)])
    closed = base._closed_from_hom(cyc, tau_c, q)
    seam_dev = 0.0
    if times > 0:
        rem = removal(closed, a, times, math.inf)
        if rem.removed < times:
            raise DomainError(
                f"reduce_degree: the closed curve's seam cannot be brought back from"
                f" multiplicity {q} to {q - times} (removed {rem.removed} of {times} times)"
            )
        seam_dev = float(sum(rem.deviations))
        closed = _rebuild(closed, a, rem, times)
    # the two ends were one point rounded twice: half their mismatch moves each
    red = base._from_hom(hom, res.knots, q)
    ends = _centred(red, np.array([0, hom.shape[0] - 1]))
    gap = _measure(red)(0.5 * (ends[1] - ends[0]))
    return closed, res.bound + seam_dev + gap, res.bound, seam_dev + gap


def _reduce_closed(curve: BSplineCurve, t: float) -> BSplineCurve:
    from ._curve_ops import _checked

    p = curve.degree
    closed, bound, pieces, seam = closed_reduction(curve)
    if not bound <= t:
        where = (f"(the Bezier pieces {pieces:.3e}, the seam's continuity {seam:.3e}:"
                 " the closed curve keeps one order of continuity less at its seam)")
        raise _too_far(p, t, bound, where)
    return _checked(closed, "reduce_degree")
