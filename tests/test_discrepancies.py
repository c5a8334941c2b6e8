"""OCCT discrepancies: grouped by kind in the console and the report, each kind with a
standalone OCP script that reproduces OCCT's error from the case's numbers."""

from __future__ import annotations

import json
import subprocess
import sys
from html import escape
from pathlib import Path

import pytest

from splinecad.cli import main
from splinecad.validation import discrepancies
from splinecad.validation.cases import make_case

pytestmark = pytest.mark.occt
pytest.importorskip("OCP")

# cases of the seed-0 battery where OCCT is wrong, one per kind (see each snippet's text)
CASES = {
    "evaluation": "degree/0",  # degree 25: D3's point is off by ~6e-6
    "periodic-interpolation": "c2-periodic/0",
    "continuity-claim": "periodic/3",  # seam multiplicity 2 ignored by Continuity()
    "operation": "periodic/7",  # IncreaseDegree of a periodic curve with a double seam
}


@pytest.mark.parametrize("kind", sorted(CASES))
def test_each_snippet_reproduces_occts_error_standalone(kind: str, tmp_path: Path) -> None:
    src = discrepancies.snippet(kind, make_case(CASES[kind], 0))
    assert src is not None
    assert "splinecad" not in src.split('"""', 2)[2]  # only the docstring mentions it
    script = tmp_path / f"occt-{kind}.py"
    script.write_text(src)
    # run outside the repository with nothing of splinecad importable
    res = subprocess.run([sys.executable, "-I", str(script)], capture_output=True, text=True,
                         timeout=300, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "reproduced" in res.stdout and "not reproduced" not in res.stdout, res.stdout


def test_kind_of_prefers_a_kind_named_by_the_check() -> None:
    assert discrepancies.kind_of({"check": "eval-random"}) == "evaluation"
    assert discrepancies.kind_of({"check": "eval-random",
                                  "discrepancy_kind": "high-degree"}) == "high-degree"
    assert discrepancies.kind_of({"check": "x", "extra": {"discrepancy_kind": "k"}}) == "k"
    assert discrepancies.describe("new-kind").explanation  # unknown kinds still explained


def test_console_and_report_group_discrepancies_by_kind(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("COLUMNS", "100")
    out = tmp_path / "r"
    code = main(["validate", "--cases", "1", "--category", "degree,c2-periodic,bezier",
                 "--jobs", "1", "--no-progress", "--report", str(out)])
    assert code == 0  # OCCT's errors do not fail the run
    text = capsys.readouterr().out
    assert max(len(line) for line in text.splitlines() if str(out) not in line) <= 100
    assert "*" not in text.split("Legend:")[0]  # no OCCT mark on splinecad's figures
    assert "OCCT discrepancies (" in text
    for kind in ("evaluation", "periodic-interpolation"):
        title = discrepancies.KINDS[kind].title
        assert f"* {title} (" in text
        assert f"python {out}/occt-{kind}.py" in text and "reproduce with OCP only:" in text
        assert (out / f"occt-{kind}.py").is_file()
    data = json.loads((out / "results.json").read_text())
    kinds = {k["kind"]: k for k in data["discrepancy_kinds"]}
    # the toolkit's checks (length, local properties, projection) add their own kinds
    assert {"evaluation", "periodic-interpolation"} <= set(kinds)
    assert set(kinds) <= set(discrepancies.KINDS)
    assert kinds["evaluation"]["worst"]["case"] == "degree/0"
    html = (out / "report.html").read_text()
    for k in kinds.values():
        assert escape(k["title"]) in html and escape(k["explanation"]) in html
    # one picture per discrepancy kind, one per category, the strip plot
    assert html.count("data:image/png;base64,") == len(kinds) + 3 + 1
    assert data["picture_problems"] == []
