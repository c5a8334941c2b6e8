"""Large evaluations run in chunks on a thread pool: threads and fork must be safe."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import threading

import numpy as np

from splinecad import BSplineCurve, knots


def test_concurrent_calls_from_threads_agree() -> None:
    rng = np.random.default_rng(4)
    c = BSplineCurve(rng.normal(size=(300, 3)), knots.clamped_uniform(300, 3), 3)
    u = rng.random(60_000)  # above the chunking threshold
    # the serial path (small calls), the same kernel: bitwise equal
    ref = np.concatenate([c.derivatives(part, 2)[:, 0] for part in np.split(u, 60)])
    results: list[np.ndarray] = []

    def work() -> None:
        results.append(c.derivatives(u, 2)[:, 0])

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert len(results) == 4
    for r in results:
        assert np.array_equal(r, ref)


def test_a_forked_child_can_evaluate_after_the_parent_did() -> None:
    # a child inherits the pool object without its threads; it must not wait forever
    code = textwrap.dedent("""
        import multiprocessing as mp
        import numpy as np
        from splinecad import BSplineCurve, knots
        c = BSplineCurve(np.random.rand(100, 3), knots.clamped_uniform(100, 3), 3)
        u = np.linspace(0, 1, 100_000)
        ref = float(c(u).sum())
        def work(_):
            return float(c(u).sum())
        if __name__ == "__main__":
            with mp.get_context("fork").Pool(2) as pool:
                assert pool.map(work, range(2)) == [ref, ref]
            print("ok")
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_first_evaluation_of_a_fresh_curve_from_many_threads() -> None:
    """repro_thread_race_eval_cache: the evaluation cache was filled in two steps, so a
    thread could see ``bp`` without ``bpidx`` (KeyError).  It is now built whole and
    published with one assignment.  A tiny switch interval makes the window easy to hit."""
    rng = np.random.default_rng(0)
    pts = rng.uniform(-1, 1, (40, 3))
    kv = knots.clamped_uniform(40, 3)
    t = np.linspace(0, 1, 50)
    errors: list[str] = []
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        for _ in range(150):
            c = BSplineCurve(pts, kv, 3)  # fresh: empty cache
            ref = BSplineCurve(pts, kv, 3).derivatives(t, 2)
            barrier = threading.Barrier(6)

            def work(c: BSplineCurve = c, ref: np.ndarray = ref,
                     barrier: threading.Barrier = barrier) -> None:
                try:
                    barrier.wait()
                    got = c.derivatives(t, 2)
                    if not np.array_equal(got, ref):
                        errors.append("different result")
                    c(t)
                except Exception as exc:  # noqa: BLE001 - any exception is the failure
                    errors.append(f"{type(exc).__name__}: {exc}")

            threads = [threading.Thread(target=work) for _ in range(6)]
            for th in threads:
                th.start()
            for th in threads:
                th.join(timeout=60)
    finally:
        sys.setswitchinterval(old)
    assert errors == []
