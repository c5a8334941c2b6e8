"""Regressions from the held-out fuzz run of issue 10 on seed 61843.

Each input can be regenerated with
``python -m splinecad.validation.fuzz --seed 61843 --start INDEX --inputs 1``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from splinecad import BSplineCurve
from splinecad.continuity import continuity_at

P13171 = [[9.020127919203942e+284, 2.33362970745547e+285, 1.7570518843740918e+285],
          [-1.4126857210898718e+285, 1.1762326773133975e+285, -1.1497275189013145e+285],
          [1.6490891564311762e+285, -1.932507536592027e+285, 2.0018145416695967e+285],
          [-7.049017659500195e+284, 1.6645821392928222e+285, -1.2643931094522349e+285],
          [-2.1555191382973332e+285, 1.2230979305018548e+285, -1.1734986764232885e+285],
          [2.2425967428897775e+285, 1.6131491571674657e+285, 7.878530060906266e+284],
          [2.5947550898552098e+284, 5.8067530154549836e+284, 1.0166603282615904e+285]]
K13171 = [0.0, 0.0, 0.0, 0.44920340436037953, 0.44920340436037953, 0.44920340436037953,
          0.5099719065631129, 1.0, 1.0, 1.0]
W13171 = [7.5905111324242936e-239, 3.1082287529388216e-241, 2.6288340940185834e-241,
          1.0309262586542256e-239, 2.7771124803947975e-241, 3.054021891565211e-238,
          1.8879800630203223e-240]


@pytest.mark.parametrize("e", [0, 400, 700])
def test_continuity_with_tiny_weights_sees_a_gap(e: int) -> None:
    # index 13171: weights near 1e-239 (a real gap at a knot of
    # multiplicity degree + 1): the removal test's norm of homogeneous mismatches
    # squared them to 0 and called the knot removable, "C-inf G2"; a common factor of
    # the weights (2^e, exact) must not change the verdict
    u = K13171[3]
    c = BSplineCurve(P13171, K13171, 2, weights=np.array(W13171) * 2.0**e)
    left = c.derivatives(u, 0, side="left")[0, 0]
    right = c.derivatives(u, 0, side="right")[0, 0]
    gap = float(np.hypot.reduce((left - right) / 2.0**900)) * 2.0**900
    assert gap > 0.3 * c.size
    r = continuity_at(c, u)
    assert r.parametric == -1 and not math.isinf(r.parametric)
    assert "gap" in str(r)


def test_continuity_with_tiny_weights_keeps_a_smooth_knot_smooth() -> None:
    # the same tiny weights on a curve whose knot was inserted: still C-inf there
    c = BSplineCurve(P13171, K13171, 2, weights=W13171)
    u = 0.7
    refined = c.insert_knot(u)
    assert continuity_at(refined, u).parametric == math.inf


def _exact_basis_derivative(kn: list, i: int, q: int, x, k: int):
    """k-th derivative of N_{i,q} at x (right limit) by the seed's recursion, in mpmath."""
    import mpmath as mp

    if k > q:
        return mp.mpf(0)
    if q == 0:
        return mp.mpf(1) if kn[i] <= x < kn[i + 1] else mp.mpf(0)
    d1, d2 = kn[i + q] - kn[i], kn[i + q + 1] - kn[i + 1]
    out = mp.mpf(0)
    if k == 0:
        if d1:
            out += (x - kn[i]) / d1 * _exact_basis_derivative(kn, i, q - 1, x, 0)
        if d2:
            out += (kn[i + q + 1] - x) / d2 * _exact_basis_derivative(kn, i + 1, q - 1, x, 0)
        return out
    if d1:
        out += q / d1 * _exact_basis_derivative(kn, i, q - 1, x, k - 1)
    if d2:
        out -= q / d2 * _exact_basis_derivative(kn, i + 1, q - 1, x, k - 1)
    return out


@pytest.mark.parametrize("scale", [1.0, 2.0**-143, 2.0**-200])
def test_high_order_basis_derivatives_next_to_long_spans(scale: float) -> None:
    # seed 73331 input 85137: degree 8 at knots 1.7e43 (spans 3.9e40), order 8: the
    # values are near 6e-319 and A2.3 computed them through subnormal intermediates,
    # 11% off; now each entry within a rounding of the exact value (the last one into
    # the subnormal range: half an ulp of 5e-324). The same knots scaled near 1
    # and to 2^-143, 2^-200: the same relative accuracy where the values are normal floats.
    import mpmath as mp

    from splinecad import basis, knots

    mp.mp.prec = 300
    kn = np.array([1.697356831972347e+43] * 9 + [1.7012112526268193e+43] * 8
                  + [1.705065673281292e+43] * 9) * scale
    p, u = 8, kn[9]
    span = int(knots.find_span(kn, p, np.array([u]), side="right")[0])
    got = basis.basis_function_derivatives(kn, p, span, np.array([u]), 8)[0]
    km = [mp.mpf(float(v)) for v in kn]
    for k in range(9):
        for j in range(p + 1):
            exact = _exact_basis_derivative(km, span - p + j, p, mp.mpf(float(u)), k)
            err = abs(mp.mpf(float(got[k, j])) - exact)
            assert err <= 1e-13 * abs(exact) + 2.5e-324, (k, j, float(got[k, j]), exact)
