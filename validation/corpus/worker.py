"""What runs on a Dask worker: the per-file task and the plugin that warms the audit processes.

:func:`audit_task` is one file's task.  It takes a warm :class:`AuditChild` from
the worker's pool (one per worker thread), sends it the path and waits at most
the file's time limit.  A child that dies on a file (a segfault inside OCCT) is
replaced and the file tried once more in the new one; when that one dies too the
file is recorded as "crashed" with the signal, and the worker goes on with the
next file.  A file that passes its time limit is recorded as "timeout" (the
child is killed; a hang is not retried: it would cost the limit again).

:class:`WarmAuditPlugin` starts the children when a worker starts (and when the
nanny restarts one), so the JIT and OCCT start-up is paid once per worker, not
per file.
"""

from __future__ import annotations

import os
import threading
import time
from typing import Any

from .child import DEFAULT_AUDIT, AuditChild, ChildDied, ChildTimeout
from .header import file_exporter
from .rows import audit_rows, failed_rows

_lock = threading.Lock()
_idle: list[AuditChild] = []
_busy = 0  # processes taken by running tasks (a cancelled task may still be running)


class AuditStartError(RuntimeError):
    """The audit process cannot start on this worker (not the file's fault)."""


def _acquire(audit: str) -> AuditChild:
    # an idle process of this audit function if there is one, else any idle one
    # (it switches function without restarting: see AuditChild.use)
    global _busy
    with _lock:
        _busy += 1
        for i in range(len(_idle) - 1, -1, -1):
            if _idle[i].audit == audit:
                return _idle.pop(i)
        if _idle:
            return _idle.pop()
    try:
        return AuditChild(audit)
    except BaseException:
        with _lock:
            _busy -= 1
        raise


def _release(child: AuditChild) -> None:
    global _busy
    if child.alive and child.worn_out():
        child.close()  # the next file starts a fresh one
    with _lock:
        _busy -= 1
        _idle.append(child)


def close_children() -> None:
    """Stop every idle audit process of this worker."""
    with _lock:
        children = list(_idle)
        _idle.clear()
    for c in children:
        c.close()


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return f"pid {os.getpid()}"


def audit_task(path: str, time_limit: float | None, audit: str = DEFAULT_AUDIT,
               retries: int = 1) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Audit one file in a warm child process: (file row, curve rows) for the store."""
    t0 = time.perf_counter()
    try:
        size: int | None = os.path.getsize(path)
    except OSError:
        size = None
    exporter, family = file_exporter(path)
    meta: dict[str, Any] = {"size_bytes": size, "exporter": exporter, "family": family,
                            "worker": _worker_address()}
    child = _acquire(audit)
    attempts = 0
    try:
        while True:
            attempts += 1
            try:
                if not child.alive:
                    child.start()
                try:
                    child._wait_ready()
                except ChildDied as exc:
                    raise AuditStartError(f"the audit process cannot start on "
                                          f"{meta['worker']}: {exc.reason}") from None
                if child.audit != audit:
                    try:
                        child.use(audit)
                    except RuntimeError as exc:
                        raise AuditStartError(f"the audit function {audit!r} cannot be loaded"
                                              f" on {meta['worker']}: {exc}") from None
                if attempts == 1:
                    t0 = time.perf_counter()  # a warm-up is the worker's cost, not the file's
                entry = child.call("audit", path, time_limit)
            except ChildTimeout:
                return failed_rows(path, "timeout", f"no result within the time limit of "
                                   f"{time_limit:g} s (audit process killed)",
                                   task_seconds=time.perf_counter() - t0, attempts=attempts,
                                   **meta)
            except ChildDied as exc:
                if attempts <= retries:
                    continue
                return failed_rows(path, "crashed", f"the audit process died on all {attempts}"
                                   f" attempts: {exc.reason}",
                                   task_seconds=time.perf_counter() - t0, attempts=attempts,
                                   **meta)
            except RuntimeError as exc:
                if isinstance(exc, AuditStartError):
                    raise
                return failed_rows(path, "error", str(exc),
                                   task_seconds=time.perf_counter() - t0, attempts=attempts,
                                   **meta)
            break
    finally:
        _release(child)
    return audit_rows(entry, task_seconds=time.perf_counter() - t0, attempts=attempts, **meta)


def idle_processes() -> list[tuple[int, str]]:
    """(pid, audit function) of this worker's idle audit processes (diagnostics, tests)."""
    with _lock:
        return sorted((c.proc.pid, c.audit) for c in _idle if c.proc is not None)


def worker_info() -> dict[str, Any]:
    """Memory of this worker process and its audit processes (bytes), for the cost model."""
    import psutil

    me = psutil.Process()
    children = [c.memory_info().rss for c in me.children(recursive=True)
                if c.is_running()]
    return {"worker_rss": me.memory_info().rss, "children_rss": children}


try:
    from distributed.diagnostics.plugin import WorkerPlugin as _Base
except ImportError:  # pragma: no cover - distributed is part of the scale extra
    _Base = object  # type: ignore[assignment,misc]


class WarmAuditPlugin(_Base):  # type: ignore[misc,valid-type]
    """Keeps one warm audit process per worker thread.

    Registered under one name: registering it again (every run does) keeps the
    warm processes, and tops them up to one per thread (they warm up in the
    background).  A run with another audit function reuses them too: a process
    switches function on its next file without restarting (AuditChild.use).
    """

    name = "splinecad-warm-audit"

    def __init__(self, audit: str = DEFAULT_AUDIT) -> None:
        self.audit = audit

    def setup(self, worker: Any) -> None:
        n = int(getattr(getattr(worker, "state", worker), "nthreads", 1) or 1)
        with _lock:  # a task of an interrupted run may still hold one
            have = len(_idle) + _busy
        for _ in range(max(0, n - have)):
            child = AuditChild(self.audit)
            with _lock:
                _idle.append(child)

    def teardown(self, worker: Any) -> None:
        # the next plugin of this name decides what to keep; a closing worker's
        # processes end with it (their pipe closes, and PR_SET_PDEATHSIG)
        pass
