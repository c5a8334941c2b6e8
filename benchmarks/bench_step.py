"""STEP reading and the STEP audit: how time grows with curves and file size.

Run: ``python benchmarks/bench_step.py`` (or through ``benchmarks/run.py step``);
needs the shared corpus at ../shared/corpus/step (skipped otherwise).

1. Per file: the pure-Python scan (syntax and B-spline entity checks) against
   OCCT's own ``STEPControl_Reader.ReadFile`` on the same file (MB/s, ratio), then
   ``read_step`` (scan + OCCT + naming) and the in-process audit of the file
   (``audit_file(isolate=False)``, warm).
2. A least-squares fit of the audit time per file: ``a + b * curves + c * MB``.
3. The whole corpus through ``validate_files`` with isolated workers, 1 and 2 jobs
   (the issue's target: within 30 s on 2 cores), and the per-file overhead of the
   warm worker (a tiny file through the worker vs in-process).

Measured 2026-12-15 on the shared 2-core machine under a load average of ~17 (about
eight sessions at once), so wall times are several times what an idle machine gives:

- per file (wall, loaded): scan 0.2-6.9 s, 4-7x OCCT's C++ parser on the same file;
  in-process audit ~ 3.5 s + 56 ms per curve + 14 s per MB (least-squares over the ten
  files; the scan and OCCT's transfer grow with MB, the verdicts with curves);
- earlier, at a lower load: scan 0.03-0.22 s per file (~7 MB/s);
- whole corpus, ``splinecad validate ../shared/corpus/step --jobs 2``: 19.3 s of CPU in
  all (``/usr/bin/time -v``: user 18.5 s + system 0.9 s, workers included), i.e. under
  10 s per core -- within the 30 s target on 2 idle cores; 2 min 54 s wall at 11% CPU
  share under that load;
- re-measured 2026-12-15 12:08 UTC after the reference-type check (splinecad/step_types.py)
  and the naming of every trj4 curve (the 185 quasi-uniform curves now get the file-quality
  verdicts too): ``/usr/bin/time -v splinecad validate ../shared/corpus/step --no-pictures``
  under a load average of 18.6-21.4: 1197 curves, exit 0, 6 min 11 s wall, 17.6 s of CPU
  (user 16.4 s + system 1.2 s, workers included), i.e. under the 30 s target on 2 idle cores;
  the per-file growth model above was not re-fitted at this load;
- warm worker: a tiny file costs 84 ms through the worker vs 120 ms in-process (no
  measurable isolation overhead; the target is < 0.2 s per file).

Re-measured 2026-12-15 14:46-14:49 UTC (``python benchmarks/bench_step.py``, load average
16.1 before, 14.2 after, 2 cores; code of main 3e1f8d9: every record named, seams OCCT adds
named by their face), 1197 curves:

- per file (wall, loaded): scan 0.04-1.0 s (1.3 MB/s), 2.2-8.3x OCCT's C++ parser (5.8 MB/s);
  ``read_step`` 0.15-3.9 s; in-process audit ~ 0.60 s + 5.8 ms per curve + 3.1 s per MB
  (least-squares over the ten files);
- whole corpus through the isolated workers: 35.5 s with 1 job, 30.1 s with 2 jobs (wall,
  under that load); ``splinecad validate ../shared/corpus/step --no-pictures`` (14:45 UTC,
  load 17.4 before / 16.7 after): 38.5 s wall, 15.7 s of CPU (``/usr/bin/time -v``: user
  15.0 s + system 0.6 s), exit 0 -- within the 30 s target on 2 idle cores;
- tiny file: warm worker 36.8 ms, in-process 19.2 ms (17.6 ms of isolation per file).

Re-measured 2026-12-15 16:50-16:58 UTC (``python benchmarks/bench_step.py``, load average
14.2 before, 10.7 after, 2 cores, two ``step_edits`` runs of the same session going; code of
branch ``step`` 857d51e: truncated files read, twin curves, seams and healed shells named),
1218 curves:

- per file (wall, loaded): scan 0.10-3.9 s (0.5 MB/s), 2.4-7.9x OCCT's C++ parser
  (2.4 MB/s); ``read_step`` 0.27-16.5 s; in-process audit fit ~ -2.5 s + 29 ms per curve +
  13.7 s per MB -- the negative intercept says the fit is load noise at this load, not a
  growth model (no quiet-machine fit was possible this session: the load never fell
  below ~8);
- whole corpus through the isolated workers: 134.5 s with 1 job, 75.3 s with 2 jobs (wall,
  under that load); ``/usr/bin/time -v splinecad validate ../shared/corpus/step
  --no-pictures`` (16:49:14-16:50:16 UTC, load 12.0 before / 14.0 after): 62.5 s wall,
  16.0 s of CPU (user 15.3 s + system 0.7 s, workers included), exit 0 -- about 8 s per
  core, within the 30 s target on 2 idle cores (not measured idle);
- tiny file: warm worker 84.0 ms, in-process 65.7 ms (18.3 ms of isolation per file).
"""

from __future__ import annotations

import io
import tempfile
import time
from pathlib import Path

import numpy as np
from _timing import median_time  # noqa: E402  (benchmarks/ is on sys.path)

CORPUS = Path(__file__).resolve().parents[2] / "shared" / "corpus" / "step"


def _files() -> list[Path]:
    return sorted(p for p in CORPUS.glob("*") if p.suffix.lower() in (".step", ".stp"))


def per_file() -> list[tuple[str, float, int, float, float, float, float]]:
    from OCP.STEPControl import STEPControl_Reader

    from splinecad.step import _quiet_messages, read_step
    from splinecad.step_syntax import check_bspline_curves, scan
    from splinecad.validation.audit import audit_file

    rows = []
    for path in _files():
        data = path.read_bytes()
        mb = len(data) / 1e6

        def scan_it(data: bytes = data) -> None:
            check_bspline_curves(scan(data))

        def occt_parse(path: Path = path) -> None:
            quiet = _quiet_messages()
            try:
                STEPControl_Reader().ReadFile(str(path))
            finally:
                quiet.close()

        t_scan = median_time(scan_it, 3)
        t_occt = median_time(occt_parse, 3)
        t_read = median_time(lambda path=path: read_step(path, errors="collect"), 1)
        t0 = time.perf_counter()
        entry = audit_file(path, isolate=False)
        t_audit = time.perf_counter() - t0
        rows.append((path.name, mb, len(entry["curves"]), t_scan, t_occt, t_read, t_audit))
    return rows


def fit(rows: list[tuple[str, float, int, float, float, float, float]]) -> np.ndarray:
    a = np.array([[1.0, r[2], r[1]] for r in rows])
    y = np.array([r[6] for r in rows])
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    return np.asarray(coef)


def whole_corpus(jobs: int) -> tuple[float, int, int]:
    from splinecad.validation.audit import validate_files

    with tempfile.TemporaryDirectory() as folder:
        t0 = time.perf_counter()
        code = validate_files([str(CORPUS)], report_dir=Path(folder) / "r", out=io.StringIO(),
                              progress=False, jobs=jobs)
        elapsed = time.perf_counter() - t0
        import json

        data = json.loads((Path(folder) / "r" / "results.json").read_text())
    return elapsed, code, sum(len(e["curves"]) for e in data["files"])


def worker_overhead() -> tuple[float, float]:
    from splinecad import BSplineCurve, knots, step
    from splinecad.validation.audit import audit_file
    from splinecad.validation.audit_worker import AuditWorker

    with tempfile.TemporaryDirectory() as folder:
        c = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]],
                         knots.clamped_uniform(4, 3), 3)
        path = str(step.write_step(c, Path(folder) / "c.step"))
        worker = AuditWorker()
        try:
            t_worker = median_time(lambda: worker.audit(path, 300), 7)
        finally:
            worker.close()
        t_inproc = median_time(lambda: audit_file(path, isolate=False), 7)
    return t_worker, t_inproc


def main() -> None:
    if not _files():
        print(f"corpus not found at {CORPUS}: skipped")
        return
    rows = per_file()
    print(f"{'file':38} {'MB':>5} {'curves':>6} {'scan s':>7} {'OCCT parse s':>12}"
          f" {'scan/OCCT':>9} {'read_step s':>11} {'audit s':>8}")
    for name, mb, n, ts, to, tr, ta in rows:
        print(f"{name:38} {mb:5.2f} {n:6d} {ts:7.3f} {to:12.3f} {ts / to:9.2f} {tr:11.3f}"
              f" {ta:8.3f}")
    a, b, c = fit(rows)
    total_mb = sum(r[1] for r in rows)
    print(f"scan: {total_mb / sum(r[3] for r in rows):.1f} MB/s; OCCT's parser:"
          f" {total_mb / sum(r[4] for r in rows):.1f} MB/s")
    print(f"audit time per file (in-process, warm) ~ {a:.3f} s + {b * 1e3:.2f} ms per curve"
          f" + {c:.2f} s per MB")
    t_worker, t_inproc = worker_overhead()
    print(f"tiny file: warm worker {t_worker * 1e3:.1f} ms, in-process {t_inproc * 1e3:.1f} ms"
          f" (isolation overhead {(t_worker - t_inproc) * 1e3:.1f} ms per file)")
    for jobs in (1, 2):
        elapsed, code, n = whole_corpus(jobs)
        print(f"whole corpus, {jobs} job(s), isolated workers: {elapsed:.1f} s for {n} curves"
              f" (exit code {code})")


if __name__ == "__main__":
    main()
