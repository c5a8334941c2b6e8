"""Core evaluation speed: splinecad vs scipy.interpolate.BSpline, side by side.

Run: ``python benchmarks/bench_core.py`` (or ``make bench``).  Every case first
checks that splinecad and scipy agree to 1e-12 relative, then prints the
median of several timed runs of each and their ratio.

Cases (issue 2): a 3D cubic with 1000 control points on clamped uniform knots
at 1,000,000 sorted parameters (evaluation target ratio <= 0.3; derivatives
0..2 in one call vs scipy's three calls, target <= 0.5); a rational cubic;
degree 7; unsorted parameters; 100 parameters per call (small-call overhead);
the first call in a fresh process on an empty and on a warm numba cache (wall and
CPU time); and, side by side, the
per-span power-basis (Horner) form splinecad used before
(``benchmarks/_power_basis.py``, replaced for accuracy: see
``benchmarks/bench_accuracy.py``).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from collections.abc import Callable

import numpy as np
from _power_basis import PowerBasis  # noqa: E402  (benchmarks/ is on sys.path)
from _timing import median_time  # noqa: E402
from scipy.interpolate import BSpline

from splinecad import BSplineCurve, knots

REPEATS = 7


def _agree(a: np.ndarray, b: np.ndarray, scale: float, what: str) -> float:
    err = float(np.abs(a - b).max() / scale)
    if not err <= 1e-12:
        raise AssertionError(f"{what}: splinecad and scipy differ by {err:.2e} relative")
    return err


def cold_start_seconds() -> tuple[float, float, float, float]:
    """First evaluation in a fresh process: (wall, CPU) seconds with an empty numba
    cache, then (wall, CPU) in a second fresh process reusing the cache it wrote.

    CPU time (all threads of the child) is what the first call costs on an idle
    machine; wall time on a loaded one can be many times more.
    """
    code = (
        "import resource, time, numpy as np\n"
        "t0 = time.perf_counter()\n"
        "from splinecad import BSplineCurve, knots\n"
        "c = BSplineCurve(np.random.rand(1000, 3), knots.clamped_uniform(1000, 3), 3)\n"
        "c(np.linspace(0, 1, 1_000_000)); c.derivatives(np.linspace(0, 1, 1000), 2)\n"
        "r = resource.getrusage(resource.RUSAGE_SELF)\n"
        "print(time.perf_counter() - t0, r.ru_utime + r.ru_stime)\n"
    )
    runs: list[float] = []
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for _ in range(2):  # empty cache, then warm cache
            out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                 text=True, check=True)
            runs += [float(x) for x in out.stdout.strip().splitlines()[-1].split()]
    return runs[0], runs[1], runs[2], runs[3]


def main() -> list[dict[str, object]]:
    rng = np.random.default_rng(42)
    n, m = 1000, 1_000_000
    ctrl = rng.normal(size=(n, 3))
    k3 = knots.clamped_uniform(n, 3)
    u_sorted = np.linspace(0.0, 1.0, m)
    u_random = rng.random(m)
    rows: list[dict[str, object]] = []

    def case(name: str, ours: Callable[[], np.ndarray], theirs: Callable[[], np.ndarray],
             scale: float, target: float | None = None, repeats: int = REPEATS) -> None:
        err = _agree(ours(), theirs(), scale, name)
        t_ours = median_time(ours, repeats)
        t_theirs = median_time(theirs, repeats)
        ratio = t_ours / t_theirs
        rows.append(dict(case=name, splinecad_ms=1e3 * t_ours, scipy_ms=1e3 * t_theirs,
                         ratio=ratio, target=target, max_rel_err=err))

    cub = BSplineCurve(ctrl, k3, 3)
    sp = BSpline(k3, ctrl, 3)
    size = cub.size
    case("cubic, 1e6 sorted", lambda: cub(u_sorted), lambda: sp(u_sorted), size, 0.3)

    def sp_d012(u: np.ndarray) -> np.ndarray:
        return np.stack([sp(u, 0), sp(u, 1), sp(u, 2)], axis=1)

    d_scale = float(np.abs(sp_d012(u_sorted[::997])).max())
    case("cubic D0..D2, 1e6 sorted", lambda: cub.derivatives(u_sorted, 2),
         lambda: sp_d012(u_sorted), d_scale, 0.5)
    # the per-span power basis splinecad used before (benchmarks/_power_basis.py): as fast,
    # far less accurate (benchmarks/bench_accuracy.py)
    old = PowerBasis(cub)
    case("old power basis, 1e6 sorted", lambda: old.derivatives(u_sorted, 0)[:, 0],
         lambda: sp(u_sorted), size)
    case("old power basis D0..D2", lambda: old.derivatives(u_sorted, 2),
         lambda: sp_d012(u_sorted), d_scale)
    case("cubic, 1e6 unsorted", lambda: cub(u_random), lambda: sp(u_random), size)

    w = rng.uniform(0.5, 2.0, n)
    rat = BSplineCurve(ctrl, k3, 3, weights=w)
    hom = BSpline(k3, np.hstack([ctrl * w[:, None], w[:, None]]), 3)

    def sp_rational() -> np.ndarray:
        h = hom(u_sorted)
        return h[:, :3] / h[:, 3:]

    case("rational cubic, 1e6 sorted", lambda: rat(u_sorted), sp_rational, size)

    k7 = knots.clamped_uniform(n, 7)
    d7 = BSplineCurve(ctrl, k7, 7)
    sp7 = BSpline(k7, ctrl, 7)
    case("degree 7, 1e6 sorted", lambda: d7(u_sorted), lambda: sp7(u_sorted), size)

    small = rng.random(100)
    case("cubic, 100 per call", lambda: cub(small), lambda: sp(small), size, repeats=200)

    cold, cold_cpu, warm, warm_cpu = cold_start_seconds()
    print(f"{'case':28s} {'splinecad ms':>13s} {'scipy ms':>10s} {'ratio':>7s} {'target':>7s}"
          f" {'max rel err':>12s}")
    for r in rows:
        tgt = "" if r["target"] is None else f"<={r['target']}"
        print(f"{r['case']:28s} {r['splinecad_ms']:13.3f} {r['scipy_ms']:10.3f}"
              f" {r['ratio']:7.3f} {tgt:>7s} {r['max_rel_err']:12.1e}")
    print(f"cold start (fresh process, first eval + derivatives): empty numba cache {cold:.2f} s"
          f" wall, {cold_cpu:.2f} s CPU (target < 5 s); warm cache {warm:.2f} s wall,"
          f" {warm_cpu:.2f} s CPU")
    rows.append(dict(case="cold start", seconds=cold, cpu_seconds=cold_cpu, target=5.0))
    rows.append(dict(case="warm-cache start", seconds=warm, cpu_seconds=warm_cpu))
    return rows


if __name__ == "__main__":
    main()
