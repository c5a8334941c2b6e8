"""The curve toolkit against OpenCASCADE (and scipy): speed ratios and agreement.

Run: ``python benchmarks/bench_toolkit.py`` (or through ``benchmarks/run.py``).

Rows, each timed in one process (medians, never asserted):

1. Arc length of a 3D rational cubic with 200 control points: splinecad's
   ``length()`` (a fresh curve each time, so the adaptive partition is built)
   against OCCT's ``GCPnts_AbscissaPoint::Length`` at 1e-12 and at its default
   tolerance, and scipy's ``quad`` per span (the battery's referee); the error
   of each against the referee; then the cusp Bezier of issue 12 (exactly 8/9).
2. 1000 ``parameter_at_length`` values against OCCT's ``GCPnts_AbscissaPoint``.
3. Curvature at 10,000 parameters against ``GeomLProp_CLProps`` in a loop.
4. ``closest_point`` of 1000 points against ``GeomAPI_ProjectPointOnCurve``:
   times, and how often OCCT's nearest point is farther than splinecad's.
5. A circle: splinecad's ``conics.circle`` against ``GC_MakeCircle`` +
   ``GeomConvert::CurveToBSplineCurve`` (construction time, pole difference).
6. ``interpolate_curve`` of degree 5 through 10,000 points against scipy's
   ``make_interp_spline(k=5)`` given the same knots.
"""

from __future__ import annotations

import numpy as np
from _timing import median_time  # noqa: E402  (benchmarks/ is on sys.path)

from splinecad import BSplineCurve, knots
from splinecad import occ_ops_geometry as og
from splinecad.conics import circle

Row = tuple[str, float, str]


def _curve(n: int = 200, seed: int = 0) -> BSplineCurve:
    rng = np.random.default_rng(seed)
    return BSplineCurve(rng.uniform(-1, 1, (n, 3)), knots.clamped_uniform(n, 3), 3,
                        weights=rng.uniform(0.5, 2.0, n))


def _fresh(c: BSplineCurve) -> BSplineCurve:
    return BSplineCurve(c.control_points, c.knots, c.degree, weights=c.weights)


def _quad(c: BSplineCurve) -> float:
    import warnings

    from scipy.integrate import IntegrationWarning, quad

    bp = np.unique(c.knots)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IntegrationWarning)
        return sum(quad(lambda u: float(np.linalg.norm(c.derivatives(u, 1)[1])), x, y,
                        epsabs=0.0, epsrel=1e-13, limit=200)[0]
                   for x, y in zip(bp[:-1], bp[1:]))


def length_rows() -> list[Row]:
    from splinecad.occ import to_occ

    c = _curve()
    g = to_occ(c)
    ref = _quad(c)
    mine = _fresh(c).length()
    t_mine = median_time(lambda: _fresh(c).length())
    t_occ12 = median_time(lambda: og.occ_length(g, tolerance=1e-12), 3)
    t_occd = median_time(lambda: og.occ_length(g), 3)
    t_quad = median_time(lambda: _quad(c), 1)
    e_occ12 = abs(og.occ_length(g, tolerance=1e-12) - ref) / ref
    e_occd = abs(og.occ_length(g) - ref) / ref
    cusp = BSplineCurve([[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 0, 0]], [0] * 4 + [1] * 4, 3)
    return [
        (f"splinecad length(), 200-pole rational cubic (error {abs(mine - ref) / ref:.1e})",
         t_mine, "1"),
        (f"OCCT GCPnts Length tol 1e-12 (error {e_occ12:.1e})", t_occ12,
         f"{t_occ12 / t_mine:.2f}"),
        (f"OCCT GCPnts Length default tol (error {e_occd:.1e})", t_occd,
         f"{t_occd / t_mine:.2f}"),
        ("scipy quad per span (referee)", t_quad, f"{t_quad / t_mine:.1f}"),
        (f"cusp Bezier 8/9: splinecad error {abs(cusp.length() - 8 / 9) * 9 / 8:.1e},"
         f" OCCT default {abs(og.occ_length(cusp) - 8 / 9) * 9 / 8:.1e},"
         f" OCCT 1e-10 {abs(og.occ_length(cusp, tolerance=1e-10) - 8 / 9) * 9 / 8:.1e}",
         float("nan"), ""),
    ]


def parameter_rows() -> list[Row]:
    from splinecad.occ import to_occ

    c = _curve()
    g = to_occ(c)
    s = np.linspace(0, c.length(), 1000)
    t_mine = median_time(lambda: c.parameter_at_length(s))
    t_occ = median_time(lambda: og.occ_parameter_at_length(g, s[:100], tolerance=1e-12), 1) * 10
    diff = float(np.abs(c.parameter_at_length(s[:100])
                        - og.occ_parameter_at_length(g, s[:100], tolerance=1e-12)).max())
    return [("splinecad parameter_at_length, 1000 lengths", t_mine, "1"),
            (f"OCCT GCPnts_AbscissaPoint loop (x10 of 100; max |dt| {diff:.1e})", t_occ,
             f"{t_occ / t_mine:.0f}")]


def curvature_rows() -> list[Row]:
    from splinecad.occ import to_occ

    c = _curve()
    g = to_occ(c)
    u = np.linspace(0, 1, 10_000)
    t_mine = median_time(lambda: c.curvature(u))
    t_occ = median_time(lambda: og.occ_local_properties(g, u), 1)
    _, k, _ = og.occ_local_properties(g, u)
    diff = float(np.abs(k - c.curvature(u)).max() / np.abs(k).max())
    return [("splinecad curvature, 1e4 parameters", t_mine, "1"),
            (f"OCCT GeomLProp_CLProps loop (max rel. difference {diff:.1e})", t_occ,
             f"{t_occ / t_mine:.0f}")]


def closest_rows() -> list[Row]:
    from splinecad.occ import to_occ

    c = _curve(60)
    g = to_occ(c)
    q = np.random.default_rng(1).uniform(-1.2, 1.2, (1000, 3))
    t_mine = median_time(lambda: _fresh(c).closest_point(q), 3)
    t_occ = median_time(lambda: og.occ_closest_point(g, q), 1)
    _, _, d = c.closest_point(q)
    _, _, od = og.occ_closest_point(g, q)
    worse = int(np.count_nonzero(od > d + 1e-12))
    return [("splinecad closest_point (global), 1000 points, 60-pole NURBS", t_mine, "1"),
            (f"OCCT GeomAPI_ProjectPointOnCurve loop ({worse}/1000 farther than"
             f" splinecad, by up to {float(np.max(od - d)):.2f})", t_occ,
             f"{t_occ / t_mine:.2f}")]


def conic_rows() -> list[Row]:
    kw = {"normal": [1.0, 2.0, 2.0], "x_axis": [1.0, 0.0, 0.0]}
    t_mine = median_time(lambda: circle([1, 2, 3], 2.0, **kw))
    t_occ = median_time(lambda: og.occ_circle([1, 2, 3], 2.0, **kw))
    diff = float(np.abs(circle([1, 2, 3], 2.0, **kw).periodic_control_points
                        - og.occ_circle([1, 2, 3], 2.0, **kw).periodic_control_points).max())
    return [("splinecad conics.circle", t_mine, "1"),
            (f"OCCT GC_MakeCircle + CurveToBSplineCurve (pole difference {diff:.1e})", t_occ,
             f"{t_occ / t_mine:.2f}")]


def interpolation_rows() -> list[Row]:
    from scipy.interpolate import make_interp_spline

    from splinecad import interpolate_curve

    rng = np.random.default_rng(3)
    pts = np.cumsum(rng.uniform(0.1, 1.0, (10_000, 3)), axis=0)
    c = interpolate_curve(pts, degree=5)
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    t_mine = median_time(lambda: interpolate_curve(pts, degree=5), 3)
    t_scipy = median_time(lambda: make_interp_spline(u, pts, k=5, t=c.knots), 3)
    diff = float(np.abs(make_interp_spline(u, pts, k=5, t=c.knots).c - c.control_points).max()
                 / np.abs(pts).max())
    return [("splinecad interpolate_curve degree 5, 1e4 points (knots by averaging)", t_mine,
             "1"),
            (f"scipy make_interp_spline(k=5) on the same knots (poles differ {diff:.1e})",
             t_scipy, f"{t_scipy / t_mine:.2f}")]


def main() -> None:
    print(f"{'':88s} {'seconds':>10s}  ratio to splinecad")
    for section in (length_rows, parameter_rows, curvature_rows, closest_rows, conic_rows,
                    interpolation_rows):
        for label, t, ratio in section():
            ts = "" if t != t else f"{t:10.4f}"
            print(f"{label:88s} {ts:>10s}  {ratio}")


if __name__ == "__main__":
    main()
