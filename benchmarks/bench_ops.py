"""Bezier extraction speed: splinecad's bezier_segments vs OCCT's, side by side.

Run: ``python benchmarks/bench_ops.py``.  A 3D cubic (and a degree-9 curve) with
up to 100,000 control points on clamped uniform knots is split into its Bezier
pieces by :meth:`BSplineCurve.bezier_segments` (vectorized: two de Boor
triangles per span) and by OCCT's ``GeomConvert_BSplineCurveToBezierCurve``;
the first piece of each is compared (to 1e-12 of the curve's size), then the
medians and their ratios are printed: for the whole call (which builds one
BSplineCurve per piece, most of its time) and for the arrays alone (OCCT's
count builds no arc objects).  Issue 10: 1e5 control points took minutes (one
knot insertion, an array copy, per knot); now linear time.
"""

from __future__ import annotations

import numpy as np
from _timing import median_time  # noqa: E402  (benchmarks/ is on sys.path)

from splinecad import BSplineCurve, _ops, knots


def main() -> None:
    rng = np.random.default_rng(0)
    for n, p in ((1_000, 3), (10_000, 3), (100_000, 3), (10_000, 9)):
        c = BSplineCurve(rng.normal(size=(n, 3)), knots.clamped_uniform(n, p), p)
        mine = median_time(c.bezier_segments, 3)
        arrays = median_time(lambda c=c: _ops.bezier_pieces(c._hom, c.knots, c.degree), 3)
        try:
            from OCP.GeomConvert import GeomConvert_BSplineCurveToBezierCurve
        except ImportError:
            print(f"n={n:>7} degree {p}: splinecad {mine:.3f} s (arrays {arrays:.3f} s;"
                  " OCCT not installed)")
            continue
        from splinecad import occ

        geom = occ.to_occ(c)
        conv = GeomConvert_BSplineCurveToBezierCurve(geom)
        first = conv.Arc(1)
        ref = np.array([[first.Pole(i).X(), first.Pole(i).Y(), first.Pole(i).Z()]
                        for i in range(1, p + 2)])
        err = float(np.abs(c.bezier_segments()[0].control_points - ref).max()) / c.size
        if not err <= 1e-12:
            raise AssertionError(f"first Bezier piece differs from OCCT's by {err:.1e}")
        theirs = median_time(lambda g=geom: GeomConvert_BSplineCurveToBezierCurve(g).NbArcs(), 3)
        print(f"n={n:>7} degree {p}: splinecad {mine:.3f} s (of which the pieces' arrays"
              f" {arrays:.3f} s), OCCT {theirs:.3f} s (no arc objects built): ratios"
              f" {mine / theirs:.1f} / {arrays / theirs:.1f}")


if __name__ == "__main__":
    main()
