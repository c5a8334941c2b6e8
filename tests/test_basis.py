"""splinecad.basis against the seed's recursion and against scipy.interpolate.BSpline.

Oracles: :func:`splinecad.basis.cox_de_boor` (the seed's definition, 0/0 = 0),
a memoized transcription of the same recursion for high degrees (the plain one
is exponential), and scipy's ``BSpline`` / ``BSpline.design_matrix``.
Basis values lie in [0, 1], so tolerances are absolute; derivative tolerances
are relative to the largest derivative of that order on the knot vector.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.interpolate import BSpline

from splinecad import basis, knots
from splinecad import strategies as sst

TOL = 1e-12


def seed_basis_memo(k: np.ndarray, i: int, p: int, t: float, side: str = "right") -> float:
    """The seed's recursion N_{i,p}(t) with memoization (same formula as cox_de_boor)."""
    kk = [float(x) for x in k]

    @cache
    def rec(j: int, q: int) -> float:
        if q == 0:
            if side == "right":
                return 1.0 if kk[j] <= t < kk[j + 1] else 0.0
            return 1.0 if kk[j] < t <= kk[j + 1] else 0.0
        total = 0.0
        if kk[j + q] != kk[j]:
            total += (t - kk[j]) / (kk[j + q] - kk[j]) * rec(j, q - 1)
        if kk[j + q + 1] != kk[j + 1]:
            total += (kk[j + q + 1] - t) / (kk[j + q + 1] - kk[j + 1]) * rec(j + 1, q - 1)
        return total

    return rec(i, p)


def sample_parameters(k: np.ndarray, p: int, extra: int = 7) -> np.ndarray:
    """Random parameters in the domain plus every knot in it (the ends included)."""
    n = k.size - p - 1
    a, b = k[p], k[n]
    rng = np.random.default_rng(abs(hash(k.tobytes())) % 2**32)
    at = np.unique(k[(k >= a) & (k <= b)])
    return np.concatenate([at, rng.uniform(a, b, extra)])


def all_basis(k: np.ndarray, p: int, u: np.ndarray) -> np.ndarray:
    """Dense (len(u), n) values from basis_functions, right limits (left at the end)."""
    n = k.size - p - 1
    span = knots.find_span(k, p, u)
    vals = basis.basis_functions(k, p, span, u)
    out = np.zeros((u.size, n))
    for j in range(u.size):
        out[j, span[j] - p: span[j] + 1] = vals[j]
    return out


def seed_all(k: np.ndarray, p: int, u: np.ndarray, memo: bool = False) -> np.ndarray:
    n = k.size - p - 1
    b = k[n]
    f = seed_basis_memo if memo else basis.cox_de_boor
    out = np.zeros((u.size, n))
    for j, t in enumerate(u):
        side = "left" if t == b else "right"
        for i in range(n):
            out[j, i] = f(k, i, p, float(t), side=side)
    return out


# every knot kind, degrees 1..10
KIND = st.sampled_from(sst.KNOT_KINDS)


@st.composite
def knot_cases(draw, max_degree=10):
    p = draw(st.integers(1, max_degree))
    kind = draw(KIND)
    mult = draw(st.integers(2, p + 1)) if kind == "repeated" else None
    lo = p + 1 + (mult or 0) + (2 if kind == "nearly_coincident" else 0)
    n = draw(st.integers(lo, lo + 4))
    return draw(sst.knot_vectors(n, p, kind, multiplicity=mult)), p


@given(knot_cases(max_degree=7))
def test_basis_functions_match_seed_recursion(case):
    k, p = case
    u = sample_parameters(k, p, extra=4)
    fast = all_basis(k, p, u)
    ref = seed_all(k, p, u)
    assert np.abs(fast - ref).max() <= TOL


@given(knot_cases(max_degree=10))
def test_basis_functions_match_memoized_recursion_and_scipy(case):
    k, p = case
    u = sample_parameters(k, p)
    fast = all_basis(k, p, u)
    ref = seed_all(k, p, u, memo=True)
    assert np.abs(fast - ref).max() <= TOL
    sp = BSpline.design_matrix(u, k, p).toarray()
    assert np.abs(fast - sp).max() <= TOL


def test_memoized_recursion_is_the_seed_recursion():
    k = np.array([0, 0, 0, 0.3, 0.3, 0.5, 0.9, 1, 1, 1.0])
    for t in [0.0, 0.1, 0.3, 0.7, 1.0]:
        side = "left" if t == 1.0 else "right"
        for i in range(k.size - 3):
            assert seed_basis_memo(k, i, 2, t, side) == basis.cox_de_boor(k, i, 2, t, side=side)


@given(knot_cases(max_degree=10))
def test_partition_of_unity_and_non_negativity(case):
    k, p = case
    u = sample_parameters(k, p, extra=20)
    span = knots.find_span(k, p, u)
    vals = basis.basis_functions(k, p, span, u)
    assert (vals >= 0).all()
    assert np.abs(vals.sum(axis=1) - 1).max() <= TOL
    # also on the left side at every interior knot
    span_l = knots.find_span(k, p, u, side="left")
    vals_l = basis.basis_functions(k, p, span_l, u)
    assert (vals_l >= 0).all()
    assert np.abs(vals_l.sum(axis=1) - 1).max() <= TOL


def scipy_basis_derivatives(k: np.ndarray, p: int, u: np.ndarray, nu: int) -> np.ndarray:
    n = k.size - p - 1
    spl = BSpline(k, np.eye(n), p)
    return spl(u, nu=nu)


def derivative_scale(k: np.ndarray, p: int, nu: int) -> float:
    """A bound on |N^(nu)|: p!/(p-nu)! * (2 / shortest span of length > 0)^nu."""
    h = np.diff(k)
    h = h[h > 0].min()
    return float(np.prod(np.arange(p - nu + 1, p + 1)) * (2.0 / h) ** nu)


@given(knot_cases(max_degree=10), st.data())
def test_basis_function_derivatives_match_scipy(case, data):
    k, p = case
    nu_max = data.draw(st.integers(1, p + 1), label="n")
    u = sample_parameters(k, p)
    span = knots.find_span(k, p, u)
    ders = basis.basis_function_derivatives(k, p, span, u, nu_max)
    assert ders.shape == (u.size, nu_max + 1, p + 1)
    n = k.size - p - 1
    cols = span[:, None] - p + np.arange(p + 1)
    for nu in range(nu_max + 1):
        ref = scipy_basis_derivatives(k, p, u, nu) if nu <= p else np.zeros((u.size, n))
        got = np.zeros((u.size, n))
        np.put_along_axis(got, cols, ders[:, nu, :], axis=1)
        # the largest |derivative| of this order anywhere, at least 1
        scale = max(1.0, np.abs(ref).max())
        assert np.abs(got - ref).max() <= TOL * scale, (nu, np.abs(got - ref).max(), scale)
        assert np.abs(ref).max() <= derivative_scale(k, p, nu) * (1 + 1e-9) or nu > p


@given(knot_cases(max_degree=10), st.data())
def test_design_matrix_matches_scipy(case, data):
    k, p = case
    u = sample_parameters(k, p)
    B = basis.design_matrix(k, p, u)
    ref = BSpline.design_matrix(u, k, p)
    assert B.shape == ref.shape
    assert np.abs(B.toarray() - ref.toarray()).max() <= TOL
    nu = data.draw(st.integers(1, p), label="nu")
    Bd = basis.design_matrix(k, p, u, nu=nu).toarray()
    ref_d = scipy_basis_derivatives(k, p, u, nu)
    assert np.abs(Bd - ref_d).max() <= TOL * max(1.0, np.abs(ref_d).max())


def test_design_matrix_left_side_is_the_left_limit():
    k = np.array([0, 0, 0, 1, 1, 1, 2, 3, 3, 3.0])  # C^-1 at 1
    p = 2
    u = np.array([1.0, 2.0, 3.0])
    left = basis.design_matrix(k, p, u, side="left").toarray()
    ref = np.array([[basis.cox_de_boor(k, i, p, t, side="left") for i in range(7)] for t in u])
    assert np.abs(left - ref).max() <= TOL
    right = basis.design_matrix(k, p, u).toarray()
    assert not np.allclose(left[0], right[0])


def test_design_matrix_evaluates_the_curve():
    k = knots.clamped_uniform(7, 3)
    rng = np.random.default_rng(1)
    ctrl = rng.uniform(-10, 10, (7, 2))
    u = np.linspace(0, 1, 33)
    got = basis.design_matrix(k, 3, u) @ ctrl
    assert np.abs(got - BSpline(k, ctrl, 3)(u)).max() <= TOL * 20


@pytest.mark.parametrize("kind", ["clamped_uniform", "clamped", "unclamped", "repeated",
                                  "nearly_coincident", "discontinuous"])
def test_degree_25_basis(kind):
    """Degree 25 (OCCT's maximum), explicit cases: memoized recursion and scipy."""
    p = 25
    rng = np.random.default_rng(25)
    n = p + 6
    if kind == "clamped_uniform":
        k = knots.clamped_uniform(n, p)
    elif kind == "unclamped":
        k = np.cumsum(rng.uniform(1, 4, n + p + 1))
        k /= k[-1]
    elif kind == "discontinuous":  # an interior knot of multiplicity degree + 1
        inner = np.concatenate([[0.3], np.full(p + 1, 0.6), [0.8]])
        k = np.concatenate([np.zeros(p + 1), inner, np.ones(p + 1)])
    else:
        inner = np.sort(rng.uniform(0.05, 0.95, n - p - 1))
        if kind == "repeated":
            inner[1:4] = inner[1]  # multiplicity 3
        elif kind == "nearly_coincident":
            inner[2] = inner[1] + 1e-9
        k = np.concatenate([np.zeros(p + 1), np.sort(inner), np.ones(p + 1)])
    u = sample_parameters(k, p, extra=5)
    fast = all_basis(k, p, u)
    assert np.abs(fast - seed_all(k, p, u, memo=True)).max() <= TOL
    assert np.abs(fast - BSpline.design_matrix(u, k, p).toarray()).max() <= TOL
    span = knots.find_span(k, p, u)
    ders = basis.basis_function_derivatives(k, p, span, u, 3)
    cols = span[:, None] - p + np.arange(p + 1)
    for nu in range(1, 4):
        ref = scipy_basis_derivatives(k, p, u, nu)
        got = np.zeros_like(ref)
        np.put_along_axis(got, cols, ders[:, nu, :], axis=1)
        assert np.abs(got - ref).max() <= TOL * max(1.0, np.abs(ref).max())


def test_cox_de_boor_examples_from_the_seed():
    # uniform quadratic: N_{0,2} on [0, 3] is 1/2 t^2, then ..., symmetric about 1.5
    k = [0, 1, 2, 3]
    assert basis.cox_de_boor(k, 0, 2, 0.5) == pytest.approx(0.125, abs=1e-15)
    assert basis.cox_de_boor(k, 0, 2, 1.5) == pytest.approx(0.75, abs=1e-15)
    assert basis.cox_de_boor(k, 0, 2, 2.5) == pytest.approx(0.125, abs=1e-15)
    # 0/0 = 0: a repeated knot does not produce NaN
    assert basis.cox_de_boor([0, 0, 0, 1], 0, 2, 0.5) == pytest.approx(0.25, abs=1e-15)
