"""The corpus report: aggregates of a results store, as HTML with pictures and JSON.

Everything is computed by streaming the store's Parquet parts in record
batches (a million files or a hundred million curves never sit in memory at
once), and the HTML holds only aggregates: counts by status, verdict and
exporter, histograms (degree, knot multiplicity, continuity class at interior
knots, agreement with OCCT, time per file), the most frequent warnings, and
the worst files and curves (a fixed number, with a picture of each worst
curve).  ``OUT/report.json`` keeps the same figures for scripts.
"""

from __future__ import annotations

import heapq
import html
import json
import math
import os
import re
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from .rows import C_INF, STATUSES, VERDICTS
from .store import CorpusError, curves_dataset, files_dataset, has_results

#: Rows of the worst-files table and curves of the worst-curves table (with pictures).
WORST_FILES = 25
WORST_CURVES = 12
PICTURES = 6
#: Agreement histogram: decades from 1e-18 to 1e0.
AGREE_BINS = np.arange(-18, 1, 1.0)
TIME_BINS = 10.0 ** np.arange(-3, 4.01, 0.25)
_NUMBERS = re.compile(r"[-+]?\d[\d.,]*(e[-+]?\d+)?|\[[^\]]*\]|#\d+", re.IGNORECASE)
_SEVERITY = {s: i for i, s in enumerate(STATUSES)}


def _flat_ints(column: Any) -> np.ndarray:
    """The values of a list<int> column, flattened, nulls as -2."""
    flat = pc.list_flatten(column).fill_null(-2)
    return np.asarray(flat.to_numpy(zero_copy_only=False), dtype=int)


def _cont_class(measured: np.ndarray, degree: np.ndarray) -> np.ndarray:
    """Class labels of the measured continuity at interior knots."""
    out = np.empty(measured.shape, dtype=object)
    out[:] = "C3+"
    out[(measured >= degree) | (measured == C_INF)] = "C-inf (removable knot)"
    for k, name in [(-1, "gap (C-1)"), (0, "C0"), (1, "C1"), (2, "C2")]:
        out[(measured == k) & (measured < degree)] = name
    return out


class _Top:
    """The k largest items by score, kept while streaming."""

    def __init__(self, k: int) -> None:
        self.k, self.heap, self.n = k, [], 0  # type: ignore[var-annotated]

    def push(self, score: tuple[Any, ...], item: dict[str, Any]) -> None:
        self.n += 1
        entry = (score, self.n, item)
        if len(self.heap) < self.k:
            heapq.heappush(self.heap, entry)
        elif entry > self.heap[0]:
            heapq.heapreplace(self.heap, entry)

    def items(self) -> list[dict[str, Any]]:
        return [e[2] for e in sorted(self.heap, reverse=True)]


def aggregate(out: str | os.PathLike[str]) -> dict[str, Any]:
    """The report's figures (JSON-ready) from the store at ``out``."""
    if not has_results(out):
        raise CorpusError(f"{out} holds no corpus results")
    agg: dict[str, Any] = {}
    status: Counter[str] = Counter()
    quality: Counter[str] = Counter()
    kernel: Counter[str] = Counter()
    by_exporter: dict[str, Counter[str]] = {}
    raw_exporters: Counter[str] = Counter()
    seconds: list[np.ndarray] = []
    n_files = n_bytes = 0
    worst_files = _Top(WORST_FILES)
    cols = ["file", "status", "quality", "kernel", "reason", "curves", "failed_curves",
            "warned_curves", "worst_agreement", "seconds", "task_seconds", "exporter",
            "exporter_family", "size_bytes"]
    for b in files_dataset(out).to_batches(columns=cols, batch_size=65536):
        d = b.to_pydict()
        n_files += b.num_rows
        n_bytes += int(pc.sum(b.column("size_bytes")).as_py() or 0)
        status.update(d["status"])
        quality.update(d["quality"])
        kernel.update(d["kernel"])
        raw_exporters.update(e or "(none)" for e in d["exporter"])
        for fam, st in zip(d["exporter_family"], d["status"]):
            by_exporter.setdefault(fam or "(none)", Counter())[st] += 1
        secs = b.column("seconds").to_numpy(zero_copy_only=False)
        seconds.append(np.asarray(secs, dtype=float))
        for i in range(b.num_rows):
            sev = _SEVERITY.get(d["status"][i], 0)
            if sev == 0 and not d["warned_curves"][i]:
                continue
            wa = d["worst_agreement"][i]
            worst_files.push((sev, d["failed_curves"][i] or 0, d["warned_curves"][i] or 0,
                              -1.0 if wa is None else wa),
                             {k: d[k][i] for k in ("file", "status", "quality", "kernel",
                                                   "reason", "curves", "failed_curves",
                                                   "warned_curves", "worst_agreement",
                                                   "seconds", "exporter")})
    secs_all = np.concatenate(seconds) if seconds else np.empty(0)
    secs_all = secs_all[np.isfinite(secs_all)]
    agg["files"] = n_files
    agg["bytes"] = n_bytes
    agg["status"] = {s: status.get(s, 0) for s in STATUSES}
    agg["quality"] = {v: quality.get(v, 0) for v in VERDICTS}
    agg["kernel"] = {v: kernel.get(v, 0) for v in VERDICTS}
    agg["by_exporter"] = {f: dict(c) for f, c in sorted(by_exporter.items(),
                                                        key=lambda kv: -sum(kv[1].values()))}
    agg["exporters"] = dict(raw_exporters.most_common(30))
    agg["time"] = _time_stats(secs_all)
    agg["worst_files"] = worst_files.items()
    agg.update(_curve_aggregates(out))
    return agg


def _time_stats(secs: np.ndarray) -> dict[str, Any]:
    if not secs.size:
        return {"files": 0}
    q = np.quantile(secs, [0.5, 0.9, 0.99])
    hist, _ = np.histogram(np.clip(secs, TIME_BINS[0], TIME_BINS[-1]), bins=TIME_BINS)
    return {"files": int(secs.size), "total": float(secs.sum()), "mean": float(secs.mean()),
            "median": float(q[0]), "p90": float(q[1]), "p99": float(q[2]),
            "max": float(secs.max()), "hist": hist.tolist(), "bins": TIME_BINS.tolist()}


def _curve_aggregates(out: str | os.PathLike[str]) -> dict[str, Any]:
    degrees = np.zeros(64, dtype=np.int64)
    inner_mult: Counter[int] = Counter()
    end_mult: Counter[int] = Counter()
    cont: Counter[str] = Counter()
    below = 0
    agree = np.zeros(len(AGREE_BINS) + 1, dtype=np.int64)  # + one bin for "exactly 0"
    status: Counter[str] = Counter()
    quality: Counter[str] = Counter()
    kernel: Counter[str] = Counter()
    forms: Counter[str] = Counter()
    rational = 0
    warnings: Counter[str] = Counter()
    worst = _Top(WORST_CURVES * 4)
    n = 0
    cols = ["file", "index", "entity", "degree", "poles", "rational", "form", "multiplicities",
            "continuity_measured", "continuity_expected", "continuity_geometric", "vs_occt",
            "agreement_unit", "status", "quality", "kernel", "warnings"]
    geometric: Counter[str] = Counter()
    units: Counter[str] = Counter()
    for b in curves_dataset(out).to_batches(columns=cols, batch_size=65536):
        n += b.num_rows
        deg = np.asarray(b.column("degree").fill_null(0).to_numpy(), dtype=np.int64)
        degrees += np.bincount(np.clip(deg, 0, 63), minlength=64)
        status.update(b.column("status").to_pylist())
        quality.update(b.column("quality").to_pylist())
        kernel.update(b.column("kernel").to_pylist())
        forms.update(f for f in b.column("form").to_pylist() if f)
        rational += int(pc.sum(b.column("rational").fill_null(False).cast(pa.int64())).as_py()
                        or 0)
        # knot multiplicities: first and last of each list are the ends
        mults = b.column("multiplicities")
        values = np.asarray(pc.list_flatten(mults).to_numpy(zero_copy_only=False), dtype=int)
        if values.size:
            lengths = np.asarray(pc.list_value_length(mults).fill_null(0).to_numpy(), dtype=int)
            starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])[lengths > 0]
            ends = (np.cumsum(lengths) - 1)[lengths > 0]
            is_end = np.zeros(values.size, dtype=bool)
            is_end[starts] = is_end[ends] = True
            inner_mult.update(values[~is_end].tolist())
            end_mult.update(values[is_end].tolist())
        meas = b.column("continuity_measured")
        mv = _flat_ints(meas)
        if mv.size:
            parents = np.asarray(pc.list_parent_indices(meas).to_numpy(), dtype=int)
            ev = _flat_ints(b.column("continuity_expected"))
            known = mv > -2
            cont.update(_cont_class(mv[known], deg[parents][known]).tolist())
            below += int(np.count_nonzero((mv < ev) & known & (ev > -2)))
        gv = _flat_ints(b.column("continuity_geometric"))
        geometric.update(f"G{g}" if g < C_INF else "G-inf" for g in gv[gv > -2].tolist())
        units.update(u for u in b.column("agreement_unit").to_pylist() if u)
        wa = np.asarray(b.column("vs_occt").to_numpy(zero_copy_only=False), dtype=float)
        fin = wa[np.isfinite(wa)]
        agree[0] += int(np.count_nonzero(fin == 0))
        pos = fin[fin > 0]
        if pos.size:
            idx = np.clip(np.floor(np.log10(pos)).astype(int) - int(AGREE_BINS[0]), 0,
                          len(AGREE_BINS) - 1)
            agree[1:] += np.bincount(idx, minlength=len(AGREE_BINS))
        flat_w = pc.list_flatten(b.column("warnings"))
        if len(flat_w):
            kinds = pc.replace_substring_regex(flat_w, _NUMBERS.pattern, "N")
            for kv in pc.value_counts(kinds).to_pylist():
                warnings[str(kv["values"])[:160]] += int(kv["counts"])
        # worst curves: failing first, then the largest disagreement
        order = np.argsort(np.nan_to_num(-wa, nan=np.inf))[: WORST_CURVES * 2]
        st = b.column("kernel").to_pylist()
        bad = [i for i, s in enumerate(st) if s in ("fail", "error")][: WORST_CURVES * 2]
        for i in dict.fromkeys([*bad, *order.tolist()]):
            row = b.slice(i, 1).to_pylist()[0]
            w = row["vs_occt"]
            score = (int(row["kernel"] in ("fail", "error")), -1.0 if w is None else w)
            worst.push(score, {k: row[k] for k in ("file", "index", "entity", "degree", "poles",
                                                   "rational", "form", "vs_occt",
                                                   "agreement_unit", "status", "kernel",
                                                   "quality", "warnings")})
    top = int(np.flatnonzero(degrees).max()) + 1 if degrees.any() else 0
    return {
        "curves": n, "curve_status": dict(status), "curve_quality": dict(quality),
        "curve_kernel": dict(kernel), "forms": dict(forms), "rational": rational,
        "degree_hist": {str(d): int(degrees[d]) for d in range(top) if degrees[d]},
        "interior_multiplicity_hist": {str(k): v for k, v in sorted(inner_mult.items())},
        "end_multiplicity_hist": {str(k): v for k, v in sorted(end_mult.items())},
        "continuity_hist": dict(sorted(cont.items())), "below_expected_continuity": below,
        "geometric_hist": dict(sorted(geometric.items())),
        "agreement_unit": units.most_common(1)[0][0] if units else "",
        "agreement_hist": {"0": int(agree[0]), **{f"1e{int(e)}": int(c) for e, c in
                                                  zip(AGREE_BINS, agree[1:])}},
        "warning_kinds": dict(warnings.most_common(15)),
        "worst_curves": _spread(worst.items(), WORST_CURVES, per_file=2),
    }


def _spread(items: list[dict[str, Any]], k: int, per_file: int) -> list[dict[str, Any]]:
    """The first ``k`` items, at most ``per_file`` from one file (then the rest in order)."""
    chosen: list[dict[str, Any]] = []
    seen: Counter[str] = Counter()
    for it in items:
        if seen[it["file"]] < per_file:
            chosen.append(it)
            seen[it["file"]] += 1
    rest = [it for it in items if not any(it is c for c in chosen)]
    return (chosen + rest)[:k]


# -- pictures and HTML ------------------------------------------------------------------------

def _bar(ax: Any, labels: list[str], values: list[int], title: str, log: bool = False) -> None:
    ax.bar(range(len(values)), values, color="C0")
    ax.set_xticks(range(len(values)))
    ax.set_xticklabels(labels, rotation=45 if len(labels) > 6 else 0, ha="right"
                       if len(labels) > 6 else "center", fontsize=7)
    ax.set_title(title, fontsize=9)
    if log and any(values):
        ax.set_yscale("log")
    ax.tick_params(labelsize=7)


def _charts(agg: dict[str, Any], folder: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    made = []
    specs = [
        ("hist_degree.png", "curves by degree", agg["degree_hist"], False),
        ("hist_multiplicity.png", "interior knots by multiplicity",
         agg["interior_multiplicity_hist"], True),
        ("hist_continuity.png", "interior knots by measured continuity",
         agg["continuity_hist"], True),
        ("hist_agreement.png", "curves by worst |splinecad - OCCT| "
         + ("(x error bound)" if agg["agreement_unit"] == "bound" else "(relative)"),
         agg["agreement_hist"], True),
    ]
    if agg.get("geometric_hist"):
        specs.append(("hist_geometric.png", "interior knots and seams by measured G-continuity",
                      agg["geometric_hist"], True))
    for name, title, data, log in specs:
        fig, ax = plt.subplots(figsize=(5, 3))
        _bar(ax, list(data), list(data.values()), title, log)
        fig.tight_layout()
        fig.savefig(folder / name, dpi=80)
        plt.close(fig)
        made.append(name)
    t = agg["time"]
    if t.get("files"):
        fig, ax = plt.subplots(figsize=(5, 3))
        bins = np.asarray(t["bins"])
        ax.stairs(t["hist"], bins, fill=True)
        ax.set_xscale("log")
        ax.set_xlabel("seconds per file (audit)", fontsize=8)
        ax.set_title("time per file", fontsize=9)
        ax.tick_params(labelsize=7)
        fig.tight_layout()
        fig.savefig(folder / "hist_time.png", dpi=80)
        plt.close(fig)
        made.append("hist_time.png")
    return made


def _pictures(agg: dict[str, Any], folder: Path, limit: float) -> None:
    """Draw the worst curves in a fresh process (reading a STEP file goes through OCCT)."""
    from .child import AuditChild, ChildDied, ChildTimeout

    chosen = list(enumerate(agg["worst_curves"][:PICTURES]))
    if not chosen:
        return
    by_file: dict[str, list[tuple[int, dict[str, Any]]]] = {}
    for k, c in chosen:
        by_file.setdefault(c["file"], []).append((k, c))
    child = AuditChild(warm=False)
    try:
        for path, items in by_file.items():
            titles = [(c["index"], c.get("entity"), f"{Path(path).name} curve {c['index']}"
                       + (f" ({c['entity']})" if c.get("entity") else "")
                       + f": vs OCCT {_fmt(c['vs_occt'])}, kernel "
                       f"{c['kernel']}") for _, c in items]
            try:
                pngs = child.call("pictures", {"path": path, "items": titles}, limit)
            except (ChildTimeout, ChildDied, RuntimeError):
                continue
            for (k, c), png in zip(items, pngs):
                if png:
                    name = f"worst_curve_{k}.png"
                    (folder / name).write_bytes(png)
                    c["picture"] = name
    finally:
        child.close()


def _fmt(x: Any) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.3g}" if math.isfinite(x) else str(x)
    return str(x)


def _table(head: list[str], rows: list[list[Any]]) -> str:
    esc = html.escape
    out = ["<table><tr>" + "".join(f"<th>{esc(h)}</th>" for h in head) + "</tr>"]
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{esc(_fmt(v))}</td>" for v in r) + "</tr>")
    return "".join(out) + "</table>"


def write_report(out: str | os.PathLike[str], *, pictures: bool = True,
                 picture_limit: float = 120.0) -> Path:
    """Write ``OUT/report.html`` and ``OUT/report.json`` from the store; returns the HTML path."""
    folder = Path(out)
    agg = aggregate(folder)
    charts = _charts(agg, folder)
    if pictures:
        _pictures(agg, folder, picture_limit)
    (folder / "report.json").write_text(json.dumps(agg, indent=1, default=str))
    esc = html.escape
    st = agg["status"]
    bad = sum(v for k, v in st.items() if k != "ok")
    parts = ["<!doctype html><html><head><meta charset='utf-8'><title>splinecad corpus audit"
             "</title><style>body{font-family:sans-serif;max-width:1200px}table{border-collapse:"
             "collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;font-size:90%}"
             "img{margin:4px}</style></head><body>",
             f"<h1>Corpus audit: {agg['files']} files, {agg['curves']} B-spline curves</h1>",
             f"<p>{bad} file(s) not ok; {agg['bytes'] / 1e6:.1f} MB of STEP; audit time "
             f"{_fmt(agg['time'].get('total'))} s in total.</p>",
             "<h2>Files by status and verdict</h2>",
             _table(["status"] + STATUSES, [["files"] + [st[s] for s in STATUSES]]),
             _table(["verdict"] + VERDICTS, [["file quality"] + [agg["quality"][v]
                                                                 for v in VERDICTS],
                                             ["kernel agreement"] + [agg["kernel"][v]
                                                                     for v in VERDICTS]]),
             _table(["curves", "ok", "fail", "error", "quality warn", "kernel fail", "rational"]
                    + list(agg["forms"]),
                    [[agg["curves"], agg["curve_status"].get("ok", 0),
                      agg["curve_status"].get("fail", 0), agg["curve_status"].get("error", 0),
                      agg["curve_quality"].get("warn", 0), agg["curve_kernel"].get("fail", 0),
                      agg["rational"]] + list(agg["forms"].values())]),
             "<h2>By exporter (STEP header FILE_NAME: originating system)</h2>",
             _table(["exporter"] + STATUSES,
                    [[f] + [c.get(s, 0) for s in STATUSES] for f, c in
                     list(agg["by_exporter"].items())[:40]]),
             "<details><summary>exporter strings (most frequent 30)</summary>",
             _table(["originating system", "files"], [[k, v] for k, v in
                                                      agg["exporters"].items()]),
             "</details><h2>Histograms</h2>",
             "".join(f"<img src='{c}' alt='{c}'>" for c in charts),
             f"<p>{agg['below_expected_continuity']} interior knot(s) measured below the "
             "C^(degree - multiplicity) their multiplicity guarantees.</p>",
             "<h2>Time per file</h2>",
             _table(["files", "mean s", "median s", "p90 s", "p99 s", "max s"],
                    [[agg["time"].get(k) for k in ("files", "mean", "median", "p90", "p99",
                                                   "max")]]),
             "<h2>Most frequent warnings (numbers replaced by N)</h2>",
             _table(["warning", "curves"], [[k, v] for k, v in agg["warning_kinds"].items()]),
             f"<h2>Worst files (at most {WORST_FILES})</h2>",
             _table(["file", "status", "quality", "kernel", "curves", "failed", "warned",
                     "worst agreement", "s", "reason"],
                    [[f["file"], f["status"], f["quality"], f["kernel"], f["curves"],
                      f["failed_curves"], f["warned_curves"], f["worst_agreement"],
                      f["seconds"], f["reason"][:200]] for f in agg["worst_files"]]),
             f"<h2>Worst curves (at most {WORST_CURVES})</h2>",
             _table(["file", "curve", "entity", "degree", "poles", "form", "rational",
                     "vs OCCT", "unit", "kernel", "quality", "warnings"],
                    [[c["file"], c["index"], c["entity"], c["degree"], c["poles"], c["form"],
                      c["rational"], c["vs_occt"], c["agreement_unit"], c["kernel"],
                      c["quality"], "; ".join(c["warnings"] or [])[:300]]
                     for c in agg["worst_curves"]])]
    parts.extend(f"<figure><img src='{c['picture']}'><figcaption>{esc(Path(c['file']).name)}"
                 f" curve {c['index']}</figcaption></figure>"
                 for c in agg["worst_curves"] if c.get("picture"))
    parts.append("</body></html>")
    page = folder / "report.html"
    page.write_text("".join(parts))
    return page
