"""Knot removal (Tiller, The NURBS Book A5.8) and continuity defined by it."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from splinecad import BSplineCurve, continuity_at
from splinecad import strategies as sst
from splinecad.errors import DomainError, KnotRemovalError, SplineError


def _same_curve(a: BSplineCurve, b: BSplineCurve, atol: float) -> None:
    u = np.linspace(*a.domain, 41)
    np.testing.assert_allclose(a(u), b(u), rtol=0, atol=atol)


@given(sst.curves(degree=st.integers(1, 7), rational=st.booleans(), periodic=st.booleans(),
                  generic=True), st.floats(0.2, 0.8), st.integers(1, 7))
def test_insert_then_remove_gives_the_curve_back(c: BSplineCurve, frac: float,
                                                  times: int) -> None:
    a, b = c.domain
    x = a + frac * (b - a)
    assume(not np.any(np.abs(c.knots - x) < 1e-3 * (b - a)))
    times = min(times, c.degree)
    d = c.insert_knot(x, times)
    r = d.remove_knot(x, times, tol=1e-9)
    if c.is_periodic:
        assert r.periodic_knots is not None and c.periodic_knots is not None
        np.testing.assert_array_equal(r.periodic_knots, c.periodic_knots)
    else:
        np.testing.assert_array_equal(r.knots, c.knots)
    scale = max(c.size, float(np.abs(c.control_points).max()))
    np.testing.assert_allclose(r.periodic_control_points, c.periodic_control_points, rtol=0,
                               atol=1e-9 * scale)
    _same_curve(r, c, 1e-9 * scale)


def test_untouched_poles_are_bit_exact_and_inputs_unchanged() -> None:
    rng = np.random.default_rng(3)
    c = BSplineCurve(rng.normal(size=(9, 3)), [0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 6, 6, 6], 3)
    d = c.insert_knot(2.5)
    before = d.control_points.copy()
    r = d.remove_knot(2.5)
    np.testing.assert_array_equal(d.control_points, before)
    np.testing.assert_array_equal(r.control_points[:2], c.control_points[:2])
    np.testing.assert_array_equal(r.control_points[-3:], c.control_points[-3:])


def test_not_removable_raises_with_the_deviation() -> None:
    c = BSplineCurve([[0, 0], [1, 2], [2, -1], [3, 1], [4, 0]], [0, 0, 0, 0, 1, 2, 2, 2, 2], 3)
    with pytest.raises(KnotRemovalError) as info:
        c.remove_knot(1.0)
    err = info.value
    assert err.deviation > 1e-3 and err.removed == 0
    assert f"{err.deviation:.3e}" in str(err) and "u = 1" in str(err)
    back = pickle.loads(pickle.dumps(err))
    assert isinstance(back, KnotRemovalError) and back.deviation == err.deviation
    assert isinstance(err, SplineError)
    # a large enough tol forces it
    forced = c.remove_knot(1.0, tol=10 * err.deviation)
    assert forced.n_control == 4


def test_bad_arguments() -> None:
    c = BSplineCurve(np.eye(5, 2), [0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3)
    with pytest.raises(SplineError, match="not a knot"):
        c.remove_knot(0.3)
    with pytest.raises(DomainError, match="interior"):
        c.remove_knot(1.0)
    with pytest.raises(KnotRemovalError, match="multiplicity 1"):
        c.remove_knot(0.5, 2)
    with pytest.raises(SplineError, match="tol"):
        c.remove_knot(0.5, tol=-1)
    with pytest.raises(SplineError, match="finite"):
        c.remove_knot(math.nan)
    assert c.remove_knot(0.5, 0) is c


@pytest.mark.parametrize("rational", [False, True])
def test_jumps_just_above_and_below_tol_flip_the_answer(rational: bool) -> None:
    rng = np.random.default_rng(5)
    base = BSplineCurve(rng.normal(size=(6, 2)), [0, 0, 0, 0, 0.4, 0.7, 1, 1, 1, 1], 3,
                        weights=rng.uniform(0.5, 2, 6) if rational else None)
    d = base.insert_knot(0.55)
    k = int(np.flatnonzero(d.knots == 0.55)[0])  # the inserted knot moves pole k - 1 ...
    direction = np.array([0.6, -0.8])

    def bumped(eps: float) -> BSplineCurve:
        ctrl = d.control_points.copy()
        ctrl[k - 2] += eps * d.size * direction
        return BSplineCurve(ctrl, d.knots, 3, weights=d.weights)

    probe = continuity_at(bumped(1e-8), 0.55)
    assert probe.parametric == 2 and probe.removable == 0
    per_eps = probe.deviation / 1e-8  # the deviation is linear in the bump
    tol = 1e-12
    above = continuity_at(bumped(1.02 * tol / per_eps), 0.55, tol=tol)
    below = continuity_at(bumped(0.98 * tol / per_eps), 0.55, tol=tol)
    assert above.parametric == 2 and above.deviation > tol
    assert below.parametric == math.inf and below.removable == 1
    with pytest.raises(KnotRemovalError):
        bumped(1.02 * tol / per_eps).remove_knot(0.55, tol=tol)
    bumped(0.98 * tol / per_eps).remove_knot(0.55, tol=tol)


def test_closed_curve_whole_seam_removal_moves_the_seam() -> None:
    c = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1], [0.5, -0.5]], 3)
    d = c.insert_knot(2.5)
    # the same curve with its seam at the inserted knot: rotate the period by hand
    tau = d.periodic_knots
    assert tau is not None
    period = float(tau[-1] - tau[0])
    shifted = np.concatenate([tau[tau >= 2.5], tau[(tau > tau[0]) & (tau <= 2.5)] + period])
    n = d.periodic_control_points.shape[0]
    best = None
    for k in range(n):
        e = BSplineCurve.closed(np.roll(d.periodic_control_points, -k, axis=0), 3, knots=shifted)
        u = np.linspace(2.5, 2.5 + period, 17)[:-1]
        if np.allclose(e(u), d(u - (u >= 5.0) * period), atol=1e-12):
            best = e
    assert best is not None
    r = best.remove_knot(2.5)  # every copy of the seam: the period now starts at 3
    assert r.domain[0] == 3.0 and r.periodic_control_points.shape[0] == n - 1
    u = np.linspace(3.0, 8.0, 23)
    np.testing.assert_allclose(r(u), c(u - 5.0 * (u >= 5.0)), atol=1e-12)


@pytest.mark.occt
def test_agrees_with_occt_remove_knot() -> None:
    pytest.importorskip("OCP")
    from splinecad.occ_ops import occ_remove_knot

    rng = np.random.default_rng(11)
    for p in range(1, 7):
        n = p + 5
        c = BSplineCurve(rng.normal(size=(n, 3)), np.concatenate(
            [np.zeros(p + 1), np.sort(rng.uniform(0.1, 0.9, n - p - 1)), np.ones(p + 1)]), p)
        d = c.insert_knot(0.5, p - 1 or 1)
        t = p - 1 or 1
        mine = d.remove_knot(0.5, t)
        ref = occ_remove_knot(d, 0.5, t, tolerance=1e-12 * d.size)
        assert ref is not None
        np.testing.assert_allclose(mine.control_points, ref.control_points[:, :3], atol=1e-13)
        k = float(c.knots[p + 1])
        assert occ_remove_knot(c, k, 1, tolerance=1e-12 * c.size) is None
        with pytest.raises(KnotRemovalError):
            c.remove_knot(k)
