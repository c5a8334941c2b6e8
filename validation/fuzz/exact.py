"""The fuzz referee: 256-bit evaluation of the same curve, with a conditioning bound.

Every float of the curve (knots, control points, weights, the parameter) is
taken exactly into 256-bit binary floating point (MPFR through gmpy2, or mpmath
when gmpy2 is missing: the same arithmetic); the curve's derivatives come from the
differenced control points (The NURBS Book, eq. 3.8) evaluated by de Boor's
algorithm, and for NURBS from the homogeneous curve and the quotient rule
(A4.2).  Next to each exact value this module computes the rounding error that
a backward-stable float64 algorithm may make on it, from the *magnitudes* that
algorithm must combine (never from a tuned tolerance):

* order 0: the active control points (for NURBS: the homogeneous points
  about the span's centre, divided by the weight at u, plus the active
  control points themselves, which any choice of origin must round);
* order k >= 1: the exact k-th differenced control points of the span, and
  the (j < k)-th ones carried up by the exact differencing factors
  ``(p - l + 1) / (u_{i+p+1} - u_{i+l})``: a rounding of the j-th
  differences is amplified exactly that much (j >= 1 for polynomial curves,
  whose first differences of float data are exact to one rounding; j >= 0 for
  NURBS, whose homogeneous points ``w (P - O)`` are rounded products);
* NURBS: the quotient rule's terms ``binom(k, i) |w^(i)| / w * |C^(k-i)|``.

The bound is ``gamma * magnitude`` with ``gamma = n_ops * eps`` counting the
rounded operations on the longest path (de Boor levels, differencing levels,
quotient-rule terms: ``n_ops = 6 (p + 1) + 4 k + 8``, Higham's first-order
gamma_n), plus ``n_ops`` times the smallest subnormal amplified by the
differencing factors (each rounding of an intermediate result in the subnormal
range may lose up to that much, whatever its relative size).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb
from typing import Any

import numpy as np

from splinecad import BSplineCurve

try:  # MPFR through gmpy2: the same 256-bit arithmetic as mpmath's, several times faster
    import gmpy2

    _GCTX = gmpy2.context(gmpy2.get_context(), precision=256)
    gmpy2.set_context(_GCTX)
    MPF: Any = gmpy2.mpfr
    floor: Any = gmpy2.floor
    acos: Any = gmpy2.acos

    def _precision(bits: int) -> Any:
        return gmpy2.context(gmpy2.get_context(), precision=bits)
except ImportError:  # pragma: no cover - gmpy2 is in the test extra
    import mpmath

    _CTX = mpmath.MPContext()
    _CTX.prec = 256
    MPF = _CTX.mpf
    floor = _CTX.floor
    acos = _CTX.acos

    def _precision(bits: int) -> Any:
        return _CTX.workprec(bits)
MPF_TYPE = type(MPF(0))
EPS = 2.0 ** -53
TINY_SUB = 2.0 ** -1074
FMAX = MPF(np.finfo(np.float64).max)


@dataclass
class Reference:
    """Exact derivatives ``value[k][c]`` and their float64 error bounds ``bound[k][c]``."""

    value: list[list[Any]]
    bound: list[list[Any]]
    gamma: float = EPS


def _span(knots: list[Any], p: int, n: int, u: Any, side: str) -> int:
    """The span index the curve uses: right limits, left at the domain end (and for side=left)."""
    a, b = knots[p], knots[n]
    left = side == "left" or u >= b
    if u <= a:
        left = False
    if left:
        for i in range(p, n):
            if knots[i] < u <= knots[i + 1]:
                return i
        return n - 1
    for i in range(n - 1, p - 1, -1):
        if knots[i] <= u < knots[i + 1]:
            return i
    return p


def _de_boor(kn: list[Any], pts: list[list[Any]], q: int, s: int, u: Any) -> list[Any]:
    """de Boor on the active points ``pts`` (q + 1 of them) of span s of knots ``kn``."""
    d = [row[:] for row in pts]
    for r in range(1, q + 1):
        for j in range(q, r - 1, -1):
            i = j + s - q
            den = kn[i + q - r + 1] - kn[i]
            al = (u - kn[i]) / den if den else MPF(0)
            # the convex form is exact at al = 0 and al = 1: x + al (y - x) loses a y that
            # is more than 2^-256 below x (weights 1e129 and 1e-156: the value at the knot)
            d[j] = [(1 - al) * x + al * y for x, y in zip(d[j - 1], d[j])]
    return d[q]


def _absmax(rows: list[list[Any]], dim: int) -> list[Any]:
    return [max((abs(r[c]) for r in rows), default=MPF(0)) for c in range(dim)]


def _derivative_levels(kn: list[Any], pts: list[list[Any]], p: int, s: int, u: Any, n: int,
                       level0: bool) -> tuple[list[list[Any]], list[list[Any]], list[Any]]:
    """Values D^k, propagated magnitudes E_k (per coordinate) and amplifications F_k.

    ``E_0 = |P|``; ``E_1 = |Q1|`` for float data (``level0`` False: exact
    differences rounded once) or ``max(|Q1|, 2 f_1 E_0)`` (``level0``: the
    points themselves are rounded); ``E_k = max(|Qk|, 2 f_k E_(k-1))``.
    ``F_k`` is the product of the factors ``max(1, 2 f_l)``.
    """
    dim = len(pts[0])
    active = pts  # rows s-p..s
    values: list[list[Any]] = []
    mags: list[list[Any]] = []
    amps: list[Any] = []
    mag = _absmax(active, dim)
    amp = MPF(1)
    for k in range(n + 1):
        q = p - k
        if q < 0:
            values.append([MPF(0)] * dim)
            mags.append([MPF(0)] * dim)
            amps.append(MPF(0))
            continue
        sub = kn[k: len(kn) - k] if k else kn  # knots of the k-th derivative curve
        values.append(_de_boor(sub, active, q, s - k, u))
        mags.append(mag)
        amps.append(amp)
        if q == 0 or k == n:
            continue
        nxt = []
        fmax = MPF(0)
        base = s - k - q  # index (in sub) of active[0]
        for j in range(q):
            i = base + j
            den = sub[i + q + 1] - sub[i + 1]
            f = q / den if den else MPF(0)
            fmax = max(fmax, abs(f))
            nxt.append([f * (y - x) for x, y in zip(active[j], active[j + 1])])
        here = _absmax(nxt, dim)
        if k == 0 and not level0:
            mag = here
        else:
            mag = [max(h, 2 * fmax * m) for h, m in zip(here, mag)]
        amp = amp * max(MPF(1), 2 * fmax)
        active = nxt
    return values, mags, amps


def reference(curve: BSplineCurve, u: Any, n: int, side: str = "right") -> Reference:
    """Exact D^0..D^n of ``curve`` at ``u`` (inside the domain) with float64 error bounds.

    ``u`` is a float or a 256-bit number (e.g. an exactly wrapped parameter).

    For NURBS the working precision grows with the span of the weights: the
    homogeneous points ``w_i (P_i - O)`` of one span differ by the weights'
    ratio, and the quotient rule cancels them (``A' - w' C``), so with active
    weights 2^967 apart (1.5e105 next to 3.4e-186) 256 bits kept nothing of the
    smaller ones and called a derivative of 6e14 "exactly 0".  256 bits plus the
    weights' exponent range keep 256 significant bits of every term.
    """
    w = curve.weights
    if w is not None:
        ew = np.frexp(np.asarray(w, dtype=np.float64))[1]
        extra = int(ew.max() - ew.min()) if ew.size else 0
        if extra > 0:
            with _precision(256 + 2 * extra):
                return _reference(curve, u, n, side)
    return _reference(curve, u, n, side)


def _reference(curve: BSplineCurve, u: Any, n: int, side: str) -> Reference:
    kn = [MPF(float(x)) for x in curve.knots]
    p = curve.degree
    nc = curve.n_control
    uu = u if isinstance(u, MPF_TYPE) else MPF(float(u))
    s = _span(kn, p, nc, uu, side)
    ctrl = np.asarray(curve.control_points)[s - p: s + 1]
    dim = ctrl.shape[1]
    gamma = (6 * (p + 1) + 4 * n + 8) * EPS
    w = curve.weights
    if w is None:
        pts = [[MPF(float(x)) for x in row] for row in ctrl]
        vals, mags, amps = _derivative_levels(kn, pts, p, s, uu, n, level0=False)
        ops = gamma / EPS
        bound = [[gamma * m + ops * TINY_SUB * max(MPF(1), a) for m in mrow]
                 for mrow, a in zip(mags, amps)]
        return Reference(vals, bound, gamma)
    ws = [MPF(float(x)) for x in np.asarray(w)[s - p: s + 1]]
    lo = [min(MPF(float(v)) for v in ctrl[:, c]) for c in range(dim)]
    hi = [max(MPF(float(v)) for v in ctrl[:, c]) for c in range(dim)]
    origin = [(a + b) / 2 for a, b in zip(lo, hi)]
    pmax = [max(abs(a), abs(b)) for a, b in zip(lo, hi)]
    hom = [[wi * (MPF(float(x)) - o) for x, o in zip(row, origin)] + [wi]
           for row, wi in zip(ctrl, ws)]
    hv, hm, ha = _derivative_levels(kn, hom, p, s, uu, n, level0=True)
    wd = [row[dim] for row in hv]
    wm = [row[dim] for row in hm]
    w0 = wd[0]
    vals = []
    bnds: list[list[Any]] = []
    for k in range(n + 1):
        v = []
        b = []
        # the weight's derivatives above the degree are exact zeros (value and magnitude:
        # _derivative_levels), so their terms are too: the sum stops at i = p, which
        # makes D^0..D^n O(n p) instead of O(n^2) big binomials (derivatives(t, 1100) of
        # a rational line took the referee 21 s, a "hang": seed 97804 inputs 2716, 54252)
        binom = [comb(k, i) for i in range(min(k, p) + 1)]
        for c in range(dim):
            acc = hv[k][c]
            mag = hm[k][c]
            for i in range(1, min(k, p) + 1):
                acc -= binom[i] * wd[i] * vals[k - i][c]
                mag += binom[i] * (abs(wd[i]) + wm[i]) * (abs(vals[k - i][c]) + bnds[k - i][c]
                                                         / gamma)
            v.append(acc / w0)
            b.append(gamma * (mag / w0 + (pmax[c] if k == 0 else 0))
                     + gamma / EPS * TINY_SUB * max(MPF(1), ha[k]) * max(MPF(1), 1 / w0))
        vals.append(v)
        bnds.append(b)
    vals[0] = [x + o for x, o in zip(vals[0], origin)]
    return Reference(vals, bnds, gamma)


def compare(computed: np.ndarray, ref: Reference) -> tuple[str | None, float, int, int]:
    """Classify ``computed`` (shape (n + 1, dim)) against ``ref``.

    Returns ``(problem, worst ratio error / bound, order, coordinate)`` where
    problem is None, "nonfinite" (NaN or inf where the exact value is a
    finite float) or "wrong" (beyond the bound).
    """
    worst = 0.0
    where = (0, 0)
    for k, (vrow, brow) in enumerate(zip(ref.value, ref.bound)):
        for c, (v, b) in enumerate(zip(vrow, brow)):
            x = float(computed[k, c])
            representable = abs(v) <= FMAX * (1 - EPS)
            if not np.isfinite(x):
                # an infinity where the rounding the conditioning allows (b) is itself beyond
                # the float range is within that conditioning, like any finite result there
                # (below): an exactly-0 D2 of a rational line on knots 1e-307 apart whose
                # equal weights, perturbed by one ulp, give a D2 of 1e471
                if representable and not (np.isinf(x) and b > FMAX):
                    return "nonfinite", float("inf"), k, c
                if np.isnan(x):
                    return "nan-overflow", float("inf"), k, c
                # the sign of an overflow is wrong only where the conditioning decides it
                # (the bound below |v|); a bound beyond |v| leaves even the sign open
                if (x > 0) != (v > 0) and b < abs(v):
                    return "wrong", float("inf"), k, c
                continue
            # a finite result for an exact value beyond the float range is judged by its
            # error like any other: it is wrong only when the bound (the conditioning)
            # does not cover the distance (a bound beyond the float range covers any float)
            err = abs(MPF(x) - v)
            # the final rounding to float64 is always allowed
            allowed = b + abs(v) * EPS + TINY_SUB
            ratio = float(err / allowed)
            if ratio > worst:
                worst, where = ratio, (k, c)
    return ("wrong" if worst > 1.0 else None), worst, where[0], where[1]
