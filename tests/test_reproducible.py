"""Reproducing a failure: repr/to_dict that rebuild a curve, strategies OCCT accepts,
transposed points, readable continuity results."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from splinecad import BezierCurve, BSplineCurve, interpolate_cubic, join_continuity, knots
from splinecad import strategies as sst
from splinecad._serial import REPR_MAX_CONTROL
from splinecad.errors import DimensionError, InputTypeError, KnotVectorError, SplineError

NAMESPACE = {"BSplineCurve": BSplineCurve}


def _same(a: BSplineCurve, b: BSplineCurve) -> None:
    """Bit-identical curves, including the sign of zeros, closedness and weights."""
    assert a == b
    assert a.is_periodic == b.is_periodic and a.is_rational == b.is_rational
    assert a.control_points.tobytes() == b.control_points.tobytes()
    assert a.knots.tobytes() == b.knots.tobytes()
    if a.weights is not None:
        assert b.weights is not None and a.weights.tobytes() == b.weights.tobytes()


@given(sst.curves(rational=st.booleans(), periodic=st.booleans()))
def test_eval_repr_rebuilds_the_curve_bit_for_bit(c: BSplineCurve) -> None:
    _same(eval(repr(c), NAMESPACE), c)


@given(sst.curves(rational=st.booleans(), periodic=st.booleans()))
def test_to_dict_survives_json_and_rebuilds(c: BSplineCurve) -> None:
    d = json.loads(json.dumps(c.to_dict()))
    _same(BSplineCurve.from_dict(d), c)


def test_repr_full_precision_up_to_hundreds_of_control_points() -> None:
    rng = np.random.default_rng(7)
    n = 300
    ctrl = rng.normal(size=(n, 3)) * 10.0 ** rng.integers(-8, 8, size=(n, 1))
    c = BSplineCurve(ctrl, knots.clamped_uniform(n, 3) * math.pi, 3,
                     weights=rng.uniform(0.3, 3.0, n))
    text = repr(c)
    assert text.startswith("BSplineCurve(") and "weights=" in text
    _same(eval(text, NAMESPACE), c)
    ring = BSplineCurve.closed(ctrl[:200, :2], 4, weights=np.linspace(1.0, 2.0, 200))
    assert repr(ring).startswith("BSplineCurve.closed(")
    _same(eval(repr(ring), NAMESPACE), ring)


def test_short_repr_beyond_the_limit_says_how_to_rebuild() -> None:
    n = REPR_MAX_CONTROL + 1
    c = BSplineCurve(np.zeros((n, 2)) + np.arange(n)[:, None], knots.clamped_uniform(n, 2), 2)
    text = repr(c)
    assert len(text) < 200 and f"n={n}" in text and "from_dict" in text
    assert BSplineCurve.from_dict(c.to_dict()) == c


def test_from_dict_validates_like_the_constructor() -> None:
    good = BSplineCurve([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2).to_dict()
    with pytest.raises(InputTypeError, match="missing the key.*knots"):
        BSplineCurve.from_dict({k: v for k, v in good.items() if k != "knots"})
    with pytest.raises(InputTypeError, match="must be a dict"):
        BSplineCurve.from_dict([1, 2, 3])
    with pytest.raises(InputTypeError, match="format"):
        BSplineCurve.from_dict({**good, "format": 99})
    with pytest.raises(KnotVectorError):
        BSplineCurve.from_dict({**good, "knots": [0, 0, 1, 0, 1, 1]})
    assert good == json.loads(json.dumps(good))  # plain JSON types only


# -- strategies ---------------------------------------------------------------------------
@given(sst.curves(rational=st.booleans(), periodic=st.booleans(), occ_compatible=True))
def test_occ_compatible_curves_have_what_occt_needs(c: BSplineCurve) -> None:
    assert c.dim in (2, 3) and c.degree <= 25
    flat = c.periodic_knots if c.is_periodic else c.knots
    assert flat is not None
    _, mults = knots.multiplicities(flat)
    assert mults[1:-1].max(initial=0) <= c.degree


@pytest.mark.occt
@settings(max_examples=40)
@given(sst.curves(rational=st.booleans(), periodic=st.booleans(),
                  kind=st.sampled_from(["repeated", "any"]), occ_compatible=True))
def test_occt_accepts_every_occ_compatible_curve(c: BSplineCurve) -> None:
    occ = pytest.importorskip("splinecad.occ")
    g = occ.to_occ(c)
    assert occ.from_occ(g, dim=c.dim) == c


def test_default_curves_include_what_occt_refuses() -> None:
    """The default is every curve splinecad supports: dimension 1 and multiplicity p + 1."""
    seen = {"dim1": False, "full": False}

    @settings(max_examples=300, database=None)
    @given(sst.curves(kind="repeated", degree=2))
    def look(c: BSplineCurve) -> None:
        _, m = knots.multiplicities(c.knots)
        seen["full"] |= bool(m[1:-1].max(initial=0) == 3)
        seen["dim1"] |= c.dim == 1

    look()
    assert seen == {"dim1": True, "full": True}


@given(sst.curves(kind=st.sampled_from(["uniform", "unclamped"]),
                  degree=st.integers(2, 3), dim=st.just(2)))
def test_kind_and_degree_may_be_strategies(c: BSplineCurve) -> None:
    assert not c.is_clamped and c.degree in (2, 3) and c.dim == 2


@given(sst.knot_vectors(8, 3, st.sampled_from(["repeated"]), occ_compatible=True))
def test_knot_vectors_kind_strategy_and_occ_cap(k: np.ndarray) -> None:
    _, m = knots.multiplicities(k[4:-4])
    assert m.max(initial=0) <= 3


@pytest.mark.parametrize("kwargs, match", [
    ({"dim": 1, "occ_compatible": True}, "dim 2 or 3"),
    ({"degree": 26, "occ_compatible": True}, "degree <= 25"),
    ({"kind": "repeated", "degree": 2, "multiplicity": 3, "occ_compatible": True},
     "multiplicity"),
    ({"kind": "nosuch"}, "kind must be one of"),
    ({"kind": st.just("nosuch")}, "kind must be one of"),
])
def test_bad_strategy_arguments_are_named(kwargs: dict, match: str) -> None:  # type: ignore[type-arg]
    @settings(max_examples=1, database=None)
    @given(sst.curves(**kwargs))
    def draw(c: BSplineCurve) -> None:
        pass

    with pytest.raises(InvalidArgument, match=match):
        draw()


# -- transposed points --------------------------------------------------------------------
def test_transposed_points_are_an_error_naming_the_shape() -> None:
    pts = np.random.default_rng(1).normal(size=(1000, 3))
    with pytest.raises(DimensionError, match=r"\(3, 1000\).*transposed.*points\.T"):
        interpolate_cubic(pts.T)
    assert interpolate_cubic(pts[:50]).dim == 3  # the (n, dim) layout works


def test_few_points_in_3d_are_not_mistaken_for_transposed() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        line = interpolate_cubic([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]])
    assert line.dim == 3
    with pytest.raises(SplineError):  # (4, 5) with dim 5 > 4 points: transposed
        interpolate_cubic(np.arange(20.0).reshape(4, 5))


# -- continuity in words ------------------------------------------------------------------
def test_join_continuity_prints_what_happens() -> None:
    a = BezierCurve([[0.0, 0.0], [1.0, 0.0]])
    gap = str(join_continuity(a, BezierCurve([[1.0, 0.5], [2.0, 0.5]])))
    assert gap.startswith("gap: the ends are") and "apart" in gap and "gap gap" not in gap
    kink = str(join_continuity(a, BezierCurve([[1.0, 0.0], [2.0, 1.0]])))
    assert kink.startswith("C0 G0: D0 continuous, D1 jumps by") and "tangent jumps" in kink
    speed = str(join_continuity(a, BezierCurve([[1.0, 0.0], [3.0, 0.0]])))
    assert speed.startswith("C0 G2") and "D1 jumps" in speed
    same = str(join_continuity(a, BezierCurve([[1.0, 0.0], [2.0, 0.0]])))
    assert same.startswith("C-inf G2: every derivative continuous")
    for text in (gap, kink, speed, same):
        assert len(text) <= 120 and "\n" not in text
