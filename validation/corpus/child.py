"""A long-lived audit process: one per worker thread, warm, reused for every file.

The corpus workers never audit a file in their own process: a file that makes
OCCT segfault or hang would take the Dask worker (and every file queued on it)
down with it.  Each worker thread owns an :class:`AuditChild`, a Python process
started once (``python -m validation.corpus.child``), which imports the audit
and warms the numba kernels and OCCT on a small generated STEP file, then audits
one path at a time, sent through a pipe.  The parent waits with the file's time
limit; when the limit passes it kills the child (:class:`ChildTimeout`); when the
child dies (a signal, a C++ abort) it raises :class:`ChildDied` with the signal
and the end of the child's fatal-error trace.  A new child is started for the
next file.  Once warm, the cost per file is two pipe messages.

The child dies with its parent (``PR_SET_PDEATHSIG`` on Linux, plus a watchdog
that checks the parent pid), so a killed worker leaves no orphans.
"""

from __future__ import annotations

import faulthandler
import importlib
import inspect
import os
import pickle
import queue
import select
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from typing import Any

#: The audit function the child runs, as "module:function".
DEFAULT_AUDIT = "splinecad.validation.audit:audit_file"
#: How long a new child may take to import and warm up before it is declared broken.
WARM_LIMIT = 600.0
#: A child is replaced after this many files, or when its resident memory passes RSS_LIMIT
#: bytes after a file (what OCCT or a huge file leaves behind does not accumulate).
RECYCLE_FILES = 1000
RSS_LIMIT = 4 << 30

_LEN = struct.Struct("<Q")


class ChildTimeout(Exception):
    """The audit did not answer within its time limit (the child was killed)."""


class ChildDied(Exception):
    """The audit process died; ``reason`` names the signal or exit code."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def _send(fd: int, obj: Any) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    view = memoryview(_LEN.pack(len(data)) + data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


def _read_exact(fd: int, n: int, deadline: float | None) -> bytes:
    parts, got = [], 0
    while got < n:
        if deadline is not None:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                raise TimeoutError
        chunk = os.read(fd, min(n - got, 1 << 20))
        if not chunk:
            raise EOFError
        parts.append(chunk)
        got += len(chunk)
    return b"".join(parts)


def _recv(fd: int, deadline: float | None = None) -> Any:
    (n,) = _LEN.unpack(_read_exact(fd, _LEN.size, deadline))
    return pickle.loads(_read_exact(fd, n, deadline))


def _signal_name(code: int) -> str:
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exited with code {code}"


# -- the parent side ------------------------------------------------------------------------

class _Spawner:
    """Starts children from one long-lived thread (a child's PDEATHSIG follows that thread)."""

    def __init__(self) -> None:
        self._jobs: queue.Queue[tuple[Callable[[], Any], queue.Queue[Any]]] = queue.Queue()
        threading.Thread(target=self._run, name="splinecad-audit-spawner", daemon=True).start()

    def _run(self) -> None:
        while True:
            fn, reply = self._jobs.get()
            try:
                reply.put((True, fn()))
            except BaseException as exc:  # handed back to the caller
                reply.put((False, exc))

    def call(self, fn: Callable[[], Any]) -> Any:
        reply: queue.Queue[Any] = queue.Queue()
        self._jobs.put((fn, reply))
        ok, value = reply.get()
        if not ok:
            raise value
        return value


_spawner: _Spawner | None = None
_spawner_lock = threading.Lock()


def _spawn(fn: Callable[[], Any]) -> Any:
    global _spawner
    with _spawner_lock:
        if _spawner is None:
            _spawner = _Spawner()
    return _spawner.call(fn)


def _child_env() -> dict[str, str]:
    env = dict(os.environ)
    # the folders that hold splinecad and validation come first, whatever the worker's cwd
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    paths = [here] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    env["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(paths))
    # one core per audit: the cluster's parallelism is its processes
    for var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                "MKL_NUM_THREADS"):
        env[var] = "1"
    env.pop("PYTHONSTARTUP", None)
    return env


class AuditChild:
    """A warm audit process (see the module's description).

    Parameters
    ----------
    audit : str
        The audit function, ``"module:function"``, called as ``fn(path)`` (with
        ``isolate=False`` when it takes that argument: the child is the isolation).
    warm : bool
        Audit a small generated file first (imports OCCT, loads the numba kernels),
        so that the first real file costs no more than the others.
    """

    def __init__(self, audit: str = DEFAULT_AUDIT, *, warm: bool = True) -> None:
        self.audit = audit
        self.warm = warm
        self.proc: subprocess.Popen[bytes] | None = None
        self.warm_seconds: float | None = None
        self._to = self._from = -1
        self._err: Any = None
        self._ready = False
        self.calls = 0
        self.start()

    def start(self) -> None:
        """Start the process (it warms up in the background; :meth:`call` waits for it)."""
        self.close()
        c_read, p_write = os.pipe()
        p_read, c_write = os.pipe()
        err = tempfile.TemporaryFile()
        cmd = [sys.executable, "-m", "splinecad.validation.corpus.child", str(c_read), str(c_write),
               self.audit, str(os.getpid()), "warm" if self.warm else "cold"]

        def popen() -> subprocess.Popen[bytes]:
            return subprocess.Popen(cmd, pass_fds=(c_read, c_write), stdin=subprocess.DEVNULL,
                                    stdout=subprocess.DEVNULL, stderr=err, env=_child_env(),
                                    close_fds=True)

        try:
            self.proc = _spawn(popen)
        finally:
            os.close(c_read)
            os.close(c_write)
        self._to, self._from, self._err, self._ready = p_write, p_read, err, False
        self.calls = 0

    @property
    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def rss(self) -> int:
        """Resident memory of the process in bytes (0 when unknown or not running)."""
        if not self.alive:
            return 0
        assert self.proc is not None
        try:
            with open(f"/proc/{self.proc.pid}/statm") as fh:
                return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
        except (OSError, ValueError, IndexError):
            return 0

    def worn_out(self) -> bool:
        """True when the process should be replaced (see RECYCLE_FILES and RSS_LIMIT)."""
        return self.calls >= RECYCLE_FILES or self.rss() > RSS_LIMIT

    def _died(self) -> ChildDied:
        assert self.proc is not None
        try:
            code = self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            code = self.proc.wait()
        reason = _signal_name(code)
        tail = self._stderr_tail()
        if tail:
            reason += f": {tail}"
        self.close()
        return ChildDied(reason)

    def _stderr_tail(self) -> str:
        if self._err is None:
            return ""
        try:
            self._err.seek(0)
            text = self._err.read()[-4000:].decode("utf-8", "replace")
        except (OSError, ValueError):
            return ""
        lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
        fatal = [ln for ln in lines if ln.startswith("Fatal Python error")]
        return (fatal[-1] if fatal else lines[-1] if lines else "")[:300]

    def _wait_ready(self) -> None:
        if self._ready:
            return
        try:
            kind, info = _recv(self._from, time.monotonic() + WARM_LIMIT)
        except TimeoutError:
            self.kill()
            raise ChildDied(f"the audit process did not warm up within {WARM_LIMIT:.0f} s")\
                from None
        except EOFError:
            raise self._died() from None
        if kind != "ready":
            self.kill()
            raise ChildDied(f"the audit process failed to start: {info}")
        self.warm_seconds = info["warm"]
        self._ready = True

    def call(self, command: str, arg: Any, timeout: float | None) -> Any:
        """Run ``command`` ("audit", "pictures" or "use") on ``arg``; the result or the child's
        error.

        Raises :class:`ChildTimeout` (the child is killed) after ``timeout`` seconds
        and :class:`ChildDied` when the process dies; the next call starts a new one.
        An exception inside the audit comes back as ``RuntimeError``.
        """
        if not self.alive:
            self.start()
        self._wait_ready()
        deadline = None if timeout is None else time.monotonic() + timeout
        self.calls += 1
        try:
            _send(self._to, (command, arg))
            kind, value = _recv(self._from, deadline)
        except TimeoutError:
            self.kill()
            raise ChildTimeout(f"no result within {timeout:g} s") from None
        except (EOFError, BrokenPipeError):
            raise self._died() from None
        if kind == "exc":
            raise RuntimeError(value)
        return value

    def use(self, audit: str, timeout: float | None = WARM_LIMIT) -> None:
        """Make ``audit`` ("module:function") the function of the next "audit" calls.

        The process stays (OCCT and the kernels stay loaded): only the module of
        the new function is imported.  Raises ``RuntimeError`` when it cannot be
        loaded (the process keeps its previous function).
        """
        if audit != self.audit:
            self.call("use", audit, timeout)
            self.audit = audit

    def kill(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.close()

    def close(self) -> None:
        """Stop the process (closing its pipe ends it) and release the pipes."""
        for fd in (self._to, self._from):
            if fd >= 0:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self._to = self._from = -1
        if self.proc is not None:
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
            self.proc = None
        if self._err is not None:
            self._err.close()
            self._err = None
        self._ready = False


# -- the child side ---------------------------------------------------------------------------

def _die_with_parent(parent: int) -> None:
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass

    def watch() -> None:
        while True:
            if os.getppid() != parent:
                os._exit(3)
            time.sleep(1.0)

    if os.getppid() != parent:
        os._exit(3)
    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def load_audit(spec: str) -> Callable[[str], dict[str, Any]]:
    """The audit function named ``"module:function"``, called with ``isolate=False`` if it can."""
    module, _, name = spec.partition(":")
    fn = getattr(importlib.import_module(module), name or "audit_file")
    try:
        takes_isolate = "isolate" in inspect.signature(fn).parameters
    except (TypeError, ValueError):
        takes_isolate = False
    if takes_isolate:
        return lambda path: fn(path, isolate=False)
    return fn  # type: ignore[no-any-return]


def _warm(audit: Callable[[str], Any]) -> float:
    """Audit a small generated file once: imports OCCT, loads or compiles the numba kernels."""
    t0 = time.perf_counter()
    import numpy as np

    from splinecad import BSplineCurve, knots
    from splinecad.step import write_step

    pts = np.array([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0], [5, 1, 2]], dtype=float)
    curves = [BSplineCurve(pts, knots.clamped_uniform(5, 3), 3),
              BSplineCurve(pts, knots.clamped_uniform(5, 2), 2, weights=[1, 2, 1, 3, 1])]
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "warm.step")
        write_step(curves, path)
        audit(path)
    return time.perf_counter() - t0


def pictures(arg: dict[str, Any]) -> list[bytes | None]:
    """PNGs of curves of one STEP file, read once.

    ``arg``: path, items [(index, entity, title)]; a curve is found by its STEP
    entity ("#id") when the audit named one, else by the audit's index (curves
    grouped by entity in reading order, as the audit numbers them).
    """
    from splinecad.step import read_step

    res = read_step(arg["path"], errors="collect", periodic=False)
    groups: dict[Any, Any] = {}
    for j, rec in enumerate(res.curves):
        groups.setdefault(rec.entity if rec.entity is not None else ("edge", j), rec.curve)
    by_index = list(groups.values())
    out: list[bytes | None] = []
    for index, entity, title in arg["items"]:
        key = int(str(entity).lstrip("#")) if entity else None
        curve = groups.get(key) if key is not None else (
            by_index[index] if 0 <= index < len(by_index) else None)
        out.append(None if curve is None else picture(curve, title))
    return out


def picture(c: Any, title: str) -> bytes:
    """A PNG of one curve: its xy, xz and yz projections with poles and knots."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    lo, hi = c.domain
    t = np.linspace(lo, hi, 400)
    pts = np.asarray(c(t), dtype=float)
    poles = np.asarray(c.control_points, dtype=float)
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
        poles = np.column_stack([poles, np.zeros(len(poles))])
    flat = c.periodic_knots if c.is_periodic else c.knots
    inner = np.unique(np.asarray(flat, dtype=float))
    inner = inner[(inner > lo) & (inner < hi)]
    kp = np.asarray(c(inner), dtype=float).reshape(-1, pts.shape[1]) if inner.size else None
    fig, axes = plt.subplots(1, 3, figsize=(10, 3.4))
    for ax, (i, j, name) in zip(axes, [(0, 1, "xy"), (0, 2, "xz"), (1, 2, "yz")]):
        ax.plot(poles[:, i], poles[:, j], "o--", color="0.6", ms=3, lw=0.8, label="poles")
        ax.plot(pts[:, i], pts[:, j], "-", color="C0", lw=1.5, label="curve")
        if kp is not None:
            ax.plot(kp[:, i], kp[:, j], "|", color="C3", ms=8, label="knots")
        ax.set_title(name, fontsize=9)
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=7)
    axes[0].legend(fontsize=7)
    fig.suptitle(str(title)[:140], fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    plt.close(fig)
    return buf.getvalue()


def _cpu() -> float:
    """CPU seconds of this process (all threads) and of its finished children.

    The audit may read a file in a child of its own (``read_step``'s isolated
    reader): that CPU belongs to the file too.
    """
    import resource

    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + kids.ru_utime + kids.ru_stime


def main(argv: list[str]) -> int:
    """The child's loop: ``python -m validation.corpus.child RFD WFD AUDIT PARENT warm|cold``."""
    rfd, wfd, spec, parent = int(argv[0]), int(argv[1]), argv[2], int(argv[3])
    _die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is for the driver; this ends with it
    faulthandler.enable()
    try:
        audit = load_audit(spec)
        warm = _warm(audit) if argv[4:] == ["warm"] else 0.0
    except BaseException as exc:
        _send(wfd, ("error", f"{type(exc).__name__}: {exc}"))
        return 1
    _send(wfd, ("ready", {"warm": warm, "pid": os.getpid()}))
    current = [audit]

    def use(new_spec: str) -> None:
        current[0] = load_audit(new_spec)

    commands: dict[str, Callable[[Any], Any]] = {
        "audit": lambda path: current[0](path), "pictures": pictures, "use": use}
    while True:
        try:
            command, arg = _recv(rfd)
        except EOFError:
            return 0
        cpu = _cpu()
        try:
            result = commands[command](arg)
            if command == "audit" and isinstance(result, dict):
                result["cpu_seconds"] = _cpu() - cpu
        except Exception as exc:
            _send(wfd, ("exc", f"{type(exc).__name__}: {exc}"))
        else:
            _send(wfd, ("ok", result))


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
