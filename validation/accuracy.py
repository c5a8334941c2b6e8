"""Evaluation accuracy against exact arithmetic: the referee, the natural scales, the verdict.

Used by ``benchmarks/bench_accuracy.py`` (the accuracy table: splinecad vs
OCCT vs exact on the shared STEP corpus and the battery) and by the tests.

* **Referee** (:func:`exact_local`): the same float64 data (knots, control
  points, weights) taken as exact rationals; the span's differenced control
  points (The NURBS Book eq. 3.8) and de Boor's algorithm on them, the
  quotient rule for NURBS, all in :class:`fractions.Fraction`.  Only the span
  that the evaluation uses (right or left limit at a knot) is touched, so a
  point costs O(p^2) rational operations whatever the curve's size.
* **Natural scale** (:func:`natural_scales`): what rounding of D^k is
  proportional to -- the magnitude of the span's differenced control points
  carried through the k-th derivative's knot factors
  ``(p-k+1) / (t_{i+p+1} - t_{i+k})`` (a first-order bound on how one
  rounding per difference propagates; for a NURBS curve the quotient-rule
  bound built from the homogeneous differences, divided by the span's
  smallest weight).  Not the curve's size: next to a short span D^k grows
  like ``1 / h^k``, and so does its rounding; and not the size of D^k's own
  differenced control points either, which can be far smaller than the
  rounding every differencing evaluator (OCCT's included) commits when the
  differences cancel.
* **Verdict** (:func:`compare`): splinecad's error at a point is acceptable
  when it is at most ``FACTOR`` times OCCT's error there or at most
  ``FLOOR_ULPS`` units of ``2^-52`` of the natural scale (two correct
  float evaluations differ by a few such units).

Examples
--------
>>> from splinecad import BSplineCurve
>>> c = BSplineCurve([[0.0], [1.0], [3.0]], [0, 0, 0, 1, 1, 1], 2)
>>> [float(v[0]) for v in exact_local(c, 0.5, 2)]
[1.25, 3.0, 2.0]
>>> natural_scales(c, 0.5, 2).tolist()
[3.0, 4.0, 6.0]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from math import comb
from typing import Any

import numpy as np

from splinecad import BSplineCurve

#: splinecad may be this many times farther from the exact value than OCCT.
FACTOR = 2.0
#: ... or this many units of 2^-52 of the derivative's natural scale.
FLOOR_ULPS = 4.0
EPS = 2.0 ** -52


def _span(curve: BSplineCurve, u: float, side: str) -> int:
    """Knot index s of the span evaluated at u: t_s <= u < t_{s+1} (right) or
    t_s < u <= t_{s+1} (left), clipped to the domain's first/last non-empty span."""
    k = np.asarray(curve.knots)
    p = curve.degree
    n = curve.n_control
    spans = [s for s in range(p, n) if k[s] < k[s + 1]]
    a, b = curve.domain
    left = side == "left" and u > a or u >= b
    for s in spans:
        if (left and k[s] < u <= k[s + 1]) or (not left and k[s] <= u < k[s + 1]):
            return s
    return spans[0] if u <= a else spans[-1]


def _local(curve: BSplineCurve, s: int) -> tuple[list[Fraction], list[list[Fraction]], int]:
    p = curve.degree
    kn = [Fraction(float(x)) for x in curve.knots[s - p: s + p + 1]]
    ctrl = curve.control_points[s - p: s + 1]
    if curve.weights is None:
        pts = [[Fraction(float(x)) for x in row] for row in ctrl]
    else:
        w = curve.weights[s - p: s + 1]
        pts = [[Fraction(float(x)) * Fraction(float(wi)) for x in row] + [Fraction(float(wi))]
               for row, wi in zip(ctrl, w, strict=True)]
    return kn, pts, p


def _differences(kn: list[Fraction], pts: list[list[Fraction]], p: int,
                 n: int) -> list[list[list[Fraction]]]:
    """pk[k][r] for k <= min(n, p): the span's differenced control points (local knots
    kn = t_{s-p} .. t_{s+p}, so t_{s-p+j} is kn[j])."""
    out = [pts]
    for k in range(1, min(n, p) + 1):
        prev = out[-1]
        row = []
        for r in range(p - k + 1):
            dt = kn[p + r + 1] - kn[r + k]
            row.append([(p - k + 1) * (hi - lo) / dt for lo, hi in zip(prev[r], prev[r + 1],
                                                                        strict=True)])
        out.append(row)
    return out


def _basis(kn: list[Fraction], p: int, q: int, x: Fraction) -> list[Fraction]:
    """N_{s-q+r, q}(x), r = 0..q, on the span [kn[p], kn[p+1]] (Cox-de Boor, A2.2)."""
    nv = [Fraction(1)]
    for j in range(1, q + 1):
        left = [x - kn[p + 1 - i] for i in range(j + 1)]
        right = [kn[p + i] - x for i in range(j + 1)]
        saved = Fraction(0)
        new = []
        for r in range(j):
            temp = nv[r] / (right[r + 1] + left[j - r])
            new.append(saved + right[r + 1] * temp)
            saved = left[j - r] * temp
        new.append(saved)
        nv = new
    return nv


def exact_local(curve: BSplineCurve, u: float, n: int, side: str = "right") -> list[list[Any]]:
    """D0..Dn of ``curve`` at ``u`` in exact rational arithmetic: ``(n + 1) x dim`` Fractions.

    ``u`` must lie in the domain (closed curves: in one period, the seam as
    splinecad reads it); ``side`` picks the limit at a knot as
    :meth:`~splinecad.BSplineCurve.derivatives` does.
    """
    s = _span(curve, float(u), side)
    kn, pts, p = _local(curve, s)
    pk = _differences(kn, pts, p, n)
    x = Fraction(float(u))
    dim = curve.dim
    cols = len(pts[0])
    hom = []
    for k in range(n + 1):
        if k > p:
            hom.append([Fraction(0)] * cols)
            continue
        nv = _basis(kn, p, p - k, x)
        hom.append([sum((nv[r] * pk[k][r][c] for r in range(p - k + 1)), Fraction(0))
                    for c in range(cols)])
    if curve.weights is None:
        return hom
    out: list[list[Any]] = []
    for k in range(n + 1):
        v = hom[k][:dim]
        for i in range(1, min(k, p) + 1):
            v = [a - comb(k, i) * hom[i][dim] * b for a, b in zip(v, out[k - i], strict=True)]
        out.append([a / hom[0][dim] for a in v])
    return out


def natural_scales(curve: BSplineCurve, u: float, n: int, side: str = "right") -> np.ndarray:
    """The natural scale S_k of D^k (k = 0..n) at ``u``: see the module docstring.

    The first-order bound on how rounding propagates through the span's
    differences: with ``B_0 = |P_r|`` and
    ``B_k,r = (p - k + 1) (B_{k-1,r} + B_{k-1,r+1}) / (t_{s+r+1} - t_{s-p+r+k})``,
    except that first differences of the (exact) control points count with
    their own size ``|P^(1)_r|`` (a difference of two floats is rounded
    relative to itself).  For a NURBS curve the homogeneous points
    ``(P_r - P_0) w_r`` are products, rounded relative to themselves, so their
    differences propagate from order 0; the weights are exact data; the
    quotient rule then gives ``S_k = (A_k + sum_i binom(k, i) W_i S_{k-i}) / min w``.
    Computed with coordinates, weights and knots divided by powers of two
    (exactly; S_k is homogeneous in each), so it is finite wherever the data are.
    """
    s = _span(curve, float(u), side)
    p = curve.degree
    kn = np.asarray(curve.knots[s - p: s + p + 1], dtype=float)
    ctrl = np.asarray(curve.control_points[s - p: s + 1], dtype=float)
    ca = math.frexp(float(np.abs(ctrl).max()))[1]
    ka = math.frexp(float(np.abs(kn).max()))[1]
    ctrl = np.ldexp(ctrl, -ca)
    kn = np.ldexp(kn, -ka)
    out = np.zeros(n + 1)
    out[0] = float(np.abs(ctrl).max())

    def propagate(b0: np.ndarray, exact_first: np.ndarray | None) -> list[float]:
        """max_r B_k,r for k = 0..min(n, p) from per-point magnitudes b0 (rows)."""
        sizes = [float(b0.max())]
        cur = b0
        for k in range(1, min(n, p) + 1):
            dt = np.array([kn[p + r + 1] - kn[r + k] for r in range(p - k + 1)])
            if k == 1 and exact_first is not None:
                cur = p * np.abs(np.diff(exact_first, axis=0)) / dt[:, None]
            else:
                cur = (p - k + 1) * (cur[1:] + cur[:-1]) / dt[:, None]
            sizes.append(float(cur.max()))
        return sizes + [0.0] * (n + 1 - len(sizes))

    if curve.weights is None:
        out[1:] = propagate(np.abs(ctrl), ctrl)[1:]
    else:
        w = np.asarray(curve.weights[s - p: s + 1], dtype=float)
        w = np.ldexp(w, -math.frexp(float(w.max()))[1])
        rel_pts = ctrl - ctrl[0]
        a_k = propagate(np.abs(rel_pts * w[:, None]), None)
        w_k = propagate(w[:, None], w[:, None])
        wmin = float(w.min())
        rel = [float(np.abs(rel_pts).max())]
        for k in range(1, n + 1):
            acc = a_k[k] + sum(comb(k, i) * w_k[i] * rel[k - i] for i in range(1, k + 1))
            rel.append(acc / wmin if wmin > 0 else math.inf)
        out[1:] = rel[1:]
    return np.array([_ldexp(float(v), ca - ka * k) for k, v in enumerate(out)])


def _ldexp(v: float, e: int) -> float:
    """v 2^e, inf where that overflows (math.ldexp raises instead)."""
    if not math.isfinite(v):
        return v
    try:
        return math.ldexp(v, e)
    except OverflowError:
        return math.inf


def sample_parameters(curve: BSplineCurve, rng: np.random.Generator, per_span: int = 2,
                      max_spans: int = 12, near: Sequence[int] = (1, 3)
                      ) -> list[tuple[float, str]]:
    """(parameter, side) pairs covering a curve the way accuracy is at risk.

    Every distinct knot in the domain from both sides; random parameters in
    up to ``max_spans`` spans (the shortest ones and their neighbours first:
    short spans next to long ones are where rounding is amplified); and
    parameters ``near`` ulps inside each end of those spans.
    """
    a, b = curve.domain
    k = np.asarray(curve.knots)
    dist = np.unique(k[(k >= a) & (k <= b)])
    out: list[tuple[float, str]] = []
    for x in dist:
        if x > a:
            out.append((float(x), "left"))
        if x < b:
            out.append((float(x), "right"))
    widths = np.diff(dist)
    order = list(np.argsort(widths, kind="stable"))
    chosen: list[int] = []
    for i in order:
        for j in (i, i - 1, i + 1):
            if 0 <= j < widths.size and j not in chosen:
                chosen.append(int(j))
        if len(chosen) >= max_spans:
            break
    for i in chosen[:max_spans]:
        lo, hi = float(dist[i]), float(dist[i + 1])
        for x in rng.uniform(lo, hi, per_span):
            out.append((float(x), "right"))
        for m in near:
            x0, x1 = lo, hi
            for _ in range(m):
                x0 = float(np.nextafter(x0, hi))
                x1 = float(np.nextafter(x1, lo))
            out.append((x0, "right"))
            out.append((x1, "left"))
    if curve.is_periodic:  # the seam as the right limit at a, never u = b from the right
        out = [(x, s) for x, s in out if not (x == b and s == "right")]
    return out


@dataclass
class Tally:
    """Worst figures per derivative order over many points."""

    orders: int
    ratio: list[float] = field(default_factory=list)  # worst err_ours / max(err_occt, floor)
    ours_ulps: list[float] = field(default_factory=list)  # worst err_ours / (eps S_k)
    occt_ulps: list[float] = field(default_factory=list)
    worst: list[Any] = field(default_factory=list)  # where the worst ratio was seen
    points: int = 0
    failures: list[Any] = field(default_factory=list)
    no_occt: int = 0  # evaluations OCCT could not take (compared with the floor only)
    #: worst |ours - exact| (Euclidean) / validation.tolerance.derivative_bounds: the
    #: checks' condition-aware tolerance (<= 1: within what the checks allow)
    bound_ratio: list[float] = field(default_factory=list)

    def __post_init__(self) -> None:
        z = [0.0] * (self.orders + 1)
        self.ratio, self.ours_ulps, self.occt_ulps = list(z), list(z), list(z)
        self.worst = [None] * (self.orders + 1)
        self.bound_ratio = [0.0] * (self.orders + 1)


def _err(value: float, exact: Fraction) -> float:
    if not np.isfinite(value):
        return float("inf")
    return float(abs(Fraction(float(value)) - exact))


def compare(curve: BSplineCurve, params: list[tuple[float, str]], n: int, tally: Tally,
            label: str = "", occt: bool = True, evaluate: Callable[..., Any] | None = None
            ) -> None:
    """Add splinecad's (and OCCT's) error against the exact value at ``params`` to ``tally``.

    ``evaluate(t, n, side)`` replaces ``curve.derivatives`` as "ours" (to
    measure another evaluation form of the same curve).
    """
    by_side: dict[str, list[float]] = {"right": [], "left": []}
    for x, s in params:
        by_side[s].append(x)
    for side, xs in by_side.items():
        if not xs:
            continue
        t = np.array(xs)
        ours = (curve.derivatives(t, n, side=side) if evaluate is None  # type: ignore[arg-type]
                else evaluate(t, n, side))
        theirs = None
        if occt:
            from splinecad.errors import SplineError
            from splinecad.occ import occ_derivatives

            try:
                theirs = occ_derivatives(curve, t, n, side=side)  # type: ignore[arg-type]
            except SplineError:  # a curve OCCT cannot hold (dimension, multiplicity)
                tally.no_occt += 1
        points = None
        if evaluate is None and side == "right":  # the points-only path too
            points = curve(t)
        from splinecad.validation.tolerance import derivative_bounds

        bounds = derivative_bounds(curve, t, n, side=side)  # type: ignore[arg-type]
        for j, x in enumerate(xs):
            ex = exact_local(curve, x, n, side)
            sc = natural_scales(curve, x, n, side)
            tally.points += 1
            for k in range(n + 1):
                e_euc = math.hypot(*(_err(ours[j, k, c], ex[k][c]) for c in range(curve.dim)))
                if bounds[j, k] > 0:
                    tally.bound_ratio[k] = max(tally.bound_ratio[k], e_euc / bounds[j, k])
                elif e_euc > 0:
                    tally.bound_ratio[k] = math.inf
                e_s = max(_err(ours[j, k, c], ex[k][c]) for c in range(curve.dim))
                if k == 0 and points is not None:
                    e_s = max(e_s, max(_err(points[j, c], ex[0][c]) for c in range(curve.dim)))
                e_o = (max(_err(theirs[j, k, c], ex[k][c]) for c in range(curve.dim))
                       if theirs is not None else 0.0)
                floor = FLOOR_ULPS * EPS * sc[k]
                unit = EPS * sc[k]
                ratio = e_s / max(e_o, floor) if e_s > 0 else 0.0
                if unit > 0:
                    tally.ours_ulps[k] = max(tally.ours_ulps[k], e_s / unit)
                    tally.occt_ulps[k] = max(tally.occt_ulps[k], e_o / unit)
                if ratio > tally.ratio[k]:
                    tally.ratio[k] = ratio
                    tally.worst[k] = (label, x, side)
                if ratio > FACTOR or not np.isfinite(ratio):
                    tally.failures.append((label, x, side, k, e_s, e_o, sc[k]))
