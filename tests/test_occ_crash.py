"""Every input known to crash or hang OCCT (REFERENCE.md), through splinecad's API.

All cases run in one subprocess with a timeout: a segfault, an abort or an
endless loop shows up as a bad return code or a timeout, and the printed lines
say which cases had already passed.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytest.importorskip("OCP")

CASES = textwrap.dedent('''
    import math, sys
    import numpy as np
    from splinecad import BSplineCurve, knots, occ, step
    from splinecad.errors import SplineError

    closed = BSplineCurve.closed([[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], 3)
    open_ = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]],
                         knots.clamped_uniform(4, 3), 3)

    def nan_occ_curve():
        g = occ.to_occ(open_)
        from OCP.gp import gp_Pnt
        g.SetPole(2, gp_Pnt(float("nan"), 0.0, 0.0))  # OCCT itself accepts NaN poles
        return g

    def expect(name, fn, error=SplineError, ok=None):
        try:
            result = fn()
        except error as exc:
            print(name, "CLEAN", type(exc).__name__, flush=True)
            return
        if ok is not None and ok(result):
            print(name, "CLEAN", "ok", flush=True)
        else:
            print(name, "NO-ERROR", flush=True)

    expect("make_edge_none", lambda: occ.to_edge(None))
    expect("from_occ_none", lambda: occ.from_occ(None))
    expect("edges_of_none", lambda: occ.bspline_edges(None))
    expect("periodic_value_inf", lambda: occ.occ_derivatives(closed, math.inf))
    expect("periodic_value_nan", lambda: occ.occ_derivatives(closed, math.nan))
    expect("periodic_value_1e300", lambda: occ.occ_derivatives(closed, 1e300),
           ok=lambda r: bool(np.isfinite(r).all()))
    expect("periodic_value_1e8", lambda: occ.occ_derivatives(closed, [1e8, -1e8], 2),
           ok=lambda r: bool(np.isfinite(r).all()))
    expect("dn_minus_one", lambda: occ.occ_derivatives(open_, 0.5, -1))
    expect("make_edge_nan", lambda: occ.to_edge(open_, math.nan, 0.5))
    expect("make_edge_reversed_range", lambda: occ.to_edge(open_, 0.8, 0.2))
    expect("make_edge_periodic_far", lambda: occ.to_edge(closed, 1e300, 1e300 + 1))
    expect("single_knot_mult_4", lambda: occ.to_occ(
        BSplineCurve(np.eye(8, 3), [0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2], 3)))
    expect("degree_26", lambda: occ.to_occ(
        BSplineCurve(np.eye(27, 3), knots.clamped_uniform(27, 26), 26)))
    expect("nan_poles_from_occt", lambda: occ.from_occ(nan_occ_curve()))
    expect("insert_knot_outside", lambda: occ.occ_insert_knot(closed, 1e300))
    expect("is_cn_negative", lambda: occ.occ_is_cn(open_, -1))
    big = BSplineCurve([[1e150, -1e-120, 0], [-1.2345678901234567e-100, 1, 5e-324],
                        [3, -0.0, 1e-310], [4, 0, 0]], knots.clamped_uniform(4, 3), 3)
    expect("step_three_digit_exponent",
           lambda: step.read_step(step.write_step(big, sys.argv[1] + "/big.step")),
           ok=lambda recs: recs[0].curve == big)
    print("DONE", flush=True)
''')

NAMES = ["make_edge_none", "from_occ_none", "edges_of_none", "periodic_value_inf",
         "periodic_value_nan", "periodic_value_1e300", "periodic_value_1e8", "dn_minus_one",
         "make_edge_nan", "make_edge_reversed_range", "make_edge_periodic_far",
         "single_knot_mult_4", "degree_26", "nan_poles_from_occt", "insert_knot_outside",
         "is_cn_negative", "step_three_digit_exponent"]


def test_known_crash_inputs_raise_cleanly(tmp_path: Path) -> None:
    res = subprocess.run([sys.executable, "-c", CASES, str(tmp_path)], capture_output=True,
                         text=True, timeout=180)
    lines = [ln for ln in res.stdout.splitlines() if ln.split(" ")[0] in NAMES + ["DONE"]]
    assert res.returncode == 0, (res.returncode, lines, res.stderr[-2000:])
    got = {ln.split(" ")[0]: ln for ln in lines}
    for name in NAMES:
        assert name in got, f"{name} never reported: {lines}"
        assert " CLEAN " in got[name], got[name]
    assert "DONE" in got
