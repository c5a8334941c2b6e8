"""Operations on BSplineCurve leave the geometry unchanged (to 1e-12 relative).

Knot insertion, refinement, degree elevation, split, Bezier segments,
reversal, affine transformation and clamping, for non-rational, rational and
closed curves: each result is compared with the original at random parameters
and at every knot of both curves, as right and as left limits.  Derivatives
are checked against central finite differences (the one approximate test), and
the hodograph curve against ``derivatives(t, 1)``.

Tolerances: 1e-12 times ``max(curve.size, max |P|)`` of the original curve.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from _support import scale
from hypothesis import assume, given
from hypothesis import strategies as st

from splinecad import BSplineCurve, knots
from splinecad import strategies as sst
from splinecad.errors import DomainError, KnotVectorError, NonFiniteError, SplineError

TOL = 1e-12




def probe(curve: BSplineCurve, *others: BSplineCurve, count: int = 20) -> np.ndarray:
    a, b = curve.domain
    ks = [curve.knots] + [o.knots for o in others]
    at = np.unique(np.concatenate(ks))
    at = at[(at >= a) & (at <= b)]
    return np.concatenate([at, np.random.default_rng(5).uniform(a, b, count)])


def assert_same_geometry(new: BSplineCurve, old: BSplineCurve, u: np.ndarray | None = None,
                         *, limits: bool = True) -> None:
    if u is None:
        u = probe(old, new)
    tol = TOL * scale(old)
    assert np.abs(new(u) - old(u)).max() <= tol
    if limits:
        left_new = new.derivatives(u, 0, side="left")[:, 0]
        left_old = old.derivatives(u, 0, side="left")[:, 0]
        assert np.abs(left_new - left_old).max() <= tol


def normal_gaps(curve: BSplineCurve, values) -> bool:
    """No new knot within a subnormal distance (< 2.2e-308) of another knot.

    Spans that short overflow 1 / h even in the de Boor recursion (a known
    limitation, reported); the tests keep clear of them.
    """
    k = np.sort(np.concatenate([curve.knots, np.ravel(values)]))
    d = np.diff(k)
    return bool(((d == 0) | (d >= np.finfo(float).tiny)).all())


CURVES = sst.curves(degree=st.integers(1, 6), dim=st.integers(1, 3), rational=st.booleans(),
                    periodic=st.booleans())


# -- knot insertion and refinement ---------------------------------------------------------
@given(CURVES, st.data())
def test_insert_knot_keeps_the_geometry(curve, data):
    u = data.draw(sst.parameters(curve), label="u")
    p = curve.degree
    ref = curve.periodic_knots if curve.is_periodic else curve.knots
    current = int(np.count_nonzero(ref == u))
    if curve.is_periodic and u == curve.domain[1]:
        current = int(np.count_nonzero(ref == ref[0]))  # the seam
    limit = p if curve.is_periodic else p + 1
    assume(current < limit)
    assume(normal_gaps(curve, [u]))
    times = data.draw(st.integers(1, limit - current), label="times")
    new = curve.insert_knot(u, times)
    assert new.is_periodic == curve.is_periodic and new.is_rational == curve.is_rational
    assert new.degree == p and new.domain == curve.domain
    if curve.is_periodic:
        n_old = curve.periodic_control_points.shape[0]
        assert new.periodic_control_points.shape[0] == n_old + times
    else:
        assert new.n_control == curve.n_control + times
        assert int(np.count_nonzero(new.knots == u)) == current + times
    assert_same_geometry(new, curve)


@given(CURVES, st.data())
def test_refine_keeps_the_geometry(curve, data):
    a, b = curve.domain
    new_knots = data.draw(st.lists(st.floats(a, b, exclude_min=True, exclude_max=True),
                                   min_size=0, max_size=5, unique=True), label="new_knots")
    limit = curve.degree if curve.is_periodic else curve.degree + 1
    new_knots = [x for x in new_knots if np.count_nonzero(curve.knots == x) < limit]
    assume(normal_gaps(curve, new_knots))
    new = curve.refine(new_knots)
    assert new.is_periodic == curve.is_periodic
    assert new.n_control == curve.n_control + len(new_knots)
    assert_same_geometry(new, curve)


# -- degree elevation ----------------------------------------------------------------------
@given(CURVES, st.integers(1, 2))
def test_elevate_degree_keeps_the_geometry_and_continuity(curve, times):
    new = curve.elevate_degree(times)
    assert new.degree == curve.degree + times
    assert new.is_periodic == curve.is_periodic and new.is_rational == curve.is_rational
    assert new.domain == curve.domain
    assert_same_geometry(new, curve)
    # every distinct knot's multiplicity grows by `times` (continuity is kept)
    old_k = curve.periodic_knots if curve.is_periodic else curve.clamped().knots
    new_k = new.periodic_knots if new.is_periodic else new.knots
    d_old, m_old = knots.multiplicities(old_k)
    d_new, m_new = knots.multiplicities(new_k)
    assert np.array_equal(d_old, d_new)
    assert np.array_equal(m_new, m_old + times)


def test_elevate_degree_zero_times_is_identity():
    c = BSplineCurve(np.eye(4, 2), knots.clamped_uniform(4, 2), 2)
    assert c.elevate_degree(0) is c


# -- split, Bezier segments, clamping --------------------------------------------------------
@given(CURVES, st.data())
def test_split_keeps_the_geometry(curve, data):
    a, b = curve.domain
    u = data.draw(sst.parameters(curve), label="u")
    assume(a < u < b and normal_gaps(curve, [u]))
    left, right = curve.split(u)
    assert left.domain == (a, u) and right.domain == (u, b)
    assert left.is_clamped and right.is_clamped
    assert not left.is_periodic and not right.is_periodic
    assert left.is_rational == curve.is_rational
    t = probe(curve)
    tl = np.concatenate([t[t <= u], [u]])
    tr = np.concatenate([t[t >= u], [u]])
    assert_same_geometry(left, curve, tl[tl < u], limits=True)
    assert_same_geometry(right, curve, tr, limits=False)
    tol = TOL * scale(curve)
    # the pieces meet at u: left's end is the left limit, right's start the right limit
    assert np.abs(left(u) - curve.derivatives(u, 0, side="left")[0]).max() <= tol
    assert np.abs(right(u) - curve(u)).max() <= tol


@given(CURVES)
def test_bezier_segments_keep_the_geometry(curve):
    pieces = curve.bezier_segments()
    p = curve.degree
    a, b = curve.domain
    k = curve.knots
    breaks = np.unique(k[(k >= a) & (k <= b)])
    assert len(pieces) == breaks.size - 1
    tol = TOL * scale(curve)
    rng = np.random.default_rng(0)
    for piece, lo, hi in zip(pieces, breaks[:-1], breaks[1:]):
        assert piece.domain == (lo, hi) and piece.degree == p
        assert piece.n_control == p + 1 and piece.is_clamped
        assert piece.is_rational == curve.is_rational
        u = np.concatenate([[lo], rng.uniform(lo, hi, 5)])
        assert np.abs(piece(u) - curve(u)).max() <= tol
        end = curve.derivatives(hi, 0, side="left")[0]
        assert np.abs(piece(hi) - end).max() <= tol
        # a Bezier piece interpolates its end control points
        assert np.abs(piece.control_points[0] - curve(lo)).max() <= tol
        assert np.abs(piece.control_points[-1] - end).max() <= tol


@given(sst.curves(degree=st.integers(1, 6), dim=st.integers(1, 3), rational=st.booleans(),
                  periodic=st.booleans(), kind="unclamped"))
def test_clamped_keeps_the_geometry(curve):
    c = curve.clamped()
    assert c.is_clamped and not c.is_periodic and c.domain == curve.domain
    assert c.is_rational == curve.is_rational
    assert_same_geometry(c, curve)
    assert c.clamped() is c


# -- reversal and affine maps ----------------------------------------------------------------
def derivative_floor(curve: BSplineCurve, k: int) -> float:
    """Rounding floor of a k-th derivative from the control points: |P| (2 p / h_min)^k."""
    h = np.diff(curve.knots)
    return scale(curve) * (2 * curve.degree / h[h > 0].min()) ** k


@given(CURVES, st.data())
def test_reversed_traverses_backwards(curve, data):
    """r(a + b - u) = c(u), with derivatives times (-1)^k.

    The reversed knots fl(a + b - t) are rounded (by up to du = ulp(max |a|, |b|)),
    which perturbs each piece: the k-th derivative by about
    du (|C^(k+1)| + |C^(k)| / h_min).  That term is part of the tolerance; it is
    negligible except for nearly coincident knots (h_min = 1e-9).
    """
    r = curve.reversed()
    a, b = curve.domain
    assert r.domain == curve.domain and r.is_periodic == curve.is_periodic
    assert r.is_rational == curve.is_rational
    n = data.draw(st.integers(0, 3), label="n")
    sign = (-1.0) ** np.arange(n + 1)
    h = np.diff(curve.knots)
    h_min = h[h > 0].min()
    du = 2 * np.spacing(max(abs(a), abs(b)))
    # random parameters, and each knot t against its image fl(a + b - t), which is
    # a knot of r: right limits of r are left limits of the curve
    k = curve.knots
    t = np.unique(k[(k > a) & (k < b)])
    u_random = np.random.default_rng(6).uniform(a, b, 15)
    for u, image in ((u_random, (a + b) - u_random), (t, (a + b) - t)):
        got = r.derivatives(image, n)
        ref = curve.derivatives(u, n + 1, side="left")
        ref_r = curve.derivatives(u, n + 1, side="right")
        big = np.maximum(np.abs(ref), np.abs(ref_r)).max(axis=-1) if u.size else ref[..., 0]
        for j in range(n + 1):
            err = np.abs(got[:, j] - sign[j] * ref[:, j]).max(axis=-1)
            bound = (TOL * (np.abs(ref[:, j]).max(axis=-1) + derivative_floor(curve, j))
                     + 2 * du * (big[:, j + 1] + big[:, j] / h_min))
            assert (err <= bound).all(), (j, err.max())
    assert np.abs(r(a) - curve(b)).max() <= TOL * scale(curve)
    assert np.abs(r(b) - curve(a)).max() <= TOL * scale(curve)
    # reversing twice moves each knot by a rounding (t -> a + b - (a + b - t)), so
    # exactly at a discontinuity the other side may be taken: compare between knots
    back = r.reversed()
    u = u_random
    speed = np.abs(curve.derivatives(u, 1)[:, 1]).max()
    assert np.abs(back(u) - curve(u)).max() <= TOL * scale(curve) + 4 * du * (
        speed + scale(curve) / h_min)


@given(CURVES, st.data())
def test_transformed_is_the_affine_image(curve, data):
    d = curve.dim
    rng = np.random.default_rng(data.draw(st.integers(0, 1000), label="seed"))
    lin = rng.uniform(-2, 2, (d, d))
    off = rng.uniform(-5, 5, d)
    u = probe(curve)
    ref = curve(u) @ lin.T + off
    s = scale(curve) * np.abs(lin).sum(axis=1).max() + np.abs(off).max()
    for matrix in (np.hstack([lin, off[:, None]]),
                   np.vstack([np.hstack([lin, off[:, None]]), np.r_[np.zeros(d), 1.0]])):
        t = curve.transformed(matrix)
        assert t.is_periodic == curve.is_periodic and t.is_rational == curve.is_rational
        assert np.abs(t(u) - ref).max() <= TOL * s
    t = curve.transformed(lin)
    assert np.abs(t(u) - curve(u) @ lin.T).max() <= TOL * s


# -- derivatives ---------------------------------------------------------------------------
@given(sst.curves(degree=st.integers(1, 7), dim=st.integers(1, 3), rational=st.booleans(),
                  periodic=st.booleans(), generic=True))
def test_derivatives_agree_with_central_differences(curve):
    """Approximate by nature: central differences, h = 1e-5 of the span, rel. tol 1e-6.

    The truncation error is h^2 / 6 |f'''| and the rounding error eps |f| / h;
    with h taken relative to the span's length (the scale on which the
    polynomial, or the rational function, varies) both stay below 1e-6 of the
    derivative's size for these well-conditioned curves.
    """
    p = curve.degree
    a, b = curve.domain
    k = curve.knots
    rng = np.random.default_rng(0)
    spans = [(k[j], k[j + 1]) for j in range(p, curve.n_control) if k[j + 1] - k[j] > 1e-6]
    assume(spans)
    n = min(p, 3)
    dense = curve.derivatives(np.linspace(a, b, 200), n)
    for lo, hi in spans:
        h = 1e-5 * (hi - lo)
        u = rng.uniform(lo + 3 * h, hi - 3 * h, 2)
        d = curve.derivatives(u, n)
        dp = curve.derivatives(u + h, n - 1)
        dm = curve.derivatives(u - h, n - 1)
        for order in range(1, n + 1):
            fd = (dp[:, order - 1] - dm[:, order - 1]) / (2 * h)
            size = np.abs(dense[:, order]).max() + np.abs(dense[:, order - 1]).max() / (b - a)
            assert np.abs(fd - d[:, order]).max() <= 1e-6 * size, order


@given(sst.curves(degree=st.integers(2, 7), dim=st.integers(1, 3), periodic=st.booleans(),
                  generic=True))
def test_derivative_curve_agrees_with_derivatives(curve):
    if curve.is_periodic:
        # a knot of multiplicity p: the hodograph jumps (KnotVectorError, tested below)
        assume(knots.multiplicities(curve.periodic_knots)[1].max() < curve.degree)
    d = curve.derivative_curve()
    assert d.degree == curve.degree - 1 and d.domain == curve.domain
    assert d.is_periodic == curve.is_periodic
    u = probe(curve)
    ref = curve.derivatives(u, 2)
    left = curve.derivatives(u, 2, side="left")
    # the size of C' and the rounding floor |P| sum |N'_i| of the reference
    k = curve.knots
    h = np.diff(k)
    size = np.abs(ref[:, 1]).max() + 2 * curve.degree * scale(curve) / h[h > 0].min()
    assert np.abs(d(u) - ref[:, 1]).max() <= TOL * size
    assert np.abs(d.derivatives(u, 0, side="left")[:, 0] - left[:, 1]).max() <= TOL * size
    if curve.degree >= 3:
        size2 = np.abs(ref[:, 2]).max() + 4 * curve.degree ** 2 * scale(curve) / h[h > 0].min() ** 2
        assert np.abs(d.derivatives(u, 1)[:, 1] - ref[:, 2]).max() <= TOL * size2


def test_derivative_curve_at_a_discontinuity():
    """A knot of multiplicity p + 1 (C^-1): the hodograph jumps with the curve's pieces."""
    k = np.array([0, 0, 0, 0.5, 0.5, 0.5, 1, 1, 1.0])
    ctrl = np.array([[0, 0], [1, 2], [2, 0], [5, 5], [6, 3], [8, 8.0]])
    c = BSplineCurve(ctrl, k, 2)
    d = c.derivative_curve()
    u = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    assert np.abs(d(u) - c.derivatives(u, 1)[:, 1]).max() <= TOL * 100
    left = d.derivatives(u, 0, side="left")[:, 0]
    assert np.abs(left - c.derivatives(u, 1, side="left")[:, 1]).max() <= TOL * 100


@pytest.mark.parametrize("op", ["insert_knot", "elevate_degree", "split", "reversed",
                                "clamped", "bezier_segments", "derivative_curve"])
def test_operations_return_new_curves_and_leave_the_original(op):
    ctrl = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0], [5.0, 1.0]])
    c = BSplineCurve(ctrl, knots.uniform(5, 3), 3)
    before = (c.control_points.copy(), c.knots.copy())
    args = {"insert_knot": (0.4,), "split": (0.5,)}.get(op, ())
    out = getattr(c, op)(*args)
    assert out is not c
    assert np.array_equal(c.control_points, before[0]) and np.array_equal(c.knots, before[1])


@pytest.mark.parametrize("rational", [False, True])
def test_operations_at_degree_25(rational):
    """Degree 25 (OCCT's maximum), explicit: insertion, split, Bezier pieces, elevation."""
    p = 25
    rng = np.random.default_rng(25)
    n = p + 5
    inner = np.sort(rng.uniform(0.1, 0.9, n - p - 1))
    k = np.concatenate([np.zeros(p + 1), inner, np.ones(p + 1)])
    w = rng.uniform(0.2, 5, n) if rational else None
    c = BSplineCurve(rng.uniform(-10, 10, (n, 3)), k, p, weights=w)
    assert_same_geometry(c.insert_knot(0.37, 3), c)
    assert_same_geometry(c.insert_knot(float(inner[1])), c)
    left, right = c.split(0.55)
    u = probe(c)
    assert np.abs(left(u[u <= 0.55]) - c(u[u <= 0.55])).max() <= TOL * scale(c)
    assert np.abs(right(u[u >= 0.55]) - c(u[u >= 0.55])).max() <= TOL * scale(c)
    for piece in c.bezier_segments():
        lo, hi = piece.domain
        t = np.linspace(lo, hi, 7)[:-1]
        assert np.abs(piece(t) - c(t)).max() <= TOL * scale(c)
    assert_same_geometry(c.elevate_degree(), c, limits=False)


# -- operations never return an invalid curve (issue 10) ----------------------------------
def assert_valid(c: BSplineCurve) -> None:
    """What the constructor accepts: pickle rebuilds through it."""
    assert np.isfinite(c.control_points).all()
    assert pickle.loads(pickle.dumps(c)) == c


def test_transformed_image_beyond_the_float_range_raises():
    c = BSplineCurve([[1e10, 0.0], [2e10, 1.0], [3e10, 0.0]], [0, 0, 0, 1, 1, 1], 2)
    with pytest.raises(NonFiniteError, match="transformed.*control_points"):
        c.transformed([[1e300, 0.0], [0.0, 1.0]])


def test_transformed_partial_sums_that_overflow_are_scaled():
    big = 1e308
    c = BSplineCurve([[big, big, big], [0.0, 0.0, 0.0]], [0, 0, 1, 1], 1)
    r = c.transformed([[1.0, 1.0, -1.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    assert_valid(r)
    assert r.control_points[0].tolist() == [big, big, big]   # exact: powers of two


def test_rational_operations_with_overflowing_homogeneous_points():
    # P w overflows (1e200 * 1e200); scaling all weights by one factor keeps the curve
    rng = np.random.default_rng(4)
    ctrl, w = rng.uniform(-1, 1, (6, 2)), rng.uniform(0.5, 2, 6)
    kn = knots.clamped_uniform(6, 3)
    big = BSplineCurve(ctrl * 1e200, kn, 3, weights=w * 1e200)
    ref = BSplineCurve(ctrl, kn, 3, weights=w)
    for op in (lambda c: c.insert_knot(0.3), lambda c: c.refine([0.2, 0.7]),
               lambda c: c.elevate_degree(), lambda c: c.split(0.4)[1],
               lambda c: c.bezier_segments()[1]):
        got, want = op(big), op(ref)
        assert_valid(got)
        assert np.abs(got.control_points / 1e200 - want.control_points).max() <= 1e-14
        ratio = got.weights / want.weights
        assert np.abs(ratio / ratio[0] - 1).max() <= 1e-14


def test_derivative_curve_drops_the_dead_basis_function():
    # a knot of multiplicity p + 1 at the domain start of an unclamped vector, and inside
    for kn in ([0, 1, 1, 1, 1, 2, 3, 4, 5], [0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2]):
        n = len(kn) - 4
        c = BSplineCurve(np.random.default_rng(1).normal(size=(n, 2)), kn, 3)
        d = c.derivative_curve()
        assert_valid(d)
        assert d.domain == c.domain
        u = np.linspace(*c.domain, 41)
        assert np.abs(d(u) - c.derivatives(u, 1)[:, 1]).max() <= 1e-12 * scale(c) * 10
        left = d.derivatives(u, 0, side="left")[:, 0]
        assert np.abs(left - c.derivatives(u, 1, side="left")[:, 1]).max() <= 1e-12 * scale(c) * 10


def test_derivative_curve_of_opposite_huge_coordinates():
    big = 1e308
    c = BSplineCurve([[-big], [big], [big]], [0, 0, 0, 4, 4, 4], 2)   # P1 - P0 overflows
    d = c.derivative_curve()
    assert_valid(d)
    assert d.control_points[:, 0].tolist() == [big, 0.0]   # 2 (2e308) / 4, exactly
    with pytest.raises(NonFiniteError, match="derivative_curve"):
        BSplineCurve([[-big], [big], [big]], [0, 0, 0, 0.5, 0.5, 0.5], 2).derivative_curve()


def test_closed_derivative_curve_at_a_c0_knot_raises():
    c = BSplineCurve.closed(np.random.default_rng(2).normal(size=(6, 2)), 3,
                            knots=[0, 1, 2, 2, 2, 3, 4])
    with pytest.raises(KnotVectorError, match="discontinuous at the knot 2"):
        c.derivative_curve()


def test_clamped_when_an_end_knot_already_has_multiplicity_degree_plus_one():
    c = BSplineCurve([[0.0], [1.0], [3.0], [2.0], [4.0], [1.0]], [0, 1, 1, 1, 1, 2, 3, 3, 3, 4], 3)
    cl = c.clamped()
    assert cl.knots.tolist() == [1, 1, 1, 1, 2, 3, 3, 3, 3]
    assert_valid(cl)
    assert_same_geometry(cl, c)
    c2 = BSplineCurve([[float(i)] for i in range(9)], [0, 0, 1, 1, 1, 1, 1, 2, 2, 2, 2, 2, 3, 3], 4)
    (piece,) = c2.bezier_segments()
    assert_valid(piece)
    assert_same_geometry(piece, c2)


def test_reversed_keeps_ulp_close_knots_apart():
    kn = [0.0, 0.0, 0.3, 0.3, float(np.nextafter(0.3, 1)), 1.6, 1.6]
    c = BSplineCurve([[0.0], [1.0], [2.0], [3.0], [4.0]], kn, 1)
    r = c.reversed()
    assert_valid(r)
    mults = knots.multiplicities(c.knots)[1]
    assert knots.multiplicities(r.knots)[1].tolist() == mults[::-1].tolist()
    u = np.linspace(0, 1.6, 33)
    assert np.abs(r(u) - c(1.6 - u)).max() <= 1e-15 * 4


@pytest.mark.parametrize("u", [5e-324, 1e-310, 1 - 1e-17])
def test_split_refuses_a_piece_narrower_than_min_gap(u):
    c = BSplineCurve([[0.0], [1.0], [2.0]], [0, 0, 0, 1, 1, 1], 2)
    if u == 1 - 1e-17:   # rounds to 1: the domain end
        with pytest.raises(DomainError, match="a < u < b"):
            c.split(u)
        return
    with pytest.raises(DomainError, match="narrower than the smallest normal"):
        c.split(u)
    left, right = c.split(1e-300)
    assert_valid(left) and assert_valid(right)


def test_elevate_degree_refuses_work_that_would_not_finish():
    c = BSplineCurve(np.random.default_rng(0).normal(size=(10, 3)), knots.clamped_uniform(10, 3), 3)
    with pytest.raises(SplineError, match=r"times=1000000.*ELEVATE_WORK_LIMIT"):
        c.elevate_degree(10**6)
    assert c.elevate_degree(5).degree == 8


@pytest.mark.parametrize("rational", [False, True])
def test_bezier_segments_share_end_points_and_match_knot_insertion(rational):
    # the vectorized extraction agrees with Boehm insertion up to the multiplicity p
    rng = np.random.default_rng(7)
    p = 4
    mults = [1, 2, 3, 4, 5, 1, 2, 1]           # every multiplicity up to p + 1 (a jump)
    inner = np.repeat(np.arange(1.0, 9.0), mults)
    n = inner.size + p + 1
    kn = np.concatenate([[0.0] * (p + 1), inner, [9.0] * (p + 1)])
    w = rng.uniform(0.5, 2, n) if rational else None
    c = BSplineCurve(rng.normal(size=(n, 3)), kn, p, weights=w)
    pieces = c.bezier_segments()
    ref = c
    for v, m in zip(*knots.multiplicities(inner)):
        if m < p:
            ref = ref.insert_knot(v, p - int(m))
    for i, piece in enumerate(pieces):
        assert_valid(piece)
        first = int(np.searchsorted(ref.knots, piece.domain[0], side="right")) - p - 1
        want = ref.control_points[first: first + p + 1]
        assert np.abs(piece.control_points - want).max() <= 1e-13 * scale(c)
        if i and mults[i - 1] <= p:   # continuous there: the very same point
            assert (piece.control_points[0] == pieces[i - 1].control_points[-1]).all()
