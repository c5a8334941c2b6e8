"""The validation suite's parts: case catalogue, checks, oracles, report, audit."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import BSpline

from splinecad import BSplineCurve
from splinecad import strategies as sst
from splinecad.validation import cases, report
from splinecad.validation.audit import audit_file
from splinecad.validation.checks import CHECKS, run_checks
from splinecad.validation.checks.base import TOL, Context
from splinecad.validation.checks.exact import exact_derivatives
from splinecad.validation.checks.properties import hull_violation

STATUSES = {"pass", "fail", "n/a", "skip", "error"}


# -- the case catalogue -----------------------------------------------------------------
@pytest.mark.parametrize("category", list(cases.CATEGORIES))
def test_every_category_builds_reproducibly(category: str) -> None:
    for index in (0, 1):
        name = f"{category}/{index}"
        a = cases.make_case(name, seed=7)
        b = cases.make_case(name, seed=7)
        assert a.name == name and a.category == category
        assert a.curve == b.curve  # same name and seed -> the very same curve
        assert a.description == b.description


def test_seed_changes_the_cases() -> None:
    a = cases.make_case("non-uniform/3", seed=0).curve
    b = cases.make_case("non-uniform/3", seed=1).curve
    assert a != b


def test_cases_are_independent_of_battery_size() -> None:
    # a case is rebuilt from its name alone: the battery's size does not shift it
    assert cases.case_names(["bezier"], 3) == ["bezier/0", "bezier/1", "bezier/2"]
    assert cases.make_case("bezier/2", 3).curve == cases.make_case("bezier/2", 3).curve


def test_catalogue_covers_the_issue() -> None:
    degrees = {cases.make_case(f"degree/{i}", 0).curve.degree for i in range(25)}
    assert degrees == set(range(1, 26))
    sizes = [cases.make_case(f"scale/{i}", 0).curve.size for i in range(13)]
    assert min(sizes) < 1e-5 and max(sizes) > 1e5
    seams = {cases.make_case(f"periodic/{i}", 0).data["seam_multiplicity"] for i in range(15)}
    assert seams == {1, 2, 3, 4, 5}
    full = cases.make_case("repeated-p+1/2", 0).curve
    assert np.unique(full.knots[1:-1], return_counts=True)[1].max() == full.degree + 1
    ends = {cases.make_case(f"c2-{e}/0", 0).data["end"] for e in cases.END_CONDITIONS}
    assert ends == set(cases.END_CONDITIONS)


def test_parse_categories() -> None:
    assert cases.parse_categories(None) == list(cases.CATEGORIES)
    assert cases.parse_categories(["bezier,periodic", "bezier"]) == ["bezier", "periodic"]
    assert cases.parse_categories(["c2-*"]) == [f"c2-{e}" for e in cases.END_CONDITIONS]
    with pytest.raises(ValueError, match="unknown category 'nope'"):
        cases.parse_categories(["nope"])
    with pytest.raises(ValueError, match="case name"):
        cases.make_case("bezier", 0)


# -- checks -----------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["clamped/2", "periodic/4", "repeated/3", "rational/1",
                                  "c2-natural/1", "bezier-join/1", "repeated-p+1/2",
                                  "c2-parabolic/2", "c2-periodic/1", "hermite/2", "cardinal/1"])
def test_checks_state_what_they_measured(name: str) -> None:
    results = run_checks(cases.make_case(name, 0))
    assert [r.check for r in results] == list(CHECKS)
    for r in results:
        assert r.status in STATUSES
        if r.status in ("pass", "fail"):
            assert r.measured is not None and r.tolerance is not None and r.quantity
        json.dumps(r.to_dict())
    assert all(r.status != "error" for r in results), [r.detail for r in results]


def test_splinecad_only_curves_skip_occt_but_keep_an_oracle() -> None:
    res = {r.check: r for r in run_checks(cases.make_case("repeated-p+1/1", 0))}
    assert res["eval-random"].status == "n/a" and "OCCT cannot hold" in res["eval-random"].detail
    assert res["eval-scipy"].status == "pass"


def test_periodic_seam_is_an_occt_discrepancy_not_a_failure() -> None:
    # a closed cubic whose seam has multiplicity 2: C1 there, OCCT says C2
    tau = np.array([0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 4.0])
    pts = np.random.default_rng(1).normal(size=(5, 3))
    case = cases.Case("periodic", 0, 0, BSplineCurve.closed(pts, 3, knots=tau), "seam 2")
    res = {r.check: r for r in run_checks(case, ["continuity"])}["continuity"]
    assert res.status == "pass"
    assert res.occt_discrepancy is not None and "Continuity() = C2" in res.occt_discrepancy
    assert res.occt_figure is not None and res.occt_figure > 1e-3


def test_high_degree_occt_error_is_attributed_by_exact_arithmetic() -> None:
    # at degree 24 OCCT's D0..D3 are off by ~1e-7; exact rational arithmetic shows
    # splinecad right, so the check passes and reports an OCCT discrepancy
    case = cases.make_case("degree/4", 0)
    assert case.curve.degree == 24
    res = {r.check: r for r in run_checks(case, ["eval-random"])}["eval-random"]
    assert res.status == "pass" and res.measured is not None and res.measured <= TOL
    assert res.occt_discrepancy is not None and res.occt_figure is not None
    assert res.occt_figure > 1e-10


def test_a_wrong_evaluation_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    case = cases.make_case("clamped/3", 0)
    original = BSplineCurve.derivatives

    def wrong(self, t, n=1, **kw):  # type: ignore[no-untyped-def]
        return original(self, t, n, **kw) * (1 + 1e-9)

    monkeypatch.setattr(BSplineCurve, "derivatives", wrong)
    res = {r.check: r for r in run_checks(case, ["eval-random", "eval-scipy"])}
    assert res["eval-random"].status == "fail" and res["eval-random"].measured > TOL
    assert res["eval-scipy"].status == "fail"


# -- oracles and helpers ----------------------------------------------------------------
@given(sst.curves(dim=2, rational=False), st.floats(0, 1))
@settings(max_examples=15)
def test_exact_oracle_matches_scipy(curve: BSplineCurve, s: float) -> None:
    a, b = curve.domain
    u = a + s * (b - a)
    exact = exact_derivatives(curve, u, 2)
    ref = np.stack([BSpline(curve.knots, curve.control_points, curve.degree)(u, nu=k)
                    for k in range(3)])
    scale = max(curve.size, 1.0) * (1 + np.abs(ref).max())
    assert np.abs(exact - ref).max() <= 1e-9 * scale


@given(st.integers(1, 8), st.integers(2, 3), st.integers(0, 3), st.data())
@settings(max_examples=40)
def test_hull_violation_property(n: int, dim: int, rank: int, data: st.DataObject) -> None:
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    rank = min(rank, dim, n - 1)
    basis = rng.normal(size=(rank, dim))
    verts = rng.normal(size=(1, dim)) + rng.normal(size=(n, rank)) @ basis  # degenerate hulls
    lam = rng.dirichlet(np.ones(n), size=20)
    inside = lam @ verts
    scale = float(np.abs(verts).max()) + 1.0
    v, r = hull_violation(verts, inside, scale)
    assert v <= 1e-12 * scale
    assert r <= rank
    far = verts.mean(axis=0) + 10 * scale * np.eye(dim)[0]
    assert hull_violation(verts, far[None, :], scale)[0] > 1.0


def test_magnitudes_floor() -> None:
    line = BSplineCurve([[0.0, 0.0], [2.0, 0.0]], [0, 0, 1, 1], 1)
    ctx = Context(cases.Case("x", 0, 0, line, "line"))
    mags = ctx.magnitudes(3)
    assert mags[0] == 2.0 and np.all(mags > 0)


# -- report -----------------------------------------------------------------------------
def test_summary_and_table() -> None:
    outcome = [{"name": "a/0", "category": "a", "checks": [
        {"check": "c1", "status": "pass", "measured": 1e-15, "tolerance": 1e-12,
         "occt_discrepancy": None},
        {"check": "c2", "status": "fail", "measured": 1e-3, "tolerance": 1e-12,
         "occt_discrepancy": "x"}]}]
    summary = report.summarize(outcome, ["c1", "c2"])
    assert summary["a"]["c1"]["status"] == "pass" and summary["a"]["c2"]["status"] == "fail"
    table = report.format_table(summary, ["c1", "c2"], width=100)
    assert "ok 1e-15" in table and "FAIL 1e-03" in table
    assert "*" not in table  # OCCT discrepancies have their own section, not a mark


def test_prepare_report_dir(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from splinecad.errors import ReportError

    assert report.prepare_report_dir(tmp_path / "a" / "b").is_dir()
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ReportError, match="not writable"):
        report.prepare_report_dir(blocker / "sub")


# -- STEP audit -------------------------------------------------------------------------
def test_audit_bad_files(tmp_path) -> None:  # type: ignore[no-untyped-def]
    empty = tmp_path / "empty.step"
    empty.write_bytes(b"")
    garbage = tmp_path / "garbage.step"
    garbage.write_text("ISO-10303-21;\nHEADER;\nthis is not STEP\n")
    for path, why in ((tmp_path / "missing.step", "no such file"), (empty, "empty"),
                      (garbage, "problem"), (tmp_path, "not a file")):
        entry = audit_file(path)
        assert entry["status"] == "error" and why in entry["reason"], entry
    assert audit_file(garbage, isolate=False)["problems"]


def test_audit_corpus_structure(step_corpus) -> None:  # type: ignore[no-untyped-def]
    entry = audit_file(step_corpus[-1])
    assert entry["status"] != "error" and entry["curves"]
    for c in entry["curves"]:
        assert {"entity", "edges", "solid", "product", "degree", "knots", "multiplicities",
                "rational", "form", "quality", "kernel", "warnings", "status"} <= set(c)
        assert len(c["knots"]) == len(c["multiplicities"])
        for k in c["quality"]["knot_continuity"]:
            if k["expected"] is not None and k["parametric"] != "inf":
                assert k["parametric"] >= k["expected"]
