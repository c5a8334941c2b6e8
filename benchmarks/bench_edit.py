"""Curve editing against OpenCASCADE: speed ratios and agreement.

Run: ``python benchmarks/bench_edit.py`` (or ``python benchmarks/run.py edit``).

Rows, each timed in one process (medians, never asserted), on a 3D rational
cubic with 200 control points (a closed one for the seam and a closed segment):

1. ``segment(t0, t1)`` vs ``Geom_BSplineCurve::Segment`` (on a copy), and across
   a closed curve's seam; the largest pole difference.
2. ``reversed()`` vs ``Reverse()``.
3. ``with_seam_at(u)`` vs ``InsertKnot`` + ``SetOrigin``.
4. ``splinecad.join`` of 20 pieces vs ``GeomConvert_CompCurveToBSplineCurve``.
5. ``elevate_degree().reduce_degree()`` (The NURBS Book A5.11) vs OCCT's
   ``GeomConvert_ApproxCurve`` at the original degree (OCCT has no B-spline
   degree reduction), with each one's deviation and pole count; the same for a
   closed cubic (reduced as a closed curve; OCCT's approximation of it); and
   OCCT's Bezier decomposition vs ``bezier_segments``.

The OCCT times include the conversion of the result back to splinecad (as the
battery uses them); the conversion alone is timed too.
"""

from __future__ import annotations

import numpy as np
from _timing import median_time  # noqa: E402  (benchmarks/ is on sys.path)

import splinecad
from splinecad import BSplineCurve, knots
from splinecad import occ_ops_edit as oe
from splinecad.occ import from_occ, to_occ

Row = tuple[str, float, str]


def _curve(n: int = 200, seed: int = 0, closed: bool = False) -> BSplineCurve:
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1, 1, (n, 3))
    w = rng.uniform(0.5, 2.0, n)
    if closed:
        return BSplineCurve.closed(pts, 3, weights=w)
    return BSplineCurve(pts, knots.clamped_uniform(n, 3), 3, weights=w)


def _ratio(t_occ: float, t_mine: float) -> str:
    return f"{t_occ / t_mine:.2f}"


def segment_rows() -> list[Row]:
    c = _curve()
    g = to_occ(c)
    t_mine = median_time(lambda: c.segment(0.2137, 0.7919))
    t_occ = median_time(lambda: oe.occ_segment(g, 0.2137, 0.7919))
    t_conv = median_time(lambda: from_occ(g))
    diff = float(np.abs(c.segment(0.2137, 0.7919).control_points
                        - oe.occ_segment(g, 0.2137, 0.7919).control_points).max())
    loop = _curve(closed=True)
    gl = to_occ(loop)
    t_mine_l = median_time(lambda: loop.segment(150.5, 230.25))
    t_occ_l = median_time(lambda: oe.occ_segment(gl, 150.5, 230.25))
    diff_l = float(np.abs(loop.segment(150.5, 230.25).control_points
                          - oe.occ_segment(gl, 150.5, 230.25).control_points).max())
    return [
        (f"splinecad segment(t0, t1), 200-pole rational cubic (poles vs OCCT {diff:.1e})",
         t_mine, "1"),
        ("OCCT Segment + from_occ", t_occ, _ratio(t_occ, t_mine)),
        ("  of which from_occ alone", t_conv, _ratio(t_conv, t_mine)),
        (f"splinecad segment across a closed curve's seam (poles vs OCCT {diff_l:.1e})",
         t_mine_l, "1"),
        ("OCCT Segment of the periodic curve + from_occ", t_occ_l, _ratio(t_occ_l, t_mine_l)),
    ]


def reverse_seam_rows() -> list[Row]:
    c = _curve()
    g = to_occ(c)
    t_mine = median_time(c.reversed)
    t_occ = median_time(lambda: oe.occ_reversed(g))
    loop = _curve(closed=True)
    gl = to_occ(loop)
    t_seam = median_time(lambda: loop.with_seam_at(77.3))
    t_origin = median_time(lambda: oe.occ_set_origin(gl, 77.3))
    diff = float(np.abs(loop.with_seam_at(77.3).periodic_control_points
                        - oe.occ_set_origin(gl, 77.3).periodic_control_points).max())
    return [
        ("splinecad reversed()", t_mine, "1"),
        ("OCCT Reverse + from_occ", t_occ, _ratio(t_occ, t_mine)),
        (f"splinecad with_seam_at(u), u not a knot (poles vs OCCT {diff:.1e})", t_seam, "1"),
        ("OCCT InsertKnot + SetOrigin + from_occ", t_origin, _ratio(t_origin, t_seam)),
    ]


def join_rows() -> list[Row]:
    c = _curve()
    cuts = np.linspace(0.0, 1.0, 21)
    pieces = [c.segment(float(x), float(y)) for x, y in zip(cuts[:-1], cuts[1:])]
    t_mine = median_time(lambda: splinecad.join(pieces))
    t_occ = median_time(lambda: oe.occ_join(pieces, tolerance=1e-9), 3)
    u = np.linspace(0, 1, 2001)
    mine = splinecad.join(pieces)
    ref = oe.occ_join(pieces, tolerance=1e-9)
    return [
        (f"splinecad join of 20 pieces ({mine.n_control} poles, vs curve"
         f" {float(np.abs(mine(u) - c(u)).max()):.1e})", t_mine, "1"),
        (f"OCCT CompCurveToBSplineCurve ({ref.n_control} poles, junction knots removed;"
         f" vs curve {float(np.abs(ref(u) - c(u)).max()):.1e})", t_occ, _ratio(t_occ, t_mine)),
    ]


def reduce_rows() -> list[Row]:
    rng = np.random.default_rng(1)
    n = 200
    c = BSplineCurve(rng.uniform(-1, 1, (n, 3)), knots.clamped_uniform(n, 3), 3)
    up = c.elevate_degree()
    t_mine = median_time(lambda: up.reduce_degree(tol=1e-12), 3)
    back = up.reduce_degree(tol=1e-12)
    u = np.linspace(0, 1, 20001)
    dev = float(np.abs(back(u) - c(u)).max())
    t_occ = median_time(lambda: oe.occ_approximate(up, 3, tolerance=1e-9, continuity=1), 1)
    ref, err = oe.occ_approximate(up, 3, tolerance=1e-9, continuity=1)
    dev_occ = float(np.abs(ref(u) - up(u)).max())
    t_bez = median_time(c.bezier_segments)
    t_obez = median_time(lambda: oe.occ_bezier_pieces(c), 3)
    # a closed cubic: reduced as a closed curve; OCCT's ApproxCurve of the closed curve
    ring = BSplineCurve.closed(rng.uniform(-1, 1, (n, 3)), 3)
    rup = ring.elevate_degree()
    t_ring = median_time(lambda: rup.reduce_degree(tol=1e-12), 3)
    rback = rup.reduce_degree(tol=1e-12)
    ur = np.linspace(*ring.domain, 20001)
    dev_r = float(np.abs(rback(ur) - ring(ur)).max())
    t_rocc = median_time(lambda: oe.occ_approximate(rup, 3, tolerance=1e-9, continuity=1), 1)
    rref, rerr = oe.occ_approximate(rup, 3, tolerance=1e-9, continuity=1)
    dev_rocc = float(np.abs(rref(ur)[:, :3] - rup(ur)).max())
    return [
        (f"splinecad elevate_degree().reduce_degree(), 200-pole cubic ({back.n_control} poles,"
         f" deviation {dev:.1e})", t_mine, "1"),
        (f"OCCT ApproxCurve at degree 3, tol 1e-9, C1 ({ref.n_control} poles, deviation"
         f" {dev_occ:.1e}, reports {err:.1e})", t_occ, _ratio(t_occ, t_mine)),
        (f"splinecad closed 200-point cubic elevated and reduced (closed,"
         f" {rback.periodic_control_points.shape[0]}"
         f" poles, deviation {dev_r:.1e})", t_ring, "1"),
        (f"OCCT ApproxCurve of it ({'closed' if rref.is_periodic else 'open'},"
         f" {rref.n_control} poles, deviation {dev_rocc:.1e}, reports {rerr:.1e})", t_rocc,
         _ratio(t_rocc, t_ring)),
        ("splinecad bezier_segments (reduction's first stage)", t_bez, "1"),
        ("OCCT BSplineCurveToBezierCurve + conversion", t_obez, _ratio(t_obez, t_bez)),
    ]


def main() -> None:
    print(f"{'':92s} {'seconds':>10s}  ratio to splinecad")
    for rows in (segment_rows, reverse_seam_rows, join_rows, reduce_rows):
        for label, t, ratio in rows():
            print(f"{label:92s} {t:10.2e}  {ratio}", flush=True)


if __name__ == "__main__":
    main()
