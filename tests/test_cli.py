"""The `splinecad validate` command end to end: battery, report, exit codes, STEP audit."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from splinecad.cli import main
from splinecad.validation import checks as checks_mod
from splinecad.validation import runner
from splinecad.validation.checks.base import CheckResult

SMALL = ["--cases", "1", "--category", "bezier,periodic", "--category", "c2-natural",
         "--no-progress", "--jobs", "1"]


def _run(tmp_path: Path, *extra: str) -> tuple[int, dict]:  # type: ignore[type-arg]
    out = tmp_path / "report"
    code = main(["validate", *SMALL, "--no-pictures", "--report", str(out), *extra])
    return code, json.loads((out / "results.json").read_text())


def test_small_battery_passes_and_writes_the_report(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    code, data = _run(tmp_path)
    assert code == 0, data["failures"]
    text = capsys.readouterr().out
    assert "category" in text and "bezier" in text and "eval-random" in text
    assert (tmp_path / "report" / "report.html").is_file()
    # results.json schema
    assert data["schema"] == 1 and data["kind"] == "battery" and data["passed"] is True
    assert data["categories"] == ["bezier", "periodic", "c2-natural"]
    assert data["checks"] == list(checks_mod.CHECKS)
    assert {"summary", "failures", "occt_discrepancies", "skipped", "cases", "seconds"} <= set(data)
    assert [c["name"] for c in data["cases"]] == ["bezier/0", "periodic/0", "c2-natural/0"]
    for case in data["cases"]:
        assert {"name", "category", "index", "description", "curve", "checks"} <= set(case)
        for r in case["checks"]:
            assert {"check", "status", "measured", "tolerance", "quantity", "count", "detail",
                    "occt_discrepancy"} <= set(r)
    cell = data["summary"]["bezier"]["eval-random"]
    assert cell["status"] == "pass" and cell["worst"] <= cell["tolerance"]


def test_same_seed_same_cases(tmp_path: Path) -> None:
    _, a = _run(tmp_path / "a", "--seed", "5")
    _, b = _run(tmp_path / "b", "--seed", "5")
    _, c = _run(tmp_path / "c", "--seed", "6")
    strip = [[(r["check"], r["status"], r["measured"]) for r in k["checks"]] for k in a["cases"]]
    assert strip == [[(r["check"], r["status"], r["measured"]) for r in k["checks"]]
                     for k in b["cases"]]
    assert [k["curve"] for k in a["cases"]] == [k["curve"] for k in b["cases"]]
    assert [k["curve"] for k in a["cases"]] != [k["curve"] for k in c["cases"]]


def test_failing_check_gives_exit_1(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(ctx):  # type: ignore[no-untyped-def]
        return CheckResult("eval-random", "fail", 1.0, 1e-12, "injected", detail="injected")

    monkeypatch.setitem(checks_mod.CHECKS, "eval-random", broken)
    code, data = _run(tmp_path)
    assert code == 1 and data["passed"] is False
    assert {f["check"] for f in data["failures"]} == {"eval-random"}
    assert data["summary"]["bezier"]["eval-random"]["status"] == "fail"


def test_unwritable_report_folder_is_exit_2_before_any_work(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    def no_work(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise AssertionError("the battery started")

    monkeypatch.setattr(runner, "run_battery", no_work)
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    code = main(["validate", "--report", str(blocker / "report"), "--no-progress"])
    assert code == 2
    assert "not writable" in capsys.readouterr().err
    code = main(["validate", str(tmp_path / "x.step"), "--report", str(blocker / "r")])
    assert code == 2


def test_bad_arguments_name_the_bad_value(capsys: pytest.CaptureFixture[str]) -> None:
    for argv, needle in ((["--category", "no-such-category"], "'no-such-category'"),
                         (["--category="], "empty category name ''"),
                         (["--category", "bezier,,nosuch"], "'nosuch'"),
                         (["--cases", "0"], "got 0"), (["--jobs", "two"], "'two'")):
        with pytest.raises(SystemExit) as exc:
            main(["validate", *argv])
        assert exc.value.code == 2
        err = capsys.readouterr().err
        first = err.splitlines()[0]
        assert first.startswith("splinecad validate: error: ") and needle in first, err
        assert "usage:" not in err  # no top usage line first
        assert len(err.splitlines()) == 2 and "--help" in err


def test_list_categories(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", "--list-categories"]) == 0
    assert "periodic" in capsys.readouterr().out.split()


def test_parallel_jobs_give_the_same_results(tmp_path: Path) -> None:
    _, one = _run(tmp_path / "one")
    out = tmp_path / "two"
    main(["validate", *SMALL[:-2], "--jobs", "2", "--no-pictures", "--report", str(out)])
    two = json.loads((out / "results.json").read_text())
    key = [[(r["check"], r["status"], r["measured"]) for r in k["checks"]] for k in one["cases"]]
    assert key == [[(r["check"], r["status"], r["measured"]) for r in k["checks"]]
                   for k in two["cases"]]


def test_report_pictures(tmp_path: Path) -> None:
    out = tmp_path / "pics"
    code = main(["validate", "--cases", "1", "--category", "clamped,periodic", "--no-progress",
                 "--jobs", "1", "--report", str(out)])
    assert code == 0
    html = (out / "report.html").read_text()
    # one picture per category, the strip plot, and the 3-D view with both curves
    assert html.count("data:image/png;base64,") == 2 + 1
    assert "id='splinecad-viewer'" in html and html.count('"name":"') == 2
    data = json.loads((out / "results.json").read_text())
    assert data["picture_problems"] == []
    assert "http://" not in html and "https://" not in html  # self-contained, no CDN


def test_step_audit_reports_broken_files_and_goes_on(
        tmp_path: Path, step_corpus: list[Path], capsys: pytest.CaptureFixture[str]) -> None:
    empty = tmp_path / "empty.step"
    empty.write_bytes(b"")
    garbage = tmp_path / "garbage.step"
    garbage.write_text("ISO-10303-21;\nDATA;\n#1=FOO(;\n")
    out = tmp_path / "audit"
    files = [str(tmp_path / "missing.step"), str(empty), str(garbage), str(step_corpus[-1])]
    code = main(["validate", *files, "--report", str(out), "--no-progress"])
    assert code == 1
    text = capsys.readouterr().out
    assert "missing.step" in text and "no such file" in text and "empty" in text
    data = json.loads((out / "results.json").read_text())
    assert data["kind"] == "audit"
    status = {Path(e["file"]).name: e["status"] for e in data["files"]}
    assert status["missing.step"] == status["empty.step"] == status["garbage.step"] == "error"
    assert status[step_corpus[-1].name] != "error"
    corpus = data["files"][-1]
    assert corpus["curves"] and all("degree" in c for c in corpus["curves"])


def test_step_audit_corpus_is_clean(tmp_path: Path, step_corpus: list[Path]) -> None:
    code = main(["validate", *map(str, step_corpus), "--report", str(tmp_path / "r"),
                 "--no-progress"])
    assert code == 0


def test_each_failure_is_pictured_in_the_report(tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(ctx):  # type: ignore[no-untyped-def]
        return CheckResult("eval-random", "fail", 1e-3, 1e-12, "injected", detail="injected")

    monkeypatch.setitem(checks_mod.CHECKS, "eval-random", broken)
    out = tmp_path / "r"
    code = main(["validate", "--cases", "1", "--category", "bezier,clamped", "--jobs", "1",
                 "--no-progress", "--report", str(out)])
    assert code == 1
    html = (out / "report.html").read_text()
    assert html.count("alt='FAIL ") == 2  # bezier/0 and clamped/0
    assert html.count("data:image/png;base64,") == 2 + 2 + 1  # failures, categories, strip
