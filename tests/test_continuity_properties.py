"""Properties of continuity by knot removal: invariances, closed curves, refined curves vs
the battery's checks; and edge cases of basis/knots found with them."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from splinecad import BSplineCurve, basis, continuity_at
from splinecad import knots as K
from splinecad import strategies as sst
from splinecad.continuity import continuity_report
from splinecad.errors import DomainError, KnotVectorError
from splinecad.validation.cases import Case
from splinecad.validation.checks import run_checks
from splinecad.validation.checks.exact import exact_removal


@st.composite
def dyadic_curves(draw: st.DrawFn) -> BSplineCurve:
    """Curves whose data and knot removals are exact in binary floating point.

    Degree 1, 2 or 4 on unclamped integer knots (every ``t_{i+p} - t_i`` a power of
    two), control points on a 1/8 grid, a knot inserted at a quarter point
    (dyadic ``alpha``: the inserted poles are exact too, unless weights divide
    them), maybe power-of-two weights.
    So the genuine knots are clearly not removable and the inserted ones exactly
    are, and scaling, moving and reparametrising by powers of two change nothing.
    """
    p = draw(st.sampled_from([1, 2, 4]))
    n = draw(st.integers(p + 2, p + 6))
    dim = draw(st.integers(2, 3))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    ctrl = rng.integers(-64, 65, size=(n, dim)) / 8.0
    w = 2.0 ** rng.integers(-2, 3, size=n) if draw(st.booleans()) else None
    c = BSplineCurve(ctrl, np.arange(n + p + 1, dtype=float), p, weights=w)
    a, b = c.domain
    # one insertion: its alphas have the unit knots' power-of-two denominators (a second one
    # nearby would see the first among its knots)
    x = float(rng.integers(int(a), int(b))) + float(rng.choice([0.25, 0.5, 0.75]))
    return c.insert_knot(x)


def _verdicts(c: BSplineCurve, geometric: bool = True) -> list[tuple[object, ...]]:
    rows = continuity_report(c)
    return [(e.multiplicity, e.parametric, e.measured.removable)
            + ((e.geometric,) if geometric else ()) for e in rows]


def _scaled(c: BSplineCurve, s: float) -> BSplineCurve:
    return c.transformed(s * np.eye(c.dim))


def _moved(c: BSplineCurve, d: float) -> BSplineCurve:
    return c.transformed(np.hstack([np.eye(c.dim), np.full((c.dim, 1), d)]))


def _reweighted(c: BSplineCurve, f: float) -> BSplineCurve:
    w = np.ones(c.n_control) if c.weights is None else np.asarray(c.weights)
    return BSplineCurve(c.control_points, c.knots, c.degree, weights=w * f)


def _reparametrised(c: BSplineCurve, f: float) -> BSplineCurve:
    return BSplineCurve(c.control_points, c.knots * f, c.degree, weights=c.weights)


@given(dyadic_curves(), st.integers(-27, 27), st.integers(10, 30), st.integers(-20, 20))
@settings(max_examples=20)  # (each example: five continuity reports)
def test_exact_scaling_moving_and_reparametrising_change_nothing(
        c: BSplineCurve, e_scale: int, e_move: int, e_param: int) -> None:
    want = _verdicts(c)
    assert _verdicts(_scaled(c, 2.0**e_scale)) == want       # 1e-8 .. 1e8
    if not c.is_rational:  # (a rational insertion divides by the weight: inexact poles)
        assert _verdicts(_moved(c, 2.0**e_move)) == want     # 1e3 .. 1e9 away
    assert _verdicts(_reweighted(c, 2.0**e_param)) == want
    assert _verdicts(_reparametrised(c, 2.0**e_param)) == want
    # the inserted knots are removable, the original (integer) ones are not
    for e in continuity_report(c):
        assert (e.parametric == math.inf) == (e.u != round(e.u))


@given(dyadic_curves(), st.floats(-8, 8), st.floats(1e-3, 1e3), st.floats(0.01, 100))
@settings(max_examples=20)
def test_any_scaling_moving_and_weighting_keep_clear_verdicts(
        c: BSplineCurve, e_scale: float, move: float, factor: float) -> None:
    # factors that round the data: the verdicts, far from the tolerance, stay
    want = _verdicts(c, geometric=False)
    assert _verdicts(_scaled(c, 10.0**e_scale), geometric=False) == want
    assert _verdicts(_moved(c, move * c.size), geometric=False) == want
    assert _verdicts(_reweighted(c, factor), geometric=False) == want
    assert _verdicts(_reparametrised(c, factor), geometric=False) == want


@given(sst.closed_curves(degree=st.integers(1, 5), rational=st.booleans()))
def test_closed_curve_report_rows(c: BSplineCurve) -> None:
    tau = c.periodic_knots
    assert tau is not None
    rows = continuity_report(c)
    distinct, mults = K.multiplicities(tau)
    # one row per distinct knot of one period: the seam once (first), never its copy b
    assert len(rows) == distinct.size - 1
    assert [e.seam for e in rows] == [True] + [False] * (len(rows) - 1)
    assert rows[0].u == c.domain[0] and all(e.u < c.domain[1] for e in rows)
    assert [e.multiplicity for e in rows] == mults[:-1].tolist()
    assert [e.expected for e in rows] == [c.degree - int(m) for m in mults[:-1]]
    # the seam row is what continuity_at says at either end of the period
    for x in (c.domain[0], c.domain[1]):
        got = continuity_at(c, x)
        assert (got.parametric, got.removable) == (rows[0].parametric,
                                                   rows[0].measured.removable)


@st.composite
def refined_curves(draw: st.DrawFn) -> BSplineCurve:
    """Like the battery's ``refined`` category: a smooth two-span curve of degree 3..8
    refined with many knots of multiplicity p - 1, some of them nearly coincident."""
    p = draw(st.integers(3, 8))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    a = float(draw(st.floats(-5, 5)))
    b = a + float(draw(st.floats(0.5, 5)))
    inner = a + (b - a) * float(rng.uniform(0.3, 0.7))
    base = BSplineCurve(3.0 * rng.normal(size=(p + 2, 3)),
                        np.concatenate([np.full(p + 1, a), [inner], np.full(p + 1, b)]), p)
    count = draw(st.integers(8, 23))
    extra = np.sort(rng.uniform(a, b, count))
    if draw(st.booleans()):  # a nearly coincident pair
        extra = np.append(extra, extra[count // 2] + (b - a) * 10.0 ** -draw(st.integers(4, 9)))
    extra = np.unique(extra[(extra > a) & (extra < b) & (extra != inner)])
    return base.refine(np.repeat(extra, p - 1))


@given(refined_curves())
def test_refined_curves_continuity_agrees_with_the_checks(c: BSplineCurve) -> None:
    case = Case("refined", 0, 0, c, "generated like refined")
    results = {r.check: r for r in run_checks(case, ["continuity", "continuity-api"])}
    for r in results.values():
        assert r.status in ("pass", "n/a"), (r.check, r.detail)
    # continuity_at's verdict is the exact-arithmetic one wherever it is not borderline
    d, m = K.multiplicities(c.knots)
    for x, s in list(zip(d, m))[1:-1][:4]:
        got = continuity_at(c, float(x))
        devs = exact_removal(c, float(x), int(s))
        exact_t = next((i for i, v in enumerate(devs) if not v <= got.tol), len(devs))
        near = any(0.5 * got.tol < v < 2 * got.tol for v in devs[: exact_t + 1])
        assert got.removable == exact_t or near, (x, got, devs)


# -- basis and knots edge cases ---------------------------------------------------------
def test_cox_de_boor_index_range() -> None:
    k = [0, 0, 0, 1, 2, 2, 2]
    n = len(k) - 2 - 1
    assert basis.cox_de_boor(k, n - 1, 2, 2.0, side="left") == 1.0
    with pytest.raises(KnotVectorError, match=f"got {n}"):
        basis.cox_de_boor(k, n, 2, 1.0)
    with pytest.raises(KnotVectorError):
        basis.cox_de_boor(k, -1, 2, 1.0)


def test_design_matrix_domain_and_extrapolation() -> None:
    k = K.clamped_uniform(5, 3)
    with pytest.raises(DomainError, match="outside the domain"):
        basis.design_matrix(k, 3, [0.5, 1.25])
    x = np.array([-0.25, 0.5, 1.25])
    B = basis.design_matrix(k, 3, x, extrapolate=True).toarray()
    ctrl = np.random.default_rng(0).normal(size=(5, 2))
    c = BSplineCurve(ctrl, k, 3)
    np.testing.assert_allclose(B @ ctrl, c(x, extrapolate=True), atol=1e-13)
    np.testing.assert_allclose(B.sum(axis=1), 1.0, atol=1e-13)  # partition of unity holds
    D = basis.design_matrix(k, 3, x, nu=1, extrapolate=True).toarray()
    np.testing.assert_allclose(D @ ctrl, c.derivatives(x, 1, extrapolate=True)[:, 1],
                               atol=1e-12)


def test_multiplicities_of_short_vectors() -> None:
    d, m = K.multiplicities([])
    assert d.shape == (0,) and m.shape == (0,) and m.dtype.kind == "i"
    d, m = K.multiplicities([0.5])
    assert d.tolist() == [0.5] and m.tolist() == [1]


@given(sst.curves(degree=st.integers(1, 6), rational=st.booleans(), periodic=st.booleans()))
def test_bezier_segments_are_valid_curves(c: BSplineCurve) -> None:
    pieces = c.bezier_segments()
    for piece in pieces:
        back = pickle.loads(pickle.dumps(piece))
        assert back == piece and back.is_clamped and back.degree == c.degree
        assert back.n_control == c.degree + 1
        a, b = back.domain
        u = np.linspace(a, b, 5)
        scale = max(c.size, float(np.abs(c.control_points).max()))
        want = np.where((u == b)[:, None], c.derivatives(u, 0, side="left")[:, 0], c(u))
        np.testing.assert_allclose(back(u), want, rtol=0, atol=1e-9 * scale)
        # a rebuilt copy validates the same data
        BSplineCurve(back.control_points, back.knots, back.degree, weights=back.weights)
    assert pieces[0].domain[0] == c.domain[0] and pieces[-1].domain[1] == c.domain[1]
