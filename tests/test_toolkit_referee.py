"""The toolkit checks' referees and bounds: the Gauss-Kronrod rule, the length referee,
and checks that fail on a real error (and pass without it)."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from splinecad import BSplineCurve, knots
from splinecad.validation import quadrature as gk


def _legendre(n: int) -> list[Fraction]:
    """P_n's monomial coefficients, exactly (Bonnet's recursion)."""
    p0, p1 = [Fraction(1)], [Fraction(0), Fraction(1)]
    for k in range(1, n):
        x_p1 = [Fraction(0)] + p1
        nxt = [((2 * k + 1) * (x_p1[i] if i < len(x_p1) else 0)
                - k * (p0[i] if i < len(p0) else 0)) / (k + 1) for i in range(k + 2)]
        p0, p1 = p1, nxt
    return p1


def _moment(k: int) -> Fraction:
    return Fraction(0) if k % 2 else Fraction(2, k + 1)


def _kronrod_15() -> tuple[list, list, list]:
    """Nodes >= 0, Kronrod and Gauss weights of the 7/15 pair, from their definition.

    The 8 Kronrod nodes are the zeros of the Stieltjes polynomial E_8 (monic, even,
    orthogonal to x^k P_7 for k < 8); the weights make the 15-point rule exact to
    degree 14 (interpolatory), the Gauss ones the 7-point rule to degree 6.
    """
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 40

    def mul(a: list[Fraction], b: list[Fraction]) -> list[Fraction]:
        out = [Fraction(0)] * (len(a) + len(b) - 1)
        for i, x in enumerate(a):
            for j, y in enumerate(b):
                out[i + j] += x * y
        return out

    def integral(c: list[Fraction]) -> Fraction:
        return sum((ci * _moment(i) for i, ci in enumerate(c)), Fraction(0))

    p7 = _legendre(7)
    basis = [[Fraction(0)] * k + [Fraction(1)] for k in (0, 2, 4, 6)]
    x8 = [Fraction(0)] * 8 + [Fraction(1)]
    rows, rhs = [], []
    for k in (1, 3, 5, 7):
        xk = [Fraction(0)] * k + [Fraction(1)]
        rows.append([integral(mul(mul(b, p7), xk)) for b in basis])
        rhs.append(-integral(mul(mul(x8, p7), xk)))

    def mpf(x: Fraction):
        return mp.mpf(x.numerator) / x.denominator
    coef = mp.lu_solve(mp.matrix([[mpf(x) for x in r] for r in rows]),
                       mp.matrix([mpf(x) for x in rhs]))
    e8 = [coef[0], 0, coef[1], 0, coef[2], 0, coef[3], 0, 1]
    kron = [r.real for r in mp.polyroots(e8[::-1], maxsteps=200, extraprec=200)]
    gauss = [r.real for r in mp.polyroots([mpf(c) for c in p7[::-1]], maxsteps=200,
                                          extraprec=200)]
    nodes = sorted(kron + gauss)
    w = mp.lu_solve(mp.matrix([[x ** k for x in nodes] for k in range(15)]),
                    mp.matrix([mpf(_moment(k)) for k in range(15)]))
    gs = sorted(gauss)
    wg = mp.lu_solve(mp.matrix([[x ** k for x in gs] for k in range(7)]),
                     mp.matrix([mpf(_moment(k)) for k in range(7)]))
    return nodes[7:], list(w)[7:], list(wg)[3:]


def test_kronrod_table_matches_its_definition():
    nodes, wk, wg = _kronrod_15()
    # the table lists the half interval outermost first
    assert np.abs(np.array([float(x) for x in nodes[::-1]]) - gk.XK).max() <= 1e-16
    assert np.abs(np.array([float(x) for x in wk[::-1]]) - gk.WK).max() <= 1e-16
    assert np.abs(np.array([float(x) for x in wg[::-1]]) - gk.WG).max() <= 1e-16


@pytest.mark.parametrize("k", range(0, 24))
def test_rules_are_exact_to_their_degrees(k: int):
    exact = 0.0 if k % 2 else 2.0 / (k + 1)
    assert abs(gk.WEIGHTS_K @ gk.NODES ** k - exact) <= 4e-16
    if k <= 13:
        assert abs(gk.WEIGHTS_G @ gk.NODES ** k - exact) <= 4e-16


def test_cusp_bezier_of_the_issue():
    c = BSplineCurve([[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 0, 0]], [0] * 4 + [1] * 4, 3)
    q = gk.gk_length(c, 0.0, 1.0)
    assert abs(q.value - 8 / 9) <= q.error < 1e-13 * q.value


def _mp_length(c: BSplineCurve, x: float, y: float) -> float:
    """The length of a non-rational span by mpmath (de Boor at 40 digits, exact data)."""
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 40
    p = c.degree
    kn = [mp.mpf(float(v)) for v in c.knots]
    cp = [[mp.mpf(float(v)) for v in row] for row in np.asarray(c.control_points)]
    s = int(np.searchsorted(c.knots, x, side="right")) - 1

    def point(u, i):
        d = [cp[j + s - p][i] for j in range(p + 1)]
        for r in range(1, p + 1):
            for j in range(p, r - 1, -1):
                a = (u - kn[j + s - p]) / (kn[j + 1 + s - r] - kn[j + s - p])
                d[j] = (1 - a) * d[j - 1] + a * d[j]
        return d[p]

    def speed(u):
        return mp.sqrt(sum(mp.diff(lambda t, i=i: point(t, i), u) ** 2 for i in range(c.dim)))
    return float(mp.quad(speed, [mp.mpf(float(x)), mp.mpf(float(y))]))


def test_narrow_span_far_from_zero_is_integrated_in_its_own_parameter():
    # a 3e-9-wide span at u = 2.9: nodes placed at rounded u would only resolve
    # ulp(u) / width ~ 1e-7 of it; in the span's own parameter it is exact to rounding
    knots = [0, 0, 0, 0, 1.3, 2.9, 2.9 + 3e-9, 4.0, 4.0, 4.0, 4.0]
    rng = np.random.default_rng(3)
    c = BSplineCurve(rng.normal(size=(7, 3)), knots, 3)
    x, y = 2.9, 2.9 + 3e-9
    q = gk.gk_length(c, x, y)
    ref = _mp_length(c, x, y)
    assert abs(q.value - ref) <= q.error
    assert abs(q.value - ref) <= 1e-13 * ref


def test_rational_quarter_circle():
    h = np.sqrt(0.5)
    c = BSplineCurve([[1, 0], [1, 1], [0, 1]], [0, 0, 0, 1, 1, 1], 2, weights=[1, h, 1])
    q = gk.gk_length(c, 0.0, 1.0)
    assert abs(q.value - np.pi / 2) <= q.error < 1e-13 * q.value


@pytest.mark.occt
def test_length_check_fails_on_a_real_error(monkeypatch):
    pytest.importorskip("OCP")
    from splinecad.validation.cases import make_case
    from splinecad.validation.checks import toolkit
    from splinecad.validation.checks.base import Context

    ctx = Context(make_case("bezier/0", 0))
    ok = toolkit.length(ctx)
    assert ok.status == "pass", ok.detail
    real = BSplineCurve.length

    def off(self, *a, **kw):   # 1e-11 relative: above the 1e-13 promise, below old slack
        return real(self, *a, **kw) * (1 + 1e-11)
    monkeypatch.setattr(BSplineCurve, "length", off)
    bad = toolkit.length(Context(make_case("bezier/0", 0)))
    assert bad.status == "fail", bad.detail


@pytest.mark.occt
def test_geometry_check_fails_on_a_tilted_tangent(monkeypatch):
    pytest.importorskip("OCP")
    from splinecad.validation.cases import make_case
    from splinecad.validation.checks import toolkit
    from splinecad.validation.checks.base import Context

    ok = toolkit.geometry(Context(make_case("uniform/1", 0)))
    assert ok.status == "pass", ok.detail
    real = BSplineCurve.tangent

    def tilted(self, u):
        t = np.asarray(real(self, u))
        out = t.copy()
        out[..., 0] += 1e-11
        return out / np.linalg.norm(out, axis=-1, keepdims=True)
    monkeypatch.setattr(BSplineCurve, "tangent", tilted)
    bad = toolkit.geometry(Context(make_case("uniform/1", 0)))
    assert bad.status == "fail", bad.detail


def test_length_is_translation_invariant_far_from_the_origin():
    # the length referee found splinecad.length 1.1e-12 relative off at |P| ~ 6e5 (battery
    # seed 0 offset/4, offset/9: |C'| rounded on the coordinates' scale); fixed on main
    rng = np.random.default_rng(4)
    # coordinates on a 2^-20 grid, shifted by 2^19: the shifted copy is exact
    pts = np.round(rng.normal(size=(9, 3)) * 2.0 ** 20) / 2.0 ** 20
    knots = [0.0] * 6 + [0.3, 0.55, 0.8] + [1.0] * 6
    near = BSplineCurve(pts, knots, 5)
    far = BSplineCurve(pts + 2.0 ** 19, knots, 5)
    ref = gk.gk_length(near, 0.0, 1.0)
    assert gk.gk_length(far, 0.0, 1.0).value == pytest.approx(ref.value, rel=1e-15)
    assert abs(float(far.length()) - ref.value) <= 1e-13 * ref.value


def test_exact_length_referee():
    import math

    from splinecad import conics
    from splinecad.validation.quadrature import exact_length

    arc = conics.arc((0.0, 0.0), 2.0, 0.0, math.pi / 2)
    value, err = exact_length(arc, *arc.domain)
    assert abs(value - math.pi) <= 4e-16 * math.pi and err < 1e-20
    # at a cusp inside a span (|C'| has a kink) mpmath's estimate says not to trust it
    cusp = BSplineCurve([[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 0, 0]],
                        knots.clamped_uniform(4, 3), 3)
    value, err = exact_length(cusp, 0.0, 1.0)
    assert abs(value - 8 / 9) > 1e-12 and err > 1e-12


def test_length_check_lets_exact_arithmetic_overrule_the_referee():
    # seed 4 close-knots/1: the Gauss-Kronrod referee is 1.7e-11 of the length off
    # (beyond its own 1.1e-12 bound) where splinecad is within 2.5e-16 of mpmath: a false
    # FAIL of `validate --seed 4` until exact arithmetic decided; seed 11 close-knots/0 the
    # same (referee 8.0e-12 L off, splinecad 1.3e-14 L)
    pytest.importorskip("OCP")
    from splinecad.validation.cases import make_case
    from splinecad.validation.checks import toolkit
    from splinecad.validation.checks.base import Context

    for name, seed in (("close-knots/1", 4), ("close-knots/0", 11)):
        res = toolkit.length(Context(make_case(name, seed)))
        assert res.status == "pass", (name, seed, res.detail)
        assert "exact arithmetic decides" in res.detail
