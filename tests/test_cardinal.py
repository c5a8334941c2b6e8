"""Cardinal / Catmull–Rom splines: the seed's tangents, the Barry–Goldman pyramid as an
independent oracle for non-uniform parameters, closed curves, end tangents, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from splinecad import cardinal_spline
from splinecad.errors import (
    InterpolationError,
    NonFiniteError,
    ParameterError,
    TangentError,
    TensionError,
)
from splinecad.interpolate import point_parameters

TOL = 1e-12
METHODS = ("uniform", "chord", "centripetal")


@st.composite
def point_sets(draw: st.DrawFn, min_points: int = 2, max_points: int = 10) -> np.ndarray:
    n = draw(st.integers(min_points, max_points))
    d = draw(st.integers(1, 3))
    steps = draw(hnp.arrays(np.float64, (n - 1, d), elements=st.floats(-1, 1)))
    steps[np.linalg.norm(steps, axis=1) < 0.05] = 0.05
    return np.vstack([np.zeros((1, d)), np.cumsum(steps, axis=0)])


def _fix_closing(pts: np.ndarray) -> np.ndarray:
    if np.linalg.norm(pts[-1] - pts[0]) < 0.05:
        return np.vstack([pts, pts[-1] + 0.5])
    return pts


def _barry_goldman(p: np.ndarray, t: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The Barry–Goldman pyramid on [t1, t2] from P0..P3 at t0..t3 (Catmull–Rom, c = 0)."""
    u = u[:, None]

    def lerp(i: int, j: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return ((t[j] - u) * a + (u - t[i]) * b) / (t[j] - t[i])

    a1, a2, a3 = lerp(0, 1, p[0], p[1]), lerp(1, 2, p[1], p[2]), lerp(2, 3, p[2], p[3])
    b1, b2 = lerp(0, 2, a1, a2), lerp(1, 3, a2, a3)
    return lerp(1, 2, b1, b2)


@given(point_sets(min_points=3), st.floats(-1, 1))
def test_uniform_tangents_are_the_seeds(pts, c):
    curve = cardinal_spline(pts, c)
    t = np.arange(len(pts), dtype=float)
    seed = 0.5 * (1 - c) * (pts[2:] - pts[:-2])
    for side in ("left", "right"):
        d = curve.derivatives(t[1:-1], 1, side=side)[:, 1]
        np.testing.assert_allclose(d, seed, rtol=0, atol=TOL * max(curve.size, 1))
    np.testing.assert_allclose(curve(t), pts, rtol=0, atol=TOL * max(curve.size, 1))


@given(point_sets(min_points=4), st.sampled_from(METHODS))
def test_catmull_rom_matches_barry_goldman(pts, method):
    curve = cardinal_spline(pts, 0.0, parameters=method)
    t = point_parameters(pts, method)
    for i in range(1, len(pts) - 2):
        u = np.linspace(t[i], t[i + 1], 9)
        ref = _barry_goldman(pts[i - 1: i + 3], t[i - 1: i + 3], u)
        assert np.abs(curve(u) - ref).max() < 1e-11 * max(curve.size, 1)


@given(point_sets(min_points=3), st.floats(-1, 1), st.sampled_from(METHODS))
def test_closed_is_c1_everywhere_and_interpolates(pts, c, method):
    pts = _fix_closing(pts)
    curve = cardinal_spline(pts, c, parameters=method, closed=True)
    t = point_parameters(pts, method, closed=True)
    assert curve.is_periodic and curve.period == pytest.approx(t[-1] - t[0])
    size = max(curve.size, 1)
    np.testing.assert_allclose(curve(t[:-1]), pts, rtol=0, atol=TOL * size)
    h = np.diff(t).min()
    for u in t[:-1]:
        jump = curve.derivatives(u, 1, side="left") - curve.derivatives(u, 1)
        assert np.abs(jump[0]).max() < TOL * size
        assert np.abs(jump[1]).max() < TOL * size / h
    report = curve.continuity_report()
    assert all(e.parametric >= 1 and e.multiplicity == 2 for e in report)
    # the seam tangent is the cyclic Catmull–Rom one
    dt0, dtl = t[1] - t[0], t[-1] - t[-2]
    s0, sl = (pts[1] - pts[0]) / dt0, (pts[0] - pts[-1]) / dtl
    expected = (1 - c) * (dt0 * sl + dtl * s0) / (dt0 + dtl)
    np.testing.assert_allclose(curve.derivatives(t[0], 1)[1], expected, rtol=0,
                               atol=TOL * size / h)


@pytest.mark.parametrize("method", METHODS)
def test_end_tangents(method):
    rng = np.random.default_rng(7)
    pts = np.cumsum(rng.uniform(0.2, 1.0, (7, 2)) * [1, -1], axis=0)
    t = point_parameters(pts, method)
    c = 0.3
    curve = cardinal_spline(pts, c, parameters=method, end_tangents="chord")
    a, b = curve.domain
    np.testing.assert_allclose(curve.derivatives(a, 1)[1], (1 - c) * (pts[1] - pts[0]) /
                               (t[1] - t[0]), atol=1e-13)
    np.testing.assert_allclose(curve.derivatives(b, 1)[1], (1 - c) * (pts[-1] - pts[-2]) /
                               (t[-1] - t[-2]), atol=1e-13)
    curve = cardinal_spline(pts, c, parameters=method, end_tangents="natural")
    scale = np.abs(curve.derivatives(np.linspace(a, b, 30), 2)[:, 2]).max()
    assert np.abs(curve.derivatives(a, 2)[2]).max() < TOL * scale
    assert np.abs(curve.derivatives(b, 2)[2]).max() < TOL * scale
    given_tangents = np.array([[2.0, 0.0], [0.0, -1.0]])
    curve = cardinal_spline(pts, c, parameters=method, end_tangents=given_tangents)
    np.testing.assert_allclose(curve.derivatives(a, 1)[1], given_tangents[0], atol=1e-13)
    np.testing.assert_allclose(curve.derivatives(b, 1)[1], given_tangents[1], atol=1e-13)


def test_two_points_and_explicit_parameters():
    curve = cardinal_spline([[0.0, 0.0], [2.0, 1.0]], end_tangents="natural")
    np.testing.assert_allclose(curve(0.5), [1.0, 0.5], atol=1e-15)
    curve = cardinal_spline([[0.0], [1.0], [3.0]], parameters=[0.0, 2.0, 3.0])
    np.testing.assert_allclose(curve([0.0, 2.0, 3.0]), [[0.0], [1.0], [3.0]], atol=1e-15)
    # tangent at the middle: derivative of the parabola through the three points
    np.testing.assert_allclose(curve.derivatives(2.0, 1)[1], [(1 * 0.5 + 2 * 2) / 3],
                               atol=1e-15)
    curve = cardinal_spline([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], closed=True,
                            parameters=[0, 1, 2, 4])
    assert curve.period == 4.0


def test_tension_one_stops_at_each_point():
    curve = cardinal_spline([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 2.0]], 1.0)
    np.testing.assert_allclose(curve.derivatives([0.0, 1.0, 2.0, 3.0], 1)[:, 1], 0.0,
                               atol=1e-15)


def test_read_only_inputs_unchanged():
    pts = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0]])
    pts.flags.writeable = False
    ends = np.array([[1.0, 0.0], [1.0, 0.0]])
    ends.flags.writeable = False
    cardinal_spline(pts, 0.5, parameters="centripetal", end_tangents=ends)
    cardinal_spline(pts, closed=True)
    np.testing.assert_array_equal(pts, [[0, 0], [1, 1], [2, 0], [3, 1]])


def test_bad_input():
    pts = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]
    with pytest.raises(TensionError, match=r"\[-1, 1\].*got 1.5"):
        cardinal_spline(pts, 1.5)
    with pytest.raises(TensionError, match="got -2"):
        cardinal_spline(pts, -2)
    with pytest.raises(NonFiniteError, match="tension"):
        cardinal_spline(pts, np.nan)
    with pytest.raises(TensionError, match="number"):
        cardinal_spline(pts, "tight")  # type: ignore[arg-type]
    with pytest.raises(TangentError, match=r"shape \(2, 2\).*\(2, 3\)"):
        cardinal_spline(pts, end_tangents=np.zeros((2, 3)))
    with pytest.raises(TangentError, match="'clamped'"):
        cardinal_spline(pts, end_tangents="clamped")  # type: ignore[arg-type]
    with pytest.raises(TangentError, match="closed curve has no ends"):
        cardinal_spline(pts, closed=True, end_tangents="natural")
    with pytest.raises(InterpolationError, match="at least 2 points, got 1"):
        cardinal_spline(pts[:1])
    with pytest.raises(InterpolationError, match="closed cardinal spline needs at least 3"):
        cardinal_spline(pts[:2], closed=True)
    with pytest.raises(InterpolationError, match="zero chord"):
        cardinal_spline([[0, 0], [1, 1], [1, 1]])
    with pytest.raises(ParameterError, match="strictly increasing"):
        cardinal_spline(pts, parameters=[0, 2, 1])
    with pytest.raises(ParameterError, match="must have 4 values"):
        cardinal_spline(pts, parameters=[0, 1, 2], closed=True)
    with pytest.raises(NonFiniteError, match=r"points\[2, 1\] = inf"):
        cardinal_spline([[0.0, 0.0], [1.0, 1.0], [2.0, np.inf]])


# -- magnitudes far from 1 (issue 10) ------------------------------------------------------
@pytest.mark.parametrize("s", [1e-200, 1e200])
@pytest.mark.parametrize("closed", [False, True])
def test_chord_parameters_at_any_magnitude(s, closed):
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0], [2.5, 3.0]]) * s
    c = cardinal_spline(pts, parameters="chord", closed=closed)
    t = point_parameters(pts, "chord", closed=closed)
    assert np.isfinite(c.control_points).all()
    assert np.abs(c(t[: len(pts)]) - pts).max() <= 1e-14 * s


def test_chord_parameters_that_do_not_grow_are_refused():
    with pytest.raises(ParameterError, match="do not increase"):
        cardinal_spline([[0, 0], [1e17, 0], [1e17, 1], [1e17, 2]], parameters="chord")
