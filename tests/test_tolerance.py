"""validation.tolerance: condition-aware bounds hold for accurate evaluations and catch errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from splinecad import BSplineCurve
from splinecad import strategies as sst
from splinecad.validation.cases import make_case
from splinecad.validation.tolerance import derivative_bounds, exact_derivatives, span_index


def _errors(c: BSplineCurve, u: np.ndarray, side: str, n: int = 3) -> np.ndarray:
    mine = c.derivatives(u, n, side=side)  # type: ignore[arg-type]
    exact = np.stack([exact_derivatives(c, float(x), n, side) for x in u])  # type: ignore[arg-type]
    return np.asarray(np.linalg.norm(mine - exact, axis=-1))


@given(sst.curves(degree=st.integers(1, 7), rational=st.booleans(), periodic=st.booleans()),
       st.integers(0, 2**32 - 1))
@settings(max_examples=25)
def test_splinecad_is_within_its_bounds(c: BSplineCurve, seed: int) -> None:
    a, b = c.domain
    u = np.random.default_rng(seed).uniform(a, b, 3)
    for side in ("right", "left"):
        bound = derivative_bounds(c, u, 3, side)  # type: ignore[arg-type]
        assert bound.shape == (3, 4)
        assert (_errors(c, u, side) <= bound).all()


@pytest.mark.parametrize("name", ["close-knots/1", "refined/3", "rational/2", "offset/4",
                                  "scale/0", "degree/20"])
def test_battery_cases_within_bounds_at_knots(name: str) -> None:
    c = make_case(name, 10).curve
    a, b = c.domain
    k = np.unique(c.knots[(c.knots >= a) & (c.knots <= b)])[:8]
    for side in ("right", "left"):
        assert (_errors(c, k, side) <= derivative_bounds(c, k, 3, side)).all()  # type: ignore[arg-type]


def test_bounds_are_tight_enough_to_catch_an_error() -> None:
    # an error of 1e-12 of the derivative's size is far above the rounding of a cubic
    c = make_case("clamped/3", 0).curve
    u = np.linspace(*c.domain, 7)
    bound = derivative_bounds(c, u, 3)
    size = np.linalg.norm(c.derivatives(u, 3), axis=-1).max(axis=0)
    assert (bound < 1e-12 * size).all()


def test_bounds_follow_the_curve_not_its_position() -> None:
    c = make_case("non-uniform/4", 0).curve
    u = np.linspace(*c.domain, 9)
    far = c.transformed(np.hstack([np.eye(c.dim), np.full((c.dim, 1), 1e6)]))
    big = c.transformed(1e8 * np.eye(c.dim))
    b0, bf, bb = (derivative_bounds(x, u, 3) for x in (c, far, big))
    np.testing.assert_allclose(bf[:, 1:], b0[:, 1:], rtol=1e-6)  # derivatives: translation-free
    assert (bf[:, 0] > 1e4 * b0[:, 0]).all()  # the point: ulps of 1e6
    np.testing.assert_allclose(bb, 1e8 * b0, rtol=1e-6)              # linear in the scale


def test_short_span_scale_enters_the_bound() -> None:
    # inside a knot cluster 1e-8 apart D2 is 1e8 times larger at one end of the span than
    # at the other: at the knot 0.5 its left limit (the short span) has that span's scale
    knots = [0, 0, 0, 0, 0.5 - 2e-8, 0.5 - 1e-8, 0.5, 1, 1, 1, 1]
    c = BSplineCurve(np.random.default_rng(1).normal(size=(7, 2)), knots, 3)
    left = derivative_bounds(c, [0.5], 2, "left")
    right = derivative_bounds(c, [0.5], 2, "right")
    d2 = np.linalg.norm(c.derivatives([0.5, 0.5 - 1e-8], 2)[:, 2], axis=-1)
    assert d2[1] > 1e7 * d2[0]
    assert left[0, 2] > 1e6 * right[0, 2]
    assert left[0, 2] < 1e-12 * d2[1]


def test_span_index_and_periodic_wrap() -> None:
    c = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1]], 2)
    a, b = c.domain
    assert span_index(c, [a], "left").tolist() == span_index(c, [b], "left").tolist()
    np.testing.assert_array_equal(derivative_bounds(c, [a + 0.3], 2),
                                  derivative_bounds(c, [b + 0.3], 2))


def test_mpmath_referee_agrees_with_rationals() -> None:
    c = make_case("rational/3", 0).curve
    x = float(np.mean(c.domain))
    np.testing.assert_allclose(exact_derivatives(c, x, 3, dps=50), exact_derivatives(c, x, 3),
                               rtol=1e-15, atol=0)


def test_bad_arguments() -> None:
    c = make_case("clamped/1", 0).curve
    with pytest.raises(ValueError, match="side"):
        derivative_bounds(c, 0.5, 1, "up")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="n must be"):
        derivative_bounds(c, 0.5, -1)
