"""The corpus driver: files streamed to a Dask cluster, results streamed to the store.

The client walks the corpus lazily (:func:`~validation.corpus.discover.iter_files`),
skips files already in the store (``resume``), and keeps a bounded window of
files in flight on the cluster (a few per worker thread, submitted in batches
with ``Client.map``, largest file of a batch first); every finished file is
written to the store and released, so the client's memory does not grow with
the corpus.

Failures, file by file:

- an audit that crashes its audit process is retried once in a fresh one on
  the worker, then recorded as "crashed" (:mod:`validation.corpus.worker`);
- an audit past the time limit is recorded as "timeout";
- a Dask worker that dies (killed, out of memory, machine lost) costs only the
  files it had in flight: the scheduler gives them to another worker, and a file
  whose workers died ``allowed-failures`` + 1 times (Dask's ``KilledWorker``) is
  recorded as "crashed".  The embedded cluster sets ``allowed-failures`` to 1 and
  ``worker-saturation`` to 1.0 (no task queued behind the running one, so a lost
  worker takes no bystander with it); for your own scheduler set them with
  ``DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES=1`` and
  ``DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION=1.0``.

Cost on the workers' cores: a task only waits on its audit process's pipe, but
a Dask worker's statistical profiler samples its threads every 10 ms; measured
on an idle embedded cluster of two workers it takes a third of Dask's own CPU.
The embedded cluster turns it off and polls memory and system use less often
(:data:`LOCAL_CONFIG`); for your own workers set
``DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False``.
"""

from __future__ import annotations

import logging
import os
import signal
import time
import uuid
from collections import Counter
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .child import DEFAULT_AUDIT
from .discover import batched, iter_files
from .header import file_exporter
from .rows import failed_rows, file_id
from .store import CorpusError, CorpusStore

#: Default time limit of one file's audit, seconds.
TIME_LIMIT = 600.0

#: How long to wait for the first worker of a cluster, seconds.
WORKER_WAIT = 300.0

#: Scheduler settings of the embedded cluster (see the module's description).
LOCAL_CONFIG = {"distributed.scheduler.allowed-failures": 1,
                "distributed.scheduler.worker-saturation": 1.0,
                "distributed.worker.profile.enabled": False,
                "distributed.worker.memory.monitor-interval": "1s",
                "distributed.admin.system-monitor.interval": "2s"}


@dataclass
class RunSummary:
    """What one :func:`run_corpus` call did."""

    out: str
    files: int = 0
    curves: int = 0
    skipped: int = 0
    by_status: Counter[str] = field(default_factory=Counter)
    seconds: float = 0.0
    workers: int = 0
    threads: int = 0
    interrupted: bool = False

    @property
    def clean(self) -> bool:
        return not self.interrupted and set(self.by_status) <= {"ok", "warn"}

    def headline(self) -> str:
        parts = ", ".join(f"{n} {s}" for s, n in sorted(self.by_status.items()))
        rate = self.files / self.seconds if self.seconds else 0.0
        extra = f" ({self.skipped} already in the store)" if self.skipped else ""
        return (f"{self.files} file(s) audited{extra}, {self.curves} curve(s) in "
                f"{self.seconds:.1f} s ({rate:.2f} files/s on {self.workers} worker(s)): "
                f"{parts or 'nothing to do'}" + (" -- interrupted" if self.interrupted else ""))


def _crashed_rows(path: str, reason: str) -> tuple[dict[str, Any], list[Any]]:
    try:
        size: int | None = os.path.getsize(path)
    except OSError:
        size = None
    exporter, family = file_exporter(path)
    return failed_rows(path, "crashed", reason, size_bytes=size, exporter=exporter,
                       family=family, attempts=0)


def _pending_paths(files: Iterable[str], store: CorpusStore, batch: int,
                   summary: RunSummary) -> Iterator[list[str]]:
    seen: set[int] = set()
    for chunk in batched(files, batch):
        ids = np.array([file_id(p) for p in chunk], dtype=np.int64)
        done = store.is_done(ids)
        todo = []
        for p, fid, d in zip(chunk, ids.tolist(), done):
            if d:
                summary.skipped += 1
            elif fid not in seen:
                seen.add(fid)
                todo.append(p)
        if todo:
            # largest first within a batch: the big files start early and the last
            # ones to finish are small, so no worker idles long at the end of a run
            todo.sort(key=_size, reverse=True)
            yield todo


def _size(path: str) -> int:
    try:
        return os.path.getsize(path)
    except OSError:
        return 0


def connect(scheduler: str | None = None, workers: int | None = None) -> tuple[Any, Any]:
    """(client, cluster): a client of ``scheduler``, or of a new local cluster (cluster None
    when connecting to an existing scheduler)."""
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        try:  # how long to keep trying: Dask's connect timeout (default 30 s)
            timeout = dask.config.get("distributed.comm.timeouts.connect", "30s")
            return Client(scheduler, timeout=timeout), None
        except (OSError, TimeoutError) as exc:
            raise CorpusError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    n = workers or max(1, os.cpu_count() or 1)
    # the worker processes ignore Ctrl-C (they inherit the ignored SIGINT): the client
    # handles it, stores what is finished and stops them
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if _main_thread() else None
    try:
        with dask.config.set(LOCAL_CONFIG):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=":0",
                                   silence_logs=logging.ERROR)
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    return Client(cluster), cluster


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def run_corpus(paths: Iterable[str | os.PathLike[str]] = (), *, out: str | os.PathLike[str],
               files_from: str | os.PathLike[str] | None = None, scheduler: str | None = None,
               workers: int | None = None, client: Any = None, resume: bool = False,
               time_limit: float | None = TIME_LIMIT, batch: int = 64,
               audit: str = DEFAULT_AUDIT, flush_files: int = 500,
               progress: bool = False,
               on_result: Callable[[dict[str, Any], RunSummary], None] | None = None,
               ) -> RunSummary:
    """Audit every STEP file under ``paths`` (and in ``files_from``) on a Dask cluster.

    Parameters
    ----------
    paths, files_from
        What to audit (see :func:`~validation.corpus.discover.iter_files`).
    out : path-like
        The results store (:mod:`validation.corpus.store`).
    scheduler : str, optional
        Address of a running scheduler (``tcp://host:8786``); by default a local
        cluster of ``workers`` processes (default: one per CPU) is started and
        stopped.  ``client`` may pass an existing ``distributed.Client`` instead.
    resume : bool
        Skip files whose rows are already in ``out``.
    time_limit : float or None
        Seconds one file's audit may take (None: no limit).
    audit : str
        The audit function ("module:function"); the default is the STEP audit.
    on_result : callable, optional
        Called with each file row as it is stored (progress, tests).

    Returns
    -------
    RunSummary
        Counts by status; ``interrupted`` is set when a KeyboardInterrupt stopped
        the run (what was finished is stored; rerun with ``resume=True``).
    """
    from distributed import as_completed
    from distributed.client import FutureCancelledError
    from distributed.scheduler import KilledWorker

    from .worker import AuditStartError, WarmAuditPlugin, audit_task

    store = CorpusStore(out, resume=resume, flush_files=flush_files)
    summary = RunSummary(out=str(out))
    own = client is None
    cluster = None
    if own:
        client, cluster = connect(scheduler, workers)
    bar = _progress(progress)
    t0 = time.perf_counter()
    pending: dict[str, tuple[str, Any]] = {}
    try:
        client.register_plugin(WarmAuditPlugin(audit))
        try:
            client.wait_for_workers(1, timeout=WORKER_WAIT)
        except TimeoutError:
            raise CorpusError(f"no Dask worker joined the scheduler within {WORKER_WAIT:.0f} s"
                              ) from None
        window = 4
        checked = -1.0

        def size_window() -> None:
            # two files per worker thread in flight; workers may come and go
            nonlocal window, checked
            if time.monotonic() - checked < 5.0:
                return
            checked = time.monotonic()
            threads = client.nthreads()
            summary.workers = max(summary.workers, len(threads))
            summary.threads = max(summary.threads, sum(threads.values()))
            window = max(2 * sum(threads.values()), 4)
        todo = _pending_paths(iter_files(paths, files_from), store, batch, summary)
        done_iter = as_completed()
        token = uuid.uuid4().hex[:8]
        exhausted = False

        def refill() -> None:
            nonlocal exhausted
            size_window()
            while not exhausted and len(pending) < window:
                chunk = next(todo, None)
                if chunk is None:
                    exhausted = True
                    return
                keys = [f"splinecad-audit-{token}-{file_id(p) & 0xFFFFFFFFFFFF:012x}"
                        for p in chunk]
                futures = client.map(audit_task, chunk, key=keys, time_limit=time_limit,
                                     audit=audit, pure=False)
                for fut, p in zip(futures, chunk):
                    pending[fut.key] = (p, fut)
                    done_iter.add(fut)

        refill()
        for fut in done_iter:
            path, _ = pending.pop(fut.key)
            try:
                frow, crows = fut.result()
            except KilledWorker as exc:
                frow, crows = _crashed_rows(
                    path, f"every Dask worker that ran it died ({exc}); it may kill its "
                    "process in a way the audit process cannot contain (memory?)")
            except AuditStartError as exc:
                raise CorpusError(str(exc)) from None
            except FutureCancelledError:
                raise CorpusError(f"the cluster cancelled the audit of {path}") from None
            finally:
                fut.release()
            store.add(frow, crows)
            summary.files += 1
            summary.curves += len(crows)
            summary.by_status[frow["status"]] += 1
            if bar is not None:
                bar.update(1)
                bar.set_postfix_str(" ".join(f"{k}:{v}" for k, v in
                                             sorted(summary.by_status.items())), refresh=False)
            if on_result is not None:
                on_result(frow, summary)
            refill()
    except KeyboardInterrupt:
        summary.interrupted = True
    finally:
        summary.seconds = time.perf_counter() - t0
        if pending:  # interrupted: nothing more is needed from the cluster
            try:
                client.cancel([f for _, f in pending.values()])
            except Exception:  # the cluster may be gone already
                pass
        if bar is not None:
            bar.close()
        try:
            store.close()
        finally:
            if own:
                client.close()
                if cluster is not None:
                    cluster.close()
    return summary


def _progress(enabled: bool) -> Any:
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(unit="file", desc="audit", dynamic_ncols=True)
