"""A reusable, restartable worker process for auditing files in isolation with a time limit.

One interpreter is started once and audits file after file (warm: no import cost
per file); when a file crashes it or runs past the time limit, it is killed, the
file is reported with the reason, and a fresh worker takes the next file.
Requests and answers are pickled, length-prefixed, over the worker's own pipes
(OCCT's messages on the worker's stdout go to /dev/null).
"""

from __future__ import annotations

import os
import pickle
import select
import struct
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

_SERVE = """
import sys
sys.path[:0] = {paths!r}
from splinecad.validation.audit_worker import _serve
_serve()
"""


class AuditWorker:
    """A child process that runs :func:`validation.audit.audit_file` in-process on request."""

    def __init__(self) -> None:
        self._proc: subprocess.Popen[bytes] | None = None

    def _start(self) -> subprocess.Popen[bytes]:
        if self._proc is None or self._proc.poll() is not None:
            root = str(Path(__file__).resolve().parents[1])
            paths = [root, *[p for p in sys.path if p and p != root]]
            self._proc = subprocess.Popen(
                [sys.executable, "-c", _SERVE.format(paths=paths)], stdin=subprocess.PIPE,
                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        return self._proc

    def audit(self, path: str, timeout: float, **options: Any) -> dict[str, Any]:
        """The audit of ``path`` (an "error" entry when the worker died or timed out)."""
        proc = self._start()
        assert proc.stdin is not None and proc.stdout is not None
        data = pickle.dumps((path, options))
        t0 = time.perf_counter()
        try:
            proc.stdin.write(struct.pack("<Q", len(data)) + data)
            proc.stdin.flush()
            header = _read(proc, 8, timeout)
            (size,) = struct.unpack("<Q", header)
            answer: dict[str, Any] = pickle.loads(
                _read(proc, size, timeout - (time.perf_counter() - t0)))
            return answer
        except TimeoutError:
            self.close()
            reason = f"the audit did not finish within {timeout:g} s (stopped)"
        except (EOFError, BrokenPipeError, OSError, pickle.UnpicklingError):
            code = proc.wait()
            self._proc = None
            how = f"signal {-code}" if code < 0 else f"exit code {code}"
            reason = f"the audit process died on this file ({how})"
        return {"file": path, "path": str(Path(path).resolve()), "status": "error",
                "reason": reason, "curves": [], "problems": [],
                "seconds": round(time.perf_counter() - t0, 3)}

    def close(self) -> None:
        if self._proc is not None:
            if self._proc.poll() is None:
                self._proc.kill()
            self._proc.wait()
            self._proc = None


def _read(proc: subprocess.Popen[bytes], n: int, timeout: float) -> bytes:
    assert proc.stdout is not None
    fd = proc.stdout.fileno()
    buf = b""
    deadline = time.perf_counter() + max(timeout, 0.0)
    while len(buf) < n:
        left = deadline - time.perf_counter()
        if left <= 0:
            raise TimeoutError
        ready, _, _ = select.select([fd], [], [], left)
        if not ready:
            raise TimeoutError
        chunk = os.read(fd, n - len(buf))
        if not chunk:
            raise EOFError
        buf += chunk
    return buf


def _serve() -> None:
    """The worker's loop: read a request, audit in-process, answer."""
    from .audit import audit_file

    out = os.fdopen(os.dup(1), "wb")
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)  # OCCT's messages must not reach the answer stream
    sys.stdout = open(os.devnull, "w")  # noqa: SIM115
    inp = sys.stdin.buffer
    while True:
        header = inp.read(8)
        if len(header) < 8:
            return
        (size,) = struct.unpack("<Q", header)
        path, options = pickle.loads(inp.read(size))
        try:
            answer = audit_file(path, isolate=False, **options)
        except Exception as exc:  # an audit bug is this file's finding, the worker lives on
            answer = {"file": path, "path": str(Path(path).resolve()), "status": "error",
                      "reason": f"{type(exc).__name__}: {exc}", "curves": [], "problems": []}
        data = pickle.dumps(answer)
        out.write(struct.pack("<Q", len(data)) + data)
        out.flush()
