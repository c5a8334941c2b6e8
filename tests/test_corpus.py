"""Corpus audit on a real Dask cluster: a ``dask scheduler`` and two ``dask worker`` processes.

The cluster runs on 127.0.0.1 (random ports, found through a scheduler file),
for this module only, and is always torn down.  Oracles: the plain in-process
audit (``validation.audit.audit_file``) for the verdicts; the set of input files
for completeness (every file exactly once, also after a worker is killed and
after an interrupted run is resumed).  Faults are injected by an audit function
written to a temporary module: it segfaults, hangs, or kills its Dask worker for
files so named, and otherwise runs the real audit.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("OCP")
pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

from distributed import Client  # noqa: E402

from splinecad import BSplineCurve, knots  # noqa: E402
from splinecad.step import write_step  # noqa: E402
from splinecad.validation.audit import audit_file  # noqa: E402
from splinecad.validation.corpus import discover, header, rows  # noqa: E402
from splinecad.validation.corpus.driver import run_corpus  # noqa: E402
from splinecad.validation.corpus.store import (  # noqa: E402
    CorpusError,
    CorpusStore,
    curves_dataset,
    files_dataset,
)
from splinecad.validation.corpus.worker import idle_processes  # noqa: E402

pytestmark = [pytest.mark.occt, pytest.mark.xdist_group("corpus")]

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
FAULTS = '''
import os, signal, time
from splinecad.validation.audit import audit_file

def audit(path):
    name = os.path.basename(path)
    if name.startswith("crash"):
        os.kill(os.getpid(), signal.SIGSEGV)
    if name.startswith("hang"):
        time.sleep(3600)
    if name.startswith("killworker"):
        os.kill(os.getppid(), signal.SIGKILL)
        time.sleep(3600)
    if name.startswith("slow"):
        time.sleep(0.4)
    return audit_file(path, isolate=False)  # this process is the isolation
'''
FAULTY = "corpus_faults:audit"
#: The two smallest corpus files (different exporters; one has warnings), with stable verdicts.
REAL = ["occt-screw.step", "Voron-0__VHB_DIN_Mount.STEP"]


def _curves() -> list[BSplineCurve]:
    pts = np.array([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0], [5, 1, 2], [6, 0, 1]], float)
    return [BSplineCurve(pts, knots.clamped_uniform(6, 3), 3),
            BSplineCurve(pts[:5], knots.clamped_uniform(5, 2), 2, weights=[1, 2, 1, 3, 1]),
            BSplineCurve(pts[:4] * 1e3 + 7.0, [0, 0, 0, 0.5, 1, 1, 1], 2)]


@pytest.fixture(scope="module")
def base_step(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_step(_curves(), tmp_path_factory.mktemp("gen") / "base.step")


def _copies(base: Path, folder: Path, names: list[str]) -> list[str]:
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for n in names:
        shutil.copyfile(base, folder / n)
        out.append(str(folder / n))
    return out


def _stop(proc: subprocess.Popen[bytes]) -> None:
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=15)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait(timeout=15)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """A dask scheduler and two dask workers (each its own process group) on 127.0.0.1."""
    home = tmp_path_factory.mktemp("cluster")
    (home / "corpus_faults.py").write_text(FAULTS)
    sched_file = home / "scheduler.json"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(home)]),
               DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="1",
               DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION="1.0",
               DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED="False")
    procs: list[subprocess.Popen[bytes]] = []
    log = open(home / "cluster.log", "wb")
    try:
        procs.append(subprocess.Popen(
            [str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", str(sched_file),
             "--idle-timeout", "900"],  # gone even if this test process is killed
            env=env, cwd=home, stdout=log, stderr=log, start_new_session=True))
        deadline = time.monotonic() + 60
        while not sched_file.exists() and time.monotonic() < deadline:
            assert procs[0].poll() is None, "the scheduler exited"
            time.sleep(0.2)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for i in range(2):
            procs.append(subprocess.Popen(
                [str(BIN / "dask"), "worker", address, "--nthreads", "1", "--nworkers", "1",
                 "--host", "127.0.0.1", "--no-dashboard", "--name", f"w{i}",
                 "--death-timeout", "60",
                 "--local-directory", str(home / f"w{i}")],
                env=env, cwd=home, stdout=log, stderr=log, start_new_session=True))
        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for p in reversed(procs):
            _stop(p)
        log.close()


@pytest.fixture()
def client(cluster: str) -> Iterator[Client]:
    with Client(cluster, timeout="30s") as c:
        c.wait_for_workers(2, timeout=120)  # a test may have killed workers: wait for the nanny
        yield c


def _all_corpus(step_corpus: list[Path]) -> dict[str, Path]:
    """Every STEP file of the shared corpus folder, any case of suffix."""
    return {p.name: p for p in sorted(step_corpus[0].parent.iterdir())
            if discover.is_step_name(p.name)}


def _stored(out: Path) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    return (files_dataset(out).to_table().to_pylist(),
            curves_dataset(out).to_table().to_pylist())


# -- without a cluster --------------------------------------------------------------------------

@pytest.mark.parametrize("module", ["discover", "header", "rows"])
def test_docstring_examples(module: str) -> None:
    import doctest
    import importlib

    mod = importlib.import_module(f"splinecad.validation.corpus.{module}")
    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0

def test_discovery_streams_folders_and_list_files(tmp_path: Path) -> None:
    (tmp_path / "a" / "b").mkdir(parents=True)
    for name in ["a/x.STEP", "a/b/y.stp", "a/b/skip.txt", "z.p21", "a/b/w.Step"]:
        (tmp_path / name).write_text("")
    (tmp_path / "a" / "link.step").symlink_to(tmp_path / "z.p21")
    found = [os.path.relpath(p, tmp_path) for p in discover.iter_files([tmp_path])]
    assert found == ["z.p21", "a/link.step", "a/x.STEP", "a/b/w.Step", "a/b/y.stp"]
    listing = tmp_path / "list.txt"
    listing.write_text(f"# corpus\n\n{tmp_path / 'z.p21'}\n{tmp_path / 'a' / 'b'}\nmissing.stp\n")
    got = list(discover.iter_files([], files_from=listing))
    assert got == [str(tmp_path / "z.p21"), str(tmp_path / "a/b/w.Step"),
                   str(tmp_path / "a/b/y.stp"), os.path.abspath("missing.stp")]
    it = discover.iter_files([tmp_path])
    assert isinstance(it, Iterator)  # a generator: nothing is listed before it is asked for
    with pytest.raises(ValueError, match="batch size"):
        list(discover.batched([1], 0))


def test_exporter_from_header(step_corpus: list[Path]) -> None:
    got = {n: header.file_exporter(p) for n, p in _all_corpus(step_corpus).items()}
    assert got["Voron-0__VHB_DIN_Mount.STEP"] == ("SolidWorks 2020", "SolidWorks")
    assert got["occt__bug27453_165-174_piattello.stp"][1] == "NX"
    assert got["kicadStepUpMod__led0603.step"] == ("FreeCAD", "FreeCAD")
    text = ("HEADER;FILE_NAME('it''s; (odd)',/* t */ '2020',('a','b'),(''),'pre',"
            "'\\X2\\00C400D6\\X0\\ CAD',''); ENDSEC;")
    assert header.parse_header(text)["originating_system"] == "ÄÖ CAD"
    assert header.parse_header(text)["name"] == "it's; (odd)"
    assert header.file_exporter("/no/such/file.step") == ("", "")


def test_store_refuses_to_overwrite_and_cleans_partial_parts(tmp_path: Path) -> None:
    out = tmp_path / "store"
    entry = {"file": "/x/a.step", "status": "error", "reason": "no such file", "curves": []}
    store = CorpusStore(out)
    store.add(*rows.audit_rows(entry))
    store.close()
    with pytest.raises(CorpusError, match="--resume"):
        CorpusStore(out)
    # a run that died between its curves part and its files part leaves an orphan
    orphan = out / "curves" / "part-000002.parquet"
    shutil.copyfile(out / "curves" / "part-000001.parquet", orphan)
    (out / "files" / "part-000003.tmp").write_bytes(b"half")
    again = CorpusStore(out, resume=True)
    assert not orphan.exists() and not list((out / "files").glob("*.tmp"))
    ids = np.array([rows.file_id("/x/a.step"), rows.file_id("/x/b.step")])
    assert again.is_done(ids).tolist() == [True, False]


# -- on the cluster ------------------------------------------------------------------------------

def test_cluster_gives_the_local_verdicts(client: Client, base_step: Path, tmp_path: Path,
                                          step_corpus: list[Path]) -> None:
    folder = tmp_path / "corpus"
    files = _copies(base_step, folder / "gen", ["g1.step", "g2.stp"])
    real = _all_corpus(step_corpus)
    (folder / "real").mkdir()
    for name in REAL:
        (folder / "real" / name).symlink_to(real[name])
        files.append(str(folder / "real" / name))
    (folder / "junk.step").write_text("ISO-10303-21;\nHEADER;\nnot a step file\n")
    files.append(str(folder / "junk.step"))
    out = tmp_path / "out"
    summary = run_corpus([folder], out=out, client=client, time_limit=300)
    assert summary.files == len(files) and not summary.interrupted and summary.workers == 2
    frows, crows = _stored(out)
    assert sorted(r["file"] for r in frows) == sorted(files)
    workers = {r["worker"] for r in frows}
    assert len(workers) == 2, workers  # both workers took part
    for path in files:  # the same audit in this process (the workers' processes run it so)
        local_file, local_curves = rows.audit_rows(audit_file(path, isolate=False))
        (f,) = [r for r in frows if r["file"] == path]
        for key in ("status", "quality", "kernel", "curves", "failed_curves", "warned_curves"):
            assert f[key] == local_file[key], (path, key)
        got = sorted((c for c in crows if c["file"] == path), key=lambda c: c["index"])
        assert len(got) == len(local_curves)
        for a, b in zip(got, local_curves):
            for key in ("index", "degree", "poles", "rational", "form", "multiplicities",
                        "continuity_measured", "status", "quality", "kernel", "warnings"):
                assert a[key] == b[key], (path, a["index"], key)
    by_name = {Path(r["file"]).name: r for r in frows}
    assert by_name["junk.step"]["status"] == "error" and by_name["junk.step"]["reason"]
    assert by_name["Voron-0__VHB_DIN_Mount.STEP"]["exporter_family"] == "SolidWorks"
    assert by_name["g1.step"]["curves"] == 3 and by_name["g1.step"]["size_bytes"] > 0


def test_cli_with_scheduler_writes_store_and_report(cluster: str, base_step: Path,
                                                    tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    import dask

    from splinecad.cli import main

    folder = tmp_path / "in"
    _copies(base_step, folder / "x", ["a.step", "b.step"])
    (folder / "x" / "broken.stp").write_text("garbage")
    out = tmp_path / "res"
    cmd = [sys.executable, "-m", "splinecad.cli", "validate", str(folder), "--scheduler",
           cluster, "--out", str(out)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300,
                         env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert res.returncode == 1, res.stdout + res.stderr  # broken.stp is an error
    assert "3 file(s) audited" in res.stdout and "1 error" in res.stdout
    report = json.loads((out / "report.json").read_text())
    assert report["files"] == 3 and report["status"]["error"] == 1 and report["curves"] == 6
    assert report["degree_hist"] == {"2": 4, "3": 2}
    page = (out / "report.html").read_text()
    assert "broken.stp" in page and "hist_degree.png" in page
    assert (out / "hist_agreement.png").stat().st_size > 1000
    assert any(c.get("picture") for c in report["worst_curves"])
    capsys.readouterr()
    with dask.config.set({"distributed.comm.timeouts.connect": "2s"}):
        code = main(["validate", str(folder), "--scheduler", "tcp://127.0.0.1:9", "--out",
                     str(tmp_path / "none")])
    assert code == 2 and "scheduler" in capsys.readouterr().err


def test_resume_after_an_interrupted_run(client: Client, base_step: Path,
                                         tmp_path: Path) -> None:
    names = [f"r{i:02d}.step" for i in range(12)]
    folder = tmp_path / "r"
    _copies(base_step, folder, names)

    def stop_after_five(row: dict[str, Any], summary: Any) -> None:
        if summary.files == 5:
            raise KeyboardInterrupt

    out = tmp_path / "out"
    first = run_corpus([folder], out=out, client=client, time_limit=60, batch=4,
                       on_result=stop_after_five)
    assert first.interrupted and first.files == 5
    assert len(_stored(out)[0]) == 5  # what was finished is stored
    with pytest.raises(CorpusError, match="--resume"):
        run_corpus([folder], out=out, client=client)
    second = run_corpus([folder], out=out, client=client, time_limit=60, resume=True)
    assert not second.interrupted and second.skipped == 5 and second.files == 7
    frows, crows = _stored(out)
    assert sorted(Path(r["file"]).name for r in frows) == names
    assert len(crows) == 3 * 12 and len({(c["file_id"], c["index"]) for c in crows}) == 36
    third = run_corpus([folder], out=out, client=client, resume=True)
    assert third.files == 0 and third.skipped == 12


def test_another_audit_function_reuses_the_warm_processes(client: Client, base_step: Path,
                                                          tmp_path: Path) -> None:
    before = client.run(idle_processes)
    files = _copies(base_step, tmp_path / "o", ["ok_1.step", "ok_2.step", "ok_3.step"])
    summary = run_corpus(files, out=tmp_path / "out", client=client, time_limit=60,
                         audit=FAULTY)
    assert summary.files == 3 and summary.by_status == {"ok": 3}
    after = client.run(idle_processes)
    assert set(before) == set(after)
    for w, procs in after.items():  # the same processes, switched to the other function
        assert [pid for pid, _ in procs] == [pid for pid, _ in before[w]], (before, after)
    specs = [spec for procs in after.values() for _, spec in procs]
    assert len(specs) == 2 and FAULTY in specs, after


def test_crash_retried_then_recorded_and_timeout(client: Client, base_step: Path,
                                                 tmp_path: Path) -> None:
    files = _copies(base_step, tmp_path / "c", ["crash_1.step", "hang_1.step", "ok_1.step",
                                                "ok_2.step", "ok_3.step"])
    out = tmp_path / "out"
    summary = run_corpus(files, out=out, client=client, time_limit=2.5, audit=FAULTY)
    by_name = {Path(r["file"]).name: r for r in _stored(out)[0]}
    assert summary.files == 5
    crash = by_name["crash_1.step"]
    assert crash["status"] == "crashed" and crash["attempts"] == 2
    assert "SIGSEGV" in crash["reason"], crash["reason"]
    hang = by_name["hang_1.step"]
    assert hang["status"] == "timeout" and "2.5 s" in hang["reason"]
    assert 2.5 <= hang["task_seconds"] < 60
    assert [by_name[f"ok_{i}.step"]["status"] for i in (1, 2, 3)] == ["ok"] * 3


def test_file_that_kills_its_worker_is_recorded_crashed(client: Client, base_step: Path,
                                                       tmp_path: Path) -> None:
    files = _copies(base_step, tmp_path / "k", ["ok_a.step", "killworker.step", "ok_b.step",
                                                "ok_c.step"])
    out = tmp_path / "out"
    summary = run_corpus(files, out=out, client=client, time_limit=60, audit=FAULTY)
    by_name = {Path(r["file"]).name: r for r in _stored(out)[0]}
    assert summary.files == 4 and set(by_name) == {Path(f).name for f in files}
    assert by_name["killworker.step"]["status"] == "crashed"
    assert "died" in by_name["killworker.step"]["reason"]
    assert {by_name[n]["status"] for n in ("ok_a.step", "ok_b.step", "ok_c.step")} == {"ok"}


def test_worker_killed_mid_run_costs_only_its_files(client: Client, base_step: Path,
                                                    tmp_path: Path) -> None:
    names = [f"slow_{i:02d}.step" for i in range(10)]
    files = _copies(base_step, tmp_path / "s", names)
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]
    killed = []

    def kill_one(row: dict[str, Any], summary: Any) -> None:
        if summary.files == 3 and not killed:
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    out = tmp_path / "out"
    summary = run_corpus(files, out=out, client=client, time_limit=60, audit=FAULTY,
                         on_result=kill_one)
    assert killed == [victim]
    frows, crows = _stored(out)
    assert summary.files == 10 and sorted(Path(r["file"]).name for r in frows) == names
    assert {r["status"] for r in frows} == {"ok"}  # in-flight files were run again elsewhere
    assert len(crows) == 3 * 10
    assert len({r["file_id"] for r in frows}) == 10


def test_cli_embedded_local_cluster(base_step: Path, tmp_path: Path,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    from splinecad.cli import main

    folder = tmp_path / "in"
    _copies(base_step, folder, ["a.step"])
    listing = tmp_path / "list.txt"
    listing.write_text(f"{folder / 'a.step'}\n")
    out = tmp_path / "res"
    # in this process (the console script itself is run by the --scheduler test)
    code = main(["validate", "--files-from", str(listing), "--out", str(out), "--jobs", "1",
                 "--no-pictures", "--no-progress"])
    printed = capsys.readouterr()
    assert code == 0, printed.out + printed.err
    assert "1 file(s) audited" in printed.out and "1 worker(s)" in printed.out
    (f,) = _stored(out)[0]
    assert f["status"] == "ok" and f["curves"] == 3


SLOW = pytest.mark.skipif(not os.environ.get("SPLINECAD_SLOW"),
                          reason="slow (200 audits: minutes): set SPLINECAD_SLOW=1")


@pytest.mark.slow
@SLOW
def test_200_files_worker_killed_and_resumed(client: Client, step_corpus: list[Path],
                                             tmp_path: Path) -> None:
    """The issue's acceptance run: the shared corpus 20 times under other names."""
    folder = tmp_path / "c200"
    folder.mkdir()
    for k in range(20):
        for p in _all_corpus(step_corpus).values():
            (folder / f"{k:02d}_{p.name}").symlink_to(p)
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[1]

    def events(row: dict[str, Any], summary: Any) -> None:
        if summary.files == 30:
            os.kill(victim, signal.SIGKILL)
        if summary.files == 120:
            raise KeyboardInterrupt

    out = tmp_path / "out"
    first = run_corpus([folder], out=out, client=client, on_result=events)
    assert first.interrupted and first.files == 120
    client.wait_for_workers(2, timeout=120)
    second = run_corpus([folder], out=out, client=client, resume=True)
    assert second.skipped == 120 and second.files == 80
    frows, _ = _stored(out)
    assert len(frows) == 200 == len({r["file_id"] for r in frows})
    # every copy of a file has the verdicts of its first copy
    by_source: dict[str, set[tuple[str, str, str, int]]] = {}
    for r in frows:
        key = r["name"][3:]
        by_source.setdefault(key, set()).add((r["status"], r["quality"], r["kernel"],
                                              r["curves"]))
    unstable = {k: v for k, v in by_source.items() if len(v) > 1}
    # the cornetta file's corrupted knot reads differently depending on process history
    assert set(unstable) <= {"occt__bug27693_cornetta-step.stp"}, unstable
