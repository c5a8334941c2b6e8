"""The per-span Bezier forms behind arc length, against the curve's own derivatives."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from splinecad import BSplineCurve
from splinecad import strategies as sst
from splinecad._span_forms import span_forms


@given(sst.curves(degree=st.integers(1, 6), dim=3, rational=st.booleans(),
                  periodic=st.booleans()), st.lists(st.floats(0, 1), min_size=1, max_size=4))
@settings(deadline=None)
def test_local_derivatives_are_the_curves_scaled_by_the_span_width(c: BSplineCurve,
                                                                   fractions: list[float]):
    f = span_forms(c)
    x = np.array(fractions)
    span = np.arange(f.n)
    s = np.broadcast_to(x, (f.n, x.size))
    t = np.clip(f.bp[:-1, None] + f.h[:, None] * s, f.bp[:-1, None], f.bp[1:, None])
    local = f.derivatives(span, s, 2)
    ref = c.derivatives(t, 2)  # right limits: the span's own piece (t < its end)
    inner = t < f.bp[1:, None]
    for k in (1, 2):
        got = local[:, :, k] / f.h[:, None, None] ** k
        want = ref[:, :, k]
        # both carry rounding of the k-th differenced control points over h^k
        scale = np.abs(want).max(axis=(1, 2), keepdims=True) + np.abs(got).max(
            axis=(1, 2), keepdims=True)
        err = np.abs(got - want)[inner]
        assert (err <= 1e-8 * np.broadcast_to(scale, got.shape)[inner]).all()
    speeds = f.speeds(span, s)
    assert np.allclose(speeds, np.linalg.norm(local[:, :, 1], axis=-1), rtol=1e-15, atol=0)


def test_a_narrow_span_far_from_zero_keeps_its_local_parameter():
    # a line on a span 3e-9 wide at t = 2.9: its local speed is exactly its length
    c = BSplineCurve([[0.0, 0.0], [3.0, 4.0]], [2.9, 2.9, 2.9 + 3e-9, 2.9 + 3e-9], 1)
    f = span_forms(c)
    s = np.linspace(0, 1, 7)[None, :]
    assert np.abs(f.speeds(np.array([0]), s) - 5.0).max() <= 4e-16 * 5
