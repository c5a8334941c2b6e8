"""Generators of valid-but-extreme inputs: the curve families, knots, basis, continuity."""

from __future__ import annotations

from typing import Any

import numpy as np

from .cases import Case
from .values import TINY, Rng, curve_values, magnitude, open_knots, parameters_in, points


def _params(rng: Rng, count: int) -> np.ndarray:
    """Strictly increasing parameters: unit, scaled anywhere, or subnormal-close."""
    r = rng.random()
    if r < 0.05:
        return np.arange(count, dtype=np.float64) * 5e-324 * float(rng.integers(1, 4))
    if r < 0.1:
        return np.arange(count, dtype=np.float64) * TINY * float(rng.integers(1, 4))
    s = float(10.0 ** rng.uniform(-300, 300)) if r < 0.35 else 1.0
    t = np.cumsum(rng.uniform(0.1, 2.0, count)) * s
    t = t - t[0]
    if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0)):
        t = np.arange(count, dtype=np.float64)
    return t


def hermite_case(rng: Rng) -> Case:
    m = int(rng.integers(2, 7))
    dim = int(rng.integers(1, 4))
    vals = {"X": points(rng, m, dim), "T": points(rng, m, dim), "t": _params(rng, m)}
    return Case("families", "hermite_spline", vals, [], "hermite_spline(X, T, t)", "either",
                "hermite", {})


def _distinct_points(rng: Rng, m: int, dim: int) -> np.ndarray:
    s = magnitude(rng)
    pts = np.cumsum(rng.uniform(-1, 1, (m, dim)), axis=0) * s
    if rng.random() < 0.05:  # a chord that does not grow the total in floating point
        pts = np.zeros((m, dim))
        pts[1:, 0] = 1e17 * s
        pts[2:, -1] = np.arange(1, m - 1) * s if dim > 1 else pts[2:, -1] + np.arange(1, m - 1) * s
    return pts


def interpolate_case(rng: Rng) -> Case:
    m = int(rng.integers(3, 9))
    dim = int(rng.integers(1, 4))
    end = str(rng.choice(["natural", "chord", "parabolic", "not-a-knot", "periodic",
                          "clamped"]))
    vals: dict = {"X": _distinct_points(rng, m, dim)}
    method = str(rng.choice(["chord", "uniform", "centripetal", "array"]))
    if method == "array":
        vals["t"] = _params(rng, m + (1 if end == "periodic" else 0))
        par = "t"
    else:
        par = repr(method)
    extra = ""
    if end == "clamped":
        vals["T0"] = rng.uniform(-1, 1, dim) * magnitude(rng)
        vals["T1"] = rng.uniform(-1, 1, dim) * magnitude(rng)
        extra = ", tangents=(T0, T1)"
    expr = f"interpolate_cubic(X, parameters={par}, end={end!r}{extra})"
    return Case("families", "interpolate_cubic", vals, [], expr, "either", "interpolate",
                {"method": method, "end": end})


def cardinal_case(rng: Rng) -> Case:
    m = int(rng.integers(2, 8))
    dim = int(rng.integers(1, 4))
    closed = m >= 3 and rng.random() < 0.3
    vals: dict = {"X": _distinct_points(rng, m, dim)}
    method = str(rng.choice(["uniform", "chord", "centripetal", "array"]))
    if method == "array":
        vals["t"] = _params(rng, m + (1 if closed else 0))
        par = "t"
    else:
        par = repr(method)
    tension = float(rng.choice([0.0, -1.0, 1.0, float(rng.uniform(-1, 1))]))
    expr = f"cardinal_spline(X, {tension!r}, parameters={par}, closed={closed})"
    return Case("families", "cardinal_spline", vals, [], expr, "either", "cardinal",
                {"method": method, "closed": closed})


def bezier_case(rng: Rng) -> Case:
    p = int(rng.integers(1, 12))
    dim = int(rng.integers(1, 4))
    vals: dict = {"B": points(rng, p + 1, dim)}
    wtxt = ""
    if rng.random() < 0.3:
        vals["W"] = rng.uniform(0.2, 5.0, p + 1) if rng.random() < 0.7 else 10.0 ** rng.uniform(
            -100, 100, p + 1)
        wtxt = ", weights=W"
    a = float(rng.uniform(-5, 5))
    b = a + float(10.0 ** rng.uniform(-6, 6))
    pre = [f"z = BezierCurve(B{wtxt}, interval=({a!r}, {b!r}))"]
    op = str(rng.choice(["derivatives", "subdivide", "elevate_degree", "join", "from_bspline"]))
    if op == "derivatives":
        vals["t"] = rng.uniform(a, b, int(rng.integers(1, 4)))
        n = int(rng.integers(0, p + 2))
        expr = f"z.derivatives(t, {n})"
        args = {"op": op, "n": n}
    elif op == "subdivide":
        vals["s"] = float(rng.uniform(a, b)) if rng.random() < 0.9 else float(
            np.nextafter(a, np.inf))
        expr = "z.subdivide(s)"
        args = {"op": op}
    elif op == "join":
        vals["B2"] = points(rng, p + 1, dim)
        pre.append("z2 = BezierCurve(B2)")
        kind = str(rng.choice(["G0", "G1", "C1"]))
        expr = f"bezier.join(z, z2, {kind!r})"
        args = {"op": op, "kind": kind}
    elif op == "from_bspline":
        expr = "BezierCurve.from_bspline(z.to_bspline())"
        args = {"op": op}
    else:
        expr = "z.elevate_degree()"
        args = {"op": op}
    return Case("families", f"BezierCurve.{op}" if op != "join" else "bezier.join", vals, pre,
                expr, "either" if op in ("subdivide", "join") else "ok", "bezier", args)


def knots_case(rng: Rng) -> Case:
    op = str(rng.choice(["uniform", "clamped_uniform", "clamped_from_parameters", "find_span",
                         "greville", "multiplicities"]))
    p = int(rng.integers(1, 8))
    if op in ("uniform", "clamped_uniform"):
        n = int(rng.integers(p + 1, p + 60))
        r = rng.random()
        if r < 0.5:
            a = float(rng.uniform(-10, 10))
            dom = (a, a + float(10.0 ** rng.uniform(-5, 5)))
        else:
            a = float(10.0 ** rng.uniform(-300, 300)) * float(rng.choice([-1, 1]))
            dom = (a, a + abs(a) * float(10.0 ** rng.uniform(-17, 2)))
            if not dom[1] > dom[0] or not np.isfinite(dom[1]):
                dom = (a, float(np.nextafter(a, np.inf)))
        return Case("families", f"knots.{op}", {"dom": dom}, [], f"knots.{op}({n}, {p}, dom)",
                    "either", "knots", {"op": op, "n": n, "p": p})
    k, _ = open_knots(rng, p, p + 1 + int(rng.integers(0, 8)))
    n = k.size - p - 1
    vals: dict[str, Any] = {"K": k}
    if op == "clamped_from_parameters":
        vals = {"t": _params(rng, int(rng.integers(p + 1, p + 10)))}
        expr = f"knots.clamped_from_parameters(t, {p})"
    elif op == "find_span":
        vals["u"] = parameters_in(rng, k, p, n, 4, False)
        side = str(rng.choice(["right", "left"]))
        expr = f"knots.find_span(K, {p}, u, side={side!r})"
    elif op == "greville":
        expr = f"knots.greville(K, {p})"
    else:
        expr = "knots.multiplicities(K)"
    return Case("families", f"knots.{op}", vals, [], expr, "either" if op ==
                "clamped_from_parameters" else "ok", "knots", {"op": op, "n": n, "p": p})


def basis_case(rng: Rng) -> Case:
    p = int(rng.integers(1, 9))
    k, _ = open_knots(rng, p, p + 1 + int(rng.integers(0, 6)))
    n = k.size - p - 1
    u = parameters_in(rng, k, p, n, 3, False)
    op = str(rng.choice(["design_matrix", "basis_functions", "cox_de_boor",
                         "basis_function_derivatives"]))
    vals: dict = {"K": k, "u": u}
    side = str(rng.choice(["right", "left"]))
    if op == "design_matrix":
        nu = int(rng.integers(0, p + 2))
        expr = f"basis.design_matrix(K, {p}, u, nu={nu}, side={side!r})"
        args = {"op": op, "nu": nu, "side": side}
    elif op == "cox_de_boor":
        p = min(p, 5)
        k, _ = open_knots(rng, p, p + 1 + int(rng.integers(0, 4)))
        n = k.size - p - 1
        i = int(rng.integers(0, n))
        vals = {"K": k, "x": float(parameters_in(rng, k, p, n, 1, False)[0])}
        expr = f"basis.cox_de_boor(K, {i}, {p}, x, side={side!r})"
        args = {"op": op, "i": i, "side": side}
    else:
        pre_span = f"knots.find_span(K, {p}, u, side={side!r})"
        if op == "basis_functions":
            expr = f"basis.basis_functions(K, {p}, {pre_span}, u)"
            args = {"op": op, "side": side, "nu": 0}
        else:
            nu = int(rng.integers(0, p + 2))
            expr = f"basis.basis_function_derivatives(K, {p}, {pre_span}, u, {nu})"
            args = {"op": op, "side": side, "nu": nu}
    args["p"] = p
    return Case("families", f"basis.{op}", vals, [], expr, "ok", "basis", args)


def continuity_case(rng: Rng) -> Case:
    vals, stmt, info = curve_values(rng, closed=False, max_degree=8)
    p = info["degree"]
    k = vals["K"]
    n = k.size - p - 1
    inner = k[p + 1: n]
    a, b = float(k[p]), float(k[n])
    if inner.size and rng.random() < 0.8:
        u = float(rng.choice(inner))
    else:
        u = float(rng.uniform(a, b))
    if not a < u < b:
        u = 0.5 * a + 0.5 * b
    if not a < u < b:
        u = float(np.nextafter(a, np.inf))
    vals["u"] = u
    return Case("families", "continuity_at", vals, [stmt], "continuity_at(c, u)", "either",
                "continuity", {"info": info})


def blending_case(rng: Rng) -> Case:
    t0 = float(rng.uniform(-3, 3))
    t1 = t0 + (float(10.0 ** rng.uniform(-6, 6)) if rng.random() < 0.8 else float(
        10.0 ** rng.uniform(-300, 300)))
    if not t1 > t0:
        t1 = t0 + 1.0
    vals = {"t": rng.uniform(t0, t1, 3)}
    n = int(rng.integers(0, 5))
    return Case("families", "hermite.blending_functions", vals, [],
                f"hermite.blending_functions(t, {t0!r}, {t1!r}, n={n})", "either", "blending",
                {"t0": t0, "t1": t1, "n": n})


def segment_case(rng: Rng) -> Case:
    dim = int(rng.integers(1, 4))
    pts = points(rng, 4, dim)
    t0 = float(rng.uniform(-3, 3))
    t1 = t0 + (float(10.0 ** rng.uniform(-6, 6)) if rng.random() < 0.8 else float(
        10.0 ** rng.uniform(-300, 300)))
    if not t1 > t0:
        t1 = t0 + 1.0
    vals = {"Q": pts, "t": rng.uniform(t0, t1, 2)}
    n = int(rng.integers(0, 4))
    pre = [f"h = hermite.HermiteSegment(Q[0], Q[1], Q[2], Q[3], t0={t0!r}, t1={t1!r})"]
    return Case("families", "HermiteSegment.derivatives", vals, pre, f"h.derivatives(t, {n})",
                "ok", "segment", {"t0": t0, "t1": t1, "n": n})


FAMILIES = [(hermite_case, 2), (interpolate_case, 3), (cardinal_case, 2), (bezier_case, 3),
            (knots_case, 2), (basis_case, 2), (continuity_case, 2), (blending_case, 1),
            (segment_case, 1)]
