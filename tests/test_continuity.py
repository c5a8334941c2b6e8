"""Measured continuity: C^(p - m) at knots of multiplicity m, removable knots, seams,
G1/G2 beyond C^k (rational circle, reparametrised pieces, zero tangents, cusps), reports."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from splinecad import BezierCurve, BSplineCurve, _removal, continuity_at, join_continuity
from splinecad.continuity import Continuity, ContinuityReport, continuity_report
from splinecad.errors import DomainError, SplineError


@st.composite
def curves_with_knots(draw: st.DrawFn):
    p = draw(st.integers(1, 5))
    n_inner = draw(st.integers(1, 4))
    mults = draw(st.lists(st.integers(1, p + 1), min_size=n_inner, max_size=n_inner))
    values = np.cumsum(draw(hnp.arrays(np.float64, n_inner + 1, elements=st.floats(0.1, 3))))
    knots = np.concatenate([[0.0] * (p + 1), np.repeat(values[:-1], mults),
                            [values[-1]] * (p + 1)])
    n = knots.size - p - 1
    d = draw(st.integers(1, 3))
    ctrl = draw(hnp.arrays(np.float64, (n, d), elements=st.floats(-10, 10)))
    rational = draw(st.booleans())
    w = draw(hnp.arrays(np.float64, n, elements=st.floats(0.5, 2))) if rational else None
    return BSplineCurve(ctrl, knots, p, weights=w), values[:-1], mults


@given(curves_with_knots())
def test_measured_at_least_expected(data):
    curve, values, mults = data
    p = curve.degree
    for u, m in zip(values, mults):
        got = continuity_at(curve, float(u))
        assert got.parametric >= p - m
        if p - m >= 0:
            assert got.geometric >= 0


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5])
def test_generic_curves_have_exactly_the_expected_continuity(degree):
    rng = np.random.default_rng(degree)
    p = degree
    for m in range(1, p + 2):
        knots = np.concatenate([[0.0] * (p + 1), [1.0] * m, [2.5] * (p + 1)])
        ctrl = rng.normal(size=(knots.size - p - 1, 3))
        for w in (None, rng.uniform(0.5, 2.0, ctrl.shape[0])):
            c = BSplineCurve(ctrl, knots, p, weights=w)
            got = continuity_at(c, 1.0)
            assert got.parametric == p - m
            assert got.geometric == min(p - m, 2) if p - m >= 0 else got.geometric == -1
            report = c.continuity_report()
            assert [(e.u, e.multiplicity, e.expected) for e in report] == [(1.0, m, p - m)]


@given(curves_with_knots(), st.floats(0.05, 0.95))
def test_inserted_knots_are_removable(data, frac):
    curve, _, _ = data
    a, b = curve.domain
    u = a + frac * (b - a)
    if np.any(np.abs(curve.knots - u) < 1e-6):
        return
    refined = curve.insert_knot(u)
    # a curve that is a point (equal control points): the insertion's rounding, an ulp
    # of the coordinates, is then all of its size, and splinecad._removal refuses the
    # removal, as documented, correctly for its data (found on seed 0: 0.21875 * 1.5
    # combined and divided back gave 0.21875000000000003, size 2.8e-17)
    scale = float(np.abs(curve.control_points).max())
    assume(curve.size > 1e-9 * scale)
    assert continuity_at(refined, u).parametric == math.inf
    assert continuity_at(curve, u).parametric == math.inf  # inside a span


@pytest.mark.parametrize("seam", [1, 2, 3])
def test_closed_curve_seam(seam):
    rng = np.random.default_rng(seam)
    p = 3
    n = 7
    tau = np.concatenate([[0.0] * seam, np.arange(1.0, n - seam + 1), [n - seam + 1.0] * seam])
    c = BSplineCurve.closed(rng.normal(size=(n, 2)), p, knots=tau)
    a, b = c.domain
    for u in (a, b, a + 3 * (b - a)):
        assert continuity_at(c, u).parametric == p - seam
    report = c.continuity_report()
    assert report[0].seam and report[0].multiplicity == seam and report[0].expected == p - seam
    assert report.parametric == p - seam
    assert "(seam)" in str(report)


def test_rational_circle_is_g2_and_homogeneous_c0():
    # C^k of a rational curve is that of its homogeneous form (knot removal, as OCCT's
    # RemoveKnot and Continuity() have it): the standard circle's double knots cannot be
    # removed, so C0 -- although its Cartesian first derivative happens to be continuous --
    # and G2 from the tangents and curvature vectors
    s = 2**-0.5
    ctrl = [[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]]
    w = [1, s, 1, s, 1, s, 1, s, 1]
    knots = [0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4]
    circle = BSplineCurve(ctrl, knots, 2, weights=w)
    for u in (1.0, 2.0, 3.0):
        got = continuity_at(circle, u)
        assert got.parametric == 0 and got.geometric == 2
        assert got.jumps[1] < 1e-15 and got.removable == 0 and got.deviation > 0.1
    report = circle.continuity_report()
    assert report.parametric == 0 and report.geometric == 2
    assert all(e.expected == 0 for e in report)


def test_zero_tangent_with_collinear_legs_is_g1():
    # a cubic with a triple knot whose neighbouring control points coincide with the
    # joint: the velocity vanishes there, the direction comes from the next derivative
    ctrl = [[0, 0], [1, 0], [2, 0], [2, 0], [2, 0], [4, 0.0], [5, 1]]
    c = BSplineCurve(ctrl, [0, 0, 0, 0, 1, 1, 1, 2, 2, 2, 2], 3)
    np.testing.assert_allclose(c.derivatives(1.0, 1)[1], 0.0, atol=1e-15)
    got = continuity_at(c, 1.0)
    assert got.geometric == 1
    # folding back on itself is a cusp
    ctrl[5] = [0.0, 0.0]
    assert continuity_at(BSplineCurve(ctrl, c.knots, 3), 1.0).geometric == 0


def test_join_of_reparametrised_pieces():
    line = BezierCurve([[0.0, 0.0], [1.0, 0.0]])
    more = BezierCurve([[1.0, 0.0], [3.0, 0.0]])
    got = join_continuity(line, more)
    assert got.parametric == 0 and got.geometric == 2
    same_speed = BezierCurve([[1.0, 0.0], [3.0, 0.0]], interval=(1.0, 3.0))
    assert join_continuity(line, same_speed).parametric == math.inf


def test_str_and_objects():
    c = BSplineCurve([[0, 0], [1, 1], [2, 0], [3, 1]], [0, 0, 0, 1, 2, 2, 2], 2)
    got = continuity_at(c, 1.0)
    assert isinstance(got, Continuity)
    assert str(got).startswith("C1 G1: D0..D1 continuous, D2 jumps by")
    assert len(got.jumps) == 3 and got.jumps[0] < 1e-15
    report = continuity_report(c)
    assert isinstance(report, ContinuityReport) and len(report) == 1
    text = str(report)
    assert "multiplicity" in text and "C1" in text
    assert str(continuity_at(c, 0.5)).startswith("C-inf G2: every derivative continuous")
    gap = join_continuity(BezierCurve([[0.0, 0.0], [1.0, 0.0]]),
                          BezierCurve([[1.0, 0.5], [2.0, 0.5]]))
    assert str(gap).startswith("gap: the ends are 5.0e-01 apart")
    line = BSplineCurve([[0.0], [1.0]], [0, 0, 1, 1], 1)
    assert str(line.continuity_report()) == "no interior knots: C-inf G2"
    assert line.continuity_report().parametric == math.inf


def test_bad_input():
    c = BSplineCurve([[0, 0], [1, 1], [2, 0], [3, 1]], [0, 0, 0, 1, 2, 2, 2], 2)
    with pytest.raises(DomainError, match=r"a < u < b; u = 2, domain \[0, 2\]"):
        continuity_at(c, 2.0)
    with pytest.raises(DomainError, match="u = -1"):
        continuity_at(c, -1.0)
    with pytest.raises(DomainError, match="finite"):
        continuity_at(c, math.nan)
    with pytest.raises(SplineError, match="tol must be a positive"):
        continuity_at(c, 1.0, tol=0.0)
    with pytest.raises(SplineError, match="got list"):
        continuity_at([[0, 0]], 1.0)  # type: ignore[arg-type]
    with pytest.raises(SplineError, match="same dim"):
        join_continuity(c, BezierCurve([[2.0], [3.0]]))


# -- regression: the tolerance follows the k-th derivative's own size near the knot --------
@st.composite
def curves_with_one_knot(draw: st.DrawFn, max_degree: int = 10):
    """A curve with one interior knot ``u`` of multiplicity ``m`` (1..p) among simple knots,
    random (generic) control points, maybe rational, maybe far from the origin."""
    p = draw(st.integers(1, max_degree))
    m = draw(st.integers(1, p))
    before = draw(st.integers(0, 2))
    after = draw(st.integers(0, 2))
    gaps = draw(st.lists(st.floats(0.05, 5.0), min_size=before + after + 2,
                         max_size=before + after + 2))
    start = draw(st.floats(-100, 100))
    values = start + np.cumsum([0.0] + gaps)
    u = float(values[before + 1])
    inner = np.concatenate([values[1: before + 1], [u] * m, values[before + 2: -1]])
    knots = np.concatenate([[values[0]] * (p + 1), inner, [values[-1]] * (p + 1)])
    n = knots.size - p - 1
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    dim = draw(st.integers(1, 3))
    ctrl = rng.normal(size=(n, dim)) * 10.0 ** draw(st.integers(-3, 3))
    if draw(st.booleans()):
        ctrl += 10.0 ** draw(st.integers(2, 6)) * rng.normal(size=dim)  # far from the origin
    w = rng.uniform(0.5, 2.0, n) if draw(st.booleans()) else None
    return BSplineCurve(ctrl, knots, p, weights=w), u, m


@given(curves_with_one_knot())
def test_generic_knot_of_multiplicity_m_is_exactly_c_p_minus_m(data):
    curve, u, m = data
    p = curve.degree
    got = continuity_at(curve, u)
    assert got.parametric == p - m, (got, got.jumps)
    if curve.dim > 1:  # (a 1-D curve is straight: G2 wherever it does not turn back)
        assert got.geometric == min(p - m, 2)


def removal_rounding_bound(curve: BSplineCurve, u: float, times: int) -> float:
    """How far knot removal can find ``curve`` from removable at ``u`` when its control
    points are those of a removable curve rounded by ``times`` knot insertions.

    Removal is linear in the control points: each step's mismatch is ``sum_k c_k Q_k``
    with coefficients from the knots alone (A5.8 run on the identity matrix, in
    extended precision as continuity_at runs it).  An insertion rounds every
    homogeneous coordinate by at most a few ulps of that column's magnitude per
    level (one convex combination each), and centring the points once more;
    so the mismatch of the rounded data is at most ``sum_k |c_k|`` times that, in
    continuity_at's own measure (relative to the size, weighted for NURBS).
    """
    kn, hom, own, r, s = _removal.removal_arrays(curve, u)
    n = hom.shape[0]
    sums: list[float] = []

    def record(v):
        sums.append(float(np.abs(np.asarray(v, dtype=np.float64)).sum()))
        return 0.0

    _removal.tiller(kn.astype(np.longdouble), np.eye(n, dtype=np.longdouble), curve.degree, r,
                    s, s, math.inf, record)
    eps = float(np.finfo(float).eps)
    column = (3 * times + 4) * eps * np.abs(np.asarray(own, dtype=np.float64)).max(axis=0)
    measure = _removal._measure(curve)
    return max(measure(c * column) for c in sums)


@given(curves_with_one_knot(), st.floats(0.05, 0.95), st.integers(1, 10))
def test_inserted_knots_are_c_infinity(data, frac, times):
    curve, _, _ = data
    p = curve.degree
    a, b = curve.domain
    u = a + frac * (b - a)
    if np.any(curve.knots == u):
        return
    refined = curve.insert_knot(u, min(times, p))
    got = continuity_at(refined, u)
    # removable up to the insertion's own rounding, as removal amplifies it (by up to
    # 1/alpha per step: degree 10, 5% into a span, 2.6e-10 of the size; 7e5 sizes from
    # the origin: 1e-9), bounded from the knots: removal_rounding_bound
    bound = removal_rounding_bound(refined, u, min(times, p))
    assert got.parametric == math.inf or got.deviation <= bound, (got, bound)
    assert got.geometric == 2, got
    assert continuity_at(refined, u, tol=max(bound, 1e-300)).parametric == math.inf, bound
    # the curve's own knots keep at least their guaranteed continuity (exactly C^(p - m)
    # is not promised: a genuine jump of D^p next to a much shorter piece, or a piece
    # whose control points crowd together, may be smaller than what the data's rounding
    # can produce there)
    for v, m in zip(*np.unique(curve.knots[p + 1: -p - 1], return_counts=True)):
        assert continuity_at(refined, float(v)).parametric >= p - m


def test_degree_6_triple_knot_is_c3_not_c_infinity():
    # the validation battery's report: D4 jumps by ~180% of its size here, once taken for
    # rounding against a floor of size * k! (p / h)^k
    rng = np.random.default_rng(7)
    p = 6
    knots = np.concatenate([[0.0] * 7, [0.3, 1.0, 1.0, 1.0, 1.02], [2.0] * 7])
    c = BSplineCurve(rng.normal(size=(knots.size - p - 1, 3)), knots, p)
    got = continuity_at(c, 1.0)
    assert got.parametric == 3
    left, right = c.derivatives(1.0, 4, side="left")[4], c.derivatives(1.0, 4)[4]
    assert np.linalg.norm(left - right) > 0.1 * max(np.linalg.norm(left), np.linalg.norm(right))


def test_jump_a_millionth_of_the_derivative_is_seen():
    # a C^(p-1) knot whose D^p jumps by 1e-6 of its size: far above rounding
    rng = np.random.default_rng(3)
    p = 5
    knots = np.concatenate([[0.0] * 6, [1.0, 2.0], [3.0] * 6])
    smooth = BSplineCurve(rng.normal(size=(6, 2)), np.concatenate([[0.0] * 6, [3.0] * 6]), p)
    refined = smooth.insert_knot(1.0).insert_knot(2.0)
    assert np.allclose(refined.knots, knots)
    assert continuity_at(refined, 1.0).parametric == math.inf
    ctrl = refined.control_points.copy()
    ctrl[3] += 1e-6 * np.abs(ctrl).max()
    bumped = BSplineCurve(ctrl, knots, p)
    assert continuity_at(bumped, 1.0).parametric == p - 1
    assert continuity_at(bumped, 2.0).parametric == p - 1


@pytest.mark.parametrize("s", [1.0, 1e-100, 1e-190, 1e-300, 1e200, 1e300])
def test_gap_is_a_gap_at_any_magnitude(s):
    # size overflowed to inf near 1e200 (and was 0 near 1e-190): a gap of 5e199 was "C0 G0"
    c = BSplineCurve([[0.0, 0.0], [1 * s, 0.0], [1 * s, 0.5 * s], [2 * s, 0.0]],
                     [0, 0, 1, 1, 2, 2], 1)
    got = continuity_at(c, 1.0)
    assert (got.parametric, got.geometric) == (-1, -1)
    if s >= 1e-190:  # (at 1e-300 a gap of 1e-12 of the size is a subnormal number)
        small = BSplineCurve([[0.0, 0.0], [1 * s, 0.0], [1 * s, 1e-10 * s], [2 * s, 0.0]],
                             [0, 0, 1, 1, 2, 2], 1)
        assert continuity_at(small, 1.0).parametric == -1   # a gap of 1e-10 of the size
