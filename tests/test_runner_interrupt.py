"""Ctrl-C reaches the battery while it waits for a long case (validation.runner)."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from splinecad.validation import runner

ROOT = Path(__file__).resolve().parent.parent


class _Slow:
    """An imap-like iterator: times out twice, then yields its values."""

    def __init__(self, values: list[int]) -> None:
        self.values = list(values)
        self.timeouts = 0

    def next(self, timeout: float | None = None) -> int:
        assert timeout is not None and timeout > 0  # never a blocking wait
        if self.timeouts < 2:
            self.timeouts += 1
            raise mp.TimeoutError
        self.timeouts = 0
        return self.values.pop(0)


def test_responsive_yields_every_result_in_order() -> None:
    it = _Slow([3, 1, 2])
    assert list(runner._responsive(it, 3)) == [3, 1, 2]


_SCRIPT = """
import multiprocessing as mp, signal, threading, time
from splinecad.validation import runner

if __name__ == "__main__":
    pool = mp.get_context("spawn").Pool(1)
    pool.apply(time.sleep, (0,))  # the worker is up
    it = pool.imap(time.sleep, [120.0, 120.0])

    def shoot():
        time.sleep(0.5)
        signal.pthread_kill(threading.get_ident(), signal.SIGINT)

    threading.Thread(target=shoot).start()
    got = []
    try:
        for r in runner._responsive(it, 2):
            got.append(r)
        print("no interrupt", got)
    except KeyboardInterrupt:
        print("interrupted after", len(got), "results")
    finally:
        pool.terminate()
        pool.join()
"""


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigint_taken_by_another_thread_interrupts_the_wait(tmp_path: Path) -> None:
    # the kernel may hand a process-directed SIGINT to any thread; a main thread blocked
    # in imap's next() then noticed it only when the next result came (the open timeout
    # of test_ctrl_c_with_worker_processes); here each case would take 120 s.  In a
    # fresh interpreter started as from a shell: the test process's own SIGINT state
    # (pytest, its workers, libraries loaded by other tests) is not the CLI's
    script = tmp_path / "interrupt.py"
    script.write_text(_SCRIPT)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True,
                         timeout=200, preexec_fn=_default_sigint, cwd=tmp_path)
    assert out.stdout.strip() == "interrupted after 0 results", (out.stdout, out.stderr)
