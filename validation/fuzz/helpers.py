"""Helpers that fuzz reproducers call: STEP text mutation and a first-call thread race.

They are importable on their own (``from validation.fuzz.helpers import ...``)
so that a reproducer printed in a fuzz report runs as it stands.
"""

from __future__ import annotations

import re
import sys
import threading
from pathlib import Path
from typing import Any

import numpy as np

MUTATIONS = ("delete-char", "duplicate-line", "delete-line", "swap-lines", "garble-number",
             "truncate", "drop-paren", "insert-junk", "swap-tokens", "empty-list")


def mutate_step(curve: Any, op: str, position: float, seed: int, path: str) -> str:
    """Write ``curve`` to STEP with splinecad, apply one mutation ``op`` to its DATA section.

    ``position`` in [0, 1) picks the line (and character) to mutate; ``seed``
    drives any further choice.  The mutated text is written to ``path``, which
    is returned.
    """
    from splinecad import step

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    text = step.write_step([curve], path).read_text()
    head, sep, data = text.partition("DATA;")
    lines = data.splitlines(keepends=True)
    rng = np.random.default_rng(seed)
    i = min(int(position * len(lines)), len(lines) - 1)
    line = lines[i]
    if op == "delete-char" and len(line) > 1:
        j = int(rng.integers(len(line) - 1))
        lines[i] = line[:j] + line[j + 1:]
    elif op == "duplicate-line":
        lines.insert(i, line)
    elif op == "delete-line":
        del lines[i]
    elif op == "swap-lines" and len(lines) > 1:
        j = int(rng.integers(len(lines)))
        lines[i], lines[j] = lines[j], lines[i]
    elif op == "garble-number":
        nums = list(re.finditer(r"-?\d+\.?\d*(E[-+]?\d+)?", line))
        if nums:
            m = nums[int(rng.integers(len(nums)))]
            junk = str(rng.choice(["1E400", "-0.", "NAN", "#99999", "1.5", "0", "-1", "''",
                                   "1E-400", "99999999999999999999"]))
            lines[i] = line[:m.start()] + junk + line[m.end():]
    elif op == "truncate":
        lines = lines[:i] + [line[: len(line) // 2]]
    elif op == "drop-paren":
        spots = [m.start() for m in re.finditer(r"[()]", line)]
        if spots:
            j = spots[int(rng.integers(len(spots)))]
            lines[i] = line[:j] + line[j + 1:]
    elif op == "insert-junk":
        j = int(rng.integers(len(line) + 1))
        lines[i] = line[:j] + str(rng.choice([",", "(", ")", "#", "'", ";", "$", "*"])) + line[j:]
    elif op == "swap-tokens":
        refs = list(re.finditer(r"#\d+", line))
        if len(refs) >= 2:
            a, b = refs[0], refs[-1]
            lines[i] = (line[:a.start()] + b.group() + line[a.end():b.start()] + a.group()
                        + line[b.end():])
    elif op == "empty-list":
        lists = list(re.finditer(r"\([^()]*\)", line))
        if lists:
            m = lists[int(rng.integers(len(lists)))]
            lines[i] = line[:m.start()] + "()" + line[m.end():]
    Path(path).write_text(head + sep + "".join(lines))
    return path


def threaded_first_call(curve: Any, t: Any, threads: int = 6) -> list[Any]:
    """Evaluate a fresh ``curve`` at ``t`` from several threads at once (first call races).

    Returns the per-thread results; an exception in a thread is returned in
    its place.  The interpreter's switch interval is shortened meanwhile.
    """
    barrier = threading.Barrier(threads)
    out: list[Any] = [None] * threads

    def work(k: int) -> None:
        try:
            barrier.wait()
            out[k] = curve(t)
        except Exception as exc:  # reported by the oracle
            out[k] = exc

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        pool = [threading.Thread(target=work, args=(k,)) for k in range(threads)]
        for th in pool:
            th.start()
        for th in pool:
            th.join()
    finally:
        sys.setswitchinterval(old)
    return out
