"""From one file's audit (``validation.audit.audit_file``) to the corpus store's rows.

:func:`audit_rows` is the one place that knows the shape of the audit's dict:
one row per file and one per curve, plain Python values whose columns are
:data:`FILE_COLUMNS` and :data:`CURVE_COLUMNS` (their Arrow types are in
:mod:`validation.corpus.store`).  Everything downstream (store, report, CLI)
reads only these rows.

Verdicts.  Every curve and file gets two verdicts, ``quality`` (what the file
says: gaps, kinks, degenerate spans, near-coincident knots...) and ``kernel``
(splinecad agrees with OCCT), each "ok", "warn", "fail" or "error", and an
overall ``status``.  A file's status is one of "ok", "fail" (a curve failed),
"error" (unreadable, reason given), "timeout" (no result within the time
limit) or "crashed" (the audit process died, twice).

Examples
--------
>>> entry = {"file": "/d/a.step", "status": "ok", "reason": "", "seconds": 0.5, "curves": [
...     {"index": 0, "degree": 3, "poles": 4, "knots": [0.0, 1.0], "multiplicities": [4, 4],
...      "rational": False, "form": "clamped", "domain": [0.0, 1.0], "size": 2.0,
...      "warnings": [], "status": "ok", "continuity": [], "worst_agreement": 1e-16,
...      "agreement": {"eval_random": {"status": "pass", "measured": 1e-16, "tolerance": 1e-12}}}]}
>>> f, cs = audit_rows(entry)
>>> f["status"], f["curves"], f["quality"], f["kernel"], cs[0]["degree"], cs[0]["kernel"]
('ok', 1, 'ok', 'ok', 3, 'ok')
>>> new = {"file": "/d/c.step", "status": "warn", "reason": "", "problems": [], "curves": [
...     {"index": 0, "entity": 1144, "edges": [{"edge": 7}], "degree": 3, "poles": 4,
...      "multiplicities": [4, 4], "form": "clamped", "status": "warn", "warnings": ["kink"],
...      "quality": {"status": "warn", "errors": [], "knot_continuity": [
...          {"expected": 2, "parametric": "inf", "geometric": 2}]},
...      "kernel": {"status": "ok", "vs_occt": 0.03, "vs_scipy": 0.5}}]}
>>> f, (c,) = audit_rows(new)
>>> f["status"], f["quality"], f["kernel"], c["entity"], c["edges"], c["vs_occt"]
('warn', 'warn', 'ok', '#1144', 1, 0.03)
>>> c["continuity_measured"] == [C_INF], c["agreement_unit"]
(True, 'bound')
>>> failed_rows("/d/b.step", "crashed", "killed by SIGSEGV twice")[0]["status"]
'crashed'
"""

from __future__ import annotations

import hashlib
import os
from typing import Any

FILE_COLUMNS = ["file_id", "file", "name", "size_bytes", "exporter", "exporter_family",
                "status", "quality", "kernel", "reason", "problems", "curves", "failed_curves",
                "warned_curves", "worst_agreement", "seconds", "cpu_seconds", "task_seconds",
                "attempts", "worker"]
CURVE_COLUMNS = ["file_id", "file", "index", "entity", "edges", "product", "degree", "poles",
                 "rational", "form", "periodic", "knots", "multiplicities",
                 "continuity_expected", "continuity_measured", "continuity_geometric",
                 "continuity_deficit", "domain_lo", "domain_hi", "size", "vs_occt", "vs_scipy",
                 "exact_splinecad", "exact_occt", "agreement_unit", "status", "quality",
                 "kernel", "warnings"]

#: File statuses, from best to worst.
STATUSES = ["ok", "warn", "fail", "error", "timeout", "crashed"]
VERDICTS = ["ok", "warn", "fail", "error"]
#: ``continuity_measured`` of a knot where both sides are the same polynomial (C-infinity).
C_INF = 99


def file_id(path: str) -> int:
    """A stable signed 64-bit id of a file's path (the store's join and resume key).

    >>> file_id("/a/b.step") == file_id("/a/b.step") != file_id("/a/c.step")
    True
    """
    digest = hashlib.blake2b(os.fsencode(path), digest_size=8).digest()
    return int.from_bytes(digest, "little", signed=True)


def _worst(verdicts: list[str]) -> str:
    return max(verdicts, key=VERDICTS.index, default="ok")


def _verdict(value: Any, default: str) -> str:
    # the audit's own verdict words, mapped onto ok/warn/fail/error
    if isinstance(value, dict):
        value = value.get("verdict", value.get("status"))
    if not isinstance(value, str):
        return default
    v = value.lower()
    return {"pass": "ok", "passed": "ok", "ok": "ok", "warn": "warn", "warning": "warn",
            "n/a": "ok", "skip": "ok", "occt": "warn", "fail": "fail", "failed": "fail",
            "error": "error"}.get(v, default)


def _float(x: Any) -> float | None:
    return None if x is None else float(x)


def _order(x: Any) -> int | None:
    if x is None:
        return None
    if isinstance(x, str) or (isinstance(x, float) and x == float("inf")):
        return C_INF if str(x).lower().startswith("inf") else None
    return int(x)


def _continuity(c: dict[str, Any]) -> tuple[list[Any], list[Any], list[Any]]:
    """(expected, measured parametric, measured geometric) continuity per knot."""
    if "continuity" in c:  # C^k measured from the jumps; k = degree means the same polynomial
        rows = c["continuity"] or []
        p = c.get("degree")
        return ([_order(k.get("expected")) for k in rows],
                [C_INF if p is not None and int(k["measured"]) >= p else _order(k["measured"])
                 for k in rows], [None for _ in rows])
    rows = (c.get("quality") or {}).get("knot_continuity") or [] \
        if isinstance(c.get("quality"), dict) else []
    return ([_order(k.get("expected")) for k in rows],
            [_order(k.get("parametric", k.get("measured"))) for k in rows],
            [_order(k.get("geometric")) for k in rows])


def _agreement(c: dict[str, Any]) -> dict[str, Any]:
    kern = c.get("kernel")
    if isinstance(kern, dict):  # in units of the kernel's own error bound
        return {"vs_occt": _float(kern.get("vs_occt")), "vs_scipy": _float(kern.get("vs_scipy")),
                "exact_splinecad": _float(kern.get("exact_splinecad")),
                "exact_occt": _float(kern.get("exact_occt")), "agreement_unit": "bound"}
    checks = c.get("agreement") or {}
    occ = [r.get("measured") for k, r in checks.items() if k != "eval_scipy"]
    occ = [x for x in occ if x is not None]
    return {"vs_occt": _float(max(occ)) if occ else _float(c.get("worst_agreement")),
            "vs_scipy": _float((checks.get("eval_scipy") or {}).get("measured")),
            "exact_splinecad": None, "exact_occt": None,
            "agreement_unit": "relative" if checks else None}


def curve_row(fid: int, path: str, c: dict[str, Any]) -> dict[str, Any]:
    """The store's row of one audited curve (``c`` is one of ``audit_file(...)["curves"]``)."""
    warnings = [str(w) for w in c.get("warnings", [])]
    status = str(c.get("status", "error"))
    if isinstance(c.get("quality"), dict):
        warnings += [f"error: {e}" for e in c["quality"].get("errors", [])
                     if f"error: {e}" not in warnings]
    agreement = c.get("agreement") or {}
    if status == "error":
        kernel = "error"
    elif "kernel" in c:
        kernel = _verdict(c["kernel"], "error")
    else:
        checks = [_verdict(r, "error") for r in agreement.values()]
        kernel = "fail" if any(v in ("fail", "error") for v in checks) else "ok"
    if status == "error":
        quality = "error"
    elif "quality" in c:
        quality = _verdict(c["quality"], "warn")
    else:
        quality = "warn" if warnings else "ok"
    expected, measured, geometric = _continuity(c)
    deficit = max((e - m for e, m in zip(expected, measured) if e is not None and m is not None),
                  default=None)
    domain = c.get("domain") or [None, None]
    entity = c.get("entity", c.get("entity_id"))
    return {
        "file_id": fid, "file": path, "index": int(c.get("index", -1)),
        "entity": None if entity is None else f"#{entity}" if isinstance(entity, int)
        else str(entity),
        "edges": None if "edges" not in c else len(c["edges"] or []),
        "product": None if not c.get("product") else str(c["product"]),
        "degree": c.get("degree"), "poles": c.get("poles"), "rational": c.get("rational"),
        "form": c.get("form"), "periodic": None if "form" not in c else c["form"] == "periodic",
        "knots": None if "knots" not in c else len(c["knots"]),
        "multiplicities": c.get("multiplicities"),
        "continuity_expected": expected, "continuity_measured": measured,
        "continuity_geometric": geometric, "continuity_deficit": deficit,
        "domain_lo": _float(domain[0]), "domain_hi": _float(domain[1]),
        "size": _float(c.get("size")), **_agreement(c),
        "status": status, "quality": quality, "kernel": kernel,
        "warnings": warnings,
    }


def audit_rows(entry: dict[str, Any], *, size_bytes: int | None = None, exporter: str = "",
               family: str = "", task_seconds: float | None = None, attempts: int = 1,
               worker: str = "") -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """(file row, curve rows) of one ``audit_file`` result: the adapter to the audit's dict."""
    path = str(entry["file"])
    fid = file_id(path)
    curves = [curve_row(fid, path, c) for c in entry.get("curves", [])]
    status = str(entry.get("status", "error"))
    if status not in STATUSES:
        status = "fail" if status == "failed" else "error"
    if status == "error":
        quality = kernel = "error"
    else:
        quality = _verdict(entry.get("quality"), _worst([c["quality"] for c in curves]))
        kernel = _verdict(entry.get("kernel"), _worst([c["kernel"] for c in curves]))
    worst = max((c["vs_occt"] for c in curves if c["vs_occt"] is not None), default=None)
    row = {
        "file_id": fid, "file": path, "name": os.path.basename(path), "size_bytes": size_bytes,
        "exporter": exporter, "exporter_family": family, "status": status,
        "quality": quality, "kernel": kernel, "reason": str(entry.get("reason") or ""),
        "problems": len(entry.get("problems") or []), "curves": len(curves),
        "failed_curves": sum(c["status"] in ("fail", "error") for c in curves),
        "warned_curves": sum(bool(c["warnings"]) for c in curves),
        "worst_agreement": worst, "seconds": _float(entry.get("seconds")),
        "cpu_seconds": _float(entry.get("cpu_seconds")),
        "task_seconds": task_seconds, "attempts": attempts, "worker": worker,
    }
    return row, curves


def failed_rows(path: str, status: str, reason: str, *, size_bytes: int | None = None,
                exporter: str = "", family: str = "", task_seconds: float | None = None,
                attempts: int = 1, worker: str = "") -> tuple[dict[str, Any], list[Any]]:
    """The rows of a file whose audit gave no result (status "timeout", "crashed" or "error")."""
    entry = {"file": path, "status": status, "reason": reason, "curves": []}
    row, _ = audit_rows(entry, size_bytes=size_bytes, exporter=exporter, family=family,
                        task_seconds=task_seconds, attempts=attempts, worker=worker)
    row["quality"] = row["kernel"] = "error"
    return row, []
