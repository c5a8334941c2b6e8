"""Generators: OpenCASCADE round trips and operations, STEP round trips and mutated STEP
text, off-screen renders, and concurrent first calls."""

from __future__ import annotations

from typing import Any

import numpy as np

from .cases import Case
from .helpers import MUTATIONS
from .values import Rng, curve_values, parameters_in


def occ_case(rng: Rng) -> Case:
    vals, stmt, info = curve_values(rng, max_degree=28, dims=(2, 3))
    p = info["degree"]
    op = str(rng.choice(["roundtrip", "roundtrip", "insert", "increase", "edge"]))
    args: dict[str, Any] = {"op": op, "info": info}
    if op == "roundtrip":
        expr = f"occ.from_occ(occ.to_occ(c), dim={vals['P'].shape[1]})"
        fn = "occ.to_occ/from_occ"
    elif op == "insert":
        if info["closed"]:
            n = vals["P"].shape[0]
            k = vals.get("K", np.arange(n + 1, dtype=np.float64))
            u = float(parameters_in(rng, k, 0, len(k) - 1, 1, True)[0])
        else:
            k = vals["K"]
            u = float(parameters_in(rng, k, p, k.size - p - 1, 1, False)[0])
        vals["u"] = u
        times = int(rng.integers(1, 3))
        expr = f"occ.occ_insert_knot(c, u, {times})"
        fn = "occ.occ_insert_knot"
        args["count"] = times
    elif op == "increase":
        to = p + int(rng.integers(1, 4))
        expr = f"occ.occ_increase_degree(c, {to})"
        fn = "occ.occ_increase_degree"
        args["count"] = to - p
    else:
        expr = "occ.to_edge(c)"
        fn = "occ.to_edge"
    return Case("occ", fn, vals, [stmt], expr, "either", "occ", args)


def step_roundtrip_case(rng: Rng) -> Case:
    vals, stmt, info = curve_values(rng, max_degree=25, dims=(3, 3))
    pre = [stmt, "d = tempfile.mkdtemp()"]
    expr = "step.read_step(step.write_step([c], d + '/c.step'))"
    return Case("step", "step.write_step/read_step", vals, pre, expr, "either", "step",
                {"info": info})


def step_mutation_case(rng: Rng) -> Case:
    vals, stmt, info = curve_values(rng, max_degree=8, rational=rng.random() < 0.3,
                                    dims=(3, 3))
    op = str(rng.choice(MUTATIONS))
    pos = float(rng.random())
    seed = int(rng.integers(2**31))
    pre = [stmt, "d = tempfile.mkdtemp()",
           f"path = mutate_step(c, {op!r}, {pos!r}, {seed}, d + '/m.step')"]
    return Case("step-mutation", "step.read_step", vals, pre, "step.read_step(path)", "either",
                "step-mutated", {"op": op}, isolate=True)


def render_case(rng: Rng) -> Case:
    vals, stmt, info = curve_values(rng, max_degree=6, closed=False, dims=(2, 3))
    return Case("render", "plot.render_curve", vals, [stmt],
                "len(plot.render_curve(c, window_size=(160, 120)))", "either", None, {},
                isolate=True)


def thread_case(rng: Rng) -> Case:
    vals, stmt, info = curve_values(rng, max_degree=8, closed=False)
    k = vals["K"]
    p = info["degree"]
    vals["t"] = parameters_in(rng, k, p, k.size - p - 1, 20, False)
    return Case("threads", "BSplineCurve.__call__ (threads)", vals, [stmt],
                "threaded_first_call(c, t)", "ok", "threads", {})
