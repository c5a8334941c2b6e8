"""The battery's console summary: a category x check table that fits the terminal.

The table picks the richest layout that fits ``width`` columns (100 by
default, or the terminal's): full check names with ``ok 4e-16`` cells, else
short column names (a key line names them) with ``4e-16`` cells, else ``e-16``
(the order of magnitude); when even that is too wide, the columns are split
into blocks.  A legend line says what a cell is.  OCCT discrepancies are not
marked in the table (they are OCCT's figures, not splinecad's): they get their
own section, grouped by kind (:mod:`validation.discrepancies`).

Examples
--------
>>> cell = {"status": "pass", "worst": 3.2e-16, "pass": 2, "fail": 0, "error": 0,
...         "n/a": 0, "skip": 0, "occt_discrepancies": 0}
>>> summary = {"bezier": {"eval-random": cell}}
>>> print(format_table(summary, ["eval-random"], width=100))
category  eval-random
bezier     ok 3e-16
"""

from __future__ import annotations

import math
import shutil
import textwrap
from typing import Any

#: Short column names for the narrow layouts (unknown checks get generated ones).
SHORT = {
    "eval-random": "rand", "eval-knots": "knot", "eval-scipy": "scpy", "continuity": "cont",
    "continuity-api": "capi", "clamped-ends": "ends", "convex-hull": "hull",
    "local-control": "locl", "collinear": "coll", "coincident": "coin",
    "insert-knot": "insk", "elevate-degree": "elev", "interpolation": "intp",
    "family": "fam", "step-roundtrip": "step", "length": "len", "geometry": "geom",
    "frames": "frme",
    "closest-point": "near", "conics": "coni", "segment": "segm", "reversed": "revs",
    "seam": "seam", "join": "join", "reduce-degree": "redu",
    "approximation": "appr", "interpolate-occt": "iocc",
}


def terminal_width(default: int = 100) -> int:
    """The terminal's width (``COLUMNS`` or the tty), ``default`` when unknown."""
    return shutil.get_terminal_size((default, 24)).columns


def short_names(checks: list[str], size: int = 4) -> dict[str, str]:
    """Unique column names of at most ``size`` characters."""
    out: dict[str, str] = {}
    used: set[str] = set()
    for c in checks:
        base = SHORT.get(c)
        if base is None or len(base) > size:
            parts = [p for p in c.replace("_", "-").split("-") if p]
            base = "".join(p[0] for p in parts) if len(parts) > 1 else c
            base = (base + c.replace("-", ""))[:size] if len(base) < size else base[:size]
        name, i = base, 1
        while name in used:
            name = f"{base[: size - len(str(i))]}{i}"
            i += 1
        used.add(name)
        out[c] = name
    return out


def _figure(w: float | None, style: str) -> str:
    if w is None:
        return "?"
    if math.isinf(w):
        return "inf"
    if w == 0:
        return "0"
    if style == "exp":
        return f"e{math.floor(math.log10(w)):+03d}"
    return f"{w:.0e}"


def cell_text(cell: dict[str, Any] | None, style: str = "full") -> str:
    """One cell: ``ok 4e-16`` (full), ``4e-16`` (short), ``e-16`` (exp); FAIL, ERR, -, skip."""
    if cell is None:
        return ""
    st = cell["status"]
    if cell.get("error"):
        return "ERROR" if style == "full" else "ERR"
    if st == "fail":
        return f"FAIL {_figure(cell.get('worst'), 'short')}" if style == "full" else "FAIL"
    if st == "pass":
        fig = _figure(cell.get("worst"), "short" if style == "full" else style)
        return f"ok {fig}" if style == "full" else fig
    if st == "skip":
        return "skip"
    return "n/a" if style == "full" else "-"


def _layouts(width: int, cat_w: int, checks: list[str]
             ) -> list[tuple[str, dict[str, str], int]]:
    short = short_names(checks)
    full = {c: c for c in checks}
    return [("full", full, max([len(c) for c in checks] + [8])),
            ("short", short, 5), ("exp", short, 4)]


def format_table(summary: dict[str, dict[str, Any]], checks: list[str], *,
                 width: int | None = None) -> str:
    """The category x check table in at most ``width`` columns (see the module doc)."""
    width = width or terminal_width()
    shown = [c for c in checks if any(c in cat for cat in summary.values())]
    cat_w = max([len(c) for c in summary] + [8])
    for style, names, col_w in _layouts(width, cat_w, shown):
        widths = [max(col_w, len(names[c])) for c in shown]
        if cat_w + sum(w + 1 for w in widths) <= width:
            return _table(summary, shown, style, names, widths, cat_w)
    # narrowest cells, in blocks of columns
    style, names, col_w = _layouts(width, cat_w, shown)[-1]
    per = max(1, (width - cat_w) // (col_w + 1))
    return "\n\n".join(_table(summary, shown[i: i + per], style, names,
                               [col_w] * len(shown[i: i + per]), cat_w)
                        for i in range(0, len(shown), per))


def _table(summary: dict[str, dict[str, Any]], shown: list[str], style: str,
           names: dict[str, str], widths: list[int], cat_w: int) -> str:
    lines = [" ".join([f"{'category':<{cat_w}}"] + [f"{names[c]:>{w}}"
                                                    for c, w in zip(shown, widths)])]
    for cat, cells in summary.items():
        row = [f"{cat:<{cat_w}}"] + [f"{cell_text(cells.get(c), style):>{w}}"
                                     for c, w in zip(shown, widths)]
        lines.append(" ".join(row).rstrip())
    return "\n".join(lines)


def table_style(summary: dict[str, dict[str, Any]], checks: list[str], width: int) -> str:
    """Which cell style :func:`format_table` uses at this width."""
    shown = [c for c in checks if any(c in cat for cat in summary.values())]
    cat_w = max([len(c) for c in summary] + [8])
    for style, names, col_w in _layouts(width, cat_w, shown):
        if cat_w + sum(max(col_w, len(names[c])) + 1 for c in shown) <= width:
            return style
    return "exp"


def legend(summary: dict[str, dict[str, Any]], checks: list[str], tolerance: float,
           width: int) -> str:
    """What a cell means (and the column key for the short layouts), wrapped to ``width``."""
    style = table_style(summary, checks, width)
    fig = {"full": "'ok 4e-16'", "short": "'4e-16'", "exp": "'e-16' (order of magnitude)"}[style]
    text = (f"Legend: a cell is the worst relative figure over the category's cases, {fig};"
            f" it passes at or below {_tolerance_text(summary, checks, tolerance, style)}."
            f" 0 = exact. FAIL/ERR: failed, listed below."
            f" {'n/a' if style == 'full' else '-'} = does not apply. skip = a module is"
            " missing. OCCT's own errors are not in the table: see OCCT discrepancies.")
    out = textwrap.wrap(text, width)
    if style != "full":
        shown = [c for c in checks if any(c in cat for cat in summary.values())]
        names = short_names(shown)
        key = "Columns: " + ", ".join(f"{names[c]} {c}" for c in shown) + "."
        out += textwrap.wrap(key, width)
    return "\n".join(out)


def _tolerance_text(summary: dict[str, dict[str, Any]], checks: list[str], tolerance: float,
                    style: str) -> str:
    """``1e-12``, or the exceptions (``0 for step``), or "its case's tolerance"."""
    per: dict[str, set[float]] = {}
    for cells in summary.values():
        for c, cell in cells.items():
            t = cell.get("tolerance")
            if t is not None:
                try:
                    per.setdefault(c, set()).add(float(t))
                except (TypeError, ValueError):
                    pass
    rel = "relative to the curve's size or the derivative's magnitude"
    if any(len(v) > 1 for v in per.values()):
        return f"its case's tolerance ({rel}; derived per case, see results.json)"
    other: dict[float, list[str]] = {}
    names = short_names([c for c in checks if c in per]) if style != "full" else {}
    for c in checks:
        if c in per and (t := next(iter(per[c]))) != tolerance:
            other.setdefault(t, []).append(names.get(c, c))
    rest = "".join(f"; {', '.join(cs)}: " + ("must be exact (0)" if t == 0 else f"{t:g}")
                   for t, cs in other.items())
    return f"{tolerance:g}, {rel}{rest}"


def clip(line: str, width: int) -> str:
    """``line`` cut to ``width`` characters (with ``...``)."""
    return line if len(line) <= width else line[: max(0, width - 3)] + "..."


def print_summary(payload: dict[str, Any], folder: Any, *, stream: Any,
                  width: int | None = None) -> None:
    """The whole console verdict: table, legend, failures, OCCT discrepancies, verdict line."""
    width = min(width or terminal_width(), 200)
    summary, checks = payload["summary"], payload["checks"]
    out: list[str] = [format_table(summary, checks, width=width),
                      legend(summary, checks, payload["tolerance"], width)]
    failures = payload.get("failures", [])
    if failures:
        out.append("")
        out.append(f"Failures ({len(failures)}): splinecad disagrees with the reference")
        for item in failures[:20]:
            out.append(clip(f"  FAIL {item['case']} [{item['check']}] {item['text']}", width))
        if len(failures) > 20:
            out.append(f"  ... {len(failures) - 20} more in {folder}/results.json")
    kinds = payload.get("discrepancy_kinds", [])
    if kinds:
        n = sum(k["count"] for k in kinds)
        out.append("")
        out += textwrap.wrap(
            f"OCCT discrepancies ({n}, {len(kinds)} kind{'s' if len(kinds) > 1 else ''}):"
            " OpenCASCADE's result is wrong there and splinecad's agrees with an"
            " independent reference; they do not fail the run.", width)
        for k in kinds:
            out += textwrap.wrap(f"* {k['title']} ({k['count']}): {k['explanation']}", width,
                                 subsequent_indent="  ")
            w = k["worst"]
            fig = "" if w.get("figure") is None else f" {w['figure']:.1e}"
            cases = ", ".join(dict.fromkeys(i["case"] for i in k["items"]))
            out.append(clip(f"  worst{fig}: {w['case']} [{w['check']}]; cases: {cases}", width))
            if k.get("snippet"):  # a path is never cut: it must stay copyable
                line = f"  reproduce with OCP only: python {folder}/{k['snippet']}"
                out += [line] if len(line) <= width else [
                    "  reproduce with OCP only:", f"    python {folder}/{k['snippet']}"]
    skipped = payload.get("skipped", [])
    if skipped:
        why = sorted({i["text"] for i in skipped})
        out.append("")
        out.append(clip(f"Skipped ({len(skipped)}): {'; '.join(why)}", width))
    if payload.get("without_occt"):
        out.append("")
        out += textwrap.wrap("Without OCCT (--without-occt): the checks against OpenCASCADE"
                             " were not run (n/a); this is not a full validation.", width)
    n_results = sum(len(c["checks"]) for c in payload["cases"])
    nd = sum(k["count"] for k in kinds)
    verdict = ("PASS: every check result is within tolerance" if payload["passed"] else
               f"FAIL: {len(failures)} of {n_results} check results failed (listed above)")
    out.append("")
    out += textwrap.wrap(f"{verdict}. {payload['headline']}."
                         + (f" {nd} OCCT discrepancies are OCCT's errors, not splinecad's."
                            if nd else ""), width)
    out.append(f"report: {folder}/report.html")
    print("\n".join(out), file=stream)
