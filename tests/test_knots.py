"""splinecad.knots: constructors, multiplicities, spans, Greville points.

Oracles: the definitions written out directly (brute-force span search by the
inequalities, averages of knots computed one by one, The NURBS Book eq. 9.8
term by term).
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from splinecad import knots
from splinecad import strategies as sst

KNOTS = st.integers(1, 8).flatmap(
    lambda p: sst.knot_vectors(st.integers(p + 3, p + 10), p, "any").map(lambda k: (k, p)))


# -- Greville abscissae ------------------------------------------------------------------
@given(KNOTS)
def test_greville_is_the_average_of_degree_knots(case):
    k, p = case
    n = k.size - p - 1
    g = knots.greville(k, p)
    assert g.shape == (n,)
    for i in range(n):
        window = k[i + 1: i + p + 1]
        assert abs(g[i] - window.mean()) <= 1e-15 * max(1.0, np.abs(window).max())
        # never outside its knots (so never outside the support of N_i)
        assert window[0] <= g[i] <= window[-1]
        if window[0] == window[-1]:
            assert g[i] == window[0]


def test_greville_of_repeated_knots_is_exact():
    """Regression: the cumulative-sum formula gave 0.4999999999999999 for three 0.5s."""
    k = np.array([0, 0, 0, 1 / 6, 1 / 6, 1 / 6, 1 / 3, 0.5, 0.5, 0.5, 2 / 3, 5 / 6, 1, 1, 1])
    g = knots.greville(k, 2)
    assert g[7] == 0.5 and g[6] == 0.5
    assert g[2] == 1 / 6 and g[3] == 1 / 6
    assert g[0] == 0.0 and g[-1] == 1.0
