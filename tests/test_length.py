"""Arc length: exact cases, the cusp OCCT misses, scipy quad as referee, properties."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.spatial.transform import Rotation

from splinecad import BSplineCurve, knots
from splinecad import strategies as sst
from splinecad.conics import arc, circle
from splinecad.errors import DomainError, InputTypeError, NonFiniteError, SplineError

CUSP = BSplineCurve([[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 0, 0]], [0] * 4 + [1] * 4, 3)


def quad_length(c: BSplineCurve, t0: float | None = None, t1: float | None = None) -> float:
    """scipy's adaptive quadrature per knot span: the independent referee."""
    a, b = c.domain
    t0 = a if t0 is None else t0
    t1 = b if t1 is None else t1
    k = np.unique(np.concatenate([[t0, t1], c.knots[(c.knots > t0) & (c.knots < t1)]]))
    total = 0.0
    for x, y in zip(k[:-1], k[1:]):
        total += quad(lambda u: float(np.linalg.norm(c.derivatives(u, 1)[1])), x, y,
                      epsabs=0.0, epsrel=1e-13, limit=400)[0]
    return total


def test_cusp_bezier_is_eight_ninths():
    # runs out to x = 4/9 and back: OCCT's default length is 0.884639 (issue 12)
    assert abs(CUSP.length() - 8 / 9) <= 1e-13 * 8 / 9
    assert abs(CUSP.length(0.0, 1 / 3) - 4 / 9) <= 1e-13
    assert abs(CUSP.parameter_at_length(4 / 9) - 1 / 3) <= 1e-13


def test_occt_misses_the_cusp_and_we_do_not():
    pytest.importorskip("OCP")
    from splinecad.occ_ops_geometry import occ_length

    assert abs(occ_length(CUSP) - 0.884638720583927) < 1e-12  # OCCT's default call
    assert abs(occ_length(CUSP, tolerance=1e-10) - 8 / 9) > 1e-11


def test_straight_lines_and_circles_exactly():
    line = BSplineCurve([[0.0, 0.0], [3.0, 4.0]], [0, 0, 1, 1], 1)
    assert line.length() == 5.0
    assert circle([1, 2, 3], 2.5, normal=[1, 1, 0]).length() == pytest.approx(5 * math.pi,
                                                                              rel=1e-14)
    a = arc([0, 0], 3.0, 0.2, 2.7)
    assert a.length() == pytest.approx(3.0 * 2.5, rel=1e-14)
    # a rational quadratic is not parametrized by angle, but at the knots it is exact
    assert a.length(0.2, a.knots[3]) == pytest.approx(3.0 * (a.knots[3] - 0.2), rel=1e-14)


@pytest.mark.parametrize("degree", [1, 2, 3, 5, 8])
@pytest.mark.parametrize("rational", [False, True])
def test_agrees_with_scipy_quad(degree: int, rational: bool):
    rng = np.random.default_rng(degree)
    n = degree + 6
    w = rng.uniform(0.3, 3.0, n) if rational else None
    c = BSplineCurve(rng.uniform(-1, 1, (n, 3)), knots.clamped_uniform(n, degree), degree,
                     weights=w)
    ref = quad_length(c)
    assert abs(c.length() - ref) <= 1e-13 * ref
    t0, t1 = 0.17, 0.71
    assert abs(c.length(t0, t1) - quad_length(c, t0, t1)) <= 1e-13 * ref


def test_vectorized_shapes_and_parameter_inverse():
    rng = np.random.default_rng(3)
    c = BSplineCurve(rng.uniform(-1, 1, (9, 2)), knots.clamped_uniform(9, 3), 3)
    t = np.linspace(0, 1, 12).reshape(3, 4)
    s = c.length(0.0, t)
    assert s.shape == (3, 4)
    back = c.parameter_at_length(s)
    assert back.shape == (3, 4)
    assert np.abs(back - t).max() <= 1e-12
    p = c.equal_length_parameters(7)
    d = np.diff(c.length(0.0, p))
    assert np.abs(d - c.length() / 6).max() <= 1e-13 * c.length()
    assert p[0] == 0.0 and p[-1] == 1.0


def test_coincident_points_and_degenerate_curve():
    # a run of coincident control points: the curve stands still on [0, 0.5]
    c = BSplineCurve([[0, 0], [0, 0], [0, 0], [0, 0], [1, 0]], knots.clamped_uniform(5, 3), 3)
    assert c.length() == pytest.approx(1.0, rel=1e-14)
    point = BSplineCurve([[1.0, 1.0]] * 4, [0] * 4 + [1] * 4, 3)
    assert point.length() == 0.0
    assert point.parameter_at_length(0.0) == 0.0
    assert point.equal_length_parameters(3).tolist() == [0.0, 0.0, 1.0]


def test_bad_input():
    with pytest.raises(DomainError, match="t1 = 2"):
        CUSP.length(0.0, 2.0)
    with pytest.raises(DomainError, match="t0 <= t1"):
        CUSP.length(0.8, 0.2)
    with pytest.raises(NonFiniteError, match="t0"):
        CUSP.length(float("nan"))
    with pytest.raises(DomainError, match="s = 2"):
        CUSP.parameter_at_length(2.0)
    with pytest.raises(SplineError, match="n must be >= 2"):
        CUSP.equal_length_parameters(1)
    with pytest.raises(InputTypeError, match="n must be an integer"):
        CUSP.equal_length_parameters(2.5)  # type: ignore[arg-type]
    with pytest.raises(InputTypeError, match="s"):
        CUSP.parameter_at_length("a")  # type: ignore[arg-type]


def test_inputs_not_modified():
    s = np.array([0.1, 0.2])
    s.flags.writeable = False
    CUSP.parameter_at_length(s)
    assert s.tolist() == [0.1, 0.2]


@given(sst.curves(degree=st.integers(1, 5), dim=3, rational=st.booleans(),
                  periodic=st.booleans()), st.floats(0.05, 0.95))
@settings(deadline=None)
def test_length_is_additive_over_a_split(c: BSplineCurve, frac: float):
    a, b = c.domain
    u = a + frac * (b - a)
    total = c.length()
    tol = 1e-12 * max(total, 1e-300) + 1e-14 * c.size
    assert abs(c.length(a, u) + c.length(u, b) - total) <= tol
    if a < u < b:
        left, right = c.split(u)
        assert abs(left.length() + right.length() - total) <= tol


def test_length_of_a_narrow_rational_span() -> None:
    # a degree-1 rational curve is a polyline whatever its weights: the exact length
    # is the sum of its legs (found by Hypothesis; two spans are 3e-9 wide)
    P = [[4.685122037352663, 3.544187458228221, 3.1213454913117094],
         [-4.494296173532243, -7.2363170843493485, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0],
         [0.0, -9.520766191293179, 0.0], [0.0, 0.0, 0.0]]
    k = [0.32421875, 0.32421875, 0.821843360364819, 0.821843363364819, 1.9292539381970717,
         2.9089397833129054, 2.908939786312905, 2.908939786312905]
    w = [0.368385071263608, 1.4041165957399449, 0.2, 3.544187458228221, 1.1331902576394277,
         1.2397543583933357]
    c = BSplineCurve(P, k, 1, weights=w)
    legs = [mpmath.sqrt(sum((mpmath.mpf(x) - mpmath.mpf(y)) ** 2 for x, y in zip(p, q)))
            for p, q in zip(P[:-1], P[1:])]
    exact = sum(legs)
    # each span integrated in its own parameter: the 3e-9-wide spans lose nothing
    # (in the curve's parameter, rounded to ulp(2.9), the error was 1.9e-8)
    assert abs(c.length() - exact) <= 1e-14 * exact
    # span i is leg i (degree 1), two of them 3e-9 wide; and the parameter at a
    # length inside the narrow span at t = 2.9 gives that length back
    bp = np.unique(k)
    spans = c.length(bp[:-1], bp[1:])
    assert all(abs(x - leg) <= 1e-14 * exact for x, leg in zip(spans, legs))
    s = float(c.length(bp[0], bp[-2]) + legs[-1] / 3)
    t = c.parameter_at_length(s)
    assert bp[-2] < t < bp[-1]
    speed = float(np.linalg.norm(c.derivatives(t, 1)[1]))
    assert abs(c.length(bp[0], t) - s) <= 1e-14 * exact + 4 * np.spacing(t) * speed


@given(sst.curves(degree=st.integers(1, 5), dim=3, rational=st.booleans(),
                  periodic=st.booleans()), st.integers(0, 2**32 - 1))
@settings(deadline=None)
def test_length_is_invariant_under_reversal_and_rigid_motions(c: BSplineCurve, seed: int):
    total = c.length()
    tol = 1e-12 * max(total, 1e-300) + 1e-14 * c.size
    assert abs(c.reversed().length() - total) <= tol
    rot = Rotation.random(random_state=seed).as_matrix()
    shift = np.random.default_rng(seed).uniform(-10, 10, 3)
    moved = c.transformed(np.hstack([rot, shift[:, None]]))
    assert abs(moved.length() - total) <= tol + 1e-14 * float(np.abs(shift).max())


@given(sst.curves(degree=st.integers(1, 4), dim=2, rational=st.booleans()),
       st.lists(st.floats(0, 1), min_size=1, max_size=5))
@settings(deadline=None)
def test_parameter_at_length_inverts_length(c: BSplineCurve, fractions: list[float]):
    total = c.length()
    s = np.array(fractions) * total
    t = c.parameter_at_length(s)
    # a float parameter resolves the length only to |C'| ulp(t) (a span of 1e-9 has a
    # speed of 1e9: found by Hypothesis on a degree-1 curve)
    speed = np.maximum(*(np.hypot.reduce(c.derivatives(t, 1, side=side)[..., 1, :], axis=-1)
                         for side in ("left", "right")))
    tol = 1e-12 * max(total, 1e-300) + 4 * np.spacing(np.abs(t)) * speed
    assert (np.abs(c.length(c.domain[0], t) - s) <= tol).all()


def _mp_speed(c: BSplineCurve, u: mpmath.mpf) -> mpmath.mpf:
    """|C'(u)| of a polynomial curve in mpmath (de Boor on the derivative's control points)."""
    p = c.degree
    T = [mpmath.mpf(float(x)) for x in c.knots]
    P = [[mpmath.mpf(float(x)) for x in row] for row in c.control_points]
    Q = [[p * (P[i + 1][j] - P[i][j]) / (T[i + p + 1] - T[i + 1]) for j in range(c.dim)]
         for i in range(len(P) - 1)]
    U = T[1:-1]
    q = p - 1
    s = max(i for i in range(q, len(U) - q - 1) if U[i] <= u)
    d = [list(Q[s - q + r]) for r in range(q + 1)]
    for lev in range(1, q + 1):
        for r in range(q, lev - 1, -1):
            lo, hi = U[s - q + r], U[s + r + 1 - lev]
            a = (u - lo) / (hi - lo)
            d[r] = [(1 - a) * x + a * y for x, y in zip(d[r - 1], d[r])]
    return mpmath.sqrt(sum(x * x for x in d[q]))


def test_narrow_span_of_a_smooth_cubic_against_exact_arithmetic() -> None:
    # a span 1e-9 wide at t = 2.9 inside a cubic: its own length and the whole, each to
    # 1e-13 of itself, against mpmath quadrature of the exact speed (40 digits)
    rng = np.random.default_rng(7)
    k = [0.0] * 4 + [1.3, 2.9, 2.9 + 1e-9, 3.7] + [5.0] * 4
    c = BSplineCurve(rng.uniform(-3, 3, (8, 3)), k, 3)
    bp = np.unique(k)
    with mpmath.workdps(40):
        ends = [mpmath.mpf(float(x)) for x in bp]
        parts = [mpmath.quad(lambda u: _mp_speed(c, u), [x, y])
                 for x, y in zip(ends[:-1], ends[1:])]
        exact = [float(v) for v in parts]
        total = float(sum(parts))
    got = c.length(bp[:-1], bp[1:])
    assert np.all(np.abs(got - exact) <= 1e-13 * np.array(exact))
    assert abs(c.length() - total) <= 1e-13 * total
