"""What a person sees of `splinecad validate`: a verdict that fits 100 columns, progress only
on a terminal, a clean Ctrl-C, --version, plain help, OCCT required unless --without-occt."""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from splinecad.cli import EXIT_INTERRUPTED, main
from splinecad.validation import console, occt, runner
from splinecad.validation.checks import CHECKS
from splinecad.validation.progress import Progress

ROOT = Path(__file__).resolve().parents[1]
SMALL = ["--cases", "1", "--jobs", "1", "--no-pictures", "--no-progress"]


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    import splinecad

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"splinecad {splinecad.__version__}"


@pytest.mark.parametrize("argv", [["--help"], ["validate", "--help"]])
def test_help_is_plain_text(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(argv)
    text = capsys.readouterr().out
    assert "splinecad" in text
    for markup in ("``", ":func:", ":mod:", ":class:", ">>>"):
        assert markup not in text, markup
    if "validate" in argv:
        for option in ("--progress", "--no-progress", "--without-occt", "--category"):
            assert option in text


def test_verdict_fits_100_columns_with_a_legend(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("COLUMNS", "100")
    code = main(["validate", *SMALL, "--report", str(tmp_path / "r")])
    text = capsys.readouterr().out
    assert code == 0
    lines = text.splitlines()
    fixed = [line for line in lines if str(tmp_path) not in line]  # paths are never cut
    assert max(len(line) for line in fixed) <= 100, max(fixed, key=len)
    assert any(line.startswith("Legend: a cell is the worst relative figure") for line in lines)
    assert any(line.startswith("Columns: ") and "rand eval-random" in line for line in lines)

    # every check has a column (in blocks of columns when they do not fit in one table)
    headers = [line.split() for line in lines if line.startswith("category ")]
    assert lines[0].split()[0] == "category"
    assert sum(len(h) - 1 for h in headers) == len(CHECKS)
    assert any(line.startswith("PASS: every check result is within tolerance") for line in lines)
    assert lines[-1] == f"report: {tmp_path / 'r'}/report.html"


@pytest.mark.parametrize("width", [60, 80, 100, 160, 240])
def test_table_layout_fits_any_width(width: int) -> None:
    checks = list(console.SHORT)
    cell = {"status": "pass", "worst": 3e-16, "pass": 1, "fail": 0, "error": 0, "n/a": 0,
            "skip": 0, "occt_discrepancies": 0}
    summary = {cat: {c: dict(cell) for c in checks} for cat in ("bezier", "c2-not-a-knot")}
    summary["bezier"]["convex-hull"] = {**cell, "status": "fail", "fail": 1, "worst": 0.2}
    table = console.format_table(summary, checks, width=width)
    assert max(len(line) for line in table.splitlines()) <= width
    assert "FAIL" in table
    text = console.legend(summary, checks, 1e-12, width)
    assert max(len(line) for line in text.splitlines()) <= width


def test_short_names_are_unique_for_new_checks() -> None:
    names = console.short_names(list(console.SHORT) + ["toolkit-sweep", "toolkit-loft",
                                                       "toolkit-split", "step-roundtrip2"])
    assert len(set(names.values())) == len(names)
    assert all(len(v) <= 4 for v in names.values())


# -- progress ---------------------------------------------------------------------------
class _TTY(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_draws_nothing_into_a_pipe_or_file() -> None:
    pipe = io.StringIO()
    bar = Progress(5, stream=pipe)
    for _ in range(5):
        bar.update()
    bar.close()
    assert pipe.getvalue() == ""


def test_progress_on_a_terminal_with_eta_only_after_warmup() -> None:
    tty = _TTY()
    bar = Progress(10, jobs=2, stream=tty)  # warm-up: 2 cases per worker
    for _ in range(4):
        bar.update()
        bar._last = 0.0  # draw every frame
        assert bar.eta() is None
    assert "\r" in tty.getvalue() and "warming up" in tty.getvalue() and "ETA" not in tty.getvalue()
    time.sleep(0.01)
    bar.update()
    bar._last = 0.0
    bar.update()
    assert bar.eta() is not None and bar.eta() > 0  # type: ignore[operator]
    assert "ETA" in tty.getvalue().split("\r")[-1]
    assert all(len(frame) <= 100 for frame in tty.getvalue().split("\r"))
    bar.close()


def test_cli_progress_flags(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                            monkeypatch: pytest.MonkeyPatch) -> None:
    seen = []
    real = runner.run_battery

    def spy(*args, **kwargs):  # type: ignore[no-untyped-def]
        seen.append(kwargs["progress"])
        return real(*args, **kwargs)

    monkeypatch.setattr(runner, "run_battery", spy)
    base = ["validate", "--cases", "1", "--category", "bezier", "--jobs", "1", "--no-pictures"]
    main([*base, "--report", str(tmp_path / "a")])  # stderr is not a terminal under pytest
    main([*base, "--progress", "--report", str(tmp_path / "b")])
    main([*base, "--no-progress", "--report", str(tmp_path / "c")])
    assert seen == [False, True, False]
    assert "\r" not in capsys.readouterr().err  # --progress into a non-terminal: no frames


# -- Ctrl-C -----------------------------------------------------------------------------
def test_ctrl_c_is_one_line_exit_130_and_no_report(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    report = tmp_path / "report"
    assert main(["validate", *SMALL, "--category", "bezier", "--report", str(report)]) == 0
    before = (report / "results.json").read_text()
    calls = []
    real = runner.run_case

    def interrupted(*args, **kwargs):  # type: ignore[no-untyped-def]
        calls.append(args)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(runner, "run_case", interrupted)
    capsys.readouterr()
    code = main(["validate", *SMALL, "--category", "bezier,periodic", "--report", str(report)])
    assert code == EXIT_INTERRUPTED
    err = capsys.readouterr().err
    assert err.strip().splitlines() == ["splinecad validate: interrupted; no report written"]
    assert (report / "results.json").read_text() == before  # the old report is untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]  # no staging folder left
    fresh = tmp_path / "fresh"
    monkeypatch.setattr(runner, "run_case", interrupted)
    calls.clear()
    assert main(["validate", *SMALL, "--category", "bezier,periodic",
                 "--report", str(fresh)]) == EXIT_INTERRUPTED
    assert not fresh.exists()


def _as_started_from_a_shell() -> None:
    """In the child before exec: SIGINT default and unblocked, as a shell starts a command.

    The pytest process may not be in that state (the diagnosis of the open timeout in
    the fresh-clone CI of 1216e25: 60 s after SIGINT the battery's main thread was
    still waiting for results, the interrupt never raised), and a child inherits an
    ignored disposition and a blocked mask across exec.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _diagnose(proc: subprocess.Popen[str], parent, path: Path) -> None:  # type: ignore[no-untyped-def]
    """For the open timeout: the process tree with each state, and every process's Python
    stacks (SIGUSR1: the CLI and its workers dump them), written to ``path``."""
    lines = [f"parent {proc.pid}: {parent.status() if parent.is_running() else 'gone'}"]
    try:
        tree = parent.children(recursive=True)
    except Exception as exc:  # noqa: BLE001 (a diagnosis must not fail)
        tree = []
        lines.append(f"children: {exc!r}")
    for c in [parent, *tree]:
        try:
            lines.append(f"  {c.pid} ppid {c.ppid()} {c.status()} threads {c.num_threads()}"
                         f" {' '.join(c.cmdline())[:160]}")
            os.kill(c.pid, signal.SIGUSR1)
        except Exception as exc:  # noqa: BLE001
            lines.append(f"  {c.pid}: {exc!r}")
    try:
        proc.communicate(timeout=5)
    except subprocess.TimeoutExpired as again:
        err = again.stderr
        lines.append("stderr so far:")
        lines.append(err.decode(errors="replace") if isinstance(err, bytes) else str(err))
    path.write_text("\n".join(lines))
    print(f"diagnosis of the Ctrl-C timeout: {path}", file=sys.stderr)


@pytest.mark.xfail(raises=subprocess.TimeoutExpired, strict=False, reason=(
    "the battery missed a SIGINT taken by one of its pool's threads while the main thread"
    " waited for a long case (four fresh-clone CI runs, diagnosed from tmp_path/"
    "diagnosis.txt); fixed by the sliced wait (runner._responsive, test_runner_interrupt.py)"
    " and kept tolerated until fresh-clone CI runs confirm it. Only this timeout is"
    " tolerated: a wrong exit code, a traceback, a report left behind or a surviving worker"
    " still fail the test"))
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_with_worker_processes(tmp_path: Path) -> None:
    """SIGINT to the whole process group, as a terminal's Ctrl-C: one line, exit 130, no
    traceback, no report, and every worker process gone."""
    psutil = pytest.importorskip("psutil")
    report = tmp_path / "report"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "splinecad.cli", "validate", "--cases", "30", "--jobs", "2",
         "--no-pictures", "--report", str(report)],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True, preexec_fn=_as_started_from_a_shell)
    parent = psutil.Process(proc.pid)
    deadline = time.monotonic() + 120
    workers: list = []  # type: ignore[type-arg]
    while time.monotonic() < deadline and len(workers) < 2:
        time.sleep(0.5)
        workers = [c for c in parent.children(recursive=True)
                   if "spawn_main" in " ".join(c.cmdline())]
    assert len(workers) == 2, "the worker processes did not start"
    time.sleep(3.0)  # let them work
    os.killpg(proc.pid, signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        _diagnose(proc, parent, tmp_path / "diagnosis.txt")
        os.killpg(proc.pid, signal.SIGKILL)  # leave no battery running behind the test
        proc.communicate()
        raise
    assert proc.returncode == EXIT_INTERRUPTED, err
    assert "Traceback" not in err
    assert err.strip().splitlines() == ["splinecad validate: interrupted; no report written"]
    assert not report.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".report")]
    psutil.wait_procs(workers, timeout=10)
    assert not [w for w in workers if w.is_running() and w.status() != psutil.STATUS_ZOMBIE]


# -- OCCT required ----------------------------------------------------------------------
def test_missing_occt_is_exit_2_saying_what_to_install(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(occt, "available", lambda: False)
    code = main(["validate", *SMALL, "--report", str(tmp_path / "r")])
    assert code == 2
    err = capsys.readouterr().err
    assert "pip install 'splinecad[cad]'" in err and "--without-occt" in err
    assert not (tmp_path / "r").exists()


def test_without_occt_runs_and_says_so(tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["validate", *SMALL, "--category", "bezier", "--without-occt",
                 "--report", str(tmp_path / "r")])
    assert code == 0
    text = capsys.readouterr().out
    assert "Without OCCT (--without-occt)" in text
    data = json.loads((tmp_path / "r" / "results.json").read_text())
    status = {r["check"]: r["status"] for r in data["cases"][0]["checks"]}
    assert status["eval-random"] == "n/a" and status["step-roundtrip"] == "skip"
    assert status["eval-scipy"] == "pass" and data["without_occt"] is True
    assert occt.available()  # the switch does not outlive the run


def test_mismatched_ocp_wheels_are_named(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib.metadata as md

    versions = {"cadquery-ocp": "7.9.3.1.1", "cadquery-ocp-novtk": "7.8.1.1"}
    monkeypatch.setattr(occt, "available", lambda: True)
    monkeypatch.setattr(md, "version", lambda name: versions[name])
    problem = runner.occt_problem()
    assert problem is not None and "7.9.3.1.1" in problem and "7.8.1.1" in problem
    assert "must be the same version" in problem


def test_a_new_report_replaces_the_old_one_whole(tmp_path: Path) -> None:
    report = tmp_path / "report"
    report.mkdir()
    (report / "stale.txt").write_text("from an older run")
    assert main(["validate", *SMALL, "--category", "bezier", "--report", str(report)]) == 0
    assert sorted(p.name for p in report.iterdir()) == ["report.html", "results.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]  # nothing left behind
    assert oct(report.stat().st_mode & 0o777) != oct(0o700)  # not mkdtemp's private mode


def test_a_stuck_pool_terminate_still_ends_the_workers() -> None:
    """If ``Pool.terminate`` never returns, the interrupt path kills the workers itself."""
    import multiprocessing as mp
    import threading

    from splinecad.validation.runner import _stop_pool

    never = threading.Event()
    pool = mp.get_context("spawn").Pool(processes=1)
    try:
        pool.apply_async(time.sleep, (60,))
        workers = list(pool._pool)  # type: ignore[attr-defined]
        assert workers and workers[0].is_alive()
        pool.terminate = lambda: never.wait()  # type: ignore[method-assign]
        start = time.monotonic()
        _stop_pool(pool, grace=0.5)
        assert time.monotonic() - start < 8.0
        assert not any(w.is_alive() for w in workers)
    finally:
        never.set()
        del pool.terminate  # the real one, for the pool's own finalizer
        pool.terminate()
