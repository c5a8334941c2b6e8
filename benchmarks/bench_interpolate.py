"""Benchmark: C2 cubic interpolation against scipy and OpenCASCADE.

``interpolate_cubic`` on 100,000 3D points against
``scipy.interpolate.make_interp_spline(k=3)`` with the same parameters and
matching end conditions (median of several runs, ratio ours/scipy, target
<= 1.0), the largest difference between the two curves relative to the curve's
size, the peak memory (tracemalloc) at two sizes to show it grows as O(n), and
OCCT's ``GeomAPI_Interpolate(points, parameters, periodic=True)`` on the same
points and parameters with its measured derivative jumps at the seam against
ours.

Run: ``python benchmarks/bench_interpolate.py [n_points]``.
"""

from __future__ import annotations

import sys
import time
import tracemalloc
from collections.abc import Callable
from typing import Any

import numpy as np
from _timing import median_time  # noqa: E402  (benchmarks/ is on sys.path)

N_POINTS = 100_000
REPEATS = 15


def _points(n: int, seed: int = 0) -> np.ndarray:
    """A closed, wiggly 3D loop sampled at n points (no repeats)."""
    rng = np.random.default_rng(seed)
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    loop = np.stack([np.cos(a) * (3 + np.cos(5 * a)), np.sin(a) * (3 + np.cos(5 * a)),
                     np.sin(7 * a)], axis=1)
    return loop + rng.normal(scale=0.1 / n, size=loop.shape)


def _paired_times(fn_a: Callable[[], Any], fn_b: Callable[[], Any],
                  repeats: int = REPEATS) -> tuple[float, float, float]:
    """Interleaved timings (a, b, a, b, ...) so that load from other processes hits both
    alike: the medians of a and b and the median of the per-pair ratios a/b."""
    fn_a()
    fn_b()
    ta, tb = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn_a()
        t1 = time.perf_counter()
        fn_b()
        t2 = time.perf_counter()
        ta.append(t1 - t0)
        tb.append(t2 - t1)
    ratios = np.array(ta) / np.array(tb)
    return float(np.median(ta)), float(np.median(tb)), float(np.median(ratios))


def _peak_bytes(fn: Callable[[], Any]) -> int:
    tracemalloc.start()
    tracemalloc.reset_peak()
    out = fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    del out
    return int(peak)


def _occt_periodic(points: np.ndarray, params: np.ndarray) -> dict[str, Any]:
    """OCCT's periodic interpolation on the same data: timing and seam jumps."""
    from OCP.GeomAPI import GeomAPI_Interpolate
    from OCP.gp import gp_Pnt, gp_Vec
    from OCP.TColgp import TColgp_HArray1OfPnt
    from OCP.TColStd import TColStd_HArray1OfReal

    n = points.shape[0]
    harr = TColgp_HArray1OfPnt(1, n)
    for i, (x, y, z) in enumerate(points.tolist(), start=1):
        harr.SetValue(i, gp_Pnt(x, y, z))
    hpar = TColStd_HArray1OfReal(1, n + 1)
    for i, v in enumerate(params.tolist(), start=1):
        hpar.SetValue(i, v)

    def build() -> Any:
        interp = GeomAPI_Interpolate(harr, hpar, True, 1e-12)
        interp.Perform()
        if not interp.IsDone():
            raise RuntimeError("GeomAPI_Interpolate failed")
        return interp.Curve()

    seconds = median_time(build, repeats=3)
    curve = build()
    first, last = curve.FirstParameter(), curve.LastParameter()
    start = curve.Copy()
    start.SetNotPeriodic()  # same geometry, clamped at the seam: evaluate both sides
    derivs = []
    for u in (start.FirstParameter(), start.LastParameter()):
        p, v1, v2, v3 = gp_Pnt(), gp_Vec(), gp_Vec(), gp_Vec()
        start.D3(u, p, v1, v2, v3)
        derivs.append(np.array([[p.X(), p.Y(), p.Z()], [v1.X(), v1.Y(), v1.Z()],
                                [v2.X(), v2.Y(), v2.Z()]]))
    mults = [curve.Multiplicity(i) for i in (1, curve.NbKnots())]
    sample = np.array([[curve.Value(float(u)).X(), curve.Value(float(u)).Y(),
                        curve.Value(float(u)).Z()] for u in params[: min(n, 2000)]])
    return {"seconds": seconds, "right": derivs[0], "left": derivs[1], "seam_mult": mults[0],
            "period": last - first, "through_points": float(
                np.abs(sample - points[: sample.shape[0]]).max())}


def _seam(pts: np.ndarray, results: dict[str, Any]) -> None:
    """Seam jumps of our closed C2 curve and of OCCT's periodic interpolation."""
    from splinecad import interpolate_cubic
    from splinecad.interpolate import point_parameters

    n_points = pts.shape[0]
    t_closed = point_parameters(pts, closed=True)
    print(f"periodic seam, {n_points} points: jump of derivative k relative to max |C^(k)|"
          " on the curve")
    res: dict[str, Any] = {}
    results[f"seam_{n_points}"] = res
    closed = interpolate_cubic(pts, parameters=t_closed, end="periodic")
    a, b = closed.domain
    ours_left = closed.derivatives(b, 2, side="left")
    ours_right = closed.derivatives(a, 2, side="right")
    scale = np.abs(closed.derivatives(np.linspace(a, b, 20_001), 2)).max(axis=(0, 2))
    ours_jump = np.linalg.norm(ours_left - ours_right, axis=1) / scale
    res["ours_seam_rel_jumps"] = ours_jump.tolist()
    print(f"{'':>24} {'C0':>10} {'C1':>10} {'C2':>10}")
    print(f"{'splinecad (simple knot)':>24} " + " ".join(f"{j:10.2e}" for j in ours_jump))
    knots = closed.periodic_knots
    assert knots is not None
    h = min(knots[1] - knots[0], knots[-1] - knots[-2])
    floor = [np.finfo(float).eps * closed.size / h**k / scale[k] for k in range(3)]
    res["rounding_floor"] = floor
    print(f"{'rounding floor eps*size/h^k':>24} " + " ".join(f"{f:10.2e}" for f in floor))
    try:
        occ = _occt_periodic(pts, t_closed)
    except ImportError as exc:  # pragma: no cover - OCP missing
        print(f"OCCT not available: {exc}")
        return
    occ_jump = np.linalg.norm(occ["left"] - occ["right"], axis=1) / scale
    res["occt"] = {"seconds": occ["seconds"], "seam_rel_jumps": occ_jump.tolist(),
                       "seam_multiplicity": occ["seam_mult"],
                       "max_deviation_at_points": occ["through_points"],
                       "d2_jump_abs": float(np.linalg.norm(occ["left"][2] - occ["right"][2]))}
    print(f"{'OCCT (seam mult ' + str(occ['seam_mult']) + ')':>24} "
          + " ".join(f"{j:10.2e}" for j in occ_jump))
    print(f"OCCT GeomAPI_Interpolate periodic: {occ['seconds'] * 1e3:.2f} ms;"
          f" |D2 jump| = {res['occt']['d2_jump_abs']:.3e} (ours"
          f" {float(np.linalg.norm(ours_left[2] - ours_right[2])):.3e});"
          f" passes through the points to {occ['through_points']:.1e}")


def main(n_points: int = N_POINTS) -> dict[str, Any]:
    """Run the benchmark and print a table; returns the figures."""
    from scipy.interpolate import make_interp_spline

    from splinecad import interpolate_cubic
    from splinecad.interpolate import point_parameters

    pts = _points(n_points)
    t_open = point_parameters(pts)
    t_closed = point_parameters(pts, closed=True)
    closed_pts = np.vstack([pts, pts[:1]])
    t0 = (pts[1] - pts[0]) / (t_open[1] - t_open[0])
    t1 = (pts[-1] - pts[-2]) / (t_open[-1] - t_open[-2])
    cases = [
        ("natural", dict(end="natural"), dict(bc_type="natural"), t_open, pts),
        ("not-a-knot", dict(end="not-a-knot"), dict(bc_type="not-a-knot"), t_open, pts),
        ("clamped", dict(end="clamped", tangents=(t0, t1)),
         dict(bc_type=([(1, t0)], [(1, t1)])), t_open, pts),
        ("periodic", dict(end="periodic"), dict(bc_type="periodic"), t_closed, closed_pts),
    ]
    results: dict[str, Any] = {"n_points": n_points, "cases": {}}
    print(f"interpolate_cubic vs scipy make_interp_spline(k=3), {n_points} 3D points,"
          f" chord-length parameters, medians of {REPEATS} interleaved runs")
    print(f"{'end':>11} {'ours ms':>9} {'scipy ms':>9} {'ratio':>6} {'max |diff|/size':>16}")
    rng = np.random.default_rng(1)
    for name, ours_kw, scipy_kw, t, data in cases:
        ours, ref, ratio = _paired_times(
            lambda t=t, kw=ours_kw: interpolate_cubic(pts, parameters=t, **kw),
            lambda t=t, d=data, kw=scipy_kw: make_interp_spline(t, d, k=3, **kw))
        curve = interpolate_cubic(pts, parameters=t, **ours_kw)
        spl = make_interp_spline(t, data, k=3, **scipy_kw)
        u = np.sort(rng.uniform(t[0], t[-1], 200_000))
        diff = float(np.abs(curve(u) - spl(u)).max()) / curve.size
        results["cases"][name] = {"ours_s": ours, "scipy_s": ref, "ratio": ratio,
                                  "max_rel_diff": diff}
        print(f"{name:>11} {ours * 1e3:9.2f} {ref * 1e3:9.2f} {ratio:6.2f} {diff:16.2e}")

    worst = max(v["ratio"] for v in results["cases"].values())
    worst_diff = max(v["max_rel_diff"] for v in results["cases"].values())
    print(f"worst ratio {worst:.2f} (target <= 1.0: {'met' if worst <= 1.0 else 'MISSED'});"
          f" worst difference {worst_diff:.1e} (target <= 1e-12:"
          f" {'met' if worst_diff <= 1e-12 else 'MISSED'})")
    small = max(n_points // 10, 10)
    peaks = {}
    for n in (small, n_points):
        p = pts[:n]
        peaks[n] = _peak_bytes(lambda p=p: interpolate_cubic(p, end="not-a-knot"))
    results["peak_bytes"] = peaks
    print(f"peak memory (tracemalloc): {peaks[small] / small:.0f} B/point at n={small},"
          f" {peaks[n_points] / n_points:.0f} B/point at n={n_points}"
          f" (ratio of peaks {peaks[n_points] / peaks[small]:.2f} for a {n_points / small:.0f}x"
          " larger input: O(n))")

    for n in (200, n_points):
        _seam(_points(n), results)
    return results


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else N_POINTS)
