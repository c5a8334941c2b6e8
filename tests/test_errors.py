"""Every kind of bad input raises its own SplineError subclass, naming the argument and numbers.

Kinds (issue 2): NaN or inf anywhere (control points, knots, weights,
parameters); decreasing knots; a knot count that does not match n and the
degree; degree < 1 or not an integer; fewer than degree + 1 control points; a
multiplicity above degree + 1; an empty domain; weights <= 0 or of the wrong
count; non-numeric or ragged arrays; parameters outside the domain (unless
``extrapolate=True``); inserting a knot beyond the allowed multiplicity.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from splinecad import BezierCurve, BSplineCurve, basis, continuity_at, hermite, knots
from splinecad import strategies as sst
from splinecad.errors import (
    DegreeError,
    DimensionError,
    DomainError,
    InputTypeError,
    KnotVectorError,
    NonFiniteError,
    RationalError,
    SplineError,
    WeightsError,
)

P4 = [[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]]
K4 = [0, 0, 0, 0, 1, 1, 1, 1]  # cubic, clamped
CUBIC = BSplineCurve(P4, K4, 3)


def raises(exc: type[Exception], *fragments: str):
    """pytest.raises with every fragment (literal text) in the message."""
    pattern = "".join(f"(?=.*{re.escape(f)})" for f in fragments)
    return pytest.raises(exc, match=re.compile(pattern, re.S))


def test_the_hierarchy_is_value_error():
    for exc in (DegreeError, DimensionError, DomainError, InputTypeError, KnotVectorError,
                NonFiniteError, RationalError, WeightsError):
        assert issubclass(exc, SplineError) and issubclass(exc, ValueError)
    assert issubclass(InputTypeError, TypeError)


# -- NaN and infinity ------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_control_points_knots_weights(bad):
    p = np.array(P4)
    p[2, 1] = bad
    with raises(NonFiniteError, "control_points", "[2, 1]"):
        BSplineCurve(p, K4, 3)
    k = np.array(K4, dtype=float)
    k[5] = bad
    with raises(NonFiniteError, "knots", "[5]"):
        BSplineCurve(P4, k, 3)
    w = np.ones(4)
    w[3] = bad
    with raises(NonFiniteError, "weights", "[3]"):
        BSplineCurve(P4, K4, 3, weights=w)
    with raises(NonFiniteError, "control_points"):
        BSplineCurve.closed(p, 2)
    with raises(NonFiniteError, "knots"):
        BSplineCurve.closed(P4, 2, knots=[0, 1, bad, 3, 4])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_parameters(bad):
    with raises(NonFiniteError, "t", "[1]"):
        CUBIC([0.5, bad])
    with raises(NonFiniteError, "t"):
        CUBIC.derivatives(np.array([[0.1, 0.2], [bad, 0.3]]), 2)
    with raises(NonFiniteError, "t"):
        CUBIC(bad, extrapolate=True)
    closed = BSplineCurve.closed(P4, 2)
    with raises(NonFiniteError, "t"):
        closed([bad])
    with raises(NonFiniteError, "u"):
        CUBIC.insert_knot(bad)
    with raises(NonFiniteError, "u"):
        CUBIC.split(bad)
    with raises(NonFiniteError, "new_knots"):
        CUBIC.refine([0.5, bad])
    with raises(NonFiniteError, "matrix"):
        CUBIC.transformed([[1, 0], [0, bad]])


@given(st.integers(1, 5).flatmap(lambda p: st.tuples(
    st.just(p), sst.control_points(st.integers(p + 1, p + 5), st.integers(1, 3)))),
    st.data(), st.sampled_from([np.nan, np.inf, -np.inf]),
    st.sampled_from(["control_points", "knots", "weights"]))
def test_non_finite_anywhere_is_reported_with_its_index(case, data, bad, where):
    p, ctrl = case
    n = ctrl.shape[0]
    k = data.draw(sst.knot_vectors(n, p, "any"), label="knots")
    w = np.ones(n)
    arrays = {"control_points": ctrl, "knots": k, "weights": w}
    target = arrays[where]
    index = data.draw(st.tuples(*[st.integers(0, s - 1) for s in target.shape]), label="index")
    target[index] = bad
    before = {name: a.copy() for name, a in arrays.items()}
    with raises(NonFiniteError, where, "[" + ", ".join(map(str, index)) + "]"):
        BSplineCurve(ctrl, k, p, weights=w)
    for name, a in arrays.items():  # the inputs are left as they were
        np.testing.assert_array_equal(a, before[name])


# -- knots -----------------------------------------------------------------------------------
def test_decreasing_knots():
    with raises(KnotVectorError, "non-decreasing", "knots[4] = 0.5", "knots[3] = 1"):
        BSplineCurve(P4, [0, 0, 0, 1, 0.5, 1, 1, 1], 3)
    with raises(KnotVectorError, "non-decreasing"):
        BSplineCurve.closed(P4, 2, knots=[0, 2, 1, 3, 4])


def test_knot_count_must_match_n_and_degree():
    with raises(KnotVectorError, "4 + 3 + 1 = 8", "got 7"):
        BSplineCurve(P4, [0, 0, 0, 0, 1, 1, 1], 3)
    with raises(KnotVectorError, "4 + 2 + 1 = 7", "got 8"):
        BSplineCurve(P4, K4, 2)
    with raises(KnotVectorError, "n + m = 5", "got 6"):
        BSplineCurve.closed(P4, 2, knots=[0, 1, 2, 3, 4, 5])
    with raises(KnotVectorError, "flat", "(2, 4)"):
        BSplineCurve(P4, np.reshape(K4, (2, 4)), 3)


def test_multiplicity_above_degree_plus_one():
    with raises(KnotVectorError, "knot 0.5", "multiplicity 4", "degree + 1 = 3"):
        BSplineCurve(np.zeros((7, 2)), [0, 0, 0, 0.5, 0.5, 0.5, 0.5, 1, 1, 1], 2)
    with raises(KnotVectorError, "knot 0", "multiplicity 4", "degree + 1 = 3"):
        BSplineCurve(np.zeros((5, 1)), [0, 0, 0, 0, 0.5, 1, 1, 1], 2)
    # closed curves: at most degree, seam multiplicities equal at both ends
    with raises(KnotVectorError, "multiplicity 3", "degree = 2"):
        BSplineCurve.closed(np.zeros((6, 2)), 2, knots=[0, 1, 1, 1, 2, 3, 4])
    with raises(KnotVectorError, "same multiplicity", "2", "1"):
        BSplineCurve.closed(np.zeros((4, 2)), 2, knots=[0, 0, 1, 2, 3])


def test_empty_domain():
    with raises(DomainError, "empty domain", "knots[1] = 1", "knots[2] = 1"):
        BSplineCurve([[0.0], [1.0]], [0, 1, 1, 2], 1)
    with raises(DomainError, "empty domain", "knots[2] = 0.5", "knots[4] = 0.5"):
        BSplineCurve(np.zeros((4, 1)), [0, 0, 0.5, 0.5, 0.5, 1, 1], 2)
    with raises(DomainError, "empty"):
        BSplineCurve.closed(P4, 2, knots=[1, 1, 1, 1, 1])
    with raises(DomainError, "start < end", "(1, 1)"):
        knots.clamped_uniform(4, 2, (1, 1))


# -- degree and counts -----------------------------------------------------------------------
@pytest.mark.parametrize("degree", [0, -1, -3])
def test_degree_below_one(degree):
    with raises(DegreeError, "degree", ">= 1", str(degree)):
        BSplineCurve(P4, K4, degree)
    with raises(DegreeError, "degree"):
        BSplineCurve.closed(P4, degree)


@pytest.mark.parametrize("degree", [2.5, "3", True, None, 3 + 0j, [3]])
def test_degree_not_an_integer(degree):
    with raises(DegreeError, "degree", "integer"):
        BSplineCurve(P4, K4, degree)


def test_integral_float_and_numpy_degrees_are_accepted():
    assert BSplineCurve(P4, K4, 3.0).degree == 3
    assert BSplineCurve(P4, K4, np.int64(3)).degree == 3


def test_fewer_than_degree_plus_one_control_points():
    with raises(DimensionError, "degree + 1 = 4", "got 3"):
        BSplineCurve(P4[:3], [0, 0, 0, 0, 1, 1, 1], 3)
    with raises(DimensionError, "degree + 1 = 5", "got 4"):
        BSplineCurve.closed(P4, 4)
    with raises(DimensionError, "n_control", "degree + 1 = 4", "2"):
        knots.clamped_uniform(2, 3)


def test_control_point_shapes():
    with raises(DimensionError, "control_points", "(n, dim)", "(4,)"):
        BSplineCurve([0.0, 1.0, 2.0, 3.0], K4, 3)
    with raises(DimensionError, "control_points", "dim >= 1", "(4, 0)"):
        BSplineCurve(np.zeros((4, 0)), K4, 3)
    with raises(DimensionError, "control_points"):
        BSplineCurve(np.zeros((4, 2, 1)), K4, 3)


# -- weights ---------------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [0.0, -1.0, -1e-300])
def test_weights_must_be_positive(bad):
    w = [1.0, 1.0, bad, 1.0]
    with raises(WeightsError, "positive", "weights[2]"):
        BSplineCurve(P4, K4, 3, weights=w)
    with raises(WeightsError, "positive", "weights[2]"):
        BSplineCurve.closed(P4, 2, weights=w)


def test_weights_count():
    with raises(WeightsError, "weights", "(4,)", "(3,)"):
        BSplineCurve(P4, K4, 3, weights=[1, 1, 1])
    with raises(WeightsError, "weights", "(4,)", "(4, 1)"):
        BSplineCurve(P4, K4, 3, weights=np.ones((4, 1)))


# -- types -----------------------------------------------------------------------------------
@pytest.mark.parametrize("bad", ["abc", [["a", "b"]] * 4, [[0, 0], [1, 2], [3], [4, 0]],
                                 [[0, 0], [1, 2], [3, None], [4, 0]],
                                 np.array([[1 + 1j, 0]] * 4), [{"x": 1}] * 4])
def test_non_numeric_or_ragged_control_points(bad):
    with raises(InputTypeError, "control_points"):
        BSplineCurve(bad, K4, 3)


@pytest.mark.parametrize("bad", ["0 0 0 0 1 1 1 1", [0, 0, 0, 0, 1, 1, [1], 1],
                                 [0, 0, 0, 0, 1, 1, 1, "1"]])
def test_non_numeric_or_ragged_knots(bad):
    with raises(InputTypeError, "knots"):
        BSplineCurve(P4, bad, 3)


def test_non_numeric_weights_and_parameters():
    with raises(InputTypeError, "weights"):
        BSplineCurve(P4, K4, 3, weights=["a", "b", "c", "d"])
    with raises(InputTypeError, "t"):
        CUBIC("0.5")
    with raises(InputTypeError, "t"):
        CUBIC([0.1, [0.2, 0.3]])
    with raises(InputTypeError, "t", "complex"):
        CUBIC(0.5 + 0j)
    with raises(InputTypeError, "n"):
        CUBIC.derivatives(0.5, 1.5)
    with raises(SplineError, "n", ">= 0", "-1"):
        CUBIC.derivatives(0.5, -1)
    with raises(SplineError, "side", "'middle'"):
        CUBIC.derivatives(0.5, 1, side="middle")
    with raises(SplineError, "times"):
        CUBIC.insert_knot(0.5, -1)
    with raises(SplineError, "u", "number"):
        CUBIC.insert_knot("half")


# -- parameters outside the domain -----------------------------------------------------------
@given(sst.curves(degree=st.integers(1, 4)), st.floats(1e-9, 1e3), st.booleans())
def test_outside_the_domain_raises_unless_extrapolating(curve, offset, below):
    a, b = curve.domain
    t = a - offset * (b - a) if below else b + offset * (b - a)
    assert t < a or t > b
    with raises(DomainError, "outside the domain", "extrapolate=True"):
        curve([a, t])
    with raises(DomainError, "outside the domain"):
        curve.derivatives(t, 1)
    with raises(DomainError, "outside the domain"):
        curve.derivatives(t, 1, side="left")
    assert curve(t, extrapolate=True).shape == (curve.dim,)
    assert curve.derivatives([t], 2, extrapolate=True).shape == (1, 3, curve.dim)


def test_domain_error_message_gives_the_numbers():
    with raises(DomainError, "t = 1.5", "[0, 1]"):
        CUBIC(1.5)
    with raises(DomainError, "t = -0.25", "[0, 1]"):
        CUBIC([0.5, -0.25])
    with raises(DomainError, "u = 2", "[0, 1]"):
        CUBIC.insert_knot(2.0)
    with raises(DomainError, "a < u < b", "u = 1"):
        CUBIC.split(1.0)
    with raises(DomainError, "u = 0", "[0, 1]"):
        CUBIC.split(0.0)


def test_closed_curves_wrap_instead_of_raising():
    closed = BSplineCurve.closed(P4, 2)
    assert closed(-7.5).shape == (2,) and closed(13.0).shape == (2,)


# -- operations ------------------------------------------------------------------------------
def test_insert_knot_beyond_the_allowed_multiplicity():
    c = BSplineCurve(np.zeros((5, 2)), [0, 0, 0, 0.5, 0.5, 1, 1, 1], 2)
    c.insert_knot(0.5)  # multiplicity 3 = degree + 1 is allowed
    with raises(KnotVectorError, "u = 0.5", "2 time(s)", "multiplicity 4", "degree + 1 = 3"):
        c.insert_knot(0.5, 2)
    with raises(KnotVectorError, "multiplicity 4"):
        c.refine([0.5, 0.5])
    with raises(KnotVectorError, "u = 0", "multiplicity 4"):
        c.insert_knot(0.0)
    closed = BSplineCurve.closed(np.eye(5, 2), 2)
    with raises(KnotVectorError, "multiplicity 3", "degree = 2"):
        closed.insert_knot(1.0, 2)
    with raises(KnotVectorError, "multiplicity 3", "degree = 2"):
        closed.insert_knot(0.0, 2)


def test_operation_specific_errors():
    rational = BSplineCurve(P4, K4, 3, weights=[1, 2, 2, 1])
    with raises(RationalError, "non-rational"):
        rational.derivative_curve()
    line = BSplineCurve(P4, [0, 0, 1, 2, 3, 3], 1)
    with raises(DegreeError, "degree 0"):
        line.derivative_curve()
    with raises(DimensionError, "matrix", "(2, 2)", "(3, 3)", "(1, 1)"):
        CUBIC.transformed(np.eye(1))
    with raises(DimensionError, "last row"):
        CUBIC.transformed([[1, 0, 0], [0, 1, 0], [1, 0, 1]])
    with raises(SplineError, "times"):
        CUBIC.elevate_degree(-1)


def test_failed_calls_leave_inputs_untouched():
    p = np.array(P4)
    k = np.array([0, 0, 0, 1, 0.5, 1, 1, 1.0])
    p.flags.writeable = False
    saved = p.copy(), k.copy()
    with pytest.raises(KnotVectorError):
        BSplineCurve(p, k, 3)
    assert np.array_equal(p, saved[0]) and np.array_equal(k, saved[1])
    t = np.array([0.2, 3.0])
    with pytest.raises(DomainError):
        CUBIC(t)
    assert np.array_equal(t, [0.2, 3.0])


# -- escaped exceptions and accepted bad input found by fuzzing (issue 10) ------------------
K7 = [0, 0, 0, 1, 2, 2, 2]


@pytest.mark.parametrize("call, exc, fragment", [
    (lambda: knots.uniform(None, 3), InputTypeError, "n_control must be an integer, got None"),
    (lambda: knots.uniform(float("nan"), 3), InputTypeError, "n_control"),
    (lambda: knots.clamped_uniform(float("inf"), 3), InputTypeError, "n_control"),
    (lambda: knots.uniform(5, 2, (0, 1, 2)), DomainError, "(start, end) pair"),
    (lambda: knots.uniform(5, 2, None), InputTypeError, "domain"),
    (lambda: knots.find_span(K7, 2, "abc"), InputTypeError, "u must be numeric"),
    (lambda: knots.find_span(K7, 2, [0.5], side="LEFT"), SplineError, "'LEFT'"),
    (lambda: knots.find_span(K7, 2, [float("nan")]), NonFiniteError, "u[0] = nan"),
    (lambda: knots.find_span(K7[::-1], 2, [0.5]), KnotVectorError, "non-decreasing"),
    (lambda: knots.from_multiplicities([0, 1], [2.5, 2]), KnotVectorError, "mults[0] = 2.5"),
    (lambda: knots.from_multiplicities([1, 0], [2, 2]), KnotVectorError, "distinct[1] = 0"),
    (lambda: knots.from_multiplicities([0, 1], ["a", "b"]), InputTypeError, "mults"),
    (lambda: basis.basis_functions(K7, 2, [-1], [0.5]), DomainError, "span[0] = -1"),
    (lambda: basis.basis_functions(K7, 2, [9], [0.5]), DomainError, "span[0] = 9"),
    (lambda: basis.basis_functions(K7, 2, [2.5], [0.5]), InputTypeError, "span"),
    (lambda: basis.basis_functions([0, 0, 0, 1, 1, 1, 2, 2, 2], 2, [3], [0.5]), DomainError,
     "empty span"),
    (lambda: basis.cox_de_boor(K7, 0, 2, float("nan")), NonFiniteError, "t must be finite"),
    (lambda: basis.cox_de_boor(K7, 0, 2, "0.5"), InputTypeError, "t must be a real number"),
    (lambda: basis.cox_de_boor(K7, 0, -1, 0.5), SplineError, "degree must be >= 1, got -1"),
    (lambda: basis.cox_de_boor(K7, 0, 2.7, 0.5), DegreeError, "degree"),
    (lambda: basis.design_matrix(K7, 2, [0.5], side="LEFT"), SplineError, "'LEFT'"),
    (lambda: CUBIC.split(None), InputTypeError, "u must be a real number, got None"),
    (lambda: CUBIC.split(0.5 + 0j), InputTypeError, "u must be a real number"),
    (lambda: CUBIC.split(np.array([0.2, 0.4])), InputTypeError, "shape (2,)"),
    (lambda: CUBIC.split("0.5"), InputTypeError, "u must be a real number, got '0.5'"),
    (lambda: CUBIC.insert_knot("0.5"), InputTypeError, "u must be a real number, got '0.5'"),
    (lambda: CUBIC.refine([0.5, 5.0]), DomainError, "new_knots[1] = 5 lies outside"),
    (lambda: continuity_at(CUBIC, None), InputTypeError, "u must be a real number"),
    (lambda: continuity_at(CUBIC, "0.5"), InputTypeError, "u must be a real number"),
    (lambda: continuity_at(CUBIC, 0.5, tol="x"), InputTypeError, "tol must be a real number"),
    (lambda: BezierCurve.from_bspline("x"), InputTypeError, "needs a BSplineCurve, got str"),
    (lambda: BezierCurve([[0, 0], [1, 1]]).subdivide(None), InputTypeError, "t must be a real"),
    (lambda: BezierCurve([[0, 0], [1, 1]]).subdivide("0.5"), InputTypeError, "t must be a real"),
    (lambda: BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1]], 2, knots=[]),
     KnotVectorError, "one period"),
    (lambda: hermite.blending_functions([0.5e-110], 0.0, 1e-110, n=3), NonFiniteError,
     "beyond the float range"),
    (lambda: hermite.blending_functions([0.5], "0", 1.0), InputTypeError, "t0"),
])
def test_fuzzed_bad_input_raises_its_spline_error(call, exc, fragment):
    with raises(exc, fragment):
        call()


def test_read_step_of_none():
    pytest.importorskip("OCP")
    from splinecad import step
    from splinecad.errors import StepFileError

    with raises(StepFileError, "path must be a str or os.PathLike, got NoneType"):
        step.read_step(None)


def test_write_step_path_none_is_an_input_type_error(tmp_path) -> None:
    from splinecad import step
    from splinecad.errors import InputTypeError

    pytest.importorskip("OCP")
    c = BSplineCurve([[0.0, 0, 0], [1.0, 1, 0]], [0, 0, 1, 1], 1)
    with pytest.raises(InputTypeError, match="path must be a str or os.PathLike, got NoneType"):
        step.write_step([c], None)  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []


def test_valid_calls_next_to_the_refused_ones():
    # the same functions accept what is valid: whole floats, 0-d arrays, NumPy scalars
    assert knots.uniform(5.0, 2).size == 8
    assert knots.from_multiplicities([0, 1], [2.0, 2]).tolist() == [0, 0, 1, 1]
    assert CUBIC.split(np.float32(0.5))[0].domain == (0.0, 0.5)
    assert CUBIC.insert_knot(np.array(0.25)).n_control == 5
    assert knots.validate([0, 0, 1, 1], 1, 2) is None   # a list is a knot vector too
