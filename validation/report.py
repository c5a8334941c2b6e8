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
``extra``); ``discrepancy_kinds``: the OCCT discrepancies grouped by kind (``kind``,
``title``, ``explanation``, ``count``, ``worst``, ``items``, ``snippet``: the file name of
the standalone OCP reproducer written next to results.json, ``snippet_source``);
``without_occt`` and ``picture_problems``.  The folder is written in a staging folder
and renamed into place at the end (:func:`staging_dir`, :func:`publish`).  An audit
(``"kind": "audit"``, see :mod:`validation.audit`) holds ``exit_code`` and ``files``:
each ``file``, ``path``, ``status`` ("ok", "warn", "fail" or "error"), ``reason``,
``problems`` (entity, kind, reason, line) and ``curves`` (entity, label, edges with
ranges and same_sense, solid, product, degree, poles, knots, multiplicities, rational,
form, domain, size, ``quality`` and ``kernel`` verdicts, warnings, status).
"""

from __future__ import annotations

import base64
import html
import json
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


def format_table(summary: dict[str, dict[str, Any]], checks: list[str], *,
                 width: int | None = None) -> str:
    """The category x check table (see :func:`validation.console.format_table`)."""
    from .console import format_table as table

    return table(summary, checks, width=width)


# -- the report folder: staged, then published in one rename ----------------------------
def staging_dir(path: str | os.PathLike[str]) -> Path:
    """A fresh, writable staging folder next to the report folder ``path``.

    Raises
    ------
    ReportError
        When the folder cannot be created there.
    """
    import tempfile

    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        if target.exists() and not target.is_dir():
            raise ReportError(f"report folder {str(target)!r} is not writable: it is a file")
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-", dir=target.parent))
        umask = os.umask(0)
        os.umask(umask)
        staging.chmod(0o777 & ~umask)  # mkdtemp's 0700 would make the report private
        return staging
    except OSError as exc:
        raise ReportError(f"report folder {str(target)!r} is not writable:"
                          f" {exc.strerror or exc}") from None


def publish(staging: Path, path: str | os.PathLike[str]) -> Path:
    """Move the finished report into place (an older report is replaced whole)."""
    import shutil

    target = Path(path)
    old = None
    try:
        if target.exists():
            old = target.with_name(f".{target.name}.old-{os.getpid()}")
            os.replace(target, old)
        os.replace(staging, target)
    except OSError as exc:
        if old is not None and not target.exists():
            os.replace(old, target)
        raise ReportError(f"cannot write the report folder {str(target)!r}: {exc}") from None
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    return target


def discard(staging: Path) -> None:
    """Remove an unfinished staging folder."""
    import shutil

    shutil.rmtree(staging, ignore_errors=True)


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
body{font-family:sans-serif;margin:1em 1.5em;color:#222}
table{border-collapse:collapse;font-size:12px}
td,th{border:1px solid #ccc;padding:2px 5px;text-align:right} th{background:#eee}
td.pass{background:#e5f5e0} td.fail,td.error{background:#fcbba1} td.skip{background:#fff7bc}
td.na{color:#999} td.cat{text-align:left;font-weight:bold} img{max-width:100%;margin:2px}
.figs{display:flex;flex-wrap:wrap;gap:6px} .fig{width:49%} .fig h3{font-size:13px;margin:4px 0}
pre{font-size:11px;white-space:pre-wrap;background:#f6f6f6;padding:6px}
.verdict-pass{color:#1a7f37} .verdict-fail{color:#b42318} p.legend{font-size:12px;color:#444}
"""


#: Records where the 3-D view and the pictures landed (``body[data-layout]``, CSS pixels),
#: for tools that check a rendered report (tests/test_report_browser.py).
_LAYOUT_JS = """
window.addEventListener('load', function(){
  var boxes = [];
  document.querySelectorAll('canvas, img.picture').forEach(function(e){
    var r = e.getBoundingClientRect();
    boxes.push({kind: e.tagName.toLowerCase(), x: r.left + window.scrollX,
                y: r.top + window.scrollY, w: r.width, h: r.height,
                ok: e.tagName === 'IMG' ? e.complete && e.naturalWidth > 0 : true});
  });
  document.body.dataset.layout = JSON.stringify({height:
    document.documentElement.scrollHeight, boxes: boxes});
});
"""


def discrepancy_section(cases: list[dict[str, Any]], seed: int, folder: Path
                        ) -> list[dict[str, Any]]:
    """OCCT discrepancies grouped by kind, worst first, with a reproducer script per kind
    written into ``folder`` (``occt-<kind>.py``)."""
    from . import discrepancies
    from .cases import make_case

    out = []
    for kind, items in sorted(discrepancies.group(cases).items(), key=lambda kv: -len(kv[1])):
        k = discrepancies.describe(kind)
        entry: dict[str, Any] = {"kind": kind, "title": k.title, "explanation": k.explanation,
                                 "count": len(items), "worst": items[0], "items": items,
                                 "snippet": None, "snippet_source": None}
        try:
            src = discrepancies.snippet(kind, make_case(items[0]["case"], seed))
        except Exception as exc:  # a reproducer is a nicety; say why there is none
            src, entry["snippet_problem"] = None, f"{type(exc).__name__}: {exc}"
        if src:
            name = f"occt-{kind}.py"
            try:
                (folder / name).write_text(src)
            except OSError as exc:
                raise ReportError(f"cannot write {folder / name}: {exc}") from None
            entry["snippet"], entry["snippet_source"] = name, src
        out.append(entry)
    return out


def write_html(folder: Path, payload: dict[str, Any], pictures: list[dict[str, Any]]) -> Path:
    """report.html: verdict, summary table, failures, OCCT discrepancies by kind (with their
    reproducers), pictures and the interactive 3-D view; one self-contained file."""
    from .console import cell_text, legend
    from .viewer import viewer_html

    summary = payload["summary"]
    checks = payload["checks"]
    esc = html.escape
    ok = payload["passed"]
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>splinecad validation"
             f"</title><style>{_CSS}</style></head><body>",
             f"<h1 class='verdict-{'pass' if ok else 'fail'}'>splinecad validation:"
             f" {'PASS' if ok else 'FAIL'}</h1>", f"<p>{esc(payload['headline'])}</p>"]
    if payload.get("without_occt"):
        parts.append("<p><b>Run without OCCT (--without-occt): the checks against"
                     " OpenCASCADE were not run.</b></p>")
    parts.append("<h2>Summary</h2><table><tr><th>category</th>"
                 + "".join(f"<th>{esc(c)}</th>" for c in checks) + "</tr>")
    for cat, cells in summary.items():
        parts.append(f"<tr><td class='cat'>{esc(cat)}</td>")
        for c in checks:
            cell = cells.get(c)
            cls = "na" if cell is None or cell["status"] == NA else cell["status"]
            tip = "" if cell is None else esc(
                f"pass {cell['pass']}, fail {cell['fail']}, error {cell['error']}, n/a"
                f" {cell['n/a']}, skip {cell['skip']}; worst case {cell['worst_case']}")
            parts.append(f"<td class='{cls}' title='{tip}'>{esc(cell_text(cell))}</td>")
        parts.append("</tr>")
    parts.append("</table>")
    parts.append("<p class='legend'>" + esc(legend(summary, checks, payload["tolerance"], 10**4))
                 + "</p>")
    by_section: dict[str, list[dict[str, Any]]] = {}
    for pic in pictures:
        by_section.setdefault(pic["section"], []).append(pic)

    def figs(section: str) -> None:
        items = by_section.get(section, [])
        if not items:
            return
        parts.append("<div class='figs'>")
        for pic in items:
            data = base64.b64encode(pic["png"]).decode("ascii")
            parts.append(f"<div class='fig'><h3>{esc(pic['title'])}</h3><img class='picture'"
                         f" src='data:image/png;base64,{data}' alt='{esc(pic['title'])}'></div>")
        parts.append("</div>")

    fails = payload.get("failures", [])
    parts.append(f"<h2>Failures ({len(fails)})</h2>")
    if fails:
        parts.append("<pre>" + esc("\n".join(f"{i['case']} [{i['check']}] {i['text']}"
                                             for i in fails[:300])) + "</pre>")
        figs("failure")
    kinds = payload.get("discrepancy_kinds", [])
    n = sum(k["count"] for k in kinds)
    parts.append(f"<h2>OCCT discrepancies ({n})</h2><p>OpenCASCADE's result is wrong there;"
                 " splinecad's agrees with an independent reference. They do not fail the"
                 " run.</p>")
    for k in kinds:
        parts.append(f"<h3>{esc(k['title'])} ({k['count']})</h3><p>{esc(k['explanation'])}</p>")
        lines = [f"{i['case']} [{i['check']}] {i['text']}" for i in k["items"][:300]]
        parts.append("<pre>" + esc("\n".join(lines[:3])) + "</pre>")
        if len(lines) > 3:
            parts.append(f"<details><summary>all {k['count']} cases</summary><pre>"
                         + esc("\n".join(lines[3:])) + "</pre></details>")
        if k.get("snippet_source"):
            parts.append(f"<p>Reproduce with OCP only: <code>python {esc(k['snippet'])}</code>"
                         "</p><details><summary>the script</summary><pre>"
                         + esc(k["snippet_source"]) + "</pre></details>")
        figs_k = [p for p in by_section.get("discrepancy", []) if p["title"].startswith(
            k["title"])]
        for pic in figs_k:
            data = base64.b64encode(pic["png"]).decode("ascii")
            parts.append(f"<div class='fig'><img class='picture' src='data:image/png;base64,"
                         f"{data}' alt='{esc(pic['title'])}'></div>")
    skipped = payload.get("skipped", [])
    parts.append(f"<h2>Skipped ({len(skipped)})</h2>")
    if skipped:
        parts.append("<pre>" + esc("\n".join(f"{i['case']} [{i['check']}] {i['text']}"
                                             for i in skipped[:300])) + "</pre>")
    viewer = payload.get("viewer_curves") or []
    if viewer:
        parts.append("<h2>3-D view</h2>" + viewer_html(viewer))
    parts.append("<h2>Every figure</h2>")
    figs("strip")
    parts.append("<h2>One case per category</h2>")
    figs("category")
    if payload.get("picture_problems"):
        parts.append("<h2>Pictures not drawn</h2><pre>"
                     + esc("\n".join(payload["picture_problems"])) + "</pre>")
    parts.append(f"<p><small>generated {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}"
                 f"</small></p><script>{_LAYOUT_JS}</script></body></html>")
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


def make_pictures(cases: list[dict[str, Any]], seed: int, checks: list[str],
                  tolerance: float, payload: dict[str, Any] | None = None,
                  ) -> tuple[list[dict[str, Any]], list[str]]:
    """The report's pictures (see :mod:`validation.pictures`) and the 3-D view's curves
    (stored in ``payload["viewer_curves"]``); the problems met are returned, not raised."""
    from .pictures import make_pictures as draw

    payload = payload if payload is not None else {}
    pics, problems = draw(cases, seed, checks, tolerance, payload)
    payload["viewer_curves"], more = viewer_curves(cases, seed, payload)
    return pics, problems + more


def viewer_curves(cases: list[dict[str, Any]], seed: int, payload: dict[str, Any]
                  ) -> tuple[list[dict[str, Any]], list[str]]:
    """The curves of the 3-D view: discrepancy and failure cases first, then one per category."""
    from .cases import make_case
    from .viewer import curve_entry

    names: dict[str, str] = {}
    for k in payload.get("discrepancy_kinds", []):
        names.setdefault(k["worst"]["case"], k["title"])
    for f in payload.get("failures", [])[:10]:
        names.setdefault(f["case"], f"FAIL [{f['check']}]")
    for c in cases:
        if c["curve"] and not any(n.startswith(c["category"] + "/") for n in names):
            names.setdefault(c["name"], c["description"])
    out, problems = [], []
    for name, note in names.items():
        try:
            out.append(curve_entry(name, make_case(name, seed).curve, note=note[:80]))
        except Exception as exc:
            problems.append(f"3-D view of {name}: {type(exc).__name__}: {exc}")
    return out, problems
