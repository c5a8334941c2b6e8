"""Regressions from the held-out fuzz run of issue 10 on seed 97804 (100,000 inputs).

``tests/data/fuzz_97804_cases.json`` holds each finding's input (and the three
seed-73331 ``elevate_degree`` refusals left open after that run), judged here
by the fuzz suite's own oracle; regenerate one with ``python -m
splinecad.validation.fuzz --seed SEED --start INDEX --inputs 1``.  Kinds marked
"(referee)" were defects of the oracle, fixed there.
"""

from __future__ import annotations

import json
import tempfile
from fractions import Fraction
from pathlib import Path

import mpmath
import numpy as np
import pytest

from splinecad import BSplineCurve, _elevate, step
from splinecad.validation.fuzz.cases import Case
from splinecad.validation.fuzz.exact import reference
from splinecad.validation.fuzz.oracles import step_check
from splinecad.validation.fuzz.worker import base_namespace, run_case

DATA = json.loads((Path(__file__).parent / "data" / "fuzz_97804_cases.json").read_text())


def _case(entry: dict) -> Case:
    vals = {k: np.array(v["array"], dtype=float) if isinstance(v, dict) else v
            for k, v in entry["values"].items()}
    case = Case(entry["family"], entry["function"], vals, list(entry["pre"]), entry["expr"],
                entry["expect"], entry["oracle"], dict(entry["args"]))
    case.seed, case.index = entry["seed"], entry["index"]
    return case


@pytest.mark.parametrize("entry", DATA["cases"],
                         ids=[f"{c['seed']}-{c['index']}" for c in DATA["cases"]])
def test_fuzz_97804_finding_is_fixed(entry: dict) -> None:
    outcome, found = run_case(_case(entry), base_namespace())
    assert outcome == "passed", (entry["index"], [(f["kind"], f["signature"], f["detail"])
                                                  for f in found])


# -- elevate_degree of rational curves with weights far apart ----------------------------
def _exact_elevation(c: BSplineCurve) -> list[list[Fraction]]:
    """Homogeneous control points of c elevated once, in exact rationals.

    Independent of the knot-insertion path under test: the definition
    Q_j = (1/q) sum_r f(W_j without W_j[r]) (W_j the new knots j+1 .. j+q, f the
    blossom of a piece on a span inside the new basis function's support, by de
    Boor's algorithm), every step exact in Fractions, so its extrapolation costs nothing.
    """
    p = c.degree
    q = p + 1
    kn = [Fraction(float(x)) for x in c.knots]
    w = np.asarray(c.weights)
    hom = [[Fraction(float(x)) * Fraction(float(wi)) for x in row] + [Fraction(float(wi))]
           for row, wi in zip(np.asarray(c.control_points), w)]
    vals, mult = np.unique(c.knots, return_counts=True)
    k2 = [Fraction(float(v)) for v, m in zip(vals, mult) for _ in range(m + 1)]
    n2 = len(k2) - q - 1
    spans = [i for i in range(p, len(kn) - p - 1) if kn[i] < kn[i + 1]]
    out = []
    for j in range(n2):
        win = k2[j + 1: j + 1 + q]
        mid = sum(win) / q
        inside = [i for i in spans if k2[j] <= kn[i] and kn[i + 1] <= k2[j + q + 1]]
        span = min(inside, key=lambda i: abs((kn[i] + kn[i + 1]) / 2 - mid))
        acc = [Fraction(0)] * len(hom[0])
        for omit in range(q):
            sub = win[:omit] + win[omit + 1:]
            d = [list(hom[span - p + i]) for i in range(p + 1)]
            for r in range(1, p + 1):
                for i in range(p, r - 1, -1):
                    ii = span - p + i
                    al = (sub[r - 1] - kn[ii]) / (kn[ii + p + 1 - r] - kn[ii])
                    d[i] = [(1 - al) * x + al * y for x, y in zip(d[i - 1], d[i])]
            acc = [a + b for a, b in zip(acc, d[p])]
        out.append([a / q for a in acc])
    return out


@pytest.mark.parametrize("seed", [3, 4])
def test_elevation_of_widely_spread_weights_is_accurate(seed: int) -> None:
    # weights 1e-150..1e150 under one basis function: the float blossom's extrapolating
    # de Boor steps leave the small new weights as rounding noise of the large ones
    # (negative here); the knot-insertion path keeps every weight to a few ulps
    rng = np.random.default_rng(seed)
    p, n = 5, 9
    k = np.concatenate([[0.0] * (p + 1), np.sort(rng.uniform(0.05, 0.95, n - p - 1)),
                        [1.0] * (p + 1)])
    pts = rng.uniform(-1, 1, (n, 2))
    w = 10.0 ** rng.uniform(-150, 150, n)
    c = BSplineCurve(pts, k, p, weights=w)
    data = c._eval_data()
    vals, mult = np.unique(k, return_counts=True)
    k2 = np.repeat(vals, mult + 1)
    n2 = k2.size - p - 2
    hom = np.hstack([pts * w[:, None], w[:, None]])
    blossom = np.empty((n2, 3))
    _elevate._elevate_once(hom, k, p, data["bp"], data["bpidx"], k2, n2, 0.0, blossom)
    assert _elevate.lost_weights(blossom, hom)  # the case the insertion path is for
    up = c.elevate_degree()
    exact = _exact_elevation(c)
    assert up.weights is not None and (up.weights > 0).all()
    for j, row in enumerate(exact):
        assert abs(Fraction(float(up.weights[j])) / row[-1] - 1) < 64 * 2.0**-52
        for d in range(2):
            pt = row[d] / row[-1]
            assert abs(Fraction(float(up.control_points[j, d])) - pt) < 64 * 2.0**-52


def test_insertion_path_matches_the_blossom_where_both_are_accurate() -> None:
    # moderate weights (1e-3..1e3), repeated interior knots and a break (an interior knot
    # of multiplicity degree + 1 at degree 1): both algorithms agree to rounding
    rng = np.random.default_rng(11)
    for p, k in [(1, [0, 0, 0.2, 0.2, 1, 1]), (3, [0, 0, 0, 0, 0.3, 0.3, 0.6, 1, 1, 1, 1]),
                 (4, [0] * 5 + [0.5] * 4 + [1] * 5)]:
        k = np.array(k, dtype=float)
        n = k.size - p - 1
        pts = rng.uniform(-1, 1, (n, 3))
        w = 10.0 ** rng.uniform(-3, 3, n)
        hom = np.hstack([pts * w[:, None], w[:, None]])
        c = BSplineCurve(pts, k, p, weights=w)
        data = c._eval_data()
        vals, mult = np.unique(k, return_counts=True)
        k2 = np.repeat(vals, mult + 1)
        n2 = k2.size - p - 2
        a = np.empty((n2, 4))
        _elevate._elevate_once(hom, k, p, data["bp"], data["bpidx"], k2, n2, 0.0, a)
        b = _elevate.elevate_once_convex(hom, k, p, k2, n2)
        assert np.allclose(a, b, rtol=1e-13, atol=1e-13 * np.abs(hom).max())


# -- the referee's rational derivatives of high order ------------------------------------
def test_referee_high_order_rational_derivatives_are_exact() -> None:
    # the referee sums the quotient rule only up to the degree (the weight's higher
    # derivatives are exact zeros); for a rational line x = P0 + (P1 - P0) s(t),
    # s = w1 t / W, W = w0 + (w1 - w0) t: s^(k) = (-1)^(k+1) k! w0 w1 d^(k-1) / W^(k+1)
    w0, w1 = 4.294759843021004, 4.329383859311621
    p0, p1 = 8.976871711094218e-06, -4.693399700092217e-05
    c = BSplineCurve([[p0], [p1]], [0.0, 0.0, 1.0, 1.0], 1, weights=[w0, w1])
    t = 0.12015410794920522
    n = 60
    ref = reference(c, t, n)
    with mpmath.workprec(400):
        d = mpmath.mpf(w1) - w0
        big_w = w0 + d * mpmath.mpf(t)
        for k in range(1, n + 1):
            s_k = (-1) ** (k + 1) * mpmath.factorial(k) * w0 * w1 * d ** (k - 1) / big_w ** (k + 1)
            exact = (mpmath.mpf(p1) - p0) * s_k
            assert abs(float(ref.value[k][0]) - float(exact)) <= 1e-15 * abs(float(exact))


# -- the referee's STEP round trip --------------------------------------------------------
def test_step_round_trip_of_an_open_curve_read_back_closed() -> None:
    # an open unclamped curve whose first degree control points equal its last ones is
    # exactly the unwrapped form of a closed curve: read_step(periodic=True) documents
    # returning that closed curve (same arrays, same geometry); the referee accepts it,
    # and still refuses a read-back curve that differs
    p = np.full((11, 3), [-281.1069045453534, 153.8745276546172, 114.1466091257465])
    c = BSplineCurve(p, np.arange(-3, 12) / 8.0, 3)
    with tempfile.TemporaryDirectory() as d:
        recs = step.read_step(step.write_step([c], d + "/c.step"))
    assert recs[0].curve.is_periodic and not c.is_periodic
    assert step_check({"c": c, "result": recs}, {}) == []
    moved = BSplineCurve.closed(p[:8] + [1.0, 0.0, 0.0], 3, knots=np.arange(0, 9) / 8.0)
    rec = type(recs[0])(**{**recs[0].__dict__, "curve": moved})
    assert step_check({"c": c, "result": [rec]}, {})
