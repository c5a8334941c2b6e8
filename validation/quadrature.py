"""The arc-length referee: adaptive Gauss-Kronrod 7/15 of scipy's ``|C'|``, vectorized.

The battery judges :meth:`splinecad.BSplineCurve.length` (Gauss-Legendre per
span) against an independent integral: another rule (QUADPACK's ``qk15``
Gauss-Kronrod pair, as scipy's ``quad`` uses), another evaluation of the
speed (scipy's ``BSpline`` on the homogeneous control points) and its own
error estimate.  All intervals of a round are evaluated in one call (no
Python call per node, which made ``quad`` the battery's slowest part).

Intervals start as the knot spans (``C'`` may jump at a knot) and an interval
is accepted when ``|K15 - G7|`` (the error estimate of the 7-point Gauss rule,
an overestimate of the 15-point Kronrod result's error once the rule
resolves the integrand) is within its share of :data:`QUAD_REL` of the total
(or the interval is a few ulps wide; past :data:`MAX_INTERVALS` open
intervals the rest is accepted with its estimate counted in the bound).
Where the integrand's rounding stops that, the two halves of an interval
are accepted together when their sum agrees with the parent's K15 to the
rounding level (that difference, counted in the bound, is a realistic error
of the parent); ``|K15 - G7|`` alone is not trusted there, since it
underestimates the error where the rule does not resolve the integrand yet.
The result carries an error bound in three parts, each per accepted interval of half-width ``h``:

* ``quadrature``: ``|K15 - G7|`` (for halves settled at the rounding level,
  half their difference from the parent's K15), plus the summation's rounding;
* ``integrand``: ``h sum_i w_i e1(u_i)``, the integral of the rounding bound
  of ``C'`` (:func:`validation.tolerance.derivative_bounds`, D1: the span's
  differenced control points), which bounds the rounding of ``|C'|``, plus the
  referee's own Horner rounding (and, rational, the ``|P| |w'| / w`` terms);
* ``nodes``: ``h sum_i w_i |C''(v_i)| ulp(v_i)``: the nodes are rounded
  floats of the span's own parameter ``v = u - t_s`` (see :class:`_LocalSpeed`:
  at rounded ``u`` instead, a span 1e-9 wide at ``u = 3`` would only be resolved
  to ``ulp(u) / width``, 1e-7 of its length).

The nodes and weights below are QUADPACK's ``qk15`` table; tests derive them
independently (the Stieltjes polynomial of ``P_7`` and the interpolatory
weights, in mpmath) and check the rule's exactness to degree 23.

Examples
--------
>>> from splinecad import BSplineCurve
>>> c = BSplineCurve([[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 0, 0]], [0] * 4 + [1] * 4, 3)
>>> q = gk_length(c, 0.0, 1.0)
>>> bool(abs(q.value - 8 / 9) <= q.error)
True
>>> bool(q.error < 1e-13)
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from splinecad import BSplineCurve
from splinecad._scale import vector_norm

from .tolerance import derivative_bounds

FloatArray = NDArray[np.float64]

#: Kronrod abscissae on [0, 1] (the half interval), outermost first; the odd
#: entries (0.949..., 0.741..., 0.405..., 0) are the 7-point Gauss nodes.
XK = np.array([0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
               0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
               0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
               0.207784955007898467600689403773245, 0.0])
#: The 15-point Kronrod weights of those abscissae.
WK = np.array([0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
               0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
               0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
               0.204432940075298892414161999234649, 0.209482141084727828012999174891714])
#: The 7-point Gauss weights of XK[1], XK[3], XK[5], XK[7].
WG = np.array([0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
               0.381830050505118944950369775488975, 0.417959183673469387755102040816327])

NODES = np.concatenate([-XK[:-1], XK[::-1]])          # the 15 nodes on [-1, 1], increasing
WEIGHTS_K = np.concatenate([WK[:-1], WK[::-1]])
WEIGHTS_G = np.zeros(15)
WEIGHTS_G[1::2] = np.concatenate([WG[:-1], WG[::-1]])

#: The referee's relative accuracy target (of the whole integral).
QUAD_REL = 1e-14
#: Bisection rounds at most (an interval is then 2^-60 of its span).
MAX_ROUNDS = 60
#: Open intervals at most per round; beyond, the rest is accepted with its estimate.
MAX_INTERVALS = 20_000


@dataclass(frozen=True)
class Quadrature:
    """An integral with its error bound and the bound's parts (all absolute)."""

    value: float
    quadrature: float
    integrand: float
    nodes: float
    intervals: int

    @property
    def error(self) -> float:
        """The total error bound: quadrature + integrand + nodes."""
        return self.quadrature + self.integrand + self.nodes


class _LocalSpeed:
    """``|C'|`` and ``|C''|`` on each knot span in the span's own parameter ``v = u - t_s``.

    The span's homogeneous polynomial is its Taylor expansion at the span's
    start, ``H(v) = sum_j D^j H(t_s) v^j / j!``, with ``D^j H(t_s)`` from
    scipy's ``BSpline`` of the j-th derivative spline (differenced control
    points) at the float knot ``t_s``.  Nodes are placed in ``v``, so a span
    1e-9 wide at ``u = 3`` is integrated to the accuracy of its own width, not to
    ``ulp(u) / width`` as any quadrature evaluating at rounded ``u`` is.  The
    Horner evaluation's own rounding, ``gamma_(2p+2) sum_j |D^(j+1)| v^j / j!``
    (large where the monomial form cancels: high degrees), is returned with the
    speed and counted in the bound.
    """

    def __init__(self, c: BSplineCurve, starts: FloatArray) -> None:
        from scipy.interpolate import BSpline

        p = c.degree
        spline = BSpline(np.asarray(c.knots), np.asarray(c._hom), p, extrapolate=False)
        coef = []
        fact = 1.0
        for j in range(p + 1):
            if j:
                spline = _derivative(spline)
                fact *= j
            coef.append(np.asarray(spline(starts)) / fact)
        self.coef = np.stack(coef)              # (p + 1, spans, dim + 1)
        self.dim = c.dim
        self.rational = c.weights is not None
        self.p = p
        self.big = float(np.abs(c.control_points).max())

    def __call__(self, span: NDArray[np.intp], v: FloatArray
                 ) -> tuple[FloatArray, FloatArray, FloatArray]:
        p, d = self.p, self.dim
        cf = self.coef[:, span]                  # (p + 1, n, dim + 1)
        vv = v[..., None]
        h0 = np.zeros(cf.shape[1:]) if p < 0 else cf[p] * 1.0
        h1 = np.zeros(cf.shape[1:])
        h2 = np.zeros(cf.shape[1:])
        a1 = np.zeros(cf.shape[1:])
        av = np.abs(vv)
        for j in range(p - 1, -1, -1):          # Horner for H, H', H'' (and |H'| terms)
            h2 = h2 * vv + 2 * h1
            h1 = h1 * vv + h0
            h0 = h0 * vv + cf[j]
        for j in range(p, 0, -1):
            a1 = a1 * av + j * np.abs(cf[j])
        eps = float(np.finfo(float).eps)
        horner = (2 * p + 2) * eps * a1
        if not self.rational:
            return (vector_norm(h1, axis=-1), vector_norm(h2, axis=-1),
                    vector_norm(horner, axis=-1))
        w = h0[..., d:]
        pt = h0[..., :d] / w
        v1 = (h1[..., :d] - h1[..., d:] * pt) / w
        v2 = (h2[..., :d] - 2 * h1[..., d:] * v1 - h2[..., d:] * pt) / w
        # C' = (A' - w' C) / w subtracts terms of the size |P| |w'| / w
        extra = (vector_norm(horner[..., :d], axis=-1) + horner[..., d] * self.big
                 + 4 * eps * self.big * np.abs(h1[..., d])) / np.abs(w[..., 0])
        return vector_norm(v1, axis=-1), vector_norm(v2, axis=-1), extra


def _derivative(spline: Any) -> Any:
    """The derivative spline (differenced coefficients; 0 on a zero-width support).

    As scipy's ``BSpline.derivative``, which refuses knots of multiplicity
    ``degree`` (where ``C'`` jumps: the jump is kept here, each span on its own).
    """
    from scipy.interpolate import BSpline

    t, coef, k = spline.t, spline.c, spline.k
    dt = t[k + 1: -1] - t[1: -k - 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        fac = np.where(dt > 0, k / dt, 0.0)
    diff = (coef[1:] - coef[:-1]) * fac.reshape((-1,) + (1,) * (coef.ndim - 1))
    return BSpline(t[1:-1], diff, k - 1, extrapolate=False)


def gk_length(c: BSplineCurve, t0: float, t1: float) -> Quadrature:
    """The length of ``c`` on ``[t0, t1]`` by adaptive Gauss-Kronrod 7/15, with its bound."""
    k = np.asarray(c.knots)
    br = np.unique(np.concatenate([[t0, t1], k[(k > t0) & (k < t1)]]))
    # each span in its own parameter: intervals are [lo, hi] in v = u - start
    starts = br[:-1]
    speed = _LocalSpeed(c, starts)
    span = np.arange(starts.size)
    lo = np.zeros(starts.size)
    hi = br[1:] - br[:-1]
    # D1's rounding bound is a span's (its largest differenced control points): one per span
    span_e1 = derivative_bounds(c, 0.5 * (br[:-1] + br[1:]), 1)[:, 1]
    width = float(t1 - t0)
    value = quad = integ = nodes = 0.0
    accepted = 0
    estimate = 0.0
    parent: FloatArray | None = None
    for rnd in range(MAX_ROUNDS + 1):
        if lo.size == 0:
            break
        half = 0.5 * (hi - lo)
        mid = 0.5 * (hi + lo)
        x = mid[:, None] + half[:, None] * NODES[None, :]
        f, f2, extra = speed(np.repeat(span, NODES.size).reshape(x.shape), x)
        e1 = span_e1[:, None] + extra
        kron = half * (f @ WEIGHTS_K)
        gauss = half * (f @ WEIGHTS_G)
        err = np.abs(kron - gauss)
        rnd_int = half * (e1 @ WEIGHTS_K)
        rnd_nodes = half * ((f2 * np.spacing(np.abs(x))) @ WEIGHTS_K)
        if rnd == 0:
            estimate = float(kron.sum())
        share = QUAD_REL * max(estimate, np.finfo(float).tiny) * (2 * half) / width
        done = (err <= share) | (half <= 4 * float(np.finfo(float).eps) * width)
        if parent is not None:
            # the two halves of each bisected interval: their sum against the parent's
            # K15 is a realistic error of the parent; where it is at the rounding level
            # of the integrand, halving again cannot improve the result
            n = parent.size
            diff = np.abs(kron[:n] + kron[n:] - parent)
            noise = (rnd_int[:n] + rnd_int[n:] + rnd_nodes[:n] + rnd_nodes[n:])
            settled = diff <= np.maximum(share[:n] + share[n:], noise)
            pair = np.concatenate([settled, settled])
            # the halves' K15 is far more accurate than the parent's: diff bounds them
            err = np.where(pair, np.minimum(np.concatenate([diff, diff]) / 2, err), err)
            done |= pair
        if rnd == MAX_ROUNDS or lo.size > MAX_INTERVALS:
            done[:] = True
        value += float(kron[done].sum())
        quad += float(err[done].sum())
        integ += float(rnd_int[done].sum())
        nodes += float(rnd_nodes[done].sum())
        accepted += int(done.sum())
        keep = ~done
        parent = kron[keep]
        lo, hi, mid, span_e1, span = lo[keep], hi[keep], mid[keep], span_e1[keep], span[keep]
        lo, hi = np.concatenate([lo, mid]), np.concatenate([mid, hi])
        span_e1 = np.concatenate([span_e1, span_e1])
        span = np.concatenate([span, span])
    # the 15-term sums, the pairwise sum of each round's intervals, one add per round
    quad += (16 + rnd + np.log2(max(accepted, 1))) * float(np.finfo(float).eps) * value
    return Quadrature(float(value), float(quad), float(integ), float(nodes), accepted)


def exact_length(c: BSplineCurve, t0: float, t1: float, dps: int = 30) -> tuple[float, float]:
    """The length of ``c`` on ``[t0, t1]`` in exact arithmetic (mpmath), the referee's referee.

    Each knot span is integrated on its own by mpmath's tanh-sinh quadrature at
    ``dps`` digits, with ``|C'|`` from de Boor's algorithm on the curve's own
    float data taken exactly (homogeneous points; ``C' = (A' - w' C) / w``).
    Slow (seconds): for the cases where splinecad and the Gauss-Kronrod
    referee disagree beyond its bound, so that exact arithmetic decides.
    Returns ``(length, error estimate)``; the estimate is mpmath's, large
    where ``|C'|`` has a kink inside a span (a cusp), where the value is not
    to be trusted.
    """
    import mpmath as mp

    p = c.degree
    kn = np.asarray(c.knots)
    hom = np.asarray(c._hom)
    rational = c.weights is not None
    d = c.dim
    with mp.workdps(dps):
        K = [mp.mpf(float(x)) for x in kn]
        Q = [[mp.mpf(float(v)) for v in row] for row in hom]

        def speed(u: Any, i: int) -> Any:
            pts = [list(Q[j]) for j in range(i - p, i + 1)]
            level = [pts]
            for r in range(1, p + 1):       # de Boor, keeping the level below the last
                prev = level[-1]
                cur = []
                for j in range(i - p + r, i + 1):
                    den = K[j + p + 1 - r] - K[j]
                    al = (u - K[j]) / den if den else mp.mpf(0)
                    a0, a1 = prev[j - (i - p + r)], prev[j - (i - p + r) + 1]
                    cur.append([(1 - al) * x + al * y for x, y in zip(a0, a1)])
                level.append(cur)
            point = level[p][0]
            lo, hi = level[p - 1]
            fac = p / (K[i + 1] - K[i])
            dpt = [fac * (y - x) for x, y in zip(lo, hi)]
            if rational:
                w, dw = point[d], dpt[d]
                vec = [(dpt[t] - dw * point[t] / w) / w for t in range(d)]
            else:
                vec = dpt[:d]
            return mp.sqrt(mp.fsum(v * v for v in vec))

        total = error = mp.mpf(0)
        lo_t, hi_t = mp.mpf(float(t0)), mp.mpf(float(t1))
        for i in range(p, hom.shape[0]):
            a, b = max(K[i], lo_t), min(K[i + 1], hi_t)
            if b > a:
                pts = [a + (b - a) * j / 4 for j in range(5)]
                val, err = mp.quad(lambda u, i=i: speed(u, i), pts, error=True, maxdegree=8)
                total += val
                error += abs(err)
        return float(total), float(error)
