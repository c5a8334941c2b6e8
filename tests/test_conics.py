"""Exact circles, arcs and ellipses: radius at rounding level, the same poles as OCCT."""

from __future__ import annotations

import math

import numpy as np
import pytest

from splinecad.conics import arc, circle, ellipse
from splinecad.errors import DimensionError, DomainError, SplineError

EPS = float(np.finfo(float).eps)


def _radius_error(c, center, r) -> float:
    a, b = c.domain
    u = np.linspace(a, b, 997)
    # relative to the coordinates' magnitude, which sets their rounding
    scale = r + float(np.linalg.norm(center))
    return float(np.abs(np.linalg.norm(c(u) - center, axis=1) - r).max() / scale)


@pytest.mark.parametrize("normal", [(0, 0, 1), (1, 1, 1), (0, -1, 0), (0.3, -2.0, 0.1)])
def test_circle_and_arcs_are_exact(normal):
    center = np.array([1.0, -2.0, 3.0])
    c = circle(center, 2.5, normal=normal)
    assert c.is_periodic and c.is_rational and c.degree == 2
    assert _radius_error(c, center, 2.5) <= 8 * EPS
    n = np.array(normal, dtype=float) / np.linalg.norm(normal)
    assert np.abs((c.periodic_control_points - center) @ n).max() <= 1e-15 * 5
    for sweep in (0.1, 2.0, 2.7, 4.0, 6.0, 2 * math.pi):
        a = arc(center, 2.5, 0.4, 0.4 + sweep, normal=normal)
        assert a.is_clamped and a.domain == (0.4, 0.4 + sweep)
        assert _radius_error(a, center, 2.5) <= 8 * EPS
        assert a.length() == pytest.approx(2.5 * sweep, rel=1e-14)


def test_arc_turns_counter_clockwise_about_the_normal():
    a = arc([0, 0, 0], 1.0, 0.0, math.pi / 2)
    assert np.allclose(a(a.domain[1]), [0, 1, 0], atol=1e-15)
    b = arc([0, 0, 0], 1.0, 0.0, math.pi / 2, normal=[0, 0, -1])
    assert np.allclose(b(b.domain[1]), [0, -1, 0], atol=1e-15)
    c = arc([0, 0, 0], 1.0, 0.0, math.pi / 2, x_axis=[0, 1, 0])
    assert np.allclose(c(0.0), [0, 1, 0], atol=1e-15)


def test_ellipse_is_exact():
    e = ellipse([0, 0, 1], 3.0, 1.5, normal=[0, 0, 1], x_axis=[1, 1, 0])
    u = np.linspace(0, 2 * np.pi, 1001)
    p = e(u) - [0, 0, 1]
    x = p @ (np.array([1, 1, 0]) / np.sqrt(2))
    y = p @ (np.array([-1, 1, 0]) / np.sqrt(2))
    assert np.abs((x / 3) ** 2 + (y / 1.5) ** 2 - 1).max() <= 2e-15


def test_same_poles_as_occt():
    pytest.importorskip("OCP")
    from splinecad.occ_ops_geometry import occ_arc, occ_circle, occ_ellipse

    kw = dict(normal=[1.0, 2.0, 2.0], x_axis=[1.0, 0.0, 0.0])
    pairs = [(circle([1, 2, 3], 2.0, **kw), occ_circle([1, 2, 3], 2.0, **kw)),
             (ellipse([1, 2, 3], 2.0, 0.5, **kw), occ_ellipse([1, 2, 3], 2.0, 0.5, **kw))]
    for sweep in (1.0, 3.0, 5.0):   # (OCCT moves a negative start angle into [0, 2 pi))
        pairs.append((arc([0, 1], 3.0, 0.5, 0.5 + sweep), occ_arc([0, 1], 3.0, 0.5,
                                                                  0.5 + sweep)))
    for mine, ref in pairs:
        assert mine.dim == ref.dim and mine.is_periodic == ref.is_periodic
        assert np.abs(mine.periodic_control_points - ref.periodic_control_points).max() <= 4e-15
        assert np.abs(mine.periodic_weights - ref.periodic_weights).max() <= 2e-16
        k1 = mine.periodic_knots if mine.is_periodic else mine.knots
        k2 = ref.periodic_knots if ref.is_periodic else ref.knots
        assert np.abs(k1 - k2).max() <= 1e-15


def test_bad_input():
    with pytest.raises(SplineError, match="radius must be > 0"):
        circle([0, 0], 0.0)
    with pytest.raises(DimensionError, match="center"):
        circle([0, 0, 0, 0], 1.0)
    with pytest.raises(DimensionError, match="normal must be"):
        circle([0, 0], 1.0, normal=[1, 0, 0])
    with pytest.raises(SplineError, match="normal must be a non-zero"):
        circle([0, 0, 0], 1.0, normal=[0, 0, 0])
    with pytest.raises(SplineError, match="parallel"):
        circle([0, 0, 0], 1.0, x_axis=[0, 0, 2])
    with pytest.raises(DomainError, match="start_angle < end_angle"):
        arc([0, 0], 1.0, 1.0, 0.5)
    with pytest.raises(DomainError, match="sweep"):
        arc([0, 0], 1.0, 0.0, 7.0)
    with pytest.raises(SplineError, match="exceeds major_radius"):
        ellipse([0, 0], 1.0, 2.0)
