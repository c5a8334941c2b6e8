"""A progress line for the battery: only on a terminal, ETA only after the warm-up.

The first cases of each worker process compile the numba kernels (seconds
each), so a rate measured from the start predicts hours; the ETA is shown
once :data:`WARMUP` cases per worker have finished, from the rate since then.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

#: Cases per worker process before the ETA is shown.
WARMUP = 2


class Progress:
    """``validate  12/690 cases [#####.....]  ETA 0:35`` on one terminal line.

    Does nothing when ``enabled`` is false or ``stream`` is not a terminal
    (no ``\\r`` frames in pipes and files).
    """

    def __init__(self, total: int, *, jobs: int = 1, enabled: bool = True,
                 stream: TextIO | None = None, label: str = "validate") -> None:
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(enabled and isatty is not None and isatty())
        self.total = max(total, 1)
        self.done = 0
        self.label = label
        self.warmup = min(WARMUP * max(jobs, 1), max(total - 1, 0))
        self._t_warm: float | None = None
        self._warm_done = 0
        self._last = 0.0

    def eta(self, now: float | None = None) -> float | None:
        """Seconds left, or None during the warm-up."""
        now = time.perf_counter() if now is None else now
        if self._t_warm is None or self.done <= self._warm_done:
            return None
        rate = (self.done - self._warm_done) / max(now - self._t_warm, 1e-9)
        return (self.total - self.done) / rate

    def update(self, n: int = 1) -> None:
        self.done += n
        now = time.perf_counter()
        if self._t_warm is None and self.done >= self.warmup:
            self._t_warm, self._warm_done = now, self.done
        if not self.enabled or (now - self._last < 0.2 and self.done < self.total):
            return
        self._last = now
        import shutil

        width = min(shutil.get_terminal_size((100, 24)).columns, 100) - 1
        eta = self.eta(now)
        if eta is None:
            tail = "  warming up (JIT)"
        else:
            tail = f"  ETA {int(eta) // 60}:{int(eta) % 60:02d}"
        head = f"{self.label} {self.done}/{self.total} cases "
        bar_w = max(5, width - len(head) - len(tail) - 2)
        fill = int(bar_w * self.done / self.total)
        line = f"{head}[{'#' * fill}{'.' * (bar_w - fill)}]{tail}"
        self.stream.write("\r" + line[:width])
        self.stream.flush()

    def close(self) -> None:
        """Erase the line (the summary follows)."""
        if self.enabled:
            self.stream.write("\r\x1b[2K")
            self.stream.flush()
