"""Generators of valid-but-extreme inputs: curve evaluation and curve operations."""

from __future__ import annotations

import numpy as np

from .cases import Case
from .values import Rng, curve_values, parameters_in


def _curve(rng: Rng, **kw: object) -> tuple[dict, list[str], dict, np.ndarray, int, int]:
    vals, stmt, info = curve_values(rng, **kw)  # type: ignore[arg-type]
    p = info["degree"]
    if info["closed"]:
        n = vals["P"].shape[0]
        tau = vals.get("K", np.arange(n + 1, dtype=np.float64))
        # parameters are drawn from one period: knots tau, "n" = len(tau) - 1 with p = 0
        return vals, [stmt], info, np.asarray(tau), 0, len(tau) - 1
    k = vals["K"]
    return vals, [stmt], info, k, p, k.size - p - 1


def eval_case(rng: Rng) -> Case:
    """``c.derivatives(t, n, side=...)`` or ``c(t)`` of a valid curve, against exact arithmetic."""
    vals, pre, info, k, p0, n0 = _curve(rng)
    p = info["degree"]
    count = int(rng.integers(1, 4)) if p <= 10 else 1
    t = parameters_in(rng, k, p0, n0, count, info["closed"])
    side = "left" if rng.random() < 0.3 else "right"
    if info["closed"] and side == "left":
        t = np.where(t == k[p0], k[n0], t)
    r = rng.random()
    if r < 0.0005:
        n = int(rng.choice([171, 400, 1100]))
    elif r < 0.1:
        n = p + int(rng.integers(1, 4))
    else:
        n = int(rng.integers(0, min(p, 4) + 1))
    wrap = False
    if info["closed"] and rng.random() < 0.15:
        period = float(k[-1] - k[0])
        shift = float(rng.choice([-3, -1, 1, 2, 7])) * period
        if np.all(np.isfinite(t + shift)):
            t = t + shift
            wrap = True
    vals["t"] = t if rng.random() < 0.7 else (float(t[0]) if t.size else t)
    if n == 0 and side == "right" and rng.random() < 0.5:
        expr = "c(t)"
        fn = "BSplineCurve.__call__"
    else:
        expr = f"c.derivatives(t, {n}" + (", side='left')" if side == "left" else ")")
        fn = "BSplineCurve.derivatives"
    return Case("eval", fn, vals, pre, expr, "ok", "derivatives",
                {"n": n, "side": side, "wrap": wrap, "info": info})


OPS = ["insert_knot", "refine", "elevate_degree", "split", "bezier_segments", "reversed",
       "derivative_curve", "transformed", "clamped", "size", "pickle", "hash"]


def op_case(rng: Rng) -> Case:
    """A curve operation on a valid curve: the result must be valid and the same geometry."""
    vals, pre, info, k, p0, n0 = _curve(rng, max_degree=14)
    p = info["degree"]
    op = str(rng.choice(OPS))
    a, b = float(k[p0]), float(k[n0])
    expect = "either"
    args: dict = {"op": op, "info": info}
    if op == "insert_knot":
        u = float(parameters_in(rng, k, p0, n0, 1, False)[0])
        vals["u"] = u
        times = int(rng.integers(1, p + 2))
        expr = f"c.insert_knot(u, {times})"
        args["count"] = times
    elif op == "refine":
        vals["new"] = parameters_in(rng, k, p0, n0, int(rng.integers(1, 6)), info["closed"])
        expr = "c.refine(new)"
        args["count"] = vals["new"].size
    elif op == "elevate_degree":
        times = int(rng.integers(1, 4)) if rng.random() < 0.9995 else 10**6
        expr = f"c.elevate_degree({times})"
        args["count"] = times
        expect = "either" if times > 3 else "ok"
    elif op == "split":
        r = rng.random()
        if r < 0.1:
            u = float(np.nextafter(a, np.inf))
        elif r < 0.2:
            u = float(np.nextafter(b, -np.inf))
        else:
            u = float(parameters_in(rng, k, p0, n0, 1, False)[0])
        vals["u"] = u
        expr = "c.split(u)"
        args["count"] = p + 1
    elif op == "transformed":
        d = vals["P"].shape[1]
        s = float(10.0 ** rng.uniform(-3, 3)) if rng.random() < 0.8 else float(
            10.0 ** rng.uniform(-300, 300))
        mat = rng.uniform(-1, 1, (d, d + 1)) * s
        vals["A"] = mat
        expr = "c.transformed(A)"
        pmax = float(np.abs(vals["P"]).max())
        bound = float(np.abs(mat).max()) * (pmax + 1) * (d + 1)
        expect = "ok" if bound < 1e300 else "either"
    elif op == "size":
        expr = "c.size"
        expect = "ok"
    elif op == "pickle":
        expr = "pickle.loads(pickle.dumps(c)) == c"
        expect = "ok"
    elif op == "hash":
        expr = "(c, c)"
        if not info["closed"] and not info["rational"]:
            vals["P"] = np.where(vals["P"] == 0, -0.0 if rng.random() < 0.5 else 0.0, vals["P"])
            vals["K"] = np.where(vals["K"] == 0, -0.0, vals["K"])
            expr = f"(c, BSplineCurve(np.where(P == 0, 0.0, P), np.where(K == 0, 0.0, K), {p}))"
        expect = "ok"
    else:
        expr = f"c.{op}()"
        expect = "ok" if op in ("reversed", "clamped", "bezier_segments") else "either"
    fn = "BSplineCurve." + ("__hash__" if op == "hash" else "__reduce__" if op == "pickle"
                            else op)
    return Case("ops", fn, vals, pre, expr, expect, "operation", args)  # type: ignore[arg-type]
