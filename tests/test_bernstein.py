"""Points of rational curves in the per-span Bernstein form (splinecad/_bernstein.py).

Oracle: exact arithmetic on the same float data
(:func:`validation.accuracy.exact_local`), bound: a few units of 2^-52 of the
natural scale (as tests/test_eval_accuracy.py); and the general kernel
(``derivatives(t, 0)``) for the points the Bernstein form hands back to it.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from test_eval_accuracy import assert_accurate

from splinecad import BSplineCurve
from splinecad import strategies as sst
from splinecad._bernstein import BERNSTEIN_MAX_DEGREE
from splinecad.validation.accuracy import EPS


def test_rational_points_use_the_bernstein_form_up_to_its_degree() -> None:
    for p, expect in ((3, True), (BERNSTEIN_MAX_DEGREE, True), (BERNSTEIN_MAX_DEGREE + 1, False)):
        n = p + 4
        kn = np.concatenate([np.zeros(p + 1), [0.3, 0.5, 0.7], np.ones(p + 1)])
        c = BSplineCurve(np.random.default_rng(p).normal(size=(n, 2)), kn, p,
                         weights=np.linspace(0.5, 2.0, n))
        c(0.5)
        assert (c._eval_data(0)["spans"].bern is not None) is expect
        t = np.linspace(0, 1, 101)
        assert np.allclose(c(t), c.derivatives(t, 0)[:, 0], rtol=0, atol=8 * EPS * 4)
        assert_accurate(c, [(0.31, "right"), (0.5, "right"), (0.0, "right")], 0)


def test_limit_at_a_full_multiplicity_knot_is_the_control_point() -> None:
    """Weights 1e6 apart: the power form lost 1e-9 here (repro_horner_accuracy (c))."""
    w = [4.342951012137247e05, 8.187815019600725e-02, 1.235440587786392e02, 1.0e-6,
         1.864180645759968e00]
    pts = [[1.4258138053362502e-06, 3.0], [-1.6627278315572700e-06, -2.0],
           [-1.5442006695806976e-06, 1.0], [7.0e-7, 0.5], [-1.1367057320703811e-06, 4.0]]
    kn = [0.0, 0.0, 0.0, 0.4, 0.4, 1.0, 1.0, 1.0]  # quadratic, double knot at 0.4: C0
    c = BSplineCurve(pts, kn, 2, weights=w)
    got = c(np.array([0.0, 0.4, 1.0]))
    for row, j in zip(got, (0, 2, 4)):
        assert np.all(np.abs(row - pts[j]) <= 2 * EPS * np.abs(pts[j])), (row, pts[j])
    assert_accurate(c, [(0.4, "right"), (0.4 + 1e-12, "right"), (0.2, "right")], 0)


def test_points_the_bernstein_form_hands_back() -> None:
    """Spans narrower than 2^-1000, weight sums below TINY_WEIGHT, sums that overflow:
    the general kernel evaluates them, and the result is the same as derivatives(t, 0)."""
    narrow = BSplineCurve([[0.0], [1.0], [3.0], [2.0]], [0, 0, 0, 1e-305, 1e-305 * 2, 1e-305 * 2,
                                                         1e-305 * 2], 2, weights=[1, 2, 1, 3])
    t = np.array([0.0, 3e-306, 1e-305, 1.5e-305, 2e-305])
    assert np.array_equal(narrow(t), narrow.derivatives(t, 0)[:, 0])
    assert_accurate(narrow, [(float(x), "right") for x in t[:-1]], 0)
    tiny = BSplineCurve([[1.0], [2.0], [4.0]], [0, 0, 0, 1, 1, 1], 2,
                        weights=[1e-300, 1e300, 1e-300])
    t = np.array([0.0, 1e-300, 0.5, 1.0])
    assert np.array_equal(tiny(t), tiny.derivatives(t, 0)[:, 0])
    huge = BSplineCurve([[1.7e308], [-1.7e308], [1.7e308]], [0, 0, 0, 1, 1, 1], 2,
                        weights=[1.0, 3.0, 1.0])
    t = np.linspace(0, 1, 9)
    assert np.isfinite(huge(t)).all()
    assert np.array_equal(huge(t), huge.derivatives(t, 0)[:, 0])


@given(sst.curves(degree=st.integers(1, BERNSTEIN_MAX_DEGREE), dim=st.integers(1, 3),
                  rational=True, generic=True), st.lists(st.floats(0, 1), min_size=1,
                                                         max_size=6))
def test_rational_points_agree_with_exact_arithmetic(curve: BSplineCurve,
                                                     where: list[float]) -> None:
    a, b = curve.domain
    us = [a + f * (b - a) for f in where]
    us = [a if curve.is_periodic and x >= b else min(x, b) for x in us]
    kn = np.unique(curve.knots[(curve.knots >= a) & (curve.knots < b)])
    assert_accurate(curve, [(float(x), "right") for x in us + list(kn[:4])], 0)
