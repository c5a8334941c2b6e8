"""Regressions from the held-out fuzz run of issue 10 (seed 4471 on main at 9395c26).

Each test is one defect kind the run found (library or referee), reduced to
its reproducer; the fuzz index is named so the input can be regenerated with
``python -m splinecad.validation.fuzz --seed 4471 --start INDEX --inputs 1``.
"""

from __future__ import annotations

import numpy as np
import pytest

from splinecad import BSplineCurve, basis, knots
from splinecad.cardinal import cardinal_spline
from splinecad.errors import DegreeError, KnotVectorError, TensionError
from splinecad.validation.fuzz.exact import MPF, compare, reference

PTS = [[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]]


# -- bad input accepted ---------------------------------------------------------------
def test_cardinal_tension_given_as_a_string_is_refused() -> None:
    # index 240: float('0.5') accepted the string
    with pytest.raises(TensionError, match="tension must be a number, got '0.5'"):
        cardinal_spline(PTS, "0.5")  # type: ignore[arg-type]
    with pytest.raises(TensionError, match="number"):
        cardinal_spline(PTS, True)  # type: ignore[arg-type]
    assert cardinal_spline(PTS, np.float64(0.5)) == cardinal_spline(PTS, 0.5)


def test_cox_de_boor_degree_zero_is_refused_like_every_degree() -> None:
    # index 484: degree 0 passed as_count although every other basis helper refuses it
    with pytest.raises(DegreeError, match="degree must be >= 1, got 0"):
        basis.cox_de_boor([0, 0, 0, 1, 2, 2, 2], 1, 0, 0.5)


def test_greville_of_decreasing_knots_is_refused() -> None:
    # index 7743: returned [2, 1, 0, 0]
    with pytest.raises(KnotVectorError, match="knots"):
        knots.greville([2, 2, 2, 1, 0, 0, 0], 2)
    assert knots.greville([0, 0, 0, 1, 2, 2, 2], 2).tolist() == [0.0, 0.5, 1.5, 2.0]


# -- the referee ------------------------------------------------------------------------
def test_reference_keeps_a_tiny_weight_next_to_a_huge_one() -> None:
    # index 6756: x + a (y - x) in 256 bits lost y = 1.9e-156 next to x = 2.2e129 at the
    # end knot (a = 1): the exact weight there came out 0 and the reference NaN
    P = np.array([[1.0, 0.0], [2.0, 3.0], [-3.0, -3.0]])
    W = np.array([0.89, 2.2385668057275808e129, 1.8923215444688106e-156])
    c = BSplineCurve(P, [0.0, 0.0, 0.0012677345020443832, 1.0, 1.0], 1, weights=W)
    ref = reference(c, 1.0, 1, "left")
    assert [float(v) for v in ref.value[0]] == [-3.0, -3.0]
    assert all(np.isfinite(float(v)) for v in ref.value[1])
    assert compare(c.derivatives(1.0, 1, side="left"), ref)[0] is None


def test_compare_judges_an_overflowing_exact_value_by_its_bound() -> None:
    # index 1980: the exact D2 is beyond the float range but so is the conditioning
    # bound (weights 1e-132..4e16 on a span of 1.5e-307): any float is within it
    big = MPF(10) ** 600
    from splinecad.validation.fuzz.exact import Reference

    loose = Reference([[-big]], [[big * 10]])
    assert compare(np.array([[0.0]]), loose)[0] is None
    assert compare(np.array([[np.inf]]), loose)[0] is None  # the sign is not decided
    tight = Reference([[-big]], [[big * 1e-10]])
    assert compare(np.array([[0.0]]), tight)[0] == "wrong"
    assert compare(np.array([[np.inf]]), tight)[0] == "wrong"
    assert compare(np.array([[-np.inf]]), tight)[0] is None
    assert compare(np.array([[np.nan]]), tight)[0] == "nan-overflow"


# -- scales: the validation checks and the toolkit far from 1 ---------------------------
def _scaled(curve: BSplineCurve, f: float) -> BSplineCurve:
    if curve.is_periodic:
        return BSplineCurve.closed(curve.periodic_control_points * f, curve.degree,
                                   knots=curve.periodic_knots, weights=curve.periodic_weights)
    return BSplineCurve(curve.control_points * f, curve.knots, curve.degree,
                        weights=curve.weights)


@pytest.mark.parametrize(("name", "f"), [("non-uniform/3", 2.0 ** 664),
                                         ("rational/1", 2.0 ** -664), ("periodic/2", 2.0 ** 900)])
def test_validation_checks_hold_far_from_unit_scale(name: str, f: float) -> None:
    # np.linalg.norm squared coordinates in every check: at 1e200 the battery failed
    # a good curve in 20 checks (inf/NaN measures), length/closest_point/curvature gave
    # NaN; the checks now use overflow-free norms and the toolkit an exact rescaling
    import warnings

    from splinecad.validation import cases
    from splinecad.validation.checks import CHECKS, run_checks

    base = cases.make_case(name, 0)
    case = cases.Case(base.category, base.index, 0, _scaled(base.curve, f), "scaled")
    # every check of the battery (the editing and fitting ones overflowed in np.linalg.norm)
    names = list(CHECKS)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        results = run_checks(case, names)
    bad = [(r.check, r.status, r.detail) for r in results
           if r.status not in ("pass", "n/a", "skip")]
    assert not bad


@pytest.mark.parametrize("e", [-700, -300, 300, 700])
def test_toolkit_is_exact_under_power_of_two_scaling(e: int) -> None:
    P = np.array([[0, 0, 0], [1, 2, 1], [3, 2, -1], [4, 0, 2.0]])
    c = BSplineCurve(P, knots.clamped_uniform(4, 3), 3, weights=[1, 2, 0.5, 1])
    s = BSplineCurve(np.ldexp(P, e), c.knots, 3, weights=c.weights)
    t = np.array([0.0, 0.3, 0.7, 1.0])
    q = np.array([[2.0, 1.0, 0.5], [5.0, -1.0, 0.0]])
    assert s.length() == np.ldexp(c.length(), e)
    assert s.length(0.2, [0.5, 0.9]).tolist() == np.ldexp(c.length(0.2, [0.5, 0.9]), e).tolist()
    assert s.parameter_at_length(np.ldexp(1.5, e)) == c.parameter_at_length(1.5)
    with pytest.raises(Exception, match=r"lies outside \[0, "):
        s.parameter_at_length(np.ldexp(100.0, e))
    u1, p1, d1 = s.closest_point(np.ldexp(q, e))
    u0, p0, d0 = c.closest_point(q)
    assert u1.tolist() == u0.tolist()
    assert np.array_equal(p1, np.ldexp(p0, e)) and np.array_equal(d1, np.ldexp(d0, e))
    assert np.array_equal(s.tangent(t), c.tangent(t))
    assert np.array_equal(s.curvature(t), np.ldexp(c.curvature(t), -e))
    assert np.array_equal(s.torsion(t), np.ldexp(c.torsion(t), -e))
    for a, b in zip(s.frame(t), c.frame(t)):
        assert np.array_equal(a, b)
    assert s.curvature(0.3).shape == () and s.closest_point(np.ldexp(q[0], e))[2].shape == ()


# -- periodic fits far from unit scale --------------------------------------------------
SQUARE = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])


@pytest.mark.parametrize("f", [2.0 ** -1070, 2.0 ** -1000, 1e-300, 1e300, 1e308])
def test_periodic_fits_through_extreme_points(f: float) -> None:
    # chords of points near 1e308 overflowed (NaN knots, a NonFiniteError about knots);
    # subnormal points lost bits in interpolate_curve's solve; both are computed now
    from splinecad import interpolate_cubic, interpolate_curve

    pts = SQUARE * f
    for c in (interpolate_cubic(pts, end="periodic"), interpolate_curve(pts, closed=True),
              interpolate_curve(pts, closed=True, degree=2)):
        assert c.is_periodic and np.isfinite(c.periodic_knots).all()
        u = c.periodic_knots[:-1] if c.degree % 2 else None
        if u is not None:
            err = np.abs(c(u) - pts).max()
            # subnormal data: the control points can only be as fine as the smallest float
            assert err <= 1e-14 * f + 8 * 2.0 ** -1074, (f, c.degree, err)


def test_periodic_fits_refuse_only_what_floats_cannot_hold() -> None:
    from splinecad import interpolate_cubic, interpolate_curve
    from splinecad.errors import ParameterError, SplineError

    # control points beyond the float range: the curve does not exist in floats
    for fit in (lambda p: interpolate_cubic(p, end="periodic"),
                lambda p: interpolate_curve(p, closed=True)):
        with pytest.raises(SplineError, match="float range"):
            fit(SQUARE * 1.7e308)
    # knots a period beyond the seam overflow: the message says so
    par = [0.0, 0.5e308, 1e308, 1.5e308, 1.7e308]
    for fit in (lambda: interpolate_cubic(SQUARE, parameters=par, end="periodic"),
                lambda: interpolate_curve(SQUARE, parameters=par, closed=True),
                lambda: interpolate_curve(SQUARE, parameters=par, closed=True, degree=2)):
        with pytest.raises(ParameterError, match="exceeds the largest float.*cannot be"
                                                 " represented"):
            fit()
    # a period too long for the spacing at the seam: interpolate_curve returned a curve
    # 131071 off its data (size 2); now refused as the cubic is
    par = [0.0, 1.0, 2.0, 3.0, 1e20]
    for degree in (2, 3):
        with pytest.raises(ParameterError, match="too long for the knot spacing"):
            interpolate_curve(SQUARE, parameters=par, closed=True, degree=degree)
    # chord parameters close to the float range are scaled so the closed curve exists
    c = interpolate_curve(SQUARE * 1e308, closed=True)
    assert np.isfinite(c.knots).all()


# -- later kinds of the same run ----------------------------------------------------------
def test_join_refuses_a_leg_that_rounds_away() -> None:
    # index 9081 (and 8773 for C1): second's leg of 1.36 next to a join point at 1.8e121
    # rounded onto the join point: the "G1" result had a zero first leg (cos = NaN)
    from splinecad import bezier
    from splinecad.bezier import BezierCurve
    from splinecad.errors import TangentError

    first = BezierCurve([[-3.2e120], [-1.7e121], [8.6e120], [-1.9e121], [-1.8e121]],
                        weights=[4.0, 4.9, 2.1, 2.6, 2.4])
    second = BezierCurve([[-643.53], [-642.17], [-642.40], [-643.29], [-643.49]])
    with pytest.raises(TangentError, match="G1 join needs .* vanishes next to the join point"):
        bezier.join(first, second, "G1")
    big = bezier.join(first, second, "G1", ratio=1.0)  # a leg as long as first's: fine
    assert big.control_points[1, 0] != big.control_points[0, 0]


def test_hermite_h01_is_accurate_near_the_start() -> None:
    # index 1457: h01 = 1 - h00 cancelled near tau = 0 (relative error 5e-14)
    from fractions import Fraction

    from splinecad import hermite

    t = np.array([2.1555251902236043, 2.129083790454281 + 1e-9])
    got = hermite.blending_functions(t, 2.129083790454281, 3.129083790454281, n=0)
    for x, row in zip(t, got):
        s = (Fraction(float(x)) - Fraction(2.129083790454281)) / (
            Fraction(3.129083790454281) - Fraction(2.129083790454281))
        exact = float(3 * s ** 2 - 2 * s ** 3)
        assert abs(row[1] - exact) <= 8 * np.finfo(float).eps * exact


def test_basis_derivatives_on_tiny_spans_overflow_to_signed_inf_not_nan() -> None:
    # index 7167 / 8226: spans of 1.6e-307 and 5e-251: D^2 and D^5 (~ width^-k) overflowed
    # on the way and came out NaN (and inf where the exact value is 0)
    K = [0.0] * 4 + [1.557551700955041e-307] * 4
    u = np.array([1.557551700955041e-307, 9.777000223704295e-308])
    d = basis.design_matrix(K, 3, u, nu=2).toarray()
    assert not np.isnan(d).any()
    # at s = 1: N0'' = 6 (1 - s) / h^2 = 0, N1'' = (18 s - 12) / h^2 > 0, N2'' < 0, N3'' > 0
    assert d[0].tolist() == [0.0, np.inf, -np.inf, np.inf]
    K2 = [-1.8459661431705566e-243] * 8 + [-1.845966092943353e-243] * 8
    u2 = np.array([-1.845966092943353e-243, -1.8459661431705563e-243])
    out = basis.basis_function_derivatives(K2, 7, knots.find_span(K2, 7, u2), u2, 5)
    assert not np.isnan(out).any()
    # same values as on the knots scaled to unit span, times width^-k (exact powers of 2)
    e = 830
    ref = basis.basis_function_derivatives(np.ldexp(K2, e), 7, knots.find_span(K2, 7, u2),
                                           np.ldexp(u2, e), 5)
    with np.errstate(over="ignore"):
        for k in range(6):
            assert np.array_equal(out[:, k], np.ldexp(ref[:, k], e * k))


def test_operations_keep_tiny_homogeneous_points() -> None:
    # index 222 / 9032: coordinates 1e-130 with weights 1e-230: P w underflowed and refine
    # / split moved the curve by 0.2% of its size
    rng = np.random.default_rng(5)
    P = rng.uniform(-1, 1, (8, 1)) * 1e-130
    W = 10.0 ** rng.uniform(-232, -227, 8)
    K = np.sort(rng.uniform(-7, -6.6, 11))
    c = BSplineCurve(P, K, 2, weights=W)
    a, b = c.domain
    u = np.linspace(a, b, 33)
    for new in (c.refine([a + 0.3 * (b - a), a + 0.6 * (b - a)]),
                c.insert_knot(a + 0.5 * (b - a), 2), c.elevate_degree()):
        assert np.abs(new(u) - c(u)).max() <= 1e-13 * np.abs(P).max()
    left, right = c.split(a + 0.4 * (b - a))
    for piece in (left, right):
        x = np.linspace(*piece.domain, 9)
        assert np.abs(piece(x) - c(x)).max() <= 1e-13 * np.abs(P).max()


def test_messages_name_the_argument() -> None:
    from splinecad.bezier import BezierCurve
    from splinecad.errors import SplineError

    with pytest.raises(SplineError, match="^curve: "):
        BezierCurve.from_bspline(3)  # type: ignore[arg-type]
    with pytest.raises(SplineError, match="knots"):
        basis.design_matrix([2, 2, 2, 1, 0, 0, 0], 2, [0.5])
    with pytest.raises(SplineError, match="^control_points: "):
        BSplineCurve([[0.0, 0.0]], [0, 0, 0, 0, 1, 1, 1, 1], 3)


def test_referee_compares_pieces_from_their_own_side_of_a_jump() -> None:
    # index 6816: a degree-1 curve with double knots (jumps); bezier_segments' piece ends
    # (left limits) were compared with the curve's right value after the jump
    from splinecad.validation.fuzz.oracles import _same_geometry

    c = BSplineCurve([[0.0], [1.0], [5.0], [6.0]], [0, 0, 1, 1, 2, 2], 1)
    first = c.bezier_segments()[0]
    assert _same_geometry(first, c, [0.0, 0.5, 1.0], [MPF(0)], "bezier_segments") == []
    wrong = BSplineCurve([[0.0], [1.5]], [0, 0, 1, 1], 1)
    assert _same_geometry(wrong, c, [0.0, 0.5, 1.0], [MPF(0)], "bezier_segments")
