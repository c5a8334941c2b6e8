"""C2 cubic interpolation: scipy's CubicSpline / make_interp_spline and OCCT as oracles,
every end condition measured on the result, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.interpolate import CubicSpline, make_interp_spline

from splinecad import BSplineCurve, interpolate_cubic
from splinecad.errors import (
    DimensionError,
    InputTypeError,
    InterpolationError,
    NonFiniteError,
    ParameterError,
    TangentError,
)
from splinecad.interpolate import point_parameters

TOL = 1e-12
METHODS = ("uniform", "chord", "centripetal")


@st.composite
def point_sets(draw: st.DrawFn, min_points: int = 2, max_points: int = 12,
               dim: int | None = None) -> np.ndarray:
    """Points as a walk of steps at least 0.05 long (no zero chords)."""
    n = draw(st.integers(min_points, max_points))
    d = draw(st.integers(1, 3)) if dim is None else dim
    steps = draw(hnp.arrays(np.float64, (n - 1, d), elements=st.floats(-1, 1)))
    norms = np.linalg.norm(steps, axis=1)
    steps[norms < 0.05] = 0.05
    start = draw(hnp.arrays(np.float64, (1, d), elements=st.floats(-5, 5)))
    return np.vstack([start, start + np.cumsum(steps, axis=0)])


def _closed_ok(pts: np.ndarray) -> bool:
    return bool(np.linalg.norm(pts[-1] - pts[0]) >= 0.05)


def _samples(t: np.ndarray, per_span: int = 7) -> np.ndarray:
    s = np.linspace(0.0, 1.0, per_span, endpoint=False)
    u = (t[:-1, None] + np.diff(t)[:, None] * s[None, :]).ravel()
    return np.append(u, t[-1])


def _max_rel(a: np.ndarray, b: np.ndarray, size: float) -> float:
    return float(np.abs(a - b).max()) / size


# -- agreement with scipy ----------------------------------------------------------------
@given(point_sets(), st.sampled_from(METHODS), st.sampled_from(["natural", "not-a-knot"]))
def test_matches_scipy_cubic_spline(pts, method, end):
    if end == "not-a-knot" and len(pts) < 4:
        end = "natural"
    c = interpolate_cubic(pts, parameters=method, end=end)
    t = point_parameters(pts, method)
    ref = CubicSpline(t, pts, bc_type=end)
    u = _samples(t)
    assert _max_rel(c(u), ref(u), c.size) < TOL
    h = np.diff(t).min()
    for k in (1, 2):
        assert _max_rel(c.derivatives(u, k)[:, k], ref(u, k), c.size / h**k) < TOL


@given(point_sets(), st.sampled_from(METHODS), st.data())
def test_clamped_matches_scipy(pts, method, data):
    d = pts.shape[1]
    tan = data.draw(hnp.arrays(np.float64, (2, d), elements=st.floats(-3, 3)))
    c = interpolate_cubic(pts, parameters=method, end="clamped", tangents=tan)
    t = point_parameters(pts, method)
    ref = CubicSpline(t, pts, bc_type=((1, tan[0]), (1, tan[1])))
    u = _samples(t)
    assert _max_rel(c(u), ref(u), max(c.size, 1.0)) < TOL
    # make_interp_spline uses the same knots and basis: the control points agree
    spl = make_interp_spline(t, pts, k=3, bc_type=([(1, tan[0])], [(1, tan[1])]))
    np.testing.assert_array_equal(c.knots, spl.t)
    assert _max_rel(c.control_points, spl.c, max(c.size, 1.0)) < TOL


@given(point_sets(min_points=3), st.sampled_from(METHODS))
def test_periodic_matches_scipy(pts, method):
    if not _closed_ok(pts):
        pts = np.vstack([pts, pts[-1] + 0.5])
    c = interpolate_cubic(pts, parameters=method, end="periodic")
    t = point_parameters(pts, method, closed=True)
    ref = CubicSpline(t, np.vstack([pts, pts[:1]]), bc_type="periodic")
    u = _samples(t)
    assert _max_rel(c(u), ref(u), c.size) < TOL
    spl = make_interp_spline(t, np.vstack([pts, pts[:1]]), k=3, bc_type="periodic")
    assert _max_rel(c(u), spl(u), c.size) < TOL


def test_natural_matches_make_interp_spline_exactly():
    rng = np.random.default_rng(3)
    pts = np.cumsum(rng.normal(size=(40, 3)), axis=0)
    c = interpolate_cubic(pts, end="natural")
    spl = make_interp_spline(point_parameters(pts), pts, k=3, bc_type="natural")
    np.testing.assert_array_equal(c.knots, spl.t)
    assert _max_rel(c.control_points, spl.c, c.size) < TOL


def test_mixed_ends_match_scipy():
    rng = np.random.default_rng(4)
    pts = np.cumsum(rng.normal(size=(9, 2)), axis=0)
    c = interpolate_cubic(pts, end=("natural", "clamped"), tangents=(None, [1.0, -2.0]))
    t = point_parameters(pts)
    ref = CubicSpline(t, pts, bc_type=("natural", (1, np.array([1.0, -2.0]))))
    u = _samples(t)
    assert _max_rel(c(u), ref(u), c.size) < TOL


# -- the result --------------------------------------------------------------------------
ENDS = ("natural", "clamped", "chord", "parabolic", "not-a-knot")


@given(point_sets(min_points=4), st.sampled_from(METHODS), st.sampled_from(ENDS))
def test_passes_through_every_point_with_knots_at_parameters(pts, method, end):
    kw = {"tangents": (pts[1] - pts[0], pts[-1] - pts[-2])} if end == "clamped" else {}
    c = interpolate_cubic(pts, parameters=method, end=end, **kw)
    t = point_parameters(pts, method)
    assert isinstance(c, BSplineCurve) and c.degree == 3 and c.is_clamped
    np.testing.assert_array_equal(c.knots, np.concatenate([[t[0]] * 4, t[1:-1], [t[-1]] * 4]))
    assert _max_rel(c(t), pts, c.size) < TOL
    # C2 at every interior knot
    report = c.continuity_report()
    assert all(e.parametric >= 2 for e in report)


@given(point_sets(min_points=3), st.sampled_from(METHODS))
def test_periodic_seam_is_c2(pts, method):
    if not _closed_ok(pts):
        pts = np.vstack([pts, pts[-1] + 0.5])
    c = interpolate_cubic(pts, parameters=method, end="periodic")
    t = point_parameters(pts, method, closed=True)
    assert c.is_periodic and c.period == pytest.approx(t[-1] - t[0], rel=1e-15)
    if len(pts) >= 4:
        np.testing.assert_array_equal(c.periodic_knots, t)
    assert _max_rel(c(t[:-1]), pts, c.size) < TOL
    a, b = c.domain
    left = c.derivatives(b, 3, side="left")
    right = c.derivatives(a, 3, side="right")
    h = min(t[1] - t[0], t[-1] - t[-2])
    for k in range(3):
        scale = max(np.abs(left[k]).max(), np.abs(right[k]).max(), c.size / h**k)
        assert np.abs(left[k] - right[k]).max() / scale < TOL
    assert c.continuity_report().parametric >= 2


def test_periodic_three_points():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.5]])
    c = interpolate_cubic(pts, end="periodic")
    t = point_parameters(pts, closed=True)
    ref = CubicSpline(t, np.vstack([pts, pts[:1]]), bc_type="periodic")
    u = _samples(t)
    assert _max_rel(c(u), ref(u), c.size) < TOL


# -- end conditions, measured ------------------------------------------------------------
def _walk(n: int = 8, d: int = 3, seed: int = 5) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.uniform(0.3, 1.0, size=(n, d)) * rng.choice([-1, 1], (n, d)), axis=0)


@pytest.mark.parametrize("method", METHODS)
def test_natural_end_has_zero_second_derivative(method):
    pts = _walk()
    c = interpolate_cubic(pts, parameters=method, end="natural")
    a, b = c.domain
    d2 = np.abs(c.derivatives(np.linspace(a, b, 50), 2)[:, 2]).max()
    assert np.abs(c.derivatives(a, 2)[2]).max() < TOL * d2
    assert np.abs(c.derivatives(b, 2)[2]).max() < TOL * d2


@pytest.mark.parametrize("method", METHODS)
def test_clamped_and_chord_end_tangents(method):
    pts = _walk()
    t = point_parameters(pts, method)
    tan = np.array([[1.0, -2.0, 0.5], [0.0, 3.0, -1.0]])
    c = interpolate_cubic(pts, parameters=method, end="clamped", tangents=tan)
    a, b = c.domain
    np.testing.assert_allclose(c.derivatives(a, 1)[1], tan[0], rtol=0, atol=1e-13)
    np.testing.assert_allclose(c.derivatives(b, 1)[1], tan[1], rtol=0, atol=1e-13)
    c = interpolate_cubic(pts, parameters=method, end="chord")
    np.testing.assert_allclose(c.derivatives(a, 1)[1], (pts[1] - pts[0]) / (t[1] - t[0]),
                               rtol=0, atol=1e-13)
    np.testing.assert_allclose(c.derivatives(b, 1)[1], (pts[-1] - pts[-2]) / (t[-1] - t[-2]),
                               rtol=0, atol=1e-13)


def _parabola_slope(t3: np.ndarray, p3: np.ndarray, at: float) -> np.ndarray:
    """Derivative at ``at`` of the Lagrange parabola through three points."""
    out = np.zeros(p3.shape[1])
    for j in range(3):
        others = [t3[k] for k in range(3) if k != j]
        denom = np.prod([t3[j] - o for o in others])
        out += p3[j] * ((at - others[0]) + (at - others[1])) / denom
    return out


@pytest.mark.parametrize("method", METHODS)
def test_parabolic_end_tangents(method):
    pts = _walk()
    t = point_parameters(pts, method)
    c = interpolate_cubic(pts, parameters=method, end="parabolic")
    a, b = c.domain
    np.testing.assert_allclose(c.derivatives(a, 1)[1], _parabola_slope(t[:3], pts[:3], t[0]),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(c.derivatives(b, 1)[1],
                               _parabola_slope(t[-3:], pts[-3:], t[-1]), rtol=0, atol=1e-12)


@given(point_sets(min_points=5), st.sampled_from(METHODS))
def test_every_end_condition_holds_when_measured(pts, method):
    t = point_parameters(pts, method)
    h = np.diff(t).min()
    size = max(float(np.abs(pts).max()), 1.0)
    a, b = t[0], t[-1]
    c = interpolate_cubic(pts, parameters=method, end="chord")
    np.testing.assert_allclose(c.derivatives(a, 1)[1], (pts[1] - pts[0]) / (t[1] - t[0]),
                               rtol=0, atol=TOL * size / h)
    c = interpolate_cubic(pts, parameters=method, end="parabolic")
    np.testing.assert_allclose(c.derivatives(b, 1)[1], _parabola_slope(t[-3:], pts[-3:], b),
                               rtol=0, atol=TOL * size / h)
    c = interpolate_cubic(pts, parameters=method, end="natural")
    d2 = max(np.abs(c.derivatives(t, 2)[:, 2]).max(), size / h**2)
    assert np.abs(c.derivatives([a, b], 2)[:, 2]).max() < TOL * d2
    c = interpolate_cubic(pts, parameters=method, end="not-a-knot")
    d3 = max(np.abs(c.derivatives(t, 3)[:, 3]).max(), size / h**3)
    for u in (t[1], t[-2]):
        jump = c.derivatives(u, 3, side="left")[3] - c.derivatives(u, 3)[3]
        assert np.abs(jump).max() < TOL * d3


def test_parabolic_three_points_is_the_parabola():
    t = np.array([0.0, 0.7, 2.0])
    pts = np.stack([t, 3 * t**2 - t + 1], axis=1)
    c = interpolate_cubic(pts, parameters=t, end="parabolic")
    u = np.linspace(0, 2, 41)
    np.testing.assert_allclose(c(u), np.stack([u, 3 * u**2 - u + 1], axis=1), atol=1e-13)


@pytest.mark.parametrize("method", METHODS)
def test_not_a_knot_third_derivative_continuous(method):
    pts = _walk()
    t = point_parameters(pts, method)
    c = interpolate_cubic(pts, parameters=method, end="not-a-knot")
    d3 = np.abs(c.derivatives(_samples(t), 3)[:, 3]).max()
    for u in (t[1], t[-2]):
        jump = c.derivatives(u, 3, side="left")[3] - c.derivatives(u, 3)[3]
        assert np.abs(jump).max() < TOL * d3
    # at the other knots the third derivative does jump (generic data)
    jump = c.derivatives(t[3], 3, side="left")[3] - c.derivatives(t[3], 3)[3]
    assert np.abs(jump).max() > 1e-6 * d3


def test_reproduces_polynomials():
    t = np.array([0.0, 0.4, 1.1, 1.5, 2.6, 3.0])
    cubic = np.stack([t**3 - 2 * t, 0.5 * t**2 + t], axis=1)
    u = np.linspace(0, 3, 61)
    exact = np.stack([u**3 - 2 * u, 0.5 * u**2 + u], axis=1)
    c = interpolate_cubic(cubic, parameters=t, end="not-a-knot")
    np.testing.assert_allclose(c(u), exact, atol=1e-12)
    tan = np.array([[-2.0, 1.0], [3 * 9 - 2, 3.0 + 1]])
    c = interpolate_cubic(cubic, parameters=t, end="clamped", tangents=tan)
    np.testing.assert_allclose(c(u), exact, atol=1e-12)
    line = np.stack([2 * t + 1, -t], axis=1)
    for end in ("natural", "chord", "parabolic", "not-a-knot"):
        c = interpolate_cubic(line, parameters=t, end=end)
        np.testing.assert_allclose(c(u), np.stack([2 * u + 1, -u], axis=1), atol=1e-13)


def test_two_points_make_a_line():
    c = interpolate_cubic([[0.0, 0.0], [3.0, 4.0]])
    np.testing.assert_allclose(c([0.0, 2.5, 5.0]), [[0, 0], [1.5, 2.0], [3, 4]], atol=1e-15)


# -- OCCT as an oracle -------------------------------------------------------------------
@pytest.mark.occt
def test_clamped_matches_occt_geomapi_interpolate():
    pytest.importorskip("OCP")
    from OCP.GeomAPI import GeomAPI_Interpolate
    from OCP.gp import gp_Pnt, gp_Vec
    from OCP.TColgp import TColgp_HArray1OfPnt
    from OCP.TColStd import TColStd_HArray1OfReal

    pts = _walk(12)
    t = point_parameters(pts)
    tan = np.array([[1.0, -2.0, 0.5], [0.0, 3.0, -1.0]])
    harr = TColgp_HArray1OfPnt(1, len(pts))
    for i, p in enumerate(pts, start=1):
        harr.SetValue(i, gp_Pnt(*p))
    hpar = TColStd_HArray1OfReal(1, len(t))
    for i, v in enumerate(t, start=1):
        hpar.SetValue(i, float(v))
    interp = GeomAPI_Interpolate(harr, hpar, False, 1e-9)
    interp.Load(gp_Vec(*tan[0]), gp_Vec(*tan[1]), False)
    interp.Perform()
    occ = interp.Curve()
    ours = interpolate_cubic(pts, end="clamped", tangents=tan)
    poles = np.array([[occ.Pole(i).X(), occ.Pole(i).Y(), occ.Pole(i).Z()]
                      for i in range(1, occ.NbPoles() + 1)])
    assert _max_rel(ours.control_points, poles, ours.size) < TOL


@pytest.mark.occt
def test_occt_periodic_is_only_c1_at_the_seam_ours_is_c2():
    pytest.importorskip("OCP")
    from OCP.GeomAPI import GeomAPI_Interpolate
    from OCP.gp import gp_Pnt, gp_Vec
    from OCP.TColgp import TColgp_HArray1OfPnt
    from OCP.TColStd import TColStd_HArray1OfReal

    a = np.linspace(0, 2 * np.pi, 9, endpoint=False)
    pts = np.stack([np.cos(a) * (2 + np.sin(3 * a)), np.sin(a), 0.3 * np.cos(2 * a)], axis=1)
    t = point_parameters(pts, closed=True)
    harr = TColgp_HArray1OfPnt(1, len(pts))
    for i, p in enumerate(pts, start=1):
        harr.SetValue(i, gp_Pnt(*p))
    hpar = TColStd_HArray1OfReal(1, len(t))
    for i, v in enumerate(t, start=1):
        hpar.SetValue(i, float(v))
    interp = GeomAPI_Interpolate(harr, hpar, True, 1e-9)
    interp.Perform()
    occ = interp.Curve().Copy()
    occ.SetNotPeriodic()
    d2 = []
    for u in (occ.FirstParameter(), occ.LastParameter()):
        p, v1, v2 = gp_Pnt(), gp_Vec(), gp_Vec()
        occ.D2(u, p, v1, v2)
        d2.append(np.array([v2.X(), v2.Y(), v2.Z()]))
    ours = interpolate_cubic(pts, end="periodic")
    lo, hi = ours.domain
    ours_jump = np.linalg.norm(ours.derivatives(hi, 2, side="left")[2]
                               - ours.derivatives(lo, 2)[2])
    occ_jump = np.linalg.norm(d2[1] - d2[0])
    scale = np.abs(ours.derivatives(np.linspace(lo, hi, 200), 2)[:, 2]).max()
    assert ours_jump < TOL * scale < 1e-3 * occ_jump


@pytest.mark.occt
def test_every_family_exports_exactly_to_occt():
    pytest.importorskip("OCP")
    from splinecad import BezierCurve, cardinal_spline, hermite_spline
    from splinecad.occ import occ_derivatives, to_occ

    pts = _walk(7)
    t = point_parameters(pts)
    curves = [
        interpolate_cubic(pts, end="not-a-knot"),
        interpolate_cubic(pts, end="periodic"),
        cardinal_spline(pts, 0.2, parameters="centripetal"),
        cardinal_spline(pts, closed=True),
        hermite_spline(pts, np.gradient(pts, t, axis=0), t),
        BezierCurve(pts[:4], weights=[1, 2, 0.5, 1], interval=(1, 3)).to_bspline(),
    ]
    for c in curves:
        geom = to_occ(c)
        a, b = c.domain
        u = np.linspace(a, b, 31)
        for side in ("right", "left"):
            ours = c.derivatives(u, 2, side=side)
            occ = occ_derivatives(geom, u, 2, side=side)
            for k in range(3):
                scale = max(np.abs(ours[:, k]).max(), c.size)
                assert np.abs(ours[:, k] - occ[:, k]).max() < TOL * scale
    # OCCT itself sees our closed interpolant as C2 at the seam
    closed = curves[1]
    a, b = closed.domain
    geom = to_occ(closed)
    left = occ_derivatives(geom, b, 2, side="left")
    right = occ_derivatives(geom, a, 2)
    scale = np.abs(occ_derivatives(geom, np.linspace(a, b, 50), 2)[:, 2]).max()
    assert np.abs(left[2] - right[2]).max() < TOL * scale


@pytest.mark.parametrize("end", ["not-a-knot", "periodic"])
def test_memory_is_linear(end):
    import tracemalloc

    rng = np.random.default_rng(8)
    pts = np.cumsum(rng.uniform(0.5, 1.0, (40_000, 3)), axis=0)
    pts[:, 2] = np.sin(np.arange(40_000))
    interpolate_cubic(pts[:10], end=end)  # imports, caches
    peaks = []
    for n in (4_000, 40_000):
        tracemalloc.start()
        curve = interpolate_cubic(pts[:n], end=end)
        peaks.append(tracemalloc.get_traced_memory()[1] / n)
        tracemalloc.stop()
        del curve
    # bytes per point: a few dozen doubles, the same at both sizes (no n^2 matrix)
    assert peaks[1] < 400
    assert peaks[1] < 1.2 * peaks[0]


# -- inputs ------------------------------------------------------------------------------
def test_read_only_inputs_unchanged():
    pts = _walk()
    pts.flags.writeable = False
    tan = np.array([[1.0, 0, 0], [0, 1.0, 0]])
    tan.flags.writeable = False
    t = point_parameters(pts)
    t.flags.writeable = False
    before = pts.copy()
    c = interpolate_cubic(pts, parameters=t, end="clamped", tangents=tan)
    np.testing.assert_array_equal(pts, before)
    assert not c.control_points.flags.writeable
    interpolate_cubic(pts[:5], end="periodic")
    np.testing.assert_array_equal(pts, before)


@pytest.mark.parametrize("end, n", [("natural", 1), ("clamped", 1), ("chord", 1),
                                    ("parabolic", 2), ("not-a-knot", 3), ("periodic", 2)])
def test_too_few_points(end, n):
    pts = np.arange(n * 2, dtype=float).reshape(n, 2)
    kw = {"tangents": ([1, 0], [1, 0])} if end == "clamped" else {}
    with pytest.raises(InterpolationError, match=f"needs at least .* got {n}"):
        interpolate_cubic(pts, end=end, **kw)


def test_zero_chords():
    with pytest.raises(InterpolationError, match=r"points\[2\] = points\[1\]"):
        interpolate_cubic([[0, 0], [1, 0], [1, 0], [2, 1]])
    with pytest.raises(InterpolationError, match=r"points\[2\] = points\[1\]"):
        interpolate_cubic([[0, 0], [1, 0], [1, 0], [2, 1]], parameters="uniform")
    with pytest.raises(InterpolationError, match="do not repeat the first"):
        interpolate_cubic([[0, 0], [1, 0], [1, 1], [0, 0]], end="periodic")


def test_non_finite_and_bad_types():
    with pytest.raises(NonFiniteError, match=r"points\[1, 1\] = nan"):
        interpolate_cubic([[0, 0], [1, np.nan], [2, 0]])
    with pytest.raises(NonFiniteError, match="parameters"):
        interpolate_cubic([[0, 0], [1, 1], [2, 0]], parameters=[0, np.inf, 2])
    with pytest.raises(NonFiniteError, match="tangents"):
        interpolate_cubic([[0, 0], [1, 1]], end="clamped", tangents=([np.nan, 0], [1, 0]))
    with pytest.raises(InputTypeError):
        interpolate_cubic([["a", "b"], ["c", "d"]])
    with pytest.raises(DimensionError, match=r"shape \(n, dim\)"):
        interpolate_cubic([0.0, 1.0, 2.0])


def test_bad_tangents():
    pts = [[0, 0], [1, 1], [2, 0]]
    with pytest.raises(TangentError, match="needs tangents"):
        interpolate_cubic(pts, end="clamped")
    with pytest.raises(TangentError, match=r"shape \(2,\)"):
        interpolate_cubic(pts, end="clamped", tangents=([1, 0, 0], [1, 0, 0]))
    with pytest.raises(TangentError, match=r"shape \(2, 2\)"):
        interpolate_cubic(pts, end="clamped", tangents=np.zeros((3, 2)))
    with pytest.raises(TangentError, match="3 entries"):
        interpolate_cubic(pts, end="clamped", tangents=([1, 0], [1, 0], [1, 0]))
    with pytest.raises(TangentError, match="only with end='clamped'"):
        interpolate_cubic(pts, end="natural", tangents=([1, 0], [1, 0]))
    with pytest.raises(TangentError, match=r"tangents\[1\] is None"):
        interpolate_cubic(pts, end="clamped", tangents=([1, 0], None))
    with pytest.raises(TangentError, match=r"tangents\[0\] is given"):
        interpolate_cubic(pts, end=("natural", "clamped"), tangents=([1, 0], [1, 0]))


def test_bad_parameters_and_ends():
    pts = [[0, 0], [1, 1], [2, 0], [3, 1]]
    with pytest.raises(ParameterError, match=r"parameters\[2\] = 1 <= parameters\[1\] = 1"):
        interpolate_cubic(pts, parameters=[0, 1, 1, 2])
    with pytest.raises(ParameterError, match=r"parameters\[1\] = -1 <= parameters\[0\] = 0"):
        interpolate_cubic(pts, parameters=[0, -1, 1, 2])
    with pytest.raises(ParameterError, match="must have 4 values"):
        interpolate_cubic(pts, parameters=[0, 1, 2])
    with pytest.raises(ParameterError, match="must have 5 values"):
        interpolate_cubic(pts, parameters=[0, 1, 2, 3], end="periodic")
    with pytest.raises(ParameterError, match="'arc'"):
        interpolate_cubic(pts, parameters="arc")
    with pytest.raises(InterpolationError, match="'cubic'"):
        interpolate_cubic(pts, end="cubic")
    with pytest.raises(InterpolationError, match="both ends"):
        interpolate_cubic(pts, end=("periodic", "natural"))


# -- magnitudes far from 1 (issue 10) ------------------------------------------------------
@pytest.mark.parametrize("s", [1e-300, 1e-200, 1e200, 1e300])
def test_chord_parameters_at_any_magnitude(s):
    # chord lengths from squares overflowed (NaN curve) or underflowed (false zero chord)
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0], [2.5, 3.0]]) * s
    for end in ("natural", "not-a-knot"):
        c = interpolate_cubic(pts, end=end)
        t = point_parameters(pts)
        assert np.isfinite(c.control_points).all()
        assert np.abs(c(t) - pts).max() <= 1e-14 * s
    ref = interpolate_cubic(pts / s)
    assert np.allclose(interpolate_cubic(pts).control_points / s, ref.control_points,
                       rtol=1e-14, atol=1e-14)


def test_interpolation_is_invariant_under_power_of_two_scaling():
    # parameters (and coordinates) are computed with exact power-of-two scalings:
    # a scaled problem gives the scaled answer bit for bit
    rng = np.random.default_rng(11)
    pts = rng.normal(size=(9, 3))
    t = np.cumsum(rng.uniform(0.1, 2, 9))
    base = interpolate_cubic(pts, parameters=t, end="not-a-knot")
    for e in (-900, -40, 40, 900):
        c = interpolate_cubic(pts, parameters=np.ldexp(t, e), end="not-a-knot")
        assert np.array_equal(c.control_points, base.control_points)
    tans = [rng.normal(size=3), rng.normal(size=3)]
    base = interpolate_cubic(pts, parameters=t, end="clamped", tangents=tans)
    c = interpolate_cubic(pts, parameters=np.ldexp(t, 600), end="clamped",
                          tangents=[np.ldexp(v, -600) for v in tans])
    assert np.array_equal(c.control_points, base.control_points)


def test_periodic_fit_with_steps_whose_products_overflow():
    pts = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
    t = [0.0, 1e160, 2e160, 4e160]
    c = interpolate_cubic(pts, parameters=t, end="periodic")
    assert np.abs(c(t[:3]) - pts).max() <= 1e-14
    # a period so long that the knots one period away round together: refused
    with pytest.raises(ParameterError, match="too long for the knot spacing"):
        interpolate_cubic(pts, parameters=[0, 1e160, 2e160, 1e300], end="periodic")


def test_chord_parameters_that_do_not_grow_in_floating_point():
    # a chord of 1 after 1e17: equal parameters (LinAlgError from LAPACK before)
    with pytest.raises(ParameterError, match="do not increase from points\\[1\\] to points\\[2\\]"):
        interpolate_cubic([[0, 0], [1e17, 0], [1e17, 1], [1e17, 2]])
    c = interpolate_cubic([[0, 0], [1e17, 0], [1e17, 1], [1e17, 2]], parameters="uniform")
    assert np.abs(c([0, 1, 2, 3]) - [[0, 0], [1e17, 0], [1e17, 1], [1e17, 2]]).max() <= 64


def test_coordinates_near_the_float_limit():
    big = 1e308
    pts = np.array([[-big, 0.0], [0.0, big], [big, 0.0], [0.0, -big]])
    c = interpolate_cubic(pts, parameters="uniform")
    assert np.isfinite(c.control_points).all()
    assert np.abs(c([0.0, 1.0, 2.0, 3.0]) - pts).max() <= 1e-15 * big * 4
