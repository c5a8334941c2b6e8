"""Deduplicated findings: counts per kind, one minimal reproducer per signature."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .worker import FAILURE_KINDS, UNCLEAR

KINDS = (*FAILURE_KINDS, UNCLEAR)


def deduplicate(findings: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Group by (kind, function, signature); keep the shortest reproducer of each group."""
    groups: dict[tuple[str, str, str], dict[str, Any]] = {}
    for f in findings:
        key = (f["kind"], f["function"], f["signature"])
        g = groups.get(key)
        if g is None:
            groups[key] = g = {"kind": f["kind"], "function": f["function"],
                               "signature": f["signature"], "count": 0, "indices": [],
                               "detail": f["detail"], "code": f["code"], "index": f["index"]}
        g["count"] += 1
        if len(g["indices"]) < 10:
            g["indices"].append(f["index"])
        if len(f["code"]) < len(g["code"]):
            g["code"], g["detail"], g["index"] = f["code"], f["detail"], f["index"]
    order = {k: i for i, k in enumerate(KINDS)}
    return sorted(groups.values(), key=lambda g: (order.get(g["kind"], 99), -g["count"]))


def counts_by_kind(findings: list[dict[str, Any]]) -> dict[str, int]:
    out = {k: 0 for k in KINDS}
    for f in findings:
        out[f["kind"]] = out.get(f["kind"], 0) + 1
    return out


def write(out: Path, meta: dict[str, Any], outcomes: dict[str, dict[str, int]],
          findings: list[dict[str, Any]]) -> tuple[Path, Path]:
    """Write ``findings.json`` and ``summary.md`` into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    groups = deduplicate(findings)
    counts = counts_by_kind(findings)
    distinct = {k: sum(1 for g in groups if g["kind"] == k) for k in KINDS}
    data = {"meta": meta, "outcomes": outcomes, "counts": counts, "distinct": distinct,
            "groups": groups}
    jpath = out / "findings.json"
    jpath.write_text(json.dumps(data, indent=1, default=str))
    mpath = out / "summary.md"
    mpath.write_text(summary_text(meta, outcomes, counts, distinct, groups))
    return jpath, mpath


def summary_text(meta: dict[str, Any], outcomes: dict[str, dict[str, int]],
                 counts: dict[str, int], distinct: dict[str, int],
                 groups: list[dict[str, Any]], *, reproducers: bool = True) -> str:
    cpu = meta.get("cpu", 0.0)
    lines = [f"# splinecad fuzz: {meta['inputs']} inputs, seed {meta['seed']}", "",
             f"{meta['wall']:.0f} s wall on {meta['jobs']} workers"
             f" ({meta['inputs'] / max(meta['wall'], 1e-9):.1f} inputs/s),"
             f" {cpu:.0f} CPU s in the workers ({meta['inputs'] / max(cpu, 1e-9):.1f} inputs"
             f" per CPU second), {meta['restarts']} worker restarts"
             + (" (interrupted: the inputs finished before the stop)." if meta.get("interrupted")
                else "."), "",
             "| kind | findings | distinct |", "| --- | ---: | ---: |"]
    for k in KINDS:
        lines.append(f"| {k} | {counts.get(k, 0)} | {distinct.get(k, 0)} |")
    lines += ["", "| family | inputs | passed | refused (allowed) | rejected (bad input)"
              " | failed | CPU ms/input |",
              "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for fam in sorted(outcomes):
        o = outcomes[fam]
        n = sum(v for k, v in o.items() if k != "cpu_us")
        lines.append(f"| {fam} | {n} | {o.get('passed', 0)} | {o.get('refused', 0)}"
                     f" | {o.get('rejected', 0)} | {o.get('failed', 0)}"
                     f" | {o.get('cpu_us', 0) / 1000 / max(n, 1):.1f} |")
    if reproducers:
        lines += ["", "## Distinct findings (one minimal reproducer each)", ""]
        for g in groups:
            lines += [f"### [{g['kind']}] {g['function']}: {g['signature']}", "",
                      f"{g['count']} input(s), e.g. index {g['index']}"
                      f" (`--seed {meta['seed']} --start {g['index']} --inputs 1`)."
                      f" {g['detail']}", "", "```python", g["code"].rstrip(), "```", ""]
    return "\n".join(lines) + "\n"
