"""Corpus audit throughput on Dask: files and curves per second, per-file overhead, cost model.

Run: ``python benchmarks/bench_corpus.py [copies]`` (or through ``benchmarks/run.py``).

1. Throughput on an embedded cluster of 1 and then 2 worker processes (one
   thread each, warm audit processes): the shared corpus (../shared/corpus/step)
   repeated ``copies`` times under different names (symbolic links; default 3).
   Files/s, curves/s, the speed-up from 1 to 2 workers, and the efficiency
   (sum of the per-file audit times / (wall time x workers)).
2. Per-file overhead once warm: 60 copies of a one-curve file on 1 worker;
   wall time per file on the cluster minus the same file's audit time in one
   warm process (side by side, same machine), and the audit process's own
   figure.
3. A cost model of a 1e6-file corpus on N workers, from those figures: time,
   worker memory (worker + audit process RSS), client memory, store size.

Nothing here asserts a time.  The machine's cores may be shared with other
work (the load average is printed next to the figures).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT.parent / "shared" / "corpus" / "step"
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def _load() -> str:
    try:
        one, five, _ = os.getloadavg()
    except OSError:
        return "load average unknown"
    return f"load average {one:.1f} (1 min), {five:.1f} (5 min) on {os.cpu_count()} cores"


def _corpus(folder: Path, copies: int) -> int:
    from splinecad.validation.corpus.discover import is_step_name

    sources = sorted(p for p in CORPUS.iterdir() if is_step_name(p.name))
    for k in range(copies):
        for p in sources:
            (folder / f"{k:03d}_{p.name}").symlink_to(p)
    return len(sources) * copies


def _tiny(folder: Path, n: int) -> Path:
    import shutil

    from splinecad import BSplineCurve, knots
    from splinecad.step import write_step

    pts = np.array([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]], float)
    base = write_step(BSplineCurve(pts, knots.clamped_uniform(4, 3), 3), folder / "tiny.step")
    for i in range(n):
        shutil.copyfile(base, folder / f"t{i:04d}.step")
    base.unlink()
    return folder


def _run(paths: list[Path], out: Path, client: Any) -> tuple[Any, dict[str, float]]:
    import pyarrow.compute as pc

    from splinecad.validation.corpus.driver import run_corpus
    from splinecad.validation.corpus.store import files_dataset

    summary = run_corpus(paths, out=out, client=client, time_limit=600)
    t = files_dataset(out).to_table(columns=["seconds", "cpu_seconds", "task_seconds"])
    return summary, {k: float(pc.sum(t.column(c)).as_py() or 0.0) for k, c in
                     [("audit", "seconds"), ("cpu", "cpu_seconds"), ("task", "task_seconds")]}


def _memory(client: Any) -> dict[str, float]:
    import psutil

    from splinecad.validation.corpus.worker import worker_info

    info = client.run(worker_info)
    workers = [v["worker_rss"] for v in info.values()]
    children = [c for v in info.values() for c in v["children_rss"]]
    return {"worker": float(np.mean(workers)), "child": float(np.mean(children or [0])),
            "client": float(psutil.Process().memory_info().rss)}


def main() -> None:
    copies = int(sys.argv[1]) if len(sys.argv) > 1 and sys.argv[1].isdigit() else 3
    if not CORPUS.is_dir():
        print(f"skipped: the shared corpus is not at {CORPUS}")
        return
    from splinecad.validation.corpus.driver import connect
    from splinecad.validation.corpus.worker import WarmAuditPlugin

    print(f"machine: {_load()} (the cores are shared with other sessions: figures are lower"
          " bounds of this machine's throughput)")
    rates: dict[int, dict[str, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        (work / "corpus").mkdir()
        n_files = _corpus(work / "corpus", copies)
        (work / "warm").mkdir()
        _tiny(work / "warm", 4)
        (work / "tiny").mkdir()
        _tiny(work / "tiny", 60)
        mem: dict[str, float] = {}
        overhead: dict[str, float] = {}
        for n in (1, 2):
            client, cluster = connect(workers=n)
            try:
                client.register_plugin(WarmAuditPlugin())
                _run([work / "warm"], work / f"warm{n}", client)  # children warm
                if n == 1:
                    s, sums = _run([work / "tiny"], work / "tiny1", client)
                    overhead = {"wall": s.seconds / s.files, "audit": sums["audit"] / s.files,
                                "task": sums["task"] / s.files}
                print(f"\n{n} worker(s): {n_files} files ({copies} x the shared corpus) -- "
                      f"{_load()}", flush=True)
                s, sums = _run([work / "corpus"], work / f"out{n}", client)
                rates[n] = {"files": s.files / s.seconds, "curves": s.curves / s.seconds,
                            "wall": s.seconds, "audit": sums["audit"], "count": s.files,
                            "cpu": sums["cpu"], "eff": sums["audit"] / (s.seconds * n),
                            "cores": sums["cpu"] / s.seconds}
                print(f"  {s.files} files, {s.curves} curves in {s.seconds:.1f} s: "
                      f"{rates[n]['files']:.3f} files/s, {rates[n]['curves']:.1f} curves/s; "
                      f"audit time summed over files {sums['audit']:.1f} s (efficiency "
                      f"{rates[n]['eff']:.2f}), audit CPU {sums['cpu']:.1f} s: the audits got "
                      f"{rates[n]['cores']:.2f} core(s) on average", flush=True)
                if n == 2:
                    mem = _memory(client)
            finally:
                client.close()
                cluster.close()
        # the in-process audit of the tiny file, warm, for the overhead's baseline
        from splinecad.validation.audit import audit_file

        tiny = work / "tiny" / "t0000.step"
        audit_file(tiny)
        t0 = time.perf_counter()
        for _ in range(20):
            audit_file(tiny)
        inproc = (time.perf_counter() - t0) / 20
        store_bytes = sum(p.stat().st_size for p in (work / "out2").rglob("part-*.parquet"))
    speedup = rates[2]["files"] / rates[1]["files"]
    per_core = (rates[2]["files"] / rates[2]["cores"]) / (rates[1]["files"] / rates[1]["cores"])
    print(f"\nspeed-up 1 -> 2 workers: {speedup:.2f}x in wall time (ideal 2.00x); the audits "
          f"obtained {rates[1]['cores']:.2f} and {rates[2]['cores']:.2f} cores; files per "
          f"obtained core-second: {per_core:.2f}x (1.00 = no loss from distributing)")
    print(f"per-file overhead once warm (60 one-curve files, 1 worker): wall per file "
          f"{overhead['wall'] * 1e3:.1f} ms on the cluster vs {inproc * 1e3:.1f} ms for "
          f"audit_file in one warm process: overhead {(overhead['wall'] - inproc) * 1e3:.1f} ms"
          f" per file (goal < 200 ms); the worker's task around the audit process: "
          f"{(overhead['task'] - overhead['audit']) * 1e3:.1f} ms")
    _cost_model(rates, overhead["wall"] - inproc, mem, store_bytes)


def _cost_model(rates: dict[int, dict[str, float]], overhead: float, mem: dict[str, float],
                store_bytes: int) -> None:
    r1, r2 = rates[1], rates[2]
    cpu_per_file = r1["cpu"] / r1["count"]  # what a file costs on a core of its own
    curves_per_file = r1["curves"] / r1["files"]
    per_file = cpu_per_file + max(overhead, 0.0)
    # distribution loss measured here: files per obtained core-second, 2 workers vs 1
    eff = min(1.0, (r2["files"] / r2["cores"]) / (r1["files"] / r1["cores"]))
    n_files = 1_000_000
    per_worker = mem.get("worker", 0.0) + mem.get("child", 0.0)
    store_per_file = store_bytes / max(1.0, r2["count"])
    print(f"\ncost model, 1e6 files like this corpus ({curves_per_file:.0f} curves per file): "
          f"{cpu_per_file:.2f} CPU s of audit per file + {overhead * 1e3:.0f} ms overhead, "
          f"one dedicated core per worker, efficiency {eff:.2f} (measured 1 -> 2 workers "
          "per obtained core, assumed flat beyond; the scheduler handles ~1e3 tasks/s, far "
          "above what these workers ask for):")
    print(f"  {'workers':>8}  {'time':>10}  {'worker memory':>14}")
    for n in (1, 2, 8, 32, 128, 512):
        hours = n_files * per_file / (n * (eff if n > 1 else 1.0)) / 3600
        print(f"  {n:>8}  {hours:>8.1f} h  {n * per_worker / 2**30:>11.1f} GiB")
    print(f"  per worker: {mem.get('worker', 0) / 2**20:.0f} MiB Dask worker + "
          f"{mem.get('child', 0) / 2**20:.0f} MiB audit process (RSS after the run; the largest"
          " STEP file adds its own peak)")
    print(f"  client: {mem.get('client', 0) / 2**20:.0f} MiB now; grows by 8 bytes per file "
          f"stored (resume ids: {8 * n_files / 2**20:.0f} MiB for 1e6) plus a bounded window of"
          " 2 files per worker thread in flight")
    print(f"  store: {store_per_file / 1e3:.1f} kB of Parquet per file "
          f"({store_per_file * n_files / 2**30:.1f} GiB for 1e6 files)")


if __name__ == "__main__":
    main()
