"""Oracles: judge one call's outcome against an independent reference.

Each oracle receives the worker's namespace after the call (the objects the
case built, and ``result``) and returns problems as ``(kind, signature,
detail)``.  References: exact 256-bit evaluation of the same data
(:mod:`validation.fuzz.exact`), the documented definitions (knot spans,
Cox-de Boor, Hermite blending), invariants (interpolation of the data,
same geometry after an operation, valid curves out, round trips).
"""

from __future__ import annotations

import pickle
from collections.abc import Callable
from math import comb
from typing import Any

import numpy as np

from splinecad import BSplineCurve

from .exact import EPS, FMAX, MPF, TINY_SUB, Reference, acos, compare, floor, reference

Problem = tuple[str, str, str]
WRONG = "wrong-result"
NONFINITE = "nonfinite"


def _bucket(curve: BSplineCurve) -> str:
    path = "horner" if curve.degree <= 5 else "deboor"
    kind = "closed" if curve.is_periodic else "open"
    return f"{'rational' if curve.is_rational else 'polynomial'} {kind} {path}"


def _scale_tag(curve: BSplineCurve) -> str:
    m = float(np.abs(curve.control_points).max())
    if m == 0:
        return "zero"
    e = int(np.floor(np.log10(m)))
    return "huge" if e > 150 else "tiny" if e < -150 else "normal"


def check_curve_valid(curve: Any, what: str) -> list[Problem]:
    """A returned curve must be finite and accepted by its own constructor (pickle rebuilds)."""
    if not isinstance(curve, BSplineCurve):
        return [(WRONG, f"{what} is not a BSplineCurve", type(curve).__name__)]
    arrs = [curve.control_points, curve.knots]
    if curve.weights is not None:
        arrs.append(curve.weights)
    if not all(np.isfinite(a).all() for a in arrs):
        return [(NONFINITE, f"{what}: non-finite control points/knots/weights", repr(curve))]
    try:
        back = pickle.loads(pickle.dumps(curve))
    except Exception as exc:  # the constructor refuses the returned curve
        return [(WRONG, f"{what}: invalid curve ({type(exc).__name__} on rebuild)",
                 str(exc)[:200])]
    if back != curve:
        return [(WRONG, f"{what}: pickle round trip changes the curve", repr(curve))]
    return []


def _samples(curve: BSplineCurve, rng: np.random.Generator, count: int) -> list[float]:
    a, b = curve.domain
    inner = curve.knots[curve.degree: curve.n_control + 1]
    out = []
    for _ in range(count):
        x = float(rng.uniform(a, b)) if rng.random() < 0.6 else float(rng.choice(inner))
        x = min(max(x, a), b)
        if curve.is_periodic and x >= b:
            x = a
        out.append(x)
    return out


def _same_geometry(new: BSplineCurve, old: BSplineCurve, xs: list[float], mag: list[Any],
                   label: str, reflect: tuple[float, float] | None = None,
                   order: int = 0) -> list[Problem]:
    """Exact new(x) against exact old(x) (or old(a + b - x), or old's ``order``-th derivative).

    ``new`` takes its right limits inside its domain and its left limit at its end
    (as every curve): at a knot where ``old`` jumps (multiplicity degree + 1) ``old``
    is taken from the same side (from the other side when reflected).
    """
    end = new.domain[1]
    for x in xs:
        rn = reference(new, x, 0)
        at_end = x == end
        if reflect is not None:
            xo = MPF(reflect[0]) + MPF(reflect[1]) - MPF(x)
            ro = reference(old, xo, 1, "right" if at_end else "left")
            extra = [4 * EPS * max(abs(reflect[0]), abs(reflect[1])) * (abs(v) + bd / ro.gamma)
                     for v, bd in zip(ro.value[1], ro.bound[1])]
        else:
            ro = reference(old, x, order, "left" if at_end else "right")
            extra = [0] * old.dim
        vo = ro.value[order]
        bo = ro.bound[order] if order else [0] * old.dim
        for c in range(old.dim):
            err = abs(rn.value[0][c] - vo[c])
            allowed = mag[c] + bo[c] + extra[c] + TINY_SUB * 4
            if err > allowed:
                rel = float(err / (abs(vo[c]) + mag[c] / EPS + TINY_SUB))
                return [(WRONG, f"{label}: geometry changed ({_bucket(old)})",
                         f"at u={x!r} coordinate {c}: |new - old| = {float(err):.3g},"
                         f" allowed {float(allowed):.3g} (relative {rel:.2g})")]
    return []


def _op_magnitude(curve: BSplineCurve, count: int) -> list[Any]:
    """Rounding allowed to an operation made of ``count`` convex-combination steps."""
    gamma = (6 * (curve.degree + 1) + 8) * max(count, 1) * EPS
    m = np.abs(curve.control_points).max(axis=0)
    return [2 * gamma * MPF(float(v)) for v in m]


def derivatives(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    c: BSplineCurve = ns["c"]
    t = np.asarray(ns["t"], dtype=np.float64)
    n = args["n"]
    side = args["side"]
    out = np.asarray(ns["result"])
    points_only = ns.get("_expr", "").startswith("c(")
    want = t.shape + ((c.dim,) if points_only else (n + 1, c.dim))
    if out.shape != want:
        return [(WRONG, "wrong output shape", f"{out.shape} != {want}")]
    flat_t = t.reshape(-1)
    flat = out.reshape((flat_t.size, 1, c.dim)) if points_only else out.reshape(
        (flat_t.size, n + 1, c.dim))
    a, b = c.domain
    for j, x in enumerate(flat_t):
        nn = 0 if points_only else n
        if args["wrap"]:
            period = MPF(b) - MPF(a)
            if side == "left":  # the seam is the left limit at b
                xw = MPF(b) - _mod(MPF(b) - MPF(float(x)), period)
                if xw <= MPF(a):
                    xw = MPF(b)
            else:
                xw = MPF(a) + _mod(MPF(float(x)) - MPF(a), period)
                if xw >= MPF(b):
                    xw = MPF(a)
            ref = reference(c, xw, nn + 1, side)
            for k in range(nn + 1):  # the float wrap rounds the parameter by eps |x|
                ref.bound[k] = [bd + 4 * EPS * abs(MPF(float(x))) * (abs(v) + bn / ref.gamma)
                                for bd, v, bn in zip(ref.bound[k], ref.value[k + 1],
                                                     ref.bound[k + 1])]
            ref = Reference(ref.value[: nn + 1], ref.bound[: nn + 1], ref.gamma)
        else:
            ref = reference(c, float(x), nn, side)
        problem, ratio, k, coord = compare(flat[j], ref)
        if problem and args["wrap"] and _wrap_near_knot(c, xw, float(x), nn, flat[j]):
            problem = None
        if problem:
            order = "D0" if k == 0 else (f"D{k}>degree" if k > c.degree else f"D{k}")
            if nn > 1000:
                order += " n>1000"
            if problem == "nan-overflow":
                order += " NaN where the exact value overflows"
            sig = f"{order} {_bucket(c)} {_scale_tag(c)}"
            detail = (f"t={float(x)!r} order {k} coord {coord}: got {flat[j][k][coord]!r},"
                      f" exact {float(ref.value[k][coord]):.17g}, error/bound {ratio:.3g}")
            return [(WRONG if problem == "wrong" else NONFINITE, sig, detail)]
    return []


def _wrap_near_knot(c: BSplineCurve, xw: Any, x: float, nn: int, got: np.ndarray) -> bool:
    """True when ``got`` is a one-sided limit at a knot within the wrap's rounding of ``xw``.

    Wrapping a parameter by the period in float rounds it by up to a few
    eps |x|; where that lands it within the rounding of a knot at which some
    derivative jumps (D^k, or D^(k+1) whose size bounds D^k's change; a degree-1
    closed curve's seam: t = -62.89 wraps to 56.55161232012970 or ...74 = b,
    the last span's D1 or the first one's), the one-sided values are correct for the
    parameter the caller gave; the D^(k+1) bound above does not cover a jump.
    """
    delta = 8 * EPS * abs(MPF(x)) + 4 * EPS * (abs(MPF(c.domain[0])) + abs(MPF(c.domain[1])))
    a, b = MPF(c.domain[0]), MPF(c.domain[1])
    for kn in np.unique(c.knots[c.degree: c.n_control + 1]):
        km = MPF(float(kn))
        near = abs(km - xw) <= delta or (km == a and abs(b - xw) <= delta) or (
            km == b and abs(xw - a) <= delta)
        if not near:
            continue
        for side in ("left", "right"):
            if (km == a and side == "left") or (km == b and side == "right"):
                continue
            ref = reference(c, km, nn + 1, side)
            # the float parameter lies up to |xw - km| + delta beside the knot on this side,
            # where D^(k+1) may differ from the exact point's (it jumps at the knot)
            far = abs(xw - km) + delta
            for k in range(nn + 1):
                ref.bound[k] = [bd + far * (abs(v) + bn / ref.gamma)
                                for bd, v, bn in zip(ref.bound[k], ref.value[k + 1],
                                                     ref.bound[k + 1])]
            if compare(got, Reference(ref.value[: nn + 1], ref.bound[: nn + 1],
                                      ref.gamma))[0] is None:
                return True
    return False


def _mod(x: Any, period: Any) -> Any:
    return x - period * floor(x / period)


def operation(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    c: BSplineCurve = ns["c"]
    r = ns["result"]
    op = args["op"]
    rng = np.random.default_rng([ns["_seed"], ns["_index"], 7])
    count = int(args.get("count", 1))
    if op == "size":
        lo = [MPF(float(v)) for v in c.control_points.min(axis=0)]
        hi = [MPF(float(v)) for v in c.control_points.max(axis=0)]
        exact = sum((h - lo_) ** 2 for h, lo_ in zip(hi, lo)) ** 0.5
        if not np.isfinite(r) and exact <= FMAX:
            return [(NONFINITE, "size overflows", f"size={r!r}, exact {float(exact):.6g}")]
        if exact > FMAX and r == float(FMAX):
            return []  # documented: a diagonal beyond the float range saturates (_scale)
        if abs(MPF(float(r)) - exact) > 4 * c.dim * EPS * exact + TINY_SUB:
            return [(WRONG, "size inaccurate", f"size={r!r}, exact {float(exact):.17g}")]
        return []
    if op == "pickle":
        return [] if r is True else [(WRONG, "pickle round trip differs", repr(c))]
    if op == "hash":
        a, b = r
        if a == b and hash(a) != hash(b):
            return [(WRONG, "== and hash disagree", "equal curves hash differently")]
        return []
    if op == "transformed":
        return _transformed(c, r, np.asarray(ns["A"], dtype=np.float64))
    pieces = list(r) if isinstance(r, (list, tuple)) else [r]
    for i, piece in enumerate(pieces):
        probs = check_curve_valid(piece, f"{op} result" + (f"[{i}]" if len(pieces) > 1 else ""))
        if probs:
            return probs
    if op == "elevate_degree":
        count = count * (c.degree + count)
    mag = _op_magnitude(c, count if op not in ("clamped", "bezier_segments") else
                        2 * (c.degree + 1))
    if op == "split":
        u = float(ns["u"])
        a, b = c.clamped().domain
        if pieces[0].domain != (a, u) or pieces[1].domain != (u, b):
            return [(WRONG, "split: wrong piece domains",
                     f"{pieces[0].domain}, {pieces[1].domain} for u={u!r}")]
    if op == "bezier_segments":
        if rng.random() < 0.5 and len(pieces) > 2:
            pieces = [pieces[int(rng.integers(len(pieces)))]]
        for piece in pieces:
            if len(np.unique(piece.knots)) != 2:
                return [(WRONG, "bezier_segments: piece with more than one span", repr(piece))]
        pieces = pieces[:2]
    if op == "clamped" and (pieces[0].domain != c.domain or not pieces[0].is_clamped):
        return [(WRONG, "clamped: domain changed or not clamped", repr(pieces[0]))]
    if op == "derivative_curve":
        return _same_geometry(pieces[0], c, _samples(pieces[0], rng, 2), [0] * c.dim,
                              "derivative_curve", order=1)
    if op == "reversed":
        exact_probs = _reversed_exact(c, pieces[0])
        # A closed curve whose reversal is the exact reflection of its (extended) data is
        # right up to the rounding of the knots a + b - k; pointwise comparison cannot
        # judge that where a span is an ulp wide (the reflected span may be one ulp of
        # a + b - k wide instead, so the same parameter lands elsewhere on a segment
        # that crosses 4e5 in 5e-17: seed 61843 input 80384). Any other closed result
        # is judged by its geometry below.
        if not c.is_periodic or not exact_probs:
            return exact_probs
    for piece in pieces:
        reflect = c.domain if op == "reversed" else None
        probs = _same_geometry(piece, c, _samples(piece, rng, 2), mag, op, reflect)
        if probs:
            return probs
    return []


def _reversed_exact(c: BSplineCurve, r: BSplineCurve) -> list[Problem]:
    """Reversal is exact up to the rounding of the reflected knots ``a + b - k``."""
    a, b = c.domain
    if c.is_periodic != r.is_periodic:
        return [(WRONG, "reversed: closedness changed", "")]
    # (a closed curve's control_points, weights and knots are its extended arrays)
    if not np.array_equal(r.control_points, c.control_points[::-1]):
        return [(WRONG, "reversed: control points not reversed", "")]
    if c.weights is not None and (r.weights is None
                                  or not np.array_equal(r.weights, c.weights[::-1])):
        return [(WRONG, "reversed: weights not reversed", "")]
    if r.knots.shape != c.knots.shape:
        return [(WRONG, "reversed: knot count changed", f"{r.knots.size} != {c.knots.size}")]
    if r.domain != (a, b):
        return [(WRONG, "reversed: domain changed", f"{r.domain} != {(a, b)}")]
    for new, old in zip(r.knots, c.knots[::-1]):
        exact = MPF(a) + MPF(b) - MPF(float(old))
        allowed = 2 * EPS * (abs(MPF(a)) + abs(MPF(b)) + abs(exact)) + TINY_SUB
        if abs(MPF(float(new)) - exact) > allowed:
            return [(WRONG, "reversed: knot not the reflection",
                     f"{new!r} for a + b - {old!r}")]
    return []


def _transformed(c: BSplineCurve, r: Any, mat: np.ndarray) -> list[Problem]:
    d = c.dim
    lin, off = (mat[:, :d], mat[:, d]) if mat.shape == (d, d + 1) else (mat, np.zeros(d))
    pts = c.periodic_control_points
    exact = []
    for row in pts:
        exact.append([sum(MPF(float(lin[i, j])) * MPF(float(row[j])) for j in range(d))
                      + MPF(float(off[i])) for i in range(d)])
    overflow = any(abs(v) > FMAX for e in exact for v in e)
    if not isinstance(r, BSplineCurve):
        return [(WRONG, "transformed: not a curve", type(r).__name__)]
    got = r.periodic_control_points
    if not np.isfinite(got).all():
        if overflow:
            return [(WRONG, "transformed: invalid curve (non-finite control points, should raise)",
                     "the image overflows")]
        return [(NONFINITE, "transformed: non-finite control points", "")]
    for row, e, src in zip(got, exact, pts):
        for i in range(d):
            mag = sum(abs(MPF(float(lin[i, j])) * MPF(float(src[j]))) for j in range(d)) + abs(
                MPF(float(off[i])))
            if abs(MPF(float(row[i])) - e[i]) > (d + 2) * EPS * mag + TINY_SUB:
                return [(WRONG, "transformed: inaccurate", f"{row[i]!r} vs {float(e[i])!r}")]
    return check_curve_valid(r, "transformed result")


def _interpolates(c: BSplineCurve, ts: np.ndarray, pts: np.ndarray, gamma: float,
                  label: str) -> list[Problem]:
    ctrl = np.abs(c.control_points).max(axis=0)
    a, b = c.domain
    for x, y in zip(ts, pts):
        if c.is_periodic and x >= b:
            continue
        ref = reference(c, float(x), 0)
        for k in range(c.dim):
            allowed = gamma * (MPF(float(ctrl[k])) + abs(MPF(float(y[k])))) + 4 * TINY_SUB
            err = abs(ref.value[0][k] - MPF(float(y[k])))
            if err > allowed:
                return [(WRONG, f"{label}: does not interpolate",
                         f"at t={float(x)!r}: {float(ref.value[0][k])!r} vs point {y[k]!r},"
                         f" error {float(err):.3g} > {float(allowed):.3g}")]
    return []


def _distinct(x: np.ndarray) -> np.ndarray:
    return np.unique(np.asarray(x, dtype=np.float64))


def hermite(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    c = ns["result"]
    probs = check_curve_valid(c, "hermite_spline result")
    if probs:
        return probs
    t = np.asarray(ns["t"], dtype=np.float64)
    x = np.asarray(ns["X"], dtype=np.float64)
    tan = np.asarray(ns["T"], dtype=np.float64)
    probs = _interpolates(c, t, x, 40 * EPS, "hermite_spline")
    if probs:
        return probs
    dt = np.diff(t)
    for i, ti in enumerate(t):
        ref = reference(c, float(ti), 1, "left" if i == t.size - 1 else "right")
        h = dt[min(i, dt.size - 1)] if i in (0, t.size - 1) else min(dt[i - 1], dt[i])
        for k in range(c.dim):
            xm = max(abs(MPF(float(v))) for v in x[:, k])
            allowed = 40 * EPS * (abs(MPF(float(tan[i, k]))) + 6 * xm / MPF(float(h))) + 1e-300
            if abs(ref.value[1][k] - MPF(float(tan[i, k]))) > allowed:
                return [(WRONG, "hermite_spline: wrong tangent",
                         f"at t={float(ti)!r}: {float(ref.value[1][k])!r} vs {tan[i, k]!r}")]
    return []


def interpolate(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    c = ns["result"]
    probs = check_curve_valid(c, "interpolate_cubic result")
    if probs:
        return probs
    x = np.asarray(ns["X"], dtype=np.float64)
    periodic = args["end"] == "periodic"
    if "t" in ns and args["method"] == "array":
        t = np.asarray(ns["t"], dtype=np.float64)
    else:
        t = _distinct(c.periodic_knots if periodic else c.knots)
        if t.size != x.shape[0] + (1 if periodic else 0):
            from splinecad import interpolate as _interp

            t = _interp.point_parameters(x, args["method"], closed=periodic)
    return _interpolates(c, t, x, (40 + 8 * x.shape[0]) * EPS,
                         f"interpolate_cubic end={args['end']}")


def cardinal(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    c = ns["result"]
    probs = check_curve_valid(c, "cardinal_spline result")
    if probs:
        return probs
    x = np.asarray(ns["X"], dtype=np.float64)
    t = _distinct(c.periodic_knots if args["closed"] else c.knots)
    return _interpolates(c, t, x, 40 * EPS, "cardinal_spline")


def bezier(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    z = ns["z"]
    r = ns["result"]
    op = args["op"]
    ref_curve = z.to_bspline()
    rng = np.random.default_rng([ns["_seed"], ns["_index"], 7])
    if op == "derivatives":
        t = np.atleast_1d(np.asarray(ns["t"], dtype=np.float64))
        out = np.asarray(r).reshape(t.size, args["n"] + 1, z.dim)
        for j, x in enumerate(t):
            ref = reference(ref_curve, float(x), args["n"])
            problem, ratio, k, coord = compare(out[j], ref)
            if problem:
                return [(WRONG if problem == "wrong" else NONFINITE,
                         f"BezierCurve D{k} {'rational' if z.is_rational else 'polynomial'}",
                         f"t={float(x)!r} got {out[j][k][coord]!r} exact"
                         f" {float(ref.value[k][coord])!r} ratio {ratio:.3g}")]
        return []
    pieces = list(r) if isinstance(r, tuple) else [r]
    curves = []
    for piece in pieces:
        if not np.isfinite(piece.control_points).all():
            return [(NONFINITE, f"bezier {op}: non-finite control points", repr(piece))]
        curves.append(piece.to_bspline())
        probs = check_curve_valid(curves[-1], f"BezierCurve.{op} result")
        if probs:
            return probs
    if op == "join":
        return _join(ns["z"], r, args["kind"])
    mag = _op_magnitude(ref_curve, 2 * (z.degree + 1))
    for cv in curves:
        probs = _same_geometry(cv, ref_curve, _samples(cv, rng, 2), mag, f"BezierCurve.{op}")
        if probs:
            return probs
    return []


def _join(first: Any, r: Any, kind: str) -> list[Problem]:
    end = first.control_points[-1]
    if not np.array_equal(r.control_points[0], end):
        return [(WRONG, f"bezier.join {kind}: start is not first's end", "")]
    if kind == "G0":
        return []
    leg = [MPF(float(v)) for v in first.control_points[-1] - first.control_points[-2]]
    new = [MPF(float(b)) - MPF(float(a)) for a, b in zip(r.control_points[0],
                                                       r.control_points[1])]
    dot = sum(x * y for x, y in zip(leg, new))
    nl = sum(x * x for x in leg) ** 0.5
    nn = sum(x * x for x in new) ** 0.5
    if nn == 0 or dot <= 0:
        return [(WRONG, f"bezier.join {kind}: legs not collinear and aligned",
                 f"cos = {float(dot / (nl * nn)) if nn else 'nan'}")]
    # the new point end + s * leg is rounded relative to its own size, and the leg itself
    # is a rounded difference: the direction may turn by that much relative to the legs
    big = max(abs(MPF(float(v))) for v in np.concatenate([r.control_points[:2].ravel(),
                                                          first.control_points[-2:].ravel()]))
    allowed = 8 * EPS * big * (1 / nn + 1 / nl) * len(leg) + 8 * EPS
    angle = acos(min(MPF(1), dot / (nl * nn)))
    if angle > allowed:
        return [(WRONG, f"bezier.join {kind}: legs not collinear and aligned",
                 f"angle {float(angle):.3g} > {float(allowed):.3g}")]
    return []


def knots_check(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    from splinecad import knots as kn

    op = args["op"]
    r = ns["result"]
    p = args["p"]
    if op in ("uniform", "clamped_uniform", "clamped_from_parameters"):
        arr = np.asarray(r)
        n = arr.size - p - 1
        if not np.isfinite(arr).all():
            return [(NONFINITE, f"knots.{op}: non-finite knots", "")]
        try:
            kn.validate(arr, p, n)
        except Exception as exc:
            return [(WRONG, f"knots.{op}: returns an invalid knot vector ({type(exc).__name__})",
                     str(exc)[:200])]
        if op != "clamped_from_parameters":
            a, b = (float(v) for v in ns["dom"])
            if (arr[p], arr[n]) != (a, b) or n != args["n"]:
                return [(WRONG, f"knots.{op}: domain or length wrong", f"{arr[p]}, {arr[n]}")]
        return []
    k = np.asarray(ns["K"], dtype=np.float64)
    n = k.size - p - 1
    if op == "find_span":
        for x, s in zip(np.asarray(ns["u"]), np.asarray(r)):
            side = "left" if "side='left'" in ns["_expr"] else "right"
            a, b = k[p], k[n]
            use_left = (side == "left" and x > a) or x >= b
            ok = p <= s <= n - 1 and ((k[s] < x <= k[s + 1]) if use_left else
                                      (k[s] <= x < k[s + 1]))
            if not ok:
                return [(WRONG, "knots.find_span: wrong span", f"u={x!r} span {s}")]
        return []
    if op == "greville":
        g = np.asarray(r)
        for i, v in enumerate(g):
            w = k[i + 1: i + p + 1]
            exact = sum(MPF(float(x)) for x in w) / p
            if not (w[0] <= v <= w[-1]) or abs(MPF(float(v)) - exact) > 2 * p * EPS * max(
                    abs(MPF(float(w[0]))), abs(MPF(float(w[-1])))) + TINY_SUB:
                return [(WRONG, "knots.greville: wrong abscissa", f"{v!r} vs {float(exact)!r}")]
        return []
    d, m = r
    if not np.array_equal(np.repeat(d, m), k):
        return [(WRONG, "knots.multiplicities: does not rebuild the knots", "")]
    return []


def basis_check(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    op = args["op"]
    k = np.asarray(ns["K"], dtype=np.float64)
    p = args["p"]
    n = k.size - p - 1
    side = args["side"]
    if op == "cox_de_boor":
        exact = _cox_exact([MPF(float(v)) for v in k], args["i"], p, MPF(float(ns["x"])), side)
        got = float(ns["result"])
        if abs(MPF(got) - exact) > (6 * (p + 1) + 8) * EPS * 2 ** p + TINY_SUB:
            return [(WRONG, "basis.cox_de_boor: wrong value", f"{got!r} vs {float(exact)!r}")]
        return []
    u = np.asarray(ns["u"], dtype=np.float64)
    eye = BSplineCurve._fast(np.eye(n), k, p)
    nu = args["nu"]
    r = ns["result"]
    if op == "design_matrix":
        dense = r.toarray()
    for j, x in enumerate(u):
        ref = reference(eye, float(x), nu, side)
        if op == "design_matrix":
            row = dense[j]
            problem, ratio, kk, coord = compare(_pad_order(row, nu), Reference(
                ref.value[nu:nu + 1], ref.bound[nu:nu + 1], ref.gamma))
        else:
            from splinecad import knots as kn

            span = int(kn.find_span(k, p, [x], side=side)[0])
            full = np.zeros((nu + 1, n))
            vals = np.asarray(r)[j]
            vals = vals[None, :] if op == "basis_functions" else vals
            full[:, span - p: span + 1] = vals
            problem, ratio, kk, coord = compare(full, ref)
        if problem:
            return [(WRONG if problem == "wrong" else NONFINITE,
                     f"basis.{op}: order {'>p' if nu > p else nu}",
                     f"u={float(x)!r} function {coord}: ratio {ratio:.3g}")]
    return []


def _pad_order(row: np.ndarray, nu: int) -> np.ndarray:
    return row[None, :]


def _cox_exact(k: list[Any], i: int, p: int, x: Any, side: str) -> Any:
    def rec(j: int, q: int) -> Any:
        if q == 0:
            inside = (k[j] <= x < k[j + 1]) if side == "right" else (k[j] < x <= k[j + 1])
            return MPF(1) if inside else MPF(0)
        total = MPF(0)
        if k[j + q] != k[j]:
            total += (x - k[j]) / (k[j + q] - k[j]) * rec(j, q - 1)
        if k[j + q + 1] != k[j + 1]:
            total += (k[j + q + 1] - x) / (k[j + q + 1] - k[j + 1]) * rec(j + 1, q - 1)
        return total

    return rec(i, p)


def continuity_check(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    c: BSplineCurve = ns["c"]
    r = ns["result"]
    u = float(ns["u"])
    p = c.degree
    m = int(np.count_nonzero(c.knots == u))
    guaranteed = float("inf") if m == 0 else p - m
    if r.parametric < guaranteed:
        return [(WRONG, "continuity_at: below the guaranteed C^(p-m)",
                 f"reported {r} at a knot of multiplicity {m}, degree {p}")]
    left = reference(c, u, 0, "left").value[0]
    right = reference(c, u, 0, "right").value[0]
    jump = max(abs(x - y) for x, y in zip(left, right))
    lo = [MPF(float(v)) for v in c.control_points.min(axis=0)]
    hi = [MPF(float(v)) for v in c.control_points.max(axis=0)]
    size = max(h - low for h, low in zip(hi, lo))
    if jump > MPF("1e-6") * size and r.parametric >= 0:
        return [(WRONG, "continuity_at: a real gap reported as continuous",
                 f"jump {float(jump):.3g} on a size {float(size):.3g}: {r}")]
    return []


def blending(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    t0, t1, n = MPF(args["t0"]), MPF(args["t1"]), args["n"]
    r = np.asarray(ns["result"])
    for j, x in enumerate(np.asarray(ns["t"], dtype=np.float64)):
        s = (MPF(float(x)) - t0) / (t1 - t0)
        h = t1 - t0
        exact, mags = _hermite_basis(s, h, n)
        for i in range(4):
            got = float(r[j, i])
            allowed = 64 * EPS * mags[i] + TINY_SUB
            if not np.isfinite(got) and abs(exact[i]) <= FMAX:
                return [(NONFINITE, f"hermite.blending_functions n={n}", f"t={x!r} term {i}")]
            if abs(MPF(got) - exact[i]) > allowed:
                return [(WRONG, f"hermite.blending_functions n={n}",
                         f"t={x!r} term {i}: {got!r} vs {float(exact[i])!r}")]
    return []


def _hermite_basis(s: Any, h: Any, n: int) -> tuple[list[Any], list[Any]]:
    """Exact n-th t-derivatives of the four Hermite terms and the magnitudes of their parts."""
    # terms as polynomials in s with factors h^e: (coeffs of s^0..s^3, power of h)
    polys = [([1, 0, -3, 2], 0), ([0, 0, 3, -2], 0), ([0, 1, -2, 1], 1), ([0, 0, -1, 1], 1)]
    vals, mags = [], []
    for coeffs, e in polys:
        v = MPF(0)
        m = MPF(0)
        for d, a in enumerate(coeffs):
            if d < n or a == 0:
                continue
            f = a * comb(d, n) * _falling(n) * s ** (d - n) * h ** (e - n)
            v += f
            m += abs(f)
        vals.append(v)
        mags.append(m)
    return vals, mags


def _falling(n: int) -> int:
    out = 1
    for i in range(1, n + 1):
        out *= i
    return out


def segment(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    q = np.asarray(ns["Q"], dtype=np.float64)
    t0, t1, n = MPF(args["t0"]), MPF(args["t1"]), args["n"]
    r = np.asarray(ns["result"])
    for j, x in enumerate(np.asarray(ns["t"], dtype=np.float64)):
        s = (MPF(float(x)) - t0) / (t1 - t0)
        for k in range(n + 1):
            terms, mags = _hermite_basis(s, t1 - t0, k)
            for c in range(q.shape[1]):
                coef = [MPF(float(v)) for v in q[:, c]]
                exact = sum(a * b for a, b in zip(terms, coef))
                mag = sum(abs(a) * abs(b) for a, b in zip(mags, coef))
                got = float(r[j, k, c])
                if not np.isfinite(got) and abs(exact) <= FMAX:
                    return [(NONFINITE, f"HermiteSegment D{k}", f"t={x!r}")]
                if np.isinf(got) and abs(exact) > FMAX and (got > 0) == (exact > 0):
                    continue  # the exact value overflows: an infinity of its sign is right
                # the sum of four products and the blending factor: each of those 8
                # roundings may lose half a subnormal ulp (D2 of 3.38e-316: 1.2 ulps off)
                if abs(MPF(got) - exact) > 64 * EPS * mag + 8 * TINY_SUB:
                    return [(WRONG, f"HermiteSegment D{k}",
                             f"t={x!r}: {got!r} vs {float(exact)!r}")]
    return []


def occ_check(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    c = ns["c"]
    r = ns["result"]
    op = args["op"]
    if op == "edge":
        return [] if r is not None else [(WRONG, "occ.to_edge returned None", "")]
    if op == "roundtrip":
        if r != c and not _equal_as_occt_holds(r, c):
            return [(WRONG, "occ round trip not bit-exact", repr(c))]
        return []
    probs = check_curve_valid(r, f"occ {op} result")
    if probs:
        return probs
    rng = np.random.default_rng([ns["_seed"], ns["_index"], 7])
    count = int(args.get("count", 1)) * (c.degree + 3)
    # OCCT's result is accepted by splinecad only within 1e-9 of the data's scale
    mag = [max(v, MPF(float(x)) * MPF("1e-9")) for v, x in zip(
        _op_magnitude(c, count), np.abs(c.control_points).max(axis=0) * 2)]
    return _same_geometry(r, c, _samples(r, rng, 2), mag, f"occ {op}")


def _equal_as_occt_holds(back: BSplineCurve, c: BSplineCurve) -> bool:
    """OCCT holds a curve whose weights are all equal as non-rational: the same curve."""
    w = c.weights
    if w is None or back.is_rational or not np.all(w == w[0]):
        return False
    return back == BSplineCurve._fast(c.control_points, c.knots, c.degree) or (
        c.is_periodic and back.is_periodic and np.array_equal(np.asarray(back.periodic_knots),
                                                              np.asarray(c.periodic_knots))
        and np.array_equal(back.periodic_control_points, c.periodic_control_points))


def _reperiodized(back: BSplineCurve, c: BSplineCurve) -> bool:
    """``read_step(periodic=True)`` documents that it turns an open curve whose arrays are
    exactly the unwrapped arrays of a closed one into that closed curve (the same
    knots, control points and weights bit for bit, the same geometry on the same
    domain): an open unclamped curve whose first ``degree`` control points equal its
    last ones is such a curve (seed 97804 inputs 10041 and 21542: every control point
    equal, uniform knots), so it comes back closed, not changed."""
    if c.is_periodic or not back.is_periodic:
        return False
    w, bw = c.weights, back.weights
    if (w is None) != (bw is None):
        return False
    return (np.array_equal(back.knots, c.knots)
            and np.array_equal(back.control_points, c.control_points)
            and (w is None or bw is None or np.array_equal(bw, w)))


def step_check(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    c = ns["c"]
    recs = ns["result"]
    if len(recs) != 1:
        return [(WRONG, "STEP round trip: curve count changed", f"{len(recs)} curves read back")]
    back = recs[0].curve
    if back != c and not _equal_as_occt_holds(back, c) and not _reperiodized(back, c):
        same_knots = np.array_equal(back.knots, c.knots) if back.knots.shape == c.knots.shape \
            else False
        return [(WRONG, "STEP round trip: curve changed", f"knots equal: {same_knots}")]
    return []


def step_mutated(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    for rec in ns["result"]:
        probs = check_curve_valid(rec.curve, "read_step curve")
        if probs:
            return probs
    return []


def threads(ns: dict[str, Any], args: dict[str, Any]) -> list[Problem]:
    outs = ns["result"]
    errs = [o for o in outs if isinstance(o, Exception)]
    if errs:
        e = errs[0]
        return [("escaped-exception", f"{type(e).__name__} from a concurrent first call",
                 str(e)[:200])]
    first = outs[0]
    if any(not np.array_equal(o, first) for o in outs):
        return [(WRONG, "threads disagree", "")]
    return []


ORACLES: dict[str, Callable[[dict[str, Any], dict[str, Any]], list[Problem]]] = {
    "derivatives": derivatives, "operation": operation, "hermite": hermite,
    "interpolate": interpolate, "cardinal": cardinal, "bezier": bezier, "knots": knots_check,
    "basis": basis_check, "continuity": continuity_check, "blending": blending,
    "segment": segment, "occ": occ_check, "step": step_check, "step-mutated": step_mutated,
    "threads": threads,
}
