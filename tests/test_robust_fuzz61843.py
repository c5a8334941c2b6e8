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
