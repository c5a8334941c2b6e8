"""Approximation within a tolerance against OCCT and scipy: control points, accuracy, time.

Run: ``python benchmarks/bench_fitting.py`` (or through ``benchmarks/run.py``).

Rows, each timed in one process (medians, never asserted):

1. ``approximate_curve`` against OCCT's ``GeomAPI_PointsToBSpline`` (degree 3,
   C2, ``Tol3D = tol``) over 48 generated inputs (smooth 3-D curves sampled
   unevenly, points from random cubics, random walks, a sharp bump; 30-300
   points; tol from 1e-5 to 1e-2 of the size): how often splinecad uses no
   more control points than OCCT, the mean count ratio, the largest distance
   of each result (global closest point) in units of tol, and total times.
2. Fixed knots: splinecad's least-squares solve (one fit without parameter
   correction) against scipy's ``make_lsq_spline`` on the same knots.
3. The tolerance-driven case against scipy's ``splprep`` with smoothing
   ``s = m tol^2`` (FITPACK's knot selection; its ``s`` bounds the sum of squared
   residuals at the parameters, not the largest distance): control points,
   largest distance / tol, time.
"""

from __future__ import annotations

import time

import numpy as np
from _timing import median_time  # noqa: E402  (benchmarks/ is on sys.path)

from splinecad import BSplineCurve, approximate_curve, knots

Row = tuple[str, float, str]


def inputs(count: int = 48, seed: int = 0) -> list[tuple[np.ndarray, float]]:
    """Point sets and tolerances (absolute)."""
    rng = np.random.default_rng(seed)
    out = []
    for trial in range(count):
        kind = trial % 4
        m = int(rng.integers(30, 300))
        if kind == 0:
            t = np.sort(rng.uniform(0, 2 * np.pi, m))
            pts = np.c_[np.cos(t) * (1 + 0.3 * np.sin(3 * t)), np.sin(2 * t), 0.2 * t]
        elif kind == 1:
            nc = int(rng.integers(5, 30))
            c = BSplineCurve(rng.normal(size=(nc, 3)), knots.clamped_uniform(nc, 3), 3)
            pts = c(np.sort(rng.uniform(0, 1, m)))
        elif kind == 2:
            pts = np.cumsum(rng.normal(size=(m, 2)), axis=0)
        else:
            t = np.linspace(0, 1, m)
            pts = np.c_[t, np.exp(-(((t - 0.5) / 0.05) ** 2))]
        keep = np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-6]
        pts = pts[keep]
        size = float(np.ptp(pts, axis=0).max())
        out.append((pts, size * 10.0 ** rng.uniform(-5, -2)))
    return out


def occt_rows() -> list[Row]:
    from splinecad.occ_ops_fit import occ_approximate_points

    mine_n, occ_n, mine_d, occ_d = [], [], [], []
    t_mine = t_occ = 0.0
    for pts, tol in inputs():
        t0 = time.perf_counter()
        mine = approximate_curve(pts, tol=tol)
        t1 = time.perf_counter()
        ref = occ_approximate_points(pts, tol=tol)
        t2 = time.perf_counter()
        t_mine += t1 - t0
        t_occ += t2 - t1
        mine_n.append(mine.n_control)
        occ_n.append(ref.n_control)
        mine_d.append(float(mine.closest_point(pts)[2].max()) / tol)
        occ_d.append(float(ref.closest_point(pts)[2].max()) / tol)
    a, b = np.array(mine_n), np.array(occ_n)
    return [
        (f"splinecad approximate_curve, 48 inputs: control points {a.sum()} in all, max"
         f" distance {max(mine_d):.3f} tol", t_mine, "1"),
        (f"OCCT GeomAPI_PointsToBSpline: control points {b.sum()}; splinecad <= OCCT on"
         f" {int((a <= b).sum())}/48, more on {int((a > b).sum())} (by at most"
         f" {int((a - b).max())}); mean ratio splinecad/OCCT {float((a / b).mean()):.2f};"
         f" OCCT max distance {max(occ_d):.3f} tol", t_occ, f"{t_occ / t_mine:.2f}"),
    ]


def fixed_knot_rows() -> list[Row]:
    from scipy.interpolate import make_lsq_spline

    from splinecad.approximate import _Fitter

    rng = np.random.default_rng(2)
    m = 10_000
    u = np.sort(rng.uniform(0, 1, m))
    u[0], u[-1] = 0.0, 1.0
    pts = np.c_[np.cos(6 * u), np.sin(6 * u), u ** 2] + rng.normal(0, 1e-3, (m, 3))
    f = _Fitter(pts, u, 3, False, 1e-3)
    kn = f.knots(200)
    t_mine = median_time(lambda: f._solve(kn, u, 200), 5)
    t_scipy = median_time(lambda: make_lsq_spline(u, f.q, kn, 3), 5)
    mine = f._solve(kn, u, 200)
    assert mine is not None
    res_m = float(np.linalg.norm(f._curve(mine, kn)(u) - f.q))
    res_s = float(np.linalg.norm(make_lsq_spline(u, f.q, kn, 3)(u) - f.q))
    return [("splinecad least squares (ends interpolated), 1e4 points, 200 poles", t_mine, "1"),
            (f"scipy make_lsq_spline, same knots (residual ratio {res_m / res_s:.6f})",
             t_scipy, f"{t_scipy / t_mine:.2f}")]


def smoothing_rows() -> list[Row]:
    from scipy.interpolate import splprep

    t = np.linspace(0, 4 * np.pi, 800)
    pts = np.c_[10 * np.cos(t), 10 * np.sin(t), 2 * t]
    tol = 1e-3
    mine = approximate_curve(pts, tol=tol)
    t_mine = median_time(lambda: approximate_curve(pts, tol=tol), 3)
    t0 = time.perf_counter()
    tck, _ = splprep(pts.T, s=len(pts) * tol ** 2, k=3)
    t_sp = time.perf_counter() - t0
    sp = BSplineCurve(np.array(tck[1]).T[: len(tck[0]) - 4], tck[0], 3)
    d_sp = float(sp.closest_point(pts)[2].max()) / tol
    d_m = float(mine.closest_point(pts)[2].max()) / tol
    return [(f"splinecad approximate_curve tol 1e-3, 800-point helix: {mine.n_control} poles,"
             f" max distance {d_m:.2f} tol", t_mine, "1"),
            (f"scipy splprep s = m tol^2: {sp.n_control} poles, max distance {d_sp:.2f} tol",
             t_sp, f"{t_sp / t_mine:.2f}")]


def main() -> None:
    print(f"{'':118s} {'seconds':>10s}  ratio to splinecad")
    for section in (occt_rows, fixed_knot_rows, smoothing_rows):
        for label, t, ratio in section():
            ts = "" if t != t else f"{t:10.4f}"
            print(f"{label:118s} {ts:>10s}  {ratio}")


if __name__ == "__main__":
    main()
