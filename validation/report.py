"""The report: summary table (text), ``results.json`` and ``report.html`` with pictures.

``results.json`` of a battery (``"kind": "battery"``, ``"schema": 1``) holds ``seed``,
``cases_per_category``, ``categories``, ``checks`` (column order), ``tolerance``, ``jobs``,
``seconds``, ``passed``, ``headline``; ``summary[category][check]`` with the counts per
status (``pass``, ``fail``, ``error``, ``n/a``, ``skip``), ``occt_discrepancies``, ``worst``
(the largest measured figure among pass/fail results), ``worst_case``, ``tolerance`` and
``status``; the lists ``failures``, ``occt_discrepancies`` and ``skipped`` (each item
``case``, ``check``, ``text``); and ``cases``: every case's ``name``, ``category``,
``index``, ``description``, ``curve`` (degree, n_control, dim, rational, periodic, clamped,
domain, size), ``seconds`` and ``checks`` (each ``check``, ``status``, ``measured``,
``tolerance``, ``quantity``, ``count``, ``detail``, ``occt_discrepancy``, ``occt_figure``,
``extra``).  An audit (``"kind": "audit"``, see :mod:`validation.audit`) holds
``exit_code`` and ``files``: each ``file``, ``path``, ``status`` ("ok", "warn", "fail"
or "error"), ``reason``, ``problems`` (entity, kind, reason, line) and ``curves``
(entity, label, edges with ranges and same_sense, solid, product, degree, poles, knots,
multiplicities, rational, form, domain, size, ``quality`` and ``kernel`` verdicts,
warnings, status).
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import time
from pathlib import Path
from typing import Any

from splinecad.errors import ReportError

from .checks.base import ERROR, FAIL, NA, PASS, SKIP

SCHEMA_VERSION = 1


def prepare_report_dir(path: str | os.PathLike[str]) -> Path:
    """Create the report folder and prove it is writable, before any work starts.

    Raises
    ------
    ReportError
        When the folder cannot be created or written.
    """
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".splinecad-write-test"
        probe.write_bytes(b"ok")
        probe.unlink()
    except OSError as exc:
        raise ReportError(f"report folder {str(folder)!r} is not writable: {exc.strerror or exc}"
                          ) from None
    return folder


def summarize(cases: list[dict[str, Any]], checks: list[str]) -> dict[str, dict[str, Any]]:
    """category -> check -> counts, worst figure (of the cases that apply) and status."""
    out: dict[str, dict[str, Any]] = {}
    for case in cases:
        cat = out.setdefault(case["category"], {})
        for r in case["checks"]:
            cell = cat.setdefault(r["check"], {"pass": 0, "fail": 0, "n/a": 0, "skip": 0,
                                               "error": 0, "occt_discrepancies": 0,
                                               "worst": None, "worst_case": None,
                                               "tolerance": None})
            cell[r["status"]] = cell.get(r["status"], 0) + 1
            if r.get("occt_discrepancy"):
                cell["occt_discrepancies"] += 1
            m = _num(r.get("measured"))
            if r["status"] in (PASS, FAIL) and m is not None and (
                    cell["worst"] is None or m > cell["worst"]):
                cell["worst"], cell["worst_case"] = m, case["name"]
                cell["tolerance"] = r.get("tolerance")
    for cat in out.values():
        for cell in cat.values():
            cell["status"] = (FAIL if cell["fail"] or cell["error"] else
                              PASS if cell["pass"] else SKIP if cell["skip"] else NA)
    return out


def _num(v: Any) -> float | None:
    if v is None:
        return None
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def _cell_text(cell: dict[str, Any] | None) -> str:
    if cell is None:
        return "-"
    st = cell["status"]
    mark = "*" if cell["occt_discrepancies"] else ""
    if st in (PASS, FAIL):
        w = cell["worst"]
        fig = "inf" if w is not None and math.isinf(w) else f"{w:.0e}" if w else "0"
        return f"{'ok' if st == PASS else 'FAIL'} {fig}{mark}"
    if st == ERROR:
        return "ERROR"
    return f"{st}{mark}"


def format_table(summary: dict[str, dict[str, Any]], checks: list[str]) -> str:
    """The category x check table: pass/fail and the worst figure; * = OCCT discrepancy."""
    shown = [c for c in checks if any(c in cat for cat in summary.values())]
    width = max([len(c) for c in summary] + [8])
    cols = [max(len(c), 10) for c in shown]
    lines = [" ".join([f"{'category':<{width}}"] + [f"{c:>{w}}" for c, w in zip(shown, cols)])]
    for cat, cells in summary.items():
        row = [f"{cat:<{width}}"]
        for c, w in zip(shown, cols):
            row.append(f"{_cell_text(cells.get(c)):>{w}}")
        lines.append(" ".join(row))
    return "\n".join(lines)


def write_json(folder: Path, payload: dict[str, Any]) -> Path:
    path = folder / "results.json"
    try:
        path.write_text(json.dumps(payload, indent=1, default=_json_default))
    except OSError as exc:
        raise ReportError(f"cannot write {path}: {exc}") from None
    return path


def _json_default(obj: Any) -> Any:
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return str(obj)


_CSS = """
body{font-family:sans-serif;margin:1.5em;color:#222} table{border-collapse:collapse;font-size:12px}
td,th{border:1px solid #ccc;padding:2px 5px;text-align:right} th{background:#eee}
td.pass{background:#e5f5e0} td.fail,td.error{background:#fcbba1} td.skip{background:#fff7bc}
td.na{color:#999} td.cat{text-align:left;font-weight:bold} img{max-width:100%;margin:4px}
.figs{display:flex;flex-wrap:wrap} .fig{width:48%} pre{font-size:11px;white-space:pre-wrap}
"""


def write_html(folder: Path, payload: dict[str, Any],
               pictures: list[tuple[str, bytes]]) -> Path:
    """report.html with the summary table, findings and embedded PNG pictures."""
    summary = payload["summary"]
    checks = payload["checks"]
    esc = html.escape
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>splinecad validation"
             f"</title><style>{_CSS}</style></head><body>",
             f"<h1>splinecad validation: {'PASS' if payload['passed'] else 'FAIL'}</h1>",
             f"<p>{esc(payload['headline'])}</p>"]
    parts.append("<h2>Summary (worst figure per category and check; tolerance "
                 f"{payload['tolerance']:g} relative, * = OCCT discrepancy)</h2><table><tr>"
                 "<th>category</th>" + "".join(f"<th>{esc(c)}</th>" for c in checks) + "</tr>")
    for cat, cells in summary.items():
        parts.append(f"<tr><td class='cat'>{esc(cat)}</td>")
        for c in checks:
            cell = cells.get(c)
            cls = "na" if cell is None or cell["status"] == NA else cell["status"]
            tip = "" if cell is None else esc(
                f"pass {cell['pass']}, fail {cell['fail']}, error {cell['error']}, n/a"
                f" {cell['n/a']}, skip {cell['skip']}; worst case {cell['worst_case']}")
            parts.append(f"<td class='{cls}' title='{tip}'>{esc(_cell_text(cell))}</td>")
        parts.append("</tr>")
    parts.append("</table>")
    for title, key in (("Failures", "failures"), ("OCCT discrepancies", "occt_discrepancies"),
                       ("Skipped (not available)", "skipped")):
        items = payload.get(key, [])
        parts.append(f"<h2>{title} ({len(items)})</h2>")
        if items:
            parts.append("<pre>" + esc("\n".join(
                f"{i['case']} [{i['check']}] {i['text']}" for i in items[:300])) + "</pre>")
    parts.append("<h2>Pictures</h2><div class='figs'>")
    for title, png in pictures:
        data = base64.b64encode(png).decode("ascii")
        parts.append(f"<div class='fig'><h3>{esc(title)}</h3>"
                     f"<img src='data:image/png;base64,{data}' alt='{esc(title)}'></div>")
    parts.append("</div>")
    parts.append(f"<p><small>generated {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}"
                 "</small></p></body></html>")
    path = folder / "report.html"
    try:
        path.write_text("".join(parts))
    except OSError as exc:
        raise ReportError(f"cannot write {path}: {exc}") from None
    return path


def findings(cases: list[dict[str, Any]]) -> dict[str, list[dict[str, str]]]:
    """Lists of failures, OCCT discrepancies and skipped checks, for the report."""
    out: dict[str, list[dict[str, str]]] = {"failures": [], "occt_discrepancies": [],
                                            "skipped": []}
    for case in cases:
        for r in case["checks"]:
            if r["status"] in (FAIL, ERROR):
                out["failures"].append({
                    "case": case["name"], "check": r["check"],
                    "text": f"{r['status']}: measured {r.get('measured')} (tolerance"
                            f" {r.get('tolerance')}) {r.get('quantity', '')}; {r['detail']}"})
            if r.get("occt_discrepancy"):
                out["occt_discrepancies"].append({"case": case["name"], "check": r["check"],
                                                  "text": r["occt_discrepancy"]})
            if r["status"] == SKIP:
                out["skipped"].append({"case": case["name"], "check": r["check"],
                                       "text": r["detail"]})
    return out


#: Cases drawn in the report when they are part of the battery (pyvista renders are slow-ish).
REPRESENTATIVE = ("repeated/3", "periodic/4", "c2-periodic/1", "bezier-join/1", "clamped/2")
MAX_RENDERS = 3


def make_pictures(cases: list[dict[str, Any]], seed: int, checks: list[str],
                  tolerance: float) -> tuple[list[tuple[str, bytes]], list[str]]:
    """Renders of a few representative curves, their basis functions, the error plot.

    Returns the pictures and the problems met (a picture that cannot be drawn
    is reported, not fatal).
    """
    from splinecad import plot

    from .cases import make_case

    pictures: list[tuple[str, bytes]] = []
    problems: list[str] = []
    names = {c["name"] for c in cases if c["curve"]}
    chosen = [n for n in REPRESENTATIVE if n in names]
    if not chosen:
        chosen = [c["name"] for c in cases if c["curve"]][:1]
    for name in chosen[:MAX_RENDERS]:
        try:
            case = make_case(name, seed)
            pictures.append((f"{name}: {case.description}",
                             plot.render_curve(case.curve, title=name)))
            if len(pictures) <= 2:
                c = case.curve
                pictures.append((f"{name}: basis functions",
                                 plot.plot_basis(c.knots, c.degree, title=f"{name} basis")))
        except Exception as exc:  # pictures are a nicety; report and go on
            problems.append(f"picture of {name}: {type(exc).__name__}: {exc}")
    labels, figures = [], []
    for check in checks:
        vals = [float(r["measured"]) for c in cases for r in c["checks"]
                if r["check"] == check and r["status"] in (PASS, FAIL)
                and _num(r.get("measured")) is not None and math.isfinite(float(r["measured"]))
                and (r.get("tolerance") or 0) > 0]
        if vals:
            labels.append(check)
            figures.append(vals)
    try:
        pictures.append(("measured figures per check (one dot per case)",
                         plot.plot_errors(labels, figures, tolerance,
                                          title="relative figures vs tolerance")))
    except Exception as exc:
        problems.append(f"error plot: {type(exc).__name__}: {exc}")
    return pictures, problems
