"""Hermite segments and splines: the seed's blending terms, exact Bezier/B-spline forms,
C1 splines with double knots, the seed's simple cases of joins, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.interpolate import CubicHermiteSpline

from splinecad import hermite, hermite_spline, join_continuity
from splinecad.errors import (
    DimensionError,
    InterpolationError,
    NonFiniteError,
    ParameterError,
    TangentError,
)
from splinecad.hermite import HermiteSegment, blending_functions

TOL = 1e-12
coords = st.floats(-10, 10)


@st.composite
def hermite_data(draw: st.DrawFn, min_points: int = 2, max_points: int = 10):
    n = draw(st.integers(min_points, max_points))
    d = draw(st.integers(1, 3))
    pts = draw(hnp.arrays(np.float64, (n, d), elements=coords))
    tans = draw(hnp.arrays(np.float64, (n, d), elements=coords))
    steps = draw(hnp.arrays(np.float64, n - 1, elements=st.floats(0.05, 5)))
    t0 = draw(st.floats(-10, 10))
    return pts, tans, t0 + np.concatenate([[0.0], np.cumsum(steps)])


def _scale(*arrays: np.ndarray) -> float:
    return max(1.0, *(float(np.abs(a).max()) for a in arrays))


@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(0.05, 5))
def test_blending_terms(t, t0, dt):
    b = blending_functions(t, t0, t0 + dt)
    s = (t - t0) / dt
    # the seed's four terms in the normalised variable
    ref = [2 * s**3 - 3 * s**2 + 1, -2 * s**3 + 3 * s**2, dt * (s**3 - 2 * s**2 + s),
           dt * (s**3 - s**2)]
    np.testing.assert_allclose(b, ref, rtol=1e-12, atol=1e-12 * (1 + abs(s)) ** 3 * (1 + dt))
    assert b[0] + b[1] == pytest.approx(1.0, abs=1e-12 * (1 + abs(s)) ** 3)
    # derivatives: the seed's terms as polynomials in (t - t_i), differentiated exactly
    from numpy.polynomial import Polynomial

    terms = [Polynomial([1, 0, -3 / dt**2, 2 / dt**3]), Polynomial([0, 0, 3 / dt**2, -2 / dt**3]),
             Polynomial([0, 1, -2 / dt, 1 / dt**2]), Polynomial([0, 0, -1 / dt, 1 / dt**2])]
    for n in (0, 1, 2, 3):
        ref_n = np.array([q.deriv(n)(t - t0) if n else q(t - t0) for q in terms])
        got = blending_functions(t, t0, t0 + dt, n)
        assert np.abs(got - ref_n).max() < 1e-12 * (1 + np.abs(ref_n).max())
    np.testing.assert_array_equal(blending_functions(t, t0, t0 + dt, 4), 0.0)


@given(hermite_data(2, 2))
def test_segment_interpolates_and_converts_exactly(data):
    pts, tans, t = data
    seg = HermiteSegment(pts[0], pts[1], tans[0], tans[1], t0=t[0], t1=t[1])
    d = seg.derivatives(t, 1)
    scale = _scale(pts, tans * (t[1] - t[0]))
    np.testing.assert_allclose(d[:, 0], pts, rtol=0, atol=TOL * scale)
    np.testing.assert_allclose(d[:, 1], tans, rtol=0, atol=TOL * scale / (t[1] - t[0]))
    u = np.linspace(t[0], t[1], 17)
    bez = seg.to_bezier()
    bsp = seg.to_bspline()
    for other in (bez, bsp):
        assert np.abs(other.derivatives(u, 3) - seg.derivatives(u, 3)).max() < TOL * scale / min(
            1.0, t[1] - t[0]) ** 3
    assert bez.interval == (t[0], t[1])


@given(hermite_data())
def test_hermite_spline_matches_scipy_and_segments(data):
    pts, tans, t = data
    c = hermite_spline(pts, tans, t)
    n = len(pts)
    assert c.degree == 3 and c.n_control == 2 * n
    np.testing.assert_array_equal(c.knots, np.r_[[t[0]] * 4, np.repeat(t[1:-1], 2), [t[-1]] * 4])
    ref = CubicHermiteSpline(t, pts, tans)
    u = np.linspace(t[0], t[-1], 97)
    scale = _scale(pts, tans * np.diff(t).max())
    assert np.abs(c(u) - ref(u)).max() < TOL * scale
    # passes through the points with the tangents, from both sides: C1
    for side in ("left", "right"):
        d = c.derivatives(t, 1, side=side)
        np.testing.assert_allclose(d[:, 0], pts, rtol=0, atol=TOL * scale)
        np.testing.assert_allclose(d[:, 1], tans, rtol=0, atol=TOL * scale / np.diff(t).min())
    report = c.continuity_report()
    assert [e.multiplicity for e in report] == [2] * (n - 2)
    assert all(e.expected == 1 and e.parametric >= 1 for e in report)


def test_seed_simple_cases_hermite_joins():
    p0, p1, p2 = np.array([0.0, 0.0]), np.array([1.0, 1.0]), np.array([2.0, 0.0])
    a = HermiteSegment(p0, p1, [1.0, 2.0], [1.0, 0.5])
    # endpoints the same, vectors not: G0
    b = HermiteSegment(p1, p2, [0.0, -1.0], [1.0, 0.0])
    got = join_continuity(a, b)
    assert (got.parametric, got.geometric) == (0, 0)
    # endpoints and vectors the same: C1 (so G1)
    b = HermiteSegment(p1, p2, [1.0, 0.5], [1.0, 0.0])
    got = join_continuity(a, b)
    assert got.parametric == 1 and got.geometric >= 1
    # endpoints the same, vectors in the same direction, other lengths: G1, not C1
    b = HermiteSegment(p1, p2, [3.0, 1.5], [1.0, 0.0])
    got = join_continuity(a, b)
    assert (got.parametric, got.geometric) == (0, 1)
    # both parametrised by [0, 1] as the seed says; on [1, 2] the C1 case stays C1
    b = HermiteSegment(p1, p2, [1.0, 0.5], [1.0, 0.0], t0=1.0, t1=2.0)
    assert join_continuity(a, b).parametric == 1
    # different endpoints: a gap
    b = HermiteSegment(p2, p1, [1.0, 0.5], [1.0, 0.0])
    assert join_continuity(a, b).geometric == -1


def test_module_is_public():
    assert hermite.hermite_spline is hermite_spline
    assert hermite.HermiteSegment is HermiteSegment


def test_read_only_inputs_unchanged():
    pts = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    tans = np.array([[1.0, 1.0], [1.0, 0.0], [1.0, -1.0]])
    t = np.array([0.0, 1.0, 3.0])
    for a in (pts, tans, t):
        a.flags.writeable = False
    c = hermite_spline(pts, tans, t)
    assert not c.control_points.flags.writeable
    np.testing.assert_array_equal(pts, [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    seg = HermiteSegment(pts[0], pts[1], tans[0], tans[1])
    with pytest.raises(AttributeError):
        seg.foo = 1  # type: ignore[attr-defined]


def test_pickle_round_trip():
    import pickle

    seg = HermiteSegment([0.0, 1.0], [1.0, 0.0], [1.0, 1.0], [0.0, 2.0], t0=1.0, t1=3.0)
    back = pickle.loads(pickle.dumps(seg))
    np.testing.assert_array_equal(back.derivatives(2.0, 3), seg.derivatives(2.0, 3))
    assert back.interval == (1.0, 3.0)


def test_bad_input():
    pts = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]
    tans = [[1.0, 1.0], [1.0, 0.0], [1.0, -1.0]]
    with pytest.raises(TangentError, match=r"shape of points \(3, 2\), got shape \(2, 2\)"):
        hermite_spline(pts, tans[:2], [0, 1, 2])
    with pytest.raises(ParameterError, match=r"parameters\[2\] = 1 <= parameters\[1\] = 1"):
        hermite_spline(pts, tans, [0, 1, 1])
    with pytest.raises(ParameterError, match=r"one value per point \(3\)"):
        hermite_spline(pts, tans, [0, 1])
    with pytest.raises(InterpolationError, match="at least 2 points, got 1"):
        hermite_spline(pts[:1], tans[:1], [0])
    with pytest.raises(NonFiniteError, match=r"tangents\[1, 0\] = nan"):
        hermite_spline(pts, [[1.0, 1.0], [np.nan, 0.0], [1.0, -1.0]], [0, 1, 2])
    with pytest.raises(DimensionError, match="shape"):
        hermite_spline([0.0, 1.0], [1.0, 1.0], [0, 1])
    with pytest.raises(ParameterError, match="t0 < t1"):
        HermiteSegment([0.0], [1.0], [0.0], [0.0], t0=1.0, t1=1.0)
    with pytest.raises(DimensionError, match="same dim"):
        HermiteSegment([0.0], [1.0, 0.0], [0.0], [0.0])
    seg = HermiteSegment([0.0], [1.0], [0.0], [0.0])
    from splinecad.errors import DomainError

    with pytest.raises(DomainError, match="t = 2 lies outside"):
        seg(2.0)


# -- extreme inputs (issue 10) ------------------------------------------------------------
def test_parameters_closer_than_min_gap_are_refused():
    with pytest.raises(ParameterError, match="closer than the smallest normal float"):
        hermite_spline([[0.0], [1.0], [2.0]], [[1.0], [1.0], [1.0]], [0.0, 5e-324, 1e-323])


@pytest.mark.parametrize("dt", [1e-110, 1e-300, 1e200, 1e300])
def test_blending_functions_on_tiny_and_huge_intervals(dt):
    # the powers dt**3 under- or overflowed: NaN terms, ZeroDivisionError, OverflowError
    got = blending_functions([0.0, 0.5 * dt, dt], 0.0, dt)
    tau = np.array([0.0, 0.5, 1.0])
    want = np.stack([2 * tau**3 - 3 * tau**2 + 1, -2 * tau**3 + 3 * tau**2,
                     dt * (tau**3 - 2 * tau**2 + tau), dt * (tau**3 - tau**2)], axis=-1)
    assert np.allclose(got, want, rtol=1e-15, atol=0)
    seg = HermiteSegment([0.0], [1.0], [0.0], [0.0], t1=dt)
    assert abs(float(seg(0.5 * dt)[0]) - 0.5) <= 1e-15


def test_hermite_segment_equality_and_hash():
    a = HermiteSegment([0.0, 1.0], [1.0, 0.0], [1.0, 1.0], [0.0, -1.0], t0=0.0, t1=2.0)
    b = HermiteSegment([-0.0, 1.0], [1.0, 0.0], [1.0, 1.0], [0.0, -1.0], t0=-0.0, t1=2.0)
    c = HermiteSegment([0.0, 1.0], [1.0, 0.0], [1.0, 1.0], [0.0, -1.0], t0=0.0, t1=3.0)
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert a != c and a != "segment"
