"""Corpus audit throughput on Dask: 1 vs 2 workers, where the time goes, overhead, cost model.

Run: ``python benchmarks/bench_corpus.py [--copies 5] [--workers 1,2] [--tiny 60]``
(or ``benchmarks/run.py corpus``).  The default (50 files) takes about 2-3 minutes
on two quiet cores; ``--copies 1`` about one minute.

1. Throughput on an embedded cluster (``connect(workers=n)``: scheduler and
   client in this process, ``n`` worker processes of one thread, each with its
   warm audit process) for each ``n`` of ``--workers``: the shared corpus
   (../shared/corpus/step) ``--copies`` times under other names (symbolic
   links).  Files/s and curves/s, and where the time went, from the operating
   system's CPU accounting of every process of the run (``/proc``, through
   psutil) and of the whole machine (``/proc/stat``):

   - *audit CPU*: the audit processes (and any reader process they start);
   - *dask CPU*: the worker processes around them, plus this process
     (client, scheduler, nannies, the Parquet store);
   - *busy*: the share of the wall time the workers spent inside a file's task;
   - *others*: cores the machine spent on processes that are not this run's
     (other sessions): the audits cannot get two cores when they are taken.
     Linux with autogroup (the default) shares the cores between sessions
     first: with k other busy sessions this run gets about 2/(k + 1) cores
     whether it starts 1 worker or 2 (the benchmark prints k).  The speed-up
     is a figure of a quiet machine.

   The speed-up is files/s on 2 workers over files/s on 1 (ideal 2.00).  "CPU per
   file" on 1 and on 2 workers should be equal: when it grows with 2 workers the
   two audits slow each other down (memory, caches), which no scheduling fixes.
2. Per-file overhead once warm: ``--tiny`` copies of a one-curve file on 1
   worker; wall time per file on the cluster minus the same file's audit in one
   warm process (side by side, same machine).
3. A cost model of a 1e6-file corpus on N workers from these figures: time,
   memory per worker (worker + audit process RSS), client memory, store size.

Nothing here asserts a time.  The load average is printed at the start and the end.
"""

from __future__ import annotations

import argparse
import os
import shutil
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
        one, five, fifteen = os.getloadavg()
    except OSError:
        return "load average unknown"
    return (f"load average {one:.2f} {five:.2f} {fifteen:.2f} (1/5/15 min) on "
            f"{os.cpu_count()} cores")


def _corpus(folder: Path, copies: int) -> int:
    """Symbolic links to the shared corpus, ``copies`` times under different names."""
    from splinecad.validation.corpus.discover import is_step_name

    sources = sorted(p for p in CORPUS.iterdir() if is_step_name(p.name))
    for k in range(copies):
        for p in sources:
            (folder / f"{k:03d}_{p.name}").symlink_to(p)
    return len(sources) * copies


def _tiny(folder: Path, n: int) -> None:
    from splinecad import BSplineCurve, knots
    from splinecad.step import write_step

    pts = np.array([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]], float)
    base = write_step(BSplineCurve(pts, knots.clamped_uniform(4, 3), 3), folder / "tiny.step")
    for i in range(n):
        shutil.copyfile(base, folder / f"t{i:04d}.step")
    base.unlink()


def _sessions() -> str:
    """Whether the kernel shares CPU per session (autogroup) and how many others are running.

    With ``kernel.sched_autogroup_enabled`` = 1 the scheduler splits the cores
    between sessions first, then between a session's processes: when k other
    sessions are busy this run gets about cores / (k + 1) however many workers
    it starts, and 2 workers cannot beat 1.
    """
    try:
        enabled = Path("/proc/sys/kernel/sched_autogroup_enabled").read_text().strip() == "1"
        mine = Path("/proc/self/autogroup").read_text().split()[0]
    except OSError:
        return "CPU shared per process (no autogroup information)"
    if not enabled:
        return "CPU shared per process (autogroup off)"
    busy: set[str] = set()
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            state = (proc / "stat").read_text().rsplit(")", 1)[1].split()[0]
            group = (proc / "autogroup").read_text().split()[0]
        except (OSError, IndexError):
            continue
        if state == "R" and group != mine:
            busy.add(group)
    return (f"CPU shared per session (autogroup on): {len(busy)} other session(s) running now"
            + (f", so this run gets about {os.cpu_count()}/{len(busy) + 1} cores whatever its "
               "worker count" if busy else ""))


# -- CPU accounting ------------------------------------------------------------------------------

def _machine() -> tuple[float, float]:
    """(busy, total) CPU seconds of the whole machine since boot (/proc/stat)."""
    with open("/proc/stat") as fh:
        fields = [float(x) for x in fh.readline().split()[1:]]
    tick = os.sysconf("SC_CLK_TCK")
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0.0)  # idle + iowait
    return (sum(fields[:8]) - idle) / tick, sum(fields[:8]) / tick


def _tree() -> dict[int, tuple[str, float]]:
    """CPU seconds of this process and every descendant, by pid, with its role.

    A process's own CPU (all its threads) plus that of its children already
    waited for (a reader process the audit started and reaped); roles: "audit"
    (an audit process), "worker" (a Dask worker process), "client" (this one:
    client, scheduler and nannies of the embedded cluster).
    """
    import psutil

    me = psutil.Process()
    out: dict[int, tuple[str, float]] = {}
    for p in [me, *me.children(recursive=True)]:
        try:
            t = p.cpu_times()
            cmd = " ".join(p.cmdline())
        except psutil.Error:
            continue
        role = ("client" if p.pid == me.pid else
                "audit" if "corpus.child" in cmd or "step_read" in cmd else "worker")
        out[p.pid] = (role, t.user + t.system + t.children_user + t.children_system)
    return out


def _cpu_delta(before: dict[int, tuple[str, float]],
               after: dict[int, tuple[str, float]]) -> dict[str, float]:
    out = {"audit": 0.0, "worker": 0.0, "client": 0.0}
    for pid, (role, cpu) in after.items():
        out[role] += cpu - before.get(pid, (role, 0.0))[1]
    return out


# -- one run -------------------------------------------------------------------------------------

def _run(paths: list[Path], out: Path, client: Any) -> tuple[Any, dict[str, Any]]:
    import pyarrow.compute as pc

    from splinecad.validation.corpus.driver import run_corpus
    from splinecad.validation.corpus.store import files_dataset

    m0, tree0 = _machine(), _tree()
    summary = run_corpus(paths, out=out, client=client, time_limit=600)
    m1, tree1 = _machine(), _tree()
    t = files_dataset(out).to_table(columns=["seconds", "cpu_seconds", "task_seconds",
                                             "worker"])
    per_worker: dict[str, float] = {}
    for w, s in zip(t.column("worker").to_pylist(), t.column("task_seconds").to_pylist()):
        per_worker[w] = per_worker.get(w, 0.0) + (s or 0.0)
    cpu = _cpu_delta(tree0, tree1)
    machine_busy = m1[0] - m0[0]
    return summary, {
        "audit_wall": float(pc.sum(t.column("seconds")).as_py() or 0.0),
        "audit_cpu_rows": float(pc.sum(t.column("cpu_seconds")).as_py() or 0.0),
        "task": float(pc.sum(t.column("task_seconds")).as_py() or 0.0),
        "per_worker": per_worker, **{f"cpu_{k}": v for k, v in cpu.items()},
        "machine_busy": machine_busy, "machine_total": m1[1] - m0[1],
        "others": max(0.0, machine_busy - sum(cpu.values()))}


def _memory(client: Any) -> dict[str, float]:
    import psutil

    from splinecad.validation.corpus.worker import worker_info

    info = client.run(worker_info)
    workers = [v["worker_rss"] for v in info.values()]
    children = [c for v in info.values() for c in v["children_rss"]]
    return {"worker": float(np.mean(workers)), "child": float(np.max(children or [0])),
            "client": float(psutil.Process().memory_info().rss)}


def _inprocess_tiny(tiny: Path) -> float:
    """Seconds per audit of the one-curve file in one warm process (this one)."""
    from splinecad.validation.audit import audit_file

    audit_file(tiny, isolate=False)
    t0 = time.perf_counter()
    for _ in range(20):
        audit_file(tiny, isolate=False)
    return (time.perf_counter() - t0) / 20


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--copies", type=int, default=5,
                    help="times the shared corpus is repeated (default 5: 50 files)")
    ap.add_argument("--workers", default="1,2", help="worker counts to run (default 1,2)")
    ap.add_argument("--tiny", type=int, default=60,
                    help="one-curve files for the per-file overhead (default 60)")
    args = ap.parse_args([] if argv is None else argv)
    counts = [int(x) for x in args.workers.split(",") if x.strip()]
    if not CORPUS.is_dir():
        print(f"skipped: the shared corpus is not at {CORPUS}")
        return
    from splinecad.validation.corpus.driver import connect
    from splinecad.validation.corpus.worker import WarmAuditPlugin

    start_load = _load()
    t_start = time.perf_counter()
    print(f"start: {start_load}; {_sessions()}", flush=True)
    res: dict[int, dict[str, Any]] = {}
    mem: dict[str, float] = {}
    overhead: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for d in ("corpus", "warm", "tiny"):
            (work / d).mkdir()
        n_files = _corpus(work / "corpus", args.copies)
        _tiny(work / "warm", 4)
        _tiny(work / "tiny", args.tiny)
        for n in counts:
            client, cluster = connect(workers=n)
            try:
                client.register_plugin(WarmAuditPlugin())
                _run([work / "warm"], work / f"warm{n}", client)  # every audit process warm
                if n == min(counts) and args.tiny:
                    s, f = _run([work / "tiny"], work / f"tiny{n}", client)
                    overhead = {"wall": s.seconds / s.files * n,
                                "task": f["task"] / s.files, "audit": f["audit_wall"] / s.files}
                s, f = _run([work / "corpus"], work / f"out{n}", client)
                res[n] = {"files": s.files, "curves": s.curves, "wall": s.seconds,
                          "load": os.getloadavg()[0], **f}
                r = res[n]
                print(f"{n} worker(s): {s.files} files, {s.curves} curves in {s.seconds:.1f} s;"
                      f" audit CPU {r['cpu_audit']:.1f} s, dask CPU "
                      f"{r['cpu_worker'] + r['cpu_client']:.1f} s, other processes "
                      f"{r['others']:.1f} CPU s -- {_load()}; {_sessions()}", flush=True)
                if n == max(counts):
                    mem = _memory(client)
            finally:
                client.close()
                cluster.close()
        inproc = _inprocess_tiny(work / "tiny" / "t0000.step") if args.tiny else 0.0
        store_bytes = sum(p.stat().st_size for p in
                          (work / f"out{max(counts)}").rglob("part-*.parquet"))
    _table(res, n_files, args.copies)
    if overhead:
        print(f"\nper-file overhead once warm ({args.tiny} one-curve files, {min(counts)} "
              f"worker(s)): {overhead['wall'] * 1e3:.1f} ms per file on the cluster vs "
              f"{inproc * 1e3:.1f} ms for audit_file in one warm process: overhead "
              f"{(overhead['wall'] - inproc) * 1e3:.1f} ms per file (goal < 200 ms); the "
              f"worker's task around the audit process: "
              f"{(overhead['task'] - overhead['audit']) * 1e3:.1f} ms")
    _cost_model(res, (overhead["wall"] - inproc) if overhead else 0.0, mem, store_bytes,
                n_files)
    took = time.perf_counter() - t_start
    print(f"\nend: {_load()}; {_sessions()}; the benchmark took {took:.0f} s "
          f"(started at {start_load})")


def _table(res: dict[int, dict[str, Any]], n_files: int, copies: int) -> None:
    print(f"\n{n_files} files ({copies} x the shared corpus, largest first within a batch)")
    head = (f"{'workers':>7} {'wall s':>7} {'files/s':>8} {'curves/s':>9} {'CPU/file':>9} "
            f"{'audit':>6} {'worker':>7} {'client':>7} {'busy':>5} {'others':>7} {'load':>5}")
    print(head)
    print(f"{'':>7} {'':>7} {'':>8} {'':>9} {'audit s':>9} {'cores':>6} {'cores':>7} "
          f"{'cores':>7} {'':>5} {'cores':>7} {'1min':>5}")
    for n, r in sorted(res.items()):
        busy = np.mean([v / r["wall"] for v in r["per_worker"].values()] or [0.0])
        print(f"{n:>7} {r['wall']:>7.1f} {r['files'] / r['wall']:>8.3f} "
              f"{r['curves'] / r['wall']:>9.1f} {r['cpu_audit'] / r['files']:>9.2f} "
              f"{r['cpu_audit'] / r['wall']:>6.2f} {r['cpu_worker'] / r['wall']:>7.3f} "
              f"{r['cpu_client'] / r['wall']:>7.3f} {busy:>5.0%} "
              f"{r['others'] / r['wall']:>7.2f} {r['load']:>5.1f}")
    print("  CPU/file: audit CPU (audit processes + their readers) per file; cores: CPU s per"
          " wall s of the audit processes, of the Dask worker processes around them, of this "
          "process (client, scheduler, nannies, Parquet store); busy: share of the wall time "
          "each worker spent in a file's task; others: cores the machine gave to processes "
          "outside this run")
    if 1 in res and 2 in res:
        r1, r2 = res[1], res[2]
        speedup = (r2["files"] / r2["wall"]) / (r1["files"] / r1["wall"])
        cpu_ratio = (r2["cpu_audit"] / r2["files"]) / (r1["cpu_audit"] / r1["files"])
        print(f"speed-up 1 -> 2 workers: {speedup:.2f}x in files/s (ideal 2.00x); audit CPU "
              f"per file on 2 workers / on 1: {cpu_ratio:.2f} (1.00: the two audits do not "
              f"slow each other); the audits obtained {r1['cpu_audit'] / r1['wall']:.2f} and "
              f"{r2['cpu_audit'] / r2['wall']:.2f} cores while other processes used "
              f"{r1['others'] / r1['wall']:.2f} and {r2['others'] / r2['wall']:.2f}")


def _cost_model(res: dict[int, dict[str, Any]], overhead: float, mem: dict[str, float],
                store_bytes: int, n_run: int) -> None:
    top = res[max(res)]  # the audit CPU per file with every worker busy (any contention)
    cpu_per_file = top["cpu_audit"] / top["files"]
    curves_per_file = top["curves"] / top["files"]
    # a Dask worker process takes this share of its core beside its audit process
    share = min(0.5, top["cpu_worker"] / top["wall"] / max(res))
    client_cores = top["cpu_client"] / top["wall"]
    per_file = cpu_per_file + max(overhead, 0.0)
    n_files = 1_000_000
    per_worker = mem.get("worker", 0.0) + mem.get("child", 0.0)
    store_per_file = store_bytes / max(1, n_run)
    print(f"\ncost model, 1e6 files like this corpus ({curves_per_file:.0f} curves per file): "
          f"{cpu_per_file:.2f} CPU s of audit per file (measured on {max(res)} busy "
          f"workers) + {max(overhead, 0.0) * 1e3:.0f} ms overhead, one core per worker of "
          f"which its Dask worker process takes {share:.1%}:")
    print(f"  {'workers':>8}  {'time':>10}  {'worker memory':>14}")
    for n in (1, 2, 8, 32, 128, 512):
        hours = n_files * per_file / (n * (1.0 - share)) / 3600
        print(f"  {n:>8}  {hours:>8.1f} h  {n * per_worker / 2**30:>11.1f} GiB")
    rate = top["files"] / top["wall"]
    print(f"  client + scheduler: {client_cores:.3f} core(s) at {rate:.2f} files/s here; at 512 "
          f"workers the cluster asks for {512 / per_file:.0f} files/s (Dask's scheduler "
          "costs well under 1 ms of CPU per task: a fraction of one core)")
    print(f"  per worker: {mem.get('worker', 0) / 2**20:.0f} MiB Dask worker + "
          f"{mem.get('child', 0) / 2**20:.0f} MiB audit process (largest RSS after the run)")
    print(f"  client: {mem.get('client', 0) / 2**20:.0f} MiB now; 8 bytes per stored file "
          f"(resume ids: {8 * n_files / 2**20:.0f} MiB for 1e6) plus a window of at most one "
          "batch (64 files) in flight")
    print(f"  store: {store_per_file / 1e3:.1f} kB of Parquet per file "
          f"({store_per_file * n_files / 2**30:.1f} GiB for 1e6 files)")


if __name__ == "__main__":
    main(sys.argv[1:])
