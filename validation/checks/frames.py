"""Moving frames vs exact arithmetic and OCCT: ``curve.frame(t)`` and ``frame(t, kind="rmf")``.

* Frenet frame at random parameters: ``T``, ``N``, ``B`` against the formulas
  on the exact derivatives (:func:`validation.checks.exact.exact_derivatives`,
  rational arithmetic: ``T = D1/|D1|``, ``N`` the unit of D2's part across
  ``D1`` computed exactly, ``B = T x N``).  Bounds by first-order propagation
  of the D1, D2 rounding bounds ``e1``, ``e2``
  (:func:`validation.tolerance.derivative_bounds`)::

      |dT| <= e1/|D1| + 4u,   |dN| <= 2 (e2 + 2 |D2| |dT|) / |D2_perp| + 8u,
      |dB| <= |dT| + |dN| + 4u,

  ``|D2_perp| = kappa |D1|^2``: near an inflection the normal is
  ill-conditioned and its bound grows as the curvature goes to 0; where the
  bound passes :data:`ILL` (the float data do not fix the normal's direction)
  the normal is not judged (counted in the detail).  Where ``D2_perp`` is
  exactly 0 the documented limit is judged instead: the unit part across
  ``T`` of the first higher derivative that has one (exactly), on its own
  bound, or any unit perpendicular when there is none.  The frame must also
  be orthonormal and right-handed to rounding.  OCCT's
  ``GeomLProp_CLProps::Normal`` on the same bound: above :data:`OCC_FACTOR`
  bounds it is an OCCT discrepancy (kind ``local-properties``).
* Rotation-minimizing frame ``(T, R, S)`` at sorted random parameters and
  the domain's start: orthonormal and ``S = T x R`` to rounding, ``T`` the
  unit tangent :meth:`~splinecad.BSplineCurve.tangent` (which the ``geometry``
  check judges against exact arithmetic) to rounding, ``R`` at the start the Frenet normal there
  (the documented default).  Rotation-minimizing: ``R`` solves
  ``R' = -(R . T') T`` (its derivative has no component across ``T``, so no
  twist about it); the referee integrates that linear equation with
  4-stage Gauss-Legendre (order 8, :data:`REF_STEPS` steps per span and at
  the sampled parameters, its own error estimated by half as many steps)
  from splinecad's start.  The bound: twice the distance of a double
  reflection (Wang, Juettler, Zheng and Liu 2008, written here) on
  splinecad's grid (:data:`RMF_STEPS` steps per span plus the sampled
  parameters) from the referee -- the method's own discretization error --
  plus four times the referee's error and a rounding allowance per step.
  A curve whose ``C'`` (nearly) vanishes somewhere has no smooth RMF there:
  that part is not judged.  A plane curve's RMF keeps ``R`` the in-plane
  normal of its starting side, which this measures too.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from splinecad import BSplineCurve
from splinecad._scale import vector_norm
from splinecad.errors import SplineError

from .. import occt
from ..tolerance import GROWTH, UNIT_ROUNDOFF, derivative_bounds
from .base import CheckResult, Context, FloatArray, not_applicable, result
from .exact import exact_derivatives
from .toolkit import _on_rescaled

#: Random parameters of the Frenet part and of the RMF part.
N_FRENET = 5
N_RMF = 6
#: A normal whose propagated bound reaches this is not fixed by the float data: not judged.
ILL = 0.1
#: OCCT's normal off by more than this many bounds is an OCCT discrepancy.
OCC_FACTOR = 100.0
#: splinecad's rotation-minimizing frame: the double reflection on this many steps per
#: span (plus the asked parameters), as :func:`splinecad.geometry.frame` computes it.
RMF_STEPS = 32
#: The referee's steps per span (Gauss-Legendre of order 8).
REF_STEPS = 16
#: The referee's steps per span are doubled until two results agree to this, at most
#: up to REF_MAX_STEPS (beyond, the rotation is not judged).
REF_CONVERGED = 1e-11
REF_MAX_STEPS = 1024
#: Where |C'| falls below this fraction of its largest value the RMF is not judged.
SINGULAR = 1e-6

_R = GROWTH * UNIT_ROUNDOFF


def _unit(v: FloatArray) -> FloatArray:
    n = vector_norm(v, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.asarray(v / n[..., None])


def _pad3(v: FloatArray) -> FloatArray:
    out = np.zeros(v.shape[:-1] + (3,))
    out[..., : v.shape[-1]] = v
    return out


def _exact_across(d: FloatArray, j: int) -> FloatArray | None:
    """The part of ``d[j]`` across ``d[1]``, computed exactly (None when exactly zero)."""
    a = [Fraction(float(x)) for x in d[1]]
    b = [Fraction(float(x)) for x in d[j]]
    aa = sum(x * x for x in a)
    if aa == 0:
        return None
    k = sum(x * y for x, y in zip(a, b)) / aa
    perp = [y - k * x for x, y in zip(a, b)]
    if all(x == 0 for x in perp):
        return None
    return np.array([float(x) for x in perp])


def _orthonormal(T: FloatArray, N: FloatArray, B: FloatArray) -> float:
    """The frames' departure from orthonormal, right-handed: in units of GROWTH * 8 ulps."""
    dots = np.abs(np.stack([np.einsum("ij,ij->i", T, N), np.einsum("ij,ij->i", T, B),
                            np.einsum("ij,ij->i", N, B)]))
    lens = np.abs(vector_norm(np.stack([T, N, B]), axis=-1) - 1.0)
    hand = vector_norm(np.cross(T, N) - B, axis=-1)
    return float(max(dots.max(), lens.max(), hand.max())) / (8 * _R)


def frames(ctx: Context) -> CheckResult:
    """Frenet frame vs exact derivatives and OCCT's CLProps; the RMF's defining properties."""
    name = "frames"
    res0 = _on_rescaled(ctx, frames)
    if res0 is not None:
        return res0
    c = ctx.curve
    if c.dim not in (2, 3):
        return not_applicable(name, f"dimension {c.dim}: frames are 2-D/3-D")
    m1 = float(ctx.magnitudes(1)[1])
    frenet = _frenet_part(ctx, name, m1)
    if frenet is None:
        return not_applicable(name, "every sampled parameter is (nearly) singular")
    worst, used, detail, occ_pts = frenet
    rmf_worst, rmf_detail = _rmf_part(ctx, m1)
    worst = max(worst, rmf_worst)
    res = result(name, worst, "max frame error / its bound (Frenet vs exact, RMF properties"
                 " vs referee)", tol=1.0, count=used, detail=detail + "; " + rmf_detail)
    _occt_normal(ctx, res, occ_pts)
    return res


def _frenet_part(ctx: Context, name: str, m1: float
                 ) -> tuple[float, int, str, tuple[FloatArray, FloatArray, FloatArray]] | None:
    c = ctx.curve
    u = ctx.random_parameters(name, N_FRENET)
    T, N, B = c.frame(u)
    e_all = derivative_bounds(c, u, 2)
    moving: list[int] = []
    parts = {"tangent": 0.0, "normal": 0.0, "binormal": 0.0}
    used = ill = limits = 0
    judged_u: list[float] = []
    judged_n: list[FloatArray] = []
    judged_b: list[float] = []
    for i, x in enumerate(u.tolist()):
        d = exact_derivatives(c, x, 2)
        n1 = float(vector_norm(d[1]))
        if not n1 > 1e-6 * m1:  # (nearly) singular: the tangent's limits are tested elsewhere
            continue
        used += 1
        moving.append(i)
        e1, e2 = float(e_all[i, 1]), float(e_all[i, 2])
        te = _pad3(d[1] / n1)
        bt = e1 / n1 + 4 * _R
        parts["tangent"] = max(parts["tangent"], float(vector_norm(T[i] - te)) / bt)
        perp = _exact_across(d, 2)
        if perp is not None:
            n2 = float(vector_norm(d[2]))
            bn = 2 * (e2 + 2 * n2 * bt) / float(vector_norm(perp)) + 8 * _R
        else:
            # the documented limit: the first higher derivative with a part across T
            limits += 1
            bn = math.inf
            top = exact_derivatives(c, x, min(c.degree, 8)) if c.degree > 2 else d
            for j in range(3, top.shape[0]):
                perp = _exact_across(top, j)
                if perp is not None:
                    ej = float(derivative_bounds(c, x, j)[j])
                    nj = float(vector_norm(top[j]))
                    bn = 2 * (ej + 2 * nj * bt) / float(vector_norm(perp)) + 8 * _R
                    break
            if perp is None:  # a straight piece: any unit perpendicular will do
                continue
        if not bn < ILL:
            ill += 1
            continue
        ne = _pad3(_unit(perp))
        be = np.cross(te, ne)
        bb = bt + bn + 4 * _R
        parts["normal"] = max(parts["normal"], float(vector_norm(N[i] - ne)) / bn)
        parts["binormal"] = max(parts["binormal"], float(vector_norm(B[i] - be)) / bb)
        judged_u.append(x)
        judged_n.append(ne)
        judged_b.append(bn)
    if used == 0:
        return None
    orth = _orthonormal(T[moving], N[moving], B[moving])
    worst = max(orth, *parts.values())
    detail = (f"Frenet: tangent {parts['tangent']:.2f}, normal {parts['normal']:.2f},"
              f" binormal {parts['binormal']:.2f} of their bounds, orthonormal {orth:.2f} of"
              f" 8 GROWTH ulps ({len(judged_u)} normals judged, {ill} ill-conditioned,"
              f" {limits} at a zero D2 across T)")
    occ_pts = (np.array(judged_u), np.array(judged_n).reshape(-1, 3), np.array(judged_b))
    return worst, used, detail, occ_pts


def _occt_normal(ctx: Context, res: CheckResult,
                 pts: tuple[FloatArray, FloatArray, FloatArray]) -> None:
    u, ne, bn = pts
    ops = occt.toolkit_ops()
    if ctx.occ is None or ops is None:
        res.detail += f"; OCCT n/a ({ctx.occ_reason})"
        return
    if u.size == 0:
        res.detail += "; OCCT: no normal judged"
        return
    try:
        _, _, on = ops.occ_local_properties(ctx.occ, u)
    except SplineError as exc:
        res.occt_discrepancy = f"OCCT's GeomLProp_CLProps failed: {exc}"
        return
    ok = np.isfinite(on).all(axis=1)
    if not ok.any():
        res.detail += "; OCCT's Normal() undefined at the judged parameters"
        return
    ratio = float((vector_norm(on[ok] - ne[ok], axis=1) / bn[ok]).max())
    res.detail += f"; OCCT CLProps Normal() {ratio:.2f} of the bounds"
    if ratio > OCC_FACTOR:
        res.occt_discrepancy = (f"OCCT's GeomLProp_CLProps Normal() off by {ratio:.1f} x the"
                                " propagated bound of the principal normal")
        res.occt_figure = ratio
        res.discrepancy_kind = "local-properties"


# the rotation-minimizing frame ------------------------------------------------------

def _breakpoints(ctx: Context) -> FloatArray:
    d = ctx.knot_values()
    return np.unique(np.concatenate([[ctx.a], d[(d > ctx.a) & (d < ctx.b)], [ctx.b]]))


def _grid(bp: FloatArray, steps: int, extra: FloatArray) -> FloatArray:
    pieces = [np.linspace(x, y, steps + 1)[:-1] for x, y in zip(bp[:-1], bp[1:])]
    return np.unique(np.concatenate(pieces + [bp[-1:], extra]))


def _gauss_legendre(s: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The s-stage Gauss-Legendre Runge-Kutta tableau (nodes c, matrix a, weights b)."""
    x, w = np.polynomial.legendre.leggauss(s)
    cn, b = (x + 1) / 2, w / 2
    k = np.arange(s)
    vinv = np.linalg.inv(cn[:, None] ** k[None, :])
    a = (cn[:, None] ** (k + 1)[None, :] / (k + 1)[None, :]) @ vinv
    return cn, a, b


def _tangent_and_rate(c: BSplineCurve, t: FloatArray) -> tuple[FloatArray, FloatArray]:
    d = c.derivatives(t, 2)
    d1, d2 = _pad3(d[..., 1, :]), _pad3(d[..., 2, :])
    n1 = vector_norm(d1, axis=-1)
    tan = d1 / n1[..., None]
    along = np.einsum("...i,...i->...", d2, tan)
    return tan, (d2 - along[..., None] * tan) / n1[..., None]


def _referee(c: BSplineCurve, grid: FloatArray, r0: FloatArray) -> FloatArray:
    """R along ``grid`` from ``R(grid[0]) = r0``: R' = -(R . T') T by Gauss-Legendre, order 8."""
    cn, a, b = _gauss_legendre(4)
    h = np.diff(grid)
    nodes = grid[:-1, None] + h[:, None] * cn[None, :]
    tan, rate = _tangent_and_rate(c, nodes)                      # (steps, 4, 3)
    amat = -tan[..., :, None] * rate[..., None, :]               # A = -T T'^T
    s = cn.size
    big = np.tile(np.eye(3 * s), (h.size, 1, 1))
    for i in range(s):
        for j in range(s):
            big[:, 3 * i:3 * i + 3, 3 * j:3 * j + 3] -= h[:, None, None] * a[i, j] * amat[:, i]
    k = np.linalg.solve(big, amat.reshape(h.size, 3 * s, 3))     # stages for Y = I
    prop = np.eye(3)[None] + h[:, None, None] * np.einsum(
        "i,nijk->njk", b, k.reshape(h.size, s, 3, 3))
    out = np.empty((grid.size, 3))
    out[0] = r0
    r = r0
    for n in range(h.size):
        r = prop[n] @ r
        out[n + 1] = r
    return out


def _referee_at(c: BSplineCurve, bp: FloatArray, steps: int, u: FloatArray,
                r0: FloatArray) -> FloatArray:
    grid = _grid(bp, steps, u)
    return _referee(c, grid, r0)[np.searchsorted(grid, u)]


def _double_reflection(c: BSplineCurve, grid: FloatArray, r0: FloatArray) -> FloatArray:
    """The double reflection method (Wang et al. 2008, eq. 6) along ``grid``."""
    x = _pad3(np.asarray(c(grid)))
    tan = _pad3(np.asarray(c.tangent(grid)))
    out = np.empty((grid.size, 3))
    out[0] = r = r0
    for i in range(grid.size - 1):
        v1 = x[i + 1] - x[i]
        c1 = float(v1 @ v1)
        rl, tl = r, tan[i]
        if c1 > 0:
            rl = r - (2 / c1) * float(v1 @ r) * v1
            tl = tan[i] - (2 / c1) * float(v1 @ tan[i]) * v1
        v2 = tan[i + 1] - tl
        c2 = float(v2 @ v2)
        r = rl - (2 / c2) * float(v2 @ rl) * v2 if c2 > 0 else rl
        out[i + 1] = r
    return out


def _rmf_part(ctx: Context, m1: float) -> tuple[float, str]:
    c = ctx.curve
    u = np.unique(np.concatenate([[ctx.a], ctx.random_parameters("frames-rmf", N_RMF)]))
    T, R, S = c.frame(u, kind="rmf")
    n1 = vector_norm(c.derivatives(u, 1)[:, 1], axis=-1)
    fine = n1 > 1e-6 * m1   # where the curve stands still the tangent is documented as 0
    orth = _orthonormal(T[fine], R[fine], S[fine]) if fine.any() else 0.0
    # the first vector is the unit tangent (itself judged against exact arithmetic by
    # the geometry check): the same to rounding
    tan_err = float(vector_norm(T[fine] - _pad3(c.tangent(u[fine])), axis=1).max()) / (8 * _R) \
        if fine.any() else 0.0
    N0 = c.frame(u[:1])[1][0]
    start = float(vector_norm(R[0] - N0)) / (8 * _R)
    figures = f"orthonormal {orth:.2f}, tangent {tan_err:.2f}, start {start:.2f}"
    worst = max(orth, tan_err, start)
    bp = _breakpoints(ctx)
    ref_grid = _grid(bp, REF_STEPS, u)
    tan, _ = _tangent_and_rate(c, ref_grid)
    speed = vector_norm(c.derivatives(ref_grid, 1)[:, 1], axis=-1)
    if not (np.isfinite(tan).all() and speed.min() > SINGULAR * m1):
        return worst, f"RMF: {figures} of their bounds; rotation not judged (C' nearly vanishes)"
    inner = bp[1:-1]
    if inner.size:
        jump = vector_norm(_pad3(c.tangent(inner)) - _pad3(c.tangent(inner, side="left")),
                           axis=-1)
        if float(jump.max()) > 1e-6:
            return worst, (f"RMF: {figures} of their bounds; rotation not judged (the tangent"
                           f" turns by {float(jump.max()):.1e} at a knot: no smooth RMF)")
    # the referee on ever finer grids until two agree (its error: their difference)
    steps = REF_STEPS
    prev = _referee_at(c, bp, REF_STEPS // 2, u, R[0])
    while True:
        ref = _referee_at(c, bp, steps, u, R[0])
        ref_err = vector_norm(ref - prev, axis=1)
        if float(ref_err.max()) <= REF_CONVERGED or steps >= REF_MAX_STEPS:
            break
        prev, steps = ref, 2 * steps
    if float(ref_err.max()) > REF_CONVERGED:
        return worst, (f"RMF: {figures} of their bounds; rotation not judged (the referee"
                       f" did not converge: {float(ref_err.max()):.1e} at {steps} steps per"
                       " span)")
    dr_grid = _grid(bp, RMF_STEPS, u)
    dr = _double_reflection(c, dr_grid, R[0])[np.searchsorted(dr_grid, u)]
    method = vector_norm(dr - ref, axis=1)
    count = np.searchsorted(dr_grid, u).astype(float)
    bound = 2 * method + 2 * ref_err + 8 * _R * (count + 1)
    err = vector_norm(R - ref, axis=1)
    rot = float((err / bound).max())
    worst = max(worst, rot)
    return worst, (f"RMF: {figures}, rotation-minimizing {rot:.2f} of their bounds (vs the"
                   f" referee: up to {float(err.max()):.1e}, double reflection's own"
                   f" {float(method.max()):.1e}, referee's {float(ref_err.max()):.1e})")
