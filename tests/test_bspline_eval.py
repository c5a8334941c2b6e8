"""BSplineCurve evaluation and derivatives against scipy and the seed's recursion.

Oracles: scipy.interpolate.BSpline (right limits at interior knots, the left
limit at the domain end, exactly the contract), the seed's Cox–de Boor sum
``sum_i N_i(t) P_i``, evaluation in homogeneous coordinates for NURBS curves,
and a mirrored scipy spline for left limits.

Tolerances: 1e-12 times ``scale(curve) = max(curve.size, max |P|)`` for
points (``max |P|`` covers a tiny polygon far from the origin, where rounding
is relative to the coordinates, not to the polygon's extent); for the k-th
derivative 1e-12 times the largest k-th hodograph control point (the k-th
derivative's own size).

Also the vectorization shape rule, input handling (non-contiguous, read-only,
integer, never modified), immutability, pickling, equality and hashing.
"""

from __future__ import annotations

import pickle
from math import comb

import numpy as np
import pytest
from _support import hodograph_scales, knots_and_random, scale
from hypothesis import given
from hypothesis import strategies as st
from scipy.interpolate import BSpline

from splinecad import BSplineCurve, basis, knots
from splinecad import strategies as sst
from splinecad.errors import KnotVectorError

TOL = 1e-12








def scipy_spline(curve: BSplineCurve, homogeneous: bool = False) -> BSpline:
    c = np.array(curve.control_points)
    if curve.is_rational and homogeneous:
        w = np.asarray(curve.weights)
        c = np.hstack([c * w[:, None], w[:, None]])
    return BSpline(np.array(curve.knots), c, curve.degree, extrapolate=False)


def seed_sum(curve: BSplineCurve, u: np.ndarray) -> np.ndarray:
    """sum_i N_i(t) P_i with the seed's recursion (left limit at the domain end)."""
    k = curve.knots
    p = curve.degree
    b = curve.domain[1]
    out = np.zeros((u.size, curve.dim))
    for j, t in enumerate(u):
        side = "left" if t == b else "right"
        for i in range(curve.n_control):
            out[j] += basis.cox_de_boor(k, i, p, float(t), side=side) * curve.control_points[i]
    return out


def rational_derivatives(hom_ders: np.ndarray, dim: int,
                         hom_scales: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """C^(k) from homogeneous derivatives A^(k), w^(k) (The NURBS Book eq. 4.8).

    Returns the derivatives (m, n+1, dim) and, per point and order, a
    first-order bound E_k on how rounding propagates through the formula when
    each homogeneous derivative of order j carries an error of one unit of
    ``hom_scales[j]`` (its hodograph's size): E_k = (s_k + sum_i binom(k, i)
    (s_i |C^(k-i)| + |w^(i)| E_(k-i)) + s_0 |C^(k)|) / w.
    """
    m, n1, _ = hom_ders.shape
    a = hom_ders[:, :, :dim]
    w = hom_ders[:, :, dim]
    c = np.zeros((m, n1, dim))
    err = np.zeros((m, n1))
    for k in range(n1):
        v = a[:, k].copy()
        e = np.full(m, hom_scales[k])
        for i in range(1, k + 1):
            v -= comb(k, i) * w[:, i, None] * c[:, k - i]
            e += comb(k, i) * (hom_scales[i] * np.abs(c[:, k - i]).max(axis=1)
                               + np.abs(w[:, i]) * err[:, k - i])
        c[:, k] = v / w[:, 0, None]
        err[:, k] = (e + hom_scales[0] * np.abs(c[:, k]).max(axis=1)) / w[:, 0]
    return c, err


# ---------------------------------------------------------------------------------------
# evaluation against scipy and the seed


@given(sst.curves(degree=st.integers(1, 10), dim=st.integers(1, 4)))
def test_evaluate_matches_scipy(curve):
    u = sample_parameters(curve)
    got = curve(u)
    ref = scipy_spline(curve)(u)
    assert np.abs(got - ref).max() <= TOL * scale(curve)


@given(sst.curves(degree=st.integers(1, 6), dim=st.integers(1, 3)))
def test_evaluate_matches_seed_recursion(curve):
    u = sample_parameters(curve, extra=3)
    assert np.abs(curve(u) - seed_sum(curve, u)).max() <= TOL * scale(curve)


@given(sst.curves(degree=st.integers(1, 10), dim=st.integers(1, 3), generic=True), st.data())
def test_derivatives_match_scipy(curve, data):
    p = curve.degree
    n = data.draw(st.integers(1, p + 2), label="n")
    u = sample_parameters(curve)
    got = curve.derivatives(u, n)
    assert got.shape == (u.size, n + 1, curve.dim)
    spl = scipy_spline(curve)
    scales = hodograph_scales(curve.control_points, curve.knots, p, n)
    for k in range(n + 1):
        ref = spl(u, nu=k) if k <= p else np.zeros_like(got[:, k])
        err = np.abs(got[:, k] - ref).max()
        assert err <= TOL * max(scales[k], scale(curve) * (k == 0)), (k, err, scales[k])


@given(sst.curves(degree=st.integers(1, 8), dim=st.integers(1, 3), generic=True), st.data())
def test_left_derivatives_match_mirrored_scipy(curve, data):
    """The left limit of c at u is the right limit of c(-x) at -u (sign (-1)^k)."""
    p = curve.degree
    n = data.draw(st.integers(0, p), label="n")
    u = sample_parameters(curve)
    got = curve.derivatives(u, n, side="left")
    mirror = BSpline(-np.array(curve.knots[::-1]), np.array(curve.control_points[::-1]), p,
                     extrapolate=False)
    scales = hodograph_scales(curve.control_points, curve.knots, p, n)
    a = curve.domain[0]
    for k in range(n + 1):
        ref = (-1) ** k * mirror(-u, nu=k)
        # at the start of the domain there is no left limit: the right one is used
        at_a = u == a
        ref[at_a] = scipy_spline(curve)(u[at_a], nu=k)
        assert np.abs(got[:, k] - ref).max() <= TOL * max(scales[k], scale(curve) * (k == 0))


@given(sst.curves(degree=st.integers(1, 7), dim=st.integers(1, 3), rational=True,
                  generic=True), st.data())
def test_rational_matches_homogeneous_evaluation(curve, data):
    """A NURBS curve is the projection of the non-rational curve on (w P, w)."""
    n = data.draw(st.integers(0, 3), label="n")
    u = sample_parameters(curve)
    hom = scipy_spline(curve, homogeneous=True)
    hom_ders = np.stack([hom(u, nu=k) for k in range(n + 1)], axis=1)
    scales = hodograph_scales(hom.c, curve.knots, curve.degree, n)
    ref, err = rational_derivatives(hom_ders, curve.dim, scales)
    got = curve.derivatives(u, n)
    assert np.abs(curve(u) - ref[:, 0]).max() <= TOL * scale(curve)
    hom_curve = BSplineCurve(hom.c, curve.knots, curve.degree)
    for k in range(n + 1):
        bound = TOL * err[:, k]
        assert (np.abs(got[:, k] - ref[:, k]).max(axis=1) <= bound).all(), k
    # the homogeneous curve itself, evaluated by splinecad, projects to the same points
    h = hom_curve(u)
    assert np.abs(h[:, :-1] / h[:, -1:] - curve(u)).max() <= TOL * scale(curve)


@pytest.mark.parametrize("kind", ["clamped_uniform", "clamped", "unclamped", "repeated",
                                  "nearly_coincident"])
@pytest.mark.parametrize("rational", [False, True])
def test_degree_25(kind, rational):
    """Degree 25, explicit cases: evaluation and derivatives vs scipy."""
    p = 25
    rng = np.random.default_rng(7)
    n = p + 8
    if kind == "clamped_uniform":
        k = knots.clamped_uniform(n, p)
    elif kind == "unclamped":
        k = np.cumsum(rng.uniform(1, 4, n + p + 1))
        k = (k - k[p]) / (k[n] - k[p])
    else:
        inner = np.sort(rng.uniform(0.05, 0.95, n - p - 1))
        if kind == "repeated":
            inner[2:6] = inner[2]
        elif kind == "nearly_coincident":
            inner[3] = inner[2] + 1e-9
        k = np.concatenate([np.zeros(p + 1), np.sort(inner), np.ones(p + 1)])
    ctrl = rng.uniform(-10, 10, (n, 3))
    w = rng.uniform(0.2, 5, n) if rational else None
    curve = BSplineCurve(ctrl, k, p, weights=w)
    u = sample_parameters(curve, extra=40)
    hom = scipy_spline(curve, homogeneous=True)
    nd = 3
    hom_ders = np.stack([hom(u, nu=j) for j in range(nd + 1)], axis=1)
    got = curve.derivatives(u, nd)
    scales = hodograph_scales(hom.c, k, p, nd)
    if rational:
        ref, err = rational_derivatives(hom_ders, 3, scales)
        for j in range(nd + 1):
            bound = TOL * err[:, j]
            assert (np.abs(got[:, j] - ref[:, j]).max(axis=1) <= bound).all(), j
    else:
        for j in range(nd + 1):
            assert np.abs(got[:, j] - hom_ders[:, j]).max() <= TOL * scales[j], j
    # evaluate and derivatives(..., 0) may take different kernels: equal to rounding
    assert np.abs(curve(u) - got[:, 0]).max() <= TOL * scale(curve)


def test_degree_25_high_order_derivatives():
    p = 25
    rng = np.random.default_rng(3)
    n = p + 4
    k = knots.clamped_uniform(n, p)
    curve = BSplineCurve(rng.uniform(-10, 10, (n, 2)), k, p)
    u = sample_parameters(curve, extra=10)
    got = curve.derivatives(u, p + 1)
    spl = scipy_spline(curve)
    scales = hodograph_scales(curve.control_points, k, p, p)
    for j in range(p + 1):
        assert np.abs(got[:, j] - spl(u, nu=j)).max() <= TOL * scales[j], j
    assert (got[:, p + 1] == 0).all()


@given(sst.curves(degree=st.integers(1, 6), dim=st.integers(1, 3),
                  rational=st.booleans(), generic=True), st.data())
def test_extrapolation_uses_the_end_pieces(curve, data):
    a, b = curve.domain
    length = b - a
    u = np.array([a - 0.3 * length, a - 1e-3, b + 1e-3, b + 0.3 * length])
    spl = BSpline(np.array(curve.knots), scipy_spline(curve, homogeneous=True).c,
                  curve.degree, extrapolate=True)
    ref = spl(u)
    if curve.is_rational:
        ref = ref[:, :-1] / ref[:, -1:]
    got = curve(u, extrapolate=True)
    # the end polynomials grow outside the domain: scale by their size there
    assert np.abs(got - ref).max() <= TOL * max(scale(curve), np.abs(ref).max())


# ---------------------------------------------------------------------------------------
# the shape rule and input handling

CUBIC = BSplineCurve(np.arange(12.0).reshape(6, 2) ** 1.5, knots.clamped_uniform(6, 3), 3)


@pytest.mark.parametrize("shape", [(), (0,), (1,), (5,), (2, 3), (4, 0, 2), (1, 1, 1)])
def test_shape_rule(shape):
    t = np.random.default_rng(0).uniform(0, 1, shape)
    assert CUBIC(t).shape == shape + (2,)
    assert CUBIC.evaluate(t).shape == shape + (2,)
    for n in (0, 1, 4):
        assert CUBIC.derivatives(t, n).shape == shape + (n + 1, 2)
    if t.size:
        flat = CUBIC(t.ravel())
        assert np.array_equal(CUBIC(t).reshape(-1, 2), flat)
        assert np.abs(CUBIC.derivatives(t, 2)[..., 0, :] - CUBIC(t)).max() <= TOL * scale(CUBIC)


def test_scalar_inputs():
    assert CUBIC(0.5).shape == (2,)
    assert CUBIC(np.float32(0.5)).shape == (2,)
    assert CUBIC(1).shape == (2,)
    assert np.array_equal(CUBIC(1), CUBIC(1.0))
    assert CUBIC.derivatives(0.25, 2).shape == (3, 2)
    assert np.array_equal(CUBIC([0.25])[0], CUBIC(0.25))
    assert CUBIC([]).shape == (0, 2)
    assert CUBIC.derivatives([], 3).shape == (0, 4, 2)


def test_non_contiguous_read_only_integer_inputs_are_not_modified():
    base = np.linspace(0, 1, 40)
    strided = base[::3]
    assert not strided.flags.c_contiguous or strided.base is not None
    ref = CUBIC(np.ascontiguousarray(strided))
    assert np.array_equal(CUBIC(strided), ref)
    ro = strided.copy()
    ro.flags.writeable = False
    assert np.array_equal(CUBIC(ro), ref)
    assert np.abs(CUBIC.derivatives(ro, 2)[:, 0] - ref).max() <= TOL * scale(CUBIC)
    fortran = np.asfortranarray(np.linspace(0, 1, 12).reshape(3, 4))
    assert np.array_equal(CUBIC(fortran), CUBIC(np.ascontiguousarray(fortran)))
    ints = np.array([0, 1])
    assert np.array_equal(CUBIC(ints), CUBIC(ints.astype(float)))
    before = base.copy()
    CUBIC(base)
    CUBIC.derivatives(base, 3, side="left")
    assert np.array_equal(base, before)
    # integer-typed, non-contiguous, read-only construction data
    ctrl = np.arange(24).reshape(6, 4)[:, ::2]
    ctrl.flags.writeable = False
    kn = np.array([0, 0, 0, 0, 1, 2, 3, 3, 3, 3])
    kn.flags.writeable = False
    c = BSplineCurve(ctrl, kn, 3, weights=np.ones(6, dtype=int))
    assert c.control_points.dtype == np.float64 and c.knots.dtype == np.float64
    assert c.weights is not None and c.weights.dtype == np.float64
    assert np.array_equal(c.control_points, ctrl)


def test_constructor_copies_its_inputs():
    ctrl = np.random.default_rng(1).uniform(-1, 1, (5, 3))
    kn = knots.clamped_uniform(5, 2)
    w = np.full(5, 2.0)
    saved = ctrl.copy(), kn.copy(), w.copy()
    c = BSplineCurve(ctrl, kn, 2, weights=w)
    value = c(0.3)
    ctrl[:] = 0
    kn[:] = np.arange(kn.size)
    w[:] = 9
    assert np.array_equal(c(0.3), value)
    ctrl[:], kn[:], w[:] = saved
    # operations leave the caller's arrays alone too
    c.insert_knot(0.4).refine([0.1, 0.2]).elevate_degree().split(0.5)
    assert np.array_equal(ctrl, saved[0]) and np.array_equal(kn, saved[1])


def test_curves_are_immutable():
    c = BSplineCurve([[0.0, 0.0], [1.0, 2.0], [3.0, 1.0]], [0, 0, 0, 1, 1, 1], 2,
                     weights=[1.0, 2.0, 1.0])
    for name in ("control_points", "knots", "degree", "weights", "foo", "_ctrl"):
        with pytest.raises(AttributeError):
            setattr(c, name, 1)
    with pytest.raises(AttributeError):
        del c.degree
    for arr in (c.control_points, c.knots, c.weights):
        assert not arr.flags.writeable
        with pytest.raises(ValueError):
            arr[0] = 5.0
    closed = BSplineCurve.closed(np.eye(4, 2), 2)
    for arr in (closed.control_points, closed.knots, closed.periodic_knots,
                closed.periodic_control_points):
        assert not arr.flags.writeable


@given(sst.curves(degree=st.integers(1, 5), rational=st.booleans(), periodic=st.booleans()))
def test_pickle_round_trip_equality_and_hash(curve):
    back = pickle.loads(pickle.dumps(curve))
    assert back == curve
    assert hash(back) == hash(curve)
    assert back.is_periodic == curve.is_periodic and back.is_rational == curve.is_rational
    assert back.period == curve.period
    u = sample_parameters(curve, extra=3)
    assert np.array_equal(back(u), curve(u))
    assert not back.control_points.flags.writeable


def test_equality():
    k = knots.clamped_uniform(4, 2)
    p = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0]])
    a = BSplineCurve(p, k, 2)
    assert a == BSplineCurve(p.copy(), k.copy(), 2)
    assert len({a, BSplineCurve(p, k, 2)}) == 1
    assert a != BSplineCurve(p + 1e-15 * (p == 1), k, 2)
    assert a != BSplineCurve(p, k, 2, weights=np.ones(4))
    assert a != BSplineCurve(p, knots.clamped_uniform(4, 1), 1)
    assert a != "curve"
    assert BSplineCurve(p, k, 2, weights=[1, 2, 1, 1]) != BSplineCurve(p, k, 2,
                                                                      weights=[1, 3, 1, 1])


def test_attributes():
    k = np.array([0, 0, 0, 0.5, 2, 2, 2.0])
    c = BSplineCurve([[0, 0], [1, 3], [2, 0], [3, 4]], k, 2)
    assert c.degree == 2 and c.order == 3 and c.dim == 2 and c.n_control == 4
    assert c.domain == (0.0, 2.0) and c.is_clamped and not c.is_rational
    assert not c.is_periodic and c.period is None and c.periodic_knots is None
    assert c.size == pytest.approx(5.0, rel=1e-15)
    assert c.weights is None
    u = BSplineCurve(np.eye(5, 2), knots.uniform(5, 2), 2)
    assert not u.is_clamped and u.domain == (0.0, 1.0)
    assert "BSplineCurve" in repr(c)


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
@pytest.mark.parametrize("width", [1e-9, 1e-60, 1e-130, 1e-300])
def test_very_short_spans_evaluate_finitely(degree, width):
    """Regression: the power-basis kernel multiplied C^(k) ~ h^-k (inf) by h^k (0) -> NaN.

    Found by inserting a knot 1e-130 from the domain start; such curves now
    fall back to the de Boor kernel.
    """
    rng = np.random.default_rng(degree)
    n = degree + 3
    inner = np.array([width, 0.5])
    k = np.concatenate([np.zeros(degree + 1), inner, np.ones(degree + 1)])
    ctrl = rng.uniform(-10, 10, (n, 2))
    curve = BSplineCurve(ctrl, k, degree)
    u = np.array([0.0, width / 2, width, 0.25, 0.5, 1.0])
    ref = BSpline(k, ctrl, degree)(u)
    assert np.abs(curve(u) - ref).max() <= TOL * scale(curve)
    inserted = BSplineCurve(ctrl, knots.clamped_uniform(n, degree), degree).insert_knot(width)
    assert np.isfinite(inserted(u)).all()
    assert np.isfinite(inserted.derivatives(u, degree)).all() or width < 1e-100


@pytest.mark.parametrize("degree", [3, 7])
@pytest.mark.parametrize("rational", [False, True])
def test_large_calls_take_the_parallel_path_and_agree(degree, rational):
    """Calls with many parameters run chunked in parallel; results agree with serial ones."""
    rng = np.random.default_rng(degree)
    n = 40
    w = rng.uniform(0.2, 5, n) if rational else None
    curve = BSplineCurve(rng.uniform(-10, 10, (n, 3)), knots.clamped_uniform(n, degree), degree,
                         weights=w)
    u = rng.uniform(0, 1, 50_000)
    u[::97] = rng.choice(np.unique(curve.knots), u[::97].size)  # some exactly at knots
    big = curve.derivatives(u, 2, side="left")
    small = np.concatenate([curve.derivatives(c, 2, side="left") for c in np.split(u, 100)])
    for k in range(3):
        size = max(np.abs(small[:, k]).max(), scale(curve))
        assert np.abs(big[:, k] - small[:, k]).max() <= TOL * size
    serial = np.concatenate([curve(c) for c in np.split(u, 100)])
    assert np.abs(curve(u) - serial).max() <= TOL * scale(curve)
    hom = scipy_spline(curve, homogeneous=True)(u[:2000])
    ref = hom[:, :3] / hom[:, 3:] if rational else hom
    assert np.abs(curve(u[:2000]) - ref).max() <= TOL * scale(curve)


def test_subnormal_spans_are_refused():
    # a span narrower than the smallest normal float overflows 1/h in every
    # evaluation scheme: such knots are refused with a clear error instead
    line = BSplineCurve([[0.0], [4.0]], [0, 0, 1, 1], 1)
    with pytest.raises(KnotVectorError, match="smallest normal float"):
        line.insert_knot(5e-324)
    with pytest.raises(KnotVectorError, match="smallest normal float"):
        BSplineCurve([[0.0], [1.0], [4.0]], [0, 0, 5e-324, 1, 1], 1)
    assert np.isfinite(line.insert_knot(1e-300)([0.0, 1e-300, 0.5])).all()


def sample_parameters(curve: BSplineCurve, extra: int = 9, seed: int = 0) -> np.ndarray:
    return knots_and_random(curve, extra, seed)
