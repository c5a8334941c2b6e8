"""Console table, findings and HTML report of the STEP audit (see :mod:`validation.audit`).

Files are shown by the shortest trailing part of their path that tells them apart
(two ``part.step`` in different folders are ``a/part.step`` and ``b/part.step``);
each failing or warned curve is listed with its entity id, the file, the reason and
the figure; the HTML report prints knots in full precision (``repr``).
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any


def display_names(entries: list[dict[str, Any]]) -> dict[str, str]:
    """Each entry's path -> the shortest trailing part of it that is unique."""
    paths = [Path(e.get("path") or e["file"]) for e in entries]
    out: dict[str, str] = {}
    for p in paths:
        parts = p.parts
        for k in range(1, len(parts) + 1):
            tail = Path(*parts[-k:])
            if sum(1 for q in paths if q.parts[-k:] == parts[-k:] and q != p) == 0:
                break
        out[str(p)] = str(tail)
    return out


def _name(e: dict[str, Any], names: dict[str, str]) -> str:
    return names.get(str(e.get("path") or e["file"]), e["file"])


def _fmt(x: Any) -> str:
    return "-" if x is None else f"{x:.2g}"


def _row(e: dict[str, Any], names: dict[str, str]) -> list[str]:
    name = _name(e, names)
    curves = e["curves"]
    if e["status"] == "error" and not curves:
        return [name, "-", "-", "-", "-", "-", str(len(e.get("problems", []))), "ERROR"]
    q = sum(c["quality"]["status"] in ("warn", "fail") for c in curves)
    qf = sum(c["quality"]["status"] == "fail" for c in curves)
    kf = sum(c["kernel"]["status"] == "fail" for c in curves)
    ko = sum(c["kernel"]["status"] == "occt" for c in curves)
    occ = [c["kernel"].get("vs_occt") for c in curves if c["kernel"].get("vs_occt") is not None]
    sci = [c["kernel"].get("vs_scipy") for c in curves if c["kernel"].get("vs_scipy") is not None]
    status = {"ok": "ok", "warn": "ok (warnings)", "fail": "FAIL", "error": "ERROR"}[e["status"]]
    return [name, str(len(curves)),
            f"{qf} fail, {q - qf} warn" if q else "ok",
            f"{kf} fail" if kf else (f"ok, {ko} OCCT off" if ko else "ok"),
            _fmt(max(occ, default=None)), _fmt(max(sci, default=None)),
            str(len(e.get("problems", []))), status]


def format_table(entries: list[dict[str, Any]]) -> str:
    """One line per file: curves, the two verdicts, worst agreement (in units of the bound:
    <= 1 passes), problems, status."""
    names = display_names(entries)
    head = ["file", "curves", "file quality", "kernel", "vs OCCT/bound", "vs scipy/bound",
            "problems", "status"]
    rows = [head] + [_row(e, names) for e in entries]
    widths = [max(len(r[i]) for r in rows) for i in range(len(head) - 1)]
    return "\n".join("  ".join(f"{c:<{w}}" for c, w in zip(r, widths)) + "  " + r[-1]
                     for r in rows)


def _where(c: dict[str, Any]) -> str:
    parts = []
    for ed in c.get("edges", [])[:3]:
        sense = {True: ", same sense", False: ", reversed sense"}.get(ed.get("same_sense"), "")
        edge = f"edge #{ed['edge']}" if ed.get("edge") is not None else "edge"
        if ed.get("via"):
            edge += f" via {ed['via']}"
        parts.append(f"{edge} [{ed['first']!r}, {ed['last']!r}]{sense}")
    more = len(c.get("edges", [])) - 3
    if more > 0:
        parts.append(f"+{more} edges")
    if c.get("solid"):
        parts.append(f"in {c['solid']}")
    if c.get("product"):
        parts.append(f"of {c['product']}")
    return "; ".join(parts)


def format_findings(entries: list[dict[str, Any]], limit: int = 200) -> str:
    """Every problem, failing and warned curve: file, entity, reason, figure."""
    names = display_names(entries)
    lines = []
    for e in entries:
        name = _name(e, names)
        if e["status"] == "error" and not e.get("problems"):
            lines.append(f"  {name}: ERROR: {e.get('reason', '')}")
        for p in e.get("problems", []):
            ent = f"#{p['entity']}" if p.get("entity") is not None else "file"
            line = f" (line {p['line']})" if p.get("line") else ""
            lines.append(f"  {name} {ent}{line}: {p['kind']}: {p['reason']}")
        for c in e["curves"]:
            if c["status"] == "ok":
                continue
            head = f"  {name} {c['label']} ({_where(c)})"
            for msg in c["quality"].get("errors", []):
                lines.append(f"{head}: FILE QUALITY FAIL: {msg}")
            if c["kernel"]["status"] == "fail":
                lines.append(f"{head}: KERNEL FAIL: {c['kernel']['detail']}")
            for msg in c["warnings"]:
                lines.append(f"{head}: warning: {msg}")
    if len(lines) > limit:
        lines = lines[:limit] + [f"  ... {len(lines) - limit} more lines in results.json"]
    return "\n".join(lines)


def write_html(folder: Path, payload: dict[str, Any], table: str) -> None:
    """report.html: the table, the findings, and per file every curve in full precision."""
    from splinecad.errors import ReportError

    esc = html.escape
    entries = payload["files"]
    names = display_names(entries)
    parts = ["<!doctype html><html><head><meta charset='utf-8'><title>splinecad STEP audit"
             "</title></head><body style='font-family:sans-serif'>",
             f"<h1>STEP audit: {'clean' if payload['passed'] else 'problems found'}</h1>",
             f"<p>{esc(payload['headline'])}</p><pre>{esc(table)}</pre>",
             "<p>Exit codes (added up): 0 clean, 1 unreadable or corrupted file, 4 file-quality"
             " failure, 8 kernel failure.  Agreement figures are in units of the rounding"
             " bound (&le; 1 passes).</p>",
             f"<h2>Findings</h2><pre>{esc(format_findings(entries, limit=10**6))}</pre>"]
    for e in entries:
        parts.append(f"<h2>{esc(_name(e, names))}</h2><p>{esc(e.get('path', e['file']))}</p>")
        if e.get("reason"):
            parts.append(f"<p>{esc(e['reason'])}</p>")
        if not e["curves"]:
            continue
        parts.append("<table border=1 cellspacing=0 cellpadding=3><tr><th>curve</th>"
                     "<th>edges, solid, product</th><th>degree</th><th>poles</th><th>form</th>"
                     "<th>rational</th><th>knots x multiplicity (full precision)</th>"
                     "<th>knot continuity</th><th>file quality</th><th>vs OCCT</th>"
                     "<th>vs scipy</th><th>findings</th></tr>")
        for c in e["curves"]:
            km = ", ".join(f"{k!r}x{m}" for k, m in zip(c["knots"], c["multiplicities"]))
            cont = ", ".join(
                f"{'seam' if r.get('seam') else repr(r['u'])}: "
                f"C{r['parametric']} G{r['geometric']}" for r in c["quality"]["knot_continuity"])
            k = c["kernel"]
            find = c["quality"].get("errors", []) + c["warnings"]
            if k["status"] == "fail":
                find.append(k["detail"])
            parts.append(
                f"<tr><td>{esc(c['label'])}</td><td>{esc(_where(c))}</td><td>{c['degree']}"
                f"</td><td>{c['poles']}</td><td>{c['form']}</td><td>{c['rational']}</td>"
                f"<td>{esc(km)}</td><td>{esc(cont) or '-'}</td>"
                f"<td>{c['quality']['status']}</td><td>{k['status']} {_fmt(k.get('vs_occt'))}"
                f"</td><td>{_fmt(k.get('vs_scipy'))}</td><td>{esc('; '.join(find))}</td></tr>")
        parts.append("</table>")
    parts.append("</body></html>")
    try:
        (folder / "report.html").write_text("".join(parts))
    except OSError as exc:
        raise ReportError(f"cannot write {folder / 'report.html'}: {exc}") from None
