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
