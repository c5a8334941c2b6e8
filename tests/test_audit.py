"""The STEP audit (`splinecad validate FILE.step`): entity ids, two verdicts, exit codes, report.

Oracles: curves built here with a known defect (a kink of known angle, a G1 knot
that is not C1, two knots 1e-12 apart), corrupted files whose bad entity is known,
and an evaluation with an injected error of known size (exact arithmetic must call
it a splinecad failure).
"""

from __future__ import annotations

import io
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from splinecad import BSplineCurve, knots

pytest.importorskip("OCP")
from splinecad import step  # noqa: E402
from splinecad.validation import audit  # noqa: E402
from splinecad.validation.audit_curve import file_quality, kernel_agreement  # noqa: E402
from splinecad.validation.audit_report import display_names  # noqa: E402
from splinecad.validation.audit_worker import AuditWorker  # noqa: E402

SMOOTH = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]], knots.clamped_uniform(4, 3), 3)


def _kinked(angle_deg: float) -> BSplineCurve:
    """Degree 2, knot 0.5 of multiplicity 2 at (1, 0, 0); the tangent turns by angle_deg."""
    a = math.radians(angle_deg)
    return BSplineCurve([[0, 0, 0], [0.5, 0, 0], [1, 0, 0], [1 + 0.5 * math.cos(a),
                        0.5 * math.sin(a), 0], [1 + math.cos(a), math.sin(a), 0]],
                        [0, 0, 0, 0.5, 0.5, 1, 1, 1], 2)


def _entities(path: Path) -> dict[int, int]:
    """degree -> entity id of the B-spline curves written in ``path``."""
    return {int(m.group(2)): int(m.group(1)) for m in re.finditer(
        r"#(\d+) = B_SPLINE_CURVE_WITH_KNOTS\('',(\d+),", path.read_text())}


def test_kink_is_a_warning_naming_the_entity(tmp_path: Path) -> None:
    path = step.write_step([_kinked(30.0), SMOOTH], tmp_path / "k.step")
    entry = audit.audit_file(path, isolate=False)
    json.dumps(entry, allow_nan=False)  # JSON-ready as it is
    assert entry["status"] == "warn" and entry["problems"] == []
    by_entity = {c["entity"]: c for c in entry["curves"]}
    kinked = by_entity[_entities(path)[2]]
    (msg,) = kinked["warnings"]
    assert "kink" in msg and "u = 0.5" in msg
    angle = float(re.search(r"angle ([0-9.]+) deg", msg).group(1))  # type: ignore[union-attr]
    assert abs(angle - 30.0) < 1e-6
    assert kinked["quality"]["status"] == "warn" and kinked["kernel"]["status"] == "ok"
    assert by_entity[_entities(path)[3]]["status"] == "ok"
    out = io.StringIO()
    code = audit.validate_files([str(path)], report_dir=tmp_path / "r", out=out,
                                progress=False, isolate=False)
    assert code == 0  # warnings never fail
    assert f"#{_entities(path)[2]}" in out.getvalue() and "kink" in out.getvalue()


def test_g1_knot_is_not_a_kink() -> None:
    """Collinear legs of different lengths: C0 but G1 (tangent angle 0)."""
    c = BSplineCurve([[0, 0, 0], [0.5, 0, 0], [1, 0, 0], [3, 0, 0.0], [4, 1, 0]],
                     [0, 0, 0, 0.5, 0.5, 1, 1, 1], 2)
    q = file_quality(c, [])
    (row,) = q["knot_continuity"]
    assert row["parametric"] == 0 and row["geometric"] >= 1
    assert q["status"] == "ok", q


def test_near_knots_and_edge_ranges(tmp_path: Path) -> None:
    """Two knots 1e-12 apart are found (full precision); outside the edges' range not."""
    t = [0, 0, 0, 0, 0.3, 0.3 + 1e-12, 0.7, 1, 1, 1, 1]
    c = BSplineCurve(np.random.default_rng(1).uniform(-1, 1, (7, 3)), t, 3)
    q = file_quality(c, [])
    near, tiny = q["warnings"]
    assert "nearly coincident" in near and repr(0.3 + 1e-12) in near
    assert "1 tiny span" in tiny and repr(0.3 + 1e-12) in tiny
    assert file_quality(c, [{"first": 0.5, "last": 1.0}])["warnings"] == []


def test_kernel_failure_is_called_by_exact_arithmetic() -> None:
    """An evaluation off by 1e-9 of the size: beyond the bound vs OCCT, and exact arithmetic
    says splinecad is the one off."""

    class Off(BSplineCurve):
        def derivatives(self, t, n=1, *, side="right"):  # type: ignore[no-untyped-def]
            return super().derivatives(t, n, side=side) + 1e-9

    bad = Off(SMOOTH.control_points, SMOOTH.knots, 3)
    res = kernel_agreement(bad)
    assert res["status"] == "fail" and res["exact_splinecad"] > 1 >= res["exact_occt"]
    good = kernel_agreement(SMOOTH)
    assert good["status"] == "ok" and good["vs_occt"] <= 1 and good["vs_scipy"] <= 1


def test_exit_codes_say_which_kind_failed(tmp_path: Path,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    good = step.write_step(SMOOTH, tmp_path / "good.step")
    text = good.read_text()
    corrupt = tmp_path / "corrupt.step"
    corrupt.write_text(text.replace("(4,4),(", "(4,5),(", 1))
    run = {"progress": False, "isolate": False, "out": io.StringIO()}
    assert audit.validate_files([str(good)], report_dir=tmp_path / "a", **run) == 0
    assert audit.validate_files([str(corrupt)], report_dir=tmp_path / "b", **run) == 1
    import splinecad.validation.audit as mod

    def failing(curve, seed=0):  # type: ignore[no-untyped-def]
        return {"status": "fail", "vs_occt": 5.0, "vs_scipy": 0.1, "detail": "injected"}

    monkeypatch.setattr(mod, "kernel_agreement", failing)
    assert audit.validate_files([str(good)], report_dir=tmp_path / "c", **run) == 8
    assert audit.validate_files([str(good), str(corrupt)], report_dir=tmp_path / "d",
                                **run) == 9


def test_corrupted_file_is_reported_and_the_rest_audited(tmp_path: Path) -> None:
    path = step.write_step([_kinked(10.0), SMOOTH], tmp_path / "two.step")
    bad_id = _entities(path)[3]
    text = path.read_text()
    stmt = re.search(rf"#{bad_id} = B_SPLINE.*?;", text, re.S).group()  # type: ignore[union-attr]
    path.write_text(text.replace(stmt, stmt.replace("(4,4),(", "(4,4),", 1)))
    entry = audit.audit_file(path, isolate=False)
    assert entry["status"] == "error"
    assert [p["entity"] for p in entry["problems"]] == [bad_id]
    assert [c["degree"] for c in entry["curves"]] == [2]  # the other curve is still audited


def test_folders_suffixes_and_same_names(tmp_path: Path) -> None:
    for sub, name in (("a", "part.step"), ("b", "part.step"), ("b/deep", "x.STEP"),
                      ("b/deep", "y.p21"), ("b", "notes.txt")):
        (tmp_path / sub).mkdir(parents=True, exist_ok=True)
        step.write_step(SMOOTH, tmp_path / sub / name)
    found = audit.find_step_files([str(tmp_path)])
    assert sorted(Path(f).name for f in found) == ["part.step", "part.step", "x.STEP", "y.p21"]
    entries = [{"file": f, "path": f} for f in found]
    names = display_names(entries)
    assert {names[f] for f in found if f.endswith("part.step")} == {"a/part.step",
                                                                    "b/part.step"}


def test_report_folder_results_and_full_precision(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    t = [0, 0, 0, 0.1 + 1 / 3, 1, 1, 1]
    c = BSplineCurve(np.eye(4, 3), t, 2)
    path = step.write_step(c, tmp_path / "c.step")
    monkeypatch.chdir(tmp_path)
    code = audit.validate_files([str(path)], out=io.StringIO(), progress=False, isolate=False)
    assert code == 0
    folder = tmp_path / audit.REPORT_DIR
    assert folder.is_dir() and not (tmp_path / "validation-report").exists()
    html = (folder / "report.html").read_text()
    assert repr(0.1 + 1 / 3) in html
    data = json.loads((folder / "results.json").read_text())
    (curve,) = data["files"][0]["curves"]
    assert curve["knots"][1] == 0.1 + 1 / 3 and curve["entity"] is not None
    assert data["exit_code"] == 0 and data["kind"] == "audit"


def test_worker_time_limit_and_restart(tmp_path: Path) -> None:
    """A file past the time limit is an error entry; the next file is audited by a fresh
    worker; a warm worker answers quickly."""
    path = step.write_step(SMOOTH, tmp_path / "c.step")
    worker = AuditWorker()
    try:
        slow = worker.audit(str(path), timeout=0.01)
        assert slow["status"] == "error" and "did not finish" in slow["reason"]
        ok = worker.audit(str(path), timeout=300)
        assert ok["status"] == "ok" and ok["curves"], ok
        again = worker.audit(str(path), timeout=300)
        assert again["curves"] == ok["curves"]
    finally:
        worker.close()
