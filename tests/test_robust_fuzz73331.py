"""Regressions from the held-out fuzz run of issue 10 (seed 73331, 100,000 inputs).

Every wrong-result / nonfinite kind that run found, as its shortest reproducer,
judged by the fuzz suite's own oracle (exact 256-bit-or-more evaluation, same
geometry after an operation): ``tests/data/fuzz_73331_cases.json`` holds the
inputs (regenerate one with ``python -m splinecad.validation.fuzz --seed 73331
--start INDEX --inputs 1``).  Kinds marked "(referee)" were defects of the
oracle, fixed there; "(refused)" ones were valid inputs refused with a
SplineError.  The explicit tests below pin the numbers of the main kinds.
"""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from splinecad import BSplineCurve, hermite, knots
from splinecad.bezier import BezierCurve
from splinecad.errors import KnotVectorError
from splinecad.validation.fuzz.cases import Case
from splinecad.validation.fuzz.exact import compare, reference
from splinecad.validation.fuzz.worker import base_namespace, run_case

DATA = json.loads((Path(__file__).parent / "data" / "fuzz_73331_cases.json").read_text())


def _case(entry: dict) -> Case:
    vals = {k: np.array(v["array"], dtype=float) if isinstance(v, dict) else v
            for k, v in entry["values"].items()}
    case = Case(entry["family"], entry["function"], vals, list(entry["pre"]), entry["expr"],
                entry["expect"], entry["oracle"], dict(entry["args"]))
    case.seed, case.index = DATA["seed"], entry["index"]
    return case


@pytest.fixture(scope="module")
def base() -> dict:
    return base_namespace()


@pytest.mark.parametrize("entry", DATA["cases"], ids=[c["kind"] for c in DATA["cases"]])
def test_fuzz_73331_kind_is_fixed(entry: dict, base: dict) -> None:
    outcome, found = run_case(_case(entry), base)
    assert outcome == "passed", (entry["index"], [(f["kind"], f["signature"], f["detail"])
                                                  for f in found])


def _curve(index: int) -> BSplineCurve:
    entry = next(c for c in DATA["cases"] if c["index"] == index)
    ns = dict(base_namespace())
    ns.update(_case(entry).values)
    for stmt in entry["pre"]:
        exec(stmt, ns)
    return ns["c"] if "c" in ns else ns["z"]


def test_clamped_from_parameters_refuses_knots_closer_than_min_gap() -> None:
    with pytest.raises(KnotVectorError, match="closer than the smallest normal float"):
        knots.clamped_from_parameters(np.array([0.0, 5e-324, 1e-323, 1.5e-323]), 2)
    # the window averages are monotone and stay in the parameter range
    t = np.array([1e16, 1e16 + 2, 1e16 + 4, 1e16 + 6, 1e16 + 8, 1e16 + 10])
    k = knots.clamped_from_parameters(t, 3)
    assert (np.diff(k) >= 0).all() and k[0] == t[0] and k[-1] == t[-1]
    assert knots.clamped_from_parameters([0, 1, 2, 3, 4], 3).tolist() == [0, 0, 0, 0, 2, 4, 4,
                                                                          4, 4]


def test_rational_derivative_with_one_dominant_weight() -> None:
    # index 4172: weights 1.5e105 and 3.4e-186 at the end of knots 1e-307 apart; the plain
    # quotient rule gave D1 = -3.9e291 (rounding of C times w'), the referee said 0
    c = _curve(4172)
    t = 8.455280662327365e-307
    d = c.derivatives(t, 2)
    ref = reference(c, t, 2)
    assert float(ref.value[1][0]) == pytest.approx(-636406942921947.1, rel=1e-12)
    assert d[1, 0] == pytest.approx(-636406942921947.1, rel=1e-12)
    assert d[1, 1] == pytest.approx(-2.8231118237417076e16, rel=1e-12)
    assert compare(d, ref)[0] is None
    assert np.isinf(d[2]).all()  # the exact D2 (~1e448) overflows


def test_rational_derivatives_never_nan_for_finite_data() -> None:
    for index in (22827, 8660, 22440):
        c = _curve(index)
        entry = next(e for e in DATA["cases"] if e["index"] == index)
        t = np.atleast_1d(np.asarray(entry["values"]["t"]["array"] if isinstance(
            entry["values"]["t"], dict) else entry["values"]["t"], dtype=float))
        side = entry["args"]["side"]
        d = c.derivatives(t, entry["args"]["n"], side=side)
        assert not np.isnan(d).any(), index
    # weights 1e-300 / 1e300 / 1e-300 on coordinates 1e200: D1 is finite, D2 overflows
    pts = [[1e200, 0.0], [2e200, 1e200], [3e200, 0.0]]
    c = BSplineCurve(pts, [0, 0, 0, 1, 1, 1], 2, weights=[1e-300, 1e300, 1e-300])
    d = c.derivatives(1e-300, 2)
    assert d[1].tolist() == pytest.approx([5e199, 5e199], rel=1e-14)
    assert (d[2] == -np.inf).all()


def test_rational_bezier_evaluates_far_from_unit_scale() -> None:
    # index 13831: P 7e239 times w 9e77 overflowed: -inf for -4.698e239
    z = _curve(13831)
    got = z(-1.999831606711018)
    ref = reference(z.to_bspline(), -1.999831606711018, 0)
    assert np.isfinite(got).all() and float(got[0]) == pytest.approx(float(ref.value[0][0]),
                                                                     rel=1e-12)
    up = z.elevate_degree()
    assert np.isfinite(up.control_points).all()
    left, right = z.subdivide(-2.0)
    t = np.linspace(-2.0130332655621395, -2.0, 5)
    assert np.allclose(left(t), z(t), rtol=1e-12, atol=0)
    assert isinstance(right, BezierCurve)


def test_hermite_factors_beyond_the_float_range() -> None:
    # index 60089: 6 / dt^2 = 8e-460 underflowed, D3 = 6 (T0 + T1) / dt^2 = 3.45e-249 was 0
    q = np.array([[-3.063924503325282e210], [-1.021308167775094e210],
                  [1.0213081677750936e210], [3.063924503325282e210]])
    h = hermite.HermiteSegment(q[0], q[1], q[2], q[3], t0=-1.9846159689680452,
                               t1=8.425075567449557e229)
    d3 = h.derivatives(np.array([7.21877725547359e229]), 3)[0, 3, 0]
    assert d3 == pytest.approx(3.453189701556702e-249, rel=1e-13)
    # index 12300: 1/dt/dt/dt rounded into the subnormal range, then times 12
    t0, t1 = 0.2396489829617039, 1.4801446941697326e158
    b = hermite.blending_functions(np.array([4.5441629629315586e157]), t0, t1, n=3)
    exact = Fraction(6) / (Fraction(t1) - Fraction(t0)) ** 2  # d3/dt3 of the tangent term
    assert abs(Fraction(float(b[0, 2])) - exact) <= Fraction(5e-324)
    assert abs(Fraction(float(b[0, 0])) - 2 * exact / (Fraction(t1) - Fraction(t0))) <= Fraction(
        5e-324)
