"""splinecad.knots: constructors, multiplicities, spans, Greville points.

Oracles: the definitions written out directly (brute-force span search by the
inequalities, averages of knots computed one by one, The NURBS Book eq. 9.8
term by term).
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from splinecad import knots
from splinecad import strategies as sst

KNOTS = st.integers(1, 8).flatmap(
    lambda p: sst.knot_vectors(st.integers(p + 3, p + 10), p, "any").map(lambda k: (k, p)))


# -- Greville abscissae ------------------------------------------------------------------
@given(KNOTS)
def test_greville_is_the_average_of_degree_knots(case):
    k, p = case
    n = k.size - p - 1
    g = knots.greville(k, p)
    assert g.shape == (n,)
    for i in range(n):
        window = k[i + 1: i + p + 1]
        assert abs(g[i] - window.mean()) <= 1e-15 * max(1.0, np.abs(window).max())
        # never outside its knots (so never outside the support of N_i)
        assert window[0] <= g[i] <= window[-1]
        if window[0] == window[-1]:
            assert g[i] == window[0]


def test_greville_of_repeated_knots_is_exact():
    """Regression: the cumulative-sum formula gave 0.4999999999999999 for three 0.5s."""
    k = np.array([0, 0, 0, 1 / 6, 1 / 6, 1 / 6, 1 / 3, 0.5, 0.5, 0.5, 2 / 3, 5 / 6, 1, 1, 1])
    g = knots.greville(k, 2)
    assert g[7] == 0.5 and g[6] == 0.5
    assert g[2] == 1 / 6 and g[3] == 1 / 6
    assert g[0] == 0.0 and g[-1] == 1.0


# -- constructors ----------------------------------------------------------------------------
@given(st.integers(1, 8), st.integers(0, 10), st.floats(-5, 5), st.floats(0.1, 10))
def test_uniform_and_clamped_uniform(p, extra, a, length):
    n = p + 1 + extra
    b = a + length
    u = knots.uniform(n, p, (a, b))
    assert u.size == n + p + 1 and u[p] == a and u[n] == b
    h = (b - a) / (n - p)
    assert np.abs(np.diff(u) - h).max() <= 1e-12 * max(1.0, abs(a), abs(b))
    c = knots.clamped_uniform(n, p, (a, b))
    assert c.size == n + p + 1
    assert (c[: p + 1] == a).all() and (c[n:] == b).all()
    inner = c[p: n + 1]
    assert np.abs(np.diff(inner) - h).max() <= 1e-12 * max(1.0, abs(a), abs(b))


@given(st.integers(1, 6), st.lists(st.floats(0.1, 3), min_size=1, max_size=15))
def test_clamped_from_parameters_is_averaging(p, gaps):
    u = np.concatenate([[0.0], np.cumsum(gaps)])
    if u.size < p + 1:
        u = np.concatenate([u, u[-1] + np.arange(1, p + 2 - u.size)])
    m = u.size - 1
    k = knots.clamped_from_parameters(u, p)
    assert k.size == (m + 1) + p + 1
    assert (k[: p + 1] == u[0]).all() and (k[-p - 1:] == u[-1]).all()
    for j in range(1, m - p + 1):  # The NURBS Book eq. 9.8, term by term
        ref = sum(u[i] for i in range(j, j + p)) / p
        assert abs(k[j + p] - ref) <= 1e-13 * max(1.0, abs(ref))
    assert (np.diff(k) >= 0).all()


@given(KNOTS)
def test_multiplicities_round_trip(case):
    k, p = case
    distinct, mults = knots.multiplicities(k)
    assert (np.diff(distinct) > 0).all() and (mults >= 1).all() and mults.sum() == k.size
    assert np.array_equal(knots.from_multiplicities(distinct, mults), k)


# -- spans -----------------------------------------------------------------------------------
@given(KNOTS, st.data())
def test_find_span_satisfies_its_definition(case, data):
    k, p = case
    n = k.size - p - 1
    a, b = k[p], k[n]
    at = np.unique(k[(k >= a) & (k <= b)])
    rand = np.array(data.draw(st.lists(st.floats(a, b), min_size=1, max_size=10), label="u"))
    u = np.concatenate([at, rand])
    right = knots.find_span(k, p, u)
    left = knots.find_span(k, p, u, side="left")
    assert right.shape == u.shape and left.shape == u.shape
    assert ((right >= p) & (right <= n - 1)).all() and ((left >= p) & (left <= n - 1)).all()
    for x, r, lft in zip(u, right, left):
        # brute force: the non-empty span holding x (right: k_i <= x < k_i+1), clipped
        if x < b:
            assert k[r] <= x < k[r + 1]
        else:
            assert k[r] < k[r + 1] == b
        if x > a:
            assert k[lft] < x <= k[lft + 1]
        else:
            assert k[lft] == a < k[lft + 1]
    # vectorized over any shape
    grid = u[: 4 * (u.size // 4)].reshape(-1, 2, 2) if u.size >= 4 else u.reshape(1, -1)
    assert np.array_equal(knots.find_span(k, p, grid).ravel(),
                          knots.find_span(k, p, grid.ravel()))


def test_find_span_extrapolates_with_the_end_pieces():
    k = [0, 0, 0, 1, 2, 2, 2]
    assert knots.find_span(k, 2, [-5.0, 7.0]).tolist() == [2, 3]


# -- periodic extension ----------------------------------------------------------------------
@given(st.integers(1, 5), st.integers(0, 5), st.integers(1, 3), st.data())
def test_periodic_extension_repeats_the_period(p, extra, m, data):
    m = min(m, p)
    c = data.draw(sst.closed_curves(degree=p, dim=1, seam_multiplicity=m,
                                    n=p + 1 + m + extra), label="curve")
    tau = c.periodic_knots
    n = c.periodic_control_points.shape[0]
    period = tau[-1] - tau[0]
    ext = knots.periodic_extension(tau, p, n)
    assert ext.size == n + 2 * p + 1
    assert ext[p] == tau[0] and ext[n + p] == tau[-1]
    assert (np.diff(ext) >= 0).all()
    # knots one period apart differ by the period
    assert np.abs(ext[n:] - ext[: ext.size - n] - period).max() <= 1e-13 * (1 + abs(tau).max())
    knots.validate(ext, p, n + p)


def test_periodic_extension_seam_copies_are_exact():
    """Regression: a + (b - a) rounds one ulp below b here; the second seam copy was
    ext[n + p + 1] = a + period < ext[n + p] = b (a decreasing knot vector)."""
    tau = np.array([-0.7730478950856141, -0.7730478950856141, 0.828719068484703,
                    1.0730683930843679, 2.480719588123832, 4.2716881689779465,
                    4.2716881689779465])
    assert tau[0] + (tau[-1] - tau[0]) < tau[-1]
    ext = knots.periodic_extension(tau, 2, 5)
    assert (np.diff(ext) >= 0).all()
    assert ext[7] == ext[8] == tau[-1] and ext[2] == ext[3] == tau[0]
    knots.validate(ext, 2, 7)


# -- the strategies produce what they promise ------------------------------------------------
@given(st.integers(1, 6).flatmap(lambda p: st.tuples(
    st.just(p), st.sampled_from(sst.KNOT_KINDS), st.integers(p + 1 + p + 1, p + 12))),
    st.data())
def test_knot_strategies_deliver_their_kind(case, data):
    p, kind, n = case
    mult = data.draw(st.integers(2, p + 1), label="mult") if kind == "repeated" else None
    k = data.draw(sst.knot_vectors(n, p, kind, multiplicity=mult), label="knots")
    assert k.size == n + p + 1 and k.dtype == np.float64
    knots.validate(k, p, n)
    a, b = k[p], k[n]
    clamped = bool((k[: p + 1] == a).all() and (k[n:] == b).all())
    d, mm = knots.multiplicities(k)
    interior = mm[(d > a) & (d < b)]
    gaps = np.diff(d)
    if kind in ("uniform", "unclamped"):
        assert (mm == 1).all()
        if kind == "uniform":
            assert np.ptp(np.diff(k)) <= 1e-12 * (b - a)
    else:
        assert clamped
    if kind == "repeated":
        assert mult in interior
        assert interior.max() == mult
    if kind == "nearly_coincident":
        assert gaps.min() <= 2e-9 * (b - a)
    else:
        assert gaps.max() <= 4.0 * gaps.min() * (1 + 1e-9)


# -- extreme domains (issue 10) ----------------------------------------------------------
def test_a_domain_too_narrow_for_distinct_knots_is_refused():
    import pytest

    from splinecad import BSplineCurve
    from splinecad.errors import DomainError

    for fn in (knots.uniform, knots.clamped_uniform):
        with pytest.raises(DomainError, match="too narrow for 997 knot spans"):
            fn(1000, 3, (1e16, 1e16 + 64))
        k = fn(20, 3, (1e16, 1e16 + 64))   # 17 spans of 4 ulps: distinct, accepted
        BSplineCurve(np.zeros((20, 1)), k, 3)


def test_a_domain_wider_than_the_float_range():
    big = float(np.finfo(float).max)
    k = knots.clamped_uniform(5, 2, (-big, big))
    assert np.isfinite(k).all() and k[0] == -big and k[-1] == big and (np.diff(k) >= 0).all()
    assert np.allclose(k[2:6] / big, [-1, -1 / 3, 1 / 3, 1], rtol=1e-15, atol=0)
    import pytest

    from splinecad.errors import DomainError

    with pytest.raises(DomainError, match="leave the float range"):
        knots.uniform(5, 2, (-big, big))   # the knots beyond the ends would overflow
    assert np.isfinite(knots.uniform(5, 2, (-big / 4, big / 4))).all()
