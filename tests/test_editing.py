"""Curve editing: segment, reversed, with_seam_at (properties, errors, OCCT references)."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from splinecad import BSplineCurve, knots
from splinecad import strategies as sst
from splinecad.errors import DomainError, InputTypeError, NonFiniteError

needs_occ = pytest.mark.skipif(importlib.util.find_spec("OCP") is None,
                               reason="OCP (OpenCASCADE) is not installed")


def _scale(c: BSplineCurve) -> float:
    return max(c.size, float(np.abs(c.control_points).max()))


def _close(a: BSplineCurve, b: BSplineCurve, ua: np.ndarray, ub: np.ndarray,
           atol: float) -> None:
    np.testing.assert_allclose(a(ua), b(ub), rtol=0, atol=atol)


# -- segment ---------------------------------------------------------------------------
@given(sst.curves(degree=st.integers(1, 6), rational=st.booleans(), periodic=st.booleans()),
       st.floats(0.0, 0.9), st.floats(0.05, 1.0))
def test_segment_is_the_curve_on_its_interval(c: BSplineCurve, f0: float, f1: float) -> None:
    a, b = c.domain
    t0 = a + f0 * (b - a)
    if c.is_periodic:
        t1 = t0 + f1 * (b - a)           # may run across the seam
    else:
        t1 = t0 + f1 * (b - t0)
    assume(t1 - t0 > 1e-6 * (b - a))
    piece = c.segment(t0, t1)
    assert piece.domain == (t0, t1)
    assert piece.is_clamped and not piece.is_periodic
    u = np.linspace(t0, t1, 33)[:-1]     # the end is a left limit
    _close(piece, c, u, u, 1e-10 * _scale(c))
    inside = np.unique(piece.knots[(piece.knots > t0) & (piece.knots < t1)])
    if not c.is_periodic:
        expected = np.unique(c.knots[(c.knots > t0) & (c.knots < t1)])
        np.testing.assert_array_equal(inside, expected)


@given(sst.curves(degree=st.integers(1, 5), rational=st.booleans()))
def test_segment_of_the_whole_domain_is_clamped_and_the_same(c: BSplineCurve) -> None:
    a, b = c.domain
    piece = c.segment(a, b)
    u = np.linspace(a, b, 41)
    _close(piece, c, u, u, 1e-10 * _scale(c))
    if c.is_clamped:
        np.testing.assert_array_equal(piece.knots, c.knots)


def test_segment_across_the_seam_and_bad_input() -> None:
    loop = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1]], 3)
    arc = loop.segment(3.0, 5.5)
    u = np.linspace(3.0, 5.5, 11)
    np.testing.assert_allclose(arc(u), loop(u), atol=1e-15)
    np.testing.assert_array_equal(np.unique(arc.knots), [3.0, 4.0, 5.0, 5.5])
    with pytest.raises(DomainError, match="at most one period"):
        loop.segment(0.0, 4.5)
    c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2)
    with pytest.raises(DomainError, match="t0 < t1"):
        c.segment(0.5, 0.5)
    with pytest.raises(DomainError, match="t1 = 1.5 lies outside"):
        c.segment(0.5, 1.5)
    with pytest.raises(NonFiniteError):
        c.segment(float("nan"), 0.5)
    with pytest.raises(InputTypeError):
        c.segment("0", 0.5)  # type: ignore[arg-type]
    with pytest.raises(DomainError, match="narrower"):
        c.segment(0.0, 1e-310)


def test_segment_leaves_the_input_alone() -> None:
    ctrl = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]])
    c = BSplineCurve(ctrl, knots.clamped_uniform(4, 3), 3)
    before = c.control_points.copy()
    c.segment(0.2, 0.7)
    np.testing.assert_array_equal(c.control_points, before)


# -- reversed ---------------------------------------------------------------------------
@given(sst.curves(degree=st.integers(1, 6), rational=st.booleans(), periodic=st.booleans()))
def test_reversed_traverses_backwards_and_twice_is_the_curve(c: BSplineCurve) -> None:
    a, b = c.domain
    r = c.reversed()
    assert r.domain == (a, b)
    u = np.linspace(a, b, 31)[1:-1]
    left = c.derivatives(u, 0, side="left")[:, 0]  # reversed's right limit = curve's left one
    np.testing.assert_allclose(r((a + b) - u), left, rtol=0, atol=1e-9 * _scale(c))
    rr = r.reversed()
    np.testing.assert_allclose(rr(u), c(u), rtol=0, atol=1e-9 * _scale(c))
    np.testing.assert_array_equal(np.sort(r.periodic_control_points, axis=0),
                                  np.sort(c.periodic_control_points, axis=0))


# -- with_seam_at -----------------------------------------------------------------------
@given(sst.closed_curves(degree=st.integers(1, 5), rational=st.booleans(),
                         seam_multiplicity=st.integers(1, 3)), st.floats(0.0, 1.0))
def test_with_seam_at_is_the_same_closed_curve(c: BSplineCurve, f: float) -> None:
    a, b = c.domain
    x = a + f * (b - a)
    assume(x < b)
    m = c.with_seam_at(x)
    assert m.is_periodic and m.domain[0] == x
    assert m.period == pytest.approx(c.period, rel=1e-14)
    v = np.linspace(x, m.domain[1], 37)[:-1]
    np.testing.assert_allclose(m(v), c(v), rtol=0, atol=1e-9 * _scale(c))
    tau = c.periodic_knots
    assert tau is not None
    grew = 0 if np.any(tau == x) else 1
    assert m.periodic_control_points.shape[0] == c.periodic_control_points.shape[0] + grew


def test_with_seam_at_knots_and_errors() -> None:
    loop = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1], [0.5, -0.5]], 2)
    m = loop.with_seam_at(2.0)                   # an existing knot: no insertion
    assert m.periodic_knots.tolist() == [2.0, 3.0, 4.0, 5.0, 6.0, 7.0]
    assert loop.with_seam_at(0.0) is loop
    np.testing.assert_allclose(loop.with_seam_at(7.5)(2.75), loop(2.75), atol=1e-15)
    with pytest.raises(DomainError, match="closed"):
        BSplineCurve([[0, 0], [1, 1]], [0, 0, 1, 1], 1).with_seam_at(0.5)
    with pytest.raises(NonFiniteError):
        loop.with_seam_at(float("inf"))


# -- OCCT references --------------------------------------------------------------------

@needs_occ
@given(sst.curves(degree=st.integers(1, 5), rational=st.booleans(), periodic=st.booleans(),
                  occ_compatible=True), st.floats(0.05, 0.45), st.floats(0.55, 0.95))
def test_segment_gives_occts_poles(c: BSplineCurve, f0: float, f1: float) -> None:
    from splinecad.occ_ops_edit import occ_segment

    a, b = c.domain
    t0, t1 = a + f0 * (b - a), a + f1 * (b - a)
    k = c.knots
    assume(np.all(np.abs(k - t0) > 1e-6 * (b - a)) and np.all(np.abs(k - t1) > 1e-6 * (b - a)))
    mine, ref = c.segment(t0, t1), occ_segment(c, t0, t1)
    assert ref.domain == mine.domain
    np.testing.assert_allclose(mine.knots, ref.knots, rtol=0, atol=1e-14 * (1 + abs(b)))
    np.testing.assert_allclose(mine.control_points, ref.control_points, rtol=0,
                               atol=1e-12 * _scale(c))


@needs_occ
@given(sst.curves(degree=st.integers(1, 5), rational=st.booleans(), periodic=st.booleans(),
                  kind=st.sampled_from(["clamped", "repeated"]), occ_compatible=True))
def test_reversed_gives_occts_reverse(c: BSplineCurve) -> None:
    from splinecad.occ_ops_edit import occ_reversed

    mine, ref = c.reversed(), occ_reversed(c)
    np.testing.assert_array_equal(mine.periodic_control_points, ref.periodic_control_points)
    a, b = c.domain
    assert ref.domain == (a, b)
    mk = mine.periodic_knots if mine.is_periodic else mine.knots
    rk = ref.periodic_knots if ref.is_periodic else ref.knots
    np.testing.assert_allclose(mk, rk, rtol=0, atol=4 * np.spacing(max(abs(a), abs(b))))


@needs_occ
def test_occt_reverse_of_an_unclamped_curve_reflects_the_whole_knot_vector() -> None:
    """OCCT 7.9.3: Reverse() of an unclamped curve is not traversed by ReversedParameter."""
    from splinecad.occ_ops_edit import occ_reversed, occ_reversed_parameter

    c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0], [5, 1]], [0, 1, 2, 3, 4, 5, 7, 8], 2)
    ref = occ_reversed(c)
    u = 3.5
    v = float(occ_reversed_parameter(c, [u])[0])
    assert v == sum(c.domain) - u
    assert ref.domain != c.domain            # the flat knots reflected about 0 + 8, not 2 + 5
    np.testing.assert_allclose(c.reversed()(v), c(u), atol=1e-15)


@needs_occ
@given(sst.closed_curves(degree=st.integers(1, 5), dim=3, rational=st.booleans(),
                         occ_compatible=True), st.floats(0.01, 0.99))
def test_with_seam_at_gives_occts_set_origin(c: BSplineCurve, f: float) -> None:
    from splinecad.occ_ops_edit import occ_set_origin

    a, b = c.domain
    x = a + f * (b - a)
    mine, ref = c.with_seam_at(x), occ_set_origin(c, x)
    assert mine.domain[0] == ref.domain[0] == x
    assert mine.periodic_knots is not None and ref.periodic_knots is not None
    np.testing.assert_allclose(mine.periodic_knots, ref.periodic_knots, rtol=0,
                               atol=4 * np.spacing(abs(b) + (b - a)))
    np.testing.assert_allclose(mine.periodic_control_points, ref.periodic_control_points,
                               rtol=0, atol=1e-12 * _scale(c))


@needs_occ
def test_occt_segment_moves_an_end_next_to_a_knot() -> None:
    """OCCT 7.9.3's Segment snaps t0 = knot + 1e-11 onto the knot; splinecad keeps t0."""
    from splinecad.occ_ops_edit import occ_segment

    c = BSplineCurve(np.eye(7, 3), [0, 0, 0, 0, 0.25, 0.5, 0.75, 1, 1, 1, 1], 3)
    t0 = 0.25 + 1e-11
    assert c.segment(t0, 0.9).domain == (t0, 0.9)
    assert occ_segment(c, t0, 0.9).domain == (0.25, 0.9)


# -- reduce_degree ------------------------------------------------------------------------
@given(sst.curves(degree=st.integers(1, 6), rational=st.booleans(),
                  kind=st.sampled_from(["clamped", "repeated", "clamped_uniform", "unclamped"])),
       st.integers(1, 2))
def test_elevate_then_reduce_gives_the_curve_back(c: BSplineCurve, times: int) -> None:
    base = c.clamped()
    up = base.elevate_degree(times)
    back = up
    for _ in range(times):
        back = back.reduce_degree(tol=1e-9)
    assert back.degree == base.degree
    np.testing.assert_array_equal(back.knots, base.knots)
    np.testing.assert_allclose(back.control_points, base.control_points, rtol=0,
                               atol=1e-9 * _scale(c))
    if base.weights is not None:
        assert back.weights is not None
        np.testing.assert_allclose(back.weights / back.weights[0],
                                   base.weights / base.weights[0], rtol=1e-9)


@given(sst.curves(degree=st.integers(2, 6), rational=st.booleans(),
                  kind=st.sampled_from(["clamped", "repeated", "clamped_uniform"])))
def test_reduction_stays_within_its_bound(c: BSplineCurve) -> None:
    from splinecad._reduce import reduction

    a, b = c.domain
    d, m = knots.multiplicities(c.knots)
    inner = d[(d > a) & (d < b) & (m <= c.degree)]
    f = c.refine(inner) if inner.size else c       # reducible piece by piece
    res = reduction(f)
    assume(res.bound < 1e3)
    if f.weights is not None:
        assume(bool((res.hom[:, -1] > 0).all()))
    red = f.reduce_degree(tol=res.bound * (1 + 1e-12) + 1e-15)
    u = np.linspace(a, b, 201)[:-1]
    dev = float(np.linalg.norm(red(u) - f(u), axis=-1).max())
    assert dev <= res.bound * f.size + 1e-12 * _scale(c)


def test_reduce_degree_errors() -> None:
    from splinecad.errors import DegreeError, DegreeReductionError, SplineError

    c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], [0, 0, 0, 0.5, 1, 1, 1], 2)
    with pytest.raises(DegreeReductionError, match="error bound reaches") as info:
        c.reduce_degree(tol=1e-3)
    assert info.value.deviation > 0.5 and info.value.tol == 1e-3
    import pickle

    again = pickle.loads(pickle.dumps(info.value))
    assert again.deviation == info.value.deviation
    with pytest.raises(DegreeError):
        BSplineCurve([[0, 0], [1, 1]], [0, 0, 1, 1], 1).reduce_degree()
    with pytest.raises(DomainError, match="refine"):  # closed, simple knots: one piece left
        BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1]], 2).reduce_degree()
    with pytest.raises(SplineError, match="tol"):
        c.reduce_degree(tol=-1.0)
    # a curve that is a quadratic on each piece reduces after refine(): the pieces' joints
    # keep one order of continuity less
    q = c.refine([0.5]).elevate_degree()
    assert q.reduce_degree().degree == 2


@given(sst.closed_curves(degree=st.integers(1, 5), rational=st.booleans(),
                         seam_multiplicity=st.integers(1, 5),
                         interior_multiplicity=st.integers(1, 5)),
       st.integers(1, 2))
def test_closed_elevate_then_reduce_gives_the_curve_back(c: BSplineCurve, times: int) -> None:
    up = c.elevate_degree(times)
    back = up
    for _ in range(times):
        back = back.reduce_degree(tol=1e-9)
    assert back.is_periodic and back.degree == c.degree and back.domain == c.domain
    np.testing.assert_array_equal(back.periodic_knots, c.periodic_knots)
    np.testing.assert_allclose(back.periodic_control_points, c.periodic_control_points,
                               rtol=0, atol=1e-9 * _scale(c))
    if c.weights is not None:
        assert back.periodic_weights is not None and c.periodic_weights is not None
        np.testing.assert_allclose(back.periodic_weights / back.periodic_weights[0],
                                   c.periodic_weights / c.periodic_weights[0], rtol=1e-9)


@given(sst.closed_curves(degree=st.integers(2, 5), rational=st.booleans(),
                         seam_multiplicity=st.integers(1, 5)))
def test_closed_reduction_stays_within_its_bound(c: BSplineCurve) -> None:
    from splinecad._reduce import closed_reduction
    from splinecad.errors import DegreeReductionError, WeightsError

    tau = c.periodic_knots
    assert tau is not None
    d, m = knots.multiplicities(tau)
    f = c.refine(d[1:-1][m[1:-1] < c.degree])     # reducible piece by piece
    try:
        _, bound, pieces, seam = closed_reduction(f)
    except WeightsError:  # a rational reduction can leave the positive weights (as open)
        assume(False)
    assume(bound < 1e3)
    red = f.reduce_degree(tol=bound * (1 + 1e-12) + 1e-15)
    assert red.is_periodic and red.domain == f.domain and red.degree == f.degree - 1
    a, b = f.domain
    u = np.linspace(a, b, 301)
    dev = float(np.linalg.norm(red(u) - f(u), axis=-1).max())
    assert dev <= bound * f.size + 1e-12 * _scale(c)
    # the seam keeps one copy less, at least one; the interior knots one less each
    rt = red.periodic_knots
    assert rt is not None
    assert int(np.count_nonzero(rt == rt[0])) == max(int(m[0]) - 1, 1)
    if bound > 1e-6:
        with pytest.raises(DegreeReductionError, match="seam") as info:
            f.reduce_degree(tol=bound * (1 - 1e-9))
        assert info.value.deviation == bound


def test_closed_reduction_of_a_circle() -> None:
    from splinecad.conics import circle
    from splinecad.errors import DegreeReductionError

    ring = circle([0, 0, 0], 1.0)  # closed rational quadratic, three arcs (seam double)
    with pytest.raises(DegreeReductionError, match="seam") as info:
        ring.reduce_degree(tol=1e-3)
    assert info.value.deviation > 0.5            # a triangle is far from a circle
    tri = ring.reduce_degree(tol=10.0)
    assert tri.is_periodic and tri.degree == 1 and tri.domain == ring.domain
    # the arcs' ends are kept: the triangle's corners lie on the circle at the knots
    k = np.unique(ring.periodic_knots)[:-1]
    np.testing.assert_allclose(tri(k), ring(k), atol=1e-15)


# -- join -----------------------------------------------------------------------------
@given(sst.curves(degree=st.integers(1, 5), rational=st.booleans(), periodic=st.booleans()),
       st.floats(0.2, 0.4), st.floats(0.6, 0.8), st.integers(0, 2))
def test_join_of_the_pieces_is_the_curve(c: BSplineCurve, f1: float, f2: float,
                                         elevate: int) -> None:
    import splinecad

    base = c.clamped()
    a, b = base.domain
    u1, u2 = a + f1 * (b - a), a + f2 * (b - a)
    pieces = [base.segment(a, u1), base.segment(u1, u2).elevate_degree(elevate),
              base.segment(u2, b)]
    joined = splinecad.join(pieces)
    assert joined.degree == base.degree + elevate and joined.is_clamped
    assert joined.domain[0] == a and joined.domain[1] == pytest.approx(b, abs=1e-12 * (1 + abs(b)))
    u = np.linspace(a, b, 61)[1:-1]
    np.testing.assert_allclose(joined(u), base(u), rtol=0, atol=1e-9 * _scale(c))


def test_join_of_pieces_in_place_keeps_the_knots_and_a_jump() -> None:
    """Pieces that already start where the previous one ends are not shifted: the
    joined knots are the curve's bit for bit, so a jump (a knot of multiplicity
    degree + 1) stays at the same double and both sides of it match the curve."""
    import splinecad

    x = -0.010804850502723506  # (x - u1) + u1 != x in doubles
    c = BSplineCurve([[0.0, 0.0], [1.0, 1.0], [2.0, 5.0], [3.0, 0.0]],
                     [-3.5225, -3.5225, x, x, 4.0277, 4.0277], 1)
    u1, u2 = -1.46772, 2.63365
    pieces = [c.segment(-3.5225, u1), c.segment(u1, u2), c.segment(u2, 4.0277)]
    joined = splinecad.join(pieces)
    assert x in joined.knots.tolist() and joined.domain == c.domain
    jump = x
    for side in ("left", "right"):
        np.testing.assert_allclose(joined.derivatives(jump, 0, side=side),
                                   c.derivatives(jump, 0, side=side), rtol=0, atol=1e-14)


def test_join_errors_and_parametrization() -> None:
    import splinecad
    from splinecad.errors import DimensionError, JoinError, SplineError

    line = BSplineCurve([[0.0, 0.0], [1.0, 0.0]], [0, 0, 1, 1], 1)
    arc = BSplineCurve([[1.0, 0.0], [2.0, 0.0], [2.0, 1.0]], [5, 5, 5, 7, 7, 7], 2,
                       weights=[1.0, 0.5, 2.0])
    chain = splinecad.join([line, arc])
    assert chain.domain == (0.0, 3.0) and chain.is_rational
    np.testing.assert_allclose(chain(2.0), arc(6.0), atol=1e-15)     # shifted by 1 - 5
    np.testing.assert_allclose(chain(0.5), line(0.5), atol=1e-15)
    with pytest.raises(JoinError, match=r"curves\[1\] starts 1.41421") as info:
        splinecad.join([line, BSplineCurve([[2.0, 1.0], [1.0, 0.0]], [0, 0, 1, 1], 1)])
    assert info.value.index == 1 and "reversed()" in str(info.value)
    with pytest.raises(SplineError, match="at least one"):
        splinecad.join([])
    with pytest.raises(InputTypeError, match=r"curves\[1\]"):
        splinecad.join([line, "arc"])  # type: ignore[list-item]
    with pytest.raises(DimensionError):
        splinecad.join([line, BSplineCurve([[1.0, 0, 0], [2, 0, 0]], [0, 0, 1, 1], 1)])
    gap = BSplineCurve([[1.0, 1e-6], [2.0, 0.0]], [0, 0, 1, 1], 1)
    with pytest.raises(JoinError):
        splinecad.join([line, gap])
    joined = splinecad.join([line, gap], tol=1e-5)               # the midpoint of the ends
    np.testing.assert_allclose(joined.control_points[1], [1.0, 5e-7])


@needs_occ
def test_join_matches_occts_composite_curve() -> None:
    import splinecad
    from splinecad.occ_ops_edit import occ_join

    rng = np.random.default_rng(4)
    c1 = BSplineCurve(rng.normal(size=(5, 3)), [0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3)
    p2 = rng.normal(size=(4, 3))
    p2[0] = c1(1.0)
    c2 = BSplineCurve(p2, [2, 2, 2, 3, 5, 5, 5], 2)
    mine, ref = splinecad.join([c1, c2]), occ_join([c1, c2])
    np.testing.assert_array_equal(mine.knots, ref.knots)
    np.testing.assert_allclose(mine.control_points, ref.control_points, atol=1e-15)


@needs_occ
def test_join_of_rational_pieces_with_unequal_end_weights() -> None:
    """Pieces of a rational curve whose weights are scaled by 3 and 0.37 (the same
    curves): join matches each piece's weights to the previous end weight; the chain is
    the curve, and OCCT's CompCurveToBSplineCurve too, exact arithmetic deciding."""
    import splinecad
    from splinecad.occ_ops_edit import occ_join
    from splinecad.validation.tolerance import exact_derivatives

    rng = np.random.default_rng(11)
    n = 8
    c = BSplineCurve(rng.normal(size=(n, 3)), knots.clamped_uniform(n, 3), 3,
                     weights=rng.uniform(0.3, 3.0, n))
    pieces = [c.segment(0.0, 0.3), c.segment(0.3, 0.65), c.segment(0.65, 1.0)]
    for k, f in ((1, 3.0), (2, 0.37)):
        q = pieces[k]
        assert q.weights is not None
        pieces[k] = BSplineCurve(q.control_points, q.knots, q.degree, weights=f * q.weights)
    ends = [(q.weights[0], q.weights[-1]) for q in pieces if q.weights is not None]
    assert abs(ends[1][0] / ends[0][1] - 3.0) < 1e-12     # the end weights disagree
    mine = splinecad.join(pieces)
    ref = occ_join(pieces, tolerance=1e-9)
    u = np.linspace(0.0, 1.0, 9)
    exact = np.array([exact_derivatives(c, x, 0, "left" if x == 1.0 else "right")[0]
                      for x in u])
    for joined in (mine, ref):
        got = joined(u)
        assert np.abs(got - exact).max() <= 1e-14 * float(np.abs(exact).max())
    # splinecad keeps every junction knot (multiplicity degree), OCCT removes them
    assert mine.n_control == sum(q.n_control for q in pieces) - 2
    # piece 1's weights in the chain: scaled by one factor, to meet piece 0's end weight
    n0, n1 = pieces[0].n_control, pieces[1].n_control
    w0, w1 = pieces[0].weights, pieces[1].weights
    assert mine.weights is not None and w0 is not None and w1 is not None
    ratio = mine.weights[n0 - 1: n0 - 1 + n1] / w1
    np.testing.assert_allclose(ratio, w0[-1] / w1[0], rtol=1e-14)


@needs_occ
def test_occt_composite_curve_reverses_a_closed_piece() -> None:
    """OCCT 7.9.3 adds a piece whose both ends meet the chain reversed; join keeps it."""
    import splinecad
    from splinecad.occ_ops_edit import occ_join

    first = BSplineCurve([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [0, 0, 1, 1], 1)
    loop = BSplineCurve.closed([[1.0, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0]], 3).clamped()
    loop = loop.transformed(np.hstack([np.eye(3), (first(1.0) - loop(0.0))[:, None]]))
    mine, ref = splinecad.join([first, loop]), occ_join([first, loop])
    u = 1.0 + 1.5
    np.testing.assert_allclose(mine(u), loop(1.5), atol=1e-14)
    np.testing.assert_allclose(ref(u), loop(4.0 - 1.5), atol=1e-14)   # traversed backwards


def test_segment_check_across_the_seam_wraps_the_exact_referee() -> None:
    # seed 3 periodic/2: a segment across a closed curve's seam samples past the
    # period's end; the exact referee evaluated the closed curve there unwrapped and
    # reported a geometry change of 3.2 for both splinecad and OCCT (a false FAIL)
    pytest.importorskip("OCP")
    from splinecad.validation.cases import make_case
    from splinecad.validation.checks import run_checks

    (r,) = run_checks(make_case("periodic/2", 3), ["segment"])
    assert r.status == "pass", r.detail


def test_join_and_reduce_checks_cover_unequal_weights_and_closed_curves() -> None:
    # the battery's join check scales the pieces' weights so the end weights disagree at
    # both junctions; its reduce-degree check reduces a closed curve as a closed curve
    pytest.importorskip("OCP")
    from splinecad.validation.cases import make_case
    from splinecad.validation.checks import run_checks

    (j,) = run_checks(make_case("rational/1", 0), ["join"])
    assert j.status == "pass" and "x3 and x0.37" in j.detail, j.detail
    (r,) = run_checks(make_case("periodic/3", 1), ["reduce-degree"])
    assert r.status == "pass", r.detail
    assert "closed elevate+reduce: periodic knots same" in r.detail
    assert "refined closed curve reduced" in r.detail


def test_segment_of_one_whole_period_from_any_start() -> None:
    # t1 = t0 + period rounds to one ulp more than the period (found by Hypothesis): the
    # whole period from t0, not an error
    c = BSplineCurve.closed([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], 1,
                            knots=[0.0, 0.5936374267208134, 1.1872748534416269,
                                   1.7809122801624404])
    t0 = 0.5843618419283008
    t1 = t0 + c.period
    assert t1 - t0 > c.period
    piece = c.segment(t0, t1)
    assert piece.domain == (t0, t1)
    np.testing.assert_allclose(piece(t1), c(t0), atol=1e-15)
    with pytest.raises(DomainError, match="at most one period"):
        c.segment(t0, t0 + 1.01 * c.period)
