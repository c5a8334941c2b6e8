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
def test_span_forms_give_the_curves_derivatives(c: BSplineCurve, fractions: list[float]):
    f = span_forms(c)
    x = np.array(fractions)
    span = np.arange(f.n)
    s = np.broadcast_to(x, (f.n, x.size))
    t = np.clip(f.bp[:-1, None] + f.h[:, None] * s, f.bp[:-1, None], f.bp[1:, None])
    # the curve is evaluated at t rounded to a float: compare at that point's own local
    # parameter (t - t_s is exact, the division rounds once)
    s = (t - f.bp[:-1, None]) / f.h[:, None]
    local = f.derivatives(span, s, 2)
    ref = c.derivatives(t, 2)  # right limits: the span's own piece (t < its end)
    inner = t < f.bp[1:, None]
    for k in (1, 2):
        got = local[:, :, k]
        want = ref[:, :, k]
        # both from the k-th differenced control points: rounding relative to the span's
        # largest k-th derivative, however narrow the span
        scale = np.abs(want).max(axis=(1, 2), keepdims=True) + np.abs(got).max(
            axis=(1, 2), keepdims=True)
        err = np.abs(got - want)[inner]
        assert (err <= 1e-9 * np.broadcast_to(scale, got.shape)[inner]).all()
    speeds = f.speeds(span, s)
    assert np.allclose(speeds, np.linalg.norm(local[:, :, 1], axis=-1), rtol=1e-15, atol=0)


def test_narrow_spans_far_from_zero():
    # a line on a span 3e-9 wide at t = 2.9: its speed is its length over the width
    h = (2.9 + 3e-9) - 2.9
    c = BSplineCurve([[0.0, 0.0], [3.0, 4.0]], [2.9, 2.9, 2.9 + 3e-9, 2.9 + 3e-9], 1)
    f = span_forms(c)
    s = np.linspace(0, 1, 7)[None, :]
    assert np.abs(f.speeds(np.array([0]), s) * h - 5.0).max() <= 4e-16 * 5
    # a smooth cubic with a span 1e-9 wide: C' and C'' there as accurate as elsewhere
    k = [0, 0, 0, 0, 0.5, 0.5 + 1e-9, 1, 1, 1, 1]
    cub = BSplineCurve(np.random.default_rng(1).normal(size=(6, 3)), k, 3)
    fc = span_forms(cub)
    t = 0.5 + fc.h[1] * np.array([0.0, 0.3, 0.7])
    x = ((t - 0.5) / fc.h[1])[None, :]  # the local parameters of the rounded t
    got = fc.derivatives(np.array([1]), x, 2)[0]
    want = cub.derivatives(t, 2)
    np.testing.assert_allclose(got[:, 1:], want[:, 1:], rtol=1e-12, atol=0)
