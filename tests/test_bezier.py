"""BezierCurve: de Casteljau against the Bernstein form and the B-spline engine,
subdivision, degree elevation, joins and the seed's simple cases, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.interpolate import BSpline

from splinecad import BezierCurve, join_continuity
from splinecad.bezier import classify_join, join
from splinecad.errors import (
    DegreeError,
    DimensionError,
    DomainError,
    NonFiniteError,
    SplineError,
    TangentError,
    WeightsError,
)

TOL = 1e-12


@st.composite
def beziers(draw: st.DrawFn, rational: bool | None = None, dim: int | None = None,
            min_degree: int = 1) -> BezierCurve:
    p = draw(st.integers(min_degree, 6))
    d = draw(st.integers(1, 3)) if dim is None else dim
    ctrl = draw(hnp.arrays(np.float64, (p + 1, d), elements=st.floats(-10, 10)))
    rat = draw(st.booleans()) if rational is None else rational
    w = draw(hnp.arrays(np.float64, p + 1, elements=st.floats(0.2, 5))) if rat else None
    a = draw(st.floats(-5, 5))
    length = draw(st.floats(0.1, 10))
    return BezierCurve(ctrl, weights=w, interval=(a, a + length))


def _bernstein(curve: BezierCurve, u: np.ndarray) -> np.ndarray:
    """The Bernstein form, straight from the definition (independent of de Casteljau)."""
    a, b = curve.interval
    s = (u - a) / (b - a)
    p = curve.degree
    basis = np.stack([math.comb(p, i) * s**i * (1 - s) ** (p - i) for i in range(p + 1)], -1)
    w = np.ones(p + 1) if curve.weights is None else curve.weights
    num = (basis * w) @ curve.control_points
    return num / (basis @ w)[:, None]


def _size(curve: BezierCurve) -> float:
    return max(curve.size, 1.0)


@given(beziers())
def test_de_casteljau_matches_bernstein_form(curve):
    a, b = curve.interval
    u = np.linspace(a, b, 23)
    assert np.abs(curve(u) - _bernstein(curve, u)).max() < TOL * _size(curve)


@given(beziers(), st.integers(0, 7))
def test_derivatives_match_the_bspline_engine(curve, n):
    a, b = curve.interval
    u = np.linspace(a, b, 11)
    ours = curve.derivatives(u, n)
    ref = curve.to_bspline().derivatives(u, n)
    assert ours.shape == (11, n + 1, curve.dim)
    h = b - a
    w = np.ones(1) if curve.weights is None else curve.weights
    rate = curve.degree * w.max() / w.min()
    for k in range(n + 1):
        # rounding grows like k! (rate / h)^k: the natural size of a k-th derivative
        scale = max(np.abs(ref[:, k]).max(), _size(curve) * math.factorial(k) * (rate / h)**k)
        assert np.abs(ours[:, k] - ref[:, k]).max() < TOL * scale


@given(beziers(rational=False))
def test_matches_scipy_bspline(curve):
    a, b = curve.interval
    p = curve.degree
    spl = BSpline(np.r_[[a] * (p + 1), [b] * (p + 1)], curve.control_points, p)
    u = np.linspace(a, b, 17)
    assert np.abs(curve(u) - spl(u)).max() < TOL * _size(curve)
    assert np.abs(curve.derivatives(u, 1)[:, 1] - spl(u, 1)).max() < TOL * _size(curve) / (
        b - a) * p * 4


@given(beziers(), st.floats(0.01, 0.99))
def test_subdivide_keeps_the_geometry(curve, frac):
    a, b = curve.interval
    t = a + frac * (b - a)
    left, right = curve.subdivide(t)
    assert left.interval == (a, t) and right.interval == (t, b)
    ul, ur = np.linspace(a, t, 9), np.linspace(t, b, 9)
    assert np.abs(left(ul) - curve(ul)).max() < TOL * _size(curve) * 10
    assert np.abs(right(ur) - curve(ur)).max() < TOL * _size(curve) * 10
    np.testing.assert_allclose(left.control_points[0], curve.control_points[0], rtol=0,
                               atol=TOL * _size(curve))
    np.testing.assert_allclose(right.control_points[-1], curve.control_points[-1], rtol=0,
                               atol=TOL * _size(curve))


@given(beziers())
def test_elevate_degree_keeps_the_geometry(curve):
    e = curve.elevate_degree()
    assert e.degree == curve.degree + 1
    a, b = curve.interval
    u = np.linspace(a, b, 13)
    assert np.abs(e(u) - curve(u)).max() < TOL * _size(curve)


def test_shape_rule_and_scalar():
    c = BezierCurve([[0, 0, 0], [1, 2, 3], [2, 0, 1]])
    assert c(0.5).shape == (3,)
    assert c(np.zeros((2, 4))).shape == (2, 4, 3)
    assert c.derivatives(0.5, 3).shape == (4, 3)
    assert c.derivatives(np.zeros((2, 4)), 1).shape == (2, 4, 2, 3)
    np.testing.assert_array_equal(c.derivatives(0.3, 4)[3:], 0.0)


def test_rational_quarter_circle():
    q = BezierCurve([[1, 0], [1, 1], [0, 1]], weights=[1, 2**-0.5, 1])
    u = np.linspace(0, 1, 50)
    np.testing.assert_allclose(np.linalg.norm(q(u), axis=1), 1.0, rtol=0, atol=1e-15)
    # curvature of the unit circle is 1
    d = q.derivatives(u, 2)
    cross = d[:, 1, 0] * d[:, 2, 1] - d[:, 1, 1] * d[:, 2, 0]
    kappa = cross / np.linalg.norm(d[:, 1], axis=1) ** 3
    np.testing.assert_allclose(kappa, 1.0, rtol=1e-13)


def test_reparametrized_and_reversed():
    c = BezierCurve([[0.0, 0.0], [1.0, 3.0], [4.0, 1.0]])
    r = c.reparametrized((2.0, 6.0))
    np.testing.assert_allclose(r(3.0), c(0.25), rtol=0, atol=1e-15)
    np.testing.assert_allclose(r.derivatives(3.0, 1)[1], c.derivatives(0.25, 1)[1] / 4)
    np.testing.assert_allclose(c.reversed()(0.2), c(0.8), atol=1e-15)


def test_from_bspline_round_trip():
    c = BezierCurve([[0.0, 0.0], [1.0, 3.0], [4.0, 1.0]], weights=[1, 3, 1], interval=(1, 2))
    back = BezierCurve.from_bspline(c.to_bspline())
    np.testing.assert_allclose(back.control_points, c.control_points)
    assert back.interval == c.interval


# -- joins -------------------------------------------------------------------------------
@given(beziers(dim=2, min_degree=2), beziers(dim=2), st.floats(0.1, 10))
def test_built_joins_have_their_continuity(a, b, ratio):
    leg = a.control_points[-1] - a.control_points[-2]
    if np.linalg.norm(leg) < 1e-3 * _size(a):
        return
    g0 = join(a, b, "G0")
    assert classify_join(a, g0).geometric >= 0
    g1 = join(a, b, "G1", ratio=ratio)
    got = classify_join(a, g1)
    assert got.geometric >= 1
    new_leg = g1.control_points[1] - g1.control_points[0]
    assert np.linalg.norm(new_leg) == pytest.approx(ratio * np.linalg.norm(leg), rel=1e-12)
    c1 = join(a, b, "C1")
    got = classify_join(a, c1)
    assert got.geometric >= 1
    if not (a.is_rational or b.is_rational):
        # C^k is that of the homogeneous form (knot removal); a rational piece whose
        # weights vary is C1 in Cartesian coordinates only, so only G1 is promised
        assert got.parametric >= 1
    np.testing.assert_allclose(c1.derivatives(c1.interval[0], 1)[1],
                               a.derivatives(a.interval[1], 1)[1], rtol=1e-10,
                               atol=1e-10 * _size(a))


def test_seed_simple_cases_bezier_joins():
    a = BezierCurve([[0, 0], [1, 1], [2, 1], [3, 0]])
    # endpoints join: G0
    b = BezierCurve([[3, 0], [3, 2], [5, 2], [6, 0]])
    got = classify_join(a, b)
    assert (got.parametric, got.geometric) == (0, 0)
    # end segments collinear, different lengths: G1, not C1
    b = BezierCurve([[3, 0], [5, -2], [5, -3], [6, 0]])
    got = classify_join(a, b)
    assert (got.parametric, got.geometric) == (0, 1)
    # collinear but doubling back: a cusp, G0 only
    b = BezierCurve([[3, 0], [2, 1], [5, -3], [6, 0]])
    assert classify_join(a, b).geometric == 0
    # not touching: a gap
    b = BezierCurve([[3.5, 0], [5, -2], [5, -3], [6, 0]])
    assert classify_join(a, b).geometric == -1


def test_seed_subdivided_bezier_is_g_infinity_until_a_point_moves():
    c = BezierCurve([[0, 0], [1, 2], [3, 3], [4, 0], [6, 1]])
    left, right = c.subdivide(0.3)
    got = join_continuity(left, right)
    assert got.parametric == math.inf and got.geometric == 2
    # each piece reparametrised to [0, 1] as the seed has it: not C1 any more, still G2
    got = join_continuity(left.reparametrized((0, 1)), right.reparametrized((0, 1)))
    assert got.parametric == 0 and got.geometric == 2
    # moving an inner control point breaks it
    moved = right.control_points.copy()
    moved[2] += [0.0, 0.5]
    got = join_continuity(left, BezierCurve(moved, interval=right.interval))
    assert got.parametric == 1 and got.geometric == 1
    moved = right.control_points.copy()
    moved[1] += [0.0, 0.5]
    got = join_continuity(left, BezierCurve(moved, interval=right.interval))
    assert got.parametric == 0 and got.geometric == 0


# -- inputs ------------------------------------------------------------------------------
def test_immutable_and_read_only_inputs():
    ctrl = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    ctrl.flags.writeable = False
    w = np.array([1.0, 2.0, 1.0])
    w.flags.writeable = False
    c = BezierCurve(ctrl, weights=w)
    assert not c.control_points.flags.writeable
    with pytest.raises(AttributeError):
        c.degree = 3  # type: ignore[misc]
    b = BezierCurve([[2.0, 0.0], [3.0, -1.0], [4.0, 0.0]])
    before = b.control_points.copy()
    join(c, b, "C1")
    np.testing.assert_array_equal(b.control_points, before)


def test_pickle_round_trip():
    import pickle

    c = BezierCurve([[0.0, 0.0], [1.0, 3.0], [4.0, 1.0]], weights=[1, 3, 1], interval=(1, 2))
    back = pickle.loads(pickle.dumps(c))
    assert back == c and hash(back) == hash(c)


def test_bad_input():
    with pytest.raises(DegreeError, match="at least 2 control points.*got 1"):
        BezierCurve([[0.0, 0.0]])
    with pytest.raises(DimensionError, match=r"got shape \(3,\)"):
        BezierCurve([0.0, 1.0, 2.0])
    with pytest.raises(NonFiniteError, match=r"control_points\[1, 0\] = inf"):
        BezierCurve([[0.0, 0.0], [np.inf, 0.0]])
    with pytest.raises(WeightsError, match=r"weights\[1\] = -1"):
        BezierCurve([[0.0], [1.0], [2.0]], weights=[1, -1, 1])
    with pytest.raises(WeightsError, match=r"shape \(3,\)"):
        BezierCurve([[0.0], [1.0], [2.0]], weights=[1, 1])
    with pytest.raises(DomainError, match="a < b"):
        BezierCurve([[0.0], [1.0]], interval=(1, 1))
    c = BezierCurve([[0.0], [1.0]])
    with pytest.raises(DomainError, match="t = 1.5 lies outside"):
        c(1.5)
    np.testing.assert_allclose(c(1.5, extrapolate=True), [1.5])
    with pytest.raises(DomainError, match="t = 1"):
        c.subdivide(1.0)
    with pytest.raises(NonFiniteError):
        c.subdivide(np.nan)
    flat = BezierCurve([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    with pytest.raises(TangentError, match="zero length"):
        join(flat, c.reparametrized((0, 1)) if c.dim == 2 else BezierCurve([[1, 0], [2, 0]]),
             "G1")
    with pytest.raises(SplineError, match="'G2'"):
        join(flat, BezierCurve([[1, 0], [2, 0]]), "G2")  # type: ignore[arg-type]
    with pytest.raises(SplineError, match="ratio"):
        join(flat, BezierCurve([[1, 0], [2, 0]]), "G0", ratio=2.0)


# -- magnitudes far from 1 (issue 10) ------------------------------------------------------
@pytest.mark.parametrize("s", [1e-300, 1e-200, 1.0, 1e200, 1e300])
def test_g1_join_at_any_magnitude(s):
    # the legs were normalised with np.linalg.norm: inf / inf = NaN above 1e154
    a = BezierCurve(np.array([[0, 0], [1, 1], [2, 0]]) * s)
    b = BezierCurve(np.array([[3, 1], [4, 0], [5, 1]]) * s)
    j = join(a, b, "G1")
    q = j.control_points
    assert np.isfinite(q).all() and (q[0] == a.control_points[-1]).all()
    leg = (q[1] - q[0]) / s
    assert np.allclose(leg / np.hypot(*leg), [1 / np.sqrt(2), -1 / np.sqrt(2)], rtol=1e-15)
    assert np.isclose(np.hypot(*leg), np.sqrt(2), rtol=1e-15)   # second's leg length kept
    assert join_continuity(a, j).geometric >= 1


def test_join_of_opposite_huge_legs():
    big = 1e308
    a = BezierCurve([[-big, 0.0], [big, 0.0]])          # the leg 2e308 overflows
    b = BezierCurve([[big, 0.0], [big, 1.0], [0.0, 1.0]])
    # second's leg (length 1) rounds onto the join point next to 1e308: not a G1 join
    # (issue 10, held-out fuzz), refused with the reason
    with pytest.raises(TangentError, match="vanishes next to the join point"):
        join(a, b, "G1")
    with pytest.raises(NonFiniteError, match="leaves the float range"):
        join(a, b, "C1")     # the C1 leg (derivative ratio) is beyond the float range


def test_equal_curves_hash_equally_with_signed_zeros():
    a = BezierCurve([[0.0, 1.0], [1.0, 0.0]])
    b = BezierCurve([[-0.0, 1.0], [1.0, -0.0]], interval=(-0.0, 1.0))
    assert a == b and hash(a) == hash(b)
