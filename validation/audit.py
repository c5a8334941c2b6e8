"""Audit a user's STEP files: every B-spline curve, named by its entity, with two verdicts.

For each file: the problems of the file itself (syntax failures, non-finite
values, B-spline entities OCCT would refuse or that did not come through, each
naming its entity ``#id``; see :func:`splinecad.step.read_step`), then for each
B-spline curve entity: the edges that use it (``EDGE_CURVE`` ids, parameter
ranges, ``same_sense``), the solid and product it belongs to, degree, knots
(full precision) and multiplicities, and two verdicts
(:mod:`validation.audit_curve`):

- **file quality**: gaps, kinks, G1/G2 at knots and seams, nearly coincident
  knots, degenerate and tiny spans -- on the range the edges use;
- **kernel agreement**: splinecad vs OCCT within condition-aware bounds, exact
  arithmetic as referee; scipy in its own column.

Exit codes (:func:`exit_code`), bit flags that add up: 0 every file clean
(warnings do not fail), 1 a file could not be read or has problems (corruption),
4 a file-quality failure (a gap), 8 a kernel failure (splinecad outside its own
bound of the exact value); 2 is the command's usage / report-folder error.

Each file is audited in isolation (a reusable worker process, restarted when a
file crashes it) with a time limit, so one bad file never stops the others.
"""

from __future__ import annotations

import math
import os
import queue
import sys
import threading
import time
from pathlib import Path
from typing import Any

from .audit_curve import file_quality, kernel_agreement

#: Suffixes of the files a folder argument contributes (compared case-insensitively).
SUFFIXES = (".step", ".stp", ".p21")
#: Default report folder of the audit (never the battery's ``validation-report``).
REPORT_DIR = "step-audit-report"
#: Default time limit per file, in seconds.
TIMEOUT = 300.0

EXIT_OK, EXIT_UNREADABLE, EXIT_USAGE, EXIT_QUALITY, EXIT_KERNEL = 0, 1, 2, 4, 8

_WORKER: Any = None


def find_step_files(args: list[str]) -> list[str]:
    """Files and folders (searched recursively for .step/.stp/.p21, any case), in order;
    a missing path is kept (its audit says so)."""
    out: list[str] = []
    for a in args:
        p = Path(a)
        if p.is_dir():
            out += sorted(str(f) for f in p.rglob("*")
                          if f.is_file() and f.suffix.lower() in SUFFIXES)
        else:
            out.append(a)
    return out


def _curve_entry(i: int, recs: list[Any]) -> dict[str, Any]:
    rec = recs[0]
    c = rec.curve
    from splinecad import knots as _knots

    flat = c.periodic_knots if c.is_periodic else c.knots
    distinct, mults = _knots.multiplicities(flat)
    edges = [{"edge": r.edge_entity, "first": r.first, "last": r.last,
              "same_sense": r.same_sense, "reversed": r.reversed,
              "via": getattr(r, "via", None)} for r in recs]
    made = getattr(rec, "made_from", None)
    label = (f"#{rec.entity}" if rec.entity is not None else
             f"edge #{rec.edge_entity}" if rec.edge_entity is not None else
             f"curve {i} (made by OCCT's reader from #{made})" if made is not None else
             f"curve {i} (made by OCCT's reader)")
    entry: dict[str, Any] = {
        "index": i, "entity": rec.entity, "made_from": made, "label": label, "edges": edges,
        "solid": rec.solid, "product": rec.product, "in_file": rec.entity is not None,
        "degree": c.degree, "poles": int(len(c.periodic_control_points)),
        "knots": [float(x) for x in distinct], "multiplicities": [int(m) for m in mults],
        "rational": c.is_rational,
        "form": "periodic" if c.is_periodic else "clamped" if c.is_clamped else "unclamped",
        "domain": list(c.domain), "size": c.size}
    try:
        if rec.entity is None:  # e.g. a line OCCT's healing turned into a B-spline
            q = {"status": "n/a", "errors": [], "warnings": [], "range": list(c.domain),
                 "knot_continuity": [],
                 "note": "made by OCCT's reader: no B-spline curve entity of the file"
                         + (f" ({getattr(rec, 'via', None)})" if made is not None else "")}
        else:
            q = file_quality(c, edges)
    except Exception as exc:  # a finding about this curve, the others go on
        q = {"status": "fail", "errors": [f"quality check failed: {type(exc).__name__}: {exc}"],
             "warnings": [], "range": list(c.domain), "knot_continuity": []}
    try:
        k = kernel_agreement(c, seed=i)
    except Exception as exc:
        k = {"status": "fail", "vs_occt": None, "vs_scipy": None,
             "detail": f"agreement check failed: {type(exc).__name__}: {exc}"}
    entry["quality"], entry["kernel"] = q, k
    entry["warnings"] = list(q["warnings"]) + ([f"OCCT discrepancy: {k['detail']}"]
                                               if k["status"] == "occt" else [])
    failed = q["status"] == "fail" or k["status"] == "fail"
    entry["status"] = "fail" if failed else "warn" if entry["warnings"] else "ok"
    return entry


def audit_file(path: str | os.PathLike[str], *, isolate: bool = True,
               timeout: float = TIMEOUT) -> dict[str, Any]:
    """Audit one STEP file; a JSON-ready dict (see the module notes).

    ``isolate=True`` runs it in a reusable worker process with a time limit
    (``timeout`` seconds): a file that crashes or hangs gives status "error".
    ``isolate=False`` runs it in this process (``read_step`` still keeps OCCT's
    parser away from what its scan cannot clear).

    Status: "error" (missing, unreadable or corrupted: see ``problems`` /
    ``reason``), "fail" (a curve failed a verdict), "warn", "ok".
    """
    if isolate:
        global _WORKER
        from .audit_worker import AuditWorker

        if _WORKER is None:
            _WORKER = AuditWorker()
        return dict(_WORKER.audit(str(path), timeout))
    from splinecad.errors import StepFileError
    from splinecad.step import read_step

    src = Path(path)
    t0 = time.perf_counter()
    entry: dict[str, Any] = {"file": str(src), "path": str(src.resolve()), "status": "ok",
                             "reason": "", "problems": [], "curves": []}
    if not src.is_file():
        entry.update(status="error", reason="no such file" if not src.exists() else "not a file")
        return entry
    try:
        res = read_step(src, errors="collect", periodic=False)
    except StepFileError as exc:
        entry.update(status="error", reason=str(exc))
        return entry
    entry["problems"] = [{"entity": p.entity, "kind": p.kind, "reason": p.reason,
                          "line": p.line} for p in res.problems]
    entry["isolated_reader"] = res.isolated
    groups: dict[Any, list[Any]] = {}
    for j, rec in enumerate(res.curves):
        groups.setdefault(rec.entity if rec.entity is not None else ("edge", j), []).append(rec)
    entry["curves"] = [_curve_entry(i, recs) for i, recs in enumerate(groups.values())]
    if res.problems:
        entry["status"] = "error"
        entry["reason"] = f"{len(res.problems)} problem(s) in the file: {res.problems[0]}"
    elif any(c["status"] == "fail" for c in entry["curves"]):
        entry["status"] = "fail"
    elif any(c["status"] == "warn" for c in entry["curves"]):
        entry["status"] = "warn"
    entry["seconds"] = round(time.perf_counter() - t0, 3)
    return dict(_jsonable(entry))


def _jsonable(x: Any) -> Any:
    """Plain JSON values: numpy scalars as Python ones, NaN and infinities as strings."""
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if hasattr(x, "item") and not isinstance(x, (str, bytes)):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return x


def exit_code(entries: list[dict[str, Any]]) -> int:
    """The bit flags of the module notes for a list of audited files."""
    code = EXIT_OK
    for e in entries:
        if e["status"] == "error":
            code |= EXIT_UNREADABLE
        for c in e.get("curves", []):
            if c.get("quality", {}).get("status") == "fail":
                code |= EXIT_QUALITY
            if c.get("kernel", {}).get("status") == "fail":
                code |= EXIT_KERNEL
    return code


def audit_files(files: list[str], *, jobs: int = 1, timeout: float = TIMEOUT,
                isolate: bool = True, progress: Any = None) -> list[dict[str, Any]]:
    """Audit files on ``jobs`` worker processes (each file in isolation), in order."""
    if not isolate:
        out = []
        for f in files:
            out.append(audit_file(f, isolate=False))
            if progress is not None:
                progress.update(1)
        return out
    from .audit_worker import AuditWorker

    results: list[dict[str, Any] | None] = [None] * len(files)
    todo: queue.Queue[int] = queue.Queue()
    for i in range(len(files)):
        todo.put(i)
    lock = threading.Lock()

    def run() -> None:
        worker = AuditWorker()
        try:
            while True:
                try:
                    i = todo.get_nowait()
                except queue.Empty:
                    return
                results[i] = worker.audit(files[i], timeout)
                if progress is not None:
                    with lock:
                        progress.update(1)
        finally:
            worker.close()

    threads = [threading.Thread(target=run) for _ in range(max(1, min(jobs, len(files))))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return [r for r in results if r is not None]


def validate_files(files: list[str], *, report_dir: str | os.PathLike[str] | None = None,
                   out: Any = None, progress: bool = True, jobs: int | None = None,
                   timeout: float = TIMEOUT, isolate: bool = True) -> int:
    """Audit STEP files and folders, print the table and findings, write the report
    (``report_dir``, default ``step-audit-report``); returns the exit code."""
    from . import report
    from .audit_report import format_findings, format_table, write_html
    from .runner import _bar

    stream = out if out is not None else sys.stdout
    folder = report.prepare_report_dir(REPORT_DIR if report_dir is None else report_dir)
    paths = find_step_files(files)
    n_jobs = jobs if jobs is not None else max(1, min(2, os.cpu_count() or 1))
    t0 = time.perf_counter()
    bar = _bar(len(paths), progress)
    try:
        entries = audit_files(paths, jobs=n_jobs, timeout=timeout, isolate=isolate,
                              progress=bar)
    finally:
        bar.close()
    table = format_table(entries)
    print(table, file=stream)
    findings = format_findings(entries)
    if findings:
        print(findings, file=stream)
    code = exit_code(entries)
    n_curves = sum(len(e["curves"]) for e in entries)
    bad = [e for e in entries if e["status"] in ("error", "fail")]
    headline = (f"{len(entries)} file(s), {n_curves} B-spline curve(s): {len(bad)} file(s) with"
                f" errors or failures; exit code {code}")
    print(headline, file=stream)
    payload = {"schema": report.SCHEMA_VERSION, "kind": "audit", "passed": code == 0,
               "exit_code": code, "headline": headline, "files": entries,
               "seconds": round(time.perf_counter() - t0, 3),
               "exit_codes": {"0": "clean", "1": "unreadable or corrupted file",
                              "4": "file-quality failure", "8": "kernel failure"}}
    report.write_json(folder, payload)
    write_html(folder, payload, table)
    print(f"report: {folder / 'report.html'}", file=stream)
    return code
