"""The seed's properties of B-spline curves, as Hypothesis properties.

Each property is stated in the seed (lecture notes, B-spline curves): partition
of unity and non-negativity, local support (a control point influences at most
``order`` spans), clamped ends interpolate the end points tangent to the end
legs, the convex hull property per segment, C^(degree - m) continuity at a knot
of multiplicity m (and generically not more), ``order - 1`` coincident control
points are interpolated, ``order`` collinear control points give a straight
piece.  NURBS curves (positive weights) share all of them.

Tolerances: 1e-12 times ``max(curve.size, max |P|)``; for the k-th derivative
1e-12 times the size of the k-th hodograph's control points.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from _support import hodograph_scales, knots_and_random, scale
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.optimize import nnls

from splinecad import BezierCurve, BSplineCurve, basis, knots
from splinecad import strategies as sst

TOL = 1e-12




def hom_control_points(curve: BSplineCurve) -> np.ndarray:
    if curve.weights is None:
        return np.array(curve.control_points)
    w = curve.weights
    return np.hstack([curve.control_points * w[:, None], w[:, None]])






def replace_points(curve: BSplineCurve, ctrl: np.ndarray) -> BSplineCurve:
    return BSplineCurve(ctrl, curve.knots, curve.degree, weights=curve.weights)


ANY_CURVE = sst.curves(degree=st.integers(1, 7), dim=st.integers(1, 3), rational=st.booleans())
GENERIC = sst.curves(degree=st.integers(1, 7), dim=st.integers(1, 3), rational=st.booleans(),
                     generic=True)


# -- partition of unity and non-negativity ---------------------------------------------------
@given(st.integers(1, 10).flatmap(
    lambda p: sst.knot_vectors(st.integers(p + 3, p + 9), p, "any").map(lambda k: (k, p))))
def test_partition_of_unity_and_non_negativity(case):
    k, p = case
    n = k.size - p - 1
    a, b = k[p], k[n]
    u = np.concatenate([np.unique(k[(k >= a) & (k <= b)]),
                        np.random.default_rng(1).uniform(a, b, 30)])
    for side in ("right", "left"):
        B = basis.design_matrix(k, p, u, side=side).toarray()
        assert (B >= 0).all()
        assert np.abs(B.sum(axis=1) - 1).max() <= TOL
        # at most order non-zero functions at each parameter
        assert ((B != 0).sum(axis=1) <= p + 1).all()


@given(ANY_CURVE, st.lists(st.floats(-5, 5), min_size=3, max_size=3))
def test_translation_moves_every_point(curve, offset):
    """A consequence of the partition of unity (also for NURBS)."""
    d = np.array(offset[: curve.dim])
    moved = replace_points(curve, curve.control_points + d)
    u = sample(curve)
    assert np.abs(moved(u) - (curve(u) + d)).max() <= TOL * (scale(curve) + np.abs(d).max())


# -- local support ---------------------------------------------------------------------------
@given(GENERIC, st.data())
def test_a_control_point_influences_at_most_order_spans(curve, data):
    p, n = curve.degree, curve.n_control
    k = curve.knots
    i = data.draw(st.integers(0, n - 1), label="i")
    a, b = curve.domain
    lo, hi = k[i], k[i + p + 1]
    # the support [t_i, t_{i+p+1}] holds at most order non-empty spans of the domain
    inside = np.unique(np.clip(k[i: i + p + 2], a, b))
    assert inside.size - 1 <= curve.order
    ctrl = np.array(curve.control_points)
    ctrl[i] += np.random.default_rng(i).uniform(1, 2, curve.dim)
    moved = replace_points(curve, ctrl)
    u = np.concatenate([sample(curve, 60), np.linspace(max(a, lo), min(b, hi), 15)])
    change = np.abs(moved(u) - curve(u)).max(axis=1)
    # right limits: N_i(t) = 0 for t < t_i or t >= t_{i+p+1}; at b the left limit
    outside = (u < lo) | (u >= hi)
    outside[u == b] = not (lo < b <= hi)
    assert (change[outside] <= TOL * scale(curve)).all()
    # and the point does move the curve inside its support: at its Greville
    # abscissa (clipped to the domain) N_i > 0 (by the seed's recursion)
    g = float(np.clip(knots.greville(k, p)[i], a, b))
    side = "left" if g == b or (g == hi and g > lo) else "right"
    assert basis.cox_de_boor(k, i, p, g, side=side) > 0
    moved_at_g = moved.derivatives(g, 0, side=side)[0] - curve.derivatives(g, 0, side=side)[0]
    assert np.abs(moved_at_g).max() > 0


# -- clamped ends ----------------------------------------------------------------------------
CLAMPED = st.sampled_from(["clamped", "clamped_uniform", "repeated", "nearly_coincident"]).flatmap(
    lambda kind: sst.curves(degree=st.integers(1, 8), dim=st.integers(1, 3),
                            rational=st.booleans(), kind=kind))


@given(CLAMPED)
def test_clamped_ends_interpolate_and_are_tangent_to_the_end_legs(curve):
    assert curve.is_clamped
    P, k, p, n = curve.control_points, curve.knots, curve.degree, curve.n_control
    w = np.ones(n) if curve.weights is None else curve.weights
    a, b = curve.domain
    d = curve.derivatives(np.array([a, b]), 1)
    s = scale(curve)
    assert np.abs(d[0, 0] - P[0]).max() <= TOL * s
    assert np.abs(d[1, 0] - P[-1]).max() <= TOL * s
    # C'(a) = p w1 / (w0 (t_{p+1} - t_1)) (P1 - P0); C'(b) likewise with the last leg
    start = p * w[1] / (w[0] * (k[p + 1] - k[1])) * (P[1] - P[0])
    end = p * w[-2] / (w[-1] * (k[n + p - 1] - k[n - 1])) * (P[-1] - P[-2])
    # the first derivative's size, and the rounding floor of a derivative from
    # the control points, |P| sum |N'_i| <= |P| 2 p / h, on the end spans
    d1 = hodograph_scales(hom_control_points(curve), k, p, 1)[1] / w.min()
    wr = w.max() / w.min()
    floor_a = 2 * p * s / (k[p + 1] - k[p])
    floor_b = 2 * p * s / (k[n] - k[n - 1])
    assert np.abs(d[0, 1] - start).max() <= TOL * (d1 + floor_a) * wr
    assert np.abs(d[1, 1] - end).max() <= TOL * (d1 + floor_b) * wr


# -- convex hull -----------------------------------------------------------------------------
def hull_residual(points: np.ndarray, x: np.ndarray, s: float) -> float:
    """Distance (relative to s) from x to the convex hull of points, by NNLS.

    Minimizes |(sum_i l_i P_i - x) / s, sum_i l_i - 1| over l >= 0: zero (to
    rounding) exactly when x is a convex combination of the points, and at
    least dist(x, hull) / (s + diameter) otherwise.  Degenerate hulls
    (coincident or collinear points) need no special case.
    """
    A = np.vstack([points.T / s, np.ones(points.shape[0])])
    rhs = np.concatenate([x / s, [1.0]])
    lam, _ = nnls(A, rhs)
    return float(np.abs(A @ lam - rhs).max())


def test_hull_residual_detects_outside_points():
    tri = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    assert hull_residual(tri, np.array([0.2, 0.3]), 1.0) <= 1e-15
    assert hull_residual(tri, np.array([0.6, 0.6]), 1.0) > 0.05  # distance 0.14
    seg = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]])  # degenerate hull
    assert hull_residual(seg, np.array([0.5, 0.5]), 1.0) <= 1e-15
    assert hull_residual(seg, np.array([0.5, 0.6]), 1.0) > 0.01  # distance 0.07


@given(ANY_CURVE)
def test_each_segment_lies_in_the_convex_hull_of_its_order_control_points(curve):
    p, n = curve.degree, curve.n_control
    k = curve.knots
    s = scale(curve)
    rng = np.random.default_rng(2)
    for j in range(p, n):
        if k[j] == k[j + 1]:
            continue
        u = np.concatenate([[k[j], k[j + 1]], rng.uniform(k[j], k[j + 1], 6)])
        # the span's own polynomial: right limit at its start, left limits after
        pts = np.vstack([curve.derivatives(u[:1], 0)[:, 0],
                         curve.derivatives(u[1:], 0, side="left")[:, 0]])
        for x in pts:
            assert hull_residual(curve.control_points[j - p: j + 1], x, s) <= 10 * TOL


# -- continuity at knots ---------------------------------------------------------------------
KNOTTED = st.sampled_from(["repeated", "clamped", "unclamped", "nearly_coincident"]).flatmap(
    lambda kind: sst.curves(degree=st.integers(1, 7), dim=st.integers(1, 3),
                            rational=st.booleans(), kind=kind, generic=True))


@given(KNOTTED)
def test_continuity_at_a_knot_of_multiplicity_m(curve):
    p = curve.degree
    a, b = curve.domain
    distinct, mults = knots.multiplicities(curve.knots)
    interior = (distinct > a) & (distinct < b)
    hom = hom_control_points(curve)
    k = curve.knots
    w = 1.0 if curve.weights is None else float(curve.weights.min())
    wr = 1.0 if curve.weights is None else float(curve.weights.max() / curve.weights.min())
    for u, m in zip(distinct[interior], mults[interior]):
        # the hodographs of the control points whose support holds u (local sizes)
        i0 = int(np.searchsorted(k, u, side="left")) - p - 1
        i1 = int(np.searchsorted(k, u, side="right")) - 1
        i0 = max(i0, 0)
        i1 = min(i1, curve.n_control - 1)
        scales = hodograph_scales(hom[i0: i1 + 1], k[i0: i1 + p + 2], p, p + 1)
        left = curve.derivatives(u, p + 1, side="left")
        right = curve.derivatives(u, p + 1, side="right")
        jump = np.abs(left - right).max(axis=1)
        smooth = p - int(m)
        for order in range(smooth + 1):
            # derivatives of a NURBS curve: Leibniz terms of up to this order
            tol = TOL * max(scales[: order + 1]) * wr ** (order + 1) / w
            assert jump[order] <= tol, (u, m, order, jump[order], tol)
        # generic control points (and weights): the next derivative jumps
        nxt = smooth + 1
        assert jump[nxt] > 1e-8 * max(scales[nxt], scales[0] * (nxt == 0)) / w / wr ** 2, (
            u, m, nxt, jump[nxt])


# -- coincident and collinear control points -------------------------------------------------
@given(ANY_CURVE, st.data())
def test_order_minus_one_coincident_control_points_are_interpolated(curve, data):
    p, n = curve.degree, curve.n_control
    k = curve.knots
    j = data.draw(st.integers(0, n - p), label="j")
    u = k[j + p]
    a, b = curve.domain
    m = int(np.count_nonzero(k == u))
    assume(m <= p or u in (a, b))
    q = np.array(curve.control_points[min(j, n - 1)])
    ctrl = np.array(curve.control_points)
    ctrl[j: j + p] = q
    c = replace_points(curve, ctrl)
    sides = ["right", "left"] if a < u < b else ["left" if u == b else "right"]
    for side in sides:
        got = c.derivatives(u, 0, side=side)[0]
        assert np.abs(got - q).max() <= TOL * scale(c), side


@given(sst.curves(degree=st.integers(1, 7), dim=st.integers(2, 3), rational=st.booleans()),
       st.data())
def test_order_collinear_control_points_give_a_straight_piece(curve, data):
    p, n = curve.degree, curve.n_control
    k = curve.knots
    j = data.draw(st.integers(0, n - p - 1), label="j")
    span = j + p  # the span [t_{j+p}, t_{j+p+1}) uses P_j .. P_{j+p}
    assume(k[span] < k[span + 1])
    rng = np.random.default_rng(j)
    origin = rng.uniform(-5, 5, curve.dim)
    direction = rng.normal(size=curve.dim)
    direction /= np.linalg.norm(direction)
    s = data.draw(st.lists(st.floats(-5, 5), min_size=p + 1, max_size=p + 1), label="s")
    ctrl = np.array(curve.control_points)
    ctrl[j: j + p + 1] = origin + np.outer(s, direction)
    c = replace_points(curve, ctrl)
    u = np.concatenate([[k[span]], rng.uniform(k[span], k[span + 1], 10)])
    pts = c(u)
    rel = pts - origin
    off_line = rel - np.outer(rel @ direction, direction)
    assert np.linalg.norm(off_line, axis=1).max() <= TOL * scale(c)
    # and the far end of the span, as a left limit
    end = c.derivatives(k[span + 1], 0, side="left")[0] - origin
    assert np.linalg.norm(end - (end @ direction) * direction) <= TOL * scale(c)


def sample(curve: BSplineCurve, count: int = 25, seed: int = 0) -> np.ndarray:
    return knots_and_random(curve, count, seed)


# -- size at any magnitude (issue 10) ---------------------------------------------------
@pytest.mark.parametrize("s", [1e-300, 1e-190, 1.0, 1e200, 1e300])
def test_size_is_the_true_box_diagonal_at_any_magnitude(s):
    # np.linalg.norm squares the extents: inf near 1e200, 0 near 1e-190
    c = BSplineCurve([[0.0, 0.0], [1.0 * s, 1.0 * s], [2.0 * s, 0.0]], [0, 0, 0, 1, 1, 1], 2)
    exact = math.hypot(2.0, 1.0) * s
    assert abs(c.size - exact) <= 4e-16 * exact
    assert abs(BezierCurve(c.control_points).size - exact) <= 4e-16 * exact


def test_size_saturates_beyond_the_float_range():
    big = float(np.finfo(float).max)
    c = BSplineCurve([[-big, -big], [big, big]], [0, 0, 1, 1], 1)
    assert c.size == big  # the diagonal is 2.8 * big: reported as the largest float
    assert BSplineCurve([[0.0], [5e-324]], [0, 0, 1, 1], 1).size == 5e-324


def test_equal_curves_hash_equally_with_signed_zeros():
    a = BSplineCurve([[0.0], [1.0]], [0.0, 0.0, 1.0, 1.0], 1)
    b = BSplineCurve([[-0.0], [1.0]], [-0.0, -0.0, 1.0, 1.0], 1)
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    w = BSplineCurve([[0.0], [1.0]], [0.0, 0.0, 1.0, 1.0], 1, weights=[1.0, 2.0])
    assert w != a and hash(w) != hash(a)
