"""Evaluation accuracy against exact arithmetic, over the whole float range.

Oracle: :func:`validation.accuracy.exact_local`, the same float data taken as
exact rationals (differenced control points, de Boor, quotient rule in
:class:`fractions.Fraction`).  Bound: ``ULPS`` units of 2^-52 of the
derivative's natural scale (:func:`validation.accuracy.natural_scales`: the
span's k-th differenced control points with their knot factors), the
conditioning of what is measured -- not the curve's size.

Also the regression tests of the evaluation defects found by fuzzing
(``../shared/repro/``): the power-basis losses, NaN above the degree, the
quadratic/overflowing derivative orders, homogeneous overflow of rational
curves, knot gaps just above ``MIN_GAP``.
"""

from __future__ import annotations

import math
import time
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from splinecad import BSplineCurve, knots
from splinecad import strategies as sst
from splinecad.validation.accuracy import EPS, exact_local, natural_scales

#: splinecad's error bound in units of 2^-52 of the natural scale (measured worst: ~2.5,
#: benchmarks/bench_accuracy.py)
ULPS = 8.0


def _error(value: float, exact: Fraction) -> float:
    if not math.isfinite(value):
        return math.inf
    return float(abs(Fraction(value) - exact))


def assert_accurate(curve: BSplineCurve, params: list[tuple[float, str]], n: int = 3,
                    ulps: float = ULPS) -> None:
    """Every D^k (k <= n) at every (u, side) within ``ulps`` of its natural scale."""
    for side in ("right", "left"):
        us = [u for u, s in params if s == side]
        if not us:
            continue
        got = curve.derivatives(np.array(us), n, side=side)  # type: ignore[arg-type]
        pts = curve(np.array(us)) if side == "right" else None
        for j, u in enumerate(us):
            ex = exact_local(curve, u, n, side)
            sc = natural_scales(curve, u, n, side)
            for k in range(n + 1):
                bound = ulps * EPS * sc[k]
                for c in range(curve.dim):
                    e = _error(float(got[j, k, c]), ex[k][c])
                    assert e <= bound, (u, side, k, c, e / (EPS * sc[k]), curve)
                    if k == 0 and pts is not None:
                        e = _error(float(pts[j, c]), ex[0][c])
                        assert e <= bound, (u, "points", c, e / (EPS * sc[0]), curve)


def _params_for(curve: BSplineCurve, data: st.DataObject, count: int = 4
                ) -> list[tuple[float, str]]:
    """Generated parameters: anywhere, at knots from both sides, ulps from span ends."""
    a, b = curve.domain
    k = curve.knots
    at = [float(x) for x in np.unique(k[(k >= a) & (k <= b)])]
    out: list[tuple[float, str]] = []
    for _ in range(count):
        how = data.draw(st.sampled_from(["any", "knot", "near"]), label="where")
        if how == "any":
            u = data.draw(st.floats(a, b), label="u")
            # the seam of a closed curve: u = b from the right is u = a
            out.append((a if curve.is_periodic and u == b else u, "right"))
            continue
        x = data.draw(st.sampled_from(at), label="knot")
        side = data.draw(st.sampled_from(["right", "left"]), label="side")
        if how == "near":
            steps = data.draw(st.integers(1, 4), label="ulps")
            toward = a if side == "left" else b
            for _ in range(steps):
                if x != toward:
                    x = float(np.nextafter(x, toward))
            side = "right" if side == "left" else "left"
        if curve.is_periodic and x == b and side == "right":
            x = a  # the seam read as splinecad reads it
        if curve.is_periodic and x == a and side == "left":
            x = b
        out.append((x, side))
    return out


@st.composite
def extreme_curves(draw: st.DrawFn) -> BSplineCurve:
    """Curves of every kind moved to where evaluation is at risk: short spans next to
    long ones, far from the origin, coordinates / knots scaled by exact powers of two,
    weights far apart."""
    kind = draw(st.sampled_from(["nearly_coincident", "clamped", "unclamped", "repeated"]),
                label="kind")
    rational = draw(st.booleans(), label="rational")
    c = draw(sst.curves(degree=st.integers(1, 8), dim=st.integers(1, 3), rational=rational,
                        kind=kind, generic=True))
    ctrl = np.array(c.control_points)
    kn = np.array(c.knots)
    w = None if c.weights is None else np.array(c.weights)
    move = draw(st.sampled_from(["none", "far", "scale", "knots", "weights", "short"]),
                label="move")
    if move == "far":
        ctrl = ctrl + draw(st.sampled_from([1e5, -3e7, 1e12]), label="offset")
    elif move == "scale":
        ctrl = np.ldexp(ctrl, draw(st.integers(-1020, 1015), label="2^k"))
    elif move == "knots":
        kn = np.ldexp(kn, draw(st.integers(-900, 900), label="2^j"))
    elif move == "weights" and w is not None:
        w = w * 10.0 ** np.where(np.arange(w.size) % 2, 3.0, -3.0)  # ratios of 1e6
        w = np.ldexp(w, draw(st.integers(-1000, 1000), label="weights 2^k"))
    elif move == "short":  # one span 1e-6..1e-12 of the domain next to longer ones
        a, b = c.domain
        dist = np.unique(kn[(kn >= a) & (kn <= b)])
        if dist.size > 2:
            i = draw(st.integers(1, dist.size - 2), label="which")
            h = 10.0 ** -draw(st.integers(6, 12), label="h")
            new = dist[i - 1] + h * (b - a)
            if dist[i - 1] < new < dist[i + 1]:
                kn = np.where(kn == dist[i], new, kn)
    return BSplineCurve(ctrl, kn, c.degree, weights=w)


@given(extreme_curves(), st.data())
def test_derivatives_agree_with_exact_arithmetic(curve: BSplineCurve, data: st.DataObject
                                                 ) -> None:
    params = _params_for(curve, data)
    n = data.draw(st.integers(0, 3), label="n")
    assert_accurate(curve, params, n)


@given(sst.curves(degree=st.integers(1, 8), dim=st.integers(1, 3), rational=True,
                  periodic=st.booleans()), st.data())
def test_closed_and_rational_curves_agree_with_exact_arithmetic(curve: BSplineCurve,
                                                                data: st.DataObject) -> None:
    assert_accurate(curve, _params_for(curve, data), 3)


@given(sst.curves(degree=st.integers(1, 6), dim=st.integers(1, 3), rational=st.booleans()),
       st.data())
def test_derivatives_above_the_degree_are_exact_zeros(curve: BSplineCurve,
                                                      data: st.DataObject) -> None:
    n = curve.degree + data.draw(st.integers(1, 200), label="extra")
    u = np.array([p for p, _ in _params_for(curve, data)])
    d = curve.derivatives(u, n)
    if curve.is_rational:
        # orders above the degree of a NURBS curve are not zero; the ones that fit are finite
        assert not np.isnan(d[:, : curve.degree + 3]).any()
    else:
        assert (d[:, curve.degree + 1:] == 0.0).all()
        assert np.isfinite(d).all()


# -- the fuzzing reproducers (../shared/repro/) as regression tests ---------------------------
def test_power_basis_losses_are_gone() -> None:
    """repro_horner_accuracy: (a) underflow, (b) short span, (c) weights 1e6 apart."""
    c = BSplineCurve([[1e-150], [-3e-150], [2e-150]], [0, 0, 0, 1e150, 1e150, 1e150], 2)
    assert_accurate(c, [(3e149, "right"), (0.0, "right"), (1e150, "left")], 2)
    assert c(3e149)[0] == pytest.approx((0.49 - 3 * 0.42 + 2 * 0.09) * 1e-150, rel=1e-15)

    kn = [0.0] * 6 + [0.00022169971029817326, 0.3398111548971746, 0.48253762200167294, 0.5,
                      0.5000270397492758] + [1.0] * 6
    pts = [[-0.8140190798686648], [-0.5158111957104066], [0.6079836421180274],
           [0.6805631196991955], [-0.2245334914592707], [0.6284474610824535],
           [-0.44571949393571453], [0.4122164446269634], [0.0909132473142289],
           [-0.11980184219467516], [0.3128845523475532]]
    c = BSplineCurve(pts, kn, 5)
    assert_accurate(c, [(kn[6], "left"), (kn[6], "right"), (1e-4, "right")], 5)

    kn = [-613824.5298401953, -613548.2051169192, -613547.4452290691, -613547.4452290691,
          -612719.2309470909, -612442.9062238148]
    w = [4.342951012137247e+05, 8.187815019600725e-02, 1.235440587786392e+02,
         1.864180645759968e+00]
    pts = [[1.4258138053362502e-06], [-1.6627278315572700e-06], [-1.5442006695806976e-06],
           [-1.1367057320703811e-06]]
    c = BSplineCurve(pts, kn, 1, weights=w)
    left = c.derivatives(kn[2], 0, side="left")[0, 0]
    assert abs(left - pts[1][0]) <= 2 * EPS * abs(pts[1][0])  # the control point itself
    assert_accurate(c, [(kn[2], "left"), (kn[2], "right"), (-613547.5, "right")], 1)


def test_orders_above_the_degree_are_zero_not_nan() -> None:
    """repro_derivatives_above_degree_nan: q! (1/h)^q overflowed into 0 * inf."""
    c = BSplineCurve([[0.0], [1.0], [0.5], [2.0]], [0, 0, 0, 0, 1, 1, 1, 1], 3)
    d = c.derivatives(0.5, 171)
    assert (d[4:] == 0.0).all() and np.isfinite(d).all()
    s = BSplineCurve([[0.0], [1.0], [0.5], [2.0]], np.array([0, 0, 0, 0, 1, 1, 1, 1]) * 1e-70, 3)
    d = s.derivatives(5e-71, 5)
    assert (d[4:] == 0.0).all() and np.isfinite(d).all()
    assert_accurate(s, [(5e-71, "right"), (1e-70, "left")], 3)


def test_any_derivative_order_in_linear_time() -> None:
    """repro_derivatives_order_slow_overflowerror: O(n^2) math.comb table, OverflowError at
    n >= 1030.  Orders above the degree cost O(1) each now, rational ones O(p)."""
    c = BSplineCurve([[0.0], [1.0], [0.5], [2.0]], [0, 0, 0, 0, 1, 1, 1, 1], 3)
    r = BSplineCurve([[0.0], [1.0], [0.5], [2.0]], [0, 0, 0, 0, 1, 1, 1, 1], 3,
                     weights=[1.0, 2.0, 0.5, 1.0])
    c.derivatives(0.5, 10)
    r.derivatives(0.5, 10)  # compiled
    for n in (1100, 20000):
        t0 = time.perf_counter()
        d = c.derivatives(0.5, n)
        dr = r.derivatives(0.5, n)
        # generous: a quadratic table at n = 20000 takes minutes, this takes milliseconds
        assert time.perf_counter() - t0 < 30
        assert d.shape == (n + 1, 1) and (d[4:] == 0.0).all()
        assert np.isfinite(dr[:100]).all()
    ex = exact_local(r, 0.5, 12)
    got = r.derivatives(0.5, 12)
    for k in range(13):
        assert abs(got[k, 0] - float(ex[k][0])) <= 1e-12 * max(abs(float(ex[k][0])), 1.0), k


def test_rational_curves_anywhere_in_the_float_range() -> None:
    """repro_rational_homogeneous_overflow: (P - P_o) w overflowed at 1e200 x 1e200."""
    pts = [[1e200, 0.0], [2e200, 1e200], [3e200, 0.0]]
    poly = BSplineCurve(pts, [0, 0, 0, 1, 1, 1], 2)
    for wv in (1e200, 1e-300, 5e-324 * 2**60, 1e300):
        c = BSplineCurve(pts, [0, 0, 0, 1, 1, 1], 2, weights=[wv, wv, wv])
        t = np.linspace(0, 1, 7)
        assert np.isfinite(c.derivatives(t, 2)).all()
        assert np.allclose(c(t), poly(t), rtol=1e-15, atol=0)
        assert_accurate(c, [(0.5, "right"), (0.0, "right"), (1.0, "left")], 2)
    c = BSplineCurve(pts, [0, 0, 0, 1, 1, 1], 2, weights=[1e-300, 1e300, 1e-300])
    assert_accurate(c, [(0.5, "right"), (1e-300, "right"), (1.0, "left")], 2)
    tiny = BSplineCurve(np.array(pts) * 1e-520, [0, 0, 0, 1, 1, 1], 2, weights=[1, 1e6, 1])
    assert_accurate(tiny, [(0.25, "right"), (1.0, "left")], 2)
    huge = BSplineCurve([[1.7e308, -1.7e308], [-1.7e308, 1.7e308], [1.7e308, 0.0]],
                        [0, 0, 0, 1, 1, 1], 2, weights=[1.0, 3.0, 1.0])
    assert np.isfinite(huge(np.linspace(0, 1, 9))).all()
    assert_accurate(huge, [(0.5, "right"), (0.1, "right")], 0)


def test_knot_gaps_just_above_min_gap() -> None:
    """repro_knot_gap_near_min_gap: degree / 2.4e-308 overflowed although C' is finite.

    Decision: ``knots.MIN_GAP`` stays the smallest normal float; evaluation
    divides coordinate differences by knot differences in units of the span's
    own width (never forms ``degree / gap``), so every gap that passes is
    evaluated to full accuracy (derivatives overflow only when their exact
    value does).
    """
    kn = [0.0] * 6 + [2.4064567711706761e-308 * i for i in range(1, 12)]
    pts = [[-2.7344438160138343e-11], [2.4040741396897527e-11], [-1.5946260975022994e-11],
           [1.0523720020533883e-11], [4.3210793420304173e-11], [2.2948750767032263e-11],
           [-4.3369493052564613e-11], [2.0814388011894152e-12], [-1.6058892077495883e-11],
           [-2.5358346783589447e-11], [3.8806725786122562e-11]]
    c = BSplineCurve(pts, kn, 5)
    u = 0.5 * kn[6]
    d1 = c.derivatives(u, 1)[1, 0]
    assert np.isfinite(d1) and d1 == pytest.approx(-6.7e296, rel=0.01)
    assert_accurate(c, [(u, "right"), (1.5 * kn[6], "right"), (kn[6], "left")], 1)
    # gaps of exactly MIN_GAP
    g = knots.MIN_GAP
    c = BSplineCurve([[0.0], [1.0], [3.0]], [0.0, 0.0, 0.0, g, g, g], 2)
    assert_accurate(c, [(0.5 * g, "right"), (g, "left")], 1)


def test_knots_near_the_largest_float() -> None:
    """Knot differences that would overflow: knots and parameters are scaled by 2^-k."""
    c = BSplineCurve([[0.0], [1.0], [3.0], [2.0]], [-1.5e308] * 3 + [0.0] + [1.5e308] * 3, 2)
    u = np.array([-1.4e308, -1e300, 0.0, 7e307, 1.5e308])
    assert np.isfinite(c(u)).all()
    assert_accurate(c, [(float(x), "right") for x in u[:-1]] + [(1.5e308, "left")], 1)
