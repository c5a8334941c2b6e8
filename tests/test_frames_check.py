"""The battery's ``frames`` check: it passes on correct frames and catches wrong ones."""

from __future__ import annotations

import numpy as np
import pytest

from splinecad import BSplineCurve
from splinecad.validation.cases import Case, make_case
from splinecad.validation.checks import CHECKS
from splinecad.validation.checks.base import Context
from splinecad.validation.checks.frames import frames

# a twisted cubic: no inflection, non-zero torsion everywhere on [0, 1]
TWISTED = BSplineCurve([[0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 3, 1], [3, 5, 3]],
                       [0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3)


def _ctx(curve: BSplineCurve) -> Context:
    return Context(Case("test", 0, 0, curve, "a test curve"))


def test_registered():
    assert CHECKS["frames"] is frames


@pytest.mark.parametrize("name", ["uniform/1", "rational/0", "c2-periodic/1", "hermite/1",
                                  "repeated-p+1/0"])
def test_passes_on_battery_cases(name: str):
    res = frames(Context(make_case(name, 0)))
    assert res.status == "pass", res.detail


def test_passes_on_a_twisted_cubic_and_judges_its_rmf():
    res = frames(_ctx(TWISTED))
    assert res.status == "pass", res.detail
    assert "rotation-minimizing" in res.detail and "5 normals judged" in res.detail


def _patched(monkeypatch, change_frenet=None, change_rmf=None):
    real = BSplineCurve.frame

    def frame(self, t, *, kind="frenet", **kw):
        T, N, B = real(self, t, kind=kind, **kw)
        if kind == "frenet" and change_frenet is not None:
            return change_frenet(T, N, B)
        if kind == "rmf" and change_rmf is not None:
            return change_rmf(self, t, T, N, B)
        return T, N, B
    monkeypatch.setattr(BSplineCurve, "frame", frame)


def test_catches_a_flipped_normal(monkeypatch):
    _patched(monkeypatch, change_frenet=lambda T, N, B: (T, -N, -B))
    res = frames(_ctx(TWISTED))
    assert res.status == "fail", res.detail


def test_catches_a_slightly_rotated_normal(monkeypatch):
    a = 1e-9  # about T, keeping the frame orthonormal

    def rotate(T, N, B):
        return T, np.cos(a) * N + np.sin(a) * B, np.cos(a) * B - np.sin(a) * N
    _patched(monkeypatch, change_frenet=rotate)
    res = frames(_ctx(TWISTED))
    assert res.status == "fail", res.detail


def test_catches_a_twisting_rmf(monkeypatch):
    # the RMF replaced by a frame that turns about T with the parameter (orthonormal,
    # right start and tangent, but not rotation-minimizing)
    def twist(curve, t, T, N, B):
        a = 1e-6 * (np.asarray(t) - curve.domain[0])[..., None]
        return T, np.cos(a) * N + np.sin(a) * B, np.cos(a) * B - np.sin(a) * N
    _patched(monkeypatch, change_rmf=twist)
    res = frames(_ctx(TWISTED))
    assert res.status == "fail", res.detail


def test_catches_the_frenet_frame_passed_off_as_rmf(monkeypatch):
    real = BSplineCurve.frame
    _patched(monkeypatch, change_rmf=lambda curve, t, T, N, B: real(curve, t))
    res = frames(_ctx(TWISTED))
    assert res.status == "fail", res.detail


def test_catches_a_non_orthonormal_rmf(monkeypatch):
    _patched(monkeypatch, change_rmf=lambda curve, t, T, N, B: (T, N + 1e-12 * T, B))
    res = frames(_ctx(TWISTED))
    assert res.status == "fail", res.detail


def test_inflection_is_ill_conditioned_not_failed():
    # y = x^3 on [-1, 1]: the inflection at x = 0 and points arbitrarily close to it
    c = BSplineCurve([[-1, -1], [-1 / 3, 1], [1 / 3, -1], [1, 1]], [0] * 4 + [1] * 4, 3)
    res = frames(_ctx(c))
    assert res.status == "pass", res.detail


def test_rational_straight_line_frame_is_orthonormal():
    # found by the check (battery seed 0, repeated-p+1/0): on a rational straight piece D2
    # is large and its part across T is rounding, which came back with a part along T
    line = BSplineCurve([[0, 0, 0], [1, 0.3, -2], [2, 0.6, -4]], [0, 0, 0, 1, 1, 1], 2,
                        weights=[1, 30, 0.5])
    t = np.linspace(0, 1, 101)
    T, N, B = line.frame(t)
    assert np.abs(np.einsum("ij,ij->i", T, N)).max() < 1e-14
    assert np.abs(np.linalg.norm(B, axis=1) - 1).max() < 1e-14


@pytest.mark.occt
def test_occt_normal_off_is_a_discrepancy_not_a_failure(monkeypatch):
    pytest.importorskip("OCP")
    import splinecad.occ_ops_geometry as og

    real = og.occ_local_properties

    def flipped(curve, t, **kw):
        T, k, N = real(curve, t, **kw)
        return T, k, -N
    monkeypatch.setattr(og, "occ_local_properties", flipped)
    res = frames(_ctx(TWISTED))
    assert res.status == "pass", res.detail
    assert res.occt_discrepancy and res.discrepancy_kind == "local-properties"
    assert res.occt_figure is not None and res.occt_figure > 100


def test_normal_not_flipped_by_nearly_coincident_knots_elsewhere():
    # found by the check (battery seed 0, close-knots/8): D2's part across T (254) was
    # taken as vanishing against the whole curve's second hodograph (1.8e16, from knots
    # 1e-7 apart in another span), so N came from D3 and pointed the other way
    from splinecad.validation.checks.exact import exact_derivatives

    c = make_case("close-knots/8", 0).curve
    x = -0.45813959547216054
    d = exact_derivatives(c, x, 2)
    t = d[1] / np.linalg.norm(d[1])
    perp = d[2] - (d[2] @ t) * t
    _, N, _ = c.frame(x)
    assert float(N @ perp) / np.linalg.norm(perp) > 1 - 1e-12
    assert frames(Context(make_case("close-knots/8", 0))).status == "pass"
