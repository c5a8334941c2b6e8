"""The parent: worker processes, per-input and per-batch time limits, crash recovery.

Workers are started with the ``spawn`` context (a fresh interpreter each; no
inherited threads or OCCT state) and reused for many inputs.  Before each
input a worker writes the input's index and start time into shared memory, so
when it dies (SIGSEGV, abort) the parent knows which input killed it, records
a *crash*, starts a new worker and re-queues the rest of the batch.  An input
running longer than ``input_limit`` (or a batch longer than ``batch_limit``)
is a *hang*: the worker is killed and replaced the same way.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import resource
import sys
import tempfile
import time
from collections import deque
from dataclasses import dataclass, field
from multiprocessing.connection import wait
from typing import Any

from .generators import generate
from .worker import CRASH, HANG, finding, worker_main


@dataclass
class RunResult:
    inputs: int = 0
    outcomes: dict[str, dict[str, int]] = field(default_factory=dict)
    findings: list[dict[str, Any]] = field(default_factory=list)
    wall: float = 0.0
    restarts: int = 0
    cpu: float = 0.0  # CPU seconds of the workers (and their isolated children)
    interrupted: bool = False


class _Worker:
    def __init__(self, ctx: Any, seed: int, only: list[str] | None, isolated_limit: float,
                 tmp: str) -> None:
        self.state = ctx.Array("d", 2, lock=False)
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=worker_main, args=(child, seed, only, self.state,
                                                          isolated_limit, tmp), daemon=True)
        self.proc.start()
        child.close()
        self.ready = False
        self.batch: tuple[int, list[int]] | None = None
        self.batch_start = 0.0

    def kill(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join(5)
        self.conn.close()


def run(inputs: int, *, seed: int, jobs: int = 2, batch: int = 40, input_limit: float = 60.0,
        batch_limit: float = 600.0, only: list[str] | None = None, start: int = 0,
        progress: bool = False) -> RunResult:
    """Run inputs ``start .. start + inputs - 1`` of ``seed`` on ``jobs`` workers."""
    ctx = mp.get_context("spawn")
    tmp_root = tempfile.mkdtemp(prefix="splinecad-fuzz-")
    queue: deque[list[int]] = deque()
    idx = list(range(start, start + inputs))
    for i in range(0, len(idx), batch):
        queue.append(idx[i: i + batch])
    result = RunResult()
    t0 = time.monotonic()
    usage0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu0 = usage0.ru_utime + usage0.ru_stime
    workers = [_Worker(ctx, seed, only, input_limit, os.path.join(tmp_root, f"w{k}"))
               for k in range(jobs)]
    next_id = 0
    done = 0
    startup_failures = 0
    last_print = 0.0

    def replace(k: int, w: _Worker) -> None:
        w.kill()
        result.restarts += 1
        workers[k] = _Worker(ctx, seed, only, input_limit, os.path.join(tmp_root, f"w{k}"))

    def requeue_after(w: _Worker, bad: int) -> None:
        assert w.batch is not None
        rest = [i for i in w.batch[1] if i != bad]
        if rest:
            queue.appendleft(rest)

    try:
        while done < inputs and not result.interrupted:
            for w in workers:
                if w.ready and w.batch is None and queue:
                    w.batch = (next_id, queue.popleft())
                    next_id += 1
                    w.batch_start = time.monotonic()
                    w.conn.send(w.batch)
            handles = [w.conn for w in workers] + [w.proc.sentinel for w in workers]
            ready = wait(handles, timeout=1.0)
            for k, w in enumerate(list(workers)):
                if w.conn in ready:
                    try:
                        msg = w.conn.recv()
                    except (EOFError, OSError):
                        msg = None
                    if msg is not None:
                        if msg[0] == "ready":
                            w.ready = True
                        elif msg[0] == "done":
                            _, _, outcomes, found = msg
                            n = sum(c for v in outcomes.values() for k, c in v.items()
                                    if k != "cpu_us")
                            done += n
                            _merge(result.outcomes, outcomes)
                            result.findings.extend(found)
                            w.batch = None
                        continue
                if not w.proc.is_alive():
                    if not w.ready:
                        startup_failures += 1
                        if startup_failures > 3:
                            raise RuntimeError(
                                f"fuzz workers die while starting (exit {w.proc.exitcode});"
                                " run `python -c 'import validation.fuzz.worker'` to see why")
                    cur = int(w.state[0])
                    code = w.proc.exitcode
                    if w.batch is not None and cur >= 0:
                        case = generate(seed, cur, set(only) if only else None)
                        sig = f"killed by signal {-code}" if code and code < 0 else f"exit {code}"
                        result.findings.append(finding(case, CRASH, sig, "worker died"))
                        if progress:
                            print(f"  crash: input {cur} ({case.function}) {sig}",
                                  file=sys.stderr, flush=True)
                        _merge(result.outcomes, {case.family: {"failed": 1}})
                        done += 1
                        requeue_after(w, cur)
                    elif w.batch is not None:
                        queue.appendleft(w.batch[1])
                    replace(k, workers[k])
                    continue
                cur = int(w.state[0])
                now = time.monotonic()
                running = time.time() - w.state[1] if cur >= 0 else 0.0
                if w.batch is not None and (running > input_limit or
                                            now - w.batch_start > batch_limit):
                    case = generate(seed, cur if cur >= 0 else w.batch[1][0],
                                    set(only) if only else None)
                    why = (f"no answer in {input_limit:g} s" if running > input_limit else
                           f"batch over {batch_limit:g} s")
                    result.findings.append(finding(case, HANG, why, "worker killed"))
                    if progress:
                        print(f"  hang: input {case.index} ({case.function}) {why}",
                              file=sys.stderr, flush=True)
                    _merge(result.outcomes, {case.family: {"failed": 1}})
                    done += 1
                    requeue_after(w, case.index)
                    replace(k, w)
            if progress and time.monotonic() - last_print > 10:
                last_print = time.monotonic()
                el = last_print - t0
                print(f"  {done}/{inputs} inputs, {el:.0f} s, {done / max(el, 1e-9):.1f}/s,"
                      f" {len(result.findings)} findings, {result.restarts} worker restarts",
                      file=sys.stderr, flush=True)
    except KeyboardInterrupt:  # stop early: the inputs finished so far are reported
        result.interrupted = True
    finally:
        for w in workers:
            try:
                if w.proc.is_alive():
                    w.conn.send(None)
            except OSError:
                pass
        for w in workers:
            w.proc.join(10)
            w.kill()
        import shutil

        shutil.rmtree(tmp_root, ignore_errors=True)
    result.inputs = done
    result.wall = time.monotonic() - t0
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    result.cpu = usage.ru_utime + usage.ru_stime - cpu0
    return result


def _merge(into: dict[str, dict[str, int]], new: dict[str, dict[str, int]]) -> None:
    for fam, counts in new.items():
        dst = into.setdefault(fam, {})
        for k, v in counts.items():
            dst[k] = dst.get(k, 0) + v
