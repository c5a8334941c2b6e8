"""Closed (periodic) curves: the seed's closed B-spline, BSplineCurve.closed.

Oracles: the equivalent non-periodic curve on the extended arrays, scipy's
``BSpline(..., extrapolate="periodic")`` on the same arrays (wrapping), and
left/right limits at the seam for its continuity.

Tolerances: 1e-12 times ``max(curve.size, max |P|)``; where a parameter is
wrapped by the period the rounding of ``u - k * period`` (a few ulps of ``u``)
moves the point by up to ``|C'| * ulp(u)``, which the tolerance includes.
"""

from __future__ import annotations

import numpy as np
import pytest
from _support import knots_and_random, scale
from hypothesis import given
from hypothesis import strategies as st
from scipy.interpolate import BSpline

from splinecad import BSplineCurve, knots
from splinecad import strategies as sst
from splinecad.errors import KnotVectorError

TOL = 1e-12
EPS = np.finfo(float).eps

CLOSED = sst.closed_curves(degree=st.integers(1, 6), dim=st.integers(1, 3),
                           rational=st.booleans(), seam_multiplicity=st.integers(1, 2),
                           interior_multiplicity=st.integers(1, 2))
GENERIC = sst.closed_curves(degree=st.integers(1, 6), dim=st.integers(1, 3),
                            rational=st.booleans(), seam_multiplicity=st.integers(1, 6),
                            generic=True)




def open_equivalent(curve: BSplineCurve) -> BSplineCurve:
    """The same curve on its extended (unwrapped) arrays, not periodic."""
    return BSplineCurve(curve.control_points, curve.knots, curve.degree, weights=curve.weights)




def test_closed_attributes():
    P = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0], [0.5, -0.5]])
    c = BSplineCurve.closed(P, 3)
    assert c.is_periodic and not c.is_clamped and not c.is_rational
    assert c.n_control == 5 + 3 and c.knots.size == 5 + 2 * 3 + 1
    assert c.domain == (0.0, 5.0) and c.period == 5.0
    assert np.array_equal(c.periodic_control_points, P)
    assert np.array_equal(c.periodic_knots, np.arange(6.0))
    assert np.array_equal(c.control_points[5:], P[:3])
    assert c.periodic_weights is None
    w = BSplineCurve.closed(P, 2, weights=[1, 2, 1, 2, 1])
    assert w.is_rational and np.array_equal(w.periodic_weights, [1, 2, 1, 2, 1])


@given(CLOSED)
def test_closed_curve_equals_its_open_extension_on_the_domain(curve):
    u = sample(curve)
    other = open_equivalent(curve)
    assert np.abs(curve(u) - other(u)).max() <= TOL * scale(curve)
    ders = curve.derivatives(u, 2, side="left")
    ref = other.derivatives(u, 2, side="left")
    a = curve.domain[0]
    inside = u > a  # at a, the left limit of a closed curve wraps to b
    for k in range(3):
        size = max(np.abs(ref[inside, k]).max(initial=0.0), scale(curve))
        assert np.abs(ders[inside, k] - ref[inside, k]).max(initial=0.0) <= TOL * size


@given(CLOSED, st.integers(-3, 3))
def test_periodicity(curve, shift):
    u = sample(curve)
    period = curve.period
    moved = u + shift * period
    speed = np.abs(curve.derivatives(u, 1)[:, 1]).max()
    tol = TOL * scale(curve) + 8 * EPS * np.abs(moved).max() * speed
    got = curve(moved)
    # a shift onto the seam from either side gives the other end's (equal) value
    assert np.abs(got - curve(u)).max() <= tol
    d = curve.derivatives(moved, 1)
    assert np.abs(d[:, 0] - got).max() <= TOL * scale(curve)


@given(CLOSED)
def test_wrapping_matches_scipy_periodic(curve):
    hom = np.array(curve.control_points)
    if curve.is_rational:
        w = np.asarray(curve.weights)
        hom = np.hstack([hom * w[:, None], w[:, None]])
    spl = BSpline(np.array(curve.knots), hom, curve.degree, extrapolate="periodic")
    a, b = curve.domain
    u = np.random.default_rng(4).uniform(a - 2 * (b - a), b + 2 * (b - a), 30)
    ref = spl(u)
    if curve.is_rational:
        ref = ref[:, :-1] / ref[:, -1:]
    speed = np.abs(curve.derivatives(sample(curve), 1)[:, 1]).max()
    tol = TOL * scale(curve) + 8 * EPS * np.abs(u).max() * speed
    assert np.abs(curve(u) - ref).max() <= tol


@given(GENERIC)
def test_seam_continuity_is_degree_minus_seam_multiplicity(curve):
    p = curve.degree
    tau = curve.periodic_knots
    m = int(np.count_nonzero(tau == tau[0]))
    a, b = curve.domain
    right = curve.derivatives(a, p + 1)
    left = curve.derivatives(b, p + 1, side="left")
    # also the left limit at a is the one at b
    assert np.array_equal(curve.derivatives(a, p, side="left"), left[: p + 1])
    jump = np.abs(left - right).max(axis=1)
    size = np.maximum(np.abs(left), np.abs(right)).max(axis=1)
    h = np.diff(tau)
    hmin = h[h > 0].min()
    for k in range(p - m + 1):
        # rounding floor of a k-th derivative, |P| (2 p / h)^k, times 1e-12
        floor = scale(curve) * (2 * p / hmin) ** k
        w = 1.0 if curve.weights is None else curve.weights.max() / curve.weights.min()
        assert jump[k] <= TOL * (size[k] + floor) * w ** (k + 1), (k, jump[k])
    # generic control points: the next derivative jumps
    assert jump[p - m + 1] > 1e-8 * size[p - m + 1]


@given(CLOSED, st.data())
def test_operations_keep_or_drop_periodicity_as_documented(curve, data):
    a, b = curve.domain
    u = data.draw(sst.parameters(curve), label="u")
    tol = TOL * scale(curve)
    probe = sample(curve)
    p = curve.degree
    tau = curve.periodic_knots
    count = int(np.count_nonzero(tau == u)) if u not in (a, b) else int(
        np.count_nonzero(tau == tau[0]))
    gaps = np.abs(curve.knots - u)
    if count < p and not ((gaps > 0) & (gaps < knots.MIN_GAP)).any():  # else KnotVectorError
        ins = curve.insert_knot(u)
        assert ins.is_periodic and ins.period == curve.period
        assert np.abs(ins(probe) - curve(probe)).max() <= tol
    for keep in (curve.elevate_degree(), curve.reversed(),
                 curve.transformed(np.eye(curve.dim)), curve.refine([])):
        assert keep.is_periodic and keep.period == curve.period
    el = curve.elevate_degree()
    assert np.abs(el(probe) - curve(probe)).max() <= tol
    if not curve.is_rational and p >= 2:
        if knots.multiplicities(tau)[1].max() < p:
            assert curve.derivative_curve().is_periodic
        else:  # a knot of multiplicity p: the hodograph jumps, no closed curve of degree p - 1
            with pytest.raises(KnotVectorError, match="discontinuous"):
                curve.derivative_curve()
    opened = curve.clamped()
    assert not opened.is_periodic and opened.is_clamped and opened.domain == curve.domain
    assert np.abs(opened(probe) - curve(probe)).max() <= tol
    if a < u < b:
        left, right = curve.split(u)
        assert not left.is_periodic and not right.is_periodic
    assert all(not s.is_periodic for s in curve.bezier_segments())


def test_insert_at_the_seam_raises_the_seam_multiplicity():
    P = np.random.default_rng(0).uniform(-1, 1, (6, 2))
    c = BSplineCurve.closed(P, 3)
    s = c.insert_knot(0.0, 2)
    tau = s.periodic_knots
    assert int(np.count_nonzero(tau == 0.0)) == 3 and int(np.count_nonzero(tau == 6.0)) == 3
    u = np.linspace(0, 6, 25)
    assert np.abs(s(u) - c(u)).max() <= TOL * 2
    # seam multiplicity 3 = degree: the curve passes through a control point there
    assert np.min(np.abs(s.periodic_control_points - s(0.0)).max(axis=1)) <= TOL * 2


def test_wrapping_keeps_parameters_inside_the_period_exactly():
    """Regression: a + mod(u - a, period) rounded 8.5e-72 to 0.0 (period start -1/1024).

    refine([0.0, 8.5e-72]) then tried to insert 0.0 twice and raised; points
    inside the period were also evaluated at rounded parameters whenever any
    parameter of the call lay outside.
    """
    tau = np.array([-1 / 1024, 0.332356771, 0.665690104, 0.9990234375])
    c = BSplineCurve.closed([[0.0], [1.0], [3.0]], 1, knots=tau)
    r = c.refine([0.0, 8.518297053207507e-72])
    assert r.periodic_knots[1] == 0.0 and r.periodic_knots[2] == 8.518297053207507e-72
    u = np.array([8.5e-72, 0.2, 5.0])
    assert np.array_equal(c(u)[:2], open_equivalent(c)(u[:2]))


def test_closed_with_seam_multiplicity_and_custom_knots_matches_construction():
    P = np.array([[0, 0], [2, 0], [3, 1], [2, 3], [0, 2.0]])
    tau = np.array([0, 0, 1, 1.5, 3, 4, 4.0])  # seam multiplicity 2, period 4
    c = BSplineCurve.closed(P, 3, knots=tau)
    assert c.period == 4.0 and c.domain == (0.0, 4.0)
    ext = knots.periodic_extension(tau, 3, 5)
    assert np.array_equal(c.knots, ext)
    assert np.all(np.diff(ext) >= 0)
    # period knots repeat shifted by the period
    assert np.allclose(ext[5 + 3:] - ext[3: 3 + ext.size - 8], 4.0, rtol=0, atol=1e-15)
    u = np.linspace(0, 4, 17)
    assert np.abs(c(u) - c(u + 4)).max() <= TOL * 10


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
def test_uniform_closed_curve_is_shift_invariant(degree):
    """Uniform knots: shifting the control points cyclically shifts the parameter by 1."""
    P = np.random.default_rng(degree).uniform(-5, 5, (degree + 3, 3))
    c = BSplineCurve.closed(P, degree)
    s = BSplineCurve.closed(np.roll(P, -1, axis=0), degree)
    u = np.linspace(0, c.period, 31)
    assert np.abs(s(u) - c(u + 1)).max() <= TOL * scale(c) * 10


def sample(curve: BSplineCurve, count: int = 20) -> np.ndarray:
    return knots_and_random(curve, count, 3)


def test_elevate_degree_with_an_inexact_seam_never_moves_the_curve():
    # seam -1 and a period of 5e16: -1 + period == period in floats; elevating twice moved
    # the curve by 12.6 (size 2), then it was refused; now it is computed (the kernel no
    # longer shifts spans by the inexact period)
    P = np.random.default_rng(0).uniform(-1, 1, (7, 1))
    for s in (1e3, 1e16, 1e20):
        c = BSplineCurve.closed(P, 3, knots=[-1, -1, s, s, 2 * s, 3 * s, 4 * s, 5 * s, 5 * s])
        t = np.linspace(*c.domain, 400)[:-1]
        for times in (1, 2, 3):
            e = c.elevate_degree(times)
            assert e.is_periodic and e.degree == 3 + times
            assert np.abs(e(t) - c(t)).max() <= 1e-14


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
@pytest.mark.parametrize("rational", [False, True])
def test_elevate_degree_closed_inexact_seams_random(degree, rational):
    # random knots whose seam is not a period apart in floats (seam far from 0 relative to
    # nothing, period huge): the elevated curve is the same curve, to the rounding of its
    # control points, on the whole period and at the seam from both sides
    rng = np.random.default_rng(100 + degree + 7 * rational)
    checked = 0
    for _ in range(12):
        n = degree + int(rng.integers(1, 5))
        period = 10.0 ** rng.uniform(15, 300)
        seam = float(rng.uniform(-3, 3))
        inner = np.sort(rng.uniform(0.05, 0.95, n - 1)) * period + seam
        tau = np.concatenate([[seam], inner, [seam + period]])
        if tau[0] + (tau[-1] - tau[0]) == tau[-1] and tau[-1] - (tau[-1] - tau[0]) == tau[0]:
            continue
        P = rng.uniform(-1, 1, (n, 2))
        w = rng.uniform(0.5, 2, n) if rational else None
        c = BSplineCurve.closed(P, degree, knots=tau, weights=w)
        a, b = c.domain
        t = np.concatenate([np.linspace(a, b, 97), c.knots[degree: -degree]])
        t = t[(t >= a) & (t <= b)]
        for times in (1, 2):
            e = c.elevate_degree(times)
            for side in ("left", "right"):
                dev = np.abs(e.derivatives(t, 0, side=side) - c.derivatives(t, 0, side=side)).max()
                assert dev <= 1e-13, (tau, times, side, dev)
        checked += 1
    assert checked >= 6
