"""approximate_curve: within tol at every point, recovery, invariance; vs OCCT and scipy."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from splinecad import BSplineCurve, approximate_curve
from splinecad import strategies as sst
from splinecad.errors import (
    ApproximationError,
    DegreeError,
    DimensionError,
    InputTypeError,
    InterpolationError,
    NonFiniteError,
    ParameterError,
    SplineError,
    ToleranceError,
)


def _helix(m: int = 150) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, m)
    return np.c_[np.cos(t) * (1 + 0.3 * np.sin(3 * t)), np.sin(2 * t), 0.2 * t]


def _distances(c: BSplineCurve, pts: np.ndarray) -> np.ndarray:
    return c.closest_point(pts)[2]  # the global closest point: an independent measure


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
@pytest.mark.parametrize("tol", [1e-2, 1e-4])
def test_within_tol_at_every_point(degree: int, tol: float):
    pts = _helix()
    c = approximate_curve(pts, tol=tol, degree=degree)
    assert c.degree == degree and c.is_clamped and c.n_control < len(pts)
    assert np.array_equal(c(c.domain[0]), pts[0]) or np.allclose(c(c.domain[0]), pts[0],
                                                                 atol=1e-15, rtol=0)
    assert np.allclose(c(c.domain[1]), pts[-1], atol=1e-14, rtol=0)
    assert _distances(c, pts).max() <= tol


@pytest.mark.parametrize("degree", [2, 3, 4])
def test_closed_within_tol_and_smooth_at_the_seam(degree: int):
    t = np.linspace(0, 2 * np.pi, 120, endpoint=False)
    pts = np.c_[np.cos(t), 0.5 * np.sin(t) + 0.1 * np.cos(3 * t)]
    c = approximate_curve(pts, tol=1e-4, degree=degree, closed=True)
    assert c.is_periodic and c.n_control < len(pts)
    assert _distances(c, pts).max() <= 1e-4
    a, b = c.domain
    right, left = c.derivatives(a, degree - 1), c.derivatives(b, degree - 1, side="left")
    assert np.abs(right - left).max() <= 1e-11 * (1 + np.abs(right).max())


def test_recovers_a_uniform_cubic_from_its_samples():
    rng = np.random.default_rng(4)
    for n in (4, 7, 12, 18):
        src = BSplineCurve(rng.uniform(-5, 5, (n, 3)), np.r_[[0] * 3, np.linspace(0, 1, n - 2),
                                                              [1] * 3], 3)
        u = np.linspace(0, 1, 15 * (n - 3) + 1)
        c = approximate_curve(src(u), tol=1e-9, parameters=u)
        assert c.n_control == n
        assert np.abs(c.control_points - src.control_points).max() <= 1e-12 * 5
        assert np.abs(c.knots - src.knots).max() <= 1e-15


@given(st.data())
@settings(deadline=None)
def test_property_recovery_of_sampled_curves(data: st.DataObject):
    degree = data.draw(sst.degrees(1, 4))
    n = data.draw(st.integers(degree + 1, degree + 9))
    src = data.draw(sst.curves(degree=degree, kind="clamped_uniform", n=n, generic=True,
                               dim=data.draw(st.integers(2, 3))))
    per = data.draw(st.integers(degree + 2, 12))
    a, b = src.domain
    u = np.linspace(a, b, per * (n - degree) + 1)
    c = approximate_curve(src(u), tol=1e-9 * src.size, degree=degree, parameters=u)
    assert c.n_control == n
    tol = 1e-11 * max(1.0, float(np.abs(src.control_points).max()))
    assert np.abs(c.control_points - src.control_points).max() <= tol


@given(sst.curves(degree=3, dim=2, generic=True), st.floats(1e-4, 1e-2),
       st.sampled_from([1.0, 2.0 ** -20, 2.0 ** 30, 3.7]), st.floats(-1e3, 1e3))
@settings(deadline=None, max_examples=20)  # four approximations and projections per example
def test_property_within_tol_and_scale_translation_invariant(src: BSplineCurve, rel: float,
                                                             s: float, shift: float):
    u = np.linspace(*src.domain, 60)
    pts = src(u)
    keep = np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-6 * src.size]
    pts = pts[keep]
    if len(pts) < 4 or src.size == 0:
        return
    tol = rel * src.size
    c = approximate_curve(pts, tol=tol)
    d = _distances(c, pts)
    assert d.max() <= tol
    moved = approximate_curve(s * pts + shift, tol=s * tol)
    assert _distances(moved, s * pts + shift).max() <= s * tol
    exact = shift == 0 and np.frexp(s)[0] == 0.5   # a power of two: an exact similarity
    if exact:
        # the fit works on the points scaled by a power of two: the same steps bit for bit
        assert moved.n_control == c.n_control
        assert np.array_equal(moved.control_points / s, c.control_points)
    elif np.abs(d.max() - tol) > 1e-3 * tol:
        assert moved.n_control == c.n_control
    if not exact:
        # the moved points carry the rounding of s * pts + shift (ulps of |shift| / s here),
        # which can steer the search to other knots of the same count: the curve moved
        # back is then another fit, within tol of the original points to that rounding
        rounding = 1e4 * np.finfo(float).eps * (abs(shift) / s + np.abs(pts).max())
        back = BSplineCurve((moved.control_points - shift) / s, moved.knots, moved.degree)
        assert _distances(back, pts).max() <= tol * (1 + 1e-9) + rounding


def test_max_control_points_stops_with_the_figures():
    pts = _helix()
    with pytest.raises(ApproximationError, match=r"tol = 1e-06.*deviation reached is .* with 8"
                                                 r" control points") as info:
        approximate_curve(pts, tol=1e-6, max_control_points=8)
    assert info.value.n_control == 8 and info.value.deviation > 1e-6 and info.value.tol == 1e-6
    ok = approximate_curve(pts, tol=1e-2, max_control_points=40)
    assert ok.n_control <= 40


def test_bad_input():
    pts = _helix(20)
    with pytest.raises(ToleranceError, match="tol must be a finite number > 0, got -1"):
        approximate_curve(pts, tol=-1)
    with pytest.raises(ToleranceError, match="got nan"):
        approximate_curve(pts, tol=float("nan"))
    with pytest.raises(InputTypeError, match="tol must be a number"):
        approximate_curve(pts, tol="small")
    with pytest.raises(ToleranceError, match="max_control_points must be >= degree \\+ 1 = 4"):
        approximate_curve(pts, tol=1e-3, max_control_points=3)
    with pytest.raises(ToleranceError, match="max_control_points must be an integer"):
        approximate_curve(pts, tol=1e-3, max_control_points=5.5)
    with pytest.raises(InterpolationError, match="at least degree \\+ 1 = 6 points, got 3"):
        approximate_curve(pts[:3], tol=1e-3, degree=5)
    with pytest.raises(DimensionError):
        approximate_curve([1.0, 2.0, 3.0, 4.0], tol=1e-3)
    with pytest.raises(NonFiniteError):
        approximate_curve(np.r_[pts[:-1], [[np.nan, 0, 0]]], tol=1e-3)
    with pytest.raises(InterpolationError, match="zero chord"):
        approximate_curve(np.r_[pts[:5], pts[4:5], pts[5:]], tol=1e-3)
    with pytest.raises(ParameterError, match="strictly increasing"):
        approximate_curve(pts, tol=1e-3, parameters=np.r_[0.0, 0.0, np.arange(2.0, 20.0)])
    with pytest.raises(ParameterError, match="must have 21 values"):
        approximate_curve(pts, tol=1e-3, closed=True, parameters=np.arange(20.0))
    with pytest.raises(ParameterError, match="parameters must be"):
        approximate_curve(pts, tol=1e-3, parameters="arc")
    with pytest.raises(DegreeError):
        approximate_curve(pts, tol=1e-3, degree=0)
    frozen = pts.copy()
    frozen.flags.writeable = False
    approximate_curve(frozen, tol=1e-3)
    assert issubclass(ApproximationError, SplineError)


def test_error_pickles_with_its_figures():
    import pickle

    err = ApproximationError("x", tol=1e-3, deviation=2e-3, n_control=7)
    back = pickle.loads(pickle.dumps(err))
    assert (back.tol, back.deviation, back.n_control) == (1e-3, 2e-3, 7)


def test_same_as_scipy_make_lsq_spline_on_its_knots_without_correction():
    from scipy.interpolate import make_lsq_spline

    from splinecad.approximate import _Fitter

    pts = _helix(300)
    u = np.linspace(0, 1, 300)
    f = _Fitter(pts, u, 3, False, 1e-3)
    knots = f.knots(30)
    mine = f._solve(knots, u, 30)
    assert mine is not None
    # scipy with the end points weighted heavily approaches the interpolated ends
    w = np.ones(300)
    w[[0, -1]] = 1e6
    ref = make_lsq_spline(u, f.q, knots, 3, w=w)
    assert np.abs(ref.c - mine).max() <= 1e-6


@pytest.mark.occt
def test_within_tol_with_no_more_control_points_than_occt():
    occ = pytest.importorskip("splinecad.occ_ops_fit")
    pts = _helix(200)
    for tol in (1e-2, 1e-3, 1e-4):
        mine = approximate_curve(pts, tol=tol)
        ref = occ.occ_approximate_points(pts, tol=tol)
        assert _distances(mine, pts).max() <= tol
        assert mine.n_control <= ref.n_control


def test_v_polyline_needs_one_knot_at_its_corner():
    # degree 1 through a sharp turn: three control points, the corner found by parameter
    # correction (points sliding along the legs round after round, extrapolated)
    t = np.linspace(0, 1, 40)
    a, b, c = np.array([2.2, -0.6, -1.7]), np.array([-2.5, 1.6, -0.4]), np.array([1.0, -0.1, -0.6])
    s = t[:, None]
    pts = np.where(s < 0.5, a + (b - a) * 2 * s, b + (c - b) * (2 * s - 1))
    tol = 5e-3
    fit = approximate_curve(pts, tol=tol, degree=1)
    assert fit.n_control == 3
    assert _distances(fit, pts).max() <= tol


def test_no_single_interior_knot_can_go():
    # the knot-removal pass: removing any one interior knot of the result and fitting again
    # (as the pass does) leaves a curve beyond tol
    from splinecad.approximate import _Fitter
    from splinecad.interpolate import point_parameters

    pts = _helix(120)
    tol = 1e-3
    fitter = _Fitter(pts, point_parameters(pts, "chord", closed=False), 3, False, tol)
    best = fitter.search(len(pts))
    assert best.deviation <= tol
    for j in range(4, best.n):
        trial = fitter.fit(best.n - 1, np.delete(best.knots, j), best.u, 12)
        assert trial is None or trial.deviation > tol


@pytest.mark.occt
def test_battery_check_fails_on_more_control_points_than_occt(monkeypatch):
    pytest.importorskip("OCP")
    import splinecad
    from splinecad.validation.cases import make_case
    from splinecad.validation.checks import fitting as check
    from splinecad.validation.checks.base import Context

    ctx = Context(make_case("bezier/0", 0))
    good = check.approximation(ctx)
    assert good.status == "pass", good.detail
    counts = good.extra["control_points"]
    assert counts["splinecad"] <= counts["occt"]
    real = splinecad.approximate_curve

    def wasteful(points, **kw):  # within tol, with knots OCCT does not need
        c = real(points, **kw)
        a, b = c.domain
        for u in np.linspace(a, b, 12)[1:-1]:
            c = c.insert_knot(float(u))
        return c
    monkeypatch.setattr(splinecad, "approximate_curve", wasteful)
    bad = check.approximation(ctx)
    assert bad.status == "fail" and bad.extra["more_control_points_than_occt"] > 0
