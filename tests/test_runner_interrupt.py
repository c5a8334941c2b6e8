"""Ctrl-C reaches the battery while it waits for a long case (validation.runner)."""

from __future__ import annotations

import multiprocessing as mp
import signal
import sys
import threading
import time

import pytest

from splinecad.validation import runner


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


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigint_taken_by_another_thread_interrupts_the_wait() -> None:
    # the kernel may hand a process-directed SIGINT to any thread; a main thread blocked
    # in imap's next() then noticed it only when the next result came (the open timeout
    # of test_ctrl_c_with_worker_processes); here the case would take 120 s
    ctx = mp.get_context("spawn")
    pool = ctx.Pool(1)
    got: list[object] = []
    try:
        pool.apply(time.sleep, (0,))  # the worker is up
        it = pool.imap(time.sleep, [120.0, 120.0])

        def shoot() -> None:
            time.sleep(0.5)
            signal.pthread_kill(threading.get_ident(), signal.SIGINT)

        shooter = threading.Thread(target=shoot)
        shooter.start()
        with pytest.raises(KeyboardInterrupt):
            for r in runner._responsive(it, 2):
                got.append(r)
        shooter.join()
    finally:
        pool.terminate()
        pool.join()
    assert got == []  # interrupted before any result, not after the first one
