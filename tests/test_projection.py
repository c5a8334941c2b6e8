"""closest_point: the global minimum, never above any sampled point, vs OCCT."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from splinecad import BSplineCurve, knots
from splinecad import strategies as sst
from splinecad.conics import circle
from splinecad.errors import DimensionError, NonFiniteError


def test_shapes_and_known_answers():
    c = circle([0, 0, 0], 2.0)
    u, p, d = c.closest_point([[3.0, 0.0, 4.0], [0.0, -5.0, 0.0]])
    assert u.shape == (2,) and p.shape == (2, 3) and d.shape == (2,)
    assert np.allclose(p, [[2, 0, 0], [0, -2, 0]], atol=1e-14)
    assert np.allclose(d, [np.hypot(1, 4), 3.0], rtol=1e-14)
    u, p, d = c.closest_point(np.zeros((2, 2, 3)) + [3.0, 0, 0])
    assert u.shape == (2, 2) and p.shape == (2, 2, 3)
    # end points count although the distance is not orthogonal there
    line = BSplineCurve([[0.0, 0.0], [1.0, 0.0]], [0, 0, 1, 1], 1)
    u, p, d = line.closest_point([5.0, 1.0])
    assert float(u) == 1.0 and float(d) == pytest.approx(np.hypot(4, 1), rel=1e-15)


def test_global_minimum_on_a_wiggly_curve_where_occt_is_not():
    pytest.importorskip("OCP")
    from splinecad.occ_ops_geometry import occ_closest_point

    rng = np.random.default_rng(2)
    c = BSplineCurve(rng.uniform(-1, 1, (30, 3)), knots.clamped_uniform(30, 3), 3,
                     weights=rng.uniform(0.5, 2, 30))
    q = rng.uniform(-1.2, 1.2, (300, 3))
    u, p, d = c.closest_point(q)
    ou, op, od = occ_closest_point(c, q)
    assert np.all(d <= od + 1e-14)
    assert np.nanmax(od - d) > 1e-3   # OCCT returns a local minimum for some points
    dense = c(np.linspace(0, 1, 30001))
    dd = np.sqrt(((q[:, None, :] - dense[None]) ** 2).sum(-1)).min(1)
    assert np.all(d <= dd + 1e-15)
    # stationarity where the minimum is inside
    inner = (u > 0) & (u < 1)
    der = c.derivatives(u[inner], 1)
    f = np.einsum("ij,ij->i", der[:, 1], der[:, 0] - q[inner])
    assert np.abs(f).max() <= 1e-12 * np.linalg.norm(der[:, 1], axis=1).max()


def test_bad_input():
    c = circle([0, 0], 1.0)
    with pytest.raises(DimensionError, match=r"shape \(\.\.\., 2\)"):
        c.closest_point([1.0, 2.0, 3.0])
    with pytest.raises(NonFiniteError):
        c.closest_point([np.nan, 0.0])
    q = np.array([[2.0, 0.0]])
    q.flags.writeable = False
    c.closest_point(q)
    assert q.tolist() == [[2.0, 0.0]]


@given(sst.curves(degree=st.integers(1, 5), dim=3, rational=st.booleans(),
                  periodic=st.booleans()),
       st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3)),
                min_size=1, max_size=4),
       st.lists(st.floats(0, 1), min_size=1, max_size=20))
@settings(deadline=None)
def test_never_farther_than_any_sampled_point(c: BSplineCurve, pts, fracs):
    a, b = c.domain
    q = np.array(pts, dtype=float) * max(c.size, 1e-3)
    u, p, d = c.closest_point(q)
    assert np.all((u >= a) & (u <= b))
    assert np.allclose(np.linalg.norm(p - q, axis=-1), d)
    s = c(a + np.array(fracs) * (b - a))
    ds = np.linalg.norm(q[:, None, :] - s[None], axis=-1).min(axis=1)
    tol = 1e-12 * max(c.size, float(np.abs(c.control_points).max()), float(np.abs(q).max()))
    assert np.all(d <= ds + tol)
