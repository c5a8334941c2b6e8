"""interpolate_curve: any degree, tangents at any subset, closed C^(p-1); vs scipy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

from splinecad import interpolate_curve
from splinecad.errors import DegreeError, InterpolationError, ParameterError, TangentError


def _points(n: int, dim: int = 3, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.uniform(0.2, 1.0, (n, dim)) * rng.choice([-1, 1], (n, dim)), axis=0)


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5, 7])
def test_through_the_points_and_same_as_scipy_on_the_same_knots(degree: int):
    pts = _points(12)
    c = interpolate_curve(pts, degree=degree)
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    assert c.degree == degree and c.is_clamped
    assert np.abs(c(u) - pts).max() <= 1e-12 * np.abs(pts).max()
    ref = make_interp_spline(u, pts, k=degree, t=c.knots)
    assert np.abs(ref.c - c.control_points).max() <= 1e-10 * np.abs(pts).max()


def test_tangents_at_any_subset():
    pts = _points(8, 2)
    tans = {0: [1.0, 0.0], 3: [0.0, 2.0], -1: [-1.0, -1.0]}
    c = interpolate_curve(pts, degree=3, parameters="uniform", tangents=tans)
    assert c.n_control == 8 + 3
    u = np.arange(8.0)
    assert np.abs(c(u) - pts).max() <= 1e-12 * np.abs(pts).max()
    d = c.derivatives(u[[0, 3, 7]], 1)[:, 1]
    assert np.abs(d - np.array([[1.0, 0.0], [0.0, 2.0], [-1.0, -1.0]])).max() <= 1e-11
    rows = np.full((8, 2), np.nan)
    rows[[0, 3, 7]] = [[1.0, 0.0], [0.0, 2.0], [-1.0, -1.0]]
    same = interpolate_curve(pts, degree=3, parameters="uniform", tangents=rows)
    assert np.array_equal(same.control_points, c.control_points)
    ends = interpolate_curve(pts, degree=5, tangents=[[1.0, 0.0], [0.0, 1.0]])
    assert np.allclose(ends.derivatives(ends.domain[1], 1)[1], [0.0, 1.0], atol=1e-11)


@pytest.mark.parametrize("degree", [2, 3, 4, 5])
def test_closed_is_smooth_at_the_seam(degree: int):
    pts = _points(9, 3, seed=degree)
    c = interpolate_curve(pts, degree=degree, closed=True)
    assert c.is_periodic
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(
        np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1))])
    assert np.abs(c(u[:-1]) - pts).max() <= 1e-12 * np.abs(pts).max()
    a, b = c.domain
    right = c.derivatives(a, degree - 1)
    left = c.derivatives(b, degree - 1, side="left")
    scale = np.abs(right).max(axis=1) + 1.0
    assert (np.abs(right - left).max(axis=1) <= 1e-10 * scale).all()   # C^(p-1) at the seam


def test_bad_input():
    with pytest.raises(InterpolationError, match="at least degree \\+ 1 = 4 points"):
        interpolate_curve([[0, 0], [1, 1], [2, 0]])
    with pytest.raises(InterpolationError, match="zero chord"):
        interpolate_curve([[0, 0], [1, 1], [1, 1], [2, 0]])
    with pytest.raises(ParameterError, match="strictly increasing"):
        interpolate_curve([[0, 0], [1, 1], [2, 1], [2, 0]], parameters=[0, 1, 1, 2])
    with pytest.raises(ParameterError, match="parameters must be"):
        interpolate_curve([[0, 0], [1, 1], [2, 0], [3, 1]], parameters="arc")
    with pytest.raises(TangentError, match="tangents must have shape"):
        interpolate_curve([[0, 0], [1, 1], [2, 0], [3, 1]], tangents=[[1.0, 0.0]])
    with pytest.raises(TangentError, match="outside"):
        interpolate_curve([[0, 0], [1, 1], [2, 0], [3, 1]], tangents={9: [1.0, 0.0]})
    with pytest.raises(TangentError, match="degree 1 closed curves cannot take tangents"):
        interpolate_curve([[0, 0], [1, 1], [2, 0], [3, 1]], closed=True, degree=1,
                          tangents={0: [1, 0]})
    with pytest.raises(TangentError, match="no end tangents"):
        interpolate_curve([[0, 0], [1, 1], [2, 0], [3, 1]], closed=True,
                          tangents=[[1, 0], [0, 1]])
    with pytest.raises(InterpolationError, match="knots= is for open curves"):
        interpolate_curve([[0, 0], [1, 1], [2, 0], [3, 1]], closed=True, knots=[0] * 8)
    with pytest.raises(DegreeError):
        interpolate_curve([[0, 0], [1, 1], [2, 0], [3, 1]], degree=0)
    pts = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0]])
    pts.flags.writeable = False
    interpolate_curve(pts)
    assert pts.tolist() == [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0]]


@pytest.mark.parametrize("degree", [2, 3, 4, 5])
def test_closed_with_tangents_is_smooth_and_meets_them(degree: int):
    pts = _points(9, 3, seed=degree)
    rng = np.random.default_rng(degree)
    tans = {0: rng.normal(size=3) * 3, 4: rng.normal(size=3) * 3, 7: rng.normal(size=3) * 3}
    c = interpolate_curve(pts, degree=degree, closed=True, tangents=tans)
    assert c.is_periodic and len(c.periodic_control_points) == 9 + 3
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(
        np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1))])
    a, b = c.domain
    x = a + np.mod(u[:-1] - a, b - a)
    scale = np.abs(pts).max()
    assert np.abs(c(x) - pts).max() <= 1e-11 * scale
    d = c.derivatives(x[[0, 4, 7]], 1)[:, 1]
    assert np.abs(d - np.array([tans[0], tans[4], tans[7]])).max() <= 1e-10 * scale
    right = c.derivatives(a, degree - 1)
    left = c.derivatives(b, degree - 1, side="left")
    assert (np.abs(right - left).max(axis=1) <= 1e-9 * (np.abs(right).max(axis=1) + 1)).all()
    # C^(degree-1) everywhere: simple interior knots only
    tau = c.periodic_knots
    assert tau is not None and (np.diff(tau) > 0).all()


def test_given_knots_reproduce_occt_style_spaces():
    pts = _points(7, 3)
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    # knots at the parameters, doubled at the interior point with a tangent (OCCT's layout)
    k = np.r_[[u[0]] * 4, u[1], u[2], u[2], u[3:-1], [u[-1]] * 4]
    tans = {0: [1.0, 0.0, 0.0], 2: [0.0, 1.0, 0.0], 6: [0.0, 0.0, 1.0]}
    c = interpolate_curve(pts, parameters=u, tangents=tans, knots=k)
    assert np.array_equal(c.knots, k)
    assert np.abs(c(u) - pts).max() <= 1e-12 * np.abs(pts).max()
    from splinecad.errors import KnotVectorError

    with pytest.raises(KnotVectorError, match="entries"):
        interpolate_curve(pts, parameters=u, tangents=tans, knots=k[:-1])
    with pytest.raises(KnotVectorError, match="clamped"):
        interpolate_curve(pts, parameters=u, tangents=tans, knots=k + 0.1)
