"""The speed's features that arc length must see: every minimum, near cusps graded.

Referees: the sign of ``C' . C''`` from the curve's own derivatives, a dense
sampling of it, and mpmath quadrature on a mesh graded around the exact
minimum (found by mpmath's root finder).
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from splinecad import BSplineCurve
from splinecad import strategies as sst
from splinecad._span_forms import span_forms
from splinecad._speed_features import _numerator, speed_breakpoints, speed_minima
from splinecad.validation.quadrature import exact_length

# The battery's close-knots/17 of seed 8: three spans 3.6e-10 wide in a row; the first
# has a speed minimum 2.6e-4 into it (58.9 where the span reaches 4.8e9) and the third
# 1e-4 before its end.  A 9-point sampling of C' . C'' missed both, and the length was
# 3.5e-12 of itself short (OCCT 3.4e-13).
_SEED8_KNOTS = [float.fromhex(x) for x in [
    "-0x1.bf79fff18d322p+1"] * 4 + [
    "-0x1.abd13771a80a1p+1", "-0x1.a8af29adc867fp+1", "-0x1.a8af29ad004fap+1",
    "-0x1.a8af29ac38376p+1", "-0x1.a8af29ab701f1p+1", "-0x1.98e6fb0378e7bp+1"] + [
    "-0x1.90e36a5aaa68dp+1"] * 4]
_SEED8_POINTS = [[float.fromhex(a), float.fromhex(b)] for a, b in [
    ("0x1.c090eb61e8af1p-2", "-0x1.912499fb4e725p-3"),
    ("-0x1.9f22538b7b7c2p-6", "0x1.6b77e532da27cp+0"),
    ("-0x1.4ff0ac793db8bp+0", "0x1.6eabaec99efa1p-1"),
    ("-0x1.2acb19cd1aa7cp+0", "-0x1.37aa7a2597a35p+0"),
    ("-0x1.bf015272a61c5p-2", "0x1.4a115fee26191p+0"),
    ("-0x1.017ab493511c4p+1", "-0x1.d211b9b784d8ap+0"),
    ("0x1.0c746e4ad235fp-1", "-0x1.cd534648011fdp-1"),
    ("-0x1.980111282ee9cp+0", "-0x1.951b44abc12e0p-2"),
    ("0x1.0545e9ebd1bbcp-1", "0x1.9c44cf1ac3f03p-3"),
    ("0x1.d4dc8d94e6d81p-3", "-0x1.dc0eceff88e4ap-2")]]


def test_minima_missed_by_sampling_are_found_and_the_length_is_exact():
    c = BSplineCurve(_SEED8_POINTS, _SEED8_KNOTS, 3)
    span, x = speed_minima(span_forms(c))
    found = sorted(zip(span.tolist(), x.tolist()))
    near_start = [v for s, v in found if s == 2]
    near_end = [v for s, v in found if s == 4]
    assert near_start == [pytest.approx(2.56290464e-4, rel=1e-6)]
    assert near_end == [pytest.approx(0.9999000527, rel=1e-9)]
    exact, err = exact_length(c, *c.domain)
    assert err < 1e-16 * exact  # mpmath trusts its value
    assert abs(c.length() - exact) <= 1e-13 * exact


def _graded_exact_length(P: list[list[float]]) -> mp.mpf:
    """mpmath length of a cubic Bezier on a mesh graded around its exact speed minima."""
    with mp.workdps(40):
        Q = [[mp.mpf(v) for v in p] for p in P]

        def d1(x):
            return [3 * ((1 - x) ** 2 * (Q[1][k] - Q[0][k]) + 2 * x * (1 - x) * (Q[2][k] - Q[1][k])
                         + x ** 2 * (Q[3][k] - Q[2][k])) for k in range(len(Q[0]))]

        def g(x):
            return mp.diff(lambda y: mp.fsum(v * v for v in d1(y)), x)

        pts = {mp.mpf(0), mp.mpf(1)}
        xs = [mp.mpf(i) / 500 for i in range(501)]
        gv = [g(x) for x in xs]
        for a, b, ga, gb in zip(xs, xs[1:], gv, gv[1:]):
            if ga < 0 <= gb:
                x0 = mp.findroot(g, (a, b), solver="anderson")
                pts.add(x0)
                for j in range(120):
                    for y in (x0 - mp.mpf(2) ** -j, x0 + mp.mpf(2) ** -j):
                        if 0 < y < 1:
                            pts.add(y)
        return mp.quad(lambda x: mp.sqrt(mp.fsum(v * v for v in d1(x))), sorted(pts))


@pytest.mark.parametrize("delta", [1e-6, 1e-7, 3e-8])
@pytest.mark.parametrize("shape", ["turn", "skew", "offset"])
def test_near_cusp_length(delta: float, shape: str):
    # the cusp Bezier (out to 4/9 and back) opened by delta: the speed's minimum is a
    # corner rounded over ~delta, which 16 Gauss nodes over the span cannot see
    # (the length was 1.1e-13 of itself off at delta = 1e-7 without the graded mesh)
    third = {"turn": [0.0, delta], "skew": [delta, delta], "offset": [0.0, delta]}[shape]
    last = [1e-3, 0.0] if shape == "offset" else [0.0, 0.0]
    P = [[0.0, 0.0], [1.0, 0.0], third, last]
    c = BSplineCurve(P, [0] * 4 + [1] * 4, 3)
    exact = _graded_exact_length(P)
    assert abs(c.length() - float(exact)) <= 1e-14 * float(exact)


@settings(max_examples=60, deadline=None)
@given(sst.curves(rational=st.booleans()), st.data())
def test_numerator_has_the_sign_of_speed_derivative(c: BSplineCurve, data: st.DataObject):
    forms = span_forms(c)
    coef = _numerator(forms)
    x = np.linspace(0.0, 1.0, 7)
    from scipy.special import comb
    d = coef.shape[1] - 1
    basis = comb(d, np.arange(d + 1))[None, :] * x[:, None] ** np.arange(d + 1) \
        * (1 - x[:, None]) ** (d - np.arange(d + 1))
    for s in range(forms.n):
        if not np.isfinite(coef[s]).all():
            continue
        g_poly = basis @ coef[s]
        dd = forms.derivatives(np.full(1, s), x[None, :], 2)[0]
        g = np.einsum("ij,ij->i", dd[:, 1], dd[:, 2])
        # the sign is compared where C' . C'' is far above its rounding
        scale = np.linalg.norm(dd[:, 1], axis=1) * np.linalg.norm(dd[:, 2], axis=1)
        clear = np.abs(g) > 1e-8 * scale.max()
        assert (np.sign(g_poly[clear]) == np.sign(g[clear])).all()


@settings(max_examples=60, deadline=None)
@given(sst.curves(rational=st.booleans()))
def test_every_sampled_minimum_is_found(c: BSplineCurve):
    forms = span_forms(c)
    span, x = speed_minima(forms)
    grid = np.linspace(0.0, 1.0, 2001)
    for s in range(forms.n):
        dd = forms.derivatives(np.full(1, s), grid[None, :], 2)[0]
        g = np.einsum("ij,ij->i", dd[:, 1], dd[:, 2])
        scale = np.linalg.norm(dd[:, 1], axis=1) * np.linalg.norm(dd[:, 2], axis=1)
        clear = np.abs(g) > 1e-8 * scale.max()
        # a clear sign change from - to + between neighbouring clear samples
        idx = np.flatnonzero(clear)
        for a, b in zip(idx[:-1], idx[1:]):
            if g[a] < 0 < g[b]:
                mine = x[span == s]
                assert ((mine >= grid[a]) & (mine <= grid[b])).any(), (s, grid[a], grid[b])


def test_breakpoints_are_sorted_unique_and_inside():
    c = BSplineCurve(_SEED8_POINTS, _SEED8_KNOTS, 3)
    s, x = speed_breakpoints(span_forms(c))
    assert ((x > 0) & (x < 1)).all()
    key = s * 2.0 + x
    assert (np.diff(key) > 0).all()
    # graded around both near cusps: more than the two minima on spans 2 and 4
    assert (s == 2).sum() > 10 and (s == 4).sum() > 10
