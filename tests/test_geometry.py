"""Tangent, curvature, torsion and frames: exact arithmetic, OCCT, limits, properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from splinecad import BSplineCurve, knots
from splinecad import strategies as sst
from splinecad.conics import circle, ellipse
from splinecad.errors import DimensionError, DomainError, SplineError
from splinecad.validation.checks.exact import exact_derivatives


def exact_props(c: BSplineCurve, u: float) -> tuple[np.ndarray, float, float]:
    """Tangent, curvature, torsion from derivatives computed in rational arithmetic."""
    d = exact_derivatives(c, u, 3)
    d1, d2, d3 = (np.append(d[i], [0.0] * (3 - c.dim)) for i in (1, 2, 3))
    x = np.cross(d1, d2)
    kappa = float(np.linalg.norm(x) / np.linalg.norm(d1) ** 3)
    tau = float(np.dot(x, d3) / np.dot(x, x))
    return d1[: c.dim] / np.linalg.norm(d1), kappa, tau


@pytest.mark.parametrize("rational", [False, True])
@pytest.mark.parametrize("degree", [2, 3, 5])
def test_agrees_with_exact_arithmetic(degree: int, rational: bool):
    rng = np.random.default_rng(10 * degree + rational)
    n = degree + 5
    c = BSplineCurve(rng.uniform(-1, 1, (n, 3)), knots.clamped_uniform(n, degree), degree,
                     weights=rng.uniform(0.5, 2, n) if rational else None)
    u = rng.uniform(0, 1, 8)
    T, k, tau = c.tangent(u), c.curvature(u), c.torsion(u)
    for i, x in enumerate(u):
        te, ke, taue = exact_props(c, float(x))
        assert np.abs(T[i] - te).max() <= 1e-13
        assert abs(k[i] - ke) <= 1e-12 * ke
        assert abs(tau[i] - taue) <= 1e-10 * max(abs(taue), 1.0)


def test_circle_ellipse_known_values():
    c = circle([1, 2, 3], 2.0, normal=[0, 1, 1])
    u = np.linspace(0, 6, 11)
    assert np.abs(c.curvature(u) - 0.5).max() <= 1e-14
    assert np.abs(c.torsion(u)).max() <= 1e-13
    e = ellipse([0, 0], 3.0, 1.0)
    # at the end of the major axis the curvature is a / b^2, at the minor b / a^2
    assert e.curvature(0.0) == pytest.approx(3.0, rel=1e-13)
    t90 = e.parameter_at_length(e.length() / 4)
    assert e.curvature(t90) == pytest.approx(1 / 9, rel=1e-10)


def test_cusp_limits():
    cusp = BSplineCurve([[0, 0], [1, 0], [0, 0], [0, 0]], [0] * 4 + [1] * 4, 3)
    assert cusp.tangent(1 / 3).tolist() == [-1.0, 0.0]
    assert cusp.tangent(1 / 3, side="left").tolist() == [1.0, 0.0]
    assert cusp.curvature(1 / 3) == 0.0   # a straight line folded on itself
    # the semicubical parabola (t^2, t^3): C' = 0, C'' and C''' independent: k -> inf
    semi = BSplineCurve([[0, 0], [0, 0], [1 / 3, 0], [1, 1]], [0] * 4 + [1] * 4, 3)
    assert semi.curvature(0.0) == math.inf
    # (t^2, t^4): m = 2k gives the finite limit 2 (k!)^2/m! |C''''|/|C''|^2 = 2 * 4/24 * 24/4
    quartic = BSplineCurve(_power_to_bezier([[0, 0], [0, 0], [1, 0], [0, 0], [0, 1]]),
                           [0] * 5 + [1] * 5, 4)
    assert quartic.curvature(0.0) == pytest.approx(2.0, rel=1e-12)
    assert quartic.curvature(1e-7) == pytest.approx(2.0, rel=1e-6)   # the limit is continuous


def _power_to_bezier(coef: list[list[float]]) -> np.ndarray:
    """Bezier control points of sum_j coef[j] t^j on [0, 1]."""
    p = len(coef) - 1
    a = np.array(coef, dtype=float)
    return np.array([sum(math.comb(i, j) / math.comb(p, j) * a[j] for j in range(i + 1))
                     for i in range(p + 1)])


def test_frames_are_orthonormal_and_rmf_minimizes_rotation():
    helix = BSplineCurve([[1, 0, 0], [1, 1, 0.3], [-1, 1, 0.6], [-1, -1, 0.9], [1, -1, 1.2]],
                         knots.clamped_uniform(5, 3), 3)
    u = np.linspace(0, 1, 50)
    for kind in ("frenet", "rmf"):
        T, N, B = helix.frame(u, kind=kind)  # type: ignore[arg-type]
        for x, y in ((T, N), (T, B), (N, B)):
            assert np.abs(np.einsum("ij,ij->i", x, y)).max() <= 1e-12
        for x in (T, N, B):
            assert np.abs(np.linalg.norm(x, axis=1) - 1).max() <= 1e-12
    # rotation minimizing: dN/ds has no component along B (angular velocity has no T part)
    fine = np.linspace(0, 1, 3000)
    T, N, B = helix.frame(fine, kind="rmf")
    dn = np.gradient(N, fine, axis=0)   # finite differences: O(h^2) = 4e-6 here
    assert np.abs(np.einsum("ij,ij->i", dn, B)[2:-2]).max() <= 1e-5
    # the propagation does not depend on which parameters are asked for
    assert np.abs(helix.frame(fine[::100], kind="rmf")[1] - N[::100]).max() <= 1e-6
    T, N, B = helix.frame(u)
    dn = np.gradient(N, u, axis=0)
    assert np.abs(np.einsum("ij,ij->i", dn, B)[2:-2]).max() > 0.1


def test_frenet_serret():
    rng = np.random.default_rng(4)
    c = BSplineCurve(rng.uniform(-1, 1, (8, 3)), knots.clamped_uniform(8, 4), 4,
                     weights=rng.uniform(0.5, 2, 8))
    u = np.linspace(0.05, 0.95, 9)
    h = 1e-6
    speed = np.linalg.norm(c.derivatives(u, 1)[:, 1], axis=1)
    T, N, B = c.frame(u)
    dT = (c.tangent(u + h) - c.tangent(u - h)) / (2 * h) / speed[:, None]
    dB = (c.frame(u + h)[2] - c.frame(u - h)[2]) / (2 * h) / speed[:, None]
    assert np.abs(dT - c.curvature(u)[:, None] * N).max() <= 1e-6
    assert np.abs(dB + c.torsion(u)[:, None] * N).max() <= 1e-6


def test_occt_local_properties_agree():
    pytest.importorskip("OCP")
    from splinecad.occ_ops_geometry import occ_local_properties

    rng = np.random.default_rng(5)
    c = BSplineCurve(rng.uniform(-1, 1, (9, 3)), knots.clamped_uniform(9, 3), 3,
                     weights=rng.uniform(0.5, 2, 9))
    u = rng.uniform(0, 1, 20)
    T, k, N = occ_local_properties(c, u)
    assert np.abs(T - c.tangent(u)).max() <= 1e-13
    assert np.abs(k - c.curvature(u)).max() <= 1e-12 * np.abs(k).max()
    assert np.abs(N - c.frame(u)[1]).max() <= 1e-12


def test_plane_curves_and_bad_input():
    c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2)
    assert c.torsion([0.2, 0.5]).tolist() == [0.0, 0.0]
    T, N, B = c.frame(0.5)
    assert T.tolist() == [1.0, 0.0, 0.0] and N.tolist() == [0.0, -1.0, 0.0]
    assert B.tolist() == [0.0, 0.0, -1.0]
    with pytest.raises(DomainError):
        c.tangent(1.5)
    with pytest.raises(SplineError, match="side"):
        c.curvature(0.5, side="middle")  # type: ignore[arg-type]
    with pytest.raises(SplineError, match="kind"):
        c.frame(0.5, kind="bishop")  # type: ignore[arg-type]
    with pytest.raises(SplineError, match="parallel"):
        c.frame(0.5, kind="rmf", initial_normal=[2, 2, 0])
    c4 = BSplineCurve(np.eye(4), [0] * 4 + [1] * 4, 3)
    with pytest.raises(DimensionError, match="dim 4"):
        c4.torsion(0.5)
    assert c4.curvature(0.5) > 0  # curvature is defined in any dimension


@given(sst.curves_and_parameters(sst.curves(degree=st.integers(2, 5), dim=3,
                                            rational=st.booleans()), count=4))
@settings(deadline=None)
def test_properties_are_invariant_under_rigid_motions(cu):
    c, u = cu
    rot = np.array([[0.0, -1.0, 0.0], [0.6, 0.0, -0.8], [0.8, 0.0, 0.6]])
    moved = c.transformed(np.hstack([rot, [[1.0], [-2.0], [3.0]]]))
    k0, k1 = c.curvature(u), moved.curvature(u)
    fin = np.isfinite(k0) & (k0 < 1e6)
    assert np.allclose(k0[fin], k1[fin], rtol=1e-7, atol=1e-9)
    assert np.allclose(c.tangent(u) @ rot.T, moved.tangent(u), atol=1e-7)
    assert np.abs(np.linalg.norm(c.tangent(u), axis=-1)[np.linalg.norm(
        c.derivatives(u, 1)[:, 1], axis=-1) > 1e-9] - 1).max(initial=0.0) <= 1e-12


def test_curvature_comb_pictures():
    from splinecad.plot import plot_curvature_comb

    c3 = BSplineCurve([[1, 0, 0], [1, 1, 0.3], [-1, 1, 0.6], [-1, 0, 1]], [0] * 4 + [1] * 4, 3)
    assert plot_curvature_comb(c3, teeth=30)[:4] == b"\x89PNG"
    assert plot_curvature_comb(circle([0, 0], 1.0), scale=0.5)[:4] == b"\x89PNG"
    with pytest.raises(DimensionError, match="dim 4"):
        plot_curvature_comb(BSplineCurve(np.eye(4), [0] * 4 + [1] * 4, 3))
    with pytest.raises(SplineError, match="teeth"):
        plot_curvature_comb(c3, teeth=1)
