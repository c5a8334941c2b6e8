"""Audit a user's STEP files: every B-spline curve, what it is, and anything suspicious.

For each curve: degree, poles, knots and multiplicities, rational or not,
periodic / clamped / unclamped, the measured continuity at each knot, the
agreement of splinecad's evaluation with OCCT's (D0..D3 at random parameters
and at the knots, both limits), and warnings: degenerate spans (all of a span's
control points coincide), nearly coincident knots, extreme weight ratios, and
OCCT's reported continuity disagreeing with the measured one.

A missing or malformed file is reported with its reason; the other files are
still audited.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from splinecad import BSplineCurve
from splinecad import knots as _knots

from . import occt
from .cases import Case
from .checks import continuity, evaluation
from .checks.base import ERROR, FAIL, TOL, Context

#: Knots closer than this fraction of the domain are reported as nearly coincident.
NEAR_KNOT = 1e-8
#: Weight ratios above this are reported.
WEIGHT_RATIO = 1e6


def audit_curve(curve: BSplineCurve, label: str, index: int) -> dict[str, Any]:
    """Everything the audit says about one curve (JSON-ready)."""
    flat = curve.periodic_knots if curve.is_periodic else curve.knots
    assert flat is not None
    distinct, mults = _knots.multiplicities(flat)
    kind = "periodic" if curve.is_periodic else "clamped" if curve.is_clamped else "unclamped"
    info: dict[str, Any] = {
        "index": index, "degree": curve.degree, "poles": int(len(curve.periodic_control_points)),
        "knots": distinct.tolist(), "multiplicities": mults.tolist(),
        "rational": curve.is_rational, "form": kind, "domain": list(curve.domain),
        "size": curve.size, "warnings": [], "status": "ok"}
    ctx = Context(Case("step", index, 0, curve, label))
    warnings: list[str] = info["warnings"]
    # continuity at each interior knot
    u, m, jumps, measured = continuity.knot_jumps(ctx)
    info["continuity"] = [{"u": float(x), "multiplicity": int(k), "expected": int(curve.degree - k),
                           "measured": int(c)} for x, k, c in zip(u, m, measured)]
    cont = continuity.continuity(ctx)
    if cont.occt_discrepancy:
        warnings.append(f"OCCT continuity: {cont.occt_discrepancy}")
    if cont.status == FAIL:
        warnings.append(f"continuity below C^(p-m): {cont.detail}")
    # agreement with OCCT
    checks = [evaluation.eval_random(ctx), evaluation.eval_knots(ctx), evaluation.eval_scipy(ctx)]
    info["agreement"] = {r.check: {"status": r.status, "measured": r.measured,
                                   "tolerance": r.tolerance, "detail": r.detail,
                                   "occt_discrepancy": r.occt_discrepancy} for r in checks}
    worst = max((r.measured for r in checks if r.measured is not None), default=None)
    info["worst_agreement"] = worst
    if any(r.status in (FAIL, ERROR) for r in checks):
        info["status"] = "fail"
    for r in checks:
        if r.occt_discrepancy:
            warnings.append(f"OCCT evaluation: {r.occt_discrepancy}")
    # suspicious structure
    p = curve.degree
    pts = curve.control_points
    k = curve.knots
    degenerate = [j for j in range(p, curve.n_control) if k[j] < k[j + 1]
                  and np.ptp(pts[j - p: j + 1], axis=0).max() <= TOL * ctx.scale]
    if degenerate:
        warnings.append(f"{len(degenerate)} degenerate span(s) (all control points coincide),"
                        f" first on [{k[degenerate[0]]:.17g}, {k[degenerate[0] + 1]:.17g}]")
    gaps = np.diff(distinct)
    near = np.flatnonzero(gaps < NEAR_KNOT * ctx.length)
    if near.size:
        g = float(gaps[near].min())
        warnings.append(f"{near.size} pair(s) of nearly coincident knots, smallest gap"
                        f" {g:.3e} ({g / ctx.length:.1e} of the domain)")
    if curve.weights is not None:
        ratio = float(curve.weights.max() / curve.weights.min())
        if ratio > WEIGHT_RATIO:
            warnings.append(f"weight ratio {ratio:.2e}")
    if curve.is_clamped and (np.allclose(pts[0], pts[1], rtol=0, atol=TOL * ctx.scale)
                             or np.allclose(pts[-1], pts[-2], rtol=0, atol=TOL * ctx.scale)):
        warnings.append("a zero end leg: the end tangent vanishes")
    return info


def audit_file(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Audit one STEP file; a missing or unreadable file gives status "error" and the reason."""
    src = Path(path)
    entry: dict[str, Any] = {"file": str(src), "status": "ok", "curves": [], "reason": ""}
    t0 = time.perf_counter()
    if not src.is_file():
        entry.update(status="error", reason="no such file" if not src.exists() else "not a file")
        return entry
    try:
        from .runner import _quiet_stdout

        with _quiet_stdout():
            curves = occt.read_step_curves(str(src))
    except Exception as exc:  # any reader failure is this file's finding
        entry.update(status="error", reason=f"{type(exc).__name__}: {exc}")
        return entry
    for i, curve in enumerate(curves):
        try:
            entry["curves"].append(audit_curve(curve, f"{src.name}#{i}", i))
        except Exception as exc:
            entry["curves"].append({"index": i, "status": "error",
                                    "warnings": [f"{type(exc).__name__}: {exc}"]})
    if any(c["status"] != "ok" for c in entry["curves"]):
        entry["status"] = "fail"
    entry["seconds"] = round(time.perf_counter() - t0, 3)
    return entry


def _row(entry: dict[str, Any]) -> list[str]:
    name = Path(entry["file"]).name
    if entry["status"] == "error":
        return [name, "-", "-", "-", "-", "-", "-", f"ERROR: {entry['reason']}"]
    curves = entry["curves"]
    ok = [c for c in curves if "degree" in c]
    degrees = sorted({c["degree"] for c in ok})
    forms: dict[str, int] = {}
    for c in ok:
        forms[c["form"]] = forms.get(c["form"], 0) + 1
    worst = max((c["worst_agreement"] for c in ok if c.get("worst_agreement") is not None),
                default=None)
    warn = sum(len(c.get("warnings", [])) for c in curves)
    return [name, str(len(curves)),
            ",".join(map(str, degrees)) or "-",
            str(sum(c["rational"] for c in ok)),
            " ".join(f"{k}:{v}" for k, v in sorted(forms.items())) or "-",
            "-" if worst is None else f"{worst:.1e}", str(warn),
            "ok" if entry["status"] == "ok" else "FAIL"]


def format_table(entries: list[dict[str, Any]]) -> str:
    head = ["file", "curves", "degrees", "rational", "forms", "vs OCCT", "warnings", "status"]
    rows = [head] + [_row(e) for e in entries]
    widths = [max(len(r[i]) for r in rows) for i in range(len(head) - 1)]
    lines = []
    for r in rows:
        lines.append("  ".join(f"{c:<{w}}" for c, w in zip(r, widths)) + "  " + r[-1])
    return "\n".join(lines)


def validate_files(files: list[str], *, report_dir: str | os.PathLike[str] = "validation-report",
                   out: Any = None, progress: bool = True) -> int:
    """Audit STEP files, print the table, write the report; exit code 0 when all are clean."""
    from . import report
    from .runner import _bar

    stream = out if out is not None else sys.stdout
    folder = report.prepare_report_dir(report_dir)
    entries = []
    bar = _bar(len(files), progress)
    try:
        for f in files:
            entries.append(audit_file(f))
            bar.update(1)
    finally:
        bar.close()
    table = format_table(entries)
    print(table, file=stream)
    for e in entries:
        for c in e["curves"]:
            for w in c.get("warnings", [])[:3]:
                print(f"  {Path(e['file']).name} curve {c['index']}: {w}", file=stream)
    bad = [e for e in entries if e["status"] != "ok"]
    n_curves = sum(len(e["curves"]) for e in entries)
    headline = (f"{len(entries)} file(s), {n_curves} B-spline curve(s): {len(bad)} file(s) with"
                " errors or failures")
    print(headline, file=stream)
    payload = {"schema": report.SCHEMA_VERSION, "kind": "audit", "tolerance": TOL,
               "passed": not bad, "headline": headline, "files": entries}
    report.write_json(folder, payload)
    _write_audit_html(folder, payload, table)
    print(f"report: {folder / 'report.html'}", file=stream)
    return 0 if not bad else 1


def _write_audit_html(folder: Path, payload: dict[str, Any], table: str) -> None:
    import html

    from splinecad.errors import ReportError

    esc = html.escape
    parts = ["<!doctype html><html><head><meta charset='utf-8'><title>splinecad STEP audit"
             "</title></head><body style='font-family:sans-serif'>",
             f"<h1>STEP audit: {'clean' if payload['passed'] else 'problems found'}</h1>",
             f"<p>{esc(payload['headline'])}</p><pre>{esc(table)}</pre>"]
    for e in payload["files"]:
        parts.append(f"<h2>{esc(e['file'])}</h2>")
        if e["status"] == "error":
            parts.append(f"<p>ERROR: {esc(e['reason'])}</p>")
            continue
        parts.append("<table border=1 cellspacing=0 cellpadding=3><tr><th>#</th><th>degree"
                     "</th><th>poles</th><th>form</th><th>rational</th><th>knots x mult</th>"
                     "<th>measured continuity</th><th>vs OCCT</th><th>warnings</th></tr>")
        for c in e["curves"]:
            if "degree" not in c:
                parts.append(f"<tr><td>{c['index']}</td><td colspan=8>"
                             f"{esc('; '.join(c['warnings']))}</td></tr>")
                continue
            km = ", ".join(f"{k:.6g}x{m}" for k, m in zip(c["knots"], c["multiplicities"]))
            cont = ", ".join(f"C{x['measured']}" for x in c["continuity"]) or "-"
            wa = c.get("worst_agreement")
            parts.append(f"<tr><td>{c['index']}</td><td>{c['degree']}</td><td>{c['poles']}"
                         f"</td><td>{c['form']}</td><td>{c['rational']}</td><td>{esc(km)}</td>"
                         f"<td>{esc(cont)}</td><td>{'-' if wa is None else f'{wa:.1e}'}</td>"
                         f"<td>{esc('; '.join(c['warnings']))}</td></tr>")
        parts.append("</table>")
    parts.append("</body></html>")
    try:
        (folder / "report.html").write_text("".join(parts))
    except OSError as exc:
        raise ReportError(f"cannot write {folder / 'report.html'}: {exc}") from None
