"""The OCCT bridge: exact round trips and agreement with OCCT's evaluator.

Oracle: OpenCASCADE's ``Geom_BSplineCurve`` (D0..D3, DN, LocalDN) through OCP.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from splinecad import BSplineCurve, knots
from splinecad.errors import (
    DimensionError,
    DomainError,
    InputTypeError,
    InterpolationError,
    NonFiniteError,
    OCCTError,
    OCCTLimitError,
    ParameterError,
    SplineError,
    TangentError,
)
from splinecad.validation.tolerance import derivative_bounds

pytest.importorskip("OCP")
from splinecad import occ  # noqa: E402

KINDS = ("uniform", "nonuniform", "clamped", "unclamped", "repeated", "periodic")


@st.composite
def curves(draw: st.DrawFn, kind: str | None = None, max_degree: int = 25,
           rational: bool | None = None) -> BSplineCurve:
    """Random curves of every kind: the bridge must carry all of them."""
    kind = kind or draw(st.sampled_from(KINDS))
    p = draw(st.integers(1, max_degree))
    dim = draw(st.sampled_from([2, 3]))
    rat = draw(st.booleans()) if rational is None else rational
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if kind == "periodic":
        k = int(rng.integers(p + 1, p + 6))  # distinct knots incl. both seam copies
        mults = rng.integers(1, p + 1, size=k)
        mults[-1] = mults[0]
        n = int(mults.sum() - mults[0])
        if n < p + 1:
            mults[1:-1] = p
            n = int(mults.sum() - mults[0])
        values = np.cumsum(rng.uniform(0.2, 2.0, size=k)) - 1.0
        tau = np.repeat(values, mults)
        n = tau.size - int(mults[0])
        if n < p + 1:  # very low counts: fall back to simple knots
            tau = np.arange(p + 2, dtype=float)
            n = p + 1
        pts = rng.uniform(-10, 10, size=(n, dim))
        w = rng.uniform(0.5, 2.0, size=n) if rat else None
        return BSplineCurve.closed(pts, p, knots=tau, weights=w)
    n = int(rng.integers(p + 1, p + 8))
    m = n + p + 1
    if kind == "uniform":
        kv = np.arange(m, dtype=float) * float(rng.uniform(0.1, 3)) - 1.0
    elif kind == "clamped":
        kv = knots.clamped_uniform(n, p, (float(rng.uniform(-5, 0)), float(rng.uniform(1, 5))))
    elif kind == "unclamped" or kind == "nonuniform":
        kv = np.cumsum(rng.uniform(0.1, 2.0, size=m))
        if kind == "nonuniform":  # clamped ends, non-uniform interior
            kv[: p + 1] = kv[p]
            kv[n:] = kv[n]
    else:  # repeated interior knots up to multiplicity p
        inner = int(rng.integers(1, 6))
        distinct = np.cumsum(rng.uniform(0.2, 2.0, size=inner + 2))
        mults = np.concatenate([[p + 1], rng.integers(1, p + 1, size=inner), [p + 1]])
        kv = np.repeat(distinct, mults)
        n = kv.size - p - 1
    pts = rng.uniform(-10, 10, size=(n, dim))
    w = rng.uniform(0.5, 2.0, size=n) if rat else None
    return BSplineCurve(pts, kv, p, weights=w)


def _params(c: BSplineCurve, rng: np.random.Generator) -> np.ndarray:
    a, b = c.domain
    k = c.knots
    at_knots = np.unique(k[(k >= a) & (k <= b)])
    return np.concatenate([[a, b], at_knots, rng.uniform(a, b, size=8)])


def derivative_scales(c: BSplineCurve, nd: int) -> list[float]:
    """Magnitude scale of each derivative 0..nd, from the derivative control polygons.

    With ``A = w P`` and ``w`` the homogeneous numerator and denominator,
    ``C^(k) = (A^(k) - sum_i binom(k, i) w^(i) C^(k-i)) / w``; bounding each
    term by the largest control point of the derivative curves of A and w
    gives the scale S_k that rounding errors are proportional to.
    (For a non-rational curve S_k is the largest k-th derivative control point.)
    """
    from math import comb

    w = np.ones(c.n_control) if c.weights is None else np.asarray(c.weights)
    cp = np.hstack([c.control_points * w[:, None], w[:, None]])
    kv = np.asarray(c.knots)
    a_max, w_max = [], []
    for k in range(nd + 1):
        q = c.degree - k
        a_max.append(float(np.linalg.norm(cp[:, :-1], axis=1).max()) if cp.size else 0.0)
        w_max.append(float(np.abs(cp[:, -1]).max()) if cp.size else 0.0)
        if q <= 0 or not cp.size:
            cp = np.zeros((0, cp.shape[1]))
            continue
        den = kv[q + 1: q + cp.shape[0]] - kv[1: cp.shape[0]]
        diff = np.diff(cp, axis=0)
        safe = np.where(den > 0, den, 1.0)
        cp = np.where(den[:, None] > 0, q * diff / safe[:, None], 0.0)
        kv = kv[1:-1]
    wmin = float(w.min())
    scales: list[float] = []
    for k in range(nd + 1):
        s = a_max[k] + sum(comb(k, i) * w_max[i] * scales[k - i] for i in range(1, k + 1))
        scales.append(s / wmin)
    scales[0] = max(scales[0], c.size)
    return [max(x, c.size) for x in scales]


def exact_derivatives(c: BSplineCurve, u: float, nd: int, side: str = "right") -> np.ndarray:
    """Derivatives 0..nd at one parameter in 60-digit arithmetic (the third oracle).

    Derivative control points of the homogeneous curve (the seed's derivative
    formula), de Boor's algorithm on each, then the quotient rule, all in
    :mod:`decimal` with 60 significant digits (inputs converted exactly);
    rounded once at the end.
    """
    import decimal
    from math import comb

    decimal.getcontext().prec = 60
    F = decimal.Decimal

    p = c.degree
    w = [F(1)] * c.n_control if c.weights is None else [F(x) for x in c.weights]
    pts = [[F(x) * wi for x in row] + [wi] for row, wi in zip(c.control_points.tolist(), w,
                                                             strict=True)]
    kv = [F(x) for x in c.knots.tolist()]
    x = F(u)
    a, b = c.domain
    if c.is_periodic and side == "right" and u == b:
        x = F(a)  # the seam: u = b is u = a
    left = side == "left" or (u == b and not c.is_periodic)
    hom: list[list[F]] = []
    for k in range(nd + 1):
        q = p - k
        if q < 0:
            hom.append([F(0)] * (c.dim + 1))
            continue
        n = len(pts)
        if left:
            s = min(i for i in range(q, n) if kv[i + 1] >= x)
        else:
            s = max(i for i in range(q, n) if kv[i] <= x)
        d = [row[:] for row in pts[s - q: s + 1]]
        for r in range(1, q + 1):
            for j in range(q, r - 1, -1):
                alpha = (x - kv[j + s - q]) / (kv[j + 1 + s - r] - kv[j + s - q])
                d[j] = [(1 - alpha) * lo + alpha * hi for lo, hi in zip(d[j - 1], d[j],
                                                                          strict=True)]
        hom.append(d[q])
        if q > 0:
            pts = [[q * (hi - lo) / (kv[i + q + 1] - kv[i + 1]) if kv[i + q + 1] > kv[i + 1]
                    else F(0) for lo, hi in zip(pts[i], pts[i + 1], strict=True)]
                   for i in range(n - 1)]
            kv = kv[1:-1]
    out: list[list[F]] = []
    for k in range(nd + 1):
        num = hom[k][:-1]
        for i in range(1, k + 1):
            num = [v - comb(k, i) * hom[i][-1] * o for v, o in zip(num, out[k - i], strict=True)]
        out.append([v / hom[0][-1] for v in num])
    return np.array([[float(v) for v in row] for row in out])


#: Where OCCT and splinecad differ by more than 1e-12 * scale, 60-digit arithmetic decides
#: (OCCT's cached power-basis evaluation loses up to ~1e-7 relative at degrees near 25);
#: OCCT's own error must still stay below this: a wrong bridge gives O(1) errors.
OCCT_WORST = 1e-5


def _check_agreement(c: BSplineCurve, t: np.ndarray, side: str = "right", nd: int = 3,
                     orders: tuple[int, ...] | None = None) -> None:
    ours = c.derivatives(t, nd, side=side)  # type: ignore[arg-type]
    theirs = occ.occ_derivatives(c, t, nd, side=side)  # type: ignore[arg-type]
    assert ours.shape == theirs.shape == t.shape + (nd + 1, c.dim)
    keep = list(range(nd + 1)) if orders is None else list(orders)
    ours, theirs = ours[:, keep], theirs[:, keep]
    scales = np.array(derivative_scales(c, nd))[keep]
    # condition-aware bounds (validation.tolerance): where the two differ beyond them,
    # exact arithmetic at the three worst parameters decides
    bound = derivative_bounds(c, t, nd, side)[:, keep]  # type: ignore[arg-type]
    diff = np.linalg.norm(ours - theirs, axis=-1)
    ratio = diff / np.where(bound > 0, bound, np.inf)
    bad = np.flatnonzero((ratio > 1).any(axis=1))
    worst = bad[np.argsort(ratio[bad].max(axis=1))[-3:]]  # the three worst decide
    for j in worst:
        exact = exact_derivatives(c, float(t[j]), nd, side)[keep]
        mine = np.linalg.norm(ours[j] - exact, axis=-1)
        occt = np.abs(theirs[j] - exact).max(axis=-1) / scales
        assert (mine <= bound[j]).all(), (t[j], mine, bound[j], occt, c)
        assert (occt <= OCCT_WORST).all(), (t[j], mine, occt, c)


# -- exact round trips --------------------------------------------------------------------
@given(curves())
def test_round_trip_is_bit_exact(c: BSplineCurve) -> None:
    back = occ.from_occ(occ.to_occ(c), dim=c.dim)
    assert back == c
    assert back.is_periodic == c.is_periodic
    if c.is_periodic:
        assert back.periodic_knots is not None and c.periodic_knots is not None
        assert back.periodic_knots.tobytes() == c.periodic_knots.tobytes()
    if c.dim == 2:
        assert occ.from_occ(occ.to_occ2d(c)) == c


@given(curves(max_degree=6))
def test_round_trip_through_an_edge(c: BSplineCurve) -> None:
    edge = occ.to_edge(c)
    assert occ.from_occ(edge, dim=c.dim) == c
    (rec,) = occ.bspline_edges(edge)
    assert rec.curve == occ.from_occ(edge)
    assert (rec.first, rec.last) == c.domain


def test_equal_weights_come_back_non_rational() -> None:
    c = BSplineCurve([[0, 0], [1, 2], [3, 2], [4, 0]], knots.clamped_uniform(4, 3), 3,
                     weights=[2.0, 2.0, 2.0, 2.0])
    back = occ.from_occ(occ.to_occ(c), dim=2)
    assert not back.is_rational
    t = np.linspace(0, 1, 11)
    assert np.abs(back(t) - c(t)).max() <= 1e-14 * c.size


def test_read_only_inputs_and_no_mutation() -> None:
    pts = np.array([[0.0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]])
    pts.flags.writeable = False
    c = BSplineCurve(pts, knots.clamped_uniform(4, 3), 3)
    before = c.control_points.copy()
    occ.to_edge(c)
    occ.occ_derivatives(c, np.linspace(0, 1, 3), 2)
    assert np.array_equal(c.control_points, before)


# -- agreement with OCCT's evaluator --------------------------------------------------------
@pytest.mark.parametrize("kind", KINDS)
@given(data=st.data())
def test_derivatives_agree_with_occt(kind: str, data: st.DataObject) -> None:
    c = data.draw(curves(kind=kind))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    _check_agreement(c, _params(c, rng))


@given(curves(max_degree=8), st.integers(0, 2**32 - 1))
def test_left_limits_agree_with_occt(c: BSplineCurve, seed: int) -> None:
    a, b = c.domain
    k = c.knots
    t = np.concatenate([np.unique(k[(k > a) & (k <= b)]),
                        np.random.default_rng(seed).uniform(a, b, 4)])
    _check_agreement(c, t, side="left")


@pytest.mark.parametrize("degree", [1, 2, 3, 5, 10, 17, 25])
def test_every_degree_rational_and_periodic(degree: int) -> None:
    rng = np.random.default_rng(degree)
    n = degree + 4
    kv = np.concatenate([[0.0] * (degree + 1), np.sort(rng.uniform(0, 1, 3)), [1.0] * (degree + 1)])
    for c in (BSplineCurve(rng.uniform(-1, 1, (n, 3)), kv, degree),
              BSplineCurve(rng.uniform(-1, 1, (n, 3)), kv, degree,
                           weights=rng.uniform(0.5, 2, n)),
              BSplineCurve.closed(rng.uniform(-1, 1, (n, 3)), degree),
              BSplineCurve.closed(rng.uniform(-1, 1, (n, 2)), degree,
                                  weights=rng.uniform(0.5, 2, n))):
        _check_agreement(c, _params(c, rng))
        assert occ.from_occ(occ.to_occ(c), dim=c.dim) == c


def test_high_order_derivatives_use_dn() -> None:
    c = BSplineCurve.closed(np.random.default_rng(1).uniform(-1, 1, (9, 3)), 6)
    _check_agreement(c, np.linspace(0, 9, 19), nd=6)


def test_periodic_parameters_wrap_like_splinecad() -> None:
    c = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1]], 3)
    t = np.array([-7.25, -4.0, 4.0, 9.5, 1e12 + 0.5])
    assert np.abs(occ.occ_derivatives(c, t, 1) - c.derivatives(t, 1)).max() <= 1e-12


def test_derivatives_far_from_the_origin() -> None:
    rng = np.random.default_rng(11)
    c = BSplineCurve(rng.uniform(-1, 1, (10, 3)) + 1e4, knots.clamped_uniform(10, 5), 5)
    t = rng.uniform(0, 1, 10)
    scales = np.array(derivative_scales(c, 3))
    exact = np.array([exact_derivatives(c, float(x), 3) for x in t])
    err = np.abs(c.derivatives(t, 3) - exact).max(axis=(0, 2)) / scales
    assert (err <= 1e-12).all(), err


def test_open_curve_outside_domain() -> None:
    c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2)
    with pytest.raises(DomainError, match="outside the domain"):
        occ.occ_derivatives(c, 1.5)
    got = occ.occ_derivatives(c, [-0.5, 1.5], 2, extrapolate=True)
    assert np.abs(got - c.derivatives([-0.5, 1.5], 2, extrapolate=True)).max() <= 1e-13


# -- limits and guards ---------------------------------------------------------------------
def test_degree_above_25_is_refused() -> None:
    c = BSplineCurve(np.eye(27, 3), knots.clamped_uniform(27, 26), 26)
    with pytest.raises(OCCTLimitError, match="MaxDegree = 25"):
        occ.to_occ(c)
    with pytest.raises(OCCTLimitError):
        occ.to_edge(c)


def test_interior_multiplicity_degree_plus_one_is_refused() -> None:
    c = BSplineCurve(np.eye(8, 3), [0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2], 3)
    with pytest.raises(OCCTLimitError, match="multiplicity 4"):
        occ.to_occ(c)


@pytest.mark.parametrize("dim", [1, 4])
def test_dimensions_other_than_2_or_3(dim: int) -> None:
    c = BSplineCurve(np.ones((3, dim)) * np.arange(3)[:, None], [0, 0, 0, 1, 1, 1], 2)
    with pytest.raises(OCCTLimitError, match=f"dimension {dim}"):
        occ.to_occ(c)
    with pytest.raises(OCCTLimitError):
        occ.to_occ2d(BSplineCurve(np.eye(3), [0, 0, 0, 1, 1, 1], 2))


def test_knots_one_ulp_apart() -> None:
    u = np.nextafter(1.0, 2.0)
    c = BSplineCurve(np.eye(5, 3), [0, 0, 0, 1, u, 2, 2, 2], 2)
    with pytest.raises(OCCTLimitError, match="ulp"):
        occ.to_occ(c)


def test_bad_objects() -> None:
    for bad in (None, 3.0, "curve", np.zeros((3, 3))):
        with pytest.raises(InputTypeError):
            occ.to_occ(bad)  # type: ignore[arg-type]
        with pytest.raises(InputTypeError):
            occ.from_occ(bad)
        with pytest.raises(InputTypeError):
            occ.to_edge(bad)  # type: ignore[arg-type]
        with pytest.raises(InputTypeError):
            occ.bspline_edges(bad)
    c = BSplineCurve([[0, 0, 1], [1, 1, 1], [2, 0, 1]], [0, 0, 0, 1, 1, 1], 2)
    with pytest.raises(DimensionError, match="z = 1"):
        occ.from_occ(occ.to_occ(c), dim=2)


def test_edge_ranges_are_checked() -> None:
    c = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2)
    with pytest.raises(NonFiniteError):
        occ.to_edge(c, float("nan"), 0.5)
    with pytest.raises(ParameterError, match="less than"):
        occ.to_edge(c, 0.8, 0.2)
    with pytest.raises(DomainError):
        occ.to_edge(c, -1.0, 0.5)
    (rec,) = occ.bspline_edges(occ.to_edge(c, 0.25, 0.75))
    assert (rec.first, rec.last) == (0.25, 0.75)
    assert rec.curve == occ.from_occ(occ.to_occ(c))


def test_bspline_edges_of_a_mixed_shape() -> None:
    from OCP.BRep import BRep_Builder
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_Transform
    from OCP.gp import gp_Pnt, gp_Trsf, gp_Vec
    from OCP.TopoDS import TopoDS_Compound

    c = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]], knots.clamped_uniform(4, 3), 3)
    trsf = gp_Trsf()
    trsf.SetTranslation(gp_Vec(1.0, 2.0, 4.0))
    moved = BRepBuilderAPI_Transform(occ.to_edge(c), trsf, False).Shape()
    line = BRepBuilderAPI_MakeEdge(gp_Pnt(0, 0, 0), gp_Pnt(1, 0, 0)).Edge()
    comp = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(comp)
    for s in (occ.to_edge(c), moved, line, occ.to_edge(c.reversed())):
        builder.Add(comp, s)
    recs = occ.bspline_edges(comp)
    assert len(recs) == 3
    assert recs[0].curve == c
    assert np.abs(recs[1].curve.control_points - (c.control_points + [1, 2, 4])).max() < 1e-15
    allrecs = occ.bspline_edges(comp, convert=True)
    assert len(allrecs) == 4
    conv = [r for r in allrecs if r.converted]
    assert len(conv) == 1
    assert np.abs(conv[0].curve(conv[0].curve.domain[1]) - [1, 0, 0]).max() < 1e-15


# -- helpers for the validation suite --------------------------------------------------------
def test_continuity_helpers() -> None:
    kv = [0, 0, 0, 0, 0.5, 0.5, 1, 1, 1, 1]
    c = BSplineCurve(np.random.default_rng(0).uniform(size=(6, 3)), kv, 3)
    assert occ.occ_continuity(c) == "C1"
    assert occ.occ_is_cn(c, 1) and not occ.occ_is_cn(c, 2)
    bez = BSplineCurve(np.eye(4, 3), knots.clamped_uniform(4, 3), 3)
    assert occ.occ_continuity(bez) == "CN"
    with pytest.raises(SplineError):
        occ.occ_is_cn(c, -1)


@given(curves(max_degree=7), st.floats(0.01, 0.99), st.integers(1, 2))
def test_insert_knot_matches_splinecad(c: BSplineCurve, frac: float, times: int) -> None:
    a, b = c.domain
    u = a + frac * (b - a)
    try:
        ours = c.insert_knot(u, times)
    except SplineError:  # splinecad's own limit (multiplicity): nothing to compare
        return
    try:
        theirs = occ.occ_insert_knot(c, u, times)
    except OCCTLimitError as exc:  # only OCCT's documented multiplicity limit
        assert "multiplicity" in str(exc)
        return
    t = np.linspace(a, b, 13)
    assert np.abs(theirs(t) - c(t)).max() <= 1e-12 * c.size
    assert np.abs(ours(t) - theirs(t)).max() <= 1e-12 * c.size


@given(curves(max_degree=6), st.integers(1, 3))
def test_increase_degree_matches_splinecad(c: BSplineCurve, extra: int) -> None:
    if not (c.is_clamped or c.is_periodic):
        with pytest.raises(OCCTLimitError, match="clamped"):
            occ.occ_increase_degree(c, c.degree + extra)
        c = c.clamped()
    try:
        up = occ.occ_increase_degree(c, c.degree + extra)
    except OCCTError as exc:  # OCCT's own bug, detected: only on closed curves
        assert c.is_periodic and "changed the curve" in str(exc)
        return
    assert up.degree == c.degree + extra
    a, b = c.domain
    t = np.linspace(a, b, 17)
    assert np.abs(up(t) - c(t)).max() <= 1e-11 * c.size
    if not c.is_periodic:
        mine = c.elevate_degree(extra)
        assert np.abs(mine(t) - up(t)).max() <= 1e-11 * c.size


def test_increase_degree_limits() -> None:
    c = BSplineCurve(np.eye(3), [0, 0, 0, 1, 1, 1], 2)
    with pytest.raises(OCCTLimitError):
        occ.occ_increase_degree(c, 26)
    with pytest.raises(SplineError, match="below"):
        occ.occ_increase_degree(c, 1)


def test_interpolate_passes_through_points() -> None:
    pts = np.array([[0, 0, 0], [1, 1, 0], [2, 0, 1], [3, 1, 1], [4, 0, 0.5]], dtype=float)
    c = occ.occ_interpolate(pts)
    prm = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    assert np.abs(c(prm) - pts).max() <= 1e-12 * c.size
    cp = occ.occ_interpolate(pts, periodic=True)
    assert cp.is_periodic
    tang = occ.occ_interpolate(pts[:, :2], parameters=np.arange(5.0),
                               tangents=[[1, 0], [1, 0]])
    assert tang.dim == 2
    assert np.abs(tang.derivatives(0.0, 1)[1] - [1, 0]).max() <= 1e-12
    full = occ.occ_interpolate(pts, tangents=np.tile([1.0, 0, 0], (5, 1)))
    assert np.abs(full(prm) - pts).max() <= 1e-12 * full.size


def test_interpolate_bad_input() -> None:
    with pytest.raises(InterpolationError, match="apart"):
        occ.occ_interpolate([[0, 0], [0, 0], [1, 1]])
    with pytest.raises(InterpolationError, match="at least 2"):
        occ.occ_interpolate([[0, 0]])
    with pytest.raises(ParameterError, match="increasing"):
        occ.occ_interpolate([[0, 0], [1, 1], [2, 0]], parameters=[0, 1, 1])
    with pytest.raises(ParameterError, match="4 entries"):
        occ.occ_interpolate([[0, 0], [1, 1], [2, 0]], parameters=[0, 1, 2], periodic=True)
    with pytest.raises(TangentError):
        occ.occ_interpolate([[0, 0], [1, 1], [2, 0]], tangents=[[1, 0, 0]])
    with pytest.raises(NonFiniteError):
        occ.occ_interpolate([[0, 0], [1, np.nan], [2, 0]])


@pytest.mark.parametrize("s", [1e-200, 1.0, 1e200])
def test_increase_degree_guard_works_at_any_magnitude(s) -> None:
    # the known OCCT 7.9.3 defect (repeated seam and repeated interior knot) is refused at
    # every scale; at 1e200 the size overflowed and the 44%-off result passed unchecked
    ctrl = np.random.default_rng(3).uniform(-1, 1, (7, 3)) * s
    c = BSplineCurve.closed(ctrl, 3, knots=[0, 0, 1, 2, 2, 3, 4, 5, 5])
    with pytest.raises(OCCTError, match="changed the curve"):
        occ.occ_increase_degree(c, 4)
    good = BSplineCurve.closed(ctrl, 3)
    r = occ.occ_increase_degree(good, 4)
    t = np.linspace(*good.domain, 50)
    assert np.abs(r(t) - good(t)).max() <= 1e-12 * good.size


def test_increase_degree_of_a_point_curve() -> None:
    # all control points equal: size 0, yet OCCT's result rounds (by 5e-17): not a change
    c = BSplineCurve.closed([[0.3, 0.3, 0.3]] * 6, 5)
    r = occ.occ_increase_degree(c, 6)
    assert np.abs(r(np.linspace(0, 6, 13)) - 0.3).max() <= 1e-15


def test_from_occ_of_a_periodic_curve_with_fewer_poles_than_degree_plus_one() -> None:
    # OCCT builds it, but its own SetNotPeriodic raises Standard_OutOfRange on it
    from OCP.Geom import Geom_BSplineCurve
    from OCP.gp import gp_Pnt
    from OCP.TColgp import TColgp_Array1OfPnt
    from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal

    poles = TColgp_Array1OfPnt(1, 4)
    for i, (x, y) in enumerate([(1, 0), (0, 1), (-1, 0), (0, -1)]):
        poles.SetValue(i + 1, gp_Pnt(x, y, 0))
    kn = TColStd_Array1OfReal(1, 3)
    mu = TColStd_Array1OfInteger(1, 3)
    for i, (k, m) in enumerate([(0.0, 1), (1.0, 3), (2.0, 1)]):
        kn.SetValue(i + 1, k)
        mu.SetValue(i + 1, m)
    g = Geom_BSplineCurve(poles, kn, mu, 5, True)
    c = occ.from_occ(g)
    assert not c.is_periodic and c.is_clamped and c.degree == 5 and c.domain == (0.0, 2.0)
    t = np.linspace(0.0, 2.0, 41)
    want = np.array([[g.Value(float(u)).X(), g.Value(float(u)).Y(), g.Value(float(u)).Z()]
                     for u in t])
    assert np.abs(c(t) - want).max() <= 1e-14
